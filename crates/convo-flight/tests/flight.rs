//! The flight loop against independent references: a scripted input flown
//! as fast as possible is `convo simulate` bit for bit and the plain
//! convolution sum to rounding; both switch semantics against their
//! defining sums; the guard and the output limits hold whatever arrives.

mod common;

use std::time::Instant;

use common::*;
use convo_flight::config::{EngineStrategy, FlightConfig, ScheduledSwitch, SwitchMode};
use convo_flight::io::{InputCounters, InputSource, SampleFlag};
use convo_flight::{fly, FlyConfig, Pacing, Script};
use convo_signatures::series::InputSeries;
use convo_signatures::simulate::simulate;

const DT: f64 = 0.01;

fn inputs(rng: &mut Lcg, cycles: usize, m: usize) -> Vec<Vec<f64>> {
    (0..cycles).map(|_| (0..m).map(|_| rng.next()).collect()).collect()
}

fn series(inputs: &[Vec<f64>]) -> InputSeries {
    InputSeries { dt: DT, t0: 0.0, n_inputs: inputs[0].len(), values: inputs.concat() }
}

fn close(got: f64, want: f64, tol: f64) -> bool {
    (got - want).abs() <= tol * (1.0 + want.abs())
}

#[test]
fn scripted_input_flown_as_fast_as_possible_is_simulate_bit_for_bit() {
    let mut rng = Lcg(7);
    let orders = [0, 1, 0];
    let pairs = random_pairs(&mut rng, 2, 3, 40);
    let set = make_set("scripted", &["a", "b"], &["x", "y", "z"], &orders, &pairs, DT);
    let f = inputs(&mut rng, 300, 2);
    let dir = tempfile::tempdir().unwrap();
    let (script_path, rec) = (dir.path().join("in.csv"), dir.path().join("run.csv"));
    write_script(&script_path, &["a", "b"], DT, &f);
    let script = Script::load(&script_path, &set).unwrap();
    let expected = simulate(&set, script.series()).unwrap();

    let mut cfg = FlyConfig::scripted(set.clone(), script);
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.record = Some(rec.clone());
    cfg.seed = Some(42);
    let summary = fly(cfg).unwrap();
    assert_eq!(summary.cycles, 300);
    assert_eq!(summary.dropped_rows, 0);
    assert_eq!(summary.recorded_rows, 300);

    let r = Recording::read(&rec);
    for (i, name) in ["x", "y", "z"].iter().enumerate() {
        let col = r.col(name);
        assert_eq!(col.len(), 300);
        for (n, &got) in col.iter().enumerate() {
            assert_eq!(got.to_bits(), expected.row(n)[i].to_bits(), "{name} at cycle {n}");
            let reference = convolve(&f, &orders, |_| &pairs, n, i);
            assert!(close(got, reference, 1e-12), "{name} at {n}: {got} vs sum {reference}");
        }
    }
    for (j, name) in ["a", "b"].iter().enumerate() {
        let col = r.col(name);
        assert!((0..300).all(|n| col[n].to_bits() == f[n][j].to_bits()), "input column {name}");
        assert!(r.col(&format!("flag.{name}")).iter().all(|&v| v == 0.0));
    }
    assert!((0..300).all(|n| r.col("t")[n] == n as f64 * DT && r.col("cycle")[n] == n as f64));
    for key in ["set: scripted", "configuration: scripted", "rate_hz: 100", "seed: 42", "start: "] {
        assert!(r.meta.iter().any(|m| m.starts_with(key)), "metadata {key} missing from {:?}", r.meta);
    }
    assert!(r.trailer.iter().any(|l| l.starts_with("summary: 300 cycles")), "{:?}", r.trailer);
    assert!(r.trailer.iter().any(|l| l.starts_with("latency")), "{:?}", r.trailer);
    assert!(r.trailer.iter().any(|l| l.starts_with("overruns: 0")), "{:?}", r.trailer);
}

/// Two configurations of one library and a run switching between them at `s`.
fn switched_run(mode: SwitchMode, orders: &[u8], s: usize, cycles: usize, seed: u64) {
    switched_run_with(EngineStrategy::Direct, mode, orders, s, cycles, seed)
}

