//! The tail bank: every configuration's modal tail ([`crate::tail`])
//! prepared for the cycle, and the slow states that fly them.
//!
//! A [`TailBank`] holds one *slot* per configuration of a library (a
//! configuration without a tail has an empty slot); it is made once, off the
//! cycle thread, and shared (`Arc`) by the configurations' [`crate::Kernels`],
//! so that switching compares pointers only (kernels prepared apart from
//! the same specs are compared by content, without allocating). For slot `s` with transition
//! `a_s`, input matrix `b_s` and rows `c_s,ij`, every input `j` has its own
//! slow state, advanced once per cycle after the strategy's `advance`:
//!
//! ```text
//! x_s,j ← a_s·x_s,j + b_s,j·F_j     (s the active configuration's slot)
//! x_s,j ← a_s·x_s,j                 (every other slot: free evolution)
//! T_i   = Σ_s Σ_j c_s,ij · x_s,j    (the tail's part of the next z_i)
//! ```
//!
//! `T_i` is the tail of the stored-form convolution of Eq. (3) for the next
//! cycle, `Σ_{K ≤ N−1} F_K·c·a^(N−1−K)·b = Σ_{k ≥ 1} F_{N−k}·c·a^(k−1)·b`, so
//! `respond` adds one precomputed number per output and the paper's split
//! (Eqs. 4–5) is kept. Past inputs keep finishing through the slot that
//! received them after a `continue` switch, exactly and forever; a state that
//! is exactly zero (and receives a zero input) is skipped, and `a` is used
//! row by row from its first non-zero column, so a quasi-triangular `a` (real
//! Schur form) costs about half a dense one.
//!
//! [`TailStates`] is the set of all slots' states: the engine's (inside
//! [`crate::Engine`]) and a snapshot's ([`crate::EngineState::tail`]); the
//! input history keeps *shadow* states for the `replay` switch
//! ([`crate::switch`]).

use std::sync::Arc;

use crate::switch::integrate;
use crate::tail::{ModalTail, TailError};
use crate::MAX_ORDER;

/// One configuration's tail, laid out for the cycle (module doc).
#[derive(Clone, Debug, PartialEq, Default)]
pub(crate) struct TailSlot {
    pub n: usize,
    /// `a`, `n × n`, row-major.
    pub a: Vec<f64>,
    /// First non-zero column of each row of `a`.
    pub from: Vec<usize>,
    /// `b_j` contiguous: `b[j·n + r]`.
    pub b: Vec<f64>,
    /// `(output, input)` of each row.
    pub rows: Vec<(usize, usize)>,
    /// The rows' coefficients, `rows.len() × n`.
    pub c: Vec<f64>,
    /// The highest integration order of an output with a row (how many
    /// running sums of the inputs the `replay` shadow must drive).
    pub depth: usize,
}

impl TailSlot {
    fn new(tail: &ModalTail, m: usize, order: &[u8]) -> TailSlot {
        let n = tail.n_states;
        let from = (0..n).map(|r| (0..n).find(|&c| tail.a[r * n + c] != 0.0).unwrap_or(n)).collect();
        let b = (0..m).flat_map(|j| (0..n).map(move |r| tail.b[r * m + j])).collect();
        let mut rows: Vec<_> = tail.rows.iter().collect();
        rows.sort_by_key(|r| (r.input, r.output));
        TailSlot {
            n,
            a: tail.a.clone(),
            from,
            b,
            c: rows.iter().flat_map(|r| r.c.iter().copied()).collect(),
            depth: rows.iter().map(|r| order[r.output] as usize).max().unwrap_or(0),
            rows: rows.iter().map(|r| (r.output, r.input)).collect(),
        }
    }

    /// `y ← a·y (+ b_j·u)`; `t` is scratch of `n`. Returns whether `y` is now all zero.
    fn step(&self, y: &mut [f64], j: usize, u: f64, t: &mut [f64]) -> bool {
        let n = self.n;
        for (r, tr) in t[..n].iter_mut().enumerate() {
            let row = &self.a[r * n..][..n];
            let c0 = self.from[r];
            *tr = row[c0..].iter().zip(&y[c0..]).map(|(a, x)| a * x).sum();
        }
        let b = &self.b[j * n..][..n];
        let mut zero = true;
        for ((x, &tr), &bj) in y.iter_mut().zip(&t[..n]).zip(b) {
            *x = tr + bj * u;
            zero &= *x == 0.0;
        }
        zero
    }

