//! secc tells a robot what it can do with an object in a scene, and how.
//!
//! This crate is the front door: it re-exports the crates of the pipeline (one a stage, see
//! `docs/architecture.md`) under one name, so a user depends on `secc` alone.
//!
//! | stage | module | crate |
//! |---|---|---|
//! | the ontology language: parse, check, format, editor index | [`syntax`], [`check`], [`index`], [`compile_str`] | `secc-front` (feature `compiler`) |
//! | the compiled model, its emitters, source locations | [`ontology`], [`loc`], [`suggest`], [`limits`] | `secc-model` |
//! | the shipped ontology as static tables | [`shipped`], [`tables`] | `secc-tables` |
//! | point clouds, ROS 2 bags, segmentation | [`cloud`], [`segment`] | `secc-runtime` |
//! | scenes and the touch graph | [`scene`] | `secc-runtime` |
//! | matching (verdicts) | [`afford`] | `secc-runtime` |
//! | free and blocked directions | [`geometry`] | `secc-geometry` |
//! | primitive scripts, KRL, verification; the HTML report | [`plan`], [`report`] | `secc-runtime` |
//!
//! The three calls of a typical use: an ontology (the shipped one, or one compiled from a
//! file), a scene, a verdict for each action on a chosen main object.
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let ontology = secc::shipped(); // or secc::compile_path("my.sec")?.ontology
//! let scene = secc::Scene::from_json_str(
//!     r#"{"name": "s", "objects": [{"id": "table"}, {"id": "cup", "on": "table"}]}"#,
//!     "scene.json",
//! )?;
//! let verdicts = secc::afford::afford(ontology, &scene, &secc::afford::Query::main("cup"))?;
//! for verdict in &verdicts {
//!     println!("{}: {}", verdict.action().name, verdict.kind().name());
//! }
//! let push = verdicts.iter().find(|v| v.action().name == "push").expect("shipped");
//! assert_eq!(push.kind().name(), "permitted");
//! # Ok(())
//! # }
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// Inlined, so the documentation of `secc` is the whole library in one place.
#[doc(inline)]
pub use secc_model::{Ontology, limits, loc, ontology, suggest};
pub use secc_tables::shipped;
/// The shipped ontology's static tables and role constants (`ROLE_MAIN`, ...).
pub mod tables {
    pub use secc_tables::*;
}
#[doc(inline)]
pub use secc_geometry as geometry;
pub use secc_runtime::scene::Scene;
#[doc(inline)]
pub use secc_runtime::{afford, cloud, plan, report, scene, segment};

#[cfg(feature = "compiler")]
#[doc(inline)]
pub use secc_front::{
    BUILTIN, BUILTIN_PREFIX, Compiled, Formatted, Includes, builtin, check, compile_path,
    compile_str, compile_str_with, format_path, format_str, index, syntax,
};
