//! The affordance engine: Table 2 and the paper's actions on the shipped ontology, and small
//! hand-built ontologies for the layers one by one, knowledge, binding search, errors and JSON.

mod support;

use secc::afford::{
    AffordError, Denial, Engine, Outcome, Query, Stage, VerdictKind, afford, afford_one,
};
use secc::ontology::{ActionId, Ontology, Primitive, Relation, RoleRef, Topology, Transform};
use secc::scene::Scene;
use secc::tables::{ROLE_MAIN, ROLE_PRIMARY, ROLE_SECONDARY};
use support::*;

fn scene(json: &str) -> Scene {
    Scene::from_json_str(json, "test.json").expect("a valid test scene")
}

/// The verdict of the action named `name` for a query.
fn verdict_of(
    ontology: &Ontology,
    scene: &Scene,
    query: &Query,
    name: &str,
) -> (VerdictKind, String) {
    let action = ontology
        .action_named(name)
        .expect("an action of the test ontology")
        .id;
    let v = afford_one(ontology, scene, query, action).expect("a valid query");
    (v.kind(), v.reason())
}

#[test]
fn cut_is_denied_at_layer_2_when_the_apple_has_a_neighbour() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let query = Query::main("apple").with_primary("green_plate");
    let (kind, reason) = verdict_of(&ontology, &scene2, &query, "cut");
    assert_eq!(kind, VerdictKind::Denied);
    assert_eq!(
        reason,
        "cut: denied at layer 2: `apple` (main) touches `yellow_pedestal`, which shares its support \
         `green_plate` (neighbour); cut permits only single for main"
    );
}

#[test]
fn cut_binds_the_board_itself_when_no_primary_is_given() {
    let ontology = secc::shipped().clone();
    let scene3 = example_scene("scene3");
    let action = ontology
        .action_named("scissor_cut")
        .expect("scissor-cut")
        .id;
    let v = afford_one(&ontology, &scene3, &Query::main("orange"), action).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let primary = v.binding().get(ROLE_PRIMARY).map(|o| scene3.id(o));
    assert_eq!(
        primary,
        Some("board"),
        "primary == support(main) picks the board"
    );
}

#[test]
fn a_given_primary_is_used_even_when_the_action_wants_another() {
    let ontology = secc::shipped().clone();
    let scene1 = example_scene("scene1");
    let (kind, reason) = verdict_of(
        &ontology,
        &scene1,
        &Query::main("cup").with_primary("box"),
        "chop",
    );
    assert_eq!(kind, VerdictKind::Denied);
    assert_eq!(
        reason,
        "chop: denied at layer 1: `box` (primary) is not `table` (support(main)); chop requires primary == support(main)"
    );
}

#[test]
fn push_is_denied_for_a_tower_and_says_which_object_is_on_top() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let (kind, reason) = verdict_of(&ontology, &scene2, &Query::main("yellow_pedestal"), "push");
    assert_eq!(kind, VerdictKind::Denied);
    assert_eq!(
        reason,
        "push: denied at layer 2: `yellow_pedestal` (main) touches `jar`, which does not touch its support \
         `green_plate` (tower); push permits only single and neighbour for main"
    );
}

#[test]
fn the_table_stands_on_the_world_and_is_not_moved() {
    let ontology = secc::shipped().clone();
    let empty = scene(r#"{"name": "empty", "objects": [{"id": "table"}]}"#);
    let action = ontology.action_named("push").expect("push").id;
    let v = afford_one(&ontology, &empty, &Query::main("table"), action).expect("a valid query");
    assert_eq!(v.denial().map(Denial::stage), Some(Stage::Binding));
    assert_eq!(
        v.reason(),
        "push: denied at layer 1: `table` (main) rests on nothing: it stands on the world and is \
         taken for part of it (a table, the floor), which the robot does not move"
    );
}

#[test]
fn an_empty_table_has_no_primary_to_offer() {
    let ontology = secc::shipped().clone();
    let table =
        scene(r#"{"name": "t", "objects": [{"id": "table"}, {"id": "apple", "on": "table"}]}"#);
    let (kind, reason) = verdict_of(&ontology, &table, &Query::main("apple"), "push apart");
    assert_eq!(kind, VerdictKind::Denied);
    // The only object near the apple is its support, which push apart excludes.
    assert_eq!(
        reason,
        "push apart: denied at layer 1: `table` is both primary and support(main); push apart requires primary != support(main)"
    );
    let (kind, _) = verdict_of(&ontology, &table, &Query::main("apple"), "push");
    assert_eq!(
        kind,
        VerdictKind::Permitted,
        "a lone apple on a table can be pushed"
    );
    let (kind, reason) = verdict_of(&ontology, &table, &Query::main("apple"), "put on top");
    assert_eq!(kind, VerdictKind::Denied);
    assert_eq!(
        reason,
        "put on top: denied at layer 1: no object near `apple` can be the secondary"
    );
}

#[test]
fn a_stack_of_three_blocks() {
    let ontology = secc::shipped().clone();
    let stack = scene(
        r#"{"name": "stack", "objects": [{"id": "table"}, {"id": "b1", "on": "table"},
            {"id": "b2", "on": "b1"}, {"id": "b3", "on": "b2"}]}"#,
    );
    let kinds = |main: &str, name: &str| verdict_of(&ontology, &stack, &Query::main(main), name).0;
    // The top block is single: pushed, cut with scissors, taken down from b2.
    assert_eq!(kinds("b3", "push"), VerdictKind::Permitted);
    assert_eq!(kinds("b3", "scissor-cut"), VerdictKind::Permitted);
    assert_eq!(kinds("b3", "take down"), VerdictKind::Permitted);
    // Cut also wants a secondary free of towers near b3: b1 carries one, but the table, a root,
    // holds b1 on the ground, not in a tower, so the pieces can go there.
    assert_eq!(kinds("b3", "cut"), VerdictKind::Permitted);
    // The middle and bottom blocks carry a tower.
    for main in ["b1", "b2"] {
        assert_eq!(kinds(main, "push"), VerdictKind::Denied, "{main}");
        assert_eq!(kinds(main, "punch"), VerdictKind::Permitted, "{main}");
    }
    // b3 onto b1? b3 touches b2 (primary found), not b1; b1 carries a tower: denied at layer 2.
    let query = Query::main("b3").with_primary("b2").with_secondary("b1");
    let (kind, reason) = verdict_of(&ontology, &stack, &query, "put on top");
    assert_eq!(kind, VerdictKind::Denied);
    assert!(
        reason.contains(
            "`b1` (secondary) touches `b2`, which does not touch its support `table` (tower)"
        ),
        "{reason}"
    );
}

