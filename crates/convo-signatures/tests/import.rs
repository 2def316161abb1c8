//! Importing step responses: a 1 ms analytic response imported at 40 ms
//! reproduces the exactly built 40 ms set within the reported error; the
//! reported error bounds the resampling error; malformed files.

use convo_models::{build_set, BuildOptions, StateSpace, TailChoice};
use convo_signatures::import::{import, parse_channels, parse_steps, read_steps, resample, ImportOptions};
use convo_signatures::SignatureSet;
use nalgebra::DMatrix;
use std::fmt::Write as _;
use std::path::Path;

// The test vehicle: lat drives a second-order mode with feedthrough into v and its
// integral into psi; ped drives a first-order lag into v.
const K: f64 = 2.0;
const D: f64 = 0.5;
const OMEGA: f64 = 4.0;
const ZETA: f64 = 0.6;

fn sigma_wd() -> (f64, f64) {
    (ZETA * OMEGA, OMEGA * (1.0 - ZETA * ZETA).sqrt())
}

/// `g(t) = e^{−σt}(cos ω_d t + σ/ω_d sin ω_d t)` and `∫₀ᵗ g`, written out.
fn g_and_integral(t: f64) -> (f64, f64) {
    let (s, wd) = sigma_wd();
    let e = (-s * t).exp();
    let g = e * ((wd * t).cos() + s / wd * (wd * t).sin());
    // I = (e^{λt} − 1)/λ with λ = −σ + iω_d.
    let (re_num, im_num) = (e * (wd * t).cos() - 1.0, e * (wd * t).sin());
    let den = s * s + wd * wd; // 1/λ = (−σ − iω_d)/den
    let re = (re_num * -s + im_num * wd) / den;
    let im = (im_num * -s - re_num * wd) / den;
    (g, re + s / wd * im)
}

/// The analytic step responses at `t` (t = 0 gives H(0⁺)).
fn analytic(t: f64) -> [f64; 3] {
    let (g, ig) = g_and_integral(t);
    [D + K * (1.0 - g), K * (t - ig), 0.3 * (1.0 - (-2.0 * t).exp())]
}

const COLUMNS: [&str; 3] = ["lat->v", "lat->psi", "ped->v"];

/// The same vehicle as a state-space model, for convo_models' exact sampler.
fn model() -> StateSpace {
    let w2 = OMEGA * OMEGA;
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        -w2, -2.0 * ZETA * OMEGA, 0.0, 0.0,
        1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, -2.0,
    ]);
    let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, K * w2, 0.0, 0.0, 0.0, 0.0, 0.6]);
    let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
    let d = DMatrix::from_row_slice(2, 2, &[D, 0.0, 0.0, 0.0]);
    StateSpace::from_matrices("vehicle", &["lat", "ped"], &["v", "psi"], a, b, c, d)
}

fn steps_csv(times: &[f64]) -> String {
    let mut s = format!("t,{}\n", COLUMNS.join(","));
    for &t in times {
        let h = analytic(t);
        let _ = writeln!(s, "{t:?},{:?},{:?},{:?}", h[0], h[1], h[2]);
    }
    s
}

/// `u_r` of a pair of `set` over `n` cycles: the running sum of the stored taps, held after them.
fn u_r(set: &SignatureSet, pair: &str, n: usize) -> (u8, Vec<f64>) {
    let (i, o) = pair.split_once("->").unwrap();
    let s = set.find(i, o).unwrap_or_else(|| panic!("{pair} missing from {}", set.name));
    let mut acc = 0.0;
    let u = (0..n)
        .map(|k| {
            acc += s.taps.get(k).copied().unwrap_or(0.0);
            acc
        })
        .collect();
    (set.output_order[s.output], u)
}

/// Imports the analytic responses on the grid `times` at 40 ms and compares
/// with the exactly built 40 ms set; returns the importer's estimates.
fn compare_with_exact(times: &[f64]) -> Vec<f64> {
    let dt = 0.04;
    let table = parse_steps(Path::new("STEPS.csv"), steps_csv(times).as_bytes()).unwrap();
    let imported = import(&table, None, &ImportOptions::new(dt)).unwrap();
    // The FIR-only build is the like-for-like reference of an import (imports have no tail).
    let opts = BuildOptions { dt: Some(dt), tail: TailChoice::None, ..BuildOptions::default() };
    let built = build_set(&model(), &opts).unwrap();
    assert_eq!(imported.set.output_order, built.set.output_order, "orders: v settles, psi integrates");
    assert_eq!(imported.set.output_order, vec![0, 1]);
    let deviation = |set: &SignatureSet, reports: &[convo_signatures::condition::PairReport], pair: &str| {
        let (i, o) = pair.split_once("->").unwrap();
        let (i, o) = (set.input_index(i).unwrap(), set.output_index(o).unwrap());
        reports.iter().find(|r| r.input == i && r.output == o).unwrap().deviation
    };
    for (col, pair) in COLUMNS.iter().enumerate() {
        let res = &imported.resampling[col];
        assert_eq!(&res.pair, pair);
        let n = res.samples; // the import's horizon, over which its deviation is measured
        assert_eq!(n, ((times.last().unwrap() + 1e-12) / dt).floor() as usize);
        let (r, ui) = u_r(&imported.set, pair, n);
        let (_, ub) = u_r(&built.set, pair, n);
        let peak = ub.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // Resampling moves H by at most E, so u_r (r differences) by at most 2^r·E;
        // each conditioning adds at most its reported deviation; rounding 1e-12 of the peak.
        let bound = 2f64.powi(r as i32) * res.estimate
            + deviation(&imported.set, &imported.reports, pair)
            + deviation(&built.set, &built.reports, pair)
            + 1e-12 * peak;
        let worst = ui.iter().zip(&ub).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= bound, "{pair}: imported differs from exact by {worst:e} > bound {bound:e}");
    }
    imported.resampling.iter().map(|r| r.estimate).collect()
}

