//! The cost of an exact modal tail (`bank` module) on a set the size of
//! JSBSim's c172p (issue 11): 4 inputs, 10 outputs, 40 pairs with short FIR
//! heads (24 taps, 0.2 s at 120 Hz) and a tail of 10 slow states in real
//! Schur form — phugoid and Dutch-roll-like pairs, spiral and two real
//! poles, heading (a pole at one) and altitude (a double integrator, a
//! Jordan block at one) — with a row on all 40 pairs.
//!
//! Benched: `respond` (right after an `advance`, as the real-time loop
//! calls it), a whole cycle (`respond` + `advance`), the same cycle with
//! the head alone (what the tail adds), and with a dense `a` of the same
//! size (what the quasi-triangular layout saves).
//!
//! `cargo bench -p convo-engine --bench tail`; see BENCHMARKS.md.

use std::hint::black_box;
use std::time::Duration;

use convo_engine::{Engine, EngineSpec, Kernels, ModalTail, PairKernel, StrategyKind, TailRow};
use criterion::{criterion_group, criterion_main, Criterion};

const M: usize = 4;
const P: usize = 10;
const N: usize = 10;

/// A deterministic number in [−1, 1).
fn det(k: usize) -> f64 {
    ((k as f64 * 0.618_033_988_75).fract() * 2.0) - 1.0
}

/// The c172p-sized set; `dense` fills `a` below its quasi-triangle too.
fn c172p_sized(dense: bool) -> EngineSpec {
    let mut a = vec![0.0; N * N];
    let rot = |a: &mut Vec<f64>, at: usize, r: f64, w: f64| {
        let (c, s) = (r * w.cos(), r * w.sin());
        a[at * N + at] = c;
        a[at * N + at + 1] = s;
        a[(at + 1) * N + at] = -s;
        a[(at + 1) * N + at + 1] = c;
    };
    rot(&mut a, 0, 0.9999, 0.004); // phugoid
    rot(&mut a, 2, 0.995, 0.02); // Dutch roll (slow end)
    for (i, pole) in [(4, 0.9995), (5, 0.998), (6, 0.99), (7, 1.0), (8, 1.0), (9, 1.0)] {
        a[i * N + i] = pole;
    }
    a[8 * N + 9] = 1.0 / 120.0; // altitude: the Jordan block
    for r in 0..N {
        for c in r + 2..N {
            if !(8..=9).contains(&r) {
                a[r * N + c] = 1e-3 * det(r * N + c);
            }
        }
        if dense {
            for c in 0..r.saturating_sub(1) {
                a[r * N + c] = 1e-4 * det(7 * r + c);
            }
        }
    }
    let b = (0..N * M).map(|k| 1e-2 * det(3 * k + 1)).collect();
    let mut pairs = Vec::new();
    let mut rows = Vec::new();
    for i in 0..P {
        for j in 0..M {
            let taps = (0..24).map(|k| 0.01 * det(i * 97 + j * 31 + k) * (-(k as f64) / 6.0).exp()).collect();
            pairs.push(PairKernel { input: j, output: i, taps });
            rows.push(TailRow {
                input: j,
                output: i,
                c: (0..N).map(|s| det(i * 13 + j * 7 + s * 3)).collect(),
            });
        }
    }
    EngineSpec {
        n_inputs: M,
        n_outputs: P,
        output_order: vec![0; P],
        pairs,
        tail: Some(ModalTail { n_states: N, a, b, rows }),
    }
}

fn inputs(n: usize) -> [f64; M] {
    std::array::from_fn(|j| 0.1 + (0.01 * (n as f64) * (j + 1) as f64).sin())
}

fn warmed(spec: &EngineSpec, kind: StrategyKind) -> Engine {
    let mut engine = Engine::with_kind(spec, kind).unwrap();
    let mut out = [0.0; P];
    for n in 0..2_000 {
        engine.respond(&inputs(n), &mut out);
        engine.advance();
    }
    engine
}

fn bench_tail(c: &mut Criterion) {
    let spec = c172p_sized(false);
    let head_only = EngineSpec { tail: None, ..spec.clone() };
    let dense = c172p_sized(true);
    for (name, s) in [("tail", &spec), ("dense_a", &dense), ("head_only", &head_only)] {
        eprintln!(
            "c172p_sized/{name}: tail multiply-adds per cycle {}",
            Kernels::new(s).unwrap().tail_multiply_adds()
        );
    }
    let mut group = c.benchmark_group("c172p_sized");
    group.sample_size(30).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let mut out = [0.0; P];
    let mut engine = warmed(&spec, StrategyKind::Direct);
    let mut n = 0usize;
    group.bench_function("respond", |b| {
        // `respond` right after an `advance`, timed alone (the advance is outside the timing).
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                n += 1;
                let f = inputs(n);
                let t0 = std::time::Instant::now();
                engine.respond(black_box(&f), &mut out);
                total += t0.elapsed();
                black_box(&out);
                engine.advance();
            }
            total
        })
    });
    for (name, s) in [("cycle", &spec), ("cycle_dense_a", &dense), ("cycle_head_only", &head_only)] {
        let mut engine = warmed(s, StrategyKind::Direct);
        group.bench_function(name, |b| {
            b.iter(|| {
                n += 1;
                engine.respond(black_box(&inputs(n)), &mut out);
                engine.advance();
                black_box(&out);
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_tail
}
criterion_main!(benches);
