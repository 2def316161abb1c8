//! The steady-state program cycle allocates nothing — switches of both
//! kinds, the recording ring, the histograms, kinematics and limits
//! included. A counting allocator counts the allocations made on this
//! test's thread while the cycle runs (the preparer and writer threads
//! allocate freely, by design).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Instant;

use common::*;
use convo_flight::config::{FlightConfig, SwitchMode};
use convo_flight::io::{InputCounters, InputSource, SampleFlag};
use convo_flight::{Flight, FlyConfig, Pacing};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    /// Allocations counted on this thread (each test counts its own).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count_one() {
    ALLOCATIONS.with(|a| a.set(a.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            count_one();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if COUNTING.with(Cell::get) {
            count_one();
        }
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            count_one();
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A smooth two-channel input that allocates nothing.
struct Sines(u64);

impl InputSource for Sines {
    fn sample(&mut self, _now: Instant, out: &mut [f64], flags: &mut [SampleFlag]) {
        let t = self.0 as f64 * 0.01;
        out[0] = (1.3 * t).sin();
        out[1] = (0.7 * t).cos() - 1.0;
        flags[0] = SampleFlag::FRESH;
        flags[1] = SampleFlag::FRESH;
        self.0 += 1;
    }
    fn counters(&self) -> InputCounters {
        InputCounters::default()
    }
}

/// A task that drives input `b` from the state, publishing through a cell.
struct Follow {
    shown: std::sync::Arc<convo_flight::task::AtomicF64>,
    seen: u64,
}

impl convo_flight::task::CycleTask for Follow {
    fn before_respond(
        &mut self,
        cycle: u64,
        t: f64,
        state: Option<&convo_flight::state::VehicleState>,
        inputs: &mut [f64],
        flags: &mut [SampleFlag],
    ) {
        assert_eq!(cycle, self.seen);
        let east = state.map_or(0.0, |s| s.position[1]);
        inputs[1] = -0.1 * east + 0.01 * t.sin();
        flags[1] = SampleFlag::FRESH;
        self.shown.store(east);
        self.seen += 1;
    }

    fn columns(&self) -> Vec<String> {
        vec!["seen".into(), "east".into()]
    }

    fn record(&self, out: &mut [f64]) {
        out[0] = self.seen as f64;
        out[1] = self.shown.load();
    }
}

#[test]
fn the_steady_state_cycle_allocates_nothing_even_while_switching() {
    let mut rng = Lcg(21);
    let orders = [0, 1, 0];
    let mut a =
        make_set("A", &["a", "b"], &["u", "r", "v"], &orders, &random_pairs(&mut rng, 2, 3, 80), 0.01);
    let b = make_set("B", &["a", "b"], &["u", "r", "v"], &orders, &random_pairs(&mut rng, 2, 3, 120), 0.01);
    for (ch, role) in a.outputs.iter_mut().zip(["u", "r", "v"]) {
        give_role(ch, role);
    }
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = FlyConfig::new(vec![("A".into(), a), ("B".into(), b)], Box::new(Sines(0)));
    cfg.flight =
        FlightConfig::parse("[limit.v]\nposition = [-0.2, 0.2]\nvelocity = 1.0\nacceleration = 5.0\n", "t")
            .unwrap();
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.record = Some(dir.path().join("run.csv"));
    let shown = std::sync::Arc::new(convo_flight::task::AtomicF64::new(f64::NAN));
    cfg.task = Some(Box::new(Follow { shown: shown.clone(), seen: 0 }));
    let (mut flight, _rest) = Flight::new(cfg).unwrap();
    for _ in 0..200 {
        flight.run_cycle();
    }
    COUNTING.with(|c| c.set(true));
    for n in 0..600 {
        match n {
            100 => flight.request_switch("B", SwitchMode::Continue).unwrap(),
            250 => flight.request_switch("A", SwitchMode::Replay).unwrap(),
            400 => flight.request_switch("B", SwitchMode::Replay).unwrap(),
            500 => flight.request_switch("A", SwitchMode::Continue).unwrap(),
            _ => {}
        }
        flight.run_cycle();
    }
    COUNTING.with(|c| c.set(false));
    let allocations = ALLOCATIONS.with(Cell::get);
    let summary = flight.finish(convo_flight::StopReason::Completed).unwrap();
    assert_eq!(summary.switches.switches, 4, "{summary}");
    assert_eq!(summary.final_config, "A");
    assert_eq!(allocations, 0, "the cycle allocated or freed {allocations} times");
    // The task ran every cycle and saw the kinematic state.
    assert!(shown.load().is_finite());
    // Its columns close each row: `task.seen` is the cycles it had seen
    // after the cycle (cycle + 1), `task.east` the east position it saw.
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    assert_eq!(&header[header.len() - 2..], ["task.seen", "task.east"]);
    let east = header.iter().position(|h| *h == "state.east").unwrap();
    let mut last_east = 0.0;
    for (n, row) in rows.enumerate() {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0] as usize, n);
        assert_eq!(v[v.len() - 2], (n + 1) as f64);
        // The task saw the state at t_N: the previous row's stage-4 position.
        assert_eq!(v[v.len() - 1], last_east, "row {n}");
        last_east = v[east];
    }
}

