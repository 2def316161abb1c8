//! One line for what conditioning cut: the summary `convo build` and
//! `convo import` print instead of one warning per pair (each warning stays in
//! the set's provenance, and `--verbose` prints them all).
//!
//! A pair is *cut* when its kernel could not be made long enough to settle to
//! the tolerance (`PairReport::met_tolerance` false: the length cap or the end
//! of the samples came first; see [`crate::condition`]). The size of a cut is
//! the largest movement of the dropped tail within the horizon relative to
//! the pair's peak, `deviation / peak`. A pair with a modal tail row
//! ([`crate::tail`]) is never cut: its head ends where its tail's exact
//! recursion carries on.

use crate::condition::PairReport;
use crate::SignatureSet;

/// The summary of `reports` (one per signature of `set`, as conditioning
/// returns them) and of `warnings` warnings in all, or `None` when nothing
/// was cut and nothing warned.
pub fn summary(set: &SignatureSet, reports: &[PairReport], warnings: usize, tol: f64) -> Option<String> {
    // A pair whose slow modes are held by the set's modal tail is not cut: its tail goes on exactly.
    let cut: Vec<&PairReport> = reports
        .iter()
        .filter(|r| !r.met_tolerance && crate::tail::row(set, r.input, r.output).is_none())
        .collect();
    if cut.is_empty() && warnings == 0 {
        return None;
    }
    let relative = |r: &PairReport| if r.peak > 0.0 { r.deviation / r.peak } else { 0.0 };
    let mut line = if cut.is_empty() {
        format!("{warnings} warning(s)")
    } else {
        let worst =
            cut.iter().copied().max_by(|a, b| relative(a).total_cmp(&relative(b))).expect("non-empty");
        let pair = format!("{}->{}", set.inputs[worst.input].name, set.outputs[worst.output].name);
        let mut s = format!(
            "{} of {} pairs cut before they settle to --tol {tol:e} (the largest cut, {pair}, moves its \
             response by {:.1e} of its peak within the horizon)",
            cut.len(),
            reports.len(),
            relative(worst)
        );
        if warnings > cut.len() {
            s.push_str(&format!("; {} other warning(s)", warnings - cut.len()));
        }
        s
    };
    line.push_str(": every line is in the set's provenance (manifest.toml); --verbose prints them");
    Some(line)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Channel, Provenance, Signature};

    fn report(input: usize, output: usize, met: bool, deviation: f64, peak: f64) -> PairReport {
        PairReport {
            input,
            output,
            order: 0,
            taps: 10,
            samples: 10,
            peak,
            band: 0.0,
            deviation,
            output_error: 0.0,
            final_shift: 0.0,
            shortest: 10,
            settled: met,
            met_tolerance: met,
            tapered: false,
            beyond_horizon: None,
        }
    }

    #[test]
    fn the_summary_counts_the_cuts_and_names_the_largest() {
        let set = SignatureSet {
            name: "s".into(),
            dt: 0.1,
            inputs: vec![Channel::new("a", "1"), Channel::new("b", "1")],
            outputs: vec![Channel::new("y", "1")],
            output_order: vec![0],
            signatures: vec![Signature { input: 0, output: 0, taps: vec![1.0] }],
            provenance: Provenance::default(),
            tail: None,
        };
        assert_eq!(summary(&set, &[report(0, 0, true, 0.0, 1.0)], 0, 1e-9), None);
        let reports =
            [report(0, 0, false, 0.01, 1.0), report(1, 0, false, 0.3, 2.0), report(0, 0, true, 0.0, 1.0)];
        let line = summary(&set, &reports, 3, 1e-9).unwrap();
        assert!(line.starts_with("2 of 3 pairs cut before they settle to --tol 1e-9"), "{line}");
        assert!(line.contains("b->y, moves its response by 1.5e-1 of its peak"), "{line}");
        assert!(line.contains("; 1 other warning(s)") && line.contains("--verbose"), "{line}");
    }
}
