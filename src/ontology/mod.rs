//! The compiled ontology (the model every later stage reads) and its code generators.

mod model;

pub use model::*;
