//! Scene files: the format, the touch graph queries, DOT, writing scenes back as scene files,
//! and every error with its place.

mod support;

use std::path::Path;

use nalgebra::Vector3;
use secc::scene::{Contact, ObjectIndex, Scene, SceneErrorKind, generate};
use support::relations;

fn example(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/scenes/{name}.json"));
    Scene::from_path(&path).expect("the example scenes are valid")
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

fn ids<'a>(scene: &'a Scene, objects: &[ObjectIndex]) -> Vec<&'a str> {
    objects.iter().map(|&o| scene.id(o)).collect()
}

#[test]
fn the_minimal_form_is_accepted_as_is() {
    let json = r#"{"name": "scene2",
   "objects": [{"id": "table"}, {"id": "green_plate", "on": "table"},
               {"id": "apple", "on": "green_plate"}, {"id": "yellow_pedestal", "on": "green_plate"},
               {"id": "jar", "on": "yellow_pedestal"}],
   "touches": [["apple", "yellow_pedestal"]]}"#;
    let scene = Scene::from_json_str(json, "scene2.json").expect("the minimal form is valid");
    assert_eq!(scene.name(), "scene2");
    assert_eq!(scene.len(), 5);
    let id = |s: &str| scene.index(s).expect("declared");
    assert_eq!(scene.support_of(id("jar")), Some(id("yellow_pedestal")));
    assert_eq!(scene.support_of(id("table")), None);
    assert!(scene.touching(id("apple"), id("yellow_pedestal")));
    assert!(
        scene.touching(id("yellow_pedestal"), id("apple")),
        "contacts are symmetric"
    );
    assert!(
        scene.touching(id("jar"), id("yellow_pedestal")),
        "on implies touching"
    );
    assert!(!scene.touching(id("jar"), id("apple")));
    assert_eq!(
        ids(&scene, scene.neighbours(id("yellow_pedestal"))),
        ["green_plate", "apple", "jar"]
    );
    assert_eq!(
        ids(&scene, scene.resting_on(id("green_plate"))),
        ["apple", "yellow_pedestal"]
    );
    assert_eq!(scene.index("nothing"), None);
    assert_eq!(
        scene.object(id("apple")).has("liquid"),
        None,
        "no attributes list: unknown"
    );
}

#[test]
fn attributes_and_names_are_read() {
    let scene = Scene::from_json_str(
        r#"{"name": "k", "objects": [{"id": "cup", "name": "blue cup", "attributes": ["container"]}]}"#,
        "k.json",
    )
    .expect("valid");
    let cup = scene.object(ObjectIndex(0));
    assert_eq!(cup.name.as_deref(), Some("blue cup"));
    assert_eq!(cup.has("container"), Some(true));
    assert_eq!(
        cup.has("liquid"),
        Some(false),
        "a list is complete: absent means known false"
    );
}

#[test]
fn the_petgraph_graph_points_supports_at_the_support() {
    let scene = example("scene2");
    let graph = scene.graph().petgraph();
    assert_eq!(graph.node_count(), scene.len());
    let jar = scene.index("jar").expect("jar");
    let pedestal = scene.index("yellow_pedestal").expect("pedestal");
    let edge = graph
        .find_edge(jar.0.into(), pedestal.0.into())
        .expect("jar -> pedestal");
    assert_eq!(graph[edge], Contact::Support);
    assert_eq!(
        graph.edge_count(),
        6 + 1,
        "six supports and one side contact"
    );
}

#[test]
fn the_example_scenes_use_table_2_ids() {
    let [s1, s2, s3] = ["scene1", "scene2", "scene3"].map(example);
    for id in ["cup", "box", "red_pedestal", "apple", "table"] {
        assert!(s1.index(id).is_some(), "scene1 {id}");
    }
    for id in [
        "apple",
        "yellow_pedestal",
        "green_plate",
        "blue_plate",
        "jar",
        "cutting_board",
    ] {
        assert!(s2.index(id).is_some(), "scene2 {id}");
    }
    for id in [
        "orange",
        "board",
        "cup",
        "apple",
        "spoon_holder",
        "orange_spoon",
        "knife",
        "knife_holder",
        "red_pedestal",
    ] {
        assert!(s3.index(id).is_some(), "scene3 {id}");
    }
    let touch =
        |s: &Scene, a: &str, b: &str| s.touching(s.index(a).expect("a"), s.index(b).expect("b"));
    assert!(touch(&s1, "cup", "box") && touch(&s1, "apple", "red_pedestal"));
    assert!(!touch(&s2, "jar", "apple") && !touch(&s2, "jar", "green_plate"));
    assert!(
        touch(&s3, "apple", "cup")
            && touch(&s3, "orange", "board")
            && !touch(&s3, "orange", "table")
    );
}

