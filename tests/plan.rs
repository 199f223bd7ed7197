//! Layer 3: plans on the shaped example scenes, their outputs (lwr, JSON, KRL) and their
//! verification by simulated execution.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use secc::afford::{ActionVerdict, Engine, Query, VerdictKind};
use secc::ontology::Ontology;
use secc::plan::{self, Agreement, KrlOptions, Plan, PlanError, PlanOptions, Step};
use secc::scene::Scene;
use secc::tables::ONTOLOGY;

fn example(name: &str) -> Scene {
    let path = format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scene::from_path(std::path::Path::new(&path)).expect("a valid example scene")
}

fn verdict<'a>(
    engine: &Engine<'a>,
    scene: &'a Scene,
    query: &Query,
    action: &str,
) -> ActionVerdict<'a> {
    let id = engine
        .ontology()
        .action_named(action)
        .expect("a shipped action")
        .id;
    let v = engine.afford_one(scene, query, id).expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    v
}

/// The shipped ontology's verdict, which must be permitted.
fn permitted<'a>(scene: &'a Scene, query: &Query, action: &str) -> ActionVerdict<'a> {
    let engine = Engine::new(&ONTOLOGY).expect("the shipped ontology prepares");
    verdict(&engine, scene, query, action)
}

fn scene2_pick_and_place() -> Query {
    Query::main("apple")
        .with_primary("green_plate")
        .with_secondary("blue_plate")
}

/// A plan with the exact contact cones as the reasoner.
// `PlanError` holds a located scene error (its place included): large, and rare.
#[allow(clippy::result_large_err)]
fn with_contacts(scene: &Scene, v: &ActionVerdict) -> Result<Plan, PlanError> {
    let world = plan::World::from_scene(scene);
    let contacts = plan::ContactCones::default();
    plan::plan_in(
        &world,
        scene,
        &ONTOLOGY,
        v,
        &contacts,
        &PlanOptions::default(),
    )
}

fn plan_and_verify(ontology: &Ontology, scene: &Scene, query: &Query, action: &str) -> Plan {
    let engine = Engine::new(ontology).expect("the ontology prepares");
    let v = verdict(&engine, scene, query, action);
    let plan = plan::plan(scene, ontology, &v, &PlanOptions::default())
        .unwrap_or_else(|e| panic!("{action}: {e}"));
    let verification = plan::verify(scene, ontology, v.action(), &plan).expect("the plan replays");
    println!("{}\n{}", plan.to_lwr(), verification.render());
    assert!(verification.passed(), "{}", verification.render());
    plan
}

#[test]
fn pick_and_place_in_scene2() {
    let scene = example("scene2_shapes");
    plan_and_verify(
        &ONTOLOGY,
        &scene,
        &scene2_pick_and_place(),
        "pick and place",
    );
}

#[test]
fn push_in_scene1() {
    let scene = example("scene1_shapes");
    plan_and_verify(&ONTOLOGY, &scene, &Query::main("box"), "push");
}

#[test]
fn put_on_top_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("apple")
        .with_primary("red_pedestal")
        .with_secondary("box");
    plan_and_verify(&ONTOLOGY, &scene, &q, "put on top");
}

#[test]
fn take_down_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("apple").with_primary("red_pedestal");
    plan_and_verify(&ONTOLOGY, &scene, &q, "take down");
}

#[test]
fn push_together_in_scene3() {
    let scene = example("scene3_shapes");
    let q = Query::main("red_pedestal").with_secondary("knife_holder");
    let plan = plan_and_verify(&ONTOLOGY, &scene, &q, "push together");
    // The push ends with the pedestal at the knife holder: the hand moved by exactly the gap.
    let Step::Move { transform, .. } = &plan.steps[1] else {
        panic!("step 2 is the push");
    };
    assert_eq!(*transform, secc::ontology::Transform::PushTo);
}

/// Push down: off a 2 cm board the orange lands while the hand still touches it; off the 15 cm
/// pedestal the apple falls away from the hand before it lands. The ontology's SEC has the main
/// leave, land and part from the hand as one change, which both replays give (in two steps).
#[test]
fn push_down_verifies_off_a_low_step_and_a_tall_one() {
    let scene = example("scene3_shapes");
    let q = Query::main("orange").with_primary("board");
    let plan = plan_and_verify(&ONTOLOGY, &scene, &q, "push down");
    let Step::Move { transform, .. } = &plan.steps[1] else {
        panic!("step 2 is the push");
    };
    assert_eq!(*transform, secc::ontology::Transform::Push);

    let scene = example("scene1_shapes");
    let v = permitted(
        &scene,
        &Query::main("apple").with_primary("red_pedestal"),
        "push down",
    );
    let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("a plan");
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(verification.passed(), "{}", verification.render());
    // hand–main, main–primary, main–table: the apple leaves the pedestal, then lands as the hand
    // lets go.
    use secc::ontology::Cell::{N, T};
    assert_eq!(
        verification.observed,
        [vec![N, T, T, N], vec![T, T, N, N], vec![N, N, N, T]]
    );
}

#[test]
fn every_format_renders_with_file_names() {
    let (_, plan) = pick_and_place();
    let krl = KrlOptions::default();
    let names = |f| -> Vec<String> {
        let r = plan.render(f, &krl).expect("renders");
        r.files.into_iter().map(|(n, _)| n).collect()
    };
    assert_eq!(names(plan::Format::Lwr), ["secc_pick_and_place.lwr"]);
    assert_eq!(names(plan::Format::Json), ["secc_pick_and_place.json"]);
    assert_eq!(
        names(plan::Format::Krl),
        ["secc_pick_and_place.src", "secc_pick_and_place.dat"]
    );
    assert_eq!(plan::Format::from_name("krl"), Some(plan::Format::Krl));
    assert_eq!(plan::Format::from_name("kuka"), None);
}

#[test]
fn a_plan_that_stops_short_fails_verification() {
    let (scene, mut plan) = pick_and_place();
    // The approach ends at its pre-contact pose: the hand never reaches the apple.
    let Step::Move { poses, .. } = &mut plan.steps[0] else {
        panic!("step 1 is the approach");
    };
    let n = poses.len();
    poses[n - 1] = poses[n - 2];
    let action = ONTOLOGY.action_named("pick and place").expect("shipped");
    let verification = plan::verify(&scene, &ONTOLOGY, action, &plan).expect("replays");
    assert!(!verification.passed());
    assert_eq!(
        verification.problems,
        ["grasp(main): the hand does not touch `apple`"]
    );
    // Nothing moves: the apple stays on the green plate throughout.
    assert_eq!(verification.observed[1], [secc::ontology::Cell::T]);
    assert!(verification.render().contains("problem: grasp(main)"));
}

