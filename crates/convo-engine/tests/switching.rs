//! Configuration switches in flight, against independent expectations:
//! `continue` against the convolution sum with the old kernels for inputs
//! before the switch and the new ones after; `replay` against the new
//! configuration flown from the start.

mod common;

use common::{arb_pair, fly, reference, reference_switched, rel_err};
use convo_engine::{Engine, EngineSpec, EngineState, InputHistory, Kernels, PairKernel, SwitchError};
use proptest::prelude::*;

const TOL: f64 = 1e-9;

/// Flies cycles `range` of `x`, collecting the outputs.
fn fly_range(engine: &mut Engine, x: &[Vec<f64>], range: std::ops::Range<usize>, out: &mut Vec<Vec<f64>>) {
    out.extend(fly(engine, &x[range]));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn continue_is_old_dynamics_for_past_inputs_and_new_for_new((a, b, x, s, _) in arb_pair((30, 45), 3, 20..100, 60)) {
        let mut kernels = Kernels::for_configurations(&[a.clone(), b.clone()]).unwrap();
        let mut new = kernels.pop().unwrap();
        let mut engine = Engine::from_kernels(kernels.pop().unwrap());
        let mut got = Vec::new();
        fly_range(&mut engine, &x, 0..s, &mut got);
        engine.switch_continue(&mut new).unwrap();
        fly_range(&mut engine, &x, s..x.len(), &mut got);
        // Both at the common orders; the reference is written at the raised orders too.
        let orders = engine.output_order().to_vec();
        let want = reference_switched(&a.raised_to(&orders).unwrap(), &b.raised_to(&orders).unwrap(), s, &x);
        prop_assert!(rel_err(&got, &want) < TOL, "error {}", rel_err(&got, &want));
        // The old kernels came back: switching back is continue again.
        prop_assert_eq!(new.n_pairs(), Kernels::for_configurations(&[a.clone(), b]).unwrap()[0].n_pairs());
    }

    #[test]
    fn replay_from_the_correction_on_is_the_new_configuration_from_the_start((a, b, x, s, n) in arb_pair((30, 45), 3, 20..100, 60)) {
        let kernels = Kernels::for_configurations(&[a, b.clone()]).unwrap();
        let window = kernels[0].capacity().iter().copied().max().unwrap() + 40;
        let mut engine = Engine::from_kernels(kernels[0].clone());
        let mut new = kernels[1].clone();
        let mut history = InputHistory::new(x[0].len(), window);
        let mut exported = engine.zeroed_state();
        let mut got = Vec::new();
        fly_range(&mut engine, &x, 0..s, &mut got);
        // Boundary S: export, switch (continue) at once.
        engine.export_state(&mut exported).unwrap();
        engine.switch_continue(&mut new).unwrap();
        // Flown on to N; the history (kept off the thread) records every input meanwhile.
        fly_range(&mut engine, &x, s..n, &mut got);
        for f in &x[..n] {
            history.push(f);
        }
        // Off the thread: Δ = replay(new, inputs < S) − X_S; at N it is added.
        let mut delta = EngineState::replay_correction(&kernels[1], &history, &exported).unwrap();
        engine.add_state(&mut delta).unwrap();
        fly_range(&mut engine, &x, n..x.len(), &mut got);
        let orders = engine.output_order().to_vec();
        let want = reference(&b.raised_to(&orders).unwrap(), &x);
        prop_assert!(rel_err(&got[n..], &want[n..]) < TOL, "error {}", rel_err(&got[n..], &want[n..]));
    }

    /// The replayed state is the state an engine reaches by flying the inputs.
    #[test]
    fn replay_state_equals_the_flown_state((a, _b, x, _s, _n) in arb_pair((30, 45), 3, 20..100, 60)) {
        let kernels = Kernels::new(&a).unwrap();
        let mut engine = Engine::from_kernels(kernels.clone());
        let mut history = InputHistory::new(a.n_inputs, 64);
        for f in &x {
            history.push(f);
        }
        fly(&mut engine, &x);
        let mut flown = engine.zeroed_state();
        engine.export_state(&mut flown).unwrap();
        let replayed = EngineState::replay(&kernels, &history).unwrap();
        prop_assert_eq!(replayed.cycle, flown.cycle);
        let scale = flown.integrators.iter().flatten().fold(1.0f64, |s, v| s.max(v.abs()));
        for i in 0..a.n_outputs {
            for (p, q) in replayed.partial_answers.output(i).iter().zip(flown.partial_answers.output(i)) {
                prop_assert!((p - q).abs() < 1e-12 * scale);
            }
            for (p, q) in replayed.integrators[i].iter().zip(&flown.integrators[i]) {
                prop_assert!((p - q).abs() < 1e-12 * scale);
            }
        }
    }

    /// Export then import into a fresh engine continues the flight exactly;
    /// free evolution of a state equals flying zero inputs.
    #[test]
    fn export_import_and_free_evolution((a, _b, x, s, n) in arb_pair((30, 45), 3, 20..100, 60)) {
        let mut engine = Engine::new(&a).unwrap();
        fly(&mut engine, &x[..s]);
        let mut state = engine.zeroed_state();
        engine.export_state(&mut state).unwrap();
        let mut other = Engine::new(&a).unwrap();
        fly(&mut other, &vec![vec![0.0; a.n_inputs]; s]); // bring its cycle count to S
        other.import_state(&state).unwrap();
        prop_assert_eq!(fly(&mut other, &x[s..]), fly(&mut engine, &x[s..]));

        // Free evolution over n − s cycles (+ a long stretch past the ring) vs flying zeros.
        let cycles = (n - s) + if n.is_multiple_of(2) { 150 } else { 0 };
        let mut fresh = Engine::new(&a).unwrap();
        fly(&mut fresh, &x[..s]);
        fly(&mut fresh, &vec![vec![0.0; a.n_inputs]; cycles]);
        let mut flown = fresh.zeroed_state();
        fresh.export_state(&mut flown).unwrap();
        state.advance_free(cycles as u64);
        prop_assert_eq!(state.cycle, flown.cycle);
        let scale = flown.integrators.iter().flatten().fold(1.0f64, |s, v| s.max(v.abs()));
        for (p, q) in state.integrators.iter().flatten().zip(flown.integrators.iter().flatten()) {
            prop_assert!((p - q).abs() < 1e-10 * scale, "{} vs {}", p, q);
        }
        for i in 0..a.n_outputs {
            for (p, q) in state.partial_answers.output(i).iter().zip(flown.partial_answers.output(i)) {
                prop_assert!((p - q).abs() < 1e-10 * scale);
            }
        }
    }
}

