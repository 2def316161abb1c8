//! # Batch simulation through the real-time engine
//!
//! `convo simulate`: the input series is fed, one cycle at a time, through
//! [`convo_engine::Engine`] — the same engine and the same direct form the
//! real-time flight loop uses — with `respond` then `advance` each cycle
//! (Eqs. 4–5). Row `N` of the result is `G_N = Σ_{K ≤ N} F_K·w[N−K]` (Eq. 3),
//! the response at the end of cycle `N`, integrated `r` times for outputs of
//! integration order `r` (see the [`series`](crate::series) module for the
//! time convention).
//!
//! Inputs are finite (the reader refuses others); outputs that overflow f64
//! all the same (absurdly large inputs) are an error naming the row and the
//! output, never written as `inf`.
//!
//! [`simulate_stream`] is the run `convo simulate` makes: rows are read
//! from the input file, run and written a block at a time, so memory stays
//! that of one block whatever the length of the run; the file written is
//! held to the disk budget ([`convo_budget`]) as it grows. By
//! [`Method::BlockFft`] (the default of `convo simulate`) each block is
//! convolved by FFT ([`convo_engine::batch::BlockConvolver`]: overlap-add,
//! one transform per input and per output per block of about four kernel
//! lengths), the same outputs to rounding and far faster for long kernels;
//! by [`Method::Engine`] (`--engine`) row by row through the real-time
//! engine, bit for bit what `convo fly` computes. [`simulate_with`] is the
//! same on a record in memory.
//!
//! **Modal tails.** A set with a modal tail (`convo_engine::tail`) is
//! simulated exactly by both methods: the engine and the block convolver
//! run the tail's recursion beside the FIR heads (`convo_engine::bank`), its
//! state carried from block to block (memory `n·m` numbers whatever the
//! record's length).
//!
//! [`simulate_totals`] is the same run on totals: the inputs as read by
//! [`series::read_input_totals`](crate::series::read_input_totals) (trims
//! already subtracted) and the outputs returned with their trims added — the
//! response is linear in the perturbations, the trims only shift the signals.

use crate::series::{InputRows, InputSeries, OutputSeries};
use crate::SignatureSet;
use convo_engine::{Engine, SpecError};

/// Why a simulation cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error("the input series has {got} inputs per row but set {set} has {expected}")]
    InputCount { set: String, got: usize, expected: usize },
    #[error("the input series has dt = {got} s but set {set} has dt = {expected} s; resample the inputs to the set's cycle")]
    Dt { set: String, got: f64, expected: f64 },
    #[error(
        "output {output} of set {set} overflows f64 at cycle {row} (it is {value}): the inputs are \
         too large; check that they are in the set's units, and scale them down"
    )]
    NonFinite { set: String, row: usize, output: String, value: f64 },
    #[error(transparent)]
    Input(#[from] crate::CsvError),
    #[error("cannot write the outputs")]
    Write(#[source] std::io::Error),
    #[error("the outputs cannot be written")]
    Budget(#[source] convo_budget::BudgetError),
    #[error("set {set} cannot make an engine: {source}")]
    Spec {
        set: String,
        #[source]
        source: SpecError,
    },
}

/// How a batch run computes the convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The real-time engine, cycle by cycle (bit for bit what `convo fly` computes).
    Engine,
    /// Block FFT, overlap-add in blocks of about four kernel lengths (the same to rounding).
    BlockFft,
}

/// The real-time engine of `set`.
fn engine(set: &SignatureSet) -> Result<Engine, SimulateError> {
    Engine::new(&set.engine_spec()).map_err(|source| SimulateError::Spec { set: set.name.clone(), source })
}

/// Runs `inputs` through the set's engine from trim; one output row per input row.
pub fn simulate(set: &SignatureSet, inputs: &InputSeries) -> Result<OutputSeries, SimulateError> {
    simulate_with(set, inputs, Method::Engine)
}

/// [`simulate`] by the given method.
pub fn simulate_with(
    set: &SignatureSet,
    inputs: &InputSeries,
    method: Method,
) -> Result<OutputSeries, SimulateError> {
    if inputs.n_inputs != set.inputs.len() {
        return Err(SimulateError::InputCount {
            set: set.name.clone(),
            got: inputs.n_inputs,
            expected: set.inputs.len(),
        });
    }
    if (inputs.dt - set.dt).abs() > 1e-9 * set.dt {
        return Err(SimulateError::Dt { set: set.name.clone(), got: inputs.dt, expected: set.dt });
    }
    let spec_error = |source| SimulateError::Spec { set: set.name.clone(), source };
    let p = set.outputs.len();
    let values = match method {
        Method::Engine => {
            let mut engine = engine(set)?;
            let mut values = vec![0.0; inputs.len() * p];
            for (n, out) in values.chunks_exact_mut(p.max(1)).enumerate().take(inputs.len()) {
                engine.respond(inputs.row(n), &mut out[..p]);
                engine.advance();
            }
            values
        }
        Method::BlockFft if inputs.n_inputs == 0 => vec![0.0; inputs.len() * p],
        Method::BlockFft => {
            let kernels = convo_engine::Kernels::new(&set.engine_spec()).map_err(spec_error)?;
            let rows = inputs.len() * inputs.n_inputs;
            convo_engine::batch::convolve(&kernels, &inputs.values[..rows])
        }
    };
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(SimulateError::NonFinite {
            set: set.name.clone(),
            row: k / p,
            output: set.outputs[k % p].name.clone(),
            value: values[k],
        });
    }
    Ok(OutputSeries {
        dt: set.dt,
        t0: inputs.t0,
        names: set.outputs.iter().map(|c| c.name.clone()).collect(),
        values,
    })
}