#[test]
fn an_object_boxed_in_by_neighbours() {
    let ontology = secc::shipped().clone();
    let boxed = scene(
        r#"{"name": "boxed", "objects": [{"id": "table"}, {"id": "left", "on": "table"},
            {"id": "middle", "on": "table"}, {"id": "right", "on": "table"}, {"id": "far", "on": "table"}],
            "touches": [["left", "middle"], ["middle", "right"]]}"#,
    );
    let kind = |name: &str, query: &Query| verdict_of(&ontology, &boxed, query, name).0;
    let middle = Query::main("middle");
    assert_eq!(kind("push", &middle), VerdictKind::Permitted);
    assert_eq!(kind("cut", &middle), VerdictKind::Denied);
    // Push apart finds a lateral neighbour itself (the first in index order) and a secondary
    // the middle does not touch.
    let action = ontology.action_named("push apart").expect("push apart").id;
    let v = afford_one(&ontology, &boxed, &middle, action).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert_eq!(
        v.binding().get(ROLE_PRIMARY).map(|o| boxed.id(o)),
        Some("left")
    );
    // Push together wants main single: middle is not.
    assert_eq!(
        kind("push together", &middle.clone().with_secondary("right")),
        VerdictKind::Denied
    );
}

/// A scene where stirring can be decided: water (a liquid) in a cup (a container), a spoon in
/// the cup touching the water.
const KITCHEN: &str = r#"{"name": "kitchen", "objects": [
    {"id": "table"},
    {"id": "cup", "on": "table", "attributes": ["container"]},
    {"id": "water", "on": "cup", "attributes": ["liquid"]},
    {"id": "spoon", "on": "cup", "attributes": []},
    {"id": "apple", "on": "table"}],
    "touches": [["water", "spoon"]]}"#;

#[test]
fn stir_is_decided_once_the_scene_says_what_is_liquid() {
    let ontology = secc::shipped().clone();
    let kitchen = scene(KITCHEN);
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("water"), "stir");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    assert_eq!(
        reason,
        "stir: permitted with main `water`, support(main) `cup`; the robot's `spoon` is assumed \
         (the scene lists no `tools`)"
    );
    // The spoon has an attributes list without `liquid`: known false.
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("spoon"), "stir");
    assert_eq!(kind, VerdictKind::Denied);
    assert_eq!(
        reason,
        "stir: denied by knowledge: needs `liquid` on `spoon` (main), and the scene lists `spoon` without it"
    );
    // The apple has no list: unknown, and layer 2 would deny it as well (it is single).
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("apple"), "stir");
    assert_eq!(kind, VerdictKind::Unknown);
    assert_eq!(
        reason,
        "stir: unknown: needs `liquid` on `apple` (main) and `container` on `table` (support(main)), and the scene \
         does not say; besides, layer 2 denies: `apple` (main) touches only its support `table` (single); stir \
         permits only neighbour for main"
    );
}

#[test]
fn unknown_wins_over_layer_denials_as_table_2_prints_it() {
    let ontology = secc::shipped().clone();
    let scene3 = example_scene("scene3");
    // The orange is single, stir permits only neighbour, yet Table 2 prints n.
    let (kind, reason) = verdict_of(&ontology, &scene3, &Query::main("orange"), "stir");
    assert_eq!(kind, VerdictKind::Unknown);
    assert!(
        reason.ends_with("(single); stir permits only neighbour for main"),
        "{reason}"
    );
}

#[test]
fn layer_3_binds_every_primitive_to_an_object() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let query = Query::main("apple")
        .with_primary("yellow_pedestal")
        .with_secondary("blue_plate");
    let action = ontology.action_named("put on top").expect("put on top").id;
    let v = afford_one(&ontology, &scene2, &query, action).expect("a valid query");
    let primitives = v.primitives().expect("permitted");
    let bound: Vec<(Primitive, Option<&str>)> = primitives
        .iter()
        .map(|p| (p.primitive, p.object.map(|o| scene2.id(o))))
        .collect();
    assert_eq!(
        bound,
        vec![
            (
                Primitive::Move {
                    object: RoleRef::Role(ROLE_MAIN),
                    transform: Transform::Approach
                },
                Some("apple")
            ),
            (Primitive::Grasp(RoleRef::Role(ROLE_MAIN)), Some("apple")),
            (
                Primitive::Move {
                    object: RoleRef::Role(ROLE_MAIN),
                    transform: Transform::Lift
                },
                Some("apple")
            ),
            (
                Primitive::Move {
                    object: RoleRef::Role(ROLE_SECONDARY),
                    transform: Transform::PlaceOnTop
                },
                Some("blue_plate")
            ),
            (Primitive::Release(RoleRef::Role(ROLE_MAIN)), Some("apple")),
            (
                Primitive::Move {
                    object: RoleRef::Role(ROLE_MAIN),
                    transform: Transform::Retreat,
                },
                Some("apple"),
            ),
            (Primitive::Home, None),
        ]
    );
}

#[test]
fn put_on_top_searches_the_neighbourhood_for_a_secondary() {
    // No primary or secondary given: the primary comes from what touches the jar (its pedestal);
    // the secondary from the jar's neighbourhood in a fixed order: the green plate carries a
    // tower (the apple does not touch the table), then the table, a root and so single, passes.
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let action = ontology.action_named("put on top").expect("put on top").id;
    let v = afford_one(&ontology, &scene2, &Query::main("jar"), action).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert_eq!(
        v.reason(),
        "put on top: permitted with main `jar`, primary `yellow_pedestal`, secondary `table`"
    );
}

#[test]
fn pour_binds_the_load_resting_in_the_main() {
    let ontology = secc::shipped().clone();
    let kitchen = scene(
        r#"{"name": "pour", "objects": [{"id": "table"},
            {"id": "jug", "on": "table", "attributes": ["container"]},
            {"id": "milk", "on": "jug", "attributes": ["liquid", "pourable"]},
            {"id": "bowl", "on": "table", "attributes": ["container"]},
            {"id": "tray", "on": "table"}]}"#,
    );
    // The shipped pour also puts the jug down on a secondary at the end (the recorded SEC).
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("jug"), "pour");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    assert_eq!(
        reason,
        "pour: permitted with main `jug`, support(main) `table`, primary `table`, load `milk`, \
         support(load) `jug`, container `bowl`, secondary `tray`"
    );
}

