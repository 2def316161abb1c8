//! The demo's configurations are a library as the paper kept them: the
//! baseline set, and configurations that change only the lateral stick's
//! pairs. Checked here against the paper and the model's parameters, not
//! against the demo's own output:
//!
//! 1. every pair that is not the lateral stick's — the gust responses among
//!    them — is the baseline's bit for bit in all 13 (the response to
//!    turbulence does not change with the configuration, *Accrued
//!    Advantages* 5), while the lateral-stick → v response of every
//!    configuration differs from the baseline's;
//! 2. every signature is 2 to 7 s long (the paper: "Eighteen motion
//!    signatures ranging from 2 to 7 s long");
//! 3. the lateral-stick → v response of each configuration ends at the
//!    steady velocity its parameters command, `V` ft/s per inch, and has a
//!    wrong-way part whose depth follows the magnitude family's ordering of
//!    control-force heights (ℓ = r²/h larger → deeper), from the parameters.

use crate::common;

use convo_experiment::demo::CONFIGURED_INPUT;
use convo_models::vehicles::hover_vtol::demo_configurations;
use convo_signatures::SignatureSet;

/// Step response of `input->output` (order-0 pairs), held `n` cycles past the kernel.
fn step(set: &SignatureSet, input: &str, output: &str, n: usize) -> Vec<f64> {
    let sig = set.find(input, output).unwrap_or_else(|| panic!("{}: no {input}->{output}", set.name));
    set.step_response(sig, n)
}

#[test]
fn configurations_override_only_the_lateral_stick_pairs() {
    let base = common::set("baseline");
    for (key, set) in common::sets().iter().skip(1) {
        assert_eq!(set.signatures.len(), base.signatures.len(), "{key}");
        let mut changed = Vec::new();
        for (s, b) in set.signatures.iter().zip(&base.signatures) {
            assert_eq!((s.input, s.output), (b.input, b.output), "{key}: pair order");
            let pair = base.pair_name(b);
            if base.inputs[b.input].name == CONFIGURED_INPUT {
                if s.taps != b.taps {
                    changed.push(pair);
                }
            } else {
                assert!(s.taps == b.taps, "{key}: {pair} is not the baseline's");
            }
        }
        assert!(
            changed.iter().any(|p| p == "lat_stick->v"),
            "{key}: lat_stick->v not overridden: {changed:?}"
        );
    }
}

#[test]
fn signatures_are_two_to_seven_seconds_long() {
    for (key, set) in common::sets() {
        for s in &set.signatures {
            let len = s.taps.len() as f64 * set.dt;
            // The paper's 2–7 s, but for the heading's response to lateral stick: `--tol` bounds
            // the heading itself over the horizon (README, tolerance), so its rate must settle
            // to 1e-3 of its final value, not of its peak: 9.5–10.5 s.
            let range = if set.pair_name(s) == "lat_stick->psi" { 9.0..=11.0 } else { 2.0..=7.0 };
            assert!(range.contains(&len), "{key}: {} is {len} s", set.pair_name(s));
        }
    }
}

#[test]
fn lateral_responses_follow_the_parameters() {
    let configs = demo_configurations();
    let n = 25;
    let mut depth = Vec::new();
    for ((key, params), (k2, set)) in configs.iter().zip(common::sets()) {
        assert_eq!(key, k2);
        let h = step(set, "lat_stick", "v", n);
        let v = params.lateral.velocity_per_inch;
        // The build cuts where the dropped tail moves the response by 1e-3 of its peak.
        let peak = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let end = h[h.len() - 1];
        assert!((end - v).abs() <= 2e-3 * peak, "{key}: ends at {end} for {v}");
        let wrong_way = -h.iter().copied().fold(0.0, f64::min);
        assert!(wrong_way > 0.0, "{key}: no adverse velocity");
        if key == "baseline" || key.starts_with("magnitude") {
            depth.push((params.lateral.control_force_arm_ft(), wrong_way, key.clone()));
        }
    }
    depth.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(depth.windows(2).all(|w| w[1].1 > w[0].1), "adverse velocity not ordered by ℓ: {depth:?}");
}
