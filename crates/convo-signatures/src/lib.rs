//! # convo-signatures — motion-signature sets
//!
//! A *signature set* holds a linear vehicle at one trim point as the motion
//! signatures (step responses) of its present (input → output) pairs, sampled
//! on the program cycle `dt`, in the kernel form the engine uses:
//!
//! ```text
//! w[0] = H(dt),   w[k] = H((k+1)·dt) − H(k·dt)           (the paper's Ḣ_K Δτ, Eq. 3)
//! ```
//!
//! An output whose signatures do not settle is held with integration order
//! `r > 0`: its pairs store the `r`-th difference of `w` and the engine sums
//! the output `r` times (see `convo_engine`). The step response is recovered
//! by summing the stored taps `r + 1` times: `H((k+1)·dt) = Σ_{n ≤ k} w[n]`.
//!
//! Modules:
//! * [`condition`] — from sampled step responses to kernels: settling
//!   detection, truncation to a tolerance on the output over the horizon,
//!   integration order, taper; the FIR heads of a modal tail by the same rule.
//! * [`io`] — the set on disk: `manifest.toml` beside `kernels.csv` and
//!   `kernels.bin` in one folder.
//! * [`series`] — input and output time series as CSV.
//! * [`simulate`](mod@simulate) — batch simulation through the real-time engine.
//! * [`inspect`](mod@inspect) — what a set holds and what it costs per cycle.
//! * [`import`](mod@import) — step responses computed elsewhere (CSV at any
//!   fine spacing), resampled to the cycle with a reported error.
//! * [`library`] — a baseline set and named configurations overriding some
//!   of its pairs; validation and resolution to full sets.
//! * [`tail`] — a set's modal tail (the exact recursion of its slow modes
//!   beyond the FIR heads): the one evaluation of a pair's whole stored
//!   kernel, its span, its modes, unit scaling and block-diagonal merges.
//! * [`fit_tail`](mod@fit_tail) — a fitted modal tail (ERA) for FIR pairs
//!   that come without a model, within a stated tolerance, its error reported.

pub mod condition;
mod csv_cell;
pub mod cuts;
pub mod fit_tail;
pub mod import;
pub mod inspect;
pub mod io;
pub mod library;
pub mod series;
pub mod simulate;
pub mod tail;
pub mod tail_file;

use convo_engine::{EngineSpec, ModalTail, PairKernel};
pub use csv_cell::CsvError;
use serde::{Deserialize, Serialize};

/// The newest version of the on-disk format this crate writes: 2 for a set
/// with a modal tail, 1 (byte for byte as before tails) for one without
/// ([`io`]). Every earlier version stays readable.
pub const FORMAT_VERSION: u32 = 2;

/// An input or output channel of a set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// Name, unique among the set's inputs (or outputs).
    pub name: String,
    /// Unit, free text (`"ft/s"`, `"rad"`, `"in"`, `"1"` for none).
    #[serde(default = "unit_none")]
    pub unit: String,
    /// The trim value; the set's signals are perturbations from it.
    #[serde(default)]
    pub trim: f64,
    /// What the channel is to the flight loop, if anything: for inputs
    /// `"control"` or a gust component `"u_g"`, `"v_g"`, `"w_g"`; for outputs
    /// a kinematic quantity (see the flight loop's documentation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<String>,
}

fn unit_none() -> String {
    "1".to_string()
}

impl Channel {
    /// A channel with a name and a unit, zero trim and no role.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Channel {
        Channel { name: name.into(), unit: unit.into(), trim: 0.0, role: None }
    }
}

/// One present pair: its kernel in stored form.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    /// Index into [`SignatureSet::inputs`].
    pub input: usize,
    /// Index into [`SignatureSet::outputs`].
    pub output: usize,
    /// The kernel differenced `output_order[output]` times.
    pub taps: Vec<f64>,
}

