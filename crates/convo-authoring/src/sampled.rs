//! # Authored step responses as signatures of a set
//!
//! An authored shape (or an edited signature) is a step response `H`; it
//! becomes a pair of a set through the one conditioning of the project
//! (`convo_signatures::condition`, the kernel `w[0] = H(dt)`,
//! `w[k] = H((k+1)·dt) − H(k·dt)`, the paper's `Ḣ_K Δτ`, Eq. 3), sampled
//! exactly on the cycle: `s[k] = H((k+1)·dt)`, `k = 0 … N−1`, over a horizon
//! `N·dt` at least `1.25·T + 1 s` (`T` the end of the shape), so that the
//! conditioning *sees* it settle and cuts it at its end. The default
//! tolerance is `10⁻⁹` of the peak: a constant-jerk shape is constant after
//! its end to rounding, so the kernel ends within a cycle of `T`.
//!
//! A shape that settles is held at integration order 0; one that ends with a
//! non-zero acceleration (a ramp) is found to be order 1 by the conditioning
//! (the set is then *marked integrated*).
//!
//! [`replace_pair`] puts a new step response in place of one pair of an
//! existing set, at the output's integration order (the other pairs are kept
//! bit for bit); a step response that needs a higher order than the output
//! holds is refused with what to do.
//!
//! **Modal tails** (`convo_signatures::tail`). A pair of a set built from a
//! model may hold its slow modes as an exact recursion beside its taps.
//! [`scale_pair`] keeps it exact: the taps and the pair's tail row `c` are
//! both multiplied (the response is linear in them). Every other edit
//! (stretch, delay, blend, splice, smooth, a drawn shape) cannot keep a
//! recursion exact, so the pair's tail is *materialized*: its step response
//! is read over [`edit_horizon`] — the pair's span (until its slowest
//! decaying mode is down to 10⁻¹² of its start) and a quarter more — the
//! edit is made on it, and [`replace_pair`] conditions the result into FIR
//! taps to the set's tolerance and drops the pair's tail row; the
//! provenance says so, with the conditioning's report (its cut, if the
//! tolerance was not met, is a warning). A tail whose response does not
//! settle (a pole at one reaching the pair) cannot be held by taps: the
//! edit is refused saying so ([`SampleError::TailNeverSettles`]; [`pair_step`]
//! checks it with `convo_signatures::tail::settles`).

use convo_signatures::condition::{condition, ConditionOptions, SampledPair};
use convo_signatures::{Channel, Provenance, SignatureSet};

/// Why an authored signature cannot be made into a set.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    /// The cycle is not usable.
    #[error("the cycle dt = {0} s is not a positive finite number of seconds; give it, e.g. 0.04")]
    Dt(f64),
    /// A horizon longer than the bound.
    #[error("the shape lasts {seconds} s, {cycles} cycles of {dt} s: more than {MAX_CYCLES} cycles; use a longer dt or a shorter shape")]
    TooLong {
        /// Length, s.
        seconds: f64,
        /// dt, s.
        dt: f64,
        /// Cycles needed.
        cycles: f64,
    },
    /// The conditioning refused.
    #[error(transparent)]
    Condition(#[from] convo_signatures::condition::ConditionError),
    /// A pair named is not in the set.
    #[error("set {set} has no pair {pair}; its pairs: {valid}")]
    UnknownPair {
        /// Set name.
        set: String,
        /// The pair.
        pair: String,
        /// Its pairs.
        valid: String,
    },
    /// An edit read a pair whose modal tail never settles (module doc).
    #[error("pair {pair}: its modal tail holds a pole at one (an integrator) that reaches it, so its response never settles and no FIR taps can hold it after this edit; only --scale keeps such a pair exact — scale it, or make the change in the model and build the set again")]
    TailNeverSettles {
        /// The pair.
        pair: String,
    },
    /// The new step response needs a higher integration order than its output.
    #[error("pair {pair}: the new step response needs integration order {needed}, but output {output} is held at order {held}; give a response that settles (order {held}) or rebuild the set")]
    Order {
        /// The pair.
        pair: String,
        /// The output.
        output: String,
        /// Order needed.
        needed: u8,
        /// Order held.
        held: u8,
    },
}

/// The largest horizon sampled, cycles (10⁷: 80 MB of samples).
pub const MAX_CYCLES: f64 = 1e7;

/// The tolerance authored signatures are conditioned with (module doc).
pub const AUTHORED_TOL: f64 = 1e-9;

/// The horizon for a shape ending at `end` seconds, in cycles of `dt`.
pub fn horizon(end: f64, dt: f64) -> Result<usize, SampleError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SampleError::Dt(dt));
    }
    let cycles = ((1.25 * end + 1.0) / dt).ceil().max(20.0);
    if cycles.is_nan() || cycles > MAX_CYCLES {
        return Err(SampleError::TooLong { seconds: end, dt, cycles });
    }
    Ok(cycles as usize)
}

/// The one-pair set of the step response `step` (`H((k+1)·dt)`) from
/// `input` to `output`, named `name`, with `provenance` (its steps receive
/// the conditioning's).
pub fn step_set(
    name: &str,
    step: Vec<f64>,
    input: Channel,
    output: Channel,
    dt: f64,
    provenance: Provenance,
) -> Result<SignatureSet, SampleError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SampleError::Dt(dt));
    }
    let opts = ConditionOptions { tol: AUTHORED_TOL, ..ConditionOptions::default() };
    let c = condition(dt, &[input], &[output], vec![SampledPair { input: 0, output: 0, step }], &opts)?;
    Ok(c.into_set(name, provenance))
}