#[test]
fn one_ms_grid_imported_at_40_ms_is_exact_and_matches_the_built_set() {
    let times: Vec<f64> = (0..=15_000).map(|j| j as f64 * 1e-3).collect();
    let estimates = compare_with_exact(&times);
    assert!(estimates.iter().all(|&e| e == 0.0), "every cycle point falls on a row: {estimates:?}");
}

#[test]
fn non_uniform_grid_matches_the_built_set_within_the_reported_error() {
    let times: Vec<f64> = (0..=15_000)
        .map(|j| if j == 0 { 0.0 } else { (j as f64 + 0.3 * (1.7 * j as f64).sin()) * 1e-3 })
        .collect();
    let estimates = compare_with_exact(&times);
    assert!(estimates.iter().all(|&e| e > 0.0), "{estimates:?}");
}

#[test]
fn reported_estimate_bounds_the_resampling_error() {
    // Coarse non-uniform grid (about 7 ms), cycle 25 ms: interpolated points only.
    let times: Vec<f64> = (0..=600)
        .map(|j| if j == 0 { 0.0 } else { (j as f64 + 0.25 * (0.9 * j as f64).cos()) * 7e-3 })
        .collect();
    let dt = 0.025;
    for (c, name) in COLUMNS.iter().enumerate() {
        let h: Vec<f64> = times.iter().map(|&t| analytic(t)[c]).collect();
        let r = resample(&times, &h, dt);
        assert_eq!(r.step.len(), (times.last().unwrap() / dt).floor() as usize);
        let actual = r
            .step
            .iter()
            .enumerate()
            .map(|(k, s)| (s - analytic((k + 1) as f64 * dt)[c]).abs())
            .fold(0.0, f64::max);
        assert!(
            r.estimate > 0.0 && actual <= r.estimate,
            "{name}: actual {actual:e}, estimate {:e}",
            r.estimate
        );
        // The first cycle point of lat->v includes the feedthrough: H(dt) = D + …
        if c == 0 {
            assert!((r.step[0] - analytic(dt)[0]).abs() <= r.estimate);
        }
    }
}

#[test]
fn channels_file_sets_order_units_trims_and_roles() {
    let times: Vec<f64> = (0..=3000).map(|j| j as f64 * 1e-3).collect();
    let table = parse_steps(Path::new("STEPS.csv"), steps_csv(&times).as_bytes()).unwrap();
    let spec = parse_channels(
        r#"
name = "vtol"
[[inputs]]
name = "ped"
unit = "in"
role = "control"
[[inputs]]
name = "lat"
unit = "in"
trim = 0.25
[[inputs]]
name = "w_g"
unit = "ft/s"
role = "w_g"
[[outputs]]
name = "psi"
unit = "rad"
[[outputs]]
name = "v"
unit = "ft/s"
trim = 1.5
"#,
        "CHANNELS.toml",
    )
    .unwrap();
    let mut opts = ImportOptions::new(0.04);
    opts.tol = 1e-6;
    let imported = import(&table, Some(&spec), &opts).unwrap();
    let set = &imported.set;
    assert_eq!(set.name, "vtol");
    let names = |c: &[convo_signatures::Channel]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&set.inputs), ["ped", "lat", "w_g"]);
    assert_eq!(names(&set.outputs), ["psi", "v"]);
    assert_eq!((set.inputs[1].unit.as_str(), set.inputs[1].trim), ("in", 0.25));
    assert_eq!((set.outputs[1].unit.as_str(), set.outputs[1].trim), ("ft/s", 1.5));
    assert_eq!(set.inputs[2].role.as_deref(), Some("w_g"));
    assert!(
        imported.notes.iter().any(|n| n.contains("w_g") && n.contains("no pair")),
        "{:?}",
        imported.notes
    );
    assert!(set.provenance.source.contains("STEPS.csv") && set.provenance.source.contains("CHANNELS.toml"));
    assert!(set
        .provenance
        .steps
        .iter()
        .any(|s| s.starts_with("resample: lat->v: 75 cycle points (75 exact")));

    let bare = import(&table, None, &opts).unwrap();
    assert!(bare.set.inputs.iter().chain(&bare.set.outputs).all(|c| c.unit == "1" && c.trim == 0.0));
    assert!(bare.notes.iter().any(|n| n.contains("no channels file")), "{:?}", bare.notes);
    assert_eq!(bare.set.name, "STEPS");

    let missing =
        parse_channels("[[inputs]]\nname = \"lat\"\n[[outputs]]\nname = \"v\"\n", "CH.toml").unwrap();
    let e = import(&table, Some(&missing), &opts).unwrap_err().to_string();
    assert!(
        e.contains("STEPS.csv, line 1, column 3 (lat->psi)")
            && e.contains("\"psi\"")
            && e.contains("CH.toml"),
        "{e}"
    );
    let e =
        parse_channels("[[inputs]]\nname = \"lat\"\nunits = \"in\"\n", "CH.toml").unwrap_err().to_string();
    assert!(e.contains("CH.toml") && e.contains("units"), "{e}");
    let mut bad = opts.clone();
    bad.order_override = vec![("r".into(), 1)];
    let e = import(&table, None, &bad).unwrap_err().to_string();
    assert!(e.contains("`r`") && e.contains("v, psi"), "{e}");
}

