//! Modal tails: the exact recursion of the modes still alive after a
//! signature's FIR head.
//!
//! A signature that comes from a model (state space, transfer functions,
//! stability derivatives, JSBSim) has a kernel that is a sum of modes,
//! `w[k] = C·A_d^k·B_d` on the cycle (the exact zero-order hold, `A_d =
//! e^{A·dt}`). The fast modes die within a few seconds and are held as FIR
//! taps (the *head*); the slow ones (phugoid, spiral, heading, altitude:
//! minutes long, integrators the pole-at-one case) are held as the exact
//! recursion of a small state-space block, so no tail is cut and no mode is
//! snapped. In stored form, for the pair (output `i`, input `j`):
//!
//! ```text
//! v_ij[k] = h_ij[k] + [k ≥ 1] · c_ij · a^(k−1) · b_j
//! ```
//!
//! with `h_ij` the pair's FIR taps ([`crate::PairKernel::taps`], zero past
//! their length), `a` the `n × n` transition of the slow modes over one cycle
//! (shared by the set), `b_j` column `j` of the `n × m` input matrix, and
//! `c_ij` the pair's row ([`TailRow`]). Each input drives its own copy of the
//! slow state, `x_j ← a·x_j + b_j·F_j`, so a pair's tail can be dropped or
//! replaced alone (a library configuration overriding one pair) and gust
//! response stays apart from control response. The tail's contribution to
//! the next cycle's output, `Σ_j c_ij·x_j`, is computed in `advance`; the
//! paper's split (Eqs. 4–5) is kept: `respond` adds one number per output.
//!
//! **Stability.** [`ModalTail::validate`] refuses a transition whose powers
//! grow: its spectral radius `ρ(a) = lim ‖a^K‖^(1/K)` (Gelfand, estimated by
//! [`spectral_radius_estimate`]) must satisfy `ρ^K ≤ e` at `K =`
//! [`GROWTH_CYCLES`], so no tail the engine flies can overflow within hours
//! of cycles. This is the engine's coarse guard; a set's loader
//! (`convo_signatures::tail::unstable`) holds the strict rule, by the set's
//! horizon (a mode may grow by at most `e^0.1` over it).

/// One pair's tail: `v_ij[k] += c · a^(k−1) · b_j` for `k ≥ 1` (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct TailRow {
    /// Index of the input `j`.
    pub input: usize,
    /// Index of the output `i`.
    pub output: usize,
    /// The pair's output row `c_ij` (length `n`).
    pub c: Vec<f64>,
}

/// The slow modes of a set, as a recursion (module doc).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ModalTail {
    /// Number of slow states `n`.
    pub n_states: usize,
    /// The one-cycle transition `a`, `n × n`, row-major.
    pub a: Vec<f64>,
    /// The input matrix `b`, `n × m`, row-major (column `j` for input `j`).
    pub b: Vec<f64>,
    /// The pairs that have a tail; each must also be a present pair of the
    /// spec (its FIR head holds at least `v[0]`).
    pub rows: Vec<TailRow>,
}

/// Why a [`ModalTail`] does not fit its spec.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum TailError {
    #[error("the modal tail's transition has {got} entries but {n} states need {expected} ({n} x {n}); rebuild the set")]
    TransitionSize { got: usize, n: usize, expected: usize },
    #[error("the modal tail's input matrix has {got} entries but {n} states and {m} inputs need {expected}; rebuild the set")]
    InputSize { got: usize, n: usize, m: usize, expected: usize },
    #[error("tail row {index} (input {input} -> output {output}) has {got} coefficients but the tail has {n} states; rebuild the set")]
    RowSize { index: usize, input: usize, output: usize, got: usize, n: usize },
    #[error("tail row {index} (input {input} -> output {output}) has no FIR head among the pairs; every pair with a tail keeps at least its first tap")]
    RowWithoutPair { index: usize, input: usize, output: usize },
    #[error("tail row {index} (input {input} -> output {output}) appears twice; give each pair one row")]
    DuplicateRow { index: usize, input: usize, output: usize },
    #[error("the modal tail holds a non-finite number ({what}); rebuild the set")]
    NonFinite { what: &'static str },
    #[error("the modal tail's transition is not stable: its powers grow ({growth:.3e} after {cycles} cycles); a tail may only hold decaying modes and poles at one")]
    Unstable { growth: f64, cycles: usize },
    #[error("the modal tail's transition ({n} x {n}) is singular or ill-conditioned, so an output with a tail cannot be raised to a higher integration order; give the configurations of a library the same order for that output")]
    SingularTransition { n: usize },
}

/// The cycles over which [`ModalTail::validate`] lets the transition's
/// powers grow by at most `e` (module doc, *Stability*): `ρ(a) ≤ e^(1/1000)`.
pub const GROWTH_CYCLES: usize = 1000;

