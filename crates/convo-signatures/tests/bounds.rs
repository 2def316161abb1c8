//! Issue 8, bounded resources and silent wrong output in the signature
//! readers: every size read from a file is bounded before it allocates
//! (`convo_budget`), every data file is a regular file, and what a careless
//! or hostile file holds is refused by name, never flown silently.

use convo_signatures::import::{import, parse_steps, ImportOptions};
use convo_signatures::io::{load, save};
use convo_signatures::series::parse_inputs;
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::path::Path;
use std::time::Duration;

fn small_set() -> SignatureSet {
    SignatureSet {
        name: "small".into(),
        dt: 0.04,
        inputs: vec![Channel::new("lat", "in")],
        outputs: vec![Channel::new("v", "ft/s")],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![0.5, 0.25, 0.125] }],
        provenance: Provenance {
            source: "test".into(),
            tool: "convo test".into(),
            created: "2026-12-18T00:00:00Z".into(),
            tolerance: None,
            max_length_s: None,
            steps: vec![],
            warnings: vec![],
        },
        tail: None,
    }
}

/// Runs `f` on a thread and fails the test if it does not return within 20 s
/// (today's code reads `/dev/zero` or a FIFO for ever).
fn within_seconds<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(20)).expect("the load hung")
}

fn saved(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("s.set");
    save(&small_set(), &p).unwrap();
    p
}

fn edit_manifest(set: &Path, from: &str, to: &str) {
    let m = set.join("manifest.toml");
    let text = std::fs::read_to_string(&m).unwrap();
    assert!(text.contains(from), "{text}");
    std::fs::write(&m, text.replace(from, to)).unwrap();
}

#[test]
fn a_tap_count_whose_byte_size_wraps_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let set = saved(dir.path());
    // 8 · (2^61 + 124) wraps to 992 in u64; with bin_bytes = 992 the unchecked size check passed.
    edit_manifest(&set, "taps = 3", "taps = 2305843009213694076");
    edit_manifest(&set, "bin_bytes = 24", "bin_bytes = 992");
    let e = load(&set).unwrap_err().to_string();
    assert!(
        e.contains("pairs[0].taps` = 2305843009213694076") && e.contains("more than convo can hold"),
        "{e}"
    );
}

#[test]
fn a_tap_count_over_the_memory_budget_is_refused_with_the_number() {
    let dir = tempfile::tempdir().unwrap();
    let set = saved(dir.path());
    edit_manifest(&set, "taps = 3", "taps = 1000000000000");
    edit_manifest(&set, "bin_bytes = 24", "bin_bytes = 8000000000000");
    let e = load(&set).unwrap_err().to_string();
    assert!(e.contains("8000000000000 bytes") && e.contains("memory budget"), "{e}");
}

#[cfg(unix)]
#[test]
fn kernels_linked_to_a_device_or_made_a_fifo_are_refused_not_read_for_ever() {
    for target in ["/dev/zero", "/dev/urandom"] {
        let dir = tempfile::tempdir().unwrap();
        let set = saved(dir.path());
        std::fs::remove_file(set.join("kernels.bin")).unwrap();
        std::os::unix::fs::symlink(target, set.join("kernels.bin")).unwrap();
        let e = within_seconds(move || load(&set).map(|_| ()).unwrap_err().to_string());
        assert!(e.contains("kernels.bin") && e.contains("character device"), "{e}");
    }
    let dir = tempfile::tempdir().unwrap();
    let set = saved(dir.path());
    std::fs::remove_file(set.join("kernels.csv")).unwrap();
    let fifo = set.join("kernels.csv");
    if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
        let e = within_seconds(move || load(&set).map(|_| ()).unwrap_err().to_string());
        assert!(e.contains("kernels.csv") && e.contains("FIFO"), "{e}");
    }
}

