//! `convo build`, `convo inspect` and `convo simulate` end to end through the
//! binary, as a user types them: the response of a model with feedthrough and
//! an integrator against its analytic step response, and bad input refused
//! with nothing written.

use std::path::Path;
use std::process::Command;

fn convo(dir: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

/// `ẋ = −a·x + b·u`, `ż = x`; outputs `y = x + d·u` (a lag with feedthrough)
/// and `z` (its integral: a heading-like output that never settles).
const A: f64 = 2.0;
const B: f64 = 3.0;
const D: f64 = 0.5;
const MODEL: &str = r#"{
  "name": "lag",
  "inputs": [{"name": "stick", "unit": "in"}],
  "outputs": [{"name": "y", "unit": "ft/s"}, {"name": "z", "unit": "ft"}],
  "states": ["x", "z"],
  "a": [[-2.0, 0.0], [1.0, 0.0]],
  "b": [[3.0], [0.0]],
  "c": [[1.0, 0.0], [0.0, 1.0]],
  "d": [[0.5], [0.0]]
}"#;

/// The step response of `y` and `z` at time `t`, analytically.
fn step(t: f64) -> (f64, f64) {
    let x = B / A * (1.0 - (-A * t).exp());
    (x + D, B / A * (t - (1.0 - (-A * t).exp()) / A))
}

/// Everything in `dir` (names), sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn build_inspect_simulate_give_the_exact_response() {
    // FIR kernels alone (z integrated once), and the default: FIR heads and an
    // exact modal tail (the integrator a pole at one, every output order 0).
    build_inspect_simulate(&["--tail", "none"], "stick->z", "1");
    build_inspect_simulate(&[], "stick->z*", "0");
}

fn build_inspect_simulate(tail: &[&str], z_pair: &str, z_order: &str) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("lag.json"), MODEL).unwrap();
    let mut args = vec!["build", "lag.json", "--dt", "0.02", "-o", "my.set"];
    args.extend_from_slice(tail);
    let (ok, text) = convo(d, &args);
    assert!(ok, "{text}");
    assert!(!text.contains("warning"), "an exact integrator is no warning: {text}");

    let (ok, table) = convo(d, &["inspect", "my.set"]);
    assert!(ok, "{table}");
    for want in
        ["stick->y", "stick->z", "taps", "seconds", "order", "peak", "final", "bytes", "MAC/cycle", "total"]
    {
        assert!(table.contains(want), "inspect lacks {want}:\n{table}");
    }
    let z_line = table.lines().find(|l| l.starts_with("stick->z")).unwrap();
    assert_eq!(z_line.split_whitespace().next(), Some(z_pair), "{table}");
    assert!(z_line.split_whitespace().nth(3) == Some(z_order), "z's order is {z_order}: {z_line}");

    // A unit step held from cycle 0; 'stick' is the only input.
    let n = 400;
    let mut input = String::from("t,stick\n");
    for k in 0..n {
        input.push_str(&format!("{:?},1\n", k as f64 * 0.02));
    }
    std::fs::write(d.join("stick.csv"), input).unwrap();
    let (ok, text) =
        convo(d, &["simulate", "--set", "my.set", "--input", "stick.csv", "--output", "response.csv"]);
    assert!(ok, "{text}");
    let out = std::fs::read_to_string(d.join("response.csv")).unwrap();
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,y,z"));
    let mut rows = 0;
    for (k, line) in lines.enumerate() {
        let c: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        // Row N: t = N·dt, the response at the end of cycle N, time (N+1)·dt.
        let (y, z) = step((k + 1) as f64 * 0.02);
        assert!((c[0] - k as f64 * 0.02).abs() < 1e-12, "row {k}: t = {}", c[0]);
        assert!((c[1] - y).abs() <= 1e-9 * 2.0, "row {k}: y = {} want {y}", c[1]);
        assert!((c[2] - z).abs() <= 1e-9 * 12.0, "row {k}: z = {} want {z}", c[2]);
        rows += 1;
    }
    assert_eq!(rows, n);
}

#[test]
fn a_bad_model_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (MODEL.replace("[1.0, 0.0]]", "[1.0]]"), "matrix `a` row 2 has 1 entries but needs 2"),
        (MODEL.replace("[[3.0], [0.0]]", "[[3.0], [0.0], [1.0]]"), "matrix `b` has 3 rows but needs 2"),
        (MODEL.replace("-2.0", "1e999"), "line 6, column"),
        (MODEL.replace("\"name\": \"lag\",", "\"name\": \"lag\", \"colour\": 1,"), "unknown field `colour`"),
        (MODEL.replace("[\"x\", \"z\"]", "[\"x\", \"x\"]"), "state name `x` appears twice"),
        (MODEL.replace("-2.0", "0.05"), "is divergent"),
        (MODEL.replace("[[-2.0, 0.0], [1.0, 0.0]]", "[[0.0, 2.0], [-2.0, 0.0]]"), "does not settle"),
    ];
    for (text, want) in cases {
        std::fs::write(d.join("bad.json"), &text).unwrap();
        let (ok, msg) = convo(d, &["build", "bad.json", "--dt", "0.02", "-o", "bad.set"]);
        assert!(!ok && msg.contains("bad.json") && msg.contains(want), "want {want:?} in: {msg}");
        assert!(!msg.contains("panicked"), "{msg}");
        assert_eq!(listing(d), vec!["bad.json"], "{want}: something was written");
    }
    // A failed build over an existing set leaves that set as it was.
    std::fs::write(d.join("lag.json"), MODEL).unwrap();
    assert!(convo(d, &["build", "lag.json", "--dt", "0.02", "-o", "my.set"]).0);
    let before = std::fs::read(d.join("my.set/kernels.bin")).unwrap();
    let (ok, _) = convo(d, &["build", "bad.json", "--dt", "0.02", "-o", "my.set"]);
    assert!(!ok);
    assert_eq!(std::fs::read(d.join("my.set/kernels.bin")).unwrap(), before);
    assert_eq!(listing(d), vec!["bad.json", "lag.json", "my.set"]);
}

