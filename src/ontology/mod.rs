//! The compiled ontology (the model every later stage reads) and its code generators.

mod emit;
mod model;

pub use emit::rust_header;

pub use model::*;

impl Ontology {
    /// The shipped ontology (`ontology.sec`), compiled into secc.
    pub fn builtin() -> &'static Ontology {
        &crate::generated::ONTOLOGY
    }
}
