//! What the partitioned schedule's items cost on this machine: the
//! calibration ([`convo_engine::PartitionedForm::calibrate`]) of set (b),
//! 72 × 7000 at 1 kHz, for a layout, per level and kind of item, in ns per
//! estimated unit.
//!
//! `cargo run --release -p convo-engine --example schedule_costs [FIRST_BLOCK MAX_BLOCK]`
//! (default 32 1024).

#[path = "../benches/sets/mod.rs"]
mod sets;

use std::time::Instant;

use convo_engine::{Form, Kernels, StrategyKind, CALIBRATION_BUDGET};

const KINDS: [&str; 7] = ["forward", "fwd stage", "1st chunk", "products", "inverse", "inv stage", "add out"];

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (first_block, max_block) = match args[..] {
        [a, b, ..] => (a, b),
        _ => (32, 1024),
    };
    let set = sets::scenarios().swap_remove(1);
    let kernels = Kernels::new(&set.spec).expect("set (b) is valid");
    let kind = StrategyKind::Partitioned { first_block, max_block };
    let Form::Partitioned(form) = Form::prepare(kernels, kind) else { unreachable!("a partitioned form") };
    let t0 = Instant::now();
    let costs = form.calibrate(CALIBRATION_BUDGET);
    let took = t0.elapsed();
    println!(
        "{}, blocks {first_block}..{max_block}: {} items timed in {:.1} ms, {:.3} ns per estimated unit",
        set.name,
        costs.timed(),
        took.as_secs_f64() * 1e3,
        costs.ns_per_unit()
    );
    println!("ns per estimated unit (factor × mean; a kind a level has none of shows the level's median):");
    println!("  block {}", KINDS.map(|k| format!("{k:>10}")).join(""));
    for (block, factors) in costs.factors() {
        let ns = factors.map(|f| format!("{:>10.3}", f * costs.ns_per_unit()));
        println!("  {block:>5} {}", ns.join(""));
    }
}