#[test]
fn a_plan_for_another_scene_is_not_verified() {
    let (_, plan) = pick_and_place();
    let other = example("scene1_shapes");
    let action = ONTOLOGY.action_named("pick and place").expect("shipped");
    let err = plan::verify(&other, &ONTOLOGY, action, &plan).expect_err("no green plate");
    assert!(matches!(err, PlanError::UnknownObject { .. }), "{err}");
}

#[test]
fn a_scene_without_shapes_cannot_be_planned() {
    let scene = example("scene1");
    let v = permitted(&scene, &Query::main("box"), "push");
    let err = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect_err("no shapes");
    assert_eq!(err.to_string(), "object `box` (main) has no shape or pose");
}

#[test]
fn bad_options_are_rejected() {
    let scene = example("scene2_shapes");
    let v = permitted(&scene, &scene2_pick_and_place(), "pick and place");
    let options = PlanOptions {
        step: 0.05,
        ..PlanOptions::default()
    };
    let err = plan::plan(&scene, &ONTOLOGY, &v, &options).expect_err("steps over 1 cm");
    assert_eq!(
        err.to_string(),
        "option `step` is 0.05, expected at most 0.01 (1 cm)"
    );
}

/// The cup touches the box; the 8 cm hand fits only beside the box, pushing the cup along the
/// box's face (±y). The sampled-cloud reasoner's cone around the contact, tilted a few degrees
/// by normal noise, calls exactly those directions blocked; the planner still tries them last
/// and the swept collision check accepts one. The exact contact cones plan it too.
#[test]
fn push_apart_in_scene1() {
    let scene = example("scene1_shapes");
    let q = Query::main("cup")
        .with_primary("box")
        .with_secondary("red_pedestal");
    let v = permitted(&scene, &q, "push apart");
    let by_points = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default())
        .expect("the default reasoner's blocked-but-clear direction passes the collision check");
    for plan in [
        by_points,
        with_contacts(&scene, &v).expect("a plan with the exact contact cones"),
    ] {
        let Step::Move { poses, .. } = &plan.steps[1] else {
            panic!("step 2 is the push");
        };
        // The push runs along the box's face, away from neither side of it.
        let (start, end) = (plan.steps[0].poses()[1].pos, poses[0].pos);
        assert!((end[0] - start[0]).abs() < 1e-3, "{start:?} -> {end:?}");
        let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
        assert!(verification.passed(), "{}", verification.render());
    }
}

fn pick_and_place() -> (Scene, Plan) {
    let scene = example("scene2_shapes");
    let plan = plan_and_verify(
        &ONTOLOGY,
        &scene,
        &scene2_pick_and_place(),
        "pick and place",
    );
    (scene, plan)
}

#[test]
fn lwr_round_trip() {
    let (_, plan) = pick_and_place();
    let text = plan.to_lwr();
    assert!(text.contains("\naction pick_and_place\n"));
    assert!(text.contains(&format!("\nsecc {}\n", env!("CARGO_PKG_VERSION"))));
    assert!(text.contains("\nbind main apple\n"));
    let back = Plan::from_lwr(&text).expect("the script reads back");
    assert_eq!(back, plan);
    assert_eq!(back.to_lwr(), text);
}

#[test]
fn lwr_errors_name_line_and_column() {
    let (_, plan) = pick_and_place();
    let text = plan.to_lwr();
    let line = text
        .lines()
        .position(|l| l.starts_with("move main lift"))
        .expect("a lift line")
        + 1;
    let broken = text.replace("move main lift pos", "move main lift pose");
    let err = Plan::from_lwr(&broken).expect_err("`pose` is no keyword");
    assert_eq!(err.to_string(), "expected `pos`, found `pose`");
    assert_eq!(err.line_column(), Some((line, 16)));
    let unbound = text.replace("grasp main", "grasp load");
    let err = Plan::from_lwr(&unbound).expect_err("`load` is not bound");
    assert!(
        matches!(err, PlanError::LwrUnbound { ref role, column: 7, .. } if role == "load"),
        "{err}"
    );
    assert_eq!(err.to_string(), "role `load` is not bound by a `bind` line");
    let bad_quat = text.replace("grasp main", "home pos 0 0 1 quat 0 1 0 1");
    assert!(matches!(
        Plan::from_lwr(&bad_quat),
        Err(PlanError::LwrQuaternion { .. })
    ));
    let headless = text.replace("\naction pick_and_place\n", "\n");
    assert!(matches!(
        Plan::from_lwr(&headless),
        Err(PlanError::LwrMissingHeader {
            field: "action",
            ..
        })
    ));
    let transform = text.replace("move main lift", "move main lfit");
    let err = Plan::from_lwr(&transform).expect_err("no transform `lfit`");
    assert!(
        err.to_string()
            .contains("expected a transform (approach, lift,"),
        "{err}"
    );
}

#[test]
fn damaged_lwr_scripts_give_errors_not_panics() {
    let (_, plan) = pick_and_place();
    let text = plan.to_lwr();
    let tokens: Vec<&str> = text.split_whitespace().collect();
    // Every script cut short after any token, and with any token dropped, reads or errs.
    for i in 0..tokens.len() {
        let cut = tokens[..i].join(" ");
        let _ = Plan::from_lwr(&cut);
        let mut dropped = tokens.clone();
        dropped.remove(i);
        let _ = Plan::from_lwr(&dropped.join("\n"));
    }
    let zero_hand = text.replace("hand box 0.04", "hand box 0");
    let err = Plan::from_lwr(&zero_hand).expect_err("a hand of no size");
    assert!(err.to_string().contains("a length > 0"), "{err}");
}

#[test]
fn json_round_trip() {
    let (_, plan) = pick_and_place();
    let json = plan.to_json();
    let back: Plan = serde_json::from_str(&json).expect("the JSON reads back");
    assert_eq!(back, plan);
    assert!(json.contains("\"primitive\": \"move\""));
    assert!(json.contains("\"transform\": \"place_on_top\""));
}

/// `DECL E6POS Pn = {X .., Y .., Z .., A .., B .., C ..}` -> (n, [x y z a b c]).
fn e6pos(line: &str) -> (usize, [f64; 6]) {
    let rest = line.strip_prefix("DECL E6POS P").expect("an E6POS line");
    let (n, rest) = rest.split_once(" = {").expect("` = {`");
    let body = rest.strip_suffix('}').expect("a closing brace");
    // X Y Z A B C come first; S, T and the external axes follow.
    let mut v = [0.0; 6];
    for (i, (part, name)) in body
        .split(", ")
        .zip(["X", "Y", "Z", "A", "B", "C"])
        .enumerate()
    {
        let (key, value) = part.split_once(' ').expect("`KEY value`");
        assert_eq!(key, name);
        v[i] = value.parse().expect("a number");
    }
    (n.parse().expect("a point number"), v)
}

