//! The tables compiled from `ontology.sec`, checked in. `tests/generated.rs` fails when they are
//! stale and prints the command that regenerates them.

#[rustfmt::skip]
mod ontology;

pub use ontology::*;