#[test]
fn dot_of_the_example_scenes() {
    for name in ["scene1", "scene2", "scene3"] {
        insta::assert_snapshot!(format!("dot_{name}"), example(name).to_dot());
    }
}

#[test]
fn dot_quotes_names_and_shows_attributes() {
    let scene = Scene::from_json_str(
        r#"{"name": "q\"uote", "objects": [{"id": "a", "name": "say \"hi\"\\", "attributes": ["x", "y"]}, {"id": "b", "attributes": []}]}"#,
        "q.json",
    )
    .expect("valid");
    assert_eq!(
        scene.to_dot(),
        "graph \"q\\\"uote\" {\n  // supports are arrows from an object to what it rests on\n  node [shape=box];\n  \
         \"a\" [label=\"say \\\"hi\\\"\\\\\\n[x, y]\"];\n  \"b\" [label=\"b\\n[]\"];\n}\n"
    );
}

#[test]
fn invalid_json_names_line_column_and_path() {
    assert_eq!(
        error("{\"name\": \"s\",\n \"objects\": [{\"id\": \"a\", \"on\": }]}"),
        "s.json:2:32 objects[0].on: invalid JSON: unexpected close brace"
    );
    assert_eq!(
        error("{\"name\": \"s\", \"objects\": [{\"id\": \"a\"},]}"),
        "s.json:1:38 objects[0]: invalid JSON: trailing commas are not allowed"
    );
    assert_eq!(
        error("// scene\n{\"name\": \"s\", \"objects\": []}"),
        "s.json:1:1 $: invalid JSON: comments are not allowed"
    );
    assert_eq!(
        error(""),
        "s.json:1:1 $: invalid JSON: the file holds no JSON value"
    );
    assert_eq!(
        error("{\"name\": \"s\", \"objects\": [{\"id\": \"a\\q\"}]}"),
        "s.json:1:36 objects[0].id: invalid JSON: invalid escape"
    );
    assert_eq!(
        error("{\"name\": \"a\nb\", \"objects\": []}"),
        "s.json:1:12 name: invalid JSON: control character in a string; write it as an escape (`\\n`, `\\t`)"
    );
    assert_eq!(
        error("{\"name\": \"a\", \"objects\": []} {}"),
        "s.json:1:30 $: invalid JSON: text cannot contain more than one JSON value"
    );
    let deep = format!(
        "{{\"name\": \"s\", \"objects\": {}{}}}",
        "[".repeat(600),
        "]".repeat(600)
    );
    let message = error(&deep);
    assert!(message.starts_with("s.json:1:"), "{message}");
    assert!(
        message.contains("maximum nesting depth exceeded"),
        "{message}"
    );
}

#[test]
fn wrong_types_missing_and_unknown_fields() {
    assert_eq!(
        error("[]"),
        "s.json:1:1 $: expected an object, found an array"
    );
    assert_eq!(
        error(r#"{"name": 2, "objects": []}"#),
        "s.json:1:10 name: expected a string, found a number"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "on": null}]}"#),
        "s.json:1:45 objects[0].on: expected a string, found null"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": {}}"#),
        "s.json:1:26 objects: expected an array of objects, found an object"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "attributes": "liquid"}]}"#),
        "s.json:1:53 objects[0].attributes: expected an array of attribute names, found a string"
    );
    assert_eq!(
        error(r#"{"name": "s"}"#),
        "s.json:1:1 $: missing field `objects`"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"on": "b"}]}"#),
        "s.json:1:27 objects[0]: missing field `id`"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "oon": "b"}]}"#),
        "s.json:1:39 objects[0].oon: unknown field `oon`"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [], "name": "t"}"#),
        "s.json:1:30 name: duplicate field `name`"
    );
}

