//! The paper's two-speed split: a fast head folded every cycle, the long,
//! slow tail folded once every `n` cycles on a coarser grid.
//!
//! The paper: "Breaking these responses into two separate responses, one
//! (containing only the high-frequency part) being operated on at every
//! program cycle and the other (containing only the long, slow part) at every
//! nth cycle, with n typically 4 or 5, has reduced total convolution
//! calculation times as much as 70% in some cases." This module makes that
//! precise, with the error it adds bounded.
//!
//! ## The split of the sum (Eqs. 3–5)
//!
//! For a stored-form kernel `v` of `L` taps (`v[k] = 0` for `k ≥ L`), the
//! pair's part of `z_N = Σ_K F_K v[N − K]` (Eq. 3) is cut at the head length
//! `H` (`n ≤ H`):
//!
//! * **the head**, lags `0 … H − 1`: the direct form exactly (Eqs. 4–5):
//!   `respond` is the one multiply-add `v[0]·F_N`, `advance` folds
//!   `v[1 … H − 1]` into the partial answers `PA` of the next `H − 1` cycles;
//! * **the tail**, lags `≥ H`, taken by *blocks* of `n` inputs: block `M`
//!   holds `F_{Mn+r}`, `r = 0 … n − 1`, whose tail contribution to cycle
//!   `N = Mn + d` is
//!
//! ```text
//! T_M(d) = Σ_{r < n, d − r ≥ H} F_{Mn+r} · v[d − r]
//! ```
//!
//!   - on the *seam* `H ≤ d < D = H + n − 1` (some of the block's lags
//!     still in the head) `T_M(d)` is computed exactly: `n(n − 1)/2`
//!     multiply-adds per pair and block;
//!   - for `d ≥ D` (every lag of the block in the tail) it is replaced by the
//!     block's *sum* times the kernel's *mean* over the block's lags:
//!
//! ```text
//! T̃_M(d) = S_M · a[d],   S_M = Σ_{r<n} F_{Mn+r},   a[d] = (1/n) Σ_{r<n} v[d − r]     (d = D … L + n − 2)
//! ```
//!
//! This is the paper's slow part: a convolution on the grid of `n` cycles
//! (one input `S_M` per block), its answer `S_M·a[d]` spread onto every fine
//! cycle by the block-averaged kernel `a` (the running mean of `v`, a
//! low-pass). It is added into the same partial-answer rings as the head (the
//! brace of Eq. 4d), so `respond` is unchanged and the answer still leaves
//! after one multiply-add per pair.
//!
//! ## Work per cycle
//!
//! Per pair: `H − 1` head taps every cycle, plus per block
//! `n(n − 1)/2 + (L − H)` multiply-adds — per cycle
//! `H − 1 + (n − 1)/2 + (L − H)/n`, against `L − 1` for the direct form.
//! Block `M` is complete at the `advance` of cycle `Mn + n − 1`; its work is
//! spread evenly over that `advance` and the next `n − 1`: the `q`-th of
//! them folds the `q`-th of `n` equal runs of `d` (the seam with the first).
//! Run `q` is `d ≥ D + q·⌈(L_max − H)/n⌉`, for cycles
//! `≥ Mn + H + n − 1 + q`, beyond `Mn + n + q − 1`, the last cycle that
//! advance has folded: always ahead (`H ≥ n`). So every cycle does `1/n` of a block (and one cycle in `n`
//! the seam): no spike.
//!
//! ## The error it adds, bounded
//!
//! The split changes only `T_M(d)`, `d ≥ D`, by
//! `T̃_M(d) − T_M(d) = Σ_r F_{Mn+r} · (a[d] − v[d − r])`. For cycle `N` the
//! blocks have `d = N − Mn` in one residue class mod `n` and their lag
//! windows `[d − n + 1, d]` are disjoint, so with `|F| ≤ F̂`
//!
//! ```text
//! |z̃_N − z_N| ≤ F̂ · E,        E = max_φ Σ_{d ≥ D, d ≡ φ (mod n)} Σ_{r<n} |v[d − r] − a[d]|
//! ```
//!
//! (the *steady* bound, [`SplitForm::steady_bound`]; attained by the input
//! `F_{Mn+r} = F̂·sign(v[d − r] − a[d])`, so it is exact, not loose). And
//! since `Σ_r |x_r − x̄| ≤ (n/2)(max x − min x)` and a window's range is at
//! most its variation,
//!
//! ```text
//! E ≤ B = (n/2) · Σ_{k=H}^{L−1} |v[k+1] − v[k]|          (v[L] = 0)
//! ```
//!
//! the *guaranteed* bound ([`SplitForm::error_bound`]), which holds whatever
//! the blocks' phase — also after switches and exports, which cut a block
//! into pieces (below). Per output the pairs' bounds add (each with its input's
//! `F̂`).
//!
//! Since `Σ_r (a[d] − v[d − r]) = 0`, only the input's deviation from its
//! block mean `F̄_M` matters: the error is
//! `Σ_r (F_{Mn+r} − F̄_M)(a[d] − v[d − r])`, and a sequence whose steps are
//! at most `δ̂` stays within `(n − 1)·δ̂/2` of its mean, so `F̂` above may be
//! replaced by `min(F̂, (n − 1)·δ̂/2)`: smooth inputs (a pilot's stick at a
//! fast cycle) add far less than the worst case. In particular the split is
//! **exact** for inputs held constant over each block (`F_{Mn+r} = F̄_M`):
//! a step at a block boundary, or any input sampled every `n·dt` and held.
//! A tail smooth on the scale of `n` cycles adds an error of its variation
//! within `n` cycles. Rounding is as in the direct form.
//!
//! Only pairs into outputs of order 0 are split: for an integrated output the
//! per-cycle error of `z` would accumulate without bound over the flight, so
//! those pairs (and pairs no longer than `H + n`, where nothing is saved) are
//! flown whole by the head.
//!
//! ## Switching: pieces of a block
//!
//! The partial answers are the direct form's rings, the same array as every
//! strategy's ([`crate::switch`]). What is not yet in them is the block being
//! collected and the pieces being folded. The blocks keep their phase
//! (multiples of `n` cycles from trim); a `continue` swap (or an export)
//! at position `r₀` of the block *cuts* it: the positions before belong to a
//! piece of the form flown so far, the next ones begin a piece of the new
//! form. A piece `[r₀, r₁)` of width `w = r₁ − r₀` is folded like a block,
//! with its own form and the block mean of its own width
//!
//! ```text
//! T̃(d) = S · a_w[d − r₀],   S = Σ_{r₀≤r<r₁} F_{Mn+r},   a_w[e] = (1/w) Σ_{s<w} v[e − s]   (e ≥ H + w − 1)
//! ```
//!
//! (the seam `H + r₀ ≤ d < H + r₁ − 1` exactly, as above; `a_n = a`; the
//! means of every width are prepared with the form, `n` times the coarse
//! taps). So every input goes through the kernels flown at its cycle, and
//! everything above holds piece by piece: the lag windows of the pieces are
//! disjoint, `Σ_r |v[e − r] − a_w[e]| ≤ (w/2)·(range) ≤ (n/2)·(range)`, so
//! the guaranteed bound `B` holds for each configuration's pieces (after a
//! switch `B_old + B_new` for the cycles that see both, `B_new` once the old
//! inputs have left the rings), the smooth-input factor becomes
//! `(w − 1)·δ̂/2 ≤ (n − 1)·δ̂/2`, and the split is exact for inputs held over
//! each piece.
//!
//! The swap itself moves pointers: the form's slow part is shared
//! ([`std::sync::Arc`]) by the form given back and the pieces still being
//! folded with it. A whole block is folded in `n` runs over the `n` cycles
//! after it, as before; a cut piece in `8·n` runs over `8·n` cycles (the
//! deadlines allow it: run `q` first writes cycle `Mn + r₀ + H + w − 1 +
//! q·run ≥ Mn + n + q`), so that a switch adds about a quarter of a run per
//! cycle (its two pieces, each an eighth) for `8·n` cycles instead of a block's
//! work at once. Each piece holds its inputs (`n·m` values) in one of
//! `(8 + 1)·n + 1` preallocated buffers, enough for a cut at every cycle;
//! with none free the oldest piece would be completed at once.
//!
//! [`crate::Engine::export_state`] completes the pending work at once
//! ([`Split::flush`]: every piece so far sealed and folded to its end); the
//! block goes on, the next input beginning a piece.
//! [`crate::Engine::export_state_deferred`] (the `replay` switch's first step)
//! instead cuts the piece in progress and copies the block and the pieces
//! being folded (inputs, sums, progress, the form shared) into the state's
//! buffer; [`crate::EngineState::complete_pending`] folds them off the cycle
//! thread exactly as the engine goes on to fold them (the cut is what makes
//! the two agree: a piece's mean depends on its width). After a `replay`
//! correction the error is within `B_new`. Importing a state (`Replace`)
//! drops the pending work (the state carries the whole memory); adding one
//! (`Add`, the `replay` correction) keeps it.
//!
//! ## In the planner
//!
//! [`plan`](crate::plan()) chooses among exact strategies only. [`plan_within`]
//! also considers splits (`n` of 2 to 8, heads `n` to 64 taps), costed as
//! the direct form's taps per cycle ([`SplitForm::work_per_cycle`], worst
//! cycle with the seam), admitting one only if its guaranteed bound,
//! relative to `Σ_j Σ_k |v_ij[k]|·F̂` of every output (the normalisation of
//! the plan's rounding bound), is within the tolerance the user allows.

