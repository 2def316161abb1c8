//! Configurations in flight: the preloaded library, the dynamics the cycle
//! flies, and the two switch semantics.
//!
//! Every configuration of the library has the same inputs, outputs and `dt`;
//! their kernels are prepared together ([`convo_engine::Kernels::for_configurations`]:
//! each output at the highest integration order any configuration gives it,
//! each ring as long as the longest kernel of any configuration), so the
//! one engine of the run can take any of them. Let `A` fly up to cycle
//! `s − 1` and the switch to `B` happen at the boundary before cycle `s`;
//! `F_K` are the engine inputs.
//!
//! ## `continue` — bumpless
//! Past inputs finish through the old dynamics, new inputs go through the
//! new ones (the paper's partial answers kept, the kernels changed):
//!
//! ```text
//! G_N = Σ_{K < s} F_K w^A[N−K]  +  Σ_{s ≤ K ≤ N} F_K w^B[N−K]      (N ≥ s)
//! ```
//!
//! The engine's kernels are exchanged in place ([`Engine::switch_continue`]):
//! a pointer swap, the old kernels coming back into the library slot.
//!
//! ## `replay` — as if `B` had been flown all along
//!
//! ```text
//! G_N = Σ_{K ≤ N} F_K w^B[N−K]                                      (N ≥ n)
//! ```
//!
//! At the boundary `s` the cycle exports the engine's state `X_s` into a
//! preallocated state, switches to `B` with `continue`, and hands `X_s` to the
//! *preparer* thread, which keeps the input history (the cycle streams every
//! engine input to it). The export is deferred
//! ([`Engine::export_state_deferred`]): block work a strategy has pending
//! (the partitioned form's blocks, the split's coarse block) is copied into
//! the state with the kernels it belongs to, not done; the preparer completes
//! it ([`EngineState::complete_pending`]), so the switch cycle costs a copy of
//! the state. Off the cycle thread the preparer computes the state
//! `R_s` that `B` would have after every input before `s`
//! ([`EngineState::replay`]) and the correction `Δ = R_s − X_s`. At the first
//! boundary `n ≥ s` after it arrives the cycle adds `Δ`, carried from `s` to
//! `n` by free evolution ([`Engine::add_state`]); by superposition the
//! engine's state is then exactly `B`'s after all inputs. Between `s` and `n`
//! (the preparer's computing time, reported as the switch latency) the run
//! flies `continue`. Paced as fast as possible the cycle waits for `Δ` at `s`
//! itself, so `n = s` and batch runs are deterministic.
//!
//! Configurations with modal tails ([`convo_engine::tail`]) switch the same
//! way: each has its own slot of slow states, `continue` changes the slot
//! taking the inputs (the old one evolves freely, so past inputs finish
//! through the old slow modes), and the preparer's history keeps every
//! slot's states driven by the inputs that left its window
//! ([`InputHistory::with_tails`]), so `R_s` holds the tail's response to
//! the whole flight, however long.
//!
//! (Exact means exact in real arithmetic: the sums are formed in another
//! order than a run of `B` from the start, so results agree to rounding.)
//!
//! ## Real time
//! The cycle thread never allocates, locks or waits during a switch: kernels
//! are preloaded, states are preallocated and travel to and from the
//! preparer through lock-free SPSC rings (`rtrb`) as moved values, and the
//! preparer allocates and frees what it computes.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use convo_engine::{CostModel, Engine, EngineState, Form, InputHistory, Kernels};
use convo_signatures::SignatureSet;

use crate::config::{ConfigError, EngineConfig, EngineStrategy, SwitchMode};
use crate::FlightError;

/// States kept ready for `replay` exports.
const SPARE_STATES: usize = 2;

/// The preloaded library of configurations.
#[derive(Debug)]
pub struct Library {
    keys: Vec<String>,
    /// The sets' channels, names and `dt` (their taps live in `kernels`).
    sets: Vec<SignatureSet>,
    /// Every configuration prepared for the strategy flown.
    forms: Vec<Form>,
}