fn spec(orders: Vec<u8>, len: usize) -> EngineSpec {
    let p = orders.len();
    EngineSpec {
        n_inputs: 1,
        n_outputs: p,
        output_order: orders,
        pairs: (0..p).map(|i| PairKernel { input: 0, output: i, taps: vec![0.5; len] }).collect(),
        tail: None,
    }
}

/// A switch that follows refused ones (too long, mid-cycle) flies exactly
/// the convolution sum: the old kernels for inputs before it, the new after.
#[test]
fn a_switch_after_refused_ones_flies_as_the_reference() {
    let (old, new) = (spec(vec![0, 1], 4), spec(vec![0, 1], 3));
    let x: Vec<Vec<f64>> = [1.0, 0.5, -2.0, 0.25, 0.0, 0.0, 0.0, 0.0].iter().map(|&v| vec![v]).collect();
    let mut engine = Engine::new(&old).unwrap();
    let mut long = Kernels::new(&spec(vec![0, 1], 9)).unwrap();
    assert!(matches!(engine.switch_continue(&mut long), Err(SwitchError::TooLong { .. })));
    let mut fits = Kernels::new(&new).unwrap();
    let mut got = fly(&mut engine, &x[..1]);
    let mut out = [0.0; 2];
    engine.respond(&x[1], &mut out);
    assert_eq!(engine.switch_continue(&mut fits), Err(SwitchError::MidCycle));
    engine.advance();
    got.push(out.to_vec());
    assert_eq!(engine.switch_continue(&mut fits), Ok(()));
    got.extend(fly(&mut engine, &x[2..]));
    let want = reference_switched(&old, &new, 2, &x);
    assert!(rel_err(&got, &want) < TOL, "got {got:?}, want {want:?}");
}