use std::sync::Arc;

use crate::direct::{fold_group, DirectForm, FUSE};
use crate::switch::{PartialAnswers, PendingWork, SwitchError};
use crate::{CostModel, EngineSpec, Kernels, Load, PairKernel, Plan, Strategy};

/// One split pair: its place in the whole kernels and in the coarse taps.
#[derive(Clone, Debug)]
struct SplitPair {
    input: usize,
    output: usize,
    /// Its taps `v` in `kernels.taps[taps..taps + len]`.
    taps: usize,
    len: usize,
    /// The block means of width `w` (`1 ≤ w ≤ n`), `a_w[H + w − 1 + t]`
    /// for `t < len − H`, in `coarse[coarse + (w − 1)·(len − H)..][..len − H]`.
    coarse: usize,
}

/// What the split's slow part computes with: shared ([`Arc`]) by the form
/// and the pieces still being folded with it after a swap or an export.
#[derive(Debug)]
struct SplitTail {
    kernels: Kernels,
    n: usize,
    h: usize,
    pairs: Vec<SplitPair>,
    /// The split pairs into output `i` are `pairs[by_output[i]..by_output[i + 1]]`.
    by_output: Vec<usize>,
    coarse: Vec<f64>,
    /// The longest split pair's tail, `max(len) − H`.
    longest: usize,
}

