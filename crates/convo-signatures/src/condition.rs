//! # Conditioning — from sampled step responses to stored kernels
//!
//! Every source of a set (state-space builder, transfer functions, imported
//! step responses, drawn shapes) samples each pair's motion signature `H` on
//! the program cycle and hands it here; this is the one place where the
//! paper's "raw" responses are "forced into compliance" (section *Creating
//! Motion Signatures*). Every decision is written to the provenance.
//!
//! ## Input
//!
//! A [`SampledPair`] holds `s[k] = H((k+1)·dt)` for `k = 0 … N−1`: the step
//! response at the end of each cycle over the horizon `N·dt` the source chose.
//! Sources should sample a horizon somewhat longer than the length cap (for
//! example 1.25×), so that a cut by the cap is *measured* rather than
//! extrapolated.
//!
//! ## Definitions
//!
//! Let `Δ` be the backward difference with a zero before the first sample,
//! `(Δx)[0] = x[0]`, `(Δx)[k] = x[k] − x[k−1]`. Then
//!
//! * `u₀ = s` is the step response, `u₁ = Δs = w` is the kernel
//!   (`w[0] = H(dt)`, `w[k] = H((k+1)dt) − H(k·dt)`, the paper's `Ḣ_K Δτ`,
//!   Eq. 3), and `u_r = Δ^r s` in general;
//! * an output of integration order `r` stores, for each of its pairs, the
//!   taps `v = Δu_r = Δ^r w` (the `r`-th difference of the kernel); the engine
//!   sums the convolution with `v` `r` times (see `convo_engine`). `u_r` is the
//!   signal whose `r`-fold sum is the output's step response: for `r = 0` the
//!   step response, for `r = 1` the kernel (the rate, per cycle), and so on.
//!
//! **Peak.** `P = max_k |u_r[k]|` over the horizon.
//!
//! **Rounding floor.** The samples are f64 numbers: each `s[k]` carries a
//! rounding error of up to about `ε·|s[k]|` (`ε = 2⁻⁵²`, one unit in the last
//! place), and `Δ^r` adds `2^r` samples with coefficients `±1, ±r, …` whose
//! magnitudes sum to `2^r`, so each `u_r[k]` is only known to
//! `2^r·ε·S`, `S = max_k |s[k]|` (the largest magnitude that was
//! differenced), and a difference of two of them to
//! `F_r = 2^(r+1)·ε·S`. Movement below `F_r` cannot be told from rounding:
//! a double integrator `H = t²/2` at dt = 1 ms over 40 s has `u_2 = dt² =
//! 10⁻⁶` exactly but wobbles by ~10⁻¹³ in f64, far above `tol·P = 10⁻¹⁵`
//! (`F_2 = 8ε·860 ≈ 1.5·10⁻¹²`); judged against `tol·P` alone it would be
//! "cut by the end of the samples". The **tolerance band** is therefore
//! `B_r = max(tol·P, F_r)`; it is `tol·P` except where the samples' own
//! rounding is coarser, and a `rounding` step in the provenance names each
//! pair where the floor decided. (As for any cut of an integrated output, a
//! deviation `d` of `u_r` kept from the cut on moves the output by at most
//! `d·k` after `k` cycles for `r = 1`, `d·k(k+1)/2` for `r = 2`.)
//!
//! **Truncation: the tolerance on the output.** `tol` bounds the error of
//! each output over the horizon `N_h = ⌊max_length_s / dt⌋` cycles, for any
//! input of unit magnitude (`|F_K| ≤ 1`), relative to the pair's peak step
//! response over that horizon, `P_H = max_{k < N_h} |H((k+1)·dt)|` (an
//! integrated output's step response is continued past the samples with its
//! `u_r` held). Keeping the first `L` stored taps drops `e[k] = v[k]`,
//! `k ≥ L`; the output sums the dropped convolution `r` times, so its error
//! after `N` cycles is `Σ_K g[N−K]·F_K` with `g` the `r`-fold running sum of
//! `e`, at most `Σ_{k<N_h} |g[k]| ≤ C_r·Σ_{k≥L} |v[k]|`, with
//! `C_0 = 1` and `C_r = binom(N_h + r − 1, r)` (`N_h` for `r = 1`,
//! `N_h(N_h+1)/2` for `r = 2`: a dropped rate keeps acting for the rest of
//! the horizon). The **output bound** of a length `L` is therefore
//! `E(L) = C_r · Σ_{L ≤ k < N} max(0, |v[k]| − f_k)` (movement of a tap
//! below its rounding floor `f_k = 2^(r+1)·ε·max_{j ≤ k}|s[j]|`, the floor
//! above taken tap by tap, cannot be told from rounding and is not counted), and the chosen length is the **smallest** `L` in `1 … N`
//! with `E(L) ≤ tol·P_H`, capped at `L_cap = N_h` (at least 1); for an
//! integrated output a bisection below it then takes the dropped taps'
//! propagated sum itself, `Σ_{k<N_h} |g[k]|` (less its rounding floors), in
//! place of `C_r·Σ|v|`, which counts every swing of a dropped oscillation
//! that the integration averages out ([`output_shortest`]). The
//! *deviation* `D(L) = max_{L ≤ k < N} |u_r[k] − u_r[L−1]|` (how far the
//! dropped tail moves `u_r`) is still reported; it is what the integration
//! order is judged by (below). [`output_shortest`] is the one rule, used also
//! by the model builder for the FIR heads of modal tails.
//!
//! **Settled.** A pair *settles within the samples* when its chosen length
//! leaves a confirmation window: `L + W ≤ N` with `W = max(1, ⌊N/20⌋)` — the
//! last 5 % of the samples move the output by less than the tolerance. (For
//! the natural order below, `u_r` settles when the smallest `L` with
//! `D(L) ≤ B_r` leaves that window.)
//!
//! **Cut.** A pair whose smallest length exceeds the cap is kept at `L_cap`
//! (cut by the cap); a pair that does not settle within the samples is cut by
//! the end of the samples (kept at its smallest length, at most `L_cap`). Both
//! succeed with a warning that names the pair and gives the size of the cut
//! within the horizon, `D(L)`, absolute and relative to `P`. What happens
//! beyond the horizon is unknown; for a pair that does not settle the warning
//! gives its last cycle's movement `|v[N−1]|` and, when the last taps decay
//! geometrically (ratio `ρ = v[N−1]/v[N−2]` in `[0, 1)`), the extrapolated
//! remainder `|v[N−1]|·ρ/(1−ρ)` (exact for one real mode).
//!
//! **Integration order.** Found per output, overridable
//! ([`ConditionOptions::order_override`]). A pair's *natural order* is the
//! smallest `r ≤ 3` at which `u_r` settles — and, for `r ≥ 1`, settles to a
//! value clearly away from zero, `|u_r[N−1]| ≥ 10⁻³·P`: a genuine `r`-fold
//! integrator, whose `u_{r−1}` goes on growing at a steady rate. (Without
//! that guard the differences of a slow, minutes-long mode would look settled
//! merely because they are tiny next to their first sample; such a mode is
//! cut, with a warning, not integrated.) The output's order is the largest
//! natural order of its pairs: the smallest order at which every pair into it
//! settles (a pair that settles at order `r` also settles, to zero, at higher
//! orders).
//!
//! A pair that settles at no order gets, if any, the smallest `r ≥ 1` at
//! which `u_r` is *nearly constant away from zero* at the end of the samples:
//! within 10 % of its final value over the last quarter of the samples, the
//! final value being at least half of `P` — an integrator whose rate has not
//! quite settled. (Modes are judged by what they do within the horizon: a
//! mode minutes long is an integrator over a horizon of seconds.) Otherwise
//! it counts as order 0. Either way it is cut, with a warning.
//!
//! **Forced decay (taper).** With [`Taper::RaisedCosine`] the stored taps of
//! every *cut* pair are multiplied, over the last `n = min(L, round(window/dt))`
//! taps, by `c_j = ½(1 + cos(π·j/n))`, `j = 1 … n` (from ≈1 down to exactly 0),
//! so the kernel dies out smoothly instead of stopping. Pairs that meet the
//! tolerance are never tapered. The taper moves the held value; the report
//! gives the shift of the final value `û_r[L−1] − u_r[N−1]`.
//!
//! **Reported bound.** For every pair the report's `deviation` is computed
//! from the taps actually stored: `max_{k<N} |û_r[k] − u_r[k]|`, where `û_r`
//! is the running sum of the stored taps, held after `L`. It bounds the change
//! of the final value (the value at the end of the samples) made by truncation
//! and taper together. For an integrated output the bound is on `u_r`, not on
//! the output itself: with `r = 1` the rate is within `deviation`, so the
//! pair's step response drifts by at most `deviation` per cycle after the cut
//! (exact for a pure integrator, whose rate is constant).
//!
//! Pairs whose samples are all exactly zero are left out (noted in the steps).
//!
//! **Trim.** The channels' trim values travel with the set (the set's signals
//! are perturbations from them; a total is trim + perturbation); a `trim` step
//! in the provenance lists every non-zero one.
//!
//! **Units.** [`convert_unit`] re-expresses a channel of a finished set in
//! another unit (or scales it): `new = factor × old`; kernels into an output
//! scale by `factor`, kernels from an input by `1/factor`; trims follow.

