//! `convo bench SET [--cycles N] [--strategy auto|direct|partitioned|split]
//! [--json]`: what a set costs on this machine, so a user can choose `dt` and
//! kernel lengths before flying ([`convo_engine::measure`]).
//!
//! The set is prepared exactly as `convo fly` prepares it for the flight
//! configuration's `[engine] strategy` of the same name
//! ([`convo_flight::switch::Library::with_engine`]): `auto` is the planner's
//! choice ([`convo_engine::plan`], calibrated on this machine), flown beside
//! the direct form as a reference; a forced strategy is flown alone. Each is
//! flown from trim for `--cycles` cycles with `respond` and `advance` timed
//! alone, every cycle; the report gives for `respond`, `advance` and the whole
//! cycle the median, mean, p99, p99.9 and worst, and the cycle rate sustained
//! with 99 % of cycles on time (`1 / p99`).

use std::path::PathBuf;

use convo_engine::measure::{measure, CycleTimes, Percentiles};
use convo_engine::{plan, CostModel, Engine, Kernels, Plan};
use convo_flight::config::{ConfigError, EngineConfig};
use convo_flight::switch::Library;
use convo_flight::{EngineStrategy, FlightError};

#[derive(clap::Args)]
pub struct Args {
    /// The set folder.
    set: PathBuf,
    /// Cycles flown per strategy (from trim).
    #[arg(long, default_value_t = 20_000)]
    cycles: usize,
    /// The strategy flown, named as the flight configuration's `[engine] strategy`:
    /// `auto` is the planner's choice (with the direct form beside it for reference).
    #[arg(long, value_enum, default_value_t = Strategy::Auto)]
    strategy: Strategy,
    /// `--strategy split`: cycles per block of the slow tail (the flight configuration's `split_n`).
    #[arg(long, default_value_t = EngineConfig::default().split_n)]
    split_n: usize,
    /// `--strategy split`: taps of the fast head, folded every cycle (the flight configuration's `split_head`).
    #[arg(long, default_value_t = EngineConfig::default().split_head)]
    split_head: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// `--strategy`: the flight configuration's `[engine] strategy` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Strategy {
    Auto,
    Direct,
    Partitioned,
    Split,
}

impl Strategy {
    fn engine(self) -> EngineStrategy {
        match self {
            Strategy::Auto => EngineStrategy::Auto,
            Strategy::Direct => EngineStrategy::Direct,
            Strategy::Partitioned => EngineStrategy::Partitioned,
            Strategy::Split => EngineStrategy::Split,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Strategy::Auto => "auto",
            Strategy::Direct => "direct",
            Strategy::Partitioned => "partitioned",
            Strategy::Split => "split",
        }
    }
}

/// The most cycles one run may ask for (each keeps three timings).
const MAX_CYCLES: usize = 10_000_000;

pub fn run(a: Args) -> super::Result {
    if a.cycles == 0 || a.cycles > MAX_CYCLES {
        return Err(format!("--cycles {}: give between 1 and {MAX_CYCLES} cycles", a.cycles).into());
    }
    let loaded = convo_signatures::io::load_with_notes(&a.set)?;
    for n in &loaded.notes {
        eprintln!("note: {n}");
    }
    let set = loaded.set;
    let kernels = Kernels::new(&set.engine_spec())
        .map_err(|e| format!("{}: the set cannot make an engine: {e}", a.set.display()))?;
    let chosen = plan(&kernels, &CostModel::calibrate(kernels.total_taps()));
    let engine = EngineConfig { strategy: a.strategy.engine(), split_n: a.split_n, split_head: a.split_head };
    let library =
        Library::with_engine(vec![(set.name.clone(), set.clone())], engine).map_err(|e| match e {
            FlightError::Config(ConfigError::Invalid { key, why }) if key.starts_with("engine.split_") => {
                format!("--{}: {why}", key["engine.".len()..].replace('_', "-"))
            }
            e => format!("{}: the set cannot be flown: {e}", a.set.display()),
        })?;
    let flown = Engine::from_form(library.form(0).clone());
    let mut runs = Vec::new();
    if a.strategy == Strategy::Auto && flown.strategy_name() != "direct" {
        runs.push(measure(&mut Engine::from_kernels(kernels.clone()), a.cycles));
    }
    let mut flown = flown;
    runs.push(measure(&mut flown, a.cycles));
    let report = Report { set: &set, kernels: &kernels, chosen: &chosen, requested: a.strategy, runs: &runs };
    let text = if a.json { serde_json::to_string_pretty(&report.json())? + "\n" } else { report.table() };
    // Written, not printed: a closed pipe (`| head`) is an error, not a panic.
    std::io::Write::write_all(&mut std::io::stdout().lock(), text.as_bytes())
        .map_err(|e| format!("writing the report to standard output: {e}"))?;
    Ok(())
}

