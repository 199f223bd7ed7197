//! Ground truth for the geometric reasoner: synthetic scenes whose free and blocked directions
//! are known, plus the exactness, determinism and edge-case guarantees of the API.

use nalgebra::{Point3, Rotation3, Vector3};
use secc_geometry::svg::UpFrame;
use secc_geometry::synth::{Sampling, Shape, sample};
use secc_geometry::{
    NeighbourReasoning, NormalStats, ReasonerConfig, Reasoning, histogram, histogram_naive, kmeans,
    reason, render_svg, rng::SplitMix64, voxel_downsample,
};

/// Surface points per object: about 3 per voxel on a 6 cm cube, like a Kinect at ~1 m.
const POINTS: usize = 8000;

fn cube(center: [f64; 3], half: [f64; 3], seed: u64) -> Vec<Point3<f64>> {
    noisy_cube(center, half, seed, 0.001)
}

fn noisy_cube(center: [f64; 3], half: [f64; 3], seed: u64, noise: f64) -> Vec<Point3<f64>> {
    let shape = Shape::Box {
        center: Point3::from(center),
        half_extents: Vector3::from(half),
    };
    let sampling = Sampling {
        noise,
        ..Sampling::new(POINTS, seed)
    };
    sample(&shape, &sampling)
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize()
        .dot(&b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn run(main: &[Point3<f64>], others: &[&[Point3<f64>]]) -> Reasoning {
    reason(main, others, &ReasonerConfig::default()).unwrap()
}

fn describe(n: &NeighbourReasoning) -> String {
    format!(
        "neighbour {} d={:.4} close={} stats={:?} clusters={:?} dropped={}",
        n.index,
        n.distance,
        n.close_voxels.len(),
        n.normals,
        n.clusters
            .iter()
            .map(|c| (c.direction.x, c.direction.y, c.direction.z, c.weight))
            .collect::<Vec<_>>(),
        n.dropped_clusters
    )
}

fn only(r: &Reasoning) -> &NeighbourReasoning {
    assert_eq!(
        r.neighbours.len(),
        1,
        "{:?}",
        r.neighbours.iter().map(describe).collect::<Vec<_>>()
    );
    &r.neighbours[0]
}

#[test]
fn two_cubes_side_by_side_fig6() {
    let a = cube([0.0, 0.0, 0.03], [0.03; 3], 1);
    let b = cube([0.07, 0.0, 0.03], [0.03; 3], 2);
    let r = run(&a, &[&b]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    let heaviest = &n.clusters[0];
    assert!(
        angle_deg(&heaviest.direction, &Vector3::x()) < 10.0,
        "{}",
        describe(n)
    );
    assert!(!n.is_free(&Vector3::x()));
    assert!(n.is_free(&-Vector3::x()));
    assert!(n.is_free(&Vector3::z()));
    assert!((n.distance - 0.01).abs() < 0.005);
}

#[test]
fn sphere_resting_on_a_plate() {
    let sphere = sample(
        &Shape::Sphere {
            center: Point3::new(0.0, 0.0, 0.05),
            radius: 0.05,
        },
        &Sampling::new(POINTS, 3),
    );
    let plate = cube([0.0, 0.0, -0.005], [0.15, 0.15, 0.005], 4);
    let r = run(&sphere, &[&plate]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    assert!(!n.is_free(&-Vector3::z()));
    assert!(n.is_free(&Vector3::z()));
    let best = r.best_free(&Vector3::z()).unwrap();
    assert!(angle_deg(&best, &Vector3::z()) < 1e-9);
}

#[test]
fn cube_with_another_on_top() {
    let a = cube([0.0, 0.0, 0.03], [0.03; 3], 5);
    let top = cube([0.0, 0.0, 0.09], [0.03; 3], 6);
    let r = run(&a, &[&top]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    assert!(angle_deg(&n.clusters[0].direction, &Vector3::z()) < 10.0);
    assert!(!n.is_free(&Vector3::z()));
    assert!(n.is_free(&-Vector3::z()));
    // One cone of 80° about (nearly) +z blocks (1 - cos 80°) / 2 of all directions.
    assert_eq!(n.clusters.len(), 1, "{}", describe(n));
    let blocked = (1.0 - 80f64.to_radians().cos()) / 2.0;
    assert!(
        (n.free_fraction() - (1.0 - blocked)).abs() < 0.005,
        "{}",
        n.free_fraction()
    );
    // The free direction nearest to up is on the cone's rim, 80° from its axis.
    let best = n.best_free(&Vector3::z()).unwrap();
    assert!(n.is_free(&best));
    let rim = angle_deg(&best, &n.clusters[0].direction);
    assert!((rim - 80.0).abs() < 0.5, "{rim}");
}

/// The main cube in a pit: four walls 5 mm away and the table 5 mm below (main, others).
fn boxed_in_clouds(noise: f64) -> (Cloud, Vec<Cloud>) {
    let a = noisy_cube([0.0, 0.0, 0.03], [0.03; 3], 7, noise);
    let gap = 0.005;
    let walls = vec![
        noisy_cube([0.03 + gap + 0.02, 0.0, 0.04], [0.02, 0.06, 0.04], 8, noise),
        noisy_cube(
            [-0.03 - gap - 0.02, 0.0, 0.04],
            [0.02, 0.06, 0.04],
            9,
            noise,
        ),
        noisy_cube(
            [0.0, 0.03 + gap + 0.02, 0.04],
            [0.06, 0.02, 0.04],
            10,
            noise,
        ),
        noisy_cube(
            [0.0, -0.03 - gap - 0.02, 0.04],
            [0.06, 0.02, 0.04],
            11,
            noise,
        ),
        noisy_cube([0.0, 0.0, -0.005 - gap], [0.15, 0.15, 0.005], 12, noise),
    ];
    (a, walls)
}

fn boxed_in(noise: f64) -> Reasoning {
    let (a, walls) = boxed_in_clouds(noise);
    let others: Vec<&[Point3<f64>]> = walls.iter().map(|w| w.as_slice()).collect();
    run(&a, &others)
}

/// From the table's frame to that of a Kinect tilted 40° below the horizontal (+z depth, +y
/// down): up becomes (0, −cos 40°, −sin 40°) = (0, −0.77, −0.64).
fn camera_tilt() -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), 130f64.to_radians())
}

fn turned(rotation: &Rotation3<f64>, cloud: &[Point3<f64>]) -> Cloud {
    cloud.iter().map(|p| rotation * p).collect()
}

fn assert_only_up_is_free(r: &Reasoning) {
    assert_only_up_is_free_in(r, &Rotation3::identity());
}

/// [`assert_only_up_is_free`] for a scene turned by `rotation`: the free cap is around the
/// turned +z, the turned sides and bottom are blocked.
fn assert_only_up_is_free_in(r: &Reasoning, rotation: &Rotation3<f64>) {
    for n in &r.neighbours {
        eprintln!("{}", describe(n));
    }
    assert_eq!(r.neighbours.len(), 5);
    let up = rotation * Vector3::z();
    let best = r.best_free(&up).unwrap();
    assert!(angle_deg(&best, &up) < 10.0, "{best:?}");
    for side in [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        -Vector3::z(),
    ] {
        let side = rotation * side;
        assert!(!r.is_free(&side), "{side:?} should be blocked");
    }
    // Only a cap of at most 10° around "up" remains: 1 - cos 10° over 2 = 0.76 % of the sphere.
    assert!(r.free_fraction() < 0.01, "{}", r.free_fraction());
}

#[test]
fn boxed_in_by_four_neighbours_and_support_only_up_is_free() {
    assert_only_up_is_free(&boxed_in(0.001));
}

#[test]
fn boxed_in_with_kinect_like_noise() {
    // 3 mm: a Kinect at about 1.5 m. The normals scatter; merged clusters still do not tilt
    // far enough to close the cap above the cube.
    assert_only_up_is_free(&boxed_in(0.003));
}

#[test]
fn a_boxed_in_cube_seen_by_a_tilted_camera_is_free_only_along_the_tilted_up() {
    // The reasoner has no preferred axis: in the camera's frame the same pit gives the same cap,
    // around the camera-frame up, up to voxel quantisation (the grid does not turn with it).
    let (a, walls) = boxed_in_clouds(0.001);
    let camera = camera_tilt();
    let up = camera * Vector3::z();
    assert!(
        (up - Vector3::new(0.0, -0.766, -0.643)).norm() < 1e-3,
        "{up:?}"
    );
    let a = turned(&camera, &a);
    let walls: Vec<Cloud> = walls.iter().map(|w| turned(&camera, w)).collect();
    let others: Vec<&[Point3<f64>]> = walls.iter().map(|w| w.as_slice()).collect();
    let tilted = run(&a, &others);
    assert_only_up_is_free_in(&tilted, &camera);
    let upright = boxed_in(0.001);
    let off_upright = angle_deg(&upright.best_free(&Vector3::z()).unwrap(), &Vector3::z());
    let off_tilted = angle_deg(&tilted.best_free(&up).unwrap(), &up);
    assert!(
        (off_tilted - off_upright).abs() < 3.0,
        "upright {off_upright:.2}°, tilted {off_tilted:.2}°"
    );
}

#[test]
fn cup_touching_a_box() {
    let cup = sample(
        &Shape::Cylinder {
            base: Point3::new(0.0, 0.0, 0.0),
            radius: 0.04,
            height: 0.1,
            top: false,
            bottom: true,
        },
        &Sampling::new(POINTS, 13),
    );
    let b = cube([0.04 + 0.003 + 0.04, 0.0, 0.05], [0.04, 0.08, 0.05], 14);
    let r = run(&cup, &[&b]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    // A line contact: the close strip's normals fan out around +x, so no single cluster is
    // the answer, but their weighted mean is.
    let mean: Vector3<f64> = n
        .clusters
        .iter()
        .map(|c| c.direction.into_inner() * c.weight)
        .sum();
    assert!(angle_deg(&mean, &Vector3::x()) < 10.0, "{}", describe(n));
    assert!(
        n.clusters
            .iter()
            .all(|c| angle_deg(&c.direction, &Vector3::x()) < 45.0)
    );
    assert!(!n.is_free(&Vector3::x()));
    assert!(n.is_free(&-Vector3::x()));
    assert!(n.is_free(&Vector3::z()));
}

fn random_cloud(n: usize, seed: u64, offset: f64) -> Vec<Point3<f64>> {
    let mut r = SplitMix64::new(seed);
    (0..n)
        .map(|_| Point3::new(r.next_f64() + offset, r.next_f64(), r.next_f64() * 0.5))
        .collect()
}

#[test]
fn streamed_histogram_equals_naive() {
    for (na, nb, bins, seed) in [
        (1, 1, 20, 1),
        (300, 170, 20, 2),
        (1000, 777, 7, 3),
        (65, 129, 1, 4),
    ] {
        let a = random_cloud(na, seed, 0.0);
        let b = random_cloud(nb, seed + 100, 0.3);
        let fast = histogram(&a, &b, bins).unwrap();
        let naive = histogram_naive(&a, &b, bins).unwrap();
        assert_eq!(fast, naive);
        assert_eq!(fast.counts.iter().sum::<u64>(), (na * nb) as u64);
    }
    assert!(histogram(&[], &random_cloud(3, 1, 0.0), 20).is_none());
    assert!(histogram(&random_cloud(3, 1, 0.0), &random_cloud(3, 2, 0.0), 0).is_none());
}

/// One object's points.
type Cloud = Vec<Point3<f64>>;

fn fig6_scene() -> (Cloud, Cloud, Cloud) {
    let a = cube([0.0, 0.0, 0.03], [0.03; 3], 21);
    let b = cube([0.07, 0.0, 0.03], [0.03; 3], 22);
    let table = cube([0.0, 0.0, -0.005], [0.2, 0.15, 0.005], 23);
    (a, b, table)
}

#[test]
fn runs_are_identical_including_svg_bytes() {
    let (a, b, table) = fig6_scene();
    let others: [&[Point3<f64>]; 2] = [&b, &table];
    let named = [("blue cube", b.as_slice()), ("table", table.as_slice())];
    let first = run(&a, &others);
    let second = run(&a, &others);
    assert_eq!(first, second);
    // On the table, the far side and "up" stay free: the table blocks only downwards.
    assert!(first.is_free(&-Vector3::x()) && first.is_free(&Vector3::z()));
    assert!(!first.is_free(&-Vector3::z()) && !first.is_free(&Vector3::x()));
    let svg1 = render_svg(&a, &named, &first, "green cube", &Vector3::z());
    let svg2 = render_svg(&a, &named, &second, "green cube", &Vector3::z());
    assert_eq!(svg1, svg2);
    assert!(svg1.starts_with("<svg") && svg1.trim_end().ends_with("</svg>"));
    assert!(svg1.contains("blue cube") && svg1.contains("table") && svg1.contains("green cube"));
    // Resampling with another seed gives a different cloud but the same answer.
    let a2 = cube([0.0, 0.0, 0.03], [0.03; 3], 31);
    let again = run(&a2, &others);
    assert!(again.is_free(&Vector3::z()) && !again.is_free(&Vector3::x()));
}

#[test]
fn the_svg_for_up_z_does_not_depend_on_its_length() {
    let (a, b, table) = fig6_scene();
    let named = [("blue cube", b.as_slice()), ("table", table.as_slice())];
    let r = run(&a, &[&b, &table]);
    let svg = render_svg(&a, &named, &r, "green cube", &Vector3::z());
    assert_eq!(
        svg,
        render_svg(&a, &named, &r, "green cube", &Vector3::new(0.0, 0.0, 2.0))
    );
    // No direction at all: drawn as for +z rather than failing.
    assert_eq!(
        svg,
        render_svg(&a, &named, &r, "green cube", &Vector3::zeros())
    );
    assert!(svg.contains("top (x right, y up)") && svg.contains("front (x right, z up)"));
    assert!(
        !svg.contains(">up ("),
        "+z is named in the titles, not the legend"
    );
}

/// The dots of each object group in each panel, in drawing order: `(name, [(x, y)])`.
fn dot_groups(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    let attribute = |line: &str, key: &str| -> f64 {
        let start = line.find(&format!(" {key}=\"")).expect(key) + key.len() + 3;
        let end = start + line[start..].find('"').expect("closing quote");
        line[start..end].parse().expect("a number")
    };
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut inside = false;
    for line in svg.lines() {
        if let Some(rest) = line.strip_prefix("<g fill=") {
            let name = rest
                .split("<title>")
                .nth(1)
                .and_then(|t| t.split('<').next());
            groups.push((name.expect("a title").to_string(), Vec::new()));
            inside = true;
        } else if line == "</g>" {
            inside = false;
        } else if inside && line.starts_with("<circle") {
            let dot = (attribute(line, "cx"), attribute(line, "cy"));
            groups.last_mut().expect("a group").1.push(dot);
        }
    }
    groups
}

fn mean_y(dots: &[(f64, f64)]) -> f64 {
    dots.iter().map(|d| d.1).sum::<f64>() / dots.len() as f64
}

/// The green arrow's start and end, pixels, when it is drawn as a line in one panel only (the
/// other looks along it and shows a ring).
fn only_free_arrow(svg: &str) -> (f64, f64, f64, f64) {
    let lines: Vec<&str> = svg
        .lines()
        .filter(|l| l.starts_with("<line") && l.contains("head-free"))
        .collect();
    assert_eq!(lines.len(), 1, "{lines:?}");
    let line = lines[0];
    let number = |key: &str| -> f64 {
        let start = line.find(&format!(" {key}=\"")).expect(key) + key.len() + 3;
        let end = start + line[start..].find('"').expect("closing quote");
        line[start..end].parse().expect("a number")
    };
    (number("x1"), number("y1"), number("x2"), number("y2"))
}

#[test]
fn a_tilted_scene_is_drawn_upright_in_its_up_frame() {
    let (a, b, table) = fig6_scene();
    let camera = camera_tilt();
    let (a, b, table) = (
        turned(&camera, &a),
        turned(&camera, &b),
        turned(&camera, &table),
    );
    let up = camera * Vector3::z();
    let r = run(&a, &[&b, &table]);
    let best = r.best_free(&up).unwrap();
    assert!(angle_deg(&best, &up) < 1e-6, "{best:?}");
    let named = [("blue cube", b.as_slice()), ("table", table.as_slice())];
    let svg = render_svg(&a, &named, &r, "green cube", &up);
    assert!(
        svg.contains("top (looking along \u{2212}up)"),
        "{}",
        &svg[..2000]
    );
    assert!(svg.contains("front (up is up the page)"));
    assert!(svg.contains(">up (0.000, -0.766, -0.643), right (1.000, 0.000, 0.000)"));
    // Others first, then the main, in each panel: the front panel's groups are the last three.
    let groups = dot_groups(&svg);
    assert_eq!(groups.len(), 6);
    let front = &groups[3..];
    let dots = |name: &str| &front.iter().find(|g| g.0 == name).expect(name).1;
    let (cube, support) = (dots("green cube"), dots("table"));
    // Pixel y grows down the page: the cube sits above the table. About 1 px a millimetre, so
    // the 1 mm noise blurs the contact by a few pixels: nearly all, not all, of the cube's dots
    // are above the middle of the 1 cm table.
    assert!(mean_y(cube) + 20.0 < mean_y(support));
    let above = cube.iter().filter(|d| d.1 < mean_y(support)).count();
    assert!(
        above as f64 > 0.95 * cube.len() as f64,
        "{above} of {}",
        cube.len()
    );
    // The best free direction (up) is a ring in the top view, which looks along it, and goes
    // straight up the page in the front view.
    assert!(svg.contains(r##"fill="none" stroke="#2ca02c""##));
    let (x1, y1, x2, y2) = only_free_arrow(&svg);
    assert!(
        y1 - y2 > 100.0 && (x2 - x1).abs() < 1.0,
        "{x1} {y1} {x2} {y2}"
    );
    // Drawn with +z instead, the camera frame's x–z view has the cube below the table.
    let wrong = dot_groups(&render_svg(&a, &named, &r, "green cube", &Vector3::z()));
    let dots = |name: &str| &wrong[3..].iter().find(|g| g.0 == name).expect(name).1;
    assert!(mean_y(dots("green cube")) > mean_y(dots("table")));
}

#[test]
fn the_up_frame_is_right_handed_and_keeps_x_to_the_right() {
    let frame = UpFrame::new(&Vector3::z());
    assert_eq!(
        (frame.right, frame.forward, frame.up),
        (Vector3::x(), Vector3::y(), Vector3::z())
    );
    // A camera looking level: up is −y, forward is the depth +z.
    let frame = UpFrame::new(&-Vector3::y());
    assert!((frame.right - Vector3::x()).norm() < 1e-12);
    assert!((frame.forward - Vector3::z()).norm() < 1e-12);
    let kinect = Vector3::new(0.016, -0.838, -0.546);
    for up in [
        kinect,
        Vector3::x(),
        -Vector3::x(),
        Vector3::new(1.0, 0.1, 0.0),
        Vector3::new(0.3, -2.0, 0.7),
    ] {
        let f = UpFrame::new(&up);
        assert!(angle_deg(&f.up, &up) < 1e-9);
        for (u, v) in [(f.right, f.forward), (f.forward, f.up), (f.up, f.right)] {
            assert!(u.dot(&v).abs() < 1e-12 && (u.norm() - 1.0).abs() < 1e-12);
        }
        assert!((f.right.cross(&f.forward) - f.up).norm() < 1e-12, "{up:?}");
    }
    // x is kept as "right" while it is more than 10° from up, y takes over nearer than that.
    assert!(UpFrame::new(&kinect).right.x > 0.99);
    assert!(UpFrame::new(&Vector3::new(1.0, 0.1, 0.0)).right.y > 0.99);
}

#[test]
fn kmeans_with_more_clusters_than_points() {
    let dirs: Vec<_> = [Vector3::x(), Vector3::y(), -Vector3::x()]
        .iter()
        .map(|v| nalgebra::Unit::new_normalize(*v))
        .collect();
    let clusters = kmeans::spherical_kmeans(&dirs, 8, 5);
    assert_eq!(clusters.len(), 3);
    let mut members: Vec<usize> = clusters.iter().flat_map(|c| c.members.clone()).collect();
    members.sort_unstable();
    assert_eq!(members, vec![0, 1, 2]);
    // More clusters than close voxels: k is clamped, every voxel is its own cluster, and the
    // merging of near-parallel clusters gives the face back.
    let (a, b, _) = fig6_scene();
    let config = ReasonerConfig {
        k: 1000,
        ..ReasonerConfig::default()
    };
    let r = reason(&a, &[&b], &config).unwrap();
    let n = only(&r);
    assert!(n.merged_clusters > 0);
    assert!(!r.is_free(&Vector3::x()) && r.is_free(&-Vector3::x()) && r.is_free(&Vector3::z()));
    // Without merging, most single-voxel clusters are below the minimum share: they are
    // dropped, and the result says how many instead of pretending B blocks less for no reason.
    let config = ReasonerConfig {
        k: 1000,
        merge_angle_deg: 1e-9,
        ..ReasonerConfig::default()
    };
    let n = reason(&a, &[&b], &config).unwrap().neighbours.remove(0);
    assert!(n.dropped_clusters > 0);
    assert!(n.clusters.iter().all(|c| c.weight >= 0.05));
}

#[test]
fn empty_inputs_give_empty_results() {
    let (a, b, _) = fig6_scene();
    let config = ReasonerConfig::default();
    let r = reason(&[], &[&b], &config).unwrap();
    assert!(r.neighbours.is_empty());
    assert_eq!(r.free_fraction(), 1.0);
    assert_eq!(
        r.best_free(&Vector3::z()).map(|d| d.into_inner()),
        Some(Vector3::z())
    );
    let r = reason(&a, &[], &config).unwrap();
    assert!(r.neighbours.is_empty());
    let r = reason(&a, &[&[]], &config).unwrap();
    assert!(r.neighbours.is_empty());
    assert!(voxel_downsample(&[], 0.01).unwrap().is_empty());
    let svg = render_svg(&[], &[], &r, "nothing", &Vector3::z());
    assert!(svg.contains("no points"));
    assert!(!r.is_free(&Vector3::zeros()));
}

#[test]
fn far_objects_are_not_neighbours() {
    let (a, b, _) = fig6_scene();
    let far = cube([0.5, 0.0, 0.03], [0.03; 3], 41);
    let r = run(&a, &[&far, &b]);
    assert_eq!(r.neighbours.len(), 1);
    assert_eq!(r.neighbours[0].index, 1);
}

#[test]
fn each_config_field_is_checked_against_its_range() {
    type Set = fn(&mut ReasonerConfig, f64);
    /// Fields that share a range, values out of it, values in it.
    type Case<'a> = (&'a [(&'a str, Set)], &'a [f64], &'a [f64]);
    let lengths: [(&str, Set); 6] = [
        ("voxel", |c, v| c.voxel = v),
        ("normal_radius", |c, v| c.normal_radius = v),
        ("contact_band", |c, v| c.contact_band = v),
        ("reference_radius", |c, v| c.reference_radius = v),
        ("plane_tolerance", |c, v| c.plane_tolerance = v),
        ("min_plane_share", |c, v| c.min_plane_share = v),
    ];
    let angles: [(&str, Set); 3] = [
        ("blocked_half_angle_deg", |c, v| {
            c.blocked_half_angle_deg = v
        }),
        ("facing_angle_deg", |c, v| c.facing_angle_deg = v),
        ("merge_angle_deg", |c, v| c.merge_angle_deg = v),
    ];
    let radius: [(&str, Set); 1] = [("radius", |c, v| c.radius = v)];
    let share: [(&str, Set); 1] = [("min_cluster_share", |c, v| c.min_cluster_share = v)];
    let inf = f64::INFINITY;
    let nan = f64::NAN;
    let cases: [Case; 4] = [
        (&lengths, &[0.0, -0.01, inf, -inf, nan], &[1e-9, 0.5]),
        (&angles, &[0.0, -10.0, 180.5, inf, nan], &[0.1, 180.0]),
        (&radius, &[-0.01, inf, nan], &[0.0, 2.0]),
        (&share, &[-0.1, 1.0, nan], &[0.0, 0.99]),
    ];
    for (fields, bad, good) in cases {
        for (name, set) in fields {
            for &value in bad {
                let mut config = ReasonerConfig::default();
                set(&mut config, value);
                match config.validate() {
                    Err(secc_geometry::GeometryError::BadConfig { field, .. }) => {
                        assert_eq!(field, *name, "{name} = {value}")
                    }
                    other => panic!("{name} = {value}: {other:?}"),
                }
            }
            for &value in good {
                let mut config = ReasonerConfig::default();
                set(&mut config, value);
                assert_eq!(config.validate(), Ok(()), "{name} = {value}");
            }
        }
    }
    for (bins, k) in [(0, 8), (20, 0)] {
        let config = ReasonerConfig {
            bins,
            k,
            ..ReasonerConfig::default()
        };
        assert!(config.validate().is_err(), "bins {bins}, k {k}");
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (a, b, _) = fig6_scene();
    for config in [
        ReasonerConfig {
            voxel: -1.0,
            ..ReasonerConfig::default()
        },
        ReasonerConfig {
            bins: 0,
            ..ReasonerConfig::default()
        },
        ReasonerConfig {
            blocked_half_angle_deg: f64::NAN,
            ..ReasonerConfig::default()
        },
    ] {
        assert!(reason(&a, &[&b], &config).is_err(), "{config:?}");
    }
    let mut bad = b.clone();
    bad[3] = Point3::new(f64::NAN, 0.0, 0.0);
    let err = reason(&a, &[&b, &bad], &ReasonerConfig::default()).unwrap_err();
    assert!(err.to_string().contains("point 3 of others[1]"), "{err}");
}

#[test]
fn a_cup_diagonal_to_a_box_leaves_up_free() {
    // From the benchmark's table-top scene: a single stray voxel normal of the box, tilted up,
    // made a cluster of 1/12 of the close voxels and blocked "up".
    let main = sample(
        &Shape::Box {
            center: Point3::new(0.0, -0.06, 0.04),
            half_extents: Vector3::new(0.05, 0.04, 0.04),
        },
        &Sampling::new(15_000, 209),
    );
    let cup = sample(
        &Shape::Cylinder {
            base: Point3::new(0.12, 0.06, 0.0),
            radius: 0.04,
            height: 0.1,
            top: false,
            bottom: true,
        },
        &Sampling::new(15_000, 214),
    );
    let r = run(&main, &[&cup]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    assert!(n.is_free(&Vector3::z()));
    assert!(!n.is_free(&Vector3::new(1.0, 1.0, 0.0)));
    assert!(n.is_free(&Vector3::new(-1.0, -1.0, 0.0)));
}

/// Only the surfaces facing `viewpoint` (a depth camera's one-sided view).
fn seen_from(shape: Shape, seed: u64, viewpoint: [f64; 3]) -> Vec<Point3<f64>> {
    let sampling = Sampling {
        viewpoint: Some(Point3::from(viewpoint)),
        ..Sampling::new(12_000, seed)
    };
    sample(&shape, &sampling)
}

#[test]
fn one_sided_views_hide_the_contacts_but_the_neighbours_surfaces_still_block() {
    // Seen from the front and above: the faces between the cubes, the cubes' bottoms and the
    // sphere's underside are not visible at all.
    let camera = [0.0, -1.0, 1.0];
    let a = seen_from(
        Shape::Box {
            center: Point3::new(0.0, 0.0, 0.03),
            half_extents: Vector3::repeat(0.03),
        },
        51,
        camera,
    );
    let b = seen_from(
        Shape::Box {
            center: Point3::new(0.07, 0.0, 0.03),
            half_extents: Vector3::repeat(0.03),
        },
        52,
        camera,
    );
    let table = seen_from(
        Shape::Box {
            center: Point3::new(0.0, 0.0, -0.005),
            half_extents: Vector3::new(0.2, 0.15, 0.005),
        },
        53,
        camera,
    );
    let r = run(&a, &[&b, &table]);
    for n in &r.neighbours {
        eprintln!("{}", describe(n));
    }
    assert_eq!(r.neighbours.len(), 2);
    let (cube, support) = (&r.neighbours[0], &r.neighbours[1]);
    assert!(!cube.is_free(&Vector3::x()) && cube.is_free(&-Vector3::x()));
    assert!(!support.is_free(&-Vector3::z()));
    assert!(r.is_free(&Vector3::z()) && r.is_free(&-Vector3::x()));
    let sphere = seen_from(
        Shape::Sphere {
            center: Point3::new(0.0, 0.0, 0.05),
            radius: 0.05,
        },
        54,
        camera,
    );
    let r = run(&sphere, &[&table]);
    let n = only(&r);
    eprintln!("{}", describe(n));
    assert!(!n.is_free(&-Vector3::z()) && n.is_free(&Vector3::z()));
    assert!(n.normals.from_neighbour > 0);
    // The borrowed normals already block moving into the table's top: the surface found
    // under the sphere adds no cluster.
    let surface = n.surface.as_ref().expect("the table's top is a surface");
    assert!(
        angle_deg(&surface.normal, &Vector3::z()) < 2.0,
        "{surface:?}"
    );
    assert!(!surface.blocks);
    assert_eq!(n.clusters.len(), 1, "{}", describe(n));
}

#[test]
fn reasoning_about_each_object_is_reasoning_about_it_alone() {
    // The boxed-in scene: every object (the cube, four walls, the support) as the main.
    let (a, walls) = boxed_in_clouds(0.002);
    let mut objects: Vec<&[Point3<f64>]> = vec![a.as_slice()];
    objects.extend(walls.iter().map(|w| w.as_slice()));
    let config = ReasonerConfig::default();
    let each = secc_geometry::reason_each(&objects, &config).expect("reasons");
    assert_eq!(each.len(), objects.len());
    for (m, got) in each.iter().enumerate() {
        let others: Vec<&[Point3<f64>]> = (0..objects.len())
            .filter(|&j| j != m)
            .map(|j| objects[j])
            .collect();
        let mut alone = reason(objects[m], &others, &config).expect("reasons");
        // `reason` numbers the neighbours among the others, `reason_each` among all objects.
        for n in &mut alone.neighbours {
            n.index += usize::from(n.index >= m);
        }
        assert_eq!(got, &alone, "main {m}");
    }
}

/// Distance from `p` to the axis-aligned box of `points` (0 inside).
fn distance_to_box(p: &Point3<f64>, points: &[Point3<f64>]) -> f64 {
    let lo = points
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |m, q| m.inf(&q.coords));
    let hi = points
        .iter()
        .fold(Vector3::repeat(-f64::INFINITY), |m, q| m.sup(&q.coords));
    (lo - p.coords)
        .sup(&(p.coords - hi))
        .sup(&Vector3::zeros())
        .norm()
}

/// Scenes with every kind of contact: beside, on, in a pit (noisy), seen from one side.
fn contact_scenes() -> Vec<(Cloud, Vec<Cloud>)> {
    let (a, b, table) = fig6_scene();
    let camera = [0.0, -1.0, 1.0];
    let one_sided = |shape, seed| seen_from(shape, seed, camera);
    let sphere = Shape::Sphere {
        center: Point3::new(0.0, 0.0, 0.05),
        radius: 0.05,
    };
    let slab = Shape::Box {
        center: Point3::new(0.0, 0.0, -0.005),
        half_extents: Vector3::new(0.2, 0.15, 0.005),
    };
    // Over a plate, 5 mm up: a rod one voxel thick (its normals: a line), lone points 4 cm
    // apart (too few), and a solid bar two voxels square (across it, every direction alike).
    let mut odd: Cloud = (0..50)
        .map(|i| Point3::new(-0.05 + 0.002 * i as f64, 0.0, 0.005))
        .collect();
    odd.extend((0..4).map(|i| Point3::new(-0.06 + 0.04 * i as f64, -0.05, 0.005)));
    let v = 0.0075;
    for i in -6..=6 {
        for (j, k) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let centre = |n: i32| (n as f64 + 0.5) * v;
            odd.push(Point3::new(centre(i), centre(8 + j), centre(k)));
        }
    }
    let plate = cube([0.0, 0.0, -0.005], [0.15, 0.15, 0.005], 64);
    vec![
        // The table as the main: most of it beyond the radius of the cube on it.
        (table.clone(), vec![a.clone()]),
        (a, vec![b, table]),
        boxed_in_clouds(0.002),
        (one_sided(sphere, 61), vec![one_sided(slab, 62)]),
        (odd, vec![plate]),
        // One voxel each: every distance is the nearest, and the threshold is that distance.
        (
            vec![Point3::new(0.001, 0.001, 0.001)],
            vec![vec![Point3::new(0.011, 0.001, 0.001)]],
        ),
        // One voxel and four at 10, 19, 25 and 130 mm: 20 bins of 6 mm, one distance in each
        // of the first three, which are all the band lets be counted. Their plateau may go
        // on, so the whole histogram decides.
        (
            vec![Point3::new(0.001, 0.001, 0.001)],
            vec![vec![
                Point3::new(0.011, 0.001, 0.001),
                Point3::new(0.001, 0.020, 0.001),
                Point3::new(0.001, 0.001, 0.026),
                Point3::new(0.131, 0.001, 0.001),
            ]],
        ),
    ]
}

#[test]
fn each_neighbours_numbers_follow_from_its_voxels() {
    // What `reason` reports about a neighbour, recomputed from the voxels: the part of B within
    // the radius of A, the part of A within radius + band of that, the whole histogram of
    // their distances, its threshold capped at min + band, the close voxels below it, and the
    // normal statistics that account for every close voxel.
    let config = ReasonerConfig::default();
    let mut kinds = NormalStats::default();
    for (s, (a, others)) in contact_scenes().into_iter().enumerate() {
        let refs: Vec<&[Point3<f64>]> = others.iter().map(|o| o.as_slice()).collect();
        let r = reason(&a, &refs, &config).unwrap();
        assert_eq!(r.neighbours.len(), others.len(), "scene {s}");
        let a_vox = voxel_downsample(&a, config.voxel).unwrap();
        for n in &r.neighbours {
            let b: Vec<Point3<f64>> = voxel_downsample(&others[n.index], config.voxel)
                .unwrap()
                .into_iter()
                .filter(|q| distance_to_box(q, &a_vox) <= config.radius)
                .collect();
            let a_near: Vec<Point3<f64>> = a_vox
                .iter()
                .filter(|p| distance_to_box(p, &b) <= config.radius + config.contact_band)
                .copied()
                .collect();
            let whole = histogram(&a_near, &b, config.bins).unwrap();
            let what = format!("scene {s}, neighbour {}", n.index);
            assert_eq!(
                (n.distance, n.histogram.max),
                (whole.min, whole.max),
                "{what}"
            );
            let threshold = whole
                .close_threshold()
                .unwrap()
                .min(whole.min + config.contact_band);
            assert_eq!(n.close_threshold, threshold, "{what}");
            let nearest =
                |p: &Point3<f64>| b.iter().map(|q| (q - p).norm()).fold(f64::MAX, f64::min);
            let close: Vec<Point3<f64>> = a_near
                .iter()
                .filter(|p| {
                    let d = nearest(p);
                    d < threshold || d == whole.min
                })
                .copied()
                .collect();
            assert_eq!(n.close_voxels, close, "{what}");
            let st = n.normals;
            let refused = st.too_few_points + st.linear + st.ambiguous + st.not_flat;
            assert_eq!(
                st.clustered - st.from_neighbour + st.not_facing + refused,
                close.len(),
                "{what}: {st:?}"
            );
            kinds.too_few_points += st.too_few_points;
            kinds.linear += st.linear;
            kinds.ambiguous += st.ambiguous;
            kinds.not_flat += st.not_flat;
            kinds.not_facing += st.not_facing;
            kinds.from_neighbour += st.from_neighbour;
        }
    }
    // Every count was exercised.
    for (name, count) in [
        ("too_few_points", kinds.too_few_points),
        ("linear", kinds.linear),
        ("ambiguous", kinds.ambiguous),
        ("not_flat", kinds.not_flat),
        ("not_facing", kinds.not_facing),
        ("from_neighbour", kinds.from_neighbour),
    ] {
        assert!(count > 0, "no {name} in {kinds:?}");
    }
}

#[test]
fn a_neighbour_within_the_radius_by_its_box_but_not_by_its_points_is_none() {
    // Two balls on a diagonal 16 cm apart: their boxes are 11.6 cm apart, within the 15 cm
    // radius, their nearest points are not.
    let ball = |center: [f64; 3], seed| {
        sample(
            &Shape::Sphere {
                center: Point3::from(center),
                radius: 0.03,
            },
            &Sampling::new(POINTS, seed),
        )
    };
    let d = 0.22 / 3f64.sqrt();
    let a = ball([0.0; 3], 71);
    let b = ball([d, d, d], 72);
    assert!(run(&a, &[&b]).neighbours.is_empty());
    let nearer = ball([d * 0.9, d * 0.9, d * 0.9], 73);
    assert_eq!(run(&a, &[&nearer]).neighbours.len(), 1);
}

#[test]
fn a_flat_support_blocks_by_itself_where_no_normal_does() {
    // Lone points 5 mm over a slab seen from above (its top only), and one high above: no
    // close voxel has a normal of its own (too few neighbours) or one to borrow (B's nearest
    // voxel is under a voxel's width away), so only the surface can block moving down.
    let slab = seen_from(
        Shape::Box {
            center: Point3::new(0.0, 0.0, -0.005),
            half_extents: Vector3::new(0.2, 0.15, 0.005),
        },
        81,
        [0.0, 0.0, 1.0],
    );
    let mut lone: Cloud = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| Point3::new(-0.04 + 0.04 * i as f64, -0.04 + 0.04 * j as f64, 0.005))
        .collect();
    lone.push(Point3::new(0.0, 0.0, 0.08));
    let r = run(&lone, &[&slab]);
    let n = only(&r);
    assert_eq!(n.normals.clustered, 0, "{}", describe(n));
    let surface = n.surface.as_ref().expect("the slab's top is a surface");
    assert!(
        angle_deg(&surface.normal, &Vector3::z()) < 2.0,
        "{surface:?}"
    );
    assert!(surface.blocks);
    assert_eq!(n.clusters.len(), 1);
    assert_eq!(n.clusters[0].direction, -surface.normal);
    assert_eq!(n.clusters[0].weight, surface.share);
    assert!(!n.is_free(&-Vector3::z()) && n.is_free(&Vector3::z()));
}

#[test]
fn a_plank_end_on_to_a_face_blocks_it() {
    // A plank one voxel thick, its end 8 mm in front of the cube's +x face and its flat side
    // facing ±y: its own normal is at right angles to the face's, so only where it lies,
    // straight ahead of the middle of the face, says the face is blocked.
    let a = cube([0.0, 0.0, 0.03], [0.03; 3], 91);
    let plank: Cloud = (0..30)
        .flat_map(|i| (0..60).map(move |k| (i, k)))
        .map(|(i, k)| Point3::new(0.038 + 0.001 * i as f64, 0.001, 0.001 * k as f64))
        .collect();
    let r = run(&a, &[&plank]);
    let n = only(&r);
    assert!(!n.clusters.is_empty(), "{}", describe(n));
    assert!(
        angle_deg(&n.clusters[0].direction, &Vector3::x()) < 10.0,
        "{}",
        describe(n)
    );
    assert!(!n.is_free(&Vector3::x()) && n.is_free(&-Vector3::x()));
}
