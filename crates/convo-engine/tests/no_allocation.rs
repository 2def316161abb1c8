//! In steady state `respond`, `advance` and the switch calls allocate nothing:
//! a counting global allocator (this file is its own test binary, so the
//! allocator is this test's alone) counts every allocation made by the
//! measuring thread while the cycle loop runs.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use convo_engine::{
    Engine, EngineSpec, EngineState, Form, InputHistory, Kernels, ModalTail, PairKernel, StrategyKind,
    TailRow,
};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (and frees) made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

/// A 3-input, 3-output spec; `orders` per output; kernels of different lengths.
fn spec(orders: [u8; 3], scale: f64) -> EngineSpec {
    let mut pairs = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            if (i + j) % 4 == 3 {
                continue; // some pairs absent
            }
            let len = 5 + 17 * i + 9 * j;
            let taps =
                (0..len).map(|k| scale * (-(k as f64) / 7.0).exp() * ((k + i + j) as f64).cos()).collect();
            pairs.push(PairKernel { input: j, output: i, taps });
        }
    }
    EngineSpec { n_inputs: 3, n_outputs: 3, output_order: orders.to_vec(), pairs, tail: None }
}

fn input(n: usize) -> [f64; 3] {
    let t = n as f64 * 0.1;
    [t.sin(), if n.is_multiple_of(3) { 0.0 } else { t.cos() }, 0.5]
}

fn steady_cycles(engine: &mut Engine, from: usize, cycles: usize) -> usize {
    let mut out = [0.0; 3];
    allocations_in(|| {
        for n in from..from + cycles {
            engine.respond(&input(n), &mut out);
            engine.respond(&input(n), &mut out);
            engine.advance();
            if n.is_multiple_of(7) {
                engine.advance(); // a cycle without respond
            }
        }
    })
}

/// Small blocks, so that the short kernels here reach several FFT levels.
const PARTITIONED: StrategyKind = StrategyKind::Partitioned { first_block: 2, max_block: 8 };

/// Blocks whose transforms are staged ([`convo_engine::fft::staged`]) for the kernels here.
const STAGED: StrategyKind = StrategyKind::Partitioned { first_block: 16, max_block: 16 };

#[test]
fn cycle_loop_and_switches_allocate_nothing() {
    for (orders, strategy) in [
        ([0, 0, 0], "direct"),
        ([0, 1, 2], "direct"),
        ([1, 2, 3], "direct"),
        ([0, 1, 2], "naive"),
        ([0, 0, 0], "partitioned"),
        ([0, 1, 2], "partitioned"),
        ([0, 1, 2], "staged"),
    ] {
        let s = spec(orders, 1.0);
        let mut engine = match strategy {
            "naive" => Engine::naive(&s).unwrap(),
            "partitioned" => Engine::with_kind(&s, PARTITIONED).unwrap(),
            "staged" => {
                let Form::Partitioned(form) =
                    Form::for_configurations(std::slice::from_ref(&s), STAGED).unwrap().remove(0)
                else {
                    panic!("a partitioned form")
                };
                assert!(form.transform_steps().iter().any(Option::is_some), "no staged level");
                Engine::from_form(Form::Partitioned(form))
            }
            _ => Engine::new(&s).unwrap(),
        };
        steady_cycles(&mut engine, 0, 50); // warm-up
        assert_eq!(steady_cycles(&mut engine, 50, 2000), 0, "{strategy} with orders {orders:?} allocated");
    }

    // Switching: two configurations prepared together, a state and a history made beforehand.
    let mut kernels = Kernels::for_configurations(&[spec([0, 1, 2], 1.0), spec([0, 1, 2], -0.5)]).unwrap();
    let mut other = kernels.pop().unwrap();
    let mut engine = Engine::from_kernels(kernels.pop().unwrap());
    let mut state = engine.zeroed_state();
    let mut correction = engine.zeroed_state();
    let mut history = InputHistory::new(3, 100);
    steady_cycles(&mut engine, 0, 50);
    let switched = allocations_in(|| {
        for n in 0..200 {
            history.push(&input(n));
            engine.switch_continue(&mut other).unwrap();
            engine.export_state(&mut state).unwrap();
            engine.import_state(&state).unwrap();
            correction.cycle = engine.cycle().saturating_sub(5);
            engine.add_state(&mut correction).unwrap();
            let mut out = [0.0; 3];
            engine.respond(&input(n), &mut out);
            engine.advance();
        }
    });
    assert_eq!(switched, 0, "switching allocated");

    // The same switches for the partitioned strategy, through prepared forms.
    for kind in [PARTITIONED, STAGED] {
        partitioned_switches_allocate_nothing(kind, &mut state, &mut correction);
    }
    // The counter does count: making a state allocates.
    assert!(allocations_in(|| drop(EngineState::zeroed(&other))) > 0);
    modal_tails_and_their_switches_allocate_nothing();
}

