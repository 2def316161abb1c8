//! The partitioned FFT strategy on the 6-DOF set (b), 72 × 7000 at 1 kHz,
//! against the direct form and an off-the-shelf zero-latency convolver
//! (fft-convolver's two-stage convolver, head block 16, tail block 512, one
//! instance per pair, outputs summed), all in the same run.
//!
//! Printed first: the staged real FFT ([`convo_engine::fft::staged`]) against
//! realfft's unsplit transform of the same size, whole and per kind of stage
//! (the leaves, a butterfly of the radix-2 steps, a bin pair of the split;
//! least time over many repetitions), and the cost per unit of the schedule's
//! estimates, to check them. Then per-cycle times (respond, then advance, each timed alone;
//! the convolver's one call per pair timed as a whole cycle) — mean, median,
//! p99 and worst, and worst over mean — for the direct form and several
//! partition layouts, and for the default layout and the convolver the
//! least time of every cycle over five passes (what the cycles cost, without
//! the preemption of a shared machine); the cost of switches; then
//! criterion's `cycle` (respond + advance) for the direct form, the default
//! layout and the convolver, and `respond` alone right after an `advance`.
//!
//! `cargo bench -p convo-engine --bench partitioned`; see BENCHMARKS.md.

mod sets;

use std::hint::black_box;
use std::time::{Duration, Instant};

use convo_engine::{Engine, EngineSpec, StrategyKind};
use criterion::{criterion_group, Criterion};
use fft_convolver::TwoStageFFTConvolver;
use sets::{inputs, percentiles, scenarios, show};

const CYCLES: usize = 20_000;

/// Passes of the least-time profile ([`profile`]).
const PASSES: usize = 5;

/// One two-stage convolver per pair, as an audio plug-in would be used.
struct Convolvers {
    pairs: Vec<(usize, usize, TwoStageFFTConvolver<f64>)>,
    out: [f64; 1],
}

impl Convolvers {
    fn new(spec: &EngineSpec) -> Convolvers {
        let pairs = spec
            .pairs
            .iter()
            .map(|p| {
                let mut c = TwoStageFFTConvolver::default();
                c.init(16, 512, &p.taps).expect("two-stage convolver");
                (p.output, p.input, c)
            })
            .collect();
        Convolvers { pairs, out: [0.0] }
    }

    fn cycle(&mut self, f: &[f64], g: &mut [f64]) {
        g.iter_mut().for_each(|v| *v = 0.0);
        for (i, j, c) in &mut self.pairs {
            c.process(&[f[*j]], &mut self.out).expect("one sample");
            g[*i] += self.out[0];
        }
    }
}

