//! The two-speed split ([`convo_engine::split`]) against the convolution sum
//! written out here: its error within the bound it states, the bound attained
//! by the worst input, exactness for block-held inputs, and the switches.

mod common;

use common::{arb_spec_sized, fly};
use convo_engine::{
    Engine, EngineSpec, EngineState, Form, InputHistory, Kernels, PairKernel, SplitForm, StrategyKind,
};
use proptest::prelude::*;

/// `z_{i,N} = Σ_pairs Σ_{K≤N} F_{j,K} v[N − K]`, with inputs at `K ≥ s` through `new`.
fn convolution(old: &EngineSpec, new: &EngineSpec, s: usize, x: &[Vec<f64>]) -> Vec<Vec<f64>> {
    (0..x.len())
        .map(|nn| {
            let mut z = vec![0.0; old.n_outputs];
            for (k, f) in x.iter().enumerate().take(nn + 1) {
                for pair in &(if k < s { old } else { new }).pairs {
                    if let Some(w) = pair.taps.get(nn - k) {
                        z[pair.output] += f[pair.input] * w;
                    }
                }
            }
            z
        })
        .collect()
}

fn split_form(spec: &EngineSpec, n: usize, head: usize) -> SplitForm {
    match Form::prepare(Kernels::new(spec).unwrap(), StrategyKind::Split { n, head }) {
        Form::Split(f) => *f,
        other => panic!("prepared {}", other.strategy_name()),
    }
}

/// Largest |got − want| per output over the cycles.
fn worst(got: &[Vec<f64>], want: &[Vec<f64>]) -> Vec<f64> {
    let mut e = vec![0.0f64; want[0].len()];
    for (g, w) in got.iter().zip(want) {
        for (i, (a, b)) in g.iter().zip(w).enumerate() {
            e[i] = e[i].max((a - b).abs());
        }
    }
    e
}

/// Rounding allowance: far below any bound worth stating.
const ROUND: f64 = 1e-11;

/// Random inputs in [−1, 1] (about a quarter exactly zero).
fn inputs(m: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
    common::arb_inputs(m, 80..200)
}

