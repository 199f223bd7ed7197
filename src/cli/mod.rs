//! The `secc` command line: one file per subcommand, each with its clap `Args` and a `run`.
//! Everything here is a thin layer over the library.

#[macro_use]
mod output;
pub mod afford;
pub mod check;
pub mod compile;
pub mod completions;
pub mod error;
pub mod explain;
pub mod fmt;
pub mod graph;
mod input;
pub mod lsp;
pub mod man;
pub mod plan;
pub mod reason;
pub mod report;
pub mod segment;
pub mod test;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// How `secc` exits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Everything held.
    Success = 0,
    /// The input has problems (diagnostics, a denied action, a failed verification).
    Failure = 1,
    /// The command was used wrongly, or a file could not be read or written.
    Usage = 2,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e as u8)
    }
}

/// secc: what a robot can do with an object in a scene, and how.
#[derive(Parser, Debug)]
#[command(name = "secc", version, about, max_term_width = 100)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
    /// How errors are printed on standard error: `human`, or `json` (one object a line, with
    /// `code`, `message`, `help`, `docs` and the place). A command's `--format json` makes them
    /// JSON too.
    #[arg(long, global = true, value_enum, default_value_t = error::ErrorFormat::Human)]
    pub error_format: error::ErrorFormat,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check ontology files and report every problem.
    Check(check::Args),
    /// Compile an ontology to Rust tables or JSON.
    Compile(compile::Args),
    /// Rewrite ontology files in the canonical layout, or check that they are in it.
    Fmt(fmt::Args),
    /// What the robot can do with an object in a scene, and why not.
    Afford(afford::Args),
    /// The touch graph of a scene, as DOT or as a scene file (JSON).
    Graph(graph::Args),
    /// Free and blocked directions around an object (geometric reasoning on points).
    Reason(reason::Args),
    /// One self-contained HTML page: the scene in 3D, the touch graph, every verdict, the
    /// main's free directions, and with `--action` the planned path.
    Report(report::Args),
    /// A permitted action as a robot program (lwr script, KUKA KRL, JSON), optionally verified.
    Plan(plan::Args),
    /// Segment a raw cloud: the dominant plane is `table`, clusters above it `object_1`, ...
    Segment(segment::Args),
    /// Check an author's expectations of an ontology: in this scene this action is permitted,
    /// denied (at this layer) or unknown.
    Test(test::Args),
    /// Explain a diagnostic code (`secc explain bad_cell`), or list them all.
    Explain(explain::Args),
    /// A shell completion script: `secc completions bash > /etc/bash_completion.d/secc`.
    Completions(completions::Args),
    /// The manual page, roff: `secc man | man -l -`.
    Man(man::Args),
    /// A Language Server Protocol server for `.sec` files, on standard input and output.
    Lsp(lsp::Args),
}

impl Command {
    /// Whether the command's own output is JSON (`--format json`): its errors are JSON then too.
    fn formats_json(&self) -> bool {
        match self {
            Command::Check(a) => a.format == check::Format::Json,
            Command::Afford(a) => a.format == afford::Format::Json,
            Command::Graph(a) => a.format == graph::Format::Json,
            Command::Reason(a) => a.format == reason::Format::Json,
            Command::Plan(a) => a.format == plan::Format::Json,
            Command::Segment(a) => a.format == segment::Format::Json,
            _ => false,
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Exit {
    error::set_format(if cli.command.formats_json() {
        error::ErrorFormat::Json
    } else {
        cli.error_format
    });
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Compile(args) => compile::run(&args),
        Command::Fmt(args) => fmt::run(&args),
        Command::Afford(args) => afford::run(&args),
        Command::Graph(args) => graph::run(&args),
        Command::Reason(args) => reason::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Segment(args) => segment::run(&args),
        Command::Test(args) => test::run(&args),
        Command::Explain(args) => explain::run(&args),
        Command::Completions(args) => completions::run(&args),
        Command::Man(args) => man::run(&args),
        Command::Lsp(args) => lsp::run(&args),
    }
}

/// A command line that does not parse: `--help` and `--version` print their text (exit 0);
/// anything else is a `cli_usage` error (exit 2), in the format the raw arguments ask for.
pub fn usage(error: &clap::Error, args: &[std::ffi::OsString]) -> Exit {
    if !error.use_stderr() {
        // `--help`, `--version`: clap's text on standard output (coloured on a terminal), not
        // an error; a closed pipe loses it, as any output.
        let _ = error.print();
        return Exit::Success;
    }
    error::set_format(raw_error_format(args));
    error::fail(&error::CliError::usage(error))
}

/// The error format of arguments clap could not parse: the last `--error-format json|human`
/// (or `=`), or `--format json`, before any `--`.
fn raw_error_format(args: &[std::ffi::OsString]) -> error::ErrorFormat {
    let mut error_format = None;
    let mut format_json = false;
    let mut args = args.iter().map(|a| a.to_string_lossy());
    while let Some(arg) = args.next() {
        if arg == "--" {
            break;
        }
        let (name, value) = match arg.split_once('=') {
            Some((name, value)) => (name.to_owned(), Some(value.to_owned())),
            None => (arg.to_string(), None),
        };
        if name != "--error-format" && name != "--format" {
            continue;
        }
        let value = value.or_else(|| args.next().map(|v| v.into_owned()));
        match (name.as_str(), value.as_deref()) {
            ("--error-format", Some("json")) => error_format = Some(error::ErrorFormat::Json),
            ("--error-format", Some("human")) => error_format = Some(error::ErrorFormat::Human),
            ("--format", value) => format_json = value == Some("json"),
            _ => {}
        }
    }
    match error_format {
        Some(error::ErrorFormat::Json) => error::ErrorFormat::Json,
        _ if format_json => error::ErrorFormat::Json,
        _ => error::ErrorFormat::Human,
    }
}
