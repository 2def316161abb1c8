//! Loading a 72-pair set of 7000-tap kernels (the engine issue's case (b):
//! 12 inputs × 6 outputs, 7 s at 1 kHz). Target: under 100 ms.
//!
//! `cargo bench -p convo-signatures --bench load`

use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn big_set() -> SignatureSet {
    let inputs: Vec<Channel> = (0..12).map(|j| Channel::new(format!("in{j}"), "1")).collect();
    let outputs: Vec<Channel> = (0..6).map(|i| Channel::new(format!("out{i}"), "1")).collect();
    let mut signatures = Vec::new();
    for i in 0..6 {
        for j in 0..12 {
            // A lightly damped second-order kernel: full-precision values, as a builder writes them.
            let taps = (0..7000)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    (-t / (0.5 + i as f64)).exp() * (t * (3.0 + j as f64)).sin() * 1e-3
                })
                .collect();
            signatures.push(Signature { input: j, output: i, taps });
        }
    }
    SignatureSet {
        name: "bench".into(),
        dt: 1e-3,
        inputs,
        outputs,
        output_order: vec![0; 6],
        signatures,
        provenance: Provenance::default(),
        tail: None,
    }
}

fn load(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.set");
    io::save(&big_set(), &path).unwrap();
    let mut g = c.benchmark_group("load 72 pairs x 7000 taps");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("binary (normal path)", |b| b.iter(|| io::load(&path).unwrap()));
    let csv_only = dir.path().join("csv-only.set");
    io::save(&big_set(), &csv_only).unwrap();
    std::fs::remove_file(csv_only.join(io::KERNELS_BIN)).unwrap();
    g.bench_function("csv fallback", |b| b.iter(|| io::load(&csv_only).unwrap()));
    g.finish();
    let set = big_set();
    c.bench_function("save 72 pairs x 7000 taps", |b| b.iter(|| io::save(&set, &path).unwrap()));
}

criterion_group!(benches, load);
criterion_main!(benches);