/// A smooth tail: a head of random taps, then a slowly decaying oscillation.
fn smooth_kernel(len: usize, seed: usize) -> Vec<f64> {
    (0..len)
        .map(|k| {
            let t = k as f64;
            if k < 6 {
                ((seed + k) as f64 * 1.7).sin()
            } else {
                0.3 * (-t / 60.0).exp() * (t / 15.0 + seed as f64).cos()
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn error_is_within_the_steady_bound_which_is_within_the_guaranteed_one(
        (spec, x) in arb_spec_sized(3, 60, 0).prop_flat_map(|s| { let m = s.n_inputs; (Just(s), inputs(m)) }),
        n in 1usize..6,
        extra in 0usize..8,
    ) {
        let head = n + extra;
        let form = split_form(&spec, n, head);
        let (steady, guaranteed) = (form.steady_bound(1.0, f64::INFINITY), form.error_bound(1.0, f64::INFINITY));
        let mut engine = Engine::from_form(Form::Split(Box::new(form)));
        let got = fly(&mut engine, &x);
        let want = convolution(&spec, &spec, usize::MAX, &x);
        for (i, e) in worst(&got, &want).into_iter().enumerate() {
            prop_assert!(e <= steady[i] + ROUND, "output {i}: error {e} > steady bound {}", steady[i]);
            prop_assert!(steady[i] <= guaranteed[i] + ROUND, "output {i}: {} > {}", steady[i], guaranteed[i]);
        }
    }

    #[test]
    fn smooth_inputs_are_within_the_bound_for_their_steps(
        spec in arb_spec_sized(3, 60, 0),
        n in 2usize..6,
        (freq, phase) in (0.001f64..0.2, 0.0f64..6.3),
    ) {
        let m = spec.n_inputs;
        // F_j = sin(ω k + φ_j): steps at most ω.
        let x: Vec<Vec<f64>> = (0..160).map(|k| (0..m).map(|j| (freq * k as f64 + phase * (j + 1) as f64).sin()).collect()).collect();
        let form = split_form(&spec, n, n + 3);
        let steady = form.steady_bound(1.0, freq);
        let got = fly(&mut Engine::from_form(Form::Split(Box::new(form))), &x);
        let want = convolution(&spec, &spec, usize::MAX, &x);
        for (i, e) in worst(&got, &want).into_iter().enumerate() {
            prop_assert!(e <= steady[i] + ROUND, "output {i}: error {e} > {}", steady[i]);
        }
    }

    #[test]
    fn inputs_held_over_each_block_pass_exactly(
        spec in arb_spec_sized(3, 60, 0),
        n in 2usize..6,
        levels in proptest::collection::vec(-1.0f64..1.0, 3 * 40),
    ) {
        let m = spec.n_inputs;
        // F_{Mn+r} = F_M for every r: block M's value for input j is levels[M·m + j].
        let x: Vec<Vec<f64>> = (0..40 / m * n).map(|k| (0..m).map(|j| levels[(k / n) * m + j]).collect()).collect();
        let mut engine = Engine::with_kind(&spec, StrategyKind::Split { n, head: n + 2 }).unwrap();
        let got = fly(&mut engine, &x);
        let want = convolution(&spec, &spec, usize::MAX, &x);
        for e in worst(&got, &want) {
            prop_assert!(e < ROUND, "error {e}");
        }
    }
}

#[test]
fn the_steady_bound_is_attained_by_the_worst_input() {
    let (n, h, len) = (4, 8, 90);
    let v = smooth_kernel(len, 3);
    let spec = EngineSpec {
        n_inputs: 1,
        n_outputs: 1,
        output_order: vec![0],
        pairs: vec![PairKernel { input: 0, output: 0, taps: v.clone() }],
        tail: None,
    };
    let bound = split_form(&spec, n, h).steady_bound(1.0, f64::INFINITY)[0];
    assert!(bound > 1e-4, "a non-trivial tail: {bound}");
    // The mean of v over each block's lags, written out again, and for each
    // phase the input making every block's error add up at cycle N.
    let at = |k: usize| v.get(k).copied().unwrap_or(0.0);
    let mut best = 0.0f64;
    for phase in 0..n {
        let big = (len + 2 * n).div_ceil(n) * n + phase; // N ≡ phase (mod n), beyond every kernel
        let mut x = vec![vec![0.0]; big + 1];
        for d in (h + n - 1..len + n - 1).filter(|d| d % n == phase) {
            let a = (0..n).map(|r| at(d - r)).sum::<f64>() / n as f64;
            for r in 0..n {
                x[big - d + r][0] = (at(d - r) - a).signum();
            }
        }
        let mut engine = Engine::from_form(Form::Split(Box::new(split_form(&spec, n, h))));
        let got = fly(&mut engine, &x);
        let want = convolution(&spec, &spec, usize::MAX, &x);
        best = best.max((got[big][0] - want[big][0]).abs());
    }
    assert!((best - bound).abs() < 1e-12, "worst error {best}, stated bound {bound}");
}

#[test]
fn a_smooth_tail_adds_little_and_saves_most_of_the_work() {
    let (n, h, len) = (4, 16, 700);
    let spec = EngineSpec {
        n_inputs: 2,
        n_outputs: 1,
        output_order: vec![0],
        pairs: (0..2).map(|j| PairKernel { input: j, output: 0, taps: smooth_kernel(len, j) }).collect(),
        tail: None,
    };
    let form = split_form(&spec, n, h);
    let direct = Kernels::new(&spec).unwrap().total_taps() as f64;
    assert!(form.work_per_cycle() < 0.3 * direct, "{} of {direct}", form.work_per_cycle());
    // The worst input (±1 chatter) may meet most of the tail's variation; an
    // input moving at most 0.01 per cycle a few hundredths of it.
    let peak: f64 = spec.pairs.iter().map(|p| p.taps.iter().map(|v| v.abs()).sum::<f64>()).sum();
    let (chatter, smooth) = (form.error_bound(1.0, f64::INFINITY)[0], form.error_bound(1.0, 0.01)[0]);
    assert!(
        chatter < 0.1 * peak && smooth < 0.002 * peak,
        "bounds {chatter}, {smooth} against Σ|v| = {peak}"
    );
}

#[test]
fn integrated_outputs_and_short_pairs_are_flown_exactly() {
    let spec = EngineSpec {
        n_inputs: 1,
        n_outputs: 3,
        output_order: vec![1, 0, 2],
        pairs: vec![
            PairKernel { input: 0, output: 0, taps: smooth_kernel(80, 1) },
            PairKernel { input: 0, output: 1, taps: smooth_kernel(9, 2) },
            PairKernel { input: 0, output: 2, taps: smooth_kernel(60, 3) },
        ],
        tail: None,
    };
    let form = split_form(&spec, 4, 5);
    assert_eq!(form.split_pairs(), 0);
    assert_eq!(form.error_bound(1.0, f64::INFINITY), vec![0.0; 3]);
    let x: Vec<Vec<f64>> = (0..150).map(|k| vec![((k * 7919) % 13) as f64 / 6.0 - 1.0]).collect();
    let got = fly(&mut Engine::from_form(Form::Split(Box::new(form))), &x);
    let want = fly(&mut Engine::new(&spec).unwrap(), &x);
    for e in worst(&got, &want) {
        assert!(e < ROUND, "error {e}");
    }
}

/// Two configurations of one vehicle with smooth tails, and bounded inputs.
fn two_configurations() -> (EngineSpec, EngineSpec, Vec<Vec<f64>>) {
    let make = |seed: usize, len: usize| EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 0],
        pairs: (0..4)
            .map(|c| PairKernel { input: c % 2, output: c / 2, taps: smooth_kernel(len - 7 * c, seed + c) })
            .collect(),
        tail: None,
    };
    let x = (0..400).map(|k| vec![((k as f64) * 0.37).sin(), (((k * 31) % 17) as f64) / 8.5 - 1.0]).collect();
    (make(1, 120), make(9, 100), x)
}

#[test]
fn continue_keeps_past_inputs_on_the_old_kernels_within_both_bounds() {
    let (a, b, x) = two_configurations();
    let kind = StrategyKind::Split { n: 5, head: 12 };
    for s in [0, 1, 37, 40, 203] {
        let mut forms = Form::for_configurations(&[a.clone(), b.clone()], kind).unwrap();
        let bounds: Vec<Vec<f64>> = forms
            .iter()
            .map(|f| match f {
                Form::Split(f) => f.error_bound(1.0, f64::INFINITY),
                _ => unreachable!(),
            })
            .collect();
        let mut new = forms.pop().unwrap();
        let mut engine = Engine::from_form(forms.pop().unwrap());
        let mut got = fly(&mut engine, &x[..s]);
        engine.switch_form(&mut new).unwrap();
        assert_eq!(new.strategy_name(), "split");
        got.extend(fly(&mut engine, &x[s..]));
        let want = convolution(&a, &b, s, &x);
        for (i, e) in worst(&got, &want).into_iter().enumerate() {
            let bound = bounds[0][i] + bounds[1][i];
            assert!(e <= bound + ROUND, "switch at {s}, output {i}: error {e} > {bound}");
        }
    }
}

#[test]
fn an_exported_state_imported_into_another_split_engine_flies_on_identically() {
    let (a, _, x) = two_configurations();
    let kind = StrategyKind::Split { n: 4, head: 10 };
    let mut first = Engine::with_kind(&a, kind).unwrap();
    let mut second = Engine::with_kind(&a, kind).unwrap();
    let s = 97; // mid-block: the export completes the block's piece so far at once
    fly(&mut first, &x[..s]);
    let other: Vec<Vec<f64>> = x[..s].iter().map(|f| f.iter().map(|v| -0.5 * v).collect()).collect();
    fly(&mut second, &other);
    let mut state = first.zeroed_state();
    first.export_state(&mut state).unwrap();
    second.import_state(&state).unwrap();
    let (g1, g2) = (fly(&mut first, &x[s..]), fly(&mut second, &x[s..]));
    for (u, w) in g1.iter().flatten().zip(g2.iter().flatten()) {
        assert!((u - w).abs() < 1e-13, "{u} vs {w}");
    }
}

#[test]
fn replay_from_the_correction_on_is_the_new_configuration_within_its_bound() {
    replay_within_bound(false);
}

/// The `replay` switch as the flight loop makes it: the deferred export.
#[test]
fn a_deferred_replay_is_the_new_configuration_within_its_bound() {
    replay_within_bound(true);
}

/// A `replay` switch at a mid-block boundary; `deferred`: through
/// `export_state_deferred`, the pending work completed off the thread.
fn replay_within_bound(deferred: bool) {
    let (a, b, x) = two_configurations();
    let kind = StrategyKind::Split { n: 5, head: 10 };
    let mut forms = Form::for_configurations(&[a, b.clone()], kind).unwrap();
    let bound = match &forms[1] {
        Form::Split(f) => f.error_bound(1.0, f64::INFINITY),
        _ => unreachable!(),
    };
    let new_kernels = forms[1].kernels().clone();
    let mut new = forms.pop().unwrap();
    let mut engine = Engine::from_form(forms.pop().unwrap());
    let (s, n) = (143, 171);
    let mut history = InputHistory::new(2, new_kernels.capacity().iter().copied().max().unwrap() + 40);
    let mut exported = engine.zeroed_state();
    let mut got = fly(&mut engine, &x[..s]);
    if deferred {
        engine.export_state_deferred(&mut exported).unwrap();
        assert!(exported.has_pending(), "mid-block, a piece and a block being folded are pending");
    } else {
        engine.export_state(&mut exported).unwrap();
    }
    engine.switch_form(&mut new).unwrap();
    got.extend(fly(&mut engine, &x[s..n]));
    for f in &x[..n] {
        history.push(f);
    }
    let mut delta = EngineState::replay_correction(&new_kernels, &history, &exported).unwrap();
    engine.add_state(&mut delta).unwrap();
    got.extend(fly(&mut engine, &x[n..]));
    let want = convolution(&b, &b, 0, &x);
    for (i, e) in worst(&got[n..], &want[n..]).into_iter().enumerate() {
        assert!(e <= bound[i] + ROUND, "output {i}: error {e} > {}", bound[i]);
    }
}

#[test]
fn a_split_engine_refuses_another_strategy_s_form() {
    let (a, b, _) = two_configurations();
    let mut engine = Engine::with_kind(&a, StrategyKind::Split { n: 4, head: 8 }).unwrap();
    let mut direct = Form::prepare(
        Kernels::for_configurations(&[a.clone(), b.clone()]).unwrap().remove(1),
        StrategyKind::Direct,
    );
    assert!(engine.switch_form(&mut direct).is_err());
    let mut other_n =
        Form::for_configurations(&[a, b], StrategyKind::Split { n: 5, head: 8 }).unwrap().remove(1);
    assert!(engine.switch_form(&mut other_n).is_err());
}

#[test]
fn the_planner_splits_only_within_the_allowed_error_and_keeps_its_bound() {
    let spec = EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 0],
        pairs: (0..4)
            .map(|c| PairKernel { input: c % 2, output: c / 2, taps: smooth_kernel(700, c) })
            .collect(),
        tail: None,
    };
    let kernels = Kernels::new(&spec).unwrap();
    // A model where transforms are dear, so the exact choice is the direct form.
    let model = convo_engine::CostModel::flat(1.0, 50.0, vec![(16, 1e6), (4096, 1e9)]);
    let (exact, bound) = convo_engine::split::plan_within(&kernels, &model, 0.0, f64::INFINITY);
    assert_eq!((exact.choice.kind, bound), (StrategyKind::Direct, 0.0));
    let too_tight = convo_engine::split::plan_within(&kernels, &model, 1e-6, f64::INFINITY);
    assert_eq!(too_tight.0.choice.kind, StrategyKind::Direct);
    let tol = 0.1;
    let (plan, bound) = convo_engine::split::plan_within(&kernels, &model, tol, f64::INFINITY);
    assert!(matches!(plan.choice.kind, StrategyKind::Split { .. }), "{plan:?}");
    assert!(
        bound <= tol && plan.mean_ns < 0.6 * exact.mean_ns && plan.worst_ns <= 2.0 * plan.mean_ns,
        "{plan:?}"
    );
    // Flown: within the stated bound of the convolution sum, relative to Σ|v| of each output.
    let x: Vec<Vec<f64>> =
        (0..900).map(|k| vec![((k * 7919) % 101) as f64 / 50.0 - 1.0, ((k as f64) * 0.3).cos()]).collect();
    let got = fly(&mut Engine::from_form(plan.prepare(kernels)), &x);
    let want = convolution(&spec, &spec, usize::MAX, &x);
    for (i, e) in worst(&got, &want).into_iter().enumerate() {
        let scale: f64 = spec
            .pairs
            .iter()
            .filter(|p| p.output == i)
            .map(|p| p.taps.iter().map(|v| v.abs()).sum::<f64>())
            .sum();
        assert!(e <= bound * scale + ROUND, "output {i}: error {e} > {}", bound * scale);
    }
}

