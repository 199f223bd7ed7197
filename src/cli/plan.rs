//! `secc plan SCENE --main ID --action ACTION`: a permitted action as a robot program, optionally
//! verified by simulated execution.

use super::error::{self, CliError};
use super::output;
use super::{Exit, input};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use secc::afford::{Engine, VerdictKind};
use secc::plan::{CellFrame, Format as PlanFormat, KrlOptions, PlanOptions};
use std::path::{Path, PathBuf};

/// Arguments of `secc plan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file with shapes, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// The main, primary and secondary objects.
    #[command(flatten)]
    pub objects: input::QueryArgs,
    /// The action: its identifier (`put_on_top`) or display name (`"put on top"`).
    #[arg(long)]
    pub action: String,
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
    /// The program's name (KRL `DEF name( )` and every format's file stem); default the stem of
    /// `-o`, else `secc_` + the action.
    #[arg(long)]
    pub name: Option<String>,
    /// KRL path speed `$VEL.CP`, m/s (0.001 to 2).
    #[arg(long, default_value_t = 0.1)]
    pub speed: f64,
    /// KRL point-to-point speed and acceleration, percent of the axes' maxima.
    #[arg(long, default_value_t = 20)]
    pub axis_speed: u8,
    /// KRL `$TOOL`: `N` for `TOOL_DATA[N]`, `null`, or `x,y,z,a,b,c` (mm, degrees).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    pub tool_frame: String,
    /// KRL `$BASE` the poses are relative to: `null` (the robot base), `N` for `BASE_DATA[N]`,
    /// or `x,y,z,a,b,c` (mm, degrees). `--base` then takes the scene to that frame.
    #[arg(long, default_value = "null", allow_hyphen_values = true)]
    pub base_frame: String,
    /// KRL status S of the first point-to-point target (the arm configuration).
    #[arg(long, default_value_t = 2)]
    pub status: u8,
    /// KRL turn T of the first point-to-point target.
    #[arg(long, default_value_t = 2)]
    pub turn: u8,
    /// The LWR's redundancy angle E1 on every KRL pose, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub e1: f64,
    /// KRL blending distance past via poses in free space, mm (0: stop at every pose).
    #[arg(long, default_value_t = 10.0)]
    pub blend: f64,
    /// KRL output that closes the gripper.
    #[arg(long, default_value_t = 1)]
    pub gripper_close: u16,
    /// KRL output that opens the gripper (the same as `--gripper-close` for one output that is
    /// TRUE when closed).
    #[arg(long, default_value_t = 1)]
    pub gripper_open: u16,
    /// KRL wait after switching the gripper, ms.
    #[arg(long, default_value_t = 500)]
    pub gripper_wait: u32,
    /// KRL input that confirms the gripper has closed (`WAIT FOR $IN[N]` after closing).
    #[arg(long)]
    pub gripper_closed_input: Option<u16>,
    /// KRL input that confirms the gripper has opened.
    #[arg(long)]
    pub gripper_opened_input: Option<u16>,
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
        error::fail(&CliError::BadBase {
            text: text.to_owned(),
        })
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

/// A KRL frame option: `null`, `N`, or `x,y,z,a,b,c`.
fn parse_frame(option: &'static str, text: &str) -> Result<CellFrame, Exit> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("null") {
        return Ok(CellFrame::Null);
    }
    if let Ok(n) = t.parse::<u8>() {
        return Ok(CellFrame::Data(n));
    }
    let numbers: Option<Vec<f64>> = t
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect();
    match numbers.as_deref() {
        Some(&[x, y, z, a, b, c]) => Ok(CellFrame::Explicit([x, y, z, a, b, c])),
        _ => Err(error::fail(&CliError::BadFrame {
            option,
            text: text.to_owned(),
        })),
    }
}

/// The KRL options from the arguments; the program name from `--name`, else `-o`'s stem.
fn krl_options(args: &Args) -> Result<KrlOptions, Exit> {
    let stem = args
        .output
        .as_ref()
        .and_then(|o| o.file_stem())
        .and_then(|s| s.to_str())
        .map(str::to_string);
    Ok(KrlOptions {
        name: args.name.clone().or(stem),
        speed: args.speed,
        axis_percent: args.axis_speed,
        tool: parse_frame("tool-frame", &args.tool_frame)?,
        base: parse_frame("base-frame", &args.base_frame)?,
        status: args.status,
        turn: args.turn,
        e1: args.e1,
        blend_mm: args.blend,
        gripper: secc::plan::Gripper {
            close: args.gripper_close,
            open: args.gripper_open,
            wait_ms: args.gripper_wait,
            closed_input: args.gripper_closed_input,
            opened_input: args.gripper_opened_input,
        },
    })
}

