//! # convo-engine — the zero-latency MIMO convolution engine
//!
//! A linear, time-invariant vehicle with `m` inputs and `p` outputs is held as
//! one *kernel* per (output `i`, input `j`) pair that is present. The kernel is
//! the increment sequence of the pair's motion signature (its step response
//! `H`) on the program cycle `dt`:
//!
//! ```text
//! w[0] = H(dt),   w[k] = H((k+1)·dt) − H(k·dt)   (k ≥ 1)
//! ```
//!
//! This is the paper's `Ḣ_K Δτ` of Eq. (3), read as increments of the step
//! response (its footnote §: the pilot's input is a series of small steps). With
//! these weights the discrete convolution
//!
//! ```text
//! G_N = Σ_{K ≤ N} F_K · w[N − K]                                   (Eq. 3)
//! ```
//!
//! is *exactly* the continuous system's response at the end of cycle `N`,
//! time `(N+1)·dt`, when each input is held constant over its cycle. Direct
//! feedthrough is included (`H(0⁺) ≠ 0`, the paper's Eq. 2), since it is part
//! of `w[0]`.
//!
//! ## The partial-answer split (Eqs. 4–5)
//!
//! Every cycle is two calls:
//!
//! * [`Engine::respond`] — `G_i = PA_i[0] + Σ_j w_ij[0]·F_j`: one multiply-add
//!   per pair and nothing else. The real-time loop sends these outputs at once.
//! * [`Engine::advance`] — afterwards, folds the same inputs into the partial
//!   answers of all future cycles, `PA[k−1] ← PA[k] + w[k]·F` (Eq. 5; the
//!   shift is a ring-buffer index, not a copy).
//!
//! ## Integrated outputs
//!
//! Outputs whose step responses never settle (heading, altitude, position:
//! single and double integrators) are held by the `r`-th difference of their
//! kernels, which does decay, and the engine accumulates that output `r` times
//! (the paper: "those that do not usually have derivatives that do; these can
//! be used instead, requiring that the corresponding outputs be integrated").
//! With `w⁽¹⁾[0] = w[0]`, `w⁽¹⁾[k] = w[k] − w[k−1]`, and `z_N = Σ F_K w⁽¹⁾[N−K]`,
//! `G_N = Σ_{M ≤ N} z_M` exactly; order 2 applies this twice. The order is a
//! property of the output: every pair into output `i` is stored with the same
//! order `r_i` (see [`EngineSpec::output_order`]).
//!
//! ## Modal tails
//!
//! A set built from a model may hold each kernel as an FIR head plus the
//! exact recursion of its slow modes ([`tail`]: `v_ij[k] = h_ij[k] + [k ≥ 1]
//! c_ij a^(k−1) b_j`). The [`Engine`] flies the tail beside whatever
//! strategy folds the heads ([`bank`]): `advance` steps the slow states
//! `x_j ← a x_j + b_j F_j` after the strategy and computes their share of the
//! next cycle, `T_i = Σ_j c_ij x_j`; `respond` adds `T_i` to the strategy's
//! `z_i` — one addition per output, so the split of Eqs. 4–5 is kept. A
//! library's configurations each have their own tail (a slot of a shared
//! bank); after a `continue` switch the old slot evolves freely, so past
//! inputs finish through the old slow modes, and the exported state holds
//! every slot ([`switch`]). [`Kernels::tail_multiply_adds`] is the tail's
//! cost per cycle.
//!
//! ## Strategies
//!
//! How the partial answers are kept is a [`Strategy`], flying a prepared
//! [`Form`] of the kernels (made off the cycle thread, swapped in by the
//! `continue` switch, [`Engine::switch_form`]):
//!
//! * the direct form ([`DirectForm`], the paper's algorithm: every tap folded
//!   every cycle);
//! * the zero-latency partitioned FFT ([`partitioned`]: a direct head, then
//!   FFT partitions of growing size, MIMO-shared spectra, each block's
//!   transforms spread over the cycles it has), whose partial answers are the
//!   same array, so export, import and both switches work alike;
//! * the paper's two-speed split ([`split`]: a head every cycle, the tail
//!   every `n`-th cycle from block sums, with the error it adds bounded);
//! * the naive history sum ([`NaiveHistory`], the alternative the paper
//!   improves upon, kept as a reference and a benchmark baseline; it does
//!   not switch, and neither the planner nor a flight configuration picks
//!   it: see its module).
//!
//! The [`plan`](mod@plan) module chooses among them (and per pair, which kernels are
//! short enough to stay whole in the direct form) from a cost model
//! calibrated on the machine. [`batch`] convolves a whole record by block
//! FFT for batch runs; [`measure`] times a set cycle by cycle (`convo bench`).
//! One FFT module, [`fft`], serves the replay, the partitioned form and batch.
//!
//! ## Cycle protocol
//!
//! A cycle is `respond` (any number of times: the last inputs given count,
//! and each call gives the same outputs for the same inputs) and then one
//! `advance`. An `advance` with no `respond` in its cycle holds the previous
//! cycle's inputs (a zero-order hold, as a missed sample would), so the
//! integrators and partial answers never disagree.
//!
//! ## Switching configurations
//!
//! Kernels can be swapped in flight with `continue` semantics
//! ([`Engine::switch_continue`]), and the partial-answer state exported,
//! imported or added for `replay` semantics ([`Engine::export_state`],
//! [`Engine::import_state`], [`Engine::add_state`]); the math of both is in
//! the [`switch`] module.
//!
//! ## Example
//!
//! ```
//! use convo_engine::{Engine, EngineSpec, Kernels, PairKernel};
//!
//! // One input, two outputs: a first-order lag (order 0) and an integrator
//! // (order 1, stored as the first difference of its kernel: [c·dt]).
//! let lag = PairKernel { input: 0, output: 0, taps: vec![0.2, 0.16, 0.128, 0.1024] };
//! let integrator = PairKernel { input: 0, output: 1, taps: vec![0.04] };
//! let spec = EngineSpec { n_inputs: 1, n_outputs: 2, output_order: vec![0, 1], pairs: vec![lag, integrator], tail: None };
//! let mut engine = Engine::new(&spec)?;
//! let mut g = [0.0; 2];
//! for _ in 0..3 {
//!     engine.respond(&[1.0], &mut g); // send g now …
//!     engine.advance(); // … then do the deferred work
//! }
//! assert!((g[0] - (0.2 + 0.16 + 0.128)).abs() < 1e-15 && (g[1] - 0.12).abs() < 1e-15);
//!
//! // A library of two configurations; switch in flight with `continue` semantics.
//! let mut faster = spec.clone();
//! faster.pairs[0].taps = vec![0.5, 0.25];
//! let mut kernels = Kernels::for_configurations(&[spec, faster])?;
//! let mut next = kernels.pop().unwrap();
//! let mut engine = Engine::from_kernels(kernels.pop().unwrap());
//! engine.respond(&[1.0], &mut g);
//! engine.advance();
//! engine.switch_continue(&mut next)?; // `next` now holds the first configuration
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Real time
//!
//! In steady state `respond`, `advance` and the switch calls allocate nothing,
//! take no lock and make no system call; all memory is sized when the engine
//! (or the [`Kernels`] and [`EngineState`] handed to it) is made. The modal
//! tails' states are sized for every slot of the bank when the engine is
//! made, and a switch compares the bank's pointer (its contents if prepared
//! apart; no reference count is touched on the cycle). Inputs must
//! be finite: guarding against non-finite samples is the caller's job (the
//! flight loop never passes one).

