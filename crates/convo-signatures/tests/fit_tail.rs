//! Fitted modal tails (`fit_tail`) against independent references: the
//! kernels of known modal systems (sums of decaying exponentials and damped
//! sinusoids, a pole at one) written analytically, recovered and carried far
//! past the fit window; noisy and hand-drawn shapes within the tolerance or
//! refused; the fitted set flown by the engine against a direct convolution
//! sum of the given FIR kernel written here; bad options refused.

use convo_engine::Engine;
use convo_signatures::fit_tail::{fit_tail, Beyond, FitError, FitOptions};
use convo_signatures::tail::{moduli, stored_kernel, ModalTail, TailRow};
use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};

/// The ZOH kernel of a lag 0.97 and a damped oscillation 0.9·e^{±0.3i} (any
/// continuous LTI system's kernel is such a sum for k ≥ 1), feedthrough 0.3.
fn modal(k: usize) -> f64 {
    if k == 0 {
        return 0.3;
    }
    let k = k as f64;
    0.5 * 0.97f64.powf(k) + 0.2 * 0.9f64.powf(k) * (0.3 * k + 0.4).cos()
}

/// A heading-like kernel that never settles: a rate 0.1 reached through a lag 0.95 (a pole at one).
fn ramp(k: usize) -> f64 {
    0.1 - 0.1 * 0.95f64.powi(k as i32 + 1)
}

/// A damped sinusoid alone, feeding a second output.
fn ring(k: usize) -> f64 {
    if k == 0 {
        0.0
    } else {
        -0.4 * 0.985f64.powi(k as i32) * (0.05 * k as f64).sin()
    }
}

fn set(pairs: Vec<(usize, usize, Vec<f64>)>, orders: Vec<u8>) -> SignatureSet {
    SignatureSet {
        name: "drawn".into(),
        dt: 0.05,
        inputs: vec![Channel::new("u", "in"), Channel::new("g", "ft/s")],
        outputs: (0..orders.len()).map(|i| Channel::new(format!("y{i}"), "deg")).collect(),
        output_order: orders,
        signatures: pairs
            .into_iter()
            .map(|(input, output, taps)| Signature { input, output, taps })
            .collect(),
        provenance: Provenance { source: "test".into(), ..Provenance::default() },
        tail: None,
    }
}

fn opts(tol: f64, beyond: Beyond) -> FitOptions {
    FitOptions { tol, max_order: 8, beyond, horizon_s: 0.0, pairs: vec![] }
}

fn sampled(f: fn(usize) -> f64, len: usize) -> Vec<f64> {
    (0..len).map(f).collect()
}

/// The step response's largest error, written here: `Σ^{r+1}` of the kernels' difference.
fn step_error(a: &[f64], b: &[f64], r: usize) -> f64 {
    let mut acc = vec![0.0; r + 1];
    let mut worst = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        let mut s = x - y;
        for v in acc.iter_mut() {
            *v += s;
            s = *v;
        }
        worst = worst.max(s.abs());
    }
    worst
}

#[test]
fn known_modal_kernels_are_recovered_and_carried_far_past_the_window() {
    // 600 taps (30 s) of each, fitted; then read over 6000 cycles (300 s).
    let s = set(
        vec![(0, 0, sampled(modal, 600)), (0, 1, sampled(ring, 600)), (1, 1, sampled(ramp, 600))],
        vec![0, 0],
    );
    let fit = fit_tail(&s, &opts(1e-9, Beyond::Model)).unwrap();
    let tail = fit.set.tail.as_ref().expect("a tail");
    assert!(fit.pairs.iter().all(|p| p.head.is_some()), "{:#?}", fit.pairs);
    // The modes: 1 (the ramp's pole at one), 0.985 (pair), 0.97, 0.95, 0.9 (pair).
    let mut want = vec![1.0, 0.985, 0.985, 0.97, 0.95, 0.9, 0.9];
    let got = moduli(tail);
    assert!(got.len() >= want.len(), "{got:?}");
    for w in want.drain(..) {
        assert!(got.iter().any(|g| (g - w).abs() < 1e-9), "{w} not among {got:?}");
    }
    let far = 6000;
    for (sig, f) in fit.set.signatures.iter().zip([modal as fn(usize) -> f64, ring, ramp]) {
        let v = stored_kernel(&fit.set, sig, far);
        let worst = (0..far).map(|k| (v[k] - f(k)).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-11, "{}: {worst:e} off the analytic kernel over 300 s", fit.set.pair_name(sig));
    }
    assert!(fit.cost_after < fit.cost_before / 5, "{} against {}", fit.cost_after, fit.cost_before);
    // The report is the measured one: the test's own step error over the data.
    for (p, (sig, f)) in
        fit.pairs.iter().zip(fit.set.signatures.iter().zip([modal as fn(usize) -> f64, ring, ramp]))
    {
        let v = stored_kernel(&fit.set, sig, 600);
        let mine = step_error(&v, &sampled(f, 600), 0);
        assert!((p.max_abs - mine).abs() <= 1e-12 + 1e-6 * mine, "{}: {} against {mine}", p.pair, p.max_abs);
        assert!(p.relative() <= 1e-9);
    }
    assert!(
        fit.set.provenance.steps.iter().any(|l| l.contains("tail fit u->y0: head")),
        "{:?}",
        fit.set.provenance
    );
}

