//! Independent references for the tests: plain `Vec<Vec<f64>>` matrices, a
//! zero-order-hold discretisation by Taylor series with scaling and squaring,
//! a discrete state-space recursion, and a seeded generator. Nothing here is
//! shared with the library's builder.
#![allow(dead_code, clippy::needless_range_loop)] // matrix code reads best with indices

pub type Mat = Vec<Vec<f64>>;

pub fn zeros(r: usize, c: usize) -> Mat {
    vec![vec![0.0; c]; r]
}

pub fn eye(n: usize) -> Mat {
    let mut m = zeros(n, n);
    (0..n).for_each(|i| m[i][i] = 1.0);
    m
}

pub fn mul(a: &Mat, b: &Mat) -> Mat {
    let (r, k, c) = (a.len(), b.len(), b.first().map_or(0, |x| x.len()));
    let mut out = zeros(r, c);
    for i in 0..r {
        for l in 0..k {
            for j in 0..c {
                out[i][j] += a[i][l] * b[l][j];
            }
        }
    }
    out
}

pub fn mat_vec(a: &Mat, x: &[f64]) -> Vec<f64> {
    a.iter().map(|row| row.iter().zip(x).map(|(p, q)| p * q).sum()).collect()
}

fn max_abs(m: &Mat) -> f64 {
    m.iter().flatten().fold(0.0, |a: f64, &b| a.max(b.abs()))
}

/// exp(M) by Taylor series on M/2^s (‖M/2^s‖∞ ≤ 1/4), then s squarings.
pub fn expm_taylor(m: &Mat) -> Mat {
    let n = m.len();
    let norm = m.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let s = if norm > 0.25 { (norm / 0.25).log2().ceil() as i32 } else { 0 };
    let scale = 0.5f64.powi(s);
    let a: Mat = m.iter().map(|r| r.iter().map(|v| v * scale).collect()).collect();
    let mut sum = eye(n);
    let mut term = eye(n);
    for k in 1..40 {
        term = mul(&term, &a).into_iter().map(|r| r.into_iter().map(|v| v / k as f64).collect()).collect();
        for i in 0..n {
            for j in 0..n {
                sum[i][j] += term[i][j];
            }
        }
        if max_abs(&term) < 1e-20 * max_abs(&sum) {
            break;
        }
    }
    for _ in 0..s {
        sum = mul(&sum, &sum);
    }
    sum
}

/// A reference plant: (A, B, C, D) in plain matrices.
#[derive(Clone, Debug)]
pub struct Plant {
    pub a: Mat,
    pub b: Mat,
    pub c: Mat,
    pub d: Mat,
}

impl Plant {
    pub fn n(&self) -> usize {
        self.a.len()
    }
    pub fn m(&self) -> usize {
        self.d[0].len()
    }
    pub fn p(&self) -> usize {
        self.c.len()
    }

    /// (Φ, Γ) over `h`, from exp of [[A, B], [0, 0]]·h.
    pub fn zoh(&self, h: f64) -> (Mat, Mat) {
        let (n, m) = (self.n(), self.m());
        let mut aug = zeros(n + m, n + m);
        for i in 0..n {
            for j in 0..n {
                aug[i][j] = self.a[i][j] * h;
            }
            for j in 0..m {
                aug[i][n + j] = self.b[i][j] * h;
            }
        }
        let e = expm_taylor(&aug);
        let phi = (0..n).map(|i| e[i][..n].to_vec()).collect();
        let gamma = (0..n).map(|i| e[i][n..].to_vec()).collect();
        (phi, gamma)
    }

    /// The discrete recursion for held inputs: `x_{N+1} = Φ x_N + Γ u_N`,
    /// `y_N = C x_{N+1} + D u_N` (the response at the end of cycle N).
    pub fn simulate(&self, dt: f64, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let (phi, gamma) = self.zoh(dt);
        let mut x = vec![0.0; self.n()];
        inputs
            .iter()
            .map(|u| {
                let px = mat_vec(&phi, &x);
                let gu = mat_vec(&gamma, u);
                x = px.iter().zip(&gu).map(|(a, b)| a + b).collect();
                let cx = mat_vec(&self.c, &x);
                let du = mat_vec(&self.d, u);
                cx.iter().zip(&du).map(|(a, b)| a + b).collect()
            })
            .collect()
    }

