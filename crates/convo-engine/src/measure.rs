//! What a set costs on this machine, cycle by cycle (`convo bench`): an
//! engine flown through a deterministic input, `respond` and `advance` each
//! timed alone, every cycle, as the real-time loop runs them (a modal tail's
//! steps are in `advance`, its one addition per output in `respond`).
//!
//! The input is a sum of two sines per input at incommensurate frequencies
//! plus a doublet every 500 cycles, never exactly zero, so no strategy skips
//! work it would do in flight. The figures are wall-clock time on a machine
//! that may be shared: a worst cycle far above the p99 is usually the
//! scheduler's time slice given to another process, not the engine.
//! [`least_of`] removes most of that: it flies the same cycles several times
//! from trim and keeps, cycle by cycle, the least time (every strategy's
//! schedule is deterministic, so cycle `n` does the same work in each pass):
//! what the cycles cost, as the planner's cost model predicts it.

use std::time::Instant;

use crate::Engine;

/// Order statistics of one timed phase, ns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Percentiles {
    pub mean: f64,
    pub median: f64,
    pub p99: f64,
    pub p999: f64,
    pub max: f64,
}

impl Percentiles {
    /// Of a sample (empty: all zero).
    pub fn of(mut v: Vec<f64>) -> Percentiles {
        if v.is_empty() {
            return Percentiles { mean: 0.0, median: 0.0, p99: 0.0, p999: 0.0, max: 0.0 };
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Percentiles {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            median: at(0.5),
            p99: at(0.99),
            p999: at(0.999),
            max: v[v.len() - 1],
        }
    }
}

/// Per-cycle times of one engine.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleTimes {
    pub strategy: &'static str,
    pub cycles: usize,
    pub respond: Percentiles,
    pub advance: Percentiles,
    /// respond + advance.
    pub cycle: Percentiles,
}

impl CycleTimes {
    /// The cycle rate the engine sustains with 99 % of cycles on time, Hz.
    pub fn sustainable_hz(&self) -> f64 {
        1e9 / self.cycle.p99.max(1.0)
    }
}

/// Input `j` at cycle `n` (module doc).
pub fn input(j: usize, n: usize) -> f64 {
    let t = n as f64;
    let doublet = match n % 500 {
        0..=9 => 0.5,
        10..=19 => -0.5,
        _ => 0.0,
    };
    0.1 + 0.3 * (0.0131 * t * (j + 1) as f64).sin() + 0.2 * (0.0377 * t + j as f64).cos() + doublet
}

/// Flies `engine` from trim for `cycles` cycles, timing each phase.
pub fn measure(engine: &mut Engine, cycles: usize) -> CycleTimes {
    engine.reset();
    let (m, p) = (engine.n_inputs(), engine.n_outputs());
    let (mut f, mut g) = (vec![0.0; m], vec![0.0; p]);
    let (mut respond, mut advance, mut cycle) =
        (Vec::with_capacity(cycles), Vec::with_capacity(cycles), Vec::with_capacity(cycles));
    for n in 0..cycles {
        f.iter_mut().enumerate().for_each(|(j, v)| *v = input(j, n));
        let t0 = Instant::now();
        engine.respond(&f, &mut g);
        let t1 = Instant::now();
        engine.advance();
        let t2 = Instant::now();
        std::hint::black_box(&g);
        respond.push((t1 - t0).as_nanos() as f64);
        advance.push((t2 - t1).as_nanos() as f64);
        cycle.push((t2 - t0).as_nanos() as f64);
    }
    CycleTimes {
        strategy: engine.strategy_name(),
        cycles,
        respond: Percentiles::of(respond),
        advance: Percentiles::of(advance),
        cycle: Percentiles::of(cycle),
    }
}

/// Flies `engine` from trim `passes` times and keeps, cycle by cycle, the
/// least respond + advance time of the same `cycles` cycles (module doc),
/// timed after the longest ring's cycles (so every part of every kernel is
/// at work): their order statistics, ns.
pub fn least_of(engine: &mut Engine, cycles: usize, passes: usize) -> Percentiles {
    let (m, p) = (engine.n_inputs(), engine.n_outputs());
    let (mut f, mut g) = (vec![0.0; m], vec![0.0; p]);
    let warm = engine.ring_capacity().iter().copied().max().unwrap_or(0);
    let mut least = vec![f64::INFINITY; cycles];
    for _ in 0..passes.max(1) {
        engine.reset();
        for n in 0..warm {
            f.iter_mut().enumerate().for_each(|(j, v)| *v = input(j, n));
            engine.respond(&f, &mut g);
            engine.advance();
        }
        for (k, t) in least.iter_mut().enumerate() {
            let n = warm + k;
            f.iter_mut().enumerate().for_each(|(j, v)| *v = input(j, n));
            let t0 = Instant::now();
            engine.respond(&f, &mut g);
            engine.advance();
            *t = t.min(t0.elapsed().as_nanos() as f64);
            std::hint::black_box(&g);
        }
    }
    Percentiles::of(least)
}
