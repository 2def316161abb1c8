//! The kernel store: one configuration's stored-form kernels, validated and
//! laid out for the cycle loop.
//!
//! All taps of all present pairs sit in one flat array, output-major (every
//! pair into output 0, then output 1, …; inputs ascending within an output),
//! each pair's taps contiguous with `taps[0]` multiplying the current input.
//! Beside the taps, each output carries a *ring capacity*: how many partial
//! answers a strategy keeps for it. It is at least the output's longest
//! kernel, and [`Kernels::for_configurations`] sets it to the longest kernel
//! of *any* configuration of a library, so that kernels can be swapped in
//! place (the `continue` switch, see [`crate::switch`]).
//!
//! The first taps are also kept packed in one short array, so that `respond`
//! touches a few cache lines only, however long the kernels.
//!
//! A configuration with a modal tail ([`crate::tail`]) carries its slot of
//! the library's tail bank ([`crate::bank`], shared by every configuration
//! made by [`Kernels::for_configurations`]); the engine flies it beside any
//! strategy.
//!
//! A `Kernels` is built off the real-time thread (it allocates); swapping it
//! into an engine moves only pointers.

use crate::bank::{TailBank, TailRef};
use crate::{EngineSpec, SpecError};

/// One pair's kernel inside the flat tap store.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PairSlot {
    pub input: usize,
    pub output: usize,
    pub start: usize,
    pub len: usize,
}

/// A pair's first tap with its channels, packed for `respond`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FirstTap {
    pub w0: f64,
    pub input: u32,
    pub output: u32,
}

/// A configuration's kernels, ready to be flown (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Kernels {
    pub(crate) n_inputs: usize,
    pub(crate) order: Vec<u8>,
    pub(crate) capacity: Vec<usize>,
    pub(crate) longest: Vec<usize>,
    pub(crate) taps: Vec<f64>,
    pub(crate) pairs: Vec<PairSlot>,
    /// `taps[0]` of every pair, in pair order: all that `respond` reads, packed.
    pub(crate) first: Vec<FirstTap>,
    /// The pairs into output `i` are `pairs[by_output[i]..by_output[i + 1]]`.
    pub(crate) by_output: Vec<usize>,
    /// The configuration's modal tail: its slot in the library's tail bank
    /// ([`crate::bank`]), flown by the engine beside any strategy.
    pub(crate) tail: Option<TailRef>,
}

impl Kernels {
    /// Validates `spec` and lays out its kernels; ring capacity = longest kernel per output.
    pub fn new(spec: &EngineSpec) -> Result<Kernels, SpecError> {
        spec.validate()?;
        Ok(Kernels::from_valid(spec))
    }

    /// Lays out a spec already validated.
    pub(crate) fn from_valid(spec: &EngineSpec) -> Kernels {
        let bank = TailBank::of(&[(spec.tail.as_ref(), &spec.output_order[..])], spec.n_inputs);
        Kernels { tail: bank.map(|bank| TailRef { bank, slot: 0 }), ..Kernels::fir_of_valid(spec) }
    }

    /// The FIR part of a spec already validated, without its tail.
    fn fir_of_valid(spec: &EngineSpec) -> Kernels {
        let mut order: Vec<&crate::PairKernel> = spec.pairs.iter().collect();
        order.sort_by_key(|p| (p.output, p.input));
        let mut taps = Vec::with_capacity(spec.total_taps());
        let mut pairs = Vec::with_capacity(order.len());
        for p in order {
            pairs.push(PairSlot { input: p.input, output: p.output, start: taps.len(), len: p.taps.len() });
            taps.extend_from_slice(&p.taps);
        }
        let longest = spec.longest_per_output();
        let first = pairs
            .iter()
            .map(|p| FirstTap { w0: taps[p.start], input: p.input as u32, output: p.output as u32 })
            .collect();
        let by_output = (0..=spec.n_outputs).map(|i| pairs.partition_point(|p| p.output < i)).collect();
        Kernels {
            first,
            by_output,
            n_inputs: spec.n_inputs,
            order: spec.output_order.clone(),
            capacity: longest.iter().map(|&l| l.max(1)).collect(),
            longest,
            taps,
            pairs,
            tail: None,
        }
    }

