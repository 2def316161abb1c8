//! Every strategy against the independent references: the convolution sum
//! written out (tests/common), the exact zero-order-hold recursion of a
//! state-space model, and the switch semantics (`continue` against the sum
//! with old kernels for past inputs and new ones after; `replay` against the
//! new configuration flown from the start), with small partition blocks so
//! that every level of the partitioned form is exercised by short kernels.

mod common;

use common::{
    arb_inputs, arb_pair, arb_spec, completing_and_deferred_exports, fly, partial_answer_differences,
    reference, reference_switched, rel_err,
};
use convo_engine::{Engine, EngineSpec, EngineState, Form, InputHistory, Layout, PairKernel, StrategyKind};
use proptest::prelude::*;

const TOL: f64 = 1e-9;

/// The strategies under test: the direct form and partitioned layouts from
/// one-tap blocks (every cycle seals a block) to the default.
fn kinds() -> Vec<StrategyKind> {
    let p = |first_block, max_block| StrategyKind::Partitioned { first_block, max_block };
    vec![StrategyKind::Direct, p(1, 1), p(1, 4), p(2, 8), p(4, 4), StrategyKind::PARTITIONED]
}

/// Flies the first of `forms` (of `a` and `b`) over `x[..s]`, switches
/// `continue` to the second and flies the rest: what it flew, the sum
/// written out with `a`'s kernels for the inputs before `s` and `b`'s
/// after, and the form given back.
fn fly_continue(
    mut forms: Vec<Form>,
    a: &EngineSpec,
    b: &EngineSpec,
    x: &[Vec<f64>],
    s: usize,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Form) {
    let mut new = forms.pop().unwrap();
    let mut engine = Engine::from_form(forms.pop().unwrap());
    let mut got = fly(&mut engine, &x[..s]);
    engine.switch_form(&mut new).unwrap();
    got.extend(fly(&mut engine, &x[s..]));
    let orders = engine.output_order().to_vec();
    let want = reference_switched(&a.raised_to(&orders).unwrap(), &b.raised_to(&orders).unwrap(), s, x);
    (got, want, new)
}

