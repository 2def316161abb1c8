//! # The poles of a fitted tail: the Eigensystem Realization Algorithm
//!
//! (Ho–Kalman; Juang and Pappa, J. Guidance 1985), for the module above.
//! For a head `H` and a stride `s`, the block Hankel matrices of the
//! candidate pairs' samples `Y_q = [w_i·v_ij[H + s·q]]` (outputs by
//! inputs, each output row scaled by `w_i`, one over its largest sample, which
//! changes no eigenvalue), `H₀ = [Y_{r+c}]`, `H₁ = [Y_{r+c+1}]`
//! (`r, c < N_b`), give by the SVD `H₀ = U·Σ·Vᵀ` truncated at order `n` the
//! one-stride transition `A_s = Σ_n^{−½}·U_nᵀ·H₁·V_n·Σ_n^{−½}`; its eigenvalues
//! `μ` are `λ^s`, so `λ = μ^{1/s}` (principal root; the strides are 1, which
//! cannot alias, and strides spanning the data, which see the slowest modes).
//!
//! **Stability.** Only stable modes are kept: a complex pair with `|λ| ≥ 1`
//! or a real `λ ≤ −1` is dropped; a real `λ` in `[1, 1 + 0.1/N]` (`N` the
//! longest kernel, cycles: it cannot be told from a constant over the data —
//! a stored kernel that does not settle, a heading's or an integrated
//! shape's) is made a pole at exactly one, a real one above is dropped. A
//! mode that has decayed below `10⁻⁵` by the head's end belongs to the head
//! and is dropped (its coefficient at `k = 1` would be large and cancel).

use nalgebra::{DMatrix, DVector};

/// A pair's samples as ERA reads them: input, output, stored kernel.
pub(super) struct Sampled<'a> {
    pub input: usize,
    pub output: usize,
    pub v: &'a [f64],
}

/// Block rows and columns of the Hankel matrix at most.
const HANKEL_BLOCKS: usize = 40;

/// A mode below this by the head's end is the head's (module doc).
const DECAYED: f64 = 1e-5;

/// A real pole within `1 + SNAP/N` of one is a pole at one (module doc).
const SNAP: f64 = 0.1;

/// One mode of the fitted model: real `λ`, or the pair `ρ·e^{±iθ}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Mode {
    Real(f64),
    Pair(f64, f64),
}

impl Mode {
    pub(super) fn states(&self) -> usize {
        match self {
            Mode::Real(_) => 1,
            Mode::Pair(..) => 2,
        }
    }

    pub(super) fn describe(&self) -> String {
        match *self {
            Mode::Real(l) => format!("{l:.9}"),
            Mode::Pair(r, t) => format!("{r:.9}·e^±{t:.6}i"),
        }
    }
}

/// Strides of the Hankel samples over a window of `len` cycles: 1, and ones spanning it.
pub(super) fn strides(len: usize) -> Vec<usize> {
    let span = (len.saturating_sub(1) / (2 * HANKEL_BLOCKS - 1)).max(1);
    let mut s = vec![1, ((span as f64).sqrt().round() as usize).max(1), span];
    s.dedup();
    s
}

