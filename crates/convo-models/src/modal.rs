//! The split of a model's kernels into an FIR head and an exact modal tail.
//!
//! A part `(A, B, C, D)` (see [`crate::build`]) sampled by the zero-order hold
//! on the cycle, `Φ = e^{A·dt}`, `Γ = ∫₀^dt e^{A·s} ds·B` ([`crate::sampling`]),
//! has the stored-form kernel (order 0, the output at the end of cycle `N`
//! with the input held over it; the README's output-time convention)
//!
//! ```text
//! w[0] = D + C·Γ,    w[k] = C·Φ^k·Γ   (k ≥ 1)
//! ```
//!
//! and, for a pure delay of `d` whole cycles and a fraction (state `X_k`
//! after the delayed step, [`crate::sampling`]), `w[k] = C·Φ^(k−K₀)·δ` for
//! `k ≥ K₀ = d + 1`, `δ = X_{K₀} − X_{K₀−1}` (`δ = Φ·Γ` without a delay).
//!
//! **Ordered real Schur form.** `Φ = Q·T·Qᵀ`, `Q` orthogonal, `T`
//! quasi-upper-triangular, its diagonal blocks brought into decreasing
//! `|μ|` (the discrete eigenvalue `μ = e^{λ·dt}`: the slowest modes first,
//! integrators `μ = 1`, a double integrator a Jordan block at 1) by the
//! orthogonal swaps of adjacent blocks of [`crate::modes`]. For a split after
//! the first `s` states, `T = [[T₁₁, T₁₂], [0, T₂₂]]`, the Sylvester equation
//! `T₁₁·X − X·T₂₂ = −T₁₂` decouples the two (`Φ^k = Q₁T₁₁^k(Q₁ᵀ − XQ₂ᵀ) +
//! (Q₁X + Q₂)T₂₂^k Q₂ᵀ`), so the slow modes' part of every kernel is
//!
//! ```text
//! c_i·a^(k−1)·b_j,   a = T₁₁,   c = C·Q₁,   b_j = T₁₁^−(K₀−1)·(Q₁ᵀ − X·Q₂ᵀ)·δ_j
//! ```
//!
//! — the `convo_engine::tail` form, `a` quasi-triangular in an orthonormal
//! basis. `s = n` (every mode in the tail) needs no Sylvester equation at all
//! and is always available; a split whose `‖X‖` exceeds [`MAX_COUPLING`] is
//! ill-conditioned and not used (a provenance step says so).
//!
//! **Head.** `h[k] = w[k] − [k ≥ 1]·c·a^(k−1)·b` over the whole horizon `N_h`
//! (the fast modes plus whatever the tail misses), truncated by the output
//! rule of `convo_signatures::condition` (`Σ_{k ≥ L} |h[k]| ≤ tol·P_H`).
//!
//! **Cost and the choice of `s`.** A cycle costs `Σ L_ij` multiply-adds for
//! the heads and `m·s² + rows·s` for the tail (each of the `m` inputs drives
//! its own copy of the slow state; `rows` pairs read it). The candidate splits
//! lie between blocks of different `|μ|`; each is estimated (head length from
//! the slowest head mode, `L ≈ K₀ + 1.2·ln(1/tol)/(−ln|μ|)`), the cheapest few
//! are measured, and the cheapest measured split that meets the tolerance
//! wins.
//!
//! **Exactness.** For the chosen split the kernels `head + tail` are compared
//! with the exact kernel over the whole horizon: `E_ij = Σ_{k<N_h} |w[k] −
//! h[k] − tail[k]| / P_H` bounds the output error for any input of unit
//! magnitude; the largest is reported.

use crate::error::ModelError;
use crate::modes::{split_real_block, swap_blocks};
use nalgebra::{DMatrix, DVector, Schur};

/// `‖X‖_max` above which a split's decoupling is too ill-conditioned to use.
pub const MAX_COUPLING: f64 = 1e6;

