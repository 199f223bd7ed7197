//! Writing to standard output and standard error without panicking: `println!` and `eprintln!`
//! panic when the write fails (`| head` closing the pipe, `> /dev/full`).
//!
//! A closed pipe ends the command quietly with exit 0 (the reader stopped, as `head` does; what
//! secc decided is not in question). Any other failed write of the output (a full disk) is an
//! error, exit 2. A failed write to standard error loses the message, never the exit code.

use super::Exit;
use super::error::{CliError, fail};
use std::io::Write as _;

/// How diagnostics are drawn on standard error: colour only on a terminal that did not set
/// `NO_COLOR`, 100 columns. The one place the CLI decides it.
pub fn style() -> secc_model::render::Style {
    use std::io::IsTerminal;
    secc_model::render::Style {
        color: std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
        width: 100,
    }
}

/// `eprintln!` that never panics (see the module docs).
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Writes `text` to standard error, losing it if that fails (see the module docs).
pub fn print_err(text: &str) {
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// Writes `text` to standard output, then flushes it.
pub fn print(text: &str) -> Exit {
    let mut out = std::io::stdout().lock();
    written(out.write_all(text.as_bytes()).and_then(|()| out.flush()))
}

/// The exit code after writing the output (`result` of the writes and the flush).
pub fn written(result: std::io::Result<()>) -> Exit {
    match result {
        Ok(()) => Exit::Success,
        // A reader that stops early (`| head`) is not an error of ours.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Exit::Success,
        Err(e) => fail(&CliError::WriteStdout {
            error: e.to_string(),
        }),
    }
}

/// Writes each `(path, bytes)` as a set: every file goes to a temporary file in its own folder
/// first, and only when all of them are written are they renamed into place, so an interrupted
/// or failed write (a full disk, `ulimit -f`) leaves every existing file as it was and a KRL
/// `.src` never without its `.dat`. An existing output is replaced; an input of the command
/// (`inputs`) never is, nor is a folder.
pub fn write_files(
    files: &[(&std::path::Path, &[u8])],
    inputs: &[&std::path::Path],
) -> Result<(), Exit> {
    let same_file =
        |a: &std::path::Path, b: &std::path::Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
    for (path, _) in files {
        if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
            return Err(fail(&CliError::OutputIsInput {
                output: path.display().to_string(),
                input: input.display().to_string(),
            }));
        }
        if path.is_dir() {
            return Err(fail(&CliError::OutputIsFolder {
                output: path.display().to_string(),
            }));
        }
    }
    let mut written: Vec<(std::path::PathBuf, &std::path::Path)> = Vec::new();
    let discard = |written: &[(std::path::PathBuf, &std::path::Path)]| {
        for (temporary, _) in written {
            let _ = std::fs::remove_file(temporary);
        }
    };
    for (path, bytes) in files {
        let temporary = temporary_beside(path);
        if let Err(e) = std::fs::write(&temporary, bytes) {
            let _ = std::fs::remove_file(&temporary);
            discard(&written);
            return Err(fail(&CliError::WriteFile {
                output: path.display().to_string(),
                error: e.to_string(),
            }));
        }
        written.push((temporary, path));
    }
    for (i, (temporary, path)) in written.iter().enumerate() {
        if let Err(e) = std::fs::rename(temporary, path) {
            discard(&written[i..]);
            return Err(fail(&CliError::WriteFile {
                output: path.display().to_string(),
                error: e.to_string(),
            }));
        }
    }
    Ok(())
}

/// A file name beside `path` that no other secc run uses: `.NAME.secc-PID.tmp`.
fn temporary_beside(path: &std::path::Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.secc-{}.tmp", std::process::id()))
}
