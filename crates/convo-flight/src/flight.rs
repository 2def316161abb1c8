//! The program cycle as one explicit ordered sequence, and the run around it.
//!
//! ```text
//!  wait for the slot's deadline                       (pacing)
//!  1 sample        input source → calibrated values    (io)
//!    task          target, gusts, pilot → inputs       (task, optional)
//!  2 calibrate     guard: nothing non-finite passes    (guard)
//!  3 respond       G_N = PA[0] + Σ w[0]·F_N            (engine, Eqs. 4–5)
//!  4 combine       outputs + trim → kinematic state    (kinematics)
//!    cue           washout, tilt, platform lengths     (cueing, optional; timed with 4)
//!  5 limit         scale and limit the sent outputs    (limit)
//!  6 send          one datagram per sink               (io)   ← latency: 1 → 6
//!  7 advance       deferred partial-answer work        (engine, Eq. 5)
//!  8 record        one row into the recording ring     (record)
//!  9 housekeeping  status, commands, schedule, switch  (status, switch)
//! ```
//!
//! **A vehicle that diverges ends the run.** Inputs are finite (the guard),
//! but finite inputs can still overflow the outputs or the kinematic state
//! (absurdly large values on a channel without limits, an unstable set flown
//! for long). After stage 4 every output and state value is checked; the
//! first non-finite one ends the run at that cycle — nothing of that cycle
//! is sent or recorded, the recording keeps every finite row before it, and
//! the summary says `ended: diverged` with the cycle, the output or state
//! and its value ([`StopReason::Diverged`]). A caller driving
//! [`Flight::run_cycle`] itself sees [`Flight::diverged`]; later cycles do
//! nothing (the vehicle is held where it was last finite).
//!
//! Stage 9 is the cycle boundary: a switch requested by the schedule, the
//! keyboard or UDP takes effect there, before the next cycle's sample. Each
//! stage is timed every cycle; the input-to-output latency runs from the
//! instant before sampling to the instant after the last send.
//!
//! The cycle allocates nothing, takes no lock and makes no system call
//! beyond its own I/O (the sinks' sends, the source's reads) and the wait.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use convo_signatures::SignatureSet;

use crate::config::{FlightConfig, SwitchMode};
use crate::cueing::MotionCueing;
use crate::guard::InputGuard;
use crate::io::{InputCounters, InputSource, OutputSink, SampleFlag, VehicleState};
use crate::kinematics::Kinematics;
use crate::limit::{LimitCounts, OutputLimits};
use crate::pacing::{setup_realtime, Pacer, Pacing, PacingCounts};
use crate::record::{self, Recorder, RecordingWriter};
use crate::state::FIELDS as STATE_NAMES;
use crate::stats::{self, human_ns, Percentiles, TimingStats};
use crate::status::{Command, Operator, OperatorSetup, StatusBoard};
use crate::switch::{Dynamics, Library, SwitchCounts, SwitchEvent, SwitchRequest};
use crate::FlightError;

/// Everything a run needs.
pub struct FlyConfig {
    /// The library: configuration key and set, all with the same channels.
    pub library: Vec<(String, SignatureSet)>,
    /// The configuration flown first (default: the library's first).
    pub initial: Option<String>,
    /// The flight configuration file's content.
    pub flight: FlightConfig,
    /// Where the inputs come from.
    pub input: Box<dyn InputSource>,
    /// Where the motion goes.
    pub outputs: Vec<Box<dyn OutputSink>>,
    /// The recording file, if any.
    pub record: Option<PathBuf>,
    /// End after this many seconds of simulated time.
    pub duration_s: Option<f64>,
    /// End after this many cycles (a script's length).
    pub max_cycles: Option<u64>,
    pub pacing: Pacing,
    /// No status line and no keyboard.
    pub headless: bool,
    /// End cleanly on Ctrl-C and SIGTERM.
    pub handle_signals: bool,
    /// Recorded in the metadata (the seed of whatever random inputs fed the run).
    pub seed: Option<u64>,
    /// More metadata lines for the recording (input, outputs, files, …).
    pub metadata: Vec<(String, String)>,
    /// Set from outside to end the run.
    pub stop: Option<Arc<AtomicBool>>,
    /// A UDP command listener (else `flight.switching.udp` is bound, if set).
    pub commands: Option<crate::io::udp_input::CommandListener>,
    /// A per-cycle task (target, gusts, pilot model, scores), run after
    /// sampling ([`crate::task`]).
    pub task: Option<Box<dyn crate::task::CycleTask>>,
}

impl FlyConfig {
    /// A run of `library` from `input`, with defaults: real time, headless,
    /// no outputs, no recording, no end (until stopped).
    pub fn new(library: Vec<(String, SignatureSet)>, input: Box<dyn InputSource>) -> FlyConfig {
        FlyConfig {
            library,
            initial: None,
            flight: FlightConfig::default(),
            input,
            outputs: Vec::new(),
            record: None,
            duration_s: None,
            max_cycles: None,
            pacing: Pacing::RealTime,
            headless: true,
            handle_signals: false,
            seed: None,
            metadata: Vec::new(),
            stop: None,
            commands: None,
            task: None,
        }
    }