/// [`simulate`] with the outputs as totals: each output's trim added. The
/// inputs are perturbations, as [`crate::series::read_input_totals`] returns
/// them from a file of totals.
pub fn simulate_totals(set: &SignatureSet, inputs: &InputSeries) -> Result<OutputSeries, SimulateError> {
    simulate_totals_with(set, inputs, Method::Engine)
}

/// [`simulate_totals`] by the given method.
pub fn simulate_totals_with(
    set: &SignatureSet,
    inputs: &InputSeries,
    method: Method,
) -> Result<OutputSeries, SimulateError> {
    let mut out = simulate_with(set, inputs, method)?;
    out.add_trims(&set.outputs);
    Ok(out)
}

/// Streams `rows` through the set's kernels into `out` as `OUT.csv` (the
/// `series` module's layout; with `totals` each output's trim added), a
/// block at a time (by `method`: one row through the engine, or one FFT
/// block); returns the number of rows. An output that overflows f64 stops
/// the run with [`SimulateError::NonFinite`] before its row is written; the
/// bytes written are held to the disk budget.
pub fn simulate_stream<R: std::io::Read>(
    set: &SignatureSet,
    rows: &mut InputRows<R>,
    totals: bool,
    method: Method,
    out: &mut dyn std::io::Write,
) -> Result<usize, SimulateError> {
    /// What runs the blocks: the real-time engine row by row, or block FFT.
    enum Runner {
        Engine(Box<Engine>),
        Fft(Box<convo_engine::batch::BlockConvolver>),
    }
    let spec_error = |source| SimulateError::Spec { set: set.name.clone(), source };
    let (m, p) = (set.inputs.len(), set.outputs.len());
    let mut runner = match method {
        Method::BlockFft if m > 0 => {
            let kernels = convo_engine::Kernels::new(&set.engine_spec()).map_err(spec_error)?;
            Runner::Fft(Box::new(convo_engine::batch::BlockConvolver::new(&kernels, None)))
        }
        _ => Runner::Engine(Box::new(engine(set)?)),
    };
    let trims: Vec<f64> = set.outputs.iter().map(|c| if totals { c.trim } else { 0.0 }).collect();
    let names = set.outputs.iter().map(|c| c.name.as_str());
    let header = crate::csv_cell::header_line(std::iter::once("t").chain(names));
    out.write_all(header.as_bytes()).map_err(SimulateError::Write)?;
    let disk_limit = convo_budget::Resource::Disk.limit();
    let mut written = header.len() as u64;
    let mut line = String::with_capacity(25 * (p + 1));
    let block = match &runner {
        Runner::Fft(c) => c.block_len(),
        Runner::Engine(_) => 1,
    };
    let (mut input, mut output) = (vec![0.0; m], vec![0.0; p]);
    let (mut block_in, mut block_out) = (Vec::with_capacity(block * m), Vec::with_capacity(block * p));
    let mut more = true;
    while more {
        // The next block of rows.
        let first = rows.rows();
        let mut count = 0;
        block_in.clear();
        block_out.clear();
        while count < block {
            if !rows.next_row(&mut input)? {
                more = false;
                break;
            }
            block_in.extend_from_slice(&input);
            count += 1;
        }
        match &mut runner {
            Runner::Fft(c) => c.push(&block_in, &mut block_out),
            Runner::Engine(e) => {
                for k in 0..count {
                    e.respond(&block_in[k * m..(k + 1) * m], &mut output);
                    e.advance();
                    block_out.extend_from_slice(&output);
                }
            }
        }
        for k in 0..count {
            let n = first + k;
            line.clear();
            let _ = std::fmt::Write::write_fmt(
                &mut line,
                format_args!("{:?}", crate::series::time_label(rows.t0(), set.dt, n)),
            );
            for (i, (v, trim)) in block_out[k * p..(k + 1) * p].iter().zip(&trims).enumerate() {
                let v = v + trim;
                if !v.is_finite() {
                    return Err(SimulateError::NonFinite {
                        set: set.name.clone(),
                        row: n,
                        output: set.outputs[i].name.clone(),
                        value: v,
                    });
                }
                let _ = std::fmt::Write::write_fmt(&mut line, format_args!(",{v:?}"));
            }
            line.push('\n');
            written += line.len() as u64;
            if written > disk_limit {
                return Err(SimulateError::Budget(
                    convo_budget::disk(format!("the outputs (at row {n})"), written, 1).unwrap_err(),
                ));
            }
            out.write_all(line.as_bytes()).map_err(SimulateError::Write)?;
        }
    }
    Ok(rows.rows())
}
