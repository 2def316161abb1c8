//! Modes judged by what they do within the horizon: a +4e-5 rad/s mode is an
//! integrator (snapped, noted, built exactly), +0.05 rad/s is divergent, an
//! undamped pair ±2i and a too lightly damped one are rejected.

#![allow(clippy::needless_range_loop)] // matrix code reads best with indices

mod common;
use common::*;
use convo_models::{build_set, BuildOptions, ModelError, TailChoice};

/// The FIR-only build (`--tail none`), whose mode analysis this file tests;
/// a build with a modal tail snaps nothing (tests/tail.rs).
fn opts() -> BuildOptions {
    BuildOptions { dt: Some(0.05), tol: 1e-12, tail: TailChoice::None, ..BuildOptions::default() }
}

#[test]
fn a_mode_at_plus_4e_5_is_an_integrator_snapped_and_noted() {
    let (plant, snapped) = plant_with(3, &[vec![4e-5]]);
    let built = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts()).expect("builds");
    let note = built.warnings.iter().find(|w| w.contains("+4.000e-5 rad/s")).expect("snap noted");
    assert!(note.contains("integrator") && note.contains("2.400e-2"), "{note}");
    assert!(built.set.provenance.warnings.iter().any(|w| w == note));
    assert_eq!(built.set.output_order, vec![1, 1]);
    // Exact against the model with the mode at exactly zero.
    let mut rng = Rng::new(77);
    let u = held_inputs(&mut rng, 2, 600);
    let errs = relative_errors(&run_engine(&built.set, &u), &snapped.simulate(0.05, &u));
    assert!(errs.iter().all(|e| *e < 1e-9), "{errs:?}");
    // A −4e-5 mode is the same kind of hair off zero.
    let (plant, _) = plant_with(3, &[vec![-4e-5]]);
    let built = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts()).expect("builds");
    assert!(built.warnings.iter().any(|w| w.contains("-4.000e-5 rad/s")));
}

#[test]
fn a_mode_at_plus_0_05_is_divergent() {
    let (plant, _) = plant_with(4, &[vec![0.05]]);
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts()).unwrap_err();
    assert!(matches!(err, ModelError::Divergent { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("+0.05000 rad/s") && msg.contains("divergent"), "{msg}");
    assert!(msg.contains("doubles every 13.863 s"), "{msg}");
}

#[test]
fn an_undamped_pair_at_plus_minus_2i_is_rejected() {
    let (plant, _) = plant_with(5, &[vec![0.0, 2.0], vec![-2.0, 0.0]]);
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts()).unwrap_err();
    assert!(matches!(err, ModelError::Undamped { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("± 2.000i rad/s") && msg.contains("period 3.1416 s"), "{msg}");
    assert!(msg.contains("no finite kernel"), "{msg}");
}

#[test]
fn a_pair_too_lightly_damped_to_settle_within_the_horizon_is_rejected() {
    // σ = −0.002: the envelope is still e^(−1.2) ≈ 0.30 after 600 s.
    let (plant, _) = plant_with(6, &[vec![-0.002, 1.0], vec![-1.0, -0.002]]);
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ModelError::Undamped { .. }), "{msg}");
    assert!(msg.contains("3.012e-1") && msg.contains("--max-length to at least 2303 s"), "{msg}");
}

/// A slow but stable real mode (time constant 200 s, minutes long) builds:
/// the cap cuts its signatures, and the warning names the pair and the cut.
#[test]
fn a_slow_stable_mode_builds_with_a_cut_warning() {
    let (plant, _) = plant_with(7, &[vec![-0.005]]);
    let opts = BuildOptions { dt: Some(0.1), tail: TailChoice::None, ..BuildOptions::default() };
    let built = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts).expect("builds");
    let cut = built.warnings.iter().find(|w| w.contains("u0->y0")).expect("cut warned");
    assert!(cut.contains("cut by the length cap (600 s)"), "{cut}");
    assert!(built.set.provenance.warnings.iter().any(|w| w == cut));
    assert_eq!(built.set.output_order, vec![0, 0]);
    assert!(built.set.signatures.iter().all(|s| s.taps.len() == 6000));
}

