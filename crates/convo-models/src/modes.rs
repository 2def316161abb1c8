//! Mode analysis: each eigenvalue of A judged by what it does within the
//! kernel horizon `T` (the set's maximum kernel length), not by the sign of
//! its real part.
//!
//! A is brought to real Schur form, `A = Q T Qᵀ` (`Q` orthogonal, `T`
//! quasi-upper-triangular: 1×1 blocks for real eigenvalues, 2×2 blocks for
//! complex pairs). Each diagonal block's eigenvalue `λ = σ ± iω` is then
//!
//! * an **integrator** when `|λ|·T ≤ SNAP_LIMIT` (0.1): over the whole horizon
//!   the mode moves its response by at most `e^{|λ|T} − 1` (≈ 10.5 %) relative
//!   to a true integrator, and models linearised by real tools carry their
//!   integrators as such hairs off zero (JSBSim: ±4e-5 rad/s). The `k`
//!   integrators are made exact without touching the rest of the vehicle:
//!   their blocks are first moved to the top of the Schur form by orthogonal
//!   swaps of adjacent diagonal blocks (each swap solves the small Sylvester
//!   equation `T₁₁X − XT₂₂ = T₁₂`, as LAPACK's `trexc` does), so that
//!   `T = [[T₁₁, T₁₂], [0, T₂₂]]` with the near-zero modes in `T₁₁` and the
//!   leading Schur vectors spanning their invariant subspace. Only `T₁₁` is
//!   then changed, by the least change that makes it nilpotent (an exact chain
//!   of integrators; `staircase`; a coupling left in the chain that does
//!   nothing material within the horizon, `|g|·T ≤ SNAP_LIMIT` — a near-zero
//!   complex pair leaves one of the size of `|λ|` — is zeroed too, so such a
//!   pair becomes two independent integrators): `T₂₂`, the retained modes, is kept bit for
//!   bit, and an output that does not see the integrators (`C` orthogonal to
//!   their invariant subspace) keeps its response exactly — a yaw rate feeding
//!   a heading that is a hair off an integrator still settles. The staircase
//!   keeps a Jordan chain: a double integrator's computed eigenvalues are
//!   `±√ε ≈ ±1e-8`, and zeroing those diagonal entries would change A by
//!   `√ε`, where the staircase changes it by rounding. (If a swap is too
//!   ill-conditioned — a near-zero mode within rounding of a retained one —
//!   the staircase runs on the whole of A instead, and if that cannot keep the
//!   other eigenvalues, the integrator blocks of `T` are zeroed in place,
//!   `A' = Q T' Qᵀ`.) The set is built exactly from `A'` (the outputs the
//!   integrators reach get the integrated form). Each snap is recorded with
//!   its eigenvalue and its largest relative effect `e^{|λ|T} − 1`.
//! * **divergent** when `σ·T > SNAP_LIMIT`: it grows materially within the
//!   horizon (doubling time `ln 2 / σ`); no finite kernel holds it: an error.
//! * an **unsettled oscillation** when `ω ≠ 0` and its envelope at the
//!   horizon, `e^{σT}`, is still above `ENVELOPE_LIMIT` (1 %): undamped or too
//!   lightly damped to settle; no finite kernel holds it either: an error.
//! * otherwise **retained**: `σ < 0`, and it settles. The slowest retained
//!   decay rate `σ_min` sets how long the signatures are sampled:
//!   `2·ln(1/tol)/σ_min` plus 20 cycles, capped at `1.25·T` (the factor
//!   covers repeated poles and residues larger than the peak; the margin past
//!   `T` lets the conditioner measure a cut — see [`crate::build`]). A slow
//!   *real* mode cut by the cap builds, with the conditioner's warning.

use crate::error::ModelError;
use nalgebra::{Complex, DMatrix, Schur, SVD};

/// `|λ|·T` at or below which a mode is an integrator.
pub const SNAP_LIMIT: f64 = 0.1;

/// The envelope `e^{σT}` above which an oscillation has not settled.
pub const ENVELOPE_LIMIT: f64 = 0.01;

