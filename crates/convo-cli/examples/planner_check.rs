//! The planner's cost model against the machine: for each set, every
//! strategy the planner weighs (the direct form, its partitioned choice, the
//! flight's default layout, and splits), the predicted mean and worst cycle
//! ([`convo_engine::plan::cost`]) beside the measured ones (the least time of
//! every cycle over several passes, [`convo_engine::measure::least_of`]), and
//! their ratios.
//!
//! Sets: (a) the paper's application, (b) 72 × 7000 at 1 kHz (the engine's
//! benchmark sets), and any set folders given (e.g. the c172p example, built
//! by `convo build examples/c172p-100kt-3000ft.json -o c172p.set`):
//!
//! `cargo run --release -p convo-cli --example planner_check -- [SET …]`
//! (BENCHMARKS.md of convo-engine has a run).

#[path = "../../convo-engine/benches/sets/mod.rs"]
mod sets;

use convo_engine::measure::least_of;
use convo_engine::plan::{cost, Request};
use convo_engine::{plan_for, Choice, CostModel, Engine, Form, Kernels, StrategyKind};

/// Timed cycles and passes per strategy.
const CYCLES: usize = 8192;
const PASSES: usize = 3;

fn us(ns: f64) -> String {
    if ns < 1e4 {
        format!("{ns:.0} ns")
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

fn check(name: &str, kernels: &Kernels) {
    let t0 = std::time::Instant::now();
    let model = CostModel::calibrate(kernels.total_taps());
    let calibration = t0.elapsed();
    println!(
        "\n{name}: {} pairs, {} taps (+{} tail multiply-adds); calibration {:.1} ms",
        kernels.n_pairs(),
        kernels.total_taps(),
        kernels.tail_multiply_adds(),
        calibration.as_secs_f64() * 1e3
    );
    println!(
        "  model: t_tap {:.3} ns, t_bin {:.3} ns, t_cycle {:.0} ns, t_pair {:.1} ns, t_tail {:.3} ns, t_fft {}",
        model.tap_ns,
        model.bin_ns,
        model.cycle_ns,
        model.pair_ns,
        model.tail_ns,
        model.fft_ns.iter().map(|(n, t)| format!("{n}:{t:.0}")).collect::<Vec<_>>().join(" ")
    );
    let planned = plan_for(kernels, &model, &Request { tolerance: Some(0.05), ..Request::default() })
        .expect("a tolerance of 5 % is met by the direct form");
    let mut choices: Vec<Choice> = planned.considered.iter().map(|c| c.choice).collect();
    for kind in [StrategyKind::PARTITIONED, StrategyKind::Split { n: 4, head: 16 }] {
        if !choices.iter().any(|c| c.kind == kind) {
            choices.push(Choice { kind, direct_below: 0 });
        }
    }
    println!(
        "  {:<44} {:>10} {:>10} {:>6}   {:>10} {:>10} {:>6} {:>10}",
        "strategy", "pred mean", "meas mean", "ratio", "pred worst", "meas worst", "ratio", "meas p99.9"
    );
    for choice in choices {
        let c = cost(kernels, choice, &model, f64::INFINITY);
        let cycles =
            if choice.kind == StrategyKind::Direct && kernels.total_taps() > 100_000 { 1024 } else { CYCLES };
        let mut engine = Engine::from_form(Form::prepare_choice(kernels.clone(), choice));
        let m = least_of(&mut engine, cycles, PASSES);
        let what = match choice.kind {
            StrategyKind::Direct => "direct".to_string(),
            StrategyKind::Partitioned { first_block, max_block } => {
                format!("partitioned {first_block}..{max_block}, whole ≤ {}", choice.direct_below)
            }
            StrategyKind::Split { n, head } => format!("split n {n}, head {head}"),
        };
        if c.cut_pairs == 0 && choice.kind != StrategyKind::Direct {
            println!("  {what:<44} (cuts no pair: the direct form)");
            continue;
        }
        println!(
            "  {what:<44} {:>10} {:>10} {:>6.2}   {:>10} {:>10} {:>6.2} {:>10}",
            us(c.mean_ns),
            us(m.mean),
            m.mean / c.mean_ns,
            us(c.worst_ns),
            us(m.max),
            m.max / c.worst_ns,
            us(m.p999)
        );
    }
}

fn main() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at start: {}", load.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
    for s in sets::scenarios().into_iter().take(2) {
        check(s.name, &Kernels::new(&s.spec).expect("a benchmark set"));
    }
    for path in std::env::args().skip(1) {
        let set = match convo_signatures::io::load_with_notes(std::path::Path::new(&path)) {
            Ok(loaded) => loaded.set,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(1);
            }
        };
        match Kernels::new(&set.engine_spec()) {
            Ok(k) => check(&path, &k),
            Err(e) => eprintln!("{path}: the set cannot make an engine: {e}"),
        }
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("\nload average at end: {}", load.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
}