/// `continue` swaps, exports, imports and additions of states on a partitioned layout.
fn partitioned_switches_allocate_nothing(
    kind: StrategyKind,
    state: &mut EngineState,
    correction: &mut EngineState,
) {
    let mut forms = Form::for_configurations(&[spec([0, 1, 2], 1.0), spec([0, 1, 2], -0.5)], kind).unwrap();
    let mut other_form = forms.pop().unwrap();
    let mut engine = Engine::from_form(forms.pop().unwrap());
    steady_cycles(&mut engine, 0, 50);
    let switched = allocations_in(|| {
        for n in 0..200 {
            if n % 3 == 0 {
                engine.switch_form(&mut other_form).unwrap();
            }
            engine.export_state(state).unwrap();
            if n % 5 == 0 {
                engine.import_state(state).unwrap();
            }
            correction.cycle = engine.cycle().saturating_sub(5);
            engine.add_state(correction).unwrap();
            let mut out = [0.0; 3];
            engine.respond(&input(n), &mut out);
            engine.advance();
        }
    });
    assert_eq!(switched, 0, "{kind:?}: partitioned switching allocated");

    // Switches 1, 2, 3, … cycles apart (several configurations in one block
    // of every level) and deferred exports (the `replay` switch's first step).
    let label = if kind == STAGED { "partitioned, staged" } else { "partitioned" };
    rapid_switches_and_deferred_exports_allocate_nothing(&mut engine, &mut other_form, label);
}

/// `spec` with a modal tail: a damped oscillation, a real pole and a pole at
/// one (upper quasi-triangular `a`, as the builder gives), a row on most pairs.
fn with_tail(mut spec: EngineSpec, shift: f64) -> EngineSpec {
    let (c, s) = ((0.05 + shift).cos() * 0.99, (0.05 + shift).sin() * 0.99);
    #[rustfmt::skip]
    let a = vec![
        c, s, 0.1, 0.0,
        -s, c, 0.0, 0.2,
        0.0, 0.0, 0.9 - shift, 0.1,
        0.0, 0.0, 0.0, 1.0,
    ];
    let b = (0..12).map(|k| ((k as f64) * 0.7 + shift).sin()).collect();
    let rows = spec
        .pairs
        .iter()
        .filter(|p| (p.input + p.output) % 3 != 1)
        .map(|p| TailRow { input: p.input, output: p.output, c: vec![0.3, -0.2, 0.1 + shift, 0.01] })
        .collect();
    spec.tail = Some(ModalTail { n_states: 4, a, b, rows });
    spec
}