use crate::{Channel, Provenance, Signature, SignatureSet};
use convo_engine::MAX_ORDER;

/// One pair's sampled step response: `step[k] = H((k+1)·dt)`, `k = 0 … N−1`.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledPair {
    /// Index of the input channel.
    pub input: usize,
    /// Index of the output channel.
    pub output: usize,
    /// The step response at the end of each cycle over the horizon.
    pub step: Vec<f64>,
}

/// Forced decay of a cut signature's tail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Taper {
    /// Raised-cosine window over the last `window_s` seconds of the kept taps.
    RaisedCosine {
        /// Window length, seconds.
        window_s: f64,
    },
}

/// How to condition.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionOptions {
    /// Settling tolerance, relative to each pair's peak (default 1e-9).
    pub tol: f64,
    /// Kernel length cap, seconds (default 600).
    pub max_length_s: f64,
    /// `(output index, order)`: forces an output's integration order.
    pub order_override: Vec<(usize, u8)>,
    /// Forced decay for cut pairs (default none).
    pub taper: Option<Taper>,
}

/// Order overrides given by output name (`--order OUTPUT=R`) as the output
/// indices [`ConditionOptions::order_override`] takes. A name that is not an
/// output is an error listing the outputs; `source` says whose outputs they
/// are in it ("the model", "the import").
pub fn order_override_by_name(
    by_name: &[(String, u8)],
    outputs: &[Channel],
    source: &str,
) -> Result<Vec<(usize, u8)>, String> {
    by_name
        .iter()
        .map(|(out, r)| {
            if *r as usize > MAX_ORDER {
                return Err(format!(
                    "order override {out}={r}: output `{out}` cannot be given order {r}; at most {MAX_ORDER} is supported"
                ));
            }
            outputs.iter().position(|c| &c.name == out).map(|i| (i, *r)).ok_or_else(|| {
                format!(
                    "order override names output `{out}`, which {source} does not have; outputs: {}",
                    outputs.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                )
            })
        })
        .collect()
}

