//! # A set's modal tail: evaluating, measuring and reshaping it
//!
//! A set built from a model holds, beside its FIR heads, the exact recursion
//! of its slow modes ([`convo_engine::tail`]). In stored form, pair
//! (output `i`, input `j`):
//!
//! ```text
//! v_ij[k] = h_ij[k] + [k ≥ 1] · c_ij · a^(k−1) · b_j
//! ```
//!
//! (`h_ij` the pair's taps, zero past their length). Everything in the
//! toolkit that reads a signature's values — the step response
//! ([`SignatureSet::step_response`], the paper's `H((k+1)·dt) = Σ v`, Eq. 3,
//! summed `r + 1` times), plots, metrics, authoring, `convo inspect` — takes
//! them from [`stored_kernel`], the one evaluation of `v[k]`.
//!
//! **Span.** A tail never ends; where a finite horizon is needed (a plot, a
//! peak, an edit that turns the tail into taps) the pair is read over its
//! [`span`]: the head, or for a pair with a tail the cycles until the
//! slowest decaying mode has decayed to [`SPAN_REMAINDER`] of its start,
//! `1.25·ln(SPAN_REMAINDER) / ln ρ + n + 1` with `ρ` the largest eigenvalue
//! modulus of `a` below one (the quarter and `n` for the polynomial factor
//! of repeated modes), at most [`MAX_SPAN`] cycles. A pole at one
//! ([`POLE_AT_ONE`]) never decays and takes no part: what it adds (a
//! constant, a ramp) looks the same over any span.
//!
//! **Reshaping.** The tail is kept exact under every change that is linear
//! in it: a unit conversion scales the rows `c` of an output, or the column
//! `b_j` of an input ([`scale_output`], [`scale_input`]); a library's
//! configuration dropping or supplying rows is the block-diagonal merge of
//! [`block_diagonal`] (each block keeps its own states, so no row sees
//! another block's modes).

use crate::{Signature, SignatureSet};
pub use convo_engine::{ModalTail, TailRow};

/// The decay that ends a tail's [`span`]: `10⁻¹²` of the slowest mode's start.
pub const SPAN_REMAINDER: f64 = 1e-12;

/// The longest [`span`] of a pair with a tail, cycles (2²⁰: 2.4 h at 120 Hz).
pub const MAX_SPAN: usize = 1 << 20;

/// An eigenvalue of at least this modulus is a pole at one (an integrator):
/// it never decays.
pub const POLE_AT_ONE: f64 = 1.0 - 1e-12;

/// The largest modulus a tail's eigenvalue may have whatever the horizon:
/// one (a pole at one, an integrator) to rounding.
pub const MAX_MODULUS: f64 = 1.0 + 1e-9;

/// The growth over the set's horizon a near-zero mode may have: the model
/// builder holds a mode with `σ·T ≤ 0.1` as a near-integrator (it grows by
/// at most `e^0.1` over the horizon `T`, `convo_models::modes`), so a tail
/// may hold it too.
pub const HORIZON_GROWTH: f64 = 0.1;

/// The tail row of pair (`input`, `output`), if the set has one.
pub fn row(set: &SignatureSet, input: usize, output: usize) -> Option<&TailRow> {
    set.tail.as_ref()?.rows.iter().find(|r| r.input == input && r.output == output)
}

