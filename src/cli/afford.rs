//! `secc afford SCENE --main ID`: what the robot can do with the main object, and why not.

use super::{Exit, input};
use secc::afford::{AffordReport, Engine, Query, VerdictKind, table};
use std::path::PathBuf;

/// Arguments of `secc afford`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// The main object: what the robot acts on.
    #[arg(long, required_unless_present = "all", conflicts_with = "all")]
    pub main: Option<String>,
    /// The primary object (what the main leaves); secc searches one when not given.
    #[arg(long, requires = "main")]
    pub primary: Option<String>,
    /// The secondary object (what the main joins); secc searches one when not given.
    #[arg(long, requires = "main")]
    pub secondary: Option<String>,
    /// Every object of the scene as main, one after another.
    #[arg(long)]
    pub all: bool,
    /// An ontology file to use instead of the shipped one.
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// How to print the verdicts.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Add the reason of every verdict to the table.
    #[arg(long)]
    pub explain: bool,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// Output formats of `secc afford`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Like the paper's Table 2: ✓ permitted, - denied, n unknown.
    Table,
    /// One JSON document (an array of them with `--all`).
    Json,
}

/// Runs `secc afford`.
pub fn run(args: &Args) -> Exit {
    let ontology = match input::ontology(args.ontology.as_deref()) {
        Ok(o) => o,
        Err(exit) => return exit,
    };
    let scene = match input::scene(&args.scene, &args.cloud) {
        Ok(s) => s,
        Err(exit) => return exit,
    };
    let engine = match Engine::new(&ontology) {
        Ok(e) => e,
        Err(e) => {
            input::report(&e);
            return Exit::Usage;
        }
    };
    let reports: Vec<AffordReport<'_>> = if args.all {
        match engine.afford_all_mains(&scene) {
            Ok(all) => all.collect(),
            Err(e) => {
                input::report(&e);
                return Exit::Usage;
            }
        }
    } else {
        let mut query = Query::main(args.main.clone().unwrap_or_default());
        if let Some(p) = &args.primary {
            query = query.with_primary(p.clone());
        }
        if let Some(s) = &args.secondary {
            query = query.with_secondary(s.clone());
        }
        match engine.report(&scene, &query) {
            Ok(r) => vec![r],
            Err(e) => {
                input::report(&e);
                return Exit::Usage;
            }
        }
    };
    match args.format {
        Format::Json => {
            let mut value = if args.all {
                serde_json::to_value(&reports)
            } else {
                serde_json::to_value(&reports[0])
            }
            .unwrap_or_default();
            if input::is_cloud(&args.scene) {
                input::with_up(&mut value, &scene.up());
            }
            println!(
                "{}",
                serde_json::to_string_pretty(&value).unwrap_or_default()
            );
        }
        Format::Table => {
            print!("{}", table(&reports));
            if args.explain {
                for report in &reports {
                    println!();
                    if reports.len() > 1 {
                        println!("main `{}`:", report.main);
                    }
                    for v in &report.verdicts {
                        let mark = if v.kind() == VerdictKind::Permitted {
                            '✓'
                        } else {
                            v.symbol()
                        };
                        println!("  {mark} {}", v.reason());
                    }
                }
            }
        }
    }
    Exit::Success
}
