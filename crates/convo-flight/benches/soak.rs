//! The soak benchmark: the 72-pair 1 kHz set of the engine issue (12 inputs ×
//! 6 outputs, 7 s kernels = 7000 taps each) flown in real time, with a
//! `continue` and a `replay` switch to a second configuration, reporting
//! overruns, per-phase timing, input-to-output latency and switch latency.
//!
//! ```text
//! CONVO_SOAK_SECONDS=600 cargo bench -p convo-flight --bench soak     # the 10-minute soak
//! cargo bench -p convo-flight --bench soak -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! The soak's duration is `CONVO_SOAK_SECONDS` (default 5 s). Pinning and
//! priority come from `CONVO_SOAK_CPU` and `CONVO_SOAK_PRIORITY` if set.
//! Afterwards criterion times one program cycle paced as fast as possible.

use std::time::Instant;

use convo_flight::config::{FlightConfig, ScheduledSwitch, SwitchMode};
use convo_flight::io::{InputCounters, InputSource, SampleFlag};
use convo_flight::{fly, Flight, FlyConfig, Pacing};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use criterion::{criterion_group, criterion_main, Criterion};

const DT: f64 = 0.001;
const TAPS: usize = 7000;

/// Decaying oscillations, different per pair and configuration.
fn set(name: &str, variant: f64) -> SignatureSet {
    let roles = ["u", "v", "w", "p", "q", "r"];
    let mut signatures = Vec::new();
    for output in 0..6 {
        for input in 0..12 {
            let (tau, f) = (0.5 + 0.2 * (input + output) as f64 * variant, 0.3 + 0.1 * output as f64);
            let taps = (0..TAPS)
                .map(|k| {
                    let t = k as f64 * DT;
                    1e-3 * (-t / tau).exp() * (2.0 * std::f64::consts::PI * f * t).cos()
                })
                .collect();
            signatures.push(Signature { input, output, taps });
        }
    }
    SignatureSet {
        name: name.into(),
        dt: DT,
        inputs: (0..12).map(|j| Channel::new(format!("in{j}"), "1")).collect(),
        outputs: roles
            .iter()
            .map(|r| Channel {
                role: Some(r.to_string()),
                ..Channel::new(*r, if "uvw".contains(r) { "ft/s" } else { "rad/s" })
            })
            .collect(),
        output_order: vec![0; 6],
        signatures,
        provenance: Provenance::default(),
        tail: None,
    }
}

/// Twelve smooth channels, no allocation.
struct Stick(u64);

impl InputSource for Stick {
    fn sample(&mut self, _now: Instant, out: &mut [f64], flags: &mut [SampleFlag]) {
        let t = self.0 as f64 * DT;
        for (j, (o, f)) in out.iter_mut().zip(flags.iter_mut()).enumerate() {
            *o = (t * (0.2 + 0.05 * j as f64)).sin();
            *f = SampleFlag::FRESH;
        }
        self.0 += 1;
    }
    fn counters(&self) -> InputCounters {
        InputCounters::default()
    }
}

fn library() -> Vec<(String, SignatureSet)> {
    vec![("baseline".into(), set("baseline", 1.0)), ("variant".into(), set("variant", 1.7))]
}

fn soak() {
    let seconds: f64 = std::env::var("CONVO_SOAK_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(5.0);
    let mut flight = FlightConfig::default();
    flight.timing.cpu = std::env::var("CONVO_SOAK_CPU").ok().and_then(|s| s.parse().ok());
    flight.timing.priority = std::env::var("CONVO_SOAK_PRIORITY").ok().and_then(|s| s.parse().ok());
    flight.switching.schedule = vec![
        ScheduledSwitch { at_s: seconds / 3.0, config: "variant".into(), mode: SwitchMode::Continue },
        ScheduledSwitch { at_s: 2.0 * seconds / 3.0, config: "baseline".into(), mode: SwitchMode::Replay },
    ];
    let dir = std::env::temp_dir().join(format!("convo-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cfg = FlyConfig::new(library(), Box::new(Stick(0)));
    cfg.flight = flight;
    cfg.duration_s = Some(seconds);
    cfg.record = Some(dir.join("soak.csv"));
    cfg.handle_signals = true;
    let summary = fly(cfg).expect("the soak flies");
    println!("soak: 72 pairs × {TAPS} taps at {:.0} Hz in real time for {seconds} s", 1.0 / DT);
    print!("{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn cycle(c: &mut Criterion) {
    soak();
    let mut cfg = FlyConfig::new(library(), Box::new(Stick(0)));
    cfg.pacing = Pacing::AsFastAsPossible;
    let (mut flight, _rest) = Flight::new(cfg).unwrap();
    c.bench_function("cycle 72 pairs x 7000 taps (as fast as possible)", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                flight.run_cycle();
            }
            start.elapsed()
        })
    });
}

criterion_group!(benches, cycle);
criterion_main!(benches);
