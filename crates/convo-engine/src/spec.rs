//! What an engine is made from: the stored-form kernels of the present pairs.
//!
//! A pair's stored form is its kernel `w` differenced `r` times, where `r` is
//! the integration order of the pair's output:
//!
//! ```text
//! Δw[0] = w[0],   Δw[k] = w[k] − w[k−1]   (k ≥ 1),   applied r times.
//! ```
//!
//! Differencing once more is always exact: a stored form `v` of order `r`
//! becomes `v'` of order `r + 1`, one tap longer (`v'[L] = −v[L−1]`), and the
//! engine's extra accumulation undoes it. [`EngineSpec::raised_to`] uses this
//! to bring the configurations of a library to common orders, which the
//! `continue` switch needs (see [`crate::switch`]).

use crate::tail::{ModalTail, TailError};

/// The highest integration order an output may have (a triple integrator).
pub const MAX_ORDER: usize = 3;

/// One present (output, input) pair and its kernel in stored form.
///
/// `taps` is the pair's kernel `w` differenced `r` times, where `r` is the
/// integration order of the pair's output (`r = 0`: the kernel itself).
/// Kernels have their own lengths; a pair that is absent costs nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct PairKernel {
    /// Index of the input `j` (0-based).
    pub input: usize,
    /// Index of the output `i` (0-based).
    pub output: usize,
    /// Stored-form taps; `taps[0]` multiplies the current input.
    pub taps: Vec<f64>,
}

/// Everything an engine needs: sizes, per-output integration order, kernels.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct EngineSpec {
    /// Number of inputs `m`.
    pub n_inputs: usize,
    /// Number of outputs `p`.
    pub n_outputs: usize,
    /// Integration order `r_i` of each output (length `p`, each ≤ [`MAX_ORDER`]).
    pub output_order: Vec<u8>,
    /// The present pairs; at most one per (output, input).
    pub pairs: Vec<PairKernel>,
    /// The exact recursion of the slow modes beyond the pairs' FIR heads
    /// ([`crate::tail`]); `None` for a set held by FIR kernels alone.
    pub tail: Option<ModalTail>,
}

/// Why an [`EngineSpec`] (or a family of them) cannot make an engine.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum SpecError {
    #[error("output_order has {got} entries but the spec has {expected} outputs; give one order per output")]
    OrderLength { got: usize, expected: usize },
    #[error("output {output} has integration order {order}; at most {MAX_ORDER} is supported")]
    OrderTooHigh { output: usize, order: u8 },
    #[error("pair {index} names input {input} but there are only {n_inputs} inputs; inputs are numbered 0 to n_inputs - 1")]
    InputOutOfRange { index: usize, input: usize, n_inputs: usize },
    #[error("pair {index} names output {output} but there are only {n_outputs} outputs; outputs are numbered 0 to n_outputs - 1")]
    OutputOutOfRange { index: usize, output: usize, n_outputs: usize },
    #[error("pair {index} (input {input} -> output {output}) appears twice; merge the two kernels into one")]
    DuplicatePair { index: usize, input: usize, output: usize },
    #[error(
        "pair {index} (input {input} -> output {output}) has an empty kernel; leave the pair out instead"
    )]
    EmptyKernel { index: usize, input: usize, output: usize },
    #[error("pair {index} (input {input} -> output {output}) has a non-finite tap {tap} ({value}); every tap must be finite: rebuild the set")]
    NonFiniteTap { index: usize, input: usize, output: usize, tap: usize, value: f64 },
    #[error("no configurations given; an engine needs at least one spec")]
    NoConfigurations,
    #[error(
        "configuration {index} has {n_inputs} inputs and {n_outputs} outputs but configuration 0 has \
         {expected_inputs} and {expected_outputs}; every configuration of a library must have the same channels"
    )]
    ConfigurationShape {
        index: usize,
        n_inputs: usize,
        n_outputs: usize,
        expected_inputs: usize,
        expected_outputs: usize,
    },
    #[error(
        "output {output} cannot go from integration order {from} down to {to}: a stored form can only be \
         differenced further, not summed back (ask for order {from} or higher)"
    )]
    OrderLowered { output: usize, from: u8, to: u8 },
    #[error(transparent)]
    Tail(#[from] TailError),
}

