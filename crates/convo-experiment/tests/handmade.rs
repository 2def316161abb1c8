//! On a small hand-made hover-like set (lateral velocity a first-order lag of
//! the stick, `v/δ = K_v σ/(s + σ)`, and of the lateral gust):
//!
//! * a trial (the one trial loop: the flight loop with the task in it)
//!   equals an independent recursion written here: the exact sampled lag
//!   `v_{k+1} = a v_k + K_v (1 − a) δ_k`, trapezoid position, a pure-gain
//!   pilot `δ_k = −K_p (y_k − y_pad,k)`; its recording's task columns are
//!   that recursion's pad and error, and it ends at its length;
//! * the real-time path of the task — pilot, score accumulator, the task's
//!   cycle — allocates nothing (a counting global allocator, this binary's own).

use convo_environment::{DrydenForm, DrydenParams, DrydenTurbulence, PadMotion, TurbulenceAxes};
use convo_experiment::pilot::Remnant;
use convo_experiment::{
    run_flight, CrossoverPilot, PilotParams, ScoreAccumulator, SetBinding, TaskCycle, TrialOptions,
    TrialParts,
};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! { static COUNTING: Cell<bool> = const { Cell::new(false) }; }

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const DT: f64 = 0.04;
const KV: f64 = 3.0;
const SIGMA: f64 = 1.5;

/// Inputs lat_stick, v_g; output v (role v). Kernels of H(t) = K(1 − e^{−σt}).
fn lag_set() -> SignatureSet {
    let kernel = |k: f64| -> Vec<f64> {
        let h = |t: f64| k * (1.0 - (-SIGMA * t).exp());
        (0..400).map(|n| h((n + 1) as f64 * DT) - h(n as f64 * DT)).collect()
    };
    let role = |c: Channel, r: &str| Channel { role: Some(r.into()), ..c };
    SignatureSet {
        name: "lag".into(),
        dt: DT,
        inputs: vec![
            role(Channel::new("lat_stick", "in"), "control"),
            role(Channel::new("v_g", "ft/s"), "v_g"),
        ],
        outputs: vec![role(Channel::new("v", "ft/s"), "v")],
        output_order: vec![0],
        signatures: vec![
            Signature { input: 0, output: 0, taps: kernel(KV) },
            Signature { input: 1, output: 0, taps: kernel(0.1) },
        ],
        provenance: Provenance::default(),
        tail: None,
    }
}

fn gain_pilot(kp: f64) -> PilotParams {
    PilotParams {
        gain_in_per_ft: kp,
        lead_s: 0.2,
        lag_s: 0.2,
        delay_s: 0.0,
        stick_limit_in: f64::INFINITY,
        remnant: None,
        pursuit_in_per_fps: 0.0,
        pursuit_lead_s: 0.0,
    }
}