#[test]
fn krl_structure_and_angles() {
    let (_, plan) = pick_and_place();
    let options = KrlOptions {
        speed: 0.25,
        ..KrlOptions::default()
    };
    let krl = plan.to_krl(&options).expect("a KRL program");
    assert_eq!(krl.name, "secc_pick_and_place");
    let src: Vec<&str> = krl.src.lines().collect();
    assert_eq!(
        &src[..3],
        ["&ACCESS RVP", "&REL 1", "DEF secc_pick_and_place( )"]
    );
    assert_eq!(src.last(), Some(&"END"));
    // The INI fold initialises the motion system before anything moves, and secc's settings
    // come after it (BAS(#INITMOV) resets them).
    let at = |text: &str| {
        src.iter()
            .position(|l| l.trim() == text)
            .unwrap_or_else(|| panic!("no `{text}` in\n{}", krl.src))
    };
    let first_motion = src
        .iter()
        .position(|l| l.starts_with("PTP ") || l.starts_with("LIN "))
        .expect("motions");
    assert!(at(";FOLD INI") < at("BAS(#INITMOV, 0)"));
    assert!(at("BAS(#INITMOV, 0)") < at("BAS(#TOOL, 1)"));
    for set in [
        "BAS(#TOOL, 1)",
        "$BASE = $NULLFRAME",
        "$VEL.CP = 0.25",
        "$VEL_AXIS[1] = 20",
        "$ACC_AXIS[6] = 20",
        "$VEL_EXTAX[1] = 20",
        "$ACC.CP = 1",
        "$VEL.ORI1 = 100",
        "$APO.CDIS = 10",
    ] {
        assert!(at(set) < first_motion, "{set}");
    }
    assert!(at(";ENDFOLD (INI)") < first_motion);
    // HOME first and last; then the plan's start pose point-to-point; LIN for the rest.
    let motions: Vec<&str> = src
        .iter()
        .copied()
        .filter(|l| l.starts_with("PTP ") || l.starts_with("LIN "))
        .collect();
    let poses: Vec<_> = plan.poses().collect();
    assert_eq!(motions.len(), poses.len() + 3);
    assert_eq!(motions[..2], ["PTP XHOME", "PTP P1"]);
    assert_eq!(motions.last(), Some(&"PTP XHOME"));
    // Blending only past the via poses (free space, the planner's clearance above everything).
    let vias: Vec<bool> = plan.steps.iter().flat_map(|s| s.via()).collect();
    assert!(vias.iter().any(|v| *v) && vias.iter().any(|v| !*v));
    for (i, (m, via)) in motions[2..motions.len() - 1].iter().zip(&vias).enumerate() {
        let blend = if *via { " C_DIS" } else { "" };
        assert_eq!(*m, format!("LIN P{}{blend}", i + 2));
    }
    // Each primitive is named in a comment; the gripper opens before the approach, closes on
    // grasp and opens on release, each time after an advance-run stop.
    let switch = |comment: &str, value: &str| {
        let i = at(comment);
        assert_eq!(
            &src[i + 1..i + 4],
            ["WAIT SEC 0", &format!("$OUT[1] = {value}"), "WAIT SEC 0.5"],
            "{comment}"
        );
    };
    switch("; move(main, approach)", "FALSE");
    switch("; grasp(main)", "TRUE");
    switch("; release(main)", "FALSE");
    assert!(src.contains(&"; move(secondary, place_on_top)"));

    let dat: Vec<&str> = krl.dat.lines().collect();
    // Not PUBLIC: its points are the program's own.
    assert_eq!(
        &dat[..3],
        ["&ACCESS RVP", "&REL 1", "DEFDAT secc_pick_and_place"]
    );
    assert_eq!(dat.last(), Some(&"ENDDAT"));
    let decls: Vec<_> = dat
        .iter()
        .filter(|l| l.starts_with("DECL E6POS"))
        .map(|l| e6pos(l))
        .collect();
    // P1 is the start (the home pose, which the last step also ends at).
    let start = plan.start().expect("a start");
    let expected: Vec<_> = std::iter::once(start).chain(poses).collect();
    assert_eq!(decls.len(), expected.len());
    for ((n, [x, y, z, a, b, c]), (i, pose)) in decls.iter().zip(expected.iter().enumerate()) {
        assert_eq!(*n, i + 1);
        let expected = pose.to_isometry();
        let pos = Vector3::new(*x, *y, *z) / 1000.0;
        assert!((pos - expected.translation.vector).norm() < 1e-6, "P{n}");
        let r = plan::from_abc(*a, *b, *c);
        assert!(r.angle_to(&expected.rotation) < 1e-6, "P{n}: {a} {b} {c}");
    }
    // The first PTP target fixes the arm configuration, and every pose keeps E1.
    assert!(dat[4].contains(", S 2, T 2, E1 0,"), "{}", dat[4]);
    assert!(
        dat.iter()
            .filter(|l| l.starts_with("DECL"))
            .all(|l| l.contains("E1 0"))
    );
}

