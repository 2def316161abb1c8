//! Conditioning against analytic step responses.

use convo_signatures::condition::{
    condition, ConditionError, ConditionOptions, Conditioned, SampledPair, Taper,
};
use convo_signatures::{Channel, Provenance, SignatureSet};

fn chans(names: &[&str]) -> Vec<Channel> {
    names.iter().map(|n| Channel::new(*n, "1")).collect()
}

/// Samples `h` at the end of each cycle: `h((k+1)·dt)`, k = 0 … n−1.
fn sample(h: impl Fn(f64) -> f64, dt: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| h((k + 1) as f64 * dt)).collect()
}

fn run(dt: f64, n_in: usize, n_out: usize, pairs: Vec<SampledPair>, opts: &ConditionOptions) -> Conditioned {
    let ins: Vec<String> = (0..n_in).map(|j| format!("in{j}")).collect();
    let outs: Vec<String> = (0..n_out).map(|i| format!("out{i}")).collect();
    let ins: Vec<&str> = ins.iter().map(|s| s.as_str()).collect();
    let outs: Vec<&str> = outs.iter().map(|s| s.as_str()).collect();
    condition(dt, &chans(&ins), &chans(&outs), pairs, opts).unwrap()
}

fn to_set(c: Conditioned) -> SignatureSet {
    c.into_set("test", Provenance::default())
}

#[test]
fn first_order_length_is_the_analytic_one() {
    let (tau, dt, n, tol) = (0.5, 0.01, 2000, 1e-9);
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| 1.0 - (-t / tau).exp(), dt, n) }],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![0]);
    // Tail from L: max_{k ≥ L} |s[k] − s[L−1]| = e^{−L·dt/τ} − e^{−N·dt/τ} (monotone);
    // peak s[N−1] = 1 − e^{−N·dt/τ}. Smallest L with tail ≤ tol·peak:
    let end = (-(n as f64) * dt / tau).exp();
    let l = (-(tau / dt) * (tol * (1.0 - end) + end).ln()).ceil() as usize;
    assert_eq!(c.signatures[0].taps.len(), l);
    assert!(c.reports[0].met_tolerance);
    assert!(c.warnings.is_empty());
    let dev = (-(l as f64) * dt / tau).exp() - end;
    assert!((c.reports[0].deviation - dev).abs() < 1e-12, "{} vs {dev}", c.reports[0].deviation);
    assert!(c.steps.iter().any(|s| s.starts_with("length: in0->out0: ") && s.contains(&format!("{l} taps"))));
}

#[test]
fn ramp_gets_order_one_and_is_exact() {
    let (dt, n) = (0.02, 400);
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| 3.0 * t, dt, n) }],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![1]);
    assert_eq!(c.signatures[0].taps.len(), 1);
    let set = to_set(c);
    let h = set.step_response(&set.signatures[0], 2 * n);
    for (k, &hk) in h.iter().enumerate() {
        let exact = 3.0 * (k + 1) as f64 * dt;
        assert!((hk - exact).abs() <= 1e-12 * exact, "k = {k}: {hk} vs {exact}");
    }
}

#[test]
fn parabola_gets_order_two_and_is_exact() {
    let (dt, n) = (0.05, 300);
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| t * t / 2.0, dt, n) }],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![2]);
    assert!(c.signatures[0].taps.len() <= 2);
    let set = to_set(c);
    let h = set.step_response(&set.signatures[0], 3 * n);
    for (k, &hk) in h.iter().enumerate() {
        let t = (k + 1) as f64 * dt;
        assert!((hk - t * t / 2.0).abs() <= 1e-9 * (t * t / 2.0), "k = {k}");
    }
}

