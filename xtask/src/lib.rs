//! The generator behind `cargo xtask tables`, as a library so its test can call it.

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

/// The generated file, relative to the workspace root.
pub const TABLES: &str = "crates/tables/src/ontology.rs";

/// The shipped tables as they should read: `ontology.sec` compiled, emitted as Rust, and laid
/// out by rustfmt, so the file is ordinary formatted code (`cargo fmt --check` covers it) rather
/// than lines of any length under `#[rustfmt::skip]`.
pub fn tables(root: &Path) -> Result<String, String> {
    let source = root.join("ontology.sec");
    let text = std::fs::read_to_string(&source)
        .map_err(|e| format!("cannot read {}: {e}", source.display()))?;
    let compiled = secc_front::compile_str(&text, "ontology.sec")
        .map_err(|report| format!("ontology.sec does not compile:\n{report}"))?;
    rustfmt(root, &compiled.ontology.to_rust("cargo xtask tables"))
}

/// `code` formatted by the toolchain's rustfmt, with the workspace's settings.
fn rustfmt(root: &Path, code: &str) -> Result<String, String> {
    let mut child = Command::new(std::env::var("RUSTFMT").unwrap_or_else(|_| "rustfmt".into()))
        .args(["--edition", "2024", "--emit", "stdout"])
        .current_dir(root)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            format!("cannot run rustfmt ({e}); install it with `rustup component add rustfmt`")
        })?;
    // Write from a thread: rustfmt may fill its output pipe before it has read all its input.
    let mut stdin = child.stdin.take().ok_or("rustfmt has no standard input")?;
    let input = code.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let output = child
        .wait_with_output()
        .map_err(|e| format!("rustfmt failed: {e}"))?;
    writer
        .join()
        .map_err(|_| "the writer to rustfmt panicked".to_string())?
        .map_err(|e| format!("cannot write to rustfmt: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "rustfmt rejected the generated code: {}",
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    String::from_utf8(output.stdout).map_err(|e| format!("rustfmt wrote non-UTF-8: {e}"))
}