impl Default for ConditionOptions {
    fn default() -> Self {
        ConditionOptions { tol: 1e-9, max_length_s: 600.0, order_override: Vec::new(), taper: None }
    }
}

/// What conditioning did to one pair (values in the units of `u_r`).
#[derive(Clone, Debug, PartialEq)]
pub struct PairReport {
    /// Input index.
    pub input: usize,
    /// Output index.
    pub output: usize,
    /// Integration order of the output (the `r` of `u_r`).
    pub order: u8,
    /// Stored taps `L`.
    pub taps: usize,
    /// Samples given `N`.
    pub samples: usize,
    /// Peak `P = max |u_r|` over the horizon.
    pub peak: f64,
    /// The tolerance band `B_r = max(tol·P, F_r)` the length was chosen with
    /// (module doc, *Rounding floor*).
    pub band: f64,
    /// `max_k |û_r[k] − u_r[k]|` over the horizon, from the stored taps.
    pub deviation: f64,
    /// The output bound `E(L)` of the stored length relative to the pair's
    /// peak step response over the horizon `P_H` (module doc, *Truncation*):
    /// the largest error of the output this pair can make over the horizon
    /// for an input of unit magnitude, as a fraction of `P_H`.
    pub output_error: f64,
    /// `û_r[L−1] − u_r[N−1]`: how far the final value moved.
    pub final_shift: f64,
    /// The smallest length meeting the tolerance, before the cap.
    pub shortest: usize,
    /// Whether `u_r` settles within the samples (module doc, *Settled*).
    pub settled: bool,
    /// Whether the pair settles and its smallest length is within the cap.
    pub met_tolerance: bool,
    /// Whether the taper was applied.
    pub tapered: bool,
    /// For a cut by the end of the samples: extrapolated movement beyond the horizon.
    pub beyond_horizon: Option<f64>,
}

/// The result: kernels in stored form plus the record of what was done.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditioned {
    /// The cycle, seconds.
    pub dt: f64,
    /// Input channels, as given.
    pub inputs: Vec<Channel>,
    /// Output channels, as given.
    pub outputs: Vec<Channel>,
    /// Integration order per output.
    pub output_order: Vec<u8>,
    /// Stored-form kernels of the kept pairs, in the order given (zero pairs left out).
    pub signatures: Vec<Signature>,
    /// One report per signature, same order.
    pub reports: Vec<PairReport>,
    /// Provenance step lines, in order.
    pub steps: Vec<String>,
    /// Warnings (cut signatures), one line each.
    pub warnings: Vec<String>,
    /// Tolerance used.
    pub tol: f64,
    /// Cap used, seconds.
    pub max_length_s: f64,
}

impl Conditioned {
    /// The set: `provenance` keeps its source, tool and creation time and
    /// receives the tolerance, cap, steps (appended) and warnings (appended).
    pub fn into_set(self, name: impl Into<String>, mut provenance: Provenance) -> SignatureSet {
        provenance.tolerance = Some(self.tol);
        provenance.max_length_s = Some(self.max_length_s);
        provenance.steps.extend(self.steps);
        provenance.warnings.extend(self.warnings);
        SignatureSet {
            name: name.into(),
            dt: self.dt,
            inputs: self.inputs,
            outputs: self.outputs,
            output_order: self.output_order,
            signatures: self.signatures,
            provenance,
            tail: None,
        }
    }
}

/// Why conditioning cannot proceed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ConditionError {
    #[error("the cycle dt = {0} s is not a positive finite number; give dt in seconds, e.g. 0.02")]
    BadDt(f64),
    #[error("the tolerance {0} is not a positive number below 1; give a relative tolerance such as 1e-9")]
    BadTolerance(f64),
    #[error("the length cap {max_length_s} s is not finite or shorter than one cycle ({dt} s); give it in seconds")]
    BadMaxLength { max_length_s: f64, dt: f64 },
    #[error("the taper window {0} s is not a positive finite number of seconds")]
    BadTaper(f64),
    #[error("sampled pair {index} names input {input}, but there are only {n_inputs} inputs; inputs are numbered from 0")]
    InputOutOfRange { index: usize, input: usize, n_inputs: usize },
    #[error("sampled pair {index} names output {output}, but there are only {n_outputs} outputs; outputs are numbered from 0")]
    OutputOutOfRange { index: usize, output: usize, n_outputs: usize },
    #[error(
        "pair {pair} is given twice (sampled pairs {first} and {second}); merge them into one step response"
    )]
    DuplicatePair { pair: String, first: usize, second: usize },
    #[error("pair {pair} has no step-response samples; sample at least one cycle or leave the pair out")]
    NoSamples { pair: String },
    #[error("pair {pair}: step-response sample {k} (t = {t} s) is {value}; every sample must be finite")]
    NonFiniteSample { pair: String, k: usize, t: f64, value: f64 },
    #[error("order override for output {output} is {order}; at most {MAX_ORDER} is supported")]
    OverrideTooHigh { output: usize, order: u8 },
    #[error("order override names output {output}, but there are only {n_outputs} outputs; outputs are numbered from 0")]
    OverrideOutOfRange { output: usize, n_outputs: usize },
    #[error("set {set} has no {side} called {name:?}; its {side}s are: {valid}")]
    UnknownChannel { set: String, side: &'static str, name: String, valid: String },
    #[error("unit conversion factor {factor} for {name} is not a finite non-zero number (new value = factor × old value)")]
    BadFactor { name: String, factor: f64 },
    #[error("unit conversion factor {factor} for {name} makes {what} overflow to {value}; the set is left as it was: give a factor nearer 1")]
    FactorOverflows { name: String, factor: f64, what: String, value: f64 },
}

