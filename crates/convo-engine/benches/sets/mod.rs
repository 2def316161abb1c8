//! The benchmark sets, shared by the benches: (a) the paper's application,
//! (b) full 6-DOF 72 × 7000 at 1 kHz, (c) long, lightly damped 52 × 15000 at
//! 100 Hz (see BENCHMARKS.md), their inputs, and per-cycle percentiles.
#![allow(dead_code)]

use convo_engine::{EngineSpec, PairKernel};

/// A stored-form kernel: `w[k] = a·e^{−σt}·sin(ω t + φ)`, `t = k·dt`, with
/// `σ` such that it decays by 1e-9 over `len` taps.
pub fn kernel(len: usize, dt: f64, seed: usize) -> Vec<f64> {
    let span = len as f64 * dt;
    let sigma = (1e9f64).ln() / span;
    let omega = 1.5 + (seed * 37 % 23) as f64 * 0.25; // 1.5 … 7 rad/s
    let phase = (seed * 13 % 7) as f64 * 0.4;
    let gain = 1e-3 * (1.0 + (seed % 5) as f64);
    (0..len)
        .map(|k| {
            let t = k as f64 * dt;
            gain * (-sigma * t).exp() * (omega * t + phase).sin()
        })
        .collect()
}

pub struct Scenario {
    pub name: &'static str,
    pub spec: EngineSpec,
}

pub fn scenario(
    name: &'static str,
    m: usize,
    p: usize,
    dt: f64,
    len: impl Fn(usize) -> Option<usize>,
) -> Scenario {
    let pairs = (0..p * m)
        .filter_map(|c| len(c).map(|l| PairKernel { input: c % m, output: c / m, taps: kernel(l, dt, c) }))
        .collect();
    Scenario {
        name,
        spec: EngineSpec { n_inputs: m, n_outputs: p, output_order: vec![0; p], pairs, tail: None },
    }
}

pub fn scenarios() -> Vec<Scenario> {
    // (a) 18 lengths from 50 to 175 taps (2 to 7 s at 40 ms), summing to 1688, spread over the pairs.
    const PAPER: [usize; 18] =
        [50, 51, 52, 54, 58, 62, 67, 72, 79, 86, 95, 104, 114, 124, 136, 148, 161, 175];
    let a = scenario("a_paper_18x25Hz", 3, 6, 0.04, |c| Some(PAPER[c * 7 % 18]));
    assert_eq!(a.spec.total_taps(), 1688);
    let b = scenario("b_6dof_72x7000", 12, 6, 0.001, |_| Some(7000));
    let c = scenario("c_long_52x15000", 9, 6, 0.01, |c| (c != 8 && c != 40).then_some(15000));
    assert_eq!(c.spec.pairs.len(), 52);
    vec![a, b, c]
}

pub fn inputs(m: usize, n: usize) -> Vec<f64> {
    (0..m).map(|j| 0.1 + (0.01 * (n as f64) * (j + 1) as f64).sin()).collect()
}

/// `[min, median, p99, max]` of a sample, in ns.
pub fn percentiles(mut v: Vec<f64>) -> [f64; 4] {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q) as usize];
    [v[0], at(0.5), at(0.99), v[v.len() - 1]]
}

pub fn show(what: &str, ns: [f64; 4]) {
    let f = |x: f64| if x < 1e4 { format!("{x:.0} ns") } else { format!("{:.1} µs", x / 1e3) };
    println!(
        "  {what:<22} min {:>9}  median {:>9}  p99 {:>9}  max {:>9}",
        f(ns[0]),
        f(ns[1]),
        f(ns[2]),
        f(ns[3])
    );
}
