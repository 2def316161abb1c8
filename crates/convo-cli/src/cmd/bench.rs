//! `convo bench SET [--cycles N] [--json]`: what a set costs on this machine
//! — per strategy (the direct form, the planner's choice), `respond` and
//! `advance` percentiles, the worst cycle and the cycle rate sustained with
//! 99 % of cycles on time — so a user can choose `dt` and kernel lengths
//! before flying ([`convo_engine::measure`], [`convo_engine::plan`]).

use std::path::PathBuf;

use convo_engine::measure::{measure, CycleTimes, Percentiles};
use convo_engine::{plan, CostModel, Engine, Kernels, Plan};

#[derive(clap::Args)]
pub struct Args {
    /// The set folder.
    set: PathBuf,
    /// Cycles flown per strategy (from trim).
    #[arg(long, default_value_t = 20_000)]
    cycles: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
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
    let mut runs = vec![measure(&mut Engine::from_kernels(kernels.clone()), a.cycles)];
    if chosen.choice.kind != convo_engine::StrategyKind::Direct {
        runs.push(measure(&mut Engine::from_form(chosen.prepare(kernels.clone())), a.cycles));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json(&set, &kernels, &chosen, &runs))?);
    } else {
        print!("{}", table(&set, &kernels, &chosen, &runs));
    }
    Ok(())
}

fn stats(p: &Percentiles) -> serde_json::Value {
    serde_json::json!({ "mean_ns": p.mean, "median_ns": p.median, "p99_ns": p.p99, "p999_ns": p.p999, "max_ns": p.max })
}

fn json(
    set: &convo_signatures::SignatureSet,
    k: &Kernels,
    chosen: &Plan,
    runs: &[CycleTimes],
) -> serde_json::Value {
    serde_json::json!({
        "set": set.name,
        "dt_s": set.dt,
        "pairs": k.n_pairs(),
        "taps": k.total_taps(),
        "plan": plan_json(chosen),
        "strategies": runs.iter().map(|r| serde_json::json!({
            "strategy": r.strategy,
            "cycles": r.cycles,
            "respond": stats(&r.respond),
            "advance": stats(&r.advance),
            "cycle": stats(&r.cycle),
            "sustainable_hz": r.sustainable_hz(),
            "fits_dt": r.cycle.p99 * 1e-9 < set.dt,
        })).collect::<Vec<_>>(),
    })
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

fn us(ns: f64) -> String {
    if ns < 1e4 {
        format!("{ns:.0} ns")
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

fn table(set: &convo_signatures::SignatureSet, k: &Kernels, chosen: &Plan, runs: &[CycleTimes]) -> String {
    let mut s = format!(
        "{}: {} pairs, {} taps, dt {} s ({:.0} Hz)\n{}\n",
        set.name,
        k.n_pairs(),
        k.total_taps(),
        set.dt,
        1.0 / set.dt,
        plan_line(chosen)
    );
    s += &format!(
        "{:<12} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}\n",
        "strategy",
        "resp p50",
        "resp p99",
        "adv p50",
        "adv p99",
        "cycle mean",
        "cycle p99",
        "worst",
        "sustains"
    );
    for r in runs {
        s += &format!(
            "{:<12} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9.0} Hz{}\n",
            r.strategy,
            us(r.respond.median),
            us(r.respond.p99),
            us(r.advance.median),
            us(r.advance.p99),
            us(r.cycle.mean),
            us(r.cycle.p99),
            us(r.cycle.max),
            r.sustainable_hz(),
            if r.cycle.p99 * 1e-9 < set.dt { "" } else { "  (slower than the set's dt)" }
        );
    }
    s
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