/// Which side of a set a channel is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// An input (control or gust).
    Input,
    /// An output.
    Output,
}

/// Re-expresses one channel in another unit, `new value = factor × old value`
/// (feet to metres: `0.3048`), or scales it: the kernels into an output are
/// multiplied by `factor`, those from an input divided by it (the response is
/// linear, so this holds for the stored differenced taps of every order); the
/// channel's trim is multiplied by `factor`. The step is recorded in the
/// provenance.
pub fn convert_unit(
    set: &mut SignatureSet,
    side: Side,
    name: &str,
    factor: f64,
    unit: &str,
) -> Result<(), ConditionError> {
    let (chans, side_name) = match side {
        Side::Input => (&set.inputs, "input"),
        Side::Output => (&set.outputs, "output"),
    };
    let Some(index) = chans.iter().position(|c| c.name == name) else {
        return Err(ConditionError::UnknownChannel {
            set: set.name.clone(),
            side: side_name,
            name: name.to_string(),
            valid: chans.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
        });
    };
    if !(factor.is_finite() && factor != 0.0) {
        return Err(ConditionError::BadFactor { name: name.to_string(), factor });
    }
    let kernel_factor = if side == Side::Output { factor } else { 1.0 / factor };
    let touched = |s: &Signature| {
        (side == Side::Output && s.output == index) || (side == Side::Input && s.input == index)
    };
    // Checked before anything changes: scaled taps, the step responses they sum to
    // (`order + 1` running sums) and the trim must all stay finite.
    let overflow = |what: String, value: f64| ConditionError::FactorOverflows {
        name: name.to_string(),
        factor,
        what,
        value,
    };
    let trim = match side {
        Side::Input => set.inputs[index].trim,
        Side::Output => set.outputs[index].trim,
    };
    if !(trim * factor).is_finite() {
        return Err(overflow("the trim".into(), trim * factor));
    }
    for s in set.signatures.iter().filter(|s| touched(s)) {
        let mut sums: Vec<f64> = s.taps.iter().map(|t| t * kernel_factor).collect();
        for _ in 0..=set.output_order[s.output] {
            if let Some(v) = sums.iter().find(|v| !v.is_finite()) {
                return Err(overflow(format!("the step response of {}", set.pair_name(s)), *v));
            }
            let mut acc = 0.0;
            sums.iter_mut().for_each(|v| {
                acc += *v;
                *v = acc;
            });
        }
        if let Some(v) = sums.iter().find(|v| !v.is_finite()) {
            return Err(overflow(format!("the step response of {}", set.pair_name(s)), *v));
        }
    }
    let tail = crate::tail::scaled(set, side == Side::Input, index, kernel_factor)
        .map_err(|v| overflow("the modal tail".into(), v))?;
    for s in &mut set.signatures {
        if touched(s) {
            s.taps.iter_mut().for_each(|t| *t *= kernel_factor);
        }
    }
    set.tail = tail;
    let chan = match side {
        Side::Input => &mut set.inputs[index],
        Side::Output => &mut set.outputs[index],
    };
    let (old_unit, old_trim) = (std::mem::replace(&mut chan.unit, unit.to_string()), chan.trim);
    chan.trim *= factor;
    let new_trim = chan.trim;
    set.provenance.steps.push(format!(
        "unit: {side_name} {name} {old_unit} -> {unit} (new = {factor} × old): its kernels × {kernel_factor}, trim {old_trim} -> {new_trim}"
    ));
    Ok(())
}

