//! The real FFT of [`super::RealFft`] cut into stages, so that a cycle-time
//! schedule can spread one large transform over several cycles
//! ([`crate::partitioned`]).
//!
//! ## The math
//!
//! An `n`-point real sequence `x` is packed into the `N = n/2`-point complex
//! sequence `z[t] = x[2t] + i·x[2t+1]`, whose transform `Z` gives the real
//! transform by the *split*: with `E[k] = (Z[k] + Z̄[N−k])/2` and
//! `O[k] = −i·(Z[k] − Z̄[N−k])/2` the transforms of the even and odd samples
//! (`Z[N] ≡ Z[0]`),
//!
//! ```text
//! X[k]   = E[k] + W_n^k·O[k]            W_n = e^{−2πi/n},  k = 0 … N/2
//! X[N−k] = conj(E[k] − W_n^k·O[k])
//! ```
//!
//! The complex transform is done by `s` radix-2 steps of decimation in time
//! over `R = 2^s` *leaves* of `M = N/R` points, each a rustfft transform: leaf
//! `p` transforms `z[R·t + r]`, `t < M`, with `r` the `s`-bit reversal of `p`,
//! into positions `p·M … (p+1)·M` of a work array, and step `σ = 0 … s−1`
//! combines pairs of neighbouring sub-transforms of `h = 2^σ·M` points,
//!
//! ```text
//! Y[g + q]     ← Y[g + q] + W_{2h}^q·Y[g + h + q]
//! Y[g + h + q] ← Y[g + q] − W_{2h}^q·Y[g + h + q]          q < h
//! ```
//!
//! `N/2` butterflies per step, so that after step `s−1` the work array holds
//! `Z` in natural order. The inverse runs the same in reverse and conjugated
//! (decimation in frequency): the pre-split
//! `Z′[k] = (X[k] + X̄[N−k]) + i·(X[k] − X̄[N−k])·W̄_n^k` (and
//! `Z′[N−k] = conj(X[k] + X̄[N−k]) + i·conj((X[k] − X̄[N−k])·W̄_n^k)`), the
//! steps `s−1 … 0` as `Y[g+q] ← a + b`, `Y[g+h+q] ← (a − b)·W̄_{2h}^q`, then
//! the inverse leaves, whose outputs are `z[R·t + r] = x[2(Rt+r)] + i·x[2(Rt+r)+1]`.
//! Both directions have [`super::RealFft`]'s conventions (the inverse is
//! unnormalised, `n·IFFT`, and takes the imaginary parts of the first and
//! last bins as zero) and agree with it to rounding (tests).
//!
//! ## Stages and their costs
//!
//! A transform is a list of [`Stage`]s: the `R` leaves, each step's
//! butterflies and the split in ranges of about a leaf's cost, so that no
//! stage costs much more than `1/R` of the whole. Each has an estimated cost
//! ([`StagedRealFft::cost`]) in the unit of the partitioned schedule, where a
//! whole `n`-point transform with its copies costs `n·log₂n + 2n`. The plan
//! (the leaves' rustfft plans and the twiddles) is immutable and shared; the
//! stages work in buffers the caller keeps (the `N`-point work array, the
//! leaves' scratch), so nothing allocates once they are made.

use std::f64::consts::PI;
use std::ops::Range;
use std::sync::Arc;

use rustfft::Fft;

use super::Complex64;

/// One piece of a staged transform (module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Leaf `p`: forward, the packed inputs gathered and transformed into
    /// block `p` of the work array; inverse, block `p` transformed and its
    /// outputs scattered into the real sequence.
    Leaf(usize),
    /// Butterflies `butterflies` (of `N/2`) of radix-2 step `step`.
    Combine { step: usize, butterflies: Range<usize> },
    /// The split for bins `k` in `bins` (of `0 … N/2`) and their mirrors `N − k`.
    Split(Range<usize>),
}

/// A real transform of `n` points in stages (module doc): a plan, shared by clones.
#[derive(Clone)]
pub struct StagedRealFft {
    n: usize,
    steps: usize,
    leaf: usize,
    leaf_forward: Arc<dyn Fft<f64>>,
    leaf_inverse: Arc<dyn Fft<f64>>,
    /// Step `σ`'s twiddles `W_{2h}^q`, `q < h = 2^σ·M`, at `h − M … 2h − M`
    /// (contiguous per step, so that the butterflies stream them).
    combine: Arc<[Complex64]>,
    /// `W_n^k`, `k ≤ N/2`: the split's twiddles.
    split: Arc<[Complex64]>,
    /// Ranges per combine step and per split.
    parts: usize,
}

