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
//! the blocks' phase — also after switches and exports, which restart the
//! block (below). Per output the pairs' bounds add (each with its input's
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
//! ## Switching
//!
//! The partial answers are the direct form's rings, the same array as every
//! strategy's ([`crate::switch`]). What is not yet in them is the block being
//! collected and the runs of the block being folded. Before a `continue`
//! swap or an export these are completed at once with the kernels they belong
//! to ([`Split::flush`]): the pending runs as scheduled, and the incomplete
//! block's inputs *exactly*, by the direct form's tail taps (a one-off cost
//! of up to `(n − 1)(L − H)` multiply-adds per pair on that cycle). The next
//! block then starts at that cycle. So the exported partial answers are the
//! split's answer for past inputs (within the bound above, exact for the last
//! incomplete block). After a `continue` switch the error stays within
//! `B_old + B_new` (the old kernels' windows and the new ones' are disjoint),
//! and within `B_new` once the old inputs have left the rings; after a
//! `replay` correction, within `B_new`.
//! Importing a state (`Replace`) drops the pending work (the state carries
//! the whole memory); adding one (`Add`, the `replay` correction) keeps it.
//!
//! ## In the planner
//!
//! [`plan`](crate::plan()) chooses among exact strategies only. [`plan_within`]
//! also considers splits (`n` of 2 to 8, heads `n` to 64 taps), costed as
//! the direct form's taps per cycle ([`SplitForm::work_per_cycle`], worst
//! cycle with the seam), admitting one only if its guaranteed bound,
//! relative to `Σ_j Σ_k |v_ij[k]|·F̂` of every output (the normalisation of
//! the plan's rounding bound), is within the tolerance the user allows.

use crate::direct::{fold_group, DirectForm, FUSE};
use crate::switch::{PartialAnswers, SwitchError};
use crate::{CostModel, EngineSpec, Kernels, Load, PairKernel, Plan, Strategy};

/// One split pair: its place in the whole kernels and in the coarse taps.
#[derive(Clone, Debug)]
struct SplitPair {
    input: usize,
    output: usize,
    /// Its taps `v` in `kernels.taps[taps..taps + len]`.
    taps: usize,
    len: usize,
    /// `a[D …]` in `coarse[coarse..coarse + len − H]`.
    coarse: usize,
}

