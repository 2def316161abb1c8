//! The direct form: the paper's partial-answer array (Eqs. 4–5).
//!
//! Each output `i` owns one partial-answer ring `PA_i` of capacity `C_i` (at
//! least its longest kernel): the contributions of all its inputs superpose in
//! the same ring. With `h_i` the ring's head (the slot of the current cycle):
//!
//! * `respond`: `z_i = PA_i[h_i] + Σ_j v_ij[0]·F_j` — one multiply-add per pair;
//! * `advance`: clear slot `h_i`, move `h_i ← (h_i + 1) mod C_i` (the shift of
//!   Eq. 5 as an index, not a copy), then `PA_i[(h_i + k − 1) mod C_i] +=
//!   v_ij[k]·F_j` for `k = 1 … L_ij − 1`: the slot for cycle `N + k`. The run
//!   is two contiguous pieces either side of the wrap.
//!
//! `L_ij ≤ C_i` guarantees a slot is never written for two different cycles:
//! the farthest, cycle `N + L_ij − 1`, is `C_i − 1 ≥ L_ij − 1` slots ahead.
//!
//! ## Layout for speed (measured, see BENCHMARKS.md)
//!
//! * `advance` folds the pairs of one output in groups of four,
//!   `PA[s] += w_1[k]·F_1 + … + w_4[k]·F_4`, so each ring is read and written
//!   once per group rather than once per pair; inputs that are exactly zero
//!   are skipped. The loops are plain slices and auto-vectorise.
//! * `respond` reads only packed arrays: the next partial answer of every
//!   output (gathered at the end of `advance`) and the first taps with their
//!   channel indices, which `advance` touches last so they are in cache;
//!   each output's sum is kept in a register (one dependency chain per
//!   output, not a store and reload per pair).

use crate::switch::{PartialAnswers, SwitchError};
use crate::{EngineSpec, Kernels, Strategy};

/// How partial answers are loaded into the rings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// The rings become the given partial answers.
    Replace,
    /// The given partial answers are added (superposition).
    Add,
}

/// Pairs folded together in one pass over a ring.
pub(crate) const FUSE: usize = 4;

/// `ring[(head + t) mod C] += Σ_g f_g·w_g[t]` for every tap `t` of every
/// `(w_g, f_g)` in `group`: the taps all members share in one pass, the longer
/// members' tails one by one.
pub(crate) fn fold_group(ring: &mut [f64], head: usize, group: &[(&[f64], f64)]) {
    let common = group.iter().map(|(w, _)| w.len()).min().unwrap_or(0);
    match group.len() {
        0 => return,
        1 => fold_range::<1>(ring, head, group, 0, common),
        2 => fold_range::<2>(ring, head, group, 0, common),
        3 => fold_range::<3>(ring, head, group, 0, common),
        4 => fold_range::<4>(ring, head, group, 0, common),
        _ => {
            group.chunks(4).for_each(|g| fold_group(ring, head, g));
            return;
        }
    }
    for member in group.iter().filter(|(w, _)| w.len() > common) {
        fold_range::<1>(ring, head, std::slice::from_ref(member), common, member.0.len());
    }
}

/// Taps `t0 ≤ t < t1` of the first `N` members of `group` into slots
/// `(head + t) mod C`: two contiguous runs either side of the wrap.
#[inline(always)]
fn fold_range<const N: usize>(ring: &mut [f64], head: usize, group: &[(&[f64], f64)], t0: usize, t1: usize) {
    let wrap = ring.len() - head;
    let end = t1.min(wrap);
    if t0 < end {
        fold::<N>(&mut ring[head + t0..head + end], group, t0);
    }
    let start = t0.max(wrap);
    if start < t1 {
        fold::<N>(&mut ring[start - wrap..t1 - wrap], group, start);
    }
}

/// `dst[t] += Σ_{g<N} f_g·w_g[from + t]`: the inner loop, unrolled over the group.
#[inline(always)]
fn fold<const N: usize>(dst: &mut [f64], group: &[(&[f64], f64)], from: usize) {
    let n = dst.len();
    let w: [&[f64]; N] = std::array::from_fn(|g| &group[g].0[from..from + n]);
    let f: [f64; N] = std::array::from_fn(|g| group[g].1);
    for (t, d) in dst.iter_mut().enumerate() {
        let mut sum = w[0][t] * f[0];
        for g in 1..N {
            sum += w[g][t] * f[g];
        }
        *d += sum;
    }
}

/// The partial-answer algorithm, one ring per output.
pub struct DirectForm {
    kernels: Kernels,
    /// The rings, stored as runs; slot `s` of output `i` is `rings.output(i)[s]`.
    rings: PartialAnswers,
    head: Vec<usize>,
    /// `PA_i[h_i]` of every output, gathered at the end of `advance`, so that
    /// `respond` reads one short array instead of `p` rings.
    next: Vec<f64>,
    f: Vec<f64>,
}

impl DirectForm {
    /// Builds the strategy; `spec` must be valid ([`EngineSpec::validate`]).
    pub fn new(spec: &EngineSpec) -> DirectForm {
        DirectForm::from_kernels(Kernels::from_valid(spec))
    }

    /// Builds the strategy around prepared kernels; the rings take their capacities.
    pub fn from_kernels(kernels: Kernels) -> DirectForm {
        DirectForm {
            rings: PartialAnswers::zeroed(&kernels.capacity),
            head: vec![0; kernels.n_outputs()],
            next: vec![0.0; kernels.n_outputs()],
            f: vec![0.0; kernels.n_inputs],
            kernels,
        }
    }

    /// The kernels being flown.
    pub fn kernels(&self) -> &Kernels {
        &self.kernels
    }

