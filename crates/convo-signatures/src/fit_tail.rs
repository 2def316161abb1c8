//! # Fitted modal tails for signatures without a model
//!
//! A set built from a model holds its slow modes exactly ([`crate::tail`]).
//! A set that comes without one — step responses imported from another tool
//! ([`crate::import`]), drawn or edited shapes — holds FIR kernels only, so a
//! slow signature costs its whole length every cycle. This module fits the
//! part of each stored kernel `v[k]` after a head of `H` taps by a low-order
//! stable discrete modal model and writes it in the engine's tail form
//! (`convo_engine::tail`, the paper's Eq. 3 kernel split in two):
//!
//! ```text
//! v_ij[k] ≈ h_ij[k] + [k ≥ 1]·c_ij·a^(k−1)·b_j,   h_ij[k] = v_ij[k] − tail_ij[k] for k < H, 0 after
//! ```
//!
//! **Poles** by the Eigensystem Realization Algorithm, stable modes only
//! (its submodule `era`).
//!
//! **Residues** per pair, by least squares over the pair's own samples
//! `k ∈ [H, L)` (all of the first 256, 512 more spread evenly over the rest)
//! against the real modal basis `λ^(k−H)`, `ρ^(k−H)·cos((k−H)θ)`,
//! `ρ^(k−H)·sin((k−H)θ)`. Every input keeps its own copy of the slow state
//! (the engine's form): `a` is shared (block diagonal: `[λ]` or
//! `ρ·[[cos θ, sin θ], [−sin θ, cos θ]]`), each input's column `b_j` the
//! modes' start `a^{−(H−1)}·e` and each pair's row `c_ij` its residues.
//!
//! **Error**, measured against the given kernel over its whole sampled length
//! `L` — and, with [`Beyond::Data`], on over the horizon where the FIR kernel
//! is zero: `e[k] = v_fit[k] − v[k]`, summed `r + 1` times into the step
//! response (`r` the output's integration order), `E = max_k |Σ^{r+1} e|`
//! (max abs, the output's unit per the input's), relative to the pair's
//! step-response range `R = max(0, S) − min(0, S)` over its data (`S` the
//! step response, the paper's `H((k+1)·dt)`). The
//! tolerance is `E ≤ tol·R` per pair; `Σ_k |e[k]|` (the largest output error
//! for any input of unit magnitude, at order 0) is reported beside it.
//!
//! **Beyond the sampled data** the two forms differ and the user chooses
//! ([`Beyond`]): the FIR kernel ended at its last tap (the step response
//! holds its last value, or goes on as its integrators dictate); a fitted
//! tail never ends: it is the fitted model's extrapolation (its modes decay
//! on; a pole at one keeps its constant). [`Beyond::Model`] accepts that —
//! the choice for data cut short of settling; [`Beyond::Data`] measures the
//! error on over the horizon against the ended kernel, so a fit is accepted
//! only if the two agree to the tolerance there too.
//!
//! **Cost and choice.** A cycle costs `Σ L` multiply-adds for FIR kernels and,
//! with the tail, `Σ H` for the fitted pairs' heads plus the tail's
//! `m·(n² + n) + rows·n` ([`crate::tail::macs_per_cycle`]). Heads `H = 1, 2,
//! 4, …` (below half the longest kernel), the strides and the orders `n ≤
//! max_order` are tried; a pair that fails the tolerance (or costs less as
//! FIR) stays FIR in that candidate, and the candidate that costs least wins.
//! The chosen tail is assembled and measured again by its own recursion
//! ([`crate::tail::stored_kernel`]); the numbers reported are those.
//!
//! **A set with a tail of its own** (a model's build, one pair then edited
//! into FIR taps): its rows are kept and not refitted; the fitted block joins
//! it block-diagonally ([`crate::tail::block_diagonal`]: each row keeps its
//! own block's kernel exactly), and the cost counts the joined tail.

mod era;

