//! Batch convolution by block FFT (overlap-add), for `convo simulate`: the
//! same outputs as flying the engine cycle by cycle (Eq. 3, then the output
//! integrators), to rounding, at a fraction of the cost when kernels are
//! long — and streamed, so a record of any length needs memory for one block.
//!
//! With `L` the longest stored-form kernel, the transform length is
//! `n = 2^⌈log₂ 4L⌉` (no longer than the record's own length plus `L` when
//! that is known), and the record is cut into blocks of `n − L + 1` cycles.
//! Per block: one forward transform per input, the products `Σ_j X_j·V_ij`
//! summed per output in the frequency domain, one inverse transform per
//! output, added into the pending stored-form outputs `z` from the block's
//! first cycle on (overlap-add: a block's response reaches `L − 1` cycles
//! past it). Once a block is in, its own cycles are complete: they are
//! summed `r` times (an output of order `r`) and handed out, and the overlap
//! moves to the front of the pending buffer for the next block. The kernels'
//! spectra are made once.
//!
//! A modal tail ([`crate::tail`]) is run beside, cycle by cycle, as the
//! engine runs it ([`crate::bank`]): its share of each cycle's `z` is added
//! before the integrators, then the cycle's inputs are folded into the slow
//! states (`O(N·tail cost)`).
//!
//! Cost: `O((m + p)·N·log n + pairs·N)` for `N` cycles, against
//! `O(N·Σ L)` cycle by cycle; memory `O((m + p)·n + pairs·n)` whatever `N`.
//! Rounding: each output's error is of order `ε·log₂n·Σ|v|·max|F|` before
//! the integrators.

use crate::bank::TailStates;
use crate::fft::{multiply_add, Complex64, RealFft};
use crate::switch::integrate;
use crate::{Kernels, MAX_ORDER};

/// A streaming block-FFT convolution of a set's kernels: give it the inputs
/// a block at a time ([`push`](Self::push)), get the outputs of those cycles.
pub struct BlockConvolver {
    m: usize,
    p: usize,
    /// Rows per block (`n − L + 1`).
    block: usize,
    fft: RealFft,
    spectra: Vec<Vec<Complex64>>,
    /// Per pair: its input.
    pair_input: Vec<usize>,
    /// Per output: its pairs, `by_output[i]..by_output[i + 1]`.
    by_output: Vec<usize>,
    longest: Vec<usize>,
    order: Vec<u8>,
    x: Vec<Complex64>,
    real: Vec<f64>,
    sum: Vec<Complex64>,
    /// Stored-form outputs still collecting overlap: `n` rows of `p`.
    pending: Vec<f64>,
    acc: Vec<[f64; MAX_ORDER]>,
    /// The modal tail's states (its slot takes the inputs) and its share of a cycle.
    tail: TailStates,
    tail_slot: usize,
    tail_z: Vec<f64>,
}

impl BlockConvolver {
    /// A convolver for `kernels`; `cycles`, if known, keeps the transform no
    /// longer than a record that short needs.
    pub fn new(kernels: &Kernels, cycles: Option<usize>) -> BlockConvolver {
        let (m, p) = (kernels.n_inputs, kernels.n_outputs());
        let longest = kernels.longest.iter().copied().max().unwrap_or(0).max(1);
        let mut n = (4 * longest).next_power_of_two();
        if let Some(c) = cycles {
            n = n.min((c + longest).next_power_of_two());
        }
        let n = n.max(2).max(longest.next_power_of_two());
        let block = n - longest + 1;
        let mut fft = RealFft::new(n);
        let scale = 1.0 / n as f64;
        let spectra = kernels.iter().map(|(_, _, v)| fft.spectrum_of(v, scale)).collect();
        let bins = fft.bins();
        BlockConvolver {
            m,
            p,
            block,
            spectra,
            pair_input: kernels.pairs.iter().map(|q| q.input).collect(),
            by_output: kernels.by_output.clone(),
            longest: kernels.longest.clone(),
            order: kernels.order.clone(),
            x: vec![Complex64::new(0.0, 0.0); m * bins],
            real: vec![0.0; n],
            sum: vec![Complex64::new(0.0, 0.0); bins],
            pending: vec![0.0; n * p],
            acc: vec![[0.0; MAX_ORDER]; p],
            fft,
            tail: TailStates::zeroed(kernels.tail.as_ref().map(|t| t.bank.clone())),
            tail_slot: kernels.tail.as_ref().map_or(0, |t| t.slot),
            tail_z: vec![0.0; p],
        }
    }

