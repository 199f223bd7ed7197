//! Renders the reasoning for a synthetic scene to SVG, to check it by eye:
//! `cargo run --example geometry_svg -- fig6|boxed|plate out.svg`.

use nalgebra::{Point3, Vector3};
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
    let slices: Vec<&[Point3<f64>]> = others.iter().map(|(_, p)| p.as_slice()).collect();
    let reasoning = reason(&main, &slices, &ReasonerConfig::default())?;
    let named: Vec<(&str, &[Point3<f64>])> =
        others.iter().map(|(n, p)| (*n, p.as_slice())).collect();
    let up = Vector3::z();
    std::fs::write(out, render_svg(&main, &named, &reasoning, main_name, &up))?;
    Ok(())
}