    /// Multiply-adds of one cycle with every input driven.
    fn multiply_adds(&self, m: usize) -> usize {
        let nnz: usize = self.from.iter().map(|&c| self.n - c).sum();
        m * (nnz + self.n) + self.rows.len() * self.n
    }
}

/// Every configuration's tail, one slot each (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct TailBank {
    n_inputs: usize,
    n_outputs: usize,
    slots: Vec<TailSlot>,
}

impl TailBank {
    /// The bank of `tails[s]` (already valid for `m` inputs and outputs of
    /// orders `order[s]`); `None` if no configuration has a tail.
    pub(crate) fn of(tails: &[(Option<&ModalTail>, &[u8])], m: usize) -> Option<Arc<TailBank>> {
        if tails.iter().all(|(t, _)| t.is_none()) {
            return None;
        }
        let slots =
            tails.iter().map(|(t, o)| t.map(|t| TailSlot::new(t, m, o)).unwrap_or_default()).collect();
        Some(Arc::new(TailBank { n_inputs: m, n_outputs: tails[0].1.len(), slots }))
    }

    /// Number of slots (configurations).
    pub fn n_slots(&self) -> usize {
        self.slots.len()
    }

    /// Slow states of slot `s` (per input).
    pub fn n_states(&self, slot: usize) -> usize {
        self.slots[slot].n
    }

    /// Multiply-adds per cycle of slot `slot` while it takes the inputs (every
    /// input driven; a slot evolving freely costs less, and nothing once its
    /// state is zero).
    pub fn multiply_adds(&self, slot: usize) -> usize {
        self.slots[slot].multiply_adds(self.n_inputs)
    }

    fn offsets(&self) -> Vec<usize> {
        let mut at = 0;
        self.slots
            .iter()
            .map(|s| {
                let o = at;
                at += s.n * self.n_inputs;
                o
            })
            .collect()
    }
}

/// Whether two banks are one: the same pointer (a library's, the usual case:
/// no work), or equal contents (kernels prepared again from the same specs;
/// compared without allocating).
pub(crate) fn same(a: &Arc<TailBank>, b: &Arc<TailBank>) -> bool {
    Arc::ptr_eq(a, b) || a == b
}

/// The tail of one configuration's kernels: the bank and its slot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TailRef {
    pub bank: Arc<TailBank>,
    pub slot: usize,
}

/// The slow states of every slot of a bank (module doc); empty without a tail.
#[derive(Clone, Debug)]
pub struct TailStates {
    bank: Option<Arc<TailBank>>,
    /// Slot `s`, input `j`: `x[offset[s] + j·n_s ..][..n_s]`.
    x: Vec<f64>,
    offset: Vec<usize>,
    /// Per (slot, input), slot-major: the state is exactly zero.
    zero: Vec<bool>,
    /// Work space of a step (`n`).
    scratch: Vec<f64>,
    /// Work space of a free run (`p·(1 + MAX_ORDER)`).
    free: Vec<f64>,
    /// Work space of a power of `a` (`2·n² + n`).
    power: Vec<f64>,
}

impl PartialEq for TailStates {
    fn eq(&self, other: &TailStates) -> bool {
        self.same_bank(other) && self.x == other.x
    }
}

impl TailStates {
    /// All zero, for `bank` (no states for `None`). Allocates.
    pub(crate) fn zeroed(bank: Option<Arc<TailBank>>) -> TailStates {
        let (offset, len, slots, n_max, p) = match &bank {
            Some(b) => {
                let n_max = b.slots.iter().map(|s| s.n).max().unwrap_or(0);
                let len = b.slots.iter().map(|s| s.n).sum::<usize>() * b.n_inputs;
                (b.offsets(), len, b.slots.len() * b.n_inputs, n_max, b.n_outputs)
            }
            None => (Vec::new(), 0, 0, 0, 0),
        };
        TailStates {
            bank,
            x: vec![0.0; len],
            offset,
            zero: vec![true; slots],
            scratch: vec![0.0; n_max],
            free: vec![0.0; p * (1 + MAX_ORDER)],
            power: vec![0.0; 2 * n_max * n_max + n_max],
        }
    }

    /// The bank these states are for.
    pub(crate) fn bank(&self) -> Option<&Arc<TailBank>> {
        self.bank.as_ref()
    }