#[test]
fn krl_outputs_frames_and_names_are_options() {
    let (_, plan) = pick_and_place();
    let options = KrlOptions {
        name: Some("apple_move".to_string()),
        tool: plan::CellFrame::Explicit([0.0, 0.0, 120.0, 0.0, 0.0, 0.0]),
        base: plan::CellFrame::Data(3),
        status: 6,
        turn: 50,
        e1: -12.5,
        blend_mm: 0.0,
        gripper: plan::Gripper {
            close: 3,
            open: 4,
            wait_ms: 0,
            closed_input: Some(7),
            opened_input: None,
        },
        ..KrlOptions::default()
    };
    let krl = plan.to_krl(&options).expect("a KRL program");
    assert_eq!(krl.name, "apple_move");
    let src: Vec<&str> = krl.src.lines().map(str::trim).collect();
    assert!(src.contains(&"$TOOL = {X 0, Y 0, Z 120, A 0, B 0, C 0}"));
    assert!(src.contains(&"BAS(#BASE, 3)"));
    assert!(!krl.src.contains("C_DIS"), "blending is off");
    let grasp = src
        .iter()
        .position(|l| *l == "; grasp(main)")
        .expect("a grasp");
    assert_eq!(
        &src[grasp + 1..grasp + 5],
        [
            "WAIT SEC 0",
            "$OUT[4] = FALSE",
            "$OUT[3] = TRUE",
            "WAIT FOR $IN[7]"
        ]
    );
    assert!(krl.dat.contains(", S 6, T 50, E1 -12.5,"));
    assert!(krl.dat.contains("E1 -12.5, E2 0"));
    // Names: a KRL identifier that is not a keyword (in any case), at most 24 characters.
    for name in [
        "1st",
        "end",
        "End",
        "DEFDAT",
        "lin",
        "a-b",
        "",
        "abcdefghijklmnopqrstuvwxy",
    ] {
        let bad = KrlOptions {
            name: Some(name.to_string()),
            ..KrlOptions::default()
        };
        assert!(
            matches!(plan.to_krl(&bad), Err(PlanError::BadOption { .. })),
            "`{name}`"
        );
    }
    // Nothing out of range is written: no zero or absurd speed, frame or port.
    let out_of_range = [
        KrlOptions {
            speed: 0.00004,
            ..KrlOptions::default()
        },
        KrlOptions {
            speed: 5.0,
            ..KrlOptions::default()
        },
        KrlOptions {
            speed: f64::NAN,
            ..KrlOptions::default()
        },
        KrlOptions {
            axis_percent: 0,
            ..KrlOptions::default()
        },
        KrlOptions {
            tool: plan::CellFrame::Data(17),
            ..KrlOptions::default()
        },
        KrlOptions {
            base: plan::CellFrame::Explicit([1e9, 0.0, 0.0, 0.0, 0.0, 0.0]),
            ..KrlOptions::default()
        },
        KrlOptions {
            e1: 400.0,
            ..KrlOptions::default()
        },
        KrlOptions {
            blend_mm: -1.0,
            ..KrlOptions::default()
        },
        KrlOptions {
            gripper: plan::Gripper {
                closed_input: Some(0),
                ..plan::Gripper::default()
            },
            ..KrlOptions::default()
        },
    ];
    for o in &out_of_range {
        let e = plan.to_krl(o).expect_err("refused");
        assert!(e.is_invalid_input(), "{e}");
    }
    // A base that puts the poses 1e300 m away is refused too.
    let moved: Plan = {
        let mut p = plan.clone();
        for step in &mut p.steps {
            if let Step::Move { poses, .. } | Step::Home { poses } = step {
                for pose in poses {
                    pose.pos[0] += 1e300;
                }
            }
        }
        p
    };
    let e = moved.to_krl(&KrlOptions::default()).expect_err("refused");
    assert!(e.to_string().contains("P1 at 1.000e300 m"), "{e}");
}

#[test]
fn euler_angles_round_trip_and_gimbal_lock() {
    let cases = [
        (10.0, 20.0, 30.0),
        (-170.0, -45.0, 120.0),
        (0.0, 90.0, 0.0),
        (35.0, 90.0, 15.0),
        (35.0, -90.0, 15.0),
        (180.0, 0.0, 180.0),
    ];
    for (a, b, c) in cases {
        let r = plan::from_abc(a, b, c);
        let [a2, b2, c2] = plan::abc(&r);
        assert!(
            plan::from_abc(a2, b2, c2).angle_to(&r) < 1e-9,
            "{a} {b} {c}"
        );
        if b.abs() == 90.0 {
            // Locked: C is 0 and A carries the whole turn about z.
            assert_eq!(c2, 0.0);
            assert!((b2 - b).abs() < 1e-6);
        }
    }
    // -180° is written 180°.
    let [a, _, c] = plan::abc(&plan::from_abc(-180.0, 10.0, -179.9999999999));
    assert_eq!((a, c), (180.0, 180.0));
    // Tool down (180° about x) reads as A 0, B 0, C 180.
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let [a, b, c] = plan::abc(&down);
    assert!(a.abs() < 1e-9 && b.abs() < 1e-9 && (c - 180.0).abs() < 1e-9);
}

#[test]
fn base_frame_maps_every_pose() {
    let scene = example("scene2_shapes");
    let v = permitted(&scene, &scene2_pick_and_place(), "pick and place");
    let base = Isometry3::new(Vector3::new(0.5, -0.2, -0.7), Vector3::z() * 0.3);
    let moved = plan::plan(
        &scene,
        &ONTOLOGY,
        &v,
        &PlanOptions {
            base,
            ..PlanOptions::default()
        },
    )
    .expect("a plan");
    let plain = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("a plan");
    for (m, p) in moved.poses().zip(plain.poses()) {
        let expected = base * p.to_isometry();
        let got = m.to_isometry();
        assert!((got.translation.vector - expected.translation.vector).norm() < 2e-6);
        assert!(got.rotation.angle_to(&expected.rotation) < 1e-6);
    }
    // The replay maps them back: the plan still verifies.
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &moved).expect("replays");
    assert!(verification.passed(), "{}", verification.render());
}

#[test]
fn outputs_are_deterministic() {
    let runs: Vec<(String, String, String)> = (0..3)
        .map(|_| {
            let (_, plan) = pick_and_place();
            let krl = plan.to_krl(&KrlOptions::default()).expect("KRL");
            (plan.to_lwr(), plan.to_json(), krl.src + &krl.dat)
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[1], runs[2]);
}

#[test]
fn denied_verdicts_are_not_planned() {
    let scene = example("scene1_shapes");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let id = ONTOLOGY.action_named("push").expect("shipped").id;
    // The table rests on nothing: it stands on the world and is not moved.
    let v = engine
        .afford_one(&scene, &Query::main("table"), id)
        .expect("a valid query");
    assert_ne!(v.kind(), VerdictKind::Permitted);
    let err = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect_err("denied");
    assert!(matches!(err, PlanError::NotPermitted { .. }), "{err}");
}

#[test]
fn taking_down_onto_the_world_is_refused_for_want_of_a_floor() {
    // The box on the table may be taken down onto what the table stands on, the world, but the
    // scene gives the world no shape: the planner says so rather than dropping it into nothing.
    let scene = example("scene1_shapes");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let id = ONTOLOGY.action_named("take down").expect("shipped").id;
    let v = engine
        .afford_one(&scene, &Query::main("box"), id)
        .expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let err = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect_err("no floor");
    assert!(matches!(err, PlanError::NoSupport { .. }), "{err}");
    assert_eq!(
        err.to_string(),
        "`table` stands on the world, which the scene gives no shape, so \
         `move(primary, place_beside)` has nothing to set down on"
    );
}

#[test]
fn pick_and_place_onto_a_crowded_table_finds_a_free_spot() {
    // The table's middle is taken by a box; the cup, lifted off its plate, goes to the free
    // spot nearest to where it was, clear of the box and the plate.
    let json = r#"{"name": "t", "objects": [
      {"id": "table", "shape": {"box": [0.4, 0.3, 0.02]}, "pose": {"position": [0, 0, -0.02]}},
      {"id": "box", "shape": {"box": [0.06, 0.06, 0.05]}, "pose": {"position": [0, 0, 0.05]}},
      {"id": "plate", "shape": {"cylinder": {"radius": 0.06, "half_height": 0.01}}, "pose": {"position": [0.2, 0, 0.01]}},
      {"id": "cup", "shape": {"cylinder": {"radius": 0.03, "half_height": 0.04}}, "pose": {"position": [0.2, 0, 0.06]}}
    ]}"#;
    let scene = secc::scene::Scene::from_json_str(json, "t.json").expect("a scene");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let id = ONTOLOGY.action_named("pick and place").expect("shipped").id;
    let query = Query::main("cup").with_secondary("table");
    let v = engine
        .afford_one(&scene, &query, id)
        .expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("verifies");
    assert!(verification.passed(), "{}", verification.render());
    // The release pose: over the table, not over the box (|x|, |y| < 0.06 + cup + gap) nor the
    // plate.
    let release = plan
        .poses()
        .map(|p| p.to_isometry().translation.vector)
        .min_by(|a, b| a.z.total_cmp(&b.z))
        .expect("poses");
    let clear_of = |cx: f64, reach: f64| (release.x - cx).abs() > reach || release.y.abs() > reach;
    assert!(clear_of(0.0, 0.06 + 0.03), "over the box: {release:?}");
    assert!(
        (release.x - 0.2).hypot(release.y) > 0.06 + 0.03,
        "over the plate: {release:?}"
    );
    assert!(
        release.x.abs() < 0.4 && release.y.abs() < 0.3,
        "off the table: {release:?}"
    );
}

