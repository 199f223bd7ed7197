//! Reading a 300k-point `PointXYZL` PCD (LCCP's output shape) in each encoding.
//!
//! `cargo bench --bench cloud_io`; the medians are printed at the end (from criterion's
//! `estimates.json`).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use nalgebra::Point3;
use secc::cloud::{LabelledCloud, PcdData, read_pcd, write_pcd};

const POINTS: usize = 300_000;
const ENCODINGS: [(PcdData, &str); 3] = [
    (PcdData::Ascii, "ascii"),
    (PcdData::Binary, "binary"),
    (PcdData::BinaryCompressed, "binary_compressed"),
];

/// A table-top-like cloud: a grid of depth samples with smooth surfaces, 24 segments.
fn cloud() -> LabelledCloud {
    let side = (POINTS as f64).sqrt().ceil() as usize;
    let (points, labels) = (0..POINTS)
        .map(|i| {
            let (u, v) = (
                (i % side) as f64 / side as f64,
                (i / side) as f64 / side as f64,
            );
            let z = 1.0 + 0.1 * (6.0 * u).sin() * (4.0 * v).cos();
            let label = (u * 6.0) as u32 + 6 * (v * 4.0) as u32;
            (Point3::new(u - 0.5, v - 0.5, z), label)
        })
        .unzip();
    LabelledCloud {
        points,
        labels,
        colors: None,
        labelled: true,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let cloud = cloud();
    let mut group = c.benchmark_group("read_pcd_300k");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(6));
    for (encoding, name) in ENCODINGS {
        let bytes = write_pcd(&cloud, encoding);
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        group.bench_function(name, |b| {
            // `ok()`: the error (a cause at a place) is larger than clippy likes in a result.
            b.iter(|| {
                read_pcd(black_box(&bytes), "bench.pcd", None)
                    .map(|c| c.len())
                    .ok()
            })
        });
    }
    group.finish();
}

/// Prints each benchmark's median from criterion's saved estimates.
fn print_medians() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion/read_pcd_300k");
    println!("\nmedians (read_pcd, {POINTS} points):");
    for (_, name) in ENCODINGS {
        let path = dir.join(name).join("new/estimates.json");
        let median = std::fs::read_to_string(&path)
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .and_then(|json| json["median"]["point_estimate"].as_f64());
        match median {
            Some(ns) => println!("  {name:<18} {:>9.2} ms", ns / 1e6),
            None => println!("  {name:<18} (no estimate at {})", path.display()),
        }
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench(&mut criterion);
    criterion.final_summary();
    print_medians();
}
