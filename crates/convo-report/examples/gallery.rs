//! Writes every kind of figure of convo-report for a made-up family of
//! adverse lateral-velocity responses into the folder given (default
//! `target/report-gallery`):
//!
//! ```text
//! cargo run -p convo-report --example gallery -- /tmp/gallery
//! ```
//!
//! The family: `v(t) = K·(1 − e^{−t/τ}) − A·(t/T)·e^{1 − t/T}` per unit lateral
//! stick (ft/s per in), a wrong-way dip of about `A` near `t = T` before the
//! commanded response, and the lateral position `y` (its integral, held with
//! integration order 1).

use convo_report::{
    plot_scores, plot_set, plot_set_with, plot_trial, table, Metric, ScoreChart, SetPlotOptions, Trial,
};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::path::PathBuf;

fn set(name: &str, a: f64, t_a: f64) -> SignatureSet {
    let dt = 0.04;
    let n = 150;
    let (k, tau) = (2.0, 0.8);
    let v = |t: f64| k * (1.0 - (-t / tau).exp()) - a * (t / t_a) * (1.0 - t / t_a).exp();
    // Kernel of v: w[j] = v((j+1)·dt) − v(j·dt).
    let w: Vec<f64> = (0..n).map(|j| v((j + 1) as f64 * dt) - v(j as f64 * dt)).collect();
    // Position y = ∫v: its kernel is the cycle integral of v (trapezoidal here),
    // stored once differenced (integration order 1).
    let wy: Vec<f64> = (0..n).map(|j| 0.5 * dt * (v(j as f64 * dt) + v((j + 1) as f64 * dt))).collect();
    let mut dy = vec![wy[0]];
    dy.extend(wy.windows(2).map(|p| p[1] - p[0]));
    SignatureSet {
        name: name.into(),
        dt,
        inputs: vec![Channel::new("lat_stick", "in")],
        outputs: vec![Channel::new("v", "ft/s"), Channel::new("y", "ft")],
        output_order: vec![0, 1],
        signatures: vec![
            Signature { input: 0, output: 0, taps: w },
            Signature { input: 0, output: 1, taps: dy },
        ],
        provenance: Provenance::default(),
        tail: None,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/report-gallery".into()));
    let family = [
        ("baseline", set("baseline", 0.0, 0.3)),
        ("magnitude 1", set("m1", 0.3, 0.3)),
        ("magnitude 2", set("m2", 0.6, 0.3)),
        ("magnitude 3", set("m3", 0.9, 0.3)),
        ("magnitude 4", set("m4", 1.2, 0.3)),
    ];
    let configs: Vec<(&str, &SignatureSet)> = family.iter().map(|(n, s)| (*n, s)).collect();
    let mut files = plot_set(&configs, &[], &dir)?;

    // Thirteen configurations on one axes (colours cycle, darker after ten).
    let many: Vec<(String, SignatureSet)> = (0..13)
        .map(|i| {
            let name = format!("config {i}");
            let s = set(&name, 0.1 * i as f64, 0.2 + 0.03 * i as f64);
            (name, s)
        })
        .collect();
    let many: Vec<(&str, &SignatureSet)> = many.iter().map(|(n, s)| (n.as_str(), s)).collect();
    let opts = SetPlotOptions {
        stem_prefix: "all-".into(),
        heading: "13 configurations".into(),
        ..Default::default()
    };
    files.extend(plot_set_with(&many, &["lat_stick->v"], &dir, &opts)?);

    // A made-up trial: pad sway and a lagging vehicle.
    let t: Vec<f64> = (0..=2050).map(|i| i as f64 * 0.04).collect();
    let w0 = 2.0 * std::f64::consts::PI / 82.0;
    let pad: Vec<f64> =
        t.iter().map(|&t| 6.0 * (7.0 * w0 * t).sin() + 3.0 * (13.0 * w0 * t + 1.0).sin()).collect();
    let vehicle: Vec<f64> = t
        .iter()
        .map(|&t| 6.0 * (7.0 * w0 * (t - 0.6)).sin() + 2.6 * (13.0 * w0 * (t - 0.6) + 1.0).sin())
        .collect();
    let error: Vec<f64> = vehicle.iter().zip(&pad).map(|(v, p)| v - p).collect();
    let stick: Vec<f64> = error.iter().map(|e| -0.2 * e).collect();
    let trial = Trial {
        title: "Lateral tracking, baseline (made-up data)",
        t: &t,
        pad: &pad,
        vehicle: &vehicle,
        error: &error,
        stick: &stick,
        position_unit: "ft",
        stick_name: "lat_stick",
        stick_unit: "in",
    };
    files.extend(plot_trial(&trial, &dir, "trial")?);

    let names = ["baseline", "onset 1", "onset 2", "magnitude 1", "magnitude 2", "duration 1", "duration 2"];
    let fams = ["baseline", "onset", "onset", "magnitude", "magnitude", "duration", "duration"];
    let rms = [1.9, 2.0, 2.1, 1.8, 2.6, 2.4, 3.1];
    let within = [0.62, 0.60, 0.57, 0.66, 0.48, 0.52, 0.41];
    let metrics = [
        Metric { label: "RMS tracking error [ft]", values: &rms },
        Metric { label: "time within ±2 ft [fraction]", values: &within },
    ];
    let chart = ScoreChart {
        title: "Tracking scores (made-up data)",
        configurations: &names,
        families: &fams,
        metrics: &metrics,
    };
    files.extend(plot_scores(&chart, &dir, "scores")?);

    let rows: Vec<Vec<String>> =
        names.iter().zip(&rms).map(|(n, r)| vec![n.to_string(), format!("{r:.2}")]).collect();
    print!("{}", table(&["configuration", "RMS error [ft]"], &rows));
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}
