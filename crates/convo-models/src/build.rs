//! From a model to a signature set: mode analysis, exact sampling,
//! conditioning, provenance.
//!
//! With [`TailChoice::Auto`] (the default) the parts go to
//! `build_tail`: FIR heads plus an exact modal tail, nothing snapped
//! or cut. The rest of this doc is the FIR-only build, [`TailChoice::None`].
//!
//! A model is built as one or more *parts*, each a state-space block
//! `(A, B, C, D)` with an optional pure delay whose inputs and outputs map onto
//! the set's channels: a state-space model is one part; a transfer-function
//! model is one part per pair. For each part:
//!
//! 1. its modes are judged over the horizon `T = max_length_s`
//!    ([`crate::modes`]): integrators snapped to exactly zero in the real Schur
//!    form, divergent and unsettled oscillatory modes rejected;
//! 2. its present pairs are found (a pair whose step response is identically
//!    zero through the structure of B, A, C and D is absent and costs nothing);
//! 3. each present pair's step response is sampled exactly in the Schur
//!    coordinates of the snapped model (`ż = T' z + Qᵀ B u`, `y = C Q z + D u`,
//!    the same input–output map as `A' = Q T' Qᵀ`) by the zero-order hold
//!    ([`crate::sampling`]) over `min(2·ln(1/tol)/σ_min + 20·dt, 1.25·T)`
//!    (the margin past the cap lets the conditioner *measure* a cut).
//!
//! The sampled step responses then go through
//! `convo_signatures::condition::condition` (truncation to `tol`, integration
//! order per output, cut warnings, optional taper), which writes its own steps
//! into the provenance.

use crate::error::ModelError;
use crate::modes::{analyse, format_eigenvalue, SNAP_LIMIT};
use crate::sampling::{present_pairs, split_delay, Sampler};
use crate::state_space::StateSpace;
use convo_signatures::condition::{
    condition, order_override_by_name, ConditionOptions, PairReport, SampledPair, Taper,
};
use convo_signatures::{Channel, Provenance, SignatureSet};
use nalgebra::DMatrix;

/// Sampling horizon factor on the slowest retained mode's `ln(1/tol)/σ_min`.
const HORIZON_FACTOR: f64 = 2.0;
/// Sampling reaches this far past the cap, so that a cut is measured.
const CAP_MARGIN: f64 = 1.25;

/// The most samples taken per pair (80 MB of f64; 2.8 hours at 1 kHz): beyond
/// it a build is refused rather than run out of memory.
pub(crate) const MAX_SAMPLES: usize = 10_000_000;

/// Snapped modes are reported as provenance steps only (not warnings) when
/// making them exact changed A by no more than this, relative to ‖A‖: the
/// model's integrators were exact already, up to rounding (a double
/// integrator's computed eigenvalues are `±√ε`, not 0).
const INTEGRATOR_NOTE_ONLY: f64 = 1e-12;

/// How to build a set.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildOptions {
    /// Program cycle, seconds; `None` uses the model file's `dt`.
    pub dt: Option<f64>,
    /// Settling tolerance relative to each pair's peak (default 1e-9).
    pub tol: f64,
    /// Kernel length cap and mode-judging horizon, seconds (default 600).
    pub max_length_s: f64,
    /// What the set is built from, for the provenance (e.g.
    /// `"state-space model examples/hover.json"`); empty: the model's kind and name.
    pub source: String,
    /// `(output name, order)`: forces an output's integration order.
    pub order_override: Vec<(String, u8)>,
    /// Forced decay of cut signatures (default none).
    pub taper: Option<Taper>,
    /// How the slow modes are held (default [`TailChoice::Auto`]).
    pub tail: TailChoice,
}

/// How a build holds the slow modes (`convo build --tail`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TailChoice {
    /// FIR heads plus an exact modal tail, the split chosen by cost
    /// ([`crate::modal`], `build_tail`); every output of order 0.
    #[default]
    Auto,
    /// FIR kernels alone (near-zero modes snapped to integrators, integrated
    /// outputs, slow modes cut with warnings; [`crate::modes`]): kernels a
    /// user may edit by hand.
    None,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            dt: None,
            tol: 1e-9,
            max_length_s: 600.0,
            source: String::new(),
            order_override: Vec::new(),
            taper: None,
            tail: TailChoice::Auto,
        }
    }
}

/// A built set and what the user should hear about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Built {
    /// The set (not written anywhere; the caller writes it).
    pub set: SignatureSet,
    /// Warnings, one line each (snapped modes, cut signatures); also in the
    /// set's provenance.
    pub warnings: Vec<String>,
    /// What conditioning did to each pair, in the set's signature order.
    pub reports: Vec<PairReport>,
    /// For a build with a modal tail: one line saying what the tail holds,
    /// what a cycle costs and the measured error (also in the provenance).
    pub summary: Option<String>,
}

