//! Sets with a modal tail (issue 11): format version 2 on disk (round trip,
//! a hand-written fixture, every malformed case), the step response against
//! analytic first-order and integrator tails, batch simulation against a
//! convolution sum of the expanded kernel written here, unit conversion,
//! libraries (an override drops a row; two tails merge) and inspect.
//!
//! Every reference here is computed by the test's own loops from the
//! numbers it wrote, never by the crate's evaluation.

use convo_engine::{ModalTail, TailRow};
use convo_signatures::condition::{convert_unit, Side};
use convo_signatures::io::{load, save};
use convo_signatures::library::{Library, Pick};
use convo_signatures::series::{InputRows, InputSeries};
use convo_signatures::simulate::{simulate_stream, simulate_with, Method};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::fs;
use std::path::Path;

/// The test's own expansion of a pair's stored kernel: `h[k] + [k ≥ 1]·c·a^(k−1)·b_j`,
/// `a^(k−1)` by repeated multiplication of the full matrix.
fn expand(h: &[f64], t: &ModalTail, m: usize, input: usize, c: Option<&[f64]>, len: usize) -> Vec<f64> {
    let n = t.n_states;
    let mut power = vec![0.0; n * n]; // a^(k−1), from the identity
    for q in 0..n {
        power[q * n + q] = 1.0;
    }
    (0..len)
        .map(|k| {
            let mut v = h.get(k).copied().unwrap_or(0.0);
            if let (true, Some(c)) = (k >= 1, c) {
                for p in 0..n {
                    for q in 0..n {
                        v += c[p] * power[p * n + q] * t.b[q * m + input];
                    }
                }
                let mut next = vec![0.0; n * n];
                for p in 0..n {
                    for q in 0..n {
                        next[p * n + q] = (0..n).map(|r| power[p * n + r] * t.a[r * n + q]).sum();
                    }
                }
                power = next;
            }
            v
        })
        .collect()
}

/// Two inputs, two outputs (`h` integrated once), three slow states: a
/// damped oscillation and a pole at one; three of the four pairs have a row.
fn tailed_set() -> SignatureSet {
    let tail = ModalTail {
        n_states: 3,
        a: vec![0.9, 0.05, 0.0, -0.05, 0.9, 0.0, 0.0, 0.0, 1.0],
        b: vec![1.0, 0.5, 0.0, 0.2, 0.3, 0.0],
        rows: vec![
            TailRow { input: 0, output: 0, c: vec![0.2, -0.1, 0.0] },
            TailRow { input: 1, output: 0, c: vec![0.05, 0.0, 0.0] },
            TailRow { input: 0, output: 1, c: vec![0.1, 0.0, 1e-3] },
        ],
    };
    SignatureSet {
        name: "tailed".into(),
        dt: 0.1,
        inputs: vec![Channel::new("e", "in"), Channel::new("g", "ft/s")],
        outputs: vec![Channel::new("q", "rad/s"), Channel { trim: 0.5, ..Channel::new("h", "ft") }],
        output_order: vec![0, 1],
        signatures: vec![
            Signature { input: 0, output: 0, taps: vec![0.1, 0.3, -0.2, 0.05] },
            Signature { input: 1, output: 0, taps: vec![0.01, 0.1 + 0.2] },
            Signature { input: 0, output: 1, taps: vec![0.0, 0.5, -1e-300] },
            Signature { input: 1, output: 1, taps: vec![f64::MIN_POSITIVE / 8.0] },
        ],
        provenance: Provenance { source: "test".into(), ..Provenance::default() },
        tail: Some(tail),
    }
}

fn bits(s: &SignatureSet) -> Vec<u64> {
    let t = s.tail.as_ref().unwrap();
    t.a.iter().chain(&t.b).chain(t.rows.iter().flat_map(|r| &r.c)).map(|v| v.to_bits()).collect()
}

