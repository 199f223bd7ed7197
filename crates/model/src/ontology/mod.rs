//! The compiled ontology (the model every later stage reads), its code generators, and how its
//! parts read in the DSL ([`text`]).

mod emit;
mod model;
pub mod text;

pub use model::*;