/// A near-zero block as linearisations really carry it: integrators *fed* by
/// the rest of the vehicle (heading from yaw rate, altitude from climb rate),
/// `ẋ_k = c_k·x + (block)·x_k`, nothing fed back from the `x_k`. Made exact
/// they are the same plant with the block zero; the outputs that do not see
/// the `x_k` must stay exactly as they were (they settle, at order 0), and all
/// must match the plant with the block zero (its own recursion).
fn check_fed_near_zero_block(seed: u64, block: &[Vec<f64>]) {
    let mut rng = Rng::new(seed);
    let (ns, k) = (3 + rng.below(3), block.len());
    let n = ns + k;
    let a_s = stable_a(&mut rng, ns);
    let mut a = zeros(n, n);
    for i in 0..ns {
        a[i][..ns].copy_from_slice(&a_s[i]);
    }
    for row in a.iter_mut().skip(ns) {
        for v in row.iter_mut().take(ns) {
            *v = rng.uniform(-1.0, 1.0);
        }
    }
    let a0 = a.clone();
    for (i, r) in block.iter().enumerate() {
        a[ns + i][ns..].copy_from_slice(r);
    }
    let b = rng.matrix(n, 2);
    // y0, y1 see only the stable states; the others are the integrators themselves.
    let mut c = zeros(2 + k, n);
    for row in c.iter_mut().take(2) {
        row[..ns].copy_from_slice(&rng.matrix(1, ns)[0]);
    }
    for i in 0..k {
        c[2 + i][ns + i] = 1.0;
    }
    let d = rng.matrix(2 + k, 2);
    let plant = Plant { a, b: b.clone(), c: c.clone(), d: d.clone() };
    let exact = Plant { a: a0, b, c, d };
    let outs: Vec<String> = (0..2 + k).map(|i| format!("y{i}")).collect();
    let outs: Vec<&str> = outs.iter().map(String::as_str).collect();
    let built = build_set(&plant.to_model(&["u0", "u1"], &outs), &opts()).expect("builds");
    let mut want = vec![0u8, 0];
    want.extend(std::iter::repeat_n(1, k));
    assert_eq!(built.set.output_order, want, "seed {seed}");
    assert!(
        !built.warnings.iter().any(|w| w.contains("cut")),
        "seed {seed}: every output must settle at its order: {:#?}",
        built.warnings
    );
    let u = held_inputs(&mut rng, 2, 600);
    let errs = relative_errors(&run_engine(&built.set, &u), &exact.simulate(0.05, &u));
    assert!(errs.iter().all(|e| *e < 1e-9), "seed {seed}: {errs:?}");
}

#[test]
fn a_fed_near_zero_mode_snaps_without_touching_the_rest() {
    for (seed, lambda) in [(31u64, 4e-5), (32, -4e-5), (33, 4e-5)] {
        check_fed_near_zero_block(seed, &[vec![lambda]]);
    }
}

/// A near-zero complex pair (`1e-5 ± 2e-5i`: a quarter of a degree of
/// rotation over the horizon) fed by the vehicle: two independent integrators.
#[test]
fn a_fed_near_zero_complex_pair_becomes_two_integrators() {
    for seed in [34u64, 35] {
        check_fed_near_zero_block(seed, &[vec![1e-5, 2e-5], vec![-2e-5, 1e-5]]);
    }
}

/// Integrators the model means (exact zeros in A, here a pitch attitude and
/// an altitude: a double integrator, whose computed eigenvalues are ±√ε) are
/// snapped by rounding only: a provenance note, no warning.
#[test]
fn exact_integrators_are_a_note_not_a_warning() {
    let a = vec![
        vec![-1.0, 0.9, 0.0, 0.0],
        vec![-4.0, -1.5, 0.0, 0.0],
        vec![0.0, 1.0, 0.0, 0.0],
        vec![-1.0, 0.0, 100.0, 0.0],
    ];
    let c = vec![vec![0.0, 1.0, 0.0, 0.0], vec![0.0, 0.0, 1.0, 0.0], vec![0.0, 0.0, 0.0, 1.0]];
    let plant = Plant { a, b: vec![vec![0.0], vec![-6.0], vec![0.0], vec![0.0]], c, d: zeros(3, 1) };
    let built = build_set(&plant.to_model(&["elevator"], &["q", "theta", "h"]), &opts()).expect("builds");
    assert_eq!(built.set.output_order, vec![0, 1, 2]);
    assert!(!built.warnings.iter().any(|w| w.contains("integrator")), "{:#?}", built.warnings);
    let steps = &built.set.provenance.steps;
    assert_eq!(steps.iter().filter(|s| s.contains("taken as an integrator")).count(), 2, "{steps:#?}");
    assert!(steps.iter().any(|s| s.contains("the model's integrators were exact")), "{steps:#?}");
    let mut rng = Rng::new(8);
    let u = held_inputs(&mut rng, 1, 600);
    let errs = relative_errors(&run_engine(&built.set, &u), &plant.simulate(0.05, &u));
    assert!(errs.iter().all(|e| *e < 1e-9), "{errs:?}");
}