#[test]
fn pick_and_place_from_the_table_checks_the_table_on_the_world() {
    // The cup stands on the table (a root); its support(primary) is the world, which the
    // replay observes as the floor the table stands on.
    let json = r#"{"name": "t", "objects": [
      {"id": "table", "shape": {"box": [0.4, 0.3, 0.02]}, "pose": {"position": [0, 0, -0.02]}},
      {"id": "cup", "shape": {"cylinder": {"radius": 0.03, "half_height": 0.04}}, "pose": {"position": [-0.2, 0, 0.04]}},
      {"id": "plate", "shape": {"cylinder": {"radius": 0.08, "half_height": 0.01}}, "pose": {"position": [0.15, 0, 0.01]}}
    ]}"#;
    let scene = secc::scene::Scene::from_json_str(json, "t.json").expect("a scene");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let id = ONTOLOGY.action_named("pick and place").expect("shipped").id;
    let v = engine
        .afford_one(&scene, &Query::main("cup"), id)
        .expect("a valid query");
    assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
    let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("verifies");
    assert!(verification.passed(), "{}", verification.render());
    assert!(
        verification.render().contains("(table world)"),
        "{}",
        verification.render()
    );
    // The same from a plan that names only the roles: support(primary) is found as the world.
    let mut roles_only = plan.clone();
    roles_only
        .binding
        .retain(|b| !b.role.starts_with("support("));
    let again = plan::verify(&scene, &ONTOLOGY, v.action(), &roles_only).expect("verifies");
    assert_eq!(again.rows, verification.rows);
    assert!(again.passed(), "{}", again.render());
}

/// A tall block on a table, `walls` walls 1.5 cm from it (as high as the block): the hand
/// (8 cm wide) from above hits any wall, the exact contact cones leave "up" free.
fn walled(walls: &[&str]) -> Scene {
    let mut objects = vec![
        r#"{"id": "table", "shape": {"box": [0.5, 0.5, 0.02]}, "pose": {"position": [0, 0, -0.02]}}"#.to_string(),
        r#"{"id": "block", "shape": {"box": [0.02, 0.02, 0.06]}, "pose": {"position": [0, 0, 0.06]}}"#.to_string(),
    ];
    for w in walls {
        let (x, y, hx, hy) = match *w {
            "east" => (0.045, 0.0, 0.01, 0.1),
            "west" => (-0.045, 0.0, 0.01, 0.1),
            "north" => (0.0, 0.045, 0.03, 0.01),
            _ => (0.0, -0.045, 0.03, 0.01),
        };
        objects.push(format!(
            r#"{{"id": "{w}_wall", "shape": {{"box": [{hx}, {hy}, 0.06]}}, "pose": {{"position": [{x}, {y}, 0.06]}}}}"#
        ));
    }
    let json = format!(
        r#"{{"name": "walled", "tolerance": 0.005, "objects": [{}]}}"#,
        objects.join(", ")
    );
    Scene::from_json_str(&json, "walled.json").expect("a valid scene")
}

#[test]
fn a_colliding_direction_falls_back_to_the_next() {
    let scene = walled(&["east"]);
    let v = permitted(&scene, &Query::main("block"), "grasp");
    let world = plan::World::from_scene(&scene);
    let contacts = plan::ContactCones::default();
    let block = scene.index("block").expect("a block");
    let free = contacts.cones(&world, block, &[]).expect("cones");
    assert!(free.is_free(&Vector3::z()), "up is free for the reasoner");
    let plan = with_contacts(&scene, &v).expect("a plan from another side");
    let approach = plan.steps[0].poses()[1].to_isometry();
    let tool_z = approach.rotation * Vector3::z();
    assert!(tool_z.z > -0.99, "not from above: {tool_z:?}");
    // It comes from the side away from the wall.
    assert!(tool_z.x > 0.0, "{tool_z:?}");
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(verification.passed(), "{}", verification.render());
}

#[test]
fn a_collision_in_every_direction_names_the_objects() {
    let scene = walled(&["east", "west", "north", "south"]);
    let v = permitted(&scene, &Query::main("block"), "grasp");
    let err = with_contacts(&scene, &v).expect_err("no way in");
    let PlanError::Collision {
        step,
        ref primitive,
        ref moving,
        ref obstacle,
        tried,
        ..
    } = err
    else {
        panic!("{err}");
    };
    assert_eq!(
        (step, primitive.as_str(), moving.as_str()),
        (1, "move(main, approach)", "hand")
    );
    assert!(obstacle.ends_with("_wall"), "{err}");
    assert!(tried >= 1);
    assert!(err.to_string().contains(&format!("`{obstacle}`")), "{err}");
}

#[test]
fn a_wrong_sec_fails_verification_readably() {
    let source = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ontology.sec"))
        .expect("the shipped ontology");
    // put on top: the main joins the secondary before it leaves the primary.
    let needle = "        main primary   : T T N N N\n        main secondary : N N N T T\n    }\n    require touching(main, primary), not touching(main, secondary)";
    assert!(source.contains(needle));
    let wrong = source.replace(
        needle,
        &needle
            .replacen("T T N N N", "T T T N N", 1)
            .replacen("N N N T T", "N N T T T", 1),
    );
    let compiled = secc::compile_str(&wrong, "wrong.sec").expect("still a valid ontology");
    let ontology = compiled.ontology;
    let scene = example("scene1_shapes");
    let q = Query::main("apple")
        .with_primary("red_pedestal")
        .with_secondary("box");
    let engine = Engine::new(&ontology).expect("prepares");
    let v = verdict(&engine, &scene, &q, "put on top");
    let plan = plan::plan(&scene, &ontology, &v, &PlanOptions::default()).expect("a plan");
    let verification = plan::verify(&scene, &ontology, v.action(), &plan).expect("replays");
    assert!(!verification.passed());
    assert_eq!(verification.agreement, Agreement::Differs);
    let text = verification.render();
    assert!(text.contains("FAILED"), "{text}");
    let row = text
        .lines()
        .find(|l| l.starts_with("main primary"))
        .expect("the main–primary row");
    assert!(row.contains("T  T  T  N  N"), "{row}");
    assert!(row.contains("T  T  N* N  N"), "{row}");
    let row = text
        .lines()
        .find(|l| l.starts_with("main secondary"))
        .expect("the main–secondary row");
    assert!(row.contains("N  N  N* T  T"), "{row}");
    // The first problem names the first differing row.
    assert_eq!(
        verification.first_problem().as_deref(),
        Some("row `main primary (apple red_pedestal)`: expected T T T N N, observed T T N N N")
    );
}

