//! Supports and up on single views: what a tilted depth camera sees of a table top (only the
//! faces towards it, the table hidden behind and under every object, noise along the rays), in
//! the camera's own frame. The touch graph must be the scene's at every tilt and noise level, on
//! a thin plane and on a slab, with the true up and with the up estimated from the cloud.

mod support;

use nalgebra::{Point3, Vector3};
use secc::cloud::{LabelNames, LabelledCloud};
use secc::scene::{CloudOptions, DepthCamera, Scene};
use secc::segment::{PlaneOptions, UpSource, estimate_up};
use support::relations;

/// A table (`TABLE` replaced by its box's half extents and its pose), two boxes touching side by
/// side, a cup, a box standing on a wider box, a ball (whose lowest visible points, seen from
/// above, are 1–3 cm over the visible table), and an apple on a 2 cm plate (the table, within
/// reach under the apple's visible base too, must not win).
const TABLE_TOP: &str = r#"{"name": "table top", "objects": [
  {"id": "table", "shape": {"box": TABLE}},
  {"id": "box_a", "shape": {"box": [0.04, 0.03, 0.05]}, "pose": {"position": [-0.10, 0.02, 0.05]}},
  {"id": "box_b", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [-0.03, 0.02, 0.03]}},
  {"id": "cup", "shape": {"cylinder": {"radius": 0.04, "half_height": 0.05}}, "pose": {"position": [0.22, 0.06, 0.05]}},
  {"id": "base", "shape": {"box": [0.06, 0.05, 0.02]}, "pose": {"position": [0.08, -0.14, 0.02]}},
  {"id": "block", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [0.08, -0.14, 0.07]}},
  {"id": "ball", "shape": {"sphere": 0.04}, "pose": {"position": [-0.22, -0.15, 0.04]}},
  {"id": "plate", "shape": {"cylinder": {"radius": 0.07, "half_height": 0.01}}, "pose": {"position": [-0.25, 0.12, 0.01]}},
  {"id": "apple", "shape": {"sphere": 0.035}, "pose": {"position": [-0.25, 0.12, 0.055]}}
]}"#;

/// A 1 mm sheet, and a 5 cm slab.
const TABLES: [(&str, &str); 2] = [
    (
        "thin plane",
        r#"[0.45, 0.45, 0.0005]}, "pose": {"position": [0, 0, -0.0005]"#,
    ),
    (
        "slab",
        r#"[0.45, 0.45, 0.025]}, "pose": {"position": [0, 0, -0.025]"#,
    ),
];

fn scene(table: &str) -> Scene {
    let json = TABLE_TOP.replace("TABLE}}", &format!("{table}}}}}"));
    Scene::from_json_str(&json, "table_top.json").unwrap_or_else(|e| panic!("{e}"))
}

/// The camera about 0.9 m from the objects, its axis `tilt` degrees below the horizontal (a
/// Kinect on a robot is tilted 30–50°), 20 cm above the line through the objects along that
/// axis so that at 0° it looks across the table from 24 cm above it.
fn camera(tilt: f64, noise: f64) -> DepthCamera {
    let target = Point3::new(0.0, -0.02, 0.04);
    let t = tilt.to_radians();
    let forward = Vector3::new(0.0, t.cos(), -t.sin());
    let eye = target - 0.9 * forward + Vector3::new(0.0, 0.0, 0.2);
    let mut camera = DepthCamera::looking_at(eye, eye + forward, Vector3::z());
    // Half a Kinect's resolution: 3.4 mm pixels on the table, still finer than the voxels.
    camera.size = (320, 240);
    camera.focal = 262.5;
    camera.noise = noise;
    camera.seed = 11;
    camera
}

fn names(scene: &Scene) -> LabelNames {
    let map = scene
        .indices()
        .map(|o| (o.0 + 1, scene.id(o).to_string()))
        .collect();
    LabelNames::new(map, "labels")
}