/// A mode taken as an integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct Snap {
    /// The eigenvalue as found (rad/s); a complex pair is given by its
    /// member with `ω > 0`.
    pub eigenvalue: Complex<f64>,
    /// Its largest relative effect over the horizon, `e^{|λ|T} − 1`.
    pub effect: f64,
}

/// A in its snapped real Schur form.
#[derive(Clone, Debug)]
pub(crate) struct Modes {
    /// The orthogonal change of basis to the sampling coordinates (`I` when
    /// nothing was snapped).
    pub q: DMatrix<f64>,
    /// `T' = Qᵀ A' Q`: the snapped model in those coordinates.
    pub t: DMatrix<f64>,
    /// All eigenvalues of A as found (pairs listed once, `ω > 0`).
    pub eigenvalues: Vec<Complex<f64>>,
    /// The modes taken as integrators.
    pub snapped: Vec<Snap>,
    /// `σ_min`: the slowest decay rate among the retained modes (1/s).
    pub slowest_decay: Option<f64>,
    /// How the integrators were made exact, when any were.
    pub method: Option<&'static str>,
    /// `‖A' − A‖_F / ‖A‖_F`: how much making them exact changed the model
    /// (rounding level when the model's integrators were exact already).
    pub change: f64,
}

/// Analyses `a` over the horizon `horizon_s`; `origin` names the model in errors.
pub(crate) fn analyse(a: &DMatrix<f64>, horizon_s: f64, origin: &str) -> Result<Modes, ModelError> {
    let n = a.nrows();
    let (mut q, mut t) = if n == 0 {
        (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0))
    } else {
        Schur::try_new(a.clone(), f64::EPSILON, 10_000 * n)
            .ok_or_else(|| ModelError::SchurFailed { origin: origin.to_string() })?
            .unpack()
    };
    let mut modes = Modes {
        q: DMatrix::identity(n, n),
        t: a.clone(),
        eigenvalues: vec![],
        snapped: vec![],
        slowest_decay: None,
        method: None,
        change: 0.0,
    };
    // Diagonal blocks of the Schur form: (start, size, snap?).
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < n {
        let pair = i + 1 < n && t[(i + 1, i)] != 0.0;
        if pair && !split_real_block(&mut t, &mut q, i) {
            let (a11, a12, a21, a22) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            let half = 0.5 * (a11 - a22);
            let lambda = Complex::new(0.5 * (a11 + a22), (-(half * half + a12 * a21)).sqrt());
            blocks.push((i, 2, judge(lambda, horizon_s, origin, &mut modes)?));
            i += 2;
        } else {
            blocks.push((i, 1, judge(Complex::new(t[(i, i)], 0.0), horizon_s, origin, &mut modes)?));
            i += 1;
        }
    }
    let k: usize = blocks.iter().filter(|b| b.2).map(|b| b.1).sum();
    if k == 0 {
        return Ok(modes); // sampled in the model's own coordinates
    }
    let retained: Vec<Complex<f64>> =
        blocks.iter().filter(|b| !b.2).flat_map(|&(i, size, _)| block_eigenvalues(&t, i, size)).collect();
    if let Some((w, ts)) = lead_with_snapped(&t, &q, &blocks, horizon_s) {
        modes.change = relative_change(a, &w, &ts);
        modes.q = w;
        modes.t = ts;
        modes.method = Some(
            "moving them to the top of the real Schur form and deflating that block alone \
             (A' = Q T' Qᵀ, the retained modes' block untouched)",
        );
        return Ok(modes);
    }
    if let Some((w, ts)) = staircase(a, k, &retained) {
        modes.change = relative_change(a, &w, &ts);
        modes.q = w;
        modes.t = ts;
        modes.method = Some("staircase deflation of their invariant subspace (A' = W T' Wᵀ)");
        return Ok(modes);
    }
    for &(i, size, snap) in blocks.iter().rev() {
        if snap && size == 2 {
            snap_pair_block(&mut t, &mut q, i);
        } else if snap {
            t[(i, i)] = 0.0;
        }
    }
    modes.change = relative_change(a, &q, &t);
    modes.q = q;
    modes.t = t;
    modes.method = Some("zeroing their blocks of the real Schur form (A' = Q T' Qᵀ)");
    Ok(modes)
}