/// The pair's stored-form kernel `v[k]`, `k = 0 … len − 1` (module doc):
/// its taps, zero past them, plus its tail row's `c·a^(k−1)·b_j` for `k ≥ 1`.
pub fn stored_kernel(set: &SignatureSet, s: &Signature, len: usize) -> Vec<f64> {
    let mut v: Vec<f64> = s.taps.iter().copied().take(len).collect();
    v.resize(len, 0.0);
    let (Some(tail), Some(r)) = (&set.tail, row(set, s.input, s.output)) else { return v };
    let (n, m) = (tail.n_states, set.inputs.len());
    // x = a^(k−1)·b_j, from x = b_j at k = 1.
    let mut x: Vec<f64> = (0..n).map(|q| tail.b[q * m + s.input]).collect();
    let mut next = vec![0.0; n];
    for vk in v.iter_mut().skip(1) {
        *vk += dot(&r.c, &x);
        step(&tail.a, &x, &mut next);
        std::mem::swap(&mut x, &mut next);
    }
    v
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `next = a·x` (`a` row-major, `n × n`).
fn step(a: &[f64], x: &[f64], next: &mut [f64]) {
    let n = x.len();
    for (q, out) in next.iter_mut().enumerate() {
        *out = dot(&a[q * n..(q + 1) * n], x);
    }
}

/// The moduli of the eigenvalues of the tail's transition `a`, largest first.
pub fn moduli(tail: &ModalTail) -> Vec<f64> {
    let n = tail.n_states;
    if n == 0 {
        return Vec::new();
    }
    let a = nalgebra::DMatrix::from_row_slice(n, n, &tail.a);
    // A bounded number of QR sweeps: a hostile file must not hold the reader for ever.
    let Some(schur) = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 1000 * n) else {
        return vec![convo_engine::tail::spectral_radius_estimate(a)];
    };
    let mut m: Vec<f64> = schur.complex_eigenvalues().iter().map(|z| z.norm()).collect();
    m.sort_by(|x, y| y.total_cmp(x));
    m
}

/// The time constant of the slowest mode, seconds: `−dt / ln ρ`; infinite
/// for a pole at one (`ρ ≥ 1` to rounding), `None` for a tail without states.
pub fn slowest_time_constant(tail: &ModalTail, dt: f64) -> Option<f64> {
    let rho = *moduli(tail).first()?;
    Some(if rho >= POLE_AT_ONE { f64::INFINITY } else { -dt / rho.ln() })
}

/// The cycles over which a tail's modes are read (module doc, *Span*).
pub fn tail_span(tail: &ModalTail) -> usize {
    // Poles at one never decay: the span is the decaying modes'.
    let rho = moduli(tail).into_iter().find(|&m| m < POLE_AT_ONE).unwrap_or(0.0);
    if rho <= 0.0 {
        return tail.n_states + 1;
    }
    let cycles = 1.25 * SPAN_REMAINDER.ln() / rho.ln() + tail.n_states as f64 + 1.0;
    if cycles.is_finite() && cycles < MAX_SPAN as f64 {
        cycles.ceil() as usize
    } else {
        MAX_SPAN
    }
}

/// The cycles over which pair `s` is read: its taps, or with a tail row the
/// longer of its taps and the tail's span (module doc).
pub fn span(set: &SignatureSet, s: &Signature) -> usize {
    match (&set.tail, row(set, s.input, s.output)) {
        (Some(t), Some(_)) => s.taps.len().max(tail_span(t) + 1),
        _ => s.taps.len(),
    }
}

/// Whether pair `s`'s tail part settles over its span: its last value is
/// below `10⁻⁹` of its largest (a pair without a tail row settles). A pole
/// at one reaching the pair never does: no FIR head can hold it.
pub fn settles(set: &SignatureSet, s: &Signature) -> bool {
    if row(set, s.input, s.output).is_none() {
        return true;
    }
    let n = span(set, s).max(2);
    let head = Signature { taps: vec![0.0], ..s.clone() };
    let v = stored_kernel(set, &head, n);
    let peak = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    v[n - 1].abs() <= 1e-9 * peak
}

/// A problem with the stability of the tail, if any: a mode that grows by
/// more than [`HORIZON_GROWTH`] (as `σ·T`) over the horizon `horizon_s` at
/// cycle `dt`, or above [`MAX_MODULUS`] if that allows more.
pub fn unstable(tail: &ModalTail, dt: f64, horizon_s: f64) -> Option<String> {
    let rho = *moduli(tail).first()?;
    let per_cycle = if dt > 0.0 && horizon_s > 0.0 { HORIZON_GROWTH * dt / horizon_s } else { 0.0 };
    let limit = MAX_MODULUS.max(per_cycle.exp());
    (rho > limit).then(|| {
        format!(
            "the modal tail's transition has an eigenvalue of modulus {rho:.9}, above one: its response grows \
             by more than e^{HORIZON_GROWTH} over the set's {horizon_s} s horizon; a tail holds decaying modes, \
             poles at one and near-zero modes only — rebuild the set"
        )
    })
}