    /// A run of one set, fed by a preloaded script, ending with the script.
    pub fn scripted(set: SignatureSet, script: crate::script::Script) -> FlyConfig {
        let cycles = script.cycles() as u64;
        let name = set.name.clone();
        let mut c = FlyConfig::new(vec![(name, set)], Box::new(script));
        c.max_cycles = Some(cycles);
        c
    }
}

/// Why the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The duration or the cycle count was reached (the script ended).
    Completed,
    /// Ctrl-C, SIGTERM, `q` on the keyboard, or the caller's stop flag.
    Stopped,
    /// An output or the kinematic state became non-finite (module doc).
    Diverged,
}

/// Where a run diverged: the cycle and the first non-finite value.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// The cycle whose outputs or state were not finite (not sent, not recorded).
    pub cycle: u64,
    /// `output NAME` or `state.NAME`.
    pub what: String,
    /// Its value (inf, -inf or NaN).
    pub value: f64,
}

/// What a run did and how its timing went.
#[derive(Clone, Debug)]
pub struct FlightSummary {
    pub cycles: u64,
    pub dt: f64,
    pub wall_s: f64,
    pub pacing: PacingCounts,
    pub overrun_policy: &'static str,
    /// Per phase, then `cycle`, `latency`, `lateness`, `switch`; ns.
    pub timing: Vec<Percentiles>,
    pub input: InputCounters,
    /// Non-finite values the guard replaced (and finite ones beyond its bound).
    pub guarded: u64,
    /// Of those, finite values beyond ±`guard::INPUT_BOUND`.
    pub guarded_beyond: u64,
    pub limits: LimitCounts,
    pub switches: SwitchCounts,
    /// The switches, with the configurations' keys.
    pub switch_events: Vec<(SwitchEvent, String, String)>,
    pub send_errors: u64,
    pub recorded_rows: u64,
    /// Rows lost to a full recording ring (sized so that this stays 0).
    pub dropped_rows: u64,
    /// Cycles not recorded because the recording failed (disk full).
    pub unrecorded_rows: u64,
    /// Why the recording stopped (the system's cause), if it did.
    pub recording_failure: Option<String>,
    pub final_config: String,
    pub stop: StopReason,
    /// Set-up messages (real-time set-up, script notes).
    pub notes: Vec<String>,
    /// Where the run diverged, if it did ([`StopReason::Diverged`]).
    pub divergence: Option<Divergence>,
    /// UDP commands: accepted, naming no configuration, not a command (`status` module doc).
    pub udp_commands: [u64; 3],
}

impl FlightSummary {
    /// The summary as lines (printed at the end, appended to the recording).
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![format!(
            "summary: {} cycles at {:.1} Hz in {:.3} s wall; ended: {}; final configuration {}",
            self.cycles,
            1.0 / self.dt,
            self.wall_s,
            match self.stop {
                StopReason::Completed => "completed".to_string(),
                StopReason::Stopped => "stopped".to_string(),
                StopReason::Diverged => match &self.divergence {
                    Some(d) => format!(
                        "diverged at cycle {} ({} = {}; nothing of that cycle was sent or recorded: \
                         check the inputs' units and limits, or the set's stability)",
                        d.cycle, d.what, d.value
                    ),
                    None => "diverged".to_string(),
                },
            },
            self.final_config
        )];
        out.push(format!(
            "overruns: {} (policy {}, {} slots skipped)",
            self.pacing.overruns, self.overrun_policy, self.pacing.skipped
        ));
        out.push(format!(
            "inputs: {} received, {} lost, {} out of order, {} discontinuous ({} resyncs), {} malformed, {} non-finite, {} held, {} neutral, {} guarded ({} beyond ±{:e})",
            self.input.received,
            self.input.lost,
            self.input.out_of_order,
            self.input.discontinuous,
            self.input.resyncs,
            self.input.malformed,
            self.input.nonfinite,
            self.input.held_samples,
            self.input.neutral_samples,
            self.guarded,
            self.guarded_beyond,
            crate::guard::INPUT_BOUND
        ));
        out.push(format!(
            "outputs: {} limited, {} non-finite commands held, {} send errors",
            self.limits.limited, self.limits.non_finite, self.send_errors
        ));
        out.push(format!(
            "recording: {} rows, {} lost to a full ring{}{}",
            self.recorded_rows,
            self.dropped_rows,
            if self.dropped_rows > 0 { " (DATA LOST: enlarge record.ring_s)" } else { "" },
            match &self.recording_failure {
                Some(f) => format!("; FAILED: {f}; {} cycles not recorded", self.unrecorded_rows),
                None => String::new(),
            }
        ));
        out.push(format!(
            "switches: {} done, {} refused, {} superseded, {} failed",
            self.switches.switches, self.switches.refused, self.switches.superseded, self.switches.failed
        ));
        let [accepted, unknown, refused] = self.udp_commands;
        if accepted + unknown + refused > 0 {
            out.push(format!(
                "UDP commands: {accepted} accepted, {unknown} naming no configuration of the library, {refused} not a command"
            ));
        }
        for (e, from, to) in &self.switch_events {
            out.push(format!(
                "switch at cycle {}: {from} -> {to} ({}), latency {}",
                e.cycle,
                e.mode.name(),
                human_ns(e.latency_ns)
            ));
        }
        out.extend(self.notes.iter().map(|n| format!("note: {n}")));
        out.push(format!(
            "{:<13} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "timing", "count", "p50", "p99", "p99.9", "max"
        ));
        for p in &self.timing {
            out.push(format!(
                "{:<13} {:>10} {:>10} {:>10} {:>10} {:>10}",
                p.name,
                p.count,
                human_ns(p.p50),
                human_ns(p.p99),
                human_ns(p.p999),
                human_ns(p.max)
            ));
        }
        out
    }
}