    /// The most cycles one [`push`](Self::push) takes.
    pub fn block_len(&self) -> usize {
        self.block
    }

    /// Convolves the next `f.len() / m` cycles of input (row-major, at most
    /// [`block_len`](Self::block_len) rows) and appends their outputs
    /// `G_N` (row-major, `p` per cycle) to `out`.
    ///
    /// # Panics
    /// If `f` is not whole rows of `m` inputs or is longer than a block (a
    /// programming error).
    pub fn push(&mut self, f: &[f64], out: &mut Vec<f64>) {
        let (m, p) = (self.m, self.p);
        let len = f.len().checked_div(m).unwrap_or(0);
        assert!(
            m > 0 && f.len() == len * m && len <= self.block,
            "BlockConvolver::push: whole rows, one block"
        );
        if len == 0 {
            return;
        }
        let bins = self.fft.bins();
        for j in 0..m {
            self.real.iter_mut().for_each(|v| *v = 0.0);
            for (t, r) in self.real[..len].iter_mut().enumerate() {
                *r = f[t * m + j];
            }
            self.fft.forward(&mut self.real, &mut self.x[j * bins..(j + 1) * bins]);
        }
        for i in 0..p {
            let pairs = self.by_output[i]..self.by_output[i + 1];
            if pairs.is_empty() {
                continue;
            }
            self.sum.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            for q in pairs {
                let j = self.pair_input[q];
                multiply_add(&mut self.sum, &self.x[j * bins..(j + 1) * bins], &self.spectra[q]);
            }
            self.fft.inverse(&mut self.sum, &mut self.real);
            let reach = (len + self.longest[i]).saturating_sub(1);
            for (t, v) in self.real[..reach].iter().enumerate() {
                self.pending[t * p + i] += v;
            }
        }
        for (row, f) in self.pending[..len * p].chunks_exact_mut(p).zip(f.chunks_exact(m)) {
            if self.tail.bank().is_some() {
                self.tail.contribution(&mut self.tail_z, |_| true);
                row.iter_mut().zip(&self.tail_z).for_each(|(z, t)| *z += t);
                self.tail.step(self.tail_slot, Some(f));
            }
            for (i, z) in row.iter().enumerate() {
                out.push(integrate(&mut self.acc[i], self.order[i] as usize, *z));
            }
        }
        self.pending.copy_within(len * p.., 0);
        let n = self.pending.len();
        self.pending[n - len * p..].iter_mut().for_each(|v| *v = 0.0);
    }
}

/// The outputs `G_N` (row-major, `p` per cycle) for the inputs `f`
/// (row-major, `m` per cycle) from trim: [`BlockConvolver`] over the whole
/// record.
///
/// # Panics
/// If `f.len()` is not a multiple of the number of inputs (a programming error).
pub fn convolve(kernels: &Kernels, f: &[f64]) -> Vec<f64> {
    let (m, p) = (kernels.n_inputs, kernels.n_outputs());
    assert!(m > 0 && f.len().is_multiple_of(m), "batch::convolve: rows of {m} inputs");
    let cycles = f.len() / m;
    let mut z = Vec::with_capacity(cycles * p);
    let mut convolver = BlockConvolver::new(kernels, Some(cycles));
    for block in f.chunks(convolver.block_len() * m) {
        convolver.push(block, &mut z);
    }
    z
}
