//! Switching configurations in flight: the partial-answer state, and the two
//! switch semantics.
//!
//! ## The state at a cycle boundary
//!
//! Between `advance` of cycle `N − 1` and `respond` of cycle `N` an engine's
//! whole memory of the past is, per output `i` of order `r`:
//!
//! * the partial answers `PA_i[k]`, `k = 0 … C_i − 1` (`C_i` the ring
//!   capacity): the part of the stored-form output `z_{N+k}` already fixed by
//!   past inputs,
//!   `PA_i[k] = Σ_j Σ_{d ≥ 1} F_{j,N−d} · v_ij[k + d]` (the brace of Eq. 4d);
//! * the integrator states `A_i[l]`, `l < r`: the `(l+1)`-fold running sums of
//!   `z` up to cycle `N − 1`.
//!
//! * with modal tails ([`crate::bank`]), the slow states `x_s,j` of every
//!   slot `s` of the library's bank and input `j`: the tail's memory,
//!   `x_s,j = Σ_{K<N, K flown in s} a_s^(N−1−K)·b_s,j·F_j,K`.
//!
//! [`EngineState`] holds exactly this, ordered by future cycle (entry `k` is
//! for cycle `N + k`, whatever the ring's head), so it can be exported,
//! imported or added into any engine with the same orders and capacities.
//!
//! ## `continue`: keep the partial answers, change the kernels
//!
//! [`crate::Engine::switch_continue`] swaps the kernel store in place at a
//! cycle boundary `S`. The partial answers (and integrator states) carry the
//! old kernels' response to inputs before `S`; every input from `S` on is
//! folded with the new kernels. So for `N ≥ S`
//!
//! ```text
//! G_N = Σ_{K<S} F_K w_old[N−K] + Σ_{S≤K≤N} F_K w_new[N−K]
//! ```
//!
//! — past inputs finish through the old dynamics, new ones go through the new
//! (bumpless: `G` does not jump at `S`). With modal tails the switch makes the
//! new configuration's slot the one that takes the inputs; the old slot's
//! states evolve freely, `x ← a_old·x`, and keep adding `c_old·x`, so the
//! old kernels' tails are finished exactly, forever (an exactly zero state
//! costs nothing). This needs both configurations at the
//! same integration orders (the integrators are shared) and rings long enough
//! for the longest kernel of either: [`crate::Kernels::for_configurations`]
//! arranges both. The swap is a pointer exchange: no allocation, O(p) checks.
//!
//! ## `replay`: as if the new configuration had been flown all along
//!
//! The state for kernels `v` after the inputs `F_K`, `K < N`, is computed
//! directly from a window of the input history ([`EngineState::replay`]): the
//! partial answers need only the last `L − 1` inputs (formula above), and the
//! integrator states need only the last `L` values of the running sums of the
//! inputs, because a running sum commutes with convolution:
//!
//! ```text
//! A_i[l] = (C^{l+1} z)_{N−1} = Σ_j Σ_{k<L} v_ij[k] · (C^{l+1} F_j)_{N−1−k}
//! ```
//!
//! where `C` is the running sum. The tail of slot `s` needs the whole
//! history, not a window: [`InputHistory::with_tails`] keeps *shadow* states
//! `y_q,j(T) = Σ_{K<T} a^(T−1−K)·b_j·(C^q F_j)_K` at the window's oldest cycle
//! `T` (advanced by every sample leaving the window, `q ≤` the highest order
//! of an output with a tail), and the replay runs them on through the window:
//! `x_j = y_0,j(N)` and, for an integrated output, the tail's share of the
//! integrators is `A_i[l] += Σ_j c_ij·y_{l+1},j(N−1)` (the running sum again
//! commutes with the convolution). Every other slot of the replayed state is
//! zero: the new configuration has flown all along. [`InputHistory`] keeps that window and the
//! running sums (pushing a sample is `(1 + MAX_ORDER)·m` additions, no
//! allocation). The partial answers are a correlation of the input window
//! with the kernels, computed by FFT: O(L log L) per pair, off the real-time
//! thread.
//!
//! By then the real-time thread has flown on, so the state is not imported but
//! *added* as a correction, using superposition:
//!
//! 1. at boundary `S` the real-time thread exports its state `X_S` into a
//!    preallocated [`EngineState`] and switches with `continue`. The export
//!    is [`crate::Engine::export_state_deferred`]: block work a strategy has
//!    not yet added into the rings (the partitioned form's pending blocks,
//!    the split's pieces) is part of `X_S` — the engine will add it whatever
//!    it flies next — but is not done here: its description (the inputs,
//!    the progress, a shared reference to the kernels it belongs to) is
//!    copied with the rings, O(state), no allocation;
//! 2. off the thread: the pending work is completed into the copy
//!    ([`EngineState::complete_pending`], through the same operations the
//!    engine performs, so `X_S` is exactly its memory), then
//!    `Δ = replay(new, inputs < S) − X_S` — the difference
//!    between the new dynamics' and the engine's memory of inputs before `S`
//!    ([`EngineState::replay_correction`] does both; the history may have run on past
//!    `S` meanwhile);
//! 3. at any later boundary `N` the real-time thread calls
//!    [`crate::Engine::add_state`]: `Δ` is carried from `S` to `N` by free
//!    evolution (no input: the ring shifts and the integrators run on,
//!    [`EngineState::advance_free`], O(C) whatever `N − S`; with tails the
//!    slow states evolve too: `x ← a^(N−S)·x` by repeated squaring, or, where
//!    an integrated output has a tail, N − S tail steps while they are not zero) and added.
//!
//! From `N` on the engine is exactly in the state the new configuration would
//! have after all inputs; between `S` and `N` it flew `continue`. Every step on
//! the real-time thread is allocation- and lock-free, and none does a
//! strategy's deferred work at once: the switch cycle costs the swap (moving
//! pointers), the copy of the state, and the cycle itself. A state still
//! holding pending work is refused by [`crate::Engine::import_state`] and
//! [`crate::Engine::add_state`] ([`SwitchError::PendingWork`]);
//! [`crate::Engine::export_state`] completes the work at once instead, for a
//! state to import directly.

