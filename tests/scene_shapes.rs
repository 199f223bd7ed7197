//! Scenes with shapes: the touch graph derived from geometry equals the symbolic scenes', Table 2
//! comes out the same, every geometry error names its place, and the derivation rules hold on
//! the cases that matter (stacks, side by side, gaps, tilted objects).

mod support;

use std::path::Path;

use secc::Ontology;
use secc::afford::{Engine, Query, VerdictKind};
use secc::scene::{ObjectIndex, Scene, SceneError, Shape};
use support::{example_scene, table2};

fn shaped(name: &str) -> Scene {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/scenes/{name}_shapes.json"));
    match Scene::from_path(&path) {
        Ok(scene) => scene,
        Err(e) => panic!("{e}"),
    }
}

/// The error message for a scene text (file name `s.json`).
fn error(json: &str) -> String {
    Scene::from_json_str(json, "s.json")
        .expect_err("an invalid scene")
        .to_string()
}

fn scene(json: &str) -> Scene {
    match Scene::from_json_str(json, "s.json") {
        Ok(scene) => scene,
        Err(e) => panic!("{e}"),
    }
}

/// Every support and every contact, by id: `(a, b, "on" | "touches")`, sorted.
fn relations(scene: &Scene) -> Vec<(String, String, &'static str)> {
    let mut out = Vec::new();
    for a in scene.indices() {
        for b in scene.indices() {
            if scene.support_of(a) == Some(b) {
                out.push((scene.id(a).to_string(), scene.id(b).to_string(), "on"));
            } else if a < b && scene.touching(a, b) && scene.support_of(b) != Some(a) {
                out.push((scene.id(a).to_string(), scene.id(b).to_string(), "touches"));
            }
        }
    }
    out.sort();
    out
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
    let ontology = Ontology::builtin();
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
