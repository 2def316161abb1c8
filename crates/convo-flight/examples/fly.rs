//! `convo fly` in miniature: the words parsed into [`FlyArgs`], then
//! [`convo_flight::prepare`] and [`convo_flight::fly`].
//!
//! ```text
//! cargo run -p convo-flight --release --example fly -- --demo --input stick.csv --headless --as-fast-as-possible --record run.csv
//! cargo run -p convo-flight --release --example fly -- --set my.set --input udp://127.0.0.1:5600 \
//!     --output fgfs://127.0.0.1:5550 --flight-config crates/convo-flight/fly.example.toml --duration 60
//! cargo run -p convo-flight --release --example fly -- --library hover.lib --config baseline --input joystick
//! ```
//!
//! `--demo` flies a built-in two-configuration hover library (lateral stick
//! and pedals → p, phi, v, r with first-order responses; `baseline` and
//! `sluggish`) instead of `--set` / `--library`.

use std::path::PathBuf;

use convo_flight::{fly, prepare, prepare_with, FlyArgs};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

/// First-order step response `k(1 − e^{−t/τ})` as kernel increments on `dt`.
fn first_order(k: f64, tau: f64, dt: f64) -> Vec<f64> {
    let n = (8.0 * tau / dt).ceil() as usize;
    let h = |t: f64| k * (1.0 - (-t / tau).exp());
    (0..n).map(|i| h((i + 1) as f64 * dt) - h(i as f64 * dt)).collect()
}

fn demo_set(name: &str, tau: f64) -> SignatureSet {
    let dt = 0.01;
    let role = |n: &str, unit: &str| Channel { role: Some(n.into()), ..Channel::new(n, unit) };
    let sig = |input, output, k: f64, t: f64| Signature { input, output, taps: first_order(k, t, dt) };
    SignatureSet {
        name: name.into(),
        dt,
        inputs: vec![Channel::new("lat_stick", "in"), Channel::new("pedal", "in")],
        outputs: vec![role("p", "rad/s"), role("phi", "rad"), role("v", "ft/s"), role("r", "rad/s")],
        output_order: vec![0; 4],
        signatures: vec![
            sig(0, 0, 0.2, 0.3 * tau),
            sig(0, 1, 0.15, tau),
            sig(0, 2, 6.0, 3.0 * tau),
            sig(1, 3, 0.1, 0.5 * tau),
        ],
        provenance: Provenance { source: "the fly example's demo".into(), ..Default::default() },
        tail: None,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut a = FlyArgs::default();
    let mut demo = false;
    let mut words = std::env::args().skip(1);
    while let Some(w) = words.next() {
        let mut value = || words.next().ok_or(format!("{w} needs a value"));
        match w.as_str() {
            "--set" => a.set = Some(PathBuf::from(value()?)),
            "--library" => a.library = Some(PathBuf::from(value()?)),
            "--config" => a.config = Some(value()?),
            "--input" => a.input = Some(value()?),
            "--output" => a.outputs.push(value()?),
            "--flight-config" => a.flight_config = Some(PathBuf::from(value()?)),
            "--record" => a.record = Some(PathBuf::from(value()?)),
            "--duration" => a.duration_s = Some(value()?.parse()?),
            "--seed" => a.seed = Some(value()?.parse()?),
            "--headless" => a.headless = true,
            "--as-fast-as-possible" => a.as_fast_as_possible = true,
            "--demo" => demo = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let cfg = if demo {
        let library = vec![
            ("baseline".into(), demo_set("baseline", 1.0)),
            ("sluggish".into(), demo_set("sluggish", 2.5)),
        ];
        prepare_with(library, &a)?
    } else {
        prepare(&a)?
    };
    let summary = fly(cfg)?;
    for note in &summary.notes {
        eprintln!("{note}");
    }
    print!("{summary}");
    Ok(())
}