/// The stable modes of ERA at each order `1 … max_order` (module doc).
pub(super) fn era(
    cands: &[Sampled],
    head: usize,
    stride: usize,
    max_order: usize,
    longest: usize,
) -> Vec<Vec<Mode>> {
    let mut ins: Vec<usize> = cands.iter().map(|c| c.input).collect();
    let mut outs: Vec<usize> = cands.iter().map(|c| c.output).collect();
    ins.sort_unstable();
    ins.dedup();
    outs.sort_unstable();
    outs.dedup();
    let (m, p) = (ins.len(), outs.len());
    // Enough blocks for the order asked (and some), at most HANKEL_BLOCKS.
    let want = 2 * max_order + 4;
    let nb = ((longest - head).saturating_sub(1) / stride).div_ceil(2).min(want.min(HANKEL_BLOCKS));
    if nb < 2 {
        return Vec::new();
    }
    let sample = |c: &Sampled, q: usize| c.v.get(head + stride * q).copied().unwrap_or(0.0);
    let mut weight = vec![0.0f64; p];
    for c in cands {
        let o = outs.binary_search(&c.output).unwrap_or(0);
        for q in 0..2 * nb {
            weight[o] = weight[o].max(sample(c, q).abs());
        }
    }
    let mut h0 = DMatrix::zeros(nb * p, nb * m);
    let mut h1 = DMatrix::zeros(nb * p, nb * m);
    for c in cands {
        let (o, i) = (outs.binary_search(&c.output).unwrap_or(0), ins.binary_search(&c.input).unwrap_or(0));
        let w = if weight[o] > 0.0 { 1.0 / weight[o] } else { 0.0 };
        for r in 0..nb {
            for col in 0..nb {
                h0[(r * p + o, col * m + i)] = w * sample(c, r + col);
                h1[(r * p + o, col * m + i)] = w * sample(c, r + col + 1);
            }
        }
    }
    let Some(svd) = nalgebra::SVD::try_new(h0, true, true, f64::EPSILON, 10_000) else { return Vec::new() };
    let (Some(u), Some(vt)) = (&svd.u, &svd.v_t) else { return Vec::new() };
    let sv = &svd.singular_values;
    let mut all = Vec::new();
    let top = max_order.min(sv.len());
    let core = u.columns(0, top).transpose() * &h1 * vt.rows(0, top).transpose();
    for n in 1..=top {
        if sv[n - 1] <= sv[0] * 1e-13 {
            break;
        }
        let si = DVector::from_fn(n, |k, _| 1.0 / sv[k].sqrt());
        let a = DMatrix::from_fn(n, n, |r, c| si[r] * core[(r, c)] * si[c]);
        let Some(schur) = nalgebra::Schur::try_new(a, f64::EPSILON, 1000 * n) else { continue };
        all.push(stable_modes(schur.complex_eigenvalues().as_slice(), stride, head, longest));
    }
    all
}

/// The modes of one-stride eigenvalues `μ`: roots, stability, decay (module doc).
fn stable_modes(mu: &[nalgebra::Complex<f64>], stride: usize, head: usize, longest: usize) -> Vec<Mode> {
    let snap = 1.0 + SNAP / longest.max(1) as f64;
    let s = stride as f64;
    let mut modes = Vec::new();
    for z in mu {
        let mode = if z.im == 0.0 {
            let l = match (z.re < 0.0, stride % 2 == 1) {
                (false, _) => z.re.powf(1.0 / s),
                (true, true) => -(-z.re).powf(1.0 / s),
                (true, false) => continue,
            };
            if (1.0..=snap).contains(&l) {
                Mode::Real(1.0)
            } else if l.abs() >= 1.0 {
                continue;
            } else {
                Mode::Real(l)
            }
        } else if z.im > 0.0 {
            let rho = z.norm().powf(1.0 / s);
            if rho >= 1.0 {
                continue;
            }
            Mode::Pair(rho, z.arg() / s)
        } else {
            continue;
        };
        let modulus = match mode {
            Mode::Real(l) => l.abs(),
            Mode::Pair(r, _) => r,
        };
        if modulus == 0.0 || modulus.powi(head as i32 - 1) < DECAYED {
            continue;
        }
        modes.push(mode);
    }
    modes
}

/// The real modal basis at `q = k − H` cycles into the window.
pub(super) fn basis(modes: &[Mode], q: usize, row: &mut [f64]) {
    let mut at = 0;
    for m in modes {
        match *m {
            Mode::Real(l) => {
                row[at] = l.powi(q as i32);
                at += 1;
            }
            Mode::Pair(r, t) => {
                let g = r.powi(q as i32);
                let (s, c) = (q as f64 * t).sin_cos();
                row[at] = g * c;
                row[at + 1] = g * s;
                at += 2;
            }
        }
    }
}