use crate::bank::{Shadow, TailStates};
use crate::fft::{multiply_add_conj, Complex64, RealFft};
use crate::{Kernels, MAX_ORDER};

/// Why a switch, export or import cannot be done. Nothing is changed when one is returned.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum SwitchError {
    #[error(
        "the {strategy} strategy cannot switch kernels or move its partial answers (it is a reference \
         for tests and benchmarks); fly the direct or partitioned form"
    )]
    Unsupported { strategy: &'static str },
    #[error(
        "the {strategy} strategy flies prepared forms, not bare kernels; prepare the configurations with \
         Form::for_configurations and switch with Engine::switch_form"
    )]
    NeedsForm { strategy: &'static str },
    #[error("the engine flies the {engine} strategy but the form is for {other}; prepare every configuration for one strategy")]
    FormDiffers { engine: &'static str, other: &'static str },
    #[error(
        "the form's partitions differ from the engine's; prepare the configurations together \
         (Form::for_configurations) so they share one layout"
    )]
    LayoutDiffers,
    #[error("a switch must happen at a cycle boundary: call advance() after respond() first")]
    MidCycle,
    #[error("the engine has {engine} {what} but the kernels or state have {other}; switch only within one library")]
    Channels { what: &'static str, engine: usize, other: usize },
    #[error(
        "output {output} has integration order {engine} in the engine but {other} in the kernels or state; \
         prepare the configurations together with Kernels::for_configurations"
    )]
    OrderDiffers { output: usize, engine: u8, other: u8 },
    #[error(
        "output {output}: a kernel of {length} taps does not fit the engine's ring of {capacity}; make the engine \
         from Kernels::for_configurations so its rings fit every configuration"
    )]
    TooLong { output: usize, length: usize, capacity: usize },
    #[error("output {output}: the state holds {other} partial answers but the engine's ring holds {engine}; make the state with this engine's zeroed_state()")]
    Capacity { output: usize, engine: usize, other: usize },
    #[error("the state is for cycle {state} but the engine is at cycle {engine}; {hint}")]
    Cycle { state: u64, engine: u64, hint: &'static str },
    #[error("the input history keeps {window} cycles but the longest kernel has {needed} taps; keep a longer window")]
    HistoryTooShort { window: usize, needed: usize },
    #[error(
        "the kernels or state belong to another library's modal tails; prepare every configuration together \
         (Kernels::for_configurations or Form::for_configurations) and make states with this engine's zeroed_state()"
    )]
    TailBankDiffers,
    #[error(
        "the state holds block work still to be done (exported by export_state_deferred); complete it off the \
         cycle thread with EngineState::complete_pending first"
    )]
    PendingWork,
    #[error(
        "the kernels have a modal tail but the input history does not keep its states; make the history with \
         InputHistory::with_tails for this library"
    )]
    HistoryWithoutTails,
}