/// The real-time switch path (the cycle never waits for the preparer: a
/// `replay` flies `continue` until the correction arrives, some cycles
/// later) allocates nothing on the cycle thread, and is exact on both sides
/// of the correction: `continue`'s superposition until it is added, the new
/// set flown from the start afterwards — against the plain convolution sum.
#[test]
fn the_real_time_switch_path_allocates_nothing_and_replays_exactly() {
    // Every strategy (kernels of up to 90 taps reach past the partitioned form's 64-tap head
    // and the split's 16-tap head), with and without configurations of their own modal
    // tails (a replay needs the tails' whole history).
    for strategy in [
        convo_flight::EngineStrategy::Direct,
        convo_flight::EngineStrategy::Partitioned,
        convo_flight::EngineStrategy::Split,
    ] {
        switch_path(strategy, false);
        switch_path(strategy, true);
    }
}

/// Gives `set` a modal tail of two slow states (`a` row-major) on every
/// pair, in stored form (`v[k] += c·a^(k−1)·b_j`, `k ≥ 1`), and adds it to
/// the reference's physical kernels up to `len` taps (summed once for an
/// output of order 1, as its taps are).
fn add_tail(
    set: &mut convo_signatures::SignatureSet,
    pairs: &mut [PhysicalPair],
    orders: &[u8],
    a: [f64; 4],
    len: usize,
) {
    use convo_engine::{ModalTail, TailRow};
    let b = [0.3, -0.2, 0.1, 0.4];
    let c = |p: &PhysicalPair| [0.5 - 0.2 * p.output as f64, 0.3 + 0.1 * p.input as f64];
    for p in pairs.iter_mut() {
        let (cij, mut x) = (c(p), [b[p.input], b[2 + p.input]]); // x = a^(k−1)·b_j
        let hold = if orders[p.output] == 1 { p.w[p.w.len() - 1] } else { 0.0 };
        p.w.resize(len, hold);
        let mut sum = 0.0;
        for k in 1..len {
            let t = cij[0] * x[0] + cij[1] * x[1];
            sum += t;
            p.w[k] += if orders[p.output] == 1 { sum } else { t };
            x = [a[0] * x[0] + a[1] * x[1], a[2] * x[0] + a[3] * x[1]];
        }
    }
    let rows = pairs.iter().map(|p| TailRow { input: p.input, output: p.output, c: c(p).to_vec() }).collect();
    set.tail = Some(ModalTail { n_states: 2, a: a.to_vec(), b: b.to_vec(), rows });
}

