//! Real single-view clouds (PCL's mug scene, `tests/data/real/`, see its README): read as PCL
//! writes them, up from the data, segmented, supports and free directions right, and the
//! figures of an independent segmentation (Open3D's, `mug.seg.json`) reproduced.

use std::path::PathBuf;

use nalgebra::{Point3, Vector3};
use secc::cloud::{CloudWarning, LabelNames, LabelledCloud, ReadOptions, read_path_with};
use secc::geometry::{ReasonerConfig, reason};
use secc::scene::{CloudOptions, Scene};
use secc::segment::{Facing, PlaneOptions, SegmentOptions, UpSource, estimate_up, segment};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real")
        .join(name)
}

fn read(name: &str, require_labels: bool) -> LabelledCloud {
    let options = ReadOptions {
        label_field: None,
        require_labels,
    };
    read_path_with(&fixture(name), &options).unwrap_or_else(|e| panic!("{e}"))
}

/// The answer key: Open3D's plane normal, towards the camera, and the mug's centroid.
fn answer_key() -> (Vector3<f64>, Point3<f64>) {
    let text = std::fs::read_to_string(fixture("mug.seg.json")).expect("mug.seg.json");
    let key: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let v = |value: &serde_json::Value| {
        let n: Vec<f64> = value
            .as_array()
            .expect("an array")
            .iter()
            .map(|x| x.as_f64().expect("a number"))
            .collect();
        Vector3::new(n[0], n[1], n[2])
    };
    (
        v(&key["up"]),
        Point3::from(v(&key["clusters"][0]["centroid"])),
    )
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize()
        .dot(&b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn scene_of(cloud: &LabelledCloud, names: &LabelNames, up: Vector3<f64>) -> Scene {
    let options = CloudOptions {
        up,
        shapes: false,
        ..CloudOptions::default()
    };
    Scene::from_cloud(cloud, names, &options).unwrap_or_else(|e| panic!("{e}"))
}

fn support_of(scene: &Scene, id: &str) -> Option<String> {
    let o = scene.index(id).unwrap_or_else(|| panic!("no `{id}`"));
    scene.support_of(o).map(|s| scene.id(s).to_string())
}

#[test]
fn the_raw_cloud_reads_as_pcl_writes_it() {
    let cloud = read("mug_raw.pcd", false);
    assert!(!cloud.labelled);
    assert_eq!(cloud.image_size, Some((320, 240)));
    assert_eq!(cloud.points.len() + cloud.skipped_non_finite, 320 * 240);
    assert!(
        cloud.skipped_non_finite > 20_000,
        "about a third has no depth"
    );
    assert!(cloud.colors.is_some());
    assert!(
        matches!(
            cloud.warnings.as_slice(),
            [CloudWarning::TrailingBytes { bytes: 3901, .. }]
        ),
        "{:?}",
        cloud.warnings
    );
}

#[test]
fn up_is_the_table_normal_towards_the_camera() {
    let (truth, _) = answer_key();
    // The raw cloud is organized: a depth image, in its camera's frame.
    let raw = estimate_up(&read("mug_raw.pcd", false), &PlaneOptions::default());
    let UpSource::Plane(fit) = &raw.source else {
        panic!("no plane: {raw:?}")
    };
    assert_eq!(fit.facing, Facing::Sensor);
    let error = angle_deg(&raw.up, &truth);
    assert!(error < 5.0, "raw cloud: up off by {error:.2}°");
    // The labelled cloud is unorganized and names no sensor: the mug's side is up.
    let labelled = estimate_up(&read("mug.pcd", true), &PlaneOptions::default());
    assert!(matches!(
        labelled.source,
        UpSource::Plane(secc::segment::PlaneFit {
            facing: Facing::Objects { .. },
            ..
        })
    ));
    let error = angle_deg(&labelled.up, &truth);
    assert!(error < 5.0, "labelled cloud: up off by {error:.2}°");
}

#[test]
fn segmenting_the_raw_cloud_finds_the_mug_on_the_table() {
    let (truth, centroid) = answer_key();
    let raw = read("mug_raw.pcd", false);
    let segmentation =
        segment(&raw, &SegmentOptions::default(), "mug_raw.pcd").unwrap_or_else(|e| panic!("{e}"));
    assert!(angle_deg(&segmentation.up(), &truth) < 5.0);
    // The mug is the one object whose centroid is Open3D's mug's.
    let near: Vec<&secc::segment::SegmentedObject> = segmentation
        .objects
        .iter()
        .filter(|o| (o.centroid - centroid).norm() < 0.02)
        .collect();
    assert_eq!(near.len(), 1, "{:?}", segmentation.objects);
    let mug = near[0];
    assert!(
        (0.09..0.13).contains(&mug.height),
        "the mug is about 11 cm tall, not {:.3} m",
        mug.height
    );
    let scene = scene_of(
        &segmentation.cloud,
        &segmentation.names,
        segmentation.up().into_inner(),
    );
    assert_eq!(support_of(&scene, &mug.name).as_deref(), Some("table"));
    // Whatever else the segmenter found (the wall and floor behind), nothing rests on the mug.
    let mug_index = scene.index(&mug.name).expect("known");
    assert!(scene.resting_on(mug_index).is_empty());
    // Same input, same output.
    let again = segment(&raw, &SegmentOptions::default(), "mug_raw.pcd").expect("segments");
    assert_eq!(again, segmentation);
}

#[test]
fn the_labelled_mug_rests_on_the_table_without_being_told_up() {
    let cloud = read("mug.pcd", true);
    let names =
        LabelNames::from_path(&fixture("mug.labels.json")).unwrap_or_else(|e| panic!("{e}"));
    let up = estimate_up(&cloud, &PlaneOptions::default()).up;
    let scene = scene_of(&cloud, &names, up.into_inner());
    assert_eq!(support_of(&scene, "mug").as_deref(), Some("table"));
    // With the default +z of a world frame, which this camera frame is not, it would not.
    let z_up = scene_of(&cloud, &names, Vector3::z());
    assert_eq!(support_of(&z_up, "mug"), None);
}

#[test]
fn the_table_blocks_down_and_up_is_free() {
    let cloud = read("mug.pcd", true);
    let up = estimate_up(&cloud, &PlaneOptions::default()).up;
    let segments = cloud.segments();
    let (table, mug) = (&segments[&1], &segments[&2]);
    let reasoning = reason(mug, &[table.as_slice()], &ReasonerConfig::default()).expect("reasons");
    let table_reasoning = &reasoning.neighbours[0];
    let surface = table_reasoning
        .surface
        .as_ref()
        .expect("the table is a surface");
    assert!(angle_deg(&surface.normal, &up) < 15.0);
    // Down is blocked, by a cluster within 15° of it.
    let down = -up.into_inner();
    assert!(!reasoning.is_free(&down));
    let nearest = table_reasoning
        .clusters
        .iter()
        .map(|c| angle_deg(&c.direction, &down))
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 15.0,
        "the nearest blocked direction is {nearest:.1}° from down"
    );
    let best = reasoning.best_free(&up).expect("something is free");
    assert!(angle_deg(&best, &up) < 30.0);
}

#[test]
fn hostile_clouds_never_panic_the_segmenter() {
    let cloud = |points: Vec<Point3<f64>>| LabelledCloud {
        labels: vec![0; points.len()],
        points,
        ..LabelledCloud::default()
    };
    let line: Vec<Point3<f64>> = (0..5000)
        .map(|i| Point3::new(i as f64 * 1e-3, 0.0, 0.0))
        .collect();
    let huge: Vec<Point3<f64>> = (0..5000)
        .map(|i| Point3::new(i as f64 * 1e200, (i % 7) as f64 * 1e200, 1e300))
        .collect();
    let tiny: Vec<Point3<f64>> = (0..5000)
        .map(|i| Point3::new(i as f64 * 1e-300, (i % 13) as f64 * 1e-300, 0.0))
        .collect();
    let mut mixed = line.clone();
    mixed.extend(huge.iter().take(10));
    let cases = [
        vec![],
        vec![Point3::origin()],
        vec![Point3::new(1.0, 2.0, 3.0); 10_000],
        line,
        huge,
        tiny,
        mixed,
    ];
    for (i, points) in cases.into_iter().enumerate() {
        let c = cloud(points);
        let _ = estimate_up(&c, &PlaneOptions::default());
        if let Ok(s) = segment(&c, &SegmentOptions::default(), "hostile.pcd") {
            assert!(s.up().iter().all(|x| x.is_finite()), "case {i}");
            let _ = Scene::from_cloud(&s.cloud, &s.names, &CloudOptions::default());
        }
    }
}

#[test]
fn pick_and_place_of_the_real_mug_off_the_real_table_plans() {
    // The real mug stands on the real table (PCL's cloud); a tray is added on the same table,
    // 22 cm beside the mug, as sampled points (the cloud has no second object). The mug can be
    // picked off the table, a root standing on the world, and placed on the tray.
    let mut cloud = read("mug.pcd", true);
    let up = estimate_up(&cloud, &PlaneOptions::default()).up;
    let (truth, centroid) = answer_key();
    let plane_d = {
        let text = std::fs::read_to_string(fixture("mug.seg.json")).expect("key");
        let key: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        key["plane"][3].as_f64().expect("d")
    };
    assert!(angle_deg(&up, &truth) < 5.0);
    let n = truth.normalize();
    let (right, forward) = secc::segment::plane_axes(&nalgebra::Unit::new_normalize(n));
    // The mug's foot on the plane, then 22 cm to the right: the tray's middle.
    let foot = centroid - n * (n.dot(&centroid.coords) + plane_d);
    let middle = foot + right * 0.22;
    let mut rng = secc::geometry::rng::SplitMix64::new(5);
    for _ in 0..12000 {
        let (u, v, w) = (rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64());
        // A 20 x 20 x 2 cm tray: its faces, seen all round.
        let face = (rng.next_f64() * 3.0) as usize;
        let (a, b, h) = match face {
            0 => (u * 0.20, v * 0.20, 0.02),
            1 => (u * 0.20, if v < 0.0 { -0.10 } else { 0.10 }, w * 0.02),
            _ => (if u < 0.0 { -0.10 } else { 0.10 }, v * 0.20, w * 0.02),
        };
        cloud
            .points
            .push(middle + right * a + forward * b + n * (h + 0.001));
        cloud.labels.push(3);
    }
    let names = LabelNames::from_json_str(r#"{"1": "table", "2": "mug", "3": "tray"}"#, "l.json")
        .unwrap_or_else(|e| panic!("{e}"));
    let options = CloudOptions {
        up: up.into_inner(),
        ..CloudOptions::default()
    };
    let scene = Scene::from_cloud(&cloud, &names, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(support_of(&scene, "mug").as_deref(), Some("table"));
    assert_eq!(support_of(&scene, "tray").as_deref(), Some("table"));
    let ontology = secc::shipped();
    let engine = secc::afford::Engine::new(ontology).expect("prepares");
    let action = ontology.action_named("pick and place").expect("shipped").id;
    let query = secc::afford::Query::main("mug").with_secondary("tray");
    let (level, turn) = scene.leveled();
    let verdict = engine
        .afford_one(&level, &query, action)
        .expect("a valid query");
    assert_eq!(
        verdict.kind(),
        secc::afford::VerdictKind::Permitted,
        "{}",
        verdict.reason()
    );
    assert!(
        verdict
            .reason()
            .contains("primary `table`, support(primary) `world`")
    );
    let mut plan_options = secc::plan::PlanOptions {
        base: nalgebra::Isometry3::from_parts(nalgebra::Translation3::identity(), turn.inverse()),
        ..secc::plan::PlanOptions::default()
    };
    // Hulls of noisy voxels overlap where their objects touch, as the CLI allows.
    plan_options.penetration = plan_options.penetration.max(CloudOptions::default().voxel);
    let plan = secc::plan::plan(&level, ontology, &verdict, &plan_options)
        .unwrap_or_else(|e| panic!("{e}"));
    let verification = secc::plan::verify(&level, ontology, verdict.action(), &plan)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(verification.passed(), "{}", verification.render());
}
