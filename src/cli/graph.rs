//! `secc graph SCENE`: the touch graph as DOT.

use super::{Exit, input};
use std::path::PathBuf;

/// Arguments of `secc graph`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// Runs `secc graph`.
pub fn run(args: &Args) -> Exit {
    match input::scene(&args.scene, &args.cloud) {
        Ok(scene) => {
            print!("{}", scene.to_dot());
            Exit::Success
        }
        Err(exit) => exit,
    }
}