impl std::fmt::Display for FlightSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for line in self.lines() {
            writeln!(f, "{line}")?;
        }
        Ok(())
    }
}

/// The running program cycle (made by [`Flight::new`], driven by
/// [`Flight::run_cycle`]; [`fly`] does both).
pub struct Flight {
    library: Arc<Library>,
    dt: f64,
    input: Box<dyn InputSource>,
    outputs: Vec<Box<dyn OutputSink>>,
    guard: InputGuard,
    dynamics: Dynamics,
    kinematics: Option<Kinematics>,
    cueing: Option<MotionCueing>,
    vehicle: VehicleState,
    length_unit_m: f64,
    limits: OutputLimits,
    recorder: Option<Recorder>,
    writer: Option<RecordingWriter>,
    stats: TimingStats,
    pacer: Pacer,
    f: Vec<f64>,
    flags: Vec<SampleFlag>,
    g: Vec<f64>,
    sent: Vec<f64>,
    row: Vec<f64>,
    /// Where the task's columns start in `row`.
    task_from: usize,
    /// Output indices recorded again after limiting.
    limited_outputs: Vec<usize>,
    schedule: Vec<(u64, usize, SwitchMode)>,
    next_scheduled: usize,
    commands: Vec<rtrb::Consumer<Command>>,
    board: Arc<StatusBoard>,
    cycle: u64,
    /// `(cycle, index)`: the first non-finite output (`index < p`) or state value (`p + k`).
    diverged: Option<(u64, usize)>,
    send_errors: u64,
    recorded: u64,
    notes: Vec<String>,
    /// `record.on_error`.
    on_record_error: crate::config::OnRecordError,
    recording_failure_said: bool,
    started: Instant,
    overrun_policy: &'static str,
    task: Option<Box<dyn crate::task::CycleTask>>,
}

