//! Layer 3: plans on the shaped example scenes, their outputs (lwr, JSON, KRL) and their
//! verification by simulated execution.

use secc::afford::{ActionVerdict, Engine, Query, VerdictKind};
use secc::generated::ONTOLOGY;
use secc::ontology::Ontology;
use secc::plan::{self, Plan, PlanOptions};
use secc::scene::Scene;

fn example(name: &str) -> Scene {
    let path = format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::from_path(std::path::Path::new(&path)).expect("a valid example scene")
}

fn verdict<'a>(
    engine: &Engine<'a>,
    scene: &'a Scene,
    query: &Query,
    action: &str,
) -> ActionVerdict<'a> {
    let id = engine
        .ontology()
        .action_named(action)
        .expect("a shipped action")
        .id;
    let v = engine.afford_one(scene, query, id).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    v
}

fn plan_and_verify(ontology: &Ontology, scene: &Scene, query: &Query, action: &str) -> Plan {
    let engine = Engine::new(ontology).expect("the ontology prepares");
    let v = verdict(&engine, scene, query, action);
    let plan = plan::plan(scene, ontology, &v, &PlanOptions::default())
        .unwrap_or_else(|e| panic!("{action}: {e}"));
    let verification =
        plan::verify(scene, ontology, v.action(), &plan).expect("the plan replays");
    println!("{}\n{}", plan.to_lwr(), verification.render());
    assert!(verification.passed(), "{}", verification.render());
    plan
}

#[test]
fn pick_and_place_in_scene2() {
    let scene = example("scene2_shapes");
    let q = Query::main("apple")
        .with_primary("green_plate")
        .with_secondary("blue_plate");
    plan_and_verify(&ONTOLOGY, &scene, &q, "pick and place");
}

#[test]
fn push_in_scene1() {
    let scene = example("scene1_shapes");
    plan_and_verify(&ONTOLOGY, &scene, &Query::main("box"), "push");
}

#[test]
fn put_on_top_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("apple")
        .with_primary("red_pedestal")
        .with_secondary("box");
    plan_and_verify(&ONTOLOGY, &scene, &q, "put on top");
}

#[test]
fn take_down_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("apple").with_primary("red_pedestal");
    plan_and_verify(&ONTOLOGY, &scene, &q, "take down");
}

#[test]
fn push_apart_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("cup")
        .with_primary("box")
        .with_secondary("red_pedestal");
    plan_and_verify(&ONTOLOGY, &scene, &q, "push apart");
}