use crate::tail::{macs_per_cycle, stored_kernel};
use crate::{Signature, SignatureSet};
use convo_engine::{ModalTail, TailRow};
use era::{basis, era, strides, Mode, Sampled};
use nalgebra::{DMatrix, DVector};

/// The highest order (states) a fit may be asked for.
pub const MAX_ORDER: usize = 40;

/// The default highest order tried.
pub const DEFAULT_MAX_ORDER: usize = 12;

/// Least-squares rows: the first `DENSE` samples of the window, `SPREAD` more spread over the rest.
const DENSE: usize = 256;
const SPREAD: usize = 512;

/// The longest evaluation of a pair, cycles (the horizon of [`Beyond::Data`]).
pub const MAX_EVAL: usize = 1 << 22;

/// What a fitted pair means beyond its sampled data (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Beyond {
    /// The fitted model's extrapolation: the tail goes on as its modes do.
    Model,
    /// The FIR kernel's end: the fit must match a kernel that is zero after
    /// its last tap, over the horizon, to the tolerance.
    Data,
}

/// What to fit and to what accuracy.
#[derive(Clone, Debug)]
pub struct FitOptions {
    /// Largest step-response error of a fitted pair, relative to its range.
    pub tol: f64,
    /// Highest order (states of the tail) tried.
    pub max_order: usize,
    /// What the tail means beyond the data.
    pub beyond: Beyond,
    /// With [`Beyond::Data`], how far past the data the fit is checked, s.
    pub horizon_s: f64,
    /// Pairs to fit (`INPUT->OUTPUT`); empty: every pair, the ones that
    /// cannot be fitted staying FIR. A named pair that cannot is an error.
    pub pairs: Vec<String>,
}

/// One pair's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct PairFit {
    /// `INPUT->OUTPUT`.
    pub pair: String,
    /// Index of the output.
    pub output: usize,
    /// Its FIR taps before.
    pub taps_before: usize,
    /// Its head with the tail, or `None`: it stays FIR (see `note`).
    pub head: Option<usize>,
    /// Largest step-response error over the evaluation (the fitted one, or
    /// the best found for a pair that stays FIR), output unit per input unit.
    pub max_abs: f64,
    /// The pair's step-response range over its data.
    pub range: f64,
    /// `Σ_k |e[k]|` of the stored kernel's error.
    pub l1: f64,
    /// Why it stays FIR, or what it got.
    pub note: String,
}

impl PairFit {
    /// [`PairFit::max_abs`] as a fraction of the range.
    pub fn relative(&self) -> f64 {
        if self.range > 0.0 {
            self.max_abs / self.range
        } else {
            0.0
        }
    }
}

/// An output's largest error over its fitted pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFit {
    /// The output's name.
    pub output: String,
    /// Largest step-response error of its fitted pairs.
    pub max_abs: f64,
    /// The output's range: the largest step-response range of its pairs.
    pub range: f64,
}

/// A fitted set and its report.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The set: fitted pairs as heads with rows of the new tail.
    pub set: SignatureSet,
    /// Every pair's outcome, in the set's order.
    pub pairs: Vec<PairFit>,
    /// Per output with a fitted pair.
    pub outputs: Vec<OutputFit>,
    /// The tail's states.
    pub n_states: usize,
    /// Multiply-adds per cycle before and after.
    pub cost_before: usize,
    pub cost_after: usize,
    /// One line: what was fitted, its cost and error.
    pub summary: String,
    /// Pairs that stay FIR because no fit met the tolerance (also in the provenance).
    pub warnings: Vec<String>,
}

