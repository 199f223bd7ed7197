//! Every action of the shipped ontology, with every object as main, on three small scenes the
//! paper does not have: a stack of three blocks, an object boxed in by neighbours, a lone object
//! on an empty table. The snapshots hold the table and every reason, so a change to the ontology
//! or the engine shows as a reviewable diff of verdicts.

use secc::Ontology;
use secc::afford::{Engine, table};
use secc::scene::Scene;

fn all_verdicts(json: &str) -> String {
    let scene = Scene::from_json_str(json, "test.json").expect("a valid scene");
    let engine = Engine::new(Ontology::builtin()).expect("the shipped ontology prepares");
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