#[test]
fn an_integrated_output_keeps_its_order_and_is_measured_through_its_integrator() {
    // Order 1: the stored kernel is the rate's increment Δw of the ramp's kernel.
    let dw: Vec<f64> = (0..600).map(|k| if k == 0 { ramp(0) } else { ramp(k) - ramp(k - 1) }).collect();
    let s = set(vec![(0, 0, dw.clone())], vec![1]);
    let fit = fit_tail(&s, &opts(1e-9, Beyond::Model)).unwrap();
    assert_eq!(fit.set.output_order, vec![1]);
    let v = stored_kernel(&fit.set, &fit.set.signatures[0], 3000);
    let exact: Vec<f64> = (0..3000).map(|k| if k == 0 { ramp(0) } else { ramp(k) - ramp(k - 1) }).collect();
    // Twice integrated (the step response of a heading): to rounding over 150 s.
    assert!(step_error(&v, &exact, 1) < 1e-9, "{}", step_error(&v, &exact, 1));
    assert!(moduli(fit.set.tail.as_ref().unwrap()).iter().all(|&m| m < 1.0));
}

/// A deterministic uniform noise in [−1, 1) (a 64-bit LCG).
fn noise(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn a_noisy_kernel_fits_within_the_tolerance_or_is_refused_naming_the_pair() {
    let mut seed = 7;
    let noisy: Vec<f64> = (0..800).map(|k| modal(k) + 2e-4 * noise(&mut seed)).collect();
    let s = set(vec![(0, 0, noisy.clone())], vec![0]);
    let fit = fit_tail(&s, &opts(1e-2, Beyond::Model)).unwrap();
    let p = &fit.pairs[0];
    assert!(p.head.is_some(), "{p:?}");
    let v = stored_kernel(&fit.set, &fit.set.signatures[0], 800);
    let mine = step_error(&v, &noisy, 0);
    assert!(mine <= 1e-2 * p.range && (mine - p.max_abs).abs() <= 1e-12 + 1e-6 * mine, "{mine} {p:?}");

    // At 1e-7 the noise cannot be fitted: named, it is an error with the best error found …
    let strict = FitOptions { pairs: vec!["u->y0".into()], ..opts(1e-7, Beyond::Model) };
    let e = fit_tail(&s, &strict).unwrap_err();
    let FitError::Unmet { pair, best, .. } = &e else { panic!("{e}") };
    assert_eq!(pair, "u->y0");
    assert!(*best > 1e-7 && *best < 1e-1, "{best}");
    assert!(e.to_string().contains("no fitted tail meets --tol 1e-7"), "{e}");
    // … unnamed, it stays FIR with a warning and the set is unchanged.
    let kept = fit_tail(&s, &opts(1e-7, Beyond::Model)).unwrap();
    assert!(kept.set.tail.is_none() && kept.set.signatures == s.signatures);
    assert_eq!(kept.warnings.len(), 1);
    assert!(kept.warnings[0].contains("u->y0: stays FIR"), "{:?}", kept.warnings);
}

#[test]
fn a_hand_drawn_shape_fits_within_the_tolerance_or_stays_fir() {
    // Drawn: a slow rise to 2 over a minute, given by a point every half second
    // (rounded to the 1e-3 of a screen) joined by straight lines, sampled on the cycle.
    let point = |i: usize| (2.0 * (1.0 - (-(i as f64) * 0.5 / 8.0).exp()) * 1000.0).round() / 1000.0;
    let h = |k: usize| {
        let t = (k + 1) as f64 * 0.05 / 0.5;
        let i = t.floor() as usize;
        point(i) + (t - i as f64) * (point(i + 1) - point(i))
    };
    let taps: Vec<f64> = (0..1200).map(|k| if k == 0 { h(0) } else { h(k) - h(k - 1) }).collect();
    let s = set(vec![(0, 0, taps.clone())], vec![0]);
    let fit = fit_tail(&s, &opts(5e-3, Beyond::Model)).unwrap();
    assert!(fit.pairs[0].head.is_some(), "{:?}", fit.pairs[0]);
    let v = stored_kernel(&fit.set, &fit.set.signatures[0], 1200);
    assert!(step_error(&v, &taps, 0) <= 5e-3 * fit.pairs[0].range);
    let named = FitOptions { pairs: vec!["u->y0".into()], ..opts(1e-8, Beyond::Model) };
    assert!(matches!(fit_tail(&s, &named), Err(FitError::Unmet { .. })));
}

#[test]
fn a_fitted_set_flies_in_the_engine_within_its_reported_error_of_the_fir_original() {
    let n = 2000;
    let s = set(
        vec![(0, 0, sampled(modal, 400)), (0, 1, sampled(ring, 600)), (1, 1, sampled(modal, 500))],
        vec![0, 0],
    );
    let o = FitOptions { horizon_s: n as f64 * 0.05, ..opts(1e-6, Beyond::Data) };
    let fit = fit_tail(&s, &o).unwrap();
    assert!(fit.set.tail.is_some(), "{}", fit.summary);
    let dir = tempfile::tempdir().unwrap();
    io::save(&fit.set, dir.path().join("fit.set")).unwrap();
    let loaded = io::load(dir.path().join("fit.set")).unwrap();
    assert_eq!(loaded.tail, fit.set.tail);
    let mut engine = Engine::new(&loaded.engine_spec()).unwrap();
    let mut seed = 3;
    let inputs: Vec<[f64; 2]> = (0..n).map(|_| [noise(&mut seed), noise(&mut seed)]).collect();
    let mut out = [0.0; 2];
    for (t, f) in inputs.iter().enumerate() {
        engine.respond(f, &mut out);
        // The FIR original, by the convolution sum G_N = Σ_K F_K·w[N − K].
        for (i, y) in out.iter().enumerate() {
            let mut g = 0.0;
            let mut bound = 1e-12;
            for (sig, p) in s.signatures.iter().zip(&fit.pairs).filter(|(sig, _)| sig.output == i) {
                for (k, w) in sig.taps.iter().enumerate().take(t + 1) {
                    g += inputs[t - k][sig.input] * w;
                }
                bound += p.l1;
            }
            assert!((y - g).abs() <= bound, "cycle {t} y{i}: {y} against {g} (bound {bound:e})");
        }
        engine.advance();
    }
    // Fitted pairs cost their heads and the tail, not their taps.
    assert!(fit.cost_after < fit.cost_before, "{}", fit.summary);
    // Beyond the data the fit ends with the FIR kernel, to the tolerance over the horizon.
    for (sig, p) in fit.set.signatures.iter().zip(&fit.pairs).filter(|(_, p)| p.head.is_some()) {
        let v = stored_kernel(&fit.set, sig, n);
        let orig: Vec<f64> = s
            .signatures
            .iter()
            .find(|o| o.input == sig.input && o.output == sig.output)
            .unwrap()
            .taps
            .clone();
        let padded: Vec<f64> = (0..n).map(|k| orig.get(k).copied().unwrap_or(0.0)).collect();
        assert!(step_error(&v, &padded, 0) <= 1e-6 * p.range, "{}", p.pair);
    }
}

#[test]
fn beyond_data_refuses_a_pole_at_one_that_beyond_model_takes() {
    let s = set(vec![(0, 0, sampled(ramp, 600))], vec![0]);
    assert!(fit_tail(&s, &opts(1e-6, Beyond::Model)).unwrap().set.tail.is_some());
    let data = FitOptions { horizon_s: 300.0, pairs: vec!["u->y0".into()], ..opts(1e-6, Beyond::Data) };
    assert!(matches!(fit_tail(&s, &data), Err(FitError::Unmet { .. })));
}

#[test]
fn bad_options_and_inputs_are_refused_by_name() {
    let s = set(vec![(0, 0, sampled(modal, 200))], vec![0]);
    for tol in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = fit_tail(&s, &opts(tol, Beyond::Model)).unwrap_err();
        assert!(matches!(e, FitError::Tolerance(_)) && e.to_string().starts_with("--tol"), "{e}");
    }
    let e = fit_tail(&s, &FitOptions { max_order: 0, ..opts(1e-3, Beyond::Model) }).unwrap_err();
    assert!(e.to_string().starts_with("--max-order 0"), "{e}");
    let e = fit_tail(&s, &FitOptions { horizon_s: 0.0, ..opts(1e-3, Beyond::Data) }).unwrap_err();
    assert!(e.to_string().starts_with("--horizon 0"), "{e}");
    let e =
        fit_tail(&s, &FitOptions { pairs: vec!["u->nope".into()], ..opts(1e-3, Beyond::Model) }).unwrap_err();
    assert_eq!(e, FitError::UnknownPair("u->nope".into()));
    let mut bad = s.clone();
    bad.signatures[0].taps[17] = f64::NAN;
    let e = fit_tail(&bad, &opts(1e-3, Beyond::Model)).unwrap_err();
    assert!(e.to_string().starts_with("pair u->y0: tap 17 is NaN"), "{e}");
    let mut tailed = s.clone();
    tailed.tail = Some(lag_tail());
    let named = FitOptions { pairs: vec!["u->y0".into()], ..opts(1e-3, Beyond::Model) };
    assert_eq!(fit_tail(&tailed, &named).unwrap_err(), FitError::HasRow("u->y0".into()));
}

