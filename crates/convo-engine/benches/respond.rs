//! `respond` as it is flown: on the 6-DOF set (b), 72 × 7000 at 1 kHz, each
//! call right after the previous cycle's `advance`, so with the caches as the
//! cycle leaves them (the taps just streamed through, 4 MB), for the direct
//! form and the partitioned strategy (whose `respond` is its direct head's).
//!
//! ## The timer's cost, measured in the same run and subtracted
//!
//! A `respond` of about 100 ns cannot be timed alone without the clock's own
//! cost: a pair of `Instant::now()` costs tens of ns here. Every cycle reads
//! the clock three times,
//!
//! ```text
//! t0 = now(); respond(F_N); t1 = now(); t2 = now(); advance();
//! ```
//!
//! and counts `(t1 − t0) − (t2 − t1)` as the `respond`. The two intervals
//! hold the same instructions of the timer (the end of one `now()` and the
//! start of the next, hot in cache), one of them around the `respond`, so
//! the difference is the `respond` with the timer taken out, cycle by cycle
//! and under the same load. A second line does the same with the fenced
//! time-stamp counter (`lfence; rdtsc; lfence`, a timer of a few ns whose
//! fences keep the `respond` inside the interval), converted to ns by a
//! calibration against `Instant` in the same run: two timers that differ by
//! a factor of several in their own cost and agree on the difference show
//! that what is subtracted is the timer and not part of the `respond`.
//!
//! Printed first: per-cycle percentiles over 20 000 cycles (both timers,
//! raw and corrected, and the empty pair itself); then criterion's
//! `respond_after_advance/{direct,partitioned}` (`iter_custom`: each sample
//! the sum of the intervals around `respond` less as many times the median
//! empty interval of the same sample — the median, because a preemption
//! falling in one empty interval would otherwise subtract a time slice) and, for reference, `respond_warm` (back to back, no
//! `advance` between: everything `respond` reads in L1).
//!
//! `cargo bench -p convo-engine --bench respond`; see BENCHMARKS.md.

mod sets;

use std::hint::black_box;
use std::time::{Duration, Instant};

use convo_engine::{Engine, StrategyKind};
use criterion::{criterion_group, Criterion};
use sets::{inputs, percentiles, scenarios, show};

const CYCLES: usize = 20_000;

/// Cycles flown before timing: more than the 7000 taps, so every ring slot
/// holds a partial answer and every partition level has run.
const WARM: usize = 8_000;

fn engines() -> Vec<(&'static str, Engine, usize)> {
    let s = scenarios().swap_remove(1);
    let m = s.spec.n_inputs;
    [("direct", StrategyKind::Direct), ("partitioned", StrategyKind::PARTITIONED)]
        .into_iter()
        .map(|(name, kind)| {
            let mut engine = Engine::with_kind(&s.spec, kind).unwrap();
            let mut g = vec![0.0; s.spec.n_outputs];
            for n in 0..WARM {
                engine.respond(&inputs(m, n), &mut g);
                engine.advance();
            }
            (name, engine, m)
        })
        .collect()
}

/// The fenced time-stamp counter (module doc), in ticks.
#[inline(always)]
fn ticks() -> u64 {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `lfence` and `rdtsc` are baseline x86-64 instructions without
    // memory operands.
    unsafe {
        use std::arch::x86_64::{_mm_lfence, _rdtsc};
        _mm_lfence();
        let t = _rdtsc();
        _mm_lfence();
        t
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Instant::now().elapsed().as_nanos() as u64
    }
}

/// ns per tick, against `Instant` over 50 ms.
fn ns_per_tick() -> f64 {
    let (t0, k0) = (Instant::now(), ticks());
    while t0.elapsed() < Duration::from_millis(50) {}
    let (k1, t1) = (ticks(), Instant::now());
    (t1 - t0).as_nanos() as f64 / (k1 - k0).max(1) as f64
}

