//! Geometric reasoner timings: `cargo bench --bench geometry`.
//!
//! Two 10 cm cubes 5 mm apart with 5k, 20k and 100k surface points each (voxel counts stay
//! about the same, ~1100 per cube: the cost that grows with the points is downsampling), and a
//! 300k-point table-top scene of 20 segments reasoned for every neighbour of one main object.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{Point3, Vector3};
use secc::geometry::synth::{Sampling, Shape, sample};
use secc::geometry::{ReasonerConfig, histogram, histogram_naive, reason, voxel_downsample};

fn cube(center: [f64; 3], half: f64, points: usize, seed: u64) -> Vec<Point3<f64>> {
    let shape = Shape::Box {
        center: Point3::from(center),
        half_extents: Vector3::repeat(half),
    };
    sample(&shape, &Sampling::new(points, seed))
}

fn pair(points: usize) -> (Vec<Point3<f64>>, Vec<Point3<f64>>) {
    (
        cube([0.0, 0.0, 0.05], 0.05, points, 1),
        cube([0.105, 0.0, 0.05], 0.05, points, 2),
    )
}

/// A table and 19 objects on a 5 × 4 grid, 15k points each; the main is in the middle.
fn scene() -> (Vec<Point3<f64>>, Vec<Vec<Point3<f64>>>) {
    const POINTS: usize = 15_000;
    let table = sample(
        &Shape::Box {
            center: Point3::new(0.0, 0.0, -0.01),
            half_extents: Vector3::new(0.35, 0.3, 0.01),
        },
        &Sampling::new(POINTS, 100),
    );
    let mut others = vec![table];
    let mut main = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            let (x, y) = (-0.24 + 0.12 * i as f64, -0.18 + 0.12 * j as f64);
            let seed = 200 + (i * 4 + j) as u64;
            let sampling = Sampling::new(POINTS, seed);
            let shape = match (i + j) % 3 {
                0 => Shape::Box {
                    center: Point3::new(x, y, 0.04),
                    half_extents: Vector3::new(0.05, 0.04, 0.04),
                },
                1 => Shape::Sphere {
                    center: Point3::new(x, y, 0.045),
                    radius: 0.045,
                },
                _ => Shape::Cylinder {
                    base: Point3::new(x, y, 0.0),
                    radius: 0.04,
                    height: 0.1,
                    top: false,
                    bottom: true,
                },
            };
            let points = sample(&shape, &sampling);
            if (i, j) == (2, 1) {
                main = points;
            } else if others.len() < 20 {
                others.push(points);
            }
        }
    }
    others.truncate(19);
    (main, others)
}

fn benches(c: &mut Criterion) {
    let config = ReasonerConfig::default();
    let mut group = c.benchmark_group("geometry");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    for points in [5_000usize, 20_000, 100_000] {
        let (a, b) = pair(points);
        group.bench_with_input(BenchmarkId::new("downsample", points), &a, |bench, a| {
            bench.iter(|| voxel_downsample(black_box(a), config.voxel))
        });
        group.bench_with_input(
            BenchmarkId::new("reason_one_neighbour", points),
            &(&a, &b),
            |bench, (a, b)| bench.iter(|| reason(black_box(a), &[b.as_slice()], &config)),
        );
        let (va, vb) = (
            voxel_downsample(&a, config.voxel).unwrap_or_default(),
            voxel_downsample(&b, config.voxel).unwrap_or_default(),
        );
        group.bench_with_input(
            BenchmarkId::new("histogram_voxels_streamed", points),
            &(&va, &vb),
            |bench, (va, vb)| bench.iter(|| histogram(black_box(va), vb, config.bins)),
        );
        group.bench_with_input(
            BenchmarkId::new("histogram_voxels_naive", points),
            &(&va, &vb),
            |bench, (va, vb)| bench.iter(|| histogram_naive(black_box(va), vb, config.bins)),
        );
    }
    // All raw points without voxels: 25 M distances. The naive version stores them (200 MB);
    // at 20k points it would need 3.2 GB, so only the streamed one runs there.
    let (a, b) = pair(5_000);
    group.sample_size(10);
    group.bench_function("histogram_raw_streamed/5000", |bench| {
        bench.iter(|| histogram(black_box(&a), &b, config.bins))
    });
    group.bench_function("histogram_raw_naive/5000", |bench| {
        bench.iter(|| histogram_naive(black_box(&a), &b, config.bins))
    });
    let (main, others) = scene();
    let slices: Vec<&[Point3<f64>]> = others.iter().map(Vec::as_slice).collect();
    let total: usize = main.len() + others.iter().map(Vec::len).sum::<usize>();
    group.sample_size(20);
    group.bench_function(format!("scene_{total}_points_20_segments"), |bench| {
        bench.iter(|| reason(black_box(&main), &slices, &config))
    });
    group.finish();
}

criterion_group!(geometry, benches);
criterion_main!(geometry);