impl Library {
    /// Checks that every configuration has the first one's inputs, outputs
    /// (names, in order) and `dt`, and that every set makes an engine;
    /// prepares them for the direct form.
    pub fn new(configs: Vec<(String, SignatureSet)>) -> Result<Library, FlightError> {
        Library::with_strategy(configs, EngineStrategy::Direct)
    }

    /// As [`Library::new`], prepared for `strategy` (`[engine] strategy`):
    /// `auto` asks the engine's planner, calibrated on this machine, for the
    /// cheapest strategy for the largest configuration, and prepares every
    /// configuration with it (off the cycle thread, before flying).
    pub fn with_strategy(
        configs: Vec<(String, SignatureSet)>,
        strategy: EngineStrategy,
    ) -> Result<Library, FlightError> {
        Library::with_engine(configs, EngineConfig { strategy, ..EngineConfig::default() })
    }

    /// As [`Library::with_strategy`], with the whole `[engine]` table (the
    /// split's `split_n` and `split_head`, checked here).
    pub fn with_engine(
        configs: Vec<(String, SignatureSet)>,
        engine: EngineConfig,
    ) -> Result<Library, FlightError> {
        if engine.strategy == EngineStrategy::Split {
            check_split(&engine)?;
        }
        let Some((key0, first)) = configs.first() else {
            return Err(FlightError::Library(
                "the library holds no configuration; give at least one set to fly".into(),
            ));
        };
        if first.inputs.is_empty() || first.outputs.is_empty() {
            return Err(FlightError::Library(format!(
                "configuration `{key0}` has {} inputs and {} outputs; a set to fly needs at least one of each",
                first.inputs.len(),
                first.outputs.len()
            )));
        }
        let names = |c: &[convo_signatures::Channel]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
        let (inputs, outputs) = (names(&first.inputs), names(&first.outputs));
        let mut keys = Vec::new();
        let mut specs = Vec::new();
        for (key, set) in &configs {
            if keys.contains(key) {
                return Err(FlightError::Library(format!(
                    "configuration key `{key}` appears twice; give each configuration its own key"
                )));
            }
            if !(set.dt.is_finite() && set.dt > 0.0) {
                return Err(FlightError::Library(format!(
                    "configuration `{key}` has cycle dt = {}; a set's dt must be a positive number of seconds: rebuild the set",
                    set.dt
                )));
            }
            if (set.dt - first.dt).abs() > 1e-12 * first.dt {
                return Err(FlightError::Library(format!(
                    "configuration `{key}` has dt = {} s but `{key0}` has {} s; every configuration of a library flies on one cycle",
                    set.dt, first.dt
                )));
            }
            if names(&set.inputs) != inputs || names(&set.outputs) != outputs {
                return Err(FlightError::Library(format!(
                    "configuration `{key}` has inputs {:?} and outputs {:?}, but `{key0}` has {inputs:?} and {outputs:?}; \
                     every configuration needs the same channels in the same order",
                    names(&set.inputs),
                    names(&set.outputs)
                )));
            }
            let spec = set.engine_spec();
            spec.validate().map_err(|e| FlightError::Library(format!("configuration `{key}`: {e}")))?;
            keys.push(key.clone());
            specs.push(spec);
        }
        let kernels = Kernels::for_configurations(&specs)
            .map_err(|e| FlightError::Library(format!("the configurations cannot be flown together: {e}")))?;
        let choice = engine.forced().unwrap_or_else(|| {
            let largest = kernels.iter().max_by_key(|k| k.total_taps()).expect("at least one configuration");
            convo_engine::plan(largest, &CostModel::calibrate(largest.total_taps())).choice
        });
        let forms = Form::prepare_all(kernels, choice);
        // The taps are held once, in the prepared forms.
        let sets = configs.into_iter().map(|(_, s)| SignatureSet { signatures: Vec::new(), ..s }).collect();
        Ok(Library { keys, sets, forms })
    }

    /// Number of configurations.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Always false: a library holds at least one configuration.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The configuration keys, in library order.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// The index of configuration `key`.
    pub fn index(&self, key: &str) -> Option<usize> {
        self.keys.iter().position(|k| k == key)
    }

