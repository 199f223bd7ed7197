//! secc's front end: the ontology language (`.sec`) to the model of `secc-model`.
//!
//! [`syntax`] parses a file (pest) into a syntax tree with byte spans, [`check`] resolves and
//! checks it into an [`Ontology`](secc_model::Ontology) or a [`Report`](check::Report) of
//! diagnostics, [`compile_str`] / [`compile_path`] drive both over a file and its `include`s,
//! [`format_str`] lays a file out canonically, [`index`] answers an editor's questions.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// pest without its `std` feature (which adds a stack-depth check to every rule call; the
// grammar has no recursion) generates code that names `alloc` at the crate root.
extern crate alloc;

pub mod check;
mod compile;
mod format;
pub mod index;
pub mod syntax;

pub use compile::{
    BUILTIN, BUILTIN_PREFIX, Compiled, Includes, builtin, compile_path, compile_str,
    compile_str_with,
};
pub use format::{Formatted, format_path, format_str};
