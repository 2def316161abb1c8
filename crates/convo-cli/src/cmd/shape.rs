//! `convo shape adverse|segments|edit`: author a signature — the adverse
//! response by its features, a list of constant-jerk segments, or an edit of
//! an existing pair — and write it as a set, or add it to a library as a
//! configuration that overrides only that pair (see `convo_authoring`).

use convo_authoring::adverse::Adverse;
use convo_authoring::edit;
use convo_authoring::jerk::{parse_segment, JerkShape};
use convo_authoring::sampled::{edit_horizon, horizon, pair_step, replace_pair, scale_pair, step_set};
use convo_signatures::library::{Library, Pick};
use convo_signatures::{io, Channel, Provenance, SignatureSet};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// The adverse (wrong-way) response by its features: onset, duration, magnitude, final, rise.
    #[command(allow_negative_numbers = true)]
    Adverse {
        #[command(flatten)]
        pair: PairArgs,
        /// Onset t_o: time of the largest wrong-way acceleration, s.
        #[arg(long)]
        onset: f64,
        /// Duration t_d: time at which the acceleration turns positive (the wrong-way velocity peaks), s.
        #[arg(long)]
        duration: f64,
        /// Magnitude M >= 0: the peak wrong-way value, reached at t_d (output unit per input unit).
        #[arg(long)]
        magnitude: f64,
        /// Final value V (output unit per input unit).
        #[arg(long = "final")]
        final_value: f64,
        /// Rise t_r: from t_d to the final value, reached with zero acceleration, s.
        #[arg(long)]
        rise: f64,
        #[command(flatten)]
        to: Target,
    },
    /// A step response made of constant-jerk segments, starting at rest.
    #[command(allow_negative_numbers = true)]
    Segments {
        #[command(flatten)]
        pair: PairArgs,
        /// A segment DURATION:JERK (s : output unit per input unit per s³), in order (repeatable).
        #[arg(long = "segment", value_name = "DURATION:JERK", required = true)]
        segments: Vec<String>,
        #[command(flatten)]
        to: Target,
    },
    /// Edit one pair of a set (or of a library's configuration): scale, stretch, delay, blend, splice, smooth.
    #[command(allow_negative_numbers = true)]
    Edit {
        /// A set folder, or a library folder (with --config).
        source: PathBuf,
        /// The configuration of a library to edit (default baseline).
        #[arg(long, default_value = "baseline")]
        config: String,
        /// The pair to edit, IN->OUT.
        #[arg(long)]
        pair: String,
        /// Multiply the step response by C.
        #[arg(long, value_name = "C")]
        scale: Option<f64>,
        /// Stretch time by F (every feature time × F).
        #[arg(long, value_name = "F")]
        stretch: Option<f64>,
        /// Delay by S seconds.
        #[arg(long, value_name = "S")]
        delay: Option<f64>,
        /// Blend with the same pair of SET: (1 − W)·this + W·other.
        #[arg(long, value_name = "W", requires = "with")]
        blend: Option<f64>,
        /// Splice this pair (the head) onto the same pair of --with (the tail) at T_S seconds.
        #[arg(long, value_name = "T_S", requires = "with")]
        splice: Option<f64>,
        /// The splice's cross-fade window, s.
        #[arg(long, default_value_t = 0.2)]
        window: f64,
        /// Smooth with a moving average over S seconds (applied twice).
        #[arg(long, value_name = "S")]
        smooth: Option<f64>,
        /// The other set of --blend and --splice (a set folder).
        #[arg(long, value_name = "SET")]
        with: Option<PathBuf>,
        #[command(flatten)]
        to: Target,
    },
}

/// The pair a new shape is for.
#[derive(clap::Args)]
struct PairArgs {
    /// Input channel name (e.g. lat_stick).
    #[arg(long)]
    input: String,
    /// Output channel name (e.g. v).
    #[arg(long)]
    output: String,
    /// Program cycle, s (with --library: default the baseline's).
    #[arg(long)]
    dt: Option<f64>,
    /// Output unit (with --library: default the baseline's).
    #[arg(long)]
    unit: Option<String>,
    /// Input unit (with --library: default the baseline's).
    #[arg(long)]
    input_unit: Option<String>,
}