/// Why a set cannot be fitted.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum FitError {
    #[error("--tol {0}: the tolerance must be a positive finite fraction of each pair's step-response range (1e-3: a tenth of a percent)")]
    Tolerance(f64),
    #[error("--max-order {0}: the tail's order must be 1 to {MAX_ORDER} states")]
    Order(usize),
    #[error("--horizon {0}: with --beyond data the horizon must be a positive finite number of seconds, at most {MAX_EVAL} cycles")]
    Horizon(f64),
    #[error(
        "--pairs {0}: the pair already has a modal tail row (from a model: exact); leave it out of --pairs"
    )]
    HasRow(String),
    #[error(
        "--pairs {0}: no such pair in the set (pairs are named INPUT->OUTPUT; `convo inspect` lists them)"
    )]
    UnknownPair(String),
    #[error("pair {pair}: tap {index} is {value}, not a finite number; repair the set's kernels")]
    NonFinite { pair: String, index: usize, value: f64 },
    #[error("pair {pair}: {taps} tap(s) and no step response to speak of: there is no tail to fit; leave it out of --pairs")]
    NothingToFit { pair: String, taps: usize },
    #[error("pair {pair}: no fitted tail meets --tol {tol:e}: the best found is {best:.3e} of its step-response range {range:.3e} (max abs {abs:.3e}){why}; raise --tol or --max-order, or leave it out of --pairs to keep it FIR")]
    Unmet { pair: String, tol: f64, best: f64, range: f64, abs: f64, why: String },
}

/// A pair to fit, with its reference.
struct Candidate {
    sig: usize,
    input: usize,
    output: usize,
    order: usize,
    /// Its stored kernel (the taps).
    v: Vec<f64>,
    range: f64,
    /// Cycles over which it is measured.
    eval: usize,
}

/// One candidate tail: its head, modes and, per candidate pair, its
/// residues if it meets the tolerance.
#[derive(Clone)]
struct Trial {
    head: usize,
    modes: Vec<Mode>,
    coefs: Vec<Option<Vec<f64>>>,
    cost: usize,
}