fn view(scene: &Scene, camera: &DepthCamera) -> LabelledCloud {
    scene.render_depth(camera).unwrap_or_else(|e| panic!("{e}"))
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize()
        .dot(&b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

#[test]
fn single_views_give_the_scenes_touch_graph_at_every_tilt_and_noise() {
    let mut failures = Vec::new();
    for (table_kind, table) in TABLES {
        let scene = scene(table);
        let expected = relations(&scene);
        for tilt in [0.0, 20.0, 40.0, 60.0] {
            for noise in [0.0, 0.001, 0.002, 0.003] {
                let camera = camera(tilt, noise);
                let cloud = view(&scene, &camera);
                // The scene's +z seen from the camera.
                let up = camera.pose.rotation.inverse() * Vector3::z();
                let options = CloudOptions {
                    up,
                    shapes: false,
                    ..CloudOptions::default()
                };
                let from_cloud = Scene::from_cloud(&cloud, &names(&scene), &options)
                    .unwrap_or_else(|e| panic!("{e}"));
                let got = relations(&from_cloud);
                if got != expected {
                    failures.push(format!(
                        "{table_kind}, tilt {tilt}°, noise {noise} m: got {got:?}"
                    ));
                }
            }
        }
        assert!(
            failures.is_empty(),
            "expected {expected:?}\n{}",
            failures.join("\n")
        );
    }
}

#[test]
fn up_is_estimated_from_the_table_towards_the_camera() {
    let scene = scene(TABLES[0].1);
    for tilt in [0.0, 30.0, 60.0] {
        let camera = camera(tilt, 0.003);
        let cloud = view(&scene, &camera);
        let truth = camera.pose.rotation.inverse() * Vector3::z();
        let estimate = estimate_up(&cloud, &PlaneOptions::default());
        assert!(matches!(estimate.source, UpSource::Plane(_)), "tilt {tilt}");
        let error = angle_deg(&estimate.up, &truth);
        assert!(error < 1.0, "tilt {tilt}°: up off by {error:.2}°");
        // And the graph from the estimate is the scene's.
        let options = CloudOptions {
            up: estimate.up.into_inner(),
            shapes: false,
            ..CloudOptions::default()
        };
        let from_cloud =
            Scene::from_cloud(&cloud, &names(&scene), &options).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(relations(&from_cloud), relations(&scene), "tilt {tilt}°");
    }
}

#[test]
fn boxes_on_a_noisy_thin_plane_rest_on_it() {
    // Every face of the boxes sampled, the table a plane of points 5 mm apart, 0.8 mm of
    // Gaussian noise: the boxes' lowest points fall below the plane's middle.
    let scene = scene(TABLES[0].1);
    let mut cloud = scene
        .sample_cloud(0.004, 5)
        .unwrap_or_else(|e| panic!("{e}"));
    let keep: Vec<bool> = cloud.labels.iter().map(|&l| l != 1).collect();
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut labels: Vec<u32> = Vec::new();
    for ((p, l), k) in cloud.points.iter().zip(&cloud.labels).zip(&keep) {
        if *k {
            points.push(*p);
            labels.push(*l);
        }
    }
    for i in 0..160 {
        for j in 0..160 {
            points.push(Point3::new(
                -0.4 + i as f64 * 0.005,
                -0.4 + j as f64 * 0.005,
                0.0,
            ));
            labels.push(1);
        }
    }
    cloud.points = points;
    cloud.labels = labels;
    secc::scene::add_noise(&mut cloud, 0.0008, 9);
    let from_cloud = Scene::from_cloud(&cloud, &names(&scene), &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(relations(&from_cloud), relations(&scene));
}

#[test]
fn a_table_seen_only_as_a_strip_beside_a_long_box_still_blocks_down() {
    // A 50 cm box seen from its long side by a camera tilted 30°: near the box the table is a
    // strip a few centimetres wide, which must still count as a surface.
    let json = r#"{"name": "long box", "objects": [
      {"id": "table", "shape": {"box": [0.45, 0.45, 0.0005]}, "pose": {"position": [0, 0, -0.0005]}},
      {"id": "box", "shape": {"box": [0.25, 0.075, 0.12]}, "pose": {"position": [0, 0, 0.12]}}
    ]}"#;
    let scene = Scene::from_json_str(json, "long_box.json").unwrap_or_else(|e| panic!("{e}"));
    let camera = camera(30.0, 0.002);
    let cloud = view(&scene, &camera);
    let up = camera.pose.rotation.inverse() * Vector3::z();
    let segments = cloud.segments();
    let reasoning = secc::geometry::reason(
        &segments[&2],
        &[segments[&1].as_slice()],
        &secc::geometry::ReasonerConfig::default(),
    )
    .expect("reasons");
    let table = &reasoning.neighbours[0];
    let surface = table.surface.as_ref().expect("the table is a surface");
    assert!(angle_deg(&surface.normal, &up) < 5.0);
    assert!(!reasoning.is_free(&-up));
    let best = reasoning.best_free(&up).expect("up is free");
    assert!(angle_deg(&best, &up) < 1.0);
}