    /// The library's model of this plant.
    pub fn to_model(&self, inputs: &[&str], outputs: &[&str]) -> convo_models::StateSpace {
        let dm = |m: &Mat, r: usize, c: usize| nalgebra::DMatrix::from_fn(r, c, |i, j| m[i][j]);
        let (n, m, p) = (self.n(), self.m(), self.p());
        convo_models::StateSpace::from_matrices(
            "test plant",
            inputs,
            outputs,
            dm(&self.a, n, n),
            dm(&self.b, n, m),
            dm(&self.c, p, n),
            dm(&self.d, p, m),
        )
    }
}

/// SplitMix64: a seeded generator for test systems and inputs.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn matrix(&mut self, r: usize, c: usize) -> Mat {
        (0..r).map(|_| (0..c).map(|_| self.uniform(-1.0, 1.0)).collect()).collect()
    }
}

/// Householder reflector `I − 2vvᵀ/vᵀv`: orthogonal and its own inverse.
pub fn householder(rng: &mut Rng, n: usize) -> Mat {
    let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let mut h = eye(n);
    for i in 0..n {
        for j in 0..n {
            h[i][j] -= 2.0 * v[i] * v[j] / vv;
        }
    }
    h
}

/// A random stable `n`-state matrix with known modes: a block-triangular
/// `Λ + U` (real poles in [−4, −1], complex pairs σ ∈ [−2, −0.8], ω ∈ [0.5, 5],
/// strictly upper coupling `U`) seen through a Householder reflector.
pub fn stable_a(rng: &mut Rng, n: usize) -> Mat {
    let mut t = zeros(n, n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && rng.below(2) == 0 {
            let (s, w) = (rng.uniform(-2.0, -0.8), rng.uniform(0.5, 5.0));
            t[i][i] = s;
            t[i + 1][i + 1] = s;
            t[i][i + 1] = w;
            t[i + 1][i] = -w;
            i += 2;
        } else {
            t[i][i] = rng.uniform(-4.0, -1.0);
            i += 1;
        }
    }
    for r in 0..n {
        for c in r + 2..n {
            t[r][c] = 0.5 * rng.uniform(-1.0, 1.0);
        }
    }
    let h = householder(rng, n);
    mul(&mul(&h, &t), &h)
}

/// Inputs held over random stretches of 5–20 cycles, values in [−1, 1].
pub fn held_inputs(rng: &mut Rng, m: usize, cycles: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(cycles);
    let mut u: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let mut left = 0;
    for _ in 0..cycles {
        if left == 0 {
            u = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
            left = 5 + rng.below(16);
        }
        left -= 1;
        out.push(u.clone());
    }
    out
}

/// A plant whose extra mode `extra` (a 1×1 or 2×2 block) is decoupled from a
/// random stable part, all seen through a reflector `h` (so the extra mode's
/// eigenvector is orthogonal to the rest: snapping it to zero gives exactly
/// `h · blockdiag(A_s, 0) · h`).
pub fn plant_with(seed: u64, extra: &[Vec<f64>]) -> (Plant, Plant) {
    let mut rng = Rng::new(seed);
    let ns = 3;
    let k = extra.len();
    let a_s = stable_a(&mut rng, ns);
    let n = ns + k;
    let mut a = zeros(n, n);
    let mut a0 = zeros(n, n);
    for i in 0..ns {
        a[i][..ns].copy_from_slice(&a_s[i]);
        a0[i][..ns].copy_from_slice(&a_s[i]);
    }
    for i in 0..k {
        a[ns + i][ns..].copy_from_slice(&extra[i]);
    }
    let h = householder(&mut rng, n);
    let (b, c, d) = (rng.matrix(n, 2), rng.matrix(2, n), rng.matrix(2, 2));
    let mix = |m: &Mat| mul(&mul(&h, m), &h);
    let plant = Plant { a: mix(&a), b: mul(&h, &b), c: mul(&c, &h), d: d.clone() };
    let snapped = Plant { a: mix(&a0), b: mul(&h, &b), c: mul(&c, &h), d };
    (plant, snapped)
}