/// Partial answers of every output, in future-cycle order (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct PartialAnswers {
    capacity: Vec<usize>,
    start: Vec<usize>,
    values: Vec<f64>,
}

impl PartialAnswers {
    /// All zero, `capacity[i]` entries for output `i`.
    pub fn zeroed(capacity: &[usize]) -> PartialAnswers {
        let mut start = Vec::with_capacity(capacity.len());
        let mut total = 0;
        for &c in capacity {
            start.push(total);
            total += c;
        }
        PartialAnswers { capacity: capacity.to_vec(), start, values: vec![0.0; total] }
    }

    /// Entries per output.
    pub fn capacity(&self) -> &[usize] {
        &self.capacity
    }

    /// Output `i`'s run: entry `k` belongs to the `k`-th cycle from the boundary.
    pub fn output(&self, i: usize) -> &[f64] {
        &self.values[self.start[i]..self.start[i] + self.capacity[i]]
    }

    /// Output `i`'s run, mutable.
    pub fn output_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.values[self.start[i]..self.start[i] + self.capacity[i]]
    }

    /// Every value, output after output.
    pub(crate) fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Checks that `other` has these capacities.
    pub(crate) fn check_shape(&self, other: &[usize]) -> Result<(), SwitchError> {
        if self.capacity.len() != other.len() {
            return Err(SwitchError::Channels {
                what: "outputs",
                engine: self.capacity.len(),
                other: other.len(),
            });
        }
        match self.capacity.iter().zip(other).position(|(a, b)| a != b) {
            Some(output) => {
                Err(SwitchError::Capacity { output, engine: self.capacity[output], other: other[output] })
            }
            None => Ok(()),
        }
    }
}

/// The `l`-fold running sums of an output, advanced by one cycle of stored-form
/// value `z`; returns the output (`z` itself for order 0).
pub(crate) fn integrate(acc: &mut [f64; MAX_ORDER], order: usize, z: f64) -> f64 {
    let mut v = z;
    for a in &mut acc[..order] {
        v += *a;
        *a = v;
    }
    v
}

/// An engine's whole memory of the past at a cycle boundary (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct EngineState {
    /// The cycle that the next `respond` computes (cycles flown so far).
    pub cycle: u64,
    pub(crate) order: Vec<u8>,
    /// Partial answers per output.
    pub partial_answers: PartialAnswers,
    /// Integrator states per output (`A_i[l]`, unused levels zero).
    pub integrators: Vec<[f64; MAX_ORDER]>,
    /// The slow states of every slot of the library's modal tails
    /// ([`crate::bank`]; empty without tails).
    pub tail: TailStates,
    /// Block work the strategy had not yet added into the partial answers
    /// at a deferred export ([`crate::Engine::export_state_deferred`]), and
    /// the buffer for it.
    pub(crate) pending: PendingWork,
}

