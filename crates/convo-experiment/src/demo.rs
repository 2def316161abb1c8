//! `convo demo`: the paper's experiment flown by the pilot model.
//!
//! 1. The example vehicle (`convo_models::vehicles::hover_vtol`, the tilt-fan
//!    VTOL at hover with its attitude-command system) in its 13
//!    configurations: the baseline and four variations each of the onset,
//!    the magnitude and the duration of the adverse lateral velocity, each
//!    built exactly at the paper's 40-ms cycle with the example's settling
//!    tolerance 1e-3 ([`DEMO_TOL`]: signatures of 2.5–6.8 s, the heading's
//!    response to lateral stick 9.5–10.5 s, the paper's
//!    "2 to 7 s"), and kept as the paper kept them: a library
//!    (`hover-vtol.lib` in the output folder, which `convo fly --library`
//!    flies too) of the baseline and configurations that override only the
//!    lateral stick's pairs; the gust responses are the baseline's in all 13
//!    ([`vehicle_library`]).
//! 2. The pad's motion: the destroyer at sea state 5, one 82-s sequence
//!    chosen from `seed` (`convo_environment::PadMotion::paper`); trial `k`
//!    (the configuration's place in the paper's order, 0 = baseline, so that
//!    `--only KEY` flies the same trial as the full run) starts at a random
//!    point of it (`trial_start(82, seed, k)`).
//! 3. Turbulence: Dryden (MIL-F-8785C form) with the low-altitude rules at the
//!    hover height from the wind at 20 ft, carried past by the mean wind at
//!    the hover height (the 8785C logarithmic wind-shear profile, Category C
//!    roughness), seed `seed + k`, times the gust gain.
//! 4. Each configuration: one 82-s trial flown by the crossover pilot
//!    ([`crate::pilot`], defaults plus remnant seeded `seed + k`), through the
//!    real flight loop as fast as possible (the one trial loop,
//!    [`crate::trial::run_flight`]); the open-loop margins of the
//!    pilot on that configuration ([`crate::openloop`]).
//! 5. The report: a score table, the program-cycle timing per phase (the
//!    paper's Fig. 3 as numbers: over the 13 trials, the median of the
//!    trials' medians, the largest 99th percentile and the largest value, µs)
//!    and, in the folder it names, CSV data and plots: the configurations'
//!    lateral-velocity and acceleration responses to a lateral-stick step
//!    (Figs. 4 and 6, one figure per family), one trial's time history, the
//!    scores per configuration; and the flight loop's own recording of the
//!    first trial (`flight-KEY.csv`: inputs, outputs, kinematic state, timing).
//!
//! The scores are reported as flown; nothing is tuned to a ranking.
//!
//! What to expect of them: the pad's sway has its energy at 0.6–1.2 rad/s
//! (mean frequency ≈ 0.8 rad/s), above the ≈ 0.5 rad/s crossover a
//! compensatory pilot can hold on this vehicle with a 6-dB gain margin
//! ([`crate::pilot`]); on the error alone the loop would amplify the target
//! (predicted RMS error 4.8 ft on the baseline, the pad's own sway being
//! 3.2 ft). The default pilot also follows the pad's motion it sees on the
//! display (the pursuit path of [`crate::pilot`]), which brings the
//! baseline's error under the pad's sway (≈ 2.3–2.6 ft). The scores then
//! measure how well each configuration lets the pilot both close the loop
//! and follow the pad. The RMS stick rate is mostly the remnant's (measured
//! over the 13 configurations: 1.7–2.1 in/s without it, 7.4–9.7 in/s with
//! the default remnant); the RMS stick and the error scores are not.

