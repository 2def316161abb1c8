//! An independent reference for modal tails: continuous state-space systems
//! sampled by the exact zero-order hold, `x_{k+1} = Ad·x_k + Bd·u_k`,
//! `y_k = C·x_{k+1} + D·u_k` (the output at the end of cycle `k`, the
//! engine's convention), with `Ad`, `Bd` from a matrix exponential written
//! here (scaling and squaring of a Taylor series), and their split into an
//! FIR head plus an exact modal tail.
#![allow(dead_code)]

use convo_engine::{EngineSpec, ModalTail, PairKernel, TailRow};
use nalgebra::DMatrix;

/// `e^M` by scaling and squaring: `(Σ_{k≤24} (M/2^s)^k / k!)^(2^s)` with `‖M/2^s‖₁ ≤ 1/2`.
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    let norm = (0..m.ncols()).map(|c| m.column(c).abs().sum()).fold(0.0, f64::max);
    let s = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let x = m / 2f64.powi(s);
    let n = m.nrows();
    let (mut term, mut sum) = (DMatrix::identity(n, n), DMatrix::identity(n, n));
    for k in 1..=24 {
        term = &term * &x / k as f64;
        sum += &term;
    }
    for _ in 0..s {
        sum = &sum * &sum;
    }
    sum
}

/// A continuous system `ẋ = A x + B u`, `y = C x + D u`, whose states
/// `slow..n` are the slow block (`A` block-diagonal between `..slow` and `slow..`).
#[derive(Clone, Debug)]
pub struct System {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub slow: usize,
}

/// The system sampled at `dt` by the exact zero-order hold.
#[derive(Clone, Debug)]
pub struct Sampled {
    pub ad: DMatrix<f64>,
    pub bd: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub slow: usize,
}

impl System {
    /// `[Ad Bd; 0 I] = e^{[A B; 0 0]·dt}`.
    pub fn sample(&self, dt: f64) -> Sampled {
        let (n, m) = (self.a.nrows(), self.b.ncols());
        let mut aug = DMatrix::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&self.a * dt));
        aug.view_mut((0, n), (n, m)).copy_from(&(&self.b * dt));
        let e = expm(&aug);
        Sampled {
            ad: e.view((0, 0), (n, n)).into_owned(),
            bd: e.view((0, n), (n, m)).into_owned(),
            c: self.c.clone(),
            d: self.d.clone(),
            slow: self.slow,
        }
    }
}

impl Sampled {
    /// The outputs for every cycle from trim (`inputs[k][j]` = `u_j` over cycle `k`).
    pub fn simulate(&self, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
        // Plain loops: the reference must be quick in a debug build.
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            m.row_iter().map(|r| r.iter().copied().collect()).collect()
        };
        let (ad, bd, c, d) = (rows(&self.ad), rows(&self.bd), rows(&self.c), rows(&self.d));
        let dot = |r: &[f64], v: &[f64]| r.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let mut x = vec![0.0; ad.len()];
        inputs
            .iter()
            .map(|u| {
                x = ad.iter().zip(&bd).map(|(a, b)| dot(a, &x) + dot(b, u)).collect();
                c.iter().zip(&d).map(|(c, d)| dot(c, &x) + dot(d, u)).collect()
            })
            .collect()
    }

    /// The system as an engine spec at order 0: head of `head` taps per pair
    /// (the kernel `w[0] = C·Bd + D`, `w[k] = C·Ad^k·Bd`, minus the tail's
    /// part), tail the slow block (`a = Ad_s`, `b = Bd_s`, `c = (C·Ad)_s`).
    pub fn split(&self, head: usize) -> EngineSpec {
        let (n, m, p, s) = (self.ad.nrows(), self.bd.ncols(), self.c.nrows(), self.slow);
        let ns = n - s;
        let a = self.ad.view((s, s), (ns, ns)).into_owned();
        let b = self.bd.view((s, 0), (ns, m)).into_owned();
        let ca = (&self.c * &self.ad).view((0, s), (p, ns)).into_owned();
        // The head's taps as p × m matrices, k = 0 … head − 1.
        let (mut power, mut tail_power) = (DMatrix::identity(n, n), DMatrix::identity(ns, ns)); // Ad^k, a^(k−1)
        let h: Vec<DMatrix<f64>> = (0..head)
            .map(|k| {
                if k == 0 {
                    power = &power * &self.ad;
                    return &self.c * &self.bd + &self.d;
                }
                let w = &self.c * &power * &self.bd - &ca * &tail_power * &b;
                power = &power * &self.ad;
                tail_power = &tail_power * &a;
                w
            })
            .collect();
        let mut pairs = Vec::new();
        let mut rows = Vec::new();
        for i in 0..p {
            for j in 0..m {
                pairs.push(PairKernel { input: j, output: i, taps: h.iter().map(|w| w[(i, j)]).collect() });
                if ns > 0 {
                    rows.push(TailRow { input: j, output: i, c: ca.row(i).iter().copied().collect() });
                }
            }
        }
        let tail = (ns > 0).then(|| ModalTail {
            n_states: ns,
            a: a.transpose().as_slice().to_vec(),
            b: b.transpose().as_slice().to_vec(),
            rows,
        });
        EngineSpec { n_inputs: m, n_outputs: p, output_order: vec![0; p], pairs, tail }
    }
}