#[test]
fn a_knife_standing_flush_on_its_holder_is_seen_touching_it() {
    // Two boxes exactly flush (0 mm gap): the scene derives the support with parry's contact
    // query, and the replay must see the same contact (its distance query read 5 cm here).
    let json = r#"{"name": "flush", "objects": [
      {"id": "table", "shape": {"box": [0.3, 0.3, 0.02]}, "pose": {"position": [0.45, -0.2, 0.73]}},
      {"id": "holder", "shape": {"box": [0.05, 0.04, 0.08]}, "pose": {"position": [0.45, -0.2, 0.83]}},
      {"id": "knife", "shape": {"box": [0.015, 0.003, 0.1]}, "pose": {"position": [0.45, -0.2, 1.01]}}
    ]}"#;
    let scene = secc::scene::Scene::from_json_str(json, "flush.json").expect("a scene");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    for action in ["grasp", "punch", "push"] {
        let id = ONTOLOGY.action_named(action).expect("shipped").id;
        let v = engine
            .afford_one(&scene, &Query::main("knife"), id)
            .expect("a valid query");
        assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
        let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
        let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("runs");
        assert!(verification.passed(), "{action}: {}", verification.render());
    }
}

#[test]
fn pour_and_drop_carry_the_load_and_verify() {
    // `examples/scenes/pour_shapes.json`: water (a disc on top of the jug: convex shapes cannot
    // be inside one another) rides with the jug when it is lifted, and the tilt spills it into
    // the bowl — touching the jug still for pour (a stream), falling free for drop.
    let scene = example("pour_shapes");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    for action in ["pour", "drop"] {
        let id = ONTOLOGY.action_named(action).expect("shipped").id;
        let v = engine
            .afford_one(&scene, &Query::main("jug"), id)
            .expect("a valid query");
        assert_eq!(v.kind(), VerdictKind::Permitted, "{}", v.reason());
        let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default())
            .unwrap_or_else(|e| panic!("{action}: {e}"));
        let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("runs");
        assert!(verification.passed(), "{action}: {}", verification.render());
    }
}

/// Every action `afford` permits on every example scene with shapes, every object as main,
/// either plans and verifies, or is refused for a reason the planner found in the geometry: a
/// collision it names, nothing to reach or land on, no free spot, or nothing to set down on (the
/// world). A plan that runs but does not give the action's SEC fails the test.
#[test]
fn every_permitted_action_on_the_example_scenes_plans_and_verifies_or_is_refused_for_a_reason() {
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let (mut verified, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for name in [
        "scene1_shapes",
        "scene2_shapes",
        "scene3_shapes",
        "two_cubes_shapes",
        "boxed_in_shapes",
        "pour_shapes",
    ] {
        let scene = example(name);
        for report in engine.afford_all_mains(&scene).expect("valid") {
            for v in report
                .verdicts
                .iter()
                .filter(|v| v.kind() == VerdictKind::Permitted)
            {
                let what = format!("{name}: {}", v.reason());
                match plan::plan(&scene, &ONTOLOGY, v, &PlanOptions::default()) {
                    Ok(p) => match plan::verify(&scene, &ONTOLOGY, v.action(), &p) {
                        Ok(check) if check.passed() => verified += 1,
                        Ok(check) => failures.push(format!("{what}\n{}", check.render())),
                        Err(e) => failures.push(format!("{what}: verification: {e}")),
                    },
                    Err(
                        PlanError::Collision { .. }
                        | PlanError::NoContact { .. }
                        | PlanError::TooLowToPush { .. }
                        | PlanError::NoRoomToPush { .. }
                        | PlanError::NoPlaceSpot { .. }
                        | PlanError::NoSpotOnTop { .. }
                        | PlanError::NoSupport { .. },
                    ) => refused += 1,
                    Err(e) => failures.push(format!("{what}: {e}")),
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    eprintln!("{verified} verified, {refused} refused");
    assert!(verified >= 150, "{verified} verified, {refused} refused");
}

/// A cube on a table with a tall pole between it and home (issue 10, items 1 and 2).
const POLE_SCENE: &str = r#"{"name": "pole", "objects": [
  {"id": "table", "shape": {"box": [0.3, 0.3, 0.02]}, "pose": {"position": [0, 0, 0.73]}},
  {"id": "cube", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [0.25, 0, 0.78]}},
  {"id": "pole", "shape": {"cylinder": {"radius": 0.02, "half_height": 0.25}},
   "pose": {"position": [0.12, 0, 1.0]}}
]}"#;

#[test]
fn the_move_from_home_goes_over_a_pole_and_a_straight_one_hits_it() {
    let scene = Scene::from_json_str(POLE_SCENE, "pole.json").expect("a scene");
    let v = permitted(&scene, &Query::main("cube"), "punch");
    let mut plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(verification.passed(), "{}", verification.render());
    // The plan starts where it ends: the replay begins at the last home pose.
    let Step::Move { poses, .. } = &mut plan.steps[0] else {
        panic!("step 1 is the approach");
    };
    // Over the pole's top (1.25 m) before coming down to the cube.
    assert!(poses.len() > 2, "no via poses: {poses:?}");
    assert!(poses[0].pos[2] > 1.25 + 0.06, "{poses:?}");
    // Without the via poses the straight line from home runs through the pole.
    let n = poses.len();
    poses.drain(..n - 2);
    let verification = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(!verification.passed());
    assert_eq!(
        verification.problems,
        ["move(main, approach): the hand runs into `pole`, which the action has no role for"],
        "{}",
        verification.render()
    );
    // Scripts read the same from the JSON.
    let json = verification.to_json_value();
    assert_eq!(json["passed"], false);
    assert_eq!(json["first_problem"], verification.problems[0].as_str());
}

/// A knife lying on a table, `height` metres tall.
fn flat_knife(height: f64) -> Scene {
    let json = format!(
        r#"{{"name": "knife", "objects": [
  {{"id": "table", "shape": {{"box": [0.3, 0.3, 0.02]}}, "pose": {{"position": [0, 0, 0.73]}}}},
  {{"id": "knife", "shape": {{"box": [0.1, 0.015, {}]}}, "pose": {{"position": [0, 0, {}]}}}}
]}}"#,
        height / 2.0,
        0.75 + height / 2.0
    );
    Scene::from_json_str(&json, "knife.json").expect("a scene")
}