/// A configuration prepared for the split strategy (module doc): the head
/// kernels for the direct form, the block-averaged tails, and the bounds.
#[derive(Clone, Debug)]
pub struct SplitForm {
    tail: Arc<SplitTail>,
    head: Kernels,
    steady: Vec<f64>,
    guaranteed: Vec<f64>,
}

impl SplitForm {
    /// Splits `kernels` every `n` cycles after a head of `head` taps
    /// (allocates; off the cycle thread). `n` is at least 1 and `head` at
    /// least `n` (smaller values are raised to these).
    pub fn new(kernels: Kernels, n: usize, head: usize) -> SplitForm {
        let n = n.max(1);
        let h = head.max(n);
        let is_split = |output: usize, len: usize| kernels.order[output] == 0 && len > h + n;
        let head_spec = EngineSpec {
            n_inputs: kernels.n_inputs,
            n_outputs: kernels.n_outputs(),
            output_order: kernels.order.clone(),
            pairs: kernels
                .iter()
                .map(|(output, input, v)| {
                    let keep = if is_split(output, v.len()) { h } else { v.len() };
                    PairKernel { input, output, taps: v[..keep].to_vec() }
                })
                .collect(),
            tail: None,
        };
        let mut head_kernels = Kernels::from_valid(&head_spec);
        head_kernels.capacity.clone_from(&kernels.capacity);
        let p = kernels.n_outputs();
        let (mut pairs, mut coarse) = (Vec::new(), Vec::new());
        let (mut steady, mut guaranteed) = (vec![0.0; p], vec![0.0; p]);
        for slot in kernels.pairs.iter().filter(|s| is_split(s.output, s.len)) {
            let v = &kernels.taps[slot.start..slot.start + slot.len];
            steady[slot.output] += steady_bound(v, &block_means(v, n, n, h), n, h);
            guaranteed[slot.output] += variation_bound(v, n, h);
            pairs.push(SplitPair {
                input: slot.input,
                output: slot.output,
                taps: slot.start,
                len: slot.len,
                coarse: coarse.len(),
            });
            for w in 1..=n {
                coarse.extend_from_slice(&block_means(v, w, n, h));
            }
        }
        let by_output = (0..=p).map(|i| pairs.partition_point(|q| q.output < i)).collect();
        let longest = pairs.iter().map(|q| q.len - h).max().unwrap_or(0);
        let tail = Arc::new(SplitTail { kernels, n, h, pairs, by_output, coarse, longest });
        SplitForm { tail, head: head_kernels, steady, guaranteed }
    }