impl Flight {
    /// Checks and prepares everything: the library, the engine and its
    /// preparer, kinematics, limits, recording. Allocates all the cycle needs.
    pub fn new(config: FlyConfig) -> Result<(Flight, FlyRest), FlightError> {
        let library = Arc::new(Library::with_engine(config.library, config.flight.engine)?);
        let initial = match &config.initial {
            None => 0,
            Some(k) => library.index(k).ok_or_else(|| {
                FlightError::Library(format!(
                    "no configuration `{k}` in the library; it has: {}",
                    library.keys().join(", ")
                ))
            })?,
        };
        let set = library.set(initial).clone();
        let dt = set.dt;
        let (m, p) = (set.inputs.len(), set.outputs.len());
        let flight = &config.flight;
        let planned = Kinematics::plan(&set, &flight.roles, &flight.kinematics)?;
        let kinematics = planned.stage;
        let cueing = match (&flight.motion, &kinematics) {
            (None, _) => None,
            (Some(m), Some(k)) => {
                Some(MotionCueing::new(m, dt, &k.state().in_si(flight.kinematics.length_unit_m))?)
            }
            (Some(_), None) => {
                return Err(FlightError::Config(crate::config::ConfigError::Invalid {
                    key: "motion".into(),
                    why: format!(
                        "set `{}` has no output with a kinematic role, so there is no vehicle motion to cue: \
                         give its outputs roles (`[roles]`) or remove `[motion]`",
                        set.name
                    ),
                }))
            }
        };
        let output_names: Vec<&str> = set.outputs.iter().map(|c| c.name.as_str()).collect();
        let limits = OutputLimits::new(&output_names, &flight.limit, dt)?;
        let limited_outputs: Vec<usize> = (0..p).filter(|&i| limits.limiter(i).is_some()).collect();
        if !(flight.kinematics.length_unit_m.is_finite() && flight.kinematics.length_unit_m > 0.0) {
            return Err(FlightError::Config(crate::config::ConfigError::Invalid {
                key: "kinematics.length_unit_m".into(),
                why: format!("must be a positive length in metres, got {}", flight.kinematics.length_unit_m),
            }));
        }
        if !(flight.record.ring_s.is_finite() && flight.record.ring_s > 0.0) {
            return Err(FlightError::Config(crate::config::ConfigError::Invalid {
                key: "record.ring_s".into(),
                why: format!("must be a positive number of seconds, got {}", flight.record.ring_s),
            }));
        }
        if let Some(d) = config.duration_s {
            if !(d.is_finite() && d > 0.0) {
                return Err(FlightError::Setup(format!(
                    "duration {d} s: give a positive, finite number of seconds (--duration S)"
                )));
            }
        }
        let mut schedule = Vec::new();
        for (n, s) in flight.switching.schedule.iter().enumerate() {
            let c = library.index(&s.config).ok_or_else(|| {
                FlightError::Config(crate::config::ConfigError::Invalid {
                    key: format!("switching.schedule[{n}].config"),
                    why: format!(
                        "no configuration `{}`; the library has: {}",
                        s.config,
                        library.keys().join(", ")
                    ),
                })
            })?;
            if !(s.at_s.is_finite() && s.at_s >= 0.0) {
                return Err(FlightError::Config(crate::config::ConfigError::Invalid {
                    key: format!("switching.schedule[{n}].at_s"),
                    why: format!("must be a time ≥ 0 s, got {}", s.at_s),
                }));
            }
            schedule.push(((s.at_s / dt).round() as u64, c, s.mode));
        }
        schedule.sort_by_key(|s| s.0);

        let mut columns = columns(&set, kinematics.is_some(), cueing.is_some(), &limited_outputs);
        let task_from = columns.len();
        if let Some(task) = &config.task {
            columns.extend(task.columns().iter().map(|c| format!("task.{c}")));
        }
        let rate_hz = 1.0 / dt;
        // Sizes from the set's dt and the configuration, bounded before they allocate
        // (dt = 5e-324 made both rings `usize::MAX` long: capacity overflow).
        let ring_rows = convo_budget::samples(
            format!(
                "the recording ring (record.ring_s = {} s of {} columns)",
                flight.record.ring_s,
                columns.len()
            ),
            convo_budget::Resource::Memory,
            flight.record.ring_s,
            dt,
            8 * columns.len() as u64,
        )
        .map_err(FlightError::Budget)? as usize;
        let history_rows = convo_budget::samples(
            format!("the input history (60 s of {m} inputs at dt = {dt} s)"),
            convo_budget::Resource::Memory,
            60.0,
            dt,
            8 * m.max(1) as u64,
        )
        .map_err(FlightError::Budget)? as usize;
        let mut metadata = vec![
            ("set".to_string(), set.name.clone()),
            ("configuration".to_string(), library.keys()[initial].clone()),
            ("library".to_string(), library.keys().join(", ")),
            ("rate_hz".to_string(), format!("{rate_hz}")),
            ("dt_s".to_string(), format!("{dt}")),
            ("seed".to_string(), config.seed.map_or("none".to_string(), |s| s.to_string())),
            ("start".to_string(), humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()),
            (
                "pacing".to_string(),
                match config.pacing {
                    Pacing::RealTime => format!("real time, overrun policy {}", overrun_name(flight.timing.overrun)),
                    Pacing::AsFastAsPossible => "as fast as possible".to_string(),
                },
            ),
            (
                "columns".to_string(),
                "cycle; t = cycle·dt (s, the output is the response at the end of the cycle); config (index in library); \
                 inputs; flag.INPUT (1 held, 2 neutral, 4 non-finite, 8 limited); outputs as named in the set; \
                 sent.OUTPUT (after scale and limit); state.* (kinematics: rad, s and the flight configuration's length unit); \
                 pilot.* cue.* platform.* (motion cueing, SI: crate::cueing); limited (bit mask of outputs); \
                 late_ns, latency_ns and per-phase ns; task.* (the task's values at t, if a task flies)"
                    .to_string(),
            ),
        ];
        if let Some(c) = &cueing {
            let [lo, hi] = c.stroke();
            metadata.push(("motion_stroke_m".to_string(), format!("{lo}, {hi}")));
            let neutral = c.geometry().lengths(&[0.0; 6]);
            metadata.push((
                "motion_neutral_m".to_string(),
                neutral.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(", "),
            ));
        }
        metadata.extend(config.metadata.iter().cloned());
        metadata.extend(planned.notes.iter().map(|n| ("note".to_string(), n.clone())));
        match &flight.source {
            Some((origin, text)) => {
                metadata.push(("flight_config".to_string(), origin.clone()));
                metadata.extend(text.lines().map(|l| ("flight_config |".to_string(), l.to_string())));
            }
            None => metadata.push(("flight_config".to_string(), "defaults".to_string())),
        }
        let (recorder, writer) = match &config.record {
            Some(path) => {
                let (mut r, w) = record::open(path, &metadata, &columns, ring_rows)?;
                r.wait_when_full(config.pacing == Pacing::AsFastAsPossible);
                for n in w.notes() {
                    eprintln!("note: {n}");
                }
                (Some(r), Some(w))
            }
            None => (None, None),
        };
        // The preparer may be busy with a replay for seconds: the history ring holds a minute.
        let history_cycles = history_rows.max(4096);
        let dynamics = Dynamics::new(
            library.clone(),
            initial,
            history_cycles,
            config.pacing == Pacing::AsFastAsPossible,
        );
        let board = Arc::new(StatusBoard::default());
        let mut notes = planned.notes;
        notes.extend(writer.as_ref().map_or_else(Vec::new, |w| w.notes().to_vec()));
        let overrun_policy = overrun_name(flight.timing.overrun);
        let mut this = Flight {
            dt,
            input: config.input,
            outputs: config.outputs,
            guard: InputGuard::new(m),
            dynamics,
            vehicle: kinematics
                .as_ref()
                .map(|k| k.state().in_si(flight.kinematics.length_unit_m))
                .unwrap_or_default(),
            kinematics,
            cueing,
            length_unit_m: flight.kinematics.length_unit_m,
            limits,
            recorder,
            writer,
            stats: TimingStats::new(),
            pacer: Pacer::new(config.pacing, &flight.timing, dt),
            f: vec![0.0; m],
            flags: vec![SampleFlag::FRESH; m],
            g: vec![0.0; p],
            sent: vec![0.0; p],
            row: vec![0.0; columns.len()],
            task_from,
            limited_outputs,
            schedule,
            next_scheduled: 0,
            commands: Vec::new(),
            board,
            cycle: 0,
            diverged: None,
            send_errors: 0,
            recorded: 0,
            notes,
            started: Instant::now(),
            overrun_policy,
            on_record_error: flight.record.on_error,
            recording_failure_said: false,
            task: config.task,
            library,
        };
        this.apply_schedule();
        this.dynamics.boundary();
        let udp = match config.commands {
            Some(l) => Some(l),
            None => match &flight.switching.udp {
                Some(addr) => {
                    Some(crate::io::udp_input::CommandListener::bind(addr).map_err(FlightError::Io)?)
                }
                None => None,
            },
        };
        let rest = FlyRest {
            duration_cycles: config.duration_s.map(|d| (d / dt).round() as u64),
            max_cycles: config.max_cycles,
            headless: config.headless,
            handle_signals: config.handle_signals,
            stop: config.stop,
            udp,
            default_mode: flight.switching.mode,
            timing: flight.timing.clone(),
        };
        Ok((this, rest))
    }