#[test]
fn a_tailed_set_round_trips_bit_exact_as_format_2_and_a_plain_one_stays_format_1() {
    let dir = tempfile::tempdir().unwrap();
    let mut set = tailed_set();
    let t = set.tail.as_mut().unwrap();
    t.a[1] = 0.1 + 0.2 - 0.25; // not a short decimal
    t.b[5] = -0.0;
    t.rows[2].c[0] = 5e-324;
    let p = dir.path().join("t.set");
    save(&set, &p).unwrap();
    let manifest = fs::read_to_string(p.join("manifest.toml")).unwrap();
    assert!(manifest.starts_with("format_version = 2"), "{manifest}");
    assert!(manifest.contains("tail = \"tail.toml\""), "{manifest}");
    let back = load(&p).unwrap();
    assert_eq!(back, set);
    assert_eq!(bits(&back), bits(&set));
    assert!(back.tail.as_ref().unwrap().b[5].is_sign_negative());

    // Without the tail the same set is format 1 and has no tail file.
    set.tail = None;
    save(&set, &p).unwrap();
    let manifest = fs::read_to_string(p.join("manifest.toml")).unwrap();
    assert!(manifest.starts_with("format_version = 1") && !manifest.contains("tail.toml"), "{manifest}");
    assert!(!p.join("tail.toml").exists(), "the old tail file goes with the old set");
    assert_eq!(load(&p).unwrap(), set);
}

/// The hand-written fixture: every byte below typed here, none from the writer.
const FIXTURE_MANIFEST: &str = r#"format_version = 2
name = "hand"
dt = 0.5

[provenance]
source = "typed by hand"
tool = "a text editor"
created = "2026-12-18T00:00:00Z"

[[inputs]]
name = "stick"
unit = "in"

[[outputs]]
name = "pitch rate"
unit = "deg/s"
order = 0

[[outputs]]
name = "alt"
unit = "ft"
order = 0

[data]
csv = "kernels.csv"
csv_crc32 = CSVCRC
tail = "tail.toml"
tail_crc32 = TAILCRC

[[pairs]]
input = "stick"
output = "pitch rate"
taps = 2
order = 0
column = "stick->pitch rate"
offset = 0

[[pairs]]
input = "stick"
output = "alt"
taps = 1
order = 0
column = "stick->alt"
offset = 16
"#;

const FIXTURE_CSV: &str = "k,t,stick->pitch rate,stick->alt\n0,0.0,1.5,0.0\n1,0.5,-0.5,\n";

const FIXTURE_TAIL: &str = r#"# typed by hand
states = 2
a = [
  [0.5, 0.0],
  [0.0, 1.0],
]

[[b]]
input = "stick"
column = [2.0, 1.0]

[[rows]]
input = "stick"
output = "pitch rate"
c = [0.25, 0.0]

[[rows]]
input = "stick"
output = "alt"
c = [0.0, 3.0]
"#;

fn write_fixture(dir: &Path, manifest: &str, csv: &str, tail: &str) -> std::path::PathBuf {
    let p = dir.join("hand.set");
    fs::create_dir_all(&p).unwrap();
    let m = manifest
        .replace("CSVCRC", &crc32fast::hash(csv.as_bytes()).to_string())
        .replace("TAILCRC", &crc32fast::hash(tail.as_bytes()).to_string());
    fs::write(p.join("manifest.toml"), m).unwrap();
    fs::write(p.join("kernels.csv"), csv).unwrap();
    fs::write(p.join("tail.toml"), tail).unwrap();
    p
}