    /// The stored-form kernels (whole).
    pub fn kernels(&self) -> &Kernels {
        &self.tail.kernels
    }

    /// Cycles per block `n`.
    pub fn n(&self) -> usize {
        self.tail.n
    }

    /// Head taps `H` folded every cycle.
    pub fn head(&self) -> usize {
        self.tail.h
    }

    /// Number of pairs split (the others are flown whole by the head).
    pub fn split_pairs(&self) -> usize {
        self.tail.pairs.len()
    }

    /// The guaranteed bound `B` per output on `|z̃ − z|` for inputs with
    /// `|F| ≤ max_input` changing by at most `max_step` from one cycle to the
    /// next (`f64::INFINITY` if unknown), whatever the blocks' phase (module doc).
    pub fn error_bound(&self, max_input: f64, max_step: f64) -> Vec<f64> {
        let f = self.input_factor(max_input, max_step);
        self.guaranteed.iter().map(|b| b * f).collect()
    }

    /// The steady bound `E` per output (attained, module doc), for flight
    /// without switches or exports in the last `L + n` cycles; inputs as
    /// for [`SplitForm::error_bound`].
    pub fn steady_bound(&self, max_input: f64, max_step: f64) -> Vec<f64> {
        let f = self.input_factor(max_input, max_step);
        self.steady.iter().map(|b| b * f).collect()
    }

    /// `min(F̂, (n − 1)·δ̂/2)`: what multiplies the kernel's part of the bound.
    fn input_factor(&self, max_input: f64, max_step: f64) -> f64 {
        max_input.min((self.tail.n - 1) as f64 / 2.0 * max_step)
    }

    /// Multiply-adds per cycle, mean: the head's taps of every pair, plus
    /// each split pair's seam and coarse taps over `n` (module doc).
    pub fn work_per_cycle(&self) -> f64 {
        let (n, h) = (self.tail.n, self.tail.h);
        self.head.total_taps() as f64
            + self.tail.pairs.iter().map(|q| ((n * (n - 1)) / 2 + q.len - h) as f64 / n as f64).sum::<f64>()
    }
}

/// The plan for `kernels` when the user allows an error of `tolerance`
/// relative to `Σ|v|·F̂` per output, for inputs changing by at most
/// `max_step / F̂` per cycle (`f64::INFINITY` if unknown): [`crate::plan()`]'s
/// exact choice, or a cheaper split within the tolerance (module doc;
/// [`crate::plan::plan_for`] with that tolerance, the exact plan if none is
/// met). Returns the plan and its split's error bound (0 for an exact
/// strategy, rounding aside).
pub fn plan_within(kernels: &Kernels, model: &CostModel, tolerance: f64, max_step: f64) -> (Plan, f64) {
    let request = crate::plan::Request { tolerance: Some(tolerance), max_step, force: None };
    let plan =
        crate::plan::plan_for(kernels, model, &request).unwrap_or_else(|_| crate::plan(kernels, model));
    let bound = plan.error_bound;
    (plan, bound)
}

/// Mean and worst multiply-adds per cycle, the guaranteed bound per output
/// (`F̂ = 1`) and the pairs split, of the split `(n, head)` of `kernels`,
/// without preparing it.
pub(crate) fn candidate(
    kernels: &Kernels,
    n: usize,
    head: usize,
    max_step: f64,
) -> (f64, f64, Vec<f64>, usize) {
    let h = head.max(n);
    let factor = 1.0f64.min((n - 1) as f64 / 2.0 * max_step);
    let seam = (n * (n - 1) / 2) as f64;
    let (mut mean, mut worst, mut split) = (0.0, 0.0, 0);
    let mut bound = vec![0.0; kernels.n_outputs()];
    let longest = kernels.pairs.iter().map(|p| p.len.saturating_sub(h)).max().unwrap_or(0);
    let run = longest.div_ceil(n) as f64;
    for (output, _, v) in kernels.iter() {
        if kernels.order[output] == 0 && v.len() > h + n {
            mean += h as f64 + (seam + (v.len() - h) as f64) / n as f64;
            worst += h as f64 + seam + run;
            bound[output] += factor * variation_bound(v, n, h);
            split += 1;
        } else {
            mean += v.len() as f64;
            worst += v.len() as f64;
        }
    }
    (mean, worst, bound, split)
}

