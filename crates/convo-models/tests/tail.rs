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

fn names(prefix: &str, k: usize) -> Vec<String> {
    (0..k).map(|i| format!("{prefix}{i}")).collect()
}

/// Builds `plant` with `opts` (a modal tail unless told), checks there is no
/// warning and every output is within 1e-9 of its range of the reference
/// recursion over `cycles` of held random inputs; returns the build.
fn exact_within(plant: &Plant, opts: &BuildOptions, cycles: usize, seed: u64) -> convo_models::Built {
    let ins = names("u", plant.m());
    let outs = names("y", plant.p());
    let ins: Vec<&str> = ins.iter().map(String::as_str).collect();
    let outs: Vec<&str> = outs.iter().map(String::as_str).collect();
    let built = build_set(&plant.to_model(&ins, &outs), opts).expect("build");
    assert!(built.warnings.is_empty(), "seed {seed}: {:?}", built.warnings);
    let mut rng = Rng::new(seed ^ 0x5EED);
    let u = held_inputs(&mut rng, plant.m(), cycles);
    let errors = relative_errors(&run_engine(&built.set, &u), &plant.simulate(built.set.dt, &u));
    assert!(errors.iter().all(|&e| e <= 1e-9), "seed {seed} ({:?}): errors {errors:?}", opts.tail);
    built
}

fn at(dt: f64, max_length_s: f64) -> BuildOptions {
    BuildOptions { dt: Some(dt), max_length_s, ..BuildOptions::default() }
}

#[test]
fn random_stable_mimo_systems_with_feedthrough_are_exact_at_the_default_tol() {
    for seed in 31..=36u64 {
        let mut rng = Rng::new(seed);
        let n = 2 + rng.below(6);
        let (m, p) = (1 + rng.below(3), 1 + rng.below(3));
        let plant =
            Plant { a: stable_a(&mut rng, n), b: rng.matrix(n, m), c: rng.matrix(p, n), d: rng.matrix(p, m) };
        let built = exact_within(&plant, &at(0.05, 60.0), 600, seed);
        let summary = built.summary.expect("the tail build's summary");
        assert!(summary.contains("measured error"), "{summary}");
        assert!(built.set.provenance.steps.iter().any(|s| s.starts_with("exactness:")));
    }
}

#[test]
fn single_and_double_integrators_are_exact_at_the_default_tol_with_order_0() {
    for (seed, k) in [(41u64, 1usize), (42, 1), (43, 2), (44, 2)] {
        let mut rng = Rng::new(seed);
        let n = 2 + rng.below(4);
        let base =
            Plant { a: stable_a(&mut rng, n), b: rng.matrix(n, 2), c: rng.matrix(1, n), d: rng.matrix(1, 2) };
        let plant = with_integrators(&mut rng, &base, k);
        let built = exact_within(&plant, &at(0.05, 60.0), 1200, seed);
        assert!(built.set.output_order.iter().all(|&r| r == 0), "{:?}", built.set.output_order);
        let tail = built.set.tail.as_ref().expect("the integrators are in the tail");
        assert!(tail.n_states >= k, "{} tail states for {k} integrators", tail.n_states);
        assert!(!built.set.provenance.steps.iter().any(|s| s.contains("taken as an integrator")));
    }
}