pub mod bank;
pub mod batch;
mod direct;
pub mod fft;
mod form;
mod kernels;
pub mod measure;
mod naive;
pub mod partitioned;
pub mod plan;
mod spec;
pub mod split;
pub mod switch;
pub mod tail;

pub use bank::{TailBank, TailStates};
pub use direct::{DirectForm, Load};
pub use form::{Choice, Form, StrategyKind, CALIBRATION_BUDGET};
pub use kernels::Kernels;
pub use naive::NaiveHistory;
pub use partitioned::{ItemCosts, Layout, Partitioned, PartitionedForm};
pub use plan::{plan, plan_for, Candidate, CostModel, Plan, PlanError, Request};
pub use spec::{EngineSpec, PairKernel, SpecError, MAX_ORDER};
pub use split::{Split, SplitForm};
pub use switch::{EngineState, InputHistory, PartialAnswers, PendingWork, SwitchError};
pub use tail::{ModalTail, TailError, TailRow};

use switch::integrate;

/// How the convolution sums of the stored kernels are computed.
///
/// A strategy computes `z_i = Σ_j Σ_K F_j,K · v_ij[N−K]` for the stored-form
/// kernels `v` (the kernels already differenced to their output's order); the
/// [`Engine`] does the integration, and flies a modal tail ([`bank`]) beside
/// the strategy, which folds the FIR heads only. The contract is the paper's split:
/// `respond` may only do the multiply-adds of the current input with the first
/// tap; everything else belongs in `advance`.
///
/// The switching methods have defaults that refuse ([`SwitchError::Unsupported`]);
/// a strategy that keeps partial answers implements them.
pub trait Strategy: Send {
    /// Computes this cycle's stored-form outputs `z` (length `p`) from the
    /// inputs `f` (length `m`) and the partial answers; remembers `f` for
    /// [`Strategy::advance`]. Calling it twice in one cycle gives the same `z`.
    fn respond(&mut self, f: &[f64], z: &mut [f64]);
    /// Folds the inputs of the last `respond` into the partial answers of all
    /// future cycles and moves to the next cycle.
    fn advance(&mut self);
    /// Forgets all past inputs (the vehicle back at trim).
    fn reset(&mut self);
    /// A short name for reports (`"direct"`, `"naive"`, …).
    fn name(&self) -> &'static str;