    /// Every slow state, slot after slot, input after input.
    pub fn values(&self) -> &[f64] {
        &self.x
    }

    /// The state of `input` in `slot`.
    pub fn state(&self, slot: usize, input: usize) -> &[f64] {
        let b = self.bank.as_ref().expect("TailStates::state: no tail");
        let n = b.slots[slot].n;
        &self.x[self.offset[slot] + input * n..][..n]
    }

    pub(crate) fn same_bank(&self, other: &TailStates) -> bool {
        match (&self.bank, &other.bank) {
            (None, None) => true,
            (Some(a), Some(b)) => same(a, b),
            _ => false,
        }
    }

    /// The slot of `tail` in this bank, if the kernels belong to it.
    pub(crate) fn slot_of(&self, tail: Option<&TailRef>) -> Option<usize> {
        match (&self.bank, tail) {
            (None, None) => Some(0),
            (Some(a), Some(t)) if same(a, &t.bank) => Some(t.slot),
            _ => None,
        }
    }

    /// Back to zero. No allocation.
    pub(crate) fn clear(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
        self.zero.iter_mut().for_each(|z| *z = true);
    }

    fn mark(&mut self) {
        if let Some(bank) = &self.bank {
            for (s, slot) in bank.slots.iter().enumerate() {
                for j in 0..bank.n_inputs {
                    let x = &self.x[self.offset[s] + j * slot.n..][..slot.n];
                    self.zero[s * bank.n_inputs + j] = x.iter().all(|&v| v == 0.0);
                }
            }
        }
    }

    /// `self = other` (`op` = replace), `+= other` or `−= other`; same bank. No allocation.
    pub(crate) fn combine(&mut self, other: &TailStates, op: fn(f64, f64) -> f64) {
        for (a, &b) in self.x.iter_mut().zip(&other.x) {
            *a = op(*a, b);
        }
        self.mark();
    }

    /// One cycle: every slot evolves, the slot `active` takes the inputs `f`
    /// (none: free evolution of all). No allocation.
    pub(crate) fn step(&mut self, active: usize, f: Option<&[f64]>) {
        let Some(bank) = &self.bank else { return };
        let m = bank.n_inputs;
        for (s, slot) in bank.slots.iter().enumerate() {
            for j in 0..m {
                let u = match f {
                    Some(f) if s == active => f[j],
                    _ => 0.0,
                };
                let zero = &mut self.zero[s * m + j];
                if *zero && u == 0.0 || slot.n == 0 {
                    continue;
                }
                let y = &mut self.x[self.offset[s] + j * slot.n..][..slot.n];
                *zero = slot.step(y, j, u, &mut self.scratch);
            }
        }
    }

    /// `out_i = Σ_s Σ_j c_s,ij · x_s,j` over the outputs `i` with `select(i)` (others untouched; selected ones overwritten).
    pub(crate) fn contribution(&self, out: &mut [f64], select: impl Fn(usize) -> bool) {
        let Some(bank) = &self.bank else { return };
        let m = bank.n_inputs;
        out.iter_mut().enumerate().filter(|(i, _)| select(*i)).for_each(|(_, v)| *v = 0.0);
        for (s, slot) in bank.slots.iter().enumerate() {
            let n = slot.n;
            for (&(o, j), c) in slot.rows.iter().zip(slot.c.chunks_exact(n.max(1))) {
                if self.zero[s * m + j] || !select(o) {
                    continue;
                }
                let x = &self.x[self.offset[s] + j * n..][..n];
                out[o] += c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>();
            }
        }
    }

