//! `convo inspect SET [--tol X] [--strategy NAME]`: what is in a set and
//! what it costs per cycle, and the strategy the planner chooses for it on
//! this machine (`plan:` line, [`convo_engine::plan`]): with `--tol` the
//! two-speed split is considered too, within that error; with `--strategy`
//! the plan is the one a flight configuration's `[engine] strategy` forces.

use std::path::PathBuf;

use convo_engine::plan::Request;
use convo_flight::config::{EngineConfig, EngineStrategy};

#[derive(clap::Args)]
pub struct Args {
    /// The set folder.
    set: PathBuf,
    /// The error allowed per output, relative to Σ|v|·max|F| (the sum of
    /// its kernels' magnitudes times the largest input), rounding included:
    /// the two-speed split is then considered, and no strategy beyond it chosen.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    tol: Option<f64>,
    /// Force a strategy as `[engine] strategy` does: auto (the planner),
    /// direct, partitioned (head 64, blocks 32 to 1024) or split.
    #[arg(long, value_name = "NAME", value_parser = ["auto", "direct", "partitioned", "split"])]
    strategy: Option<String>,
    /// The forced split's cycles per block (`[engine] split_n`).
    #[arg(long, value_name = "N", default_value_t = EngineConfig::default().split_n)]
    split_n: usize,
    /// The forced split's head taps (`[engine] split_head`, at least --split-n).
    #[arg(long, value_name = "H", default_value_t = EngineConfig::default().split_head)]
    split_head: usize,
}

pub fn run(a: Args) -> super::Result {
    let request = request(&a)?;
    let loaded = convo_signatures::io::load_with_notes(&a.set)?;
    for n in &loaded.notes {
        eprintln!("note: {n}");
    }
    // The planner's choice for the set on this machine (its cost model is
    // calibrated here), made before anything is printed so that a request
    // no strategy meets is an error alone.
    let plan = match convo_engine::Kernels::new(&loaded.set.engine_spec()) {
        Ok(kernels) => {
            let model = convo_engine::CostModel::calibrate(kernels.total_taps());
            Some(convo_engine::plan_for(&kernels, &model, &request).map_err(|e| match a.tol {
                Some(t) => format!("--tol {t:e}: {e}"),
                None => e.to_string(),
            })?)
        }
        // A set no engine flies has no plan; asked for one, say why.
        Err(e) if a.tol.is_some() || a.strategy.is_some() => {
            return Err(
                format!("{}: the set cannot make an engine, so it has no plan: {e}", a.set.display()).into()
            )
        }
        Err(_) => None,
    };
    print!("{}", convo_signatures::inspect::inspect(&loaded.set).render());
    let Some(plan) = plan else { return Ok(()) };
    println!("{}", super::bench::plan_line(&plan));
    if let Some(t) = a.tol {
        let within = if plan.bound() <= t { "within it" } else { "BEYOND it (the strategy is forced)" };
        let parts = if plan.error_bound > 0.0 {
            format!("rounding {:.1e} + approximation {:.1e}", plan.rounding_bound, plan.error_bound)
        } else {
            "rounding only: the strategy is exact".to_string()
        };
        println!(
            "tolerance: {t:.1e} of Σ|v|·max|F|; the plan's bound {:.1e} ({parts}) is {within}",
            plan.bound()
        );
    }
    Ok(())
}

/// The request the options make, checked (errors name the option).
fn request(a: &Args) -> Result<Request, String> {
    if let Some(t) = a.tol {
        if !(t.is_finite() && t > 0.0) {
            return Err(format!(
                "--tol {t}: give a positive error bound relative to Σ|v|·max|F| of each output (e.g. 1e-3)"
            ));
        }
    }
    let strategy = match a.strategy.as_deref() {
        None | Some("auto") => EngineStrategy::Auto,
        Some("direct") => EngineStrategy::Direct,
        Some("partitioned") => EngineStrategy::Partitioned,
        Some(_) => EngineStrategy::Split,
    };
    if strategy == EngineStrategy::Split {
        if !(1..=64).contains(&a.split_n) {
            return Err(format!(
                "--split-n {}: give 1 to 64 cycles per block (the paper uses 4 or 5)",
                a.split_n
            ));
        }
        if !(a.split_n..=1 << 20).contains(&a.split_head) {
            return Err(format!(
                "--split-head {}: give at least --split-n = {} and at most 1048576 taps",
                a.split_head, a.split_n
            ));
        }
    }
    let engine = EngineConfig { strategy, split_n: a.split_n, split_head: a.split_head };
    Ok(Request { tolerance: a.tol, max_step: f64::INFINITY, force: engine.forced() })
}