    /// Whether `respond` is cheap (one multiply-add per pair), so that the
    /// end of [`Engine::advance`] may run it once to bring its data and code
    /// into cache for the next cycle (not for a strategy that sums the
    /// whole history at output time).
    fn cheap_respond(&self) -> bool {
        true
    }

    /// Partial answers kept per output (empty if the strategy keeps none).
    fn ring_capacity(&self) -> &[usize] {
        &[]
    }

    /// Exchanges the strategy's kernels with `kernels` (at a cycle boundary),
    /// keeping the partial answers: the `continue` switch.
    fn swap_kernels(&mut self, kernels: &mut Kernels) -> Result<(), SwitchError> {
        let _ = kernels;
        Err(SwitchError::Unsupported { strategy: self.name() })
    }

    /// Exchanges the strategy's prepared form with `form` (at a cycle
    /// boundary), keeping the partial answers: the `continue` switch.
    fn swap_form(&mut self, form: &mut Form) -> Result<(), SwitchError> {
        let _ = form;
        Err(SwitchError::Unsupported { strategy: self.name() })
    }

    /// Writes the partial answers, in future-cycle order, into `pa` (a
    /// strategy may first complete work it had deferred, hence `&mut`).
    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        let _ = pa;
        Err(SwitchError::Unsupported { strategy: self.name() })
    }

    /// A buffer for [`Strategy::export_deferred`] shaped for this strategy
    /// (empty if it defers no work). Allocates: make it before flying.
    fn pending_buffer(&self) -> PendingWork {
        PendingWork::default()
    }

    /// As [`Strategy::export_partial_answers`], but work the strategy has
    /// deferred is not done: it is copied into `pending` (made by
    /// [`Strategy::pending_buffer`]), to be completed off the cycle thread
    /// ([`EngineState::complete_pending`]). The default completes it.
    fn export_deferred(
        &mut self,
        pa: &mut PartialAnswers,
        pending: &mut PendingWork,
    ) -> Result<(), SwitchError> {
        pending.deactivate();
        self.export_partial_answers(pa)
    }

    /// Replaces the partial answers by `pa`, or adds `pa` to them.
    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        let _ = (pa, load);
        Err(SwitchError::Unsupported { strategy: self.name() })
    }
}

/// The engine: a strategy plus the output integrators.
pub struct Engine {
    strategy: Box<dyn Strategy>,
    order: Vec<u8>,
    /// Committed integrator states, `MAX_ORDER` per output.
    acc: Vec<[f64; MAX_ORDER]>,
    /// Integrator states computed by the last `respond`, committed by `advance`.
    pending: Vec<[f64; MAX_ORDER]>,
    z: Vec<f64>,
    /// The inputs of the last `respond` (held if a cycle has none).
    held: Vec<f64>,
    /// Outputs of an implicit `respond` (an `advance` without one).
    scratch: Vec<f64>,
    responded: bool,
    cycle: u64,
    /// The modal tail ([`bank`]): the slow states of every slot, the slot
    /// taking the inputs, and their share `T_i` of the next cycle's `z_i`.
    tail: TailStates,
    tail_active: usize,
    tail_next: Vec<f64>,
}

impl Engine {
    /// An engine in the direct form (the paper's partial-answer algorithm).
    pub fn new(spec: &EngineSpec) -> Result<Engine, SpecError> {
        Ok(Engine::from_kernels(Kernels::new(spec)?))
    }