/// The action named `name` (identifier or display name), or the error that says which there are.
pub(super) fn find_action<'o>(
    ontology: &'o secc::ontology::Ontology,
    name: &str,
) -> Result<&'o secc::ontology::Action, Exit> {
    ontology.action_named(name).ok_or_else(|| {
        let names: Vec<&str> = ontology.actions.iter().map(|a| a.ident.as_ref()).collect();
        error::fail(&CliError::UnknownAction {
            name: name.to_owned(),
            help: input::did_you_mean(name, &names, "actions"),
        })
    })
}

/// The planner's options for a scene read from `path` and turned by `turn` to its level frame:
/// `base` (the scene's frame to the robot's) composed with the turn back, so the poses come
/// out in the robot's frame.
pub(super) fn plan_options(
    path: &Path,
    base: Isometry3<f64>,
    turn: UnitQuaternion<f64>,
) -> PlanOptions {
    let mut options = PlanOptions {
        base: base * Isometry3::from_parts(Translation3::identity(), turn.inverse()),
        ..PlanOptions::default()
    };
    if input::is_cloud(path) {
        // Hulls of noisy voxels overlap where their objects touch, by up to about a voxel: that
        // is touching, not a collision.
        options.penetration = options
            .penetration
            .max(secc::scene::CloudOptions::default().voxel);
    }
    options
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
    let action = match find_action(&ontology, &args.action) {
        Ok(a) => a,
        Err(exit) => return exit,
    };
    let base = match args.base.as_deref().map(parse_base).transpose() {
        Ok(b) => b.unwrap_or_else(Isometry3::identity),
        Err(exit) => return exit,
    };
    // Options are checked before anything is planned, so that a bad one is not reported late.
    let krl = match krl_options(args) {
        Ok(k) => k,
        Err(exit) => return exit,
    };
    if let Err(e) = krl.validate() {
        return input::fail(&e);
    }
    let engine = match Engine::new(&ontology) {
        Ok(e) => e,
        Err(e) => return input::fail(&e),
    };
    let query = args.objects.query();
    let verdict = match engine.afford_one(&scene, &query, action.id) {
        Ok(v) => v,
        Err(e) => return input::fail(&e),
    };
    if verdict.kind() != VerdictKind::Permitted {
        return error::fail(&CliError::NotPermitted {
            reason: verdict.reason(),
        });
    }
    let options = plan_options(&args.scene, base, turn);
    let plan = match secc::plan::plan(&scene, &ontology, &verdict, &options) {
        Ok(p) => p,
        Err(e) => return input::fail(&e),
    };
    let verification = if args.verify {
        let replay = secc::plan::VerifyOptions::for_plan(&scene, &options);
        match secc::plan::verify_with(&scene, &ontology, verdict.action(), &plan, &replay) {
            Ok(v) => Some(v),
            Err(e) => return input::fail(&e),
        }
    } else {
        None
    };
    let format = match args.format {
        Format::Lwr => PlanFormat::Lwr,
        Format::Krl => PlanFormat::Krl,
        Format::Json => PlanFormat::Json,
    };
    let mut rendered = match plan.render(format, &krl) {
        Ok(r) => r,
        Err(e) => return input::fail(&e),
    };
    if format == PlanFormat::Json {
        for (_, text) in &mut rendered.files {
            if let Ok(mut value) = serde_json::from_str::<serde_json::Value>(text) {
                if input::is_cloud(&args.scene) {
                    // The up of the cloud's own frame (the plan was made in a frame turned to
                    // make it +z).
                    input::with_up(&mut value, &(turn.inverse() * nalgebra::Vector3::z()));
                }
                if let (Some(v), Some(map)) = (&verification, value.as_object_mut()) {
                    map.insert("verification".to_string(), v.to_json_value());
                }
                *text = serde_json::to_string_pretty(&value).unwrap_or_default() + "\n";
            }
        }
    }
    match &args.output {
        None => {
            let text: String = rendered.files.iter().map(|(_, t)| t.as_str()).collect();
            if output::print(&text) == Exit::Usage {
                return Exit::Usage;
            }
        }
        Some(path) => {
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
            let targets: Vec<PathBuf> = rendered
                .files
                .iter()
                .map(|(name, _)| match (rendered.files.len(), dir) {
                    (1, _) => path.clone(),
                    (_, Some(d)) => d.join(name),
                    (_, None) => PathBuf::from(name),
                })
                .collect();
            let files: Vec<(&Path, &[u8])> = targets
                .iter()
                .zip(&rendered.files)
                .map(|(target, (_, text))| (target.as_path(), text.as_bytes()))
                .collect();
            let mut inputs: Vec<&Path> = vec![&args.scene];
            inputs.extend(args.ontology.as_deref());
            inputs.extend(args.cloud.labels.as_deref());
            if let Err(exit) = output::write_files(&files, &inputs) {
                return exit;
            }
            for target in &targets {
                errln!("wrote {}", target.display());
            }
        }
    }
    if let Some(v) = &verification {
        output::print_err(&v.render());
        if !v.passed() {
            return Exit::Failure;
        }
    }
    Exit::Success
}
