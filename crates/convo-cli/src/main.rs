//! The `convo` command line: parses arguments, calls the libraries, prints.
//!
//! Every behaviour lives in the library crates; each subcommand here is one
//! small module under `cmd/` that turns its arguments into a library call and
//! its result into text. Errors print their whole cause chain and exit 1.

mod cmd;
mod report;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Real-time flight simulation by convolution (Breul, Keller & Weston 1986).
#[derive(Parser)]
#[command(name = "convo", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build a signature set from a vehicle model: state space, transfer functions or stability derivatives (JSON or TOML).
    Build(cmd::build::Args),
    /// Show what is in a signature set and what it costs per cycle.
    Inspect(cmd::inspect::Args),
    /// Measure what a set costs on this machine: respond/advance percentiles, worst cycle, sustainable rate.
    Bench(cmd::bench::Args),
    /// Import step responses computed elsewhere (CSV at any fine spacing) as a set.
    Import(cmd::import::Args),
    /// Re-express a set's channel in another unit, or scale it.
    Convert(cmd::convert::Args),
    /// Fit a modal tail to a set's FIR pairs (imported, drawn, edited) within a tolerance, the error reported.
    FitTail(cmd::fit_tail::Args),
    /// Libraries: a baseline set and named configurations overriding some of its pairs.
    Library(cmd::library::Args),
    /// Run inputs from a CSV file through a set (batch, same engine as real time).
    Simulate(cmd::simulate::Args),
    /// Write a Dryden turbulence record (t,u_g,v_g,w_g).
    Turbulence(cmd::turbulence::Args),
    /// Write one period of the ship-deck (landing pad) lateral motion.
    Target(cmd::target::Args),
    /// The paper's experiment: 13 configurations, the ship-deck tracking task, scores, plots.
    Demo(cmd::demo::Args),
    /// Piloted experiments: run a plan's trials and rate them, merge shards, report (Figure 5).
    Experiment(cmd::experiment::Args),
    /// Scores and time histories of task recordings, split at configuration switches.
    Analyze(cmd::analyze::Args),
    /// Fly a set or a library in real time (joystick, UDP or script in; FlightGear, UDP, recording out).
    Fly(cmd::fly::Args),
    /// Plot step responses, impulse responses and their rates (SVG and PNG).
    Plot(cmd::plot::Args),
    /// Draw a flight recording's motion cues beside the vehicle's motion, and the platform travel used.
    Cues(cmd::cues::Args),
    /// Author a signature: the adverse response by its features, constant-jerk segments, or an edit.
    Shape(cmd::shape::Args),
    /// The signature editor: a loopback page to shape, draw and measure a library's signatures.
    Edit(cmd::edit::Args),
    /// Onset, wrong-way peak, time to positive acceleration, rise, settling, …; ADS-33 bandwidth of attitude responses.
    Metrics(cmd::metrics::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // `convo fly` handles Ctrl-C and SIGTERM itself (a flight ends cleanly);
    // every other command removes its temporary files and exits.
    if !matches!(cli.command, Command::Fly(_)) {
        if let Err(e) = convo_files::interrupt::clean_up_on_interrupt() {
            eprintln!("note: cannot install the interrupt handler ({e}); an interrupted write may leave a hidden .tmp file");
        }
    }
    let result = match cli.command {
        Command::Build(a) => cmd::build::run(a),
        Command::Inspect(a) => cmd::inspect::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Import(a) => cmd::import::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::FitTail(a) => cmd::fit_tail::run(a),
        Command::Library(a) => cmd::library::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Turbulence(a) => cmd::turbulence::run(a),
        Command::Target(a) => cmd::target::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Shape(a) => cmd::shape::run(a),
        Command::Metrics(a) => cmd::metrics::run(a),
        Command::Edit(a) => cmd::edit::run(a),
        Command::Fly(a) => cmd::fly::run(a),
        Command::Cues(a) => cmd::cues::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Analyze(a) => cmd::analyze::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            for line in report::chain(e.as_ref()) {
                eprintln!("{line}");
            }
            ExitCode::FAILURE
        }
    }
}