/// Appends `k` integrators in a chain fed by a random combination of the
/// states and inputs (`k = 1`: a rate integrated once; `k = 2`: twice), each
/// integrator an output, then mixes all states with a reflector so the zero
/// eigenvalues come out of the Schur form only to rounding.
pub fn with_integrators(rng: &mut Rng, plant: &Plant, k: usize) -> Plant {
    let (n, m, p) = (plant.n(), plant.m(), plant.p());
    let nn = n + k;
    let mut a = zeros(nn, nn);
    let mut b = zeros(nn, m);
    let mut c = zeros(p + k, nn);
    let mut d = zeros(p + k, m);
    for i in 0..n {
        a[i][..n].copy_from_slice(&plant.a[i]);
        b[i].copy_from_slice(&plant.b[i]);
    }
    for i in 0..p {
        c[i][..n].copy_from_slice(&plant.c[i]);
        d[i].copy_from_slice(&plant.d[i]);
    }
    for j in 0..n {
        a[n][j] = rng.uniform(-1.0, 1.0);
    }
    for j in 0..m {
        b[n][j] = rng.uniform(-1.0, 1.0);
    }
    for l in 1..k {
        a[n + l][n + l - 1] = 1.0;
    }
    for l in 0..k {
        c[p + l][n + l] = 1.0;
    }
    let h = householder(rng, nn);
    Plant { a: mul(&mul(&h, &a), &h), b: mul(&h, &b), c: mul(&c, &h), d }
}

/// Runs a set through the engine (respond, then advance, every cycle); a set
/// with a modal tail is expanded here into long order-0 kernels
/// ([`expanded_kernels`]) and convolved here ([`convolve`]), independent of
/// the engine's tail runner.
pub fn run_engine(set: &convo_signatures::SignatureSet, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    if set.tail.is_some() {
        return convolve(&expanded_kernels(set, inputs.len()), set.outputs.len(), inputs);
    }
    let mut engine = convo_engine::Engine::new(&set.engine_spec()).expect("engine spec");
    let mut y = vec![0.0; set.outputs.len()];
    inputs
        .iter()
        .map(|u| {
            engine.respond(u, &mut y);
            engine.advance();
            y.clone()
        })
        .collect()
}

/// The set's kernels of order 0 over `len` cycles, `(input, output, v)`:
/// each pair's head plus its tail `[k ≥ 1]·c·a^(k−1)·b_j`, by a plain
/// recursion (`convo_engine::tail`'s formula, written again here). Only for
/// sets whose outputs are all of order 0 (every set with a tail).
pub fn expanded_kernels(set: &convo_signatures::SignatureSet, len: usize) -> Vec<(usize, usize, Vec<f64>)> {
    assert!(set.output_order.iter().all(|&r| r == 0), "a set with a tail has every output at order 0");
    set.signatures
        .iter()
        .map(|s| {
            let mut v: Vec<f64> = (0..len).map(|k| s.taps.get(k).copied().unwrap_or(0.0)).collect();
            if let Some(t) = &set.tail {
                if let Some(row) = t.rows.iter().find(|r| r.input == s.input && r.output == s.output) {
                    let n = t.n_states;
                    let m = set.inputs.len();
                    let mut z: Vec<f64> = (0..n).map(|r| t.b[r * m + s.input]).collect();
                    for vk in v.iter_mut().skip(1) {
                        *vk += row.c.iter().zip(&z).map(|(c, x)| c * x).sum::<f64>();
                        z = (0..n).map(|r| (0..n).map(|q| t.a[r * n + q] * z[q]).sum()).collect();
                    }
                }
            }
            (s.input, s.output, v)
        })
        .collect()
}