/// The most unknowns of a split's Sylvester equation solved (by its
/// Kronecker form); larger splits are not tried (every mode in the tail is).
const MAX_SYLVESTER: usize = 900;

/// How many estimated-cheapest splits are measured.
const MEASURED: usize = 3;

/// One present pair of a part: block input `k`, block output `i`, its exact
/// kernel over the horizon.
pub(crate) struct ExactPair {
    pub input: usize,
    pub output: usize,
    pub w: Vec<f64>,
}

/// A part's plan: its slow block and the heads (untruncated) of its pairs.
pub(crate) struct PartTail {
    /// `s × s`.
    pub a: DMatrix<f64>,
    /// `s × m_part`.
    pub b: DMatrix<f64>,
    /// `p_part × s`.
    pub c: DMatrix<f64>,
    /// Per pair (same order as given): `h[k] = w[k] − tail[k]`.
    pub heads: Vec<Vec<f64>>,
    /// Per pair: whether it has a tail row (c and b not zero).
    pub has_row: Vec<bool>,
    /// Per pair: the head length chosen in planning.
    pub lengths: Vec<usize>,
    /// Provenance lines of the search.
    pub notes: Vec<String>,
    /// Multiply-adds per cycle (heads + tail).
    pub cost: usize,
}

/// The inputs of a part's split.
pub(crate) struct SplitInput<'a> {
    pub label: &'a str,
    pub phi: &'a DMatrix<f64>,
    pub c: &'a DMatrix<f64>,
    /// `δ_j` per block input (columns).
    pub delta: &'a DMatrix<f64>,
    /// `K₀`.
    pub k0: usize,
    pub pairs: &'a [ExactPair],
    /// `P_H` per pair.
    pub peaks: &'a [f64],
    pub tol: f64,
}

/// The ordered real Schur form of `Φ`: `(Q, T, block starts, |μ| per block)`;
/// `ordered` false when a swap was refused (then only `s = 0` and `s = n`).
struct Ordered {
    q: DMatrix<f64>,
    t: DMatrix<f64>,
    blocks: Vec<(usize, usize, f64)>,
    ordered: bool,
}

fn ordered_schur(phi: &DMatrix<f64>, label: &str) -> Result<Ordered, ModelError> {
    let n = phi.nrows();
    let (mut q, mut t) = Schur::try_new(phi.clone(), f64::EPSILON, 10_000 * n.max(1))
        .ok_or_else(|| ModelError::SchurFailed { origin: label.to_string() })?
        .unpack();
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 && !split_real_block(&mut t, &mut q, i) {
            blocks.push((i, 2, magnitude(&t, i, 2)));
            i += 2;
        } else {
            blocks.push((i, 1, magnitude(&t, i, 1)));
            i += 1;
        }
    }
    // Bubble the blocks into decreasing |μ| by adjacent swaps.
    let mut ordered = true;
    'sort: for pass in 0..blocks.len() {
        let mut swapped = false;
        for j in 0..blocks.len().saturating_sub(1 + pass) {
            let ((start, p, mp), (_, r, mr)) = (blocks[j], blocks[j + 1]);
            if mr > mp {
                let (t0, q0) = (t.clone(), q.clone());
                if !swap_blocks(&mut t, &mut q, start, p, r) {
                    (t, q) = (t0, q0);
                    ordered = false;
                    break 'sort;
                }
                blocks[j] = (start, r, mr);
                blocks[j + 1] = (start + r, p, mp);
                swapped = true;
            }
        }
        if !swapped {
            break;
        }
    }
    Ok(Ordered { q, t, blocks, ordered })
}

/// `|μ|` of the diagonal block of `t` at `i` (size 1 or 2: `√det`).
fn magnitude(t: &DMatrix<f64>, i: usize, size: usize) -> f64 {
    if size == 1 {
        t[(i, i)].abs()
    } else {
        (t[(i, i)] * t[(i + 1, i + 1)] - t[(i, i + 1)] * t[(i + 1, i)]).abs().sqrt()
    }
}

