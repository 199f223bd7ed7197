//! `secc afford SCENE --main ID`: what the robot can do with the main object, and why not.

use super::output;
use super::{Exit, input};
use secc::afford::{
    AffordReport, Detail, Engine, Query, ReportJson, SceneFacts, VerdictKind, table,
};
use secc::scene::{ObjectIndex, Scene};
use std::io::Write as _;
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
    /// Add the reason of every verdict to the table; in JSON, the display name, the reason and
    /// a permitted verdict's primitives.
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
    /// One JSON document; with `--all` an array of them, one report a line.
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
        Err(e) => return input::fail(&e),
    };
    let mut query = Query::main(args.main.clone().unwrap_or_default());
    if let Some(p) = &args.primary {
        query = query.with_primary(p.clone());
    }
    if let Some(s) = &args.secondary {
        query = query.with_secondary(s.clone());
    }
    let detail = if args.explain {
        Detail::Full
    } else {
        Detail::Compact
    };
    let up = input::is_cloud(&args.scene).then(|| input::rounded_up(&scene.up()));
    if args.all && args.format == Format::Json {
        let facts = match engine.facts(&scene) {
            Ok(f) => f,
            Err(e) => return input::fail(&e),
        };
        return output::written(write_all_json(&engine, &scene, &facts, detail, up));
    }
    let reports: Box<dyn Iterator<Item = AffordReport<'_>>> = if args.all {
        match engine.afford_all_mains(&scene) {
            Ok(all) => Box::new(all),
            Err(e) => return input::fail(&e),
        }
    } else {
        match engine.report(&scene, &query) {
            Ok(r) => Box::new(std::iter::once(r)),
            Err(e) => return input::fail(&e),
        }
    };
    output::written(match args.format {
        Format::Json => write_json(reports, detail, up),
        Format::Table => {
            let reports: Vec<AffordReport<'_>> = reports.collect();
            write_table(&reports, args.explain)
        }
    })
}

/// Every object as main, as a JSON array with one compact report a line. Blocks of mains are
/// decided and serialised on all cores, then written in file order, so the output is the same
/// for any number of threads and memory stays that of a few blocks.
fn write_all_json(
    engine: &Engine<'_>,
    scene: &Scene,
    facts: &SceneFacts,
    detail: Detail,
    up: Option<[f64; 3]>,
) -> std::io::Result<()> {
    use rayon::prelude::*;
    const BLOCK: usize = 256;
    let mains: Vec<ObjectIndex> = scene.indices().collect();
    let blocks: Vec<&[ObjectIndex]> = mains.chunks(BLOCK).collect();
    let wave = 4 * rayon::current_num_threads().max(1);
    let mut out = std::io::stdout().lock();
    out.write_all(b"[")?;
    let mut first = true;
    // One buffer a block, reused from wave to wave (fresh ones cost page faults).
    let mut texts: Vec<Vec<u8>> = vec![Vec::with_capacity(BLOCK * 8192); wave];
    for group in blocks.chunks(wave) {
        texts
            .par_iter_mut()
            .zip(group.par_iter())
            .for_each(|(text, block)| {
                text.clear();
                for &main in *block {
                    let report = engine.report_main(scene, facts, main);
                    let json = ReportJson {
                        report: &report,
                        detail,
                        up,
                    };
                    text.extend_from_slice(b",\n");
                    // Serialising borrowed strings and numbers into memory cannot fail.
                    let _ = serde_json::to_writer(&mut *text, &json);
                }
            });
        for text in &texts[..group.len()] {
            // The first report has no comma before it.
            let skip = usize::from(first && !text.is_empty());
            first &= text.is_empty();
            out.write_all(&text[skip..])?;
        }
    }
    out.write_all(b"\n]\n")?;
    out.flush()
}

/// Streams the reports as JSON, one pretty document each.
fn write_json<'a>(
    reports: impl Iterator<Item = AffordReport<'a>>,
    detail: Detail,
    up: Option<[f64; 3]>,
) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for report in reports {
        let json = ReportJson {
            report: &report,
            detail,
            up,
        };
        serde_json::to_writer_pretty(&mut out, &json)?;
        out.write_all(b"\n")?;
    }
    out.flush()
}

fn write_table(reports: &[AffordReport<'_>], explain: bool) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    out.write_all(table(reports).as_bytes())?;
    if explain {
        for report in reports {
            writeln!(out)?;
            if reports.len() > 1 {
                writeln!(out, "main `{}`:", report.main)?;
            }
            for v in &report.verdicts {
                let mark = if v.kind() == VerdictKind::Permitted {
                    '✓'
                } else {
                    v.symbol()
                };
                writeln!(out, "  {mark} {}", v.reason())?;
            }
        }
    }
    out.flush()
}