#[test]
fn reads_a_hand_written_v2_fixture() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_fixture(dir.path(), FIXTURE_MANIFEST, FIXTURE_CSV, FIXTURE_TAIL);
    let s = load(&p).unwrap();
    let t = s.tail.as_ref().unwrap();
    assert_eq!(t.n_states, 2);
    assert_eq!(t.a, vec![0.5, 0.0, 0.0, 1.0]);
    assert_eq!(t.b, vec![2.0, 1.0]);
    assert_eq!(
        t.rows,
        vec![
            TailRow { input: 0, output: 0, c: vec![0.25, 0.0] },
            TailRow { input: 0, output: 1, c: vec![0.0, 3.0] }
        ]
    );
    // stick->pitch rate: v = [1.5, −0.5 + 0.25·2, 0.25·0.5·2, 0.25·0.25·2, …] = [1.5, 0, 0.25, 0.125];
    // H = running sum: 1.5, 1.5, 1.75, 1.875.
    let q = s.find("stick", "pitch rate").unwrap();
    assert_eq!(s.step_response(q, 2), vec![1.5, 1.5, 1.75, 1.875]);
    // stick->alt: v = [0, 3, 3, 3]: a pole at one, H = 0, 3, 6, 9.
    let alt = s.find("stick", "alt").unwrap();
    assert_eq!(s.step_response(alt, 3), vec![0.0, 3.0, 6.0, 9.0]);
    // Saved again it is written as format 2 and reads back the same.
    save(&s, dir.path().join("again.set")).unwrap();
    assert_eq!(load(dir.path().join("again.set")).unwrap(), s);
}

#[test]
fn every_malformed_v2_set_is_refused_naming_the_file_and_the_key() {
    let cases: &[(&str, &str, &str, &[&str])] = &[
        ("a row short", "  [0.0, 1.0],\n", "  [0.0],\n", &["tail.toml", "`a[1]`", "states"]),
        ("a rows", "  [0.0, 1.0],\n", "", &["tail.toml", "`a` has 1 rows"]),
        ("b short", "column = [2.0, 1.0]", "column = [2.0]", &["tail.toml", "`b[0].column`", "states"]),
        ("c long", "c = [0.25, 0.0]", "c = [0.25, 0.0, 1.0]", &["tail.toml", "`rows[0].c`"]),
        ("inf", "c = [0.0, 3.0]", "c = [0.0, inf]", &["tail.toml", "`rows[1].c[1]`", "not finite"]),
        ("nan in a", "[0.5, 0.0]", "[nan, 0.0]", &["tail.toml", "`a[0][0]`", "not finite"]),
        ("unknown output", "output = \"alt\"", "output = \"altitude\"", &["`rows[1].output`", "altitude"]),
        (
            "unknown input",
            "input = \"stick\"\ncolumn",
            "input = \"pedal\"\ncolumn",
            &["`b[0].input`", "pedal"],
        ),
        ("unknown key", "states = 2", "states = 2\nstate = 3", &["tail.toml", "unknown field `state`"]),
        ("duplicate row", "output = \"alt\"", "output = \"pitch rate\"", &["`rows[1]`", "has a row already"]),
        ("unstable", "[0.5, 0.0]", "[1.5, 0.0]", &["tail.toml", "modulus 1.5", "grows"]),
        ("huge states", "states = 2", "states = 99999999999", &["tail.toml", "`a` has 2 rows"]),
        ("not toml", "states = 2", "states = = 2", &["tail.toml", "line 2"]),
    ];
    for (what, from, to, want) in cases {
        assert!(FIXTURE_TAIL.contains(from), "{what}");
        let dir = tempfile::tempdir().unwrap();
        let p = write_fixture(dir.path(), FIXTURE_MANIFEST, FIXTURE_CSV, &FIXTURE_TAIL.replacen(from, to, 1));
        let e = load(&p).unwrap_err().to_string();
        for w in *want {
            assert!(e.contains(w), "{what}: {e:?} lacks {w:?}");
        }
    }
    // A row for a pair the manifest does not hold: a set with one pair only.
    let one_pair = FIXTURE_MANIFEST.split("\n[[pairs]]\n").take(2).collect::<Vec<_>>().join("\n[[pairs]]\n");
    let dir = tempfile::tempdir().unwrap();
    let csv = "k,t,stick->pitch rate\n0,0.0,1.5\n1,0.5,-0.5\n";
    let p = write_fixture(dir.path(), &one_pair, csv, FIXTURE_TAIL);
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains("tail.toml")
            && e.contains("`rows[1]`")
            && e.contains("stick->alt is not among the `[[pairs]]`"),
        "{e}"
    );

    // Manifest-level: the checksum, a missing file, version 1 naming a tail, version 2 naming none, version 3.
    let dir = tempfile::tempdir().unwrap();
    let p = write_fixture(dir.path(), FIXTURE_MANIFEST, FIXTURE_CSV, FIXTURE_TAIL);
    fs::write(p.join("tail.toml"), FIXTURE_TAIL.replace("3.0", "4.0")).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(
        e.contains("tail.toml") && e.contains("does not match data.tail_crc32") && e.contains("restore"),
        "{e}"
    );
    fs::remove_file(p.join("tail.toml")).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(e.contains("tail.toml") && e.contains("missing") && e.contains("restore"), "{e}");
    let manifest_cases: &[(&str, &str, &[&str])] = &[
        ("format_version = 2", "format_version = 1", &["manifest.toml", "`data.tail`", "format_version = 2"]),
        ("tail = \"tail.toml\"\n", "", &["manifest.toml", "`data.tail` is missing"]),
        ("tail_crc32 = TAILCRC\n", "", &["manifest.toml", "`data.tail_crc32`"]),
        (
            "tail = \"tail.toml\"",
            "tail = \"../tail.toml\"",
            &["manifest.toml", "`data.tail`", "plain file name"],
        ),
        ("format_version = 2", "format_version = 3", &["manifest.toml", "version 3", "newer convo"]),
    ];
    for (from, to, want) in manifest_cases {
        let dir = tempfile::tempdir().unwrap();
        let p = write_fixture(dir.path(), &FIXTURE_MANIFEST.replacen(from, to, 1), FIXTURE_CSV, FIXTURE_TAIL);
        let e = load(&p).unwrap_err().to_string();
        for w in *want {
            assert!(e.contains(w), "{to}: {e:?} lacks {w:?}");
        }
    }
}

