//! A scene from a segmented cloud: reading a 300k-point, 20-segment PCD (binary_compressed),
//! voxel-downsampling every segment and building the touch graph.
//!
//! `cargo bench --bench cloud_scene`; the medians are printed at the end (from criterion's
//! `estimates.json`). The cloud is sampled from a shaped scene built here: a table with 19
//! objects (stacks, side contacts, free-standing ones), with 1 mm of noise.

// The timed closures return the `Result`, error and all, so that nothing is optimised away; a
// scene error is a cause at its place, larger than clippy likes, and never built here.
#![allow(clippy::result_large_err)]

use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Duration;

use criterion::Criterion;
use secc::cloud::{LabelNames, PcdData, read_pcd, write_pcd};
use secc::scene::{CloudOptions, Scene, add_noise};

const POINTS: usize = 300_000;
const SEGMENTS: usize = 20;
const GROUP: &str = "cloud_scene_300k";
const STAGES: [&str; 4] = [
    "read_pcd",
    "from_cloud",
    "read_and_from_cloud",
    "from_cloud_graph_only",
];

/// The table and a 4 × 5 grid of places on it, every other holding a two-object stack or a
/// touching pair: 20 objects.
fn scene_json() -> String {
    let mut objects = vec![
        r#"{"id": "table", "shape": {"box": [0.6, 0.4, 0.02]}, "pose": {"position": [0, 0, -0.02]}}"#
            .to_string(),
    ];
    let mut n = 1;
    'places: for row in 0..4 {
        for col in 0..5 {
            let (x, y) = (-0.48 + 0.24 * col as f64, -0.3 + 0.2 * row as f64);
            let mut push = |shape: &str, at: [f64; 3]| {
                let mut o = String::new();
                let _ = write!(
                    o,
                    r#"{{"id": "o{n}", "shape": {shape}, "pose": {{"position": [{}, {}, {}]}}}}"#,
                    at[0], at[1], at[2]
                );
                objects.push(o);
                n += 1;
            };
            match (row + col) % 4 {
                0 => {
                    push(r#"{"box": [0.04, 0.04, 0.03]}"#, [x, y, 0.03]);
                    push(r#"{"sphere": 0.03}"#, [x, y, 0.09]);
                }
                1 => push(
                    r#"{"cylinder": {"radius": 0.04, "half_height": 0.05}}"#,
                    [x, y, 0.05],
                ),
                2 => {
                    push(r#"{"box": [0.03, 0.05, 0.04]}"#, [x - 0.03, y, 0.04]);
                    push(r#"{"box": [0.03, 0.05, 0.04]}"#, [x + 0.03, y, 0.04]);
                }
                _ => push(r#"{"sphere": 0.04}"#, [x, y, 0.04]),
            }
            if n >= SEGMENTS {
                break 'places;
            }
        }
    }
    // A pair may overshoot by one; its second half goes.
    objects.truncate(SEGMENTS);
    format!(
        r#"{{"name": "bench", "objects": [{}]}}"#,
        objects.join(",\n")
    )
}

fn bench(c: &mut Criterion) {
    let shaped = Scene::from_json_str(&scene_json(), "bench.json").expect("a valid scene");
    // Choose the spacing that gives about POINTS points.
    let trial = 0.005;
    let count = shaped.sample_cloud(trial, 1).expect("spacing").len() as f64;
    let spacing = trial * (count / POINTS as f64).sqrt();
    let mut cloud = shaped.sample_cloud(spacing, 1).expect("spacing");
    add_noise(&mut cloud, 0.001, 1);
    let bytes = write_pcd(&cloud, PcdData::BinaryCompressed);
    let names_json: Vec<String> = shaped
        .indices()
        .map(|o| format!("\"{}\": \"{}\"", o.0 + 1, shaped.id(o)))
        .collect();
    let names = LabelNames::from_json_str(&format!("{{{}}}", names_json.join(", ")), "bench")
        .expect("valid names");
    let options = CloudOptions::default();
    let scene = Scene::from_cloud(&cloud, &names, &options).expect("a scene");
    println!(
        "{} points, {} segments, {} bytes; {} supports, {} contacts in all",
        cloud.len(),
        scene.len(),
        bytes.len(),
        scene
            .indices()
            .filter(|&o| scene.support_of(o).is_some())
            .count(),
        scene.graph().petgraph().edge_count()
    );
    let mut group = c.benchmark_group(GROUP);
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(8));
    group.bench_function(STAGES[0], |b| {
        // `ok()`: the error (a cause at a place) is larger than clippy likes in a closure's result.
        b.iter(|| {
            read_pcd(black_box(&bytes), "bench.pcd", None)
                .map(|c| c.len())
                .ok()
        })
    });
    group.bench_function(STAGES[1], |b| {
        b.iter(|| Scene::from_cloud(black_box(&cloud), &names, &options).map(|s| s.len()))
    });
    group.bench_function(STAGES[2], |b| {
        b.iter(|| {
            let cloud = read_pcd(black_box(&bytes), "bench.pcd", None).expect("readable");
            Scene::from_cloud(&cloud, &names, &options).map(|s| s.len())
        })
    });
    // The touch graph alone (what afford, graph and reason need): no convex hulls.
    let graph_only = CloudOptions {
        shapes: false,
        ..CloudOptions::default()
    };
    group.bench_function(STAGES[3], |b| {
        b.iter(|| Scene::from_cloud(black_box(&cloud), &names, &graph_only).map(|s| s.len()))
    });
    group.finish();
}

/// Prints each benchmark's median from criterion's saved estimates.
fn print_medians() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/criterion")
        .join(GROUP);
    println!("\nmedians ({POINTS} points, {SEGMENTS} segments):");
    for name in STAGES {
        let path = dir.join(name).join("new/estimates.json");
        let median = std::fs::read_to_string(&path)
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .and_then(|json| json["median"]["point_estimate"].as_f64());
        match median {
            Some(ns) => println!("  {name:<20} {:>9.2} ms", ns / 1e6),
            None => println!("  {name:<20} (no estimate at {})", path.display()),
        }
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench(&mut criterion);
    criterion.final_summary();
    print_medians();
}