/// An exact tail on u->y0 (as a model's build makes): `0.2·0.97^(k−1)·0.5` after the head.
fn lag_tail() -> ModalTail {
    ModalTail {
        n_states: 1,
        a: vec![0.97],
        b: vec![0.5, 0.0],
        rows: vec![TailRow { input: 0, output: 0, c: vec![0.2] }],
    }
}

#[test]
fn an_edited_set_keeps_its_exact_tail_and_fits_the_edited_pair_beside_it() {
    // u->y0 from a model (head and exact tail), g->y1 edited into FIR taps.
    let mut s = set(vec![(0, 0, vec![0.3, 0.1]), (1, 1, sampled(ring, 600))], vec![0, 0]);
    s.tail = Some(lag_tail());
    let fit = fit_tail(&s, &opts(1e-9, Beyond::Model)).unwrap();
    assert_eq!(fit.pairs[0].head, None);
    assert!(fit.pairs[0].note.contains("keeps its modal tail row"), "{:?}", fit.pairs[0]);
    assert!(fit.pairs[1].head.is_some(), "{:?}", fit.pairs[1]);
    let tail = fit.set.tail.as_ref().unwrap();
    assert_eq!((tail.n_states, tail.rows.len()), (3, 2));
    // The exact pair's kernel, written here: taps then 0.1·0.97^(k−1) on top.
    let v = stored_kernel(&fit.set, &fit.set.signatures[0], 2000);
    for (k, x) in v.iter().enumerate() {
        let want = [0.3, 0.1].get(k).copied().unwrap_or(0.0)
            + if k >= 1 { 0.1 * 0.97f64.powi(k as i32 - 1) } else { 0.0 };
        assert!((x - want).abs() <= 1e-15, "k {k}: {x} against {want}");
    }
    let r = stored_kernel(&fit.set, &fit.set.signatures[1], 6000);
    let worst = (0..6000).map(|k| (r[k] - ring(k)).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-11, "{worst:e}");
    assert!(fit.summary.contains("beside the set's own 1 (exact)"), "{}", fit.summary);
}