/// `a_w[e] = (1/w) Σ_{s<w} v[e − s]` for `e = H + w − 1 … L + w − 2`
/// (`v[k ≥ L] = 0`): `L − H` values; `w = n` is the block's `a[d]`, `d ≥ D`.
fn block_means(v: &[f64], w: usize, n: usize, h: usize) -> Vec<f64> {
    debug_assert!(w >= 1 && w <= n);
    let e0 = h + w - 1;
    (e0..v.len() + w - 1)
        .map(|e| (0..w).map(|s| v.get(e - s).copied().unwrap_or(0.0)).sum::<f64>() / w as f64)
        .collect()
}

/// `E = max_φ Σ_{d ≡ φ} Σ_r |v[d − r] − a[d]|` (module doc).
fn steady_bound(v: &[f64], a: &[f64], n: usize, h: usize) -> f64 {
    let d0 = h + n - 1;
    let mut by_phase = vec![0.0; n];
    for (t, &ad) in a.iter().enumerate() {
        let d = d0 + t;
        let dev: f64 = (0..n).map(|r| (v.get(d - r).copied().unwrap_or(0.0) - ad).abs()).sum();
        by_phase[d % n] += dev;
    }
    by_phase.into_iter().fold(0.0, f64::max)
}

/// `B = (n/2) Σ_{k=H}^{L−1} |v[k+1] − v[k]|` with `v[L] = 0` (module doc).
fn variation_bound(v: &[f64], n: usize, h: usize) -> f64 {
    let tv: f64 = (h..v.len()).map(|k| (v.get(k + 1).copied().unwrap_or(0.0) - v[k]).abs()).sum();
    n as f64 / 2.0 * tv
}

/// Runs over which a piece of a block is folded: `n` for a whole block
/// (steady flight), `SPREAD·n` for a piece cut by a switch or an export, so
/// that the extra pieces a switch makes add `1/SPREAD` of a block's work
/// per cycle each (module doc).
const SPREAD: usize = 8;

/// A piece of a block being folded (module doc).
#[derive(Clone)]
struct Job {
    /// The form it folds with; `None`: the buffer is free.
    tail: Option<Arc<SplitTail>>,
    /// The cycle of position 0 of its block.
    start: u64,
    /// Its positions `r0 .. r0 + w` of the block.
    r0: usize,
    w: usize,
    /// The block's inputs, `n` per input (its positions are its own).
    f: Vec<f64>,
    /// `S_j`: the sums of its inputs.
    sums: Vec<f64>,
    /// Runs of `run` coarse taps, and how many are done.
    runs: usize,
    run: usize,
    done: usize,
}

impl Job {
    fn new(m: usize, n: usize) -> Job {
        Job {
            tail: None,
            start: 0,
            r0: 0,
            w: 0,
            f: vec![0.0; m * n],
            sums: vec![0.0; m],
            runs: 0,
            run: 0,
            done: 0,
        }
    }

    /// Makes this buffer a copy of `other` (of the same shape) without
    /// allocating; the destructuring lists every field.
    fn copy_from(&mut self, other: &Job) {
        let Job { tail, start, r0, w, f, sums, runs, run, done } = other;
        self.tail.clone_from(tail);
        self.f.copy_from_slice(f);
        self.sums.copy_from_slice(sums);
        (self.start, self.r0, self.w, self.runs, self.run, self.done) = (*start, *r0, *w, *runs, *run, *done);
    }

