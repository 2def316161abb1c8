//! Integrated outputs are exact: kernels of ideal integrators, which never
//! settle, stored as their decaying differences, against the analytic
//! response of the integrator to held (zero-order-hold) inputs.

use convo_engine::{Engine, EngineSpec, PairKernel};

const DT: f64 = 0.04;

fn engine(order: u8, taps: Vec<f64>) -> Engine {
    Engine::new(&EngineSpec {
        n_inputs: 1,
        n_outputs: 1,
        output_order: vec![order],
        pairs: vec![PairKernel { input: 0, output: 0, taps }],
        tail: None,
    })
    .unwrap()
}

fn run(engine: &mut Engine, input: impl Fn(usize) -> f64, cycles: usize) -> Vec<f64> {
    (0..cycles)
        .map(|n| {
            let mut g = [0.0];
            engine.respond(&[input(n)], &mut g);
            engine.advance();
            g[0]
        })
        .collect()
}

fn assert_close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{what}: got {got}, want {want}");
}

/// H(t) = c·t: w[k] = c·dt for every k (infinitely long), first difference [c·dt].
#[test]
fn single_integrator_gives_the_exact_ramp_and_sine_sum() {
    let c = 2.5;
    let mut e = engine(1, vec![c * DT]);
    for (n, g) in run(&mut e, |_| 1.0, 5000).into_iter().enumerate() {
        assert_close(g, c * (n + 1) as f64 * DT, "ramp"); // H((N+1)·dt)
    }
    // F_K = sin(aK): G_N = c·dt·Σ_{K≤N} sin(aK) = c·dt·sin(aN/2)·sin(a(N+1)/2)/sin(a/2).
    let a = 0.1;
    let mut e = engine(1, vec![c * DT]);
    for (n, g) in run(&mut e, |k| (a * k as f64).sin(), 3000).into_iter().enumerate() {
        let x = n as f64;
        assert_close(g, c * DT * (a * x / 2.0).sin() * (a * (x + 1.0) / 2.0).sin() / (a / 2.0).sin(), "sine");
    }
}

/// H(t) = c·t²/2: w[k] = c·dt²·(2k+1)/2, second difference [c·dt²/2, c·dt²/2].
#[test]
fn double_integrator_gives_the_exact_parabola() {
    let c = -1.5;
    let mut e = engine(2, vec![c * DT * DT / 2.0, c * DT * DT / 2.0]);
    for (n, g) in run(&mut e, |_| 1.0, 4000).into_iter().enumerate() {
        let t = (n + 1) as f64 * DT;
        assert_close(g, c * t * t / 2.0, "parabola");
    }
}

/// A double and a triple integrator under an arbitrary held input, against the
/// exact zero-order-hold recursion of the chain ẋ₁ = x₂, ẋ₂ = x₃, ẋ₃ = c·u.
#[test]
fn integrator_chains_match_their_exact_recursion() {
    let c = 0.8;
    let u = |k: usize| (0.37 * k as f64).sin() + if k % 50 < 20 { 1.0 } else { -0.5 };
    // Triple: H = c·t³/6, third difference c·dt³/6·[1, 4, 1].
    let h3 = c * DT.powi(3) / 6.0;
    let triple = run(&mut engine(3, vec![h3, 4.0 * h3, h3]), u, 2000);
    let double = run(&mut engine(2, vec![c * DT * DT / 2.0, c * DT * DT / 2.0]), u, 2000);
    let (mut p, mut v, mut a) = (0.0f64, 0.0f64, 0.0f64); // triple chain
    let (mut q, mut w) = (0.0f64, 0.0f64); // double chain: q̈ = c·u
    for n in 0..2000 {
        let un = c * u(n);
        p += v * DT + a * DT * DT / 2.0 + un * DT.powi(3) / 6.0;
        v += a * DT + un * DT * DT / 2.0;
        a += un * DT;
        q += w * DT + un * DT * DT / 2.0;
        w += un * DT;
        assert!((triple[n] - p).abs() <= 1e-10 * p.abs().max(1.0), "triple at {n}: {} vs {p}", triple[n]);
        assert!((double[n] - q).abs() <= 1e-10 * q.abs().max(1.0), "double at {n}: {} vs {q}", double[n]);
    }
}