/// As [`switched_run`], the engine flying `strategy` (`[engine] strategy`).
fn switched_run_with(
    strategy: EngineStrategy,
    mode: SwitchMode,
    orders: &[u8],
    s: usize,
    cycles: usize,
    seed: u64,
) {
    let mut rng = Lcg(seed);
    let (a_pairs, b_pairs) = (random_pairs(&mut rng, 2, 2, 60), random_pairs(&mut rng, 2, 2, 90));
    let a = make_set("A", &["a", "b"], &["x", "y"], orders, &a_pairs, DT);
    let b = make_set("B", &["a", "b"], &["x", "y"], orders, &b_pairs, DT);
    let mut f = inputs(&mut rng, cycles, 2);
    let mut flight = FlightConfig::default();
    if strategy == EngineStrategy::Split {
        // Inputs held over each block of split_n cycles: the split is then exact.
        let n = flight.engine.split_n;
        f = (0..cycles).map(|k| f[k - k % n].clone()).collect();
    }
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("run.csv");
    flight.switching.schedule.push(ScheduledSwitch { at_s: s as f64 * DT, config: "B".into(), mode });
    flight.engine.strategy = strategy;
    let script = Script::from_series(series(&f), vec![]);
    let mut cfg = FlyConfig::new(vec![("A".into(), a), ("B".into(), b)], Box::new(script));
    cfg.max_cycles = Some(cycles as u64);
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.flight = flight;
    cfg.record = Some(rec.clone());
    let summary = fly(cfg).unwrap();
    assert_eq!(summary.switches.switches, 1);
    let (event, from, to) = &summary.switch_events[0];
    assert_eq!((event.cycle, from.as_str(), to.as_str(), event.mode), (s as u64, "A", "B", mode));
    assert_eq!(summary.final_config, "B");

    let r = Recording::read(&rec);
    assert!((0..cycles).all(|n| r.col("config")[n] == if n < s { 0.0 } else { 1.0 }));
    for (i, name) in ["x", "y"].iter().enumerate() {
        for n in 0..cycles {
            let want = match (n < s, mode) {
                (true, _) => convolve(&f, orders, |_| &a_pairs, n, i),
                // Past inputs through A, inputs from s on through B.
                (false, SwitchMode::Continue) => {
                    convolve(&f, orders, |k| if k < s { &a_pairs } else { &b_pairs }, n, i)
                }
                // B as if flown all along.
                (false, SwitchMode::Replay) => convolve(&f, orders, |_| &b_pairs, n, i),
            };
            let got = r.col(name)[n];
            assert!(close(got, want, 1e-10), "{mode:?} {name} at cycle {n} (switch at {s}): {got} vs {want}");
        }
    }
}

#[test]
fn continue_switch_is_the_superposition_of_old_and_new_dynamics() {
    switched_run(SwitchMode::Continue, &[0, 0], 70, 220, 11);
}

#[test]
fn continue_switch_with_an_integrated_output() {
    switched_run(SwitchMode::Continue, &[1, 0], 75, 200, 12);
}

#[test]
fn replay_switch_is_the_new_set_flown_from_the_start() {
    switched_run(SwitchMode::Replay, &[0, 0], 120, 260, 13);
}

#[test]
fn replay_switch_with_an_integrated_output() {
    switched_run(SwitchMode::Replay, &[0, 1], 150, 240, 14);
}

/// Both switches with the partitioned FFT strategy (kernels of up to 90
/// taps reach past its 64-tap head) and with the planner's choice.
#[test]
fn switches_with_the_partitioned_strategy_and_the_planner() {
    for strategy in [EngineStrategy::Partitioned, EngineStrategy::Auto] {
        switched_run_with(strategy, SwitchMode::Continue, &[0, 1], 70, 220, 15);
        switched_run_with(strategy, SwitchMode::Replay, &[1, 0], 120, 260, 16);
    }
}

/// Both switches with the paper's two-speed split (`[engine] strategy =
/// "split"`, n = 4, head 16: the kernels of up to 90 taps are split), on
/// inputs held over its blocks and switches at block boundaries, for which
/// it is exact (convo_engine::split); its bounded error on other inputs is
/// the engine's tests'.
#[test]
fn switches_with_the_split_strategy() {
    switched_run_with(EngineStrategy::Split, SwitchMode::Continue, &[0, 0], 72, 220, 17);
    switched_run_with(EngineStrategy::Split, SwitchMode::Replay, &[0, 0], 120, 260, 18);
}