/// Conditions sampled step responses into stored kernels (see the module doc).
pub fn condition(
    dt: f64,
    inputs: &[Channel],
    outputs: &[Channel],
    pairs: Vec<SampledPair>,
    opts: &ConditionOptions,
) -> Result<Conditioned, ConditionError> {
    check_options(dt, outputs.len(), opts)?;
    let name = |p: &SampledPair| format!("{}->{}", inputs[p.input].name, outputs[p.output].name);
    let mut seen = vec![None; inputs.len() * outputs.len()];
    for (index, p) in pairs.iter().enumerate() {
        if p.input >= inputs.len() {
            return Err(ConditionError::InputOutOfRange { index, input: p.input, n_inputs: inputs.len() });
        }
        if p.output >= outputs.len() {
            return Err(ConditionError::OutputOutOfRange {
                index,
                output: p.output,
                n_outputs: outputs.len(),
            });
        }
        if let Some(first) = seen[p.output * inputs.len() + p.input].replace(index) {
            return Err(ConditionError::DuplicatePair { pair: name(p), first, second: index });
        }
        if p.step.is_empty() {
            return Err(ConditionError::NoSamples { pair: name(p) });
        }
        if let Some((k, &value)) = p.step.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ConditionError::NonFiniteSample { pair: name(p), k, t: (k + 1) as f64 * dt, value });
        }
    }

    let tol = opts.tol;
    let cap = ((opts.max_length_s / dt) * (1.0 + 1e-12)).floor().max(1.0) as usize;
    let mut steps = vec![format!(
        "condition: dt = {dt} s; tolerance {tol:e} relative to each pair's peak; length cap {} s ({cap} taps); taper: {}",
        opts.max_length_s,
        match opts.taper {
            None => "none".to_string(),
            Some(Taper::RaisedCosine { window_s }) => format!("raised cosine over {window_s} s on cut pairs"),
        }
    )];
    steps.push(trim_step(inputs, outputs));
    let mut warnings = Vec::new();

    // Non-zero pairs and their natural orders.
    let mut kept = Vec::new();
    for p in pairs {
        if p.step.iter().all(|&v| v == 0.0) {
            steps.push(format!("zero: {} is identically zero over the horizon; left out", name(&p)));
            continue;
        }
        let natural = natural_order(&p.step, tol);
        kept.push((p, natural));
    }

    // Integration order per output.
    let mut output_order = vec![0u8; outputs.len()];
    for (i, order) in output_order.iter_mut().enumerate() {
        let into: Vec<_> = kept.iter().filter(|(p, _)| p.output == i).collect();
        if let Some(&(_, r)) = opts.order_override.iter().rev().find(|(o, _)| *o == i) {
            *order = r;
            steps.push(format!("order: output {} integrated {r} time(s) (override)", outputs[i].name));
            continue;
        }
        let natural: Vec<(String, Natural)> = into.iter().map(|(p, r)| (name(p), *r)).collect();
        *order = natural
            .iter()
            .filter_map(|(_, r)| match r {
                Natural::Settles(r) | Natural::NearlySettles(r) => Some(*r),
                Natural::None => None,
            })
            .max()
            .unwrap_or(0);
        if into.is_empty() {
            continue;
        }
        let why: Vec<String> = natural
            .iter()
            .map(|(n, r)| match r {
                Natural::Settles(r) => format!("{n} settles at order {r}"),
                Natural::NearlySettles(r) => {
                    format!("{n} nearly settles at order {r}, not within the samples")
                }
                Natural::None => format!("{n} settles at no order up to {MAX_ORDER}"),
            })
            .collect();
        steps.push(format!(
            "order: output {} integrated {order} time(s) (automatic: {})",
            outputs[i].name,
            why.join(", ")
        ));
    }

    let mut signatures = Vec::with_capacity(kept.len());
    let mut reports = Vec::with_capacity(kept.len());
    for (p, _) in kept {
        let order = output_order[p.output];
        let pair = name(&p);
        let step_peak = peak(&p.step);
        let floor = running_floor(&p.step, order);
        let mut u = p.step;
        for _ in 0..order {
            u = difference(&u);
        }
        let v = difference(&u);
        let band = band(&u, order, tol, step_peak);
        let rule = OutputRule {
            factor: horizon_factor(order, cap),
            order,
            horizon: cap,
            floor,
            peak: horizon_peak(&u, order, cap),
            tol,
        };
        let (taps, mut report) = truncate(&u, &v, order, cap, band, &rule, dt, opts.taper);
        (report.input, report.output) = (p.input, p.output);
        let signal = signal_name(order);
        let rel = |x: f64| x / report.peak;
        steps.push(format!(
            "length: {pair}: {} taps ({} s) of {} samples at order {order}; the dropped tail moves the output by at most {:.3e} of the pair's peak step response {:.3e} over the {} s horizon for any input of unit magnitude, and the {signal} by at most {:.3e} ({:.3e} of its peak {:.3e})",
            report.taps,
            seconds(report.taps as f64 * dt),
            report.samples,
            report.output_error,
            rule.peak,
            opts.max_length_s,
            report.deviation,
            rel(report.deviation),
            report.peak
        ));
        if report.band > tol * report.peak {
            steps.push(format!(
                "rounding: {pair}: the {signal} is known only to f64 rounding of its samples; its length was judged within the rounding floor {:.3e} = 2^{}·ε·max|H| ({:.3e} of its peak) instead of the tolerance band {:.3e}",
                report.band,
                order + 1,
                rel(report.band),
                tol * report.peak
            ));
        }
        if report.tapered {
            steps.push(format!(
                "taper: {pair}: raised cosine over the last {} taps; moves the final {signal} value by {:.3e} ({:.3e} of its peak)",
                taper_taps(opts.taper, dt, report.taps),
                report.final_shift,
                rel(report.final_shift)
            ));
        }
        if !report.met_tolerance {
            let by = match (report.shortest > cap, !report.settled) {
                (true, false) => format!("the length cap ({} s)", opts.max_length_s),
                (false, _) => "the end of the samples".to_string(),
                (true, true) => {
                    format!("the length cap ({} s) and the end of the samples", opts.max_length_s)
                }
            };
            let mut w = format!(
                "{pair}: cut by {by} at {} taps ({} s) before it settles to tolerance {tol:e}: the output may be off by up to {:.3e} of the pair's peak step response over the horizon",
                report.taps,
                seconds(report.taps as f64 * dt),
                report.output_error,
            );
            if report.deviation > 0.0 {
                w.push_str(&format!(
                    ": the dropped tail moves the {signal} by up to {:.3e} ({:.3e} of its peak) within the horizon",
                    report.deviation,
                    rel(report.deviation)
                ));
            } else {
                w.push_str(": every sample of the horizon is kept");
            }
            if !report.settled {
                let last = v[report.samples - 1].abs();
                w.push_str(&format!("; it still moved {last:.3e} in its last cycle"));
                match report.beyond_horizon {
                    Some(b) => w.push_str(&format!(
                        ", about {b:.3e} ({:.3e} of its peak) more beyond the horizon by geometric extrapolation",
                        rel(b)
                    )),
                    None => w.push_str(", and does not decay geometrically: the cut beyond the horizon is unknown; sample a longer horizon"),
                }
            }
            steps.push(format!("warning: {w}"));
            warnings.push(w);
        }
        signatures.push(Signature { input: p.input, output: p.output, taps });
        reports.push(report);
    }

    Ok(Conditioned {
        dt,
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
        output_order,
        signatures,
        reports,
        steps,
        warnings,
        tol,
        max_length_s: opts.max_length_s,
    })
}

