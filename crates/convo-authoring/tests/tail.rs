//! Edits of a pair with a modal tail (issue 11): scale keeps the recursion
//! exact; every other edit materializes the tail into FIR taps, saying so;
//! a tail that never settles is refused. References in closed form.

use convo_authoring::edit;
use convo_authoring::sampled::{edit_horizon, pair_step, replace_pair, scale_pair, SampleError};
use convo_signatures::tail::{ModalTail, TailRow};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

/// `H((k+1)·dt) = h0 + g·(1 − α^k)/(1 − α)`: a head tap `h0` and the tail `g·α^(k−1)`.
fn first_order(k: usize) -> f64 {
    0.5 + 0.1 * (1.0 - 0.95f64.powi(k as i32)) / 0.05
}

fn set(alpha: f64) -> SignatureSet {
    SignatureSet {
        name: "lag".into(),
        dt: 0.1,
        inputs: vec![Channel::new("u", "in")],
        outputs: vec![Channel::new("y", "deg")],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![0.5] }],
        provenance: Provenance { tolerance: Some(1e-9), ..Provenance::default() },
        tail: Some(ModalTail {
            n_states: 1,
            a: vec![alpha],
            b: vec![0.5],
            rows: vec![TailRow { input: 0, output: 0, c: vec![0.2] }],
        }),
    }
}

#[test]
fn scale_is_exact_on_the_head_and_the_tail_row() {
    let s = scale_pair(&set(0.95), "u->y", -2.0, "scale".into()).unwrap();
    assert_eq!(s.signatures[0].taps, vec![-1.0]);
    let t = s.tail.as_ref().unwrap();
    assert_eq!((t.a.clone(), t.b.clone(), t.rows[0].c.clone()), (vec![0.95], vec![0.5], vec![-0.4]));
    let h = s.step_response(&s.signatures[0], 400);
    for (k, v) in h.iter().enumerate() {
        assert!((v + 2.0 * first_order(k)).abs() < 1e-12, "k {k}: {v}");
    }
    assert!(s.provenance.steps.last().unwrap().contains("modal tail's row"));
}

#[test]
fn a_delay_materializes_the_tail_into_taps_and_says_so() {
    let base = set(0.95);
    let n = edit_horizon(&base, "u->y").unwrap();
    // The whole response is read: 0.95^n is far below the tolerance.
    assert!(0.95f64.powi(n as i32) < 1e-12, "{n}");
    let h = pair_step(&base, "u->y", n).unwrap();
    let delayed = edit::delay(&h, base.dt, 0.5).unwrap();
    let out = replace_pair(&base, "u->y", delayed, "delay 0.5 s".into()).unwrap();
    assert!(out.tail.is_none(), "the pair's row is dropped, and with it the only row");
    assert!(
        out.provenance.steps.iter().any(|l| l.contains("materialized into FIR taps")),
        "{:?}",
        out.provenance.steps
    );
    // The new FIR pair is the delayed whole response (final 2.5), to the tolerance.
    let s = &out.signatures[0];
    let got = out.step_response(s, 2000 - s.taps.len().min(2000));
    for (k, v) in got.iter().enumerate().take(2000) {
        let want = if k < 5 { 0.0 } else { first_order(k - 5) };
        assert!((v - want).abs() < 1e-8 * 2.5, "k {k}: {v} vs {want}");
    }
}

#[test]
fn a_tail_that_never_settles_cannot_be_materialized() {
    // A pole at one on an output held at order 0: the response ramps for ever.
    let base = set(1.0);
    let n = edit_horizon(&base, "u->y").unwrap();
    let e = pair_step(&base, "u->y", n).unwrap_err();
    assert!(matches!(e, SampleError::TailNeverSettles { .. }), "{e}");
    assert!(e.to_string().contains("--scale"), "{e}");
    // Scale still works, exactly: H = 1.0 + 0.1·k·2 after × 2.
    let s = scale_pair(&base, "u->y", 2.0, "scale".into()).unwrap();
    let h = s.step_response(&s.signatures[0], 99);
    for (k, v) in h.iter().enumerate() {
        assert!((v - (1.0 + 0.2 * k as f64)).abs() < 1e-12, "k {k}: {v}");
    }
}