    /// An engine in the direct form around prepared kernels, with their ring
    /// capacities (from [`Kernels::for_configurations`] it can switch to any
    /// configuration of the library).
    pub fn from_kernels(kernels: Kernels) -> Engine {
        Engine::from_form(Form::Direct(kernels))
    }

    /// An engine flying a prepared form with the form's strategy.
    pub fn from_form(form: Form) -> Engine {
        let order = form.kernels().order.clone();
        let m = form.kernels().n_inputs;
        let tail = form.kernels().tail.clone();
        let mut engine = Engine::assemble(order, m, form.into_strategy());
        engine.fly_tail(tail);
        engine
    }

    /// An engine for `spec` in the strategy `kind`.
    pub fn with_kind(spec: &EngineSpec, kind: StrategyKind) -> Result<Engine, SpecError> {
        Ok(Engine::from_form(Form::prepare(Kernels::new(spec)?, kind)))
    }

    /// An engine that sums the whole input history at output time.
    pub fn naive(spec: &EngineSpec) -> Result<Engine, SpecError> {
        spec.validate()?;
        Ok(Engine::with_strategy(spec, Box::new(NaiveHistory::new(spec))))
    }

    /// An engine around a strategy made for `spec`.
    /// The engine flies the spec's modal tail beside the strategy.
    pub fn with_strategy(spec: &EngineSpec, strategy: Box<dyn Strategy>) -> Engine {
        let mut engine = Engine::assemble(spec.output_order.clone(), spec.n_inputs, strategy);
        let bank = bank::TailBank::of(&[(spec.tail.as_ref(), &spec.output_order[..])], spec.n_inputs);
        engine.fly_tail(bank.map(|bank| bank::TailRef { bank, slot: 0 }));
        engine
    }

    fn fly_tail(&mut self, tail: Option<bank::TailRef>) {
        self.tail_active = tail.as_ref().map_or(0, |t| t.slot);
        self.tail = TailStates::zeroed(tail.map(|t| t.bank));
    }

    fn assemble(order: Vec<u8>, n_inputs: usize, strategy: Box<dyn Strategy>) -> Engine {
        let p = order.len();
        Engine {
            strategy,
            order,
            acc: vec![[0.0; MAX_ORDER]; p],
            pending: vec![[0.0; MAX_ORDER]; p],
            z: vec![0.0; p],
            held: vec![0.0; n_inputs],
            scratch: vec![0.0; p],
            responded: false,
            cycle: 0,
            tail: TailStates::zeroed(None),
            tail_active: 0,
            tail_next: vec![0.0; p],
        }
    }

    /// Number of inputs `m`.
    pub fn n_inputs(&self) -> usize {
        self.held.len()
    }

    /// Number of outputs `p`.
    pub fn n_outputs(&self) -> usize {
        self.order.len()
    }

    /// Integration order of each output.
    pub fn output_order(&self) -> &[u8] {
        &self.order
    }

