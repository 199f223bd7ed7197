//! Scenes from segmented clouds: the touch graph of the shipped example clouds equals their
//! scenes'; the example clouds are regenerated bit for bit from the shaped scenes; options and
//! bad clouds are errors.
//!
//! `SECC_UPDATE_CLOUDS=1 cargo test --test cloud_scene` rewrites `examples/clouds/`.

mod support;

use std::path::PathBuf;

use nalgebra::{Point3, Vector3};
use secc::cloud::{LabelNames, LabelledCloud, PcdData, read_path, write_pcd};
use secc::scene::{CloudOptions, Scene, SceneErrorKind, add_noise};
use support::relations;

/// One point per 6 mm × 6 mm of surface, 1 mm of noise: under 1 MB per file, and still more than
/// one point per 7.5 mm voxel.
const SPACING: f64 = 0.006;
const NOISE: f64 = 0.001;
const SEED: u64 = 2018;

/// The example clouds: (cloud stem, shaped scene it is sampled from, scene to compare with).
const EXAMPLES: [(&str, &str, &str); 3] = [
    ("scene2", "scene2_shapes", "scene2"),
    ("two_cubes", "two_cubes_shapes", "two_cubes_shapes"),
    ("boxed_in", "boxed_in_shapes", "boxed_in_shapes"),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene(name: &str) -> Scene {
    let path = root().join(format!("examples/scenes/{name}.json"));
    Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The label file of a shaped scene: label = object index + 1, name = id.
fn labels_json(scene: &Scene) -> String {
    let entries: Vec<String> = scene
        .indices()
        .map(|o| format!("  \"{}\": \"{}\"", o.0 + 1, scene.id(o)))
        .collect();
    format!("{{\n{}\n}}\n", entries.join(",\n"))
}

fn generate(shaped: &Scene) -> LabelledCloud {
    let mut cloud = shaped.sample_cloud(SPACING, SEED).expect("a valid spacing");
    add_noise(&mut cloud, NOISE, SEED);
    cloud
}

#[test]
fn example_clouds_are_regenerated_bit_for_bit() {
    let update = std::env::var_os("SECC_UPDATE_CLOUDS").is_some();
    for (stem, shaped, _) in EXAMPLES {
        let shaped = scene(shaped);
        let pcd = write_pcd(&generate(&shaped), PcdData::BinaryCompressed);
        let labels = labels_json(&shaped);
        let pcd_path = root().join(format!("examples/clouds/{stem}.pcd"));
        let labels_path = root().join(format!("examples/clouds/{stem}.labels.json"));
        if update {
            std::fs::create_dir_all(root().join("examples/clouds")).expect("mkdir");
            std::fs::write(&pcd_path, &pcd).expect("write the cloud");
            std::fs::write(&labels_path, &labels).expect("write the labels");
        }
        assert!(pcd.len() < 1 << 20, "{stem}.pcd is {} bytes", pcd.len());
        assert!(
            pcd == write_pcd(&generate(&shaped), PcdData::BinaryCompressed),
            "deterministic"
        );
        // Points are compared to a micrometre rather than bytewise: libm's sin and cos may differ
        // in the last bit between platforms.
        let shipped = read_path(&pcd_path, None).unwrap_or_else(|e| panic!("{e}"));
        let fresh =
            secc::cloud::read_pcd(&pcd, "fresh.pcd", None).unwrap_or_else(|e| panic!("{e}"));
        let stale = "is stale: SECC_UPDATE_CLOUDS=1 cargo test --test cloud_scene";
        assert_eq!(shipped.labels, fresh.labels, "{stem}.pcd {stale}");
        let far = shipped
            .points
            .iter()
            .zip(&fresh.points)
            .filter(|(a, b)| (*a - *b).norm() > 1e-6)
            .count();
        assert_eq!(far, 0, "{stem}.pcd {stale}");
        let shipped = std::fs::read_to_string(&labels_path).expect("the shipped labels");
        assert_eq!(shipped, labels, "{stem}.labels.json {stale}");
    }
}

/// An example cloud as a scene, its objects with or without their hulls.
fn example_cloud(stem: &str, shapes: bool) -> Scene {
    let path = root().join(format!("examples/clouds/{stem}.pcd"));
    let cloud = read_path(&path, None).unwrap_or_else(|e| panic!("{e}"));
    let names = LabelNames::from_path(&root().join(format!("examples/clouds/{stem}.labels.json")))
        .unwrap_or_else(|e| panic!("{e}"));
    let options = CloudOptions {
        name: stem.to_string(),
        shapes,
        ..CloudOptions::default()
    };
    Scene::from_cloud(&cloud, &names, &options).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn example_clouds_give_their_scenes_touch_graph() {
    for (stem, _, expected) in EXAMPLES {
        let from_cloud = example_cloud(stem, true);
        assert_eq!(
            relations(&from_cloud),
            relations(&scene(expected)),
            "{stem}"
        );
    }
}

fn names(json: &str) -> LabelNames {
    LabelNames::from_json_str(json, "labels.json").unwrap_or_else(|e| panic!("{e}"))
}

/// A cloud sampled from a shaped scene given as JSON, without noise.
fn sampled(json: &str) -> LabelledCloud {
    Scene::from_json_str(json, "s.json")
        .unwrap_or_else(|e| panic!("{e}"))
        .sample_cloud(0.004, 7)
        .expect("a valid spacing")
}

const TWO_BOXES: &str = r#"{"name": "s", "objects": [
    {"id": "table", "shape": {"box": [0.3, 0.3, 0.01]}, "pose": {"position": [0, 0, -0.01]}},
    {"id": "a", "shape": {"box": [0.04, 0.04, 0.04]}, "pose": {"position": [0, 0, 0.04]}},
    {"id": "b", "shape": {"box": [0.04, 0.04, 0.04]}, "pose": {"position": [GAP, 0, 0.04]}}]}"#;

fn two_boxes(gap: f64) -> Scene {
    let cloud = sampled(&TWO_BOXES.replace("GAP", &(0.08 + gap).to_string()));
    Scene::from_cloud(
        &cloud,
        &names(r#"{"1": "table", "2": "a", "3": "b"}"#),
        &CloudOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn contacts_reach_two_voxels_and_no_further() {
    let expected = |side: bool| {
        let mut r = vec![
            ("a".to_string(), "table".to_string(), "on"),
            ("b".to_string(), "table".to_string(), "on"),
        ];
        if side {
            r.insert(0, ("a".to_string(), "b".to_string(), "touches"));
        }
        r
    };
    assert_eq!(relations(&two_boxes(0.0)), expected(true));
    assert_eq!(relations(&two_boxes(0.01)), expected(true), "1 cm < 15 mm");
    assert_eq!(relations(&two_boxes(0.03)), expected(false), "3 cm");
}

#[test]
fn the_up_axis_decides_who_rests_on_whom() {
    // The same stack lying on its side: +y is up.
    let mut cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    for p in &mut cloud.points {
        *p = Point3::new(p.x, p.z, -p.y);
    }
    let names = names(r#"{"1": "table", "2": "a", "3": "b"}"#);
    let y_up = CloudOptions {
        up: Vector3::new(0.0, 2.0, 0.0),
        ..CloudOptions::default()
    };
    let scene = Scene::from_cloud(&cloud, &names, &y_up).unwrap_or_else(|e| panic!("{e}"));
    let on = |s: &Scene, id: &str| {
        s.support_of(s.index(id).expect("known"))
            .map(|t| s.id(t).to_string())
    };
    assert_eq!(on(&scene, "a").as_deref(), Some("table"));
    assert_eq!(on(&scene, "table"), None);
    let z_up = Scene::from_cloud(&cloud, &names, &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(on(&z_up, "a"), None, "sideways contacts are no supports");
    assert!(z_up.touching(
        z_up.index("a").expect("known"),
        z_up.index("table").expect("known")
    ));
}

#[test]
fn labels_become_ids_and_names() {
    let cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    let scene = Scene::from_cloud(
        &cloud,
        &names(r#"{"1": "the table", "2": "a"}"#),
        &CloudOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let ids: Vec<&str> = scene.indices().map(|o| scene.id(o)).collect();
    assert_eq!(ids, ["the_table", "a", "label_3"]);
    assert_eq!(scene.objects()[0].name.as_deref(), Some("the table"));
    assert_eq!(scene.objects()[1].name, None);
    // Every segment becomes the convex hull of its voxels, in the cloud's frame.
    assert!(scene.has_geometry());
}

#[test]
fn segments_become_convex_hulls_that_enclose_their_voxels() {
    let cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    let scene = Scene::from_cloud(&cloud, &names("{}"), &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    for o in scene.indices() {
        let (shape, pose) = scene.geometry(o).expect("every cloud object has a shape");
        assert!(
            matches!(shape, secc::scene::Shape::ConvexHull { .. }),
            "{shape:?}"
        );
        let parry = shape.to_parry();
        let pose32: nalgebra::Isometry3<f32> = pose.cast();
        // Every sampled point of the segment is inside its hull or within a voxel diagonal of it
        // (the hull spans voxel centroids, which a box's corners lie up to that far outside).
        for (p, &label) in cloud.points.iter().zip(&cloud.labels) {
            if label == o.0 + 1 {
                let d = parry.distance_to_point(&pose32, &p.cast::<f32>(), true);
                assert!(
                    d < 0.0075 * 3f32.sqrt(),
                    "{} is {d} m outside the hull of {}",
                    p,
                    scene.id(o)
                );
            }
        }
    }
}

#[test]
fn bad_clouds_and_options_are_errors() {
    let cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    let err = |cloud: &LabelledCloud, names_json: &str, options: &CloudOptions| {
        Scene::from_cloud(cloud, &names(names_json), options)
            .expect_err("an error")
            .one_line()
    };
    let default = CloudOptions::default();
    assert_eq!(
        err(&cloud, r#"{"4": "jar"}"#, &default),
        "cloud: segment 4 (`jar`) has no points"
    );
    let mut nan = cloud.clone();
    nan.points.push(Point3::new(f64::NAN, 0.0, 0.0));
    nan.labels.push(9);
    assert_eq!(
        err(&nan, "{}", &default),
        "cloud: segment 9 (`label_9`) has no points"
    );
    let mut ragged = cloud.clone();
    ragged.labels.pop();
    assert!(matches!(
        Scene::from_cloud(&ragged, &names("{}"), &default).map_err(|e| e.kind),
        Err(SceneErrorKind::RaggedCloud { .. })
    ));
    assert_eq!(
        err(&cloud, r#"{"1": "a b", "2": "a_b"}"#, &default),
        "labels.json:1:14: labels 1 and 2 both become object id `a_b`"
    );
    let with = |f: &dyn Fn(&mut CloudOptions)| {
        let mut o = CloudOptions::default();
        f(&mut o);
        err(&cloud, "{}", &o)
    };
    assert_eq!(
        with(&|o| o.voxel = 0.0),
        "cloud: cloud option `voxel` is `0`, expected a length > 0"
    );
    assert_eq!(
        with(&|o| o.contact_distance = f64::NAN),
        "cloud: cloud option `contact_distance` is `NaN`, expected a length > 0"
    );
    assert_eq!(
        with(&|o| o.up = Vector3::zeros()),
        "cloud: cloud option `up` is `[0, 0, 0]`, expected a direction [x, y, z] of length > 0"
    );
    assert_eq!(
        with(&|o| o.support_share = 0.0),
        "cloud: cloud option `support_share` is `0`, expected a share greater than 0 and at most 1"
    );
    // Ignored labels are not objects, even when named.
    let ignore = CloudOptions {
        ignore_labels: [1].into(),
        ..CloudOptions::default()
    };
    let scene = Scene::from_cloud(&cloud, &names(r#"{"1": "table"}"#), &ignore)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.len(), 2);
}

#[test]
fn sampling_is_deterministic_and_labels_objects_from_one() {
    let shaped = scene("scene2_shapes");
    let a = shaped.sample_cloud(0.01, 1).expect("valid");
    assert_eq!(a, shaped.sample_cloud(0.01, 1).expect("valid"));
    assert_ne!(
        a.points,
        shaped.sample_cloud(0.01, 2).expect("valid").points
    );
    let labels: std::collections::BTreeSet<u32> = a.labels.iter().copied().collect();
    assert_eq!(labels, (1..=7).collect());
    // Every point lies on its object's surface: within a micrometre of its shape.
    for (p, &label) in a.points.iter().zip(&a.labels) {
        let o = secc::scene::ObjectIndex(label - 1);
        let (shape, pose) = shaped.geometry(o).expect("shaped");
        let local = pose.inverse_transform_point(p).cast::<f32>();
        let projection = parry3d::query::PointQuery::project_local_point(
            shape.to_parry().as_ref(),
            &local,
            false,
        );
        assert!(
            (projection.point - local).norm() < 1e-5,
            "{p} off {}",
            shaped.id(o)
        );
    }
    let err = shaped.sample_cloud(0.0, 1).expect_err("no spacing");
    assert!(
        matches!(err.kind, SceneErrorKind::BadSpacing { .. }),
        "{err:?}"
    );
    assert_eq!(err.at, secc::loc::Loc::file(shaped.file()));
    assert!(shaped.sample_cloud(f64::NAN, 1).is_err());
    // Too many points: the error names the object with the most surface, before sampling any.
    let huge = Scene::from_json_str(
        r#"{"name": "huge", "objects": [
            {"id": "table", "shape": {"box": [2, 2, 0.025]}, "pose": {"position": [0, 0, -0.025]}},
            {"id": "cup", "on": "table", "shape": {"box": [400, 400, 400]},
             "pose": {"position": [0, 0, 400]}}]}"#,
        "huge.json",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    match huge.sample_cloud(0.005, 1).map_err(|e| (e.kind, e.at)) {
        Err((SceneErrorKind::TooManySamples { object, area, .. }, at)) => {
            assert_eq!(object, "cup");
            assert!((area - 6.0 * 800.0 * 800.0).abs() < 1e-6, "{area}");
            // At the object to check, where it is declared.
            assert_eq!(
                at,
                secc::loc::Loc::line_column("huge.json", 3, 13).with_path("objects[1]")
            );
        }
        other => panic!("expected TooManySamples, got {other:?}"),
    }
    assert!(
        huge.sample_cloud(10.0, 1).is_ok(),
        "a coarse spacing samples it"
    );
}

#[test]
fn up_directions_parse_like_a_command_line_gives_them() {
    let up = CloudOptions::parse_up;
    assert_eq!(up("z").expect("an axis"), Vector3::z());
    assert_eq!(up("+Y").expect("an axis"), Vector3::y());
    assert_eq!(up("-y").expect("an axis"), -Vector3::y());
    assert_eq!(
        up("0, -1, 0.5").expect("numbers"),
        Vector3::new(0.0, -1.0, 0.5)
    );
    assert_eq!(
        up("up").expect_err("not an axis").one_line(),
        "--up: cloud option `up` is `up`, expected an axis (`x`, `+y`, `-z`, ...) or three numbers `x,y,z`"
    );
    assert!(up("1,2").is_err() && up("").is_err());
}

#[test]
fn without_shapes_the_touch_graph_is_the_same() {
    let cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    let with = Scene::from_cloud(&cloud, &names("{}"), &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let without = CloudOptions {
        shapes: false,
        ..CloudOptions::default()
    };
    let graph_only =
        Scene::from_cloud(&cloud, &names("{}"), &without).unwrap_or_else(|e| panic!("{e}"));
    assert!(with.has_geometry());
    assert!(!graph_only.has_geometry());
    assert_eq!(with.to_dot(), graph_only.to_dot());
}

/// `scene` written as a scene file and read back: the same touch graph, and the same text when
/// written again.
fn assert_round_trip(scene: &Scene, what: &str) -> Scene {
    let json = scene.to_scene_json();
    let back = Scene::from_json_str(&json, &format!("{what}.json"))
        .unwrap_or_else(|e| panic!("{what} does not read back: {e}"));
    assert_eq!(relations(&back), relations(scene), "{what}");
    assert_eq!(back.to_dot(), scene.to_dot(), "{what}");
    assert_eq!(back.has_geometry(), scene.has_geometry(), "{what}");
    assert_eq!(back.up(), scene.up(), "{what}");
    // A cloud's hulls may lie closer than its voxels: then the file gets a smaller tolerance,
    // at which the hulls touch where the voxels did.
    if scene.has_geometry() {
        assert!(back.tolerance() <= scene.tolerance(), "{what}");
    } else {
        assert_eq!(back.tolerance(), scene.tolerance(), "{what}");
    }
    assert_eq!(
        back.to_scene_json(),
        json,
        "{what}: written twice, the same text"
    );
    back
}

#[test]
fn example_clouds_round_trip_through_scene_files() {
    for (stem, _, _) in EXAMPLES {
        let graph_only = example_cloud(stem, false);
        assert_round_trip(&graph_only, stem);
        // With their hulls the read-back scene checks every `on` and `touches` against the
        // shapes, at the cloud's contact distance.
        let hulls = example_cloud(stem, true);
        assert_round_trip(&hulls, &format!("{stem} with hulls"));
    }
}

#[test]
fn a_cloud_with_another_up_round_trips_with_its_up() {
    // The stack of `the_up_axis_decides_who_rests_on_whom`, lying on its side: +y is up.
    let mut cloud = sampled(&TWO_BOXES.replace("GAP", "0.3"));
    for p in &mut cloud.points {
        *p = Point3::new(p.x, p.z, -p.y);
    }
    let names = names(r#"{"1": "table", "2": "a", "3": "b"}"#);
    for shapes in [false, true] {
        let y_up = CloudOptions {
            up: Vector3::new(0.0, 2.0, 0.0),
            shapes,
            ..CloudOptions::default()
        };
        let scene = Scene::from_cloud(&cloud, &names, &y_up).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.up().into_inner(), Vector3::y());
        assert!(scene.to_scene_json().contains("\"up\": [0, 1, 0],"));
        let back = assert_round_trip(&scene, &format!("y up, shapes: {shapes}"));
        let a = back.index("a").expect("known");
        assert_eq!(back.support_of(a), back.index("table"));
    }
}

#[test]
fn the_two_cubes_cloud_as_a_scene_file() {
    insta::assert_snapshot!(
        "two_cubes_scene_json",
        example_cloud("two_cubes", false).to_scene_json()
    );
}

#[test]
fn a_hull_that_swallows_a_neighbour_is_a_clear_error_when_read_back() {
    // Two pillars with a cube between them, 3 cm from each: one segment (an arch), so its convex
    // hull holds the cube it never touches.
    let mut cloud = sampled(
        r#"{"name": "s", "objects": [
        {"id": "table", "shape": {"box": [0.3, 0.3, 0.01]}, "pose": {"position": [0, 0, -0.01]}},
        {"id": "left", "shape": {"box": [0.02, 0.04, 0.06]}, "pose": {"position": [-0.08, 0, 0.06]}},
        {"id": "cube", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [0, 0, 0.03]}},
        {"id": "right", "shape": {"box": [0.02, 0.04, 0.06]}, "pose": {"position": [0.08, 0, 0.06]}}]}"#,
    );
    for label in &mut cloud.labels {
        if *label == 4 {
            *label = 2;
        }
    }
    let names = names(r#"{"1": "table", "2": "arch", "3": "cube"}"#);
    let scene = Scene::from_cloud(&cloud, &names, &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let expected = [
        ("arch".to_string(), "table".to_string(), "on"),
        ("cube".to_string(), "table".to_string(), "on"),
    ];
    assert_eq!(relations(&scene), expected);
    let err = Scene::from_json_str(&scene.to_scene_json(), "arch.json")
        .expect_err("the arch's hull holds the cube");
    assert_eq!(err.at.path.as_deref(), Some("objects[2].pose"));
    let err = err.one_line();
    assert!(
        err.starts_with("arch.json:")
            && err.contains(": the shapes of `arch` and `cube` overlap by "),
        "{err}"
    );
    assert!(err.ends_with(" m"), "{err}");
    // Without hulls it reads back as it was.
    let graph_only = CloudOptions {
        shapes: false,
        ..CloudOptions::default()
    };
    let scene = Scene::from_cloud(&cloud, &names, &graph_only).unwrap_or_else(|e| panic!("{e}"));
    assert_round_trip(&scene, "arch without hulls");
}

/// The points of one label, as exact bit patterns (for set comparisons).
fn points_of(cloud: &LabelledCloud, label: u32) -> std::collections::BTreeSet<[u64; 3]> {
    cloud
        .points
        .iter()
        .zip(&cloud.labels)
        .filter(|&(_, &l)| l == label)
        .map(|(p, _)| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

#[test]
fn sampling_near_the_main_gives_the_full_samples_there() {
    // Every kind of shape, turned, on a 3 m table; the main is the mug (a tilted cylinder).
    let json = r#"{"name": "near", "objects": [
        {"id": "table", "shape": {"box": [1.5, 1.5, 0.02]}, "pose": {"position": [0, 0, -0.02]}},
        {"id": "mug", "shape": {"cylinder": {"radius": 0.04, "half_height": 0.05}},
         "pose": {"position": [0.3, 0.2, 0.07], "orientation": [0.985, 0.1, 0.1, 0.1]}},
        {"id": "ball", "shape": {"sphere": 0.05}, "pose": {"position": [0.42, 0.2, 0.05]}},
        {"id": "drum", "shape": {"cylinder": {"radius": 0.6, "half_height": 0.1}},
         "pose": {"position": [0.3, -0.5, 0.1]}},
        {"id": "wedge", "shape": {"hull": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]},
         "pose": {"position": [0.3, 0.3, 0.0], "orientation": [0.924, 0, 0, 0.383]}},
        {"id": "far", "shape": {"box": [0.05, 0.05, 0.05]}, "pose": {"position": [-1.2, -1.2, 0.05]}}
    ]}"#;
    let scene = Scene::from_json_str(json, "near.json").unwrap_or_else(|e| panic!("{e}"));
    let mug = scene.index("mug").expect("the mug");
    let margin = 0.2;
    let full = scene.sample_cloud(0.004, 3).expect("valid");
    let near = scene
        .sample_cloud_near(mug, margin, 0.004, 3)
        .expect("valid");
    let main_label = mug.0 + 1;
    assert_eq!(points_of(&near, main_label), points_of(&full, main_label));
    // The mug's box, from its points (inside its shape's box), grown by the margin.
    let (lo, hi) = full
        .points
        .iter()
        .zip(&full.labels)
        .filter(|&(_, &l)| l == main_label)
        .fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), (p, _)| (lo.inf(&p.coords), hi.sup(&p.coords)),
        );
    let inside = |p: &[u64; 3]| {
        (0..3).all(|k| {
            let x = f64::from_bits(p[k]);
            lo[k] - margin <= x && x <= hi[k] + margin
        })
    };
    for o in scene.indices().filter(|&o| o != mug) {
        let label = o.0 + 1;
        let (all, kept) = (points_of(&full, label), points_of(&near, label));
        assert!(
            kept.is_subset(&all),
            "{}: a point not in the full sample",
            scene.id(o)
        );
        let expected: Vec<_> = all.iter().filter(|p| inside(p)).collect();
        for p in &expected {
            assert!(
                kept.contains(*p),
                "{}: a point near the mug is missing",
                scene.id(o)
            );
        }
        // Only what lies within the margin of the mug's box (a little more: its shape's box).
        assert!(
            kept.len() < expected.len() + expected.len() / 2 + 50,
            "{}",
            scene.id(o)
        );
        if scene.id(o) == "far" {
            assert!(kept.is_empty());
        }
    }
    let table = points_of(&full, scene.index("table").unwrap().0 + 1).len();
    let table_near = points_of(&near, scene.index("table").unwrap().0 + 1).len();
    assert!(
        table_near * 20 < table,
        "{table_near} of the table's {table} points"
    );
}

/// A box: id, half sizes, centre (metres).
type Block = (&'static str, [f64; 3], [f64; 3]);

/// The relations of the scene of a cloud sampled from `blocks` (label i + 1 for block i), with
/// the labels in `merge` (label → the label it joins) made one segment.
fn relations_of_blocks(
    blocks: &[Block],
    merge: &[(u32, u32)],
) -> Vec<(String, String, &'static str)> {
    let objects: Vec<String> = blocks
        .iter()
        .map(|(id, h, c)| {
            format!(
                r#"{{"id": "{id}", "shape": {{"box": [{}, {}, {}]}}, "pose": {{"position": [{}, {}, {}]}}}}"#,
                h[0], h[1], h[2], c[0], c[1], c[2]
            )
        })
        .collect();
    let mut cloud = sampled(&format!(
        r#"{{"name": "s", "objects": [{}]}}"#,
        objects.join(", ")
    ));
    for l in &mut cloud.labels {
        if let Some(&(_, to)) = merge.iter().find(|(from, _)| from == l) {
            *l = to;
        }
    }
    let entries: Vec<String> = (1..=blocks.len() as u32)
        .filter(|l| !merge.iter().any(|(from, _)| from == l))
        .map(|l| format!(r#""{l}": "{}""#, blocks[l as usize - 1].0))
        .collect();
    let labels = names(&format!("{{{}}}", entries.join(", ")));
    let scene = Scene::from_cloud(&cloud, &labels, &CloudOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    relations(&scene)
}

/// A 1 cm table, its top at z = 0.
const TABLE: Block = ("table", [0.15, 0.15, 0.005], [0.0, 0.0, -0.005]);

fn on(relations: &[(String, String, &str)], upper: &str) -> Option<String> {
    relations
        .iter()
        .find(|(a, _, r)| a == upper && *r == "on")
        .map(|(_, b, _)| b.clone())
}

#[test]
fn flat_objects_side_by_side_both_stand_on_the_table() {
    // Two 7.5 mm tiles (one voxel) touching: each is under part of the other's base at its
    // level, but neither is under the other's centre.
    let tile = [0.015, 0.015, 0.00375];
    let r = relations_of_blocks(
        &[
            TABLE,
            ("a", tile, [0.0, 0.0, 0.00375]),
            ("b", tile, [0.03, 0.0, 0.00375]),
        ],
        &[],
    );
    assert_eq!(on(&r, "a").as_deref(), Some("table"), "{r:?}");
    assert_eq!(on(&r, "b").as_deref(), Some("table"), "{r:?}");
    assert!(r.contains(&("a".into(), "b".into(), "touches")), "{r:?}");
    // A taller box beside a flat one (1.5 cm, two voxels) stands on the table too.
    let r = relations_of_blocks(
        &[
            TABLE,
            ("box", [0.02, 0.02, 0.04], [0.0, 0.0, 0.04]),
            ("book", [0.02, 0.02, 0.0075], [0.04, 0.0, 0.0075]),
        ],
        &[],
    );
    assert_eq!(on(&r, "box").as_deref(), Some("table"), "{r:?}");
    assert_eq!(on(&r, "book").as_deref(), Some("table"), "{r:?}");
}

#[test]
fn a_cube_in_a_snug_bin_stands_on_the_bin() {
    // A 3 cm cube in a bin 6 mm wider, walls 8 cm tall: one segment (floor and walls), whose
    // centroid is above the cube's and whose walls rise beside every voxel of its base.
    let (inner, wall, h, floor) = (0.018, 0.005, 0.04, 0.005);
    let o = inner + wall;
    let r = relations_of_blocks(
        &[
            TABLE,
            ("bin", [o, o, floor], [0.0, 0.0, floor]),
            (
                "cube",
                [0.015, 0.015, 0.015],
                [0.0, 0.0, 2.0 * floor + 0.015],
            ),
            ("east", [wall, o, h], [o, 0.0, 2.0 * floor + h]),
            ("west", [wall, o, h], [-o, 0.0, 2.0 * floor + h]),
            ("north", [inner, wall, h], [0.0, o, 2.0 * floor + h]),
            ("south", [inner, wall, h], [0.0, -o, 2.0 * floor + h]),
        ],
        &[(4, 2), (5, 2), (6, 2), (7, 2)],
    );
    assert_eq!(on(&r, "cube").as_deref(), Some("bin"), "{r:?}");
    assert_eq!(on(&r, "bin").as_deref(), Some("table"), "{r:?}");
}

#[test]
fn a_board_across_two_bricks_stands_on_one_of_them() {
    // Neither brick is under the board's centre: it takes the one its base rests on most
    // (the wider), not the table 4 cm below, nor none.
    let r = relations_of_blocks(
        &[
            TABLE,
            ("left", [0.02, 0.02, 0.02], [-0.06, 0.0, 0.02]),
            ("right", [0.01, 0.02, 0.02], [0.06, 0.0, 0.02]),
            ("board", [0.08, 0.02, 0.005], [0.0, 0.0, 0.045]),
        ],
        &[],
    );
    assert_eq!(on(&r, "board").as_deref(), Some("left"), "{r:?}");
}

#[test]
fn two_tiles_at_one_height_with_nothing_under_them_are_two_roots() {
    // Their lowest voxels are at the same height: neither reaches lower, so neither holds the
    // other (a support must reach strictly lower, or the two would rest on each other).
    let tile = [0.015, 0.015, 0.00375];
    let r = relations_of_blocks(
        &[("a", tile, [0.0, 0.0, 0.1]), ("b", tile, [0.03, 0.0, 0.1])],
        &[],
    );
    assert_eq!(r, [("a".to_string(), "b".to_string(), "touches")]);
}