    /// The set of configuration `c`: its name, `dt` and channels (its taps
    /// are in [`Library::kernels`]).
    pub fn set(&self, c: usize) -> &SignatureSet {
        &self.sets[c]
    }

    /// The prepared kernels of configuration `c` (all mutually switchable).
    pub fn kernels(&self, c: usize) -> &Kernels {
        self.forms[c].kernels()
    }

    /// The prepared form of configuration `c`: what the engine flies.
    pub fn form(&self, c: usize) -> &Form {
        &self.forms[c]
    }

    /// The strategy every configuration is prepared for (`direct`, `partitioned`).
    pub fn strategy_name(&self) -> &'static str {
        self.forms[0].strategy_name()
    }

    /// True when configuration `c` has an integrated output (after the
    /// library's common integration orders).
    pub fn integrated(&self, c: usize) -> bool {
        self.kernels(c).output_order().iter().any(|&r| r > 0)
    }
}

/// The split's parameters: `1 ≤ split_n ≤ 64`, `split_n ≤ split_head ≤ 2²⁰`.
fn check_split(engine: &EngineConfig) -> Result<(), FlightError> {
    let invalid = |key: &str, why: String| FlightError::Config(ConfigError::Invalid { key: key.into(), why });
    if !(1..=64).contains(&engine.split_n) {
        return Err(invalid(
            "engine.split_n",
            format!("must be 1 to 64 cycles per block (the paper uses 4 or 5), got {}", engine.split_n),
        ));
    }
    if !(engine.split_n..=1 << 20).contains(&engine.split_head) {
        return Err(invalid(
            "engine.split_head",
            format!(
                "must be at least split_n = {} and at most 1048576 taps, got {}",
                engine.split_n, engine.split_head
            ),
        ));
    }
    Ok(())
}

/// A switch request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SwitchRequest {
    /// Index of the configuration to fly.
    pub config: usize,
    pub mode: SwitchMode,
    /// When it was asked for (the switch latency runs from here).
    pub at: Instant,
}

/// One switch that took effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SwitchEvent {
    /// The cycle flown first by the new configuration.
    pub cycle: u64,
    pub from: usize,
    pub to: usize,
    pub mode: SwitchMode,
    /// Request → swap done, ns.
    pub latency_ns: u64,
}

/// Switch bookkeeping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SwitchCounts {
    pub switches: u64,
    /// Requests refused (a replay after input history was lost, or one whose
    /// states could not be exchanged).
    pub refused: u64,
    /// Requests that arrived while another was pending (the later one replaces it).
    pub superseded: u64,
    /// Cycles whose inputs did not fit into the history ring (a replay then
    /// is no longer exact and is refused).
    pub history_lost: u64,
    /// Replays the preparer could not compute (see the run's messages).
    pub failed: u64,
}

enum ToCycle {
    /// The replay correction `Δ` for the job started at cycle `at`.
    Correction { at: u64, delta: EngineState },
    /// A state buffer for the next export.
    Spare(EngineState),
    /// The replay started at `at` failed.
    Failed { at: u64 },
}

enum ToPreparer {
    /// Replay configuration `config` for the inputs before `state.cycle`; `state` is `X_s`.
    Replay { config: usize, state: EngineState },
    /// A state buffer beyond the cycle's pool, to be freed here.
    Dispose(EngineState),
}

/// Capacity of the switch-event log kept for the summary.
pub const EVENT_LOG: usize = 4096;

/// The dynamics the cycle flies: the engine, the library's kernels, and the
/// link to the preparer thread.
pub struct Dynamics {
    engine: Engine,
    /// Forms per configuration; the active one's slot is empty (its form flies in the engine).
    kernels: Vec<Option<Form>>,
    active_config: usize,
    pending: Option<SwitchRequest>,
    /// A replay whose correction is awaited: the request and its start cycle.
    in_flight: Option<(SwitchRequest, u64)>,
    replay_from: usize,
    spare_states: Vec<EngineState>,
    last_f: Vec<f64>,
    wait_for_switch: bool,
    to_prep: rtrb::Producer<ToPreparer>,
    from_prep: rtrb::Consumer<ToCycle>,
    history: rtrb::Producer<f64>,
    history_broken: bool,
    counts: SwitchCounts,
    events: Vec<SwitchEvent>,
    stop: Arc<AtomicBool>,
    preparer: Option<std::thread::JoinHandle<()>>,
}

