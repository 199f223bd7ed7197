//! `secc graph SCENE`: the touch graph as DOT, or the scene as a scene file (JSON) that can be
//! saved, edited and read again.

use super::output;
use super::{Exit, input};
use std::path::PathBuf;

/// Arguments of `secc graph`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// What to print.
    #[arg(long, value_enum, default_value_t = Format::Dot)]
    pub format: Format,
    /// With `--format json`, give a cloud's objects the convex hulls of their voxels as shapes
    /// (a scene file keeps the shapes it has).
    #[arg(long)]
    pub shapes: bool,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// Output formats of `secc graph`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Graphviz DOT: supports as bold arrows, side contacts as plain edges.
    Dot,
    /// A scene file (`docs/scenes.md`) with every support and side contact spelt out.
    Json,
}

/// Runs `secc graph`.
pub fn run(args: &Args) -> Exit {
    // DOT shows no shapes, so hulls are computed only for JSON.
    let shapes = args.shapes && args.format == Format::Json;
    match input::scene_with(&args.scene, &args.cloud, shapes) {
        Ok(scene) => output::print(&match args.format {
            Format::Dot => scene.to_dot(),
            Format::Json => scene.to_scene_json(),
        }),
        Err(exit) => exit,
    }
}