fn one_pair(h: Vec<f64>, order: u8, tail: ModalTail) -> SignatureSet {
    SignatureSet {
        name: "one".into(),
        dt: 0.01,
        inputs: vec![Channel::new("u", "1")],
        outputs: vec![Channel::new("y", "1")],
        output_order: vec![order],
        signatures: vec![Signature { input: 0, output: 0, taps: h }],
        provenance: Provenance::default(),
        tail: Some(tail),
    }
}

#[test]
fn the_step_response_holds_the_tail_first_order_and_integrator() {
    // First order: v[k] = h0·δ + [k ≥ 1]·g·α^(k−1): H((k+1)dt) = h0 + g·(1 − α^k)/(1 − α).
    let (h0, g, alpha) = (0.25, 0.3, 0.97);
    let set = one_pair(
        vec![h0],
        0,
        ModalTail {
            n_states: 1,
            a: vec![alpha],
            b: vec![2.0],
            rows: vec![TailRow { input: 0, output: 0, c: vec![g / 2.0] }],
        },
    );
    let s = &set.signatures[0];
    let h = set.step_response(s, 499);
    assert_eq!(h.len(), 500);
    for (k, v) in h.iter().enumerate() {
        let exact = h0 + g * (1.0 - alpha.powi(k as i32)) / (1.0 - alpha);
        assert!((v - exact).abs() < 1e-12, "k {k}: {v} vs {exact}");
    }
    // Its span reaches the settled value h0 + g/(1 − α) to 1e-12 of the tail's size.
    let n = set.span(s);
    let settled = *set.step_response(s, n - 1).last().unwrap();
    assert!((settled - (h0 + g / (1.0 - alpha))).abs() < 1e-11 * g / (1.0 - alpha), "{settled}");

    // An integrator (a pole at one) on an order-1 output: v[k ≥ 1] = g, so the
    // stored form sums once to u_1[k] = h0 + g·k, and twice to H((k+1)dt) = (k+1)·h0 + g·k(k+1)/2.
    let set = one_pair(
        vec![h0],
        1,
        ModalTail {
            n_states: 1,
            a: vec![1.0],
            b: vec![1.0],
            rows: vec![TailRow { input: 0, output: 0, c: vec![g] }],
        },
    );
    let h = set.step_response(&set.signatures[0], 99);
    for (k, v) in h.iter().enumerate() {
        let kf = k as f64;
        let exact = (kf + 1.0) * h0 + g * kf * (kf + 1.0) / 2.0;
        assert!((v - exact).abs() < 1e-9, "k {k}: {v} vs {exact}");
    }
    // A pole at one alone has no decaying mode to wait for: its span is n + 2 cycles.
    assert_eq!(set.span(&set.signatures[0]), 3);
}