/// `‖Q T Qᵀ − A‖_F / ‖A‖_F`.
fn relative_change(a: &DMatrix<f64>, q: &DMatrix<f64>, t: &DMatrix<f64>) -> f64 {
    let norm = a.norm();
    if norm == 0.0 {
        return 0.0;
    }
    (q * t * q.transpose() - a).norm() / norm
}

/// The Schur form `(t, q)` reordered so that the blocks to snap come first,
/// then its leading `k × k` block (the near-zero modes) made nilpotent by the
/// staircase: `(Q', T')` with `A' = Q' T' Q'ᵀ` and the trailing block of `T'`
/// the retained modes' block, unchanged by the snap. `None` if a swap is too
/// ill-conditioned.
fn lead_with_snapped(
    t: &DMatrix<f64>,
    q: &DMatrix<f64>,
    blocks: &[(usize, usize, bool)],
    horizon_s: f64,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let (mut t, mut q) = (t.clone(), q.clone());
    let mut blocks = blocks.to_vec();
    let mut front = 0;
    for idx in 0..blocks.len() {
        if !blocks[idx].2 {
            continue;
        }
        for j in (front + 1..=idx).rev() {
            let (start, p, _) = blocks[j - 1];
            let r = blocks[j].1;
            if !swap_blocks(&mut t, &mut q, start, p, r) {
                return None;
            }
            blocks[j - 1] = (start, r, true);
            blocks[j] = (start + r, p, false);
        }
        front += 1;
    }
    let n = t.nrows();
    let k: usize = blocks.iter().filter(|b| b.2).map(|b| b.1).sum();
    let (w, mut lead) = staircase(&t.view((0, 0), (k, k)).into_owned(), k, &[])?;
    // The chain couplings left are judged like the eigenvalues: one that does
    // nothing material within the horizon (|g|·T ≤ SNAP_LIMIT; a near-zero
    // complex pair leaves one of the size of |λ|) is a hair too, and the
    // integrators are independent; a real chain (a double integrator, g·T ≫ 1)
    // stays. Zeroing entries keeps the block strictly upper triangular.
    lead.iter_mut().filter(|g| g.abs() * horizon_s <= SNAP_LIMIT).for_each(|g| *g = 0.0);
    let top = w.transpose() * t.view((0, k), (k, n - k));
    t.view_mut((0, 0), (k, k)).copy_from(&lead);
    t.view_mut((0, k), (k, n - k)).copy_from(&top);
    let qw = q.columns(0, k) * &w;
    q.columns_mut(0, k).copy_from(&qw);
    Some((q, t))
}

/// Swaps the adjacent diagonal blocks of `t` at `i` (sizes `p`, then `r`, each
/// 1 or 2) by an orthogonal similarity, applied to `t` and accumulated in `q`:
/// with `X` solving `T₁₁X − XT₂₂ = T₁₂`, the columns of `[−X; I]` span the
/// invariant subspace of `T₂₂`'s eigenvalues, and the `Q` of the QR of
/// `[[−X, I], [I, 0]]` brings it first. Returns `false` (with `t` and `q` in
/// an unspecified state) when the Sylvester equation is singular or the swap
/// leaves more than rounding below the diagonal.
pub(crate) fn swap_blocks(t: &mut DMatrix<f64>, q: &mut DMatrix<f64>, i: usize, p: usize, r: usize) -> bool {
    let m = p + r;
    let (a11, a22) = (t.view((i, i), (p, p)), t.view((i + p, i + p), (r, r)));
    // (I_r ⊗ T₁₁ − T₂₂ᵀ ⊗ I_p) vec X = vec T₁₂, vec column-major: X[row, col] at col·p + row.
    let kron = DMatrix::from_fn(p * r, p * r, |row, col| {
        let (ra, ca, rb, cb) = (row % p, row / p, col % p, col / p);
        (if ca == cb { a11[(ra, rb)] } else { 0.0 }) - if ra == rb { a22[(cb, ca)] } else { 0.0 }
    });
    let rhs = DMatrix::from_column_slice(p * r, 1, t.view((i, i + p), (p, r)).into_owned().as_slice());
    let Some(x) = kron.lu().solve(&rhs) else { return false };
    if !x.iter().all(|v| v.is_finite()) {
        return false;
    }
    let basis = DMatrix::from_fn(m, m, |row, col| match (row < p, col < r) {
        (true, true) => -x[col * p + row],
        (false, true) => f64::from(u8::from(row - p == col)),
        (true, false) => f64::from(u8::from(row == col - r)),
        (false, false) => 0.0,
    });
    let g = basis.qr().q();
    let scale = t.view((i, i), (m, m)).amax();
    let rows = g.transpose() * t.rows(i, m);
    t.rows_mut(i, m).copy_from(&rows);
    let cols = t.columns(i, m) * &g;
    t.columns_mut(i, m).copy_from(&cols);
    let qg = q.columns(i, m) * &g;
    q.columns_mut(i, m).copy_from(&qg);
    let mut below = t.view_mut((i + r, i), (p, r));
    if below.amax() > 1e-10 * scale.max(f64::MIN_POSITIVE) {
        return false;
    }
    below.fill(0.0);
    true
}