#[test]
fn a_push_that_would_graze_a_flat_knife_is_refused_and_fails_verification() {
    // The hand pushes with its lower face 1 cm over the table (above the scene's touching
    // tolerance), which is the top of a 1 cm knife.
    let thin = flat_knife(0.01);
    let v = permitted(&thin, &Query::main("knife"), "push");
    match plan::plan(&thin, &ONTOLOGY, &v, &PlanOptions::default()) {
        Err(e @ PlanError::TooLowToPush { .. }) => {
            assert!(e.to_string().contains("it would graze the top"), "{e}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    // A plan made for a 16 mm knife meets its side with 6 mm of the face ...
    let thick = flat_knife(0.016);
    let v = permitted(&thick, &Query::main("knife"), "push");
    let plan = plan::plan(&thick, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let verification = plan::verify(&thick, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(verification.passed(), "{}", verification.render());
    // ... a face covering half the bite (2.5 mm) pushes, less only grazes ...
    for (height, pushes) in [(0.0135, true), (0.012, false)] {
        let knife = flat_knife(height);
        let v = permitted(&knife, &Query::main("knife"), "push");
        let check = plan::verify(&knife, &ONTOLOGY, v.action(), &plan).expect("replays");
        assert_eq!(check.passed(), pushes, "{height}: {}", check.render());
    }
    // ... and replayed on the 1 cm knife only grazes it: the knife does not move.
    let v = permitted(&thin, &Query::main("knife"), "push");
    let verification = plan::verify(&thin, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(!verification.passed(), "{}", verification.render());
    assert_eq!(
        verification.problems,
        [
            "move(main, push): the hand only grazes `knife`: its face is not against a side, \
             so the motion does not push it"
        ],
        "{}",
        verification.render()
    );
}

#[test]
fn an_obstacle_the_transit_cannot_avoid_is_named() {
    // A cube under a roof on two walls: every approach comes down from the clearance height
    // through the roof.
    let json = r#"{"name": "roof", "objects": [
      {"id": "table", "shape": {"box": [0.4, 0.4, 0.02]}, "pose": {"position": [0, 0, 0.73]}},
      {"id": "cube", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [0, 0, 0.78]}},
      {"id": "wall_a", "shape": {"box": [0.02, 0.3, 0.06]}, "pose": {"position": [-0.3, 0, 0.81]}},
      {"id": "wall_b", "shape": {"box": [0.02, 0.3, 0.06]}, "pose": {"position": [0.3, 0, 0.81]}},
      {"id": "roof", "shape": {"box": [0.32, 0.3, 0.01]}, "pose": {"position": [0, 0, 0.88]}}
    ]}"#;
    let scene = Scene::from_json_str(json, "roof.json").expect("a scene");
    let v = permitted(&scene, &Query::main("cube"), "punch");
    let err = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect_err("refused");
    let PlanError::Collision {
        ref obstacle,
        ref moving,
        segment,
        depth_mm,
        ..
    } = err
    else {
        panic!("{err}");
    };
    assert_eq!(
        (obstacle.as_str(), moving.as_str()),
        ("roof", "hand"),
        "{err}"
    );
    // The approach's second segment (the descent; the first goes to above the cube), found
    // at the first sample deeper than the 1 mm allowance: at most one 1 cm step deeper.
    assert_eq!(segment, 2, "{err}");
    assert!(depth_mm > 1.0 && depth_mm <= 11.0, "{err}");
    assert!(
        err.to_string()
            .starts_with("step 1 `move(main, approach)`, segment 2: the hand runs "),
        "{err}"
    );
    assert!(!err.is_invalid_input());
}

#[test]
fn an_object_the_hand_carries_into_an_obstacle_fails_verification() {
    // The pick and place of scene2 lifts the apple (radius 4 cm) to z 1.08 and carries it to
    // x -0.3; a low bar across its path at x 0, z 1.03-1.07, is below the hand but in the
    // apple's way.
    let (_, plan) = pick_and_place();
    let path = format!(
        "{}/examples/scenes/scene2_shapes.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).expect("the example");
    let bar = r#"{"id": "bar", "shape": {"box": [0.01, 0.3, 0.02]}, "pose": {"position": [0, 0, 1.05]}},
    {"id": "table""#;
    let with_bar = text.replacen(r#"{"id": "table""#, bar, 1);
    let scene = Scene::from_json_str(&with_bar, "bar.json").expect("a scene");
    let action = ONTOLOGY.action_named("pick and place").expect("shipped");
    let verification = plan::verify(&scene, &ONTOLOGY, action, &plan).expect("replays");
    assert!(!verification.passed());
    assert!(
        verification.problems.iter().any(|p| p
            == "move(secondary, place_on_top): `apple`, which the hand moves, runs into `bar`, \
                which the action has no role for"),
        "{}",
        verification.render()
    );
}

/// The rows a verification compares, as `roles (objects)`.
fn observed_rows(v: &plan::Verification) -> Vec<String> {
    v.rows
        .iter()
        .map(|r| format!("{} ({})", r.roles, r.objects))
        .collect()
}

/// Verification pins its agreement and compares every row it can observe: support rows (the
/// primary's support, which the scene names, not the binding) included, rows of robot roles
/// other than the hand left out with the reason.
#[test]
fn verification_observes_support_rows_and_skips_only_robot_roles() {
    let scene2 = example("scene2_shapes");
    let engine = Engine::new(&ONTOLOGY).expect("prepares");
    let v = verdict(&engine, &scene2, &scene2_pick_and_place(), "pick and place");
    let plan = plan::plan(&scene2, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let check = plan::verify(&scene2, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert_eq!(check.agreement, Agreement::Exact, "{}", check.render());
    // The two SECs side by side, each column as wide as its longest entry.
    assert_eq!(
        check.render(),
        "verification of `pick and place`: passed
SEC: matches
row                                           expected         observed
hand main (hand apple)                        N  T  T  T  N    N  T  T  T  N
main primary (apple green_plate)              T  T  N  N  N    T  T  N  N  N
main secondary (apple blue_plate)             N  N  N  T  T    N  N  N  T  T
primary support(primary) (green_plate table)  T  T  T  T  T    T  T  T  T  T
"
    );
    assert_eq!(check.to_json_value()["agreement"], "exact");
    assert_eq!(
        observed_rows(&check),
        [
            "hand main (hand apple)",
            "main primary (apple green_plate)",
            "main secondary (apple blue_plate)",
            "primary support(primary) (green_plate table)",
        ]
    );
    assert!(check.skipped.is_empty(), "{:?}", check.skipped);

    // take down: the main's new support is the primary's support, seen one change at a time.
    let scene1 = example("scene1_shapes");
    let v = verdict(
        &engine,
        &scene1,
        &Query::main("apple").with_primary("red_pedestal"),
        "take down",
    );
    let plan = plan::plan(&scene1, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let check = plan::verify(&scene1, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert_eq!(check.agreement, Agreement::Refined, "{}", check.render());
    assert_eq!(
        check.render(),
        "verification of `take down`: passed
SEC: matches (simultaneous changes observed one after another)
row                                  expected      observed
hand main (hand apple)               N  T  T  N    N  T  T  T  N
main primary (apple red_pedestal)    T  T  N  N    T  T  N  N  N
main support(primary) (apple table)  N  N  T  T    N  N  N  T  T
expected 4 keyframes, observed 5
"
    );
    assert_eq!(check.to_json_value()["agreement"], "refined");
    assert_eq!(
        observed_rows(&check),
        [
            "hand main (hand apple)",
            "main primary (apple red_pedestal)",
            "main support(primary) (apple table)",
        ]
    );
    assert!(check.passed());
    // A plan that names only the roles (an lwr script written by hand) still has the support
    // row checked: the support is what the scene puts under the primary.
    let mut roles_only = plan.clone();
    roles_only
        .binding
        .retain(|b| !b.role.starts_with("support("));
    assert_eq!(roles_only.binding.len(), 2);
    let again = plan::verify(&scene1, &ONTOLOGY, v.action(), &roles_only).expect("replays");
    assert_eq!(observed_rows(&again), observed_rows(&check));
    assert_eq!(again.agreement, Agreement::Refined);

    // cut: the tool is the robot's, so its rows are not observed; the hand is not the tool.
    let v = verdict(&engine, &scene1, &Query::main("apple"), "cut");
    let plan = plan::plan(&scene1, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let check = plan::verify(&scene1, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert_eq!(
        observed_rows(&check),
        ["main support(main) (apple red_pedestal)"]
    );
    assert_eq!(
        check.skipped,
        [
            "hand tool: `tool` is brought by the robot",
            "tool main: `tool` is brought by the robot",
        ]
    );
    assert_eq!(check.agreement, Agreement::Exact);
}

/// The replay sees touching as the scene does: a cube resting 4 mm above a table touches it
/// under the scene's 5 mm tolerance, so the push's `main support(main)` row starts T in the
/// replay too (at the 2 mm default it would read N, and the plan would fail).
#[test]
fn verification_touches_within_the_scenes_tolerance() {
    let json = r#"{"name": "gap", "objects": [
      {"id": "table", "shape": {"box": [0.3, 0.3, 0.02]}, "pose": {"position": [0, 0, 0.73]}},
      {"id": "cube", "shape": {"box": [0.03, 0.03, 0.03]}, "pose": {"position": [0.1, 0, 0.784]}}
    ]}"#;
    let scene = Scene::from_json_str(json, "gap.json").expect("valid");
    assert_eq!(scene.tolerance(), 0.005);
    let v = permitted(&scene, &Query::main("cube"), "push");
    let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let check = plan::verify(&scene, &ONTOLOGY, v.action(), &plan).expect("replays");
    assert!(check.passed(), "{}", check.render());
    let strict = plan::VerifyOptions::default();
    assert_eq!(strict.tolerance, 0.002);
    let world = plan::World::from_scene(&scene);
    let at_2mm =
        plan::verify_in(&world, &scene, &ONTOLOGY, v.action(), &plan, &strict).expect("replays");
    assert!(!at_2mm.passed(), "{}", at_2mm.render());
    // Cells that differ are starred; the legend says so.
    assert_eq!(
        at_2mm.render(),
        "verification of `push`: FAILED
SEC: differs
row                              expected   observed
hand main (hand cube)            N  T  N    N  T  T* N*
main support(main) (cube table)  T  T  T    N* N* T  T*
hand support(main) (hand table)  N  N  N    N  N  N  N*
expected 3 keyframes, observed 4
* observed cell differs from the expected one
"
    );

    // The replay allows what the planner allowed.
    let options = PlanOptions {
        penetration: 0.004,
        ..PlanOptions::default()
    };
    let replay = plan::VerifyOptions::for_plan(&scene, &options);
    assert_eq!(
        replay,
        plan::VerifyOptions {
            tolerance: 0.005,
            step: 0.01,
            penetration: 0.004,
        }
    );
}

/// The replay's trace (what `secc report` draws on the path): every change of an observed row,
/// in order, each where the TCP was when it happened.
#[test]
fn the_trace_lists_each_sec_change_where_it_happened() {
    let scene = example("scene2_shapes");
    let v = permitted(&scene, &scene2_pick_and_place(), "pick and place");
    let plan = plan::plan(&scene, &ONTOLOGY, &v, &PlanOptions::default()).expect("plans");
    let world = plan::World::from_scene(&scene);
    let options = plan::VerifyOptions::for_plan(&scene, &PlanOptions::default());
    let (check, changes) =
        plan::verify_traced(&world, &scene, &ONTOLOGY, v.action(), &plan, &options)
            .expect("replays");
    assert!(check.passed(), "{}", check.render());
    // Rows: 0 hand–main, 1 main–primary, 2 main–secondary; the grasp, the lift, the landing
    // and the release, in that order (row 3, the primary on the table, never changes).
    let seen: Vec<(usize, String, String)> = changes
        .iter()
        .map(|c| (c.row, c.from.to_string(), c.to.to_string()))
        .collect();
    let want = [(0, "N", "T"), (1, "T", "N"), (2, "N", "T"), (0, "T", "N")];
    let want: Vec<(usize, String, String)> = want
        .iter()
        .map(|&(r, a, b)| (r, a.to_string(), b.to_string()))
        .collect();
    assert_eq!(seen, want);
    // Positions are in the plan's base frame, here the scene's. The hand touches the apple at
    // the apple, and lets go of it over the blue plate.
    let at = |id: &str| {
        let o = scene.index(id).expect("in the scene");
        scene.object(o).pose.expect("a pose").translation.vector
    };
    let grasp = Vector3::from(changes[0].at);
    let release = Vector3::from(changes[3].at);
    assert!((grasp - at("apple")).xy().norm() < 0.05, "{grasp:?}");
    assert!(
        (release - at("blue_plate")).xy().norm() < 0.05,
        "{release:?}"
    );
    // The apple leaves the green plate above it, and lands on the blue one.
    assert!(
        (Vector3::from(changes[1].at) - at("green_plate"))
            .xy()
            .norm()
            < 0.05
    );
    assert!(
        (Vector3::from(changes[2].at) - at("blue_plate"))
            .xy()
            .norm()
            < 0.05
    );
}