#[test]
fn a_bad_input_file_is_refused_and_the_output_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("lag.json"), MODEL).unwrap();
    assert!(convo(d, &["build", "lag.json", "--dt", "0.02", "-o", "my.set"]).0);
    std::fs::write(d.join("response.csv"), "an earlier result\n").unwrap();
    let cases = [
        ("t,stick\n0,0\n0.02,abc\n", "IN.csv, line 3, column 2 (stick)"),
        ("t,stick\n0,0\n0.02,1,2\n", "IN.csv, line 3, column 3"),
        ("t,stick\n0,0\n0.02,NaN\n", "line 3, column 2 (stick): NaN is not finite"),
        ("t,stick\n0,inf\n", "line 2, column 2 (stick): inf is not finite"),
        ("t,stick\n0,0\n0.03,0\n", "IN.csv, line 3: t = 0.03"),
        ("t,stick,rudder\n0,0,0\n", "line 1, column 3 (rudder): not an input of the set"),
    ];
    for (text, want) in cases {
        std::fs::write(d.join("IN.csv"), text).unwrap();
        let (ok, msg) =
            convo(d, &["simulate", "--set", "my.set", "--input", "IN.csv", "--output", "response.csv"]);
        assert!(!ok && msg.contains(want), "want {want:?} in: {msg}");
        assert_eq!(std::fs::read_to_string(d.join("response.csv")).unwrap(), "an earlier result\n");
        assert_eq!(listing(d), vec!["IN.csv", "lag.json", "my.set", "response.csv"], "{want}");
    }
    // A missing input column is zero, and said so.
    std::fs::write(d.join("IN.csv"), "t\n0\n0.02\n").unwrap();
    let (ok, msg) =
        convo(d, &["simulate", "--set", "my.set", "--input", "IN.csv", "--output", "response.csv"]);
    assert!(ok && msg.contains("no column for input stick; it is held at zero"), "{msg}");
    assert_eq!(
        std::fs::read_to_string(d.join("response.csv")).unwrap(),
        "t,y,z\n0.0,0.0,0.0\n0.02,0.0,0.0\n"
    );
}

/// `convo bench`: a table or JSON with every strategy's figures; the
/// planner's line in `convo inspect`; `simulate --engine` and the default
/// block FFT give the same response; bad arguments refused by name.
#[test]
fn bench_reports_the_cost_and_simulate_methods_agree() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("lag.json"), MODEL).unwrap();
    assert!(convo(d, &["build", "lag.json", "--dt", "0.02", "-o", "my.set"]).0);
    let (ok, table) = convo(d, &["bench", "my.set", "--cycles", "300"]);
    assert!(ok, "{table}");
    for want in
        ["plan: ", "direct", "respond ", "advance ", "cycle ", "median", "p99", "worst", "sustains", " Hz"]
    {
        assert!(table.contains(want), "bench lacks {want}:\n{table}");
    }
    let (ok, json) = convo(d, &["bench", "my.set", "--cycles", "300", "--json"]);
    assert!(ok, "{json}");
    for key in [
        "\"plan\"",
        "\"strategies\"",
        "\"respond\"",
        "\"advance\"",
        "\"p99_ns\"",
        "\"sustainable_hz\"",
        "\"cycles\": 300",
    ] {
        assert!(json.contains(key), "bench --json lacks {key}:\n{json}");
    }
    let (ok, msg) = convo(d, &["bench", "my.set", "--cycles", "0"]);
    assert!(!ok && msg.contains("--cycles 0"), "{msg}");
    let (ok, msg) = convo(d, &["bench", "no.set"]);
    assert!(!ok && msg.contains("no.set") && !msg.contains("panicked"), "{msg}");
    let (ok, table) = convo(d, &["inspect", "my.set"]);
    assert!(ok && table.contains("plan: "), "{table}");
    // Every strategy considered, with its cost per cycle and rounding bound.
    let direct = table.lines().find(|l| l.contains("considered: direct")).unwrap_or_default();
    assert!(direct.contains("per cycle") && direct.contains("rounding bound"), "{table}");

    let mut input = String::from("t,stick\n");
    for k in 0..300 {
        input.push_str(&format!("{:?},{:?}\n", k as f64 * 0.02, (k as f64 * 0.1).sin()));
    }
    std::fs::write(d.join("in.csv"), input).unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["simulate", "--set", "my.set", "--input", "in.csv", "--output", out];
        args.extend_from_slice(extra);
        let (ok, text) = convo(d, &args);
        assert!(ok, "{text}");
        std::fs::read_to_string(d.join(out)).unwrap()
    };
    let (fft, engine) = (run(&[], "fft.csv"), run(&["--engine"], "engine.csv"));
    for (a, b) in fft.lines().skip(1).zip(engine.lines().skip(1)) {
        for (x, y) in a.split(',').zip(b.split(',')) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{a} vs {b}");
        }
    }
    assert_eq!(fft.lines().count(), 301);
}