/// Fits a tail to the FIR pairs of `set` (module doc).
pub fn fit_tail(set: &SignatureSet, opts: &FitOptions) -> Result<Fitted, FitError> {
    if !(opts.tol.is_finite() && opts.tol > 0.0) {
        return Err(FitError::Tolerance(opts.tol));
    }
    if opts.max_order == 0 || opts.max_order > MAX_ORDER {
        return Err(FitError::Order(opts.max_order));
    }
    let horizon = if opts.beyond == Beyond::Data {
        let c = opts.horizon_s / set.dt;
        if !(opts.horizon_s.is_finite() && opts.horizon_s > 0.0 && c <= MAX_EVAL as f64) {
            return Err(FitError::Horizon(opts.horizon_s));
        }
        c.round() as usize
    } else {
        0
    };
    for s in &set.signatures {
        if let Some((index, &value)) = s.taps.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FitError::NonFinite { pair: set.pair_name(s), index, value });
        }
    }
    let named = opts.pairs.iter().map(|p| {
        let (i, o) = p.split_once("->").ok_or_else(|| FitError::UnknownPair(p.clone()))?;
        set.signatures
            .iter()
            .position(|s| set.inputs[s.input].name == i.trim() && set.outputs[s.output].name == o.trim())
            .ok_or_else(|| FitError::UnknownPair(p.clone()))
    });
    let named: Vec<usize> = named.collect::<Result<_, _>>()?;
    let selected = |k: usize| named.is_empty() || named.contains(&k);

    // The pairs' step-response ranges, and the candidates.
    let ranges: Vec<f64> = set
        .signatures
        .iter()
        .map(|s| {
            let v = stored_kernel(set, s, crate::tail::span(set, s));
            range(&v, set.output_order[s.output] as usize)
        })
        .collect();
    let mut pairs: Vec<PairFit> = set
        .signatures
        .iter()
        .zip(&ranges)
        .map(|(s, &range)| PairFit {
            pair: set.pair_name(s),
            output: s.output,
            taps_before: s.taps.len(),
            head: None,
            max_abs: 0.0,
            range,
            l1: 0.0,
            note: "not asked for (--pairs)".into(),
        })
        .collect();
    let mut cands = Vec::new();
    for (k, s) in set.signatures.iter().enumerate() {
        if !selected(k) {
            continue;
        }
        if crate::tail::row(set, s.input, s.output).is_some() {
            if !named.is_empty() {
                return Err(FitError::HasRow(pairs[k].pair.clone()));
            }
            pairs[k].note = format!("{}: keeps its modal tail row (exact, from a model)", pairs[k].pair);
            continue;
        }
        if s.taps.len() < 4 || ranges[k] == 0.0 {
            if !named.is_empty() {
                return Err(FitError::NothingToFit { pair: pairs[k].pair.clone(), taps: s.taps.len() });
            }
            pairs[k].note = format!("{}: stays FIR: {} tap(s), nothing to fit", pairs[k].pair, s.taps.len());
            continue;
        }
        cands.push(Candidate {
            sig: k,
            input: s.input,
            output: s.output,
            order: set.output_order[s.output] as usize,
            v: s.taps.clone(),
            range: ranges[k],
            eval: s.taps.len().max(horizon),
        });
    }
    let fir: usize = set.signatures.iter().map(|s| s.taps.len()).sum();
    // A set's own tail (a model's, exact) is kept: the fitted one joins it block-diagonally.
    let base = Base::of(set.tail.as_ref());
    let before = fir + set.tail.as_ref().map_or(0, macs_per_cycle);
    let longest = cands.iter().map(|c| c.v.len()).max().unwrap_or(0);

    // The search (module doc, *Cost and choice*).
    let mut best: Option<Trial> = None;
    let mut best_err: Vec<(f64, f64)> = vec![(f64::INFINITY, 0.0); cands.len()];
    let sampled: Vec<Sampled> =
        cands.iter().map(|c| Sampled { input: c.input, output: c.output, v: &c.v }).collect();
    let mut head = 1;
    while !cands.is_empty() && 2 * head < longest {
        if let Some(b) = &best {
            if b.coefs.iter().all(Option::is_some) && head * cands.len() >= b.cost {
                break;
            }
        }
        for stride in strides(longest - head) {
            for modes in era(&sampled, head, stride, opts.max_order, longest) {
                let mut coefs = Vec::with_capacity(cands.len());
                for (ci, c) in cands.iter().enumerate() {
                    let fit = residues(c, head, &modes).map(|r| (measure(c, head, &modes, &r), r));
                    coefs.push(fit.and_then(|((abs, _), r)| {
                        let rel = abs / c.range;
                        if rel < best_err[ci].0 {
                            best_err[ci] = (rel, abs);
                        }
                        (rel <= opts.tol && head < c.v.len()).then_some(r)
                    }));
                }
                let trial = cost_of(&cands, Trial { head, modes, coefs, cost: 0 }, fir, &base);
                if best.as_ref().is_none_or(|b| trial.cost < b.cost) {
                    best = Some(trial);
                }
                if best.as_ref().is_some_and(|b| b.coefs.iter().all(Option::is_some)) {
                    break;
                }
            }
        }
        head *= 2;
    }

    let chosen = best.filter(|b| b.cost < before && b.coefs.iter().any(Option::is_some));
    let mut out = SignatureSet { tail: None, ..set.clone() };
    let mut warnings = Vec::new();
    if let Some(trial) = &chosen {
        assemble(&mut out, &cands, trial);
    }
    // Measured on the assembled set; a pair over the tolerance by rounding goes back to FIR.
    for (ci, c) in cands.iter().enumerate() {
        let p = &mut pairs[c.sig];
        let Some(trial) = chosen.as_ref().filter(|t| t.coefs[ci].is_some()) else {
            let (rel, abs) = best_err[ci];
            p.max_abs = abs;
            p.note = if rel.is_finite() && rel > opts.tol {
                let w = format!(
                    "{}: stays FIR: no fitted tail meets --tol {:e} (the best found is {rel:.3e} of its step-response \
                     range, max abs {abs:.3e})",
                    p.pair, opts.tol
                );
                warnings.push(w.clone());
                w
            } else if !rel.is_finite() {
                let w = format!("{}: stays FIR: no stable mode was found in its data", p.pair);
                warnings.push(w.clone());
                w
            } else {
                format!("{}: stays FIR: a tail would cost more than its {} taps", p.pair, c.v.len())
            };
            continue;
        };
        let (abs, l1) = error_of(&out, c);
        if abs > opts.tol * c.range {
            out.signatures[c.sig].taps = c.v.clone();
            if let Some(t) = out.tail.as_mut() {
                t.rows.retain(|r| !(r.input == c.input && r.output == c.output));
                if !t.rows.iter().any(|r| r.input == c.input) {
                    let m = out.inputs.len();
                    (0..t.n_states).for_each(|q| t.b[q * m + c.input] = 0.0);
                }
            }
            p.max_abs = abs;
            p.note =
                format!("{}: stays FIR: the assembled tail misses --tol ({:.3e})", p.pair, abs / c.range);
            warnings.push(p.note.clone());
            continue;
        }
        p.head = Some(trial.head);
        p.max_abs = abs;
        p.l1 = l1;
        p.note = format!(
            "{}: head {} tap(s) + tail (was {} taps): max abs step-response error {abs:.3e} ({:.3e} of its range \
             {:.3e}), Σ|e| {l1:.3e}",
            p.pair,
            trial.head,
            c.v.len(),
            abs / c.range,
            c.range
        );
    }
    // A pair named in --pairs that is not fitted: the error, with the best found.
    for (ci, c) in cands.iter().enumerate().filter(|_| !named.is_empty()) {
        if pairs[c.sig].head.is_none() {
            let (best, abs) = best_err[ci];
            let why = if best <= opts.tol {
                ": the fits that meet it cost more than the FIR kernel"
            } else if !best.is_finite() {
                ": no stable mode was found in its data"
            } else {
                ""
            };
            return Err(FitError::Unmet {
                pair: pairs[c.sig].pair.clone(),
                tol: opts.tol,
                best,
                range: c.range,
                abs,
                why: why.into(),
            });
        }
    }
    if out.tail.as_ref().is_some_and(|t| t.rows.is_empty()) {
        out.tail = None;
        out.signatures = set.signatures.clone();
    }
    out.tail = merge(set.tail.as_ref(), out.tail.take(), set.inputs.len());
    let n_states = out.tail.as_ref().map_or(0, |t| t.n_states);
    let cost_after = out.signatures.iter().map(|s| s.taps.len()).sum::<usize>()
        + out.tail.as_ref().map_or(0, macs_per_cycle);
    let outputs = output_errors(set, &pairs, &ranges);
    let fitted: Vec<&PairFit> = pairs.iter().filter(|p| p.head.is_some()).collect();
    let worst = fitted.iter().max_by(|a, b| a.relative().total_cmp(&b.relative()));
    let beyond = match opts.beyond {
        Beyond::Model => {
            "beyond the data each fitted pair follows the fitted model (--beyond model)".to_string()
        }
        Beyond::Data => format!(
            "checked over {} s against the FIR kernels ending at their last taps (--beyond data)",
            opts.horizon_s
        ),
    };
    let fitted_states = chosen.as_ref().map_or(0, |c| c.modes.iter().map(Mode::states).sum::<usize>());
    let own = if base.n > 0 { format!(" beside the set's own {} (exact)", base.n) } else { String::new() };
    let summary = match (&out.tail, worst) {
        (Some(_), Some(w)) => format!(
            "fitted tail: {fitted_states} state(s){own} read by {} of {} pair(s), heads of {} tap(s); {cost_after} \
             multiply-adds per cycle (before: {before}); largest error {:.3e} of its step-response range ({}); {beyond}",
            fitted.len(),
            pairs.len(),
            chosen.as_ref().map_or(0, |c| c.head),
            w.relative(),
            w.pair
        ),
        _ => format!("no pair fitted at --tol {:e}: the set is unchanged ({before} multiply-adds per cycle)", opts.tol),
    };
    let mut steps = vec![format!(
        "tail fit (ERA of the kernels after the head, stable modes only, residues by least squares) at --tol {:e} \
         of each pair's step-response range, --max-order {}: {summary}",
        opts.tol, opts.max_order
    )];
    if let Some(trial) = &chosen {
        let modes: Vec<String> = trial.modes.iter().map(Mode::describe).collect();
        steps.push(format!(
            "tail fit modes (eigenvalues of a, per cycle of {} s): {}",
            set.dt,
            modes.join(", ")
        ));
    }
    steps.extend(cands.iter().map(|c| format!("tail fit {}", pairs[c.sig].note)));
    steps.extend(outputs.iter().map(|o| {
        format!(
            "tail fit output {}: max abs step-response error {:.3e}, {:.3e} of the output's range {:.3e}",
            o.output,
            o.max_abs,
            if o.range > 0.0 { o.max_abs / o.range } else { 0.0 },
            o.range
        )
    }));
    out.provenance.steps.extend(steps);
    out.provenance.warnings.extend(warnings.iter().cloned());
    Ok(Fitted { set: out, pairs, outputs, n_states, cost_before: before, cost_after, summary, warnings })
}

