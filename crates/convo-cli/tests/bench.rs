//! `convo bench` through the binary: every `--strategy` flies the strategy it
//! names (the one reported), the JSON parses and its figures are consistent
//! with one another (order statistics in order, a cycle the sum of its
//! `respond` and `advance`, the rates the inverses of the times), and bad
//! options are refused by name.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn convo(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), stdout.into_owned(), stderr.into_owned())
}

/// A lag with feedthrough and an integrator, built without a modal tail so
/// that its kernels are long FIR kernels (every strategy has work to do).
const MODEL: &str = r#"{
  "name": "lag",
  "inputs": [{"name": "stick", "unit": "in"}, {"name": "pedal", "unit": "in"}],
  "outputs": [{"name": "y", "unit": "ft/s"}, {"name": "z", "unit": "ft"}],
  "states": ["x", "z"],
  "a": [[-2.0, 0.0], [1.0, 0.0]],
  "b": [[3.0, 1.0], [0.0, 0.5]],
  "c": [[1.0, 0.0], [0.0, 1.0]],
  "d": [[0.5, 0.0], [0.0, 0.0]]
}"#;

fn built() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("lag.json"), MODEL).unwrap();
    let (ok, out, err) =
        convo(dir.path(), &["build", "lag.json", "--dt", "0.01", "--tail", "none", "-o", "my.set"]);
    assert!(ok, "{out}{err}");
    dir
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// The consistency of one measured strategy (module doc).
fn check_run(run: &Value, cycles: u64, dt: f64) {
    assert_eq!(run["cycles"].as_u64(), Some(cycles), "{run}");
    for phase in ["respond", "advance", "cycle"] {
        let p = &run[phase];
        let (median, mean, p99, p999, max) =
            (f(p, "median_ns"), f(p, "mean_ns"), f(p, "p99_ns"), f(p, "p999_ns"), f(p, "max_ns"));
        assert!(median > 0.0 && median <= p99 && p99 <= p999 && p999 <= max, "{phase}: {p}");
        assert!(mean > 0.0 && mean <= max, "{phase}: {p}");
    }
    // Every cycle is timed as respond then advance, in whole ns: the means add up.
    let mean = |phase: &str| f(&run[phase], "mean_ns");
    assert!((mean("cycle") - mean("respond") - mean("advance")).abs() <= 1e-9 * mean("cycle"), "{run}");
    // Nor can a cycle's worst exceed its two phases' worsts together.
    assert!(
        f(&run["cycle"], "max_ns") <= f(&run["respond"], "max_ns") + f(&run["advance"], "max_ns"),
        "{run}"
    );
    let p99 = f(&run["cycle"], "p99_ns");
    assert!((f(run, "sustainable_hz") - 1e9 / p99).abs() <= 1e-9 * f(run, "sustainable_hz"), "{run}");
    assert!((f(run, "mean_hz") - 1e9 / mean("cycle")).abs() <= 1e-9 * f(run, "mean_hz"), "{run}");
    assert_eq!(run["fits_dt"].as_bool(), Some(p99 * 1e-9 < dt), "{run}");
}

#[test]
fn each_strategy_flown_is_the_one_reported_and_its_figures_agree() {
    let dir = built();
    let d = dir.path();
    for strategy in ["direct", "partitioned", "split"] {
        let (ok, out, err) =
            convo(d, &["bench", "my.set", "--cycles", "400", "--strategy", strategy, "--json"]);
        assert!(ok, "{strategy}: {out}{err}");
        let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{strategy}: {e}:\n{out}"));
        assert_eq!(v["requested"], strategy, "{v}");
        assert_eq!(v["flown"], strategy, "{v}");
        let runs = v["strategies"].as_array().unwrap();
        assert_eq!(runs.len(), 1, "a forced strategy is flown alone: {v}");
        assert_eq!(runs[0]["strategy"], strategy, "{v}");
        check_run(&runs[0], 400, f(&v, "dt_s"));
        let (ok, table, err) = convo(d, &["bench", "my.set", "--cycles", "100", "--strategy", strategy]);
        assert!(ok, "{table}{err}");
        assert!(table.contains(&format!("\n{strategy} (forced by --strategy), 100 cycles")), "{table}");
        for row in ["respond ", "advance ", "cycle "] {
            let line =
                table.lines().find(|l| l.starts_with(row)).unwrap_or_else(|| panic!("no {row}row:\n{table}"));
            assert_eq!(line.split_whitespace().count(), 11, "{row}: median, mean, p99, p99.9, worst: {line}");
        }
    }
}

#[test]
fn auto_flies_the_planners_choice_beside_the_direct_form() {
    let dir = built();
    let (ok, out, err) = convo(dir.path(), &["bench", "my.set", "--cycles", "300", "--json"]);
    assert!(ok, "{out}{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["requested"], "auto");
    let planned = v["plan"]["strategy"].as_str().unwrap();
    assert_eq!(v["flown"], planned, "{v}");
    let runs = v["strategies"].as_array().unwrap();
    assert_eq!(runs.last().unwrap()["strategy"], planned, "{v}");
    assert_eq!(runs[0]["strategy"], "direct", "the direct form first, for reference: {v}");
    assert_eq!(runs.len(), if planned == "direct" { 1 } else { 2 }, "{v}");
    for run in runs {
        check_run(run, 300, f(&v, "dt_s"));
    }
}

#[test]
fn bad_options_are_refused_by_name() {
    let dir = built();
    let d = dir.path();
    let (ok, _, err) = convo(d, &["bench", "my.set", "--strategy", "fastest"]);
    assert!(!ok && err.contains("--strategy") && err.contains("fastest"), "{err}");
    for name in ["auto", "direct", "partitioned", "split"] {
        assert!(err.contains(name), "the error lists the strategies: {err}");
    }
    let (ok, _, err) = convo(d, &["bench", "my.set", "--strategy", "split", "--split-n", "0"]);
    assert!(!ok && err.contains("--split-n") && err.contains("got 0") && !err.contains("panicked"), "{err}");
    let (ok, _, err) =
        convo(d, &["bench", "my.set", "--strategy", "split", "--split-n", "8", "--split-head", "4"]);
    assert!(!ok && err.contains("--split-head") && err.contains("at least split_n = 8"), "{err}");
    let (ok, _, err) = convo(d, &["bench", "my.set", "--cycles", "0"]);
    assert!(!ok && err.contains("--cycles 0"), "{err}");
}
