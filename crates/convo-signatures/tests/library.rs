//! Libraries: creating, adding, validating (every error names the
//! configuration and the pair), resolving (provenance, integration order),
//! and gust/control separability through the engine.

use convo_signatures::library::{self, Library, LibraryError, Pick, SAME_WITHIN};
use convo_signatures::series::InputSeries;
use convo_signatures::simulate::simulate;
use convo_signatures::{io, Channel, Provenance, Signature, SignatureSet};
use std::path::Path;

const DT: f64 = 0.04;

/// A damped-oscillation kernel, `n` taps, its own shape per seed.
fn kernel(n: usize, seed: f64) -> Vec<f64> {
    (0..n)
        .map(|k| (-(k as f64) * 0.05 * seed).exp() * (k as f64 * 0.3 * seed).sin() * 0.01 + 1e-4 * seed)
        .collect()
}

/// Inputs lat (control) and w_g (gust); outputs v and phi (order 0).
fn baseline() -> SignatureSet {
    let mut lat = Channel::new("lat", "in");
    lat.role = Some("control".into());
    let mut wg = Channel::new("w_g", "ft/s");
    wg.role = Some("w_g".into());
    let mut v = Channel::new("v", "ft/s");
    v.trim = 2.0;
    SignatureSet {
        name: "hover".into(),
        dt: DT,
        inputs: vec![lat, wg],
        outputs: vec![v, Channel::new("phi", "rad")],
        output_order: vec![0, 0],
        signatures: vec![
            Signature { input: 0, output: 0, taps: kernel(60, 1.0) },
            Signature { input: 0, output: 1, taps: kernel(80, 1.3) },
            Signature { input: 1, output: 0, taps: kernel(50, 0.7) },
            Signature { input: 1, output: 1, taps: kernel(40, 1.9) },
        ],
        provenance: Provenance { source: "hand-made baseline".into(), ..Provenance::default() },
        tail: None,
    }
}

/// The baseline with the pairs `names` replaced by other kernels.
fn modified(names: &[&str]) -> SignatureSet {
    let mut set = baseline();
    for s in set.signatures.iter_mut() {
        let name = format!("{}->{}", ["lat", "w_g"][s.input], ["v", "phi"][s.output]);
        if names.contains(&name.as_str()) {
            s.taps = kernel(s.taps.len() + 7, 2.3 + s.input as f64);
        }
    }
    set.provenance.source = format!("modified {}", names.join(","));
    set
}

fn new_library(dir: &Path) {
    Library::create(dir, "hover", "test vehicle", &baseline()).unwrap();
}