/// The provenance line for the trims the set carries (module doc, *Trim*).
fn trim_step(inputs: &[Channel], outputs: &[Channel]) -> String {
    let sides = [("input", inputs), ("output", outputs)];
    let trims: Vec<String> = sides
        .iter()
        .flat_map(|(side, chans)| {
            chans
                .iter()
                .filter(|c| c.trim != 0.0)
                .map(move |c| format!("{side} {} = {} {}", c.name, c.trim, c.unit))
        })
        .collect();
    if trims.is_empty() {
        "trim: every channel's trim is 0 (totals equal perturbations)".to_string()
    } else {
        format!(
            "trim: signals are perturbations from the trims {}, every other trim 0; total = trim + perturbation",
            trims.join(", ")
        )
    }
}

fn check_options(dt: f64, n_outputs: usize, opts: &ConditionOptions) -> Result<(), ConditionError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ConditionError::BadDt(dt));
    }
    if !(opts.tol > 0.0 && opts.tol < 1.0) {
        return Err(ConditionError::BadTolerance(opts.tol));
    }
    if !(opts.max_length_s.is_finite() && opts.max_length_s >= dt * (1.0 - 1e-12)) {
        return Err(ConditionError::BadMaxLength { max_length_s: opts.max_length_s, dt });
    }
    if let Some(Taper::RaisedCosine { window_s }) = opts.taper {
        if !(window_s.is_finite() && window_s > 0.0) {
            return Err(ConditionError::BadTaper(window_s));
        }
    }
    for &(output, order) in &opts.order_override {
        if output >= n_outputs {
            return Err(ConditionError::OverrideOutOfRange { output, n_outputs });
        }
        if order as usize > MAX_ORDER {
            return Err(ConditionError::OverrideTooHigh { output, order });
        }
    }
    Ok(())
}

/// Seconds for messages: rounded to the nanosecond.
fn seconds(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

/// What `u_r` is, in words.
fn signal_name(order: u8) -> &'static str {
    match order {
        0 => "step response",
        1 => "kernel (step-response increment per cycle)",
        2 => "kernel's 1st difference",
        _ => "kernel's 2nd difference",
    }
}

/// Backward difference with a zero before the first sample.
pub(crate) fn difference(x: &[f64]) -> Vec<f64> {
    let mut prev = 0.0;
    x.iter()
        .map(|&v| {
            let d = v - prev;
            prev = v;
            d
        })
        .collect()
}

fn peak(u: &[f64]) -> f64 {
    u.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The smallest `L` in `1 … N` with `max_{k ≥ L} |u[k] − u[L−1]| ≤ bound`.
fn shortest(u: &[f64], bound: f64) -> usize {
    let n = u.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut best = n;
    for l in (1..n).rev() {
        lo = lo.min(u[l]);
        hi = hi.max(u[l]);
        let held = u[l - 1];
        if (hi - held).abs().max((held - lo).abs()) <= bound {
            best = l;
        }
    }
    best
}

/// The tolerance band `B_r = max(tol·P, F_r)` of `u = u_r`, with
/// `F_r = 2^(r+1)·ε·S` and `S = max |s|` the step response's largest
/// magnitude (module doc, *Rounding floor*).
fn band(u: &[f64], order: u8, tol: f64, step_peak: f64) -> f64 {
    (tol * peak(u)).max(rounding_floor(order, step_peak))
}

/// The rounding floor `F_r = 2^(r+1)·ε·S` of a difference of `u_r`
/// (module doc, *Rounding floor*).
pub fn rounding_floor(order: u8, step_peak: f64) -> f64 {
    f64::from(1u32 << (order + 1)) * f64::EPSILON * step_peak
}

/// `C_r = binom(N_h + r − 1, r)`: how much a dropped stored tap of an output
/// of order `r` can add up to over a horizon of `horizon` cycles (module doc,
/// *Truncation*): 1, `N_h`, `N_h(N_h+1)/2`, `N_h(N_h+1)(N_h+2)/6`.
pub fn horizon_factor(order: u8, horizon: usize) -> f64 {
    let n = horizon.max(1) as f64;
    (0..order).fold(1.0, |c, i| c * (n + f64::from(i)) / f64::from(i + 1))
}

/// The pair's peak step response over the horizon (and the samples): `u_r`
/// held after its last sample and summed `r` times (module doc, *Truncation*).
fn horizon_peak(u: &[f64], order: u8, horizon: usize) -> f64 {
    let last = u[u.len() - 1];
    let mut h: Vec<f64> =
        u.iter().copied().chain(std::iter::repeat_n(last, horizon.saturating_sub(u.len()))).collect();
    for _ in 0..order {
        let mut acc = 0.0;
        h.iter_mut().for_each(|x| {
            acc += *x;
            *x = acc;
        });
    }
    peak(&h)
}

/// The rounding floor of each stored tap `v[k]` of order `r`:
/// `2^(r+1)·ε·max_{j ≤ k} |s[j]|`, the rounding of the samples it was
/// differenced from (module doc, *Rounding floor*, taken tap by tap: the early
/// taps of an integrator come from small samples and are known far better
/// than its last ones). `v` has one tap per sample.
fn running_floor(step: &[f64], order: u8) -> Vec<f64> {
    let mut m = 0.0f64;
    step.iter()
        .map(|s| {
            m = m.max(s.abs());
            rounding_floor(order, m)
        })
        .collect()
}

/// The output-error rule of one pair (module doc, *Truncation*): a length `L`
/// is within tolerance when `factor · Σ_{k ≥ L} max(0, |v[k]| − floor[k]) ≤ tol · peak`.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputRule {
    /// `C_r` ([`horizon_factor`]).
    pub factor: f64,
    /// The integration order `r`.
    pub order: u8,
    /// The horizon `N_h`, cycles.
    pub horizon: usize,
    /// Movement of tap `k` below `floor[k]` is rounding and not counted
    /// (empty: nothing is).
    pub floor: Vec<f64>,
    /// The pair's peak step response over the horizon, `P_H`.
    pub peak: f64,
    /// The relative tolerance.
    pub tol: f64,
}

