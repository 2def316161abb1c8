//! Totals: inputs read as totals have their trims subtracted (a missing
//! input is held at its trim), outputs written as totals have theirs added.

use convo_signatures::series::{parse_input_totals, parse_inputs};
use convo_signatures::simulate::{simulate, simulate_totals};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::path::Path;

fn channel(name: &str, unit: &str, trim: f64) -> Channel {
    let mut c = Channel::new(name, unit);
    c.trim = trim;
    c
}

fn set() -> SignatureSet {
    SignatureSet {
        name: "trimmed".into(),
        dt: 0.5,
        inputs: vec![channel("collective", "in", 4.0), channel("w_g", "ft/s", 0.0)],
        outputs: vec![channel("w", "ft/s", -1.5), channel("theta", "rad", 0.05)],
        output_order: vec![0, 0],
        signatures: vec![
            Signature { input: 0, output: 0, taps: vec![0.5, 0.25] },
            Signature { input: 1, output: 0, taps: vec![-0.1] },
            Signature { input: 0, output: 1, taps: vec![0.0, 0.01] },
        ],
        provenance: Provenance::default(),
        tail: None,
    }
}

#[test]
fn totals_in_and_out() {
    let s = set();
    let text = b"t,collective\n0,4\n0.5,5\n1.0,6\n";
    let (inputs, notes) = parse_input_totals(Path::new("IN.csv"), text, &s.inputs, s.dt).unwrap();
    // Perturbations: collective 0, 1, 2; w_g (no column) at its trim: perturbation 0.
    assert_eq!(inputs.values, [0.0, 0.0, 1.0, 0.0, 2.0, 0.0]);
    assert!(
        notes.len() == 1 && notes[0].contains("w_g") && notes[0].contains("held at its trim 0"),
        "{notes:?}"
    );
    let (plain, _) = parse_inputs(Path::new("IN.csv"), text, &s.inputs, s.dt).unwrap();
    assert_eq!(
        plain.values,
        [4.0, 0.0, 5.0, 0.0, 6.0, 0.0],
        "without totals the values are taken as they are"
    );

    let out = simulate_totals(&s, &inputs).unwrap();
    // Eq. 3 by hand: w_N = 0.5·F_N + 0.25·F_{N−1}; theta_N = 0.01·F_{N−1}; plus the trims.
    let f = [0.0, 1.0, 2.0];
    for n in 0..3 {
        let prev = if n > 0 { f[n - 1] } else { 0.0 };
        let w = 0.5 * f[n] + 0.25 * prev - 1.5;
        let theta = 0.01 * prev + 0.05;
        assert!(
            (out.row(n)[0] - w).abs() < 1e-15 && (out.row(n)[1] - theta).abs() < 1e-15,
            "{:?}",
            out.row(n)
        );
    }
    let perturbation = simulate(&s, &inputs).unwrap();
    assert_eq!(out.row(2)[0] - perturbation.row(2)[0], -1.5);
}