/// A source that gives NaN and infinities on some cycles (it breaks the
/// source contract on purpose: the guard must catch it).
struct Faulty {
    n: usize,
}

fn faulty_value(n: usize) -> f64 {
    match n {
        10..=15 => f64::NAN,
        20 => f64::INFINITY,
        21 => f64::NEG_INFINITY,
        _ => (n as f64 * 0.37).sin(),
    }
}

impl InputSource for Faulty {
    fn sample(&mut self, _now: Instant, out: &mut [f64], flags: &mut [SampleFlag]) {
        out[0] = faulty_value(self.n);
        flags[0] = SampleFlag::FRESH;
        self.n += 1;
    }
    fn counters(&self) -> InputCounters {
        InputCounters::default()
    }
}

#[test]
fn non_finite_inputs_never_reach_the_engine_and_are_counted() {
    let pairs = vec![PhysicalPair { input: 0, output: 0, w: vec![0.5, 0.25, 0.125, 0.0625] }];
    let set = make_set("guarded", &["a"], &["x"], &[0], &pairs, DT);
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("run.csv");
    let mut cfg = FlyConfig::new(vec![("g".into(), set)], Box::new(Faulty { n: 0 }));
    cfg.max_cycles = Some(40);
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.record = Some(rec.clone());
    let summary = fly(cfg).unwrap();
    assert_eq!(summary.guarded, 8);
    let r = Recording::read(&rec);
    // The documented behaviour: the last finite value stands in, flagged NONFINITE (4).
    let mut held = 0.0;
    let mut expected_inputs = Vec::new();
    for n in 0..40 {
        let v = faulty_value(n);
        if v.is_finite() {
            held = v;
        }
        expected_inputs.push(vec![held]);
        assert_eq!(r.col("a")[n], held, "input at cycle {n}");
        assert_eq!(r.col("flag.a")[n], if v.is_finite() { 0.0 } else { 4.0 }, "flag at cycle {n}");
    }
    for n in 0..40 {
        let want = convolve(&expected_inputs, &[0], |_| &pairs, n, 0);
        assert!(r.col("x")[n].is_finite() && close(r.col("x")[n], want, 1e-14), "x at {n}");
    }
}

