//! Loading a library of 13 configurations of a 36-pair vehicle (6 inputs ×
//! 6 outputs, 300 to 3000 taps per pair, each configuration overriding 3
//! pairs): every configuration read, validated and resolved, as a flight loop
//! holds them. Target: well under a second.
//!
//! `cargo bench -p convo-signatures --bench library`

use convo_signatures::library::{self, Library, Pick};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn vehicle(variant: f64) -> SignatureSet {
    let inputs: Vec<Channel> = (0..6).map(|j| Channel::new(format!("in{j}"), "1")).collect();
    let outputs: Vec<Channel> = (0..6).map(|i| Channel::new(format!("out{i}"), "1")).collect();
    let mut signatures = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            let n = 300 + (i * 6 + j) * 77; // 300 … 2995 taps
            let taps = (0..n)
                .map(|k| {
                    let t = k as f64 * 0.01;
                    (-t / (0.5 + i as f64 + variant)).exp() * (t * (1.0 + j as f64)).sin() * 1e-2
                })
                .collect();
            signatures.push(Signature { input: j, output: i, taps });
        }
    }
    SignatureSet {
        name: "bench".into(),
        dt: 0.01,
        inputs,
        outputs,
        output_order: vec![0; 6],
        signatures,
        provenance: Provenance::default(),
        tail: None,
    }
}

fn load(c: &mut Criterion) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bench.lib");
    Library::create(&dir, "bench", "36 pairs, 13 configurations", &vehicle(0.0)).unwrap();
    for k in 0..13 {
        let from = vehicle(0.1 * (k + 1) as f64);
        let pairs: Vec<String> =
            (0..3).map(|p| format!("in{}->out{}", (k + p) % 6, (k + 2 * p) % 6)).collect();
        Library::add(&dir, &format!("config{k:02}"), "", &from, "bench", Pick::Pairs(&pairs)).unwrap();
    }
    let taps: usize = vehicle(0.0).signatures.iter().map(|s| s.taps.len()).sum();
    eprintln!("library: baseline 36 pairs, {taps} taps; 13 configurations × 3 pairs");
    let mut g = c.benchmark_group("library 13 configurations x 36 pairs");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("load (open, validate, resolve all)", |b| {
        b.iter(|| {
            let sets = library::load(&dir).unwrap();
            assert_eq!(sets.len(), 14);
            sets
        })
    });
    g.bench_function("open only", |b| b.iter(|| Library::open(&dir).unwrap()));
    g.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
