//! The generator behind `cargo xtask tables`, as a library so its test can call it.

use std::path::Path;

/// The generated file, relative to the workspace root.
pub const TABLES: &str = "crates/tables/src/ontology.rs";

/// The shipped tables as they should read: `ontology.sec` compiled and emitted as Rust.
pub fn tables(root: &Path) -> Result<String, String> {
    let source = root.join("ontology.sec");
    let text = std::fs::read_to_string(&source)
        .map_err(|e| format!("cannot read {}: {e}", source.display()))?;
    let compiled = secc_front::compile_str(&text, "ontology.sec")
        .map_err(|report| format!("ontology.sec does not compile:\n{report}"))?;
    Ok(compiled.ontology.to_rust("cargo xtask tables"))
}