/// `y_N[i] = Σ_pairs Σ_{K ≤ N} v[N−K]·u_K[j]`: the direct convolution sum,
/// taken over the input samples that are not zero.
pub fn convolve(kernels: &[(usize, usize, Vec<f64>)], p: usize, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let cycles = inputs.len();
    let mut y = vec![vec![0.0; p]; cycles];
    for (j, i, v) in kernels {
        for big_k in 0..cycles {
            let u = inputs[big_k][*j];
            if u == 0.0 {
                continue;
            }
            let end = cycles.min(big_k + v.len());
            for n in big_k..end {
                y[n][*i] += v[n - big_k] * u;
            }
        }
    }
    y
}

/// Largest error of each output relative to the reference output's range.
pub fn relative_errors(got: &[Vec<f64>], want: &[Vec<f64>]) -> Vec<f64> {
    let p = want[0].len();
    (0..p)
        .map(|i| {
            let (lo, hi) = want.iter().fold((f64::MAX, f64::MIN), |(l, h), y| (l.min(y[i]), h.max(y[i])));
            let err = got.iter().zip(want).map(|(g, w)| (g[i] - w[i]).abs()).fold(0.0, f64::max);
            err / (hi - lo)
        })
        .collect()
}

/// Faddeev–LeVerrier: the characteristic polynomial `det(sI − A)` as
/// coefficients highest power first (`[1, c1, …, cn]`) and the matrices
/// `M_1 … M_n` with `adj(sI − A) = Σ_k M_k s^{n−k}`.
pub fn faddeev_leverrier(a: &Mat) -> (Vec<f64>, Vec<Mat>) {
    let n = a.len();
    let mut coeffs = vec![1.0];
    let mut ms = Vec::new();
    let mut m = zeros(n, n);
    for k in 1..=n {
        // M_k = A M_{k−1} + c_{k−1} I
        let mut next = mul(a, &m);
        for i in 0..n {
            next[i][i] += coeffs[k - 1];
        }
        let am = mul(a, &next);
        let trace: f64 = (0..n).map(|i| am[i][i]).sum();
        coeffs.push(-trace / k as f64);
        ms.push(next.clone());
        m = next;
    }
    (coeffs, ms)
}

/// All roots of a real polynomial (highest power first) by the
/// Durand–Kerner iteration, polished until they stop moving.
pub fn polynomial_roots(coeffs: &[f64]) -> Vec<nalgebra::Complex<f64>> {
    use nalgebra::Complex;
    let n = coeffs.len() - 1;
    let monic: Vec<f64> = coeffs.iter().map(|c| c / coeffs[0]).collect();
    let eval = |z: Complex<f64>| monic.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c);
    let radius = 1.0 + monic[1..].iter().fold(0.0, |m: f64, c| m.max(c.abs()));
    let mut roots: Vec<Complex<f64>> = (0..n)
        .map(|k| Complex::from_polar(radius * 0.9, 0.4 + std::f64::consts::TAU * k as f64 / n as f64))
        .collect();
    for _ in 0..2000 {
        let mut moved: f64 = 0.0;
        for i in 0..n {
            let denom =
                (0..n).filter(|&j| j != i).fold(Complex::new(1.0, 0.0), |acc, j| acc * (roots[i] - roots[j]));
            let step = eval(roots[i]) / denom;
            roots[i] -= step;
            moved = moved.max(step.norm() / roots[i].norm().max(1e-300));
        }
        if moved < 1e-15 {
            break;
        }
    }
    roots
}

/// Every root in `want` has a match in `got` within `rel` of its magnitude
/// (plus `abs`), each matched once.
pub fn assert_same_roots(
    got: &[nalgebra::Complex<f64>],
    want: &[nalgebra::Complex<f64>],
    rel: f64,
    abs: f64,
) {
    let mut pool = got.to_vec();
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for w in want {
        let (k, d) = pool
            .iter()
            .enumerate()
            .map(|(k, g)| (k, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(d <= rel * w.norm() + abs, "root {w} unmatched (nearest off by {d:.3e}); got {got:?}");
        pool.swap_remove(k);
    }
}
