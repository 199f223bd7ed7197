//! `secc reason SCENE_OR_CLOUD --main ID`: the directions in which the main can be approached or
//! moved, and what blocks the others (the paper's §2.3).

use super::error::{CliError, fail};
use super::output;
use super::{Exit, input};
use nalgebra::{Point3, Vector3};
use secc::geometry::{ReasonerConfig, Reasoning, reason, render_svg};
use std::path::PathBuf;

/// Arguments of `secc reason`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A labelled point cloud (`.pcd`, `.ply`) or a scene file whose objects have shapes.
    pub input: PathBuf,
    /// The object whose free directions are wanted.
    #[arg(long)]
    pub main: String,
    /// Only these neighbours (repeatable); default: every object within `--radius`.
    #[arg(long = "other")]
    pub others: Vec<String>,
    /// How far from the main a neighbour is considered, in metres.
    #[arg(long, default_value_t = ReasonerConfig::default().radius)]
    pub radius: f64,
    /// How to print the result.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Also draw the points and the directions (top and front views) into this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// Output formats of `secc reason`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Readable text.
    Text,
    /// A JSON document.
    Json,
}

/// Runs `secc reason`.
pub fn run(args: &Args) -> Exit {
    match reason_and_print(args) {
        Ok(()) => Exit::Success,
        Err(exit) => exit,
    }
}

fn reason_and_print(args: &Args) -> Result<(), Exit> {
    // The up direction: the best free direction is the free one closest to it, and the picture
    // is drawn with it up the page.
    // Nothing farther than the radius (and two voxels, so its voxels are whole) is reasoned on.
    let margin = args.radius + 2.0 * ReasonerConfig::default().voxel;
    let near =
        (args.radius.is_finite() && args.radius >= 0.0).then_some((args.main.as_str(), margin));
    let (objects, up) = input::object_points(&args.input, &args.cloud, near)?;
    let up = up.into_inner();
    let Some(main_index) = objects.iter().position(|(id, _)| *id == args.main) else {
        let ids: Vec<&str> = objects.iter().map(|(id, _)| id.as_str()).collect();
        return Err(fail(&CliError::UnknownObject {
            file: args.input.display().to_string(),
            id: args.main.clone(),
            flag: "--main",
            help: input::did_you_mean(&args.main, &ids, "objects"),
        }));
    };
    for other in &args.others {
        if *other == args.main {
            return Err(fail(&CliError::OtherIsMain { id: other.clone() }));
        }
        if !objects.iter().any(|(id, _)| id == other) {
            let ids: Vec<&str> = objects.iter().map(|(id, _)| id.as_str()).collect();
            return Err(fail(&CliError::UnknownObject {
                file: args.input.display().to_string(),
                id: other.clone(),
                flag: "--other",
                help: input::did_you_mean(other, &ids, "objects"),
            }));
        }
    }
    let main = &objects[main_index].1;
    let others: Vec<(&str, &[Point3<f64>])> = objects
        .iter()
        .enumerate()
        .filter(|(i, (id, _))| {
            *i != main_index && (args.others.is_empty() || args.others.contains(id))
        })
        .map(|(_, (id, points))| (id.as_str(), points.as_slice()))
        .collect();
    let config = ReasonerConfig {
        radius: args.radius,
        ..ReasonerConfig::default()
    };
    let point_sets: Vec<&[Point3<f64>]> = others.iter().map(|(_, p)| *p).collect();
    let reasoning = reason(main, &point_sets, &config).map_err(|e| fail(&e))?;
    if let Some(path) = &args.svg {
        let svg = render_svg(main, &others, &reasoning, &args.main, &up);
        output::write_files(&[(path, svg.as_bytes())], &[&args.input])?;
    }
    let names: Vec<&str> = others.iter().map(|(id, _)| *id).collect();
    let text = match args.format {
        Format::Json => {
            let json = reasoning.to_json(&args.main, &names, &up);
            format!(
                "{}\n",
                serde_json::to_string_pretty(&json).unwrap_or_default()
            )
        }
        Format::Text => to_text(&args.main, &names, &reasoning, &up),
    };
    match output::print(&text) {
        Exit::Success => Ok(()),
        exit => Err(exit),
    }
}

fn text_vector(v: &Vector3<f64>) -> String {
    format!("({:+.3}, {:+.3}, {:+.3})", v.x, v.y, v.z)
}

fn to_text(main: &str, names: &[&str], reasoning: &Reasoning, up: &Vector3<f64>) -> String {
    let best =
        |b: Option<nalgebra::Unit<Vector3<f64>>>| b.map_or("none".to_string(), |d| text_vector(&d));
    // The default +z goes unsaid, as it always did; any other up is shown.
    let which_up = if *up == Vector3::z() {
        String::new()
    } else {
        format!(" {}", text_vector(up))
    };
    let mut out = format!(
        "{main}: {:.1}% of directions free, best free direction (closest to up{which_up}) {}\n",
        100.0 * reasoning.free_fraction(),
        best(reasoning.best_free(up))
    );
    if reasoning.neighbours.is_empty() {
        out.push_str("  no neighbour within the radius\n");
    }
    for n in &reasoning.neighbours {
        let id = names.get(n.index).copied().unwrap_or("?");
        out.push_str(&format!(
            "  {id}: {:.4} m away, {:.1}% free, best free {}\n",
            n.distance,
            100.0 * n.free_fraction(),
            best(n.best_free(up))
        ));
        for c in &n.clusters {
            out.push_str(&format!(
                "    blocked towards {} (weight {:.2})\n",
                text_vector(&c.direction),
                c.weight
            ));
        }
        if n.dropped_clusters > 0 {
            out.push_str(&format!(
                "    ({} small cluster(s) dropped)\n",
                n.dropped_clusters
            ));
        }
    }
    out
}
