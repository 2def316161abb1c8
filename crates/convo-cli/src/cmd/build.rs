//! `convo build MODEL --dt DT -o SET`: motion signatures from a vehicle model.

use convo_models::{build_model, read_model_file, BuildOptions, TailChoice};
use std::path::PathBuf;

#[derive(clap::Args)]
// A negative number is a value (refused by name by the library), not an unknown flag.
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// The model file: state space, transfer functions or stability derivatives (JSON or TOML).
    model: PathBuf,
    /// Program cycle, s (default: the model file's `dt`).
    #[arg(long)]
    dt: Option<f64>,
    #[command(flatten)]
    conditioning: super::Conditioning,
    /// How the slow modes are held: `auto`, FIR heads plus an exact modal tail (every output of
    /// order 0, nothing snapped or cut); `none`, FIR kernels alone (integrated outputs, near-zero
    /// modes snapped, slow modes cut with warnings; kernels to edit by hand).
    /// (Default `auto`; `none` when --order or --taper is given, which apply to FIR-only builds.)
    #[arg(long, value_enum)]
    tail: Option<Tail>,
    /// The set folder to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Print every warning (each cut pair, each snapped mode), not only the summary line.
    #[arg(short, long)]
    verbose: bool,
}

/// `--tail`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Tail {
    Auto,
    None,
}

pub fn run(a: Args) -> super::Result {
    super::refuse_inputs("-o", &a.output, &[("MODEL", &a.model)])?;
    convo_signatures::io::check_output(&a.output)?;
    let model = read_model_file(&a.model)?;
    let opts = BuildOptions {
        dt: a.dt,
        tol: a.conditioning.tol,
        max_length_s: a.conditioning.max_length,
        source: String::new(),
        order_override: a.conditioning.order_override()?,
        taper: a.conditioning.taper(),
        tail: match a.tail {
            Some(Tail::Auto) => TailChoice::Auto,
            None if a.conditioning.order.is_empty() && a.conditioning.taper.is_none() => TailChoice::Auto,
            Some(Tail::None) | None => TailChoice::None,
        },
    };
    let built = build_model(&model, &opts)?;
    if let Some(summary) = &built.summary {
        eprintln!("{summary}");
    }
    super::print_warnings(&built.set, &built.reports, &built.warnings, a.conditioning.tol, a.verbose);
    super::save_new_set(&built.set, &a.output)
}
