//! `secc plan SCENE --main ID --action ACTION`: a permitted action as a robot program, optionally
//! verified by simulated execution.

use super::{Exit, input};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use secc::afford::{Engine, Query, VerdictKind};
use secc::plan::{Format as PlanFormat, KrlOptions, PlanOptions};
use std::path::PathBuf;

/// Arguments of `secc plan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file with shapes, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// The main object.
    #[arg(long)]
    pub main: String,
    /// The action: its identifier (`put_on_top`) or display name (`"put on top"`).
    #[arg(long)]
    pub action: String,
    /// The primary object; secc searches one when not given.
    #[arg(long)]
    pub primary: Option<String>,
    /// The secondary object; secc searches one when not given.
    #[arg(long)]
    pub secondary: Option<String>,
    /// An ontology file to use instead of the shipped one.
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// The program's format.
    #[arg(long, value_enum, default_value_t = Format::Lwr)]
    pub format: Format,
    /// Write the program here (for `krl`: the `.src`, with the `.dat` beside it); default stdout.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replay the plan on the scene and compare the relations it produces with the action's SEC.
    #[arg(long)]
    pub verify: bool,
    /// The scene-to-robot-base transform: `x,y,z` (metres) or `x,y,z,qw,qx,qy,qz`.
    #[arg(long, allow_hyphen_values = true)]
    pub base: Option<String>,
    /// KRL path speed `$VEL.CP`, m/s.
    #[arg(long, default_value_t = 0.1)]
    pub speed: f64,
    /// KRL output that closes the gripper.
    #[arg(long, default_value_t = 1)]
    pub gripper_close: u16,
    /// KRL output that opens the gripper (the same as `--gripper-close` for one output that is
    /// TRUE when closed).
    #[arg(long, default_value_t = 1)]
    pub gripper_open: u16,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// Program formats.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// secc's primitive script, one primitive a line (parses back).
    Lwr,
    /// A KUKA KRL `.src` and `.dat`.
    Krl,
    /// The plan as JSON.
    Json,
}

fn parse_base(text: &str) -> Result<Isometry3<f64>, Exit> {
    let numbers: Vec<Option<f64>> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect();
    let fail = || {
        eprintln!("error: `--base {text}` is not a transform");
        eprintln!("  help: give `x,y,z` in metres, or `x,y,z,qw,qx,qy,qz` with a unit quaternion");
        Exit::Usage
    };
    let numbers: Option<Vec<f64>> = numbers.into_iter().collect();
    match numbers.as_deref() {
        Some([x, y, z]) => Ok(Isometry3::from_parts(
            Translation3::new(*x, *y, *z),
            UnitQuaternion::identity(),
        )),
        Some([x, y, z, w, i, j, k]) => {
            let q = Quaternion::new(*w, *i, *j, *k);
            if (q.norm() - 1.0).abs() > 1e-3 {
                return Err(fail());
            }
            Ok(Isometry3::from_parts(
                Translation3::new(*x, *y, *z),
                UnitQuaternion::from_quaternion(q),
            ))
        }
        _ => Err(fail()),
    }
}