#[test]
fn engine_errors_name_the_problem() {
    let ontology = secc::shipped().clone();
    let scene1 = example_scene("scene1");
    let err = afford(&ontology, &scene1, &Query::main("cupp")).expect_err("an unknown id");
    assert!(
        matches!(&err, AffordError::UnknownObject { help, .. } if help == "did you mean `cup`?"),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "scene `scene1` has no object `cupp` (given as main)"
    );

    let err = afford(&ontology, &scene1, &Query::main("cup").with_primary("cup"))
        .expect_err("same object");
    assert_eq!(err.to_string(), "`cup` is given as both main and primary");

    let bad = scene(
        r#"{"name": "bad", "objects": [{"id": "cup", "attributes": ["container", "liqiud"]}]}"#,
    );
    let err = afford(&ontology, &bad, &Query::main("cup")).expect_err("an unknown attribute");
    assert_eq!(
        format!("{}: {err}", err.at().expect("placed")),
        "test.json:1:71: unknown attribute `liqiud` at `objects[0].attributes[1]`"
    );
    assert!(
        matches!(&err, AffordError::UnknownAttribute { help, .. } if help == "did you mean `liquid`?")
    );
    let at = err.at().expect("placed in the scene file");
    assert_eq!(
        (at.to_string(), at.path.as_deref()),
        (
            "test.json:1:71".to_string(),
            Some("objects[0].attributes[1]")
        )
    );
    let code = miette::Diagnostic::code(&err).map(|c| c.to_string());
    assert_eq!(code.as_deref(), Some("afford_unknown_attribute"));

    let err = afford_one(&ontology, &scene1, &Query::main("cup"), ActionId(99))
        .expect_err("no action 99");
    assert_eq!(
        err.to_string(),
        "the ontology has 34 actions, there is no action 99"
    );
}

#[test]
fn an_ontology_without_main_or_with_an_unbound_role_is_rejected() {
    let no_main = ontology(vec![spec("x").roles(&[HAND])]);
    let err = Engine::new(&no_main).expect_err("no main");
    assert!(err.to_string().starts_with("action `x` (line "), "{err}");

    let unbound = ontology(vec![spec("y").require(
        Relation::Touching,
        r(MAIN),
        r(PRIMARY),
        true,
    )]);
    let err = Engine::new(&unbound).expect_err("primary not bound");
    assert!(
        err.to_string()
            .starts_with("action `y` uses role `primary` at line "),
        "{err}"
    );
}

#[test]
fn a_role_absent_at_the_start_is_not_bound() {
    // A cut that creates a piece (`secondary` rows start with A): nothing to bind it to.
    let o = ontology(vec![
        spec("slice")
            .roles(&[HAND, MAIN, SECONDARY])
            .rows(&[
                (r(HAND), r(MAIN), "N T N"),
                (r(MAIN), sup(MAIN), "T T T"),
                (r(MAIN), r(SECONDARY), "A T N"),
            ])
            .topology(r(MAIN), "S")
            .topology(r(SECONDARY), "S"),
    ]);
    let single =
        scene(r#"{"name": "s", "objects": [{"id": "table"}, {"id": "bread", "on": "table"}]}"#);
    let v = afford_one(&o, &single, &Query::main("bread"), ActionId(0)).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert_eq!(v.binding().get(SECONDARY), None);
}

#[test]
fn all_mains_answers_every_object() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let engine = Engine::new(&ontology).expect("prepares");
    let reports: Vec<_> = engine.afford_all_mains(&scene2).expect("valid").collect();
    assert_eq!(reports.len(), scene2.len());
    let apple = reports.iter().find(|r| r.main == "apple").expect("apple");
    let single = engine
        .afford(&scene2, &Query::main("apple"))
        .expect("valid");
    let kinds =
        |vs: &[secc::afford::ActionVerdict<'_>]| vs.iter().map(|v| v.kind()).collect::<Vec<_>>();
    assert_eq!(
        kinds(&apple.verdicts),
        kinds(&single),
        "--all agrees with single queries"
    );
    // The free function is the same report, built with its own engine.
    let free = secc::afford::afford_all_mains(&ontology, &scene2).expect("valid");
    let json = |rs: &[secc::afford::AffordReport<'_>]| serde_json::to_string(rs).expect("json");
    assert_eq!(json(&free), json(&reports));
}

#[test]
fn generated_scenes_are_answered_the_same_for_every_table() {
    // Every table of a generated scene has the same layout, so each main's verdicts repeat.
    let ontology = secc::shipped().clone();
    let engine = Engine::new(&ontology).expect("prepares");
    let per_table = secc::scene::generate::OBJECTS_PER_TABLE;
    let scene = secc::scene::generate::scene(3 * per_table).expect("generated scenes are valid");
    let reports: Vec<_> = engine.afford_all_mains(&scene).expect("valid").collect();
    let symbols = |i: usize| {
        reports[i]
            .verdicts
            .iter()
            .map(|v| v.symbol())
            .collect::<String>()
    };
    for i in 0..per_table {
        assert_eq!(symbols(i), symbols(i + per_table), "object {i}");
        assert_eq!(symbols(i), symbols(i + 2 * per_table), "object {i}");
    }
    // Something of each kind happens in a generated scene.
    let all: String = (0..per_table).map(symbols).collect();
    assert!(
        all.contains('✓') && all.contains('-') && all.contains('n'),
        "{all}"
    );
}

#[test]
fn report_json_snapshot() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let engine = Engine::new(&ontology).expect("prepares");
    let query = Query::main("apple")
        .with_primary("yellow_pedestal")
        .with_secondary("blue_plate");
    let mut report = engine.report(&scene2, &query).expect("valid");
    // A few verdicts of each kind keep the snapshot readable.
    report.verdicts.retain(|v| {
        ["cut", "push", "stir", "put on top", "chop", "push on top"]
            .contains(&v.action().name.as_ref())
    });
    insta::assert_json_snapshot!(report);
}

#[test]
fn topologies_of_the_paper_scenes() {
    use secc::afford::topology::subgraphs;
    let scene2 = example_scene("scene2");
    let cases = |id: &str| {
        let o = scene2.index(id).expect("an object");
        subgraphs(&scene2, o)
            .map(|g| g.topology)
            .collect::<Vec<_>>()
    };
    assert_eq!(cases("apple"), vec![Topology::Neighbour]);
    assert_eq!(
        cases("yellow_pedestal"),
        vec![Topology::Neighbour, Topology::Tower]
    );
    assert_eq!(cases("blue_plate"), vec![Topology::Single]);
    assert_eq!(cases("jar"), vec![Topology::Single]);
    // Table: a root, on the world; what rests on it rests on the ground, so it is single.
    assert_eq!(cases("table"), vec![Topology::Single]);
}

#[test]
fn outcome_is_structured_data() {
    let ontology = secc::shipped().clone();
    let scene2 = example_scene("scene2");
    let action = ontology.action_named("cut").expect("cut").id;
    let v = afford_one(
        &ontology,
        &scene2,
        &Query::main("apple").with_primary("green_plate"),
        action,
    )
    .expect("valid");
    let Outcome::Denied {
        denial:
            Denial::Topology {
                found,
                neighbour,
                support,
                ..
            },
        ..
    } = v.outcome()
    else {
        panic!("a topology denial: {}", v.reason());
    };
    assert_eq!(*found, Topology::Neighbour);
    assert_eq!(neighbour.map(|o| scene2.id(o)), Some("yellow_pedestal"));
    assert_eq!(support.map(|o| scene2.id(o)), Some("green_plate"));
}

#[test]
fn roles_joined_by_equality_may_share_an_object() {
    // `primary == secondary`: the secondary is the primary itself (e.g. put back where it was).
    let o = ontology(vec![
        spec("put back")
            .ident("put_back")
            .roles(&[HAND, MAIN, PRIMARY, SECONDARY])
            .rows(&[
                (r(HAND), r(MAIN), "N T T N"),
                (r(MAIN), r(PRIMARY), "T N N T"),
            ])
            .require(Relation::Same, r(PRIMARY), r(SECONDARY), true),
    ]);
    let scene1 = example_scene("scene1");
    let v = afford_one(
        &o,
        &scene1,
        &Query::main("cup").with_primary("box"),
        ActionId(0),
    )
    .expect("valid");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert_eq!(
        v.reason(),
        "put back: permitted with main `cup`, primary `box`, secondary `box`"
    );
    // The bound roles in the action's role order (the hand is the robot's, never bound).
    let bound: Vec<(secc::ontology::RoleId, &str)> =
        v.binding().iter().map(|(r, o)| (r, scene1.id(o))).collect();
    assert_eq!(bound, [(MAIN, "cup"), (PRIMARY, "box"), (SECONDARY, "box")]);
    // Without the `==`, distinct roles never share an object.
    let distinct = ontology(vec![
        spec("put elsewhere")
            .roles(&[HAND, MAIN, PRIMARY, SECONDARY])
            .rows(&[
                (r(HAND), r(MAIN), "N T T N"),
                (r(MAIN), r(PRIMARY), "T N N T"),
            ])
            .require(Relation::Touching, r(PRIMARY), r(SECONDARY), true),
    ]);
    let v = afford_one(
        &distinct,
        &scene1,
        &Query::main("cup").with_primary("box"),
        ActionId(0),
    )
    .expect("valid");
    let secondary = v.binding().get(SECONDARY).map(|o| scene1.id(o));
    assert_eq!(secondary, Some("table"), "{}", v.reason());
}

#[test]
fn verdicts_and_json_are_deterministic() {
    let ontology = secc::shipped().clone();
    let scene = secc::scene::generate::scene(200).expect("valid");
    let json = || {
        let engine = Engine::new(&ontology).expect("prepares");
        let reports: Vec<_> = engine.afford_all_mains(&scene).expect("valid").collect();
        serde_json::to_string(&reports).expect("serializes")
    };
    let first = json();
    assert_eq!(first, json());
    assert_eq!(first, json());
}

#[test]
fn table_2_as_text() {
    // The rendering the CLI prints; the cells are checked against table2.tsv above.
    let ontology = secc::shipped().clone();
    let engine = Engine::new(&ontology).expect("prepares");
    let (columns, _) = table2();
    let scenes: Vec<Scene> = columns.iter().map(|c| example_scene(&c.scene)).collect();
    let reports: Vec<_> = columns
        .iter()
        .zip(&scenes)
        .map(|(c, scene)| {
            let query = Query::main(&c.main)
                .with_primary(&c.primary)
                .with_secondary(&c.secondary);
            engine.report(scene, &query).expect("valid")
        })
        .collect();
    insta::assert_snapshot!(secc::afford::table(&reports));
}

#[test]
fn the_binding_that_got_furthest_explains_a_denial() {
    // Secondary from the main's siblings: `b` fails at layer 1 (it touches `a`), `c` passes
    // layer 1 and fails layer 2, `d` fails at layer 1 again. `c` got furthest.
    let o = ontology(vec![
        spec("slide next to")
            .roles(&[HAND, MAIN, SECONDARY])
            .rows(&[
                (r(HAND), r(MAIN), "N T N"),
                (r(MAIN), r(SECONDARY), "N N T"),
            ])
            .require(Relation::SameSupport, r(MAIN), r(SECONDARY), true)
            .topology(r(SECONDARY), "S"),
    ]);
    let row = scene(
        r#"{"name": "row", "objects": [{"id": "table"}, {"id": "a", "on": "table"}, {"id": "b", "on": "table"},
            {"id": "c", "on": "table"}, {"id": "e", "on": "table"}, {"id": "d", "on": "table"}],
            "touches": [["a", "b"], ["b", "c"], ["a", "d"], ["c", "e"]]}"#,
    );
    let v = afford_one(&o, &row, &Query::main("a"), ActionId(0)).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Denied);
    assert_eq!(
        v.reason(),
        "slide next to: denied at layer 2: `c` (secondary) touches `b`, which shares its support `table` \
         (neighbour); slide next to permits only single for secondary"
    );
}

