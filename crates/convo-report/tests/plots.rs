//! Figures on disk: files written and valid (SVG well-formed with the
//! expected text, PNG with its signature and size, lines drawn in the legend
//! colours), errors for unknown pairs, units, bad data and unwritable paths.

use convo_report::{
    plot_scores, plot_set, plot_set_with, plot_trial, Metric, ReportError, ScoreChart, SetPlotOptions, Trial,
};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::path::{Path, PathBuf};

/// A one-input, two-output set: `v` with the step response `gain·(1 − e^{−t/τ})`
/// and `phi` with half of it, both order 0.
fn set(name: &str, gain: f64, tau: f64, v_unit: &str) -> SignatureSet {
    let dt = 0.05;
    let h = |t: f64| gain * (1.0 - (-t / tau).exp());
    let w: Vec<f64> = (0..60).map(|k| h((k + 1) as f64 * dt) - h(k as f64 * dt)).collect();
    SignatureSet {
        name: name.into(),
        dt,
        inputs: vec![Channel::new("lat_stick", "in")],
        outputs: vec![Channel::new("v", v_unit), Channel::new("phi", "rad")],
        output_order: vec![0, 0],
        signatures: vec![
            Signature { input: 0, output: 0, taps: w.clone() },
            Signature { input: 0, output: 1, taps: w.iter().map(|x| 0.5 * x).collect() },
        ],
        provenance: Provenance::default(),
        tail: None,
    }
}