/// Builds the signature set of a state-space model (see the module doc).
pub fn build_set(model: &StateSpace, opts: &BuildOptions) -> Result<Built, ModelError> {
    model.validate()?;
    let part = Part {
        label: model.origin.clone(),
        a: &model.a,
        b: &model.b,
        c: &model.c,
        d: &model.d,
        inputs: (0..model.inputs.len()).collect(),
        outputs: (0..model.outputs.len()).collect(),
        delay_s: 0.0,
    };
    let source = format!("state-space model {}", model.origin);
    build_parts(&model.name, &model.inputs, &model.outputs, &[part], model.dt, &source, opts)
}

/// One state-space block of a model, mapped onto the set's channels.
pub(crate) struct Part<'a> {
    /// Names the block in errors and notes.
    pub label: String,
    pub a: &'a DMatrix<f64>,
    pub b: &'a DMatrix<f64>,
    pub c: &'a DMatrix<f64>,
    pub d: &'a DMatrix<f64>,
    /// Set input index of each block input.
    pub inputs: Vec<usize>,
    /// Set output index of each block output.
    pub outputs: Vec<usize>,
    /// Pure delay on every pair of the block, seconds.
    pub delay_s: f64,
}

/// The shared builder behind every model kind.
pub(crate) fn build_parts(
    name: &str,
    inputs: &[Channel],
    outputs: &[Channel],
    parts: &[Part],
    model_dt: Option<f64>,
    default_source: &str,
    opts: &BuildOptions,
) -> Result<Built, ModelError> {
    let dt = check_options(opts, model_dt)?;
    if opts.tail == TailChoice::Auto {
        return crate::build_tail::build_tailed(name, inputs, outputs, parts, dt, default_source, opts);
    }
    let horizon = opts.max_length_s;
    let cap_samples = ((CAP_MARGIN * horizon / dt).ceil() as usize).max(1);
    let mut steps = Vec::new();
    let mut warnings = Vec::new();
    let mut pairs = Vec::new();
    let mut sampled = 0u64;
    let mut absent = Vec::new();
    for part in parts {
        let modes = analyse(part.a, horizon, &part.label)?;
        if !modes.eigenvalues.is_empty() {
            let list: Vec<String> = modes.eigenvalues.iter().map(|&l| format_eigenvalue(l)).collect();
            steps.push(format!(
                "mode analysis of {} over the {horizon} s horizon: eigenvalues {}",
                part.label,
                list.join(", ")
            ));
        }
        // Integrators the model meant (exact up to rounding) are a provenance
        // note; a mode a hair off zero that had to be moved is also a warning.
        let meant = modes.change <= INTEGRATOR_NOTE_ONLY;
        for s in &modes.snapped {
            let list = if meant { &mut steps } else { &mut warnings };
            list.push(format!(
                "{}: mode {} taken as an integrator (|λ|·T = {:.3e} ≤ {SNAP_LIMIT} over the {horizon} s \
                 horizon) and made an exact integrator (eigenvalue exactly 0); its largest relative \
                 effect over the horizon is e^(|λ|T) − 1 = {:.3e}",
                part.label,
                format_eigenvalue(s.eigenvalue),
                s.eigenvalue.norm() * horizon,
                s.effect
            ));
        }
        if let Some(method) = modes.method {
            steps.push(format!(
                "{}: {} near-zero mode(s) made exact integrators by {method}; A changed by {:.3e} of its \
                 norm{}",
                part.label,
                modes.snapped.len(),
                modes.change,
                if meant { " (rounding: the model's integrators were exact)" } else { "" }
            ));
        }
        let present = present_pairs(part.a, part.b, part.c, part.d);
        let qt = modes.q.transpose();
        let (bq, cq) = (&qt * part.b, part.c * &modes.q);
        check_scale(part, &modes.t, &bq, dt)?;
        let sampler = Sampler::new(&modes.t, &bq, &cq, part.d, dt);
        let dynamic_s = match modes.slowest_decay {
            Some(sigma) => HORIZON_FACTOR * (1.0 / opts.tol).ln() / sigma + 20.0 * dt,
            None => (2 * part.a.nrows() + 20) as f64 * dt,
        };
        let (whole, frac) = split_delay(part.delay_s, dt);
        let delay_samples = whole + usize::from(frac > 0.0);
        let n = delay_samples.saturating_add((dynamic_s / dt).ceil() as usize).clamp(1, cap_samples);
        if n > MAX_SAMPLES {
            return Err(ModelError::Option(format!(
                "{}: at dt = {dt} s its signatures need {n} samples per pair ({:.6} s), more than \
                 convo holds ({MAX_SAMPLES}); give a longer --dt, or a shorter --max-length (now {horizon} s)",
                part.label,
                n as f64 * dt
            )));
        }
        // The total over every pair of every part, held to the one memory budget before
        // sampling (the cap above is per pair: 1600 legal pairs at dt 1e-4 aborted).
        let part_pairs = present.iter().flatten().filter(|&&p| p).count() as u64;
        sampled = (n as u64).checked_mul(part_pairs).and_then(|s| sampled.checked_add(s)).unwrap_or(u64::MAX);
        convo_budget::bytes(
            format!("{}: the sampled signatures ({sampled} samples in all at dt = {dt} s)", part.label),
            convo_budget::Resource::Memory,
            sampled,
            8,
        )
        .map_err(ModelError::Budget)?;
        for (k, &input) in part.inputs.iter().enumerate() {
            let rows: Vec<usize> = (0..part.outputs.len()).filter(|&i| present[i][k]).collect();
            for i in (0..part.outputs.len()).filter(|&i| !present[i][k]) {
                absent.push(format!("{}->{}", inputs[input].name, outputs[part.outputs[i]].name));
            }
            let responses = sampler.step_responses(k, &rows, n, part.delay_s);
            for (&i, step) in rows.iter().zip(responses) {
                pairs.push(SampledPair { input, output: part.outputs[i], step });
            }
        }
        steps.push(format!(
            "exact sampling of {}: zero-order hold by the matrix exponential of [[A, B], [0, 0]]·dt \
             (dt = {dt} s){}, {n} samples ({:.6} s) per pair",
            part.label,
            if part.delay_s > 0.0 { format!(", pure delay {} s", part.delay_s) } else { String::new() },
            n as f64 * dt
        ));
    }
    if !absent.is_empty() {
        steps.push(format!(
            "pairs absent (step response identically zero through B, A, C, D): {}",
            absent.join(", ")
        ));
    }
    let order_override =
        order_override_by_name(&opts.order_override, outputs, "the model").map_err(ModelError::Option)?;
    let copts = ConditionOptions { tol: opts.tol, max_length_s: horizon, order_override, taper: opts.taper };
    let conditioned = condition(dt, inputs, outputs, pairs, &copts)
        .map_err(|e| ModelError::Condition { origin: default_source.to_string(), cause: e })?;
    let snap_warnings = warnings.clone();
    warnings.extend(conditioned.warnings.iter().cloned());
    let reports = conditioned.reports.clone();
    let source = if opts.source.is_empty() { default_source.to_string() } else { opts.source.clone() };
    let provenance = Provenance { steps, warnings: snap_warnings, ..Provenance::made_now(source) };
    let set = conditioned.into_set(name, provenance);
    Ok(Built { set, warnings, reports, summary: None })
}