/// The step response's range `max(0, H) − min(0, H)` of a stored kernel of order `r`.
fn range(v: &[f64], r: usize) -> f64 {
    let mut acc = [0.0f64; 4];
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for &x in v {
        let h = integrate(&mut acc, r, x);
        lo = lo.min(h);
        hi = hi.max(h);
    }
    hi - lo
}

/// Adds `x` to the `r + 1` running sums `acc` and returns the last.
fn integrate(acc: &mut [f64; 4], r: usize, x: f64) -> f64 {
    let mut s = x;
    for a in acc.iter_mut().take(r + 1) {
        *a += s;
        s = *a;
    }
    s
}

/// The pair's residues on the basis, by least squares over its window (module doc).
fn residues(c: &Candidate, head: usize, modes: &[Mode]) -> Option<Vec<f64>> {
    let n: usize = modes.iter().map(Mode::states).sum();
    let len = c.v.len().checked_sub(head).filter(|&l| l > 0)?;
    if n == 0 {
        return None;
    }
    let mut ks: Vec<usize> = (0..len.min(DENSE)).collect();
    if len > DENSE {
        let rest = len - DENSE;
        let take = rest.min(SPREAD);
        ks.extend((0..take).map(|i| DENSE + (i * rest) / take));
        ks.dedup();
    }
    let mut rows = vec![0.0; ks.len() * n];
    for (row, &q) in rows.chunks_exact_mut(n).zip(&ks) {
        basis(modes, q, row);
    }
    let x = DMatrix::from_row_slice(ks.len(), n, &rows);
    let mut y = DVector::from_iterator(ks.len(), ks.iter().map(|&q| c.v[head + q]));
    // Householder QR; a rank-deficient basis (modes found twice) by the SVD's minimum-norm solution.
    let r = if ks.len() >= n {
        let qr = x.clone().qr();
        let rr = qr.r();
        let diag = rr.diagonal().map(f64::abs);
        if diag.min() > diag.max() * 1e-10 {
            qr.q_tr_mul(&mut y);
            rr.solve_upper_triangular(&y.rows(0, n).into_owned())
        } else {
            None
        }
    } else {
        None
    };
    let r = match r {
        Some(r) => r,
        None => {
            let svd = nalgebra::SVD::try_new(x, true, true, f64::EPSILON, 10_000)?;
            let eps = svd.singular_values.max() * 1e-13;
            svd.solve(&y, eps).ok()?
        }
    };
    r.iter().all(|v| v.is_finite()).then(|| r.as_slice().to_vec())
}

