//! The build of a set held as FIR heads plus an exact modal tail
//! (`--tail auto`, the default): every part ([`crate::build`]) is judged
//! without snapping ([`crate::modes::judge_for_tail`]), its exact kernels
//! `w[k] = C·Φ^k·Γ` (`w[0] = D + C·Γ`) are sampled over the whole horizon
//! `N_h = ⌊max_length_s / dt⌋`, split by [`crate::modal`], the heads
//! truncated by `convo_signatures::condition::condition_heads` (the output
//! rule of `--tol`), the parts' slow blocks concatenated block-diagonally
//! into one `convo_engine::ModalTail` (its rows per pair), and the result
//! measured: `E_ij = Σ_{k<N_h} |w[k] − h[k] − c_ij·a^(k−1)·b_j| / P_H`, the
//! largest output error over the horizon for an input of unit magnitude
//! relative to the pair's peak step response, recomputed from the assembled
//! tail by its own recursion.

use crate::build::{check_scale, Built, Part, MAX_SAMPLES};
use crate::error::ModelError;
use crate::modal::{head_floor, plan, ExactPair, SplitInput};
use crate::modes::{format_eigenvalue, judge_for_tail};
use crate::sampling::{present_pairs, Sampler};
use convo_engine::{ModalTail, TailRow};
use convo_signatures::condition::{condition_heads, ConditionOptions, HeadPair};
use convo_signatures::{Channel, Provenance};
use nalgebra::DMatrix;

