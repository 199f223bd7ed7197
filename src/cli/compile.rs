//! `secc compile FILE --emit rust|json [-o OUT]`.

use super::Exit;
use super::error::{CliError, fail, fail_all};
use super::output;
use std::path::PathBuf;

/// Arguments of `secc compile`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The ontology file.
    pub file: PathBuf,
    /// What to generate.
    #[arg(long, value_enum)]
    pub emit: Emit,
    /// Where to write it (default: stdout).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Keep the source line of every declaration, row and rule in the JSON (left out by
    /// default, so that snapshots do not churn when lines move).
    #[arg(long)]
    pub spans: bool,
}

/// Targets of `secc compile`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Emit {
    /// Static Rust tables of the model types.
    Rust,
    /// Stable, sorted, pretty JSON.
    Json,
}

/// Runs `secc compile`.
pub fn run(args: &Args) -> Exit {
    if args.spans && args.emit != Emit::Json {
        return fail(&CliError::SpansWithoutJson);
    }
    let compiled = match secc::compile_path(&args.file) {
        Ok(c) => c,
        Err(report) => return fail_all(&report),
    };
    fail_all(&compiled.warnings);
    let text = match args.emit {
        Emit::Rust => {
            let command = format!(
                "secc compile {} --emit rust{}",
                args.file.display(),
                args.output
                    .as_ref()
                    .map(|o| format!(" -o {}", o.display()))
                    .unwrap_or_default()
            );
            compiled.ontology.to_rust(&command)
        }
        Emit::Json if args.spans => compiled.ontology.to_json_string_with_lines(),
        Emit::Json => compiled.ontology.to_json_string(),
    };
    match &args.output {
        None => output::print(&text),
        Some(path) => match output::write_files(&[(path, text.as_bytes())], &[&args.file]) {
            Ok(()) => Exit::Success,
            Err(exit) => exit,
        },
    }
}