/// `(max |Σ^{r+1} e|, Σ|e|)` of the trial's fit of the pair over its
/// evaluation, the head exact (module doc, *Error*).
fn measure(c: &Candidate, head: usize, modes: &[Mode], coefs: &[f64]) -> (f64, f64) {
    // The basis carried by its own recursion from q = 0.
    let mut state: Vec<(f64, f64)> = modes.iter().map(|_| (1.0, 0.0)).collect();
    let mut acc = [0.0f64; 4];
    let (mut worst, mut l1) = (0.0f64, 0.0f64);
    let len = c.v.len();
    for k in head..c.eval {
        // Past the data, once the modes have died the error no longer changes at order 0, and
        // only integrates at higher orders (no O(n) work per cycle over a long horizon).
        if k >= len && (k - len).is_multiple_of(64) {
            let mut at = 0;
            let mut left = 0.0;
            for (m, st) in modes.iter().zip(&state) {
                let size = st.0.abs() + st.1.abs();
                left += coefs[at..at + m.states()].iter().map(|c| c.abs() * size).sum::<f64>();
                at += m.states();
            }
            if left <= 1e-20 * c.range {
                if c.order > 0 {
                    for _ in k..c.eval {
                        worst = worst.max(integrate(&mut acc, c.order, 0.0).abs());
                    }
                }
                break;
            }
        }
        let mut t = 0.0;
        let mut at = 0;
        for (m, st) in modes.iter().zip(state.iter_mut()) {
            match *m {
                Mode::Real(l) => {
                    t += coefs[at] * st.0;
                    st.0 *= l;
                    at += 1;
                }
                Mode::Pair(r, th) => {
                    t += coefs[at] * st.0 + coefs[at + 1] * st.1;
                    let (s, co) = th.sin_cos();
                    *st = (r * (st.0 * co - st.1 * s), r * (st.1 * co + st.0 * s));
                    at += 2;
                }
            }
        }
        let e = t - c.v.get(k).copied().unwrap_or(0.0);
        l1 += e.abs();
        worst = worst.max(integrate(&mut acc, c.order, e).abs());
    }
    (worst, l1)
}

