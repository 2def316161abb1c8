//! The planner's logic with injected cost models (no timing: the models
//! are given, so the choice is determined): its choice follows the costs,
//! an accuracy request is honoured (no strategy whose bound exceeds it is
//! chosen, a request no strategy meets is an error), and a forced strategy
//! is the plan whatever its figures. The split's predicted work is checked
//! against its multiply-add count written here from the module's formula.

use convo_engine::plan::{cost, Request};
use convo_engine::{plan_for, Choice, CostModel, EngineSpec, Kernels, PairKernel, PlanError, StrategyKind};

/// 4 pairs of `len` taps, 2 inputs, 2 outputs of order 0: a fast start, then
/// a long, slow, smooth decay (what the split suits).
fn kernels(len: usize) -> Kernels {
    let taps = |seed: usize| -> Vec<f64> {
        (0..len)
            .map(|k| {
                let t = k as f64;
                if k < 6 {
                    ((seed + k) as f64 * 1.7).sin()
                } else {
                    0.3 * (-t / 300.0).exp() * (t / 80.0 + seed as f64).cos()
                }
            })
            .collect()
    };
    Kernels::new(&EngineSpec {
        n_inputs: 2,
        n_outputs: 2,
        output_order: vec![0, 0],
        pairs: (0..4).map(|c| PairKernel { input: c % 2, output: c / 2, taps: taps(c) }).collect(),
        tail: None,
    })
    .unwrap()
}

/// Taps dear, transforms cheap: the FFT pays.
fn cheap_fft() -> CostModel {
    CostModel::flat(1.0, 0.01, vec![(16, 1.0), (4096, 300.0)])
}

/// Transforms dearer than any tap count: the direct form or a split.
fn dear_fft() -> CostModel {
    CostModel::flat(1.0, 50.0, vec![(16, 1e6), (4096, 1e9)])
}

fn split(n: usize, head: usize) -> Choice {
    Choice { kind: StrategyKind::Split { n, head }, direct_below: 0 }
}

#[test]
fn the_choice_follows_the_costs() {
    let k = kernels(2000);
    let exact = Request::default();
    let cheap = plan_for(&k, &cheap_fft(), &exact).unwrap();
    assert!(matches!(cheap.choice.kind, StrategyKind::Partitioned { .. }), "{cheap:?}");
    let dear = plan_for(&k, &dear_fft(), &exact).unwrap();
    assert_eq!(dear.choice.kind, StrategyKind::Direct);
    assert_eq!(dear.mean_ns, 8000.0, "the direct form's 8000 taps at 1 ns");
    for plan in [&cheap, &dear] {
        // The chosen is the cheapest mean among the candidates eligible (no
        // spike), and it is the one listed as chosen.
        let chosen: Vec<_> = plan.considered.iter().filter(|c| c.rejected.is_none()).collect();
        assert_eq!(chosen.len(), 1, "{plan:?}");
        assert_eq!((chosen[0].choice, chosen[0].mean_ns), (plan.choice, plan.mean_ns));
        for c in plan.considered.iter().filter(|c| c.worst_ns <= 2.0 * c.mean_ns) {
            assert!(plan.mean_ns <= c.mean_ns, "{c:?} is cheaper than the plan {plan:?}");
        }
        assert!(
            !plan.forced && plan.error_bound == 0.0 && !plan.considered.iter().any(|c| c.error_bound > 0.0)
        );
    }
}

/// The split's predicted mean is its multiply-adds per cycle times the tap
/// cost: per split pair `H + (n(n−1)/2 + L − H)/n` (convo_engine::split),
/// the head alone for a pair not longer than `H + n`.
#[test]
fn the_split_is_costed_by_its_multiply_adds() {
    let k = kernels(2000);
    let model = CostModel { tap_ns: 2.5, ..dear_fft() };
    for (n, h) in [(2, 8), (4, 16), (5, 64), (8, 8)] {
        let c = cost(&k, split(n, h), &model, f64::INFINITY);
        let per_pair = h as f64 + ((n * (n - 1) / 2) as f64 + (2000 - h) as f64) / n as f64;
        assert!((c.mean_ns - 2.5 * 4.0 * per_pair).abs() < 1e-9 * c.mean_ns, "{n}, {h}: {c:?}");
        assert_eq!(c.cut_pairs, 4);
        assert!(c.error_bound > 0.0 && c.worst_ns >= c.mean_ns);
    }
    // Pairs not longer than the head and one block stay whole: the direct form's cost.
    let short = kernels(20);
    let c = cost(&short, split(4, 16), &model, f64::INFINITY);
    assert_eq!((c.cut_pairs, c.mean_ns, c.error_bound), (0, 2.5 * 80.0, 0.0));
}