/// What one run measured, for the table and the JSON; the flown strategy is the last run.
struct Report<'a> {
    set: &'a convo_signatures::SignatureSet,
    kernels: &'a Kernels,
    chosen: &'a Plan,
    requested: Strategy,
    runs: &'a [CycleTimes],
}

fn stats(p: &Percentiles) -> serde_json::Value {
    serde_json::json!({ "median_ns": p.median, "mean_ns": p.mean, "p99_ns": p.p99, "p999_ns": p.p999, "max_ns": p.max })
}

/// Cycles per second on average (as fast as possible).
fn mean_hz(r: &CycleTimes) -> f64 {
    1e9 / r.cycle.mean.max(1.0)
}

impl Report<'_> {
    fn flown(&self) -> &CycleTimes {
        self.runs.last().expect("at least one run")
    }

    fn fits(&self, r: &CycleTimes) -> bool {
        r.cycle.p99 * 1e-9 < self.set.dt
    }

    fn json(&self) -> serde_json::Value {
        let (set, k) = (self.set, self.kernels);
        serde_json::json!({
            "set": set.name,
            "dt_s": set.dt,
            "pairs": k.n_pairs(),
            "taps": k.total_taps(),
            "requested": self.requested.name(),
            "flown": self.flown().strategy,
            "plan": plan_json(self.chosen),
            "strategies": self.runs.iter().map(|r| serde_json::json!({
                "strategy": r.strategy,
                "cycles": r.cycles,
                "respond": stats(&r.respond),
                "advance": stats(&r.advance),
                "cycle": stats(&r.cycle),
                "sustainable_hz": r.sustainable_hz(),
                "mean_hz": mean_hz(r),
                "fits_dt": self.fits(r),
            })).collect::<Vec<_>>(),
        })
    }

    fn table(&self) -> String {
        let (set, k) = (self.set, self.kernels);
        let mut s = format!(
            "{}: {} pairs, {} taps, dt {} s ({:.0} Hz)\n{}\n",
            set.name,
            k.n_pairs(),
            k.total_taps(),
            set.dt,
            1.0 / set.dt,
            plan_line(self.chosen)
        );
        for r in self.runs {
            let why = match (self.requested, std::ptr::eq(r, self.flown())) {
                (Strategy::Auto, true) => "the planner's choice",
                (Strategy::Auto, false) => "the paper's direct form, for reference",
                _ => "forced by --strategy",
            };
            s += &format!(
                "\n{} ({why}), {} cycles from trim:\n{:<10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
                r.strategy, r.cycles, "", "median", "mean", "p99", "p99.9", "worst"
            );
            for (phase, p) in [("respond", &r.respond), ("advance", &r.advance), ("cycle", &r.cycle)] {
                s += &format!(
                    "{phase:<10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
                    us(p.median),
                    us(p.mean),
                    us(p.p99),
                    us(p.p999),
                    us(p.max)
                );
            }
            s += &format!(
                "sustains {:.0} Hz with 99 % of cycles on time ({:.0} Hz on average); the set's dt asks {:.0} Hz{}\n",
                r.sustainable_hz(),
                mean_hz(r),
                1.0 / set.dt,
                if self.fits(r) { "" } else { ": slower than the set's dt" }
            );
        }
        s
    }
}