/// Runs `secc plan`.
pub fn run(args: &Args) -> Exit {
    let ontology = match input::ontology(args.ontology.as_deref()) {
        Ok(o) => o,
        Err(exit) => return exit,
    };
    // The planner lifts, drops and approaches along +z: a cloud is planned in a frame turned so
    // that its up is +z, and `turn` takes the cloud's frame to that one.
    let (scene, turn) = match input::level_scene(&args.scene, &args.cloud) {
        Ok(s) => s,
        Err(exit) => return exit,
    };
    let Some(action) = ontology.action_named(&args.action) else {
        let names: Vec<&str> = ontology.actions.iter().map(|a| a.ident.as_ref()).collect();
        eprintln!("error: the ontology has no action `{}`", args.action);
        eprintln!(
            "  help: {}",
            input::did_you_mean(&args.action, &names).replace("the objects are", "the actions are")
        );
        return Exit::Usage;
    };
    let base = match args.base.as_deref().map(parse_base).transpose() {
        Ok(b) => b.unwrap_or_else(Isometry3::identity),
        Err(exit) => return exit,
    };
    let engine = match Engine::new(&ontology) {
        Ok(e) => e,
        Err(e) => {
            input::report(&e);
            return Exit::Usage;
        }
    };
    let mut query = Query::main(args.main.clone());
    if let Some(p) = &args.primary {
        query = query.with_primary(p.clone());
    }
    if let Some(s) = &args.secondary {
        query = query.with_secondary(s.clone());
    }
    let verdict = match engine.afford_one(&scene, &query, action.id) {
        Ok(v) => v,
        Err(e) => {
            input::report(&e);
            return Exit::Usage;
        }
    };
    if verdict.kind() != VerdictKind::Permitted {
        eprintln!("{}", verdict.reason());
        return Exit::Failure;
    }
    // `--base` takes the cloud's frame to the robot's; the plan's poses are in the level frame.
    let mut options = PlanOptions {
        base: base * Isometry3::from_parts(Translation3::identity(), turn.inverse()),
        ..PlanOptions::default()
    };
    if input::is_cloud(&args.scene) {
        // Hulls of noisy voxels overlap where their objects touch, by up to about a voxel: that
        // is touching, not a collision.
        options.penetration = options
            .penetration
            .max(secc::scene::CloudOptions::default().voxel);
    }
    let plan = match secc::plan::plan(&scene, &ontology, &verdict, &options) {
        Ok(p) => p,
        Err(e) => {
            input::report(&e);
            return Exit::Failure;
        }
    };
    let krl = KrlOptions {
        name: args
            .output
            .as_ref()
            .and_then(|o| o.file_stem())
            .and_then(|s| s.to_str())
            .map(str::to_string),
        speed: args.speed,
        gripper: secc::plan::Gripper {
            close: args.gripper_close,
            open: args.gripper_open,
            ..secc::plan::Gripper::default()
        },
    };
    let format = match args.format {
        Format::Lwr => PlanFormat::Lwr,
        Format::Krl => PlanFormat::Krl,
        Format::Json => PlanFormat::Json,
    };
    let mut rendered = match plan.render(format, &krl) {
        Ok(r) => r,
        Err(e) => {
            input::report(&e);
            return Exit::Failure;
        }
    };
    if format == PlanFormat::Json && input::is_cloud(&args.scene) {
        // The up of the cloud's own frame (the plan was made in a frame turned to make it +z).
        let up = turn.inverse() * nalgebra::Vector3::z();
        for (_, text) in &mut rendered.files {
            if let Ok(mut value) = serde_json::from_str::<serde_json::Value>(text) {
                input::with_up(&mut value, &up);
                *text = serde_json::to_string_pretty(&value).unwrap_or_default() + "\n";
            }
        }
    }
    match &args.output {
        None => {
            for (_, text) in &rendered.files {
                print!("{text}");
            }
        }
        Some(path) => {
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
            for (name, text) in &rendered.files {
                let target = match (rendered.files.len(), dir) {
                    (1, _) => path.clone(),
                    (_, Some(d)) => d.join(name),
                    (_, None) => PathBuf::from(name),
                };
                if let Err(e) = std::fs::write(&target, text) {
                    eprintln!("error: cannot write `{}`: {e}", target.display());
                    return Exit::Usage;
                }
                eprintln!("wrote {}", target.display());
            }
        }
    }
    if args.verify {
        let replay = secc::plan::VerifyOptions::for_plan(&scene, &options);
        match secc::plan::verify_with(&scene, &ontology, verdict.action(), &plan, &replay) {
            Ok(v) => {
                eprint!("{}", v.render());
                if !v.passed() {
                    return Exit::Failure;
                }
            }
            Err(e) => {
                input::report(&e);
                return Exit::Failure;
            }
        }
    }
    Exit::Success
}