/// Refuses a part whose `A` (in the coordinates `a`) and `B` (`b`) are too
/// large to sample at `dt`.
pub(crate) fn check_scale(
    part: &Part,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    dt: f64,
) -> Result<(), ModelError> {
    // The matrix exponential of [A B]·dt scales by 2^s with s from its norm: an infinite
    // or overflowing norm (entries near f64::MAX) made it loop for ever (found by convo-fuzz).
    let scale = (a.abs().sum() + b.abs().sum()) * dt;
    if !(scale.is_finite() && scale <= 1e150) {
        return Err(ModelError::Invalid {
            origin: part.label.clone(),
            what: format!(
                "A and B hold entries too large to sample at dt = {dt} s (the sum of |entries|·dt is {scale:e}, \
                 at most 1e150); check the model's units"
            ),
        });
    }
    Ok(())
}

/// The cycle to build at, after checking the options.
fn check_options(opts: &BuildOptions, model_dt: Option<f64>) -> Result<f64, ModelError> {
    let dt = opts.dt.or(model_dt).ok_or_else(|| {
        ModelError::Option("no program cycle: give --dt, or a `dt` key in the model file".to_string())
    })?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ModelError::Option(format!(
            "dt = {dt} s; give the cycle as a positive number of seconds"
        )));
    }
    if !(opts.tol > 0.0 && opts.tol < 1.0) {
        return Err(ModelError::Option(format!(
            "tolerance {} is not a positive number below 1; give a relative tolerance such as 1e-9",
            opts.tol
        )));
    }
    if !(opts.max_length_s.is_finite() && opts.max_length_s >= dt) {
        return Err(ModelError::Option(format!(
            "max length {} s is not finite or shorter than one cycle ({dt} s); give it in seconds",
            opts.max_length_s
        )));
    }
    Ok(dt)
}
