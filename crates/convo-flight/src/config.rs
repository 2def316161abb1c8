//! The flight configuration file (TOML): how raw inputs map to set inputs,
//! which set output is which kinematic quantity, the drive channels and their
//! limits, motion cueing, pacing, configuration switching and recording.
//!
//! Every key is optional; an empty file flies a set with roles from the
//! set's `Channel.role`, no output limits and the default pacing. Unknown
//! keys are errors (a typo never passes silently). How device channels map
//! to set inputs, with their calibration, is the input mapping of
//! [`crate::io::config`], given here under `[input]`.
//!
//! ```toml
//! [input]                   # the input mapping of crate::io::config, nested under `input.`
//! udp = { magic = false, late_after_s = 0.05, hold_s = 0.5 }
//! joystick = { device = "Thrustmaster", hold_s = 0.5 }
//! [[input.channel]]
//! input = "lat_stick"       # set input name
//! axis = 0                  # joystick axis (UDP: fields come in channel order)
//! gain = 2.5
//! dead_band = 0.02
//! sign = -1
//!
//! [origin]                  # where the NED origin is (FlightGear)
//! lat_deg = 37.6
//! lon_deg = -122.7
//! alt_m = 0.0
//!
//! [timing]
//! overrun = "skip"          # or "catch-up"; every overrun is counted either way
//! spin_us = 300             # sleep until this long before the deadline, then spin
//! cpu = 1                   # pin the cycle thread to this CPU (optional)
//! priority = 80             # SCHED_FIFO priority 1..99 (optional)
//! lock_memory = true        # mlockall (optional)
//!
//! [roles]                   # set output name -> kinematic role (overrides Channel.role)
//! v_body = "v"
//!
//! [kinematics]
//! length_unit_m = 0.3048   # the set's length unit in metres (ft: the default)
//! trim = { u = 0.0, theta = 0.02 }        # trim of roles the set does not carry
//!
//! [limit.v_body]            # scale and limit of a set output, keyed by its name
//! gain = 1.0
//! offset = 0.0
//! position = [-4.0, 4.0]    # output units after gain and offset
//! velocity = 3.0            # units/s, symmetric
//! acceleration = 10.0       # units/s², symmetric
//!
//! [motion]                  # motion cueing and the motion base: crate::cueing::config
//! pilot_m = [4.0, 0.0, -1.0]
//!
//! [switching]
//! mode = "continue"         # default semantics for key and UDP requests: or "replay"
//! udp = "127.0.0.1:5601"    # listen for `config NAME [continue|replay]` (crate::io::udp_input)
//! [[switching.schedule]]
//! at_s = 10.0
//! config = "B"
//! mode = "replay"
//!
//! [record]
//! ring_s = 4.0              # seconds of rows the recording ring holds
//! on_error = "stop"         # the recording cannot be written (disk full): end the
//!                           # run (default), or "fly-on" unrecorded (crate::record)
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

/// Why a configuration cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read flight configuration {path}: {cause}")]
    Read { path: String, cause: std::io::Error },
    #[error("flight configuration {path}: {cause}")]
    Toml {
        path: String,
        #[source]
        cause: Box<convo_budget::TomlError>,
    },
    #[error("flight configuration {path}: [input]: {cause}")]
    Input {
        path: String,
        #[source]
        cause: Box<crate::io::IoError>,
    },
    #[error("flight configuration key `{key}`: {why}")]
    Invalid { key: String, why: String },
}

/// The whole flight configuration file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightConfig {
    #[serde(default)]
    pub timing: TimingConfig,
    /// The input mapping (`[input]`: the mapping file of [`crate::io::config`]
    /// nested under `input.`), parsed and checked by that module.
    #[serde(skip)]
    pub input: crate::io::InputConfig,
    /// `[input]` as read, in the file's own parse (so that TOML's line
    /// numbers are the file's); checked and moved into `input`.
    #[serde(default, rename = "input")]
    input_table: Option<crate::io::InputConfig>,
    /// Where the NED origin is on the globe (for FlightGear).
    #[serde(default)]
    pub origin: OriginConfig,
    /// Set output name → kinematic role; overrides the set's `Channel.role`.
    #[serde(default)]
    pub roles: BTreeMap<String, String>,
    #[serde(default)]
    pub kinematics: KinematicsConfig,
    /// Scale and limit per set output name.
    #[serde(default)]
    pub limit: BTreeMap<String, LimitConfig>,
    /// Motion cueing for a motion base (washout, tilt, platform): [`crate::cueing`].
    #[serde(default)]
    pub motion: Option<crate::cueing::MotionConfig>,
    #[serde(default)]
    pub switching: SwitchingConfig,
    #[serde(default)]
    pub record: RecordConfig,
    #[serde(default)]
    pub engine: EngineConfig,
    /// Where the configuration came from and its text (for the recording's header).
    #[serde(skip)]
    pub source: Option<(String, String)>,
}