/// The work a strategy had deferred at an export, not yet in the partial
/// answers: a copy of its description (the inputs, the progress, and the
/// kernels they belong to, shared), sized when the state was made
/// ([`crate::Engine::zeroed_state`]) so that the export allocates nothing
/// (see [`crate::partitioned`] and [`crate::split`]). Completed off the cycle
/// thread by [`EngineState::complete_pending`].
#[derive(Clone, Default)]
pub struct PendingWork {
    pub(crate) partitioned: Option<Box<crate::partitioned::Pending>>,
    pub(crate) split: Option<Box<crate::split::Pending>>,
}

impl PendingWork {
    /// It holds work not yet added into the partial answers.
    pub fn is_active(&self) -> bool {
        self.partitioned.as_ref().is_some_and(|p| p.active) || self.split.as_ref().is_some_and(|p| p.active)
    }

    /// Forgets the work (the buffers stay).
    pub(crate) fn deactivate(&mut self) {
        if let Some(p) = &mut self.partitioned {
            p.active = false;
        }
        if let Some(p) = &mut self.split {
            p.active = false;
        }
    }

    /// Adds the work into `pa`, the partial answers exported with it.
    fn complete(&mut self, pa: &mut PartialAnswers) {
        if let Some(p) = &mut self.partitioned {
            p.complete(pa);
        }
        if let Some(p) = &mut self.split {
            p.complete(pa);
        }
    }
}

impl std::fmt::Debug for PendingWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PendingWork").field("active", &self.is_active()).finish()
    }
}

/// Two states compare equal only when neither holds pending work (compare
/// completed states: [`EngineState::complete_pending`]).
impl PartialEq for PendingWork {
    fn eq(&self, other: &PendingWork) -> bool {
        !self.is_active() && !other.is_active()
    }
}

impl EngineState {
    /// A state at trim for an engine made from (or switchable to) `kernels`.
    pub fn zeroed(kernels: &Kernels) -> EngineState {
        EngineState {
            cycle: 0,
            order: kernels.order.clone(),
            partial_answers: PartialAnswers::zeroed(&kernels.capacity),
            integrators: vec![[0.0; MAX_ORDER]; kernels.order.len()],
            tail: TailStates::zeroed(kernels.tail.as_ref().map(|t| t.bank.clone())),
            pending: PendingWork::default(),
        }
    }

    /// The state holds block work not yet in its partial answers (a
    /// deferred export, [`crate::Engine::export_state_deferred`]).
    pub fn has_pending(&self) -> bool {
        self.pending.is_active()
    }

    /// Exchanges the buffers for pending work ([`crate::Engine::export_state_deferred`])
    /// with `other`'s, so that a state made off the engine (a replay
    /// correction, which becomes a spare for the next export) gets the
    /// buffer of the state it corrects. Any work still pending moves with its buffer.
    pub fn swap_pending_buffer(&mut self, other: &mut EngineState) {
        std::mem::swap(&mut self.pending, &mut other.pending);
    }

    /// Completes the pending work of a deferred export: each pending block
    /// through the kernels it belongs to, added into the partial answers,
    /// exactly as the engine adds it in the cycles after the export. The
    /// state is then what [`crate::Engine::export_state`] would have given.
    /// No allocation, but up to a block's transforms of every level: run it
    /// off the cycle thread.
    pub fn complete_pending(&mut self) {
        self.pending.complete(&mut self.partial_answers);
    }

    /// Integration order of each output.
    pub fn output_order(&self) -> &[u8] {
        &self.order
    }

