//! `convo fit-tail` through the binary, as a user types it (issue 11): a
//! slow FIR signature (a lag and a damped oscillation, written analytically)
//! given a fitted tail; the written set simulated against the FIR one within
//! the reported error; bad options and an output that is the input refused.

use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};
use std::path::Path;
use std::process::Command;

fn convo(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

/// The kernel: feedthrough 0.2, a lag 0.98 and a damped oscillation 0.93·e^{±0.2i}.
fn w(k: usize) -> f64 {
    if k == 0 {
        return 0.2;
    }
    let k = k as f64;
    0.05 * 0.98f64.powf(k) + 0.1 * 0.93f64.powf(k) * (0.2 * k).sin()
}

fn fir() -> SignatureSet {
    SignatureSet {
        name: "drawn".into(),
        dt: 0.1,
        inputs: vec![Channel::new("u", "in")],
        outputs: vec![Channel::new("y", "deg")],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: (0..900).map(w).collect() }],
        provenance: Provenance { source: "test".into(), tolerance: Some(1e-9), ..Provenance::default() },
        tail: None,
    }
}

fn column(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect()
}

#[test]
fn fit_tail_writes_a_tailed_set_that_simulates_within_its_reported_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    io::save(&fir(), d.join("f.set")).unwrap();

    let (ok, text) = convo(d, &["fit-tail", "f.set", "--tol", "1e-6", "--beyond", "data", "-o", "t.set"]);
    assert!(ok, "{text}");
    assert!(text.contains("u->y: head") && text.contains("fitted tail: 3 state(s)"), "{text}");
    assert!(text.contains("checked over 600 s against the FIR kernels"), "{text}");
    let t = io::load(d.join("t.set")).unwrap();
    assert!(t.tail.is_some() && t.signatures[0].taps.len() < 900);
    let l1: f64 = {
        let line = t.provenance.steps.iter().find(|l| l.starts_with("tail fit u->y: head")).unwrap();
        line.rsplit("Σ|e| ").next().unwrap().parse().unwrap()
    };
    let (ok, text) = convo(d, &["inspect", "t.set"]);
    assert!(ok && text.contains("u->y*") && text.contains("3 states, 1 rows"), "{text}");

    // A random input (|F| ≤ 1) through both sets: within Σ|e|·max|F|.
    let mut csv = String::from("t,u\n");
    let mut seed = 11u64;
    for n in 0..1500 {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let f = (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
        csv.push_str(&format!("{:?},{f:?}\n", n as f64 * 0.1));
    }
    std::fs::write(d.join("in.csv"), csv).unwrap();
    for set in ["f.set", "t.set"] {
        let out = format!("{set}.csv");
        let (ok, text) =
            convo(d, &["simulate", "--set", set, "--input", "in.csv", "--output", &out, "--engine"]);
        assert!(ok, "{text}");
    }
    let (a, b) = (column(&d.join("f.set.csv")), column(&d.join("t.set.csv")));
    assert_eq!(a.len(), 1500);
    let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst <= l1 + 1e-12, "{worst:e} against Σ|e| {l1:e}");

    // Refused: the output is the input; a tolerance of zero; no --beyond; order 0.
    let (ok, text) = convo(d, &["fit-tail", "f.set", "--tol", "1e-6", "--beyond", "model", "-o", "f.set"]);
    assert!(!ok && text.contains("f.set"), "{text}");
    let (ok, text) = convo(d, &["fit-tail", "f.set", "--tol", "0", "--beyond", "model", "-o", "z.set"]);
    assert!(!ok && text.contains("--tol 0: the tolerance must be a positive"), "{text}");
    let (ok, text) = convo(d, &["fit-tail", "f.set", "--tol", "1e-6", "-o", "z.set"]);
    assert!(!ok && text.contains("--beyond"), "{text}");
    let (ok, text) = convo(
        d,
        &["fit-tail", "f.set", "--tol", "1e-6", "--beyond", "model", "--max-order", "0", "-o", "z.set"],
    );
    assert!(!ok && text.contains("--max-order 0"), "{text}");
    let (ok, text) = convo(
        d,
        &["fit-tail", "f.set", "--tol", "1e-6", "--beyond", "model", "--horizon", "60", "-o", "z.set"],
    );
    assert!(!ok && text.contains("--horizon applies to --beyond data"), "{text}");
    let (ok, text) = convo(
        d,
        &["fit-tail", "t.set", "--tol", "1e-6", "--beyond", "model", "--pairs", "u->y", "-o", "z.set"],
    );
    assert!(!ok && text.contains("--pairs u->y: the pair already has a modal tail row"), "{text}");
    assert!(!d.join("z.set").exists());
}
