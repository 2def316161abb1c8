//! The model files shipped in `models/` read and build (so the README's
//! examples stay valid), each as the kind its keys say.

use convo_models::{build_model, read_model_file, BuildOptions, Model, TailChoice};
use std::path::Path;

fn build(file: &str) -> (Model, convo_models::Built) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(file);
    let model = read_model_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let built = build_model(&model, &BuildOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    (model, built)
}

#[test]
fn the_state_space_example_builds() {
    let (model, built) = build("pitch.json");
    assert!(matches!(model, Model::StateSpace(_)));
    assert_eq!(built.set.dt, 0.02);
    // With the modal tail (the default) every output is of order 0 and the pitch
    // integrator is a pole at one; FIR-only, pitch is integrated once.
    assert_eq!(built.set.output_order, vec![0, 0, 0]);
    let theta = built.set.output_index("theta").unwrap();
    assert!(built.set.tail.as_ref().unwrap().rows.iter().any(|r| r.output == theta));
    let fir =
        build_model(&model, &BuildOptions { tail: TailChoice::None, ..BuildOptions::default() }).unwrap();
    assert_eq!(fir.set.output_order, vec![0, 1, 0]);
    assert!(fir.set.tail.is_none());
}

#[test]
fn the_transfer_function_example_builds_with_its_delay() {
    let (model, built) = build("pitch-tf.toml");
    assert!(matches!(model, Model::TransferFunctions(_)));
    let s = built.set.find("elevator", "q").unwrap();
    // 30 ms at 20 ms cycles: nothing at 20 ms, the response from 40 ms on.
    assert_eq!(s.taps[0], 0.0);
    assert!(s.taps[1] != 0.0);
    assert_eq!(built.set.output_order, vec![0, 0]);
}

#[test]
fn the_stability_derivative_example_builds_with_gusts() {
    let (model, built) = build("navion.toml");
    assert!(matches!(model, Model::Derivatives(_)));
    assert_eq!(built.set.inputs.len(), 6);
    assert!(built.set.find("w_g", "q").is_some() && built.set.find("v_g", "q").is_none());
}

#[test]
fn an_output_order_can_be_forced_by_name_and_a_wrong_name_is_refused() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/pitch.json");
    let model = read_model_file(&path).unwrap();
    // --order applies to FIR-only builds; with a tail it is refused, naming --tail none.
    let opts = BuildOptions { order_override: vec![("q".into(), 1)], ..BuildOptions::default() };
    let msg = build_model(&model, &opts).unwrap_err().to_string();
    assert!(msg.contains("--tail none"), "{msg}");
    let fir =
        |order_override| BuildOptions { order_override, tail: TailChoice::None, ..BuildOptions::default() };
    assert_eq!(build_model(&model, &fir(vec![("q".into(), 1)])).unwrap().set.output_order, vec![1, 1, 0]);
    let opts = fir(vec![("pitch".into(), 1)]);
    let msg = build_model(&model, &opts).unwrap_err().to_string();
    assert!(msg.contains("output `pitch`") && msg.contains("q, theta, nz"), "{msg}");
}

/// A model with no states (pure feedthrough) is a set of one-tap kernels.
#[test]
fn a_static_gain_model_builds() {
    let text = r#"{"name": "gain", "dt": 0.1, "inputs": ["u"], "outputs": ["y"], "a": [], "b": [], "c": [[]], "d": [[2.5]]}"#;
    let model = convo_models::parse_model(text, convo_models::Format::Json, "gain.json").unwrap();
    let set = build_model(&model, &BuildOptions::default()).unwrap().set;
    assert_eq!(set.signatures[0].taps, vec![2.5]);
}

/// `pitch-tf.toml` holds the q and θ transfer functions of `pitch.json` with a
/// 30 ms delay, 1.5 cycles at its 20 ms: its step response at `(k+1)·20 ms` is
/// the state-space model's at `(k+1)·20 ms − 30 ms = (2k−1)·10 ms`, which a
/// 10 ms build of `pitch.json` samples exactly (sample `2k−2`). (A delay off
/// by one 10 ms step would move q by 5 % of its peak.)
#[test]
fn the_transfer_function_example_is_the_state_space_example_delayed_by_a_cycle_and_a_half() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let tf = build_model(&read_model_file(&dir.join("pitch-tf.toml")).unwrap(), &BuildOptions::default())
        .unwrap()
        .set;
    let opts = BuildOptions { dt: Some(0.01), ..BuildOptions::default() };
    let ss = build_model(&read_model_file(&dir.join("pitch.json")).unwrap(), &opts).unwrap().set;
    assert_eq!((tf.dt, ss.dt), (0.02, 0.01));
    for output in ["q", "theta"] {
        let t = tf.find("elevator", output).unwrap();
        let s = ss.find("elevator", output).unwrap();
        let n = 400; // 8 s, inside both kernels
        let ht = tf.step_response(t, n);
        let hs = ss.step_response(s, 2 * n);
        let peak = hs[..2 * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert_eq!(ht[0], 0.0, "{output}: nothing before the delay");
        let worst = (1..n).map(|k| (ht[k] - hs[2 * k - 2]).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * peak, "{output}: off by {worst:e} of peak {peak:e}");
    }
}