    pub(crate) fn check_order(&self, engine: &[u8]) -> Result<(), SwitchError> {
        if engine.len() != self.order.len() {
            return Err(SwitchError::Channels {
                what: "outputs",
                engine: engine.len(),
                other: self.order.len(),
            });
        }
        match engine.iter().zip(&self.order).position(|(a, b)| a != b) {
            Some(output) => {
                Err(SwitchError::OrderDiffers { output, engine: engine[output], other: self.order[output] })
            }
            None => Ok(()),
        }
    }

    /// Carries the state `cycles` cycles on with every input zero: each
    /// output's stored form is its next partial answer, which the integrators
    /// absorb, and the ring shifts. O(capacity) whatever `cycles` (the
    /// integrators' run after the ring empties is in closed form). No
    /// allocation. Pending work is completed first ([`EngineState::complete_pending`]).
    pub fn advance_free(&mut self, cycles: u64) {
        self.complete_pending();
        for i in 0..self.order.len() {
            let r = self.order[i] as usize;
            let run = self.partial_answers.output_mut(i);
            let used = run.len().min(usize::try_from(cycles).unwrap_or(usize::MAX));
            let acc = &mut self.integrators[i];
            for &z in &run[..used] {
                integrate(acc, r, z);
            }
            run.copy_within(used.., 0);
            let keep = run.len() - used;
            run[keep..].iter_mut().for_each(|v| *v = 0.0);
            // The remaining cycles have z = 0: A0 stays, A1 += n·A0, A2 += n·A1 + n(n+1)/2·A0.
            crate::bank::run_idle(acc, r, (cycles - used as u64) as f64);
        }
        // The tails' share, superposed (O(cycles) while a slow state is not zero).
        self.tail.advance_free(cycles, &self.order, &mut self.integrators);
        self.cycle += cycles;
    }

    /// `self −= other`, both for the same cycle and shape (a replay
    /// correction). Pending work of either is completed first (`other`'s in
    /// a copy: this allocates; off the cycle thread).
    pub fn subtract(&mut self, other: &EngineState) -> Result<(), SwitchError> {
        self.complete_pending();
        if other.has_pending() {
            let mut completed = other.clone();
            completed.complete_pending();
            return self.subtract(&completed);
        }
        if self.cycle != other.cycle {
            return Err(SwitchError::Cycle {
                state: other.cycle,
                engine: self.cycle,
                hint: "subtract states taken at the same boundary",
            });
        }
        other.check_order(&self.order)?;
        self.partial_answers.check_shape(other.partial_answers.capacity())?;
        if !self.tail.same_bank(&other.tail) {
            return Err(SwitchError::TailBankDiffers);
        }
        self.tail.combine(&other.tail, |a, b| a - b);
        for (a, b) in self.partial_answers.values.iter_mut().zip(&other.partial_answers.values) {
            *a -= b;
        }
        for (a, b) in self.integrators.iter_mut().zip(&other.integrators) {
            for (x, y) in a.iter_mut().zip(b) {
                *x -= y;
            }
        }
        Ok(())
    }

    /// The state the engine would have after flying `kernels` through every
    /// input in `history` from trim (module doc, `replay`). Allocates; run it
    /// off the real-time thread.
    pub fn replay(kernels: &Kernels, history: &InputHistory) -> Result<EngineState, SwitchError> {
        EngineState::replay_at(kernels, history, history.cycles)
    }

