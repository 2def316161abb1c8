//! # Metrics of a set's pairs (`convo metrics`)
//!
//! Per pair (and per configuration of a library): the step features of
//! [`crate::features`] measured from the sampled signature (for an output of
//! integration order 0; an integrated output has no final value and gets
//! none), and for an **attitude response** the ADS-33 bandwidth and phase
//! delay of [`crate::bandwidth`]. An output is an attitude when its role is
//! `phi`, `theta` or `psi`, or, without a role, its unit is `rad` or `deg`.
//!
//! The step response is taken over the kernel and `max(N/4, 10)` cycles
//! more (held as the engine holds it), so the final value is the held one.

use crate::bandwidth::{bandwidth, Bandwidth};
use crate::features::{step_features, StepFeatures};
use convo_signatures::{Signature, SignatureSet};

/// The metrics of one pair.
#[derive(Clone, Debug, PartialEq)]
pub struct PairMetrics {
    /// The configuration (or set) name.
    pub config: String,
    /// `INPUT->OUTPUT`.
    pub pair: String,
    /// Output unit per input unit, `ft/s / in`.
    pub unit: String,
    /// Integration order of the output.
    pub order: u8,
    /// Step features (all `None` for an integrated output).
    pub step: StepFeatures,
    /// For attitude responses.
    pub bandwidth: Option<Bandwidth>,
}

/// Whether an output is an attitude (module doc).
pub fn is_attitude(set: &SignatureSet, output: usize) -> bool {
    let c = &set.outputs[output];
    match c.role.as_deref() {
        Some(r) if !r.is_empty() && r != "none" => matches!(r, "phi" | "theta" | "psi"),
        _ => matches!(c.unit.as_str(), "rad" | "deg"),
    }
}

/// The metrics of pair `s` of `set`.
pub fn pair_metrics(config: &str, set: &SignatureSet, s: &Signature) -> PairMetrics {
    let order = set.output_order[s.output];
    // Over the pair's whole span: a modal tail's slow modes included (convo_signatures::tail).
    let span = set.span(s);
    let step = if order == 0 {
        let extra = span - s.taps.len() + (span / 4).max(10);
        step_features(&set.step_response(s, extra), set.dt)
    } else {
        StepFeatures::default()
    };
    PairMetrics {
        config: config.to_string(),
        pair: set.pair_name(s),
        unit: format!("{} / {}", set.outputs[s.output].unit, set.inputs[s.input].unit),
        order,
        step,
        bandwidth: is_attitude(set, s.output)
            .then(|| bandwidth(&convo_signatures::tail::stored_kernel(set, s, span), order, set.dt)),
    }
}

/// The metrics of the pairs `pairs` (names; empty: every pair) of each
/// configuration; an unknown pair is an error naming the configuration's pairs.
pub fn metrics(configs: &[(String, SignatureSet)], pairs: &[String]) -> Result<Vec<PairMetrics>, String> {
    let mut out = Vec::new();
    for (name, set) in configs {
        if pairs.is_empty() {
            out.extend(set.signatures.iter().map(|s| pair_metrics(name, set, s)));
            continue;
        }
        for p in pairs {
            let s = p.split_once("->").and_then(|(i, o)| set.find(i.trim(), o.trim())).ok_or_else(|| {
                format!(
                    "configuration {name} has no pair {p} (pairs are named INPUT->OUTPUT); its pairs: {}",
                    set.signatures.iter().map(|s| set.pair_name(s)).collect::<Vec<_>>().join(", ")
                )
            })?;
            out.push(pair_metrics(name, set, s));
        }
    }
    Ok(out)
}

/// The columns of the table and the CSV, by name (the unit is in the
/// name's suffix: `_s`, `_pct`, `_rad_s`; the others in the pair's unit).
pub fn columns(m: &PairMetrics) -> Vec<(&'static str, Option<f64>)> {
    let f = &m.step;
    let b = m.bandwidth.as_ref();
    vec![
        ("final", f.final_value),
        ("onset_s", f.onset),
        ("wrong_way", f.wrong_way),
        ("wrong_way_s", f.wrong_way_time),
        ("pos_accel_s", f.positive_acceleration),
        ("zero_cross_s", f.zero_crossing),
        ("rise_s", f.rise),
        ("settling_s", f.settling),
        ("overshoot_pct", f.overshoot),
        ("equiv_delay_s", f.equivalent_delay),
        ("bw_phase_rad_s", b.and_then(|b| b.phase_bandwidth)),
        ("bw_gain_rad_s", b.and_then(|b| b.gain_bandwidth)),
        ("bw_rad_s", b.and_then(|b| b.bandwidth)),
        ("w180_rad_s", b.and_then(|b| b.omega_180)),
        ("phase_delay_s", b.and_then(|b| b.phase_delay)),
    ]
}

/// The metrics as CSV: `config,pair,unit,order,` then the columns of
/// [`table_cells`]; an absent value is an empty cell.
pub fn to_csv(rows: &[PairMetrics]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["config", "pair", "unit", "order"];
    if let Some(first) = rows.first() {
        header.extend(columns(first).iter().map(|c| c.0));
    }
    w.write_record(&header)?;
    for m in rows {
        let mut rec = vec![m.config.clone(), m.pair.clone(), m.unit.clone(), m.order.to_string()];
        rec.extend(columns(m).iter().map(|c| c.1.map_or(String::new(), |v| format!("{v}"))));
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8(bytes).expect("UTF-8 from UTF-8 fields"))
}

/// The metrics as table cells under headers (for `convo_report::table`):
/// `config, pair, order` and the columns of [`to_csv`], four decimals, `-`
/// where a value is absent.
pub fn table_cells(rows: &[PairMetrics]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let mut header = vec!["config", "pair", "order"];
    let Some(first) = rows.first() else { return (header, Vec::new()) };
    header.extend(columns(first).iter().map(|c| c.0));
    let body = rows
        .iter()
        .map(|m| {
            let mut r = vec![m.config.clone(), m.pair.clone(), m.order.to_string()];
            r.extend(columns(m).iter().map(|c| c.1.map_or("-".to_string(), |v| format!("{v:.4}"))));
            r
        })
        .collect();
    (header, body)
}