/// The direct convolution sum `G_N = Σ_{k ≤ N} v_ij[k]·F_j[N−k]`, summed `r_i` times.
fn reference(set: &SignatureSet, f: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let rows = f.len();
    let m = set.inputs.len();
    let mut y = vec![vec![0.0; set.outputs.len()]; rows];
    for s in &set.signatures {
        let t = set.tail.as_ref().unwrap();
        let c = t.rows.iter().find(|r| (r.input, r.output) == (s.input, s.output)).map(|r| r.c.as_slice());
        let v = expand(&s.taps, t, m, s.input, c, rows);
        for n in 0..rows {
            y[n][s.output] += (0..=n).map(|k| v[k] * f[n - k][s.input]).sum::<f64>();
        }
    }
    for i in 0..set.outputs.len() {
        for _ in 0..set.output_order[i] {
            let mut acc = 0.0;
            for row in y.iter_mut() {
                acc += row[i];
                row[i] = acc;
            }
        }
    }
    y
}

#[test]
fn batch_simulation_of_a_tailed_set_is_the_convolution_of_its_whole_kernel() {
    let set = tailed_set();
    let rows = 300;
    // Doublets and a ramp, so every mode is excited.
    let f: Vec<Vec<f64>> = (0..rows)
        .map(|n| {
            let e = if n < 20 {
                1.0
            } else if n < 40 {
                -1.0
            } else {
                0.0
            };
            vec![e, (n as f64 * 0.37).sin()]
        })
        .collect();
    let want = reference(&set, &f);
    let scale = want.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let inputs = InputSeries { dt: 0.1, t0: 0.0, n_inputs: 2, values: f.concat() };
    let got = simulate_with(&set, &inputs, Method::BlockFft).unwrap();
    assert_eq!(got.values.len(), 2 * rows);
    for (n, (g, w)) in got.values.chunks_exact(2).zip(&want).enumerate() {
        for i in 0..2 {
            assert!((g[i] - w[i]).abs() < 1e-12 * scale, "row {n}, output {i}: {} vs {}", g[i], w[i]);
        }
    }
    // Streamed, a block at a time (the state carried from block to block), with the trims.
    let mut csv = String::from("t,e,g\n");
    for (n, r) in f.iter().enumerate() {
        csv.push_str(&format!("{:?},{:?},{:?}\n", n as f64 * 0.1, r[0], r[1]));
    }
    let mut input = InputRows::new(Path::new("IN.csv"), csv.as_bytes(), &set.inputs, set.dt, true).unwrap();
    let mut out = Vec::new();
    assert_eq!(simulate_stream(&set, &mut input, true, Method::BlockFft, &mut out).unwrap(), rows);
    let text = String::from_utf8(out).unwrap();
    for (n, line) in text.lines().skip(1).enumerate() {
        let v: Vec<f64> = line.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        assert!((v[0] - want[n][0]).abs() < 1e-12 * scale, "row {n}: {line}");
        assert!((v[1] - (want[n][1] + 0.5)).abs() < 1e-12 * scale, "row {n}: {line}");
    }
    // The real-time engine flies the tail too: the same outputs cycle by cycle.
    let got = simulate_with(&set, &inputs, Method::Engine).unwrap();
    for (n, (g, w)) in got.values.chunks_exact(2).zip(&want).enumerate() {
        for i in 0..2 {
            assert!((g[i] - w[i]).abs() < 1e-12 * scale, "engine, row {n}, output {i}: {} vs {}", g[i], w[i]);
        }
    }
}

