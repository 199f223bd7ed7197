//! `secc report SCENE_OR_CLOUD --main ID [--action NAME] -o report.html`: one self-contained
//! HTML page with the scene in 3D, the touch graph, every verdict, the main's free directions
//! and, with `--action`, the planned TCP path and where the replay saw each SEC change.
//!
//! The page is `secc::report::render_html`; this gathers its input with the same loading, the
//! same engine calls and the same errors as `afford`, `reason` and `plan`.

use super::output;
use super::{Exit, input, plan as plan_cmd};
use nalgebra::{Isometry3, Point3};
use secc::afford::{Engine, VerdictKind};
use secc::geometry::{ReasonerConfig, Reasoning, reason};
use secc::ontology::Ontology;
use secc::plan::{Plan, PlanError, SecChange, Verification, VerifyOptions, World};
use secc::report::{Directions, Planned, ReportInput};
use secc::scene::Scene;
use std::path::{Path, PathBuf};

/// Arguments of `secc report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file, or a labelled point cloud (`.pcd`, `.ply`).
    pub scene: PathBuf,
    /// The main, primary and secondary objects.
    #[command(flatten)]
    pub objects: input::QueryArgs,
    /// Also plan this action (identifier or display name), replay it, and draw its TCP path.
    #[arg(long)]
    pub action: Option<String>,
    /// An ontology file to use instead of the shipped one.
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// Write the page here; default standard output.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Point-cloud options.
    #[command(flatten)]
    pub cloud: input::CloudArgs,
}

/// A plan, its replay and the changes the replay saw; or why there is none.
type PlanOutcome = Result<(Plan, Verification, Vec<SecChange>), String>;

/// Runs `secc report`.
pub fn run(args: &Args) -> Exit {
    match build(args) {
        Ok((html, exit)) => match write(args, &html) {
            Exit::Success => exit,
            failed => failed,
        },
        Err(exit) => exit,
    }
}

fn write(args: &Args, html: &str) -> Exit {
    let Some(path) = &args.output else {
        return output::print(html);
    };
    let mut inputs: Vec<&Path> = vec![&args.scene];
    inputs.extend(args.ontology.as_deref());
    inputs.extend(args.cloud.labels.as_deref());
    if let Err(exit) = output::write_files(&[(path, html.as_bytes())], &inputs) {
        return exit;
    }
    errln!("wrote {}", path.display());
    Exit::Success
}

/// The page, and the exit code once it is written: 1 when the action asked for is not
/// permitted, cannot be planned here or fails its replay (the page says why).
fn build(args: &Args) -> Result<(String, Exit), Exit> {
    let ontology = input::ontology(args.ontology.as_deref())?;
    // Clouds are read once: the scene and the reasoner's points come from the same read.
    let (scene, points) = load(args)?;
    let action = args
        .action
        .as_deref()
        .map(|name| plan_cmd::find_action(&ontology, name))
        .transpose()?;
    let engine = Engine::new(&ontology).map_err(|e| fail(&e))?;
    let query = args.objects.query();
    let report = engine.report(&scene, &query).map_err(|e| fail(&e))?;
    let reasoning = match &points {
        Some(points) => Some(reason_about(points, &args.objects.main)?),
        None => None,
    };
    let names: Vec<&str> = points
        .iter()
        .flatten()
        .filter(|(id, _)| *id != args.objects.main)
        .map(|(id, _)| id.as_str())
        .collect();
    let planned = match action {
        Some(action) => Some(plan_and_replay(args, &scene, &ontology, &engine, action)?),
        None => None,
    };
    let exit = match &planned {
        Some(Ok((_, v, _))) if !v.passed() => Exit::Failure,
        Some(Err(_)) => Exit::Failure,
        _ => Exit::Success,
    };
    if let Some(Err(why)) = &planned {
        errln!("{why}");
    }
    let html = secc::report::render_html(&ReportInput {
        scene: &scene,
        report: &report,
        // A scene file's shapes are drawn as shapes; only a cloud's points are shown.
        points: points.as_deref().filter(|_| input::is_cloud(&args.scene)),
        directions: reasoning.as_ref().map(|r| Directions {
            reasoning: r,
            names: &names,
            up: scene.up().into_inner(),
        }),
        action: action.map(|a| a.name.as_ref()),
        planned: match &planned {
            Some(Ok((plan, v, changes))) => Some(Planned {
                plan,
                verification: Some((v, changes)),
            }),
            _ => None,
        },
        note: planned.as_ref().and_then(|p| p.as_ref().err().cloned()),
    });
    Ok((html, exit))
}