#[test]
fn lagged_integrator_and_washout_share_order_one() {
    // Heading: ψ = t − τ(1 − e^{−t/τ}) from one input; a washout e^{−t/τ2}·t from another.
    let (dt, n, tau, tau2) = (0.02, 3000, 0.8, 0.5);
    let psi = |t: f64| t - tau * (1.0 - (-t / tau).exp());
    let wash = |t: f64| t * (-t / tau2).exp();
    let c = run(
        dt,
        2,
        1,
        vec![
            SampledPair { input: 0, output: 0, step: sample(psi, dt, n) },
            SampledPair { input: 1, output: 0, step: sample(wash, dt, n) },
        ],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![1]);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let l = c.signatures[0].taps.len();
    assert!(l < n / 2, "{l}");
    let reports = c.reports.clone();
    let set = to_set(c);
    // Beyond the horizon the integrator keeps ramping exactly at its final rate.
    let h = set.step_response(&set.signatures[0], 2 * n);
    for (k, &hk) in h.iter().enumerate() {
        let t = (k + 1) as f64 * dt;
        assert!((hk - psi(t)).abs() <= 1e-8 * psi(t).max(1.0), "k = {k}: {hk} vs {}", psi(t));
    }
    // The washout is held at order 1 too: its kernel (the rate) is within the reported
    // deviation D, so its step response drifts by at most D per cycle after the cut.
    let d = reports[1].deviation;
    assert!(d <= 1e-9 * reports[1].peak);
    let h = set.step_response(&set.signatures[1], n);
    let mut prev = (0.0, 0.0);
    for (k, &hk) in h.iter().enumerate() {
        let exact = wash((k + 1) as f64 * dt);
        assert!(((hk - prev.0) - (exact - prev.1)).abs() <= d * (1.0 + 1e-6) + 1e-15, "rate, k = {k}");
        assert!((hk - exact).abs() <= (k + 1) as f64 * d + 1e-12, "k = {k}");
        prev = (hk, exact);
    }
}

#[test]
fn feedthrough_is_kept_in_the_first_tap() {
    let (dt, n) = (0.04, 1000);
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| 0.7 - 2.0 * (1.0 - (-t).exp()), dt, n) }],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![0]);
    let w0 = 0.7 - 2.0 * (1.0 - (-dt).exp());
    assert_eq!(c.signatures[0].taps[0], w0);
}

/// A slow mode (τ = 300 s) sampled over 750 s with the 600 s cap: kept at order 0, cut, warned.
#[test]
fn slow_mode_is_cut_by_the_cap_with_a_warning_and_its_final_value_bounded() {
    let (dt, n, tau) = (0.1, 7500, 300.0);
    let h = |t: f64| 1.0 - (-t / tau).exp();
    for taper in [None, Some(Taper::RaisedCosine { window_s: 50.0 })] {
        let opts = ConditionOptions { taper, ..ConditionOptions::default() };
        let c = run(dt, 1, 1, vec![SampledPair { input: 0, output: 0, step: sample(h, dt, n) }], &opts);
        assert_eq!(c.output_order, vec![0], "a slow mode is not an integrator");
        let r = c.reports[0].clone();
        assert_eq!(r.taps, 6000);
        assert!(!r.met_tolerance);
        assert_eq!(c.warnings.len(), 1);
        let w = &c.warnings[0];
        assert!(w.contains("in0->out0") && w.contains("length cap") && w.contains("600"), "{w}");
        if taper.is_none() {
            // Held at s[5999] = H(600 s): the cut is H(750) − H(600) = e^{−2} − e^{−2.5}.
            let cut = (-2.0f64).exp() - (-2.5f64).exp();
            assert!((r.deviation - cut).abs() < 1e-12);
            assert!(w.contains(&format!("{:.3e}", r.deviation)), "{w}");
        } else {
            assert!(r.tapered);
            assert_eq!(*c.signatures[0].taps.last().unwrap(), 0.0);
            assert!(c
                .steps
                .iter()
                .any(|s| s.starts_with("taper: in0->out0: raised cosine over the last 500 taps")));
        }
        // Final value (end of the samples) within the reported bound, against the analytic H.
        let set = to_set(c);
        let got = set.step_response(&set.signatures[0], n - 6000)[n - 1];
        let exact = h(n as f64 * dt);
        assert!((got - exact).abs() <= r.deviation * (1.0 + 1e-9) + 1e-15);
        assert!(((got - exact) - r.final_shift).abs() < 1e-12);
        assert_eq!(set.provenance.warnings.len(), 1);
        assert_eq!(set.provenance.tolerance, Some(1e-9));
    }
}

