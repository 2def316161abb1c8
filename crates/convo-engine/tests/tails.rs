//! Modal tails against the exact zero-order-hold recursion of random stable
//! MIMO systems with feedthrough, an integrator and a double integrator
//! (`common::zoh`: the reference is the state-space recursion, never the
//! engine): every strategy, integrated (raised) outputs, long runs, and the
//! `continue` and `replay` switches between configurations with their own
//! tails.

mod common;

use common::zoh::{random_inputs, random_system, Sampled};
use common::{fly, rel_err};
use convo_engine::{
    Engine, EngineSpec, EngineState, Form, InputHistory, Kernels, SpecError, StrategyKind, SwitchError,
    TailError,
};
use proptest::prelude::*;

const DT: f64 = 0.01;
const HEAD: usize = 200;

fn sampled(seed: u64, integrators: bool) -> Sampled {
    random_system(seed, 3, 3, integrators).sample(DT)
}

fn strategies(spec: &EngineSpec) -> Vec<Engine> {
    vec![Engine::new(spec).unwrap(), Engine::with_kind(spec, StrategyKind::PARTITIONED).unwrap()]
}

#[test]
fn long_run_with_integrators_matches_the_zoh_recursion() {
    let sys = random_system(7, 2, 2, true).sample(DT);
    let spec = sys.split(HEAD);
    assert_eq!(spec.tail.as_ref().unwrap().n_states, 6);
    let inputs = random_inputs(7, 2, 30_000);
    let reference = sys.simulate(&inputs);
    for mut engine in strategies(&spec) {
        let e = rel_err(&fly(&mut engine, &inputs), &reference);
        assert!(e < 1e-12, "{}: {e:e}", engine.strategy_name());
    }
    // The tail is what makes it right: the FIR head alone is far off.
    let head_only = EngineSpec { tail: None, ..spec.clone() };
    let head_run = fly(&mut Engine::new(&head_only).unwrap(), &inputs[..3000]);
    assert!(rel_err(&head_run, &reference[..3000]) > 1e-3);
    // Its cost: 2 inputs × (a, upper quasi-triangular: 6+6+4+3+2+1 entries; b: 6) + 4 rows × 6.
    let k = Kernels::new(&spec).unwrap();
    assert!(k.has_tail());
    assert_eq!(k.tail_multiply_adds(), 2 * (22 + 6) + 4 * 6);
}

