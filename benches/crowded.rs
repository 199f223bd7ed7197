//! The hard shapes for the affordance engine (`afford --all` as the CLI runs it: every object as
//! main, every action, each report serialised as compact JSON):
//! - one support holding k objects (`one_support`), and the same with each touching the next
//!   (`one_support_row`);
//! - a floor holding tables, each with 3–12 objects, some stacked, some touching sideways
//!   (`floor_tables`, the shape of `../shared/peers/gen_scenes.py`, made here without Python);
//! - a tower: each object resting on the one before, 10^3 and 10^4 deep (`tower`);
//! - a cloud of 10^4 and 10^5 one-point segments to a touch graph (`one_point_segments`: each point
//!   its own segment, scattered over a 3 m × 2 m slab 3 cm thick, so every segment has dozens
//!   of others within the support window);
//! - a user action with 5 or 7 free roles failing only on its last constraint, on a table of 60
//!   objects (`user_roles`, one verdict).
//!
//! Run: `cargo bench --bench crowded` (figures in `docs/afford.md`, "Cost").

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use secc::afford::{Detail, Engine, Query, ReportJson};
use secc::cloud::{LabelNames, LabelledCloud};
use secc::scene::{CloudOptions, Scene};

#[path = "../tests/support/mod.rs"]
mod support;

fn star(k: usize, row: bool) -> Scene {
    let mut objects = vec![r#"{"id": "t"}"#.to_string()];
    objects.extend((0..k).map(|i| format!(r#"{{"id": "o{i}", "on": "t"}}"#)));
    let touches: Vec<String> = if row {
        (1..k)
            .map(|i| format!(r#"["o{}", "o{i}"]"#, i - 1))
            .collect()
    } else {
        Vec::new()
    };
    let json = format!(
        r#"{{"name": "star", "objects": [{}], "touches": [{}]}}"#,
        objects.join(", "),
        touches.join(", ")
    );
    Scene::from_json_str(&json, "star.json").expect("a valid scene")
}

/// Uniform numbers in [0, 1) from a linear congruential generator started at `seed`.
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as f64 / (1u64 << 31) as f64
    }
}

/// A floor `o0` holding tables of 3–12 objects; 30 % carry another on top, half touch the one
/// before them in their row (a linear congruential generator seeded with `n`).
fn floor_tables(n: usize) -> Scene {
    let mut next = uniform(n as u64);
    let mut objects = vec![r#"{"id": "o0"}"#.to_string()];
    let mut touches = Vec::new();
    let mut i = 1;
    while i < n {
        let table = i;
        objects.push(format!(r#"{{"id": "o{table}", "on": "o0"}}"#));
        i += 1;
        let mut row: Vec<usize> = Vec::new();
        for _ in 0..3 + (next() * 10.0) as usize {
            if i >= n {
                break;
            }
            let o = i;
            i += 1;
            objects.push(format!(r#"{{"id": "o{o}", "on": "o{table}"}}"#));
            row.push(o);
            if next() < 0.3 && i < n {
                objects.push(format!(r#"{{"id": "o{i}", "on": "o{o}"}}"#));
                i += 1;
            }
            if row.len() > 1 && next() < 0.5 {
                touches.push(format!(r#"["o{}", "o{o}"]"#, row[row.len() - 2]));
            }
        }
    }
    let json = format!(
        r#"{{"name": "floor", "objects": [{}], "touches": [{}]}}"#,
        objects.join(", "),
        touches.join(", ")
    );
    Scene::from_json_str(&json, "floor.json").expect("a valid scene")
}

/// A tower `n` deep: `o{i}` rests on `o{i-1}`.
fn tower(n: usize) -> Scene {
    let mut objects = vec![r#"{"id": "o0"}"#.to_string()];
    objects.extend((1..n).map(|i| format!(r#"{{"id": "o{i}", "on": "o{}"}}"#, i - 1)));
    let json = format!(
        r#"{{"name": "tower", "objects": [{}]}}"#,
        objects.join(", ")
    );
    Scene::from_json_str(&json, "tower.json").expect("a valid scene")
}

/// `n` points, each its own label, scattered over a 3 m × 2 m × 3 cm slab (seeded with `n`).
fn one_point_segments(n: usize) -> LabelledCloud {
    let mut next = uniform(n as u64);
    LabelledCloud {
        points: (0..n)
            .map(|_| nalgebra::Point3::new(3.0 * next(), 2.0 * next(), 0.03 * next()))
            .collect(),
        labels: (1..=n as u32).collect(),
        labelled: true,
        ..LabelledCloud::default()
    }
}

/// Every object as main, each report serialised compactly: the bytes written.
fn afford_all(engine: &Engine<'_>, scene: &Scene) -> usize {
    let facts = engine.facts(scene).expect("valid");
    let mut out = Vec::new();
    for main in scene.indices() {
        let report = engine.report_main(scene, &facts, main);
        let json = ReportJson {
            report: &report,
            detail: Detail::Compact,
            up: None,
        };
        serde_json::to_writer(&mut out, &json).expect("in memory");
        out.clear();
    }
    out.capacity()
}

fn crowded(c: &mut Criterion) {
    let engine = Engine::new(secc::shipped()).expect("the shipped ontology prepares");
    for (name, row) in [("one_support", false), ("one_support_row", true)] {
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for k in [1_000, 10_000] {
            let scene = star(k, row);
            group.throughput(Throughput::Elements(k as u64));
            group.bench_with_input(BenchmarkId::from_parameter(k), &scene, |b, s| {
                b.iter(|| afford_all(&engine, s))
            });
        }
        group.finish();
    }
    let mut group = c.benchmark_group("floor_tables");
    group.sample_size(10);
    for n in [1_000, 10_000, 100_000] {
        let scene = floor_tables(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &scene, |b, s| {
            b.iter(|| afford_all(&engine, s))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("tower");
    group.sample_size(10);
    for n in [1_000, 10_000] {
        let scene = tower(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &scene, |b, s| {
            b.iter(|| afford_all(&engine, s))
        });
    }
    group.finish();
}

fn user_roles(c: &mut Criterion) {
    let scene = star(60, false);
    let mut group = c.benchmark_group("user_roles");
    group.sample_size(10);
    for k in [5, 7] {
        let ontology = support::many_roles(k);
        let engine = Engine::new(&ontology).expect("prepares");
        let id = ontology.action_named("many").expect("declared").id;
        group.bench_function(BenchmarkId::from_parameter(k), |b| {
            b.iter(|| {
                engine
                    .afford_one(&scene, &Query::main("o1"), id)
                    .expect("valid")
                    .kind()
            })
        });
    }
    group.finish();
}

fn segments(c: &mut Criterion) {
    let mut group = c.benchmark_group("one_point_segments");
    group.sample_size(10);
    // The touch graph, as `graph`, `afford` and `reason` build it (no convex hulls).
    let options = CloudOptions {
        shapes: false,
        ..CloudOptions::default()
    };
    for n in [10_000, 100_000] {
        let cloud = one_point_segments(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &cloud, |b, cloud| {
            b.iter(|| {
                Scene::from_cloud(cloud, &LabelNames::default(), &options)
                    .expect("a scene")
                    .len()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, crowded, user_roles, segments);
criterion_main!(benches);