/// Multiply-adds per cycle of the tail held densely: per input with a row,
/// `x_j ← a·x_j + b_j·F_j` (`n² + n`), and per row `c·x_j` (`n`).
pub fn macs_per_cycle(tail: &ModalTail) -> usize {
    let n = tail.n_states;
    let mut inputs: Vec<usize> = tail.rows.iter().map(|r| r.input).collect();
    inputs.sort_unstable();
    inputs.dedup();
    inputs.len() * (n * n + n) + tail.rows.len() * n
}

/// Scales the rows `c` of output `output` by `f` (a unit conversion of the output).
pub fn scale_output(tail: &mut ModalTail, output: usize, f: f64) {
    for r in tail.rows.iter_mut().filter(|r| r.output == output) {
        r.c.iter_mut().for_each(|c| *c *= f);
    }
}

/// Scales column `b_j` of input `input` by `f` (a unit conversion of the
/// input: every pair of the input is scaled by `f`), in a set of `m` inputs.
pub fn scale_input(tail: &mut ModalTail, m: usize, input: usize, f: f64) {
    for q in 0..tail.n_states {
        tail.b[q * m + input] *= f;
    }
}

/// The set's tail after a unit conversion that multiplies the kernels of
/// input (`input` true) or output `index` by `f`: that input's column of `b`
/// or that output's rows `c` scaled, exactly as the FIR heads are; `Err`
/// with the first number that would not be finite.
pub fn scaled(set: &SignatureSet, input: bool, index: usize, f: f64) -> Result<Option<ModalTail>, f64> {
    let Some(mut t) = set.tail.clone() else { return Ok(None) };
    if input {
        scale_input(&mut t, set.inputs.len(), index, f);
    } else {
        scale_output(&mut t, index, f);
    }
    match t.b.iter().chain(t.rows.iter().flat_map(|r| &r.c)).find(|v| !v.is_finite()) {
        Some(v) => Err(*v),
        None => Ok(Some(t)),
    }
}

/// One block of a [`block_diagonal`] merge: a tail, where each input of the
/// merged set takes its column of `b` from (`None`: a zero column), and the
/// rows it keeps, indexed in the merged set (`c` of the block's length).
pub struct Block<'a> {
    /// The block's tail.
    pub tail: &'a ModalTail,
    /// Its number of inputs (the columns of `tail.b`).
    pub n_inputs: usize,
    /// For each input of the merged set, the block's input (a column of `b`).
    pub source_input: Vec<Option<usize>>,
    /// The rows the block keeps, in the merged set's indices.
    pub rows: Vec<TailRow>,
}

/// The block-diagonal merge of `blocks` for a set of `m` inputs: `a =
/// diag(a_1, a_2, …)`, `b` the blocks' columns stacked, each row's `c` placed
/// at its block's states and zero elsewhere. A block without rows adds no
/// states; with no rows at all there is no tail (`None`). Each kept row's
/// kernel is its block's, exactly: the other blocks' states never reach it.
pub fn block_diagonal(blocks: &[Block], m: usize) -> Option<ModalTail> {
    let used: Vec<&Block> = blocks.iter().filter(|b| !b.rows.is_empty() && b.tail.n_states > 0).collect();
    let n: usize = used.iter().map(|b| b.tail.n_states).sum();
    if n == 0 {
        return None;
    }
    let (mut a, mut b, mut rows) = (vec![0.0; n * n], vec![0.0; n * m], Vec::new());
    let mut off = 0;
    for blk in used {
        let nb = blk.tail.n_states;
        for q in 0..nb {
            a[(off + q) * n + off..(off + q) * n + off + nb]
                .copy_from_slice(&blk.tail.a[q * nb..(q + 1) * nb]);
            for (j, src) in blk.source_input.iter().enumerate() {
                if let Some(src) = src {
                    b[(off + q) * m + j] = blk.tail.b[q * blk.n_inputs + src];
                }
            }
        }
        for r in &blk.rows {
            let mut c = vec![0.0; n];
            c[off..off + nb].copy_from_slice(&r.c);
            rows.push(TailRow { input: r.input, output: r.output, c });
        }
        off += nb;
    }
    Some(ModalTail { n_states: n, a, b, rows })
}