    /// As [`EngineState::replay`], for the boundary before cycle `at`
    /// (`at ≤ history.cycles()`): the inputs recorded since are left out, so
    /// the history may run on while a switch is being prepared, as long as
    /// its window still reaches back a kernel length before `at`.
    pub fn replay_at(kernels: &Kernels, history: &InputHistory, at: u64) -> Result<EngineState, SwitchError> {
        if history.n_inputs != kernels.n_inputs {
            return Err(SwitchError::Channels {
                what: "inputs",
                engine: kernels.n_inputs,
                other: history.n_inputs,
            });
        }
        if at > history.cycles {
            return Err(SwitchError::Cycle {
                state: at,
                engine: history.cycles,
                hint: "the history has not recorded that many cycles yet",
            });
        }
        let skip = usize::try_from(history.cycles - at).unwrap_or(usize::MAX);
        let needed = kernels.longest.iter().copied().max().unwrap_or(0).saturating_add(skip);
        if history.window < needed {
            return Err(SwitchError::HistoryTooShort { window: history.window, needed });
        }
        let shadow = match (&kernels.tail, &history.tails) {
            (None, _) => None,
            (Some(t), _) if t.bank.n_states(t.slot) == 0 => None,
            (Some(t), Some(s)) if crate::bank::same(&t.bank, s.bank()) => Some((t.slot, s)),
            (Some(_), _) => return Err(SwitchError::HistoryWithoutTails),
        };
        let mut state = EngineState::zeroed(kernels);
        state.cycle = at;
        if let Some((slot, shadow)) = shadow {
            // The tail: from the shadow at the window's oldest cycle through the window (module doc).
            let from = history.cycles.saturating_sub(history.window as u64);
            let sample = |j, k: u64| history.back(j, (history.cycles - k) as usize);
            shadow.replay(slot, (from, at), sample, &kernels.order, &mut state.tail, &mut state.integrators);
        }
        replay_partial_answers(kernels, history, skip, &mut state.partial_answers);
        for (output, input, v) in kernels.iter() {
            // A[l] = Σ_{k<L} v[k] (C^{l+1} F)_{N−1−k}
            let r = kernels.order[output] as usize;
            let acc = &mut state.integrators[output];
            for (k, &w) in v.iter().enumerate() {
                let sums = history.back(input, skip + k + 1);
                for l in 0..r {
                    acc[l] += w * sums[l + 1];
                }
            }
        }
        Ok(state)
    }
}

impl EngineState {
    /// The `replay` correction (module doc, step 2): the replayed state for
    /// `kernels` at the boundary `exported` was taken at, minus `exported`.
    /// Allocates; run it off the real-time thread, then hand the result to
    /// [`crate::Engine::add_state`].
    pub fn replay_correction(
        kernels: &Kernels,
        history: &InputHistory,
        exported: &EngineState,
    ) -> Result<EngineState, SwitchError> {
        let mut delta = EngineState::replay_at(kernels, history, exported.cycle)?;
        delta.subtract(exported)?;
        Ok(delta)
    }
}

/// `PA_i[k] = Σ_j Σ_{t ≥ 0} x_j[t]·u_ij[t + k]`, with `x_j[t] = F_{j,N−1−t}`
/// (the inputs, latest first) and `u_ij[s] = v_ij[s + 1]`: a correlation,
/// computed by FFT as `IFFT(Σ_j conj(X_j)·U_ij)/n` with `n ≥ 2·L` so that
/// nothing wraps round. O(n log n) per pair instead of O(L²).
fn replay_partial_answers(kernels: &Kernels, history: &InputHistory, skip: usize, pa: &mut PartialAnswers) {
    let longest = kernels.longest.iter().copied().max().unwrap_or(0);
    if longest < 2 {
        return; // no kernel reaches past the current cycle
    }
    let n = (2 * longest).next_power_of_two();
    let mut fft = RealFft::new(n);
    let scale = 1.0 / n as f64;
    let x: Vec<_> = (0..kernels.n_inputs)
        .map(|j| {
            let window: Vec<f64> = (0..longest - 1).map(|t| history.back(j, skip + t + 1)[0]).collect();
            fft.spectrum_of(&window, 1.0)
        })
        .collect();
    let mut corr = vec![0.0; n];
    for output in 0..kernels.n_outputs() {
        let pairs = &kernels.pairs[kernels.by_output[output]..kernels.by_output[output + 1]];
        let reach = kernels.longest[output].saturating_sub(1);
        if reach == 0 {
            continue;
        }
        let mut sum = vec![Complex64::new(0.0, 0.0); fft.bins()];
        for p in pairs {
            let u = fft.spectrum_of(&kernels.taps[p.start + 1..p.start + p.len], scale);
            multiply_add_conj(&mut sum, &x[p.input], &u);
        }
        fft.inverse(&mut sum, &mut corr);
        pa.output_mut(output)[..reach].copy_from_slice(&corr[..reach]);
    }
}