/// A configuration prepared for the split strategy (module doc): the head
/// kernels for the direct form, the block-averaged tails, and the bounds.
#[derive(Clone, Debug)]
pub struct SplitForm {
    kernels: Kernels,
    head: Kernels,
    n: usize,
    h: usize,
    pairs: Vec<SplitPair>,
    /// The split pairs into output `i` are `pairs[by_output[i]..by_output[i + 1]]`.
    by_output: Vec<usize>,
    coarse: Vec<f64>,
    /// Values of `d` folded per `advance`: `⌈(longest − H)/n⌉`.
    run: usize,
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
            let a = block_means(v, n, h);
            steady[slot.output] += steady_bound(v, &a, n, h);
            guaranteed[slot.output] += variation_bound(v, n, h);
            pairs.push(SplitPair {
                input: slot.input,
                output: slot.output,
                taps: slot.start,
                len: slot.len,
                coarse: coarse.len(),
            });
            coarse.extend_from_slice(&a);
        }
        let by_output = (0..=p).map(|i| pairs.partition_point(|q| q.output < i)).collect();
        let longest = pairs.iter().map(|q| q.len - h).max().unwrap_or(0);
        SplitForm {
            kernels,
            head: head_kernels,
            n,
            h,
            pairs,
            by_output,
            coarse,
            run: longest.div_ceil(n),
            steady,
            guaranteed,
        }
    }

    /// The stored-form kernels (whole).
    pub fn kernels(&self) -> &Kernels {
        &self.kernels
    }

    /// Cycles per block `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Head taps `H` folded every cycle.
    pub fn head(&self) -> usize {
        self.h
    }

    /// Number of pairs split (the others are flown whole by the head).
    pub fn split_pairs(&self) -> usize {
        self.pairs.len()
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
        max_input.min((self.n - 1) as f64 / 2.0 * max_step)
    }

    /// Multiply-adds per cycle, mean: the head's taps of every pair, plus
    /// each split pair's seam and coarse taps over `n` (module doc).
    pub fn work_per_cycle(&self) -> f64 {
        let n = self.n as f64;
        self.head.total_taps() as f64
            + self
                .pairs
                .iter()
                .map(|q| ((self.n * (self.n - 1)) / 2 + q.len - self.h) as f64 / n)
                .sum::<f64>()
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

/// `a[d] = (1/n) Σ_{r<n} v[d − r]` for `d = D … L + n − 2` (`D = H + n − 1`, `v[k ≥ L] = 0`).
fn block_means(v: &[f64], n: usize, h: usize) -> Vec<f64> {
    let d0 = h + n - 1;
    (d0..v.len() + n - 1)
        .map(|d| (0..n).map(|r| v.get(d - r).copied().unwrap_or(0.0)).sum::<f64>() / n as f64)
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

/// A complete block being folded: the cycle of its first input, runs done.
#[derive(Clone, Copy, Debug)]
struct Job {
    start: u64,
    done: usize,
}

/// The split strategy (module doc).
pub struct Split {
    direct: DirectForm,
    /// The flown form; its `head` field holds the head kernels given back at
    /// the last swap (the flown head kernels are in `direct`).
    form: Box<SplitForm>,
    /// The block being collected, `n` per input, and how many it holds.
    collect: Vec<f64>,
    filled: usize,
    /// The block being folded, and its sums `S_j`.
    work: Vec<f64>,
    sums: Vec<f64>,
    job: Option<Job>,
    /// Cycles advanced since reset: the cycle of the rings' heads.
    cycle: u64,
}

impl Split {
    /// The strategy around a prepared form.
    pub fn new(mut form: Box<SplitForm>) -> Split {
        let m = form.kernels.n_inputs;
        let placeholder = Kernels::from_valid(&EngineSpec {
            n_inputs: m,
            n_outputs: form.kernels.n_outputs(),
            output_order: form.kernels.order.clone(),
            pairs: Vec::new(),
            tail: None,
        });
        let head = std::mem::replace(&mut form.head, placeholder);
        let n = form.n;
        Split {
            direct: DirectForm::from_kernels(head),
            form,
            collect: vec![0.0; m * n],
            filled: 0,
            work: vec![0.0; m * n],
            sums: vec![0.0; m],
            job: None,
            cycle: 0,
        }
    }

    /// The form flown.
    pub fn form(&self) -> &SplitForm {
        &self.form
    }

    /// Folds runs `job.done .. until` of the block being folded; the rings'
    /// heads are at cycle `self.cycle`.
    fn run(&mut self, until: usize) {
        let Some(mut job) = self.job else { return };
        let (form, now) = (&*self.form, self.cycle);
        let (n, h) = (form.n, form.h);
        let (rings, heads) = self.direct.rings_mut();
        while job.done < until.min(n) {
            let q = job.done;
            for i in 0..form.n_outputs() {
                let pairs = &form.pairs[form.by_output[i]..form.by_output[i + 1]];
                if pairs.is_empty() {
                    continue;
                }
                let ring = rings.output_mut(i);
                let c = ring.len();
                if q == 0 {
                    // The seam, exactly: T(d) = Σ_{r ≤ d−H} F_r v[d − r], H ≤ d < H + n − 1.
                    for p in pairs {
                        let v = &form.kernels.taps[p.taps..p.taps + p.len];
                        let f = &self.work[p.input * n..(p.input + 1) * n];
                        for d in h..h + n - 1 {
                            let t: f64 = (0..=d - h).map(|r| f[r] * v[d - r]).sum();
                            ring[ahead_slot(heads[i], job.start + d as u64 - now, c)] += t;
                        }
                    }
                }
                // Run q of the coarse part: S_j · a[d] for d = D + q·run … D + (q+1)·run − 1.
                let (from, to) = (q * form.run, (q + 1) * form.run);
                let d = (h + n - 1 + from) as u64;
                let ahead = (job.start + d - now) as usize;
                if ahead < c {
                    fold_pairs(ring, (heads[i] + ahead) % c, pairs, |p| {
                        let len = p.len - h;
                        (&form.coarse[p.coarse + from.min(len)..p.coarse + to.min(len)], self.sums[p.input])
                    });
                }
            }
            job.done += 1;
        }
        self.job = (job.done < n).then_some(job);
    }

    /// Completes the pending work with the kernels flown now (module doc):
    /// the block being folded, then the incomplete block exactly; the next
    /// block starts at this cycle.
    pub fn flush(&mut self) {
        self.run(self.form.n);
        let (form, filled) = (&*self.form, self.filled);
        let (n, h) = (form.n, form.h);
        let (rings, heads) = self.direct.rings_mut();
        for r in 0..filled {
            // Input F_K, K = now − filled + r: taps v[H …] for cycles K + H …
            let ahead = h + r - filled;
            for (i, &head) in heads.iter().enumerate() {
                let pairs = &form.pairs[form.by_output[i]..form.by_output[i + 1]];
                let ring = rings.output_mut(i);
                let c = ring.len();
                fold_pairs(ring, (head + ahead) % c, pairs, |p| {
                    (&form.kernels.taps[p.taps + h..p.taps + p.len], self.collect[p.input * n + r])
                });
            }
        }
        self.collect.iter_mut().for_each(|v| *v = 0.0);
        self.filled = 0;
        self.direct.gather_next();
    }

    fn drop_pending(&mut self) {
        self.collect.iter_mut().for_each(|v| *v = 0.0);
        self.filled = 0;
        self.job = None;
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

impl SplitForm {
    fn n_outputs(&self) -> usize {
        self.kernels.n_outputs()
    }
}

impl Strategy for Split {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        self.direct.respond(f, z);
    }

    fn advance(&mut self) {
        self.direct.fold_advance();
        self.cycle += 1;
        let n = self.form.n;
        for (j, &x) in self.direct.inputs().iter().enumerate() {
            self.collect[j * n + self.filled] = x;
        }
        self.filled += 1;
        if self.filled == n {
            // The previous block's n runs are done by now (one per advance).
            self.run(n);
            std::mem::swap(&mut self.collect, &mut self.work);
            for (s, block) in self.sums.iter_mut().zip(self.work.chunks_exact(n)) {
                *s = block.iter().sum();
            }
            self.filled = 0;
            self.job = Some(Job { start: self.cycle - n as u64, done: 0 });
        }
        if let Some(job) = self.job {
            self.run(job.done + 1);
        }
        self.direct.gather_next();
    }

    fn reset(&mut self) {
        self.direct.reset();
        self.drop_pending();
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

    fn swap_form(&mut self, form: &mut crate::Form) -> Result<(), SwitchError> {
        let crate::Form::Split(other) = form else {
            return Err(SwitchError::FormDiffers { engine: self.name(), other: form.strategy_name() });
        };
        self.direct.check_swap(&other.head)?;
        if (other.n, other.h) != (self.form.n, self.form.h) {
            return Err(SwitchError::LayoutDiffers);
        }
        self.flush();
        self.direct.swap_kernels(&mut other.head)?;
        std::mem::swap(&mut self.form, other);
        std::mem::swap(&mut self.form.head, &mut other.head);
        Ok(())
    }

    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        self.flush();
        self.direct.export_partial_answers(pa)
    }

    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        if load == Load::Replace {
            self.drop_pending();
        }
        self.direct.load_partial_answers(pa, load)
    }
}
