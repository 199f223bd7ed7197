//! `secc man`: the manual page (roff), from the clap definitions, so it never disagrees with
//! `--help`.

use super::error::{CliError, fail};
use super::{Cli, Exit, output};
use clap::CommandFactory as _;

/// Arguments of `secc man`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The page of this subcommand (`secc-afford(1)`) instead of `secc(1)`.
    pub command: Option<String>,
}

/// Runs `secc man`: `secc man | man -l -`, or `secc man > secc.1`.
pub fn run(args: &Args) -> Exit {
    let cli = Cli::command();
    let man = match &args.command {
        None => clap_mangen::Man::new(cli),
        Some(name) => match cli.find_subcommand(name) {
            // A subcommand's page is `secc-afford(1)`, as man pages of subcommands are named.
            Some(sub) => clap_mangen::Man::new(sub.clone().version(env!("CARGO_PKG_VERSION")))
                .title(format!("secc-{name}")),
            None => {
                let names: Vec<&str> = cli.get_subcommands().map(|c| c.get_name()).collect();
                return fail(&CliError::UnknownSubcommand {
                    name: name.clone(),
                    help: super::input::did_you_mean(name, &names, "subcommands"),
                });
            }
        },
    };
    let mut page = Vec::new();
    if let Err(e) = man.render(&mut page) {
        return fail(&CliError::ManPage {
            error: e.to_string(),
        });
    }
    output::print(&String::from_utf8_lossy(&page))
}