    /// The rings and their heads (the slot of the next cycle), for a
    /// strategy that adds its own contributions into them.
    pub(crate) fn rings_mut(&mut self) -> (&mut PartialAnswers, &[usize]) {
        (&mut self.rings, &self.head)
    }

    /// The inputs of the last `respond`.
    pub(crate) fn inputs(&self) -> &[f64] {
        &self.f
    }

    /// `advance` without the final gather: clears the slot just used, moves
    /// every head on and folds the taps `1 … L − 1`.
    pub(crate) fn fold_advance(&mut self) {
        let k = &self.kernels;
        for (i, head) in self.head.iter_mut().enumerate() {
            // The shift of Eq. (5): clear the slot just used and move the head on.
            let ring = self.rings.output_mut(i);
            ring[*head] = 0.0;
            *head = (*head + 1) % ring.len();
            // Fold the output's pairs in groups of up to FUSE, so the ring is
            // read and written once per group; zero inputs cost nothing.
            let mut group: [(&[f64], f64); FUSE] = [(&[], 0.0); FUSE];
            let mut n = 0;
            for p in &k.pairs[k.by_output[i]..k.by_output[i + 1]] {
                let fj = self.f[p.input];
                if fj == 0.0 || p.len < 2 {
                    continue;
                }
                group[n] = (&k.taps[p.start + 1..p.start + p.len], fj);
                n += 1;
                if n == FUSE {
                    fold_group(ring, *head, &group);
                    n = 0;
                }
            }
            fold_group(ring, *head, &group[..n]);
        }
    }

    /// Checks that `kernels` can replace the kernels flown (same channels and
    /// orders, every kernel within the rings).
    pub(crate) fn check_swap(&self, kernels: &Kernels) -> Result<(), SwitchError> {
        let own = &self.kernels;
        if kernels.n_inputs != own.n_inputs {
            return Err(SwitchError::Channels {
                what: "inputs",
                engine: own.n_inputs,
                other: kernels.n_inputs,
            });
        }
        if kernels.n_outputs() != own.n_outputs() {
            return Err(SwitchError::Channels {
                what: "outputs",
                engine: own.n_outputs(),
                other: kernels.n_outputs(),
            });
        }
        if let Some(output) = own.order.iter().zip(&kernels.order).position(|(a, b)| a != b) {
            return Err(SwitchError::OrderDiffers {
                output,
                engine: own.order[output],
                other: kernels.order[output],
            });
        }
        let capacity = self.rings.capacity();
        if let Some(output) = kernels.longest.iter().zip(capacity).position(|(l, c)| l > c) {
            return Err(SwitchError::TooLong {
                output,
                length: kernels.longest[output],
                capacity: capacity[output],
            });
        }
        Ok(())
    }

    pub(crate) fn gather_next(&mut self) {
        for (i, (next, &head)) in self.next.iter_mut().zip(&self.head).enumerate() {
            *next = self.rings.output(i)[head];
        }
        // Touch what the next `respond` reads, so that it finds it in cache
        // rather than behind the taps `advance` has just streamed through.
        let touched = self.kernels.first.iter().fold(0.0, |s, t| s + t.w0);
        std::hint::black_box(touched);
    }
}

impl Strategy for DirectForm {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        self.f.copy_from_slice(f);
        // Output by output (the first taps are output-major), summed in a
        // register: adding into `z[output]` tap by tap made every multiply-add
        // wait for the store of the one before (BENCHMARKS.md, `respond`).
        let k = &self.kernels;
        for ((zi, &next), range) in z.iter_mut().zip(&self.next).zip(k.by_output.windows(2)) {
            let mut sum = next;
            for t in &k.first[range[0]..range[1]] {
                sum += t.w0 * f[t.input as usize];
            }
            *zi = sum;
        }
    }

    fn advance(&mut self) {
        self.fold_advance();
        self.gather_next();
    }

    fn reset(&mut self) {
        self.rings.values_mut().iter_mut().for_each(|v| *v = 0.0);
        self.head.iter_mut().for_each(|h| *h = 0);
        self.next.iter_mut().for_each(|v| *v = 0.0);
        self.f.iter_mut().for_each(|v| *v = 0.0);
    }

    fn name(&self) -> &'static str {
        "direct"
    }

    fn ring_capacity(&self) -> &[usize] {
        self.rings.capacity()
    }

    fn swap_kernels(&mut self, kernels: &mut Kernels) -> Result<(), SwitchError> {
        self.check_swap(kernels)?;
        std::mem::swap(&mut self.kernels, kernels);
        Ok(())
    }

    fn swap_form(&mut self, form: &mut crate::Form) -> Result<(), SwitchError> {
        match form {
            crate::Form::Direct(kernels) => self.swap_kernels(kernels),
            other => Err(SwitchError::FormDiffers { engine: self.name(), other: other.strategy_name() }),
        }
    }

    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        self.rings.check_shape(pa.capacity())?;
        for (i, &head) in self.head.iter().enumerate() {
            let (ring, out) = (self.rings.output(i), pa.output_mut(i));
            let n = ring.len() - head;
            out[..n].copy_from_slice(&ring[head..]);
            out[n..].copy_from_slice(&ring[..head]);
        }
        Ok(())
    }

    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        self.rings.check_shape(pa.capacity())?;
        for (i, &head) in self.head.iter().enumerate() {
            let (ring, src) = (self.rings.output_mut(i), pa.output(i));
            let n = ring.len() - head;
            let (before, after) = ring.split_at_mut(head);
            for (dst, &v) in after.iter_mut().zip(&src[..n]).chain(before.iter_mut().zip(&src[n..])) {
                match load {
                    Load::Replace => *dst = v,
                    Load::Add => *dst += v,
                }
            }
        }
        self.gather_next();
        Ok(())
    }
}
