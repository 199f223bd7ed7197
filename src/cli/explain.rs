//! `secc explain [CODE]`: the docs of a diagnostic code, from the `docs/errors.md` built in.

use super::Exit;
use super::error::{CliError, fail};
use super::output;

/// Arguments of `secc explain`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A diagnostic code (`bad_cell`); without one, every code is listed.
    pub code: Option<String>,
}

/// Runs `secc explain`.
pub fn run(args: &Args) -> Exit {
    let codes = secc::check::codes();
    let Some(code) = &args.code else {
        return output::print(&format!("{}\n", codes.join("\n")));
    };
    match secc::check::explain(code) {
        Some(text) => output::print(&format!("{text}\n")),
        None => fail(&CliError::UnknownCode {
            code: code.clone(),
            help: super::input::did_you_mean(code, &codes, "codes"),
        }),
    }
}