/// Row-major inputs (lat, w_g) over `n` cycles.
fn series(n: usize, lat: impl Fn(usize) -> f64, wg: impl Fn(usize) -> f64) -> InputSeries {
    InputSeries { dt: DT, t0: 0.0, n_inputs: 2, values: (0..n).flat_map(|k| [lat(k), wg(k)]).collect() }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn gust_and_control_responses_are_separable() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("hover.lib");
    new_library(&dir);
    let taken = Library::add(
        &dir,
        "gusty",
        "stiffer gust response",
        &modified(&["w_g->v", "w_g->phi"]),
        "m1",
        Pick::Differing(SAME_WITHIN),
    )
    .unwrap();
    assert_eq!(taken, ["w_g->v", "w_g->phi"], "without --pairs: the pairs that differ");
    let lat_list = ["lat->v".to_string()];
    Library::add(
        &dir,
        "sharp",
        "quicker lateral response",
        &modified(&["lat->v", "lat->phi"]),
        "m2",
        Pick::Pairs(&lat_list),
    )
    .unwrap();
    let sets = library::load(&dir).unwrap();
    let keys: Vec<&str> = sets.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["baseline", "gusty", "sharp"]);
    let (base, gusty, sharp) = (&sets[0].1, &sets[1].1, &sets[2].1);

    // Stored pairs: the untouched ones are the baseline's, bit for bit.
    let b = baseline();
    for (name, set, changed) in [("gusty", gusty, vec![2, 3]), ("sharp", sharp, vec![0])] {
        for (k, s) in set.signatures.iter().enumerate() {
            assert_eq!(
                bits(&s.taps) == bits(&b.signatures[k].taps),
                !changed.contains(&k),
                "{name}: pair {}",
                set.pair_name(s)
            );
        }
    }
    // Control-only input: the gust configuration flies exactly like the baseline, and vice versa.
    let n = 300;
    let control = series(n, |k| if k >= 5 { 1.0 } else { 0.0 } + (k as f64 * 0.1).sin(), |_| 0.0);
    let gust = series(n, |_| 0.0, |k| (k as f64 * 0.37).cos() * 3.0 - 0.5);
    let run = |set: &SignatureSet, inputs: &InputSeries| simulate(set, inputs).unwrap().values;
    assert_eq!(
        bits(&run(gusty, &control)),
        bits(&run(base, &control)),
        "control response touched by a gust configuration"
    );
    assert_eq!(
        bits(&run(sharp, &gust)),
        bits(&run(base, &gust)),
        "gust response touched by a control configuration"
    );
    // …and each configuration does change what it overrides.
    assert_ne!(run(gusty, &gust), run(base, &gust));
    assert_ne!(run(sharp, &control), run(base, &control));
    // Independent reference for the changed response: Eq. 3 written out for lat->v of `sharp`.
    let w = &modified(&["lat->v"]).signatures[0].taps;
    let out = run(sharp, &control);
    for nn in [0, 17, 299] {
        let g: f64 =
            (0..=nn).filter(|&k| nn - k < w.len()).map(|k| control.row(k)[0] * w[nn - k]).sum::<f64>()
                + (0..=nn)
                    .filter(|&k| nn - k < b.signatures[2].taps.len())
                    .map(|k| control.row(k)[1] * b.signatures[2].taps[nn - k])
                    .sum::<f64>();
        assert!((out[2 * nn] - g).abs() <= 1e-12 * (1.0 + g.abs()), "cycle {nn}: {} vs {g}", out[2 * nn]);
    }

    // Provenance says which pair came from where.
    let steps = sharp.provenance.steps.join("\n");
    assert!(steps.contains("from configuration sharp") && steps.contains("lat->v"), "{steps}");
    assert!(steps.contains("from the baseline: lat->phi, w_g->v, w_g->phi"), "{steps}");
    assert!(
        sharp.provenance.source.contains("configuration sharp")
            && sharp.provenance.source.contains("quicker")
    );
    // Same channels, same order everywhere (the flight loop needs it).
    assert!(sets.iter().all(|(_, s)| s.inputs == b.inputs && s.outputs == b.outputs && s.dt == DT));
}

#[test]
fn an_override_at_a_higher_order_redifferences_the_other_pairs_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lib");
    new_library(&dir);
    // lat->phi becomes an integrator: order 1, stored taps w' = Δw of a ramp-producing kernel.
    let mut from = baseline();
    from.output_order[1] = 1;
    from.signatures[1].taps = vec![0.002, 0.003, -0.001]; // u_1 = 0.002, 0.005, 0.004 → rate 0.004/cycle
    from.signatures[3].taps = vec![0.0]; // not taken
    let only = ["lat->phi".to_string()];
    Library::add(&dir, "integrating", "", &from, "hand", Pick::Pairs(&only)).unwrap();
    let lib = Library::open(&dir).unwrap();
    let set = lib.resolve("integrating").unwrap();
    assert_eq!(set.output_order, vec![0, 1]);
    // w_g->phi (baseline, order 0) is now stored differenced once: one tap longer, same step response.
    let b = baseline();
    let (bw, rw) = (&b.signatures[3].taps, &set.signatures[3].taps);
    assert_eq!(rw.len(), bw.len() + 1);
    let mut h_ref = Vec::new();
    let mut acc = 0.0;
    for k in 0..bw.len() + 20 {
        acc += bw.get(k).copied().unwrap_or(0.0);
        h_ref.push(acc);
    }
    let h = set.step_response(&set.signatures[3], 20 - 1);
    assert_eq!(h.len(), h_ref.len());
    for (a, r) in h.iter().zip(&h_ref) {
        assert!((a - r).abs() <= 1e-15 * (1.0 + r.abs()), "{a} vs {r}");
    }
    // The integrator's step response: sum of 0.002, 0.005, 0.004, 0.004, …
    let hi = set.step_response(&set.signatures[1], 3);
    let expect = [0.002, 0.007, 0.011, 0.015, 0.019, 0.023];
    assert!(hi.iter().zip(expect).all(|(a, e)| (a - e).abs() < 1e-15), "{hi:?}");
    assert!(set
        .provenance
        .steps
        .iter()
        .any(|s| s.contains("w_g->phi (baseline) differenced from order 0 to 1")));
    // v's pairs are untouched.
    assert_eq!(bits(&set.signatures[0].taps), bits(&b.signatures[0].taps));

    // The other way round: a baseline with phi integrated, an override at order 0.
    let dir2 = tmp.path().join("lib2");
    Library::create(&dir2, "hover", "", &set).unwrap();
    let pair = ["w_g->phi".to_string()];
    Library::add(&dir2, "settling", "", &b, "order 0", Pick::Pairs(&pair)).unwrap();
    let set2 = Library::open(&dir2).unwrap().resolve("settling").unwrap();
    assert_eq!(set2.output_order, vec![0, 1]);
    assert_eq!(set2.signatures[3].taps.len(), bw.len() + 1);
    let h2 = set2.step_response(&set2.signatures[3], 19);
    assert!(h2.iter().zip(&h_ref).all(|(a, r)| (a - r).abs() <= 1e-15 * (1.0 + r.abs())));
    assert!(set2
        .provenance
        .steps
        .iter()
        .any(|s| s.contains("w_g->phi (configuration) differenced from order 0 to 1")));
    assert_eq!(
        bits(&set2.signatures[1].taps),
        bits(&set.signatures[1].taps),
        "the integrator stays as it was"
    );
}