#[test]
fn an_accuracy_request_is_honoured() {
    let k = kernels(2000);
    let model = dear_fft();
    let direct = plan_for(&k, &model, &Request::default()).unwrap();
    let mut split_chosen = 0;
    for tol in [1e-15, 1e-12, 1e-6, 1e-3, 1e-2, 0.03, 0.1, 0.3, 1.0, 10.0] {
        let request = Request { tolerance: Some(tol), ..Request::default() };
        let plan = match plan_for(&k, &model, &request) {
            Ok(p) => p,
            Err(PlanError::Unattainable { tolerance, best, .. }) => {
                // Only a tolerance below every bound fails, and it says the tightest.
                let tightest = cost(&k, Choice { kind: StrategyKind::Direct, direct_below: 0 }, &model, 1.0);
                assert!(tolerance == tol && best > tol && best <= tightest.bound(), "{tol}: {best}");
                continue;
            }
            Err(e) => panic!("{tol}: {e}"),
        };
        assert!(plan.bound() <= tol, "{tol}: {plan:?}");
        assert!(plan.mean_ns <= direct.mean_ns, "allowing an error never costs more");
        // Every split of the planner's range within the tolerance and without a
        // spike is no cheaper than the plan.
        for n in [2, 3, 4, 5, 6, 8] {
            for h in [n, 8, 16, 32, 64].into_iter().filter(|&h| h >= n) {
                let c = cost(&k, split(n, h), &model, f64::INFINITY);
                if c.bound() <= tol && c.worst_ns <= 2.0 * c.mean_ns {
                    assert!(plan.mean_ns <= c.mean_ns, "{tol}: split {n}/{h} {c:?} beats {plan:?}");
                }
            }
        }
        if matches!(plan.choice.kind, StrategyKind::Split { .. }) {
            split_chosen += 1;
            assert!(plan.error_bound > 0.0 && plan.considered.iter().any(|c| c.rejected.is_none()));
        }
        // A tolerance considers the split (listed with its bound), even when none is within it.
        assert!(plan.considered.iter().any(|c| matches!(c.choice.kind, StrategyKind::Split { .. })), "{tol}");
    }
    assert!(split_chosen >= 3, "a loose tolerance lets the split pay: {split_chosen}");
    assert!(plan_for(&k, &model, &Request { tolerance: Some(1e-30), ..Request::default() }).is_err());
    for bad in [0.0, -1.0, f64::NAN] {
        let err = plan_for(&k, &model, &Request { tolerance: Some(bad), ..Request::default() }).unwrap_err();
        assert!(matches!(err, PlanError::BadTolerance(_)), "{bad}: {err}");
    }
    // A smooth input (small steps per cycle) tightens the split's bound.
    let (rough, smooth) =
        (cost(&k, split(4, 16), &model, f64::INFINITY), cost(&k, split(4, 16), &model, 1e-3));
    assert!(smooth.error_bound < rough.error_bound * 1e-2, "{smooth:?} vs {rough:?}");
}

#[test]
fn a_forced_strategy_is_used_whatever_its_figures() {
    let k = kernels(2000);
    for model in [cheap_fft(), dear_fft()] {
        for force in [
            Choice { kind: StrategyKind::Direct, direct_below: 0 },
            Choice { kind: StrategyKind::PARTITIONED, direct_below: 0 },
            split(5, 24),
        ] {
            // Forced even beyond a tolerance: the plan says its bound.
            for tolerance in [None, Some(1e-14)] {
                let request = Request { tolerance, force: Some(force), ..Request::default() };
                let plan = plan_for(&k, &model, &request).unwrap();
                let want = cost(&k, force, &model, f64::INFINITY);
                assert!(plan.forced && plan.choice == force, "{force:?}: {plan:?}");
                assert_eq!(
                    (plan.mean_ns, plan.worst_ns, plan.bound()),
                    (want.mean_ns, want.worst_ns, want.bound())
                );
                let chosen: Vec<_> = plan.considered.iter().filter(|c| c.rejected.is_none()).collect();
                assert_eq!(chosen.len(), 1);
                assert_eq!(chosen[0].choice, force);
            }
        }
    }
}

/// Among the partitioned layouts, predicted means within 5 % of the
/// cheapest are a tie the smaller largest block wins: recomputed here over
/// every layout and threshold the planner weighs, with the costs given.
#[test]
fn a_tie_in_mean_goes_to_the_smaller_largest_block() {
    let k = kernels(6000);
    let model = CostModel::flat(1.0, 0.01, vec![(16, 1.0), (4096, 300.0)]);
    let plan = plan_for(&k, &model, &Request::default()).unwrap();
    let mut candidates = Vec::new();
    for first_block in [8, 16, 32, 64, 128] {
        for max_block in [64, 128, 256, 512, 1024, 2048].into_iter().filter(|&m| m >= first_block) {
            for direct_below in [0, 6000] {
                let kind = StrategyKind::Partitioned { first_block, max_block };
                let c = cost(&k, Choice { kind, direct_below }, &model, 0.0);
                if c.cut_pairs > 0 && c.worst_ns <= 2.0 * c.mean_ns {
                    candidates.push((max_block, c.mean_ns));
                }
            }
        }
    }
    let least = candidates.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let tied: Vec<_> = candidates.iter().filter(|c| c.1 <= 1.05 * least).collect();
    let smallest = tied.iter().map(|c| c.0).min().unwrap();
    // The test is only worth its name if the tie decides something here.
    assert!(tied.iter().any(|c| c.0 != smallest), "no tie to break: {tied:?}");
    let StrategyKind::Partitioned { max_block, .. } = plan.choice.kind else { panic!("{plan:?}") };
    assert_eq!(max_block, smallest, "{plan:?} among {tied:?}");
    assert!(plan.mean_ns <= 1.05 * least, "{plan:?}");
}