/// Where the result goes.
#[derive(clap::Args)]
struct Target {
    /// The set folder to write.
    #[arg(short, long, required_unless_present = "library", conflicts_with = "library")]
    output_set: Option<PathBuf>,
    /// A library to add the result to, as a configuration overriding only this pair.
    #[arg(long, requires = "name")]
    library: Option<PathBuf>,
    /// The new configuration's name.
    #[arg(long)]
    name: Option<String>,
    /// The configuration's description (default: the shape's parameters).
    #[arg(long)]
    description: Option<String>,
}

pub fn run(a: Args) -> super::Result {
    match a.command {
        Command::Adverse { pair, onset, duration, magnitude, final_value, rise, to } => {
            let features = Adverse { onset, duration, magnitude, final_value, rise };
            let shape = features.shape()?;
            let line = format!(
                "shape adverse: {} (constant jerk: {})",
                features.describe("per unit input"),
                shape.describe()
            );
            write_shape(&shape, &pair, &to, line)
        }
        Command::Segments { pair, segments, to } => {
            let segs = segments.iter().map(|s| parse_segment(s)).collect::<Result<Vec<_>, _>>()?;
            let shape = JerkShape::new(segs)?;
            let line = format!("shape segments (duration s @ jerk): {}", shape.describe());
            write_shape(&shape, &pair, &to, line)
        }
        Command::Edit {
            source,
            config,
            pair,
            scale,
            stretch,
            delay,
            blend,
            splice,
            window,
            smooth,
            with,
            to,
        } => {
            let set = load(&source, &config)?;
            let s = set_pair(&set, &pair)?;
            let tailed = convo_signatures::tail::row(&set, s.input, s.output).is_some();
            let others =
                [stretch.is_some(), delay.is_some(), blend.is_some(), splice.is_some(), smooth.is_some()];
            if let (Some(c), true, false) = (scale, tailed, others.contains(&true)) {
                // Exact on a pair with a modal tail: its taps and its tail row (convo_authoring::sampled).
                edit::scale(&[], c)?;
                let line = format!("edit {pair} of {} ({config}): scale × {c}", source.display());
                let edited = scale_pair(&set, &pair, c, line.clone())?;
                return deliver(&edited, &pair, &to, &line);
            }
            // Over the pair's whole span, a modal tail's slow modes included (convo_authoring::sampled).
            let n = edit_horizon(&set, &pair)?;
            let h = pair_step(&set, &pair, n)?;
            let other = || -> Result<Vec<f64>, Box<dyn std::error::Error>> {
                let path = with.as_ref().expect("clap requires --with");
                let o = io::load(path)?;
                if (o.dt - set.dt).abs() > 1e-12 * set.dt {
                    return Err(format!(
                        "{}: dt {} s differs from {} s of {}",
                        path.display(),
                        o.dt,
                        set.dt,
                        source.display()
                    )
                    .into());
                }
                set_pair(&o, &pair)?;
                Ok(pair_step(&o, &pair, n.max(edit_horizon(&o, &pair)?))?)
            };
            let chosen = [
                scale.is_some(),
                stretch.is_some(),
                delay.is_some(),
                blend.is_some(),
                splice.is_some(),
                smooth.is_some(),
            ];
            if chosen.iter().filter(|c| **c).count() != 1 {
                return Err(
                    "give exactly one edit: --scale, --stretch, --delay, --blend, --splice or --smooth"
                        .into(),
                );
            }
            let (new, what) = if let Some(c) = scale {
                (edit::scale(&h, c)?, format!("scale × {c}"))
            } else if let Some(f) = stretch {
                (edit::stretch(&h, f)?, format!("time-stretch × {f}"))
            } else if let Some(d) = delay {
                (edit::delay(&h, set.dt, d)?, format!("delay {d} s"))
            } else if let Some(w) = blend {
                (
                    edit::blend(&h, &other()?, w)?,
                    format!("blend (1 − {w})·this + {w}·{}", with.as_ref().expect("required").display()),
                )
            } else if let Some(ts) = splice {
                (
                    edit::splice(&h, &other()?, set.dt, ts, window)?,
                    format!(
                        "splice this head onto the tail of {} at {ts} s over {window} s",
                        with.as_ref().expect("required").display()
                    ),
                )
            } else {
                let w = smooth.expect("one edit");
                (edit::smooth(&h, set.dt, w)?, format!("smooth: moving average over {w} s, twice"))
            };
            let line = format!("edit {pair} of {} ({config}): {what}", source.display());
            let edited = replace_pair(&set, &pair, new, line.clone())?;
            deliver(&edited, &pair, &to, &line)
        }
    }
}