/// Writes a configuration by hand (bypassing `add`'s checks) and lists it.
fn hand_config(dir: &Path, name: &str, set: &SignatureSet) {
    io::save(set, dir.join("configs").join(format!("{name}.set"))).unwrap();
    let index = dir.join("library.toml");
    let mut text = std::fs::read_to_string(&index).unwrap();
    text.push_str(&format!("\n[[configurations]]\nname = \"{name}\"\n"));
    std::fs::write(index, text).unwrap();
}

fn one_pair(input: Channel, output: Channel, dt: f64) -> SignatureSet {
    SignatureSet {
        name: "c".into(),
        dt,
        inputs: vec![input],
        outputs: vec![output],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![0.1, 0.2] }],
        provenance: Provenance::default(),
        tail: None,
    }
}

#[test]
fn validation_errors_name_the_configuration_and_the_pair() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lib");
    new_library(&dir);
    let v = || {
        let mut c = Channel::new("v", "ft/s");
        c.trim = 2.0;
        c
    };
    hand_config(&dir, "unknown", &one_pair(Channel::new("ped", "in"), v(), DT));
    hand_config(&dir, "other-dt", &one_pair(Channel::new("lat", "in"), v(), 0.02));
    hand_config(&dir, "metres", &one_pair(Channel::new("lat", "in"), Channel::new("v", "m/s"), DT));
    hand_config(&dir, "trimmed", &one_pair(Channel::new("lat", "in"), Channel::new("v", "ft/s"), DT));
    let lib = Library::open(&dir).unwrap();
    let problems = lib.problems();
    assert_eq!(problems.len(), 4, "{problems:#?}");
    let text: Vec<String> = problems.iter().map(|e| e.to_string()).collect();
    let expect = [
        ("configuration unknown, pair ped->v", "not a pair of the baseline"),
        ("configuration other-dt, pair lat->v", "dt = 0.02 s but the baseline's dt is 0.04 s"),
        ("configuration metres, pair lat->v", "output v is in \"m/s\" but the baseline's is in \"ft/s\""),
        ("configuration trimmed, pair lat->v", "output v has trim 0 but the baseline's is 2"),
    ];
    for ((who, what), t) in expect.iter().zip(&text) {
        assert!(t.contains("library hover") && t.contains(who) && t.contains(what), "{t}");
    }
    assert!(matches!(problems[0], LibraryError::UnknownPair { .. }));
    assert!(matches!(problems[1], LibraryError::Dt { .. }));
    assert!(matches!(problems[2], LibraryError::Unit { .. }));
    assert!(matches!(problems[3], LibraryError::Trim { .. }));
    // resolve refuses an invalid configuration with the same error; load refuses the library.
    assert!(lib.resolve("metres").unwrap_err().to_string().contains("configuration metres, pair lat->v"));
    assert!(library::load(&dir).is_err());
    // add refuses before writing anything.
    let e = Library::add(
        &dir,
        "more",
        "",
        &one_pair(Channel::new("ped", "in"), v(), DT),
        "x",
        Pick::Differing(SAME_WITHIN),
    )
    .unwrap_err();
    assert!(e.to_string().contains("configuration more, pair ped->v"), "{e}");
    assert!(!dir.join("configs/more.set").exists());
    // Unknown configuration lists the valid ones.
    let e = lib.resolve("nope").unwrap_err().to_string();
    assert!(e.contains("\"nope\"") && e.contains("baseline, unknown, other-dt, metres, trimmed"), "{e}");
}