#[test]
fn batch_convolution_runs_the_tail_too() {
    let sys = sampled(9, true);
    let spec = sys.split(HEAD).raised_to(&[0, 1, 0]).unwrap();
    let inputs = random_inputs(9, 3, 3000);
    let flat: Vec<f64> = inputs.iter().flatten().copied().collect();
    let z = convo_engine::batch::convolve(&Kernels::new(&spec).unwrap(), &flat);
    let got: Vec<Vec<f64>> = z.chunks(3).map(|r| r.to_vec()).collect();
    let e = rel_err(&got, &sys.simulate(&inputs));
    assert!(e < 1e-12, "{e:e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]
    #[test]
    fn random_systems_match_the_zoh_recursion(seed in 0u64..1_000_000, integrators: bool, raise in 0u8..3) {
        let sys = sampled(seed, integrators);
        // Output 1 stored at order `raise` (its tail rows raised with it), output 2 at order 1.
        let spec = sys.split(HEAD).raised_to(&[0, raise, 1]).unwrap();
        let inputs = random_inputs(seed, 3, 1500);
        let reference = sys.simulate(&inputs);
        for mut engine in strategies(&spec) {
            let e = rel_err(&fly(&mut engine, &inputs), &reference);
            // An output stored at order 2 sums the stored form's rounding twice more (the
            // engine's integrators): up to ε·N²/2 ≈ 1.2e-10 of it over N = 1500 cycles (seen:
            // 1.9e-11, seed 869146); orders 0 and 1 within ε·N.
            let tol = if raise == 2 { 1.2e-10 } else { 1e-12 };
            prop_assert!(e < tol, "{}: {:e}", engine.strategy_name(), e);
        }
    }
}

/// `G_N = Σ_c (system c driven by the inputs of the cycles flown in configuration c)`:
/// the `continue` switch's defining sum (switch module doc) with exact tails.
fn continue_reference(systems: &[&Sampled], schedule: &[usize], inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut total = vec![vec![0.0; 3]; inputs.len()];
    for (c, sys) in systems.iter().enumerate() {
        let masked: Vec<Vec<f64>> = inputs
            .iter()
            .zip(schedule)
            .map(|(u, &s)| if s == c { u.clone() } else { vec![0.0; u.len()] })
            .collect();
        for (t, y) in total.iter_mut().zip(sys.simulate(&masked)) {
            t.iter_mut().zip(y).for_each(|(t, y)| *t += y);
        }
    }
    total
}

/// Three configurations: two with their own tails (output 1 of the second
/// integrated, so the library raises it in all), one FIR only.
fn library() -> (Vec<Sampled>, Vec<EngineSpec>) {
    let (a, b) = (sampled(11, true), sampled(12, false));
    let fast = common::zoh::System { slow: 3, ..random_system(13, 3, 3, false) };
    // The third: only the fast block (no tail), cut to its states.
    let f = common::zoh::System {
        a: fast.a.view((0, 0), (3, 3)).into_owned(),
        b: fast.b.rows(0, 3).into_owned(),
        c: fast.c.columns(0, 3).into_owned(),
        d: fast.d.clone(),
        slow: 3,
    }
    .sample(DT);
    let specs = vec![a.split(HEAD), b.split(HEAD).raised_to(&[0, 1, 0]).unwrap(), f.split(HEAD)];
    assert!(specs[2].tail.is_none());
    (vec![a, b, f], specs)
}

#[test]
fn continue_switch_with_tails_finishes_past_inputs_through_the_old_modes() {
    let (systems, specs) = library();
    let schedule: Vec<usize> = (0..6000)
        .map(|k| {
            if k < 1500 {
                0
            } else if k < 3000 {
                1
            } else if k < 4000 {
                2
            } else {
                0
            }
        })
        .collect();
    let inputs = random_inputs(3, 3, schedule.len());
    let reference = continue_reference(&systems.iter().collect::<Vec<_>>(), &schedule, &inputs);
    for kind in [StrategyKind::Direct, StrategyKind::PARTITIONED] {
        let out = fly_schedule(&specs, kind, &schedule, &inputs);
        let e = rel_err(&out, &reference);
        assert!(e < 1e-12, "{kind:?}: {e:e}");
    }
}

#[test]
fn replay_switch_with_tails_is_as_if_flown_all_along() {
    let (systems, specs) = library();
    let (s, n, cycles) = (2500usize, 2507usize, 4000usize);
    let inputs = random_inputs(5, 3, cycles);
    for (from, to) in [(0usize, 1usize), (1, 0), (2, 1), (1, 2)] {
        let kernels = Kernels::for_configurations(&specs).unwrap();
        // A window far shorter than the flight: the tail's memory is in the history's shadow states.
        let window = HEAD + 1 + 40;
        let mut history = InputHistory::with_tails(3, window, &kernels[0]);
        let mut engine = Engine::from_kernels(kernels[from].clone());
        let mut next = kernels[to].clone();
        let mut exported = engine.zeroed_state();
        let mut out = Vec::new();
        for (k, u) in inputs.iter().enumerate() {
            if k == s {
                engine.export_state(&mut exported).unwrap();
                engine.switch_continue(&mut next).unwrap();
            }
            if k == n {
                // Computed now, for the boundary S, from a history that has run on.
                let mut delta = EngineState::replay_correction(&kernels[to], &history, &exported).unwrap();
                engine.add_state(&mut delta).unwrap();
            }
            let mut g = vec![0.0; 3];
            engine.respond(u, &mut g);
            engine.advance();
            history.push(u);
            out.push(g);
        }
        let continued = continue_reference(
            &[&systems[from], &systems[to]],
            &(0..cycles).map(|k| usize::from(k >= s)).collect::<Vec<_>>(),
            &inputs,
        );
        let all_along = systems[to].simulate(&inputs);
        let e_before = rel_err(&out[..s], &systems[from].simulate(&inputs)[..s]);
        let e_between = rel_err(&out[s..n], &continued[s..n]);
        let e_after = rel_err(&out[n..], &all_along[n..]);
        assert!(e_before < 1e-12 && e_between < 1e-12, "{from}->{to}: {e_before:e} {e_between:e}");
        assert!(e_after < 1e-11, "{from}->{to}: after the replay {e_after:e}");
    }
}

#[test]
fn a_replay_correction_carried_far_by_free_evolution_stays_exact() {
    // Outputs of order 0 only: the tails' free evolution is a power of `a` (repeated squaring).
    let (a, b) = (sampled(21, true), sampled(22, false));
    let kernels = Kernels::for_configurations(&[a.split(HEAD), b.split(HEAD)]).unwrap();
    let (s, n, cycles) = (1200usize, 2700usize, 3500usize);
    let inputs = random_inputs(21, 3, cycles);
    let mut history = InputHistory::with_tails(3, HEAD + 1, &kernels[0]);
    let mut engine = Engine::from_kernels(kernels[0].clone());
    let mut next = kernels[1].clone();
    let mut delta = None;
    let mut out = Vec::new();
    for (k, u) in inputs.iter().enumerate() {
        if k == s {
            let mut x = engine.zeroed_state();
            engine.export_state(&mut x).unwrap();
            engine.switch_continue(&mut next).unwrap();
            delta = Some(EngineState::replay_correction(&kernels[1], &history, &x).unwrap());
        }
        if k == n {
            engine.add_state(delta.as_mut().unwrap()).unwrap(); // carried 1500 cycles
        }
        let mut g = vec![0.0; 3];
        engine.respond(u, &mut g);
        engine.advance();
        history.push(u);
        out.push(g);
    }
    let e = rel_err(&out[n..], &b.simulate(&inputs)[n..]);
    assert!(e < 1e-11, "{e:e}");
}

#[test]
fn tails_refuse_what_they_cannot_do() {
    let (_, specs) = library();
    let kernels = Kernels::for_configurations(&specs).unwrap();
    // A history without tail states cannot replay a tail.
    let mut history = InputHistory::new(3, 1000);
    history.push(&[1.0, 0.0, 0.0]);
    assert_eq!(EngineState::replay(&kernels[0], &history), Err(SwitchError::HistoryWithoutTails));
    assert!(EngineState::replay(&kernels[2], &history).is_ok(), "the FIR-only configuration needs none");
    // Kernels of another library's bank are refused, and nothing changes.
    let mut engine = Engine::from_kernels(kernels[0].clone());
    let mut alone = Kernels::new(&specs[1].raised_to(&[0, 1, 0]).unwrap()).unwrap();
    assert_eq!(engine.switch_continue(&mut alone), Err(SwitchError::TailBankDiffers));
    let mut foreign = Engine::new(&specs[0].raised_to(&[0, 1, 0]).unwrap()).unwrap().zeroed_state();
    assert_eq!(engine.import_state(&foreign), Err(SwitchError::TailBankDiffers));
    assert_eq!(engine.add_state(&mut foreign), Err(SwitchError::TailBankDiffers));
    // Kernels prepared again from the same specs are the same library.
    let mut again = Kernels::for_configurations(&specs).unwrap().swap_remove(1);
    assert_eq!(engine.switch_continue(&mut again), Ok(()));
    // A singular transition cannot raise an output's tail.
    let mut singular = specs[0].clone();
    let t = singular.tail.as_mut().unwrap();
    t.a.iter_mut().for_each(|v| *v = 0.0);
    let err = singular.raised_to(&[1, 0, 0]).unwrap_err();
    assert_eq!(err, SpecError::Tail(TailError::SingularTransition { n: 6 }));
    assert!(err.to_string().contains("same order"), "{err}");
}

#[test]
fn the_planner_counts_the_tail_in_every_strategys_cost() {
    let sys = random_system(7, 2, 2, true).sample(DT);
    let spec = sys.split(HEAD);
    let k = Kernels::new(&spec).unwrap();
    let model = convo_engine::CostModel::flat(1.0, 1.0, vec![(512, 1.0)]);
    let plan = convo_engine::plan(&k, &model);
    // 1 ns a multiply-add: the direct form costs its taps plus the tail's 80 (above).
    let taps = spec.total_taps() as f64;
    assert_eq!(plan.direct_ns, taps + 80.0);
    let without = convo_engine::plan(&Kernels::new(&EngineSpec { tail: None, ..spec }).unwrap(), &model);
    assert_eq!(without.direct_ns, taps);
    // The same candidate with and without the tail (the direct form always; a layout if
    // the cheapest is the same both ways) differs by the tail's cost.
    let mut same = 0;
    for c in &plan.considered {
        for w in without.considered.iter().filter(|w| (w.choice, &w.layout) == (c.choice, &c.layout)) {
            assert_eq!((c.mean_ns - w.mean_ns, c.worst_ns - w.worst_ns), (80.0, 80.0), "{c:?}");
            same += 1;
        }
    }
    assert!(same >= 1);
}

/// Flies `inputs` with `kind`, switching (`continue`) to configuration
/// `schedule[k]` before cycle `k` whenever it changes.
fn fly_schedule(
    specs: &[EngineSpec],
    kind: StrategyKind,
    schedule: &[usize],
    inputs: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    let mut forms = Form::for_configurations(specs, kind).unwrap();
    let mut engine = Engine::from_form(forms[0].clone());
    let mut active = 0;
    let mut out = Vec::new();
    for (k, u) in inputs.iter().enumerate() {
        if schedule[k] != active {
            // The engine gives back the form it flew: keep it in its place.
            let next = schedule[k];
            engine.switch_form(&mut forms[next]).unwrap();
            forms.swap(active, next);
            active = next;
        }
        let mut g = vec![0.0; 3];
        engine.respond(u, &mut g);
        engine.advance();
        out.push(g);
    }
    out
}

/// `continue` switches 1, 2, 3, … cycles apart, several in a row, through
/// the three configurations (pending blocks of several configurations in
/// one block of every partitioned level), against the models' own
/// recursion with each input through the configuration flown at its cycle.
#[test]
fn rapid_continue_switches_with_tails_are_exact() {
    let (systems, specs) = library();
    let mut schedule = vec![0usize; 3000];
    let (mut k, mut config, mut gap) = (700usize, 0usize, 1usize);
    while k < 2200 {
        config = (config + 1) % 3;
        schedule[k..].iter_mut().for_each(|c| *c = config);
        k += gap;
        gap = if gap >= 5 { 1 } else { gap + 1 };
    }
    let inputs = random_inputs(7, 3, schedule.len());
    let reference = continue_reference(&systems.iter().collect::<Vec<_>>(), &schedule, &inputs);
    let small = StrategyKind::Partitioned { first_block: 4, max_block: 64 };
    for kind in [StrategyKind::Direct, small, StrategyKind::PARTITIONED] {
        let out = fly_schedule(&specs, kind, &schedule, &inputs);
        let e = rel_err(&out, &reference);
        assert!(e < 1e-12, "{kind:?}: {e:e}");
    }
}

/// The `replay` switch as the flight loop makes it — the deferred export
/// (pending blocks copied, completed off the thread), right after `continue`
/// switches 1 and 2 cycles before it — with tails, for the partitioned form:
/// as if the new configuration had been flown all along.
#[test]
fn a_deferred_replay_with_tails_after_rapid_switches_is_as_if_flown_all_along() {
    let (systems, specs) = library();
    let (s, n, cycles) = (2500usize, 2507usize, 4000usize);
    let inputs = random_inputs(11, 3, cycles);
    let small = StrategyKind::Partitioned { first_block: 4, max_block: 64 };
    for kind in [small, StrategyKind::PARTITIONED] {
        let forms = Form::for_configurations(&specs, kind).unwrap();
        let mut history = InputHistory::with_tails(3, HEAD + 1 + 40, forms[0].kernels());
        let mut engine = Engine::from_form(forms[0].clone());
        let (mut f1, mut f2) = (forms[1].clone(), forms[2].clone());
        let mut exported = engine.zeroed_state();
        let mut out = Vec::new();
        for (k, u) in inputs.iter().enumerate() {
            if k == s - 3 {
                engine.switch_form(&mut f1).unwrap(); // 1 flown from s − 3
            }
            if k == s - 1 {
                engine.switch_form(&mut f2).unwrap(); // 2 flown at s − 1
            }
            if k == s {
                engine.export_state_deferred(&mut exported).unwrap();
                assert!(exported.has_pending(), "{kind:?}: blocks of three configurations are pending");
                engine.switch_form(&mut f1).unwrap(); // back to 0, which is replayed
            }
            if k == n {
                let mut delta =
                    EngineState::replay_correction(forms[0].kernels(), &history, &exported).unwrap();
                engine.add_state(&mut delta).unwrap();
            }
            let mut g = vec![0.0; 3];
            engine.respond(u, &mut g);
            engine.advance();
            history.push(u);
            out.push(g);
        }
        let schedule: Vec<usize> = (0..cycles)
            .map(|k| match k {
                _ if k + 3 < s => 0,
                _ if k + 1 < s => 1,
                _ if k < s => 2,
                _ => 0,
            })
            .collect();
        let continued = continue_reference(&systems.iter().collect::<Vec<_>>(), &schedule, &inputs);
        let all_along = systems[0].simulate(&inputs);
        let e_between = rel_err(&out[..n], &continued[..n]);
        let e_after = rel_err(&out[n..], &all_along[n..]);
        assert!(e_between < 1e-12, "{kind:?}: continue until the correction {e_between:e}");
        assert!(e_after < 1e-11, "{kind:?}: after the replay {e_after:e}");
    }
}