/// `z_N` with input `F_K` through the kernels of `specs[config[K]]` (order 0): the sum written out.
fn convolution_per_input(specs: &[EngineSpec], config: &[usize], x: &[Vec<f64>]) -> Vec<Vec<f64>> {
    (0..x.len())
        .map(|nn| {
            let mut z = vec![0.0; specs[0].n_outputs];
            for (k, f) in x.iter().enumerate().take(nn + 1) {
                for pair in &specs[config[k]].pairs {
                    if let Some(w) = pair.taps.get(nn - k) {
                        z[pair.output] += f[pair.input] * w;
                    }
                }
            }
            z
        })
        .collect()
}

/// Flies `x` switching (`continue`) before each cycle of `at`; returns the
/// outputs and the configuration each input went through.
fn fly_switching(forms: &mut Vec<Form>, at: &[usize], x: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut other = forms.pop().unwrap();
    let mut engine = Engine::from_form(forms.pop().unwrap());
    let (mut got, mut from) = (Vec::new(), 0);
    for &t in at {
        got.extend(fly(&mut engine, &x[from..t]));
        engine.switch_form(&mut other).unwrap();
        from = t;
    }
    got.extend(fly(&mut engine, &x[from..]));
    let config = (0..x.len()).map(|k| at.iter().filter(|&&t| t <= k).count() % 2).collect();
    (got, config)
}