impl OutputRule {
    /// The output bound of every length: `bound[L] = factor · Σ_{L ≤ k < N}
    /// max(0, |v[k]| − floor)` relative to `peak`, for `L = 0 … N`.
    pub fn bounds(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; v.len() + 1];
        let mut acc = 0.0;
        for k in (0..v.len()).rev() {
            acc += (v[k].abs() - self.floor.get(k).copied().unwrap_or(0.0)).max(0.0);
            out[k] = acc * self.factor / self.peak;
        }
        out
    }
}

impl OutputRule {
    /// The output bound of the length `l` itself, `Σ_{k<max(N, N_h)} |g[k]|` with `g`
    /// the `r`-fold running sum of the dropped taps (module doc,
    /// *Truncation*), each tap first shrunk by its rounding floor, relative to
    /// `peak`: what `C_r·Σ|v|` bounds from above.
    pub fn propagated(&self, v: &[f64], l: usize) -> f64 {
        let len = v.len().max(self.horizon);
        let mut e = vec![0.0; len];
        // Each dropped tap shrunk toward zero by its rounding floor, as in the bound C_r·Σ.
        for k in l..v.len() {
            let f = self.floor.get(k).copied().unwrap_or(0.0);
            e[k] = v[k].signum() * (v[k].abs() - f).max(0.0);
        }
        for _ in 0..self.order {
            let mut acc = 0.0;
            e.iter_mut().for_each(|x| {
                acc += *x;
                *x = acc;
            });
        }
        // Over the samples too where they reach past the horizon (they are there to measure a cut).
        e.iter().map(|x| x.abs()).sum::<f64>() / self.peak
    }
}

/// The shortest length `L` in `1 … N` within the tolerance (`N` when none is),
/// with the output bound of every length ([`OutputRule::bounds`], with the
/// chosen length's own propagated bound, [`OutputRule::propagated`], in
/// place): the shortest `L` by `C_r·Σ|v|` first, then, for an integrated
/// output, a bisection below it on the propagated bound (a dropped
/// oscillation's rate averages out; the bound `C_r·Σ|v|` counts every swing).
pub fn output_shortest(v: &[f64], rule: &OutputRule) -> (usize, Vec<f64>) {
    let mut bounds = rule.bounds(v);
    let loose = (1..=v.len()).find(|&l| bounds[l] <= rule.tol).unwrap_or(v.len());
    if rule.order == 0 || loose <= 1 || bounds[loose] > rule.tol {
        return (loose, bounds);
    }
    let (mut lo, mut hi) = (1, loose);
    let mut at_hi = rule.propagated(v, hi);
    while lo < hi {
        let mid = (lo + hi) / 2;
        let b = rule.propagated(v, mid);
        if b <= rule.tol {
            (hi, at_hi) = (mid, b);
        } else {
            lo = mid + 1;
        }
    }
    bounds[hi] = at_hi.min(bounds[hi]);
    (hi, bounds)
}

/// Whether `u_r` settles within the samples (module doc, *Integration order*).
fn settles(u: &[f64], order: u8, tol: f64, step_peak: f64) -> bool {
    let n = u.len();
    let l = shortest(u, band(u, order, tol, step_peak));
    l + window(n) <= n && (order == 0 || u[n - 1].abs() >= 1e-3 * peak(u))
}

/// A pair's natural order (module doc, *Integration order*).
#[derive(Clone, Copy)]
enum Natural {
    Settles(u8),
    NearlySettles(u8),
    None,
}

/// The natural order of a pair from its step response.
fn natural_order(step: &[f64], tol: f64) -> Natural {
    let nearly_constant = |u: &[f64]| {
        let n = u.len();
        let last = u[n - 1];
        last.abs() >= 0.5 * peak(u)
            && u[n - (n / 4).max(1)..].iter().all(|x| (x - last).abs() <= 0.1 * last.abs())
    };
    let mut nearly = None;
    let step_peak = peak(step);
    let mut u = step.to_vec();
    for r in 0..=MAX_ORDER as u8 {
        if settles(&u, r, tol, step_peak) {
            return Natural::Settles(r);
        }
        if r >= 1 && nearly.is_none() && nearly_constant(&u) {
            nearly = Some(r);
        }
        u = difference(&u);
    }
    nearly.map_or(Natural::None, Natural::NearlySettles)
}

/// The confirmation window `W = max(1, ⌊N/20⌋)`.
fn window(n: usize) -> usize {
    (n / 20).max(1)
}

fn taper_taps(taper: Option<Taper>, dt: f64, taps: usize) -> usize {
    match taper {
        None => 0,
        Some(Taper::RaisedCosine { window_s }) => ((window_s / dt).round() as usize).clamp(1, taps),
    }
}