/// Checks that `svg` is well-formed tag by tag (every element closed in
/// order, one `svg` root) and returns its text content, entities decoded.
fn svg_text(svg: &str) -> String {
    assert!(svg.trim_start().starts_with("<svg") || svg.trim_start().starts_with("<?xml"), "no svg root");
    let mut stack: Vec<String> = Vec::new();
    let mut text = String::new();
    let mut rest = svg;
    let mut roots = 0;
    while let Some(open) = rest.find('<') {
        text.push_str(&rest[..open]);
        text.push(' ');
        let close = rest[open..].find('>').expect("unterminated tag") + open;
        let tag = &rest[open + 1..close];
        rest = &rest[close + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "mismatched </{name}>");
        } else {
            let name = tag.split_whitespace().next().unwrap_or("").trim_end_matches('/').to_string();
            if stack.is_empty() {
                roots += 1;
                assert_eq!(name, "svg");
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    assert_eq!(roots, 1);
    text.push_str(rest);
    text.replace("&gt;", ">")
        .replace("&lt;", "<")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Decodes a PNG: (width, height, RGB or RGBA bytes, channels).
fn decode_png(path: &Path) -> (u32, u32, Vec<u8>, usize) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf, info.color_type.samples())
}

/// Number of pixels within 40 (per channel) of `rgb`.
fn pixels_near(buf: &[u8], channels: usize, rgb: (u8, u8, u8)) -> usize {
    buf.chunks(channels)
        .filter(|p| {
            (p[0] as i32 - rgb.0 as i32).abs() < 40
                && (p[1] as i32 - rgb.1 as i32).abs() < 40
                && (p[2] as i32 - rgb.2 as i32).abs() < 40
        })
        .count()
}

#[test]
fn plot_set_writes_svg_and_png_per_pair_with_units_and_legend() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plots"); // created by plot_set
    let (a, b) = (set("a", 2.0, 0.5, "ft/s"), set("b", 1.5, 1.0, "ft/s"));
    let opts = SetPlotOptions { size: (640, 720), heading: "test family".into(), ..Default::default() };
    let files =
        plot_set_with(&[("baseline", &a), ("slow roll", &b)], &["lat_stick->v"], &out, &opts).unwrap();
    assert_eq!(files, vec![out.join("lat_stick-to-v.svg"), out.join("lat_stick-to-v.png")]);

    let text = svg_text(&std::fs::read_to_string(&files[0]).unwrap());
    for expected in [
        "lat_stick->v — test family",
        "baseline",
        "slow roll",
        "v per unit lat_stick [ft/s / in]",
        "dv/dt per unit lat_stick [ft/s² / in]",
        "d²v/dt² per unit lat_stick [ft/s³ / in]",
        "time [s]",
    ] {
        assert!(text.contains(expected), "SVG lacks {expected:?}");
    }

    let (w, h, buf, ch) = decode_png(&files[1]);
    assert_eq!((w, h), (640, 720));
    // The heading is drawn (text from the embedded font): dark pixels in the top 30 rows.
    let top = &buf[..30 * w as usize * ch];
    assert!(pixels_near(top, ch, (0, 0, 0)) > 50, "heading text missing");
    // Both configurations' colours (tab10 blue and orange) are drawn.
    assert!(pixels_near(&buf, ch, (31, 119, 180)) > 200, "first configuration's lines missing");
    assert!(pixels_near(&buf, ch, (255, 127, 14)) > 200, "second configuration's lines missing");
    // No temporary files are left behind.
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn plot_set_without_pairs_plots_every_pair_of_the_first_configuration() {
    let dir = tempfile::tempdir().unwrap();
    let a = set("a", 2.0, 0.5, "ft/s");
    let files = plot_set(&[("a", &a)], &[], dir.path()).unwrap();
    let names: Vec<PathBuf> = files.iter().map(|p| PathBuf::from(p.file_name().unwrap())).collect();
    let expect: Vec<PathBuf> =
        ["lat_stick-to-v.svg", "lat_stick-to-v.png", "lat_stick-to-phi.svg", "lat_stick-to-phi.png"]
            .iter()
            .map(PathBuf::from)
            .collect();
    assert_eq!(names, expect);
    let (w, h, _, _) = decode_png(&files[3]);
    assert_eq!((w, h), SetPlotOptions::default().size);
    let text = svg_text(&std::fs::read_to_string(&files[2]).unwrap());
    assert!(text.contains("phi per unit lat_stick [rad / in]"));
    assert!(text.contains("dphi/dt per unit lat_stick [rad/s / in]"));
}

#[test]
fn configurations_on_other_cycles_share_the_axes_and_repeated_pairs_are_plotted_once() {
    let dir = tempfile::tempdir().unwrap();
    let a = set("a", 2.0, 0.5, "ft/s");
    let mut b = set("b", 2.0, 0.5, "ft/s");
    b.dt = 0.02; // 60 taps now span 1.2 s instead of 3 s
    let files =
        plot_set(&[("40 ms", &a), ("20 ms", &b)], &["lat_stick->v", "lat_stick->v"], dir.path()).unwrap();
    assert_eq!(files.len(), 2);
    let text = svg_text(&std::fs::read_to_string(&files[0]).unwrap());
    assert!(text.contains("40 ms") && text.contains("20 ms"));
}

#[test]
fn unknown_pair_names_it_and_lists_the_valid_pairs_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (set("a", 2.0, 0.5, "ft/s"), set("b", 1.0, 0.5, "ft/s"));
    for bad in ["lat_stick->w", "pedals->v", "lat_stick-v"] {
        let err =
            plot_set(&[("baseline", &a), ("other", &b)], &["lat_stick->v", bad], dir.path()).unwrap_err();
        match &err {
            ReportError::UnknownPair { config, pair, valid } => {
                assert_eq!(config, "baseline");
                assert_eq!(pair, bad);
                assert_eq!(valid, "lat_stick->v, lat_stick->phi");
            }
            other => panic!("expected UnknownPair, got {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.contains(bad) && msg.contains("lat_stick->phi"), "{msg}");
    }
    // A pair missing from a later configuration names that configuration.
    let mut c = set("c", 1.0, 0.5, "ft/s");
    c.signatures.truncate(1);
    let err = plot_set(&[("baseline", &a), ("short", &c)], &["lat_stick->phi"], dir.path()).unwrap_err();
    assert!(
        matches!(&err, ReportError::UnknownPair { config, valid, .. } if config == "short" && valid == "lat_stick->v")
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing may be written on error");
}

#[test]
fn configurations_in_other_units_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (set("a", 2.0, 0.5, "ft/s"), set("b", 0.6, 0.5, "m/s"));
    let err = plot_set(&[("imperial", &a), ("metric", &b)], &["lat_stick->v"], dir.path()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ReportError::UnitMismatch { .. }), "{msg}");
    assert!(
        msg.contains("imperial")
            && msg.contains("metric")
            && msg.contains("ft/s / in")
            && msg.contains("m/s / in"),
        "{msg}"
    );
}

#[test]
fn non_finite_taps_and_empty_input_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = set("a", 2.0, 0.5, "ft/s");
    a.signatures[0].taps[7] = f64::NAN;
    let msg = plot_set(&[("broken", &a)], &["lat_stick->v"], dir.path()).unwrap_err().to_string();
    assert!(msg.contains("broken") && msg.contains("lat_stick->v") && msg.contains("tap 7"), "{msg}");
    let msg = plot_set(&[], &[], dir.path()).unwrap_err().to_string();
    assert!(msg.contains("no configuration"), "{msg}");
}