#[test]
fn limited_outputs_never_pass_their_limits() {
    // A large, fast output: a gain of 40 on a jumping input.
    let pairs = vec![PhysicalPair { input: 0, output: 0, w: vec![40.0] }];
    let set = make_set("limited", &["a"], &["x"], &[0], &pairs, DT);
    let mut rng = Lcg(5);
    let f: Vec<Vec<f64>> =
        (0..400).map(|n| vec![if (n / 37) % 2 == 0 { rng.next() } else { -1.0 }]).collect();
    let flight = FlightConfig::parse(
        "[limit.x]\ngain = 0.5\noffset = 0.1\nposition = [-3.0, 2.0]\nvelocity = 6.0\nacceleration = 50.0\n",
        "test",
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("run.csv");
    let mut cfg = FlyConfig::new(vec![("l".into(), set)], Box::new(Script::from_series(series(&f), vec![])));
    cfg.flight = flight;
    cfg.max_cycles = Some(400);
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.record = Some(rec.clone());
    let summary = fly(cfg).unwrap();
    assert!(summary.limits.limited > 0, "the limits must have acted");
    let r = Recording::read(&rec);
    let sent = r.col("sent.x");
    let x = r.col("x");
    assert!(sent.iter().all(|&s| (-3.0..=2.0).contains(&s)));
    let v: Vec<f64> = sent.windows(2).map(|w| (w[1] - w[0]) / DT).collect();
    assert!(v.iter().all(|v| v.abs() <= 6.0 * (1.0 + 1e-9)), "speed limit");
    assert!(v.windows(2).all(|w| ((w[1] - w[0]) / DT).abs() <= 50.0 * (1.0 + 1e-6)), "acceleration limit");
    assert!(v[0].abs() <= 50.0 * DT * (1.0 + 1e-9), "the drive starts at rest");
    // The raw output is recorded too, unlimited.
    assert!((0..400).all(|n| x[n] == 40.0 * f[n][0]));
}

/// `[engine] strategy = "split"` reads its parameters, and refuses impossible
/// ones naming the key.
#[test]
fn split_parameters_are_read_and_checked() {
    let text = "[engine]\nstrategy = \"split\"\nsplit_n = 5\nsplit_head = 32\n";
    let flight = FlightConfig::parse(text, "fly.toml").unwrap();
    assert_eq!(
        (flight.engine.strategy, flight.engine.split_n, flight.engine.split_head),
        (EngineStrategy::Split, 5, 32)
    );
    let mut rng = Lcg(5);
    let pairs = random_pairs(&mut rng, 2, 2, 60);
    for (n, head, key) in
        [(0, 16, "engine.split_n"), (65, 100, "engine.split_n"), (4, 3, "engine.split_head")]
    {
        let set = make_set("A", &["a", "b"], &["x", "y"], &[0, 0], &pairs, DT);
        let engine = convo_flight::config::EngineConfig {
            strategy: EngineStrategy::Split,
            split_n: n,
            split_head: head,
        };
        let err = convo_flight::switch::Library::with_engine(vec![("A".into(), set)], engine)
            .unwrap_err()
            .to_string();
        assert!(err.contains(key), "{n}, {head}: {err}");
    }
}

/// `[engine] strategy` as read from a flight configuration's text: every
/// name prepares the library (what the flight loop flies, `Flight::new`)
/// for that strategy with its parameters, `auto` for the planner's own
/// choice on this machine; a name that is none of them is refused naming
/// the file, the key and the names allowed.
#[test]
fn every_engine_strategy_name_is_honoured_and_a_bad_one_is_refused() {
    use convo_engine::{Form, Layout, StrategyKind};
    let mut rng = Lcg(21);
    // 90-tap kernels reach past the partitioned form's 64-tap head.
    let pairs = random_pairs(&mut rng, 2, 2, 90);
    for name in ["direct", "partitioned", "split", "auto"] {
        let text = format!("[engine]\nstrategy = \"{name}\"\nsplit_n = 5\nsplit_head = 24\n");
        let flight = FlightConfig::parse(&text, "fly.toml").unwrap();
        let set = make_set("A", &["a", "b"], &["x", "y"], &[0, 0], &pairs, DT);
        let library =
            convo_flight::switch::Library::with_engine(vec![("A".into(), set)], flight.engine).unwrap();
        let form = library.form(0);
        let kernels = library.kernels(0);
        let longest = kernels.capacity().iter().copied().max().unwrap();
        let want = match name {
            "auto" => {
                let plan =
                    convo_engine::plan(kernels, &convo_engine::CostModel::calibrate(kernels.total_taps()));
                plan.choice
            }
            "direct" => convo_engine::Choice { kind: StrategyKind::Direct, direct_below: 0 },
            "partitioned" => convo_engine::Choice { kind: StrategyKind::PARTITIONED, direct_below: 0 },
            _ => convo_engine::Choice { kind: StrategyKind::Split { n: 5, head: 24 }, direct_below: 0 },
        };
        assert_eq!(
            (library.strategy_name(), form.strategy_name()),
            (want.kind.name(), want.kind.name()),
            "{name}"
        );
        match (form, want.kind) {
            (Form::Direct(_), StrategyKind::Direct) => {}
            (Form::Partitioned(f), StrategyKind::Partitioned { first_block, max_block }) => {
                assert_eq!(f.layout(), &Layout::plan(longest, first_block, max_block), "{name}");
                assert_eq!(f.direct_below(), want.direct_below, "{name}");
            }
            (Form::Split(f), StrategyKind::Split { n, head }) => {
                // Every pair longer than head + n is split (all outputs are of order 0).
                let long = kernels.iter().filter(|(_, _, v)| v.len() > head + n).count();
                assert!(long > 0, "the set has pairs to split");
                assert_eq!((f.n(), f.head(), f.split_pairs()), (n, head, long), "{name}");
            }
            _ => panic!("{name}: prepared {} for {want:?}", form.strategy_name()),
        }
    }
    let err = FlightConfig::parse("[engine]\nstrategy = \"fastest\"\n", "fly.toml").unwrap_err().to_string();
    for want in ["fly.toml", "line 2", "strategy", "fastest", "direct", "partitioned", "auto", "split"] {
        assert!(err.contains(want), "the error lacks {want}: {err}");
    }
}