/// Gelfand's `ρ(a) = lim ‖a^K‖^(1/K)` of the `n × n` row-major `a`, at `K =
/// 2⁶⁰` by repeated squaring with rescaling: the largest eigenvalue modulus
/// to a few digits, whatever `a`'s structure (no iteration that may fail to
/// converge; `60·n³` multiply-adds).
pub fn spectral_radius_estimate(mut a: nalgebra::DMatrix<f64>) -> f64 {
    // ln ρ ≈ Σ_i ln s_i / 2^i, s_i the norm divided out at squaring i.
    let mut log_scale = 0.0;
    let mut k = 1.0;
    for _ in 0..60 {
        a = &a * &a;
        k *= 2.0;
        let norm = a.amax();
        if !(norm > 0.0 && norm.is_finite()) {
            return if norm == 0.0 { 0.0 } else { f64::INFINITY };
        }
        a /= norm;
        log_scale += norm.ln() / k;
    }
    log_scale.exp()
}

impl ModalTail {
    /// Checks sizes, indices, finiteness against a spec of `m` inputs and
    /// `p` outputs whose present pairs are `present(input, output)`, and that
    /// the transition does not grow (module doc, *Stability*).
    pub fn validate(
        &self,
        m: usize,
        p: usize,
        present: impl Fn(usize, usize) -> bool,
    ) -> Result<(), TailError> {
        let n = self.n_states;
        if self.a.len() != n * n {
            return Err(TailError::TransitionSize { got: self.a.len(), n, expected: n * n });
        }
        if self.b.len() != n * m {
            return Err(TailError::InputSize { got: self.b.len(), n, m, expected: n * m });
        }
        if self.a.iter().chain(&self.b).any(|v| !v.is_finite()) {
            return Err(TailError::NonFinite { what: "transition or input matrix" });
        }
        if n > 0 {
            let rho = spectral_radius_estimate(nalgebra::DMatrix::from_row_slice(n, n, &self.a));
            let growth = rho.powi(GROWTH_CYCLES as i32);
            // NaN (an infinite estimate) is refused too.
            if growth.is_nan() || growth > std::f64::consts::E {
                return Err(TailError::Unstable { growth, cycles: GROWTH_CYCLES });
            }
        }
        let mut seen = vec![false; m * p];
        for (index, r) in self.rows.iter().enumerate() {
            let (input, output) = (r.input, r.output);
            if input >= m || output >= p || !present(input, output) {
                return Err(TailError::RowWithoutPair { index, input, output });
            }
            if r.c.len() != n {
                return Err(TailError::RowSize { index, input, output, got: r.c.len(), n });
            }
            if r.c.iter().any(|v| !v.is_finite()) {
                return Err(TailError::NonFinite { what: "a tail row" });
            }
            if std::mem::replace(&mut seen[output * m + input], true) {
                return Err(TailError::DuplicateRow { index, input, output });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tail(n: usize, a: Vec<f64>) -> ModalTail {
        ModalTail {
            n_states: n,
            a,
            b: vec![1.0; n],
            rows: vec![TailRow { input: 0, output: 0, c: vec![1.0; n] }],
        }
    }

    #[test]
    fn the_spectral_radius_estimate_finds_the_largest_modulus() {
        // A rotation-scaling block: |0.9 ± 0.05i| = √0.8125; a Jordan block of 0.5 (non-normal: ‖a^K‖ ≫ 0.5^K).
        let rot = nalgebra::DMatrix::from_row_slice(2, 2, &[0.9, 0.05, -0.05, 0.9]);
        assert!((spectral_radius_estimate(rot) - 0.8125f64.sqrt()).abs() < 1e-9);
        let jordan = nalgebra::DMatrix::from_row_slice(2, 2, &[0.5, 1.0, 0.0, 0.5]);
        assert!((spectral_radius_estimate(jordan) - 0.5).abs() < 1e-9);
        let zero = nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        assert_eq!(spectral_radius_estimate(zero), 0.0);
    }

    #[test]
    fn validate_refuses_a_growing_transition_and_keeps_poles_at_one() {
        let ok = |t: &ModalTail| t.validate(1, 1, |_, _| true);
        // A decaying complex pair, a double integrator (Jordan block at one), a pole at one.
        assert_eq!(ok(&tail(2, vec![0.9, 0.3, -0.3, 0.9])), Ok(()));
        assert_eq!(ok(&tail(2, vec![1.0, 1.0, 0.0, 1.0])), Ok(()));
        assert_eq!(ok(&tail(1, vec![1.0])), Ok(()));
        // |0.9 ± 0.5i| = 1.0296: grows e^29 over 1000 cycles; a real 1.01 e^9.95.
        let Err(TailError::Unstable { growth, cycles }) = ok(&tail(2, vec![0.9, 0.5, -0.5, 0.9])) else {
            panic!("a growing pair passed")
        };
        assert_eq!(cycles, GROWTH_CYCLES);
        let expected = 1.06f64.sqrt().powi(1000);
        assert!((growth / expected - 1.0).abs() < 1e-6, "{growth} against {expected}");
        assert!(matches!(ok(&tail(1, vec![1.01])), Err(TailError::Unstable { .. })));
        assert!(matches!(ok(&tail(1, vec![-1.002])), Err(TailError::Unstable { .. })));
        // Just inside the guard: 1 + 0.5e-3 grows e^0.5 over 1000 cycles.
        assert_eq!(ok(&tail(1, vec![1.0005])), Ok(()));
        let msg = ok(&tail(1, vec![1.01])).unwrap_err().to_string();
        assert!(msg.contains("not stable") && msg.contains("1000 cycles"), "{msg}");
    }
}
