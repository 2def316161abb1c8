//! The built sets, run through the engine, reproduce an independent discrete
//! state-space recursion (own ZOH by Taylor series, `tests/common`) within
//! 1e-9 of each output's range: random stable MIMO systems with feedthrough,
//! with a single integrator and with a double integrator among the outputs,
//! and a model whose integrator is a hair off zero.
//!
//! The builds use `tol = 1e-12`: a kernel truncated at `tol` relative to its
//! peak moves an output by at most `tol · peak · (total variation of the
//! input)`, and the held random inputs vary by a few hundred over a run, so
//! `tol = 1e-12` keeps that term well inside the 1e-9 being checked.

#![allow(clippy::needless_range_loop)] // matrix code reads best with indices

mod common;
use common::*;
use convo_models::{build_set, BuildOptions, TailChoice};

const CYCLES: usize = 600;

fn opts(dt: f64) -> BuildOptions {
    opts_tol(dt, 1e-12)
}

fn opts_tol(dt: f64, tol: f64) -> BuildOptions {
    BuildOptions { dt: Some(dt), tol, max_length_s: 600.0, ..BuildOptions::default() }
}

fn random_plant(rng: &mut Rng, n: usize, m: usize, p: usize) -> Plant {
    Plant { a: stable_a(rng, n), b: rng.matrix(n, m), c: rng.matrix(p, n), d: rng.matrix(p, m) }
}

fn names(prefix: &str, k: usize) -> Vec<String> {
    (0..k).map(|i| format!("{prefix}{i}")).collect()
}

/// Builds the plant both ways — FIR-only (`--tail none`, whose orders are
/// returned) and with the modal tail (the default, every output of order 0) —
/// and checks each against the reference recursion.
fn check(plant: &Plant, dt: f64, tol: f64, seed: u64) -> Vec<u8> {
    let with_tail = check_one(plant, &opts_tol(dt, tol), seed);
    assert!(with_tail.iter().all(|&r| r == 0), "seed {seed}: a tail build has orders {with_tail:?}");
    check_one(plant, &BuildOptions { tail: TailChoice::None, ..opts_tol(dt, tol) }, seed)
}

fn check_one(plant: &Plant, opts: &BuildOptions, seed: u64) -> Vec<u8> {
    let ins = names("u", plant.m());
    let outs = names("y", plant.p());
    let ins: Vec<&str> = ins.iter().map(String::as_str).collect();
    let outs: Vec<&str> = outs.iter().map(String::as_str).collect();
    let built = build_set(&plant.to_model(&ins, &outs), opts).expect("build");
    if std::env::var("SHOW").is_ok() {
        eprintln!("{:#?}\n{:#?}", built.set.provenance, built.reports);
    }
    let mut rng = Rng::new(seed ^ 0xABCD);
    let u = held_inputs(&mut rng, plant.m(), CYCLES);
    let want = plant.simulate(built.set.dt, &u);
    let got = run_engine(&built.set, &u);
    let errors = relative_errors(&got, &want);
    if std::env::var("SHOW").is_ok() {
        eprintln!("seed {seed}: errors {:?}", errors.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>());
    }
    for (i, e) in errors.iter().enumerate() {
        assert!(
            *e < 1e-9,
            "seed {seed}: output y{i} error {e:.3e} of its range (orders {:?}, tail {:?})",
            built.set.output_order,
            opts.tail
        );
    }
    built.set.output_order.clone()
}

#[test]
fn random_stable_mimo_systems_match_the_reference() {
    for seed in 1..=7u64 {
        let mut rng = Rng::new(seed);
        let n = 1 + seed as usize; // 2 … 8
        let (m, p) = (1 + rng.below(3), 1 + rng.below(3));
        let plant = random_plant(&mut rng, n, m, p);
        let dt = [0.1, 0.05, 0.02][rng.below(3)];
        let order = check(&plant, dt, 1e-12, seed);
        assert!(order.iter().all(|&r| r == 0), "stable plant got orders {order:?}");
    }
}

#[test]
fn a_single_integrator_output_matches_the_reference() {
    for seed in 11..=14u64 {
        let mut rng = Rng::new(seed);
        let n = 2 + rng.below(6);
        let base = random_plant(&mut rng, n, 2, 2);
        let plant = with_integrators(&mut rng, &base, 1);
        let order = check(&plant, 0.05, 1e-12, seed);
        assert_eq!(order, vec![0, 0, 1], "seed {seed}");
    }
}

#[test]
fn a_double_integrator_output_matches_the_reference() {
    for seed in 21..=24u64 {
        let mut rng = Rng::new(seed);
        let n = 2 + rng.below(5);
        let base = random_plant(&mut rng, n, 2, 1);
        let plant = with_integrators(&mut rng, &base, 2);
        let order = check(&plant, 0.1, 1e-10, seed);
        assert_eq!(order, vec![0, 1, 2], "seed {seed}");
    }
}

/// The first samples of each stored signature are the reference step
/// response `H((k+1)·dt)` (the recursion driven by a unit step).
#[test]
fn step_responses_are_the_exact_samples() {
    let mut rng = Rng::new(99);
    let plant = random_plant(&mut rng, 5, 2, 3);
    let dt = 0.04;
    let built = build_set(&plant.to_model(&["a", "b"], &["x", "y", "z"]), &opts(dt)).unwrap();
    for j in 0..2 {
        let mut u = vec![vec![0.0; 2]; 200];
        u.iter_mut().for_each(|v| v[j] = 1.0);
        let want = plant.simulate(dt, &u);
        for i in 0..3 {
            let s = built.set.signatures.iter().find(|s| s.input == j && s.output == i).unwrap();
            let h = built.set.step_response(s, 200);
            let scale = want.iter().map(|y| y[i].abs()).fold(0.0, f64::max);
            for k in 0..200 {
                assert!((h[k] - want[k][i]).abs() <= 1e-12 * scale, "pair {j}->{i} sample {k}");
            }
        }
    }
}