    /// Folds its next run (with the seam first) into the rings, whose heads
    /// are at cycle `now`; frees the buffer after the last.
    fn step(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        let Some(tail) = self.tail.as_deref() else { return };
        let (n, h) = (tail.n, tail.h);
        let (r0, w, q) = (self.r0, self.w, self.done);
        for (i, &head) in heads.iter().enumerate() {
            let pairs = &tail.pairs[tail.by_output[i]..tail.by_output[i + 1]];
            if pairs.is_empty() {
                continue;
            }
            let ring = rings.output_mut(i);
            let c = ring.len();
            if q == 0 {
                // The seam, exactly: T(d) = Σ_{r0 ≤ r ≤ d−H} F_r v[d − r], H + r0 ≤ d < H + r0 + w − 1.
                for p in pairs {
                    let v = &tail.kernels.taps[p.taps..p.taps + p.len];
                    let f = &self.f[p.input * n..(p.input + 1) * n];
                    for d in h + r0..h + r0 + w - 1 {
                        let t: f64 = (r0..=d - h).map(|r| f[r] * v[d - r]).sum();
                        ring[ahead_slot(head, self.start + d as u64 - now, c)] += t;
                    }
                }
            }
            // Run q of the coarse part: S_j · a_w[e], e = H + w − 1 + t, for cycle start + r0 + e.
            let (from, to) = (q * self.run, (q + 1) * self.run);
            let first = self.start + (r0 + h + w - 1 + from) as u64;
            let ahead = (first - now) as usize;
            if ahead < c {
                fold_pairs(ring, (head + ahead) % c, pairs, |p| {
                    let len = p.len - h;
                    let a = &tail.coarse[p.coarse + (w - 1) * len..][..len];
                    (&a[from.min(len)..to.min(len)], self.sums[p.input])
                });
            }
        }
        self.done += 1;
        if self.done >= self.runs {
            self.tail = None;
        }
    }

    /// Folds every run left.
    fn complete(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        while self.tail.is_some() {
            self.step(rings, heads, now);
        }
    }
}

/// The split's running work (module doc): the block being collected, cut
/// into pieces by switches and exports, and the pieces being folded.
#[derive(Clone)]
struct Work {
    n: usize,
    /// The block being collected, `n` per input, and how many it holds.
    collect: Vec<f64>,
    filled: usize,
    /// Piece `k` of the block starts at position `bounds[k]` and folds with
    /// `pieces[k]` (`None` once sealed); `npieces` pieces so far.
    bounds: Vec<usize>,
    pieces: Vec<Option<Arc<SplitTail>>>,
    npieces: usize,
    /// The piece taking the inputs; `None`: the next input begins one.
    current: Option<usize>,
    /// The form flown.
    flown: Option<Arc<SplitTail>>,
    jobs: Vec<Job>,
}

impl Work {
    fn new(m: usize, n: usize, flown: Option<Arc<SplitTail>>) -> Work {
        Work {
            n,
            collect: vec![0.0; m * n],
            filled: 0,
            bounds: vec![0; n],
            pieces: vec![None; n],
            npieces: 0,
            current: None,
            flown,
            // The steady job, and up to SPREAD blocks of pieces, each up to n.
            jobs: (0..(SPREAD + 1) * n + 1).map(|_| Job::new(m, n)).collect(),
        }
    }

    /// Records this cycle's inputs in the block, for the flown form.
    fn collect(&mut self, f: &[f64]) {
        let k = match self.current {
            Some(k) => k,
            None => {
                let k = self.npieces;
                self.pieces[k].clone_from(&self.flown);
                self.bounds[k] = self.filled;
                self.npieces += 1;
                self.current = Some(k);
                k
            }
        };
        debug_assert!(self.pieces[k].is_some());
        for (j, &x) in f.iter().enumerate() {
            self.collect[j * self.n + self.filled] = x;
        }
        self.filled += 1;
    }

    /// From the next input on, the block's inputs are a new piece flown by `tail`.
    fn fly(&mut self, tail: &Arc<SplitTail>) {
        self.flown = Some(tail.clone());
        self.current = None;
    }

    /// Seals piece `k` (positions up to `filled`) as a job; its block began
    /// at cycle `now − filled`. A free buffer is taken, else the oldest
    /// job is completed now (only far beyond the spacing of switches a
    /// buffer is sized for: module doc).
    fn seal(&mut self, k: usize, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        let Some(tail) = self.pieces[k].take() else { return };
        if self.current == Some(k) {
            self.current = None;
        }
        let r0 = self.bounds[k];
        let r1 = if k + 1 < self.npieces { self.bounds[k + 1] } else { self.filled };
        if r1 == r0 || tail.pairs.is_empty() {
            return;
        }
        let j = match self.jobs.iter().position(|j| j.tail.is_none()) {
            Some(j) => j,
            None => {
                let j = (0..self.jobs.len()).min_by_key(|&j| self.jobs[j].start).unwrap_or(0);
                self.jobs[j].complete(rings, heads, now);
                j
            }
        };
        let n = self.n;
        let job = &mut self.jobs[j];
        for ((dst, src), s) in job.f.chunks_exact_mut(n).zip(self.collect.chunks_exact(n)).zip(&mut job.sums)
        {
            dst[r0..r1].copy_from_slice(&src[r0..r1]);
            *s = src[r0..r1].iter().sum();
        }
        let w = r1 - r0;
        job.runs = if w == n { n } else { SPREAD * n };
        job.run = tail.longest.div_ceil(job.runs).max(1);
        (job.start, job.r0, job.w, job.done) = (now - self.filled as u64, r0, w, 0);
        job.tail = Some(tail);
    }