/// `X` with `T₁₁X − XT₂₂ = −T₁₂` (Kronecker form), or `None` when singular,
/// too large or too ill-conditioned ([`MAX_COUPLING`]).
fn decouple(t: &DMatrix<f64>, s: usize) -> Option<DMatrix<f64>> {
    let n = t.nrows();
    let f = n - s;
    if s * f > MAX_SYLVESTER {
        return None;
    }
    let (t11, t22) = (t.view((0, 0), (s, s)), t.view((s, s), (f, f)));
    // vec X column-major: X[row, col] at col·s + row.
    let kron = DMatrix::from_fn(s * f, s * f, |row, col| {
        let (ra, ca, rb, cb) = (row % s, row / s, col % s, col / s);
        (if ca == cb { t11[(ra, rb)] } else { 0.0 }) - if ra == rb { t22[(cb, ca)] } else { 0.0 }
    });
    let rhs = DVector::from_iterator(s * f, (0..s * f).map(|k| -t[(k % s, s + k / s)]));
    let x = kron.lu().solve(&rhs)?;
    if !x.iter().all(|v| v.is_finite()) || x.amax() > MAX_COUPLING {
        return None;
    }
    Some(DMatrix::from_column_slice(s, f, x.as_slice()))
}

/// Plans the split of one part (module doc).
pub(crate) fn plan(input: &SplitInput) -> Result<PartTail, ModelError> {
    let SplitInput { label, phi, c, delta, k0, pairs, peaks, tol } = *input;
    let n = phi.nrows();
    let horizon = pairs.first().map_or(1, |p| p.w.len());
    let ord = ordered_schur(phi, label)?;
    let mut notes = Vec::new();
    if !ord.ordered {
        notes.push(format!(
            "{label}: the real Schur form of Φ could not be reordered (a swap of two blocks was \
             ill-conditioned); only the splits with no mode or every mode in the tail are tried"
        ));
    }
    // Candidate splits: block boundaries between different |μ|, plus 0 and n.
    let mut candidates = vec![(0usize, 0.0f64)];
    let mut s = 0;
    for (idx, &(_, size, mu)) in ord.blocks.iter().enumerate() {
        s += size;
        let next = ord.blocks.get(idx + 1).map(|b| b.2);
        if next.is_none_or(|m| m < mu * (1.0 - 1e-9)) && (ord.ordered || s == n) {
            candidates.push((s, next.unwrap_or(0.0)));
        }
    }
    if let Some(&(_, _, mu)) = ord.blocks.first() {
        candidates[0].1 = mu;
    }
    let m = delta.ncols();
    let pairs_n = pairs.len();
    let estimate = |s: usize, mu_head: f64| -> Option<usize> {
        let len = if mu_head <= 0.0 || s == n {
            k0 + 1
        } else if mu_head >= 1.0 {
            return None;
        } else {
            k0 + 1 + (1.2 * (1.0 / tol).ln() / -mu_head.ln()).ceil() as usize
        };
        (len <= horizon).then(|| pairs_n * len + m * s * s + pairs_n * s)
    };
    let mut ranked: Vec<(usize, usize)> =
        candidates.iter().filter_map(|&(s, mu)| estimate(s, mu).map(|cost| (cost, s))).collect();
    ranked.sort();
    if !ranked.iter().any(|&(_, s)| s == n) {
        ranked.push((usize::MAX, n));
    }
    let (mut best, mut fallback): (Option<PartTail>, Option<PartTail>) = (None, None);
    let mut measured = 0;
    for &(est, s) in &ranked {
        if best.as_ref().is_some_and(|b| measured >= MEASURED || est > 2 * b.cost) {
            break; // every later estimate is larger still
        }
        if measured >= MEASURED && s != n {
            continue;
        }
        let x = if s == n || s == 0 { Some(DMatrix::zeros(s, n - s)) } else { decouple(&ord.t, s) };
        let Some(x) = x else {
            notes.push(format!(
                "{label}: the split with the {s} slowest of {n} states in the tail is ill-conditioned \
                 (its decoupling Sylvester equation is singular, too large, or needs a coupling above \
                 {MAX_COUPLING:e}); not used"
            ));
            continue;
        };
        measured += 1;
        let (tail, met) = measure(realise(&ord, &x, s, c, delta, k0), pairs, peaks, tol);
        let est = if est == usize::MAX { "not estimated".to_string() } else { format!("estimated {est}") };
        notes.push(format!(
            "{label}: split with {s} of {n} states in the tail: {est} multiply-adds per cycle, measured {} \
             (heads {} taps{})",
            tail.cost,
            tail.lengths.iter().sum::<usize>(),
            if met { "" } else { "; a head does not meet the tolerance within the horizon" }
        ));
        if met && best.as_ref().is_none_or(|b| tail.cost < b.cost) {
            best = Some(tail);
        } else if s == n {
            fallback = Some(tail);
        }
    }
    let best = best.or(fallback);
    let mut best = best.ok_or_else(|| ModelError::Invalid {
        origin: label.to_string(),
        what:
            "no split of its modes into an FIR head and a modal tail could be formed; build with --tail none"
                .to_string(),
    })?;
    notes.append(&mut best.notes);
    best.notes = notes;
    Ok(best)
}

