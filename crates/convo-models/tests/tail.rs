//! Builds with a modal tail (`--tail auto`): every kernel rebuilt here from
//! head + tail (common::expanded_kernels) and convolved here, against the
//! exact ZOH recursion of the model's own A, B, C, D (common::Plant::simulate).

mod common;
use common::*;
use convo_models::{build_set, read_model_file, BuildOptions, Model, TailChoice};

fn doublets(m: usize, cycles: usize, dt: f64) -> Vec<Vec<f64>> {
    // Input j: +1 for 1 s, −1 for 1 s, starting at 1 + 5·j s; then zero.
    (0..cycles)
        .map(|k| {
            let t = k as f64 * dt;
            (0..m)
                .map(|j| {
                    let s = t - 1.0 - 5.0 * j as f64;
                    if (0.0..1.0).contains(&s) {
                        1.0
                    } else if (1.0..2.0).contains(&s) {
                        -1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

fn plant_of(model: &convo_models::StateSpace) -> Plant {
    let m = |x: &nalgebra::DMatrix<f64>| (0..x.nrows()).map(|i| x.row(i).iter().copied().collect()).collect();
    Plant { a: m(&model.a), b: m(&model.b), c: m(&model.c), d: m(&model.d) }
}

#[test]
fn c172p_builds_exactly_with_no_cut_and_no_snap() {
    let Model::StateSpace(model) =
        read_model_file(std::path::Path::new("../../examples/c172p-100kt-3000ft.json")).unwrap()
    else {
        panic!("state space")
    };
    // A 120 s horizon keeps the debug test seconds long (the default 600 s builds the same
    // way: `convo build examples/c172p-100kt-3000ft.json`, README); every mode is held
    // exactly either way, none snapped, none cut.
    let opts = BuildOptions { max_length_s: 120.0, ..BuildOptions::default() };
    let built = build_set(&model, &opts).expect("build");
    let summary = built.summary.as_deref().expect("a tail summary");
    assert!(summary.contains("modal tail: 10 state(s)"), "{summary}");
    assert!(built.warnings.is_empty(), "{:?}", built.warnings);
    assert!(built.set.provenance.steps.iter().all(|s| !s.contains("snapped") || s.contains("none snapped")));
    let dt = built.set.dt;
    let cycles = (30.0 / dt).round() as usize;
    let u = doublets(model.inputs.len(), cycles, dt);
    let want = plant_of(&model).simulate(dt, &u);
    let got = run_engine(&built.set, &u);
    let errors = relative_errors(&got, &want);
    assert!(errors.iter().all(|&e| e <= 1e-9), "{errors:?}");
}
