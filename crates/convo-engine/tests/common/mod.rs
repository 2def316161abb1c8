//! Test helpers: an independent reference (the convolution sum written out)
//! and proptest generators of random specs.
#![allow(dead_code)]

pub mod zoh;

use convo_engine::{Engine, EngineSpec, EngineState, Form, PairKernel};
use proptest::prelude::*;

/// `G_{i,N}` for every cycle, straight from the definition: the stored-form
/// convolution `z_{i,N} = Σ_j Σ_{K≤N} F_{j,K} v_ij[N−K]`, then the `r_i`-fold
/// running sum. `inputs[N][j]` is `F_{j,N}`.
pub fn reference(spec: &EngineSpec, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    reference_switched(spec, spec, usize::MAX, inputs)
}

/// As [`reference`], but inputs at cycles `K ≥ s` go through `new` instead of
/// `old` (the `continue` switch); both specs must have the same orders.
pub fn reference_switched(
    old: &EngineSpec,
    new: &EngineSpec,
    s: usize,
    inputs: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    let n = inputs.len();
    let p = old.n_outputs;
    let mut z = vec![vec![0.0; p]; n];
    for (nn, zn) in z.iter_mut().enumerate() {
        for (k, f) in inputs.iter().enumerate().take(nn + 1) {
            let spec = if k < s { old } else { new };
            for pair in &spec.pairs {
                if let Some(w) = pair.taps.get(nn - k) {
                    zn[pair.output] += f[pair.input] * w;
                }
            }
        }
    }
    for i in 0..p {
        for _ in 0..old.output_order[i] {
            let mut sum = 0.0;
            for zn in z.iter_mut() {
                sum += zn[i];
                zn[i] = sum;
            }
        }
    }
    z
}

/// Flies `engine` through `inputs` (one respond + advance per cycle).
pub fn fly(engine: &mut Engine, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    inputs
        .iter()
        .map(|f| {
            let mut g = vec![0.0; engine.n_outputs()];
            engine.respond(f, &mut g);
            engine.advance();
            g
        })
        .collect()
}

/// Largest |a − b| over all cycles and outputs, relative to max(1, largest |b|).
pub fn rel_err(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = b.iter().flatten().fold(1.0f64, |s, v| s.max(v.abs()));
    a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / scale
}

/// A random spec: 1–3 inputs and outputs, each pair present with probability
/// 2/3, lengths 1–`max_len`, orders 0–`max_order`.
pub fn arb_spec(max_len: usize, max_order: u8) -> impl Strategy<Value = EngineSpec> {
    arb_spec_sized(3, max_len, max_order)
}

/// As [`arb_spec`] with up to `max_inputs` inputs.
pub fn arb_spec_sized(max_inputs: usize, max_len: usize, max_order: u8) -> impl Strategy<Value = EngineSpec> {
    (1usize..=max_inputs, 1usize..4).prop_flat_map(move |(m, p)| {
        let pairs =
            proptest::collection::vec((0u8..3, proptest::collection::vec(-1.0f64..1.0, 1..=max_len)), m * p);
        let orders = proptest::collection::vec(0u8..=max_order, p);
        (Just(m), Just(p), orders, pairs).prop_map(|(m, p, output_order, cells)| EngineSpec {
            n_inputs: m,
            n_outputs: p,
            output_order,
            pairs: cells
                .into_iter()
                .enumerate()
                .filter(|(_, (present, _))| *present > 0)
                .map(|(c, (_, taps))| PairKernel { input: c % m, output: c / m, taps })
                .collect(),
            tail: None,
        })
    })
}

/// A random input sequence of `cycles` rows of `m` values, about a quarter exactly zero.
pub fn arb_inputs(m: usize, cycles: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Vec<f64>>> {
    let value = prop_oneof![1 => Just(0.0), 3 => -1.0f64..1.0];
    proptest::collection::vec(proptest::collection::vec(value, m), cycles)
}

/// Two random configurations of one vehicle (same channels: the second's
/// inputs and outputs cut to the first's), an input sequence of `cycles`
/// and two cycles `s ≤ n` (`s` below `switch_at`, `n − s` below 40): the
/// switching tests' case. `taps` are the two configurations' largest kernels.
pub fn arb_pair(
    taps: (usize, usize),
    max_order: u8,
    cycles: std::ops::Range<usize>,
    switch_at: usize,
) -> impl Strategy<Value = (EngineSpec, EngineSpec, Vec<Vec<f64>>, usize, usize)> {
    arb_spec(taps.0, max_order)
        .prop_flat_map(move |a| {
            let (m, p) = (a.n_inputs, a.n_outputs);
            let b = arb_spec(taps.1, max_order).prop_filter_map("same channels", move |mut b| {
                if b.n_outputs < p {
                    return None;
                }
                b.n_inputs = m;
                b.n_outputs = p;
                b.output_order.truncate(p);
                b.pairs.retain(|q| q.input < m && q.output < p);
                Some(b)
            });
            (Just(a), b, arb_inputs(m, cycles.clone()), 0usize..switch_at, 0usize..40)
        })
        .prop_map(|(a, b, x, s, d)| {
            let s = s.min(x.len() - 1);
            let n = (s + d).min(x.len() - 1);
            (a, b, x, s, n)
        })
}

/// Two engines flying `forms[0]` over `x[..t]`, switched `continue` to
/// `forms[1]` and flown on to `s`: the first exported by `export_state`
/// (its pending work completed at once), the second by
/// `export_state_deferred` and then `complete_pending` (off the thread).
pub fn completing_and_deferred_exports(
    forms: &[Form],
    x: &[Vec<f64>],
    t: usize,
    s: usize,
) -> ([Engine; 2], [EngineState; 2]) {
    let mut engines = [Engine::from_form(forms[0].clone()), Engine::from_form(forms[0].clone())];
    let mut states = [engines[0].zeroed_state(), engines[1].zeroed_state()];
    for e in &mut engines {
        fly(e, &x[..t]);
        e.switch_form(&mut forms[1].clone()).unwrap();
        fly(e, &x[t..s]);
    }
    engines[0].export_state(&mut states[0]).unwrap();
    engines[1].export_state_deferred(&mut states[1]).unwrap();
    states[1].complete_pending();
    (engines, states)
}

/// Per output, the largest difference between two states' partial answers.
pub fn partial_answer_differences(a: &EngineState, b: &EngineState, outputs: usize) -> Vec<f64> {
    (0..outputs)
        .map(|i| {
            let (p, q) = (a.partial_answers.output(i), b.partial_answers.output(i));
            p.iter().zip(q).fold(0.0f64, |m, (u, v)| m.max((u - v).abs()))
        })
        .collect()
}