use crate::openloop::{margins, LateralPlant, Margins};
use crate::pilot::{CrossoverPilot, PilotParams, Remnant};
use crate::task::Scores;
use crate::trial::{run_flight, PhaseTiming, SetBinding, TrialOptions, TrialParts, TrialResult};
use crate::ExperimentError;
use convo_environment::turbulence::rules::{low_altitude, mean_wind, ROUGHNESS_CATEGORY_C_FT};
use convo_environment::{trial_start, DrydenForm, DrydenParams, DrydenTurbulence, PadMotion};
use convo_models::vehicles::hover_vtol::{self, HoverVtolParams};
use convo_models::{build_set, BuildOptions, TailChoice};
use convo_signatures::library::{self, Pick, BASELINE_NAME};
use convo_signatures::SignatureSet;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Turbulence of the demo (ft, ft/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemoTurbulence {
    /// Hover height above the sea, ft (low-altitude rules, < 1000 ft).
    pub altitude_ft: f64,
    /// Wind at 20 ft, ft/s: σ_w = 0.1·W₂₀. The speed carrying the field
    /// past the hovering vehicle is the mean wind at `altitude_ft`, from the
    /// 8785C wind-shear profile with the Category C roughness 0.15 ft
    /// (`rules::mean_wind`: 1.19 W₂₀ at 50 ft).
    pub wind_20ft_fps: f64,
    /// Gain on the gusts fed to the set.
    pub gust_gain: f64,
}

impl Default for DemoTurbulence {
    /// 50 ft, 25 kt (42.2 ft/s) at 20 ft, gain 1: σ_w ≈ 4.2 ft/s,
    /// σ_u = σ_v ≈ 7.8 ft/s, carried past at the 50-ft mean wind 50.1 ft/s.
    fn default() -> Self {
        DemoTurbulence { altitude_ft: 50.0, wind_20ft_fps: 25.0 * 1.687_81, gust_gain: 1.0 }
    }
}

/// What the demo does.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoOptions {
    /// The folder for data and plots (created).
    pub out_dir: PathBuf,
    /// Seed of the pad sequence, the trials' start points, turbulence and remnant.
    pub seed: u64,
    /// Sea state of the target (the paper's 5).
    pub sea_state: u8,
    /// Trial length, s (the paper's 82).
    pub duration_s: f64,
    /// Tolerance band of the "time within" score, ± ft.
    pub tolerance_ft: f64,
    /// The pilot model.
    pub pilot: PilotParams,
    /// Turbulence.
    pub turbulence: DemoTurbulence,
    /// Write the plots (PNG and SVG; the CSV data are always written).
    pub plots: bool,
    /// Only these configurations (keys); empty: all 13.
    pub only: Vec<String>,
    /// Fly the 13 constant-jerk configurations ([`crate::shapes`]) instead
    /// of the model variants (both libraries are written).
    pub shapes: bool,
    /// Trials per configuration (1 to [`MAX_TRIALS`]): the scores chart shows
    /// their mean ± one standard deviation, the trial-to-trial scatter.
    pub trials: usize,
}

/// The most trials per configuration the demo flies.
pub const MAX_TRIALS: usize = 100;

impl Default for DemoOptions {
    fn default() -> Self {
        DemoOptions {
            out_dir: PathBuf::from("convo-demo"),
            seed: 1,
            sea_state: 5,
            duration_s: crate::trial::TRIAL_S,
            tolerance_ft: crate::task::DEFAULT_TOLERANCE_FT,
            pilot: PilotParams { remnant: Some(Remnant::default()), ..PilotParams::default() },
            turbulence: DemoTurbulence::default(),
            plots: true,
            only: Vec::new(),
            shapes: false,
            trials: 1,
        }
    }
}

/// Where the demo is, for a progress bar.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoProgress {
    /// `"build"`, `"fly"` or `"plot"`.
    pub stage: &'static str,
    /// Steps done of `total` in all stages.
    pub done: usize,
    /// All steps.
    pub total: usize,
    /// What is being done (`"fly onset-2"`).
    pub message: String,
}

/// One configuration's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigResult {
    /// Key (`baseline`, `onset-1`, …).
    pub key: String,
    /// `baseline`, `onset`, `magnitude` or `duration`.
    pub family: String,
    /// Where the trial started in the pad's sequence, s.
    pub pad_start_s: f64,
    /// Open-loop margins of the pilot on this configuration.
    pub margins: Margins,
    /// The scores.
    pub scores: Scores,
    /// Wall-clock time of its trial, s.
    pub wall_s: f64,
    /// Which of the configuration's trials (1, 2, …).
    pub repetition: usize,
}

/// What the demo did.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoReport {
    /// Per configuration, in the paper's order.
    pub configs: Vec<ConfigResult>,
    /// Program-cycle timing per phase over all trials (module doc), µs.
    pub timing: Vec<PhaseTiming>,
    /// Overruns counted by the flight loop over all trials.
    pub overruns: u64,
    /// The cycle, s.
    pub dt: f64,
    /// Simulated seconds flown in all.
    pub simulated_s: f64,
    /// Wall-clock seconds of the trials alone, and of the whole demo.
    pub flying_wall_s: f64,
    /// Whole run, s.
    pub wall_s: f64,
    /// The folder written.
    pub out_dir: PathBuf,
    /// The files written.
    pub files: Vec<PathBuf>,
    /// One-line notes (turbulence and target parameters, the pilot).
    pub notes: Vec<String>,
}

