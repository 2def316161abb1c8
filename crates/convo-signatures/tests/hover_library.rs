//! The example vehicle's 13 demo configurations as one library: every
//! configuration, added as "the pairs that differ from the baseline" and
//! resolved, is the set built directly from its parameters, pair for pair
//! and bit for bit; the pairs it does not change are the baseline's.

use convo_models::vehicles::hover_vtol::{demo_configurations, state_space};
use convo_models::{build_set, parse_state_space, BuildOptions, Format, TailChoice};
use convo_signatures::library::{self, Library, Pick, SAME_WITHIN};
use convo_signatures::SignatureSet;

fn build(key: &str, params: &convo_models::vehicles::hover_vtol::HoverVtolParams) -> SignatureSet {
    let model = state_space(params).unwrap();
    let ss = parse_state_space(&model.to_json(), Format::Json, key).unwrap();
    let opts = BuildOptions {
        dt: Some(0.04),
        tol: 1e-3,
        max_length_s: 30.0,
        tail: TailChoice::None,
        ..BuildOptions::default()
    };
    build_set(&ss, &opts).unwrap().set
}

/// `u_r` of a pair over `n` cycles: running sum of the stored taps, held after them.
fn u_r(taps: &[f64], n: usize) -> Vec<f64> {
    let mut acc = 0.0;
    (0..n)
        .map(|k| {
            acc += taps.get(k).copied().unwrap_or(0.0);
            acc
        })
        .collect()
}

#[test]
fn hover_demo_library_resolves_to_the_directly_built_sets() {
    // All 13 in release; in debug the baseline and one of each family (builds are slow there).
    let keys = ["baseline", "onset-2", "magnitude-3", "duration-4"];
    let built: Vec<(String, SignatureSet)> = demo_configurations()
        .iter()
        .filter(|(k, _)| !cfg!(debug_assertions) || keys.contains(&k.as_str()))
        .map(|(k, p)| (k.clone(), build(k, p)))
        .collect();
    assert_eq!(built.len(), if cfg!(debug_assertions) { 4 } else { 13 });
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("hover.lib");
    let base = &built[0].1;
    Library::create(&dir, "hover", "tilt-fan VTOL at hover, demo configurations", base).unwrap();
    let mut taken = vec![Vec::new()];
    for (key, set) in &built[1..] {
        taken.push(Library::add(&dir, key, "", set, key, Pick::Differing(SAME_WITHIN)).unwrap());
    }
    let resolved = library::load(&dir).unwrap();
    assert_eq!(resolved.len(), built.len());
    for (((key, direct), (rkey, set)), taken) in built.iter().zip(&resolved).zip(&taken) {
        assert_eq!(key, rkey);
        assert_eq!(
            (&set.inputs, &set.outputs, &set.output_order),
            (&direct.inputs, &direct.outputs, &direct.output_order)
        );
        assert_eq!(set.signatures.len(), direct.signatures.len(), "{key}");
        for (s, d) in set.signatures.iter().zip(&direct.signatures) {
            let pair = set.pair_name(s);
            assert_eq!((s.input, s.output), (d.input, d.output), "{key}: {pair}");
            let b = base.find(&set.inputs[s.input].name, &set.outputs[s.output].name).unwrap();
            let expected = if taken.contains(&pair) { &d.taps } else { &b.taps };
            assert!(
                s.taps.iter().map(|x| x.to_bits()).eq(expected.iter().map(|x| x.to_bits())),
                "{key}: {pair}"
            );
            // A pair left to the baseline is the directly built one to rounding.
            let n = s.taps.len().max(d.taps.len());
            let (us, ud) = (u_r(&s.taps, n), u_r(&d.taps, n));
            let peak = us.iter().chain(&ud).fold(0.0f64, |m, v| m.max(v.abs()));
            let gap = us.iter().zip(&ud).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(gap <= SAME_WITHIN * peak, "{key}: {pair} off by {gap:e} of peak {peak:e}");
        }
        eprintln!("{key}: overrides {}", taken.join(", "));
    }
    // The lateral-axis changes reach the lateral pairs only.
    for t in &taken[1..] {
        assert!(t.iter().all(|p| p.starts_with("lat_stick->") || p.starts_with("v_g->")), "{t:?}");
        assert!(t.contains(&"lat_stick->v".to_string()));
    }
}
