//! `secc graph SCENE`: the touch graph as DOT, or the scene as a scene file (JSON) that can be
//! saved, edited and read again.

use super::error::{CliError, fail};
use super::output;
use super::{Exit, input};
use std::path::PathBuf;

/// Arguments of `secc graph`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file, a labelled point cloud (`.pcd`, `.ply`), or a ROS 2 bag (`.mcap`).
    pub scene: PathBuf,
    /// What to print.
    #[arg(long, value_enum, default_value_t = Format::Dot)]
    pub format: Format,
    /// With `--format json`, give a cloud's objects the convex hulls of their voxels as shapes
    /// (a scene file keeps the shapes it has).
    #[arg(long)]
    pub shapes: bool,
    /// ROS 2 bag: every frame of the topic, one scene a line (JSON Lines; needs `--format
    /// json`), streamed as they are read.
    #[arg(long, conflicts_with_all = ["frame", "at"])]
    pub all_frames: bool,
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
    if args.all_frames {
        return all_frames(args, shapes);
    }
    match input::scene_with(&args.scene, &args.cloud, shapes) {
        Ok(scene) => output::print(&match args.format {
            Format::Dot => scene.to_dot(),
            Format::Json => scene.to_scene_json(),
        }),
        Err(exit) => exit,
    }
}

/// `--all-frames`: one compact scene JSON a line per frame of a bag's topic.
fn all_frames(args: &Args, shapes: bool) -> Exit {
    use std::io::Write as _;
    if !input::is_bag(&args.scene) {
        return fail(&CliError::AllFramesNotBag {
            file: args.scene.display().to_string(),
        });
    }
    if args.format != Format::Json {
        return fail(&CliError::AllFramesNotJson);
    }
    let result = input::each_frame_scene(&args.scene, &args.cloud, shapes, |scene| {
        let mut line = compact_json(&scene.to_scene_json());
        line.push('\n');
        let mut out = std::io::stdout().lock();
        match out.write_all(line.as_bytes()).and_then(|()| out.flush()) {
            Ok(()) => Ok(()),
            // A closed pipe (`| head -1`) or a full disk: stop reading frames.
            Err(e) => Err(output::written(Err(e))),
        }
    });
    match result {
        Ok(()) => Exit::Success,
        Err(exit) => exit,
    }
}

/// `json` on one line: the whitespace between tokens dropped, strings kept byte for byte, so
/// each line is exactly the document `graph --format json` prints, keys in its order.
fn compact_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    let (mut in_string, mut escaped) = (false, false);
    for c in json.chars() {
        if in_string {
            out.push(c);
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
        } else if c == '"' {
            in_string = true;
            out.push(c);
        } else if !c.is_whitespace() {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::compact_json;

    #[test]
    fn compacting_keeps_strings_and_drops_only_layout() {
        let pretty = "{\n  \"name\": \"a b \\\" c\\\\\",\n  \"up\": [\n    0,\n    1\n  ]\n}\n";
        assert_eq!(
            compact_json(pretty),
            "{\"name\":\"a b \\\" c\\\\\",\"up\":[0,1]}"
        );
    }
}
