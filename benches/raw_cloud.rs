//! A raw organized 640 × 480 cloud (307k points, a third to a half NaN) to segments, the touch
//! graph and the reasoning of every object: the claim is ≤ 150 ms on 2 cores.
//!
//! `cargo bench --bench raw_cloud`; the medians are printed at the end (from criterion's
//! `estimates.json`). Stages, as `secc reason --segment` chains them:
//!
//! 1. `read`: `read_pcd_with` on the PCD bytes in memory (no labels required);
//! 2. `segment`: `segment::segment` with the default options (plane, then clusters);
//! 3. `touch_graph`: `Scene::from_cloud` on the segmented cloud, up = the plane's normal, no
//!    convex hulls;
//! 4. `reason_all`: `geometry::reason_each`, every segment (the table too) as the main and all
//!    the others as its neighbours (each segment voxelised once, the mains in parallel);
//! 5. `total`: 1 to 4 in a row.
//!
//! Two inputs:
//!
//! - `synthetic`: a 1.2 × 0.8 m table (4 cm thick) with 28 objects (4 box + ball stacks, 4 pairs
//!   of boxes side by side, 4 cylinders, 4 balls, 4 small ones of 2–3 cm) seen by [`DepthCamera`]
//!   (640 × 480, focal 525) 1.1 m from its aim point, tilted 40° down and aimed near the table's
//!   far edge so that about half the rays hit nothing (45%), 2 mm depth noise; in the camera's
//!   frame, as PCL's clouds are.
//!   `render_depth` drops the rays that hit nothing; this bench puts every point back at its
//!   pixel (a point is its ray scaled, so its pixel is `x / z` and `y / z`) and writes NaN for
//!   the others, then labels the header `WIDTH 640 HEIGHT 480` and the label field `rgba`: the
//!   file is laid out as a Kinect's (`x y z rgba`, `F F F U`, organized, binary_compressed), and
//!   its colour carries the true object (blue = object index + 1, 0 for NaN), which the
//!   segmenter ignores and the summary uses to say which objects each segment holds.
//!   `SECC_RAW_BENCH_WRITE=FILE` writes it to `FILE` as well.
//! - `real`: PCL's `table_scene_mug_stereo_textured.pcd`, from `$SECC_REAL_CLOUD` or
//!   `../shared/data/real/` beside the crate; skipped with a note when absent.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::Criterion;
use nalgebra::{Point3, Vector3};
use secc::cloud::{LabelledCloud, PcdData, ReadOptions, read_pcd_with, write_pcd};
use secc::geometry::{ReasonerConfig, Reasoning, reason, reason_each};
use secc::scene::{CloudOptions, DepthCamera, Scene};
use secc::segment::{SegmentOptions, Segmentation, segment};

const STAGES: [&str; 5] = ["read", "segment", "touch_graph", "reason_all", "total"];
const FILE: &str = "x.pcd";
/// The claim, milliseconds.
const BUDGET_MS: f64 = 150.0;
const REAL_FILE: &str = "table_scene_mug_stereo_textured.pcd";