#[test]
fn end_of_samples_cut_extrapolates_one_mode_exactly() {
    let (dt, n, tau) = (0.05, 200, 2.0); // horizon 10 s = 5τ
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| 1.0 - (-t / tau).exp(), dt, n) }],
        &ConditionOptions::default(),
    );
    let r = &c.reports[0];
    assert!(!r.met_tolerance);
    assert_eq!(r.taps, n);
    // Remaining movement after the horizon: e^{−N·dt/τ}.
    let remaining = (-(n as f64) * dt / tau).exp();
    let b = r.beyond_horizon.unwrap();
    assert!((b - remaining).abs() < 1e-9 * remaining, "{b} vs {remaining}");
    assert!(c.warnings[0].contains("end of the samples") && c.warnings[0].contains("beyond the horizon"));
}

#[test]
fn order_override_is_obeyed_and_recorded() {
    let (dt, n) = (0.02, 2000);
    let h = |t: f64| 1.0 - (-t).exp();
    let opts = ConditionOptions { order_override: vec![(0, 1)], ..ConditionOptions::default() };
    let c = run(dt, 1, 1, vec![SampledPair { input: 0, output: 0, step: sample(h, dt, n) }], &opts);
    assert_eq!(c.output_order, vec![1]);
    assert!(c.steps.iter().any(|s| s.contains("output out0 integrated 1 time(s) (override)")));
    let set = to_set(c);
    let got = set.step_response(&set.signatures[0], 0);
    for (k, &g) in got.iter().enumerate() {
        assert!((g - h((k + 1) as f64 * dt)).abs() < 1e-9);
    }
}

#[test]
fn zero_pairs_are_left_out_with_a_note() {
    let c = run(
        0.1,
        2,
        1,
        vec![
            SampledPair { input: 0, output: 0, step: vec![0.0; 10] },
            SampledPair { input: 1, output: 0, step: vec![1.0; 10] },
        ],
        &ConditionOptions::default(),
    );
    assert_eq!(c.signatures.len(), 1);
    assert_eq!(c.signatures[0].input, 1);
    assert_eq!(c.signatures[0].taps, vec![1.0]);
    assert!(c.steps.iter().any(|s| s.contains("in0->out0 is identically zero")));
}

#[test]
fn bad_input_errors_name_the_pair_and_sample() {
    let ins = chans(&["stick"]);
    let outs = chans(&["v", "phi"]);
    let opts = ConditionOptions::default();
    let mut step = vec![0.5; 10];
    step[3] = f64::NAN;
    let e = condition(0.02, &ins, &outs, vec![SampledPair { input: 0, output: 1, step }], &opts).unwrap_err();
    assert!(matches!(e, ConditionError::NonFiniteSample { k: 3, .. }));
    let m = e.to_string();
    assert!(m.contains("stick->phi") && m.contains("sample 3") && m.contains("NaN"), "{m}");

    let p = || SampledPair { input: 0, output: 0, step: vec![1.0; 4] };
    let m = condition(0.02, &ins, &outs, vec![p(), p()], &opts).unwrap_err().to_string();
    assert!(m.contains("stick->v") && m.contains("twice"), "{m}");
    let m =
        condition(0.02, &ins, &outs, vec![SampledPair { input: 3, ..p() }], &opts).unwrap_err().to_string();
    assert!(m.contains("input 3") && m.contains("only 1 inputs"), "{m}");
    let m = condition(0.02, &ins, &outs, vec![SampledPair { step: vec![], ..p() }], &opts)
        .unwrap_err()
        .to_string();
    assert!(m.contains("stick->v") && m.contains("no step-response samples"), "{m}");
    let m = condition(-1.0, &ins, &outs, vec![p()], &opts).unwrap_err().to_string();
    assert!(m.contains("dt = -1"), "{m}");
    let bad = ConditionOptions { order_override: vec![(1, 4)], ..ConditionOptions::default() };
    assert_eq!(
        condition(0.02, &ins, &outs, vec![p()], &bad).unwrap_err(),
        ConditionError::OverrideTooHigh { output: 1, order: 4 }
    );
    let bad = ConditionOptions { taper: Some(Taper::RaisedCosine { window_s: f64::NAN }), ..opts.clone() };
    assert!(condition(0.02, &ins, &outs, vec![p()], &bad).unwrap_err().to_string().contains("taper window"));
    let bad = ConditionOptions { max_length_s: 0.001, ..opts.clone() };
    assert!(condition(0.02, &ins, &outs, vec![p()], &bad).unwrap_err().to_string().contains("length cap"));
}

