//! Renders the reasoning for a synthetic scene to SVG, to check it by eye:
//! `cargo run --example geometry_svg -- fig6|boxed|plate out.svg [TILT_DEG]`. A tilt puts the
//! scene in the frame of a camera looking down at the table by that angle (+z depth, +y down, as
//! a Kinect's), and the picture is drawn with the scene's up in that frame.

use nalgebra::{Point3, Rotation3, Vector3};
use secc::geometry::synth::{Sampling, Shape, sample};
use secc::geometry::{ReasonerConfig, reason, render_svg};

/// One object's points.
type Cloud = Vec<Point3<f64>>;

fn cuboid(center: [f64; 3], half: [f64; 3], seed: u64) -> Vec<Point3<f64>> {
    let shape = Shape::Box {
        center: Point3::from(center),
        half_extents: Vector3::from(half),
    };
    sample(&shape, &Sampling::new(8000, seed))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map_or("fig6", String::as_str);
    let out = args.get(2).map_or("reasoning.svg", String::as_str);
    let tilt: f64 = args.get(3).map_or(Ok(0.0), |t| t.parse())?;
    let table = cuboid([0.0, 0.0, -0.005], [0.2, 0.15, 0.005], 3);
    let (main_name, main, others): (&str, Cloud, Vec<(&str, Cloud)>) = match scene {
        "boxed" => (
            "boxed cube",
            cuboid([0.0, 0.0, 0.03], [0.03; 3], 1),
            vec![
                (
                    "east wall",
                    cuboid([0.055, 0.0, 0.04], [0.02, 0.06, 0.04], 4),
                ),
                (
                    "west wall",
                    cuboid([-0.055, 0.0, 0.04], [0.02, 0.06, 0.04], 5),
                ),
                (
                    "north wall",
                    cuboid([0.0, 0.055, 0.04], [0.06, 0.02, 0.04], 6),
                ),
                (
                    "south wall",
                    cuboid([0.0, -0.055, 0.04], [0.06, 0.02, 0.04], 7),
                ),
                ("table", table),
            ],
        ),
        "plate" => (
            "apple",
            sample(
                &Shape::Sphere {
                    center: Point3::new(0.0, 0.0, 0.05),
                    radius: 0.05,
                },
                &Sampling::new(8000, 8),
            ),
            vec![("plate", table)],
        ),
        _ => (
            "main cube",
            cuboid([0.0, 0.0, 0.03], [0.03; 3], 1),
            vec![
                ("blue cube", cuboid([0.07, 0.0, 0.03], [0.03; 3], 2)),
                ("table", table),
            ],
        ),
    };
    let (main, others, up) = if tilt == 0.0 {
        (main, others, Vector3::z())
    } else {
        let camera = tilted(tilt);
        let turn = |c: Cloud| -> Cloud { c.iter().map(|p| camera * p).collect() };
        let others = others.into_iter().map(|(n, c)| (n, turn(c))).collect();
        (turn(main), others, camera * Vector3::z())
    };
    let slices: Vec<&[Point3<f64>]> = others.iter().map(|(_, p)| p.as_slice()).collect();
    let reasoning = reason(&main, &slices, &ReasonerConfig::default())?;
    let named: Vec<(&str, &[Point3<f64>])> =
        others.iter().map(|(n, p)| (*n, p.as_slice())).collect();
    std::fs::write(out, render_svg(&main, &named, &reasoning, main_name, &up))?;
    Ok(())
}

/// From the table's frame to that of a camera tilted `degrees` below the horizontal (+z depth,
/// +y down): up becomes (0, −cos t, −sin t), (0, −0.77, −0.64) at 40°.
fn tilted(degrees: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), (90.0 + degrees).to_radians())
}