#[test]
fn unwritable_folder_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("not-a-folder");
    std::fs::write(&file, "x").unwrap();
    let target = file.join("plots");
    let a = set("a", 2.0, 0.5, "ft/s");
    let err = plot_set(&[("a", &a)], &["lat_stick->v"], &target).unwrap_err();
    match &err {
        ReportError::Write { path, .. } => assert!(path.starts_with(&file), "{}", path.display()),
        other => panic!("expected Write, got {other:?}"),
    }
    assert!(err.to_string().contains("not-a-folder"));
}

/// t, pad, vehicle, error, stick.
type Signals = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn trial_data() -> Signals {
    let t: Vec<f64> = (0..=820).map(|i| i as f64 * 0.1).collect();
    let pad: Vec<f64> = t.iter().map(|t| 5.0 * (t * 0.5).sin()).collect();
    let vehicle: Vec<f64> = t.iter().map(|t| 5.0 * (t * 0.5 - 0.3).sin()).collect();
    let error: Vec<f64> = vehicle.iter().zip(&pad).map(|(v, p)| v - p).collect();
    let stick: Vec<f64> = error.iter().map(|e| -0.3 * e).collect();
    (t, pad, vehicle, error, stick)
}

#[test]
fn trial_time_history_has_four_signals_in_three_tracks() {
    let dir = tempfile::tempdir().unwrap();
    let (t, pad, vehicle, error, stick) = trial_data();
    let trial = Trial {
        title: "baseline trial",
        t: &t,
        pad: &pad,
        vehicle: &vehicle,
        error: &error,
        stick: &stick,
        position_unit: "ft",
        stick_name: "lat_stick",
        stick_unit: "in",
    };
    let files = plot_trial(&trial, dir.path(), "trial").unwrap();
    let text = svg_text(&std::fs::read_to_string(&files[0]).unwrap());
    for expected in [
        "baseline trial",
        "lateral position [ft]",
        "tracking error [ft]",
        "lat_stick [in]",
        "pad",
        "vehicle",
        "time [s]",
    ] {
        assert!(text.contains(expected), "SVG lacks {expected:?}");
    }
    let (w, h, buf, ch) = decode_png(&files[1]);
    assert_eq!((w, h), (1100, 90 + 250 * 3));
    // Four series, four tab10 colours.
    for rgb in [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40)] {
        assert!(pixels_near(&buf, ch, rgb) > 200, "series in {rgb:?} missing");
    }

    let short = &stick[..100];
    let msg = plot_trial(&Trial { stick: short, ..trial }, dir.path(), "bad").unwrap_err().to_string();
    assert!(msg.contains("lat_stick") && msg.contains("100 values") && msg.contains("821"), "{msg}");
    let mut inf = error.clone();
    inf[5] = f64::INFINITY;
    let msg = plot_trial(&Trial { error: &inf, ..trial }, dir.path(), "bad").unwrap_err().to_string();
    assert!(msg.contains("vehicle − pad") && msg.contains("value 5"), "{msg}");
    let mut back = t.clone();
    back[10] = back[9];
    let msg = plot_trial(&Trial { t: &back, ..trial }, dir.path(), "bad").unwrap_err().to_string();
    assert!(msg.contains("time must increase") && msg.contains("t[9]"), "{msg}");
}

#[test]
fn scores_chart_names_configurations_and_families() {
    let dir = tempfile::tempdir().unwrap();
    let names = ["baseline", "onset 1", "onset 2", "magnitude 1"];
    let fams = ["baseline", "onset", "onset", "magnitude"];
    let rms = [1.5, 1.7, 1.9, 2.4];
    let metrics = [Metric { label: "RMS tracking error [ft]", values: &rms }];
    let chart = ScoreChart { title: "scores", configurations: &names, families: &fams, metrics: &metrics };
    let files = plot_scores(&chart, dir.path(), "scores").unwrap();
    let text = svg_text(&std::fs::read_to_string(&files[0]).unwrap());
    for expected in [
        "scores",
        "RMS tracking error [ft]",
        "baseline",
        "onset 1",
        "onset 2",
        "magnitude 1",
        "onset",
        "magnitude",
        "2.40",
    ] {
        assert!(text.contains(expected), "SVG lacks {expected:?}");
    }
    let (w, h, buf, ch) = decode_png(&files[1]);
    assert_eq!((w, h), (380 + 330, 130 + 30 * 4));
    // Three families, three bar colours.
    for rgb in [(31, 119, 180), (255, 127, 14), (44, 160, 44)] {
        assert!(pixels_near(&buf, ch, rgb) > 300, "family colour {rgb:?} missing");
    }

    let bad = [1.5, f64::NAN, 1.9, 2.4];
    let metrics = [Metric { label: "RMS tracking error [ft]", values: &bad }];
    let msg =
        plot_scores(&ScoreChart { metrics: &metrics, ..chart }, dir.path(), "bad").unwrap_err().to_string();
    assert!(msg.contains("onset 1") && msg.contains("RMS tracking error"), "{msg}");
    let msg = plot_scores(&ScoreChart { families: &fams[..2], ..chart }, dir.path(), "bad")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("2 families") && msg.contains("4 configurations"), "{msg}");
}

