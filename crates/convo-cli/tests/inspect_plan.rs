//! `convo inspect SET --tol X --strategy NAME` through the binary, as a user
//! types them: the plan within a tolerance (the two-speed split considered
//! and shown with its bound), a forced strategy's plan, the split's bound
//! against the paper's formula computed here from the set's kernels, and
//! bad values refused naming the option.

use std::path::Path;
use std::process::Command;

fn convo(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

/// A lightly damped oscillator (ω = 2 rad/s, ζ = 0.1) driven by two inputs,
/// two outputs of order 0: long, smooth FIR kernels (`--tail none`).
const MODEL: &str = r#"{
  "name": "oscillator",
  "inputs": [{"name": "stick", "unit": "in"}, {"name": "pedal", "unit": "in"}],
  "outputs": [{"name": "x", "unit": "ft"}, {"name": "v", "unit": "ft/s"}],
  "states": ["x", "v"],
  "a": [[0.0, 1.0], [-4.0, -0.4]],
  "b": [[0.0, 0.0], [1.0, 0.5]],
  "c": [[1.0, 0.0], [0.0, 1.0]],
  "d": [[0.0, 0.0], [0.0, 0.0]]
}"#;

fn built() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("osc.json"), MODEL).unwrap();
    let (ok, text) =
        convo(dir.path(), &["build", "osc.json", "--dt", "0.05", "--tail", "none", "-o", "osc.set"]);
    assert!(ok, "{text}");
    dir
}

/// The number after `key` on `line` (`1.2e-3`-like).
fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("no {key} in {line}")) + key.len()..];
    let end = rest.find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c))).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|_| panic!("no number after {key} in {line}"))
}