/// The kitchen table of the semantics issue: cup on a saucer on the table, a spoon in the cup,
/// a knife beside the saucer, soup on a plate, and an apple.
const KITCHEN_TABLE: &str = r#"{"name": "kitchen table", TOOLS "objects": [
    {"id": "table"},
    {"id": "saucer", "on": "table", "attributes": []},
    {"id": "cup", "on": "saucer", "attributes": ["container"]},
    {"id": "spoon", "on": "cup", "attributes": []},
    {"id": "knife", "on": "table", "attributes": []},
    {"id": "plate", "on": "table", "attributes": ["container"]},
    {"id": "soup", "on": "plate", "attributes": ["liquid", "pourable"]},
    {"id": "apple", "on": "table"}],
    "touches": [["knife", "saucer"]]}"#;

fn kitchen_table(tools: Option<&str>) -> secc::scene::Scene {
    let tools = tools.map_or(String::new(), |t| format!(r#""tools": [{t}],"#));
    scene(&KITCHEN_TABLE.replace("TOOLS", &tools))
}

#[test]
fn a_liquid_is_not_grasped_pushed_or_picked_up() {
    let ontology = secc::shipped().clone();
    let kitchen = kitchen_table(None);
    for action in ["grasp", "push", "take down", "pick and place", "cut"] {
        let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("soup"), action);
        assert_eq!(kind, VerdictKind::Denied, "{reason}");
        assert!(
            reason.contains("`soup` (main) is `liquid`, which") && reason.contains("rules out"),
            "{reason}"
        );
    }
    // Touching it, or stirring it with a spoon, stays possible; an apple with no attributes is
    // not vetoed.
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("soup"), "poke");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("apple"), "grasp");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
}

#[test]
fn pour_needs_a_pourable_load_and_a_container_to_pour_into() {
    let ontology = secc::shipped().clone();
    let kitchen = kitchen_table(None);
    // The cup holds a spoon, which does not pour: no pour from the cup.
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("cup"), "pour");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(reason.contains("`pourable` on `spoon` (load)"), "{reason}");
    // A bowl of water next to an apple with an empty attributes list: nothing to pour into.
    let bowl = scene(
        r#"{"name": "b", "objects": [{"id": "table"},
            {"id": "bowl", "on": "table", "attributes": ["container"]},
            {"id": "water", "on": "bowl", "attributes": ["liquid", "pourable"]},
            {"id": "apple", "on": "table", "attributes": []},
            {"id": "tray", "on": "table", "attributes": []}]}"#,
    );
    let (kind, reason) = verdict_of(&ontology, &bowl, &Query::main("bowl"), "pour");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(reason.contains("`container` on"), "{reason}");
}