fn switch_path(strategy: convo_flight::EngineStrategy, tails: bool) {
    use convo_flight::switch::{Dynamics, Library, SwitchRequest};
    use std::sync::Arc;
    use std::time::Duration;

    let mut rng = Lcg(33);
    let orders = [0, 1];
    let (mut pa, mut pb) = (random_pairs(&mut rng, 2, 2, 60), random_pairs(&mut rng, 2, 2, 90));
    let mut a = make_set("A", &["a", "b"], &["x", "y"], &orders, &pa, 0.01);
    let mut b = make_set("B", &["a", "b"], &["x", "y"], &orders, &pb, 0.01);
    let (cycles, s) = (1500, 300);
    if tails {
        // A's: a damped oscillation; B's: a slow pole and a pole at one (on
        // output 1, integrated, that is a double integrator).
        add_tail(&mut a, &mut pa, &orders, [0.99, 0.05, -0.05, 0.99], cycles);
        add_tail(&mut b, &mut pb, &orders, [0.995, 0.01, 0.0, 1.0], cycles);
    }
    let library = Arc::new(Library::with_strategy(vec![("A".into(), a), ("B".into(), b)], strategy).unwrap());
    // wait_for_switch = false: the real-time behaviour.
    let mut dynamics = Dynamics::new(library, 0, 4096, false);
    let mut f: Vec<Vec<f64>> = (0..cycles).map(|_| vec![rng.next(), rng.next()]).collect();
    if strategy == convo_flight::EngineStrategy::Split {
        // Held over the split's blocks of 4 cycles (s too is on a block boundary): then it is exact.
        f = (0..cycles).map(|k| f[k - k % 4].clone()).collect();
    }
    let mut out = vec![[0.0f64; 2]; cycles];
    let mut g = [0.0f64; 2];
    let mut corrected_after = None;
    COUNTING.with(|c| c.set(true));
    for n in 0..cycles {
        dynamics.respond(&f[n], &mut g);
        out[n] = g;
        dynamics.advance();
        if n + 1 == s {
            dynamics.request(SwitchRequest { config: 1, mode: SwitchMode::Replay, at: Instant::now() });
        }
        dynamics.boundary();
        if n + 1 >= s && corrected_after.is_none() && !dynamics.switch_pending() {
            corrected_after = Some(n);
        }
        if n + 1 >= s {
            // Pace like a loop would, so the preparer has time (a sleep allocates nothing).
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    COUNTING.with(|c| c.set(false));
    let allocations = ALLOCATIONS.with(Cell::get);
    assert_eq!(
        allocations, 0,
        "{strategy:?}: the real-time switch path allocated or freed {allocations} times"
    );
    assert_eq!(dynamics.counts().switches, 1, "{:?}", dynamics.counts());
    let n_done = corrected_after.expect("the replay correction never arrived");
    assert!(n_done >= s, "the correction came in the cycle of the request: the continue stretch is untested");
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-10 * (1.0 + want.abs());
    for (n, row) in out.iter().enumerate() {
        for (i, &got) in row.iter().enumerate() {
            let want = if n < s {
                convolve(&f, &orders, |_| &pa, n, i)
            } else if n <= n_done {
                convolve(&f, &orders, |k| if k < s { &pa } else { &pb }, n, i)
            } else {
                convolve(&f, &orders, |_| &pb, n, i)
            };
            assert!(
                close(got, want),
                "output {i} at cycle {n} (switch {s}, corrected after {n_done}): {got} vs {want}"
            );
        }
    }
}

/// The output sinks allocate nothing per cycle, neither sending a frame nor
/// refusing one (a non-finite value, a wrong output count): the refusal is
/// counted by the cycle, so its error must not carry an allocated message.
#[test]
fn the_output_sinks_allocate_nothing_sending_or_refusing() {
    use convo_flight::io::fgfs::{FgfsSink, GeodeticOrigin};
    use convo_flight::io::udp_state::UdpStateSink;
    use convo_flight::io::{Frame, OutputSink, VehicleState};

    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let target = rx.local_addr().unwrap().to_string();
    let mut fg = FgfsSink::new(&target, GeodeticOrigin::default(), None).unwrap();
    let mut st = UdpStateSink::new(&target, &["a"]).unwrap();
    let good = VehicleState::default();
    let mut bad = VehicleState::default();
    bad.rates[2] = f64::NAN;
    let (one, none) = ([0.5], []);
    let frames = [
        Frame { cycle: 0, time_s: 0.0, state: &good, outputs: &one, motion: None },
        Frame { cycle: 1, time_s: 0.01, state: &bad, outputs: &one, motion: None },
        Frame { cycle: 2, time_s: 0.02, state: &good, outputs: &[f64::INFINITY], motion: None },
        Frame { cycle: 3, time_s: 0.03, state: &good, outputs: &none, motion: None },
    ];
    let mut refused = 0;
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    for frame in &frames {
        for sink in [&mut fg as &mut dyn OutputSink, &mut st] {
            refused += u32::from(sink.send(frame).is_err());
        }
    }
    COUNTING.with(|c| c.set(false));
    let allocations = ALLOCATIONS.with(Cell::get);
    // Frames 1 and 2 by both sinks, frame 3 by the state stream (FlightGear has no output list).
    assert_eq!(refused, 5);
    assert_eq!(allocations, 0, "the sinks allocated or freed {allocations} times");
}

/// The cycle with the motion-cueing stage on — washout, tilt, inverse
/// kinematics, the workspace bisection, the actuator limiters and the
/// forward kinematics of limited lengths all exercised — and the motion
/// sink sending its packet, allocates nothing.
#[test]
fn the_cycle_with_motion_cueing_allocates_nothing() {
    use convo_flight::io::motion::MotionSink;
    let mut rng = Lcg(5);
    let orders = [1, 0, 1];
    let mut a =
        make_set("A", &["a", "b"], &["u", "r", "v"], &orders, &random_pairs(&mut rng, 2, 3, 80), 0.01);
    for (ch, (role, unit)) in a.outputs.iter_mut().zip([("u", "ft/s"), ("r", "rad/s"), ("v", "ft/s")]) {
        ch.role = Some(role.into());
        ch.unit = unit.into();
    }
    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = FlyConfig::new(vec![("A".into(), a)], Box::new(Sines(0)));
    cfg.flight = FlightConfig::parse(
        "[motion]\npilot_m = [3.0, 0.5, -1.0]\n[motion.platform]\nlength_m = [2.14, 2.19]\nvelocity_m_s = 0.05\n",
        "t",
    )
    .unwrap();
    cfg.outputs = vec![Box::new(MotionSink::new(&rx.local_addr().unwrap().to_string()).unwrap())];
    cfg.pacing = Pacing::AsFastAsPossible;
    cfg.record = Some(dir.path().join("run.csv"));
    let (mut flight, _rest) = Flight::new(cfg).unwrap();
    for _ in 0..100 {
        flight.run_cycle();
    }
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    for _ in 0..500 {
        flight.run_cycle();
    }
    COUNTING.with(|c| c.set(false));
    let allocations = ALLOCATIONS.with(Cell::get);
    let counts = flight.cueing().unwrap().counts();
    assert!(counts.limited > 0 && counts.outside > 0, "the limiting paths ran: {counts:?}");
    assert_eq!(allocations, 0, "the cycle with motion cueing allocated or freed {allocations} times");
    let summary = flight.finish(convo_flight::StopReason::Completed).unwrap();
    assert_eq!(summary.send_errors, 0, "{summary}");
}