/// The split's guaranteed bound (convo_engine::split, module doc), written
/// here from the set's stored kernels: per output, over the pairs longer than
/// `h + n`, `(n/2)·Σ_{k≥h} |v[k+1] − v[k]|` (`v[L] = 0`), over `Σ|v|` of all
/// its pairs; the largest over the outputs.
fn split_bound(set: &Path, n: usize, h: usize) -> f64 {
    let spec = convo_signatures::io::load(set).unwrap().engine_spec();
    (0..spec.n_outputs)
        .map(|i| {
            let pairs = spec.pairs.iter().filter(|p| p.output == i);
            let scale: f64 = pairs.clone().map(|p| p.taps.iter().map(|v| v.abs()).sum::<f64>()).sum();
            let bound: f64 = pairs
                .filter(|p| p.taps.len() > h + n)
                .map(|p| {
                    let v = &p.taps;
                    let tv: f64 =
                        (h..v.len()).map(|k| (v.get(k + 1).copied().unwrap_or(0.0) - v[k]).abs()).sum();
                    n as f64 / 2.0 * tv
                })
                .sum();
            bound / scale
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_tolerance_brings_in_the_split_with_its_bound_and_is_honoured() {
    let dir = built();
    let d = dir.path();
    let (ok, text) = convo(d, &["inspect", "osc.set", "--tol", "0.5"]);
    assert!(ok, "{text}");
    let split = text.lines().find(|l| l.contains("considered: split")).unwrap_or_else(|| panic!("{text}"));
    assert!(split.contains("per cycle") && split.contains("error bound"), "{split}");
    let plan = text.lines().find(|l| l.starts_with("plan: ")).unwrap();
    let tolerance = text.lines().find(|l| l.starts_with("tolerance: ")).unwrap_or_else(|| panic!("{text}"));
    // The chosen plan's bound is within what was allowed, whichever it is.
    let bound = number_after(tolerance, "the plan's bound ");
    assert!(bound <= 0.5 && tolerance.ends_with("within it"), "{tolerance}");
    if plan.starts_with("plan: split") {
        assert!(split.ends_with("chosen") && number_after(plan, "error bound ") <= 0.5, "{text}");
    }
    // Without a tolerance only the exact strategies are considered.
    let (ok, exact) = convo(d, &["inspect", "osc.set"]);
    assert!(ok && exact.contains("plan: ") && !exact.contains("considered: split"), "{exact}");
    // Tighter than any split (and than rounding): refused, naming the option.
    let (ok, msg) = convo(d, &["inspect", "osc.set", "--tol", "1e-30"]);
    assert!(!ok && msg.contains("--tol 1e-30") && msg.contains("allow at least"), "{msg}");
    assert!(!msg.contains("plan: ") && !msg.contains("panicked"), "an error alone: {msg}");
}

#[test]
fn a_forced_strategy_is_the_plan_with_its_cost_and_bound() {
    let dir = built();
    let d = dir.path();
    let (ok, text) = convo(d, &["inspect", "osc.set", "--strategy", "split", "--tol", "1e-12"]);
    assert!(ok, "{text}");
    let plan = text.lines().find(|l| l.starts_with("plan: ")).unwrap();
    assert!(
        plan.starts_with("plan: forced split")
            && plan.contains("head 16 taps")
            && plan.contains("every 4 cycles"),
        "{plan}"
    );
    assert!(plan.contains("per cycle (worst "), "{plan}");
    // Its bound is the paper's split bound of these kernels (to the 2 digits printed).
    let (printed, want) = (number_after(plan, "error bound "), split_bound(&d.join("osc.set"), 4, 16));
    assert!(want > 1e-12 && (printed - want).abs() <= 0.051 * want, "printed {printed}, formula {want}");
    // Forced beyond the tolerance: used, and said so.
    assert!(text.lines().any(|l| l.starts_with("tolerance: ") && l.contains("BEYOND")), "{text}");
    let (ok, text) =
        convo(d, &["inspect", "osc.set", "--strategy", "split", "--split-n", "5", "--split-head", "32"]);
    let plan = text.lines().find(|l| l.starts_with("plan: ")).unwrap_or_default();
    assert!(ok && plan.contains("head 32 taps") && plan.contains("every 5 cycles"), "{text}");
    let want = split_bound(&d.join("osc.set"), 5, 32);
    assert!((number_after(plan, "error bound ") - want).abs() <= 0.051 * want, "{plan} vs {want}");
    for (name, want) in
        [("direct", "plan: forced direct"), ("partitioned", "plan: forced partitioned (head 64 taps")]
    {
        let (ok, text) = convo(d, &["inspect", "osc.set", "--strategy", name]);
        let plan = text.lines().find(|l| l.starts_with("plan: ")).unwrap_or_default();
        assert!(ok && plan.starts_with(want) && plan.contains("rounding bound"), "{name}: {text}");
        assert!(!plan.contains("error bound"), "{name} is exact: {plan}");
    }
    let (ok, text) = convo(d, &["inspect", "osc.set", "--strategy", "auto"]);
    assert!(ok && text.contains("plan: ") && !text.contains("plan: forced"), "{text}");
}

#[test]
fn bad_values_are_refused_naming_the_option() {
    let dir = built();
    let d = dir.path();
    for (args, option) in [
        (&["--tol", "0"][..], "--tol 0"),
        (&["--tol", "-1"][..], "--tol -1"),
        (&["--tol", "nan"][..], "--tol NaN"),
        (&["--tol", "inf"][..], "--tol inf"),
        (&["--tol", "tight"][..], "--tol"),
        (&["--strategy", "fastest"][..], "--strategy"),
        (&["--strategy", "split", "--split-n", "0"][..], "--split-n 0"),
        (&["--strategy", "split", "--split-n", "65", "--split-head", "100"][..], "--split-n 65"),
        (&["--strategy", "split", "--split-n", "8", "--split-head", "4"][..], "--split-head 4"),
    ] {
        let mut all = vec!["inspect", "osc.set"];
        all.extend_from_slice(args);
        let (ok, msg) = convo(d, &all);
        assert!(!ok && msg.contains(option) && !msg.contains("panicked"), "{args:?}: {msg}");
        assert!(!msg.contains("plan: "), "{args:?}: nothing printed but the error: {msg}");
    }
    let (ok, msg) = convo(d, &["inspect", "osc.set", "--strategy", "fastest"]);
    assert!(!ok && msg.contains("possible values") && msg.contains("split"), "{msg}");
}