#[test]
fn index_and_add_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lib");
    new_library(&dir);
    let e = Library::create(&dir, "again", "", &baseline()).unwrap_err().to_string();
    assert!(e.contains("not empty"), "{e}");
    for (name, what) in
        [("baseline", "reserved"), ("a/b", "not a usable configuration name"), (".x", "not a usable")]
    {
        let e = Library::add(&dir, name, "", &modified(&["lat->v"]), "m", Pick::Differing(SAME_WITHIN))
            .unwrap_err()
            .to_string();
        assert!(e.contains(what), "{name}: {e}");
    }
    let e = Library::add(&dir, "same", "", &baseline(), "copy", Pick::Differing(SAME_WITHIN))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no pair of copy differs"), "{e}");
    let e = Library::add(&dir, "x", "", &modified(&["lat->v"]), "m", Pick::Pairs(&["lat->r".to_string()]))
        .unwrap_err();
    assert!(e.to_string().contains("has no pair lat->r"), "{e}");
    Library::add(&dir, "x", "", &modified(&["lat->v"]), "m", Pick::Differing(SAME_WITHIN)).unwrap();
    let e = Library::add(&dir, "x", "", &modified(&["lat->v"]), "m", Pick::Differing(SAME_WITHIN))
        .unwrap_err()
        .to_string();
    assert!(e.contains("exists already"), "{e}");
    let index = dir.join("library.toml");
    let text = std::fs::read_to_string(&index).unwrap();
    std::fs::write(&index, text.replace("description = \"test vehicle\"", "descr = 1")).unwrap();
    let e = Library::open(&dir).unwrap_err().to_string();
    assert!(e.contains("library.toml") && e.contains("descr"), "{e}");
    std::fs::write(&index, format!("{text}\n[[configurations]]\nname = \"x\"\n")).unwrap();
    let e = Library::open(&dir).unwrap_err().to_string();
    assert!(e.contains("`configurations[1].name` = \"x\" is listed twice"), "{e}");
    std::fs::write(&index, format!("{text}\n[[configurations]]\nname = \"gone\"\n")).unwrap();
    let e = Library::open(&dir).unwrap_err().to_string();
    assert!(e.contains("configuration gone") && e.contains("gone.set"), "{e}");
    std::fs::write(&index, &text).unwrap();
    std::fs::create_dir_all(dir.join("configs/stray.set")).unwrap();
    let lib = Library::open(&dir).unwrap();
    assert!(lib.notes.iter().any(|n| n.contains("stray.set") && n.contains("not listed")), "{:?}", lib.notes);
}

#[test]
fn a_set_that_cannot_be_loaded_is_the_errors_source() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lib");
    new_library(&dir);
    let set = dir.join(library::BASELINE);
    if set.is_dir() {
        std::fs::remove_dir_all(&set).unwrap();
    } else {
        std::fs::remove_file(&set).unwrap();
    }
    let e = library::load(&dir).unwrap_err();
    assert!(matches!(e, LibraryError::Baseline { .. }), "{e}");
    let cause = std::error::Error::source(&e).expect("the set's error is the source");
    let cause = cause.downcast_ref::<Box<io::IoError>>().expect("the real io::IoError (boxed)");
    // The message still names the cause, so a top line alone says it all.
    assert!(e.to_string().contains(&cause.to_string()), "{e}");
}
