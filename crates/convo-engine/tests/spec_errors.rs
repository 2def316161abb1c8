//! Every way a spec (or a family of configurations) can be wrong gets its own
//! error, naming the pair, output or configuration and saying what to do.

use convo_engine::{Engine, EngineSpec, Kernels, PairKernel, SpecError};

fn pair(input: usize, output: usize, taps: &[f64]) -> PairKernel {
    PairKernel { input, output, taps: taps.to_vec() }
}

fn good() -> EngineSpec {
    EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 1],
        pairs: vec![pair(0, 0, &[1.0, 0.5]), pair(1, 1, &[0.2])],
        tail: None,
    }
}

/// Both constructors refuse, with the same error; returns its message.
fn refused(spec: &EngineSpec, want: SpecError) -> String {
    assert_eq!(Engine::new(spec).err(), Some(want.clone()));
    assert_eq!(Engine::naive(spec).err(), Some(want.clone()));
    assert_eq!(spec.validate(), Err(want.clone()));
    want.to_string()
}

#[test]
fn good_spec_is_accepted() {
    // Accepted, and the engine is the spec: for unit steps on both inputs, written out from
    // Eq. 3, output 0 (order 0, kernel [1, 0.5]) gives 1, 1.5, 1.5, …; output 1 (order 1,
    // stored increment 0.2) accumulates once: 0.2·(N + 1).
    let mut engine = Engine::new(&good()).expect("a good spec");
    let mut out = [0.0; 2];
    for n in 0..4 {
        engine.respond(&[1.0, 1.0], &mut out);
        engine.advance();
        let want = [if n == 0 { 1.0 } else { 1.5 }, 0.2 * (n + 1) as f64];
        assert!(
            (out[0] - want[0]).abs() < 1e-15 && (out[1] - want[1]).abs() < 1e-15,
            "cycle {n}: {out:?} vs {want:?}"
        );
    }
}

#[test]
fn order_length() {
    let mut s = good();
    s.output_order = vec![0];
    let msg = refused(&s, SpecError::OrderLength { got: 1, expected: 2 });
    assert!(msg.contains("1 entries") && msg.contains("2 outputs"), "{msg}");
}

#[test]
fn order_too_high() {
    let mut s = good();
    s.output_order[1] = 4;
    let msg = refused(&s, SpecError::OrderTooHigh { output: 1, order: 4 });
    assert!(msg.contains("output 1") && msg.contains("at most 3"), "{msg}");
}

#[test]
fn input_out_of_range() {
    let mut s = good();
    s.pairs.push(pair(2, 0, &[1.0]));
    let msg = refused(&s, SpecError::InputOutOfRange { index: 2, input: 2, n_inputs: 2 });
    assert!(msg.contains("pair 2") && msg.contains("input 2"), "{msg}");
}

#[test]
fn output_out_of_range() {
    let mut s = good();
    s.pairs.insert(0, pair(0, 5, &[1.0]));
    let msg = refused(&s, SpecError::OutputOutOfRange { index: 0, output: 5, n_outputs: 2 });
    assert!(msg.contains("pair 0") && msg.contains("output 5"), "{msg}");
}

#[test]
fn duplicate_pair() {
    let mut s = good();
    s.pairs.push(pair(0, 0, &[3.0]));
    let msg = refused(&s, SpecError::DuplicatePair { index: 2, input: 0, output: 0 });
    assert!(msg.contains("twice") && msg.contains("merge"), "{msg}");
}

#[test]
fn empty_kernel() {
    let mut s = good();
    s.pairs[1].taps.clear();
    let msg = refused(&s, SpecError::EmptyKernel { index: 1, input: 1, output: 1 });
    assert!(msg.contains("empty kernel") && msg.contains("leave the pair out"), "{msg}");
}

#[test]
fn non_finite_tap() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut s = good();
        s.pairs[0].taps[1] = bad;
        let err = Engine::new(&s).err().unwrap();
        assert!(
            matches!(err, SpecError::NonFiniteTap { index: 0, input: 0, output: 0, tap: 1, .. }),
            "{err:?}"
        );
        assert!(Engine::naive(&s).is_err());
        assert!(err.to_string().contains("tap 1"), "{err}");
    }
}

#[test]
fn no_configurations() {
    let err = Kernels::for_configurations(&[]).unwrap_err();
    assert_eq!(err, SpecError::NoConfigurations);
    assert!(err.to_string().contains("at least one"));
}

#[test]
fn configuration_shape() {
    let mut other = good();
    other.n_inputs = 3;
    let err = Kernels::for_configurations(&[good(), other]).unwrap_err();
    assert_eq!(
        err,
        SpecError::ConfigurationShape {
            index: 1,
            n_inputs: 3,
            n_outputs: 2,
            expected_inputs: 2,
            expected_outputs: 2
        }
    );
    assert!(err.to_string().contains("configuration 1"), "{err}");
}

#[test]
fn configurations_are_validated_each() {
    let mut bad = good();
    bad.pairs[0].taps.clear();
    assert_eq!(
        Kernels::for_configurations(&[good(), bad]).unwrap_err(),
        SpecError::EmptyKernel { index: 0, input: 0, output: 0 }
    );
}

#[test]
fn order_lowered() {
    let err = good().raised_to(&[0, 0]).unwrap_err();
    assert_eq!(err, SpecError::OrderLowered { output: 1, from: 1, to: 0 });
    assert!(err.to_string().contains("output 1") && err.to_string().contains("order 1 or higher"), "{err}");
    assert_eq!(good().raised_to(&[0]).unwrap_err(), SpecError::OrderLength { got: 1, expected: 2 });
    assert_eq!(good().raised_to(&[0, 7]).unwrap_err(), SpecError::OrderTooHigh { output: 1, order: 7 });
}
