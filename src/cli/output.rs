//! Writing to standard output and standard error without panicking: `println!` and `eprintln!`
//! panic when the write fails (`| head` closing the pipe, `> /dev/full`).
//!
//! A closed pipe ends the command quietly with exit 0 (the reader stopped, as `head` does; what
//! secc decided is not in question). Any other failed write of the output (a full disk) is an
//! error, exit 2. A failed write to standard error loses the message, never the exit code.

use super::Exit;
use std::io::Write as _;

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
        Err(e) => {
            errln!("error: cannot write to standard output: {e}");
            errln!("  help: check the disk the output goes to, or write it with `-o FILE`");
            Exit::Usage
        }
    }
}
