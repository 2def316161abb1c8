//! Writes the engine benchmarks' sets to disk, for measurements made outside
//! criterion (`tools/bench/batch_vs_scipy.sh`, `convo bench`, `convo simulate`):
//! (a) the paper's application (18 pairs, 25 Hz), (b) full 6-DOF (72 × 7000
//! taps, 1 kHz), (c) long, lightly damped (52 × 15000 taps, 100 Hz) — the very
//! kernels of `crates/convo-engine/benches/sets` (included below, not copied) —
//! each as `DIR/NAME.set/` with `DIR/NAME-in.csv`, the benches' smooth,
//! never-zero inputs over `--cycles` rows (perturbations, `t = n·dt`).
//!
//! ```text
//! cargo run -p convo-signatures --example bench_sets -- DIR [--cycles N] [--only a|b|c]
//! ```
//!
//! Channels are named `in0…` and `out0…`, unit `"1"`, trim 0; every output
//! has integration order 0 (the kernels are stored as they are).

#[path = "../../convo-engine/benches/sets/mod.rs"]
mod sets;

use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};
use std::fmt::Write as _;
use std::path::PathBuf;

fn usage() -> ! {
    eprintln!("usage: bench_sets DIR [--cycles N] [--only a|b|c]");
    std::process::exit(2)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut dir: Option<PathBuf> = None;
    let mut cycles = 20_000usize;
    let mut only: Option<String> = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--cycles" => cycles = args.next().and_then(|v| v.parse().ok()).unwrap_or_else(|| usage()),
            "--only" => only = Some(args.next().unwrap_or_else(|| usage())),
            _ if dir.is_none() && !a.starts_with('-') => dir = Some(a.into()),
            _ => usage(),
        }
    }
    let dir = dir.unwrap_or_else(|| usage());
    if only.as_deref().is_some_and(|o| !["a", "b", "c"].contains(&o)) {
        usage();
    }
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("{}: {e}", dir.display());
        std::process::exit(1);
    }
    for (letter, sc) in ["a", "b", "c"].into_iter().zip(sets::scenarios()) {
        if only.as_deref().is_some_and(|o| o != letter) {
            continue;
        }
        // The cycles the benches give these sets (benches/sets `scenarios`).
        let dt = match letter {
            "a" => 0.04,
            "b" => 0.001,
            _ => 0.01,
        };
        let spec = sc.spec;
        let set = SignatureSet {
            name: sc.name.to_string(),
            dt,
            inputs: (0..spec.n_inputs).map(|j| Channel::new(format!("in{j}"), "1")).collect(),
            outputs: (0..spec.n_outputs).map(|i| Channel::new(format!("out{i}"), "1")).collect(),
            output_order: vec![0; spec.n_outputs],
            signatures: spec
                .pairs
                .into_iter()
                .map(|p| Signature { input: p.input, output: p.output, taps: p.taps })
                .collect(),
            provenance: Provenance::made_now(format!(
                "crates/convo-engine/benches/sets, set ({letter}) (examples/bench_sets.rs)"
            )),
            tail: None,
        };
        let path = dir.join(format!("{}.set", sc.name));
        if let Err(e) = io::save(&set, &path) {
            eprintln!("{e}");
            std::process::exit(1);
        }
        let mut csv = String::from("t");
        for j in 0..spec.n_inputs {
            let _ = write!(csv, ",in{j}");
        }
        csv.push('\n');
        for n in 0..cycles {
            let _ = write!(csv, "{}", n as f64 * dt);
            for v in sets::inputs(spec.n_inputs, n) {
                let _ = write!(csv, ",{v}");
            }
            csv.push('\n');
        }
        let input = dir.join(format!("{}-in.csv", sc.name));
        if let Err(e) = std::fs::write(&input, csv) {
            eprintln!("{}: {e}", input.display());
            std::process::exit(1);
        }
        println!(
            "{} ({} pairs, {} taps, dt {dt} s), {} ({cycles} rows)",
            path.display(),
            set.signatures.len(),
            set.signatures.iter().map(|s| s.taps.len()).sum::<usize>(),
            input.display()
        );
    }
}