#[test]
fn control_characters_in_a_name_or_unit_are_refused_on_load_and_save() {
    let dir = tempfile::tempdir().unwrap();
    let set = saved(dir.path());
    edit_manifest(&set, "name = \"small\"", "name = \"small\\u001b[2J\"");
    let e = load(&set).unwrap_err().to_string();
    assert!(e.contains("`name`") && e.contains("control characters") && !e.contains('\u{1b}'), "{e:?}");

    let set = dir.path().join("t.set");
    save(&small_set(), &set).unwrap();
    edit_manifest(&set, "unit = \"ft/s\"", "unit = \"ft\\u001b]0;owned\\u0007\"");
    let e = load(&set).unwrap_err().to_string();
    assert!(e.contains("outputs[0].unit") && !e.contains('\u{1b}'), "{e:?}");

    let mut s = small_set();
    s.inputs[0].unit = "in\r".into();
    assert!(save(&s, dir.path().join("u.set")).unwrap_err().to_string().contains("inputs[0].unit"));
    let mut s = small_set();
    s.name = "a\u{7}b".into();
    assert!(save(&s, dir.path().join("v.set")).unwrap_err().to_string().contains("control characters"));
}

#[test]
fn a_manifest_with_a_byte_order_mark_loads() {
    let dir = tempfile::tempdir().unwrap();
    let set = saved(dir.path());
    let m = set.join("manifest.toml");
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(std::fs::read(&m).unwrap());
    std::fs::write(&m, bytes).unwrap();
    assert_eq!(load(&set).unwrap().signatures[0].taps, vec![0.5, 0.25, 0.125]);
}

fn steps(last_t: &str) -> String {
    format!("t,a->b\n0,0\n0.5,0.5\n1,0.75\n{last_t},1\n")
}

#[test]
fn an_import_grid_over_the_budget_is_refused_before_it_is_made() {
    // Each of these panicked with `capacity overflow` or aborted on allocation.
    for (last_t, dt) in [("1e300", 0.04), ("2", 1e-300), ("2", 5e-324), ("10", 1e-9)] {
        let table = parse_steps(Path::new("STEPS.csv"), steps(last_t).as_bytes()).unwrap();
        let e = import(&table, None, &ImportOptions::new(dt)).unwrap_err();
        let chain =
            format!("{e}: {}", std::error::Error::source(&e).map(|s| s.to_string()).unwrap_or_default());
        assert!(chain.starts_with("STEPS.csv: cannot resample"), "{chain}");
        assert!(chain.contains("memory budget"), "{chain}");
    }
    // A grid of 1e10 points · 8 bytes gives its number.
    let table = parse_steps(Path::new("STEPS.csv"), steps("10").as_bytes()).unwrap();
    let e = import(&table, None, &ImportOptions::new(1e-9)).unwrap_err();
    assert!(std::error::Error::source(&e).unwrap().to_string().contains("80000000000 bytes"));
}

#[test]
fn an_unclosed_quote_in_the_last_cell_is_refused() {
    let inputs = [Channel::new("lat", "in")];
    let e = parse_inputs(Path::new("IN.csv"), b"t,lat\n0,1\n0.04,\"2", &inputs, 0.04).unwrap_err();
    assert!(e.to_string().starts_with("IN.csv, line 3: a quoted cell is never closed"), "{e}");
    let e = parse_steps(Path::new("STEPS.csv"), format!("{}2,\"1", steps("1.5")).as_bytes()).unwrap_err();
    assert!(e.to_string().starts_with("STEPS.csv, line 6: a quoted cell is never closed"), "{e}");
    // Paired quotes are fine.
    let (s, _) = parse_inputs(Path::new("IN.csv"), b"\"t\",lat\n0,\"1\"\n", &inputs, 0.04).unwrap();
    assert_eq!(s.values, vec![1.0]);
}

#[test]
fn rows_all_at_one_huge_time_are_refused() {
    let inputs = [Channel::new("lat", "in")];
    let e = parse_inputs(Path::new("IN.csv"), b"t,lat\n1e20,1\n1e20,2\n1e20,3\n", &inputs, 0.04).unwrap_err();
    assert!(
        e.to_string().contains(
            "line 2: t = 100000000000000000000: at this time a cycle of 0.04 s cannot be told apart"
        ),
        "{e}"
    );
    // Times near zero with the same spacing are fine.
    assert!(parse_inputs(Path::new("IN.csv"), b"t,lat\n0,1\n0.04,2\n", &inputs, 0.04).is_ok());
}

