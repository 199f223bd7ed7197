//! The `secc` command line.
#![forbid(unsafe_code)]

mod cli;

use clap::Parser as _;

fn main() -> std::process::ExitCode {
    write_past_file_size_limit_fails();
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    match cli::Cli::try_parse_from(&args) {
        Ok(cli) => cli::run(cli).into(),
        Err(e) => cli::usage(&e, args.get(1..).unwrap_or_default()).into(),
    }
}

/// Makes a write past `ulimit -f` an error (EFBIG) instead of death by SIGXFSZ, so
/// `cli::output::write_files` can remove its temporary file and report it with exit 2.
fn write_past_file_size_limit_fails() {
    #[cfg(unix)]
    {
        let ignored = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        // Registration fails only for signals that cannot be caught; SIGXFSZ can be.
        let _ = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, ignored);
    }
}