#[test]
fn switch_errors_name_the_problem_and_change_nothing() {
    let mut engine = Engine::new(&spec(vec![0, 1], 4)).unwrap();
    let mut out = [0.0; 2];

    // Too long for the rings (the engine was not made for a library).
    let mut long = Kernels::new(&spec(vec![0, 1], 9)).unwrap();
    let err = engine.switch_continue(&mut long).unwrap_err();
    assert_eq!(err, SwitchError::TooLong { output: 0, length: 9, capacity: 4 });
    assert!(err.to_string().contains("for_configurations"), "{err}");
    assert_eq!(long.longest_per_output(), &[9, 9]);

    let mut other_order = Kernels::new(&spec(vec![0, 2], 3)).unwrap();
    assert_eq!(
        engine.switch_continue(&mut other_order).unwrap_err(),
        SwitchError::OrderDiffers { output: 1, engine: 1, other: 2 }
    );
    let mut fewer = Kernels::new(&spec(vec![0], 3)).unwrap();
    assert_eq!(
        engine.switch_continue(&mut fewer).unwrap_err(),
        SwitchError::Channels { what: "outputs", engine: 2, other: 1 }
    );

    // Mid-cycle.
    let mut fits = Kernels::new(&spec(vec![0, 1], 3)).unwrap();
    engine.respond(&[1.0], &mut out);
    assert_eq!(engine.switch_continue(&mut fits).unwrap_err(), SwitchError::MidCycle);
    let mut state = engine.zeroed_state();
    assert_eq!(engine.export_state(&mut state).unwrap_err(), SwitchError::MidCycle);
    engine.advance();
    assert_eq!(engine.switch_continue(&mut fits), Ok(()));
    // The kernels flown so far came back: 4 taps, as the engine was made.
    assert_eq!(fits.longest_per_output(), &[4, 4]);

    // A state for another cycle cannot be imported; one from the future cannot be added.
    let mut state = engine.zeroed_state();
    assert!(matches!(
        engine.import_state(&state).unwrap_err(),
        SwitchError::Cycle { state: 0, engine: 1, .. }
    ));
    state.cycle = 5;
    assert!(matches!(
        engine.add_state(&mut state).unwrap_err(),
        SwitchError::Cycle { state: 5, engine: 1, .. }
    ));
    // A state of another shape.
    let small = EngineState::zeroed(&Kernels::new(&spec(vec![0, 1], 2)).unwrap());
    let mut small_now = small.clone();
    small_now.cycle = 1;
    assert_eq!(
        engine.import_state(&small_now).unwrap_err(),
        SwitchError::Capacity { output: 0, engine: 4, other: 2 }
    );

    // The naive form keeps no partial answers.
    let mut naive = Engine::naive(&spec(vec![0, 1], 4)).unwrap();
    let mut k = Kernels::new(&spec(vec![0, 1], 4)).unwrap();
    let err = naive.switch_continue(&mut k).unwrap_err();
    assert_eq!(err, SwitchError::Unsupported { strategy: "naive" });

    // A history window shorter than the kernels.
    let history = InputHistory::new(1, 3);
    assert_eq!(
        EngineState::replay(&k, &history).unwrap_err(),
        SwitchError::HistoryTooShort { window: 3, needed: 4 }
    );
}

/// The replayed state of long kernels (computed by FFT) matches the flown one.
#[test]
fn replay_of_long_kernels_matches_the_flown_state() {
    let len = 2500;
    let kernel = |seed: f64| -> Vec<f64> {
        (0..len).map(|k| (-(k as f64) / 400.0).exp() * (0.05 * seed * k as f64 + seed).sin()).collect()
    };
    let spec = EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 2],
        pairs: vec![
            PairKernel { input: 0, output: 0, taps: kernel(1.0) },
            PairKernel { input: 1, output: 0, taps: kernel(2.0)[..1700].to_vec() },
            PairKernel { input: 0, output: 1, taps: kernel(3.0) },
            PairKernel { input: 1, output: 1, taps: kernel(0.5) },
        ],
        tail: None,
    };
    let kernels = Kernels::new(&spec).unwrap();
    let mut engine = Engine::from_kernels(kernels.clone());
    let mut history = InputHistory::new(2, len);
    let x: Vec<Vec<f64>> =
        (0..4000).map(|n| vec![(0.013 * n as f64).sin(), if n % 300 < 150 { 1.0 } else { -0.3 }]).collect();
    for f in &x {
        history.push(f);
    }
    fly(&mut engine, &x);
    let mut flown = engine.zeroed_state();
    engine.export_state(&mut flown).unwrap();
    let replayed = EngineState::replay(&kernels, &history).unwrap();
    for i in 0..2 {
        let scale = flown.partial_answers.output(i).iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for (p, q) in replayed.partial_answers.output(i).iter().zip(flown.partial_answers.output(i)) {
            assert!((p - q).abs() < 1e-12 * scale, "output {i}: {p} vs {q}");
        }
        for (p, q) in replayed.integrators[i].iter().zip(&flown.integrators[i]) {
            assert!((p - q).abs() < 1e-12 * q.abs().max(1.0), "output {i}: {p} vs {q}");
        }
    }
}
