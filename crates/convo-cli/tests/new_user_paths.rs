//! The paths a new user trips over (issue 8), through the binary: a build's
//! warnings as one summary line, a set converted to degrees flown as radians
//! no more, a task's scores printed once, the demo's folder indexed and its
//! table explained, and every output of the README's commands ignored by git.

use std::path::{Path, PathBuf};
use std::process::Command;

fn convo(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn example() -> String {
    repo().join("examples/hover-vtol.json").display().to_string()
}

#[test]
fn a_build_that_cuts_every_pair_says_so_in_one_line_and_verbose_lists_them() {
    let dir = tempfile::tempdir().unwrap();
    // A 5-s length cap cuts pairs of the example vehicle held by FIR kernels alone (its
    // signatures are 10–17 s at --tol 1e-9; with a modal tail, the default, nothing is cut).
    let args = ["build", &example(), "--max-length", "5", "--tail", "none", "-o", "short.set"];
    let (ok, _, err) = convo(dir.path(), &args);
    assert!(ok, "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("pairs cut before they settle") && warnings[0].contains("--verbose"),
        "{err}"
    );
    assert!(err.contains("MB on disk"), "{err}");
    let (ok, _, err) = convo(
        dir.path(),
        &["build", &example(), "--max-length", "5", "--tail", "none", "--verbose", "-o", "v.set"],
    );
    assert!(ok, "{err}");
    let listed = err.lines().filter(|l| l.starts_with("warning:") && l.contains("cut by")).count();
    let pairs: usize = warnings[0].split(" of ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert_eq!(listed, pairs, "--verbose lists each cut pair: {err}");
}

/// Reads a recording's columns by name (comment lines start with `#`).
fn recording(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.is_empty());
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .filter_map(|l| l.split(',').map(|x| x.parse::<f64>().ok()).collect::<Option<Vec<f64>>>())
        .collect();
    (header, rows)
}

#[test]
fn a_bank_angle_converted_to_degrees_is_flown_in_radians() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (ok, _, err) = convo(d, &["build", &example(), "--tol", "1e-3", "-o", "hover.set"]);
    assert!(ok, "{err}");
    let factor = (180.0 / std::f64::consts::PI).to_string();
    let (ok, _, err) = convo(
        d,
        &["convert", "hover.set", "--output", "phi", "--factor", &factor, "--unit", "deg", "-o", "deg.set"],
    );
    assert!(ok, "{err}");
    // A lateral stick step: the bank grows to a few degrees.
    let mut script = String::from("t,lat_stick\n");
    for k in 0..100 {
        script += &format!("{},{}\n", k as f64 * 0.04, if k >= 5 { 1.0 } else { 0.0 });
    }
    std::fs::write(d.join("step.csv"), script).unwrap();
    for set in ["hover.set", "deg.set"] {
        let rec = format!("{set}.csv");
        let args = [
            "fly",
            "--set",
            set,
            "--input",
            "step.csv",
            "--headless",
            "--as-fast-as-possible",
            "--record",
            &rec,
        ];
        let (ok, out, err) = convo(d, &args);
        assert!(ok, "{out}\n{err}");
        if set == "deg.set" {
            assert!(err.contains("`phi` (phi) is in deg: converted to rad"), "{err}");
        }
    }
    let (h1, r1) = recording(&d.join("hover.set.csv"));
    let (h2, r2) = recording(&d.join("deg.set.csv"));
    let col = |h: &[String], n: &str| h.iter().position(|c| c == n).unwrap();
    let (phi1, phi2, deg) = (col(&h1, "state.phi"), col(&h2, "state.phi"), col(&h2, "phi"));
    assert_eq!(r1.len(), r2.len());
    let largest = r1.iter().map(|r| r[phi1].abs()).fold(0.0, f64::max);
    assert!(largest > 0.01, "the step banks the vehicle: {largest} rad");
    for (a, b) in r1.iter().zip(&r2) {
        // The same bank in radians either way; the degree set's output column is in degrees.
        assert!((a[phi1] - b[phi2]).abs() < 1e-9 * largest.max(1.0), "{} vs {}", a[phi1], b[phi2]);
        assert!((b[deg].to_radians() - b[phi2]).abs() < 1e-9, "{} deg vs {} rad", b[deg], b[phi2]);
    }
}