fn kinds() -> Vec<(&'static str, StrategyKind)> {
    let p = |first_block, max_block| StrategyKind::Partitioned { first_block, max_block };
    vec![
        ("direct", StrategyKind::Direct),
        ("partitioned 16..256", p(16, 256)),
        ("partitioned 32..256", p(32, 256)),
        ("partitioned 32..512", p(32, 512)),
        ("partitioned 32..1024", p(32, 1024)),
        ("partitioned 64..1024", p(64, 1024)),
        ("partitioned 16..1024", p(16, 1024)),
    ]
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn report(what: &str, cycle: Vec<f64>) {
    let m = mean(&cycle);
    let mut sorted = cycle.clone();
    sorted.sort_by(f64::total_cmp);
    let p999 = sorted[(sorted.len() - 1) * 999 / 1000];
    let p = percentiles(cycle);
    println!(
        "  {what:<22} mean {:>7.2} µs, p99.9 {:>7.2} µs, worst / mean {:.2}",
        m / 1e3,
        p999 / 1e3,
        p[3] / m
    );
    show("  cycle", p);
}

/// Flies `cycle` (`Some(n)`: one whole cycle, number `n`; `None`: back to
/// trim, untimed) over `CYCLES` cycles `passes` times, timing every cycle:
/// the first pass as it came, and per cycle number the least time over the
/// passes. The work of a cycle is the same in every pass (the inputs and the
/// schedule are deterministic), while preemption by other processes falls
/// on random cycles, so on a shared machine the least-time profile shows
/// what the cycles themselves cost — its mean and worst are the figures
/// the worst-cycle target is about.
fn profile(passes: usize, mut cycle: impl FnMut(Option<usize>)) -> (Vec<f64>, Vec<f64>) {
    let mut least = vec![f64::INFINITY; CYCLES];
    let mut first = Vec::new();
    for pass in 0..passes {
        cycle(None);
        for (n, l) in least.iter_mut().enumerate() {
            let t0 = Instant::now();
            cycle(Some(n));
            let t = t0.elapsed().as_nanos() as f64;
            *l = l.min(t);
            if pass == 0 {
                first.push(t);
            }
        }
    }
    (first, least)
}

/// Least time (ns) of `f` over `reps` repetitions, after one untimed.
fn least(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_nanos() as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// The staged transform against the unsplit one (module doc).
fn staged_fft_times() {
    use convo_engine::fft::staged::{Stage, StagedRealFft};
    use convo_engine::fft::{Complex64, RealFft};
    const REPS: usize = 400;
    println!(
        "staged real FFT against realfft's unsplit (least of {REPS}; ns, and ns per unit of estimated cost):"
    );
    for n in [512usize, 1024, 2048, 4096] {
        let x: Vec<f64> = (0..n / 2).map(|t| ((t * 7919) % 1000) as f64 / 1000.0 - 0.5).collect();
        let mut whole = RealFft::new(n);
        let (mut real, mut spectrum) = (vec![0.0; n], vec![Complex64::new(0.0, 0.0); n / 2 + 1]);
        let forward = least(REPS, || {
            real[..x.len()].copy_from_slice(&x);
            real[x.len()..].iter_mut().for_each(|v| *v = 0.0);
            whole.forward(&mut real, &mut spectrum);
        });
        let inverse = least(REPS, || {
            let mut s = spectrum.clone();
            whole.inverse(&mut s, &mut real);
        });
        let unit = (n as f64) * (n as f64).log2() + 2.0 * n as f64;
        println!(
            "  n {n:>5}: realfft forward {forward:>7.0}, inverse {inverse:>7.0} ({:.3} ns/unit)",
            forward / unit
        );
        for steps in 1..=StagedRealFft::max_steps(n).min(4) {
            let fft = StagedRealFft::new(n, steps);
            let mut work = vec![Complex64::new(0.0, 0.0); n / 2];
            let mut scratch = vec![Complex64::new(0.0, 0.0); fft.scratch_len()];
            let mut out = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
            let f = least(REPS, || fft.forward(&x, 0, &mut work, &mut out, &mut scratch));
            let i = least(REPS, || fft.inverse(&spectrum, &mut work, &mut real, &mut scratch));
            let stages = fft.forward_stages();
            let mut kind = |pick: fn(&Stage) -> bool| -> (f64, f64) {
                let (mut t, mut c) = (0.0, 0.0);
                for s in stages.iter().filter(|s| pick(s)) {
                    t += least(REPS, || fft.forward_stage(s, &x, 0, &mut work, &mut out, &mut scratch));
                    c += fft.cost(s);
                }
                (t, c)
            };
            let (leaf, leaf_c) = kind(|s| matches!(s, Stage::Leaf(_)));
            let (comb, comb_c) = kind(|s| matches!(s, Stage::Combine { .. }));
            let (split, split_c) = kind(|s| matches!(s, Stage::Split(_)));
            let dearest = stages.iter().map(|s| fft.cost(s)).fold(0.0, f64::max);
            println!(
                "    {steps} steps ({} stages, dearest {:.0}% of the whole): forward {f:>7.0} ({:.2}x), inverse {i:>7.0} ({:.2}x); \
                 leaves {leaf:.0} ({:.3}/unit), steps {comb:.0} ({:.3}/unit), split {split:.0} ({:.3}/unit)",
                stages.len(),
                100.0 * dearest / unit,
                f / forward,
                i / inverse,
                leaf / leaf_c,
                comb / comb_c.max(1.0),
                split / split_c,
            );
        }
    }
}

fn per_cycle_times() {
    let s = scenarios().swap_remove(1);
    let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
    let mut g = vec![0.0; p];
    let all: Vec<Vec<f64>> = (0..CYCLES).map(|n| inputs(m, n)).collect();
    println!("{} per cycle over {CYCLES} cycles (respond, then advance):", s.name);
    for (name, kind) in kinds() {
        let mut engine = Engine::with_kind(&s.spec, kind).unwrap();
        let mut respond = Vec::with_capacity(CYCLES);
        let passes = if matches!(kind, StrategyKind::Partitioned { .. }) { PASSES } else { 1 };
        let (cycle, least) = profile(passes, |n| {
            let Some(n) = n else { return engine.reset() };
            let t0 = Instant::now();
            engine.respond(&all[n], &mut g);
            if respond.len() < CYCLES {
                respond.push(t0.elapsed().as_nanos() as f64);
            }
            engine.advance();
            black_box(&g);
        });
        report(name, cycle);
        if let Ok(convo_engine::Form::Partitioned(form)) =
            convo_engine::Form::for_configurations(std::slice::from_ref(&s.spec), kind)
                .map(|mut f| f.remove(0))
        {
            println!("    transforms staged in radix-2 steps, per level: {:?}", form.transform_steps());
        }
        show("  respond", percentiles(respond));
        if passes > 1 {
            let mut worst: Vec<usize> = (0..CYCLES).collect();
            worst.sort_by(|&a, &b| least[b].total_cmp(&least[a]));
            let worst: Vec<String> =
                worst[..8].iter().map(|&n| format!("{n} ({:.1} µs)", least[n] / 1e3)).collect();
            report(&format!("  least of {passes} passes"), least);
            println!("    its worst cycles: {}", worst.join(", "));
        }
    }
    let mut conv = Convolvers::new(&s.spec);
    let (cycle, least) = profile(PASSES, |n| match n {
        None => conv = Convolvers::new(&s.spec),
        Some(n) => {
            conv.cycle(&all[n], &mut g);
            black_box(&g);
        }
    });
    report("fft-convolver 16/512", cycle);
    report(&format!("  least of {PASSES} passes"), least);
}

/// Batch: the whole record of `CYCLES` cycles by block FFT
/// ([`convo_engine::batch::convolve`], kernels' spectra included) against
/// flying the direct form cycle by cycle, timed once each.
fn batch_times() {
    let s = scenarios().swap_remove(1);
    let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
    let f: Vec<f64> = (0..CYCLES).flat_map(|n| inputs(m, n)).collect();
    let kernels = convo_engine::Kernels::new(&s.spec).unwrap();
    let t0 = Instant::now();
    let z = convo_engine::batch::convolve(&kernels, &f);
    let fft = t0.elapsed();
    let mut engine = Engine::new(&s.spec).unwrap();
    let mut g = vec![0.0; p];
    let t0 = Instant::now();
    let mut err: f64 = 0.0;
    for (n, row) in f.chunks(m).enumerate() {
        engine.respond(row, &mut g);
        engine.advance();
        for (a, b) in g.iter().zip(&z[n * p..(n + 1) * p]) {
            err = err.max((a - b).abs());
        }
    }
    let direct = t0.elapsed();
    println!(
        "{} batch over {CYCLES} cycles: block FFT {:.1} ms, direct form cycle by cycle {:.1} ms ({:.0}x); largest difference {err:.1e}",
        s.name,
        fft.as_secs_f64() * 1e3,
        direct.as_secs_f64() * 1e3,
        direct.as_secs_f64() / fft.as_secs_f64()
    );
}

/// Cycles between the switches of [`switch_times`]: more than `2·B_max`, so
/// each switch's pending blocks are done before the next.
const SWITCH_EVERY: usize = 2500;

/// Switches of the partitioned strategy on the cycle thread, set (b) and the
/// same set scaled by −0.5 as the second configuration:
///
/// * `continue` (`switch_form`) every [`SWITCH_EVERY`] cycles over the
///   [`CYCLES`] cycles, each cycle timed ([`profile`], least over the
///   passes): the swap itself, and the cycles in the `2·B_max` after each
///   swap (when the old form's pending blocks are computed beside the new
///   ones) against all the others;
/// * `export_state` (which completes the pending work at once; `replay`'s
///   first step is now `export_state_deferred`: `benches/switch.rs`) at the
///   same boundaries;
/// * `continue` every 37 cycles: the blocks hold the inputs of both
///   configurations, a job each at the block's end (nothing completed at once).
fn switch_times() {
    let s = scenarios().swap_remove(1);
    let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
    let mut other = s.spec.clone();
    other.pairs.iter_mut().for_each(|q| q.taps.iter_mut().for_each(|v| *v *= -0.5));
    let forms =
        convo_engine::Form::for_configurations(&[s.spec.clone(), other], StrategyKind::PARTITIONED).unwrap();
    let window = match StrategyKind::PARTITIONED {
        StrategyKind::Partitioned { max_block, .. } => 2 * max_block,
        _ => unreachable!(),
    };
    let all: Vec<Vec<f64>> = (0..CYCLES).map(|n| inputs(m, n)).collect();
    let mut g = vec![0.0; p];
    println!("{} partitioned switches on the cycle thread:", s.name);

    let (mut next, mut engine) = (forms[1].clone(), Engine::from_form(forms[0].clone()));
    let mut swaps = Vec::new();
    let (_, least) = profile(PASSES, |n| {
        let Some(n) = n else {
            (next, engine) = (forms[1].clone(), Engine::from_form(forms[0].clone()));
            return;
        };
        if n > 0 && n % SWITCH_EVERY == 0 {
            let t0 = Instant::now();
            engine.switch_form(&mut next).unwrap();
            swaps.push(t0.elapsed().as_nanos() as f64);
        }
        engine.respond(&all[n], &mut g);
        engine.advance();
        black_box(&g);
    });
    let after = |n: usize| n >= SWITCH_EVERY && n % SWITCH_EVERY < window;
    let pick =
        |near: bool| least.iter().enumerate().filter(|&(n, _)| after(n) == near).map(|(_, &t)| t).collect();
    show("switch_form (continue)", percentiles(swaps));
    report(&format!("  {window} cycles after a swap"), pick(true));
    report("  all other cycles", pick(false));

    let mut engine = Engine::from_form(forms[0].clone());
    let mut state = engine.zeroed_state();
    let mut export = Vec::new();
    for (n, f) in all.iter().enumerate() {
        if n > 0 && n % SWITCH_EVERY == 0 {
            let t0 = Instant::now();
            engine.export_state(&mut state).unwrap();
            export.push(t0.elapsed().as_nanos() as f64);
        }
        engine.respond(f, &mut g);
        engine.advance();
    }
    show("export_state (flush)", percentiles(export));

    let (mut next, mut engine) = (forms[1].clone(), Engine::from_form(forms[0].clone()));
    let mut rapid = Vec::new();
    for (n, f) in all.iter().enumerate().take(50 * 37) {
        if n % 37 == 36 {
            let t0 = Instant::now();
            engine.switch_form(&mut next).unwrap();
            rapid.push(t0.elapsed().as_nanos() as f64);
        }
        engine.respond(f, &mut g);
        engine.advance();
    }
    show("switch_form, 37 apart", percentiles(rapid));
}

fn bench_cycle(c: &mut Criterion) {
    let s = scenarios().swap_remove(1);
    let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
    let mut group = c.benchmark_group("cycle_b_6dof_72x7000");
    group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    let mut g = vec![0.0; p];
    for (name, kind) in [("direct", StrategyKind::Direct), ("partitioned", StrategyKind::PARTITIONED)] {
        let mut engine = Engine::with_kind(&s.spec, kind).unwrap();
        let mut n = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                n += 1;
                engine.respond(&inputs(m, n), &mut g);
                engine.advance();
                black_box(&g);
            })
        });
    }
    let mut conv = Convolvers::new(&s.spec);
    let mut n = 0;
    group.bench_function("fft_convolver_two_stage", |b| {
        b.iter(|| {
            n += 1;
            conv.cycle(&inputs(m, n), &mut g);
            black_box(&g);
        })
    });
    group.finish();
}

