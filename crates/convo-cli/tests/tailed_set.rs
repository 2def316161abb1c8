//! A set with a modal tail (format version 2) through the binary, as a user
//! types the commands (issue 11): inspect shows the tail, batch simulate is
//! the closed-form step response (by block FFT and through the engine), `shape edit
//! --scale` and `convert` keep the tail exact.

use convo_signatures::tail::{ModalTail, TailRow};
use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};
use std::path::Path;
use std::process::Command;

fn convo(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

/// `H((k+1)·dt) = 0.5 + 0.1·(1 − 0.95^k)/0.05`: head 0.5, tail `0.2·0.95^(k−1)·0.5`.
fn step(k: usize) -> f64 {
    0.5 + 0.1 * (1.0 - 0.95f64.powi(k as i32)) / 0.05
}

fn lag() -> SignatureSet {
    SignatureSet {
        name: "lag".into(),
        dt: 0.1,
        inputs: vec![Channel::new("u", "in")],
        outputs: vec![Channel::new("y", "deg")],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![0.5] }],
        provenance: Provenance { source: "test".into(), tolerance: Some(1e-9), ..Provenance::default() },
        tail: Some(ModalTail {
            n_states: 1,
            a: vec![0.95],
            b: vec![0.5],
            rows: vec![TailRow { input: 0, output: 0, c: vec![0.2] }],
        }),
    }
}

#[test]
fn a_tailed_set_through_the_commands() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    io::save(&lag(), d.join("t.set")).unwrap();

    let (ok, table) = convo(d, &["inspect", "t.set"]);
    assert!(ok, "{table}");
    assert!(table.lines().next().unwrap().ends_with("format version 2"), "{table}");
    assert!(
        table.contains("u->y*") && table.contains("1 states, 1 rows; eigenvalue moduli 0.950000000"),
        "{table}"
    );
    // final: 0.5 + 0.1/0.05 = 2.5, the settled value of head and tail.
    assert!(
        table.lines().any(|l| l.starts_with("u->y*") && l.split_whitespace().nth(6) == Some("2.5")),
        "{table}"
    );

    // A unit step from row 0, 300 rows.
    let mut csv = String::from("t,u\n");
    for n in 0..300 {
        csv.push_str(&format!("{:?},1.0\n", n as f64 * 0.1));
    }
    std::fs::write(d.join("in.csv"), csv).unwrap();
    let (ok, text) = convo(d, &["simulate", "--set", "t.set", "--input", "in.csv", "--output", "out.csv"]);
    assert!(ok, "{text}");
    let out = std::fs::read_to_string(d.join("out.csv")).unwrap();
    for (k, line) in out.lines().skip(1).enumerate() {
        let y: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!((y - step(k)).abs() < 1e-12, "row {k}: {y} vs {}", step(k));
    }
    let (ok, text) =
        convo(d, &["simulate", "--set", "t.set", "--input", "in.csv", "--output", "eng.csv", "--engine"]);
    assert!(ok, "{text}");
    let eng = std::fs::read_to_string(d.join("eng.csv")).unwrap();
    for (k, line) in eng.lines().skip(1).enumerate() {
        let y: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!((y - step(k)).abs() < 1e-12, "engine, row {k}: {y} vs {}", step(k));
    }

    let (ok, text) = convo(d, &["shape", "edit", "t.set", "--pair", "u->y", "--scale", "2", "-o", "s.set"]);
    assert!(ok, "{text}");
    let s = io::load(d.join("s.set")).unwrap();
    assert_eq!((s.signatures[0].taps.clone(), s.tail.unwrap().rows[0].c.clone()), (vec![1.0], vec![0.4]));

    let (ok, text) =
        convo(d, &["convert", "t.set", "--input", "u", "--factor", "2", "--unit", "half-in", "-o", "c.set"]);
    assert!(ok, "{text}");
    let c = io::load(d.join("c.set")).unwrap();
    assert_eq!((c.signatures[0].taps.clone(), c.tail.unwrap().b.clone()), (vec![0.25], vec![0.25]));
}