    /// Seals every piece of the block.
    fn seal_all(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        for k in 0..self.npieces {
            self.seal(k, rings, heads, now);
        }
    }

    /// After the advance into cycle `now`: a complete block becomes its
    /// pieces' jobs, then every job folds its next run.
    fn advance(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        if self.filled == self.n {
            self.seal_all(rings, heads, now);
            (self.filled, self.npieces, self.current) = (0, 0, None);
        }
        for job in &mut self.jobs {
            job.step(rings, heads, now);
        }
    }

    /// Does all the pending work now: every piece of the block so far
    /// sealed, every job folded to its end. The block goes on collecting.
    fn complete(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        self.seal_all(rings, heads, now);
        for job in &mut self.jobs {
            job.complete(rings, heads, now);
        }
    }

    /// Makes this buffer (of the same shape) a copy of `other`. No allocation.
    fn copy_from(&mut self, other: &Work) {
        self.collect.copy_from_slice(&other.collect);
        self.bounds.copy_from_slice(&other.bounds);
        for (a, b) in self.pieces.iter_mut().zip(&other.pieces) {
            a.clone_from(b);
        }
        for (a, b) in self.jobs.iter_mut().zip(&other.jobs) {
            a.copy_from(b);
        }
        (self.filled, self.npieces, self.current) = (other.filled, other.npieces, other.current);
        self.flown.clone_from(&other.flown);
    }

    fn fits(&self, other: &Work) -> bool {
        self.n == other.n && self.collect.len() == other.collect.len() && self.jobs.len() == other.jobs.len()
    }

    /// Forgets the pending work and the inputs collected so far; the block
    /// keeps its phase (its next input begins a piece).
    fn drop_pending(&mut self) {
        self.pieces.iter_mut().for_each(|p| *p = None);
        self.current = None;
        self.jobs.iter_mut().for_each(|j| j.tail = None);
    }
}

/// A copy of a split strategy's pending work at a deferred export (module
/// doc), completed off the cycle thread.
#[derive(Clone)]
pub(crate) struct Pending {
    now: u64,
    work: Work,
    heads: Vec<usize>,
    pub(crate) active: bool,
}

impl Pending {
    /// Folds the pending work into `pa` (the exported partial answers,
    /// entry `k` for cycle `now + k`) and lets go of the forms. No allocation.
    pub(crate) fn complete(&mut self, pa: &mut PartialAnswers) {
        if self.active {
            self.work.complete(pa, &self.heads, self.now);
            self.work.drop_pending();
            (self.work.filled, self.work.npieces, self.work.flown) = (0, 0, None);
            self.active = false;
        }
    }
}

/// The split strategy (module doc).
pub struct Split {
    direct: DirectForm,
    /// The flown form; its `head` field holds the head kernels given back at
    /// the last swap (the flown head kernels are in `direct`).
    form: Box<SplitForm>,
    work: Work,
    /// Cycles advanced since reset: the cycle of the rings' heads.
    cycle: u64,
}

impl Split {
    /// The strategy around a prepared form.
    pub fn new(mut form: Box<SplitForm>) -> Split {
        let kernels = &form.tail.kernels;
        let m = kernels.n_inputs;
        let placeholder = Kernels::from_valid(&EngineSpec {
            n_inputs: m,
            n_outputs: kernels.n_outputs(),
            output_order: kernels.order.clone(),
            pairs: Vec::new(),
            tail: None,
        });
        let head = std::mem::replace(&mut form.head, placeholder);
        let work = Work::new(m, form.tail.n, Some(form.tail.clone()));
        Split { direct: DirectForm::from_kernels(head), form, work, cycle: 0 }
    }

    /// The form flown.
    pub fn form(&self) -> &SplitForm {
        &self.form
    }