/// The set's own tail, as the cost counts it: states, inputs with a row, rows.
struct Base {
    n: usize,
    inputs: Vec<usize>,
    rows: usize,
}

impl Base {
    fn of(tail: Option<&ModalTail>) -> Base {
        let inputs = tail.map_or(Vec::new(), |t| t.rows.iter().map(|r| r.input).collect());
        Base { n: tail.map_or(0, |t| t.n_states), inputs, rows: tail.map_or(0, |t| t.rows.len()) }
    }
}

/// The trial's multiply-adds per cycle: the fitted pairs' heads, the other
/// pairs' taps and the whole tail's dense count, the set's own states
/// included (module doc).
fn cost_of(cands: &[Candidate], mut t: Trial, fir: usize, base: &Base) -> Trial {
    let n = base.n + t.modes.iter().map(Mode::states).sum::<usize>();
    let mut inputs = base.inputs.clone();
    let (mut dropped, mut added, mut rows) = (0, 0, base.rows);
    for (c, r) in cands.iter().zip(t.coefs.iter_mut()) {
        // A pair cheaper as FIR stays FIR.
        if r.is_some() && t.head + n >= c.v.len() {
            *r = None;
        }
        if r.is_some() {
            dropped += c.v.len();
            added += t.head;
            rows += 1;
            inputs.push(c.input);
        }
    }
    inputs.sort_unstable();
    inputs.dedup();
    t.cost = fir - dropped + added + if rows > 0 { inputs.len() * (n * n + n) + rows * n } else { 0 };
    t
}

/// The set's own tail and the fitted one, block-diagonally (each row keeps its block's kernel exactly).
fn merge(own: Option<&ModalTail>, fitted: Option<ModalTail>, m: usize) -> Option<ModalTail> {
    let (Some(own), Some(fitted)) = (own, fitted.as_ref()) else { return fitted.or_else(|| own.cloned()) };
    crate::tail::block_diagonal(&[block(own, m), block(fitted, m)], m)
}

/// A tail of the set's `m` inputs as a block of [`crate::tail::block_diagonal`], every row kept.
fn block(tail: &ModalTail, m: usize) -> crate::tail::Block<'_> {
    crate::tail::Block {
        tail,
        n_inputs: m,
        source_input: (0..m).map(Some).collect(),
        rows: tail.rows.clone(),
    }
}

