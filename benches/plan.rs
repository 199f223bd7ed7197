//! Planning and verification of pick and place on the shaped scene 2, with each reasoner.
//!
//! Run: `cargo bench --bench plan`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use secc::afford::{Engine, Query};
use secc::plan::{self, ContactCones, PlanOptions, Reasoner, World};
use secc::scene::Scene;
use secc::tables::ONTOLOGY;

fn pick_and_place(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/scene2_shapes.json"
    );
    let scene = Scene::from_path(Path::new(path)).expect("the example scene");
    let engine = Engine::new(&ONTOLOGY).expect("the shipped ontology prepares");
    let query = Query::main("apple")
        .with_primary("green_plate")
        .with_secondary("blue_plate");
    let action = ONTOLOGY.action_named("pick and place").expect("shipped").id;
    let verdict = engine
        .afford_one(&scene, &query, action)
        .expect("a valid query");
    let world = World::from_scene(&scene);
    let options = PlanOptions::default();
    let mut group = c.benchmark_group("plan_pick_and_place");
    group.sample_size(10);
    for (name, reasoner) in [
        ("points", Reasoner::default()),
        ("contacts", Reasoner::Contacts(ContactCones::default())),
    ] {
        // Sampling the scene's cloud is part of planning with the point reasoner.
        group.bench_function(name, |b| {
            b.iter(|| {
                let source = reasoner.source(&scene).expect("samples");
                plan::plan_in(&world, &scene, &ONTOLOGY, &verdict, &*source, &options)
                    .expect("a plan")
            })
        });
    }
    let plan = plan::plan(&scene, &ONTOLOGY, &verdict, &options).expect("a plan");
    group.bench_function("verify", |b| {
        b.iter(|| {
            plan::verify(&scene, &ONTOLOGY, verdict.action(), black_box(&plan)).expect("replays")
        })
    });
    group.finish();
}

criterion_group!(benches, pick_and_place);
criterion_main!(benches);