    /// Real-time set-up of the calling thread (the one that will run the
    /// cycles): CPU pinning, SCHED_FIFO, memory locking, as configured; for
    /// real-time pacing only. Threads spawned afterwards inherit the pinning
    /// and the priority, so call it after every helper thread is started
    /// ([`fly`] does). The messages go into the summary's notes.
    pub fn setup_realtime(&mut self, timing: &crate::config::TimingConfig) {
        if self.pacer.pacing() == Pacing::RealTime {
            let notes = setup_realtime(timing);
            self.notes.extend(notes);
        }
    }

    /// Once, when the recording has just failed (disk full): the message
    /// saying so and what the run does (`record.on_error`), and whether the
    /// run should end. One atomic load per call until then; call between
    /// cycles.
    pub fn recording_failed(&mut self) -> Option<(String, bool)> {
        if self.recording_failure_said {
            return None;
        }
        let f = self.recorder.as_ref()?.failure()?;
        self.recording_failure_said = true;
        let stop = self.on_record_error == crate::config::OnRecordError::Stop;
        let message = format!(
            "{f}, at cycle {}; {}",
            self.cycle,
            if stop {
                "ending the run (record.on_error = \"stop\")"
            } else {
                "flying on unrecorded (record.on_error = \"fly-on\")"
            }
        );
        self.notes.push(message.clone());
        Some((message, stop))
    }

    /// The cycle about to run.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The configuration flying now (its key).
    pub fn active_config(&self) -> &str {
        &self.library.keys()[self.dynamics.active_config()]
    }

    /// Asks for a switch to configuration `key` at the next cycle boundary.
    pub fn request_switch(&mut self, key: &str, mode: SwitchMode) -> Result<(), FlightError> {
        let config = self.library.index(key).ok_or_else(|| {
            FlightError::Library(format!(
                "no configuration `{key}`; the library has: {}",
                self.library.keys().join(", ")
            ))
        })?;
        self.dynamics.request(SwitchRequest { config, mode, at: Instant::now() });
        Ok(())
    }

    /// Restarts the pacing clock: slot 0 is now.
    pub fn restart_clock(&mut self) {
        self.pacer.restart();
        self.started = Instant::now();
    }

    /// This cycle's outputs `G_N` (after the cycle ran).
    pub fn outputs(&self) -> &[f64] {
        &self.g
    }