/// Writes the trial into `set`: the tail, and each fitted pair's head `v − tail` (module doc).
fn assemble(set: &mut SignatureSet, cands: &[Candidate], t: &Trial) {
    let n: usize = t.modes.iter().map(Mode::states).sum();
    let m = set.inputs.len();
    let mut a = vec![0.0; n * n];
    let mut start = vec![0.0; n];
    let back = t.head as i32 - 1;
    let mut at = 0;
    for md in &t.modes {
        match *md {
            Mode::Real(l) => {
                a[at * n + at] = l;
                start[at] = l.powi(-back);
                at += 1;
            }
            Mode::Pair(r, th) => {
                let (s, c) = th.sin_cos();
                a[at * n + at] = r * c;
                a[at * n + at + 1] = r * s;
                a[(at + 1) * n + at] = -r * s;
                a[(at + 1) * n + at + 1] = r * c;
                let g = r.powi(-back);
                let (s, c) = (back as f64 * th).sin_cos();
                start[at] = g * c;
                start[at + 1] = g * s;
                at += 2;
            }
        }
    }
    let mut b = vec![0.0; n * m];
    let mut rows = Vec::new();
    for (c, coefs) in cands.iter().zip(&t.coefs) {
        let Some(coefs) = coefs else { continue };
        for (q, s) in start.iter().enumerate() {
            b[q * m + c.input] = *s;
        }
        let mut row = vec![0.0; n];
        let mut at = 0;
        for md in &t.modes {
            match md {
                Mode::Real(_) => {
                    row[at] = coefs[at];
                    at += 1;
                }
                Mode::Pair(..) => {
                    row[at] = coefs[at];
                    row[at + 1] = -coefs[at + 1];
                    at += 2;
                }
            }
        }
        rows.push(TailRow { input: c.input, output: c.output, c: row });
    }
    set.tail = Some(ModalTail { n_states: n, a, b, rows });
    for (c, coefs) in cands.iter().zip(&t.coefs) {
        if coefs.is_none() {
            continue;
        }
        let empty = Signature { input: c.input, output: c.output, taps: Vec::new() };
        let tail = stored_kernel(set, &empty, t.head);
        set.signatures[c.sig].taps = c.v[..t.head].iter().zip(&tail).map(|(v, t)| v - t).collect();
    }
}

/// The assembled pair's `(max |Σ^{r+1} e|, Σ|e|)` against its reference,
/// by the tail's own recursion ([`stored_kernel`]).
fn error_of(set: &SignatureSet, c: &Candidate) -> (f64, f64) {
    let fitted = stored_kernel(set, &set.signatures[c.sig], c.eval);
    let mut acc = [0.0f64; 4];
    let (mut worst, mut l1) = (0.0f64, 0.0f64);
    for (k, f) in fitted.iter().enumerate() {
        let e = f - c.v.get(k).copied().unwrap_or(0.0);
        l1 += e.abs();
        worst = worst.max(integrate(&mut acc, c.order, e).abs());
    }
    (worst, l1)
}

/// Per output with a fitted pair: the largest error and the output's range.
fn output_errors(set: &SignatureSet, pairs: &[PairFit], ranges: &[f64]) -> Vec<OutputFit> {
    let mut out = Vec::new();
    for (o, ch) in set.outputs.iter().enumerate() {
        let fitted: Vec<&PairFit> = pairs.iter().filter(|p| p.output == o && p.head.is_some()).collect();
        if fitted.is_empty() {
            continue;
        }
        let range = set
            .signatures
            .iter()
            .zip(ranges)
            .filter(|(s, _)| s.output == o)
            .fold(0.0f64, |m, (_, &r)| m.max(r));
        let max_abs = fitted.iter().fold(0.0f64, |m, p| m.max(p.max_abs));
        out.push(OutputFit { output: ch.name.clone(), max_abs, range });
    }
    out
}