/// One part's share of the set.
struct Share {
    plan: crate::modal::PartTail,
    /// Set input, set output and block output of each pair, with its exact kernel.
    pairs: Vec<(usize, usize, usize, Vec<f64>)>,
    /// The part's set inputs.
    inputs: Vec<usize>,
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn build_tailed(
    name: &str,
    inputs: &[Channel],
    outputs: &[Channel],
    parts: &[Part],
    dt: f64,
    default_source: &str,
    opts: &crate::BuildOptions,
) -> Result<Built, ModelError> {
    if !opts.order_override.is_empty() || opts.taper.is_some() {
        return Err(ModelError::Option(
            "--order and --taper apply to FIR-only builds: with a modal tail every output is of order 0 \
             (integrators are poles at one) and nothing is cut; add --tail none to use them"
                .to_string(),
        ));
    }
    let horizon_s = opts.max_length_s;
    let cycles = ((horizon_s / dt) * (1.0 + 1e-12)).floor().max(1.0);
    if cycles > MAX_SAMPLES as f64 {
        return Err(ModelError::Option(format!(
            "{}: at dt = {dt} s the {horizon_s} s horizon is {cycles:.3e} cycles, more than convo samples per pair \
             ({MAX_SAMPLES}); give a longer --dt, or a shorter --max-length",
            parts.first().map_or(name, |p| p.label.as_str())
        )));
    }
    let nh = cycles as usize;
    let mut steps = Vec::new();
    let mut absent = Vec::new();
    let mut shares = Vec::new();
    let mut sampled = 0u64;
    for part in parts {
        check_scale(part, part.a, part.b, dt)?;
        let eigenvalues = judge_for_tail(part.a, horizon_s, &part.label)?;
        if !eigenvalues.is_empty() {
            let list: Vec<String> = eigenvalues.iter().map(|&l| format_eigenvalue(l)).collect();
            steps.push(format!(
                "mode analysis of {} over the {horizon_s} s horizon: eigenvalues {} (none snapped: slow and \
                 near-zero modes are held exactly by the modal tail)",
                part.label,
                list.join(", ")
            ));
        }
        let present = present_pairs(part.a, part.b, part.c, part.d);
        let part_pairs = present.iter().flatten().filter(|&&p| p).count() as u64;
        // The exact kernels, the heads and the tails: three numbers per cycle per pair.
        sampled =
            (nh as u64).checked_mul(3 * part_pairs).and_then(|s| sampled.checked_add(s)).unwrap_or(u64::MAX);
        convo_budget::bytes(
            format!("{}: the exact kernels over the horizon ({sampled} numbers at dt = {dt} s)", part.label),
            convo_budget::Resource::Memory,
            sampled,
            8,
        )
        .map_err(ModelError::Budget)?;
        let sampler = Sampler::new(part.a, part.b, part.c, part.d, dt);
        let m = part.inputs.len();
        let mut exact = Vec::new();
        let mut peaks = Vec::new();
        let mut delta = DMatrix::zeros(part.a.nrows(), m);
        let mut k0 = 1;
        let mut reach = vec![0.0; part.a.nrows()];
        for k in 0..m {
            let (first, d) = sampler.first_increment(k, part.delay_s);
            k0 = first;
            delta.column_mut(k).copy_from_slice(&d);
            let rows: Vec<usize> = (0..part.outputs.len()).filter(|&i| present[i][k]).collect();
            for i in (0..part.outputs.len()).filter(|&i| !present[i][k]) {
                absent.push(format!("{}->{}", inputs[part.inputs[k]].name, outputs[part.outputs[i]].name));
            }
            for (&i, w) in rows.iter().zip(sampler.kernels(k, &rows, nh, part.delay_s, &mut reach)) {
                if w.iter().all(|&v| v == 0.0) {
                    absent
                        .push(format!("{}->{}", inputs[part.inputs[k]].name, outputs[part.outputs[i]].name));
                    continue;
                }
                let mut h = 0.0f64;
                peaks.push(w.iter().fold(0.0f64, |p, v| {
                    h += v;
                    p.max(h.abs())
                }));
                exact.push(ExactPair { input: k, output: i, w });
            }
        }
        steps.push(format!(
            "exact kernels of {}: zero-order hold by the matrix exponential of [[A, B], [0, 0]]·dt (dt = {dt} s){}, \
             w[0] = D + C·Γ, w[k] = C·Φ^k·Γ, {nh} cycles ({horizon_s} s) per pair",
            part.label,
            if part.delay_s > 0.0 { format!(", pure delay {} s", part.delay_s) } else { String::new() },
        ));
        // States in units of their own increments (powers of two, exact): the
        // Schur basis then mixes numbers of one size, and a small rate is not
        // buried in the rounding of an altitude.
        let scale: Vec<f64> = reach
            .iter()
            .map(|&r| if r > 0.0 && r.is_finite() { 2f64.powi(r.log2().round() as i32) } else { 1.0 })
            .collect();
        let phi = DMatrix::from_fn(part.a.nrows(), part.a.nrows(), |r, q| {
            sampler.phi()[(r, q)] * scale[q] / scale[r]
        });
        let c = DMatrix::from_fn(part.c.nrows(), part.c.ncols(), |r, q| part.c[(r, q)] * scale[q]);
        let delta = DMatrix::from_fn(delta.nrows(), m, |r, q| delta[(r, q)] / scale[r]);
        let input = SplitInput {
            label: &part.label,
            phi: &phi,
            c: &c,
            delta: &delta,
            k0,
            pairs: &exact,
            peaks: &peaks,
            tol: opts.tol,
        };
        let plan = plan(&input)?;
        steps.extend(plan.notes.iter().cloned());
        let pairs = exact
            .into_iter()
            .map(|p| (part.inputs[p.input], part.outputs[p.output], p.output, p.w))
            .collect::<Vec<_>>();
        shares.push((Share { plan, pairs, inputs: part.inputs.clone() }, peaks));
    }
    if !absent.is_empty() {
        steps.push(format!(
            "pairs absent (step response identically zero through B, A, C, D): {}",
            absent.join(", ")
        ));
    }

    // The set's tail: the parts' slow blocks block-diagonally, one row per pair that sees it.
    let n: usize = shares.iter().map(|(s, _)| s.plan.a.nrows()).sum();
    let m = inputs.len();
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n * m];
    let mut rows = Vec::new();
    let mut heads = Vec::new();
    let mut exact = Vec::new();
    let mut offset = 0;
    for (share, peaks) in &mut shares {
        let p = &mut share.plan;
        let s = p.a.nrows();
        for r in 0..s {
            for col in 0..s {
                a[(offset + r) * n + offset + col] = p.a[(r, col)];
            }
            for (k, &j) in share.inputs.iter().enumerate() {
                b[(offset + r) * m + j] = p.b[(r, k)];
            }
        }
        for (idx, (j, i, block_output, w)) in share.pairs.iter().enumerate() {
            let head = std::mem::take(&mut p.heads[idx]);
            let tail: Vec<f64> = w.iter().zip(&head).map(|(w, h)| w - h).collect();
            let floor = head_floor(w, &tail);
            heads.push(HeadPair { input: *j, output: *i, head, floor, peak: peaks[idx] });
            exact.push((*j, *i, w.as_slice(), peaks[idx]));
            if p.has_row[idx] {
                let mut c = vec![0.0; n];
                c[offset..offset + s]
                    .iter_mut()
                    .zip(p.c.row(*block_output).iter())
                    .for_each(|(x, y)| *x = *y);
                rows.push(TailRow { input: *j, output: *i, c });
            }
        }
        offset += s;
    }
    let tail = ModalTail { n_states: n, a, b, rows };
    let copts =
        ConditionOptions { tol: opts.tol, max_length_s: horizon_s, order_override: vec![], taper: None };
    let conditioned = condition_heads(dt, inputs, outputs, heads, &copts)
        .map_err(|e| ModelError::Condition { origin: default_source.to_string(), cause: e })?;

