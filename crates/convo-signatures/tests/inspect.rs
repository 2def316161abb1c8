//! `convo inspect` data and table.

use convo_signatures::inspect::inspect;
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

#[test]
fn inspection_counts_and_step_response_values() {
    // v: a kernel whose step response peaks at 1.5 then settles at 1.0; psi: a ramp (order 1).
    let set = SignatureSet {
        name: "hover".into(),
        dt: 0.04,
        inputs: vec![Channel::new("lat", "in")],
        outputs: vec![Channel::new("v", "ft/s"), Channel::new("psi", "rad")],
        output_order: vec![0, 1],
        signatures: vec![
            Signature { input: 0, output: 0, taps: vec![0.5, 1.0, -0.25, -0.25] },
            Signature { input: 0, output: 1, taps: vec![0.01, 0.01, 0.0] },
        ],
        provenance: Provenance::default(),
        tail: None,
    };
    let ins = inspect(&set);
    let v = &ins.pairs[0];
    assert_eq!(
        (v.pair.as_str(), v.units.as_str(), v.taps, v.order, v.bytes, v.macs_per_cycle),
        ("lat->v", "ft/s per in", 4, 0, 32, 4)
    );
    assert!((v.seconds - 0.16).abs() < 1e-15);
    assert_eq!((v.peak, v.final_value), (1.5, 1.0));
    assert_eq!(v.response, "H");
    // psi: w = 0.01, 0.02, 0.02 (H = 0.01, 0.03, 0.05 rad per in, growing): the
    // column shows the rate dH/dt = w/dt = 0.25, 0.5, 0.5 rad/s per in.
    let psi = &ins.pairs[1];
    assert_eq!((psi.order, psi.response, psi.units.as_str()), (1, "dH/dt", "rad/s per in"));
    assert!((psi.final_value - 0.5).abs() < 1e-14 && (psi.peak - 0.5).abs() < 1e-14);
    assert_eq!(
        (ins.total_taps, ins.total_bytes, ins.total_macs_per_cycle, ins.integrator_adds_per_cycle),
        (7, 56, 7, 1)
    );
    assert!((ins.macs_per_second - 175.0).abs() < 1e-9);
    let table = ins.render();
    assert!(table.starts_with("set hover: 1 inputs, 2 outputs, 2 pairs, dt = 0.04 s (25 Hz)"), "{table}");
    let lines: Vec<&str> = table.lines().collect();
    assert!(
        lines[4].starts_with("lat->psi") && lines[4].contains(" dH/dt ") && lines[4].contains("rad/s per in"),
        "{table}"
    );
    assert!(lines[1].starts_with("pair") && lines[1].contains("MAC/cycle"));
    assert!(lines[3].starts_with("lat->v") && lines[3].ends_with(" 32          4"), "{table}");
    assert!(lines[6].starts_with("total") && lines[6].contains(" 56 "), "{table}");
}