#[test]
fn resampled_set_keeps_the_warning_when_tolerance_is_below_the_estimate() {
    let times: Vec<f64> = (0..=1000).map(|j| if j == 0 { 0.0 } else { (j as f64 + 0.3) * 3e-3 }).collect();
    let table = parse_steps(Path::new("S.csv"), steps_csv(&times).as_bytes()).unwrap();
    let imported = import(&table, None, &ImportOptions::new(0.04)).unwrap();
    assert!(
        imported.warnings.iter().any(|w| w.contains("below the resampling error estimate")),
        "{:?}",
        imported.warnings
    );
    assert!(imported.set.provenance.warnings.iter().any(|w| w.contains("resampling error estimate")));
}

fn read_ok(text: &str) -> bool {
    parse_steps(Path::new("STEPS.csv"), text.as_bytes()).is_ok()
}

fn err(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("STEPS.csv");
    std::fs::write(&p, text).unwrap();
    read_steps(&p).unwrap_err().to_string()
}

#[test]
fn malformed_files_name_file_line_and_column() {
    let ok_rows = "0,0,0\n0.001,1,2\n0.002,2,3\n0.003,3,4\n";
    let cases: [(String, &str); 9] = [
        (
            format!("t,a->b,c->d\n{ok_rows}0.004,x,1\n"),
            "STEPS.csv, line 6, column 2 (a->b): \"x\" is not a number",
        ),
        (format!("t,a->b,c->d\n{ok_rows}0.004,1\n"), "STEPS.csv, line 6, column 3 (c->d): 2 cells"),
        (format!("t,a->b,c->d\n{ok_rows}0.004,1,2,3\n"), "STEPS.csv, line 6, column 4 (row): 4 cells"),
        (
            format!("t,a->b,c->d\n{ok_rows}0.003,1,2\n"),
            "STEPS.csv, line 6, column 1 (t): t = 0.003 does not increase",
        ),
        (format!("t,a->b,cd\n{ok_rows}"), "STEPS.csv, line 1, column 3 (cd): not a pair name"),
        (format!("t,a->b,a->b->c\n{ok_rows}"), "STEPS.csv, line 1, column 3 (a->b->c): not a pair name"),
        (
            format!("t,a->b, a->b\n{ok_rows}"),
            "STEPS.csv, line 1, column 3 (a->b): the pair appears twice (first in column 2)",
        ),
        (
            "t,a->b\n0.5,0\n1,1\n2,2\n3,3\n".to_string(),
            "STEPS.csv, line 2, column 1 (t): the first row must be t = 0",
        ),
        (
            format!("t,a->b,c->d\n{ok_rows}0.004,inf,1\n"),
            "STEPS.csv, line 6, column 2 (a->b): inf is not finite",
        ),
    ];
    for (text, expected) in cases {
        let e = err(&text);
        assert!(e.contains(expected), "expected {expected:?} in {e:?}");
    }
    assert!(
        read_ok("\u{feff}t,a->b\n0,0\n1,1\n2,2\n3,3\n"),
        "a byte-order mark before the header is ignored"
    );
    let e = err("time,a->b\n0,0\n");
    assert!(e.contains("STEPS.csv, line 1") && e.contains("start with `t`"), "{e}");
    let e = err("t,a->b\n0,0\n1,1\n");
    assert!(e.contains("at least 4"), "{e}");
    let e = err("t,a->b\n0,0\n1,\n2,2\n3,3\n");
    assert!(e.contains("line 3, column 2 (a->b): empty cell"), "{e}");
}