impl fmt::Display for DemoReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for n in &self.notes {
            writeln!(f, "{n}")?;
        }
        let tol = self.configs.first().map_or(0.0, |c| c.scores.tolerance_ft);
        writeln!(
            f,
            "{:<15} {:>9} {:>9} {:>9} {:>8} {:>9} {:>10} {:>7} {:>7} {:>7}",
            "config",
            "rms e ft",
            "max e ft",
            format!("in ±{tol}ft"),
            "rms δ in",
            "rms δ' in/s",
            "start s",
            "wc r/s",
            "PM deg",
            "GM dB"
        )?;
        let several = self.configs.iter().any(|c| c.repetition > 1);
        for c in &self.configs {
            let s = &c.scores;
            let name = if several { format!("{} #{}", c.key, c.repetition) } else { c.key.clone() };
            writeln!(
                f,
                "{:<15} {:>9.2} {:>9.2} {:>8.1}% {:>8.2} {:>11.2} {:>10.1} {:>7.2} {:>7.1} {:>7.1}{}",
                name,
                s.rms_error_ft,
                s.max_error_ft,
                100.0 * s.within_tolerance,
                s.rms_stick_in,
                s.rms_stick_rate_in_s,
                c.pad_start_s,
                c.margins.crossover_rad_s,
                c.margins.phase_margin_deg,
                c.margins.gain_margin_db,
                if s.is_finite() && s.max_error_ft < DIVERGED_FT { "" } else { "  DIVERGED" }
            )?;
        }
        write!(f, "{}", crate::demo_index::legend())?;
        if !self.timing.is_empty() {
            writeln!(
                f,
                "program cycle ({} ms): per phase over {} trials, µs",
                self.dt * 1e3,
                self.configs.len()
            )?;
            writeln!(f, "{:<13} {:>10} {:>10} {:>10}", "phase", "p50", "p99", "max")?;
            for p in &self.timing {
                writeln!(f, "{:<13} {:>10.2} {:>10.2} {:>10.2}", p.name, p.p50_us, p.p99_us, p.max_us)?;
            }
            if let Some(c) = self.timing.iter().find(|p| p.name == "cycle") {
                writeln!(
                    f,
                    "whole cycle: median {:.2} µs = {:.4}% of the {} ms program cycle, largest {:.0} µs",
                    c.p50_us,
                    100.0 * c.p50_us * 1e-6 / self.dt,
                    self.dt * 1e3,
                    c.max_us
                )?;
            }
            writeln!(f, "overruns: {}", self.overruns)?;
        }
        writeln!(
            f,
            "flew {:.0} s of simulated time in {:.2} s ({:.0}x real time); whole demo {:.2} s; files in {}",
            self.simulated_s,
            self.flying_wall_s,
            self.simulated_s / self.flying_wall_s.max(1e-9),
            self.wall_s,
            self.out_dir.display()
        )
    }
}

/// A trial whose error passes this many feet is marked diverged.
pub const DIVERGED_FT: f64 = 1000.0;

/// Settling tolerance of the demo's sets, relative to each pair's peak: the
/// example vehicle's documented build (`examples/hover-vtol.md`, *Signature
/// lengths*), which gives signatures of 2.5–6.8 s over the 13 configurations (the heading's
/// response to lateral stick 9.5–10.5 s),
/// as the paper's "2 to 7 s" (the default 1e-9 gives 10–17 s).
pub const DEMO_TOL: f64 = 1e-3;

/// The input whose pairs a configuration overrides: the lateral stick (its
/// responses `v`, `φ`, `ψ`). The experimental variable is the lateral-stick
/// → `v` response (Fig. 4); the bank and heading that go with it are its
/// own. Every other pair — the gust responses included — is the baseline's.
pub const CONFIGURED_INPUT: &str = "lat_stick";

/// The library the demo writes into its folder (and flies from).
pub const LIBRARY_DIR: &str = "hover-vtol.lib";

/// The example vehicle in configuration `params`, built whole into a set at
/// cycle `dt` with [`DEMO_TOL`] (one conversion:
/// `HoverVtolModel::to_state_space`).
pub fn vehicle_set(key: &str, params: &HoverVtolParams, dt: f64) -> Result<SignatureSet, ExperimentError> {
    let model_err = |cause: Box<dyn std::error::Error + Send + Sync>| ExperimentError::Model {
        config: key.to_string(),
        cause,
    };
    let m = hover_vtol::state_space(params).map_err(|e| model_err(e.into()))?;
    let mut ss = m.to_state_space(&format!("example vehicle hover-vtol, configuration {key}"));
    ss.name = format!("{}-{key}", m.name);
    // FIR-only (`--tail none`): the paper's application flies 18 short FIR pairs at 25 Hz and the
    // heading integrator is one tap at order 1, cheaper than a tail (m·n² + rows·n per cycle);
    // the demo flies what it flew before, and its library stays editable by hand.
    let opts = BuildOptions {
        dt: Some(dt),
        tol: DEMO_TOL,
        source: ss.origin.clone(),
        tail: TailChoice::None,
        ..BuildOptions::default()
    };
    Ok(build_set(&ss, &opts).map_err(|e| model_err(e.into()))?.set)
}

