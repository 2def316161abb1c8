//! Issue 8, "Data loss": a user's files are sacred. Each case as the issue
//! reports it, run through the binary in a temporary folder; what is left on
//! disk is read back with `std::fs`, not through convo.

use std::fs;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::Command;

struct Run {
    ok: bool,
    out: String,
    err: String,
}

fn convo(dir: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_convo")).current_dir(dir).args(args).output().unwrap();
    Run {
        ok: out.status.success(),
        out: String::from_utf8_lossy(&out.stdout).into_owned(),
        err: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs convo under `sh` with a file-size limit of `kib` KiB (SIGXFSZ
/// ignored, so a write past it fails with EFBIG as a full disk fails with
/// ENOSPC): a full disk without root or a special file system.
fn convo_limited(dir: &Path, kib: u64, args: &[&str]) -> Run {
    let script = format!("ulimit -f {kib}; trap '' XFSZ; exec \"$0\" \"$@\"");
    let out = Command::new("sh")
        .current_dir(dir)
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_convo"))
        .args(args)
        .output()
        .unwrap();
    Run {
        ok: out.status.success(),
        out: String::from_utf8_lossy(&out.stdout).into_owned(),
        err: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)
}

/// The example vehicle built into `dir/h.set`.
fn vehicle(dir: &Path) -> PathBuf {
    let r = convo(dir, &["build", example("hover-vtol.json").to_str().unwrap(), "-o", "h.set"]);
    assert!(r.ok, "{}", r.err);
    dir.join("h.set")
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

/// A reader of the FIFO `path` on its own thread. [`release`] after the
/// writer has run, so that the reader never waits for ever (a convo that
/// renamed over the FIFO instead of writing it would leave it waiting).
fn read_fifo(path: &Path) -> std::thread::JoinHandle<String> {
    let p = path.to_path_buf();
    std::thread::spawn(move || fs::read_to_string(p).unwrap_or_default())
}

fn release(path: &Path) {
    use std::os::unix::fs::OpenOptionsExt;
    // Opening the write end without blocking lets a waiting reader see EOF;
    // with no reader left it fails, which is fine.
    let _ = fs::OpenOptions::new().write(true).custom_flags(libc::O_NONBLOCK).open(path);
}

fn mode(p: &Path) -> u32 {
    fs::metadata(p).unwrap().permissions().mode() & 0o7777
}

#[test]
fn build_into_a_folder_whose_manifest_is_not_a_sets_is_refused_and_deletes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let project = d.join("project");
    fs::create_dir_all(project.join("src")).unwrap();
    fs::write(project.join("manifest.toml"), "title = \"x\"\n").unwrap();
    fs::write(project.join("keep.txt"), "keep\n").unwrap();
    let model = example("hover-vtol.json");
    let r = convo(d, &["build", model.to_str().unwrap(), "-o", "project"]);
    assert!(!r.ok && r.err.contains("not a convo set manifest"), "{}", r.err);
    assert_eq!(listing(&project), ["keep.txt", "manifest.toml", "src"]);
    assert_eq!(fs::read_to_string(project.join("keep.txt")).unwrap(), "keep\n");
    // The working folder itself, as `-o "$PWD"` and as `-o .`.
    for o in [d.to_str().unwrap(), "."] {
        let r = convo(d, &["build", model.to_str().unwrap(), "-o", o]);
        assert!(!r.ok, "{}", r.err);
    }
    assert_eq!(listing(d), ["project"]);
}

#[test]
fn overwriting_a_set_keeps_the_users_notes_in_it() {
    let dir = tempfile::tempdir().unwrap();
    let set = vehicle(dir.path());
    fs::write(set.join("NOTES.txt"), "flown on Tuesday\n").unwrap();
    let again = vehicle(dir.path());
    assert_eq!(fs::read_to_string(again.join("NOTES.txt")).unwrap(), "flown on Tuesday\n");
    assert_eq!(listing(&set), ["NOTES.txt", "kernels.bin", "kernels.csv", "manifest.toml", "tail.toml"]);
    assert_eq!(listing(dir.path()), ["h.set"], "no hidden folder left");
}

#[test]
fn outputs_onto_inputs_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    fs::copy(example("stick-doublet.csv"), d.join("in.csv")).unwrap();
    let script = fs::read_to_string(d.join("in.csv")).unwrap();
    let manifest = fs::read_to_string(d.join("h.set/manifest.toml")).unwrap();

    let r = convo(d, &["simulate", "--set", "h.set", "--input", "in.csv", "--output", "in.csv"]);
    assert!(!r.ok && r.err.contains("is the input in.csv (--input)"), "{}", r.err);
    // Through another spelling of the same file.
    let r = convo(d, &["simulate", "--set", "h.set", "--input", "in.csv", "--output", "./h.set/../in.csv"]);
    assert!(!r.ok && r.err.contains("is the input"), "{}", r.err);
    let r = convo(d, &["fly", "--set", "h.set", "--input", "in.csv", "--record", "in.csv", "--headless"]);
    assert!(!r.ok && r.err.contains("is the input in.csv (--input)"), "{}", r.err);
    assert!(!r.out.contains("summary"), "nothing was flown: {}", r.out);
    let r = convo(
        d,
        &["fly", "--set", "h.set", "--record", "h.set/manifest.toml", "--headless", "--duration", "1"],
    );
    assert!(!r.ok && r.err.contains("is inside the input h.set (--set)"), "{}", r.err);

    assert_eq!(fs::read_to_string(d.join("in.csv")).unwrap(), script);
    assert_eq!(fs::read_to_string(d.join("h.set/manifest.toml")).unwrap(), manifest);
    assert_eq!(listing(d), ["h.set", "in.csv"]);
    assert_eq!(listing(&d.join("h.set")), ["kernels.bin", "kernels.csv", "manifest.toml", "tail.toml"]);
}

#[test]
fn a_fifo_output_is_written_in_place_a_link_followed_and_a_files_mode_kept() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    let input = example("stick-doublet.csv");
    let input = input.to_str().unwrap();

    // simulate --output FIFO: the rows go through the pipe; it stays a pipe.
    mkfifo(&d.join("pipe"));
    let reader = read_fifo(&d.join("pipe"));
    let r = convo(d, &["simulate", "--set", "h.set", "--input", input, "--output", "pipe"]);
    release(&d.join("pipe"));
    assert!(r.ok, "{}", r.err);
    let through = reader.join().unwrap();
    assert!(through.starts_with("t,") && through.lines().count() > 10, "{through}");
    assert!(fs::symlink_metadata(d.join("pipe")).unwrap().file_type().is_fifo());

    // fly --record FIFO: the recording goes through the pipe, no .partial.
    let reader = read_fifo(&d.join("pipe"));
    let r = convo(
        d,
        &[
            "fly",
            "--set",
            "h.set",
            "--record",
            "pipe",
            "--headless",
            "--as-fast-as-possible",
            "--duration",
            "1",
        ],
    );
    release(&d.join("pipe"));
    assert!(r.ok, "{}", r.err);
    let through = reader.join().unwrap();
    assert!(through.starts_with("# convo flight recording") && through.contains("# summary:"), "{through}");
    assert!(fs::symlink_metadata(d.join("pipe")).unwrap().file_type().is_fifo());

    // A link: the file it names is written, the link kept.
    fs::write(d.join("real.csv"), "old\n").unwrap();
    fs::set_permissions(d.join("real.csv"), fs::Permissions::from_mode(0o600)).unwrap();
    std::os::unix::fs::symlink("real.csv", d.join("link.csv")).unwrap();
    let r = convo(d, &["simulate", "--set", "h.set", "--input", input, "--output", "link.csv"]);
    assert!(r.ok, "{}", r.err);
    assert!(fs::symlink_metadata(d.join("link.csv")).unwrap().file_type().is_symlink());
    assert!(fs::read_to_string(d.join("real.csv")).unwrap().starts_with("t,"));
    // The replaced file kept its 0600.
    assert_eq!(mode(&d.join("real.csv")), 0o600);

    // A recording over a 0640 file keeps 0640.
    fs::write(d.join("rec.csv"), "earlier\n").unwrap();
    fs::set_permissions(d.join("rec.csv"), fs::Permissions::from_mode(0o640)).unwrap();
    let r = convo(
        d,
        &[
            "fly",
            "--set",
            "h.set",
            "--record",
            "rec.csv",
            "--headless",
            "--as-fast-as-possible",
            "--duration",
            "1",
        ],
    );
    assert!(r.ok, "{}", r.err);
    assert!(fs::read_to_string(d.join("rec.csv")).unwrap().contains("# summary:"));
    assert_eq!(mode(&d.join("rec.csv")), 0o640);
    assert_eq!(listing(d), ["h.set", "link.csv", "pipe", "real.csv", "rec.csv"]);
}

#[test]
fn a_record_target_that_can_never_be_written_is_refused_before_flying() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    fs::create_dir(d.join("folder")).unwrap();
    // Real time, 30 s: a refusal after the flight would take 30 s and print a summary.
    // (`/` is refused the same way: convo_files' own tests, never run here
    // where a wrong result would write into the root folder.)
    for target in ["folder", "no/such/dir/r.csv"] {
        let r = convo(d, &["fly", "--set", "h.set", "--record", target, "--headless", "--duration", "30"]);
        assert!(!r.ok && r.err.contains("--record"), "{target}: {}", r.err);
        assert!(!r.out.contains("summary"), "{target}: flown: {}", r.out);
    }
    assert_eq!(listing(d), ["folder", "h.set"]);
    assert!(listing(&d.join("folder")).is_empty());
}

