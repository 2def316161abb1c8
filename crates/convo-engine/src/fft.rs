//! The one real FFT of the engine: a planned transform pair of one size with
//! its scratch, used by the `replay` correlation ([`crate::switch`]), the
//! partitioned convolution ([`crate::partitioned`]) and batch convolution.
//!
//! For a real sequence `x` of length `n` the forward transform gives the
//! `n/2 + 1` bins `X[k] = Σ_t x[t]·e^{−2πi·kt/n}`; the inverse is
//! unnormalised, `x[t] = (1/n)·Σ_k X[k]·e^{2πi·kt/n}` needs the `1/n` from the
//! caller (the partitioned form folds it into its kernel spectra). A product of
//! spectra is the circular convolution; with both sequences zero-padded to
//! `n ≥ len(a) + len(b) − 1` it is the linear one (nothing wraps round).
//!
//! Once made, [`RealFft::forward`] and [`RealFft::inverse`] allocate nothing
//! (the scratch is kept here), so they may run on the cycle thread.
//!
//! The same transform cut into stages of bounded cost (rustfft leaves, radix-2
//! combine steps, the real split), for a schedule that spreads one large
//! transform over several cycles, is [`staged`].

use std::sync::Arc;

pub use realfft::num_complex::Complex64;
use realfft::{ComplexToReal, RealToComplex};

pub mod staged;

/// A forward/inverse real FFT pair of length `n` with its scratch.
pub struct RealFft {
    n: usize,
    forward: Arc<dyn RealToComplex<f64>>,
    inverse: Arc<dyn ComplexToReal<f64>>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for RealFft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RealFft").field("n", &self.n).finish()
    }
}

impl Clone for RealFft {
    fn clone(&self) -> RealFft {
        RealFft {
            n: self.n,
            forward: self.forward.clone(),
            inverse: self.inverse.clone(),
            scratch: self.scratch.clone(),
        }
    }
}

impl RealFft {
    /// Plans both directions for length `n` (allocates: off the cycle thread).
    pub fn new(n: usize) -> RealFft {
        let mut planner = realfft::RealFftPlanner::<f64>::new();
        let (forward, inverse) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
        let len = forward.get_scratch_len().max(inverse.get_scratch_len());
        RealFft { n, forward, inverse, scratch: vec![Complex64::new(0.0, 0.0); len] }
    }

    /// The transform length `n`.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a transform has at least one point).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Number of bins, `n/2 + 1`.
    pub fn bins(&self) -> usize {
        self.n / 2 + 1
    }

    /// `spectrum ← FFT(real)`; `real` (length `n`) is used as scratch.
    ///
    /// # Panics
    /// If the buffers are not `n` and `n/2 + 1` long (a programming error).
    pub fn forward(&mut self, real: &mut [f64], spectrum: &mut [Complex64]) {
        self.forward
            .process_with_scratch(real, spectrum, &mut self.scratch)
            .expect("FFT buffers sized by the plan");
    }

    /// `real ← n·IFFT(spectrum)` (unnormalised); `spectrum` is used as
    /// scratch. The imaginary parts of the first and last bins, zero for the
    /// spectrum of a real sequence, are taken as zero.
    ///
    /// # Panics
    /// If the buffers are not `n/2 + 1` and `n` long (a programming error).
    pub fn inverse(&mut self, spectrum: &mut [Complex64], real: &mut [f64]) {
        let last = spectrum.len() - 1;
        spectrum[0].im = 0.0;
        spectrum[last].im = 0.0;
        self.inverse
            .process_with_scratch(spectrum, real, &mut self.scratch)
            .expect("FFT buffers sized by the plan");
    }

    /// The spectrum of `x` zero-padded to `n`, times `scale` (allocates).
    pub fn spectrum_of(&mut self, x: &[f64], scale: f64) -> Vec<Complex64> {
        let mut real = vec![0.0; self.n];
        real[..x.len()].iter_mut().zip(x).for_each(|(r, &v)| *r = v * scale);
        let mut out = vec![Complex64::new(0.0, 0.0); self.bins()];
        self.forward(&mut real, &mut out);
        out
    }
}

/// `acc[k] += a[k]·b[k]`: the multiply-add of spectra (superposition in the
/// frequency domain).
#[inline]
pub fn multiply_add(acc: &mut [Complex64], a: &[Complex64], b: &[Complex64]) {
    for ((s, x), y) in acc.iter_mut().zip(a).zip(b) {
        s.re += x.re * y.re - x.im * y.im;
        s.im += x.re * y.im + x.im * y.re;
    }
}

/// `acc[k] += conj(a[k])·b[k]`: the multiply-add of a correlation.
#[inline]
pub fn multiply_add_conj(acc: &mut [Complex64], a: &[Complex64], b: &[Complex64]) {
    for ((s, x), y) in acc.iter_mut().zip(a).zip(b) {
        s.re += x.re * y.re + x.im * y.im;
        s.im += x.re * y.im - x.im * y.re;
    }
}
