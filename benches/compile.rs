//! Parse + check + compile: the shipped ontology, and generated ontologies of 1k, 10k and 100k
//! actions (the shipped roles and categories, then copies of its actions under new names).
//!
//! Run: `cargo bench --bench compile`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn shipped() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ontology.sec"))
        .expect("ontology.sec")
}

/// The shipped preamble (roles, properties, categories) and `n` actions cycled from it.
fn generated(n: usize) -> String {
    let text = shipped();
    let first_action = text
        .find("\n/// Hit the main")
        .expect("punch is the first action");
    let (preamble, actions) = text.split_at(first_action);
    let blocks: Vec<&str> = actions.split("\naction ").skip(1).collect();
    let mut out = String::from(preamble);
    for i in 0..n {
        let block = blocks[i % blocks.len()];
        // `punch "punch" {...}` -> `punch_17 "punch 17" {...}`
        let (ident, rest) = block.split_once(' ').expect("an identifier");
        let (name, body) = rest[1..].split_once('"').expect("a display name");
        let body = body.split("\n/// ").next().unwrap_or(body);
        out.push_str(&format!("\naction {ident}_{i} \"{name} {i}\"{body}\n"));
    }
    out
}

fn bench(c: &mut Criterion) {
    let text = shipped();
    c.bench_function("compile/shipped", |b| {
        b.iter(|| {
            secc::compile_str(black_box(&text), "ontology.sec").map(|c| c.ontology.actions.len())
        })
    });
    c.bench_function("parse/shipped", |b| {
        b.iter(|| secc::syntax::parse(black_box(&text)).map(|f| f.items.len()))
    });
    let mut group = c.benchmark_group("compile/generated");
    group.sample_size(10);
    for n in [1_000, 10_000, 100_000] {
        let text = generated(n);
        assert!(
            secc::compile_str(&text, "gen.sec").is_ok(),
            "the generated ontology compiles"
        );
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| {
                secc::compile_str(black_box(text), "gen.sec").map(|c| c.ontology.actions.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