#[test]
fn a_fact_the_scene_states_against_the_main_denies_whatever_else_is_unknown() {
    let ontology = secc::shipped().clone();
    // The mug is described and is not a container; the tea in it and the bowl are not
    // described. The spoon in the mug touches the tea, so binding it as the container fails at
    // layer 1 while the tea's `pourable` is unknown: before, that failure was reported as the
    // verdict, "unknown", though no fact could let the robot pour from the mug.
    let mug = r#"{"name": "pour", "objects": [{"id": "table"},
            {"id": "mug", "on": "table", "attributes": ATTRIBUTES},
            {"id": "spoon", "on": "mug"}, {"id": "tea", "on": "mug"},
            {"id": "bowl", "on": "table"}, {"id": "tray", "on": "table"}],
            "touches": [["spoon", "tea"]]}"#;
    let kitchen = scene(&mug.replace("ATTRIBUTES", r#"["breakable"]"#));
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("mug"), "pour");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(
        reason.contains("needs `container` on `mug` (main), and the scene lists `mug` without it"),
        "{reason}"
    );
    // A veto the scene states is as definite: an action that rules out breakable mains.
    let source = format!(
        "include \"{}/ontology.sec\"\n{}",
        env!("CARGO_MANIFEST_DIR"),
        r#"action pour_gently "pour gently" {
    category load_and_container / unloading
    roles hand main primary load container secondary
    sec {
        hand main       : N T T T T T N
        main primary    : T T N N N N N
        main load       : T T T T N N N
        load container  : N N N T T T T
        main secondary  : N N N N N T T
    }
    require primary == support(main), main == support(load)
    topology main: single neighbour tower
    needs pourable(load), container(container)
    forbids breakable(main)
    primitives { move(main, approach) grasp(main) move(main, lift) move(container, tilt)
                 move(container, untilt) move(secondary, place_on_top) release(main)
                 move(main, retreat) move(home) }
}
"#
    );
    let gentle = secc::compile_str(&source, "gentle.sec")
        .unwrap_or_else(|r| panic!("{r}"))
        .ontology;
    let kitchen = scene(&mug.replace("ATTRIBUTES", r#"["breakable", "container"]"#));
    let (kind, reason) = verdict_of(&gentle, &kitchen, &Query::main("mug"), "pour gently");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(reason.contains("breakable"), "{reason}");
}

#[test]
fn a_failure_whose_class_depends_on_an_earlier_role_is_not_jumped_over() {
    let ontology = secc::shipped().clone();
    // Every pour from the mug fails at its secondary (all that is left touches the mug). With
    // the stone as the load, pourable is stated false: denied. With the tea, it is unknown: the
    // verdict is unknown. The secondary's failure does not depend on the load, but its class
    // does, so the search must not jump back over the load after the stone.
    let kitchen = scene(
        r#"{"name": "pour", "objects": [{"id": "table"},
            {"id": "mug", "on": "table", "attributes": ["container"]},
            {"id": "stone", "on": "mug", "attributes": []},
            {"id": "tea", "on": "mug"},
            {"id": "bowl", "on": "table", "attributes": ["container"]}]}"#,
    );
    let (kind, reason) = verdict_of(&ontology, &kitchen, &Query::main("mug"), "pour");
    assert_eq!(kind, VerdictKind::Unknown, "{reason}");
    assert!(reason.contains("`pourable` on `tea` (load)"), "{reason}");
}