#[test]
fn an_earlier_runs_partial_is_kept_aside_and_the_run_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    fs::write(d.join("r.csv.partial"), "rows of a killed run\n").unwrap();
    let r = convo(
        d,
        &[
            "fly",
            "--set",
            "h.set",
            "--record",
            "r.csv",
            "--headless",
            "--as-fast-as-possible",
            "--duration",
            "1",
        ],
    );
    assert!(r.ok, "{}", r.err);
    assert!(r.err.contains("kept as r.csv.earlier-1.partial"), "{}", r.err);
    assert_eq!(fs::read_to_string(d.join("r.csv.earlier-1.partial")).unwrap(), "rows of a killed run\n");
    let rec = fs::read_to_string(d.join("r.csv")).unwrap();
    assert!(rec.contains("# note: r.csv.partial was left by an earlier run") && rec.contains("# summary:"));
    assert_eq!(listing(d), ["h.set", "r.csv", "r.csv.earlier-1.partial"]);
}

/// The rows of a recording: (header columns, rows as cell counts), and
/// whether the file ends at a whole line.
fn recording_rows(path: &Path) -> (usize, Vec<usize>, bool) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let width = lines.next().unwrap().split(',').count();
    (width, lines.map(|l| l.split(',').count()).collect(), text.ends_with('\n'))
}