/// The eigenvalues of the diagonal block of `t` at `i` (size 1 or 2).
fn block_eigenvalues(t: &DMatrix<f64>, i: usize, size: usize) -> Vec<Complex<f64>> {
    if size == 1 {
        return vec![Complex::new(t[(i, i)], 0.0)];
    }
    let (a11, a12, a21, a22) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
    let half = 0.5 * (a11 - a22);
    let im = (-(half * half + a12 * a21)).sqrt();
    vec![Complex::new(0.5 * (a11 + a22), im), Complex::new(0.5 * (a11 + a22), -im)]
}

/// Makes the `k` near-zero modes exact integrators with the least change to
/// `A`: `k` stages of the staircase (Kublanovskaya) deflation. Each stage takes
/// the smallest right singular vector `v` of the trailing block `M`, moves it
/// first by an orthogonal change of basis, and sets the column `M v` (of norm
/// `σ_min`) to zero. The result `T' = Wᵀ A' W` has a strictly upper triangular
/// (nilpotent) leading `k × k` block and zeros below it; the change made to
/// `A` is `Σ σ_min`, which for a Jordan chain (a double integrator, whose
/// computed eigenvalues are `±√ε`) is at rounding level, where zeroing the
/// Schur diagonal would change `A` by `√ε`. The trailing block must keep the
/// retained eigenvalues (to `1e-6·max(1, |λ|)` plus the change made); if not
/// (an extremely non-normal A), `None`, and the Schur form is used instead.
fn staircase(a: &DMatrix<f64>, k: usize, retained: &[Complex<f64>]) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let mut w = DMatrix::<f64>::identity(n, n);
    let mut t = a.clone();
    let mut change = 0.0;
    for s in 0..k {
        let size = n - s;
        let block = t.view((s, s), (size, size)).into_owned();
        // A bounded number of sweeps (0 would mean no bound: a block with entries near
        // f64::MAX never converged and the build hung; found by convo-fuzz).
        let vt = SVD::try_new(block, false, true, f64::EPSILON, 1000 * size.max(1))?.v_t?;
        // Columns: the smallest right singular vector first, then the others.
        let g = DMatrix::from_fn(size, size, |r, c| vt[(if c == 0 { size - 1 } else { c - 1 }, r)]);
        let right = t.columns(s, size) * &g;
        t.columns_mut(s, size).copy_from(&right);
        let left = g.transpose() * t.rows(s, size);
        t.rows_mut(s, size).copy_from(&left);
        let wg = w.columns(s, size) * &g;
        w.columns_mut(s, size).copy_from(&wg);
        change += t.view((s, s), (size, 1)).norm();
        t.view_mut((s, s), (size, 1)).fill(0.0);
    }
    let rest = t.view((k, k), (n - k, n - k)).into_owned();
    let found: Vec<Complex<f64>> = if n > k {
        Schur::try_new(rest, f64::EPSILON, 10_000 * n)?.complex_eigenvalues().iter().copied().collect()
    } else {
        vec![]
    };
    let mut unmatched = found;
    for lambda in retained {
        let (idx, dist) = unmatched
            .iter()
            .enumerate()
            .map(|(j, mu)| (j, (mu - lambda).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        if dist > 1e-6 * lambda.norm().max(1.0) + 10.0 * change {
            return None;
        }
        unmatched.swap_remove(idx);
    }
    Some((w, t))
}

/// The eigenvalues of `a` (pairs once, `ω > 0`) judged for a build with a
/// modal tail ([`crate::modal`]) over the horizon `T`: every stable mode
/// however slow, and every mode near zero (`|λ|·T ≤ SNAP_LIMIT`, integrators
/// included, a hair either side), is held exactly and nothing is snapped; a
/// divergent mode (`σ·T > SNAP_LIMIT`) and an undamped oscillation (`ω ≠ 0`
/// whose envelope does not decay materially within the horizon,
/// `σ·T > −SNAP_LIMIT`) are refused with the same errors as a FIR build.
pub(crate) fn judge_for_tail(
    a: &DMatrix<f64>,
    horizon: f64,
    origin: &str,
) -> Result<Vec<Complex<f64>>, ModelError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(vec![]);
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, 10_000 * n)
        .ok_or_else(|| ModelError::SchurFailed { origin: origin.to_string() })?;
    let mut eigenvalues: Vec<Complex<f64>> =
        schur.complex_eigenvalues().iter().copied().filter(|l| l.im >= 0.0).collect();
    eigenvalues.sort_by(|x, y| y.re.total_cmp(&x.re));
    for &lambda in &eigenvalues {
        let (sigma, omega, mag) = (lambda.re, lambda.im, lambda.norm());
        if mag * horizon <= SNAP_LIMIT {
            continue;
        }
        if sigma * horizon > SNAP_LIMIT {
            return Err(divergent(lambda, horizon, origin));
        }
        if omega != 0.0 && sigma * horizon > -SNAP_LIMIT {
            return Err(ModelError::Undamped {
                origin: origin.to_string(),
                eigenvalue: format_eigenvalue(lambda),
                period_s: std::f64::consts::TAU / omega.abs(),
                zeta: -sigma / mag,
                horizon_s: horizon,
                envelope: (sigma * horizon).exp(),
                advice:
                    "Add the missing damping (check the A matrix; an undamped oscillation usually means a \
                         missing damping derivative or an open augmentation loop)"
                        .to_string(),
            });
        }
    }
    Ok(eigenvalues)
}