#[test]
fn tools_the_scene_lists_decide_tool_actions() {
    let ontology = secc::shipped().clone();
    // No `tools`: the paper's assumption, said in the reason.
    let (kind, reason) = verdict_of(
        &ontology,
        &kitchen_table(None),
        &Query::main("apple"),
        "chop",
    );
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    assert!(
        reason.ends_with("; the robot's `knife` is assumed (the scene lists no `tools`)"),
        "{reason}"
    );
    // The robot holds only a spoon: no chop, no draw; stir and scoop would need their objects.
    let spoon = kitchen_table(Some(r#""spoon""#));
    let (kind, reason) = verdict_of(&ontology, &spoon, &Query::main("apple"), "chop");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert_eq!(
        reason,
        "chop: denied at layer 1: chop uses a tool the robot does not have: `knife` (the scene's \
         `tools`: `spoon`)"
    );
    let (kind, reason) = verdict_of(&ontology, &spoon, &Query::main("apple"), "scoop");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    assert!(reason.ends_with("; with the robot's `spoon`"), "{reason}");
    // A tool name the ontology does not know is an error with its place.
    let typo = kitchen_table(Some(r#""knive""#));
    let engine = Engine::new(&ontology).expect("prepares");
    let err = engine
        .afford(&typo, &Query::main("apple"))
        .expect_err("unknown tool");
    assert_eq!(
        format!("{}: {err}", err.at().expect("placed")),
        "test.json:1:37: unknown tool `knive` at `tools[0]`"
    );
    let at = err.at().expect("placed in the scene file");
    assert_eq!((at.line(), at.path.as_deref()), (Some(1), Some("tools[0]")));
}

#[test]
fn no_root_plays_a_role_the_action_moves() {
    // Pipetting from the table: the table cannot be the load (it is part of the world).
    let ontology = secc::shipped().clone();
    let kitchen = kitchen_table(None);
    let engine = Engine::new(&ontology).expect("prepares");
    for report in engine.afford_all_mains(&kitchen).expect("valid") {
        for v in report
            .verdicts
            .iter()
            .filter(|v| v.kind() != VerdictKind::Denied)
        {
            for (role, object) in v.binding().iter() {
                let role = ontology.role(role);
                if role.moved {
                    assert!(
                        !kitchen.is_root(object),
                        "{}: {} bound to the root {}",
                        v.reason(),
                        role.name,
                        kitchen.id(object)
                    );
                }
            }
        }
    }
}

#[test]
fn a_search_with_many_free_roles_stops_at_its_limit_with_a_clear_verdict() {
    let objects: Vec<String> = std::iter::once(r#"{"id": "t"}"#.to_string())
        .chain((0..60).map(|i| format!(r#"{{"id": "o{i}", "on": "t"}}"#)))
        .collect();
    let scene = scene(&format!(
        r#"{{"name": "star", "objects": [{}]}}"#,
        objects.join(", ")
    ));
    // Four roles: 60^3 bindings past the main's, decided exactly.
    let four = many_roles(4);
    let engine = Engine::new(&four).expect("prepares");
    let id = four.action_named("many").expect("declared").id;
    let v = engine
        .afford_one(&scene, &Query::main("o1"), id)
        .expect("valid");
    assert_eq!(v.kind(), VerdictKind::Denied, "{}", v.reason());
    // Seven: undecided at the limit, said so, and reported as unknown.
    let seven = many_roles(7);
    let engine = Engine::new(&seven).expect("prepares");
    let id = seven.action_named("many").expect("declared").id;
    let v = engine
        .afford_one(&scene, &Query::main("o1"), id)
        .expect("valid");
    assert_eq!(v.kind(), VerdictKind::Unknown);
    assert!(
        matches!(v.outcome(), Outcome::Undecided { tried, .. } if *tried > secc::afford::SEARCH_LIMIT),
        "{:?}",
        v.outcome()
    );
    assert!(
        v.reason().contains("stopped at its limit"),
        "{}",
        v.reason()
    );
    let json = serde_json::to_value(&v).expect("JSON");
    assert_eq!(json["verdict"], "unknown");
    assert!(
        json["search_limit"]
            .as_u64()
            .is_some_and(|n| n > secc::afford::SEARCH_LIMIT)
    );
}

/// A table with the main (carrying a cup when `tower`), a neighbour of the main, `s` (carrying
/// a cup) and `n` free objects.
fn crowded_table(tower: bool, n: usize) -> Scene {
    let mut objects = vec![
        r#"{"id": "table"}"#.to_string(),
        r#"{"id": "m", "on": "table"}"#.to_string(),
        r#"{"id": "beside", "on": "table"}"#.to_string(),
        r#"{"id": "s", "on": "table"}"#.to_string(),
        r#"{"id": "cup_on_s", "on": "s"}"#.to_string(),
    ];
    if tower {
        objects.push(r#"{"id": "cup_on_m", "on": "m"}"#.to_string());
    }
    objects.extend((0..n).map(|i| format!(r#"{{"id": "o{i}", "on": "table"}}"#)));
    scene(&format!(
        r#"{{"name": "crowded", "objects": [{}], "touches": [["m", "beside"]]}}"#,
        objects.join(", ")
    ))
}

#[test]
fn a_given_secondary_is_kept_when_it_fails_though_others_would_pass() {
    // put on top with `s` as the secondary: `s` carries a cup, which put on top does not
    // permit. The verdict is about `s`, for either primary the main touches, never another
    // object the search could have put in its place.
    let ontology = secc::shipped().clone();
    let scene = crowded_table(false, 5);
    let query = Query::main("m").with_secondary("s");
    let action = ontology.action_named("put on top").expect("shipped").id;
    let v = afford_one(&ontology, &scene, &query, action).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Denied, "{}", v.reason());
    assert_eq!(
        v.binding().get(ROLE_SECONDARY).map(|o| scene.id(o)),
        Some("s")
    );
    assert!(v.reason().contains("`s` (secondary)"), "{}", v.reason());
    // Without the cup `s` is taken.
    let free = Query::main("m").with_secondary("o0");
    let v = afford_one(&ontology, &scene, &free, action).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert_eq!(
        v.binding().get(ROLE_SECONDARY).map(|o| scene.id(o)),
        Some("o0")
    );
}

/// The hand brings the main next to the secondary.
fn set_beside() -> ActionSpec {
    spec("set beside").roles(&[HAND, MAIN, SECONDARY]).rows(&[
        (r(HAND), r(MAIN), "N T N"),
        (r(MAIN), r(SECONDARY), "N N T"),
    ])
}

#[test]
fn a_given_main_failing_layer_2_is_not_paired_with_every_secondary() {
    // The main carries a cup, which the action does not permit, and the secondary has a need
    // no object states: every binding is "unknown, and layer 2 fails" at best. Once one binding
    // has recorded that, no other can do better, so the search tries next to nothing more
    // however many objects could be the secondary.
    let o = ontology(vec![
        set_beside()
            .topology(r(MAIN), "S")
            .need("hollow", r(SECONDARY)),
    ]);
    let tried: Vec<u64> = [10, 200]
        .into_iter()
        .map(|n| {
            let scene = crowded_table(true, n);
            let v = afford_one(&o, &scene, &Query::main("m"), ActionId(0)).expect("valid");
            assert_eq!(v.kind(), VerdictKind::Unknown, "{}", v.reason());
            assert!(v.reason().contains("`m` (main)"), "{}", v.reason());
            v.bindings_tried()
        })
        .collect();
    assert_eq!(tried[0], tried[1], "tried {tried:?}");
    assert!(tried[0] <= 8, "tried {tried:?}");
}

#[test]
fn a_role_fixed_by_equality_is_never_replaced_by_a_candidate_that_would_pass() {
    // The primary is the secondary's support (`primary == support(secondary)`) and may have
    // nothing beside it. `s1` stands on `b1`, which has a neighbour; `s2` on `b2`, which has
    // none. After `s1` fails, the search may narrow the primary's candidates, but only to `b2`.
    // A case listed twice (`single tower tower`) means the same.
    for cases in ["ST", "STT"] {
        let o = ontology(vec![
            spec("lean on")
                .roles(&[HAND, MAIN, PRIMARY, SECONDARY])
                .rows(&[
                    (r(HAND), r(MAIN), "N T N"),
                    (r(MAIN), r(SECONDARY), "T T T"),
                ])
                .require(Relation::Same, r(PRIMARY), sup(SECONDARY), true)
                .topology(r(PRIMARY), cases),
        ]);
        lean_on_boards(&o);
    }
}

fn lean_on_boards(o: &Ontology) {
    let scene = scene(
        r#"{"name": "boards", "objects": [{"id": "table"}, {"id": "b1", "on": "table"},
            {"id": "x", "on": "table"}, {"id": "b2", "on": "table"}, {"id": "m", "on": "table"},
            {"id": "s1", "on": "b1"}, {"id": "s2", "on": "b2"}],
            "touches": [["b1", "x"], ["m", "s1"], ["m", "s2"]]}"#,
    );
    let v = afford_one(o, &scene, &Query::main("m"), ActionId(0)).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let bound = |role| v.binding().get(role).map(|o| scene.id(o));
    assert_eq!(bound(SECONDARY), Some("s2"));
    assert_eq!(bound(PRIMARY), Some("b2"));
}

#[test]
fn a_fixed_main_failing_its_rule_is_reported_though_another_rule_comes_first() {
    // The secondary's rule comes before the main's. The main (given) carries a cup, so every
    // binding fails the main's rule; `s1` also fails the secondary's, `s2` does not. The
    // binding that got furthest is the one with `s2`, and its denial names the main.
    let o = ontology(vec![
        set_beside()
            .topology(r(SECONDARY), "S")
            .topology(r(MAIN), "S"),
    ]);
    let scene = scene(
        r#"{"name": "cups", "objects": [{"id": "table"}, {"id": "m", "on": "table"},
            {"id": "cup", "on": "m"}, {"id": "s1", "on": "table"}, {"id": "cup1", "on": "s1"},
            {"id": "s2", "on": "table"}]}"#,
    );
    let v = afford_one(&o, &scene, &Query::main("m"), ActionId(0)).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Denied, "{}", v.reason());
    assert!(v.reason().contains("`m` (main)"), "{}", v.reason());
    assert_eq!(v.binding().get(SECONDARY).map(|o| scene.id(o)), Some("s2"));
}

#[test]
fn candidates_stating_a_need_are_listed_up_to_1024_then_walked() {
    // The secondary needs `hollow`. Once a binding has failed that need, the search lists only
    // the objects that state it (and are candidates), instead of walking every object near
    // the main: while there are at most 1024 of them (`only_promising`'s cap). Above that,
    // listing would cost more than walking, and it walks. The verdict is the same either way;
    // only the work differs, which a verdict cannot show.
    let o = ontology(vec![
        set_beside()
            .topology(r(MAIN), "S")
            .need("hollow", r(SECONDARY)),
    ]);
    let tried = |hollow: usize| {
        let n = 1100;
        let mut objects = vec![
            r#"{"id": "table"}"#.to_string(),
            r#"{"id": "m", "on": "table"}"#.to_string(),
        ];
        // The first objects of the neighbourhood state nothing; the last `hollow` state it.
        objects.extend((0..n).map(|i| {
            let attributes = if i >= n - hollow {
                r#", "attributes": ["hollow"]"#
            } else {
                ""
            };
            format!(r#"{{"id": "o{i:04}", "on": "table"{attributes}}}"#)
        }));
        let s = scene(&format!(
            r#"{{"name": "cap", "objects": [{}]}}"#,
            objects.join(", ")
        ));
        let v = afford_one(&o, &s, &Query::main("m"), ActionId(0)).expect("valid");
        assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
        v.bindings_tried()
    };
    let (at_cap, over_cap) = (tried(1024), tried(1025));
    assert!(
        at_cap <= 5,
        "1024 stated: listed, so few tried; tried {at_cap}"
    );
    assert!(
        over_cap >= 50,
        "1025 stated: walked, so the unstated are tried; tried {over_cap}"
    );
}

/// A table with a box, a lid on the box, and a cup beside the box.
const LIDDED_BOX: &str = r#"{"name": "lidded box", "objects": [
    {"id": "table"},
    {"id": "box", "on": "table"},
    {"id": "lid", "on": "box"},
    {"id": "cup", "on": "table"}],
    "touches": [["cup", "box"]]}"#;

#[test]
fn a_row_between_a_role_and_another_roles_support_is_tested() {
    // `primary support(main) : T`: the primary must touch what the main stands on. Only a role
    // and its own support touch by construction.
    let o = ontology(vec![spec("lean").roles(&[HAND, MAIN, PRIMARY]).rows(&[
        (r(HAND), r(MAIN), "N T N"),
        (r(MAIN), sup(MAIN), "T T T"),
        (r(PRIMARY), sup(MAIN), "T T T"),
    ])]);
    let s = scene(LIDDED_BOX);
    let (kind, reason) = verdict_of(&o, &s, &Query::main("cup").with_primary("lid"), "lean");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(
        reason.contains("`lid` (primary)") && reason.contains("`table`"),
        "{reason}"
    );
    let (kind, reason) = verdict_of(&o, &s, &Query::main("cup").with_primary("box"), "lean");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
}

#[test]
fn a_role_that_is_not_moved_may_be_a_root_and_rest_on_the_world() {
    // `primary support(primary) : T` holds by construction, for the table (on the world) too:
    // setting something down on the table is not denied because the table stands on nothing.
    let o = ontology(vec![spec("set down").roles(&[HAND, MAIN, PRIMARY]).rows(
        &[
            (r(HAND), r(MAIN), "N T N"),
            (r(MAIN), sup(MAIN), "T T T"),
            (r(PRIMARY), sup(PRIMARY), "T T T"),
            (r(MAIN), r(PRIMARY), "N N T"),
        ],
    )]);
    let s = scene(LIDDED_BOX);
    let (kind, reason) = verdict_of(
        &o,
        &s,
        &Query::main("lid").with_primary("table"),
        "set down",
    );
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
}

#[test]
fn a_row_starting_absent_makes_no_claim_on_the_first_keyframe() {
    // Both roles are bound (other rows start present), but their own row starts with `A`: the
    // precondition says nothing about whether they touch.
    let o = ontology(vec![spec("appear").roles(&[HAND, MAIN, PRIMARY]).rows(&[
        (r(HAND), r(MAIN), "N T N"),
        (r(MAIN), sup(MAIN), "T T T"),
        (r(PRIMARY), sup(PRIMARY), "T T T"),
        (r(MAIN), r(PRIMARY), "A N T"),
    ])]);
    let s = scene(LIDDED_BOX);
    for primary in ["box", "table"] {
        let q = Query::main("cup").with_primary(primary);
        let (kind, reason) = verdict_of(&o, &s, &q, "appear");
        assert_eq!(kind, VerdictKind::Permitted, "{primary}: {reason}");
    }
}

#[test]
fn equality_lets_two_roles_share_an_object_whichever_way_it_is_written() {
    // `secondary == primary`, the primary given: the secondary, bound later, may be it.
    for (a, b) in [(PRIMARY, SECONDARY), (SECONDARY, PRIMARY)] {
        let o = ontology(vec![
            spec("put back")
                .roles(&[HAND, MAIN, PRIMARY, SECONDARY])
                .rows(&[
                    (r(HAND), r(MAIN), "N T T N"),
                    (r(MAIN), r(PRIMARY), "T N N T"),
                ])
                .require(Relation::Same, r(a), r(b), true),
        ]);
        let q = Query::main("cup").with_primary("box");
        let (kind, reason) = verdict_of(&o, &example_scene("scene1"), &q, "put back");
        assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    }
}

#[test]
fn a_constraint_between_the_main_and_its_own_support_is_tested() {
    // Both sides are the main's slot, bound at the first step: the test runs there.
    let o = ontology(vec![spec("hover").roles(&[HAND, MAIN]).require(
        Relation::Touching,
        r(MAIN),
        sup(MAIN),
        false,
    )]);
    let (kind, reason) = verdict_of(&o, &scene(LIDDED_BOX), &Query::main("cup"), "hover");
    assert_eq!(kind, VerdictKind::Denied, "{reason}");
    assert!(
        reason.contains("`cup`") && reason.contains("`table`"),
        "{reason}"
    );
}

#[test]
fn a_row_on_a_roles_support_does_not_draw_the_role_from_what_it_touches() {
    // `main support(primary) : T`: what the primary stands on touches the main, not the
    // primary itself. The plate does not touch the cup, but its table does.
    let o = ontology(vec![spec("beside").roles(&[HAND, MAIN, PRIMARY]).rows(&[
        (r(HAND), r(MAIN), "N T N"),
        (r(MAIN), sup(MAIN), "T T T"),
        (r(MAIN), sup(PRIMARY), "T T T"),
    ])]);
    let s = scene(
        r#"{"name": "plate", "objects": [{"id": "table"}, {"id": "cup", "on": "table"},
            {"id": "plate", "on": "table"}]}"#,
    );
    let (kind, reason) = verdict_of(&o, &s, &Query::main("cup"), "beside");
    assert_eq!(kind, VerdictKind::Permitted, "{reason}");
    assert!(reason.contains("primary `plate`"), "{reason}");
}

#[test]
fn compact_json_leaves_out_what_only_people_read() {
    // A permitted verdict, compact: no name, no reason, no primitives; full: all three.
    let ontology = secc::shipped().clone();
    let scene1 = example_scene("scene1");
    let push = ontology.action_named("push").expect("shipped").id;
    let v = afford_one(&ontology, &scene1, &Query::main("cup"), push).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let keys = |detail| {
        let json = serde_json::to_value(secc::afford::VerdictJson(&v, detail)).expect("json");
        let object = json.as_object().expect("an object").clone();
        object.keys().cloned().collect::<Vec<_>>()
    };
    // (serde_json's map sorts its keys.)
    assert_eq!(
        keys(secc::afford::Detail::Compact),
        ["action", "binding", "verdict"]
    );
    assert_eq!(
        keys(secc::afford::Detail::Full),
        [
            "action",
            "binding",
            "name",
            "primitives",
            "reason",
            "verdict"
        ]
    );
}

#[test]
fn a_steps_candidates_are_listed_once_and_that_work_is_pinned() {
    // `r` must be single and hollow. The table (first near the main) fails layer 2: only
    // single candidates can beat that, so they are listed once. `o2`, the first of them, is
    // not stated hollow: a better best. From there the walk goes on through the listed
    // candidates in order, o3 .. o9 cut short by the bound, to `o10`, the one stated hollow.
    let o = ontology(vec![
        spec("fill")
            .roles(&[HAND, MAIN, PRIMARY])
            .topology(r(PRIMARY), "S")
            .need("hollow", r(PRIMARY)),
    ]);
    let mut objects = vec![
        r#"{"id": "table"}"#.to_string(),
        r#"{"id": "m", "on": "table"}"#.to_string(),
        r#"{"id": "o1", "on": "table"}"#.to_string(),
        r#"{"id": "o1b", "on": "table"}"#.to_string(),
    ];
    objects.extend((2..10).map(|i| format!(r#"{{"id": "o{i}", "on": "table"}}"#)));
    objects.push(r#"{"id": "o10", "on": "table", "attributes": ["hollow"]}"#.to_string());
    // A wall beside the table: the table is not single.
    objects.push(r#"{"id": "wall"}"#.to_string());
    let json = format!(
        r#"{{"name": "fill", "objects": [{}], "touches": [["o1", "o1b"], ["table", "wall"]]}}"#,
        objects.join(", ")
    );
    let s = scene(&json);
    let v = afford_one(&o, &s, &Query::main("m"), ActionId(0)).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    assert!(v.reason().contains("primary `o10`"), "{}", v.reason());
    // m, the table, o2, o3 .. o9 and o10. The work is pinned: listing again after `o2` would
    // go straight to `o10` (4), and a change either way should be a decision, not a slip.
    assert_eq!(v.bindings_tried(), 11);
}

#[test]
fn a_walk_narrows_its_candidates_at_most_four_times_and_that_work_is_pinned() {
    // With `s` the secondary, the primary's candidates (what touches the table) fail one test
    // later each: c1 touches the main, c2 the secondary, c3 shares the main's support, c4 the
    // secondary's. Each is a new best, and none can narrow the walk (nothing has reached the
    // topology rule). c5 reaches it and fails it (a tower, not single): a fifth new best, which
    // the cap of four lets go, so the walk tries c6 .. c9 and `b` as well. Narrowing a fifth
    // time would list the single candidates after c5 (none) and save those five bindings; the
    // cap bounds how often a walk is listed again, and its work is pinned here.
    let o = ontology(vec![
        spec("lean")
            .roles(&[HAND, MAIN, SECONDARY, PRIMARY])
            .rows(&[
                (r(HAND), r(MAIN), "N T N"),
                (r(MAIN), sup(MAIN), "T T T"),
                (r(MAIN), r(SECONDARY), "T T T"),
                (r(PRIMARY), sup(MAIN), "T T T"),
                (r(MAIN), r(PRIMARY), "N N N"),
                (r(SECONDARY), r(PRIMARY), "N N N"),
            ])
            .require(Relation::Touching, r(SECONDARY), sup(MAIN), false)
            .require(Relation::SameSupport, r(PRIMARY), r(MAIN), false)
            .require(Relation::SameSupport, r(PRIMARY), r(SECONDARY), false)
            .topology(r(PRIMARY), "S"),
    ]);
    // Objects in the order the walks meet them: `s` is the main's first neighbour, the table
    // comes after the candidates, `b` (under `s`) last.
    let mut objects = vec![
        r#"{"id": "shelf"}"#.to_string(),
        r#"{"id": "s", "on": "b"}"#.to_string(),
        r#"{"id": "m", "on": "table"}"#.to_string(),
        r#"{"id": "c1", "on": "table"}"#.to_string(),
        r#"{"id": "c2", "on": "table"}"#.to_string(),
        r#"{"id": "c3", "on": "table"}"#.to_string(),
        r#"{"id": "c4", "on": "b"}"#.to_string(),
    ];
    objects.extend((5..10).map(|i| format!(r#"{{"id": "c{i}", "on": "shelf"}}"#)));
    objects.push(r#"{"id": "table"}"#.to_string());
    objects.push(r#"{"id": "b", "on": "table"}"#.to_string());
    let mut touches = vec![
        r#"["s", "m"]"#.to_string(),
        r#"["c1", "m"]"#.to_string(),
        r#"["c2", "s"]"#.to_string(),
        r#"["c4", "table"]"#.to_string(),
    ];
    touches.extend((5..10).map(|i| format!(r#"["c{i}", "table"]"#)));
    let json = format!(
        r#"{{"name": "lean", "objects": [{}], "touches": [{}]}}"#,
        objects.join(", "),
        touches.join(", ")
    );
    let s = scene(&json);
    let v = afford_one(&o, &s, &Query::main("m"), ActionId(0)).expect("valid");
    assert_eq!(v.kind(), VerdictKind::Denied, "{}", v.reason());
    assert!(v.reason().contains("`c5`"), "{}", v.reason());
    // A fifth narrowing (or no cap at all) tries 10.
    assert_eq!(v.bindings_tried(), 15, "{}", v.reason());
}