#[test]
fn convert_scales_the_tail_with_the_heads() {
    let set = tailed_set();
    let step = |s: &SignatureSet, i: &str, o: &str| {
        let p = s.find(i, o).unwrap();
        s.step_response(p, 60)
    };
    // Output q in deg/s: every q pair's whole response × 57.3; input g in m/s: its pairs' ÷ 0.3048.
    let mut deg = set.clone();
    convert_unit(&mut deg, Side::Output, "q", 57.3, "deg/s").unwrap();
    let mut ms = set.clone();
    convert_unit(&mut ms, Side::Input, "g", 0.3048, "m/s").unwrap();
    for (i, o) in [("e", "q"), ("g", "q"), ("e", "h"), ("g", "h")] {
        // The reference: the test's own expansion of the original, scaled.
        let before = step(&set, i, o);
        let fq = if o == "q" { 57.3 } else { 1.0 };
        let fg = if i == "g" { 1.0 / 0.3048 } else { 1.0 };
        for (k, (a, b)) in step(&deg, i, o).iter().zip(&before).enumerate() {
            assert!((a - fq * b).abs() <= 1e-12 * (fq * b).abs().max(1e-300), "{i}->{o} deg k {k}");
        }
        for (k, (a, b)) in step(&ms, i, o).iter().zip(&before).enumerate() {
            assert!((a - fg * b).abs() <= 1e-12 * (fg * b).abs().max(1e-300), "{i}->{o} m/s k {k}");
        }
    }
    // The matrices themselves: q's rows × 57.3, g's column of b ÷ 0.3048, a untouched.
    let (t0, t1, t2) = (set.tail.as_ref().unwrap(), deg.tail.as_ref().unwrap(), ms.tail.as_ref().unwrap());
    assert_eq!(t1.rows[0].c, t0.rows[0].c.iter().map(|c| c * 57.3).collect::<Vec<_>>());
    assert_eq!(t1.rows[2].c, t0.rows[2].c);
    assert_eq!(t2.b[1], t0.b[1] * (1.0 / 0.3048));
    assert_eq!(t2.b[0], t0.b[0]);
    assert_eq!((t1.a.clone(), t2.a.clone()), (t0.a.clone(), t0.a.clone()));
}

/// A configuration set holding `pairs` of `from` with its own tail `tail`.
fn library_with(dir: &Path, baseline: &SignatureSet, config: &SignatureSet, pairs: &[&str]) -> Library {
    Library::create(dir, "lib", "", baseline).unwrap();
    let names: Vec<String> = pairs.iter().map(|p| p.to_string()).collect();
    Library::add(dir, "c", "", config, "test", Pick::Pairs(&names)).unwrap();
    Library::open(dir).unwrap()
}

