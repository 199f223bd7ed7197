//! `secc test CASES.json [--ontology FILE]`: an author's expectations of an ontology, checked.

use super::{Exit, input, output};
use secc::afford::cases::{Case, CaseFile, Judgement, judge};
use secc::afford::{Engine, Query};
use secc::scene::Scene;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `secc test`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The cases file (`{"cases": [{"scene": ..., "main": ..., "action": ..., "expect": ...}]}`).
    pub cases: PathBuf,
    /// The ontology to test, instead of the one the cases file names (default: the shipped one).
    #[arg(long)]
    pub ontology: Option<PathBuf>,
}

/// How one case ended.
enum Ran {
    Passed,
    Failed,
    /// Its scene, main or action could not be used: the cases file is wrong, not the ontology.
    Error,
}

/// Runs `secc test`.
pub fn run(args: &Args) -> Exit {
    let file = match CaseFile::from_path(&args.cases) {
        Ok(file) => file,
        Err(e) => return input::fail_in(&e, &args.cases.display()),
    };
    let ontology = match input::ontology(args.ontology.as_deref().or(file.ontology.as_deref())) {
        Ok(o) => o,
        Err(exit) => return exit,
    };
    let engine = match Engine::new(&ontology) {
        Ok(e) => e,
        Err(e) => return input::fail(&e),
    };
    // Many cases share a scene: each is read once (`None`: it could not be, already reported).
    let mut scenes: BTreeMap<(PathBuf, Option<PathBuf>), Option<Scene>> = BTreeMap::new();
    let (mut passed, mut failed, mut errors) = (0, 0, 0);
    let mut out = String::new();
    for case in &file.cases {
        let key = (case.scene.clone(), case.labels.clone());
        let scene = scenes.entry(key).or_insert_with(|| {
            let cloud = input::CloudArgs {
                labels: case.labels.clone(),
                ..input::CloudArgs::default()
            };
            input::scene(&case.scene, &cloud).ok()
        });
        let ran = match scene {
            Some(scene) => run_case(&engine, scene, case, &mut out),
            None => {
                out.push_str(&format!(
                    "✗ {}: error: cannot use the scene `{}`\n",
                    case.title(),
                    case.scene.display()
                ));
                Ran::Error
            }
        };
        match ran {
            Ran::Passed => passed += 1,
            Ran::Failed => failed += 1,
            Ran::Error => errors += 1,
        }
        // Written case by case, so a long run shows progress.
        if output::print(&out) != Exit::Success {
            return Exit::Usage;
        }
        out.clear();
    }
    let mut summary = format!("{passed} passed, {failed} failed");
    if errors > 0 {
        summary.push_str(&format!(", {errors} could not run"));
    }
    if output::print(&format!("{summary}\n")) != Exit::Success {
        return Exit::Usage;
    }
    match (errors, failed) {
        (0, 0) => Exit::Success,
        (0, _) => Exit::Failure,
        _ => Exit::Usage,
    }
}

/// Runs one case against its scene, writing its line (and, on failure, the explanation).
fn run_case(engine: &Engine<'_>, scene: &Scene, case: &Case, out: &mut String) -> Ran {
    let title = case.title();
    let ontology = engine.ontology();
    let Some(action) = ontology.action_named(&case.action) else {
        let names: Vec<&str> = ontology.actions.iter().map(|a| a.ident.as_ref()).collect();
        out.push_str(&format!(
            "✗ {title}: error: no action `{}`; {}\n",
            case.action,
            input::did_you_mean(&case.action, &names, "actions")
        ));
        return Ran::Error;
    };
    let mut query = Query::main(case.main.clone());
    if let Some(p) = &case.primary {
        query = query.with_primary(p.clone());
    }
    if let Some(s) = &case.secondary {
        query = query.with_secondary(s.clone());
    }
    let verdict = match engine.afford_one(scene, &query, action.id) {
        Ok(v) => v,
        Err(e) => {
            out.push_str(&format!("✗ {title}: error: {e}\n"));
            return Ran::Error;
        }
    };
    let reason = verdict.reason();
    // `reason` starts with the action's name; the line already has it.
    let said = reason
        .strip_prefix(&format!("{}: ", action.name))
        .unwrap_or(&reason);
    match judge(case, &verdict) {
        Judgement::Passed => {
            out.push_str(&format!("✓ {title}: {said}\n"));
            Ran::Passed
        }
        Judgement::Failed(why) => {
            out.push_str(&format!("✗ {title}: {why}\n    {said}\n"));
            Ran::Failed
        }
    }
}
