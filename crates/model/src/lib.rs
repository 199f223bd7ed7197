//! The model every stage of secc reads: the compiled ontology ([`ontology`]), where a value
//! came from in its input and the runtime's one error shape ([`loc`]), the input caps of every file read ([`limits`]), one
//! "did you mean" ([`suggest`]), and the rendering of any diagnostic ([`render`]).
//!
//! It depends on no other crate of secc: the front end (`secc-front`) lowers the language to
//! this model, the shipped tables (`secc-tables`) are written in it, the runtime
//! (`secc-runtime`) matches scenes against it.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// Generated tables (`secc compile --emit rust`) name the model as `secc::ontology`; inside this
// crate that path is this crate.
extern crate self as secc;

pub mod limits;
pub mod loc;
pub mod ontology;
pub mod render;
pub mod suggest;

pub use ontology::Ontology;
