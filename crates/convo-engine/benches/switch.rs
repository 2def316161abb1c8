//! What a configuration switch costs the cycle thread, per strategy, on the
//! 6-DOF set (b), 72 × 7000 at 1 kHz, and the same set scaled by −0.5 as the
//! second configuration, without and with a modal tail (4 slow states, a row
//! on every pair) (issue 11).
//!
//! A *burst* is `k` switches `s` cycles apart; measured per burst: the
//! costliest switch cycle (the switch call, then `respond` and `advance`
//! of that cycle) and the costliest cycle from the first switch to
//! `2·B_max = 2048` cycles after the last (where the old configuration's
//! pending work is done beside the new one's), every cycle's time the least
//! over 3 flights of the same deterministic sequence (5 bursts, 2100 cycles
//! apart). Printed: the median and the largest of these over the bursts,
//! beside the same statistics of bursts without a switch (the steady
//! cycles), for
//!
//! * `continue` (`switch_form`) bursts of 1 switch, and of 8 switches 1, 2,
//!   3 and 37 cycles apart;
//! * `replay`'s cycle-thread side: `export_state_deferred` then
//!   `switch_form` (the flight loop's replay start), and for comparison
//!   `export_state` (which completes the pending work at once);
//!
//! then criterion's `switch_cycle/<strategy>/<mode>`: the switch cycle
//! alone, each iteration after 2500 cycles of flight.
//!
//! `cargo bench -p convo-engine --bench switch`; see BENCHMARKS.md.
//! `CONVO_BENCH_SWITCH_FIR_ONLY=1` leaves out the modal-tail cases,
//! `CONVO_BENCH_CRITERION_ONLY=1` the printed table.

mod sets;

use std::hint::black_box;
use std::time::{Duration, Instant};

use convo_engine::{Engine, EngineSpec, Form, ModalTail, StrategyKind, TailRow};
use criterion::{criterion_group, Criterion};
use sets::{inputs, scenarios};

/// Cycles flown between bursts: more than `2·B_max`, so each burst starts
/// from steady flight.
const SETTLE: usize = 2100;
/// Cycles watched after a burst's last switch (`2·B_max` of the default layout).
const AFTER: usize = 2048;
/// Bursts measured per case.
const BURSTS: usize = 5;
/// Flights of each case; every cycle's time is the least over them.
const PASSES: usize = 3;