    /// The kernels of every configuration of a library, made mutually
    /// switchable: the same channels, each output raised to the highest
    /// integration order any configuration gives it
    /// ([`EngineSpec::raised_to`]), and each output's ring capacity the longest
    /// kernel into it over all configurations.
    pub fn for_configurations(specs: &[EngineSpec]) -> Result<Vec<Kernels>, SpecError> {
        let first = specs.first().ok_or(SpecError::NoConfigurations)?;
        let (m, p) = (first.n_inputs, first.n_outputs);
        let mut orders = vec![0u8; p];
        for (index, s) in specs.iter().enumerate() {
            s.validate()?;
            if (s.n_inputs, s.n_outputs) != (m, p) {
                return Err(SpecError::ConfigurationShape {
                    index,
                    n_inputs: s.n_inputs,
                    n_outputs: s.n_outputs,
                    expected_inputs: m,
                    expected_outputs: p,
                });
            }
            for (o, &r) in orders.iter_mut().zip(&s.output_order) {
                *o = (*o).max(r);
            }
        }
        let raised = specs.iter().map(|s| s.raised_to(&orders)).collect::<Result<Vec<_>, _>>()?;
        let tails: Vec<_> = raised.iter().map(|s| (s.tail.as_ref(), &orders[..])).collect();
        let bank = TailBank::of(&tails, m);
        let mut all: Vec<Kernels> = raised.iter().map(Kernels::fir_of_valid).collect();
        for (slot, k) in all.iter_mut().enumerate() {
            k.tail = bank.clone().map(|bank| TailRef { bank, slot });
        }
        let mut capacity = vec![1usize; p];
        for k in &all {
            for (c, &l) in capacity.iter_mut().zip(&k.longest) {
                *c = (*c).max(l);
            }
        }
        for k in &mut all {
            k.capacity.clone_from(&capacity);
        }
        Ok(all)
    }

    /// Number of inputs `m`.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of outputs `p`.
    pub fn n_outputs(&self) -> usize {
        self.order.len()
    }

    /// Integration order of each output.
    pub fn output_order(&self) -> &[u8] {
        &self.order
    }

    /// Ring capacity of each output (partial answers kept).
    pub fn capacity(&self) -> &[usize] {
        &self.capacity
    }

    /// The longest kernel into each output (0 where none is present).
    pub fn longest_per_output(&self) -> &[usize] {
        &self.longest
    }

    /// Total taps: the multiply-adds of one full cycle.
    pub fn total_taps(&self) -> usize {
        self.taps.len()
    }

    /// The modal tail's multiply-adds per cycle (0 without one): this
    /// configuration's slow states driven by every input, plus the rows
    /// ([`crate::bank`]). A library's other slots add theirs while their
    /// states are not zero.
    pub fn tail_multiply_adds(&self) -> usize {
        self.tail.as_ref().map_or(0, |t| t.bank.multiply_adds(t.slot))
    }

    /// Whether the configuration has a modal tail.
    pub fn has_tail(&self) -> bool {
        self.tail.as_ref().is_some_and(|t| t.bank.n_states(t.slot) > 0)
    }

    /// Number of present pairs.
    pub fn n_pairs(&self) -> usize {
        self.pairs.len()
    }

    /// The stored-form taps of pair (`output`, `input`), if present (its FIR
    /// head, for a configuration with a modal tail).
    pub fn taps(&self, output: usize, input: usize) -> Option<&[f64]> {
        self.pairs
            .iter()
            .find(|p| p.output == output && p.input == input)
            .map(|p| &self.taps[p.start..p.start + p.len])
    }

    /// Iterates over the present pairs as `(output, input, taps)`, output-major.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize, &[f64])> {
        self.pairs.iter().map(move |p| (p.output, p.input, &self.taps[p.start..p.start + p.len]))
    }
}