/// The configurations as the paper ran them: a library (in `dir`, written
/// anew) of the baseline set and, per other configuration, only its
/// lateral-stick pairs ([`CONFIGURED_INPUT`]) taken from the configuration
/// built whole; every configuration resolved, in the order of `configs`
/// (the first must be `baseline`). "Only one or two [signatures] are chosen to
/// be systematically modified … the rest remain unchanged" (*Approach*): the
/// response to turbulence is the baseline's in every configuration, bit for
/// bit, so the configurations differ in their control response alone
/// (*Accrued Advantages* 5).
///
/// A `dir` that exists must be a library an earlier demo wrote: it is
/// rebuilt beside and swapped into place (`convo_files::FolderOutput`), any
/// file of the user's at its top level kept. A library holding
/// configurations the demo does not write (added with `convo library add`)
/// or other files inside its set folders is refused before anything is
/// built, saying what to do.
pub fn vehicle_library(
    configs: &[(String, HoverVtolParams)],
    dt: f64,
    dir: &Path,
) -> Result<Vec<SignatureSet>, ExperimentError> {
    let lib_err = |cause: library::LibraryError| ExperimentError::Library {
        what: "library",
        dir: dir.to_path_buf(),
        cause: Box::new(cause),
    };
    let Some(((first, base_params), rest)) = configs.split_first().filter(|(f, _)| f.0 == BASELINE_NAME)
    else {
        return Err(ExperimentError::Mismatch("the demo's configurations must start with `baseline`".into()));
    };
    let plan = plan_library(dir)?;
    let staged = plan.stage().map_err(files_err)?;
    let building = staged.path();
    let baseline = vehicle_set(first, base_params, dt)?;
    library::Library::create(
        building,
        "hover-vtol",
        "the paper's example vehicle and its 13 configurations",
        &baseline,
    )
    .map_err(lib_err)?;
    let pairs: Vec<String> = baseline
        .signatures
        .iter()
        .filter(|s| baseline.inputs[s.input].name == CONFIGURED_INPUT)
        .map(|s| baseline.pair_name(s))
        .collect();
    for (key, params) in rest {
        let full = vehicle_set(key, params, dt)?;
        library::Library::add(
            building,
            key,
            &format!("{CONFIGURED_INPUT} pairs of {key}"),
            &full,
            key,
            Pick::Pairs(&pairs),
        )
        .map_err(lib_err)?;
    }
    staged.commit().map_err(files_err)?;
    let resolved = library::load(dir).map_err(lib_err)?;
    configs
        .iter()
        .map(|(key, _)| {
            resolved.iter().find(|(k, _)| k == key).map(|(_, s)| s.clone()).ok_or_else(|| {
                ExperimentError::Mismatch(format!("{}: configuration {key} did not resolve", dir.display()))
            })
        })
        .collect()
}

/// Checks the library folder `dir` may be (re)written by the demo
/// ([`vehicle_library`]).
fn plan_library(dir: &Path) -> Result<convo_files::FolderOutput, ExperimentError> {
    let keys: Vec<String> = hover_vtol::demo_configurations().into_iter().map(|(k, _)| k).collect();
    convo_files::FolderOutput::plan(dir, "demo library", |d| {
        let (files, names) = library::library_files(d)?;
        let added: Vec<&String> = names.iter().filter(|n| !keys.contains(n)).collect();
        if !added.is_empty() {
            return Err(format!(
                "it holds configuration(s) the demo does not write ({}), added with `convo library add`",
                added.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
            ));
        }
        Ok(files)
    })
    .map_err(files_err)
}

fn files_err(e: convo_files::FilesError) -> ExperimentError {
    match e {
        convo_files::FilesError::Io { path, source } => {
            ExperimentError::Io { path: path.display().to_string(), source }
        }
        refused => ExperimentError::Mismatch(refused.to_string()),
    }
}

/// The index of a demo folder: the files the run wrote there, one name a
/// line, so that the next run removes exactly those it does not write again
/// (and nothing else).
pub const RUN_INDEX: &str = "convo-demo-files.txt";

/// Writes the run's index into `dir` and removes the files the previous
/// run's index lists that this run did not write: plain file names only
/// (no folder part, not hidden), regular files only. Files an earlier convo
/// wrote without an index, and the user's own, are never touched.
fn replace_run_index(dir: &Path, files: &[PathBuf]) -> Result<(), ExperimentError> {
    let index = dir.join(RUN_INDEX);
    let names: Vec<String> = files
        .iter()
        .filter_map(|f| f.strip_prefix(dir).ok())
        .map(|f| f.to_string_lossy().into_owned())
        .collect();
    let previous = std::fs::read_to_string(&index).unwrap_or_default();
    let text = format!(
        "# the files the last `convo demo` wrote into this folder; the next run replaces them\n{}",
        names.iter().map(|n| format!("{n}\n")).collect::<String>()
    );
    convo_files::write_file(&index, |w| w.write_all(text.as_bytes())).map_err(files_err)?;
    for old in previous.lines().filter(|l| !l.starts_with('#')) {
        let plain = !old.is_empty()
            && !old.starts_with('.')
            && Path::new(old).components().count() == 1
            && !old.contains('/')
            && old != RUN_INDEX;
        if plain && !names.iter().any(|n| n == old) {
            let path = dir.join(old);
            if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
                let _ = std::fs::remove_file(path);
            }
        }
    }
    Ok(())
}

