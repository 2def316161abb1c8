//! Transfer functions: a TF and its state-space realisation give the same
//! set; pure delays are exact on the grid, whole cycles or not.

#![allow(clippy::needless_range_loop)] // matrix code reads best with indices

mod common;
use common::*;
use convo_models::{build_model, build_set, parse_model, BuildOptions, Format, Model, TailChoice};

fn opts(dt: f64) -> BuildOptions {
    BuildOptions { dt: Some(dt), tol: 1e-12, ..BuildOptions::default() }
}

/// The transfer function of pair (i, j) of `plant`, by Faddeev–LeVerrier:
/// `N(s) = Σ_k (c_i M_k b_j) s^{n−k} + D_ij · det(sI − A)`, `den = det(sI − A)`.
fn pair_tf(plant: &Plant, i: usize, j: usize) -> (Vec<f64>, Vec<f64>) {
    let (den, ms) = faddeev_leverrier(&plant.a);
    let n = plant.n();
    let mut num = vec![plant.d[i][j]];
    for k in 0..n {
        let mb: Vec<f64> = (0..n).map(|r| (0..n).map(|c| ms[k][r][c] * plant.b[c][j]).sum()).collect();
        let cmb: f64 = (0..n).map(|r| plant.c[i][r] * mb[r]).sum();
        num.push(cmb + plant.d[i][j] * den[k + 1]);
    }
    (num, den)
}

/// A TOML transfer-function file for every pair of `plant`, with `delays[i][j]`.
fn tf_file(plant: &Plant, delays: &[Vec<f64>]) -> String {
    let mut text = String::from("name = \"tf\"\ninputs = [\"u0\", \"u1\"]\noutputs = [\"y0\", \"y1\"]\n");
    for i in 0..plant.p() {
        for j in 0..plant.m() {
            let (num, den) = pair_tf(plant, i, j);
            text += &format!(
                "\n[[transfer_functions]]\ninput = \"u{j}\"\noutput = \"y{i}\"\nnum = {num:?}\nden = {den:?}\ndelay = {:?}\n",
                delays[i][j]
            );
        }
    }
    text
}

#[test]
fn a_transfer_function_and_its_state_space_realisation_give_the_same_set() {
    for seed in [31u64, 32, 33] {
        let mut rng = Rng::new(seed);
        let n = 3 + rng.below(3);
        let plant =
            Plant { a: stable_a(&mut rng, n), b: rng.matrix(n, 2), c: rng.matrix(2, n), d: rng.matrix(2, 2) };
        let dt = 0.05;
        let from_ss = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts(dt)).unwrap().set;
        let model =
            parse_model(&tf_file(&plant, &[vec![0.0; 2], vec![0.0; 2]]), Format::Toml, "tf.toml").unwrap();
        assert!(matches!(model, Model::TransferFunctions(_)));
        let from_tf = build_model(&model, &opts(dt)).unwrap().set;
        assert_eq!(from_ss.output_order, from_tf.output_order);
        assert_eq!(from_ss.signatures.len(), 4);
        assert_eq!(from_tf.signatures.len(), 4);
        for s in &from_ss.signatures {
            let t = from_tf.signatures.iter().find(|t| t.input == s.input && t.output == s.output).unwrap();
            let len = s.taps.len().max(t.taps.len()) + 50;
            let (hs, ht) =
                (from_ss.step_response(s, len - s.taps.len()), from_tf.step_response(t, len - t.taps.len()));
            let peak = hs.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            let err = hs.iter().zip(&ht).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(
                err <= 1e-9 * peak,
                "seed {seed} pair {}: {err:.3e} of peak {peak:.3e}",
                from_ss.pair_name(s)
            );
        }
    }
}

/// `step[k] = H((k+1)·dt − τ)`, against the reference `H(t) = C Γ(t) + D`
/// (Taylor-series ZOH over the off-grid time `t`).
#[test]
fn a_delay_is_exact_whether_or_not_it_is_a_whole_number_of_cycles() {
    let mut rng = Rng::new(41);
    let plant =
        Plant { a: stable_a(&mut rng, 3), b: rng.matrix(3, 2), c: rng.matrix(2, 3), d: rng.matrix(2, 2) };
    let dt = 0.02;
    let delays = vec![vec![0.037, 0.06], vec![0.0, 0.3333]];
    let model = parse_model(&tf_file(&plant, &delays), Format::Toml, "tf.toml").unwrap();
    let set = build_model(&model, &opts(dt)).unwrap().set;
    let h = |i: usize, j: usize, t: f64| {
        if t <= 0.0 {
            return 0.0;
        }
        let (_, gamma) = plant.zoh(t);
        (0..plant.n()).map(|s| plant.c[i][s] * gamma[s][j]).sum::<f64>() + plant.d[i][j]
    };
    for s in &set.signatures {
        let (i, j) = (s.output, s.input);
        let got = set.step_response(s, 0);
        let want: Vec<f64> =
            (0..got.len().min(400)).map(|k| h(i, j, (k + 1) as f64 * dt - delays[i][j])).collect();
        let peak = want.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        for (k, w) in want.iter().enumerate() {
            assert!(
                (got[k] - w).abs() <= 1e-9 * peak,
                "pair {} sample {k}: {} vs {w}",
                set.pair_name(s),
                got[k]
            );
        }
        if delays[i][j] == 0.06 {
            assert_eq!(&got[..3], &[0.0, 0.0, 0.0], "three whole cycles of delay");
            assert!(got[3] != 0.0);
        }
    }
}