/// `respond` as in the real-time loop, right after the previous cycle's
/// `advance` (only `respond` timed), for the direct form and the default
/// partitioned layout.
fn bench_respond(c: &mut Criterion) {
    let s = scenarios().swap_remove(1);
    let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
    let mut group = c.benchmark_group("respond_b_6dof_72x7000");
    group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    let mut g = vec![0.0; p];
    for (name, kind) in [("direct", StrategyKind::Direct), ("partitioned", StrategyKind::PARTITIONED)] {
        let mut engine = Engine::with_kind(&s.spec, kind).unwrap();
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                for n in 0..iters {
                    let f = inputs(m, n as usize);
                    let t0 = Instant::now();
                    engine.respond(&f, &mut g);
                    spent += t0.elapsed();
                    black_box(&g);
                    engine.advance();
                }
                spent
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_cycle, bench_respond
}

fn main() {
    // CONVO_BENCH_CRITERION_ONLY=1: only the criterion benches (give a filter to pick them).
    let printed = std::env::var_os("CONVO_BENCH_CRITERION_ONLY").is_none();
    if printed && !std::env::args().any(|a| a == "--list" || a == "--test") {
        if std::env::var_os("CONVO_BENCH_SWITCH_ONLY").is_none() {
            staged_fft_times();
            if std::env::var_os("CONVO_BENCH_FFT_ONLY").is_some() {
                return;
            }
            per_cycle_times();
            batch_times();
        }
        switch_times();
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