impl std::fmt::Debug for StagedRealFft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StagedRealFft").field("n", &self.n).field("steps", &self.steps).finish()
    }
}

/// Estimated cost of a butterfly and of one bin pair of the split, in the
/// unit where an `n`-point transform costs `n·log₂n + 2n` (measured against
/// rustfft's leaves on the development machine: `benches/partitioned.rs`).
const BUTTERFLY_COST: f64 = 8.0;
const SPLIT_COST: f64 = 16.0;

fn twiddle(k: usize, n: usize) -> Complex64 {
    let a = -2.0 * PI * k as f64 / n as f64;
    Complex64::new(a.cos(), a.sin())
}

impl StagedRealFft {
    /// The largest number of radix-2 steps for `n` points: leaves of at least 8 points.
    pub fn max_steps(n: usize) -> usize {
        let half = n / 2;
        if half < 16 {
            0
        } else {
            (half / 8).trailing_zeros() as usize
        }
    }

    /// Plans `n` points (a power of two, at least 4) in `steps` radix-2
    /// steps (at most [`StagedRealFft::max_steps`]); allocates, off the cycle thread.
    ///
    /// # Panics
    /// If `n` is not a power of two of at least 4, or `steps` is too many (a programming error).
    pub fn new(n: usize, steps: usize) -> StagedRealFft {
        assert!(n.is_power_of_two() && n >= 4, "a staged FFT of {n} points");
        assert!(steps <= Self::max_steps(n), "{steps} steps for {n} points");
        let half = n / 2;
        let leaf = half >> steps;
        let mut planner = rustfft::FftPlanner::<f64>::new();
        let combine: Arc<[Complex64]> =
            (0..steps).flat_map(|s| (0..leaf << s).map(move |q| twiddle(q, 2 * (leaf << s)))).collect();
        let split: Arc<[Complex64]> = (0..=half / 2).map(|k| twiddle(k, n)).collect();
        let mut fft = StagedRealFft {
            n,
            steps,
            leaf,
            leaf_forward: planner.plan_fft_forward(leaf),
            leaf_inverse: planner.plan_fft_inverse(leaf),
            combine,
            split,
            parts: 1,
        };
        // As few ranges per pass as keep each within a leaf's cost.
        let leaf_cost = fft.cost(&Stage::Leaf(0));
        let pass = (half / 2) as f64 * BUTTERFLY_COST.max(SPLIT_COST);
        fft.parts = ((pass / leaf_cost).ceil() as usize).clamp(1, half / 2);
        fft
    }

    /// The transform length `n`.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a transform has at least four points).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The radix-2 steps `s` (`2^s` leaves).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The length of the leaves' scratch the stages need.
    pub fn scratch_len(&self) -> usize {
        self.leaf_forward.get_inplace_scratch_len().max(self.leaf_inverse.get_inplace_scratch_len())
    }