#[test]
fn unknown_fields_get_help() {
    let help = |json: &str| match Scene::from_json_str(json, "s.json") {
        Err(e) => match e.kind {
            SceneErrorKind::UnknownField { help, .. } => help,
            other => panic!("expected an unknown field, got {other:?}"),
        },
        other => panic!("expected an unknown field, got {other:?}"),
    };
    assert_eq!(
        help(r#"{"name": "s", "objects": [{"id": "a", "oon": "b"}]}"#),
        "did you mean `on`? the fields here are `id`, `name`, `on`, `attributes`, `shape`, `pose`"
    );
    assert_eq!(
        help(r#"{"name": "s", "upp": [0, 0, 1], "objects": []}"#),
        "did you mean `up`? the fields here are `name`, `objects`, `touches`, `tolerance`, `up`, `tools`"
    );
    assert_eq!(
        help(r#"{"name": "s", "objects": [{"id": "a", "shape": {"spere": 0.1}}]}"#),
        "did you mean `sphere`? the fields here are `box`, `sphere`, `cylinder`, `hull`"
    );
}

#[test]
fn id_errors() {
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "red cup"}]}"#),
        "s.json:1:34 objects[0].id: invalid object id `red cup`"
    );
    assert_eq!(
        error("{\"name\": \"s\", \"objects\": [{\"id\": \"a\"},\n {\"id\": \"a\"}]}"),
        "s.json:2:9 objects[1].id: duplicate object id `a` (first declared at 1:27)"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "table"}, {"id": "a", "on": "tabel"}]}"#),
        "s.json:1:62 objects[1].on: unknown object `tabel`"
    );
    match Scene::from_json_str(
        r#"{"name": "s", "objects": [{"id": "table"}, {"id": "a", "on": "tabel"}]}"#,
        "s.json",
    ) {
        Err(e) => match e.kind {
            SceneErrorKind::UnknownId { help, .. } => assert_eq!(help, "did you mean `table`?"),
            other => panic!("expected an unknown id, got {other:?}"),
        },
        other => panic!("expected an unknown id, got {other:?}"),
    }
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a"}], "touches": [["a", "zzz"]]}"#),
        "s.json:1:59 touches[0][1]: unknown object `zzz`"
    );
}

#[test]
fn support_errors() {
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "on": "a"}]}"#),
        "s.json:1:45 objects[0].on: object `a` rests on itself"
    );
    assert_eq!(
        error(
            r#"{"name": "s", "objects": [{"id": "t"}, {"id": "a", "on": "c"}, {"id": "b", "on": "a"}, {"id": "c", "on": "b"}]}"#
        ),
        "s.json:1:58 objects[1].on: support cycle `a` -> `c` -> `b` -> `a`"
    );
}