impl Dynamics {
    /// Builds the engine on configuration `initial` and starts the preparer
    /// thread. `history_cycles` sizes the ring that streams inputs to it
    /// (cycles it may fall behind). `wait_for_switch`: wait at a boundary
    /// for a pending replay's correction (as-fast-as-possible runs).
    pub fn new(
        library: Arc<Library>,
        initial: usize,
        history_cycles: usize,
        wait_for_switch: bool,
    ) -> Dynamics {
        let n = library.len();
        let m = library.set(0).inputs.len();
        let mut kernels: Vec<Option<Form>> = (0..n).map(|c| Some(library.forms[c].clone())).collect();
        let engine = Engine::from_form(kernels[initial].take().expect("initial form"));
        let spare_states = (0..SPARE_STATES).map(|_| engine.zeroed_state()).collect();
        let (to_prep, prep_rx) = rtrb::RingBuffer::new(SPARE_STATES + 2);
        let (prep_tx, from_prep) = rtrb::RingBuffer::new(2 * SPARE_STATES + 2);
        let (history, history_rx) = rtrb::RingBuffer::new(history_cycles.max(1024) * m.max(1));
        let stop = Arc::new(AtomicBool::new(false));
        let preparer = {
            let stop = stop.clone();
            let window = (0..n).flat_map(|c| library.kernels(c).capacity().to_vec()).max().unwrap_or(1);
            let preparer = Preparer {
                library: library.clone(),
                rx: prep_rx,
                tx: prep_tx,
                history_rx,
                stop,
                m,
                // With modal tails, the history also keeps their states (replay after the whole flight).
                history: InputHistory::with_tails(m, window, library.kernels(0)),
                jobs: Default::default(),
                outbox: Default::default(),
                frame: vec![0.0; m],
            };
            std::thread::Builder::new()
                .name("convo-preparer".into())
                .spawn(move || preparer.run())
                .expect("spawn the preparer thread")
        };
        Dynamics {
            engine,
            kernels,
            active_config: initial,
            pending: None,
            in_flight: None,
            replay_from: initial,
            spare_states,
            last_f: vec![0.0; m],
            wait_for_switch,
            to_prep,
            from_prep,
            history,
            history_broken: false,
            counts: SwitchCounts::default(),
            events: Vec::with_capacity(EVENT_LOG),
            stop,
            preparer: Some(preparer),
        }
    }

    /// The configuration flying now.
    pub fn active_config(&self) -> usize {
        self.active_config
    }

    /// The cycle about to run (cycles completed so far).
    pub fn cycle(&self) -> u64 {
        self.engine.cycle()
    }

    /// The counts so far.
    pub fn counts(&self) -> SwitchCounts {
        self.counts
    }

    /// The switches that took effect (the first [`EVENT_LOG`]).
    pub fn events(&self) -> &[SwitchEvent] {
        &self.events
    }

    /// True while a requested switch has not yet fully taken effect.
    pub fn switch_pending(&self) -> bool {
        self.pending.is_some() || self.in_flight.is_some()
    }

    /// Asks for a switch; it takes effect at this or a later cycle boundary
    /// ([`Dynamics::boundary`]). A request while another waits replaces it.
    pub fn request(&mut self, req: SwitchRequest) {
        if self.pending.is_some() {
            self.counts.superseded += 1;
        }
        self.pending = Some(req);
    }

