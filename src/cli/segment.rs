//! `secc segment CLOUD -o OUT.pcd`: a raw cloud segmented the way table-top pipelines do it
//! (the dominant plane is `table`, Euclidean clusters above it `object_1`, `object_2`, ...),
//! written as a labelled PCD and a label-name file ready for hand-renaming.

use super::error::{CliError, fail};
use super::output;
use super::{Exit, input};
use secc::cloud::{PcdData, write_pcd};
use secc::geometry::round4;
use std::path::{Path, PathBuf};

/// Arguments of `secc segment`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A point cloud (`.pcd`, `.ply`); labels it has are ignored.
    pub cloud: PathBuf,
    /// The labelled cloud to write (`x y z label`, and `rgb` when the input has colours).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The label-name file to write [default: the output with `.labels.json` for `.pcd`].
    #[arg(long)]
    pub labels_out: Option<PathBuf>,
    /// How to print the summary.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Segmentation tolerances.
    #[command(flatten)]
    pub segmentation: input::SegmentArgs,
}

/// Output formats of the summary.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// One line per object.
    Text,
    /// A JSON document.
    Json,
}

/// Runs `secc segment`.
pub fn run(args: &Args) -> Exit {
    match segment(args) {
        Ok(()) => Exit::Success,
        Err(exit) => exit,
    }
}

fn segment(args: &Args) -> Result<(), Exit> {
    if !input::is_cloud(&args.cloud) {
        return Err(fail(&CliError::NotACloud {
            file: args.cloud.display().to_string(),
        }));
    }
    if !has_extension(&args.output, "pcd") {
        return Err(fail(&CliError::OutputNotPcd {
            output: args.output.display().to_string(),
        }));
    }
    let same = |a: &Path, b: &Path| {
        a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    };
    if same(&args.output, &args.cloud) {
        return Err(fail(&CliError::OutputIsInput {
            output: args.output.display().to_string(),
            input: args.cloud.display().to_string(),
        }));
    }
    let labels_out = args.labels_out.clone().unwrap_or_else(|| {
        let stem = args
            .output
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy();
        args.output.with_file_name(format!("{stem}.labels.json"))
    });
    let cloud_args = input::CloudArgs {
        segment: true,
        segmentation: args.segmentation.clone(),
        ..input::CloudArgs::default()
    };
    let (segmentation, file) = input::segment_cloud(&args.cloud, &cloud_args)?;
    let pcd = write_pcd(&segmentation.cloud, PcdData::BinaryCompressed);
    let names = segmentation.names.to_json();
    output::write_files(
        &[(&args.output, &pcd), (&labels_out, names.as_bytes())],
        &[&args.cloud],
    )?;
    let summary = match args.format {
        Format::Text => summary_text(&segmentation),
        Format::Json => {
            let json = summary_json(&segmentation, &file);
            format!(
                "{}\n",
                serde_json::to_string_pretty(&json).unwrap_or_default()
            )
        }
    };
    if output::print(&summary) == Exit::Usage {
        return Err(Exit::Usage);
    }
    errln!(
        "wrote {} and {}",
        args.output.display(),
        labels_out.display()
    );
    Ok(())
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Millimetres, rounded.
fn mm(x: f64) -> f64 {
    (x * 1000.0).round()
}

fn summary_text(s: &secc::segment::Segmentation) -> String {
    let up = s.up();
    let mut out = format!(
        "up {} (plane: {} of {} points within the plane distance, rms {:.1} mm)\n",
        input::text_direction(&up),
        s.plane.inlier_points,
        s.plane.points,
        s.plane.rms * 1000.0
    );
    out.push_str("label  name            points  height (mm)  centroid\n");
    for o in &s.objects {
        out.push_str(&format!(
            "{:<6} {:<15} {:>6}  {:>11}  ({:.3}, {:.3}, {:.3})\n",
            o.label,
            o.name,
            o.points,
            mm(o.height),
            o.centroid.x,
            o.centroid.y,
            o.centroid.z
        ));
    }
    out
}

fn summary_json(s: &secc::segment::Segmentation, file: &str) -> serde_json::Value {
    let up = s.up();
    let objects: Vec<serde_json::Value> = s
        .objects
        .iter()
        .map(|o| {
            serde_json::json!({
                "label": o.label,
                "name": o.name,
                "points": o.points,
                "height": round4(o.height),
                "extent": round4(o.extent),
                "centroid": [round4(o.centroid.x), round4(o.centroid.y), round4(o.centroid.z)],
            })
        })
        .collect();
    let plane = s.plane.plane;
    serde_json::json!({
        "cloud": file,
        "up": [round4(up.x), round4(up.y), round4(up.z)],
        "plane": [round4(plane.normal.x), round4(plane.normal.y), round4(plane.normal.z), round4(plane.offset)],
        "plane_points": s.plane.inlier_points,
        "points": s.plane.points,
        "below_plane": s.below_plane,
        "small_clusters": {"clusters": s.small_clusters.0, "points": s.small_clusters.1},
        "objects": objects,
        "warnings": s.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    })
}
