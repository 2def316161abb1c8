//! The paper's two-speed split ([`convo_engine::split`]) against the direct
//! form on the three sets of `benches/engine.rs`: (a) the paper's
//! application (18 pairs, 2–7 s, 25 Hz), (b) 72 × 7000 at 1 kHz, (c) 52 ×
//! 15000 at 100 Hz; `n` = 4 and 5, two head lengths each.
//!
//! Printed first, per set and split: the multiply-adds per cycle against the
//! direct form's, the error bounds it states relative to `Σ|v|` of the output
//! (for any input `|F| ≤ 1`, and for this bench's inputs with their largest
//! step), the error measured against the direct form over the run, and the
//! per-cycle times (respond then advance, timed together: mean, median,
//! p99, worst, worst over mean). Then criterion's `cycle` (respond +
//! advance) for the direct form and every split.
//!
//! `cargo bench -p convo-engine --bench split`; see BENCHMARKS.md.

mod sets;

use std::hint::black_box;
use std::time::{Duration, Instant};

use convo_engine::{Engine, EngineSpec, Form, Kernels, StrategyKind};
use criterion::{criterion_group, Criterion};
use sets::{inputs, percentiles, scenarios};

fn kinds(set: &str) -> Vec<StrategyKind> {
    let heads: [usize; 2] = if set.starts_with('a') { [8, 16] } else { [16, 64] };
    let mut v = Vec::new();
    for n in [4, 5] {
        for head in heads {
            v.push(StrategyKind::Split { n, head });
        }
    }
    v
}

fn label(kind: StrategyKind) -> String {
    match kind {
        StrategyKind::Split { n, head } => format!("split n={n} head={head}"),
        other => other.name().to_string(),
    }
}

fn warmed(mut engine: Engine, m: usize, warm: usize) -> Engine {
    let mut out = vec![0.0; engine.n_outputs()];
    for n in 0..warm {
        engine.respond(&inputs(m, n), &mut out);
        engine.advance();
    }
    engine
}

/// Largest `bound_i / Σ_j Σ_k |v_ij[k]|` over the outputs.
fn relative(bound: &[f64], spec: &EngineSpec) -> f64 {
    let mut sum = vec![0.0; spec.n_outputs];
    for p in &spec.pairs {
        sum[p.output] += p.taps.iter().map(|v| v.abs()).sum::<f64>();
    }
    bound.iter().zip(&sum).map(|(b, s)| b / s).fold(0.0, f64::max)
}