fn load(path: &Path, config: &str) -> Result<SignatureSet, Box<dyn std::error::Error>> {
    if path.join(convo_signatures::library::LIBRARY_FILE).is_file() {
        return Ok(Library::open(path)?.resolve(config)?);
    }
    Ok(io::load(path)?)
}

fn set_pair<'a>(
    set: &'a SignatureSet,
    pair: &str,
) -> Result<&'a convo_signatures::Signature, Box<dyn std::error::Error>> {
    pair.split_once("->").and_then(|(i, o)| set.find(i.trim(), o.trim())).ok_or_else(|| {
        format!(
            "set {} has no pair {pair}; its pairs: {}",
            set.name,
            set.signatures.iter().map(|s| set.pair_name(s)).collect::<Vec<_>>().join(", ")
        )
        .into()
    })
}

/// Samples `shape` on the cycle and writes it (module doc).
fn write_shape(shape: &JerkShape, p: &PairArgs, to: &Target, line: String) -> super::Result {
    // With a library, the channels and dt default to the baseline's.
    let base = match &to.library {
        Some(dir) => Some(Library::open(dir)?.baseline),
        None => None,
    };
    let channel = |name: &str, unit: &Option<String>, side: &[Channel]| -> Result<Channel, String> {
        let from_base = base.as_ref().map(|_| side.iter().find(|c| c.name == name));
        match (from_base, unit) {
            (Some(Some(c)), Some(u)) => Ok(Channel { unit: u.clone(), ..c.clone() }),
            (Some(Some(c)), None) => Ok(c.clone()),
            (Some(None), _) => Err(format!(
                "the library's baseline has no channel {name}; its channels: {}",
                side.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
            )),
            (None, u) => Ok(Channel::new(name, u.clone().unwrap_or_else(|| "1".into()))),
        }
    };
    let empty = Vec::new();
    let input = channel(&p.input, &p.input_unit, base.as_ref().map_or(&empty, |b| &b.inputs))?;
    let output = channel(&p.output, &p.unit, base.as_ref().map_or(&empty, |b| &b.outputs))?;
    let dt = match (p.dt, &base) {
        (Some(dt), _) => dt,
        (None, Some(b)) => b.dt,
        (None, None) => return Err("give the program cycle --dt (s), e.g. --dt 0.04".into()),
    };
    let n = horizon(shape.end(), dt)?;
    let name = to.name.clone().unwrap_or_else(|| format!("{}-to-{}", p.input, p.output));
    let mut prov = Provenance::made_now(line.clone());
    prov.steps.push(format!("{line}; sampled exactly at t = k·{dt} s, k = 1 … {n}"));
    if !shape.settles() {
        prov.steps.push(format!(
            "the shape ends with acceleration {}: it ramps (held as an integrated output)",
            shape.final_acceleration()
        ));
    }
    let set = step_set(&name, shape.sample(dt, n), input, output, dt, prov)?;
    let pair = format!("{}->{}", p.input, p.output);
    deliver(&set, &pair, to, &line)
}

/// Writes `set` to `-o`, or adds its `pair` to `--library` as `--name`.
fn deliver(set: &SignatureSet, pair: &str, to: &Target, line: &str) -> super::Result {
    if let Some(dir) = &to.library {
        let name = to.name.as_deref().expect("clap requires --name with --library");
        let description = to.description.clone().unwrap_or_else(|| line.to_string());
        let taken = Library::add(dir, name, &description, set, line, Pick::Pairs(&[pair.to_string()]))?;
        eprintln!("added configuration {name} to {}: overrides {}", dir.display(), taken.join(", "));
        return Ok(());
    }
    let out = to.output_set.as_ref().expect("clap requires -o without --library");
    super::save_new_set(set, out)?;
    Ok(())
}