/// The trap the integration-order guard avoids: a τ = 100 s lag whose third
/// difference looks settled next to its first sample. It must stay order 0, cut.
#[test]
fn a_slow_lag_is_not_mistaken_for_an_integrator() {
    let (dt, n, tau) = (0.02, 37_500, 100.0); // 750 s horizon, 600 s cap
    let c = run(
        dt,
        1,
        1,
        vec![SampledPair { input: 0, output: 0, step: sample(|t| 1.0 - (-t / tau).exp(), dt, n) }],
        &ConditionOptions::default(),
    );
    assert_eq!(c.output_order, vec![0]);
    assert_eq!(c.reports[0].taps, 30_000);
    assert!(c.warnings[0].contains("length cap"), "{}", c.warnings[0]);
}

/// An integrator whose rate settles only after the cap: integrated, cut, warned in rate terms.
#[test]
fn a_slowly_settling_integrator_is_integrated_and_cut() {
    let (dt, n, tau) = (0.05, 250, 3.0); // 12.5 s horizon, 10 s cap; rate settles after ~62 s
    let psi = |t: f64| t - tau * (1.0 - (-t / tau).exp());
    let opts = ConditionOptions { max_length_s: 10.0, ..ConditionOptions::default() };
    let c = run(dt, 1, 1, vec![SampledPair { input: 0, output: 0, step: sample(psi, dt, n) }], &opts);
    assert_eq!(c.output_order, vec![1]);
    assert_eq!(c.reports[0].taps, 200);
    let w = &c.warnings[0];
    assert!(
        w.contains("kernel (step-response increment per cycle)") && w.contains("end of the samples"),
        "{w}"
    );
    // The cut within the horizon, in rate terms: w[k] − w[199] for k ≥ 200, largest at the end.
    let rate = |k: usize| psi((k + 1) as f64 * dt) - psi(k as f64 * dt);
    let cut = (rate(n - 1) - rate(199)).abs();
    assert!((c.reports[0].deviation - cut).abs() < 1e-12, "{} vs {cut}", c.reports[0].deviation);
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// A stable step response: real and oscillatory modes, feedthrough, maybe an integrator.
    #[derive(Clone, Debug)]
    struct Shape {
        d: f64,
        lags: Vec<(f64, f64)>,
        osc: Vec<(f64, f64, f64)>,
        integ: f64,
    }

    impl Shape {
        fn h(&self, t: f64) -> f64 {
            let mut v = self.d + self.integ * t;
            for &(g, tau) in &self.lags {
                v += g * (1.0 - (-t / tau).exp());
            }
            for &(g, zeta, w) in &self.osc {
                let wd = w * (1.0 - zeta * zeta).sqrt();
                let e = (-zeta * w * t).exp();
                v += g * (1.0 - e * ((wd * t).cos() + zeta * w / wd * (wd * t).sin()));
            }
            v
        }
    }

    fn shape() -> impl Strategy<Value = Shape> {
        (
            -1.0..1.0f64,
            prop::collection::vec((-2.0..2.0f64, 0.05..8.0f64), 0..3),
            prop::collection::vec((-2.0..2.0f64, 0.05..0.9f64, 0.5..8.0f64), 0..2),
            prop_oneof![Just(0.0), -1.0..1.0f64],
        )
            .prop_map(|(d, lags, osc, integ)| Shape { d, lags, osc, integ })
    }

    fn diff(x: &[f64]) -> Vec<f64> {
        (0..x.len()).map(|k| x[k] - if k == 0 { 0.0 } else { x[k - 1] }).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

        /// Truncation and taper keep u_r — and so the final value — within the reported
        /// bound, checked on the step response the set itself reconstructs.
        #[test]
        fn stored_kernels_stay_within_the_reported_bound(
            shape in shape(),
            dt in prop_oneof![Just(0.01), Just(0.02), Just(0.04)],
            cap in 1.0..20.0f64,
            taper in prop_oneof![Just(None), (0.05..3.0f64).prop_map(|w| Some(Taper::RaisedCosine { window_s: w }))],
        ) {
            let n = (1.25 * cap / dt) as usize;
            let step = sample(|t| shape.h(t), dt, n);
            prop_assume!(step.iter().any(|&v| v != 0.0));
            let opts = ConditionOptions { max_length_s: cap, taper, ..ConditionOptions::default() };
            let c = run(dt, 1, 1, vec![SampledPair { input: 0, output: 0, step: step.clone() }], &opts);
            let r = c.reports[0].clone();
            prop_assert_eq!(c.warnings.is_empty(), r.met_tolerance);
            prop_assert!(r.band >= 1e-9 * r.peak);
            if r.met_tolerance {
                // The tolerance is on the output over the horizon (module doc, *Truncation*).
                prop_assert!(r.output_error <= 1e-9 * (1.0 + 1e-6), "{r:?}");
            }
            let order = c.output_order[0] as usize;
            let set = to_set(c);
            let rebuilt = set.step_response(&set.signatures[0], n - r.taps);
            let (mut u, mut u_hat) = (step, rebuilt);
            for _ in 0..order {
                u = diff(&u);
                u_hat = diff(&u_hat);
            }
            let slack = r.deviation * 1e-9 + 1e-11 * r.peak + 1e-15;
            for k in 0..n {
                prop_assert!((u_hat[k] - u[k]).abs() <= r.deviation + slack, "k = {}", k);
            }
            prop_assert!((u_hat[n - 1] - u[n - 1] - r.final_shift).abs() <= slack);
        }
    }
}