/// A configuration whose pair is bit for bit an earlier one's is drawn under
/// it: the legend says so; a different one is not marked. A long marked name
/// is broken before its parenthesis, so it fits the legend.
#[test]
fn a_configuration_hidden_under_an_earlier_one_is_marked_in_the_legend() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (set("a", 2.0, 0.5, "ft/s"), set("b", 1.5, 1.0, "ft/s"));
    let configs = [("baseline", &a), ("slow", &b), ("a-much-longer-configuration-name", &a), ("same", &b)];
    let files = plot_set(&configs, &["lat_stick->v"], dir.path()).unwrap();
    let text = svg_text(&std::fs::read_to_string(&files[0]).unwrap());
    assert!(text.contains("same (= slow)"), "{text}");
    assert!(text.contains("a-much-longer-configuration-name") && text.contains("(= baseline)"), "{text}");
    assert!(!text.contains("a-much-longer-configuration-name (= baseline)"), "not broken: {text}");
    assert!(!text.contains("slow (="), "{text}");
}

/// The Figure 5 layout: one panel per family with its configurations as x
/// labels, a line per pilot in the legend colours; series that do not fit
/// the families or carry a non-finite mean are refused by name.
#[test]
fn the_family_chart_has_a_panel_per_family_and_refuses_bad_series() {
    use convo_report::{plot_families, FamilyAxis, FamilyChart, FamilySeries, MeanSpread};
    let dir = tempfile::tempdir().unwrap();
    let onset = vec!["baseline".to_string(), "onset-1".to_string()];
    let magnitude = vec!["magnitude-1".to_string(), "baseline".to_string(), "magnitude-3".to_string()];
    let p = |m: f64, sd: f64| Some(MeanSpread { mean: m, sd });
    let chart = |points: Vec<Vec<Option<MeanSpread>>>| FamilyChart {
        title: "ratings",
        y_label: "Cooper-Harper rating",
        y_range: Some((0.5, 10.5)),
        families: vec![
            FamilyAxis { name: "onset", configurations: &onset },
            FamilyAxis { name: "magnitude", configurations: &magnitude },
        ],
        series: vec![
            FamilySeries { name: "pilot A", points: points.clone() },
            FamilySeries {
                name: "pilot B",
                points: vec![vec![p(2.0, f64::NAN), None], vec![None, p(3.0, 0.5), p(4.0, 1.0)]],
            },
        ],
    };
    let good = vec![vec![p(3.0, 1.0), p(5.0, 0.7)], vec![p(2.0, 0.0), p(3.0, 1.0), p(6.0, 2.0)]];
    let files = plot_families(&chart(good), dir.path(), "fig5").unwrap();
    assert_eq!(files.len(), 2);
    let text = svg_text(&std::fs::read_to_string(dir.path().join("fig5.svg")).unwrap());
    for word in ["onset", "magnitude", "magnitude-3", "onset-1", "pilot A", "pilot B", "Cooper-Harper rating"]
    {
        assert!(text.contains(word), "{word} missing in {text}");
    }
    let (_, _, buf, channels) = decode_png(&dir.path().join("fig5.png"));
    assert!(pixels_near(&buf, channels, (31, 119, 180)) > 50, "pilot A's line in the first colour");
    let short = vec![vec![p(3.0, 1.0)], vec![p(2.0, 0.0), p(3.0, 1.0), p(6.0, 2.0)]];
    let e = plot_families(&chart(short), dir.path(), "bad").unwrap_err().to_string();
    assert!(e.contains("pilot A"), "{e}");
    let nan = vec![vec![p(f64::NAN, 1.0), p(5.0, 0.7)], vec![None, None, None]];
    let e = plot_families(&chart(nan), dir.path(), "bad").unwrap_err().to_string();
    assert!(e.contains("non-finite"), "{e}");
}