/// The error for a mode that grows materially within the horizon (`σ·T > SNAP_LIMIT`).
fn divergent(lambda: Complex<f64>, horizon: f64, origin: &str) -> ModelError {
    let (sigma, mag) = (lambda.re, lambda.norm());
    ModelError::Divergent {
        origin: origin.to_string(),
        eigenvalue: format_eigenvalue(lambda),
        doubling_time_s: std::f64::consts::LN_2 / sigma,
        growth: (sigma * horizon).exp(),
        horizon_s: horizon,
        snap_limit: SNAP_LIMIT,
        snap_horizon_s: SNAP_LIMIT / mag,
    }
}

/// Classifies one eigenvalue; `Ok(true)` when it is to be snapped to zero.
fn judge(lambda: Complex<f64>, horizon: f64, origin: &str, modes: &mut Modes) -> Result<bool, ModelError> {
    modes.eigenvalues.push(lambda);
    let (sigma, omega, mag) = (lambda.re, lambda.im, lambda.norm());
    if mag * horizon <= SNAP_LIMIT {
        modes.snapped.push(Snap { eigenvalue: lambda, effect: (mag * horizon).exp_m1() });
        return Ok(true);
    }
    if sigma * horizon > SNAP_LIMIT {
        return Err(divergent(lambda, horizon, origin));
    }
    if omega != 0.0 {
        let envelope = (sigma * horizon).exp();
        if envelope > ENVELOPE_LIMIT {
            let advice = if sigma < 0.0 {
                format!(
                    "Add the missing damping (check the A matrix), or, if the damping is genuine, raise \
                     --max-length to at least {:.0} s",
                    (1.0 / ENVELOPE_LIMIT).ln() / -sigma
                )
            } else {
                "Add the missing damping (check the A matrix; an undamped oscillation usually means a \
                 missing damping derivative or an open augmentation loop)"
                    .to_string()
            };
            return Err(ModelError::Undamped {
                origin: origin.to_string(),
                eigenvalue: format_eigenvalue(lambda),
                period_s: std::f64::consts::TAU / omega.abs(),
                zeta: -sigma / mag,
                horizon_s: horizon,
                envelope,
                advice,
            });
        }
    }
    let decay = -sigma;
    modes.slowest_decay = Some(modes.slowest_decay.map_or(decay, |d: f64| d.min(decay)));
    Ok(false)
}

