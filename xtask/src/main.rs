//! `cargo xtask tables [--check]`: compiles `ontology.sec` with the front end and writes the
//! shipped tables, `crates/tables/src/ontology.rs`. With `--check` it writes nothing and fails
//! when the file is stale (the test in `xtask/tests` runs the same comparison).
//!
//! It builds against `secc-front` and `secc-model` only, never against `secc-tables`: when a
//! change to the model breaks the checked-in tables, this still builds and rewrites them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The command that regenerates the tables.
const COMMAND: &str = "cargo xtask tables";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["tables"] => run(false),
        ["tables", "--check"] => run(true),
        _ => {
            eprintln!(
                "usage: cargo xtask tables [--check]\n\n  tables    write crates/tables/src/ontology.rs from ontology.sec\n  --check   write nothing; fail if the file is stale"
            );
            ExitCode::from(2)
        }
    }
}

fn run(check: bool) -> ExitCode {
    let root = root();
    let target = root.join(xtask::TABLES);
    let expected = match xtask::tables(&root) {
        Ok(text) => text,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::FAILURE;
        }
    };
    let actual = std::fs::read_to_string(&target).unwrap_or_default();
    if actual == expected {
        return ExitCode::SUCCESS;
    }
    if check {
        eprintln!(
            "error: {} is stale: ontology.sec or the emitter changed since it was generated.\n  help: run `{COMMAND}`",
            xtask::TABLES
        );
        return ExitCode::FAILURE;
    }
    if let Err(e) = std::fs::write(&target, expected) {
        eprintln!("error: cannot write {}: {e}", target.display());
        return ExitCode::FAILURE;
    }
    eprintln!("wrote {}", xtask::TABLES);
    ExitCode::SUCCESS
}
