//! respond/advance against the convolution sum written out, and the
//! properties of a linear time-invariant system.

mod common;

use common::{arb_inputs, arb_spec, arb_spec_sized, fly, reference, rel_err};
use convo_engine::{Engine, EngineSpec};
use proptest::prelude::*;

const TOL: f64 = 1e-10;

/// A spec and an input sequence for it.
fn arb_case(max_len: usize, max_order: u8) -> impl Strategy<Value = (EngineSpec, Vec<Vec<f64>>)> {
    arb_spec(max_len, max_order).prop_flat_map(|spec| {
        let m = spec.n_inputs;
        (Just(spec), arb_inputs(m, 1..90))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn direct_form_is_the_convolution_sum((spec, inputs) in arb_case(40, 2)) {
        let want = reference(&spec, &inputs);
        let got = fly(&mut Engine::new(&spec).unwrap(), &inputs);
        prop_assert!(rel_err(&got, &want) < TOL, "error {}", rel_err(&got, &want));
    }

    /// Many inputs per output: the direct form folds them in groups.
    #[test]
    fn direct_form_with_many_inputs_is_the_convolution_sum(
        (spec, inputs) in arb_spec_sized(11, 50, 2).prop_flat_map(|s| { let m = s.n_inputs; (Just(s), arb_inputs(m, 1..120)) })
    ) {
        let want = reference(&spec, &inputs);
        let got = fly(&mut Engine::new(&spec).unwrap(), &inputs);
        prop_assert!(rel_err(&got, &want) < TOL, "error {}", rel_err(&got, &want));
    }

    #[test]
    fn naive_form_is_the_convolution_sum((spec, inputs) in arb_case(40, 2)) {
        let want = reference(&spec, &inputs);
        let got = fly(&mut Engine::naive(&spec).unwrap(), &inputs);
        prop_assert!(rel_err(&got, &want) < TOL);
    }

    #[test]
    fn direct_equals_naive((spec, inputs) in arb_case(60, 3)) {
        let direct = fly(&mut Engine::new(&spec).unwrap(), &inputs);
        let naive = fly(&mut Engine::naive(&spec).unwrap(), &inputs);
        prop_assert!(rel_err(&direct, &naive) < TOL);
    }

    /// Responding several times in a cycle (with changing inputs) counts only the last.
    #[test]
    fn respond_is_idempotent_within_a_cycle((spec, inputs) in arb_case(30, 2), extra in 1usize..3) {
        let want = reference(&spec, &inputs);
        let mut engine = Engine::new(&spec).unwrap();
        let mut g = vec![0.0; spec.n_outputs];
        let mut got = Vec::new();
        for f in &inputs {
            for _ in 0..extra {
                let other: Vec<f64> = f.iter().map(|v| 3.0 * v + 1.0).collect();
                engine.respond(&other, &mut g);
            }
            engine.respond(f, &mut g);
            let first = g.clone();
            engine.respond(f, &mut g);
            prop_assert_eq!(&first, &g);
            got.push(g.clone());
            engine.advance();
        }
        prop_assert!(rel_err(&got, &want) < TOL);
    }

    #[test]
    fn linearity((spec, x) in arb_case(30, 2), a in -3.0f64..3.0, b in -3.0f64..3.0, seed in any::<u64>()) {
        let y: Vec<Vec<f64>> = x.iter().enumerate().map(|(n, f)| {
            f.iter().enumerate().map(|(j, _)| (((seed ^ (n as u64 * 31 + j as u64)) % 1000) as f64 / 500.0) - 1.0).collect()
        }).collect();
        let mix: Vec<Vec<f64>> = x.iter().zip(&y).map(|(fx, fy)| fx.iter().zip(fy).map(|(u, v)| a * u + b * v).collect()).collect();
        let gx = fly(&mut Engine::new(&spec).unwrap(), &x);
        let gy = fly(&mut Engine::new(&spec).unwrap(), &y);
        let g = fly(&mut Engine::new(&spec).unwrap(), &mix);
        let want: Vec<Vec<f64>> = gx.iter().zip(&gy).map(|(u, v)| u.iter().zip(v).map(|(p, q)| a * p + b * q).collect()).collect();
        prop_assert!(rel_err(&g, &want) < TOL);
    }

    #[test]
    fn time_invariance((spec, x) in arb_case(30, 2), delay in 1usize..25) {
        let mut delayed = vec![vec![0.0; spec.n_inputs]; delay];
        delayed.extend(x.iter().cloned());
        let g = fly(&mut Engine::new(&spec).unwrap(), &x);
        let gd = fly(&mut Engine::new(&spec).unwrap(), &delayed);
        prop_assert!(gd[..delay].iter().flatten().all(|v| *v == 0.0));
        prop_assert!(rel_err(&gd[delay..], &g) < TOL);
    }

    #[test]
    fn superposition_over_inputs((spec, x) in arb_case(30, 2)) {
        let all = fly(&mut Engine::new(&spec).unwrap(), &x);
        let mut sum = vec![vec![0.0; spec.n_outputs]; x.len()];
        for j in 0..spec.n_inputs {
            let only: Vec<Vec<f64>> = x.iter().map(|f| (0..f.len()).map(|k| if k == j { f[k] } else { 0.0 }).collect()).collect();
            for (s, g) in sum.iter_mut().zip(fly(&mut Engine::new(&spec).unwrap(), &only)) {
                s.iter_mut().zip(g).for_each(|(a, b)| *a += b);
            }
        }
        prop_assert!(rel_err(&all, &sum) < TOL);
    }

    /// Raising the stored order leaves the response unchanged (up to rounding).
    #[test]
    fn raised_order_gives_the_same_response((spec, x) in arb_case(30, 1), up in proptest::collection::vec(0u8..2, 3)) {
        let orders: Vec<u8> = spec.output_order.iter().zip(&up).map(|(r, u)| r + u).collect();
        let raised = spec.raised_to(&orders).unwrap();
        let g = fly(&mut Engine::new(&raised).unwrap(), &x);
        prop_assert!(rel_err(&g, &reference(&spec, &x)) < 1e-9);
    }
}

/// Reset forgets everything: flying after a reset equals a fresh engine.
#[test]
fn reset_returns_to_trim() {
    let spec = EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 2],
        pairs: vec![
            convo_engine::PairKernel { input: 0, output: 0, taps: vec![0.5, 0.25, -0.125] },
            convo_engine::PairKernel { input: 1, output: 1, taps: vec![1.0, -0.5] },
        ],
        tail: None,
    };
    let x: Vec<Vec<f64>> = (0..20).map(|n| vec![(n as f64).sin(), (n as f64 * 0.3).cos()]).collect();
    let mut engine = Engine::new(&spec).unwrap();
    fly(&mut engine, &x);
    let mut g = vec![0.0; 2];
    engine.respond(&[5.0, 5.0], &mut g); // mid-cycle when reset
    engine.reset();
    assert_eq!(engine.cycle(), 0);
    assert!(rel_err(&fly(&mut engine, &x), &reference(&spec, &x)) < TOL);
}

/// An advance with no respond in its cycle holds the previous inputs.
#[test]
fn advance_without_respond_holds_the_inputs() {
    let spec = EngineSpec {
        n_inputs: 1,
        n_outputs: 2,
        output_order: vec![0, 1],
        pairs: vec![
            convo_engine::PairKernel { input: 0, output: 0, taps: vec![0.3, 0.2, 0.1] },
            convo_engine::PairKernel { input: 0, output: 1, taps: vec![0.7, -0.2] },
        ],
        tail: None,
    };
    // Cycles 0, 1 get 1.0 and 2.0; cycles 2, 3 are skipped (held at 2.0); cycle 4 gets -1.0.
    let x = vec![vec![1.0], vec![2.0], vec![2.0], vec![2.0], vec![-1.0]];
    let want = reference(&spec, &x);
    let mut engine = Engine::new(&spec).unwrap();
    let mut g = vec![0.0; 2];
    engine.respond(&x[0], &mut g);
    engine.advance();
    engine.respond(&x[1], &mut g);
    engine.advance();
    engine.advance();
    engine.advance();
    engine.respond(&x[4], &mut g);
    assert!(rel_err(&[g], &want[4..]) < TOL);
}