    fn ranges(&self, len: usize) -> impl Iterator<Item = Range<usize>> + '_ {
        let parts = self.parts.min(len);
        (0..parts).map(move |i| i * len / parts..(i + 1) * len / parts)
    }

    /// The forward transform's stages in order: leaves, steps, split.
    pub fn forward_stages(&self) -> Vec<Stage> {
        let half = self.n / 2;
        let mut stages: Vec<Stage> = (0..1 << self.steps).map(Stage::Leaf).collect();
        for step in 0..self.steps {
            stages.extend(self.ranges(half / 2).map(|b| Stage::Combine { step, butterflies: b }));
        }
        stages.extend(self.ranges(half / 2 + 1).map(Stage::Split));
        stages
    }

    /// The inverse transform's stages in order: split, steps from the last, leaves.
    pub fn inverse_stages(&self) -> Vec<Stage> {
        let half = self.n / 2;
        let mut stages: Vec<Stage> = self.ranges(half / 2 + 1).map(Stage::Split).collect();
        for step in (0..self.steps).rev() {
            stages.extend(self.ranges(half / 2).map(|b| Stage::Combine { step, butterflies: b }));
        }
        stages.extend((0..1 << self.steps).map(Stage::Leaf));
        stages
    }

    /// The estimated cost of a stage (module doc): a leaf of `M` complex
    /// points as a `2M`-point real transform with its copies, a butterfly
    /// and a bin pair of the split by constants measured against it.
    pub fn cost(&self, stage: &Stage) -> f64 {
        match stage {
            Stage::Leaf(_) => {
                let m = self.leaf as f64;
                2.0 * m * m.log2().max(1.0) + 4.0 * m
            }
            Stage::Combine { butterflies, .. } => BUTTERFLY_COST * butterflies.len() as f64,
            Stage::Split(bins) => SPLIT_COST * bins.len() as f64,
        }
    }

    fn bit_reverse(&self, p: usize) -> usize {
        if self.steps == 0 {
            0
        } else {
            p.reverse_bits() >> (usize::BITS as usize - self.steps)
        }
    }

    /// Runs forward `stage`. The real input is `x` at positions
    /// `at … at + x.len()` of the `n` points, zero elsewhere; `work` (`N`)
    /// carries the complex transform between stages; `spectrum` (`N + 1`)
    /// receives the bins at the split; `scratch` is [`Self::scratch_len`] long.
    ///
    /// # Panics
    /// If the buffers are not so sized (a programming error).
    pub fn forward_stage(
        &self,
        stage: &Stage,
        x: &[f64],
        at: usize,
        work: &mut [Complex64],
        spectrum: &mut [Complex64],
        scratch: &mut [Complex64],
    ) {
        let half = self.n / 2;
        match stage {
            &Stage::Leaf(p) => {
                let (r, stride, m) = (self.bit_reverse(p), 1 << self.steps, self.leaf);
                // Real point u is x[u − at] where that exists (one wrapping compare), else zero.
                let value = |u: usize| x.get(u.wrapping_sub(at)).copied().unwrap_or(0.0);
                let block = &mut work[p * m..(p + 1) * m];
                for (t, z) in block.iter_mut().enumerate() {
                    let u = 2 * (stride * t + r);
                    *z = Complex64::new(value(u), value(u + 1));
                }
                self.leaf_forward.process_with_scratch(block, scratch);
            }
            Stage::Combine { step, butterflies } => {
                let h = self.leaf << step;
                self.butterflies(h, butterflies, work, |a, b, w| {
                    let t = *b * w;
                    *b = *a - t;
                    *a += t;
                });
            }
            Stage::Split(bins) => {
                for k in bins.clone() {
                    let (zk, zc) =
                        if k == 0 { (work[0], work[0].conj()) } else { (work[k], work[half - k].conj()) };
                    let e = (zk + zc) * 0.5;
                    let d = zk - zc;
                    let o = Complex64::new(0.5 * d.im, -0.5 * d.re);
                    let wo = self.split[k] * o;
                    spectrum[k] = e + wo;
                    if half - k != k {
                        spectrum[half - k] = (e - wo).conj();
                    }
                }
            }
        }
    }

    /// Runs inverse `stage`: `spectrum` (`N + 1` bins, read at the split,
    /// whose first and last imaginary parts are taken as zero), `work` (`N`)
    /// between stages, `real` (`n`) receiving `n·IFFT` at the leaves.
    ///
    /// # Panics
    /// If the buffers are not so sized (a programming error).
    pub fn inverse_stage(
        &self,
        stage: &Stage,
        spectrum: &[Complex64],
        work: &mut [Complex64],
        real: &mut [f64],
        scratch: &mut [Complex64],
    ) {
        let half = self.n / 2;
        match stage {
            &Stage::Leaf(p) => {
                let (r, stride, m) = (self.bit_reverse(p), 1 << self.steps, self.leaf);
                let block = &mut work[p * m..(p + 1) * m];
                self.leaf_inverse.process_with_scratch(block, scratch);
                for (t, z) in block.iter().enumerate() {
                    let u = 2 * (stride * t + r);
                    real[u] = z.re;
                    real[u + 1] = z.im;
                }
            }
            Stage::Combine { step, butterflies } => {
                let h = self.leaf << step;
                self.butterflies(h, butterflies, work, |a, b, w| {
                    let (x, y) = (*a, *b);
                    *a = x + y;
                    *b = (x - y) * w.conj();
                });
            }
            Stage::Split(bins) => {
                let bin = |k: usize| {
                    let v = spectrum[k];
                    if k == 0 || k == half {
                        Complex64::new(v.re, 0.0)
                    } else {
                        v
                    }
                };
                for k in bins.clone() {
                    let (xk, xc) = (bin(k), bin(half - k).conj());
                    let e = xk + xc;
                    let o = (xk - xc) * self.split[k].conj();
                    work[k] = Complex64::new(e.re - o.im, e.im + o.re);
                    if k != 0 && half - k != k {
                        let (e, o) = (e.conj(), o.conj());
                        work[half - k] = Complex64::new(e.re - o.im, e.im + o.re);
                    }
                }
            }
        }
    }

    /// Runs `f(a, b, W_{2h}^q)` on the butterflies `range` of a radix-2 step
    /// of half-size `h`: butterfly `i` is `q = i mod h` of group `g = i / h`,
    /// on `a = Y[2hg + q]`, `b = Y[2hg + h + q]` (no division in the loop).
    fn butterflies(
        &self,
        h: usize,
        range: &Range<usize>,
        work: &mut [Complex64],
        mut f: impl FnMut(&mut Complex64, &mut Complex64, Complex64),
    ) {
        let twiddles = &self.combine[h - self.leaf..2 * h - self.leaf];
        let mut i = range.start;
        while i < range.end {
            let (g, q0) = (i / h, i % h);
            let q1 = h.min(q0 + range.end - i);
            let group = &mut work[2 * h * g..2 * h * (g + 1)];
            let (low, high) = group.split_at_mut(h);
            for ((a, b), &w) in low[q0..q1].iter_mut().zip(&mut high[q0..q1]).zip(&twiddles[q0..q1]) {
                f(a, b, w);
            }
            i += q1 - q0;
        }
    }

    /// The whole forward transform (every stage in turn).
    pub fn forward(
        &self,
        x: &[f64],
        at: usize,
        work: &mut [Complex64],
        spectrum: &mut [Complex64],
        scratch: &mut [Complex64],
    ) {
        for stage in self.forward_stages() {
            self.forward_stage(&stage, x, at, work, spectrum, scratch);
        }
    }

    /// The whole inverse transform (every stage in turn).
    pub fn inverse(
        &self,
        spectrum: &[Complex64],
        work: &mut [Complex64],
        real: &mut [f64],
        scratch: &mut [Complex64],
    ) {
        for stage in self.inverse_stages() {
            self.inverse_stage(&stage, spectrum, work, real, scratch);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft::RealFft;
    use proptest::prelude::*;

    /// The DFT by its definition, `O(n²)`.
    fn naive_dft(x: &[f64]) -> Vec<Complex64> {
        let n = x.len();
        (0..=n / 2)
            .map(|k| {
                x.iter().enumerate().fold(Complex64::new(0.0, 0.0), |s, (t, &v)| {
                    let a = -2.0 * PI * ((k * t) % n) as f64 / n as f64;
                    s + Complex64::new(v * a.cos(), v * a.sin())
                })
            })
            .collect()
    }

    /// `Σ_k X[k]·e^{2πi·kt/n}` over the whole Hermitian spectrum, by its definition.
    fn naive_inverse(spectrum: &[Complex64], n: usize) -> Vec<f64> {
        (0..n)
            .map(|t| {
                (0..n)
                    .map(|k| {
                        let v = if k <= n / 2 { spectrum[k] } else { spectrum[n - k].conj() };
                        let v = if k == 0 || k == n / 2 { Complex64::new(v.re, 0.0) } else { v };
                        let a = 2.0 * PI * ((k * t) % n) as f64 / n as f64;
                        v.re * a.cos() - v.im * a.sin()
                    })
                    .sum()
            })
            .collect()
    }

    fn signal(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    fn staged_forward(fft: &StagedRealFft, x: &[f64], at: usize) -> Vec<Complex64> {
        let half = fft.len() / 2;
        let mut work = vec![Complex64::new(f64::NAN, 0.0); half];
        let mut out = vec![Complex64::new(f64::NAN, 0.0); half + 1];
        let mut scratch = vec![Complex64::new(0.0, 0.0); fft.scratch_len()];
        fft.forward(x, at, &mut work, &mut out, &mut scratch);
        out
    }

    fn staged_inverse(fft: &StagedRealFft, spectrum: &[Complex64]) -> Vec<f64> {
        let mut work = vec![Complex64::new(f64::NAN, 0.0); fft.len() / 2];
        let mut real = vec![f64::NAN; fft.len()];
        let mut scratch = vec![Complex64::new(0.0, 0.0); fft.scratch_len()];
        fft.inverse(spectrum, &mut work, &mut real, &mut scratch);
        real
    }

    fn close(a: &[Complex64], b: &[Complex64], tol: f64) -> Result<(), String> {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            if (x - y).norm() > tol {
                return Err(format!("bin {k}: {x} against {y}"));
            }
        }
        Ok(())
    }

    #[test]
    fn every_split_count_matches_the_naive_dft_both_ways() {
        for n in [4, 8, 32, 64, 256] {
            let x = signal(n, n as u64);
            let exact = naive_dft(&x);
            let scale: f64 = x.iter().map(|v| v.abs()).sum();
            for steps in 0..=StagedRealFft::max_steps(n) {
                let fft = StagedRealFft::new(n, steps);
                let got = staged_forward(&fft, &x, 0);
                close(&got, &exact, 1e-13 * scale).unwrap_or_else(|e| panic!("n {n}, {steps} steps: {e}"));
                // An asymmetric spectrum (imaginary first and last bins, taken as zero).
                let spectrum: Vec<Complex64> =
                    signal(n + 2, 7 * n as u64).chunks(2).map(|c| Complex64::new(c[0], c[1])).collect();
                let back = staged_inverse(&fft, &spectrum);
                let exact = naive_inverse(&spectrum, n);
                for (t, (a, b)) in back.iter().zip(&exact).enumerate() {
                    assert!((a - b).abs() < 1e-12 * n as f64, "n {n}, {steps} steps, t {t}: {a} against {b}");
                }
            }
        }
    }

    #[test]
    fn stages_cover_the_work_once_and_stay_small() {
        let n = 2048;
        for steps in 0..=StagedRealFft::max_steps(n) {
            let fft = StagedRealFft::new(n, steps);
            let (fwd, inv) = (fft.forward_stages(), fft.inverse_stages());
            assert_eq!(fwd.len(), inv.len());
            let butterflies: usize = fwd
                .iter()
                .map(|s| if let Stage::Combine { butterflies, .. } = s { butterflies.len() } else { 0 })
                .sum();
            let bins: usize = fwd.iter().map(|s| if let Stage::Split(b) = s { b.len() } else { 0 }).sum();
            assert_eq!(butterflies, steps * n / 4);
            assert_eq!(bins, n / 4 + 1);
            let leaf = fft.cost(&Stage::Leaf(0));
            for s in &fwd {
                assert!(fft.cost(s) <= leaf + SPLIT_COST, "{s:?} dearer than a leaf");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Against realfft's unsplit transform: any size, split count and
        /// placement of the input within the zero-padded sequence.
        #[test]
        fn matches_the_unsplit_transform(
            log_n in 2usize..12,
            steps_pick in 0usize..16,
            seed in any::<u64>(),
            at_pick in 0usize..4096,
            len_pick in 0usize..4096,
        ) {
            let n = 1 << log_n;
            let steps = steps_pick % (StagedRealFft::max_steps(n) + 1);
            let at = at_pick % n;
            let x = signal(len_pick % (n - at + 1), seed);
            let fft = StagedRealFft::new(n, steps);
            let mut reference = RealFft::new(n);
            let mut real = vec![0.0; n];
            real[at..at + x.len()].copy_from_slice(&x);
            let mut exact = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
            reference.forward(&mut real, &mut exact);
            let got = staged_forward(&fft, &x, at);
            let scale = 1.0 + x.iter().map(|v| v.abs()).sum::<f64>();
            prop_assert!(close(&got, &exact, 1e-13 * scale).is_ok(), "{:?}", close(&got, &exact, 1e-13 * scale));

            let mut spectrum = exact.clone();
            spectrum.iter_mut().zip(signal(n + 2, !seed).chunks(2)).for_each(|(v, c)| *v += Complex64::new(c[0], c[1]));
            let back = staged_inverse(&fft, &spectrum);
            let mut by_realfft = vec![0.0; n];
            reference.inverse(&mut spectrum.clone(), &mut by_realfft);
            let scale = spectrum.iter().map(|v| v.norm()).sum::<f64>();
            for (t, (a, b)) in back.iter().zip(&by_realfft).enumerate() {
                prop_assert!((a - b).abs() < 1e-13 * scale, "t {}: {} against {}", t, a, b);
            }
        }
    }
}