use input::fail;

/// The scene (with hulls for a cloud when an action is to be planned), and every object's points
/// for the reasoner: a cloud's segments, or points sampled from a scene file's shapes near the
/// main; none for a scene file without shapes.
fn load(args: &Args) -> Result<(Scene, Option<input::ObjectPoints>), Exit> {
    let shapes = args.action.is_some();
    if input::is_cloud(&args.scene) {
        let loaded = input::load_cloud(&args.scene, &args.cloud)?;
        let scene = input::cloud_scene(&args.scene, &loaded, shapes)?;
        return Ok((scene, Some(loaded.object_points())));
    }
    let scene = input::scene_with(&args.scene, &args.cloud, shapes)?;
    if !scene.has_geometry() {
        return Ok((scene, None));
    }
    let margin = ReasonerConfig::default().radius + 2.0 * ReasonerConfig::default().voxel;
    let (points, _) = input::object_points(
        &args.scene,
        &args.cloud,
        Some((args.objects.main.as_str(), margin)),
    )?;
    Ok((scene, Some(points)))
}

/// The reasoner on the main against every other object, as `secc reason` runs it.
fn reason_about(points: &input::ObjectPoints, main: &str) -> Result<Reasoning, Exit> {
    let empty: Vec<Point3<f64>> = Vec::new();
    let main_points = points
        .iter()
        .find(|(id, _)| id == main)
        .map_or(&empty, |(_, p)| p);
    let others: Vec<&[Point3<f64>]> = points
        .iter()
        .filter(|(id, _)| id != main)
        .map(|(_, p)| p.as_slice())
        .collect();
    reason(main_points, &others, &ReasonerConfig::default()).map_err(|e| fail(&e))
}

/// Plans `action` as `secc plan --verify` does; `Err(Exit)` for invalid input (exit 2, no
/// page), `Ok(Err(why))` for an action not permitted or not plannable here (the page says why).
fn plan_and_replay(
    args: &Args,
    scene: &Scene,
    ontology: &Ontology,
    engine: &Engine<'_>,
    action: &secc::ontology::Action,
) -> Result<PlanOutcome, Exit> {
    let (level, turn) = scene.leveled();
    let verdict = engine
        .afford_one(&level, &args.objects.query(), action.id)
        .map_err(|e| fail(&e))?;
    if verdict.kind() != VerdictKind::Permitted {
        return Ok(Err(verdict.reason()));
    }
    let options = plan_cmd::plan_options(&args.scene, Isometry3::identity(), turn);
    let not_planned = |e: PlanError| -> Result<PlanOutcome, Exit> {
        if e.is_invalid_input() {
            Err(fail(&e))
        } else {
            Ok(Err(format!("`{}` was not planned: {e}", action.name)))
        }
    };
    let plan = match secc::plan::plan(&level, ontology, &verdict, &options) {
        Ok(p) => p,
        Err(e) => return not_planned(e),
    };
    let replay = VerifyOptions::for_plan(&level, &options);
    let world = World::from_scene(&level);
    match secc::plan::verify_traced(&world, &level, ontology, verdict.action(), &plan, &replay) {
        Ok((v, changes)) => Ok(Ok((plan, v, changes))),
        Err(e) => not_planned(e),
    }
}