/// The table and a 5 × 4 grid of places on it; each row holds one of each kind of place
/// (a box with a ball on it, a cylinder, two boxes side by side, a ball, a small object), so
/// 28 objects.
fn scene_json() -> String {
    let mut objects = vec![
        r#"{"id": "table", "shape": {"box": [0.6, 0.4, 0.02]}, "pose": {"position": [0, 0, -0.02]}}"#
            .to_string(),
    ];
    let mut n = 1;
    let mut push = |shape: &str, at: [f64; 3]| {
        let mut o = String::new();
        let _ = write!(
            o,
            r#"{{"id": "o{n}", "shape": {shape}, "pose": {{"position": [{:.4}, {:.4}, {:.4}]}}}}"#,
            at[0], at[1], at[2]
        );
        objects.push(o);
        n += 1;
    };
    for row in 0..4 {
        for col in 0..5 {
            let (x, y) = (-0.4 + 0.2 * col as f64, -0.12 + 0.15 * row as f64);
            match (col + 2 * row) % 5 {
                0 => {
                    push(r#"{"box": [0.04, 0.04, 0.03]}"#, [x, y, 0.03]);
                    push(r#"{"sphere": 0.03}"#, [x, y, 0.09]);
                }
                1 => push(
                    r#"{"cylinder": {"radius": 0.04, "half_height": 0.06}}"#,
                    [x, y, 0.06],
                ),
                2 => {
                    push(r#"{"box": [0.03, 0.04, 0.04]}"#, [x - 0.03, y, 0.04]);
                    push(r#"{"box": [0.03, 0.04, 0.04]}"#, [x + 0.03, y, 0.04]);
                }
                3 => push(r#"{"sphere": 0.045}"#, [x, y, 0.045]),
                // Small: a 3 cm cube, a 3 cm ball, a 3 × 5 cm can, a 2 cm cube.
                _ => match row {
                    0 => push(r#"{"box": [0.015, 0.015, 0.015]}"#, [x, y, 0.015]),
                    1 => push(r#"{"sphere": 0.015}"#, [x, y, 0.015]),
                    2 => push(
                        r#"{"cylinder": {"radius": 0.015, "half_height": 0.025}}"#,
                        [x, y, 0.025],
                    ),
                    _ => push(r#"{"box": [0.01, 0.01, 0.01]}"#, [x, y, 0.01]),
                },
            }
        }
    }
    format!(
        r#"{{"name": "raw bench", "objects": [{}]}}"#,
        objects.join(",\n")
    )
}

/// A Kinect (640 × 480, focal 525) 1.1 m from a point 8 cm short of the table's far edge,
/// tilted 40° down: the image's upper part looks past that edge into nothing.
fn camera() -> DepthCamera {
    let target = Point3::new(0.0, 0.32, 0.0);
    let tilt = 40f64.to_radians();
    let forward = Vector3::new(0.0, tilt.cos(), -tilt.sin());
    let eye = target - 1.1 * forward;
    let mut camera = DepthCamera::looking_at(eye, target, Vector3::z());
    camera.noise = 0.002;
    camera.seed = 7;
    camera
}

/// The synthetic scene as a raw Kinect PCD (see the module doc), and the number of objects
/// placed (the table left out).
fn synthetic_pcd() -> (Vec<u8>, usize) {
    let scene = Scene::from_json_str(&scene_json(), "raw_bench.json").expect("a valid scene");
    let camera = camera();
    let seen = scene.render_depth(&camera).expect("a valid camera");
    let (width, height) = camera.size;
    let (cx, cy) = (width as f64 / 2.0, height as f64 / 2.0);
    let nan = Point3::new(f64::NAN, f64::NAN, f64::NAN);
    let mut points = vec![nan; width * height];
    let mut colours = vec![0u32; width * height];
    let mut filled = 0;
    for (p, &label) in seen.points.iter().zip(&seen.labels) {
        let column = (p.x / p.z * camera.focal + cx - 0.5).round();
        let row = (p.y / p.z * camera.focal + cy - 0.5).round();
        assert!(
            (0.0..width as f64).contains(&column) && (0.0..height as f64).contains(&row),
            "a point outside the image"
        );
        let i = row as usize * width + column as usize;
        assert!(points[i].x.is_nan(), "two points on pixel {i}");
        points[i] = *p;
        colours[i] = label;
        filled += 1;
    }
    assert_eq!(filled + seen.skipped_non_finite, width * height);
    let organized = LabelledCloud {
        points,
        // Written as the `label` field, renamed `rgba` below: blue = the true object.
        labels: colours,
        viewpoint: Some(Point3::origin()),
        ..LabelledCloud::default()
    };
    let bytes = write_pcd(&organized, PcdData::BinaryCompressed);
    let data = b"DATA binary_compressed\n";
    let end = bytes
        .windows(data.len())
        .position(|w| w == data)
        .expect("a PCD header")
        + data.len();
    let header = std::str::from_utf8(&bytes[..end]).expect("a text header");
    let n = width * height;
    let patched = header
        .replace("FIELDS x y z label\n", "FIELDS x y z rgba\n")
        .replace(
            &format!("WIDTH {n}\nHEIGHT 1\n"),
            &format!("WIDTH {width}\nHEIGHT {height}\n"),
        );
    assert!(patched.contains("rgba") && patched.contains(&format!("HEIGHT {height}\n")));
    let mut out = patched.into_bytes();
    out.extend_from_slice(&bytes[end..]);
    (out, scene.len() - 1)
}

fn read(bytes: &[u8]) -> LabelledCloud {
    let options = ReadOptions {
        label_field: None,
        require_labels: false,
    };
    read_pcd_with(bytes, FILE, &options).expect("a readable PCD")
}

fn segmented(cloud: &LabelledCloud) -> Segmentation {
    segment(cloud, &SegmentOptions::default(), FILE).expect("a table in view")
}

fn touch_graph(seg: &Segmentation) -> Scene {
    let options = CloudOptions {
        up: seg.up().into_inner(),
        shapes: false,
        ..CloudOptions::default()
    };
    Scene::from_cloud(&seg.cloud, &seg.names, &options).expect("a scene")
}

/// Every segment reasoned about as the main, all the others as its neighbours
/// (`geometry::reason_each`: each segment voxelised once, the mains in parallel).
fn reason_all(seg: &Segmentation) -> Vec<Reasoning> {
    let segments: Vec<Vec<Point3<f64>>> = seg.cloud.segments().into_values().collect();
    let objects: Vec<&[Point3<f64>]> = segments.iter().map(|s| s.as_slice()).collect();
    reason_each(&objects, &ReasonerConfig::default()).expect("finite points")
}

/// Segment `m` reasoned about as the main, all the others as its neighbours.
fn reason_main(segments: &[Vec<Point3<f64>>], m: usize) -> Reasoning {
    let others: Vec<&[Point3<f64>]> = segments
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != m)
        .map(|(_, s)| s.as_slice())
        .collect();
    reason(&segments[m], &others, &ReasonerConfig::default()).expect("finite points")
}

fn total(bytes: &[u8]) -> (usize, usize) {
    let cloud = read(bytes);
    let seg = segmented(&cloud);
    let scene = touch_graph(&seg);
    (scene.len(), reason_all(&seg).len())
}

/// One input: its PCD bytes and what the summary says of it.
struct Input {
    name: &'static str,
    bytes: Vec<u8>,
    /// What the summary prints before the timings.
    about: String,
    /// Objects found (the table left out).
    objects: usize,
}

/// Runs the pipeline once, timing each stage roughly, and says what it found.
fn describe(name: &'static str, bytes: Vec<u8>, placed: Option<usize>) -> Input {
    let t = Instant::now();
    let cloud = read(&bytes);
    let t_read = t.elapsed();
    let seg = segmented(&cloud);
    let t_seg = t.elapsed();
    let scene = touch_graph(&seg);
    let t_graph = t.elapsed();
    // As `reason_all`, each main timed.
    let segments: Vec<Vec<Point3<f64>>> = seg.cloud.segments().into_values().collect();
    let mut per_main = Vec::new();
    let reasonings: Vec<Reasoning> = (0..segments.len())
        .map(|m| {
            let start = Instant::now();
            let r = reason_main(&segments, m);
            per_main.push((start.elapsed(), m));
            r
        })
        .collect();
    let t_reason = t.elapsed();
    let mut about = String::new();
    let _ = writeln!(
        about,
        "{name}: {} bytes, {:?} organized, {} finite points, {} NaN ({:.0}%)",
        bytes.len(),
        cloud.image_size,
        cloud.len(),
        cloud.skipped_non_finite,
        100.0 * cloud.skipped_non_finite as f64 / (cloud.len() + cloud.skipped_non_finite) as f64,
    );
    let _ = writeln!(
        about,
        "  segmented: table {} points, {} objects ({} points below the plane, {} small clusters \
         of {} points dropped){}",
        seg.objects[0].points,
        seg.objects.len() - 1,
        seg.below_plane,
        seg.small_clusters.0,
        seg.small_clusters.1,
        placed.map_or(String::new(), |p| format!("; {p} placed"))
    );
    for w in &seg.warnings {
        let _ = writeln!(about, "  warning: {w}");
    }
    // The true objects of each segment (synthetic: blue is the object's index + 1; the table
    // is 1).
    let truth: Option<Vec<BTreeSet<u8>>> = placed.and(seg.cloud.colors.as_ref()).map(|colours| {
        let mut sets = vec![BTreeSet::new(); seg.objects.len()];
        for (label, colour) in seg.cloud.labels.iter().zip(colours) {
            // Segment labels are 1 (table), 2, 3, ... in order.
            if colour[2] > 1 {
                sets[(label - 1) as usize].insert(colour[2] - 1);
            }
        }
        sets
    });
    for (k, o) in seg.objects.iter().enumerate().skip(1) {
        let holds = truth.as_ref().map_or(String::new(), |t| {
            let ids: Vec<String> = t[k].iter().map(|i| format!("o{i}")).collect();
            format!(", holds {}", ids.join(" + "))
        });
        let _ = writeln!(
            about,
            "    {:<10} {:>6} points, {:>4.0} mm high, at ({:+.3}, {:+.3}, {:+.3}){holds}",
            o.name,
            o.points,
            1000.0 * o.height,
            o.centroid.x,
            o.centroid.y,
            o.centroid.z
        );
    }
    let neighbours: usize = reasonings.iter().map(|r| r.neighbours.len()).sum();
    let roots: Vec<&str> = scene
        .indices()
        .filter(|&o| scene.support_of(o).is_none())
        .map(|o| scene.id(o))
        .collect();
    let _ = writeln!(
        about,
        "  touch graph: {} objects, {} edges, resting on nothing: {}; reasoning: {} mains, {} \
         neighbour pairs within the radius",
        scene.len(),
        scene.graph().petgraph().edge_count(),
        roots.join(", "),
        reasonings.len(),
        neighbours
    );
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let _ = writeln!(
        about,
        "  first run (cold): read {:.1}, segment {:.1}, touch graph {:.1}, reason {:.1} ms",
        ms(t_read),
        ms(t_seg - t_read),
        ms(t_graph - t_seg),
        ms(t_reason - t_graph)
    );
    per_main.sort_by(|a, b| b.cmp(a));
    let slowest: Vec<String> = per_main
        .iter()
        .take(3)
        .map(|&(d, m)| {
            format!(
                "{} {:.1} ms ({} points, {} neighbours)",
                seg.objects[m].name,
                ms(d),
                segments[m].len(),
                reasonings[m].neighbours.len()
            )
        })
        .collect();
    let _ = writeln!(about, "  slowest mains: {}", slowest.join(", "));
    Input {
        name,
        bytes,
        about,
        objects: seg.objects.len() - 1,
    }
}

/// The real cloud's path: `$SECC_REAL_CLOUD`, else the shared data folder beside the crate.
fn real_path() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("SECC_REAL_CLOUD") {
        return Some(PathBuf::from(path));
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/real")
        .join(REAL_FILE);
    path.exists().then_some(path)
}

fn group_name(input: &str) -> String {
    format!("raw_cloud_{input}")
}

fn bench(c: &mut Criterion, input: &Input) {
    let bytes = input.bytes.as_slice();
    let cloud = read(bytes);
    let seg = segmented(&cloud);
    let mut group = c.benchmark_group(group_name(input.name));
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(10));
    group.bench_function(STAGES[0], |b| b.iter(|| read(black_box(bytes)).len()));
    group.bench_function(STAGES[1], |b| {
        b.iter(|| segmented(black_box(&cloud)).objects.len())
    });
    group.bench_function(STAGES[2], |b| b.iter(|| touch_graph(black_box(&seg)).len()));
    group.bench_function(STAGES[3], |b| b.iter(|| reason_all(black_box(&seg)).len()));
    group.bench_function(STAGES[4], |b| b.iter(|| total(black_box(bytes))));
    group.finish();
}

/// A benchmark's median from criterion's saved estimates, milliseconds.
fn median_ms(group: &str, stage: &str) -> Option<f64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/criterion")
        .join(group)
        .join(stage)
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    json["median"]["point_estimate"].as_f64().map(|ns| ns / 1e6)
}

/// The medians of the inputs that ran, one row per input.
fn print_medians(inputs: &[Input]) {
    println!("\nmedians, ms (budget {BUDGET_MS} ms for `total`):");
    let mut head = format!("  {:<10}", "input");
    for stage in STAGES {
        let _ = write!(head, " {stage:>11}");
    }
    println!("{head} {:>8}", "objects");
    let mut over = BTreeMap::new();
    for input in inputs {
        let group = group_name(input.name);
        let mut row = format!("  {:<10}", input.name);
        for stage in STAGES {
            match median_ms(&group, stage) {
                Some(ms) => {
                    let _ = write!(row, " {ms:>11.1}");
                    if stage == "total" && ms > BUDGET_MS {
                        over.insert(input.name, ms);
                    }
                }
                None => {
                    let _ = write!(row, " {:>11}", "-");
                }
            }
        }
        println!("{row} {:>8}", input.objects);
    }
    for (name, ms) in over {
        println!("  {name}: total {ms:.1} ms is over the {BUDGET_MS} ms budget");
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    let (bytes, placed) = synthetic_pcd();
    // To look at the synthetic cloud, or run `secc segment` on it.
    if let Some(path) = std::env::var_os("SECC_RAW_BENCH_WRITE") {
        match std::fs::write(&path, &bytes) {
            Ok(()) => println!(
                "wrote the synthetic cloud to {}",
                Path::new(&path).display()
            ),
            Err(e) => println!("note: cannot write {}: {e}", Path::new(&path).display()),
        }
    }
    let mut inputs = vec![describe("synthetic", bytes, Some(placed))];
    match real_path() {
        Some(path) => match std::fs::read(&path) {
            Ok(bytes) => inputs.push(describe("real", bytes, None)),
            Err(e) => println!(
                "note: real cloud skipped: cannot read `{}`: {e}",
                path.display()
            ),
        },
        None => println!(
            "note: real cloud skipped: set SECC_REAL_CLOUD or put {REAL_FILE} in \
             ../shared/data/real/"
        ),
    }
    for input in &inputs {
        print!("{}", input.about);
    }
    for input in &inputs {
        bench(&mut criterion, input);
    }
    criterion.final_summary();
    for input in &inputs {
        print!("{}", input.about);
    }
    print_medians(&inputs);
}