    /// Carries the states `cycles` cycles on with every input zero and adds
    /// what the tail gives the integrated outputs meanwhile to `integrators`
    /// (superposed: the caller has run the partial answers through them).
    /// Without integrated outputs with a tail, `x ← a^cycles·x` by repeated
    /// squaring, O(log cycles × n³); with them, O(cycles × tail cost) until
    /// every state is zero. No allocation.
    pub(crate) fn advance_free(&mut self, cycles: u64, order: &[u8], integrators: &mut [[f64; MAX_ORDER]]) {
        let Some(bank) = self.bank.clone() else { return };
        let p = order.len();
        let integrated = |i: usize| order[i] > 0;
        let has_integrated = bank.slots.iter().any(|s| s.rows.iter().any(|&(o, _)| integrated(o)));
        if !has_integrated && cycles > 8 {
            self.power_free(&bank, cycles);
            return;
        }
        // Moving the work space out and back allocates nothing.
        let mut free = std::mem::take(&mut self.free);
        let (zt, acc) = free.split_at_mut(p);
        acc.iter_mut().for_each(|v| *v = 0.0);
        let mut done = 0u64;
        while done < cycles && !self.zero.iter().all(|&z| z) {
            if has_integrated {
                self.contribution(zt, integrated);
                for (i, a) in acc.chunks_exact_mut(MAX_ORDER).enumerate().filter(|(i, _)| integrated(*i)) {
                    let mut s = [0.0; MAX_ORDER];
                    s.copy_from_slice(a);
                    integrate(&mut s, order[i] as usize, zt[i]);
                    a.copy_from_slice(&s);
                }
            }
            self.step(usize::MAX, None);
            done += 1;
        }
        if has_integrated {
            for (i, a) in acc.chunks_exact(MAX_ORDER).enumerate().filter(|(i, _)| integrated(*i)) {
                let mut s = [0.0; MAX_ORDER];
                s.copy_from_slice(a);
                run_idle(&mut s, order[i] as usize, (cycles - done) as f64);
                for (x, y) in integrators[i].iter_mut().zip(s) {
                    *x += y;
                }
            }
        }
        self.free = free;
    }

    /// `x ← a^cycles·x` for every non-zero state, by repeated squaring. No allocation.
    fn power_free(&mut self, bank: &TailBank, cycles: u64) {
        let m = bank.n_inputs;
        for (s, slot) in bank.slots.iter().enumerate() {
            let n = slot.n;
            if n == 0 || (0..m).all(|j| self.zero[s * m + j]) {
                continue;
            }
            let (pw, rest) = self.power.split_at_mut(n * n);
            let (sq, t) = rest.split_at_mut(n * n);
            pw.copy_from_slice(&slot.a);
            let mut k = cycles;
            loop {
                if k & 1 == 1 {
                    for j in (0..m).filter(|&j| !self.zero[s * m + j]) {
                        let x = &mut self.x[self.offset[s] + j * n..][..n];
                        for (r, tr) in t[..n].iter_mut().enumerate() {
                            *tr = pw[r * n..][..n].iter().zip(x.iter()).map(|(a, x)| a * x).sum();
                        }
                        x.copy_from_slice(&t[..n]);
                    }
                }
                k >>= 1;
                if k == 0 {
                    break;
                }
                for r in 0..n {
                    for c in 0..n {
                        sq[r * n + c] = (0..n).map(|l| pw[r * n + l] * pw[l * n + c]).sum();
                    }
                }
                pw.copy_from_slice(sq);
            }
        }
        self.mark();
    }
}

/// Integrator states after `n` cycles of `z = 0`: `A0` stays, `A1 += n·A0`,
/// `A2 += n·A1 + n(n+1)/2·A0`.
pub(crate) fn run_idle(acc: &mut [f64; MAX_ORDER], order: usize, n: f64) {
    let [a0, a1, a2] = *acc;
    let next = [a0, a1 + n * a0, a2 + n * a1 + 0.5 * n * (n + 1.0) * a0];
    acc[..order].copy_from_slice(&next[..order]);
}

/// The `replay` switch's memory of the inputs that left the input history's
/// window: for every slot `s`, every depth `q ≤ depth_s` and every input `j`,
/// the slow state driven by the `q`-fold running sum of the input,
/// `y_q,j(T) = Σ_{K<T} a^(T−1−K)·b_j·(C^q F_j)_K`, at the window's oldest
/// cycle `T` ([`crate::switch`]).
#[derive(Clone, Debug)]
pub(crate) struct Shadow {
    bank: Arc<TailBank>,
    /// Slot `s`: `y[offset[s] + (q·m + j)·n ..][..n]`.
    y: Vec<f64>,
    offset: Vec<usize>,
    scratch: Vec<f64>,
}

impl Shadow {
    pub fn new(bank: Arc<TailBank>) -> Shadow {
        let m = bank.n_inputs;
        let mut offset = Vec::with_capacity(bank.slots.len());
        let mut at = 0;
        for s in &bank.slots {
            offset.push(at);
            at += (1 + s.depth) * m * s.n;
        }
        let n_max = bank.slots.iter().map(|s| s.n).max().unwrap_or(0);
        Shadow { y: vec![0.0; at], offset, scratch: vec![0.0; n_max], bank }
    }