/// A 2×2 diagonal block at `i` with real eigenvalues is made upper triangular
/// by a plane rotation (applied to `T` and `Q`); returns whether it was.
pub(crate) fn split_real_block(t: &mut DMatrix<f64>, q: &mut DMatrix<f64>, i: usize) -> bool {
    let (a11, a12, a21, a22) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
    let half = 0.5 * (a11 - a22);
    let disc = half * half + a12 * a21;
    if disc < 0.0 {
        return false;
    }
    // The eigenvalue farther from a22 keeps the eigenvector (λ − a22, a21) well scaled.
    let lambda = 0.5 * (a11 + a22) + half.signum() * disc.sqrt();
    let (v1, v2) = (lambda - a22, a21);
    let r = v1.hypot(v2);
    rotate(t, q, i, v1 / r, v2 / r);
    t[(i + 1, i)] = 0.0;
    true
}

/// Snaps the 2×2 block at `i` (both eigenvalues near zero) to the nilpotent
/// `[[0, g], [0, 0]]`: a rotation takes the block's null direction (its
/// smallest right singular vector) first, then everything but the coupling `g`
/// is set to zero. A double integrator (a Jordan block, which the Schur form
/// returns as a pair `±1e-8i`) keeps its chain; a genuinely slow pair becomes
/// a weak one.
fn snap_pair_block(t: &mut DMatrix<f64>, q: &mut DMatrix<f64>, i: usize) {
    let (a11, a12, a21, a22) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
    // MᵀM = [[p, r], [r, s]]; its major axis is at angle θ, the null direction at θ + π/2.
    let (p, r, s) = (a11 * a11 + a21 * a21, a11 * a12 + a21 * a22, a12 * a12 + a22 * a22);
    let theta = 0.5 * (2.0 * r).atan2(p - s);
    rotate(t, q, i, -theta.sin(), theta.cos());
    t[(i, i)] = 0.0;
    t[(i + 1, i)] = 0.0;
    t[(i + 1, i + 1)] = 0.0;
}

/// `T ← Gᵀ T G`, `Q ← Q G` for the plane rotation `G` in rows/columns
/// `i, i+1` whose first column is `(cs, sn)`.
fn rotate(t: &mut DMatrix<f64>, q: &mut DMatrix<f64>, i: usize, cs: f64, sn: f64) {
    let n = t.nrows();
    for col in 0..n {
        let (x, y) = (t[(i, col)], t[(i + 1, col)]);
        t[(i, col)] = cs * x + sn * y;
        t[(i + 1, col)] = -sn * x + cs * y;
    }
    for m in [&mut *t, &mut *q] {
        for row in 0..n {
            let (x, y) = (m[(row, i)], m[(row, i + 1)]);
            m[(row, i)] = cs * x + sn * y;
            m[(row, i + 1)] = -sn * x + cs * y;
        }
    }
}

/// `-0.5 rad/s`, `-0.017 ± 0.213i rad/s`.
pub fn format_eigenvalue(lambda: Complex<f64>) -> String {
    if lambda.im == 0.0 {
        format!("{} rad/s", number(lambda.re))
    } else {
        format!("{} ± {}i rad/s", number(lambda.re), number(lambda.im.abs()).trim_start_matches('+'))
    }
}

/// Four significant figures, in exponent form when very small or large.
pub(crate) fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{x:+.3e}")
    } else {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:+.decimals$}")
    }
}
