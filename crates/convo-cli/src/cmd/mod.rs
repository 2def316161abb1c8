//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod build;
pub mod convert;
pub mod cues;
pub mod demo;
pub mod edit;
pub mod experiment;
pub mod fit_tail;
pub mod fly;
pub mod import;
pub mod inspect;
pub mod library;
pub mod metrics;
pub mod plot;
pub mod shape;
pub mod simulate;
pub mod target;
pub mod turbulence;

/// What every subcommand returns.
pub type Result = std::result::Result<(), Box<dyn std::error::Error>>;

/// Parses `--order OUTPUT=R` arguments.
pub fn parse_orders(args: &[String]) -> std::result::Result<Vec<(String, u8)>, String> {
    args.iter()
        .map(|s| {
            let (name, r) = s.split_once('=').ok_or_else(|| format!("--order {s}: expected OUTPUT=R"))?;
            let r: u8 = r.parse().map_err(|_| format!("--order {s}: R must be 0, 1, 2 or 3"))?;
            Ok((name.to_string(), r))
        })
        .collect()
}

/// The conditioning options `build` and `import` share (module doc of
/// `convo_signatures::condition`): flattened into both.
#[derive(clap::Args)]
pub struct Conditioning {
    /// Settling tolerance, relative to each pair's peak step response.
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// Kernel length cap, s; for a model also the horizon over which modes are judged.
    #[arg(long, default_value_t = 600.0)]
    pub max_length: f64,
    /// Force an output's integration order: OUTPUT=R (repeatable).
    #[arg(long = "order", value_name = "OUTPUT=R")]
    pub order: Vec<String>,
    /// Forced decay: raised-cosine taper over the last SECONDS of every cut signature.
    #[arg(long, value_name = "SECONDS")]
    pub taper: Option<f64>,
}

impl Conditioning {
    /// The `--order` overrides, parsed.
    pub fn order_override(&self) -> std::result::Result<Vec<(String, u8)>, String> {
        parse_orders(&self.order)
    }

    /// The `--taper` window as the conditioning's taper.
    pub fn taper(&self) -> Option<convo_signatures::condition::Taper> {
        self.taper.map(|window_s| convo_signatures::condition::Taper::RaisedCosine { window_s })
    }
}

/// The warnings of a build or import: every line with `verbose`, else the
/// one-line summary of `convo_signatures::cuts` (the lines stay in the
/// set's provenance).
pub fn print_warnings(
    set: &convo_signatures::SignatureSet,
    reports: &[convo_signatures::condition::PairReport],
    warnings: &[String],
    tol: f64,
    verbose: bool,
) {
    if verbose {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    } else if let Some(line) = convo_signatures::cuts::summary(set, reports, warnings.len(), tol) {
        eprintln!("warning: {line}");
    }
}

/// Refuses the output `output` (given by `option`) before anything is done
/// when it is, is inside or holds one of `inputs` (option, path): by
/// canonical path and inode (`convo_files::Inputs`).
pub fn refuse_inputs(option: &str, output: &std::path::Path, inputs: &[(&str, &std::path::Path)]) -> Result {
    let mut list = convo_files::Inputs::new();
    for (o, p) in inputs {
        list.add(o, p);
    }
    list.check(option, output)?;
    Ok(())
}

/// Saves a freshly made set to `output` and says what was written.
pub fn save_new_set(set: &convo_signatures::SignatureSet, output: &std::path::Path) -> Result {
    convo_signatures::io::save(set, output)?;
    let bytes: u64 = std::fs::read_dir(output)
        .map(|d| d.filter_map(|e| e.ok()?.metadata().ok()).map(|m| m.len()).sum())
        .unwrap_or(0);
    eprintln!(
        "wrote {}: {} pairs, {} inputs, {} outputs, dt {} s, {} taps in all, {:.1} MB on disk",
        output.display(),
        set.signatures.len(),
        set.inputs.len(),
        set.outputs.len(),
        set.dt,
        set.signatures.iter().map(|s| s.taps.len()).sum::<usize>(),
        bytes as f64 / 1e6
    );
    Ok(())
}