/// The example vehicle's families for the Figure 5 layout: each in the
/// order of its varied parameter, the baseline in its place
/// (`hover_vtol::demo_configurations`: the onset and duration grow from the
/// baseline's; the magnitude brackets it, two smaller and two larger).
pub fn demo_families() -> Vec<crate::plan::Family> {
    let f = |name: &str, order: [&str; 5]| crate::plan::Family {
        name: name.into(),
        order: order.iter().map(|s| s.to_string()).collect(),
    };
    vec![
        f("onset", ["baseline", "onset-1", "onset-2", "onset-3", "onset-4"]),
        f("magnitude", ["magnitude-1", "magnitude-2", "baseline", "magnitude-3", "magnitude-4"]),
        f("duration", ["baseline", "duration-1", "duration-2", "duration-3", "duration-4"]),
    ]
}

/// The configurations to fly (paper order), with their families.
fn configurations(only: &[String]) -> Result<Vec<(String, String, HoverVtolParams)>, ExperimentError> {
    let all = hover_vtol::demo_configurations();
    for k in only {
        if !all.iter().any(|(key, _)| key == k) {
            return Err(ExperimentError::Mismatch(format!(
                "no demo configuration `{k}`; they are: {}",
                all.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>().join(", ")
            )));
        }
    }
    Ok(all
        .into_iter()
        .filter(|(k, _)| only.is_empty() || only.contains(k))
        .map(|(k, p)| {
            let family = k.split('-').next().unwrap_or(&k).to_string();
            (k, family, p)
        })
        .collect())
}

/// [`run_demo_with_progress`] without a progress callback.
pub fn run_demo(opts: &DemoOptions) -> Result<DemoReport, ExperimentError> {
    run_demo_with_progress(opts, &mut |_| {})
}