/// Where a set came from and what was done to it.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// What the set was built from (`"state-space model examples/hover.json"`).
    pub source: String,
    /// The program and version that wrote it (`"convo 0.1.0"`).
    pub tool: String,
    /// When it was built, RFC 3339 UTC.
    pub created: String,
    /// Settling tolerance used, relative to each pair's peak step response.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Kernel length cap, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length_s: Option<f64>,
    /// The conditioning steps, one line each, in order.
    #[serde(default)]
    pub steps: Vec<String>,
    /// Warnings raised while building (a cut signature, a snapped mode, …).
    #[serde(default)]
    pub warnings: Vec<String>,
}

impl Provenance {
    /// The provenance of a set made now from `source` by this convo: `tool`
    /// and `created` filled in, no steps or warnings yet.
    pub fn made_now(source: String) -> Provenance {
        Provenance {
            source,
            tool: format!("convo {}", env!("CARGO_PKG_VERSION")),
            created: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
            ..Provenance::default()
        }
    }
}

/// A motion-signature set: a vehicle at one trim point.
#[derive(Clone, Debug, PartialEq)]
pub struct SignatureSet {
    /// Name of the set.
    pub name: String,
    /// Program cycle, seconds.
    pub dt: f64,
    /// Inputs (pilot controls, gust components, …).
    pub inputs: Vec<Channel>,
    /// Outputs (velocities, rates, attitudes, …).
    pub outputs: Vec<Channel>,
    /// Integration order of each output.
    pub output_order: Vec<u8>,
    /// Present pairs, at most one per (input, output).
    pub signatures: Vec<Signature>,
    /// Where it came from.
    pub provenance: Provenance,
    /// The exact recursion of the slow modes beyond the signatures' FIR
    /// heads (`convo_engine::tail`), for a set built from a model; `None`
    /// for a set held by FIR kernels alone.
    pub tail: Option<ModalTail>,
}

impl SignatureSet {
    /// The engine's view of the set.
    pub fn engine_spec(&self) -> EngineSpec {
        EngineSpec {
            n_inputs: self.inputs.len(),
            n_outputs: self.outputs.len(),
            output_order: self.output_order.clone(),
            pairs: self
                .signatures
                .iter()
                .map(|s| PairKernel { input: s.input, output: s.output, taps: s.taps.clone() })
                .collect(),
            tail: self.tail.clone(),
        }
    }

    /// The pair's name as used in files and on the command line: `INPUT->OUTPUT`.
    pub fn pair_name(&self, s: &Signature) -> String {
        format!("{}->{}", self.inputs[s.input].name, self.outputs[s.output].name)
    }

    /// The signature for `INPUT->OUTPUT`, if present.
    pub fn find(&self, input: &str, output: &str) -> Option<&Signature> {
        self.signatures
            .iter()
            .find(|s| self.inputs[s.input].name == input && self.outputs[s.output].name == output)
    }

    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|c| c.name == name)
    }

    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|c| c.name == name)
    }

    /// The pair's step response on the grid, `H((k+1)·dt)` for
    /// `k = 0 … taps + n_extra − 1`: the stored kernel — the taps and, for a
    /// pair with a modal tail, the tail's values ([`tail::stored_kernel`]) —
    /// summed `r + 1` times. Without a tail, for `r = 0` the response stays
    /// at its final value after the kernel; for integrated outputs it goes
    /// on growing as the integrators dictate. Read a pair with a tail over
    /// [`SignatureSet::span`] to see its slow modes settle.
    pub fn step_response(&self, s: &Signature, n_extra: usize) -> Vec<f64> {
        let r = self.output_order[s.output] as usize;
        let mut v = tail::stored_kernel(self, s, s.taps.len() + n_extra);
        for _ in 0..=r {
            let mut acc = 0.0;
            for x in v.iter_mut() {
                acc += *x;
                *x = acc;
            }
        }
        v
    }

    /// The cycles over which the pair is read: its taps, or for a pair with
    /// a modal tail the tail's span too ([`tail::span`]).
    pub fn span(&self, s: &Signature) -> usize {
        tail::span(self, s)
    }
}