#[test]
fn an_override_replaces_its_pair_whole_and_two_tails_merge_exactly() {
    let baseline = tailed_set();
    let len = 200;
    let kernel = |s: &SignatureSet, i: &str, o: &str| {
        let p = s.find(i, o).unwrap();
        convo_signatures::tail::stored_kernel(s, p, len)
    };
    // 1. A configuration without a tail overriding e->q: the resolved set keeps no row for it.
    let mut plain = baseline.clone();
    plain.tail = None;
    plain.signatures[0].taps = vec![0.7, -0.7];
    let dir = tempfile::tempdir().unwrap();
    let lib = library_with(&dir.path().join("a.lib"), &baseline, &plain, &["e->q"]);
    let r = lib.resolve("c").unwrap();
    let t = r.tail.as_ref().unwrap();
    assert!(t.rows.iter().all(|x| (x.input, x.output) != (0, 0)), "the overridden pair's row is dropped");
    assert_eq!(t.rows.len(), 2);
    let mut want = vec![0.0; len];
    want[..2].copy_from_slice(&[0.7, -0.7]);
    assert_eq!(kernel(&r, "e", "q"), want);
    // The kept pairs are the baseline's, by the test's own expansion.
    let bt = baseline.tail.as_ref().unwrap();
    for (i, o, row) in [("g", "q", 1), ("e", "h", 2)] {
        let s = baseline.find(i, o).unwrap();
        let exp = expand(&s.taps, bt, 2, s.input, Some(&bt.rows[row].c), len);
        for (k, (a, b)) in kernel(&r, i, o).iter().zip(&exp).enumerate() {
            assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-3), "{i}->{o} k {k}: {a} vs {b}");
        }
    }

    // 2. A configuration with a tail of its own (one state, input e only) for e->q and e->h.
    let config = SignatureSet {
        name: "cfg".into(),
        dt: 0.1,
        inputs: vec![Channel::new("e", "in")],
        outputs: vec![Channel::new("q", "rad/s"), Channel { trim: 0.5, ..Channel::new("h", "ft") }],
        output_order: vec![0, 1],
        signatures: vec![
            Signature { input: 0, output: 0, taps: vec![0.2, 0.1] },
            Signature { input: 0, output: 1, taps: vec![0.3] },
        ],
        provenance: Provenance::default(),
        tail: Some(ModalTail {
            n_states: 1,
            a: vec![0.8],
            b: vec![1.5],
            rows: vec![
                TailRow { input: 0, output: 0, c: vec![-0.4] },
                TailRow { input: 0, output: 1, c: vec![0.01] },
            ],
        }),
    };
    let dir2 = tempfile::tempdir().unwrap();
    let lib = library_with(&dir2.path().join("b.lib"), &baseline, &config, &["e->q", "e->h"]);
    let r = lib.resolve("c").unwrap();
    let t = r.tail.as_ref().unwrap();
    assert_eq!(t.n_states, 4, "the baseline's 3 states (g->q keeps its row) and the configuration's 1");
    assert_eq!(t.rows.len(), 3);
    // e->q: 0.2, 0.1 + (−0.4)·1.5, then −0.4·0.8^(k−1)·1.5, written out here.
    let eq = kernel(&r, "e", "q");
    for (k, v) in eq.iter().enumerate() {
        let head = [0.2, 0.1].get(k).copied().unwrap_or(0.0);
        let exact = head + if k >= 1 { -0.4 * 0.8f64.powi(k as i32 - 1) * 1.5 } else { 0.0 };
        assert!((v - exact).abs() < 1e-15, "e->q k {k}: {v} vs {exact}");
    }
    let eh = kernel(&r, "e", "h");
    for (k, v) in eh.iter().enumerate() {
        let exact = if k == 0 { 0.3 } else { 0.01 * 0.8f64.powi(k as i32 - 1) * 1.5 };
        assert!((v - exact).abs() < 1e-15, "e->h k {k}: {v} vs {exact}");
    }
    // g->q is still the baseline's whole kernel; g->h has no row anywhere.
    let s = baseline.find("g", "q").unwrap();
    let exp = expand(&s.taps, bt, 2, 1, Some(&bt.rows[1].c), len);
    for (k, (a, b)) in kernel(&r, "g", "q").iter().zip(&exp).enumerate() {
        assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-3), "g->q k {k}: {a} vs {b}");
    }
    assert_eq!(kernel(&r, "g", "h")[1..], vec![0.0; len - 1][..]);
    // Saved and read back, the merged set is the same.
    save(&r, dir2.path().join("r.set")).unwrap();
    assert_eq!(load(dir2.path().join("r.set")).unwrap(), r);
}