#[test]
fn a_full_disk_is_said_at_once_and_the_file_ends_at_a_whole_row() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    // 400 s at 25 Hz = 10 000 cycles; 40 KiB hold a few hundred rows.
    let fly = [
        "fly",
        "--set",
        "h.set",
        "--record",
        "r.csv",
        "--headless",
        "--as-fast-as-possible",
        "--duration",
        "400",
    ];
    let r = convo_limited(d, 40, &fly);
    assert!(!r.ok, "{}", r.err);
    assert!(r.err.contains("the recording stopped after") && r.err.contains("File too large"), "{}", r.err);
    assert!(r.err.contains("ending the run (record.on_error = \"stop\")"), "{}", r.err);
    assert!(!r.err.contains("ring_s"), "the cause, not the ring: {}", r.err);
    let cycles: u64 = r.err.split("summary: ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(cycles < 10_000, "the run ended when the recording failed ({cycles} cycles)");
    // The .partial holds whole rows only, as many as the message says.
    let said: usize =
        r.err.split("stopped after ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let (width, rows, whole) = recording_rows(&d.join("r.csv.partial"));
    assert!(whole && said > 0 && rows.len() == said, "{said} said, {} rows", rows.len());
    assert!(rows.iter().all(|&w| w == width));
    assert!(!d.join("r.csv").exists());

    // record.on_error = "fly-on": the whole run flies, unrecorded cycles counted.
    fs::remove_file(d.join("r.csv.partial")).unwrap();
    fs::write(d.join("fly.toml"), "[record]\non_error = \"fly-on\"\n").unwrap();
    let mut fly_on = fly.to_vec();
    fly_on.extend(["--flight-config", "fly.toml"]);
    let r = convo_limited(d, 40, &fly_on);
    assert!(r.err.contains("flying on unrecorded (record.on_error = \"fly-on\")"), "{}", r.err);
    assert!(r.err.contains("summary: 10000 cycles"), "{}", r.err);
    let said: u64 = r.err.split("stopped after ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(r.err.contains(&format!("{} cycles not recorded", 10_000 - said)), "{}", r.err);
}

#[test]
fn a_corrupted_kernels_csv_is_said_by_fly_simulate_the_recording_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    vehicle(d);
    let r = convo(d, &["library", "new", "l.lib", "--baseline", "h.set"]);
    assert!(r.ok, "{}", r.err);
    let r = convo(d, &["library", "validate", "l.lib"]);
    assert!(r.ok && r.out.contains("valid"), "{}{}", r.out, r.err);
    // One digit changed in a tap (row 3, column 3).
    for set in [d.join("h.set"), d.join("l.lib/baseline.set")] {
        let csv = set.join("kernels.csv");
        let text = fs::read_to_string(&csv).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
        // The first non-zero digit raised by one: 0.0123 -> 0.0223.
        let at = cells[2].find(|c: char| ('1'..='8').contains(&c)).unwrap();
        let digit = cells[2].as_bytes()[at] + 1;
        cells[2].replace_range(at..=at, &(digit as char).to_string());
        lines[3] = cells.join(",");
        fs::write(&csv, lines.join("\n") + "\n").unwrap();
    }
    let r = convo(d, &["library", "validate", "l.lib"]);
    assert!(!r.ok && !r.out.contains("valid ("), "{}{}", r.out, r.err);
    assert!(r.err.contains("1 set(s) whose kernels.csv does not match its checksum"), "{}", r.err);

    let r = convo(
        d,
        &[
            "fly",
            "--set",
            "h.set",
            "--record",
            "r.csv",
            "--headless",
            "--as-fast-as-possible",
            "--duration",
            "1",
        ],
    );
    assert!(r.ok, "{}", r.err);
    assert!(r.err.contains("warning: ") && r.err.contains("1 tap(s) differ from kernels.bin"), "{}", r.err);
    let rec = fs::read_to_string(d.join("r.csv")).unwrap();
    assert!(rec.lines().any(|l| l.starts_with("# warning: ") && l.contains("kernels.csv")), "header");
    let r =
        convo(d, &["fly", "--library", "l.lib", "--headless", "--as-fast-as-possible", "--duration", "1"]);
    assert!(r.ok && r.err.contains("warning: ") && r.err.contains("damaged"), "{}", r.err);

    let input = example("stick-doublet.csv");
    let r =
        convo(d, &["simulate", "--set", "h.set", "--input", input.to_str().unwrap(), "--output", "o.csv"]);
    assert!(
        r.ok && r.err.contains("warning: ") && r.err.contains("does not match its checksum"),
        "{}",
        r.err
    );
}

#[test]
fn plot_names_that_clean_alike_are_all_written_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = r#"{
      "name": "pc",
      "inputs": [{"name": "a/b", "unit": "in"}, {"name": "a_b", "unit": "in"}],
      "outputs": [{"name": "c", "unit": "ft/s"}],
      "states": ["x"],
      "a": [[-2.0]], "b": [[3.0, 1.0]], "c": [[1.0]], "d": [[0.0, 0.0]]
    }"#;
    fs::write(d.join("pc.json"), model).unwrap();
    let r = convo(d, &["build", "pc.json", "--dt", "0.05", "-o", "pc.set"]);
    assert!(r.ok, "{}", r.err);
    let r = convo(d, &["plot", "pc.set", "-o", "figs"]);
    assert!(r.ok, "{}", r.err);
    let files = listing(&d.join("figs"));
    assert_eq!(files, ["a_b-to-c-2.png", "a_b-to-c-2.svg", "a_b-to-c.png", "a_b-to-c.svg"]);
    assert!(r.err.contains(&format!("wrote {} files", files.len())), "{}", r.err);
    // Each figure is its own pair's.
    assert!(fs::read_to_string(d.join("figs/a_b-to-c.svg")).unwrap().contains("a/b"));
    assert!(fs::read_to_string(d.join("figs/a_b-to-c-2.svg")).unwrap().contains("a_b"));
}