/// Built FIR-only at the default tolerance a double integrator no longer
/// drifts: `--tol` bounds the output over the horizon, not the kernel's second
/// difference (README, tolerance): for inputs of magnitude ≤ 1 each output is
/// within `tol · Σ_j P_ij` of the exact one over the horizon, `P_ij` the
/// pair's peak step response there (from the reference recursion).
#[test]
fn a_double_integrator_built_fir_only_at_the_default_tol_stays_within_it() {
    let (dt, cycles) = (1.0 / 120.0, 3600);
    for seed in [43u64, 44] {
        let mut rng = Rng::new(seed);
        let n = 2 + rng.below(4);
        let base =
            Plant { a: stable_a(&mut rng, n), b: rng.matrix(n, 2), c: rng.matrix(1, n), d: rng.matrix(1, 2) };
        let plant = with_integrators(&mut rng, &base, 2);
        let fir = BuildOptions { tail: TailChoice::None, ..at(dt, 30.0) };
        let built = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1", "y2"]), &fir).expect("build");
        assert_eq!(built.set.output_order, vec![0, 1, 2]);
        assert!(built.warnings.is_empty(), "{:?}", built.warnings);
        let peaks: Vec<f64> = (0..plant.p())
            .map(|i| {
                (0..plant.m())
                    .map(|j| {
                        let mut step = vec![vec![0.0; plant.m()]; cycles];
                        step.iter_mut().for_each(|u| u[j] = 1.0);
                        plant.simulate(dt, &step).iter().fold(0.0f64, |p, y| p.max(y[i].abs()))
                    })
                    .sum()
            })
            .collect();
        let mut rng = Rng::new(seed ^ 0x5EED);
        let u = held_inputs(&mut rng, plant.m(), cycles);
        let (got, want) = (run_engine(&built.set, &u), plant.simulate(dt, &u));
        for i in 0..plant.p() {
            let err = got.iter().zip(&want).map(|(g, w)| (g[i] - w[i]).abs()).fold(0.0, f64::max);
            assert!(
                err <= 1e-9 * peaks[i],
                "seed {seed}: y{i} off by {err:.3e} = {:.3e} of Σ P",
                err / peaks[i]
            );
        }
    }
}

/// A slow real mode (200 s time constant) and a near-zero one (+4e-5 rad/s,
/// a linearisation's hair off an integrator), which the FIR-only build cuts
/// and snaps, are held exactly: no warning, nothing snapped.
#[test]
fn slow_and_near_zero_modes_are_held_exactly_not_cut_or_snapped() {
    for (seed, extra) in [(7u64, vec![vec![-0.005]]), (3, vec![vec![4e-5]])] {
        let (plant, _) = plant_with(seed, &extra);
        let built = exact_within(&plant, &at(0.1, 600.0), 3000, seed);
        let steps = &built.set.provenance.steps;
        assert!(steps.iter().any(|s| s.contains("none snapped")), "{steps:?}");
        assert!(built.set.tail.is_some());
    }
}

/// A pair damped too lightly to settle within 600 s (σ = −0.002, refused
/// FIR-only) is a stable mode the tail holds exactly.
#[test]
fn a_lightly_damped_pair_is_held_exactly() {
    let (plant, _) = plant_with(6, &[vec![-0.002, 1.0], vec![-1.0, -0.002]]);
    exact_within(&plant, &at(0.1, 600.0), 3000, 6);
}

#[test]
fn divergent_and_undamped_modes_are_refused_naming_the_eigenvalue() {
    let (plant, _) = plant_with(4, &[vec![0.05]]);
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &at(0.05, 600.0)).unwrap_err();
    assert!(matches!(err, convo_models::ModelError::Divergent { .. }), "{err}");
    assert!(err.to_string().contains("+0.05000 rad/s"), "{err}");
    let (plant, _) = plant_with(5, &[vec![0.0, 2.0], vec![-2.0, 0.0]]);
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &at(0.05, 600.0)).unwrap_err();
    assert!(matches!(err, convo_models::ModelError::Undamped { .. }), "{err}");
    assert!(err.to_string().contains("± 2.000i rad/s"), "{err}");
}

#[test]
fn order_and_taper_ask_for_the_fir_only_build() {
    let (plant, _) = plant_with(7, &[vec![-0.5]]);
    let opts = BuildOptions { order_override: vec![("y0".into(), 1)], ..at(0.1, 10.0) };
    let err = build_set(&plant.to_model(&["u0", "u1"], &["y0", "y1"]), &opts).unwrap_err();
    assert!(err.to_string().contains("--tail none"), "{err}");
}