    /// The cycle boundary: takes in what the preparer sent and lets a
    /// pending switch take effect. Returns the latency (ns) of a switch that
    /// completed now. Allocates nothing; waits only when made with
    /// `wait_for_switch` and a replay is in flight.
    pub fn boundary(&mut self) -> Option<u64> {
        let mut done = self.receive();
        if let Some(req) = self.pending {
            if self.in_flight.is_none() {
                self.pending = None;
                done = done.or(self.start_switch(req));
            }
        }
        while self.wait_for_switch && self.in_flight.is_some() {
            if self.preparer.as_ref().is_none_or(|h| h.is_finished()) {
                // The preparer is gone (it panicked): the replay cannot complete.
                self.in_flight = None;
                self.counts.failed += 1;
                break;
            }
            std::thread::yield_now();
            done = done.or(self.receive());
        }
        done
    }

    fn receive(&mut self) -> Option<u64> {
        let mut done = None;
        while let Ok(msg) = self.from_prep.pop() {
            match msg {
                ToCycle::Spare(state) => self.keep_spare(state),
                ToCycle::Correction { at, mut delta } => match self.in_flight {
                    Some((req, start)) if start == at => {
                        self.in_flight = None;
                        if self.engine.add_state(&mut delta).is_ok() {
                            done = Some(self.took_effect(req, at));
                        } else {
                            self.counts.refused += 1;
                        }
                        self.keep_spare(delta);
                    }
                    _ => self.keep_spare(delta),
                },
                ToCycle::Failed { at } => {
                    if matches!(self.in_flight, Some((_, start)) if start == at) {
                        self.in_flight = None;
                        self.counts.failed += 1;
                    }
                }
            }
        }
        done
    }

    /// Keeps a state buffer for a later export; one beyond the pool is
    /// handed back to the preparer to be freed there (never here).
    fn keep_spare(&mut self, state: EngineState) {
        if self.spare_states.len() < SPARE_STATES {
            self.spare_states.push(state);
        } else if let Err(rtrb::PushError::Full(ToPreparer::Dispose(state))) =
            self.to_prep.push(ToPreparer::Dispose(state))
        {
            // Cannot happen with the rings' sizes; rather leak than free on the cycle thread.
            std::mem::forget(state);
        }
    }

    /// Exchanges the engine's kernels for configuration `to`'s; the old
    /// ones go back into their library slot. Does not change `active_config`.
    fn swap_kernels(&mut self, to: usize) -> bool {
        let from = self.active_config;
        if to == from {
            return true;
        }
        let Some(mut k) = self.kernels[to].take() else { return false };
        if self.engine.switch_form(&mut k).is_err() {
            self.kernels[to] = Some(k);
            return false;
        }
        self.kernels[from] = Some(k);
        true
    }

    fn start_switch(&mut self, req: SwitchRequest) -> Option<u64> {
        let at = self.engine.cycle();
        match req.mode {
            SwitchMode::Continue => {
                if req.config == self.active_config {
                    return None;
                }
                if self.swap_kernels(req.config) {
                    Some(self.took_effect(req, at))
                } else {
                    self.counts.refused += 1;
                    None
                }
            }
            SwitchMode::Replay => {
                if self.history_broken || self.to_prep.slots() == 0 {
                    self.counts.refused += 1;
                    return None;
                }
                let Some(mut state) = self.spare_states.pop() else {
                    // The buffers are still on their way back: try again at the next boundary.
                    self.pending = Some(req);
                    return None;
                };
                // The pending block work is copied, not done: the preparer completes it.
                if self.engine.export_state_deferred(&mut state).is_err() || !self.swap_kernels(req.config) {
                    self.spare_states.push(state);
                    self.counts.refused += 1;
                    return None;
                }
                // The kernels fly from here; the correction completes the switch.
                self.replay_from = self.active_config;
                self.active_config = req.config;
                if self.to_prep.push(ToPreparer::Replay { config: req.config, state }).is_err() {
                    unreachable!("a slot was checked free");
                }
                self.in_flight = Some((req, at));
                None
            }
        }
    }