fn switch_cycles(gaps: &[usize], len: usize) -> Vec<usize> {
    let mut at: Vec<usize> = gaps
        .iter()
        .scan(0, |t, g| {
            *t += g;
            Some(*t)
        })
        .filter(|&t| t < len)
        .collect();
    at.dedup();
    at
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A switch cuts the block into pieces, each folded with its own form
    /// by its own block mean: for inputs held over each piece (changing only
    /// at block boundaries and switches, 1, 2, 3, … cycles apart) the split
    /// is exact, every input through the kernels flown at its cycle.
    #[test]
    fn switches_cut_blocks_into_pieces_exact_for_inputs_held_over_each_piece(
        (a, b, x, _s, _n) in common::arb_pair((60, 60), 0, 80..200, 100),
        gaps in proptest::collection::vec(1usize..7, 1..16),
        n in 2usize..6,
        extra in 0usize..6,
    ) {
        let at = switch_cycles(&gaps, x.len());
        // Inputs held from one event (block boundary or switch) to the next.
        let mut held = x.clone();
        for k in 1..held.len() {
            if k % n != 0 && !at.contains(&k) {
                held[k] = held[k - 1].clone();
            }
        }
        let mut forms = Form::for_configurations(&[a.clone(), b.clone()], StrategyKind::Split { n, head: n + extra }).unwrap();
        let (got, config) = fly_switching(&mut forms, &at, &held);
        let want = convolution_per_input(&[a, b], &config, &held);
        for (i, e) in worst(&got, &want).into_iter().enumerate() {
            prop_assert!(e < ROUND, "switches at {at:?}, output {i}: error {e}");
        }
    }

    /// Any inputs, switches 1, 2, 3, … cycles apart: within both
    /// configurations' guaranteed bounds (module doc).
    #[test]
    fn rapid_switches_stay_within_both_bounds(
        (a, b, x, _s, _n) in common::arb_pair((60, 60), 0, 80..200, 100),
        gaps in proptest::collection::vec(1usize..7, 1..16),
        n in 2usize..6,
    ) {
        let at = switch_cycles(&gaps, x.len());
        let mut forms = Form::for_configurations(&[a.clone(), b.clone()], StrategyKind::Split { n, head: n + 3 }).unwrap();
        let bounds: Vec<Vec<f64>> = forms.iter().map(|f| match f {
            Form::Split(f) => f.error_bound(1.0, f64::INFINITY),
            _ => unreachable!(),
        }).collect();
        let (got, config) = fly_switching(&mut forms, &at, &x);
        let want = convolution_per_input(&[a, b], &config, &x);
        for (i, e) in worst(&got, &want).into_iter().enumerate() {
            let bound = bounds[0][i] + bounds[1][i];
            prop_assert!(e <= bound + ROUND, "switches at {at:?}, output {i}: error {e} > {bound}");
        }
    }

    /// The deferred export (the `replay` switch's first step), completed off
    /// the thread, is the export that completes the work at once; and
    /// imported, it flies on as the engine it came from.
    #[test]
    fn a_deferred_export_completed_is_the_complete_export(
        (a, b, x, s, _n) in common::arb_pair((60, 60), 0, 120..200, 100),
        gap in 1usize..6,
        n in 2usize..6,
    ) {
        let forms = Form::for_configurations(&[a.clone(), b], StrategyKind::Split { n, head: n + 2 }).unwrap();
        let (mut engines, states) = common::completing_and_deferred_exports(&forms, &x, s.saturating_sub(gap), s);
        prop_assert!(!states[1].has_pending());
        for (i, diff) in common::partial_answer_differences(&states[0], &states[1], a.n_outputs).into_iter().enumerate() {
            prop_assert!(diff < ROUND, "output {i} differs by {diff}");
        }
        // Both engines fly on alike (each folds the cut pieces as its copy did).
        let (g0, g1) = (fly(&mut engines[0], &x[s..]), fly(&mut engines[1], &x[s..]));
        prop_assert!(worst(&g0, &g1).into_iter().all(|e| e < ROUND));
        let mut to = Engine::from_form(forms[1].clone());
        fly(&mut to, &vec![vec![0.0; a.n_inputs]; s]);
        to.import_state(&states[1]).unwrap();
        let g2 = fly(&mut to, &x[s..]);
        prop_assert!(worst(&g1, &g2).into_iter().all(|e| e < ROUND));
    }
}
