//! The compiled ontology (the model every later stage reads) and its code generators.

mod emit;
mod model;

pub use model::*;