#[test]
fn an_interrupted_turbulence_record_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for signal in ["-INT", "-TERM"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_convo"))
            .current_dir(d)
            // 2·10⁶ samples (about 100 MB): many seconds to write, interrupted at its start.
            .args(["turbulence", "--sigma", "3", "--length", "500", "--speed", "50", "--dt", "0.01"])
            .args(["--duration", "20000", "-o", "t.csv"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait (bounded) until the temporary exists, then interrupt.
        let started = std::time::Instant::now();
        while !listing(d).iter().any(|n| n.ends_with(".tmp")) {
            if let Some(status) = child.try_wait().unwrap() {
                let mut err = String::new();
                std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
                panic!("turbulence ended before it was interrupted ({status}): {err}");
            }
            assert!(started.elapsed().as_secs() < 60, "no temporary appeared");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(Command::new("kill").arg(signal).arg(child.id().to_string()).status().unwrap().success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(if signal == "-INT" { 130 } else { 143 }));
        assert!(listing(d).is_empty(), "{signal}: left {:?}", listing(d));
    }
}

fn demo(d: &Path, only: &str) -> Run {
    convo(d, &["demo", "-o", "out", "--duration", "2", "--only", only, "--no-plots"])
}

#[test]
fn a_demo_rerun_keeps_the_users_files_refuses_their_configurations_and_holds_one_runs_results() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = demo(d, "onset-1");
    assert!(r.ok, "{}", r.err);
    let out = d.join("out");
    assert!(out.join("trial-onset-1.csv").is_file());
    fs::write(out.join("hover-vtol.lib/NOTES.txt"), "mine\n").unwrap();
    fs::write(out.join("my-analysis.py"), "print(1)\n").unwrap();
    // A killed run's recording: kept aside, not a blocker.
    fs::write(out.join("flight-baseline.csv.partial"), "killed\n").unwrap();

    let r = demo(d, "baseline");
    assert!(r.ok, "{}", r.err);
    assert!(r.err.contains("kept as out/flight-baseline.csv.earlier-1.partial"), "{}", r.err);
    // One run's results: the first run's trial is gone, the user's files stay.
    assert!(!out.join("trial-onset-1.csv").exists() && !out.join("flight-onset-1.csv").exists());
    assert!(out.join("trial-baseline.csv").is_file() && out.join("flight-baseline.csv").is_file());
    assert_eq!(fs::read_to_string(out.join("my-analysis.py")).unwrap(), "print(1)\n");
    assert_eq!(fs::read_to_string(out.join("flight-baseline.csv.earlier-1.partial")).unwrap(), "killed\n");
    assert_eq!(fs::read_to_string(out.join("hover-vtol.lib/NOTES.txt")).unwrap(), "mine\n");
    assert_eq!(listing(&out.join("hover-vtol.lib/configs")), Vec::<String>::new());

    // A configuration added by `library add`: refused before anything is
    // built, the library untouched.
    // (The demo's library is held by FIR kernels with the heading integrated, so the set
    // added is built so too; a set with a modal tail is refused there, naming --tail none.)
    let r = vehicle(d);
    let r2 =
        convo(d, &["library", "add", "out/hover-vtol.lib", "--name", "mine", "--from", r.to_str().unwrap()]);
    assert!(!r2.ok && r2.err.contains("--tail none"), "{}", r2.err);
    fs::remove_dir_all(&r).unwrap();
    let built =
        convo(d, &["build", example("hover-vtol.json").to_str().unwrap(), "--tail", "none", "-o", "h.set"]);
    assert!(built.ok, "{}", built.err);
    let r = convo(d, &["library", "add", "out/hover-vtol.lib", "--name", "mine", "--from", "h.set"]);
    assert!(r.ok, "{}", r.err);
    let index = fs::read_to_string(out.join("hover-vtol.lib/library.toml")).unwrap();
    let r = demo(d, "baseline");
    assert!(!r.ok && r.err.contains("(mine), added with `convo library add`"), "{}", r.err);
    assert_eq!(fs::read_to_string(out.join("hover-vtol.lib/library.toml")).unwrap(), index);
    assert_eq!(listing(&out.join("hover-vtol.lib/configs")), ["mine.set"]);
    assert!(!listing(&out).iter().any(|n| n.starts_with('.')), "no hidden leftovers: {:?}", listing(&out));
}