#[test]
fn a_task_s_scores_are_printed_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (ok, _, err) = convo(d, &["build", &example(), "--tol", "1e-3", "-o", "hover.set"]);
    assert!(ok, "{err}");
    let args = [
        "fly",
        "--set",
        "hover.set",
        "--task",
        "ship-deck",
        "--pilot",
        "--duration",
        "4",
        "--headless",
        "--as-fast-as-possible",
    ];
    let (ok, out, err) = convo(d, &args);
    assert!(ok, "{out}\n{err}");
    let all = format!("{out}{err}");
    let scored = all.lines().filter(|l| l.contains("RMS error")).count();
    assert_eq!(scored, 1, "the scores once:\n{all}");
}

#[test]
fn the_demo_indexes_its_folder_and_explains_its_table() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = convo(dir.path(), &["demo", "-o", "out", "--only", "onset-1", "--no-plots"]);
    assert!(ok, "{out}\n{err}");
    for (column, meaning) in [
        ("wc r/s", "crossover frequency"),
        ("PM deg", "phase margin"),
        ("GM dB", "gain margin"),
        ("start s", "82-s sequence"),
    ] {
        let line = out.lines().find(|l| l.trim_start().starts_with(column) && l.contains(meaning));
        assert!(line.is_some(), "`{column}` is not explained under the table:\n{out}");
    }
    let index = std::fs::read_to_string(dir.path().join("out/README.md")).unwrap();
    for f in ["hover-vtol.lib", "scores.csv", "responses.csv", "trial-onset-1.csv", "README.md"] {
        assert!(index.contains(&format!("| `{f}` |")), "{f} not in the index:\n{index}");
        assert!(dir.path().join("out").join(f).exists(), "{f} listed but not written");
    }
    for entry in std::fs::read_dir(dir.path().join("out")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(index.contains(&format!("| `{name}` |")), "{name} written but not in the index:\n{index}");
    }
}

/// The outputs of the README's commands (`-o X`, `--output X`, `--record X` on a line
/// of a code block, not a URL or a placeholder), each of
/// which must be ignored by an entry `/X` (or a pattern `/*.ext`) of `.gitignore`.
#[test]
fn the_readme_commands_outputs_are_ignored_by_git() {
    let ignore = std::fs::read_to_string(repo().join(".gitignore")).unwrap();
    let ignored = |name: &str| {
        ignore.lines().map(str::trim).any(|l| {
            l == format!("/{name}")
                || l.strip_prefix("/*").is_some_and(|ext| name.ends_with(ext) && ext.starts_with('.'))
        })
    };
    let mut checked = 0;
    for doc in ["README.md", "tools/jsbsim/README.md", "crates/convo-flight/README.md"] {
        let text = std::fs::read_to_string(repo().join(doc)).unwrap();
        let mut in_code = false;
        for line in text.lines() {
            if line.trim_start().starts_with("```") {
                in_code = !in_code;
                continue;
            }
            if !in_code {
                continue;
            }
            let words: Vec<&str> = line.split_whitespace().collect();
            for w in words.windows(2) {
                if !["-o", "--output", "--record"].contains(&w[0]) {
                    continue;
                }
                let out = w[1];
                if out.contains("://") || out.chars().any(|c| c.is_ascii_uppercase()) || out.starts_with('-')
                {
                    continue; // a URL or a placeholder (SET, OUT.csv, DIR)
                }
                assert!(ignored(out), "{doc}: `{line}` writes {out}, which .gitignore does not ignore");
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "found only {checked} outputs in the READMEs' commands");
}