#[test]
fn contact_errors() {
    let objects = r#""objects": [{"id": "t"}, {"id": "a", "on": "t"}, {"id": "b", "on": "t"}]"#;
    let with = |touches: &str| {
        error(&format!(
            "{{\"name\": \"s\", {objects}, \"touches\": {touches}}}"
        ))
    };
    assert_eq!(
        with(r#"[["a", "a"]]"#),
        "s.json:1:101 touches[0]: object `a` touches itself"
    );
    assert_eq!(
        with(r#"[["a", "b", "t"]]"#),
        "s.json:1:101 touches[0]: a contact has 3 ids, expected 2"
    );
    assert_eq!(
        with(r#"["a"]"#),
        "s.json:1:101 touches[0]: expected a pair of object ids, found a string"
    );
    assert_eq!(
        with(r#"[["a", 1]]"#),
        "s.json:1:107 touches[0][1]: expected a string, found a number"
    );
    assert_eq!(
        with(r#"[["a", "b"], ["b", "a"]]"#),
        "s.json:1:113 touches[1]: contact `b`–`a` is already listed at `touches[0]`"
    );
    assert_eq!(
        with(r#"[["t", "a"]]"#),
        "s.json:1:101 touches[0]: contact `t`–`a` is already implied by `objects[1].on`"
    );
    assert_eq!(
        with(r#"{}"#),
        "s.json:1:100 touches: expected an array of contact pairs, found an object"
    );
}

#[test]
fn attribute_errors() {
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "attributes": ["liquid", "liquid"]}]}"#),
        "s.json:1:64 objects[0].attributes[1]: duplicate attribute `liquid`"
    );
    assert_eq!(
        error(r#"{"name": "s", "objects": [{"id": "a", "attributes": [true]}]}"#),
        "s.json:1:54 objects[0].attributes[0]: expected a string, found a boolean"
    );
}

#[test]
fn columns_count_characters_not_bytes() {
    assert_eq!(
        error("{\"name\": \"äöü\", \"objects\": [{\"id\": \"ü\"}]}"),
        "s.json:1:36 objects[0].id: invalid object id `ü`"
    );
}

#[test]
fn a_missing_file_is_an_io_error() {
    let err = Scene::from_path(Path::new("/nonexistent/scene.json")).expect_err("no such file");
    assert!(matches!(err.kind, SceneErrorKind::Io { .. }));
    assert_eq!(err.at, secc::loc::Loc::file("/nonexistent/scene.json"));
    assert!(
        err.one_line()
            .starts_with("/nonexistent/scene.json: cannot read the scene file: "),
        "{err}"
    );
}

#[test]
fn generated_scenes_have_the_size_asked_for_and_are_deterministic() {
    for n in [0, 1, 18, 19, 20, 1000] {
        let scene = generate::scene(n).expect("generated scenes are valid");
        assert_eq!(scene.len(), n);
    }
    assert_eq!(generate::scene_json(500), generate::scene_json(500));
    let scene = generate::scene(2 * generate::OBJECTS_PER_TABLE).expect("valid");
    let id = |s: &str| scene.index(s).expect("generated");
    assert!(scene.touching(id("t1_water"), id("t1_spoon")));
    assert_eq!(scene.support_of(id("t1_block_3")), Some(id("t1_block_2")));
    assert_eq!(scene.object(id("t0_water")).has("liquid"), Some(true));
}

#[test]
fn up_is_read_normalised_and_defaults_to_z() {
    let up = |json: &str| match Scene::from_json_str(json, "s.json") {
        Ok(scene) => scene.up().into_inner(),
        Err(e) => panic!("{e}"),
    };
    assert_eq!(up(r#"{"name": "s", "objects": []}"#), Vector3::z());
    assert_eq!(
        up(r#"{"name": "s", "up": [0, -2.5, 0], "objects": []}"#),
        -Vector3::y()
    );
    let tilted = up(r#"{"name": "s", "up": [3, 0, 4], "objects": []}"#);
    assert!(
        (tilted - Vector3::new(0.6, 0.0, 0.8)).norm() < 1e-15,
        "{tilted}"
    );
    // Any length: neither a tiny nor a huge vector under- or overflows on the way to unit length.
    assert_eq!(
        up(r#"{"name": "s", "up": [0, 0, 1e-320], "objects": []}"#),
        Vector3::z()
    );
    let huge = up(r#"{"name": "s", "up": [1e300, -1e300, 0], "objects": []}"#);
    assert!(
        (huge - Vector3::new(1.0, -1.0, 0.0) / 2f64.sqrt()).norm() < 1e-15,
        "{huge}"
    );
}

#[test]
fn up_errors_name_their_place() {
    assert_eq!(
        error(r#"{"name": "s", "up": [0, 1], "objects": []}"#),
        "s.json:1:21 up: expected 3 numbers [x, y, z], found 2 values"
    );
    assert_eq!(
        error(r#"{"name": "s", "up": "-y", "objects": []}"#),
        "s.json:1:21 up: expected 3 numbers [x, y, z], found a string"
    );
    assert_eq!(
        error(r#"{"name": "s", "up": [0, "1", 0], "objects": []}"#),
        "s.json:1:25 up[1]: expected a number, found a string"
    );
    assert_eq!(
        error(r#"{"name": "s", "up": [0, 0, 1e999], "objects": []}"#),
        "s.json:1:28 up[2]: bad number `1e999`: expected a finite number"
    );
    assert_eq!(
        error("{\"name\": \"s\",\n \"up\": [0, -0, 0.0], \"objects\": []}"),
        "s.json:2:8 up: the direction is the zero vector, expected [x, y, z] of length > 0"
    );
    assert!(matches!(
        Scene::from_json_str(r#"{"name": "s", "up": [0, 0, 0], "objects": []}"#, "s.json")
            .map_err(|e| e.kind),
        Err(SceneErrorKind::ZeroDirection)
    ));
}

/// The stems of `examples/scenes/*.json`, sorted.
fn example_names() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("examples/scenes")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_suffix(".json").map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

#[test]
fn example_scenes_round_trip_through_scene_json() {
    let names = example_names();
    assert!(names.len() >= 8, "{names:?}");
    for name in names {
        let scene = example(&name);
        let json = scene.to_scene_json();
        let back = Scene::from_json_str(&json, "back.json")
            .unwrap_or_else(|e| panic!("{name} does not read back: {e}\n{json}"));
        assert_eq!(relations(&back), relations(&scene), "{name}");
        // DOT shows ids, display names and attributes too.
        assert_eq!(back.to_dot(), scene.to_dot(), "{name}");
        assert_eq!(back.has_geometry(), scene.has_geometry(), "{name}");
        assert_eq!(
            (back.up(), back.tolerance()),
            (scene.up(), scene.tolerance()),
            "{name}"
        );
        assert_eq!(
            back.to_scene_json(),
            json,
            "{name}: written twice, the same text"
        );
    }
}

#[test]
fn scene_json_of_a_scene_with_every_kind_of_shape() {
    let scene = example("scene3_shapes");
    insta::assert_snapshot!("scene_json_scene3_shapes", scene.to_scene_json());
    // Positions and orientations survive to a micrometre.
    let back = Scene::from_json_str(&scene.to_scene_json(), "back.json").expect("reads back");
    for o in scene.indices() {
        let ((shape, pose), (shape_back, pose_back)) = (
            scene.geometry(o).expect("shaped"),
            back.geometry(o).expect("shaped"),
        );
        assert_eq!(
            std::mem::discriminant(shape),
            std::mem::discriminant(shape_back)
        );
        let moved = (pose.translation.vector - pose_back.translation.vector).norm();
        let turned = pose.rotation.angle_to(&pose_back.rotation);
        assert!(
            moved < 1e-6 && turned < 1e-5,
            "{}: {moved} m, {turned} rad",
            scene.id(o)
        );
    }
}

#[test]
fn scene_json_writes_names_attributes_and_contacts_exactly() {
    let scene = Scene::from_json_str(
        r#"{"name": "q\"uote", "objects": [
            {"id": "t"},
            {"id": "b", "name": "say \"hi\"\\\n\u0001 ü", "on": "t", "attributes": ["x", "y"]},
            {"id": "a", "name": "a", "on": "t", "attributes": []}],
            "touches": [["b", "a"]]}"#,
        "q.json",
    )
    .expect("valid");
    let json = scene.to_scene_json();
    assert_eq!(
        json,
        r#"{
  "name": "q\"uote",
  "up": [0, 0, 1],
  "tolerance": 0.005,
  "objects": [
    {"id": "t"},
    {"id": "b", "name": "say \"hi\"\\\n\u0001 ü", "on": "t", "attributes": ["x", "y"]},
    {"id": "a", "on": "t", "attributes": []}
  ],
  "touches": [
    ["a", "b"]
  ]
}
"#
    );
    let back = Scene::from_json_str(&json, "back.json").expect("reads back");
    assert_eq!(back.objects()[1].name, scene.objects()[1].name);
    assert_eq!(back.objects()[2].has("x"), Some(false));
    assert_eq!(relations(&back), relations(&scene));
}

#[test]
fn tools_are_listed_once_each_and_located() {
    let scene = Scene::from_json_str(
        r#"{"name": "s", "tools": ["knife", "spoon"], "objects": [{"id": "t"}]}"#,
        "s.json",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = scene
        .tools()
        .expect("listed")
        .iter()
        .map(|t| t.name.as_str())
        .collect();
    assert_eq!(names, ["knife", "spoon"]);
    let none = Scene::from_json_str(r#"{"name": "s", "objects": []}"#, "s.json").expect("valid");
    assert!(none.tools().is_none(), "no list: the tools are not said");
    let err = Scene::from_json_str(
        r#"{"name": "s", "tools": ["knife", "knife"], "objects": []}"#,
        "s.json",
    )
    .expect_err("duplicate");
    assert_eq!(err.one_line(), "s.json:1:34: duplicate tool `knife`");
    assert_eq!(err.at.path.as_deref(), Some("tools[1]"));
    let err = Scene::from_json_str(
        r#"{"name": "s", "tools": "knife", "objects": []}"#,
        "s.json",
    )
    .expect_err("not an array");
    assert!(err.to_string().contains("an array of tool names"), "{err}");
}