/// `(a, b, c)` of the split after `s` states (module doc).
fn realise(
    ord: &Ordered,
    x: &DMatrix<f64>,
    s: usize,
    c: &DMatrix<f64>,
    delta: &DMatrix<f64>,
    k0: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = ord.t.nrows();
    let a = ord.t.view((0, 0), (s, s)).into_owned();
    let q1 = ord.q.columns(0, s);
    let left = q1.transpose() - x * ord.q.columns(s, n - s).transpose();
    let mut b = left * delta;
    if k0 > 1 && s > 0 {
        let lu = a.clone().lu();
        for _ in 1..k0 {
            b = lu.solve(&b).unwrap_or_else(|| DMatrix::from_element(b.nrows(), b.ncols(), f64::NAN));
        }
    }
    (a, b, c * q1)
}

/// Heads of every pair for the tail `(a, b, c)`, their lengths by the output
/// rule and the cycle cost; whether every head meets the tolerance.
fn measure(
    (a, b, c): (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
    pairs: &[ExactPair],
    peaks: &[f64],
    tol: f64,
) -> (PartTail, bool) {
    let s = a.nrows();
    let m = b.ncols();
    let mut heads = Vec::with_capacity(pairs.len());
    let mut has_row = Vec::with_capacity(pairs.len());
    let mut lengths = Vec::with_capacity(pairs.len());
    let mut met = true;
    let tails = tail_values(&a, &b, &c, pairs);
    for ((p, &peak), tail) in pairs.iter().zip(peaks).zip(tails) {
        let row = tail.iter().any(|&v| v != 0.0);
        let head: Vec<f64> = p.w.iter().zip(&tail).map(|(w, t)| w - t).collect();
        let floor = head_floor(&p.w, &tail);
        let rule = convo_signatures::condition::OutputRule {
            factor: 1.0,
            order: 0,
            horizon: p.w.len(),
            floor,
            peak,
            tol,
        };
        let (l, bounds) = convo_signatures::condition::output_shortest(&head, &rule);
        met &= !head.iter().any(|v| !v.is_finite()) && bounds[l] <= tol;
        heads.push(head);
        has_row.push(row);
        lengths.push(l);
    }
    let rows = has_row.iter().filter(|&&r| r).count();
    let cost = lengths.iter().sum::<usize>() + if rows > 0 { m * s * s + rows * s } else { 0 };
    (PartTail { a, b, c, heads, has_row, lengths, notes: Vec::new(), cost }, met)
}

/// The rounding floor of each head tap: `4ε·max(|w|, |tail|)` so far (the
/// difference of two f64 numbers of that size).
pub(crate) fn head_floor(w: &[f64], tail: &[f64]) -> Vec<f64> {
    let mut mx = 0.0f64;
    w.iter()
        .zip(tail)
        .map(|(a, b)| {
            mx = mx.max(a.abs()).max(b.abs());
            4.0 * f64::EPSILON * mx
        })
        .collect()
}

/// Per pair: `t[0] = 0`, `t[k] = c_i·a^(k−1)·b_j` for `k = 1 … len − 1`,
/// each input's slow state propagated once for all its pairs.
#[allow(clippy::needless_range_loop)] // k indexes the cycle of every pair's row at once
fn tail_values(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, pairs: &[ExactPair]) -> Vec<Vec<f64>> {
    let s = a.nrows();
    let mut out: Vec<Vec<f64>> = pairs.iter().map(|p| vec![0.0; p.w.len()]).collect();
    if s == 0 {
        return out;
    }
    let a_rows: Vec<f64> = a.transpose().as_slice().to_vec(); // row-major
    let c_rows: Vec<Vec<f64>> = (0..c.nrows()).map(|i| c.row(i).iter().copied().collect()).collect();
    for j in 0..b.ncols() {
        let mine: Vec<usize> = (0..pairs.len()).filter(|&q| pairs[q].input == j).collect();
        let len = mine.iter().map(|&q| pairs[q].w.len()).max().unwrap_or(0);
        let mut z: Vec<f64> = b.column(j).iter().copied().collect();
        if mine.is_empty() || z.iter().all(|&v| v == 0.0) {
            continue;
        }
        let mut next = vec![0.0; s];
        for k in 1..len {
            for &q in &mine {
                let ci = &c_rows[pairs[q].output];
                out[q][k] = ci.iter().zip(&z).map(|(x, y)| x * y).sum();
            }
            for (r, nz) in next.iter_mut().enumerate() {
                *nz = a_rows[r * s..(r + 1) * s].iter().zip(&z).map(|(x, y)| x * y).sum();
            }
            std::mem::swap(&mut z, &mut next);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slow mode coupled to thirteen fast ones by 1e8: every split that
    /// leaves the fast modes to the heads needs a decoupling `X ~ 1e8`, so each
    /// is refused as ill-conditioned (a provenance note) and the plan falls
    /// back to every mode in the tail, which needs none, and is exact.
    #[test]
    fn an_ill_conditioned_split_falls_back_to_every_mode_in_the_tail() {
        let n = 14;
        let phi = DMatrix::from_fn(n, n, |r, c| match (r, c) {
            (0, 0) => 0.9999,
            (r, c) if r == c => 0.1 + 0.01 * r as f64,
            (0, _) => 1e8,
            _ => 0.0,
        });
        let c = DMatrix::from_element(1, n, 1.0);
        let delta = DMatrix::from_element(n, 1, 1.0);
        let horizon = 2000;
        // The exact kernel w[k] = c·Φ^(k−1)·δ (k ≥ 1), written out here.
        let mut w = vec![0.5];
        let mut z = delta.clone();
        for _ in 1..horizon {
            w.push((&c * &z)[(0, 0)]);
            z = &phi * z;
        }
        let peak = w.iter().scan(0.0, |h, v| {
            *h += v;
            Some(f64::abs(*h))
        });
        let peaks = [peak.fold(0.0, f64::max)];
        let pairs = [ExactPair { input: 0, output: 0, w }];
        let input = SplitInput {
            label: "test",
            phi: &phi,
            c: &c,
            delta: &delta,
            k0: 1,
            pairs: &pairs,
            peaks: &peaks,
            tol: 1e-9,
        };
        let plan = plan(&input).unwrap();
        assert!(plan.notes.iter().any(|l| l.contains("ill-conditioned")), "{:?}", plan.notes);
        assert_eq!(plan.a.nrows(), n, "{:?}", plan.notes);
        assert!(plan.lengths[0] <= 2, "{:?}", plan.notes);
    }
}