    /// Completes the pending work now (module doc): every piece of the
    /// block so far and every piece being folded, each with its form.
    pub fn flush(&mut self) {
        let (rings, heads) = self.direct.rings_mut();
        self.work.complete(rings, heads, self.cycle);
        self.direct.gather_next();
    }
}

/// The ring slot `ahead` cycles after the head.
fn ahead_slot(head: usize, ahead: u64, c: usize) -> usize {
    debug_assert!(ahead < c as u64, "a split block wrote beyond its ring");
    (head + ahead as usize) % c
}

/// `ring[(head + t) mod C] += Σ_p f_p·w_p[t]` over `pairs`, `(w_p, f_p) =
/// take(p)`, in groups of [`FUSE`] as the direct form folds; zero inputs and
/// empty runs cost nothing.
fn fold_pairs<'a>(
    ring: &mut [f64],
    head: usize,
    pairs: &'a [SplitPair],
    take: impl Fn(&'a SplitPair) -> (&'a [f64], f64),
) {
    let mut group: [(&[f64], f64); FUSE] = [(&[], 0.0); FUSE];
    let mut k = 0;
    for p in pairs {
        let (w, f) = take(p);
        if f == 0.0 || w.is_empty() {
            continue;
        }
        group[k] = (w, f);
        k += 1;
        if k == FUSE {
            fold_group(ring, head, &group);
            k = 0;
        }
    }
    fold_group(ring, head, &group[..k]);
}

impl Strategy for Split {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        self.direct.respond(f, z);
    }

    fn advance(&mut self) {
        self.direct.fold_advance();
        self.cycle += 1;
        self.work.collect(self.direct.inputs());
        let (rings, heads) = self.direct.rings_mut();
        self.work.advance(rings, heads, self.cycle);
        self.direct.gather_next();
    }

    fn reset(&mut self) {
        self.direct.reset();
        self.work.drop_pending();
        (self.work.filled, self.work.npieces) = (0, 0);
        self.cycle = 0;
    }

    fn name(&self) -> &'static str {
        "split"
    }

    fn ring_capacity(&self) -> &[usize] {
        self.direct.ring_capacity()
    }

    fn swap_kernels(&mut self, kernels: &mut Kernels) -> Result<(), SwitchError> {
        let _ = kernels;
        Err(SwitchError::NeedsForm { strategy: self.name() })
    }

    /// The `continue` swap without a spike (module doc): the block goes on
    /// collecting, its inputs so far a piece of the old form (shared with
    /// the form given back), the next ones a piece of the new.
    fn swap_form(&mut self, form: &mut crate::Form) -> Result<(), SwitchError> {
        let crate::Form::Split(other) = form else {
            return Err(SwitchError::FormDiffers { engine: self.name(), other: form.strategy_name() });
        };
        self.direct.check_swap(&other.head)?;
        if (other.tail.n, other.tail.h) != (self.form.tail.n, self.form.tail.h) {
            return Err(SwitchError::LayoutDiffers);
        }
        self.direct.swap_kernels(&mut other.head)?;
        self.work.fly(&other.tail);
        std::mem::swap(&mut self.form, other);
        std::mem::swap(&mut self.form.head, &mut other.head);
        Ok(())
    }

    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        self.flush();
        self.direct.export_partial_answers(pa)
    }

    fn pending_buffer(&self) -> PendingWork {
        let m = self.form.tail.kernels.n_inputs;
        let work = Work::new(m, self.form.tail.n, None);
        let heads = vec![0; self.form.tail.kernels.n_outputs()];
        PendingWork {
            split: Some(Box::new(Pending { now: 0, work, heads, active: false })),
            ..PendingWork::default()
        }
    }

    /// The rings as they are, and a copy of the pending work; the block's
    /// piece in progress is cut here, so the engine folds it as the copy
    /// does (module doc). Into a buffer not made by `pending_buffer`, the
    /// work is completed first, as by `export_partial_answers`.
    fn export_deferred(
        &mut self,
        pa: &mut PartialAnswers,
        pending: &mut PendingWork,
    ) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        pending.deactivate();
        match pending.split.as_deref_mut().filter(|p| p.work.fits(&self.work)) {
            Some(copy) => {
                self.work.current = None;
                copy.work.copy_from(&self.work);
                (copy.now, copy.active) = (self.cycle, true);
            }
            None => self.flush(),
        }
        self.direct.export_partial_answers(pa)
    }

    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        if load == Load::Replace {
            self.work.drop_pending();
        }
        self.direct.load_partial_answers(pa, load)
    }
}