/// Called by the one test above (the counter is global: tests of this binary must not run at once).
fn modal_tails_and_their_switches_allocate_nothing() {
    for orders in [[0, 0, 0], [0, 1, 2]] {
        let s = with_tail(spec(orders, 1.0), 0.0);
        for mut engine in [Engine::new(&s).unwrap(), Engine::with_kind(&s, PARTITIONED).unwrap()] {
            steady_cycles(&mut engine, 0, 50);
            assert_eq!(steady_cycles(&mut engine, 50, 2000), 0, "tail with orders {orders:?} allocated");
        }
    }
    // A library of two tails and a configuration without one; a history keeping tail states.
    let specs =
        [with_tail(spec([0, 1, 2], 1.0), 0.0), with_tail(spec([0, 1, 2], -0.5), 0.02), spec([0, 1, 2], 0.3)];
    for kind in [StrategyKind::Direct, PARTITIONED] {
        let mut forms = Form::for_configurations(&specs, kind).unwrap();
        let mut engine = Engine::from_form(forms.remove(0));
        let mut history = InputHistory::with_tails(3, 100, forms[0].kernels());
        let mut state = engine.zeroed_state();
        let mut correction = engine.zeroed_state();
        let mut deferred = engine.zeroed_state();
        steady_cycles(&mut engine, 0, 50);
        let switched = allocations_in(|| {
            for n in 0..300 {
                history.push(&input(n));
                // Every 4th cycle, and every cycle for a while.
                if n % 4 == 0 || (100..120).contains(&n) {
                    engine.switch_form(&mut forms[n % 8 / 4]).unwrap();
                }
                if n % 6 == 0 {
                    engine.export_state_deferred(&mut deferred).unwrap();
                }
                engine.export_state(&mut state).unwrap();
                if n % 5 == 0 {
                    engine.import_state(&state).unwrap();
                }
                if n % 9 == 0 {
                    // A non-zero correction carried 5 cycles on by free evolution.
                    engine.export_state(&mut correction).unwrap();
                    correction.cycle = engine.cycle().saturating_sub(5);
                    engine.add_state(&mut correction).unwrap();
                }
                let mut out = [0.0; 3];
                engine.respond(&input(n), &mut out);
                engine.advance();
            }
        });
        assert_eq!(switched, 0, "{kind:?}: switching with tails allocated");
    }
}

/// The split with a short head, so that most pairs here are split.
const SPLIT: StrategyKind = StrategyKind::Split { n: 4, head: 6 };

#[test]
fn split_cycle_loop_and_switches_allocate_nothing() {
    let mut engine = Engine::with_kind(&spec([0, 0, 0], 1.0), SPLIT).unwrap();
    steady_cycles(&mut engine, 0, 50);
    assert_eq!(steady_cycles(&mut engine, 50, 2000), 0, "split allocated");

    let mut forms = Form::for_configurations(&[spec([0, 1, 0], 1.0), spec([0, 1, 0], -0.5)], SPLIT).unwrap();
    let mut other_form = forms.pop().unwrap();
    let mut engine = Engine::from_form(forms.pop().unwrap());
    let mut state = engine.zeroed_state();
    let mut correction = engine.zeroed_state();
    steady_cycles(&mut engine, 0, 50);
    let switched = allocations_in(|| {
        for n in 0..200 {
            if n % 3 == 0 {
                engine.switch_form(&mut other_form).unwrap();
            }
            engine.export_state(&mut state).unwrap();
            if n % 5 == 0 {
                engine.import_state(&state).unwrap();
            }
            correction.cycle = engine.cycle().saturating_sub(5);
            engine.add_state(&mut correction).unwrap();
            let mut out = [0.0; 3];
            engine.respond(&input(n), &mut out);
            engine.advance();
        }
    });
    assert_eq!(switched, 0, "split switching allocated");

    // Switches 1, 2, 3, … cycles apart (several pieces in one block) and deferred exports.
    rapid_switches_and_deferred_exports_allocate_nothing(&mut engine, &mut other_form, "split");
}

/// `continue` switches 1, 2, 3, 4 cycles apart and a deferred export every
/// 7th cycle allocate nothing; nor does completing the exported work (off
/// the cycle thread, but without allocating either).
fn rapid_switches_and_deferred_exports_allocate_nothing(engine: &mut Engine, other: &mut Form, what: &str) {
    let mut deferred = engine.zeroed_state();
    let switched = allocations_in(|| {
        let mut next = 0;
        for n in 0..300 {
            if n == next {
                engine.switch_form(other).unwrap();
                next += 1 + n % 4;
            }
            if n % 7 == 0 {
                engine.export_state_deferred(&mut deferred).unwrap();
            }
            let mut out = [0.0; 3];
            engine.respond(&input(n), &mut out);
            engine.advance();
        }
    });
    assert_eq!(switched, 0, "{what}: rapid switching and deferred exports allocated");
    assert!(deferred.has_pending(), "{what}: work was pending at the last export");
    assert_eq!(
        allocations_in(|| deferred.complete_pending()),
        0,
        "{what}: completing the pending work allocated"
    );
}