/// One cycle with `respond` timed by `clock` (module doc): returns the
/// interval around `respond` and the empty interval after it, in the clock's
/// units. The inputs are first written into `f`, as the flight loop samples
/// and guards them into one buffer just before `respond`. `warm`: a first
/// `respond` untimed, so the timed one finds everything in cache.
#[inline(always)]
fn timed_cycle<T: Copy>(
    engine: &mut Engine,
    (f, sample): (&mut [f64], &[f64]),
    g: &mut [f64],
    (clock, diff): (impl Fn() -> T, impl Fn(T, T) -> f64),
    warm: bool,
) -> (f64, f64) {
    f.copy_from_slice(sample);
    if warm {
        engine.respond(f, g);
    }
    let t0 = clock();
    engine.respond(f, g);
    let t1 = clock();
    let t2 = clock();
    black_box(&*g);
    engine.advance();
    (diff(t0, t1), diff(t1, t2))
}

/// A clock and the ns between two of its readings.
type Clock<T> = (fn() -> T, fn(T, T) -> f64);

fn instant() -> Clock<Instant> {
    (Instant::now, |a, b| (b - a).as_nanos() as f64)
}

fn per_cycle_times() {
    let tick_ns = ns_per_tick();
    let all: Vec<Vec<f64>> = (0..CYCLES).map(|n| inputs(12, n)).collect();
    println!("b_6dof_72x7000: respond right after advance, over {CYCLES} cycles (1 tick = {tick_ns:.3} ns):");
    for (name, mut engine, m) in engines() {
        let (mut f, mut g) = (vec![0.0; m], vec![0.0; engine.n_outputs()]);
        for (clock, warm) in [("Instant", false), ("rdtsc", false), ("Instant", true)] {
            let (mut raw, mut empty) = (Vec::with_capacity(CYCLES), Vec::with_capacity(CYCLES));
            for sample in &all {
                let f = (&mut f[..], &sample[..]);
                let (r, e) = if clock == "Instant" {
                    timed_cycle(&mut engine, f, &mut g, instant(), warm)
                } else {
                    timed_cycle(&mut engine, f, &mut g, (ticks, |a, b| (b - a) as f64 * tick_ns), warm)
                };
                raw.push(r);
                empty.push(e);
            }
            let corrected = raw.iter().zip(&empty).map(|(r, e)| r - e).collect();
            let warm = if warm { ", warm (the second respond of the cycle)" } else { "" };
            println!("{name}, timed by {clock}{warm}:");
            show("  respond + timer", percentiles(raw));
            show("  timer alone", percentiles(empty));
            show("  respond", percentiles(corrected));
        }
    }
}

fn bench_respond(c: &mut Criterion) {
    let mut group = c.benchmark_group("b_6dof_72x7000");
    group.sample_size(50).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    for (name, mut engine, m) in engines() {
        let (mut f, mut g) = (vec![0.0; m], vec![0.0; engine.n_outputs()]);
        group.bench_function(format!("respond_after_advance/{name}"), |b| {
            b.iter_custom(|iters| {
                let all: Vec<Vec<f64>> = (0..iters).map(|n| inputs(m, n as usize)).collect();
                let mut empty = Vec::with_capacity(iters as usize);
                let mut spent = 0.0;
                for sample in &all {
                    let f = (&mut f[..], &sample[..]);
                    let (r, e) = timed_cycle(&mut engine, f, &mut g, instant(), false);
                    spent += r;
                    empty.push(e);
                }
                let timer = percentiles(empty)[1];
                Duration::from_nanos((spent - iters as f64 * timer).max(0.0) as u64)
            })
        });
        let f = inputs(m, 12345);
        group.bench_function(format!("respond_warm/{name}"), |b| {
            b.iter(|| {
                engine.respond(black_box(&f), &mut g);
                black_box(&g);
            })
        });
        engine.advance();
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_respond
}

fn main() {
    if !std::env::args().any(|a| a == "--list" || a == "--test") {
        per_cycle_times();
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