/// Runs the demo (module doc), calling `progress` after every step.
pub fn run_demo_with_progress(
    opts: &DemoOptions,
    progress: &mut dyn FnMut(&DemoProgress),
) -> Result<DemoReport, ExperimentError> {
    let started = Instant::now();
    opts.pilot.validate()?;
    let configs = configurations(&opts.only)?;
    let dt = hover_vtol::PAPER_DT;
    let n = configs.len();
    if !(1..=MAX_TRIALS).contains(&opts.trials) {
        return Err(ExperimentError::Parameter {
            name: "demo.trials",
            value: opts.trials as f64,
            expected: "1 to 100 trials per configuration",
        });
    }
    let total = n + n * opts.trials + usize::from(opts.plots);
    let mut done = 0;
    let mut step = |stage: &'static str, message: String, progress: &mut dyn FnMut(&DemoProgress)| {
        done += 1;
        progress(&DemoProgress { stage, done, total, message });
    };
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|source| ExperimentError::Io { path: opts.out_dir.display().to_string(), source })?;
    // Every output checked before anything is built or flown: the library,
    // the flight recording (an earlier run's .partial is kept aside then).
    plan_library(&opts.out_dir.join(LIBRARY_DIR))?;
    if let Some((key, _, _)) = configs.first() {
        convo_files::Output::resolve(&opts.out_dir.join(format!("flight-{key}.csv"))).map_err(files_err)?;
    }

    let mut all = configurations(&[])?.into_iter().map(|(k, _, p)| (k, p)).collect::<Vec<_>>();
    let paper_order: Vec<String> = all.iter().map(|(k, _)| k.clone()).collect();
    all.retain(|(k, _)| k == BASELINE_NAME || configs.iter().any(|(c, _, _)| c == k));
    let lib_dir = opts.out_dir.join(LIBRARY_DIR);
    let built = vehicle_library(&all, dt, &lib_dir)?;
    let mut shape_note = None;
    let (built, lib_dir) = if opts.shapes {
        let shapes_dir = opts.out_dir.join(crate::shapes::SHAPES_LIBRARY_DIR);
        let shaped = crate::shapes::shape_library(&built[0], &shapes_dir)?;
        shape_note = Some(format!(
            "shapes: {} holds the 13 constant-jerk {} responses (one feature varied at a time; the rest of the vehicle the model baseline's): {}",
            shapes_dir.display(),
            crate::shapes::SHAPED_PAIR,
            shaped.iter().map(|(k, a, _)| format!("{k} [{}]", a.short())).collect::<Vec<_>>().join("; ")
        ));
        let sets =
            all.iter()
                .map(|(k, _)| {
                    shaped.iter().find(|(s, _, _)| s == k).map(|x| x.2.clone()).ok_or_else(|| {
                        ExperimentError::Mismatch(format!("demo shapes: no configuration {k}"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
        (sets, shapes_dir)
    } else {
        (built, lib_dir)
    };
    let mut sets = Vec::with_capacity(n);
    for (key, _, _) in &configs {
        let at = all.iter().position(|(k, _)| k == key).unwrap_or(0);
        sets.push(built[at].clone());
        step("build", format!("build {key}"), progress);
    }

    let pad = PadMotion::paper(opts.sea_state, opts.seed)?;
    let tb = &opts.turbulence;
    let axes = low_altitude(DrydenForm::MilF8785C, tb.altitude_ft, tb.wind_20ft_fps)?;
    let carried = mean_wind(tb.altitude_ft, tb.wind_20ft_fps, ROUGHNESS_CATEGORY_C_FT)?;
    let dryden = DrydenParams { form: DrydenForm::MilF8785C, axes, speed: carried };
    dryden.validate()?;
    let q = pad.quality();
    let lengths: Vec<f64> =
        sets.iter().flat_map(|s| s.signatures.iter().map(|g| g.taps.len() as f64 * s.dt)).collect();
    let mut notes = vec![
        format!(
            "configurations: library {} (baseline + {} overriding only the {CONFIGURED_INPUT} pairs; every gust response is the baseline's); signatures {:.2}-{:.2} s at tol {DEMO_TOL:e}, baseline {} taps",
            lib_dir.display(),
            all.len().saturating_sub(1),
            lengths.iter().copied().fold(f64::INFINITY, f64::min),
            lengths.iter().copied().fold(0.0, f64::max),
            built.first().map_or(0, |s| s.signatures.iter().map(|g| g.taps.len()).sum::<usize>())
        ),
        format!(
            "target: sea state {} destroyer pad sway, {:.0}-s sequence (seed {}, candidate {}): RMS {:.2} ft, RMS velocity {:.2} ft/s, crest factor {:.2}",
            opts.sea_state, pad.period(), opts.seed, q.candidate, q.rms, q.rms_velocity, q.crest_factor
        ),
        format!(
            "turbulence: Dryden MIL-F-8785C at {} ft, W20 = {:.1} ft/s, carried past by the mean wind there {:.1} ft/s: sigma u/v/w = {:.2}/{:.2}/{:.2} ft/s, L u/v/w = {:.0}/{:.0}/{:.0} ft, gust gain {}",
            tb.altitude_ft, tb.wind_20ft_fps, carried, axes.u.sigma, axes.v.sigma, axes.w.sigma, axes.u.length, axes.v.length, axes.w.length, tb.gust_gain
        ),
        format!(
            "pilot: K_p = {} in/ft, T_L = {} s, T_I = {} s, tau_e = {} s, pursuit K_f = {} in/(ft/s), T_f = {} s, stick ±{} in, remnant {}",
            opts.pilot.gain_in_per_ft,
            opts.pilot.lead_s,
            opts.pilot.lag_s,
            opts.pilot.delay_s,
            opts.pilot.pursuit_in_per_fps,
            opts.pilot.pursuit_lead_s,
            opts.pilot.stick_limit_in,
            opts.pilot.remnant.map_or("none".to_string(), |r| format!(
                "rho = {}, {} rad/s, averaged {} s",
                r.variance_ratio, r.bandwidth_rad_s, r.averaging_s
            ))
        ),
    ];
    notes.extend(shape_note);

    let mut results = Vec::with_capacity(n);
    let mut trials: Vec<TrialResult> = Vec::with_capacity(n);
    let mut flying = 0.0;
    let mut flight_files = Vec::new();
    for (rep, (k, ((key, family, _), set))) in
        (0..opts.trials).flat_map(|r| configs.iter().zip(&sets).enumerate().map(move |c| (r, c)))
    {
        // The trial's number is the configuration's place in the paper's
        // order (plus 13 per repetition), so that `--only KEY` flies the
        // same trials as the full run.
        let place = paper_order.iter().position(|p| p == key).unwrap_or(k) as u64;
        let trial_no = place + (rep * paper_order.len()) as u64;
        let seed = opts.seed.wrapping_add(trial_no);
        let pilot = CrossoverPilot::new(opts.pilot, set.dt, seed)?;
        let plant = LateralPlant::from_set(set, &SetBinding::new(set, "lat_stick")?)?;
        let m = margins(&pilot, &plant);
        let pad_start = trial_start(pad.period(), opts.seed, trial_no);
        let trial_opts = TrialOptions {
            duration_s: opts.duration_s,
            tolerance_ft: opts.tolerance_ft,
            pad_start_s: pad_start,
            gust_gain: tb.gust_gain,
            // The flight loop's own recording of the first trial, beside ours.
            flight_record: (k == 0 && rep == 0).then(|| opts.out_dir.join(format!("flight-{key}.csv"))),
            ..TrialOptions::default()
        };
        let parts = TrialParts {
            pilot,
            pad: pad.clone(),
            turbulence: Some(DrydenTurbulence::new(dryden, set.dt, seed)?),
        };
        let r = run_flight(set, parts, &trial_opts)?;
        flying += r.wall_s;
        if let Some(path) = &trial_opts.flight_record {
            flight_files.push(path.clone());
        }
        results.push(ConfigResult {
            key: key.clone(),
            family: family.clone(),
            pad_start_s: pad_start,
            margins: m,
            scores: r.scores,
            wall_s: r.wall_s,
            repetition: rep + 1,
        });
        step("fly", format!("fly {key} ({}/{})", rep + 1, opts.trials), progress);
        trials.push(r);
    }
    let timing = combine_timing(&trials);
    let overruns = trials.iter().map(|t| t.overruns).sum();
    if results.iter().any(|c| !(c.scores.is_finite() && c.scores.max_error_ft < DIVERGED_FT)) {
        notes.push("WARNING: the pilot-vehicle loop diverged in a configuration marked DIVERGED".into());
    }

    let mut files = vec![lib_dir.clone()];
    files.extend(write_data(&opts.out_dir, &configs, &sets, &results, &trials, &timing)?);
    files.extend(flight_files);
    if opts.plots {
        files.extend(write_plots(&opts.out_dir, &configs, &sets, &results, &trials)?);
        step("plot", "plots".into(), progress);
    }
    let command = format!("convo demo -o {}", opts.out_dir.display());
    let index = crate::demo_index::index(&opts.out_dir, &files, &command);
    files.push(write_text(&opts.out_dir.join("README.md"), &index)?);
    replace_run_index(&opts.out_dir, &files)?;
    Ok(DemoReport {
        configs: results,
        timing,
        overruns,
        dt,
        simulated_s: trials.iter().map(|t| t.cycles as f64 * dt).sum(),
        flying_wall_s: flying,
        wall_s: started.elapsed().as_secs_f64(),
        out_dir: opts.out_dir.clone(),
        files,
        notes,
    })
}

/// Per phase: median of the trials' p50, largest p99 and max.
fn combine_timing(trials: &[TrialResult]) -> Vec<PhaseTiming> {
    let Some(first) = trials.iter().find(|t| !t.timing.is_empty()) else { return Vec::new() };
    first
        .timing
        .iter()
        .filter(|p| p.count > 0)
        .map(|p| {
            let same: Vec<&PhaseTiming> =
                trials.iter().filter_map(|t| t.timing.iter().find(|q| q.name == p.name)).collect();
            let mut p50: Vec<f64> = same.iter().map(|q| q.p50_us).collect();
            p50.sort_by(f64::total_cmp);
            PhaseTiming {
                name: p.name.clone(),
                count: same.iter().map(|q| q.count).sum(),
                p50_us: p50[p50.len() / 2],
                p99_us: same.iter().map(|q| q.p99_us).fold(0.0, f64::max),
                max_us: same.iter().map(|q| q.max_us).fold(0.0, f64::max),
            }
        })
        .collect()
}

type Configs = [(String, String, HoverVtolParams)];

fn write_text(path: &Path, text: &str) -> Result<PathBuf, ExperimentError> {
    convo_files::write_file(path, |w| w.write_all(text.as_bytes())).map_err(files_err)?;
    Ok(path.to_path_buf())
}

fn write_data(
    dir: &Path,
    configs: &Configs,
    sets: &[SignatureSet],
    results: &[ConfigResult],
    trials: &[TrialResult],
    timing: &[PhaseTiming],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let mut files = Vec::new();
    let mut s = String::from(
        "config,family,pad_start_s,rms_error_ft,mean_error_ft,max_error_ft,tolerance_ft,within_tolerance,rms_stick_in,rms_stick_rate_in_s,crossover_rad_s,phase_margin_deg,gain_margin_db,trial\n",
    );
    for c in results {
        let (sc, m) = (&c.scores, &c.margins);
        s += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            c.key,
            c.family,
            c.pad_start_s,
            sc.rms_error_ft,
            sc.mean_error_ft,
            sc.max_error_ft,
            sc.tolerance_ft,
            sc.within_tolerance,
            sc.rms_stick_in,
            sc.rms_stick_rate_in_s,
            m.crossover_rad_s,
            m.phase_margin_deg,
            m.gain_margin_db,
            c.repetition
        );
    }
    files.push(write_text(&dir.join("scores.csv"), &s)?);
    if !timing.is_empty() {
        let mut s = String::from("phase,count,p50_us,p99_us,max_us\n");
        for p in timing {
            s += &format!("{},{},{},{},{}\n", p.name, p.count, p.p50_us, p.p99_us, p.max_us);
        }
        files.push(write_text(&dir.join("timing.csv"), &s)?);
    }
    // Lateral-stick → v step responses and their accelerations (Figs. 4 and 6).
    let responses: Vec<Vec<f64>> = sets.iter().map(lateral_step_response).collect::<Result<_, _>>()?;
    let len = responses.iter().map(Vec::len).max().unwrap_or(0);
    let dt = sets.first().map_or(0.04, |s| s.dt);
    let mut s = String::from("t");
    for (k, _, _) in configs {
        s += &format!(",v.{k},vdot.{k}");
    }
    s.push('\n');
    for i in 0..=len {
        s += &format!("{}", i as f64 * dt);
        for h in &responses {
            let at = |j: usize| if j == 0 { 0.0 } else { h[(j - 1).min(h.len() - 1)] };
            let accel = if i == 0 { 0.0 } else { (at(i) - at(i - 1)) / dt };
            s += &format!(",{},{}", at(i), accel);
        }
        s.push('\n');
    }
    files.push(write_text(&dir.join("responses.csv"), &s)?);
    for ((key, _, _), t) in configs.iter().zip(trials) {
        if let Some(h) = &t.history {
            let path = dir.join(format!("trial-{key}.csv"));
            h.write_csv(&path)?;
            files.push(path);
        }
    }
    Ok(files)
}

/// `H((k+1)·dt)`, k = 0…, of lateral stick → v (ft/s per in).
fn lateral_step_response(set: &SignatureSet) -> Result<Vec<f64>, ExperimentError> {
    let b = SetBinding::new(set, "lat_stick")?;
    let sig =
        set.signatures.iter().find(|s| s.input == b.lateral_stick && s.output == b.v).ok_or_else(|| {
            ExperimentError::Channel {
                set: set.name.clone(),
                what: "signature lat_stick->v".into(),
                hint: "the lateral stick must move v".into(),
            }
        })?;
    // Show 4 s, the paper's scale of Figs. 4 and 6.
    let keep = (4.0 / set.dt).round() as usize;
    let mut h = set.step_response(sig, keep);
    h.truncate(keep);
    Ok(h)
}

fn write_plots(
    dir: &Path,
    configs: &Configs,
    sets: &[SignatureSet],
    results: &[ConfigResult],
    trials: &[TrialResult],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let mut files = Vec::new();
    for family in ["onset", "magnitude", "duration"] {
        let chosen: Vec<(&str, &SignatureSet)> = configs
            .iter()
            .zip(sets)
            .filter(|((_, f, _), _)| f == "baseline" || f == family)
            .map(|((k, _, _), s)| (k.as_str(), s))
            .collect();
        if chosen.len() < 2 {
            continue;
        }
        let opts = convo_report::SetPlotOptions {
            stem_prefix: format!("{family}-"),
            heading: format!("{family} family (Figs. 4 and 6)"),
            ..Default::default()
        };
        files.extend(convo_report::plot_set_with(&chosen, &["lat_stick->v"], dir, &opts)?);
    }
    if let (Some((key, _, _)), Some(h)) = (configs.first(), trials.first().and_then(|t| t.history.as_ref())) {
        let title = format!("{key}: lateral tracking, pilot model");
        let trial = convo_report::Trial {
            title: &title,
            t: &h.t,
            pad: &h.pad_ft,
            vehicle: &h.vehicle_ft,
            error: &h.error_ft,
            stick: &h.stick_in,
            position_unit: "ft",
            stick_name: "lat_stick",
            stick_unit: "in",
        };
        files.extend(convo_report::plot_trial(&trial, dir, &format!("trial-{key}"))?);
    }
    // The scores in the Figure 5 layout: per family, the configurations in
    // the order of the varied parameter (the baseline in its place), the
    // mean ± one standard deviation over the trials of each.
    let families: Vec<crate::plan::Family> = demo_families()
        .into_iter()
        .map(|f| crate::plan::Family {
            order: f.order.into_iter().filter(|c| results.iter().any(|r| &r.key == c)).collect(),
            ..f
        })
        .filter(|f| !f.order.is_empty())
        .collect();
    if families.is_empty() || !results.iter().all(|c| c.scores.is_finite()) {
        return Ok(files);
    }
    let axes: Vec<convo_report::FamilyAxis> = families
        .iter()
        .map(|f| convo_report::FamilyAxis { name: &f.name, configurations: &f.order })
        .collect();
    let tol = results.first().map_or(0.0, |c| c.scores.tolerance_ft);
    let within_label = format!("time within ±{tol} ft [%]");
    type Metric<'a> = (&'a str, &'a str, fn(&Scores) -> f64);
    let metrics: [Metric; 4] = [
        ("scores", "RMS tracking error [ft]", |s| s.rms_error_ft),
        ("scores-within", &within_label, |s| 100.0 * s.within_tolerance),
        ("scores-stick", "RMS lateral stick [in]", |s| s.rms_stick_in),
        ("scores-stick-rate", "RMS stick rate [in/s]", |s| s.rms_stick_rate_in_s),
    ];
    let trials = results.iter().map(|c| c.repetition).max().unwrap_or(1);
    for (stem, label, value) in metrics {
        let points = families
            .iter()
            .map(|f| {
                f.order
                    .iter()
                    .map(|c| {
                        let v: Vec<f64> =
                            results.iter().filter(|r| &r.key == c).map(|r| value(&r.scores)).collect();
                        let st = crate::report::Stat::of(&v);
                        (st.n > 0).then_some(convo_report::MeanSpread { mean: st.mean, sd: st.sd })
                    })
                    .collect()
            })
            .collect();
        let title = format!("{label} per configuration, pilot model: mean ± 1 s.d. of {trials} trial(s)");
        let chart = convo_report::FamilyChart {
            title: &title,
            y_label: label,
            y_range: None,
            families: axes.clone(),
            series: vec![convo_report::FamilySeries { name: "pilot model", points }],
        };
        files.extend(convo_report::plot_families(&chart, dir, stem)?);
    }
    Ok(files)
}