#[test]
fn unit_conversion_scales_kernels_and_trim_and_is_recorded() {
    use convo_signatures::condition::{convert_unit, Side};
    let (dt, n) = (0.05, 400);
    let mut c = run(
        dt,
        1,
        2,
        vec![
            SampledPair { input: 0, output: 0, step: sample(|t| 2.0 * (1.0 - (-t).exp()), dt, n) },
            SampledPair { input: 0, output: 1, step: sample(|t| 0.5 * t, dt, n) },
        ],
        &ConditionOptions::default(),
    );
    c.outputs[0].trim = 10.0;
    let before = to_set(c);
    let mut after = before.clone();
    // out0 from ft/s to m/s; in0 from inches to centimetres.
    convert_unit(&mut after, Side::Output, "out0", 0.3048, "m/s").unwrap();
    convert_unit(&mut after, Side::Input, "in0", 2.54, "cm").unwrap();
    assert_eq!(after.outputs[0].unit, "m/s");
    assert!((after.outputs[0].trim - 3.048).abs() < 1e-15);
    // The same physical input (1 in = 2.54 cm) gives the same physical response, in the new units.
    for (s0, s1) in before.signatures.iter().zip(&after.signatures) {
        let h0 = before.step_response(s0, 100);
        let h1 = after.step_response(s1, 100);
        let out_factor = if s0.output == 0 { 0.3048 } else { 1.0 };
        for (a, b) in h0.iter().zip(&h1) {
            // A 1 cm step is 1/2.54 in.
            assert!((b - a * out_factor / 2.54).abs() <= 1e-12 * a.abs().max(1.0));
        }
    }
    assert!(after
        .provenance
        .steps
        .iter()
        .any(|s| s.starts_with("unit: output out0 1 -> m/s (new = 0.3048 × old)")));
    let e = convert_unit(&mut after, Side::Output, "theta", 2.0, "deg").unwrap_err().to_string();
    assert!(e.contains("no output called \"theta\"") && e.contains("out0, out1"), "{e}");
    let e = convert_unit(&mut after, Side::Input, "in0", 0.0, "x").unwrap_err().to_string();
    assert!(e.contains("factor 0"), "{e}");
}