impl FlightConfig {
    /// Reads and parses a TOML file; errors name the file (and TOML's own
    /// message names line and key).
    pub fn load(path: &Path) -> Result<FlightConfig, ConfigError> {
        let text = convo_budget::read_text(path)
            .map_err(|cause| ConfigError::Read { path: path.display().to_string(), cause })?;
        FlightConfig::parse(&text, &path.display().to_string())
    }

    /// Parses TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<FlightConfig, ConfigError> {
        let mut config: FlightConfig = toml::from_str(text).map_err(|e| ConfigError::Toml {
            path: origin.to_string(),
            cause: Box::new(convo_budget::TomlError::new(e, text)),
        })?;
        for (name, limit) in config.limit.iter_mut() {
            limit.name = name.clone();
        }
        config.source = Some((origin.to_string(), text.to_string()));
        if let Some(mut input) = config.input_table.take() {
            input.file = origin.into();
            input
                .validate_settings()
                .map_err(|cause| ConfigError::Input { path: origin.to_string(), cause: Box::new(cause) })?;
            config.input = input;
        }
        for (key, v) in [("origin.lat_deg", config.origin.lat_deg), ("origin.lon_deg", config.origin.lon_deg)]
        {
            if !(v.is_finite() && v.abs() <= 180.0) {
                return Err(ConfigError::Invalid {
                    key: key.into(),
                    why: format!("must be degrees, got {v}"),
                });
            }
        }
        Ok(config)
    }
}

/// `[origin]`: the geodetic place of the NED origin.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginConfig {
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Height of the origin above sea level, m.
    #[serde(default)]
    pub alt_m: f64,
}

impl Default for OriginConfig {
    /// FlightGear's default scenery, over the sea (see [`crate::io::fgfs::GeodeticOrigin`]).
    fn default() -> Self {
        let o = crate::io::fgfs::GeodeticOrigin::default();
        OriginConfig {
            lat_deg: o.latitude.to_degrees(),
            lon_deg: o.longitude.to_degrees(),
            alt_m: o.altitude,
        }
    }
}

impl OriginConfig {
    /// For the FlightGear sink.
    pub fn geodetic(&self) -> crate::io::fgfs::GeodeticOrigin {
        crate::io::fgfs::GeodeticOrigin::from_degrees(self.lat_deg, self.lon_deg, self.alt_m)
    }
}

/// How the overrun of a cycle past the next deadline is handled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OverrunPolicy {
    /// Drop the missed deadlines: the next cycle starts at the next deadline
    /// still ahead; simulated time falls behind wall time by the skipped cycles.
    #[default]
    Skip,
    /// Run the missed cycles back to back, without waiting, until on schedule again.
    CatchUp,
}

/// `[timing]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingConfig {
    #[serde(default)]
    pub overrun: OverrunPolicy,
    /// The last stretch before a deadline spent spinning instead of sleeping, µs.
    #[serde(default = "default_spin_us")]
    pub spin_us: u64,
    /// Pin the cycle thread to this CPU.
    #[serde(default)]
    pub cpu: Option<usize>,
    /// Real-time priority (SCHED_FIFO, 1..=99).
    #[serde(default)]
    pub priority: Option<i32>,
    /// Lock all pages in memory (mlockall) so the cycle takes no page fault.
    #[serde(default)]
    pub lock_memory: bool,
}

fn default_spin_us() -> u64 {
    300
}

impl Default for TimingConfig {
    fn default() -> Self {
        TimingConfig {
            overrun: OverrunPolicy::Skip,
            spin_us: default_spin_us(),
            cpu: None,
            priority: None,
            lock_memory: false,
        }
    }
}

/// `[kinematics]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KinematicsConfig {
    /// Trim of kinematic quantities the set carries no output for, keyed by role.
    #[serde(default)]
    pub trim: BTreeMap<String, f64>,
    /// The set's length unit in metres (0.3048: ft, the default; 1: m).
    #[serde(default = "foot")]
    pub length_unit_m: f64,
}

fn foot() -> f64 {
    0.3048
}

impl Default for KinematicsConfig {
    fn default() -> Self {
        KinematicsConfig { trim: BTreeMap::new(), length_unit_m: foot() }
    }
}

fn one() -> f64 {
    1.0
}

