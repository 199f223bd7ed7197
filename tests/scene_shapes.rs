//! Scenes with shapes: the touch graph derived from geometry equals the symbolic scenes', Table 2
//! comes out the same, every geometry error names its place, and the derivation rules hold on
//! the cases that matter (stacks, side by side, gaps, tilted objects).

mod support;

use std::path::Path;

use secc::afford::{Engine, Query, VerdictKind};
use secc::scene::{Scene, SceneErrorKind, Shape};
use support::{example_scene, relations, table2};

fn shaped(name: &str) -> Scene {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/scenes/{name}_shapes.json"));
    match Scene::from_path(&path) {
        Ok(scene) => scene,
        Err(e) => panic!("{e}"),
    }
}

/// Where and why a scene text (file name `s.json`) is rejected: `file:line:column path: message`,
/// the error's place (its line, column and JSON path) and its message.
fn error(json: &str) -> String {
    let err = Scene::from_json_str(json, "s.json").expect_err("an invalid scene");
    let path = err
        .at
        .path
        .as_deref()
        .expect("a scene-file error has a JSON path");
    assert_eq!(err.one_line(), format!("{}: {err}", err.at));
    format!("{} {path}: {err}", err.at)
}

fn scene(json: &str) -> Scene {
    match Scene::from_json_str(json, "s.json") {
        Ok(scene) => scene,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn shaped_scenes_give_their_symbolic_twins_touch_graph() {
    for name in ["scene1", "scene2", "scene3"] {
        let (symbolic, derived) = (example_scene(name), shaped(name));
        assert!(derived.has_geometry() && !symbolic.has_geometry());
        assert_eq!(relations(&derived), relations(&symbolic), "{name}");
        assert_eq!(derived.to_dot(), symbolic.to_dot(), "{name}");
    }
}

#[test]
fn shaped_scenes_reproduce_table2() {
    let ontology = secc::shipped();
    let engine = Engine::new(ontology).expect("the shipped ontology prepares");
    let (columns, rows) = table2();
    let mut wrong = Vec::new();
    for (c, column) in columns.iter().enumerate() {
        let scene = shaped(&column.scene);
        let query = Query::main(&column.main)
            .with_primary(&column.primary)
            .with_secondary(&column.secondary);
        let verdicts = engine
            .afford(&scene, &query)
            .expect("Table 2's queries are valid");
        for (action, expected) in &rows {
            let v = verdicts
                .iter()
                .find(|v| v.action().name == action.as_str())
                .expect("every Table 2 action is in the ontology");
            let want = match expected[c] {
                'Y' => VerdictKind::Permitted,
                '-' => VerdictKind::Denied,
                _ => VerdictKind::Unknown,
            };
            if v.kind() != want {
                wrong.push(format!("{action} in {}: {}", column.name, v.reason()));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A shaped object as JSON: `shape` is the shape's JSON, `at` its position.
fn obj(id: &str, shape: &str, at: [f64; 3]) -> String {
    format!(
        r#"{{"id": "{id}", "shape": {shape}, "pose": {{"position": [{}, {}, {}]}}}}"#,
        at[0], at[1], at[2]
    )
}

const TABLE: &str =
    r#"{"id": "table", "shape": {"box": [0.6, 0.4, 0.02]}, "pose": {"position": [0, 0, -0.02]}}"#;

fn with_table(objects: &[String]) -> String {
    let mut all = vec![TABLE.to_string()];
    all.extend_from_slice(objects);
    format!(r#"{{"name": "s", "objects": [{}]}}"#, all.join(", "))
}

/// The scene text with a `touches` field added at the end.
fn with_touches(json: &str, touches: &str) -> String {
    let body = json.strip_suffix('}').unwrap_or(json);
    format!(r#"{body}, "touches": {touches}}}"#)
}

fn support(scene: &Scene, id: &str) -> Option<String> {
    let o = scene.index(id).expect("a known id");
    scene.support_of(o).map(|s| scene.id(s).to_string())
}

fn touch(scene: &Scene, a: &str, b: &str) -> bool {
    scene.touching(
        scene.index(a).expect("known"),
        scene.index(b).expect("known"),
    )
}

const CUBE: &str = r#"{"box": [0.05, 0.05, 0.05]}"#;

#[test]
fn a_stack_rests_level_by_level() {
    let s = scene(&with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        obj("b", CUBE, [0.01, 0.0, 0.15]),
        obj("c", r#"{"sphere": 0.03}"#, [0.0, 0.0, 0.23]),
    ]));
    assert_eq!(support(&s, "table"), None);
    assert_eq!(support(&s, "a").as_deref(), Some("table"));
    assert_eq!(support(&s, "b").as_deref(), Some("a"));
    assert_eq!(support(&s, "c").as_deref(), Some("b"));
    assert!(!touch(&s, "c", "a") && !touch(&s, "b", "table"));
    assert_eq!(relations(&s).len(), 3, "supports only: {:?}", relations(&s));
}

#[test]
fn side_by_side_boxes_touch_and_both_rest_on_the_table() {
    let s = scene(&with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        obj("b", CUBE, [0.1, 0.0, 0.05]),
    ]));
    assert_eq!(support(&s, "a").as_deref(), Some("table"));
    assert_eq!(support(&s, "b").as_deref(), Some("table"));
    assert!(touch(&s, "a", "b"));
    // A short box beside a tall one: still a side contact, not a support.
    let s = scene(&with_table(&[
        obj("tall", r#"{"box": [0.05, 0.05, 0.2]}"#, [0.0, 0.0, 0.2]),
        obj("short", r#"{"box": [0.05, 0.05, 0.02]}"#, [0.1, 0.0, 0.02]),
    ]));
    assert_eq!(support(&s, "short").as_deref(), Some("table"));
    assert!(touch(&s, "tall", "short"));
}

#[test]
fn a_gap_larger_than_the_tolerance_is_no_contact() {
    let gap = |g: f64, tolerance: Option<f64>| {
        let json = with_table(&[
            obj("a", CUBE, [0.0, 0.0, 0.05]),
            obj("b", CUBE, [0.1 + g, 0.0, 0.05]),
        ]);
        let json = match tolerance {
            Some(t) => json.replacen('{', &format!(r#"{{"tolerance": {t}, "#), 1),
            None => json,
        };
        let s = scene(&json);
        assert_eq!(
            s.tolerance(),
            tolerance.unwrap_or(secc::scene::DEFAULT_TOLERANCE)
        );
        touch(&s, "a", "b")
    };
    assert!(!gap(0.01, None), "1 cm apart");
    assert!(gap(0.004, None), "4 mm apart, within the default 5 mm");
    assert!(!gap(0.004, Some(0.001)), "4 mm apart, tolerance 1 mm");
    // An object hovering 1 cm above the table rests on nothing.
    let s = scene(&with_table(&[obj("a", CUBE, [0.0, 0.0, 0.06])]));
    assert_eq!(support(&s, "a"), None);
}

#[test]
fn tilted_boxes_rest_on_what_is_under_them() {
    // Yawed 30° about z, and tipped 45° about x onto an edge (lowest point on the table).
    let (hy, hz) = (0.05_f64, 0.05_f64);
    let tip = std::f64::consts::FRAC_PI_4;
    let edge_z = hz * tip.cos() + hy * tip.sin();
    let yaw = 15f64.to_radians();
    let tilted = |id: &str, q: [f64; 4], z: f64, x: f64| {
        format!(
            r#"{{"id": "{id}", "shape": {CUBE}, "pose": {{"position": [{x}, 0, {z}], "orientation": [{}, {}, {}, {}]}}}}"#,
            q[0], q[1], q[2], q[3]
        )
    };
    let s = scene(&with_table(&[
        tilted("yawed", [yaw.cos(), 0.0, 0.0, yaw.sin()], 0.05, -0.3),
        tilted(
            "tipped",
            [(tip / 2.0).cos(), (tip / 2.0).sin(), 0.0, 0.0],
            edge_z,
            0.3,
        ),
        // A ball resting in the groove between the tipped box and nothing else: on its top edge.
        obj(
            "ball",
            r#"{"sphere": 0.02}"#,
            [0.3, 0.0, 2.0 * edge_z + 0.02],
        ),
    ]));
    assert_eq!(support(&s, "yawed").as_deref(), Some("table"));
    assert_eq!(support(&s, "tipped").as_deref(), Some("table"));
    assert_eq!(support(&s, "ball").as_deref(), Some("tipped"));
    let tipped = s
        .geometry(s.index("tipped").expect("known"))
        .expect("shaped");
    assert!(matches!(tipped.0, Shape::Box { .. }));
}

#[test]
fn supports_follow_the_scenes_up() {
    // A stack and a box beside it, built along +y: with `"up": [0, 1, 0]` they rest on the table
    // and on each other; with the default +z every contact is sideways.
    let objects = [
        r#"{"id": "table", "shape": {"box": [0.6, 0.02, 0.4]}, "pose": {"position": [0, -0.02, 0]}}"#
            .to_string(),
        obj("a", CUBE, [0.0, 0.05, 0.0]),
        obj("b", CUBE, [0.01, 0.15, 0.0]),
        obj("c", CUBE, [0.1, 0.05, 0.0]),
    ]
    .join(", ");
    let y_up = scene(&format!(
        r#"{{"name": "s", "up": [0, 2, 0], "objects": [{objects}]}}"#
    ));
    assert_eq!(support(&y_up, "a").as_deref(), Some("table"));
    assert_eq!(support(&y_up, "b").as_deref(), Some("a"));
    assert_eq!(support(&y_up, "c").as_deref(), Some("table"));
    assert!(touch(&y_up, "a", "c") && touch(&y_up, "b", "c"));
    let z_up = scene(&format!(r#"{{"name": "s", "objects": [{objects}]}}"#));
    assert!(z_up.indices().all(|o| z_up.support_of(o).is_none()));
    assert!(touch(&z_up, "a", "table") && touch(&z_up, "a", "b"));
    // A given `on` is checked against the same up.
    let given = format!(
        r#"{{"name": "s", "objects": [{}]}}"#,
        objects.replacen(r#"{"id": "a","#, r#"{"id": "a", "on": "table","#, 1)
    );
    assert!(
        error(&given).contains("`a` is `on` `table`, but their contact is 90° from up"),
        "{}",
        error(&given)
    );
}

#[test]
fn an_object_on_two_supports_takes_the_one_under_most_of_it() {
    // A board bridging two pedestals, three quarters of it over the right one.
    let pedestal = r#"{"cylinder": {"radius": 0.05, "half_height": 0.1}}"#;
    let s = scene(&with_table(&[
        obj("left", pedestal, [-0.2, 0.0, 0.1]),
        obj("right", pedestal, [0.0, 0.0, 0.1]),
        obj("board", r#"{"box": [0.2, 0.05, 0.01]}"#, [-0.05, 0.0, 0.21]),
    ]));
    assert_eq!(support(&s, "board").as_deref(), Some("right"));
    assert!(touch(&s, "board", "left"), "the other support is a contact");
}

#[test]
fn given_on_and_touches_that_agree_with_the_shapes_are_kept() {
    let json = r#"{"name": "s", "objects": [
        {"id": "table", "shape": {"box": [0.6, 0.4, 0.02]}, "pose": {"position": [0, 0, -0.02]}},
        {"id": "a", "on": "table", "shape": {"box": [0.05, 0.05, 0.05]}, "pose": {"position": [0, 0, 0.05]}},
        {"id": "b", "shape": {"box": [0.05, 0.05, 0.05]}, "pose": {"position": [0.1, 0, 0.05]}}],
        "touches": [["b", "a"]]}"#;
    let s = scene(json);
    assert_eq!(support(&s, "a").as_deref(), Some("table"));
    assert_eq!(support(&s, "b").as_deref(), Some("table"));
    assert!(touch(&s, "a", "b"));
}

#[test]
fn a_unit_quaternion_is_normalised_and_orientation_defaults_to_identity() {
    let s = scene(
        r#"{"name": "s", "objects": [{"id": "a", "shape": {"sphere": 1}, "pose": {"position": [1, 2, 3], "orientation": [1.0005, 0, 0, 0]}},
        {"id": "b", "shape": {"hull": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "pose": {"position": [5, 0, 0]}}]}"#,
    );
    let (_, pose) = s.geometry(s.index("a").expect("known")).expect("shaped");
    assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-12);
    assert_eq!(
        pose.translation.vector,
        nalgebra::Vector3::new(1.0, 2.0, 3.0)
    );
    let (shape, pose) = s.geometry(s.index("b").expect("known")).expect("shaped");
    assert_eq!(pose.rotation, nalgebra::UnitQuaternion::identity());
    assert!(matches!(shape, Shape::ConvexHull { points } if points.len() == 4));
}

#[test]
fn to_parry_stands_cylinders_on_z() {
    let cylinder = Shape::Cylinder {
        radius: 0.1,
        half_height: 0.3,
    };
    let aabb = cylinder.to_parry().compute_local_aabb();
    assert!(
        (aabb.maxs.z - 0.3).abs() < 1e-6 && (aabb.maxs.y - 0.1).abs() < 1e-6,
        "{aabb:?}"
    );
    assert_eq!(
        cylinder.local_aabb().maxs,
        nalgebra::Point3::new(0.1, 0.1, 0.3)
    );
    let cuboid = Shape::Box {
        half_extents: nalgebra::Vector3::new(1.0, 2.0, 3.0),
    };
    assert_eq!(cuboid.to_parry().compute_local_aabb(), cuboid.local_aabb());
}

/// One object with the given shape and pose JSON, in a file of its own.
fn one(shape: &str, pose: &str) -> String {
    format!(r#"{{"name": "s", "objects": [{{"id": "a", "shape": {shape}, "pose": {pose}}}]}}"#)
}

const AT_ORIGIN: &str = r#"{"position": [0, 0, 0]}"#;

#[test]
fn bad_numbers_and_sizes_name_their_place() {
    assert_eq!(
        error(&one(r#"{"sphere": -0.1}"#, AT_ORIGIN)),
        "s.json:1:59 objects[0].shape.sphere: bad number `-0.1`: expected a length in metres from 1e-6 to 1000"
    );
    assert_eq!(
        error(&one(r#"{"box": [0.1, 0, 0.1]}"#, AT_ORIGIN)),
        "s.json:1:62 objects[0].shape.box[1]: bad number `0`: expected a length in metres from 1e-6 to 1000"
    );
    assert_eq!(
        error(&one(r#"{"cylinder": {"radius": 0.1}}"#, AT_ORIGIN)),
        "s.json:1:61 objects[0].shape.cylinder: missing field `half_height`"
    );
    assert_eq!(
        error(&one(r#"{"sphere": 1e400}"#, AT_ORIGIN)),
        "s.json:1:59 objects[0].shape.sphere: bad number `1e400`: expected a finite number"
    );
    assert_eq!(
        error(&one(r#"{"sphere": "1"}"#, AT_ORIGIN)),
        "s.json:1:59 objects[0].shape.sphere: expected a number, found a string"
    );
    assert_eq!(
        error(&one(r#"{"sphere": 1}"#, r#"{"position": [0, 0]}"#)),
        "s.json:1:84 objects[0].pose.position: expected 3 numbers [x, y, z], found 2 values"
    );
    assert_eq!(
        error(r#"{"name": "s", "tolerance": 0, "objects": []}"#),
        "s.json:1:28 tolerance: bad number `0`: expected a length in metres from 1e-6 to 1000"
    );
}

#[test]
fn shape_kinds_quaternions_and_hulls_are_checked() {
    assert_eq!(
        error(&one(r#"{}"#, AT_ORIGIN)),
        "s.json:1:48 objects[0].shape: a shape names 0 kinds, expected 1"
    );
    assert_eq!(
        error(&one(r#"{"sphere": 1, "box": [1, 1, 1]}"#, AT_ORIGIN)),
        "s.json:1:48 objects[0].shape: a shape names 2 kinds, expected 1"
    );
    assert_eq!(
        error(&one(
            r#"{"sphere": 1}"#,
            r#"{"position": [0, 0, 0], "orientation": [1, 1, 0, 0]}"#
        )),
        "s.json:1:110 objects[0].pose.orientation: orientation has norm 1.4142, expected a unit quaternion [w, x, y, z]"
    );
    assert_eq!(
        error(&one(
            r#"{"hull": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}"#,
            AT_ORIGIN
        )),
        "s.json:1:57 objects[0].shape.hull: degenerate hull: 3 points, a hull needs at least 4"
    );
    assert_eq!(
        error(&one(
            r#"{"hull": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]}"#,
            AT_ORIGIN
        )),
        "s.json:1:57 objects[0].shape.hull: degenerate hull: all points lie in one plane"
    );
    assert_eq!(
        error(&one(
            r#"{"hull": [[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]]}"#,
            AT_ORIGIN
        )),
        "s.json:1:57 objects[0].shape.hull: degenerate hull: all points lie on one line"
    );
}

#[test]
fn geometry_is_given_for_every_object_or_none() {
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "shape": {"sphere": 1}}]}"#),
        "s.json:1:27 objects[0]: missing `pose`: `a` has a `shape`"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "pose": {"position": [0, 0, 0]}}]}"#),
        "s.json:1:27 objects[0]: missing `shape`: `a` has a `pose`"
    );
    assert_eq!(
        error(&with_table(&[r#"{"id": "cup"}"#.to_string()])),
        "s.json:1:117 objects[1]: missing `shape`: `table` has geometry, and a scene gives it for every object or none"
    );
}

#[test]
fn contradictions_between_the_file_and_the_shapes_are_errors() {
    let apart = r#"{"name": "s", "objects": [
{"id": "green_plate", "shape": {"cylinder": {"radius": 0.125, "half_height": 0.01}}, "pose": {"position": [0, 0, 0.01]}},
{"id": "apple", "on": "green_plate", "shape": {"sphere": 0.04}, "pose": {"position": [0.3, 0, 0.06]}}]}"#;
    assert_eq!(
        error(apart),
        "s.json:3:23 objects[1].on: `apple` is `on` `green_plate`, but their shapes are 0.140 m apart"
    );
    let beside = with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        r#"{"id": "b", "on": "a", "shape": {"box": [0.05, 0.05, 0.05]}, "pose": {"position": [0.1, 0, 0.05]}}"#.to_string(),
    ]);
    let message = error(&beside);
    assert!(
        message.contains(" objects[2].on: `b` is `on` `a`, but their contact is 90° from up (a support's is within 30°)"),
        "{message}"
    );
    let pair_apart = with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        obj("b", CUBE, [0.3, 0.0, 0.05]),
    ]);
    let pair_apart = with_touches(&pair_apart, r#"[["a", "b"]]"#);
    assert!(
        error(&pair_apart).ends_with(
            " touches[0]: `touches` pairs `a` and `b`, but their shapes are 0.200 m apart"
        ),
        "{}",
        error(&pair_apart)
    );
    let unlisted = with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        obj("b", CUBE, [0.1, 0.0, 0.05]),
        obj("c", CUBE, [-0.1, 0.0, 0.05]),
    ]);
    let unlisted = with_touches(&unlisted, r#"[["a", "b"]]"#);
    assert!(
        error(&unlisted).ends_with(
            " touches: the shapes of `a` and `c` touch (0.000 m apart), but `touches` does not list them"
        ),
        "{}",
        error(&unlisted)
    );
}

#[test]
fn interpenetrating_shapes_are_an_error() {
    let json = with_table(&[
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        obj("b", CUBE, [0.05, 0.0, 0.05]),
    ]);
    let err = Scene::from_json_str(&json, "s.json").expect_err("overlap");
    assert!(
        matches!(err.kind, SceneErrorKind::ShapesOverlap { .. }),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains("the shapes of `a` and `b` overlap by 0.050 m"),
        "{err}"
    );
    assert_eq!(err.at.path.as_deref(), Some("objects[2].pose"));
}

#[test]
fn sizes_and_coordinates_stay_within_a_kilometre() {
    assert_eq!(
        error(&one(r#"{"sphere": 1e5}"#, AT_ORIGIN)),
        "s.json:1:59 objects[0].shape.sphere: bad number `1e5`: expected a length in metres from 1e-6 to 1000"
    );
    assert_eq!(
        error(&one(r#"{"sphere": 1}"#, r#"{"position": [0, -2000, 0]}"#)),
        "s.json:1:88 objects[0].pose.position[1]: bad number `-2000`: expected a coordinate in metres from -1000 to 1000"
    );
}

#[test]
fn sampling_refuses_absurd_point_counts() {
    let s = scene(&one(r#"{"box": [100, 100, 1]}"#, AT_ORIGIN));
    let err = s.sample_cloud(1e-4, 1).expect_err("too many points");
    assert_eq!(
        err.at,
        secc::loc::Loc::line_column("s.json", 1, 27).with_path("objects[0]")
    );
    assert!(
        err.to_string().starts_with(
            "sampling the shapes at 0.0001 m would give about 8.2e12 points, more than 5e7; `a` alone has 81600.0 m²"
        ),
        "{err}"
    );
}

/// Seeded edits of a shaped scene (numbers replaced by extreme ones, bytes dropped, the text cut
/// short) are accepted or rejected, never a panic or a hang; accepted ones sample.
#[test]
fn mutated_shaped_scenes_never_panic() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/scene3_shapes.json"),
    )
    .expect("the example");
    let numbers: Vec<(usize, usize)> = {
        let bytes = text.as_bytes();
        let mut out = Vec::new();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i].is_ascii_digit() || bytes[i] == b'-' {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_digit() || b"-.eE+".contains(&bytes[i]))
                {
                    i += 1;
                }
                out.push((start, i));
            }
            i += 1;
        }
        out
    };
    let extremes = [
        "0", "-0", "1e-300", "1e-7", "1000", "-1000", "0.5", "-0.5", "1e308", "3",
    ];
    let mut state = 0x5EC_u64;
    let mut next = |n: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as usize % n
    };
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..400 {
        let mut mutated = text.clone();
        for _ in 0..1 + next(3) {
            let (start, end) = numbers[next(numbers.len())];
            if end <= mutated.len() {
                mutated.replace_range(start..end, extremes[next(extremes.len())]);
            }
        }
        match next(4) {
            0 => mutated.truncate(next(mutated.len())),
            1 => {
                let at = next(mutated.len());
                if mutated.is_char_boundary(at) && mutated.is_char_boundary(at + 1) {
                    mutated.remove(at);
                }
            }
            _ => {}
        }
        match Scene::from_json_str(&mutated, "m.json") {
            Ok(s) => {
                accepted += 1;
                let _ = s.sample_cloud(0.05, 1);
            }
            Err(_) => rejected += 1,
        }
    }
    assert!(
        accepted > 0 && rejected > 0,
        "{accepted} accepted, {rejected} rejected"
    );
}

#[test]
fn supports_do_not_depend_on_the_order_of_the_objects() {
    // The stack of `a_stack_rests_level_by_level`, top first and the table last: the contact
    // normals are flipped for pairs given upper-first, and the same supports result.
    let objects = [
        obj("c", r#"{"sphere": 0.03}"#, [0.0, 0.0, 0.23]),
        obj("b", CUBE, [0.01, 0.0, 0.15]),
        obj("a", CUBE, [0.0, 0.0, 0.05]),
        TABLE.to_string(),
    ];
    let s = scene(&format!(
        r#"{{"name": "s", "objects": [{}]}}"#,
        objects.join(", ")
    ));
    assert_eq!(support(&s, "table"), None);
    assert_eq!(support(&s, "a").as_deref(), Some("table"));
    assert_eq!(support(&s, "b").as_deref(), Some("a"));
    assert_eq!(support(&s, "c").as_deref(), Some("b"));
}

#[test]
fn an_object_reaching_below_the_middle_of_what_it_touches_is_not_on_it() {
    // A 1 m ball touching the top edge of a 10 cm cube, its contact 25° from up: its lowest
    // point is 6 mm over the table, below the cube's middle, so the cube is no support.
    let tilt = 25f64.to_radians();
    let ball = obj(
        "ball",
        r#"{"sphere": 1.0}"#,
        [0.05 + tilt.sin(), 0.0, 0.1 + tilt.cos()],
    );
    let cube = obj("cube", CUBE, [0.0, 0.0, 0.05]);
    let s = scene(&with_table(&[cube.clone(), ball.clone()]));
    assert!(touch(&s, "ball", "cube"));
    assert_eq!(support(&s, "ball"), None);
    assert_eq!(support(&s, "cube").as_deref(), Some("table"));
    let said = ball.replace(r#""id": "ball","#, r#""id": "ball", "on": "cube","#);
    let message = error(&with_table(&[cube, said]));
    assert!(
        message.contains("`ball` is `on` `cube`, but its lowest point (0.006 m) is below the middle of the support (0.050 m)"),
        "{message}"
    );
}
