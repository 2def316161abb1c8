//! Batch simulation against a convolution sum written here.

use convo_signatures::series::{read_inputs, write_outputs, InputSeries};
use convo_signatures::simulate::{simulate, simulate_with, Method, SimulateError};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

/// Backward difference with a zero before the first sample.
fn diff(x: &[f64]) -> Vec<f64> {
    (0..x.len()).map(|k| x[k] - if k == 0 { 0.0 } else { x[k - 1] }).collect()
}

#[test]
#[allow(clippy::needless_range_loop)] // the reference is written as the sum reads
fn simulate_equals_the_convolution_sum_for_plain_and_integrated_outputs() {
    let (dt, n) = (0.02, 600);
    let tau = 0.3;
    // Step responses: a lag with feedthrough into v; a lagged integrator into psi.
    let h_v = |t: f64| 0.4 + 2.0 * (1.0 - (-t / tau).exp());
    let h_psi = |t: f64| t - tau * (1.0 - (-t / tau).exp());
    let step =
        |h: &dyn Fn(f64) -> f64, len: usize| (0..len).map(|k| h((k + 1) as f64 * dt)).collect::<Vec<_>>();
    // Full kernels over the whole run, for the reference.
    let w_v = diff(&step(&h_v, n));
    let w_psi = diff(&step(&h_psi, n));
    let w_gust = diff(&step(&|t: f64| -0.5 * t * (-t / 0.2).exp(), n));
    // Stored forms: v at order 0, psi at order 1 (kernel differenced once), truncated where negligible.
    let keep = 400;
    let set = SignatureSet {
        name: "sim".into(),
        dt,
        inputs: vec![Channel::new("lat", "in"), Channel::new("gust", "ft/s")],
        outputs: vec![Channel::new("v", "ft/s"), Channel::new("psi", "rad")],
        output_order: vec![0, 1],
        signatures: vec![
            Signature { input: 0, output: 0, taps: w_v[..keep].to_vec() },
            Signature { input: 0, output: 1, taps: diff(&w_psi)[..keep].to_vec() },
            Signature { input: 1, output: 1, taps: diff(&w_gust)[..keep].to_vec() },
        ],
        provenance: Provenance::default(),
        tail: None,
    };
    // Inputs: a doublet on lat, a sine on gust.
    let f: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let lat = if k < 50 {
                1.0
            } else if k < 100 {
                -1.0
            } else {
                0.0
            };
            [lat, (k as f64 * 0.05).sin()]
        })
        .collect();
    // Through the files, as `convo simulate` does.
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join("IN.csv");
    let mut text = String::from("t,gust,lat\n");
    for (k, r) in f.iter().enumerate() {
        text.push_str(&format!("{:?},{:?},{:?}\n", k as f64 * dt, r[1], r[0]));
    }
    std::fs::write(&inp, text).unwrap();
    let (series, notes) = read_inputs(&inp, &set.inputs, dt).unwrap();
    assert!(notes.is_empty());
    let out = simulate(&set, &series).unwrap();
    let out_path = dir.path().join("OUT.csv");
    write_outputs(&out_path, &out).unwrap();
    assert_eq!(out.len(), n);

    // Reference: G_N = Σ_{K ≤ N} F_K · w[N − K] with the full kernels.
    let mut range = [0.0f64; 2];
    let mut reference = vec![[0.0; 2]; n];
    for big_n in 0..n {
        for k in 0..=big_n {
            reference[big_n][0] += f[k][0] * w_v[big_n - k];
            reference[big_n][1] += f[k][0] * w_psi[big_n - k] + f[k][1] * w_gust[big_n - k];
        }
        for i in 0..2 {
            range[i] = range[i].max(reference[big_n][i].abs());
        }
    }
    // Both methods: the engine cycle by cycle and block FFT over the record.
    let by_fft = simulate_with(&set, &series, Method::BlockFft).unwrap();
    assert_eq!(by_fft.len(), n);
    for run in [&out, &by_fft] {
        for big_n in 0..n {
            for i in 0..2 {
                let got = run.row(big_n)[i];
                assert!(
                    (got - reference[big_n][i]).abs() <= 1e-9 * range[i],
                    "output {i}, cycle {big_n}: {got} vs {}",
                    reference[big_n][i]
                );
            }
        }
    }
    // What was written is what was simulated.
    let mut r = csv::Reader::from_path(&out_path).unwrap();
    let last = r.records().last().unwrap().unwrap();
    assert_eq!(last[2].parse::<f64>().unwrap(), out.row(n - 1)[1]);
}

#[test]
fn mismatched_series_are_refused() {
    let set = SignatureSet {
        name: "s".into(),
        dt: 0.02,
        inputs: vec![Channel::new("a", "1")],
        outputs: vec![Channel::new("b", "1")],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![1.0] }],
        provenance: Provenance::default(),
        tail: None,
    };
    let s = InputSeries { dt: 0.04, t0: 0.0, n_inputs: 1, values: vec![1.0] };
    let e = simulate(&set, &s).unwrap_err();
    assert!(matches!(e, SimulateError::Dt { .. }) && e.to_string().contains("resample"));
    let s = InputSeries { dt: 0.02, t0: 0.0, n_inputs: 2, values: vec![1.0, 2.0] };
    assert!(simulate(&set, &s).unwrap_err().to_string().contains("2 inputs per row"));
}

#[test]
fn outputs_that_overflow_are_an_error_not_inf() {
    // Two pairs into one output: 1e308 + 1e308 is inf in f64 from the first cycle on.
    let set = SignatureSet {
        name: "s".into(),
        dt: 0.02,
        inputs: vec![Channel::new("a", "1"), Channel::new("b", "1")],
        outputs: vec![Channel::new("ok", "1"), Channel::new("y", "1")],
        output_order: vec![0, 0],
        signatures: vec![
            Signature { input: 0, output: 0, taps: vec![1e-300] },
            Signature { input: 0, output: 1, taps: vec![0.0, 1.0] },
            Signature { input: 1, output: 1, taps: vec![0.0, 1.0] },
        ],
        provenance: Provenance::default(),
        tail: None,
    };
    let s = InputSeries { dt: 0.02, t0: 0.0, n_inputs: 2, values: vec![0.0, 0.0, 1e308, 1e308, 0.0, 0.0] };
    let e = simulate(&set, &s).unwrap_err();
    assert!(matches!(e, SimulateError::NonFinite { row: 2, .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("output y of set s overflows f64 at cycle 2") && msg.contains("scale them"),
        "{msg}"
    );
}