/// `[limit.NAME]`: scale and limit of one set output (see [`crate::limit`]).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitConfig {
    /// The set output's name (filled in from the table key).
    #[serde(skip)]
    pub name: String,
    #[serde(default = "one")]
    pub gain: f64,
    #[serde(default)]
    pub offset: f64,
    /// `[min, max]` after gain and offset.
    #[serde(default)]
    pub position: Option<[f64; 2]>,
    /// Speed limit, units/s.
    #[serde(default)]
    pub velocity: Option<f64>,
    /// Acceleration limit, units/s².
    #[serde(default)]
    pub acceleration: Option<f64>,
}

/// Switch semantics (see [`crate::switch`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchMode {
    /// Keep the partial answers, change the kernels: bumpless.
    #[default]
    Continue,
    /// As if the new configuration had been flown all along.
    Replay,
}

impl SwitchMode {
    /// `"continue"` or `"replay"`.
    pub fn name(self) -> &'static str {
        match self {
            SwitchMode::Continue => "continue",
            SwitchMode::Replay => "replay",
        }
    }

    /// Parses `"continue"` / `"replay"`.
    pub fn parse(s: &str) -> Option<SwitchMode> {
        match s {
            "continue" => Some(SwitchMode::Continue),
            "replay" => Some(SwitchMode::Replay),
            _ => None,
        }
    }
}

/// `[switching]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwitchingConfig {
    #[serde(default)]
    pub mode: SwitchMode,
    /// Address to listen on for UDP switch commands.
    #[serde(default)]
    pub udp: Option<String>,
    #[serde(default)]
    pub schedule: Vec<ScheduledSwitch>,
}

/// A switch at a scheduled time of the run.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduledSwitch {
    /// Simulated time, s: the switch takes effect at cycle `round(at_s / dt)`.
    pub at_s: f64,
    /// The configuration's key in the library.
    pub config: String,
    #[serde(default)]
    pub mode: SwitchMode,
}

/// `[record]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordConfig {
    /// Seconds of rows the ring between cycle and writer holds.
    #[serde(default = "default_ring_s")]
    pub ring_s: f64,
    /// What the run does when the recording cannot be written (disk full).
    #[serde(default)]
    pub on_error: OnRecordError,
}

/// `record.on_error`: what a run does when its recording fails (a write
/// error such as a full disk; `crate::record`, "When the disk is full").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnRecordError {
    /// End the run at once, as `q` would (the default: a run whose data
    /// cannot be kept is not worth flying on).
    #[default]
    Stop,
    /// Keep flying unrecorded; the cycles not recorded are counted.
    FlyOn,
}

fn default_ring_s() -> f64 {
    4.0
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig { ring_s: default_ring_s(), on_error: OnRecordError::Stop }
    }
}

/// `[engine]`: how the convolution is computed.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineConfig {
    #[serde(default)]
    pub strategy: EngineStrategy,
    /// `split_n`: cycles per block of the split's slow tail (`strategy = "split"`).
    #[serde(default = "default_split_n")]
    pub split_n: usize,
    /// `split_head`: taps of the split's fast head, folded every cycle (at least `split_n`).
    #[serde(default = "default_split_head")]
    pub split_head: usize,
}

fn default_split_n() -> usize {
    4
}

fn default_split_head() -> usize {
    16
}

impl Default for EngineConfig {
    fn default() -> Self {
        EngineConfig {
            strategy: EngineStrategy::default(),
            split_n: default_split_n(),
            split_head: default_split_head(),
        }
    }
}

impl EngineConfig {
    /// The strategy this table forces, as the engine's planner takes it
    /// ([`convo_engine::plan::Request::force`]): `None` for `auto` (the
    /// planner chooses). The split's parameters are as given (checked when
    /// a library is prepared, `crate::switch::Library::with_engine`).
    pub fn forced(&self) -> Option<convo_engine::Choice> {
        let kind = match self.strategy {
            EngineStrategy::Direct => convo_engine::StrategyKind::Direct,
            EngineStrategy::Partitioned => convo_engine::StrategyKind::PARTITIONED,
            EngineStrategy::Split => {
                convo_engine::StrategyKind::Split { n: self.split_n, head: self.split_head }
            }
            EngineStrategy::Auto => return None,
        };
        Some(convo_engine::Choice { kind, direct_below: 0 })
    }
}

/// `[engine] strategy`: force a strategy, or let the planner choose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineStrategy {
    /// The paper's partial-answer array (the default).
    #[default]
    Direct,
    /// Zero-latency partitioned FFT (head 64 taps, blocks 32 to 1024).
    Partitioned,
    /// The engine's planner, its cost model calibrated on this machine at start.
    Auto,
    /// The paper's two-speed split (`split_n`, `split_head`): not exact; the
    /// error it adds is bounded in convo_engine::split.
    Split,
}