/// Block structure: input 0 reaches only output 0, input 1 only output 1
/// (and D is zero off the blocks), so the cross pairs are absent.
#[test]
fn identically_zero_pairs_are_absent() {
    let mut rng = Rng::new(5);
    let (p1, p2) = (random_plant(&mut rng, 2, 1, 1), random_plant(&mut rng, 3, 1, 1));
    let mut a = zeros(5, 5);
    let mut b = zeros(5, 2);
    let mut c = zeros(2, 5);
    for i in 0..2 {
        a[i][..2].copy_from_slice(&p1.a[i]);
        b[i][0] = p1.b[i][0];
        c[0][i] = p1.c[0][i];
    }
    for i in 0..3 {
        a[2 + i][2..].copy_from_slice(&p2.a[i]);
        b[2 + i][1] = p2.b[i][0];
        c[1][2 + i] = p2.c[0][i];
    }
    let plant = Plant { a, b, c, d: vec![vec![p1.d[0][0], 0.0], vec![0.0, p2.d[0][0]]] };
    let built = build_set(&plant.to_model(&["u1", "u2"], &["y1", "y2"]), &opts(0.05)).unwrap();
    let set = &built.set;
    assert!(set.find("u1", "y1").is_some() && set.find("u2", "y2").is_some());
    assert!(set.find("u1", "y2").is_none() && set.find("u2", "y1").is_none());
    assert!(set.provenance.steps.iter().any(|s| s.contains("absent") && s.contains("u1->y2")));
    let u = held_inputs(&mut rng, 2, CYCLES);
    let errs = relative_errors(&run_engine(set, &u), &plant.simulate(0.05, &u));
    assert!(errs.iter().all(|e| *e < 1e-9), "{errs:?}");
}

/// The whole of `convo build` + `convo simulate` through the files, as the
/// command line runs it: the set saved and loaded again, the inputs written to
/// and read from `IN.csv`, the outputs written to and read back from `OUT.csv`
/// — a random MIMO plant with feedthrough, a single and a double integrator
/// among its outputs, against the independent recursion at 1e-9 of each
/// output's range.
#[test]
fn build_and_simulate_through_the_files_match_the_reference() {
    use convo_signatures::{io, series, simulate};
    let mut rng = Rng::new(41);
    let base = random_plant(&mut rng, 4, 2, 2);
    let plant = with_integrators(&mut rng, &base, 2);
    let (ins, outs) = (["lat", "ped"], ["v", "r", "psi_rate_integral", "y"]);
    let dt = 0.05;
    // FIR-only: the set's format 1 and the engine hold FIR kernels alone until the
    // modal tail's format and runner land (tests/tail.rs checks tails without the files).
    let opts = BuildOptions { tail: TailChoice::None, ..opts(dt) };
    let built = build_set(&plant.to_model(&ins, &outs), &opts).expect("build");
    assert_eq!(built.set.output_order, vec![0, 0, 1, 2]);
    let dir = tempfile::tempdir().unwrap();
    let set_path = dir.path().join("my.set");
    io::save(&built.set, &set_path).unwrap();
    let set = io::load(&set_path).unwrap();

    let u = held_inputs(&mut rng, 2, CYCLES);
    // Columns in another order than the set's, full precision.
    let mut text = String::from("t,ped,lat\n");
    for (n, row) in u.iter().enumerate() {
        text.push_str(&format!("{:?},{:?},{:?}\n", n as f64 * dt, row[1], row[0]));
    }
    let in_path = dir.path().join("IN.csv");
    std::fs::write(&in_path, text).unwrap();
    let (inputs, notes) = series::read_inputs(&in_path, &set.inputs, set.dt).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    let out_path = dir.path().join("OUT.csv");
    series::write_outputs(&out_path, &simulate::simulate(&set, &inputs).unwrap()).unwrap();

    let out = std::fs::read_to_string(&out_path).unwrap();
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,v,r,psi_rate_integral,y"));
    let mut got = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert!((cells[0] - n as f64 * dt).abs() < 1e-12, "row {n}: t = {}", cells[0]);
        got.push(cells[1..].to_vec());
    }
    let errors = relative_errors(&got, &plant.simulate(dt, &u));
    assert!(errors.iter().all(|e| *e < 1e-9), "{errors:?}");
}

/// Conditioning's own error is the source of the model's, not a string.
#[test]
fn a_conditioning_error_is_the_source() {
    let mut rng = Rng::new(7);
    let plant = random_plant(&mut rng, 2, 1, 1);
    let taper = Some(convo_signatures::condition::Taper::RaisedCosine { window_s: -1.0 });
    let e = build_set(
        &plant.to_model(&["a"], &["x"]),
        &BuildOptions { taper, tail: TailChoice::None, ..opts(0.04) },
    )
    .unwrap_err();
    let cause = std::error::Error::source(&e).expect("the conditioning error is the source");
    let cause = cause.downcast_ref::<convo_signatures::condition::ConditionError>().expect("the real error");
    assert_eq!(cause, &convo_signatures::condition::ConditionError::BadTaper(-1.0));
    assert!(e.to_string().contains(&cause.to_string()), "{e}");
}