/// The cycles an edit of pair `pair` reads its step response over: its span
/// (the taps, or with a modal tail the tail's span too) and a quarter more,
/// at least 10 cycles more (module doc), at most [`MAX_CYCLES`].
pub fn edit_horizon(set: &SignatureSet, pair: &str) -> Result<usize, SampleError> {
    let s = find(set, pair)?;
    let span = set.span(s);
    let n = span + (span / 4).max(10);
    if n as f64 > MAX_CYCLES {
        return Err(SampleError::TooLong { seconds: n as f64 * set.dt, dt: set.dt, cycles: n as f64 });
    }
    Ok(n)
}

/// `set` with pair `pair` scaled by `c` exactly: its taps and, if it has
/// one, its modal tail row (module doc); `line` is recorded in the provenance.
pub fn scale_pair(set: &SignatureSet, pair: &str, c: f64, line: String) -> Result<SignatureSet, SampleError> {
    let s = find(set, pair)?;
    let (input, output) = (s.input, s.output);
    let mut out = set.clone();
    let scaled = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x *= c);
    if let Some(sig) = out.signatures.iter_mut().find(|x| (x.input, x.output) == (input, output)) {
        scaled(&mut sig.taps);
    }
    if let Some(r) =
        out.tail.as_mut().and_then(|t| t.rows.iter_mut().find(|r| (r.input, r.output) == (input, output)))
    {
        scaled(&mut r.c);
        out.provenance.steps.push(format!("{line} (exact: the taps and the modal tail's row × {c})"));
    } else {
        out.provenance.steps.push(format!("{line} (exact: the taps × {c})"));
    }
    Ok(out)
}

/// The pair's step response `H((k+1)·dt)` over `n` cycles (held or growing
/// after its kernel as the engine holds it).
///
/// Refused for a pair whose modal tail never settles (module doc): the
/// response read is for an edit, which would have to cut it.
pub fn pair_step(set: &SignatureSet, pair: &str, n: usize) -> Result<Vec<f64>, SampleError> {
    let s = find(set, pair)?;
    if !convo_signatures::tail::settles(set, s) {
        return Err(SampleError::TailNeverSettles { pair: pair.to_string() });
    }
    let mut h = set.step_response(s, n.saturating_sub(s.taps.len()));
    h.truncate(n);
    Ok(h)
}

fn find<'a>(set: &'a SignatureSet, pair: &str) -> Result<&'a convo_signatures::Signature, SampleError> {
    pair.split_once("->").and_then(|(i, o)| set.find(i.trim(), o.trim())).ok_or_else(|| {
        SampleError::UnknownPair {
            set: set.name.clone(),
            pair: pair.to_string(),
            valid: set.signatures.iter().map(|s| set.pair_name(s)).collect::<Vec<_>>().join(", "),
        }
    })
}

/// `set` with the pair `pair` replaced by the step response `step`
/// (module doc); `step_line` is recorded in the provenance.
pub fn replace_pair(
    set: &SignatureSet,
    pair: &str,
    step: Vec<f64>,
    step_line: String,
) -> Result<SignatureSet, SampleError> {
    let s = find(set, pair)?;
    let (input, output) = (set.inputs[s.input].clone(), set.outputs[s.output].clone());
    let held = set.output_order[s.output];
    let tol = set.provenance.tolerance.unwrap_or(AUTHORED_TOL);
    let free = ConditionOptions { tol, ..ConditionOptions::default() };
    let one = |opts: &ConditionOptions| {
        condition(
            set.dt,
            std::slice::from_ref(&input),
            std::slice::from_ref(&output),
            vec![SampledPair { input: 0, output: 0, step: step.clone() }],
            opts,
        )
    };
    let natural = one(&free)?.output_order[0];
    if natural > held {
        return Err(SampleError::Order {
            pair: pair.to_string(),
            output: output.name,
            needed: natural,
            held,
        });
    }
    let c = one(&ConditionOptions { order_override: vec![(0, held)], ..free })?;
    let mut out = set.clone();
    let index = set.signatures.iter().position(|x| std::ptr::eq(x, s)).expect("found in the set");
    // An identically zero response keeps the pair as one zero tap (the set's
    // way of removing a pair's effect while keeping the pair).
    out.signatures[index].taps = c.signatures.into_iter().next().map_or(vec![0.0], |sig| sig.taps);
    out.provenance.steps.push(step_line);
    // The new response is the whole pair: its modal tail row, if any, goes (module doc).
    if let Some(t) = out.tail.as_mut() {
        let before = t.rows.len();
        t.rows.retain(|r| (r.input, r.output) != (s.input, s.output));
        if t.rows.len() < before {
            out.provenance.steps.push(format!(
                "{pair}: its modal tail (the exact recursion of its slow modes) was materialized into FIR taps: read over {} cycles, to 1e-12 of its slowest decaying mode, then conditioned to tolerance {tol:e} (below); the tail row is dropped",
                step.len()
            ));
        }
        if t.rows.is_empty() {
            out.tail = None;
        }
    }
    out.provenance.steps.extend(c.steps.into_iter().map(|l| format!("{pair}: {l}")));
    out.provenance.warnings.extend(c.warnings);
    Ok(out)
}