/// Chooses the length of one pair at `order` by the output rule `rule`
/// (module doc, *Truncation*), applies the taper to a cut pair, and measures
/// the result against `u`. `v = Δu` are the full taps; `band` is recorded.
#[allow(clippy::too_many_arguments)]
fn truncate(
    u: &[f64],
    v: &[f64],
    order: u8,
    cap: usize,
    band: f64,
    rule: &OutputRule,
    dt: f64,
    taper: Option<Taper>,
) -> (Vec<f64>, PairReport) {
    let n = u.len();
    let p = peak(u);
    let (shortest, bounds) = output_shortest(v, rule);
    let settled = shortest + window(n) <= n;
    let met = shortest <= cap && settled;
    let len = shortest.min(cap);
    let mut taps = v[..len].to_vec();
    let tapered = !met && taper.is_some();
    if tapered {
        let m = taper_taps(taper, dt, len);
        for (j, t) in taps[len - m..].iter_mut().enumerate() {
            let x = (j + 1) as f64 / m as f64;
            *t *= 0.5 * (1.0 + (std::f64::consts::PI * x).cos());
        }
    }
    // Measure what was stored: running sum of the taps, held after len.
    let mut acc = 0.0;
    let mut deviation = 0.0f64;
    for (k, &uk) in u.iter().enumerate() {
        if k < len {
            acc += taps[k];
        }
        deviation = deviation.max((acc - uk).abs());
    }
    let beyond_horizon = if !settled && n >= 2 {
        let rho = v[n - 1] / v[n - 2];
        (rho.is_finite() && (0.0..1.0).contains(&rho)).then(|| v[n - 1].abs() * rho / (1.0 - rho))
    } else {
        None
    };
    let report = PairReport {
        input: 0,
        output: 0,
        order,
        taps: len,
        samples: n,
        peak: p,
        band,
        deviation,
        output_error: bounds[len]
            + rule.factor * v[..len].iter().zip(&taps).map(|(a, b)| (a - b).abs()).sum::<f64>() / rule.peak,
        final_shift: acc - u[n - 1],
        shortest,
        settled,
        met_tolerance: met,
        tapered,
        beyond_horizon,
    };
    (taps, report)
}

/// One pair's FIR head before truncation, for a set whose slow modes are held
/// by a modal tail (`convo_engine::tail`): the exact kernel minus the tail's
/// values, `h[k] = w[k] − [k ≥ 1]·c·a^(k−1)·b`, over the whole horizon, in
/// stored form at order 0.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadPair {
    /// Index of the input channel.
    pub input: usize,
    /// Index of the output channel.
    pub output: usize,
    /// `h[k]`, `k = 0 … N_h − 1`.
    pub head: Vec<f64>,
    /// The rounding floor of each tap (empty: none).
    pub floor: Vec<f64>,
    /// The pair's peak step response over the horizon, `P_H` (of the exact
    /// kernel, head and tail together).
    pub peak: f64,
}

/// Truncates FIR heads by the output rule (module doc, *Truncation*, with
/// `r = 0`: `Σ_{k ≥ L} |h[k]| ≤ tol·P_H`), the same rule as [`condition`]:
/// every output is of order 0 (the tail holds the integrators as poles at
/// one), no pair is cut while its whole head fits the cap (a head that does
/// not is cut with a warning, as in [`condition`]). Trim and length steps go
/// to the provenance; the taper does not apply.
pub fn condition_heads(
    dt: f64,
    inputs: &[Channel],
    outputs: &[Channel],
    heads: Vec<HeadPair>,
    opts: &ConditionOptions,
) -> Result<Conditioned, ConditionError> {
    check_options(dt, outputs.len(), opts)?;
    let tol = opts.tol;
    let cap = ((opts.max_length_s / dt) * (1.0 + 1e-12)).floor().max(1.0) as usize;
    let mut steps = vec![format!(
        "condition (FIR heads of a modal tail): dt = {dt} s; tolerance {tol:e} on each output over the {} s horizon, relative to each pair's peak step response; every output at order 0",
        opts.max_length_s
    )];
    steps.push(trim_step(inputs, outputs));
    let mut warnings = Vec::new();
    let (mut signatures, mut reports) = (Vec::new(), Vec::new());
    for h in heads {
        let pair = format!("{}->{}", inputs[h.input].name, outputs[h.output].name);
        if let Some((k, &value)) = h.head.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ConditionError::NonFiniteSample { pair, k, t: (k + 1) as f64 * dt, value });
        }
        if h.head.is_empty() {
            return Err(ConditionError::NoSamples { pair });
        }
        let rule = OutputRule { factor: 1.0, order: 0, horizon: cap, floor: h.floor, peak: h.peak, tol };
        let (shortest, bounds) = output_shortest(&h.head, &rule);
        let met = bounds[shortest] <= tol && shortest <= cap;
        let len = shortest.min(cap);
        let taps = h.head[..len].to_vec();
        steps.push(format!(
            "head: {pair}: {len} taps ({} s); the head's dropped remainder moves the output by at most {:.3e} of the pair's peak step response {:.3e} over the horizon for any input of unit magnitude",
            seconds(len as f64 * dt),
            bounds[len],
            h.peak
        ));
        if !met {
            let w = format!(
                "{pair}: FIR head cut at {len} taps ({} s) before it meets tolerance {tol:e}: the output may be off by up to {:.3e} of the pair's peak step response over the horizon",
                seconds(len as f64 * dt),
                bounds[len]
            );
            steps.push(format!("warning: {w}"));
            warnings.push(w);
        }
        reports.push(PairReport {
            input: h.input,
            output: h.output,
            order: 0,
            taps: len,
            samples: h.head.len(),
            peak: h.peak,
            band: tol * h.peak,
            deviation: bounds[len] * h.peak,
            output_error: bounds[len],
            final_shift: 0.0,
            shortest,
            settled: true,
            met_tolerance: met,
            tapered: false,
            beyond_horizon: None,
        });
        signatures.push(Signature { input: h.input, output: h.output, taps });
    }
    Ok(Conditioned {
        dt,
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
        output_order: vec![0; outputs.len()],
        signatures,
        reports,
        steps,
        warnings,
        tol,
        max_length_s: opts.max_length_s,
    })
}