/// A double integrator beside a stable mode, built by convo-models at dt = 1 ms: the
/// second differences of `H ≈ t²/2` carry f64 rounding of about ε·|H| (≈ 1e-13 over the
/// 40 s horizon, against taps of dt² = 1e-6 and a tolerance band of 1e-15), which must not
/// read as "not settled". The kernels are exact against the analytic step responses.
#[test]
fn rounding_of_a_double_integrator_at_one_millisecond_is_not_a_cut() {
    use convo_models::{build_set, BuildOptions, StateSpace, TailChoice};
    use nalgebra::DMatrix;
    // x1' = x2, x2' = u, x3' = −x3 + u/10;  pos = x1, mix = x1 + x3.
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(3, 3, &[
        0.0, 1.0, 0.0,
        0.0, 0.0, 0.0,
        0.0, 0.0, -1.0,
    ]);
    let b = DMatrix::from_row_slice(3, 1, &[0.0, 1.0, 0.1]);
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 1.0, 0.0, 1.0]);
    let d = DMatrix::zeros(2, 1);
    let model = StateSpace::from_matrices("dbl", &["u"], &["pos", "mix"], a, b, c, d);
    let dt = 0.001;
    // FIR-only: the integrated form is what this tests (a modal tail holds the integrators exactly).
    let opts = BuildOptions { dt: Some(dt), tail: TailChoice::None, ..BuildOptions::default() };
    let built = build_set(&model, &opts).unwrap();
    assert!(built.warnings.is_empty(), "{:#?}", built.warnings);
    let set = built.set;
    assert_eq!(set.output_order, vec![2, 2]);
    // The floor decided, and the provenance says so.
    let pos = &built.reports[0];
    assert!(pos.band > 1e-9 * pos.peak && pos.deviation <= pos.band, "{pos:?}");
    assert!(
        set.provenance.steps.iter().any(|s| s.starts_with("rounding: u->pos: ")),
        "{:#?}",
        set.provenance.steps
    );
    let samples = built.reports[0].samples;
    assert!(samples > 30_000, "a horizon long enough for the rounding to show: {samples}");
    let exact: [&dyn Fn(f64) -> f64; 2] = [&|t| t * t / 2.0, &|t| t * t / 2.0 + 0.1 * (1.0 - (-t).exp())];
    for (s, r) in set.signatures.iter().zip(&built.reports) {
        // Beyond the horizon too: the stored kernel holds the double integrator's rate of change.
        let n = samples + samples / 2;
        let h = set.step_response(s, n);
        let (mut worst, mut worst_bound) = (0.0f64, 0.0f64);
        for (k, &hk) in h.iter().take(n).enumerate() {
            let t = (k + 1) as f64 * dt;
            let e = exact[s.output](t);
            // A deviation d of u_2 held from the cut on moves H by at most d·(k+1)(k+2)/2.
            let bound = r.deviation * ((k + 1) * (k + 2)) as f64 / 2.0;
            worst = worst.max((hk - e).abs() / e);
            worst_bound = worst_bound.max(((hk - e).abs() - bound) / e);
        }
        if s.output == 0 {
            assert_eq!(s.taps.len(), 2, "t²/2 is exactly two taps: dt²/2, dt²/2");
            assert!(worst <= 1e-12, "{}: largest relative error {worst:e}", set.pair_name(s));
        } else {
            assert!(
                worst_bound <= 1e-12,
                "{}: beyond the reported bound by {worst_bound:e}",
                set.pair_name(s)
            );
        }
    }
}

#[test]
fn trims_are_recorded_in_the_provenance() {
    let h = |t: f64| 1.0 - (-t).exp();
    let pair = || vec![SampledPair { input: 0, output: 0, step: sample(h, 0.1, 200) }];
    let opts = ConditionOptions::default();
    let c = condition(0.1, &chans(&["in0"]), &chans(&["out0"]), pair(), &opts).unwrap();
    assert!(c.steps.iter().any(|s| s == "trim: every channel's trim is 0 (totals equal perturbations)"));
    let mut outs = vec![Channel::new("u", "ft/s")];
    outs[0].trim = 176.0;
    let c = condition(0.1, &chans(&["in0"]), &outs, pair(), &opts).unwrap();
    let step = c.steps.iter().find(|s| s.starts_with("trim:")).unwrap();
    assert!(step.contains("output u = 176 ft/s") && step.contains("every other trim 0"), "{step}");
}