    /// The strategy's name.
    pub fn strategy_name(&self) -> &'static str {
        self.strategy.name()
    }

    /// Cycles advanced since the engine was made or reset: the number `N` of
    /// the cycle the next `respond` computes.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// Partial answers kept per output (empty for a strategy without rings).
    pub fn ring_capacity(&self) -> &[usize] {
        self.strategy.ring_capacity()
    }

    /// This cycle's outputs `G_N` from this cycle's inputs `F_N`: one
    /// multiply-add per pair, plus `r_i` additions for an integrated output.
    ///
    /// # Panics
    /// If `inputs.len() != m` or `outputs.len() != p` (a programming error).
    pub fn respond(&mut self, inputs: &[f64], outputs: &mut [f64]) {
        assert_eq!(inputs.len(), self.held.len(), "respond: wrong number of inputs");
        assert_eq!(outputs.len(), self.order.len(), "respond: wrong number of outputs");
        self.held.copy_from_slice(inputs);
        self.compute(inputs, outputs);
    }

    fn compute(&mut self, inputs: &[f64], outputs: &mut [f64]) {
        self.strategy.respond(inputs, &mut self.z);
        for (i, out) in outputs.iter_mut().enumerate() {
            self.pending[i] = self.acc[i];
            let z = self.z[i] + self.tail_next[i];
            *out = integrate(&mut self.pending[i], self.order[i] as usize, z);
        }
        self.responded = true;
    }

    /// Folds this cycle's inputs into the partial answers of the future and
    /// commits the integrators: the deferred work of the cycle. Without a
    /// `respond` in this cycle the previous inputs are held.
    pub fn advance(&mut self) {
        if !self.responded {
            // Moving the buffers out and back allocates nothing.
            let (held, mut scratch) = (std::mem::take(&mut self.held), std::mem::take(&mut self.scratch));
            self.compute(&held, &mut scratch);
            (self.held, self.scratch) = (held, scratch);
        }
        self.strategy.advance();
        self.advance_tail();
        self.acc.copy_from_slice(&self.pending);
        self.cycle += 1;
        if self.strategy.cheap_respond() {
            // Run the `respond` path once on the held inputs, into scratch:
            // behind a fold that has just streamed the taps through the
            // caches, the next `respond` would otherwise find its data and
            // its instructions in far caches at output time (BENCHMARKS.md,
            // `respond` as it is flown). Everything it writes the next
            // `respond` writes again (the held inputs are the ones the
            // strategy folded), and an `advance` without a `respond` computes
            // from the same held inputs.
            let (held, mut scratch) = (std::mem::take(&mut self.held), std::mem::take(&mut self.scratch));
            self.compute(&held, &mut scratch);
            (self.held, self.scratch) = (held, scratch);
        }
        self.responded = false;
    }

    /// The modal tail's deferred work: fold this cycle's inputs into the slow
    /// states, then their share of the next cycle ([`bank`]).
    fn advance_tail(&mut self) {
        if self.tail.bank().is_some() {
            self.tail.step(self.tail_active, Some(&self.held));
            self.tail.contribution(&mut self.tail_next, |_| true);
        }
    }

    /// The slot of `kernels`' tail in this engine's bank, or why they cannot be flown.
    fn tail_slot(&self, kernels: &Kernels) -> Result<usize, SwitchError> {
        self.tail.slot_of(kernels.tail.as_ref()).ok_or(SwitchError::TailBankDiffers)
    }

    /// Back to trim: forgets every past input; the cycle count restarts at 0.
    pub fn reset(&mut self) {
        self.strategy.reset();
        self.tail.clear();
        self.tail_next.iter_mut().for_each(|v| *v = 0.0);
        for a in self.acc.iter_mut().chain(self.pending.iter_mut()) {
            *a = [0.0; MAX_ORDER];
        }
        self.z.iter_mut().for_each(|v| *v = 0.0);
        self.held.iter_mut().for_each(|v| *v = 0.0);
        self.responded = false;
        self.cycle = 0;
    }

    fn at_boundary(&self) -> Result<(), SwitchError> {
        if self.responded {
            Err(SwitchError::MidCycle)
        } else {
            Ok(())
        }
    }

    /// The `continue` switch ([`switch`]): from this cycle on, new inputs go
    /// through `kernels`, past inputs finish through the kernels flown so
    /// far, which come back in `kernels` (keep them to switch back). Only at a
    /// cycle boundary; O(p), no allocation. On error nothing changes.
    pub fn switch_continue(&mut self, kernels: &mut Kernels) -> Result<(), SwitchError> {
        self.at_boundary()?;
        let slot = self.tail_slot(kernels)?;
        self.strategy.swap_kernels(kernels)?;
        self.tail_active = slot;
        Ok(())
    }

    /// The `continue` switch for any strategy: as [`Engine::switch_continue`]
    /// with a prepared form (of this engine's strategy, from
    /// [`Form::for_configurations`]); the form flown so far comes back in
    /// `form`. The partitioned strategy computes the old form's pending
    /// blocks over the following cycles, spread like any block, with spectra
    /// it shares with the returned form (see [`partitioned`]): the swap moves
    /// pointers. On error nothing changes.
    pub fn switch_form(&mut self, form: &mut Form) -> Result<(), SwitchError> {
        self.at_boundary()?;
        let slot = self.tail_slot(form.kernels())?;
        self.strategy.swap_form(form)?;
        self.tail_active = slot;
        Ok(())
    }

    /// A state at trim shaped for this engine, with the buffer for its
    /// strategy's pending work ([`Engine::export_state_deferred`]; allocates:
    /// make it before flying).
    pub fn zeroed_state(&self) -> EngineState {
        EngineState {
            cycle: 0,
            order: self.order.clone(),
            partial_answers: PartialAnswers::zeroed(self.strategy.ring_capacity()),
            integrators: vec![[0.0; MAX_ORDER]; self.order.len()],
            tail: TailStates::zeroed(self.tail.bank().cloned()),
            pending: self.strategy.pending_buffer(),
        }
    }

    /// Copies the engine's state at this cycle boundary into `state` (shaped
    /// by [`Engine::zeroed_state`] or [`EngineState::zeroed`]), completing
    /// first the block work a strategy has deferred (the partitioned one's
    /// pending blocks, the split's pending block: up to a block's work of
    /// every level at once). No allocation. [`Engine::export_state_deferred`]
    /// leaves that work to be done off the cycle thread.
    pub fn export_state(&mut self, state: &mut EngineState) -> Result<(), SwitchError> {
        self.export(state, false)
    }

    /// The `replay` switch's export without a spike: as
    /// [`Engine::export_state`], but the work the strategy has deferred is
    /// not done on the cycle thread: the partial answers are copied as they
    /// are, with a copy of the pending work's description (its inputs, its
    /// progress, and a shared reference to the kernels it belongs to) into
    /// the state's buffer ([`Engine::zeroed_state`] makes one). O(state), no
    /// allocation; the engine flies on unchanged. The state is complete once
    /// [`EngineState::complete_pending`] has run, off the cycle thread
    /// ([`EngineState::replay_correction`] and [`EngineState::subtract`] do
    /// it); into a state without the buffer this is [`Engine::export_state`].
    pub fn export_state_deferred(&mut self, state: &mut EngineState) -> Result<(), SwitchError> {
        self.export(state, true)
    }

    fn export(&mut self, state: &mut EngineState, deferred: bool) -> Result<(), SwitchError> {
        self.at_boundary()?;
        state.check_order(&self.order)?;
        if !state.tail.same_bank(&self.tail) {
            return Err(SwitchError::TailBankDiffers);
        }
        if deferred {
            self.strategy.export_deferred(&mut state.partial_answers, &mut state.pending)?;
        } else {
            self.strategy.export_partial_answers(&mut state.partial_answers)?;
            state.pending.deactivate();
        }
        state.integrators.copy_from_slice(&self.acc);
        state.tail.combine(&self.tail, |_, b| b);
        state.cycle = self.cycle;
        Ok(())
    }

    /// Makes `state` the engine's state; it must be for this very cycle. No allocation.
    pub fn import_state(&mut self, state: &EngineState) -> Result<(), SwitchError> {
        self.load(state, Load::Replace)
    }

    /// Adds `state` to the engine's state (superposition; the `replay`
    /// correction of [`switch`]). A state for an earlier cycle is first
    /// carried to this one by free evolution, in place
    /// ([`EngineState::advance_free`]). No allocation.
    pub fn add_state(&mut self, state: &mut EngineState) -> Result<(), SwitchError> {
        if state.has_pending() {
            return Err(SwitchError::PendingWork);
        }
        if state.cycle < self.cycle {
            self.at_boundary()?;
            state.check_order(&self.order)?;
            state.partial_answers.check_shape(self.strategy.ring_capacity())?;
            if !state.tail.same_bank(&self.tail) {
                return Err(SwitchError::TailBankDiffers);
            }
            state.advance_free(self.cycle - state.cycle);
        }
        self.load(state, Load::Add)
    }

    fn load(&mut self, state: &EngineState, load: Load) -> Result<(), SwitchError> {
        self.at_boundary()?;
        if state.has_pending() {
            return Err(SwitchError::PendingWork);
        }
        if state.cycle != self.cycle {
            return Err(SwitchError::Cycle {
                state: state.cycle,
                engine: self.cycle,
                hint: "a state can only be imported at the boundary it was taken for (add_state carries an older one forward)",
            });
        }
        state.check_order(&self.order)?;
        if !state.tail.same_bank(&self.tail) {
            return Err(SwitchError::TailBankDiffers);
        }
        self.strategy.load_partial_answers(&state.partial_answers, load)?;
        self.tail.combine(&state.tail, if matches!(load, Load::Add) { |a, b| a + b } else { |_, b| b });
        self.tail.contribution(&mut self.tail_next, |_| true);
        for (a, b) in self.acc.iter_mut().zip(&state.integrators) {
            for (x, &y) in a.iter_mut().zip(b) {
                *x = match load {
                    Load::Replace => y,
                    Load::Add => *x + y,
                };
            }
        }
        Ok(())
    }
}
