//! `convo fit-tail SET --tol X --beyond model|data -o SET2`: a fitted modal
//! tail for a set's FIR pairs that come without a model (imported, drawn,
//! edited), within the tolerance, its error reported
//! (`convo_signatures::fit_tail`).

use convo_signatures::fit_tail::{fit_tail, Beyond, FitOptions, DEFAULT_MAX_ORDER};
use convo_signatures::io;
use std::path::PathBuf;

/// What a fitted pair means past its sampled data.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum BeyondArg {
    /// The fitted model's extrapolation: its modes go on decaying (a pole at one keeps its constant).
    Model,
    /// The FIR kernel's end: the fit must also match the kernel's zero after its last tap, over --horizon.
    Data,
}

#[derive(clap::Args)]
// A negative number is a value (refused by name by the library), not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// The set folder to read (FIR-only: imported, drawn or edited).
    set: PathBuf,
    /// Largest step-response error of a fitted pair, as a fraction of its step-response range.
    #[arg(long)]
    tol: f64,
    /// What a fitted pair means past its data: `model` (the fit's extrapolation) or `data` (the FIR kernel's end).
    #[arg(long, value_enum)]
    beyond: BeyondArg,
    /// With --beyond data: how far the fit is checked against the ended kernel, s (default: the set's --max-length, else 600).
    #[arg(long)]
    horizon: Option<f64>,
    /// Highest order (states of the tail) tried.
    #[arg(long, default_value_t = DEFAULT_MAX_ORDER)]
    max_order: usize,
    /// Only these pairs, IN->OUT,… (each must fit, else an error); default: every pair, those that cannot staying FIR.
    #[arg(long, value_delimiter = ',')]
    pairs: Vec<String>,
    /// The set folder to write (not SET itself).
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(a: Args) -> super::Result {
    super::refuse_inputs("-o", &a.output, &[("SET", a.set.as_path())])?;
    io::check_output(&a.output)?;
    let loaded = io::load_with_notes(&a.set)?;
    for n in &loaded.notes {
        eprintln!("note: {n}");
    }
    let set = loaded.set;
    let beyond = match a.beyond {
        BeyondArg::Model => Beyond::Model,
        BeyondArg::Data => Beyond::Data,
    };
    if matches!(a.beyond, BeyondArg::Model) && a.horizon.is_some() {
        return Err(
            "--horizon applies to --beyond data (with --beyond model the fit is measured over the data)"
                .into(),
        );
    }
    let horizon_s = a.horizon.unwrap_or(set.provenance.max_length_s.unwrap_or(600.0));
    let opts = FitOptions { tol: a.tol, max_order: a.max_order, beyond, horizon_s, pairs: a.pairs };
    let fitted = fit_tail(&set, &opts)?;
    for p in &fitted.pairs {
        eprintln!("{}", p.note);
    }
    for o in &fitted.outputs {
        eprintln!(
            "output {}: max abs step-response error {:.3e}, {:.3e} of its range {:.3e}",
            o.output,
            o.max_abs,
            if o.range > 0.0 { o.max_abs / o.range } else { 0.0 },
            o.range
        );
    }
    for w in &fitted.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!("{}", fitted.summary);
    super::save_new_set(&fitted.set, &a.output)
}