    fn took_effect(&mut self, req: SwitchRequest, cycle: u64) -> u64 {
        let latency_ns = req.at.elapsed().as_nanos() as u64;
        let from = match req.mode {
            SwitchMode::Continue => self.active_config,
            // The kernels changed when the replay started; `from` is the configuration before it.
            SwitchMode::Replay => self.replay_from,
        };
        if self.events.len() < EVENT_LOG {
            self.events.push(SwitchEvent { cycle, from, to: req.config, mode: req.mode, latency_ns });
        }
        self.active_config = req.config;
        self.counts.switches += 1;
        latency_ns
    }

    /// `G_N` for inputs `F_N` (the engine's `respond`).
    pub fn respond(&mut self, f: &[f64], g: &mut [f64]) {
        self.engine.respond(f, g);
        self.last_f.copy_from_slice(f);
    }

    /// The deferred work (the engine's `advance`), then this cycle's inputs
    /// go to the preparer's history.
    pub fn advance(&mut self) {
        self.engine.advance();
        if !self.history_broken && self.history.push_entire_slice(&self.last_f).is_err() {
            self.counts.history_lost += 1;
            self.history_broken = true;
        }
    }
}

impl Drop for Dynamics {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(h) = self.preparer.take() {
            let _ = h.join();
        }
    }
}

/// The preparer thread: keeps the input history and computes replays.
struct Preparer {
    library: Arc<Library>,
    rx: rtrb::Consumer<ToPreparer>,
    tx: rtrb::Producer<ToCycle>,
    history_rx: rtrb::Consumer<f64>,
    stop: Arc<AtomicBool>,
    m: usize,
    history: InputHistory,
    jobs: std::collections::VecDeque<(usize, EngineState)>,
    outbox: std::collections::VecDeque<ToCycle>,
    frame: Vec<f64>,
}

impl Preparer {
    fn run(mut self) {
        loop {
            let mut busy = false;
            // Each frame is one cycle's inputs. A job for cycle s was pushed before
            // the frame of cycle s, so it is seen before that frame is taken in.
            loop {
                busy |= self.take_jobs();
                self.run_due_jobs();
                if self.history_rx.slots() < self.m.max(1) || self.m == 0 {
                    break;
                }
                if self.history_rx.pop_entire_slice(&mut self.frame).is_ok() {
                    self.history.push(&self.frame);
                    busy = true;
                }
            }
            while let Some(msg) = self.outbox.pop_front() {
                if let Err(rtrb::PushError::Full(msg)) = self.tx.push(msg) {
                    self.outbox.push_front(msg);
                    break;
                }
            }
            if self.stop.load(Ordering::Acquire) {
                return;
            }
            if !busy {
                std::thread::sleep(Duration::from_micros(200));
            }
        }
    }

    fn take_jobs(&mut self) -> bool {
        let mut any = false;
        while let Ok(msg) = self.rx.pop() {
            any = true;
            match msg {
                ToPreparer::Replay { config, state } => self.jobs.push_back((config, state)),
                ToPreparer::Dispose(state) => drop(state),
            }
        }
        any
    }

    fn run_due_jobs(&mut self) {
        while let Some((config, x)) = self.jobs.front() {
            let at = x.cycle;
            if at > self.history.cycles() {
                return;
            }
            let (config, mut x) = (*config, self.jobs.pop_front().expect("front").1);
            // The block work the engine had pending at the export (deferred export).
            x.complete_pending();
            let result =
                EngineState::replay(self.library.kernels(config), &self.history).and_then(|mut r| {
                    r.subtract(&x)?;
                    Ok(r)
                });
            // The history can only be at the job's cycle: the job was sent before that cycle's inputs.
            match result {
                Ok(mut delta) if at == self.history.cycles() => {
                    // `delta` becomes the cycle's spare after use, with `x`'s buffer for
                    // pending work (a replayed state has none); `x` is freed here.
                    delta.swap_pending_buffer(&mut x);
                    self.outbox.push_back(ToCycle::Correction { at, delta });
                    drop(x);
                }
                _ => {
                    self.outbox.push_back(ToCycle::Failed { at });
                    self.outbox.push_back(ToCycle::Spare(x));
                }
            }
        }
    }
}