impl EngineSpec {
    /// Checks sizes, indices, duplicates and finiteness.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.output_order.len() != self.n_outputs {
            return Err(SpecError::OrderLength { got: self.output_order.len(), expected: self.n_outputs });
        }
        if let Some((output, &order)) =
            self.output_order.iter().enumerate().find(|(_, &r)| r as usize > MAX_ORDER)
        {
            return Err(SpecError::OrderTooHigh { output, order });
        }
        let mut seen = vec![false; self.n_inputs * self.n_outputs];
        for (index, p) in self.pairs.iter().enumerate() {
            let (input, output) = (p.input, p.output);
            if input >= self.n_inputs {
                return Err(SpecError::InputOutOfRange { index, input, n_inputs: self.n_inputs });
            }
            if output >= self.n_outputs {
                return Err(SpecError::OutputOutOfRange { index, output, n_outputs: self.n_outputs });
            }
            let slot = output * self.n_inputs + input;
            if std::mem::replace(&mut seen[slot], true) {
                return Err(SpecError::DuplicatePair { index, input, output });
            }
            if p.taps.is_empty() {
                return Err(SpecError::EmptyKernel { index, input, output });
            }
            if let Some((tap, &value)) = p.taps.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SpecError::NonFiniteTap { index, input, output, tap, value });
            }
        }
        if let Some(tail) = &self.tail {
            tail.validate(self.n_inputs, self.n_outputs, |j, i| seen[i * self.n_inputs + j])?;
        }
        Ok(())
    }

    /// Total taps over all pairs: the multiply-adds of one full cycle.
    pub fn total_taps(&self) -> usize {
        self.pairs.iter().map(|p| p.taps.len()).sum()
    }

    /// The longest kernel into each output (0 where no pair is present).
    pub fn longest_per_output(&self) -> Vec<usize> {
        let mut longest = vec![0; self.n_outputs];
        for p in &self.pairs {
            longest[p.output] = longest[p.output].max(p.taps.len());
        }
        longest
    }

    /// The same vehicle with every output `i` stored at order `orders[i]`
    /// (≥ its present order): each of its kernels is differenced
    /// `orders[i] − r_i` more times (one tap longer each time). The engine's
    /// response is unchanged up to rounding. A modal tail's rows into a
    /// raised output are raised with it, exactly: with `w = c·a⁻¹`, the row
    /// becomes `c − w` and `w·b_j` joins the head's tap 1 (module doc of
    /// [`crate::tail`]; `a = e^{A·dt}` is invertible — a singular one is
    /// refused with [`TailError::SingularTransition`]).
    pub fn raised_to(&self, orders: &[u8]) -> Result<EngineSpec, SpecError> {
        self.validate()?;
        if orders.len() != self.n_outputs {
            return Err(SpecError::OrderLength { got: orders.len(), expected: self.n_outputs });
        }
        for (output, (&from, &to)) in self.output_order.iter().zip(orders).enumerate() {
            if to as usize > MAX_ORDER {
                return Err(SpecError::OrderTooHigh { output, order: to });
            }
            if to < from {
                return Err(SpecError::OrderLowered { output, from, to });
            }
        }
        let mut tail = self.tail.clone();
        let raises_tail =
            |t: &ModalTail| t.rows.iter().any(|r| orders[r.output] > self.output_order[r.output]);
        let a_inv = match &tail {
            Some(t) if raises_tail(t) => Some(crate::bank::inverse_transition(t)?),
            _ => None,
        };
        let pairs = self
            .pairs
            .iter()
            .map(|p| {
                let mut taps = p.taps.clone();
                let mut row = tail.as_mut().and_then(|t| {
                    let b = &t.b;
                    t.rows.iter_mut().find(|r| (r.input, r.output) == (p.input, p.output)).map(|r| (r, b))
                });
                for _ in self.output_order[p.output]..orders[p.output] {
                    taps = difference(&taps);
                    if let (Some((r, b)), Some(a_inv)) = (row.as_mut(), &a_inv) {
                        // The tail's share of the difference at k = 1 joins the head (tail module).
                        taps[1] += crate::bank::raise_row(&mut r.c, a_inv, b, self.n_inputs, p.input);
                    }
                }
                PairKernel { input: p.input, output: p.output, taps }
            })
            .collect();
        Ok(EngineSpec { output_order: orders.to_vec(), pairs, tail, ..self.clone() })
    }
}

/// The first difference `Δv[k] = v[k] − v[k−1]` (with `v[−1] = v[L] = 0`), one tap longer.
fn difference(v: &[f64]) -> Vec<f64> {
    (0..=v.len()).map(|k| v.get(k).copied().unwrap_or(0.0) - if k == 0 { 0.0 } else { v[k - 1] }).collect()
}