    /// The motion-cueing stage, if the flight configuration has `[motion]`.
    pub fn cueing(&self) -> Option<&MotionCueing> {
        self.cueing.as_ref()
    }

    /// The kinematic stage, if the set has one.
    pub fn kinematics(&self) -> Option<&Kinematics> {
        self.kinematics.as_ref()
    }

    fn apply_schedule(&mut self) {
        while let Some(&(at, config, mode)) = self.schedule.get(self.next_scheduled) {
            if at > self.cycle {
                break;
            }
            self.next_scheduled += 1;
            self.dynamics.request(SwitchRequest { config, mode, at: Instant::now() });
        }
    }

    /// The cycle at which the run diverged, if it did (module doc).
    pub fn diverged(&self) -> Option<u64> {
        self.diverged.map(|(c, _)| c)
    }

    /// The first non-finite output (`index < p`) or kinematic state value (`p + k`).
    fn first_non_finite(&self) -> Option<usize> {
        if let Some(i) = self.g.iter().position(|v| !v.is_finite()) {
            return Some(i);
        }
        let state = self.kinematics.as_ref()?.state().values();
        state.iter().position(|v| !v.is_finite()).map(|k| self.g.len() + k)
    }

    fn divergence(&self) -> Option<Divergence> {
        let (cycle, i) = self.diverged?;
        let p = self.g.len();
        let set = self.library.set(self.dynamics.active_config());
        let (what, value) = if i < p {
            (format!("output {}", set.outputs[i].name), self.g[i])
        } else {
            let values = self.kinematics.as_ref().map(|k| k.state().values()).unwrap_or_default();
            (format!("state.{}", STATE_NAMES[i - p]), values[i - p])
        };
        Some(Divergence { cycle, what, value })
    }

    /// One program cycle: wait for its slot, then stages 1–9.
    pub fn run_cycle(&mut self) {
        if self.diverged.is_some() {
            return;
        }
        let late = self.pacer.wait();
        let t0 = Instant::now();
        // 1 sample (the source calibrates, holds and flags)
        self.input.sample(t0, &mut self.f, &mut self.flags);
        // 1b the task (target, gusts, pilot) sees the state at t_N and writes its inputs
        if let Some(task) = &mut self.task {
            let state = self.kinematics.as_ref().map(Kinematics::state);
            task.before_respond(self.cycle, self.cycle as f64 * self.dt, state, &mut self.f, &mut self.flags);
        }
        let t1 = Instant::now();
        // 2 calibrate: the guard before the engine
        self.guard.apply(&mut self.f, &mut self.flags);
        let t2 = Instant::now();
        // 3 respond
        self.dynamics.respond(&self.f, &mut self.g);
        let t3 = Instant::now();
        // 4 combine and transform
        if let Some(k) = &mut self.kinematics {
            self.vehicle = k.step(&self.g).in_si(self.length_unit_m);
        }
        if let Some(i) = self.first_non_finite() {
            // Nothing non-finite is sent or recorded; the run ends here (module doc).
            self.diverged = Some((self.cycle, i));
            return;
        }
        // 4b motion cueing (washout, tilt, platform): timed with stage 4
        if let Some(c) = &mut self.cueing {
            c.step(&self.vehicle);
        }
        let t4 = Instant::now();
        // 5 scale and limit
        let limited = self.limits.apply(&self.g, &mut self.sent);
        let t5 = Instant::now();
        // 6 send
        let frame = crate::io::Frame {
            cycle: self.cycle,
            time_s: self.cycle as f64 * self.dt,
            state: &self.vehicle,
            outputs: &self.sent,
            motion: self.cueing.as_ref().map(MotionCueing::cue),
        };
        for sink in &mut self.outputs {
            if sink.send(&frame).is_err() {
                self.send_errors += 1;
            }
        }
        let t6 = Instant::now();
        // 7 advance (the deferred work)
        self.dynamics.advance();
        let t7 = Instant::now();
        let ns = |a: Instant, b: Instant| (b - a).as_nanos() as u64;
        let phases = [ns(t0, t1), ns(t1, t2), ns(t2, t3), ns(t3, t4), ns(t4, t5), ns(t5, t6), ns(t6, t7)];
        let latency = ns(t0, t6);
        // 8 record
        if let Some(rec) = &mut self.recorder {
            fill_row(
                &mut self.row,
                RowParts {
                    cycle: self.cycle,
                    dt: self.dt,
                    config: self.dynamics.active_config(),
                    f: &self.f,
                    flags: &self.flags,
                    g: &self.g,
                    sent: &self.sent,
                    limited_outputs: &self.limited_outputs,
                    state: self.kinematics.as_ref().map(|k| k.state().values()),
                    motion: self.cueing.as_ref().map(|c| c.cue().values()),
                    limited,
                    late,
                    latency,
                    phases: &phases,
                },
            );
            if let Some(task) = &self.task {
                task.record(&mut self.row[self.task_from..]);
            }
            if rec.push(&self.row) {
                self.recorded += 1;
            }
        }
        let t8 = Instant::now();
        // 9 housekeeping: status, commands, schedule, the switch boundary
        self.cycle += 1;
        let dropped = self.recorder.as_ref().map_or(0, Recorder::dropped);
        self.board.publish(
            self.cycle,
            self.dynamics.active_config(),
            self.pacer.counts().overruns,
            latency,
            dropped,
            &self.f,
        );
        if let Some(k) = &self.kinematics {
            self.board.publish_vehicle(k.state());
        }
        for ring in &mut self.commands {
            while let Ok((config, mode, at)) = ring.pop() {
                self.dynamics.request(SwitchRequest { config, mode, at });
            }
        }
        self.apply_schedule();
        if let Some(switch_ns) = self.dynamics.boundary() {
            self.stats.record(stats::SWITCH, switch_ns);
            self.board.switches.store(self.dynamics.counts().switches, Ordering::Relaxed);
        }
        let t9 = Instant::now();
        for (i, &v) in phases.iter().enumerate() {
            self.stats.record(i, v);
        }
        self.stats.record(stats::RECORD, ns(t7, t8));
        self.stats.record(stats::HOUSEKEEPING, ns(t8, t9));
        self.stats.record(stats::CYCLE, ns(t0, t9));
        self.stats.record(stats::LATENCY, latency);
        if self.pacer.pacing() == Pacing::RealTime {
            // As fast as possible there is no deadline to be late for.
            self.stats.record(stats::LATENESS, late);
        }
    }