#[test]
fn a_byte_order_mark_and_a_huge_cell_give_short_clear_messages() {
    let inputs = [Channel::new("lat", "in")];
    let (s, _) = parse_inputs(Path::new("IN.csv"), b"\xef\xbb\xbft,lat\n0,1\n", &inputs, 0.04).unwrap();
    assert_eq!(s.values, vec![1.0]);
    let mut big = b"t,lat\n0,".to_vec();
    big.extend(std::iter::repeat_n(b'x', 10 << 20));
    let e = parse_inputs(Path::new("IN.csv"), &big, &inputs, 0.04).unwrap_err().to_string();
    assert!(e.len() < 300 && e.contains("(10485760 characters in all)"), "{} bytes: {}", e.len(), &e[..200]);
    let mut digits = b"t,lat\n0,".to_vec();
    digits.extend(std::iter::repeat_n(b'9', 300));
    // 300 digits are 1e300: a finite number, read as such.
    assert_eq!(parse_inputs(Path::new("IN.csv"), &digits, &inputs, 0.04).unwrap().0.values, vec![1e300]);
    digits.push(b'x');
    let e = parse_inputs(Path::new("IN.csv"), &digits, &inputs, 0.04).unwrap_err().to_string();
    assert!(e.contains("is not a number") && e.contains("(301 characters in all)") && e.len() < 300, "{e}");
    digits.pop();
    digits.extend(b"0000000000");
    let e = parse_inputs(Path::new("IN.csv"), &digits, &inputs, 0.04).unwrap_err().to_string();
    assert!(e.contains("is not finite") && e.contains("(310 characters in all)") && e.len() < 300, "{e}");
}

#[test]
fn a_unit_factor_that_overflows_the_step_response_is_refused_and_changes_nothing() {
    use convo_signatures::condition::{convert_unit, Side};
    let mut set = small_set();
    set.signatures[0].taps = vec![1.0, 1.0, 1.0];
    // Every tap × 1e308 is finite (1e308); their sum, the step response, is not.
    let e = convert_unit(&mut set, Side::Output, "v", 1e308, "x").unwrap_err().to_string();
    assert!(e.contains("step response of lat->v") && e.contains("overflow to inf"), "{e}");
    assert_eq!(set.signatures[0].taps, vec![1.0, 1.0, 1.0]);
    assert_eq!(set.outputs[0].unit, "ft/s");
    // An input's factor divides the kernels: 1e-308 overflows them the same way.
    assert!(convert_unit(&mut set, Side::Input, "lat", 1e-308, "x").is_err());
    convert_unit(&mut set, Side::Output, "v", 0.3048, "m/s").unwrap();
    assert_eq!(set.signatures[0].taps, vec![0.3048; 3]);
}

#[test]
fn an_order_override_names_the_output_it_refuses() {
    let outputs = [Channel::new("v", "ft/s"), Channel::new("psi", "rad")];
    let e = convo_signatures::condition::order_override_by_name(&[("psi".into(), 9)], &outputs, "the model")
        .unwrap_err();
    assert!(e.contains("psi=9") && e.contains("output `psi`") && e.contains("at most 3"), "{e}");
}

#[test]
fn a_differs_above_threshold_that_is_not_a_number_is_refused() {
    use convo_signatures::library::{Library, Pick};
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("l.lib");
    Library::create(&lib, "l", "", &small_set()).unwrap();
    let mut other = small_set();
    other.signatures[0].taps[0] = 0.75;
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let e = Library::add(&lib, "c", "", &other, "test", Pick::Differing(bad)).unwrap_err().to_string();
        assert!(e.contains("--differs-above") && e.contains("not a fraction"), "{e}");
    }
    assert_eq!(Library::add(&lib, "c", "", &other, "test", Pick::Differing(1e-9)).unwrap(), vec!["lat->v"]);
}
