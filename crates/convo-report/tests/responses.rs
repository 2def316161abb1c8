//! The responses of a pair against analytic derivatives: a first-order step
//! response `H = 1 − e^{−t/τ}` (order 0) and its integral (order 1), sampled
//! on the cycle grid into kernels by the definition `w[k] = H((k+1)dt) − H(k dt)`.

use convo_report::pair_responses;
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

const TAU: f64 = 0.5;
const DT: f64 = 0.04;
const N: usize = 150;

fn one_pair(taps: Vec<f64>, order: u8) -> SignatureSet {
    SignatureSet {
        name: "analytic".into(),
        dt: DT,
        inputs: vec![Channel::new("u", "in")],
        outputs: vec![Channel::new("y", "ft/s")],
        output_order: vec![order],
        signatures: vec![Signature { input: 0, output: 0, taps }],
        provenance: Provenance::default(),
        tail: None,
    }
}

fn kernel_of(h: impl Fn(f64) -> f64) -> Vec<f64> {
    (0..N).map(|k| h((k + 1) as f64 * DT) - h(k as f64 * DT)).collect()
}

/// Checks the three curves of `set` against `H`, `H'`, `H''` and the bounds
/// on `|H'''|` and `|H''''|` over `[a, b]` (decreasing in t here, so the max is at a).
fn check(
    set: &SignatureSet,
    h: &dyn Fn(f64) -> f64,
    h1: &dyn Fn(f64) -> f64,
    h2: &dyn Fn(f64) -> f64,
    h3_max: &dyn Fn(f64) -> f64,
    h4_max: &dyn Fn(f64) -> f64,
) {
    let r = pair_responses(set, &set.signatures[0]);
    assert_eq!(r.step.len(), N + 1);
    assert_eq!(r.rate.len(), N);
    assert_eq!(r.second.len(), N - 1);
    let scale = h(N as f64 * DT).abs().max(1.0);
    for (k, &(t, v)) in r.step.iter().enumerate() {
        assert!((t - k as f64 * DT).abs() < 1e-12);
        assert!((v - h(t)).abs() <= 1e-12 * scale, "H at {t}: {v} vs {}", h(t));
    }
    // Midpoint rule: |w/dt − H'((k+½)dt)| ≤ dt²/24 · max |H'''| over the cycle, plus rounding.
    for (k, &(t, v)) in r.rate.iter().enumerate() {
        assert!((t - (k as f64 + 0.5) * DT).abs() < 1e-12);
        let bound = DT * DT / 24.0 * h3_max(k as f64 * DT) + 1e-12 * scale / DT;
        assert!((v - h1(t)).abs() <= bound, "H' at {t}: {v} vs {} (bound {bound})", h1(t));
    }
    // Central second difference: |err| ≤ dt²/12 · max |H''''| over [t − dt, t + dt], plus rounding.
    let mut worst_ratio: f64 = 0.0;
    for (j, &(t, v)) in r.second.iter().enumerate() {
        assert!((t - (j + 1) as f64 * DT).abs() < 1e-12);
        let bound = DT * DT / 12.0 * h4_max(t - DT) + 4e-12 * scale / (DT * DT);
        let err = (v - h2(t)).abs();
        assert!(err <= bound, "H'' at {t}: {v} vs {} (bound {bound})", h2(t));
        worst_ratio = worst_ratio.max(err / bound);
    }
    // The bound is not vacuous: the error reaches a good part of it.
    assert!(worst_ratio > 0.5, "error far below the bound ({worst_ratio})");
}

#[test]
fn first_order_step_response_derivatives_match_analytic_within_discretisation_error() {
    let h = |t: f64| 1.0 - (-t / TAU).exp();
    let set = one_pair(kernel_of(h), 0);
    check(
        &set,
        &h,
        &|t| (-t / TAU).exp() / TAU,
        &|t| -(-t / TAU).exp() / (TAU * TAU),
        &|a| (-a / TAU).exp() / TAU.powi(3),
        &|a| (-a / TAU).exp() / TAU.powi(4),
    );
}

#[test]
fn integrated_output_is_summed_once_more_and_shown_over_the_kernel_span() {
    // y = ∫(1 − e^{−t/τ}) = t − τ(1 − e^{−t/τ}); its kernel does not settle, so the
    // set holds it with order 1: the stored taps are the first difference of w.
    let h = |t: f64| t - TAU * (1.0 - (-t / TAU).exp());
    let w = kernel_of(h);
    let mut taps = vec![w[0]];
    taps.extend(w.windows(2).map(|p| p[1] - p[0]));
    let set = one_pair(taps, 1);
    check(
        &set,
        &h,
        &|t| 1.0 - (-t / TAU).exp(),
        &|t| (-t / TAU).exp() / TAU,
        &|a| (-a / TAU).exp() / TAU.powi(2),
        &|a| (-a / TAU).exp() / TAU.powi(3),
    );
}

/// Past the kernel the curves go on as the engine holds the pair: an order-0
/// step response at its final value with zero rate; an integrator's ramp
/// (order 1, one constant tap) growing at its constant rate.
#[test]
fn curves_carried_past_the_kernel_hold_as_the_engine_does() {
    let extra = 25;
    let h = |t: f64| 1.0 - (-t / TAU).exp();
    let set = one_pair(kernel_of(h), 0);
    let r = convo_report::pair_responses_over(&set, &set.signatures[0], extra);
    assert_eq!((r.step.len(), r.rate.len(), r.second.len()), (N + extra + 1, N + extra, N + extra - 1));
    let held = h(N as f64 * DT);
    for &(t, v) in &r.step[N..] {
        assert!((v - held).abs() <= 1e-12, "H at {t}: {v}, held {held}");
    }
    assert!(r.rate[N..].iter().all(|&(_, v)| v == 0.0));
    // The second difference at N·dt is the rate's step at the kernel's end.
    let last_rate = (h(N as f64 * DT) - h((N - 1) as f64 * DT)) / DT;
    let (t, v) = r.second[N - 1];
    assert!((t - N as f64 * DT).abs() < 1e-12 && (v + last_rate / DT).abs() <= 1e-9 * last_rate / DT);
    // A pure integrator y = 2·t per unit input: one tap 2·dt at order 1.
    let set = one_pair(vec![2.0 * DT], 1);
    let r = convo_report::pair_responses_over(&set, &set.signatures[0], extra);
    for &(t, v) in &r.step {
        assert!((v - 2.0 * t).abs() <= 1e-12, "ramp at {t}: {v}");
    }
    assert!(r.rate.iter().all(|&(_, v)| (v - 2.0).abs() <= 1e-12));
}