/// The inputs of the last `window` cycles and the running sums of every input
/// since trim, for [`EngineState::replay`].
#[derive(Clone, Debug)]
pub struct InputHistory {
    n_inputs: usize,
    window: usize,
    cycles: u64,
    /// Next slot to write.
    head: usize,
    /// `[F, C F, C² F, C³ F]` per (slot, input), slot-major.
    rows: Vec<[f64; 1 + MAX_ORDER]>,
    sums: Vec<[f64; MAX_ORDER]>,
    /// The modal tails' states driven by the inputs that left the window.
    tails: Option<Shadow>,
}

impl InputHistory {
    /// An empty history (the vehicle at trim) keeping `window` cycles.
    pub fn new(n_inputs: usize, window: usize) -> InputHistory {
        let window = window.max(1);
        InputHistory {
            n_inputs,
            window,
            cycles: 0,
            head: 0,
            rows: vec![[0.0; 1 + MAX_ORDER]; window * n_inputs],
            sums: vec![[0.0; MAX_ORDER]; n_inputs],
            tails: None,
        }
    }

    /// As [`InputHistory::new`], also keeping the slow states of the modal
    /// tails of `kernels`' library (any of its configurations), so that
    /// [`EngineState::replay`] gives each configuration's tail state after
    /// the whole history, not only the window. A push then costs
    /// `(1 + r)·m` tail steps per slot (`r` the highest order of an output
    /// with a tail; off the real-time thread).
    pub fn with_tails(n_inputs: usize, window: usize, kernels: &Kernels) -> InputHistory {
        InputHistory {
            tails: kernels.tail.as_ref().map(|t| Shadow::new(t.bank.clone())),
            ..InputHistory::new(n_inputs, window)
        }
    }

    /// Records one cycle's inputs. No allocation.
    ///
    /// # Panics
    /// If `f.len()` is not the number of inputs (a programming error).
    pub fn push(&mut self, f: &[f64]) {
        assert_eq!(f.len(), self.n_inputs, "InputHistory::push: wrong number of inputs");
        if let Some(shadow) = &mut self.tails {
            if self.cycles >= self.window as u64 {
                // The oldest cycle leaves the window: the shadow takes it.
                shadow.fold(&self.rows[self.head * self.n_inputs..][..self.n_inputs]);
            }
        }
        let row = &mut self.rows[self.head * self.n_inputs..][..self.n_inputs];
        for ((slot, s), &x) in row.iter_mut().zip(&mut self.sums).zip(f) {
            s[0] += x;
            s[1] += s[0];
            s[2] += s[1];
            *slot = [x, s[0], s[1], s[2]];
        }
        self.head = (self.head + 1) % self.window;
        self.cycles += 1;
    }

    /// Cycles recorded since trim.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// Cycles kept.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Back to trim. No allocation.
    pub fn reset(&mut self) {
        self.rows.iter_mut().for_each(|r| *r = [0.0; 1 + MAX_ORDER]);
        self.sums.iter_mut().for_each(|s| *s = [0.0; MAX_ORDER]);
        if let Some(shadow) = &mut self.tails {
            shadow.reset();
        }
        self.cycles = 0;
        self.head = 0;
    }

    /// `[F, C F, C² F, C³ F]` of `input` at cycle `cycles − d` (`1 ≤ d ≤ window`); zero before trim.
    fn back(&self, input: usize, d: usize) -> [f64; 1 + MAX_ORDER] {
        if d as u64 > self.cycles {
            return [0.0; 1 + MAX_ORDER];
        }
        let slot = (self.head + self.window - d) % self.window;
        self.rows[slot * self.n_inputs + input]
    }
}