fn arb_case(max_len: usize, max_order: u8) -> impl Strategy<Value = (EngineSpec, Vec<Vec<f64>>)> {
    arb_spec(max_len, max_order).prop_flat_map(|spec| {
        let m = spec.n_inputs;
        (Just(spec), arb_inputs(m, 1..130))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn every_strategy_is_the_convolution_sum((spec, inputs) in arb_case(90, 2)) {
        let want = reference(&spec, &inputs);
        for kind in kinds() {
            let got = fly(&mut Engine::with_kind(&spec, kind).unwrap(), &inputs);
            prop_assert!(rel_err(&got, &want) < TOL, "{kind:?}: error {}", rel_err(&got, &want));
        }
    }

    /// Pairs held whole in the direct form beside cut ones, and the
    /// planner's choice under a cost model that favours the FFT: the same sum.
    #[test]
    fn planned_forms_are_the_convolution_sum((spec, inputs) in arb_case(90, 2), below in 0usize..60) {
        let want = reference(&spec, &inputs);
        let kind = StrategyKind::Partitioned { first_block: 2, max_block: 8 };
        let kernels = convo_engine::Kernels::new(&spec).unwrap();
        let form = Form::prepare_choice(kernels.clone(), convo_engine::Choice { kind, direct_below: below });
        let got = fly(&mut Engine::from_form(form), &inputs);
        prop_assert!(rel_err(&got, &want) < TOL, "direct below {below}: error {}", rel_err(&got, &want));
        let plan = convo_engine::plan(&kernels, &cheap_fft());
        let got = fly(&mut Engine::from_form(plan.prepare(kernels)), &inputs);
        prop_assert!(rel_err(&got, &want) < TOL, "{plan:?}: error {}", rel_err(&got, &want));
    }

    /// The schedule's item costs decide only when each item runs: forms
    /// whose costs are stated far apart (so their products are cut into
    /// other chunks, their transforms staged otherwise, and the supply mixes
    /// both forms' units across a `continue` switch) fly the convolution sum.
    #[test]
    fn any_item_costs_fly_the_convolution_sum(
        (a, b, x, s, _) in arb_pair((50, 70), 2, 20..140, 100),
        fa in proptest::array::uniform7(0.01f64..50.0),
        fb in proptest::array::uniform7(0.01f64..50.0),
    ) {
        // Blocks up to 16: 17 bins, cut into chunks of 8 where products are dear.
        let kind = StrategyKind::Partitioned { first_block: 2, max_block: 16 };
        let mut forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
        for (form, f) in forms.iter_mut().zip([fa, fb]) {
            let Form::Partitioned(p) = form else { unreachable!("a partitioned form") };
            let levels = p.layout().levels().iter().map(|l| (l.block, f)).collect();
            p.recost(&convo_engine::ItemCosts::from_factors(levels));
        }
        let (got, want, _) = fly_continue(forms, &a, &b, &x, s);
        prop_assert!(rel_err(&got, &want) < TOL, "factors {fa:?} / {fb:?}: error {}", rel_err(&got, &want));
    }

    #[test]
    fn continue_for_every_strategy((a, b, x, s, _) in arb_pair((50, 70), 2, 20..140, 100)) {
        for kind in kinds() {
            let forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
            let (got, want, new) = fly_continue(forms, &a, &b, &x, s);
            prop_assert!(rel_err(&got, &want) < TOL, "{kind:?}: error {}", rel_err(&got, &want));
            // The old form came back: it flies `a` again.
            prop_assert_eq!(new.kernels(), &convo_engine::Kernels::for_configurations(&[a.clone(), b.clone()]).unwrap()[0]);
        }
    }

    /// Many `continue` switches back and forth, some closer together than a
    /// block (so pending blocks of two or three configurations overlap and
    /// the job buffers run out): every input through the kernels flown at
    /// its cycle, as the sum written out with the configuration of each input.
    #[test]
    fn many_continue_switches_for_every_strategy(
        (a, b, x, _s, _n) in arb_pair((50, 70), 2, 20..140, 100),
        gaps in proptest::collection::vec(1usize..30, 1..10),
    ) {
        let mut at: Vec<usize> = gaps.iter().scan(0, |t, g| { *t += g; Some(*t) }).filter(|&t| t < x.len()).collect();
        at.dedup();
        for kind in kinds() {
            let mut forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
            let mut other = forms.pop().unwrap();
            let mut engine = Engine::from_form(forms.pop().unwrap());
            let mut got = Vec::new();
            let mut from = 0;
            for &t in &at {
                got.extend(fly(&mut engine, &x[from..t]));
                engine.switch_form(&mut other).unwrap();
                from = t;
            }
            got.extend(fly(&mut engine, &x[from..]));
            let orders = engine.output_order().to_vec();
            let specs = [a.raised_to(&orders).unwrap(), b.raised_to(&orders).unwrap()];
            // Input K flies configuration (switches at or before K) mod 2.
            let config: Vec<usize> = (0..x.len()).map(|k| at.iter().filter(|&&t| t <= k).count() % 2).collect();
            let want = reference_per_input(&specs, &config, &x);
            prop_assert!(rel_err(&got, &want) < TOL, "{kind:?}, switches at {at:?}: error {}", rel_err(&got, &want));
        }
    }

    #[test]
    fn replay_for_every_strategy((a, b, x, s, n) in arb_pair((50, 70), 2, 20..140, 100)) {
        for kind in kinds() {
            let forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
            let window = forms[0].kernels().capacity().iter().copied().max().unwrap() + 40;
            let mut engine = Engine::from_form(forms[0].clone());
            let mut new = forms[1].clone();
            let mut history = InputHistory::new(x[0].len(), window);
            let mut exported = engine.zeroed_state();
            let mut got = fly(&mut engine, &x[..s]);
            engine.export_state(&mut exported).unwrap();
            engine.switch_form(&mut new).unwrap();
            got.extend(fly(&mut engine, &x[s..n]));
            x[..n].iter().for_each(|f| history.push(f));
            let mut delta = EngineState::replay_correction(forms[1].kernels(), &history, &exported).unwrap();
            engine.add_state(&mut delta).unwrap();
            got.extend(fly(&mut engine, &x[n..]));
            let orders = engine.output_order().to_vec();
            let want = reference(&b.raised_to(&orders).unwrap(), &x);
            prop_assert!(rel_err(&got[n..], &want[n..]) < TOL, "{kind:?}: error {}", rel_err(&got[n..], &want[n..]));
        }
    }

    /// `continue` switches 1, 2, 3, … cycles apart (several configurations
    /// pending in one block), then a `replay` with the deferred export (the
    /// pending work copied, completed off the cycle thread): `continue`
    /// until the correction (every input through the kernels flown at its
    /// cycle), then the new configuration as if flown from the start.
    #[test]
    fn rapid_switches_then_a_deferred_replay_for_every_strategy(
        (a, b, x, s, n) in arb_pair((50, 70), 2, 40..140, 100),
        gaps in proptest::collection::vec(1usize..5, 1..12),
    ) {
        // Switches before the replay's boundary s, the last one leaving `a` flown.
        let mut at: Vec<usize> = gaps.iter().scan(0, |t, g| { *t += g; Some(*t) }).filter(|&t| t < s).collect();
        if at.len() % 2 == 1 {
            at.pop();
        }
        for kind in kinds() {
            let forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
            let window = forms[0].kernels().capacity().iter().copied().max().unwrap() + 140;
            let mut engine = Engine::from_form(forms[0].clone());
            let mut other = forms[1].clone();
            let mut history = InputHistory::new(x[0].len(), window);
            let mut exported = engine.zeroed_state();
            let mut got = Vec::new();
            let mut from = 0;
            for &t in &at {
                got.extend(fly(&mut engine, &x[from..t]));
                engine.switch_form(&mut other).unwrap();
                from = t;
            }
            got.extend(fly(&mut engine, &x[from..s]));
            engine.export_state_deferred(&mut exported).unwrap();
            // A state with work pending is refused on the cycle thread.
            if exported.has_pending() {
                prop_assert_eq!(engine.import_state(&exported), Err(convo_engine::SwitchError::PendingWork));
            }
            engine.switch_form(&mut other).unwrap();
            got.extend(fly(&mut engine, &x[s..n]));
            x[..n].iter().for_each(|f| history.push(f));
            let mut delta = EngineState::replay_correction(forms[1].kernels(), &history, &exported).unwrap();
            engine.add_state(&mut delta).unwrap();
            got.extend(fly(&mut engine, &x[n..]));
            let orders = engine.output_order().to_vec();
            let specs = [a.raised_to(&orders).unwrap(), b.raised_to(&orders).unwrap()];
            let mut switches = at.clone();
            switches.push(s);
            let config: Vec<usize> = (0..x.len()).map(|k| switches.iter().filter(|&&t| t <= k).count() % 2).collect();
            let interim = reference_per_input(&specs, &config, &x);
            prop_assert!(rel_err(&got[..n], &interim[..n]) < TOL, "{kind:?}, switches at {at:?}: continue until the correction");
            let want = reference(&specs[1], &x);
            prop_assert!(rel_err(&got[n..], &want[n..]) < TOL, "{kind:?}: error {}", rel_err(&got[n..], &want[n..]));
        }
    }

    /// The deferred export, completed off the thread, is the export that
    /// completes the work at once (and either, imported, flies on exactly).
    #[test]
    fn a_deferred_export_completed_is_the_complete_export(
        (a, b, x, s, _n) in arb_pair((50, 70), 2, 20..140, 100),
        gap in 1usize..6,
    ) {
        for kind in kinds() {
            let forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
            // Two engines through the same flight: a at first, b from cycle t on.
            let (mut engines, states) = completing_and_deferred_exports(&forms, &x, s.saturating_sub(gap), s);
            prop_assert!(!states[1].has_pending());
            let scale = states[0].partial_answers.output(0).iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (i, diff) in partial_answer_differences(&states[0], &states[1], a.n_outputs).into_iter().enumerate() {
                prop_assert!(diff < 1e-12 * scale, "{kind:?}: output {i} differs by {diff}");
            }
            prop_assert_eq!(&states[0].integrators, &states[1].integrators);
            // The completed state, imported into an engine flying b, flies on as the engine it came from.
            let mut to = Engine::from_form(forms[1].clone());
            fly(&mut to, &vec![vec![0.0; a.n_inputs]; s]);
            to.import_state(&states[1]).unwrap();
            let want = fly(&mut engines[1], &x[s..]);
            let got = fly(&mut to, &x[s..]);
            prop_assert!(rel_err(&got, &want) < TOL, "{kind:?}: error {}", rel_err(&got, &want));
        }
    }

    /// A state exported from one strategy, imported into another, flies on
    /// exactly: the partial answers mean the same in every strategy.
    #[test]
    fn state_moves_between_strategies((a, _b, x, s, _n) in arb_pair((50, 70), 2, 20..140, 100)) {
        let mut direct = Engine::new(&a).unwrap();
        let want = fly(&mut direct, &x);
        for kind in kinds() {
            let mut from = Engine::with_kind(&a, kind).unwrap();
            fly(&mut from, &x[..s]);
            let mut state = from.zeroed_state();
            from.export_state(&mut state).unwrap();
            for to_kind in kinds() {
                let mut to = Engine::with_kind(&a, to_kind).unwrap();
                fly(&mut to, &vec![vec![0.0; a.n_inputs]; s]);
                to.import_state(&state).unwrap();
                let got = fly(&mut to, &x[s..]);
                prop_assert!(rel_err(&got, &want[s..]) < TOL, "{kind:?} -> {to_kind:?}");
            }
        }
    }
}

/// `G_N` with input `F_K` convolved with the kernels of `specs[config[K]]`
/// (all at the same orders): the sum written out, then the running sums.
fn reference_per_input(specs: &[EngineSpec], config: &[usize], inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let p = specs[0].n_outputs;
    let mut z = vec![vec![0.0; p]; inputs.len()];
    for (n, zn) in z.iter_mut().enumerate() {
        for (k, f) in inputs.iter().enumerate().take(n + 1) {
            for pair in &specs[config[k]].pairs {
                if let Some(w) = pair.taps.get(n - k) {
                    zn[pair.output] += f[pair.input] * w;
                }
            }
        }
    }
    for i in 0..p {
        for _ in 0..specs[0].output_order[i] {
            let mut sum = 0.0;
            for zn in z.iter_mut() {
                sum += zn[i];
                zn[i] = sum;
            }
        }
    }
    z
}

/// A `continue` swap of the partitioned strategy does no block work on the
/// cycle thread: the jobs in progress are still pending after it, the
/// inputs collected wait in their blocks (each becomes a job of the old
/// form at its block's end), and all is done within the blocks' deadlines.
#[test]
fn a_partitioned_swap_leaves_its_pending_work_for_later_cycles() {
    use convo_engine::{Partitioned, Strategy};
    let spec = |scale: f64| EngineSpec {
        n_inputs: 2,
        n_outputs: 1,
        output_order: vec![0],
        pairs: (0..2)
            .map(|j| PairKernel {
                input: j,
                output: 0,
                taps: (0..300).map(|k| scale / (1 + k + j) as f64).collect(),
            })
            .collect(),
        tail: None,
    };
    let kind = StrategyKind::Partitioned { first_block: 4, max_block: 32 };
    let mut forms = Form::for_configurations(&[spec(1.0), spec(-2.0)], kind).unwrap();
    let mut other = forms.pop().unwrap();
    let Form::Partitioned(form) = forms.pop().unwrap() else { panic!("a partitioned form") };
    let mut strategy = Partitioned::new(form);
    let mut z = [0.0];
    for n in 0..45 {
        strategy.respond(&[1.0, (n as f64).sin()], &mut z);
        strategy.advance();
    }
    let before = strategy.pending_jobs();
    strategy.swap_form(&mut other).unwrap();
    // No job was begun or completed: the collected inputs wait for their blocks' ends.
    assert_eq!(strategy.pending_jobs(), before);
    for _ in 0..2 * 32 {
        strategy.respond(&[0.0, 0.0], &mut z);
        strategy.advance();
    }
    // Then no more than one block in progress per level (4, 8, 16, 32) is left.
    assert!(strategy.pending_jobs() <= 4, "the old form's blocks are done within 2·B_max cycles");
}

/// The default layout's tests above reach a level whose transforms are
/// staged (so the staged FFT's items are what those tests check against the
/// sum), while the smallest blocks keep whole transforms.
#[test]
fn the_tests_fly_staged_transforms() {
    let spec = EngineSpec {
        n_inputs: 2,
        n_outputs: 1,
        output_order: vec![0],
        pairs: (0..2)
            .map(|j| PairKernel {
                input: j,
                output: 0,
                taps: (0..90).map(|k| 1.0 / (1 + k + j) as f64).collect(),
            })
            .collect(),
        tail: None,
    };
    let steps = |kind| match Form::for_configurations(std::slice::from_ref(&spec), kind).unwrap().remove(0) {
        Form::Partitioned(form) => form.transform_steps(),
        _ => panic!("a partitioned form"),
    };
    assert!(steps(StrategyKind::PARTITIONED).iter().any(|s| s.is_some_and(|s| s >= 1)));
    assert!(steps(StrategyKind::Partitioned { first_block: 2, max_block: 8 }).iter().all(Option::is_none));
}

/// The cuts cover every tap once, each level has the cycles its work needs.
#[test]
fn layouts_cover_the_kernel_and_leave_time_for_the_work() {
    for length in [1, 2, 3, 7, 64, 65, 100, 513, 7000, 15000] {
        for (first, max) in [(1, 1), (1, 4), (32, 256), (16, 1024), (64, 64)] {
            let layout = Layout::plan(length, first, max);
            let mut end = layout.head();
            for level in layout.levels() {
                assert_eq!(level.offset, end, "{length} {first} {max}: levels are contiguous");
                assert!(level.offset >= 2 * level.block, "a level's work has B cycles");
                assert!(level.block <= max.next_power_of_two());
                end += level.segments * level.block;
            }
            assert!(end >= length && end < length + layout.levels().last().map_or(length, |l| l.block));
        }
    }
}

/// A lightly damped oscillator `ẋ = A x + B u`, `A = [[−a, ω], [−ω, −a]]`,
/// `B = [0, 1]ᵀ`, `y = x₀ + d·u`: the exact ZOH recursion
/// `x ← Φ x + Γ u`, `Φ = e^{A dt}`, `Γ = A⁻¹(Φ − I) B`, written out with the
/// 2×2 closed forms, against every strategy flying the kernel of its step
/// response `H(t) = d + [A⁻¹(e^{At} − I) B]₀`.
#[test]
fn every_strategy_matches_the_exact_zoh_recursion() {
    let (a, w, d, dt) = (2.5, 3.0, 0.25, 0.01);
    let expm = |t: f64| {
        let (c, s, e) = ((w * t).cos(), (w * t).sin(), (-a * t).exp());
        [[e * c, e * s], [-e * s, e * c]]
    };
    // A⁻¹ = 1/(a² + ω²) · [[−a, −ω], [ω, −a]].
    let inv = |v: [f64; 2]| {
        let k = 1.0 / (a * a + w * w);
        [k * (-a * v[0] - w * v[1]), k * (w * v[0] - a * v[1])]
    };
    let step = |t: f64| {
        let e = expm(t);
        d + inv([e[0][1], e[1][1] - 1.0])[0]
    };
    // Kernel until the response has settled to 1e-15 of its scale.
    let len = ((1e15f64).ln() / a / dt).ceil() as usize;
    let taps: Vec<f64> = (0..len)
        .map(|k| step((k + 1) as f64 * dt) - if k == 0 { 0.0 } else { step(k as f64 * dt) })
        .collect();
    let spec = EngineSpec {
        n_inputs: 1,
        n_outputs: 1,
        output_order: vec![0],
        pairs: vec![PairKernel { input: 0, output: 0, taps }],
        tail: None,
    };
    let u =
        |n: usize| if n < 300 { 1.0 } else { (0.013 * n as f64).sin() + if n % 97 < 5 { 2.0 } else { 0.0 } };
    let (phi, gamma) = (expm(dt), {
        let e = expm(dt);
        inv([e[0][1], e[1][1] - 1.0])
    });
    let cycles = len + 600;
    let mut x = [0.0, 0.0];
    let want: Vec<Vec<f64>> = (0..cycles)
        .map(|n| {
            // y at the end of cycle n, time (n+1)·dt, input held over the cycle.
            x = [
                phi[0][0] * x[0] + phi[0][1] * x[1] + gamma[0] * u(n),
                phi[1][0] * x[0] + phi[1][1] * x[1] + gamma[1] * u(n),
            ];
            vec![x[0] + d * u(n)]
        })
        .collect();
    let inputs: Vec<Vec<f64>> = (0..cycles).map(|n| vec![u(n)]).collect();
    // (One-tap blocks would make a level per tap: the proptests cover them.)
    let kinds = [
        StrategyKind::Direct,
        StrategyKind::Partitioned { first_block: 4, max_block: 16 },
        StrategyKind::PARTITIONED,
    ];
    for kind in kinds {
        let got = fly(&mut Engine::with_kind(&spec, kind).unwrap(), &inputs);
        assert!(rel_err(&got, &want) < 1e-12, "{kind:?}: error {}", rel_err(&got, &want));
    }
}

/// A cost model in which taps are dear and transforms cheap.
fn cheap_fft() -> convo_engine::CostModel {
    convo_engine::CostModel::flat(1.0, 0.01, vec![(16, 1.0), (4096, 300.0)])
}

/// The planner keeps short kernels direct and cuts long ones where the
/// model says the FFT pays, and its prediction is the model's arithmetic.
#[test]
fn planner_follows_the_cost_model() {
    let spec = |len: usize| EngineSpec {
        n_inputs: 4,
        n_outputs: 2,
        output_order: vec![0, 0],
        pairs: (0..8).map(|c| PairKernel { input: c % 4, output: c / 4, taps: vec![0.5; len] }).collect(),
        tail: None,
    };
    let short = convo_engine::Kernels::new(&spec(12)).unwrap();
    let plan = convo_engine::plan(&short, &cheap_fft());
    assert_eq!(plan.choice.kind, StrategyKind::Direct, "12 taps: nothing to cut");
    assert_eq!(plan.mean_ns, 8.0 * 12.0);
    let long = convo_engine::Kernels::new(&spec(5000)).unwrap();
    let plan = convo_engine::plan(&long, &cheap_fft());
    assert!(matches!(plan.choice.kind, StrategyKind::Partitioned { .. }), "{plan:?}");
    assert!(plan.mean_ns < plan.direct_ns / 10.0 && plan.worst_ns <= 2.0 * plan.mean_ns, "{plan:?}");
    assert_eq!(plan.direct_ns, 8.0 * 5000.0);
    // Both strategies are listed with their figures; the chosen one is the plan's.
    let [direct, cut] = &plan.considered[..] else { panic!("two candidates: {plan:?}") };
    assert_eq!(
        (direct.choice.kind, direct.mean_ns, direct.rounding_bound),
        (StrategyKind::Direct, 8.0 * 5000.0, f64::EPSILON / 2.0 * 5000.0)
    );
    assert!(direct.rejected.is_some() && cut.rejected.is_none());
    assert_eq!(
        (cut.choice, cut.mean_ns, cut.rounding_bound),
        (plan.choice, plan.mean_ns, plan.rounding_bound)
    );
    assert_eq!(convo_engine::plan(&short, &cheap_fft()).considered.len(), 1, "nothing to cut in 12 taps");
    // Transforms as dear as taps: the direct form wins.
    let dear = convo_engine::CostModel::flat(1.0, 50.0, vec![(16, 1e4), (4096, 1e7)]);
    let dear_plan = convo_engine::plan(&long, &dear);
    assert_eq!(dear_plan.choice.kind, StrategyKind::Direct);
    assert!(dear_plan.considered[0].rejected.is_none() && dear_plan.considered[1].rejected.is_some());
}

/// The machine is measured once per process: a second model is the first
/// one's measurement (two measurements would differ in their timings), with
/// the tap and bin costs measured once per working-set class (the nearest
/// power of two of taps).
#[test]
fn the_cost_model_is_measured_once_per_process() {
    let (a, b) = (convo_engine::CostModel::calibrate(1000), convo_engine::CostModel::calibrate(1 << 18));
    assert_eq!(a.fft_ns, b.fft_ns);
    assert_eq!((a.cycle_ns, a.pair_ns, a.tail_ns), (b.cycle_ns, b.pair_ns, b.tail_ns));
    assert!(a.fft_ns.iter().all(|&(_, t)| t > 0.0) && a.tap_ns > 0.0 && b.tap_ns > 0.0);
    assert!(a.bin_ns > 0.0 && b.bin_ns > 0.0 && a.cycle_ns > 0.0);
    assert_eq!(convo_engine::CostModel::calibrate(1000), a);
    // 1000 and 4000 taps are both in the smallest class (2¹²): one measurement.
    assert_eq!(convo_engine::CostModel::calibrate(4000), a);
    assert_eq!(convo_engine::CostModel::calibrate(5 << 16), b, "2¹⁸ and 5·2¹⁶ round to one class");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Batch block-FFT convolution of a whole record is the convolution sum.
    #[test]
    fn batch_fft_is_the_convolution_sum((spec, inputs) in arb_case(90, 3)) {
        let want = reference(&spec, &inputs);
        let kernels = convo_engine::Kernels::new(&spec).unwrap();
        let flat: Vec<f64> = inputs.concat();
        let z = convo_engine::batch::convolve(&kernels, &flat);
        let got: Vec<Vec<f64>> = z.chunks(spec.n_outputs).map(|r| r.to_vec()).collect();
        prop_assert_eq!(got.len(), inputs.len());
        prop_assert!(rel_err(&got, &want) < TOL, "error {}", rel_err(&got, &want));
    }
}
