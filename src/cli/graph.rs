//! `secc graph SCENE`: the touch graph as DOT.

use super::{Exit, input};
use std::path::PathBuf;

/// Arguments of `secc graph`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file.
    pub scene: PathBuf,
}

/// Runs `secc graph`.
pub fn run(args: &Args) -> Exit {
    match input::scene(&args.scene) {
        Ok(scene) => {
            print!("{}", scene.to_dot());
            Exit::Success
        }
        Err(exit) => exit,
    }
}