/// The strategies compared: the direct form, the partitioned default, the
/// flight configuration's default split.
fn kinds() -> [(&'static str, StrategyKind); 3] {
    [
        ("direct", StrategyKind::Direct),
        ("partitioned", StrategyKind::PARTITIONED),
        ("split", StrategyKind::Split { n: 4, head: 16 }),
    ]
}

/// A stable modal tail on every pair: a lightly damped oscillation and a slow real pole.
fn with_tail(mut spec: EngineSpec, shift: f64) -> EngineSpec {
    let (c, s) = (0.999 * (0.01 + shift).cos(), 0.999 * (0.01 + shift).sin());
    #[rustfmt::skip]
    let a = vec![
        c, s, 0.0, 0.0,
        -s, c, 0.0, 0.0,
        0.0, 0.0, 0.995, 0.001,
        0.0, 0.0, 0.0, 0.99,
    ];
    let m = spec.n_inputs;
    let b = (0..4 * m).map(|k| 1e-3 * ((k as f64) * 0.7 + shift).sin()).collect();
    let rows = spec
        .pairs
        .iter()
        .map(|p| TailRow { input: p.input, output: p.output, c: vec![0.3, -0.2, 0.1 + shift, 0.01] })
        .collect();
    spec.tail = Some(ModalTail { n_states: 4, a, b, rows });
    spec
}

/// The two configurations of set (b), prepared for `kind`.
fn forms(tail: bool, kind: StrategyKind) -> Vec<Form> {
    let a = scenarios().swap_remove(1).spec;
    let mut b = a.clone();
    b.pairs.iter_mut().for_each(|q| q.taps.iter_mut().for_each(|v| *v *= -0.5));
    let (a, b) = if tail { (with_tail(a, 0.0), with_tail(b, 0.003)) } else { (a, b) };
    Form::for_configurations(&[a, b], kind).expect("set (b) prepares")
}

/// What happens at a switch of a burst.
#[derive(Clone, Copy)]
enum Mode {
    /// No switch: the steady cycles.
    Steady,
    Continue,
    /// `export_state_deferred`, then `switch_form`.
    ReplayDeferred,
    /// `export_state` (completing the pending work), then `switch_form`.
    ReplayFlush,
}

/// Per burst of `count` switches `gap` cycles apart: (costliest switch
/// cycle, costliest cycle until `AFTER` cycles after the last), in ns, each
/// cycle's time the least over [`PASSES`] flights of the same sequence
/// from trim (the flight is deterministic, so this removes most of the
/// preemption of a shared machine, as in the partitioned bench).
fn bursts(forms: &[Form], mode: Mode, count: usize, gap: usize) -> Vec<(f64, f64)> {
    let m = forms[0].kernels().n_inputs();
    let p = forms[0].kernels().n_outputs();
    let burst = (count - 1) * gap + 1 + AFTER;
    let cycles = BURSTS * (SETTLE + burst);
    // Cycle k of the sequence: is it a switch, and is it watched (in a burst)?
    let at = |k: usize| {
        let (b, r) = (k / (SETTLE + burst), k % (SETTLE + burst));
        let i = r.checked_sub(SETTLE)?;
        Some((b, i % gap == 0 && i / gap < count))
    };
    let mut least = vec![f64::INFINITY; cycles];
    for _ in 0..PASSES {
        let mut engine = Engine::from_form(forms[0].clone());
        let mut other = forms[1].clone();
        let mut state = engine.zeroed_state();
        let mut g = vec![0.0; p];
        for (k, l) in least.iter_mut().enumerate() {
            let f = inputs(m, k);
            let switch = at(k).is_some_and(|(_, s)| s);
            let t0 = Instant::now();
            if switch {
                match mode {
                    Mode::Steady => {}
                    Mode::Continue => engine.switch_form(&mut other).unwrap(),
                    Mode::ReplayDeferred => {
                        engine.export_state_deferred(&mut state).unwrap();
                        engine.switch_form(&mut other).unwrap();
                    }
                    Mode::ReplayFlush => {
                        engine.export_state(&mut state).unwrap();
                        engine.switch_form(&mut other).unwrap();
                    }
                }
            }
            engine.respond(&f, &mut g);
            engine.advance();
            black_box(&g);
            *l = l.min(t0.elapsed().as_nanos() as f64);
        }
    }
    let mut out = vec![(0.0f64, 0.0f64); BURSTS];
    for (k, &t) in least.iter().enumerate() {
        if let Some((b, switch)) = at(k) {
            if switch {
                out[b].0 = out[b].0.max(t);
            }
            out[b].1 = out[b].1.max(t);
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn us(ns: f64) -> String {
    format!("{:.1} µs", ns / 1e3)
}

fn burst_table() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("set (b) switches, median (largest) over {BURSTS} bursts; load average {}", load.trim());
    let cases: [(&str, Mode, usize, usize); 8] = [
        ("steady (no switch)", Mode::Steady, 1, 1),
        ("continue", Mode::Continue, 1, 1),
        ("continue 8 × 1 apart", Mode::Continue, 8, 1),
        ("continue 8 × 2 apart", Mode::Continue, 8, 2),
        ("continue 8 × 3 apart", Mode::Continue, 8, 3),
        ("continue 8 × 37 apart", Mode::Continue, 8, 37),
        ("replay (deferred)", Mode::ReplayDeferred, 1, 1),
        ("replay (export_state)", Mode::ReplayFlush, 1, 1),
    ];
    // CONVO_BENCH_SWITCH_FIR_ONLY=1: without the modal-tail cases.
    let tails: &[bool] =
        if std::env::var_os("CONVO_BENCH_SWITCH_FIR_ONLY").is_some() { &[false] } else { &[false, true] };
    for &tail in tails {
        for (name, kind) in kinds() {
            let forms = forms(tail, kind);
            println!("{name}{}:", if tail { ", modal tail" } else { "" });
            for (case, mode, count, gap) in cases {
                let b = bursts(&forms, mode, count, gap);
                let (s, w): (Vec<f64>, Vec<f64>) = b.into_iter().unzip();
                let largest = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
                println!(
                    "  {case:<24} switch cycle {:>9} ({:>9})   worst to {AFTER} after {:>9} ({:>9})",
                    us(median(s.clone())),
                    us(largest(&s)),
                    us(median(w.clone())),
                    us(largest(&w)),
                );
            }
        }
    }
}

fn bench_switch_cycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("switch_cycle_b_6dof_72x7000");
    group.sample_size(10).warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_secs(2));
    for (name, kind) in kinds() {
        let forms = forms(false, kind);
        let (m, p) = (forms[0].kernels().n_inputs(), forms[0].kernels().n_outputs());
        for mode in ["continue", "replay_deferred"] {
            let mut engine = Engine::from_form(forms[0].clone());
            let mut other = forms[1].clone();
            let mut state = engine.zeroed_state();
            let mut g = vec![0.0; p];
            let mut n = 0;
            group.bench_function(format!("{name}/{mode}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        for _ in 0..SETTLE {
                            engine.respond(&inputs(m, n), &mut g);
                            engine.advance();
                            n += 1;
                        }
                        let f = inputs(m, n);
                        let t0 = Instant::now();
                        if mode == "replay_deferred" {
                            engine.export_state_deferred(&mut state).unwrap();
                        }
                        engine.switch_form(&mut other).unwrap();
                        engine.respond(&f, &mut g);
                        engine.advance();
                        total += t0.elapsed();
                        black_box(&g);
                        n += 1;
                    }
                    total
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_switch_cycle
}

fn main() {
    // CONVO_BENCH_CRITERION_ONLY=1: only the criterion benches.
    let printed = std::env::var_os("CONVO_BENCH_CRITERION_ONLY").is_none();
    if printed && !std::env::args().any(|a| a == "--list" || a == "--test") {
        burst_table();
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
