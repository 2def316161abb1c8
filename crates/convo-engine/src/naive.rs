//! The naive alternative: keep the input history and sum all of Eq. (3) at
//! output time, `z_i = Σ_j Σ_k v_ij[k]·F_{j,N−k}`. All the work falls in
//! `respond`, so the output delay grows with the kernel length; it is kept as
//! an independent reference and as the benchmark baseline the paper improves on.
//!
//! ## Reference only: it does not switch
//!
//! It refuses the `continue` switch and the state moves
//! ([`crate::SwitchError::Unsupported`]), by choice. A `continue` switch
//! would make it keep every configuration flown within a kernel length
//! with the cycle it began (past inputs summed through the old kernels), and
//! an export would have to form every future partial answer from the history
//! at the boundary, `O(L²)` multiply-adds per output on the cycle thread —
//! the very cost the paper's partial answers remove. Nothing flies it: the
//! planner ([`crate::plan`](mod@crate::plan)) considers only the direct and partitioned
//! forms, and a flight configuration's `[engine] strategy` offers `direct`,
//! `partitioned` and `auto`; it is made only by [`crate::Engine::naive`],
//! for tests and benchmarks.

use crate::{EngineSpec, Kernels, Strategy};

/// Sums `Σ_k v[k]·F_{N−k}` over each whole kernel in `respond`.
pub struct NaiveHistory {
    kernels: Kernels,
    /// Input history rings, one run of `len` per input, as long as the longest kernel.
    history: Vec<f64>,
    /// Index of the current cycle's slot in every history ring.
    now: usize,
    len: usize,
}

impl NaiveHistory {
    /// Builds the strategy; `spec` must be valid ([`EngineSpec::validate`]).
    pub fn new(spec: &EngineSpec) -> NaiveHistory {
        let kernels = Kernels::from_valid(spec);
        let len = kernels.longest.iter().copied().max().unwrap_or(1).max(1);
        NaiveHistory { history: vec![0.0; len * kernels.n_inputs], kernels, now: 0, len }
    }
}

impl Strategy for NaiveHistory {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        for (h, &v) in self.history.chunks_exact_mut(self.len).zip(f) {
            h[self.now] = v;
        }
        z.iter_mut().for_each(|v| *v = 0.0);
        for (output, input, w) in self.kernels.iter() {
            let h = &self.history[input * self.len..][..self.len];
            // F_{N−k} for k = 0 … now sits at h[now − k]; older ones wrap to the end.
            let (recent, older) = w.split_at(w.len().min(self.now + 1));
            let mut sum = 0.0;
            for (wk, hk) in recent.iter().zip(h[..=self.now].iter().rev()) {
                sum += wk * hk;
            }
            for (wk, hk) in older.iter().zip(h.iter().rev()) {
                sum += wk * hk;
            }
            z[output] += sum;
        }
    }

    fn advance(&mut self) {
        self.now = (self.now + 1) % self.len;
        for h in self.history.chunks_exact_mut(self.len) {
            h[self.now] = 0.0;
        }
    }

    fn reset(&mut self) {
        self.history.iter_mut().for_each(|v| *v = 0.0);
        self.now = 0;
    }

    fn name(&self) -> &'static str {
        "naive"
    }

    /// Its `respond` is the whole sum, not to be run twice a cycle.
    fn cheap_respond(&self) -> bool {
        false
    }
}
