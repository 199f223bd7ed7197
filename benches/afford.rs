//! The affordance engine with the shipped ontology (34 actions): `--all` on generated scenes of
//! 100 to 100,000 objects, and single queries on the paper's scenes.
//!
//! Run: `cargo bench --bench afford`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use secc::afford::{Engine, Query};
use secc::scene::generate;

#[path = "../tests/support/mod.rs"]
mod support;

fn all_mains(c: &mut Criterion) {
    let engine = Engine::new(secc::shipped()).expect("the shipped ontology prepares");
    let mut group = c.benchmark_group("afford_all_mains");
    for objects in [100, 1_000, 10_000, 100_000] {
        let scene = generate::scene(objects).expect("generated scenes are valid");
        group.throughput(Throughput::Elements(objects as u64));
        if objects >= 10_000 {
            group.sample_size(10);
        }
        group.bench_with_input(BenchmarkId::from_parameter(objects), &scene, |b, scene| {
            b.iter(|| {
                let reports = engine.afford_all_mains(scene).expect("valid");
                reports.map(|r| r.verdicts.len()).sum::<usize>()
            })
        });
    }
    group.finish();
}

fn single_query(c: &mut Criterion) {
    let engine = Engine::new(secc::shipped()).expect("the shipped ontology prepares");
    let scene2 = support::example_scene("scene2");
    let given = Query::main("apple")
        .with_primary("yellow_pedestal")
        .with_secondary("blue_plate");
    let searched = Query::main("jar");
    let mut group = c.benchmark_group("afford_query_scene2");
    group.bench_function("given", |b| {
        b.iter(|| {
            engine
                .afford(&scene2, black_box(&given))
                .expect("valid")
                .len()
        })
    });
    group.bench_function("searched", |b| {
        b.iter(|| {
            engine
                .afford(&scene2, black_box(&searched))
                .expect("valid")
                .len()
        })
    });
    group.bench_function("prepare_engine", |b| {
        b.iter(|| {
            Engine::new(black_box(secc::shipped()))
                .expect("prepares")
                .ontology()
                .actions
                .len()
        })
    });
    group.finish();
}

criterion_group!(benches, all_mains, single_query);
criterion_main!(benches);