fn us(ns: f64) -> String {
    if ns < 1e4 {
        format!("{ns:.0} ns")
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

/// The plan as JSON (shared with `convo inspect --json`, should it come).
pub fn plan_json(p: &Plan) -> serde_json::Value {
    serde_json::json!({
        "strategy": p.choice.kind.name(),
        "kind": format!("{:?}", p.choice.kind),
        "direct_below": p.choice.direct_below,
        "predicted_mean_ns": p.mean_ns,
        "predicted_worst_ns": p.worst_ns,
        "direct_predicted_ns": p.direct_ns,
        "direct_pairs": p.direct_pairs,
        "partitioned_pairs": p.partitioned_pairs,
        "rounding_bound": p.rounding_bound,
        "considered": p.considered.iter().map(|c| serde_json::json!({
            "strategy": c.choice.kind.name(),
            "kind": format!("{:?}", c.choice.kind),
            "direct_below": c.choice.direct_below,
            "predicted_mean_ns": c.mean_ns,
            "predicted_worst_ns": c.worst_ns,
            "rounding_bound": c.rounding_bound,
            "rejected": c.rejected,
        })).collect::<Vec<_>>(),
    })
}

/// The strategy of a plan or candidate in words.
fn described(
    kind: convo_engine::StrategyKind,
    layout: Option<&convo_engine::Layout>,
    direct_below: usize,
) -> String {
    match (kind, layout) {
        (convo_engine::StrategyKind::Partitioned { .. }, Some(l)) => format!(
            "partitioned (head {} taps, blocks {}; pairs up to {} taps whole in the direct form)",
            l.head(),
            l.levels().iter().map(|v| format!("{}×{}", v.segments, v.block)).collect::<Vec<_>>().join(" "),
            direct_below.max(l.head()),
        ),
        (convo_engine::StrategyKind::Split { n, head }, _) => format!(
            "split (the paper's two-speed split: head {head} taps every cycle, the tail every {n} cycles; not exact)"
        ),
        _ => "direct (every tap folded every cycle)".to_string(),
    }
}

/// The plan (also printed by `convo inspect`): a `plan:` line, then one
/// line per strategy considered with its predicted cost per cycle and
/// rounding bound, and why it was not chosen.
pub fn plan_line(p: &Plan) -> String {
    // A split's bound of what it approximates, besides the rounding.
    let approx = |e: f64| if e > 0.0 { format!(", error bound {e:.1e}") } else { String::new() };
    let mut s = format!(
        "plan: {}{} ({} direct, {} {} pairs); predicted {} per cycle (worst {}), direct form {}; rounding bound {:.1e}{} of Σ|v|·max|F|",
        if p.forced { "forced " } else { "" },
        described(p.choice.kind, p.layout.as_ref(), p.choice.direct_below),
        p.direct_pairs,
        p.partitioned_pairs,
        if matches!(p.choice.kind, convo_engine::StrategyKind::Split { .. }) { "split" } else { "partitioned" },
        us(p.mean_ns),
        us(p.worst_ns),
        us(p.direct_ns),
        p.rounding_bound,
        approx(p.error_bound)
    );
    for c in &p.considered {
        s += &format!(
            "\n  considered: {}: {} per cycle (worst {}), rounding bound {:.1e}{}; {}",
            described(c.choice.kind, c.layout.as_ref(), c.choice.direct_below),
            us(c.mean_ns),
            us(c.worst_ns),
            c.rounding_bound,
            approx(c.error_bound),
            c.rejected.map_or("chosen".to_string(), |r| format!("not chosen: {r}"))
        );
    }
    s
}
