//! `secc check FILE...`: report every problem of each file.

use super::Exit;
use super::error::{fail_all, is_json};
use super::output;
use secc::check::Report;
use secc::check::render;
use std::path::PathBuf;

/// Arguments of `secc check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Ontology files; each is checked as an ontology of its own (with what it includes).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// How to print diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// Treat these as errors (only `warnings`).
    #[arg(long, value_enum)]
    pub deny: Vec<Deny>,
}

/// Output formats of `secc check`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Rendered for people, with the source and labels.
    Human,
    /// One JSON array of diagnostics on stdout.
    Json,
}

/// What `--deny` can make fatal.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Deny {
    /// Warnings fail the check.
    Warnings,
}

/// Runs `secc check`.
pub fn run(args: &Args) -> Exit {
    let mut all = Report::default();
    let mut io_error = false;
    for path in &args.files {
        let report = match secc::compile_path(path) {
            Ok(compiled) => compiled.warnings,
            Err(report) => report,
        };
        io_error |= report.diagnostics.iter().any(|d| d.is_unreadable());
        all.diagnostics.extend(report.diagnostics);
    }
    let mut printed = Exit::Success;
    match args.format {
        Format::Human => {
            // Each diagnostic through the CLI's one renderer (`--error-format json`: a line each).
            let _ = fail_all(&all);
            let (errors, warnings) = (all.error_count(), all.warning_count());
            if is_json() {
                // Standard error holds only the JSON lines.
            } else if errors + warnings == 0 {
                errln!("checked {} file(s): no problems", args.files.len());
            } else {
                errln!(
                    "checked {} file(s): {errors} error(s), {warnings} warning(s)",
                    args.files.len()
                );
            }
        }
        Format::Json => {
            let list: Vec<_> = all.diagnostics.iter().map(render::json).collect();
            let json = serde_json::to_string_pretty(&list).unwrap_or_default();
            printed = output::print(&format!("{json}\n"));
        }
    }
    let deny_warnings = args.deny.contains(&Deny::Warnings);
    if io_error || printed == Exit::Usage {
        Exit::Usage
    } else if all.error_count() > 0 || (deny_warnings && all.warning_count() > 0) {
        Exit::Failure
    } else {
        Exit::Success
    }
}