#[test]
fn library_add_picks_a_pair_whose_tail_alone_differs_and_save_refuses_a_bad_tail() {
    let baseline = tailed_set();
    // Only g->q's tail row changes (its head is the same): the pick sees the tail.
    let mut from = baseline.clone();
    from.tail.as_mut().unwrap().rows[1].c[0] = 0.06;
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("p.lib");
    Library::create(&lib, "lib", "", &baseline).unwrap();
    let taken = Library::add(&lib, "c", "", &from, "test", Pick::Differing(1e-9)).unwrap();
    assert_eq!(taken, vec!["g->q".to_string()]);
    // The configuration's set holds g->q's row (its own tail: input g's column of b only).
    let c = &Library::open(&lib).unwrap().configurations[0].overrides;
    let t = c.tail.as_ref().unwrap();
    assert_eq!((c.inputs.len(), t.b.clone(), t.rows.len()), (1, vec![0.5, 0.2, 0.0], 1));
    assert_eq!(t.rows[0].c, vec![0.06, 0.0, 0.0]);

    // A tail row of the wrong size is refused before anything is written.
    let mut bad = baseline.clone();
    bad.tail.as_mut().unwrap().rows[0].c.pop();
    let e = save(&bad, dir.path().join("bad.set")).unwrap_err().to_string();
    assert!(e.contains("tail row 0") && e.contains("2 coefficients"), "{e}");
    assert!(!dir.path().join("bad.set").exists());
}

#[test]
fn a_configuration_that_would_raise_a_tailed_pair_is_refused() {
    let baseline = tailed_set();
    // g->q from a set where q is integrated once: q's other pairs (e->q has a tail) would be raised.
    let mut config = baseline.clone();
    config.tail = None;
    config.output_order = vec![1, 1];
    let dir = tempfile::tempdir().unwrap();
    Library::create(dir.path().join("l.lib"), "lib", "", &baseline).unwrap();
    let e = Library::add(dir.path().join("l.lib"), "c", "", &config, "test", Pick::Pairs(&["g->q".into()]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("e->q") && e.contains("modal tail") && e.contains("order 0"), "{e}");
}

#[test]
fn inspect_shows_the_tail_and_the_format_version() {
    let set = tailed_set();
    let ins = convo_signatures::inspect::inspect(&set);
    assert_eq!(ins.format_version, 2);
    let t = ins.tail.as_ref().unwrap();
    // The moduli of a: the pole at one, and |0.9 ± 0.05i| = √0.8125 twice.
    assert!(
        (t.moduli[0] - 1.0).abs() < 1e-12 && (t.moduli[1] - 0.8125f64.sqrt()).abs() < 1e-12,
        "{:?}",
        t.moduli
    );
    assert!(t.slowest_time_constant.is_infinite());
    // Inputs with a row: both; (n² + n)·2 + 3 rows · n = 24 + 9.
    assert_eq!(t.macs_per_cycle, 33);
    let table = ins.render();
    assert!(table.lines().next().unwrap().ends_with("format version 2"), "{table}");
    assert!(table.contains("e->q*") && table.contains("g->h ") && !table.contains("g->h*"), "{table}");
    assert!(
        table.contains("head and tail): 3 states, 3 rows") && table.contains("33 multiply-adds"),
        "{table}"
    );
    // e->q's final: the head's sum plus the tail's, c·(I − a)⁻¹·b over the decaying block — for
    // a 2×2 rotation-scaling block [[0.9, 0.05], [−0.05, 0.9]]: I − a = [[0.1, −0.05], [0.05, 0.1]],
    // (I − a)⁻¹ = [[0.1, 0.05], [−0.05, 0.1]] / 0.0125.
    let inv = [[0.1 / 0.0125, 0.05 / 0.0125], [-0.05 / 0.0125, 0.1 / 0.0125]];
    let (c, b) = ([0.2, -0.1], [1.0, 0.0]);
    let tail_sum: f64 = (0..2).map(|p| (0..2).map(|q| c[p] * inv[p][q] * b[q]).sum::<f64>()).sum();
    let eq = ins.pairs.iter().find(|p| p.pair == "e->q").unwrap();
    assert!(
        eq.tail && (eq.final_value - (0.25 + tail_sum)).abs() < 1e-9,
        "{} vs {}",
        eq.final_value,
        0.25 + tail_sum
    );
    let plain = SignatureSet { tail: None, ..set };
    assert_eq!(convo_signatures::inspect::inspect(&plain).format_version, 1);
}