fn report() {
    println!("split against the direct form (bounds and errors relative to Σ|v| of the output):");
    for s in scenarios() {
        let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
        let cycles = if s.spec.total_taps() < 10_000 { 20_000 } else { 3_000 };
        let direct_taps = s.spec.total_taps() as f64;
        // This bench's inputs: |F| ≤ 1.1, steps at most 0.01·m per cycle.
        let (max_input, max_step) = (1.1, 0.01 * m as f64);
        let x: Vec<Vec<f64>> = (0..cycles).map(|n| inputs(m, n)).collect();
        let mut out = vec![0.0; p];
        let mut direct = Engine::new(&s.spec).unwrap();
        let want: Vec<Vec<f64>> = x
            .iter()
            .map(|f| {
                direct.respond(f, &mut out);
                direct.advance();
                out.clone()
            })
            .collect();
        println!("{}:", s.name);
        let time = |engine: &mut Engine| {
            let mut t = Vec::with_capacity(cycles);
            let mut out = vec![0.0; p];
            let mut err = vec![0.0f64; p];
            for (f, w) in x.iter().zip(&want) {
                let t0 = Instant::now();
                engine.respond(f, &mut out);
                engine.advance();
                t.push(t0.elapsed().as_nanos() as f64);
                for (e, (a, b)) in err.iter_mut().zip(out.iter().zip(w)) {
                    *e = e.max((a - b).abs());
                }
            }
            let mean = t.iter().sum::<f64>() / t.len() as f64;
            (mean, percentiles(t), err)
        };
        let show = |what: &str,
                    work: f64,
                    bounds: Option<(f64, f64, f64)>,
                    (mean, q, _): (f64, [f64; 4], Vec<f64>)| {
            let us = |v: f64| format!("{:.2} µs", v / 1e3);
            let b = bounds.map_or(String::from("exact"), |(any, smooth, seen)| {
                format!("bound {any:.1e} (these inputs {smooth:.1e}), seen {seen:.1e}")
            });
            println!(
                "  {what:<22} work {:>5.1} %  mean {:>9} median {:>9} p99 {:>9} max {:>9} (max/mean {:.1})  {b}",
                100.0 * work / direct_taps,
                us(mean),
                us(q[1]),
                us(q[2]),
                us(q[3]),
                q[3] / mean
            );
        };
        let mut direct = Engine::new(&s.spec).unwrap();
        show("direct", direct_taps, None, time(&mut direct));
        for kind in kinds(s.name) {
            let form = match Form::prepare(Kernels::new(&s.spec).unwrap(), kind) {
                Form::Split(f) => *f,
                _ => unreachable!(),
            };
            let work = form.work_per_cycle();
            let any = relative(&form.error_bound(1.0, f64::INFINITY), &s.spec);
            let smooth = relative(&form.error_bound(max_input, max_step), &s.spec);
            let mut engine = Engine::from_form(Form::Split(Box::new(form)));
            let measured = time(&mut engine);
            let seen = relative(&measured.2, &s.spec);
            show(&label(kind), work, Some((any, smooth, seen)), measured);
        }
    }
}

/// The `continue` switch on set (b): the split completes its pending block
/// on the cycle thread (module doc); 50 switches 37 cycles apart, median.
fn switch_times() {
    let s = scenarios().swap_remove(1);
    let m = s.spec.n_inputs;
    let mut other = s.spec.clone();
    other.pairs.iter_mut().for_each(|p| p.taps.iter_mut().for_each(|v| *v *= -0.5));
    for kind in [StrategyKind::Split { n: 4, head: 16 }, StrategyKind::Split { n: 5, head: 64 }] {
        let mut forms = Form::for_configurations(&[s.spec.clone(), other.clone()], kind).unwrap();
        let mut next = forms.pop().unwrap();
        let mut engine = warmed(Engine::from_form(forms.pop().unwrap()), m, 2_000);
        let mut out = vec![0.0; s.spec.n_outputs];
        let mut times: Vec<f64> = (0..50)
            .map(|k| {
                for n in 0..37 {
                    engine.respond(&inputs(m, 37 * k + n), &mut out);
                    engine.advance();
                }
                let t0 = Instant::now();
                engine.switch_form(&mut next).unwrap();
                t0.elapsed().as_nanos() as f64
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "  {} switch_form on {}: min {:.1} µs, median {:.1} µs",
            label(kind),
            s.name,
            times[0] / 1e3,
            times[25] / 1e3
        );
    }
}

fn bench_split(c: &mut Criterion) {
    for s in scenarios() {
        let (m, p) = (s.spec.n_inputs, s.spec.n_outputs);
        let longest = s.spec.longest_per_output().into_iter().max().unwrap_or(1);
        let mut group = c.benchmark_group(format!("split_{}", s.name));
        group
            .sample_size(20)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        let mut out = vec![0.0; p];
        let mut all = vec![StrategyKind::Direct];
        all.extend(kinds(s.name));
        for kind in all {
            let mut engine = warmed(Engine::with_kind(&s.spec, kind).unwrap(), m, longest.min(2_000));
            group.bench_function(format!("cycle {}", label(kind)), |bch| {
                bch.iter_custom(|iters| {
                    let t0 = Instant::now();
                    for n in 0..iters {
                        engine.respond(&inputs(m, n as usize), &mut out);
                        engine.advance();
                    }
                    black_box(&out);
                    t0.elapsed()
                })
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_split
}

fn main() {
    if !std::env::args().any(|a| a == "--list" || a == "--test") {
        report();
        switch_times();
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