    /// Ends the run: the recording is completed with the summary.
    pub fn finish(mut self, stop: StopReason) -> Result<FlightSummary, FlightError> {
        if let Some(task) = &mut self.task {
            let lines = task.finish();
            self.notes.extend(lines);
        }
        if let Some(c) = &self.cueing {
            let n = c.counts();
            self.notes.push(format!(
                "motion: {} cycles actuator-limited, {} with the commanded pose outside the stroke, {} non-finite held, {} unsolved",
                n.limited, n.outside, n.non_finite, n.unsolved
            ));
        }
        let summary = FlightSummary {
            cycles: self.cycle,
            dt: self.dt,
            wall_s: self.started.elapsed().as_secs_f64(),
            pacing: self.pacer.counts(),
            overrun_policy: self.overrun_policy,
            timing: self.stats.summary(),
            input: self.input.counters(),
            guarded: self.guard.replaced(),
            guarded_beyond: self.guard.beyond(),
            limits: self.limits.counts(),
            switches: self.dynamics.counts(),
            switch_events: self
                .dynamics
                .events()
                .iter()
                .map(|e| (*e, self.library.keys()[e.from].clone(), self.library.keys()[e.to].clone()))
                .collect(),
            send_errors: self.send_errors,
            // After a failure, the rows the file holds (the rest never reached it).
            recorded_rows: self
                .recorder
                .as_ref()
                .and_then(Recorder::failure)
                .map_or(self.recorded, |f| f.rows),
            dropped_rows: self.recorder.as_ref().map_or(0, Recorder::dropped),
            unrecorded_rows: match self.recorder.as_ref().and_then(Recorder::failure) {
                Some(f) => self.cycle.saturating_sub(f.rows),
                None => 0,
            },
            recording_failure: self.recorder.as_ref().and_then(Recorder::failure).map(|f| f.to_string()),
            final_config: self.active_config().to_string(),
            divergence: self.divergence(),
            udp_commands: [&self.board.udp_accepted, &self.board.udp_unknown, &self.board.udp_refused]
                .map(|c| c.load(Ordering::Relaxed)),
            stop: if self.diverged.is_some() { StopReason::Diverged } else { stop },
            notes: std::mem::take(&mut self.notes),
        };
        self.recorder = None;
        if let Some(w) = self.writer.take() {
            if let Err(e) = w.finish(&summary.lines()) {
                return Err(FlightError::RecordingFailed { error: Box::new(e), summary: Box::new(summary) });
            }
        }
        Ok(summary)
    }
}

/// The parts of a [`FlyConfig`] the run loop keeps (returned by [`Flight::new`]).
pub struct FlyRest {
    pub duration_cycles: Option<u64>,
    pub max_cycles: Option<u64>,
    pub headless: bool,
    pub handle_signals: bool,
    pub stop: Option<Arc<AtomicBool>>,
    pub udp: Option<crate::io::udp_input::CommandListener>,
    pub default_mode: SwitchMode,
    pub timing: crate::config::TimingConfig,
}