    // Exactness: head + tail against the exact kernel over the whole horizon.
    let mut worst = (0.0f64, String::new());
    for (sig, &(j, i, w, peak)) in conditioned.signatures.iter().zip(&exact) {
        let row = tail.rows.iter().find(|r| r.input == j && r.output == i);
        let mut err = 0.0;
        tail_kernel(&tail, j, row, nh, |k, t| {
            err += (w[k] - sig.taps.get(k).copied().unwrap_or(0.0) - t).abs();
        });
        let err = err / peak;
        if err >= worst.0 {
            worst = (err, format!("{}->{}", inputs[j].name, outputs[i].name));
        }
    }
    let taps: Vec<usize> = conditioned.signatures.iter().map(|s| s.taps.len()).collect();
    let cost =
        taps.iter().sum::<usize>() + if tail.rows.is_empty() { 0 } else { m * n * n + tail.rows.len() * n };
    let summary = format!(
        "modal tail: {n} state(s) read by {} pair(s); FIR heads {}–{} taps ({} in all); {cost} multiply-adds per \
         cycle; measured error ≤ {:.1e} of each pair's peak step response over the {horizon_s} s horizon \
         (largest {})",
        tail.rows.len(),
        taps.iter().min().unwrap_or(&0),
        taps.iter().max().unwrap_or(&0),
        taps.iter().sum::<usize>(),
        worst.0,
        if worst.1.is_empty() { "-" } else { &worst.1 }
    );
    steps.push(format!(
        "exactness: head + tail against the exact kernel over the {horizon_s} s horizon ({nh} cycles): the largest \
         Σ_k |w[k] − h[k] − tail[k]| relative to the pair's peak step response (the output error bound for any \
         input of unit magnitude) is {:.3e} ({}); {summary}",
        worst.0,
        if worst.1.is_empty() { "-" } else { &worst.1 }
    ));
    let warnings = conditioned.warnings.clone();
    let reports = conditioned.reports.clone();
    let source = if opts.source.is_empty() { default_source.to_string() } else { opts.source.clone() };
    let provenance = Provenance { steps, ..Provenance::made_now(source) };
    let mut set = conditioned.into_set(name, provenance);
    set.tail = (n > 0 && !tail.rows.is_empty()).then_some(tail);
    Ok(Built { set, warnings, reports, summary: Some(summary) })
}

/// Calls `each(k, t[k])` for `k < len` with `t[k] = [k ≥ 1]·c·a^(k−1)·b_j` of
/// the row (zero without one): the assembled tail's own recursion.
fn tail_kernel(
    tail: &ModalTail,
    j: usize,
    row: Option<&TailRow>,
    len: usize,
    mut each: impl FnMut(usize, f64),
) {
    let n = tail.n_states;
    let Some(row) = row.filter(|_| n > 0) else {
        (0..len).for_each(|k| each(k, 0.0));
        return;
    };
    let m = tail.b.len() / n;
    let mut z: Vec<f64> = (0..n).map(|r| tail.b[r * m + j]).collect();
    let mut next = vec![0.0; n];
    each(0, 0.0);
    for k in 1..len {
        each(k, row.c.iter().zip(&z).map(|(c, x)| c * x).sum());
        for (r, nz) in next.iter_mut().enumerate() {
            *nz = tail.a[r * n..(r + 1) * n].iter().zip(&z).map(|(a, x)| a * x).sum();
        }
        std::mem::swap(&mut z, &mut next);
    }
}
