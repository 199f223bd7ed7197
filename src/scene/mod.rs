//! Scenes: objects, supports and contacts, read from scene files; the touch graph.
