//! Every action of the shipped ontology, with every object as main, on three small scenes the
//! paper does not have: a stack of three blocks, an object boxed in by neighbours, a lone object
//! on an empty table. The snapshots hold the table and every reason, so a change to the ontology
//! or the engine shows as a reviewable diff of verdicts.

use secc::afford::{Engine, table};
use secc::scene::Scene;

fn all_verdicts(json: &str) -> String {
    let scene = Scene::from_json_str(json, "test.json").expect("a valid scene");
    let engine = Engine::new(secc::shipped()).expect("the shipped ontology prepares");
    let reports: Vec<_> = engine.afford_all_mains(&scene).expect("valid").collect();
    let mut out = table(&reports);
    for report in &reports {
        out.push_str(&format!("\nmain `{}`:\n", report.main));
        for v in &report.verdicts {
            out.push_str(&format!("  {} {}\n", v.symbol(), v.reason()));
        }
    }
    out
}

#[test]
fn every_action_on_a_stack_of_three_blocks() {
    insta::assert_snapshot!(all_verdicts(
        r#"{"name": "stack", "objects": [{"id": "table"}, {"id": "b1", "on": "table"},
            {"id": "b2", "on": "b1"}, {"id": "b3", "on": "b2"}]}"#
    ));
}

#[test]
fn every_action_on_an_object_boxed_in_by_neighbours() {
    insta::assert_snapshot!(all_verdicts(
        r#"{"name": "boxed", "objects": [{"id": "table"}, {"id": "north", "on": "table"},
            {"id": "south", "on": "table"}, {"id": "east", "on": "table"}, {"id": "west", "on": "table"},
            {"id": "middle", "on": "table"}],
            "touches": [["middle", "north"], ["middle", "south"], ["middle", "east"], ["middle", "west"]]}"#
    ));
}

#[test]
fn every_action_on_an_empty_table() {
    insta::assert_snapshot!(all_verdicts(
        r#"{"name": "empty", "objects": [{"id": "table"}, {"id": "apple", "on": "table"}]}"#
    ));
}

#[test]
fn every_action_on_a_kitchen_table() {
    // `examples/scenes/kitchen_table.json`: a cup on a saucer on the table, a spoon in the cup,
    // a knife beside the saucer, soup on a plate, a bowl, bread; every object described, the
    // robot holding a knife and a spoon.
    let json = include_str!("../examples/scenes/kitchen_table.json");
    insta::assert_snapshot!(all_verdicts(json));
}

/// The bindings a person would accept, on every example scene, every object as main, every
/// action that is permitted or unknown: distinct roles bind distinct objects unless a `==`
/// constraint joins them, no role binds the world, no role the action moves binds a root.
#[test]
fn bindings_are_audited_on_every_example_scene() {
    use secc::ontology::{Relation, RoleRef};
    let ontology = secc::shipped();
    let engine = Engine::new(ontology).expect("the shipped ontology prepares");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("examples")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 9, "{files:?}");
    let mut checked = 0;
    for file in &files {
        let scene = Scene::from_path(file).unwrap_or_else(|e| panic!("{e}"));
        for report in engine.afford_all_mains(&scene).expect("valid") {
            for v in report
                .verdicts
                .iter()
                .filter(|v| v.kind() != secc::afford::VerdictKind::Denied)
            {
                let action = v.action();
                let joined = |a: secc::ontology::RoleId, b: secc::ontology::RoleId| {
                    action.require.iter().any(|c| {
                        c.relation == Relation::Same
                            && c.holds
                            && ((c.a == RoleRef::Role(a) && c.b == RoleRef::Role(b))
                                || (c.a == RoleRef::Role(b) && c.b == RoleRef::Role(a)))
                    })
                };
                let bound: Vec<_> = v.binding().iter().collect();
                for (i, &(ra, a)) in bound.iter().enumerate() {
                    let why = || format!("{}: {}", file.display(), v.reason());
                    assert!(!a.is_world(), "{}", why());
                    if ontology.role(ra).moved {
                        assert!(!scene.is_root(a), "{}", why());
                    }
                    for &(rb, b) in &bound[i + 1..] {
                        assert!(a != b || joined(ra, rb), "{}", why());
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "only {checked} verdicts checked");
}