#[test]
fn a_trial_is_the_closed_loop_recursion() {
    let set = lag_set();
    let pad = PadMotion::paper(5, 1).unwrap();
    let kp = 0.4;
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("trial.csv");
    let opts =
        TrialOptions { pad_start_s: 12.0, flight_record: Some(record.clone()), ..TrialOptions::default() };
    let parts = TrialParts {
        pilot: CrossoverPilot::new(gain_pilot(kp), DT, 0).unwrap(),
        pad: pad.clone(),
        turbulence: None,
    };
    let r = run_flight(&set, parts, &opts).unwrap();
    assert!(r.completed);
    assert_eq!(r.cycles, 2050, "the trial ends at its 82 s");
    let h = r.history.unwrap();
    let text = std::fs::read_to_string(&record).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap_or_else(|| panic!("no column {n}"));
    let (c_pad, c_err) = (col("task.pad_ft"), col("task.error_ft"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 2050);
    let a = (-SIGMA * DT).exp();
    let (mut v, mut y) = (0.0f64, 0.0f64);
    for (k, row) in rows.iter().enumerate() {
        let target = pad.position(12.0 + k as f64 * DT);
        let e = y - target;
        let d = -kp * e;
        assert!((h.error_ft[k] - e).abs() < 1e-9, "cycle {k}: {} vs {e}", h.error_ft[k]);
        assert!((h.stick_in[k] - d).abs() < 1e-9);
        assert!((h.v_fps[k] - v).abs() < 1e-9);
        assert!((row[c_pad] - target).abs() < 1e-9, "cycle {k}");
        assert!((row[c_err] - e).abs() < 1e-9, "cycle {k}");
        let v_next = a * v + KV * (1.0 - a) * d;
        y += 0.5 * DT * (v + v_next);
        v = v_next;
    }
}

#[test]
fn the_task_cycle_allocates_nothing() {
    let set = lag_set();
    let binding = SetBinding::new(&set, "lat_stick").unwrap();
    let params = PilotParams { remnant: Some(Remnant::default()), ..PilotParams::default() };
    let pilot = CrossoverPilot::new(params, DT, 4).unwrap();
    let mut solo = pilot.clone();
    let pad = PadMotion::paper(5, 1).unwrap();
    let dryden =
        DrydenParams { form: DrydenForm::MilF8785C, axes: TurbulenceAxes::uniform(4.0, 200.0), speed: 40.0 };
    let turb = DrydenTurbulence::new(dryden, DT, 2).unwrap();
    let opts = TrialOptions::default();
    let mut task = TaskCycle::new(&set, binding, pilot, pad, Some(turb), &opts).unwrap();
    let mut acc = ScoreAccumulator::new(DT, 3.0);
    let mut f = vec![0.0; 2];
    let g = [0.5];
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    for k in 0..2050 {
        task.observe_state(0.01 * k as f64, g[0], 0.0);
        task.sample(&mut f);
        let d = solo.step(0.3);
        acc.add(0.3, d);
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 0, "the task's cycle allocated");
    assert_eq!(task.cycles(), 2050);
    assert!(task.scores().is_finite() && acc.scores().is_finite());
}

/// The whole program cycle with the ship-deck task in it (pilot, target,
/// gusts, scores, display) allocates nothing.
#[test]
fn the_flight_cycle_with_the_ship_deck_task_allocates_nothing() {
    use convo_experiment::ShipDeckTask;
    let set = lag_set();
    let params = PilotParams { remnant: Some(Remnant::default()), ..PilotParams::default() };
    let dryden =
        DrydenParams { form: DrydenForm::MilF8785C, axes: TurbulenceAxes::uniform(4.0, 200.0), speed: 40.0 };
    let parts = TrialParts {
        pilot: CrossoverPilot::new(params, DT, 4).unwrap(),
        pad: PadMotion::paper(5, 1).unwrap(),
        turbulence: Some(DrydenTurbulence::new(dryden, DT, 2).unwrap()),
    };
    let opts = TrialOptions { record_history: false, ..TrialOptions::default() };
    let (task, handle) = ShipDeckTask::new(&set, parts, &opts, true).unwrap();
    let mut cfg =
        convo_flight::FlyConfig::new(vec![("lag".into(), set)], Box::new(convo_flight::io::Neutral));
    cfg.pacing = convo_flight::Pacing::AsFastAsPossible;
    cfg.task = Some(Box::new(task));
    let (mut flight, _rest) = convo_flight::Flight::new(cfg).unwrap();
    for _ in 0..100 {
        flight.run_cycle();
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    for _ in 0..1000 {
        flight.run_cycle();
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 0, "the cycle with the task allocated");
    let summary = flight.finish(convo_flight::StopReason::Completed).unwrap();
    let scores = handle.scores().expect("scores at the end");
    assert_eq!(scores.samples, 1100);
    assert!(scores.is_finite());
    assert!(summary.notes.iter().any(|n| n.contains("ship-deck")), "{summary}");
}