/// A tiny deterministic generator (xorshift64*), uniform in `[−1, 1)`.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        v as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A random stable system with `m` inputs, `p` outputs, feedthrough, three
/// fast states (poles beyond −20 rad/s (dead within 200 cycles of 0.01 s)) and a slow block in real Schur form:
/// an oscillatory pair (phugoid-like), a real slow pole, and, if asked, an
/// integrator (pole at zero) and a double integrator (a Jordan block).
pub fn random_system(seed: u64, m: usize, p: usize, integrators: bool) -> System {
    let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let nf = 3;
    let ns = if integrators { 6 } else { 3 };
    let n = nf + ns;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..nf {
        for j in 0..nf {
            a[(i, j)] = if i == j { -30.0 - 10.0 * r.next() } else { 2.0 * r.next() };
        }
    }
    let (sigma, omega) = (-0.03 + 0.02 * r.next(), 0.25 + 0.1 * r.next());
    a[(nf, nf)] = sigma;
    a[(nf + 1, nf + 1)] = sigma;
    a[(nf, nf + 1)] = omega;
    a[(nf + 1, nf)] = -omega;
    a[(nf + 2, nf + 2)] = -0.08 + 0.05 * r.next();
    a[(nf, nf + 2)] = 0.3 * r.next();
    a[(nf + 1, nf + 2)] = 0.3 * r.next();
    if integrators {
        a[(nf + 4, nf + 5)] = 1.0; // the double integrator; nf + 3 is the single one
    }
    let fill = |rows: usize, cols: usize, r: &mut Rng| DMatrix::from_fn(rows, cols, |_, _| r.next());
    let b = fill(n, m, &mut r);
    let c = fill(p, n, &mut r);
    let d = fill(p, m, &mut r) * 0.5;
    System { a, b, c, d, slow: nf }
}

/// Piecewise-constant random inputs: a new level every 37 cycles per input,
/// input 0 zero for the first 300 cycles (so a state starts at exact zero).
pub fn random_inputs(seed: u64, m: usize, cycles: usize) -> Vec<Vec<f64>> {
    let mut r = Rng(seed ^ 0x5eed_5eed);
    let mut level = vec![0.0; m];
    (0..cycles)
        .map(|k| {
            if k % 37 == 0 {
                level.iter_mut().for_each(|v| *v = r.next());
            }
            let mut u = level.clone();
            if k < 300 {
                u[0] = 0.0;
            }
            u
        })
        .collect()
}