fn tf_err(body: &str) -> String {
    let text = format!("name = \"x\"\ninputs = [\"e\"]\noutputs = [\"q\"]\n\n[[transfer_functions]]\n{body}");
    parse_model(&text, Format::Toml, "x.toml").expect_err("must fail").to_string()
}

#[test]
fn bad_transfer_functions_are_named() {
    let msg = tf_err("input = \"e\"\noutput = \"q\"\nnum = [1.0, 0.0, 0.0]\nden = [1.0, 2.0]\n");
    assert!(msg.contains("x.toml") && msg.contains("e->q is improper") && msg.contains("degree 2"), "{msg}");
    let msg = tf_err("input = \"e\"\noutput = \"q\"\nnum = [1.0]\nden = [0.0, 1.0, 2.0]\n");
    assert!(msg.contains("leading denominator coefficient"), "{msg}");
    let msg = tf_err("input = \"elev\"\noutput = \"q\"\nnum = [1.0]\nden = [1.0, 2.0]\n");
    assert!(msg.contains("names input `elev`, which is not among the inputs (e)"), "{msg}");
    let msg = tf_err("input = \"e\"\noutput = \"q\"\nnum = [nan]\nden = [1.0, 2.0]\n");
    assert!(msg.contains("e->q: `num` coefficient 1 is NaN"), "{msg}");
    let msg = tf_err("input = \"e\"\noutput = \"q\"\nnum = [1.0]\nden = [1.0, 2.0]\ndelay = -0.1\n");
    assert!(msg.contains("`delay` is -0.1"), "{msg}");
    let twice = "input = \"e\"\noutput = \"q\"\nnum = [1.0]\nden = [1.0, 2.0]\n";
    let msg = tf_err(&format!("{twice}\n[[transfer_functions]]\n{twice}"));
    assert!(msg.contains("pair e->q is given twice (transfer functions 1 and 2)"), "{msg}");
    let msg = tf_err("input = \"e\"\noutput = \"q\"\nnum = [1.0]\nden = [1.0, 2.0]\ngain = 3\n");
    assert!(msg.contains("unknown field `gain`") && msg.contains("line 10"), "{msg}");
}

/// An integrator in a transfer function (a zero denominator root) builds
/// through the integrated form and matches the ramp exactly.
#[test]
fn an_integrating_transfer_function_builds_exactly() {
    // G(s) = 2 / (s (s + 1)): H(t) = 2 (t − 1 + e^{−t}).
    let text = "name = \"x\"\ninputs = [\"e\"]\noutputs = [\"psi\"]\n\n[[transfer_functions]]\ninput = \"e\"\noutput = \"psi\"\nnum = [2.0]\nden = [1.0, 1.0, 0.0]\n";
    let model = parse_model(text, Format::Toml, "x.toml").unwrap();
    // FIR-only the output is integrated once; with the modal tail it is of order 0
    // and the integrator is the tail's pole at one. Both are the exact ramp.
    let fir = build_model(&model, &BuildOptions { tail: TailChoice::None, ..opts(0.1) }).unwrap();
    assert_eq!(fir.set.output_order, vec![1]);
    let tailed = build_model(&model, &opts(0.1)).unwrap();
    assert_eq!(tailed.set.output_order, vec![0]);
    assert_eq!(tailed.set.tail.as_ref().map(|t| t.rows.len()), Some(1));
    for built in [fir, tailed] {
        let h = built.set.step_response(&built.set.signatures[0], 1000);
        for (k, v) in h.iter().enumerate() {
            let t = (k + 1) as f64 * 0.1;
            let want = 2.0 * (t - 1.0 + (-t).exp());
            assert!((v - want).abs() <= 1e-9 * want.abs().max(1.0), "t = {t}: {v} vs {want}");
        }
    }
}