    pub fn bank(&self) -> &Arc<TailBank> {
        &self.bank
    }

    /// Folds the cycle leaving the window: `row[j] = [F, C F, C² F, C³ F]` of input `j`. No allocation.
    pub fn fold(&mut self, row: &[[f64; 1 + MAX_ORDER]]) {
        let m = self.bank.n_inputs;
        for (s, slot) in self.bank.slots.iter().enumerate() {
            for q in 0..=slot.depth {
                for (j, r) in row.iter().enumerate() {
                    let y = &mut self.y[self.offset[s] + (q * m + j) * slot.n..][..slot.n];
                    slot.step(y, j, r[q], &mut self.scratch);
                }
            }
        }
    }

    pub fn reset(&mut self) {
        self.y.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The replayed tail of `slot` at the boundary before cycle `at`, from
    /// the shadow at cycle `from` and the samples `sample(j, K)` of the
    /// cycles `from ≤ K < at`: the slow states (into `states`) and the
    /// integrated outputs' share of the integrator states,
    /// `A_i[l] += Σ_j c_ij·y_{l+1},j(at − 1)` (switch module doc). Allocates.
    pub fn replay(
        &self,
        slot: usize,
        (from, at): (u64, u64),
        sample: impl Fn(usize, u64) -> [f64; 1 + MAX_ORDER],
        order: &[u8],
        states: &mut TailStates,
        integrators: &mut [[f64; MAX_ORDER]],
    ) {
        let (m, t) = (self.bank.n_inputs, &self.bank.slots[slot]);
        let mut scratch = vec![0.0; t.n];
        for q in 0..=t.depth {
            let end = if q == 0 { at } else { at.saturating_sub(1) };
            for j in 0..m {
                let mut y = self.y[self.offset[slot] + (q * m + j) * t.n..][..t.n].to_vec();
                for k in from..end {
                    t.step(&mut y, j, sample(j, k)[q], &mut scratch);
                }
                if q == 0 {
                    let at = states.offset[slot] + j * t.n;
                    states.x[at..at + t.n].copy_from_slice(&y);
                    continue;
                }
                for (&(o, _), c) in t.rows.iter().zip(t.c.chunks_exact(t.n)).filter(|((_, i), _)| *i == j) {
                    if order[o] as usize >= q {
                        integrators[o][q - 1] += c.iter().zip(&y).map(|(c, y)| c * y).sum::<f64>();
                    }
                }
            }
        }
        states.mark();
    }
}

/// Raises a tail row of an output by one integration order (see
/// [`crate::EngineSpec::raised_to`]): with `w = c·a⁻¹` the differenced kernel
/// is `Δv[k] = Δh[k] + [k ≥ 1]·(c − w)·a^(k−1)·b + [k = 1]·w·b`, since
/// `c·a^(k−1)·b − c·a^(k−2)·b = c(I − a⁻¹)·a^(k−1)·b`. Returns `w·b_j` (the
/// tap to add to `Δh[1]`) and makes `c` the new row. `a_inv` is `a⁻¹`, row-major.
pub(crate) fn raise_row(c: &mut [f64], a_inv: &[f64], b: &[f64], m: usize, j: usize) -> f64 {
    let n = c.len();
    let w: Vec<f64> = (0..n).map(|col| (0..n).map(|r| c[r] * a_inv[r * n + col]).sum()).collect();
    for (c, w) in c.iter_mut().zip(&w) {
        *c -= w;
    }
    (0..n).map(|r| w[r] * b[r * m + j]).sum()
}

/// `a⁻¹` (row-major) of a tail's transition, or why it cannot be raised.
pub(crate) fn inverse_transition(tail: &ModalTail) -> Result<Vec<f64>, TailError> {
    let n = tail.n_states;
    let a = nalgebra::DMatrix::from_row_slice(n, n, &tail.a);
    let singular = || TailError::SingularTransition { n };
    let inv = a.clone().try_inverse().ok_or_else(singular)?;
    // A transition e^{A·dt} is well conditioned; refuse one whose inverse is not trustworthy.
    let residual = (&a * &inv - nalgebra::DMatrix::identity(n, n)).amax();
    if !residual.is_finite() || residual > 1e-9 {
        return Err(singular());
    }
    Ok(inv.transpose().as_slice().to_vec())
}