/// Flies a run to its end: the entry point of `convo fly`.
///
/// Ends when the duration or cycle count is reached, on Ctrl-C / SIGTERM
/// (with `handle_signals`), on `q` at the keyboard, or when the caller's stop
/// flag is set; every end is clean (the recording completed with the timing
/// summary). The cycle runs on the calling thread (pinned and prioritised
/// as configured).
pub fn fly(config: FlyConfig) -> Result<FlightSummary, FlightError> {
    let (mut flight, rest) = Flight::new(config)?;
    let stop = rest.stop.clone().unwrap_or_default();
    if rest.handle_signals {
        // The first Ctrl-C / SIGTERM ends the run cleanly; a second one exits at once.
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register_conditional_shutdown(sig, 130, stop.clone())
                .and_then(|_| signal_hook::flag::register(sig, stop.clone()))
                .map_err(|e| FlightError::Setup(format!("cannot install the signal handler: {e}")))?;
        }
    }
    let quit = Arc::new(AtomicBool::new(false));
    let set = flight.library.set(0);
    let (operator, rings) = Operator::start(OperatorSetup {
        board: flight.board.clone(),
        keys: flight.library.keys().to_vec(),
        input_names: set.inputs.iter().take(crate::status::STATUS_INPUTS).map(|c| c.name.clone()).collect(),
        rate_hz: 1.0 / flight.dt,
        default_mode: rest.default_mode,
        interactive: !rest.headless,
        task: flight.task.as_ref().and_then(|t| t.display()),
        length_unit: crate::units::Kind::Length.own_unit(flight.length_unit_m),
        udp: rest.udp,
        quit: quit.clone(),
    });
    flight.commands = rings;
    // Last, so that no helper thread inherits the cycle thread's CPU or priority.
    flight.setup_realtime(&rest.timing);
    let end = match (rest.duration_cycles, rest.max_cycles) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    // The real-time set-up's messages (what the system refused) are shown
    // even headless, and repeated in the summary.
    for note in &flight.notes {
        eprintln!("{note}");
    }
    flight.restart_clock();
    let reason = loop {
        if end.is_some_and(|e| flight.cycle >= e) {
            break StopReason::Completed;
        }
        if stop.load(Ordering::Relaxed) || quit.load(Ordering::Relaxed) {
            break StopReason::Stopped;
        }
        if let Some((message, end)) = flight.recording_failed() {
            eprintln!("convo: {message}");
            if end {
                break StopReason::Stopped;
            }
        }
        flight.run_cycle();
        if flight.diverged().is_some() {
            break StopReason::Diverged;
        }
    };
    operator.stop();
    flight.finish(reason)
}

/// The overrun policy as the configuration file spells it.
fn overrun_name(policy: crate::config::OverrunPolicy) -> &'static str {
    match policy {
        crate::config::OverrunPolicy::Skip => "skip",
        crate::config::OverrunPolicy::CatchUp => "catch-up",
    }
}

/// The recording's column names.
fn columns(set: &SignatureSet, kinematics: bool, motion: bool, limited_outputs: &[usize]) -> Vec<String> {
    let mut c = vec!["cycle".to_string(), "t".to_string(), "config".to_string()];
    let clash = |n: &str| set.outputs.iter().any(|o| o.name == n);
    c.extend(set.inputs.iter().map(|i| {
        if clash(&i.name) {
            format!("input.{}", i.name)
        } else {
            i.name.clone()
        }
    }));
    c.extend(set.inputs.iter().map(|i| format!("flag.{}", i.name)));
    c.extend(set.outputs.iter().map(|o| o.name.clone()));
    c.extend(limited_outputs.iter().map(|&i| format!("sent.{}", set.outputs[i].name)));
    if kinematics {
        c.extend(STATE_NAMES.iter().map(|n| format!("state.{n}")));
    }
    if motion {
        c.extend(crate::cueing::RECORD_NAMES.iter().map(|n| n.to_string()));
    }
    c.push("limited".into());
    c.push("late_ns".into());
    c.push("latency_ns".into());
    c.extend(stats::PHASES[..7].iter().map(|p| format!("{p}_ns")));
    c
}

struct RowParts<'a> {
    cycle: u64,
    dt: f64,
    config: usize,
    f: &'a [f64],
    flags: &'a [SampleFlag],
    g: &'a [f64],
    sent: &'a [f64],
    limited_outputs: &'a [usize],
    state: Option<[f64; 22]>,
    motion: Option<[f64; 25]>,
    limited: u64,
    late: u64,
    latency: u64,
    phases: &'a [u64; 7],
}

fn fill_row(row: &mut [f64], r: RowParts<'_>) {
    let mut k = 0;
    let mut put = |v: f64| {
        row[k] = v;
        k += 1;
    };
    put(r.cycle as f64);
    put(r.cycle as f64 * r.dt);
    put(r.config as f64);
    r.f.iter().for_each(|&v| put(v));
    r.flags.iter().for_each(|f| put(f.bits() as f64));
    r.g.iter().for_each(|&v| put(v));
    r.limited_outputs.iter().for_each(|&i| put(r.sent[i]));
    if let Some(s) = r.state {
        s.iter().for_each(|&v| put(v));
    }
    if let Some(m) = r.motion {
        m.iter().for_each(|&v| put(v));
    }
    put(r.limited as f64);
    put(r.late as f64);
    put(r.latency as f64);
    r.phases.iter().for_each(|&v| put(v as f64));
}
