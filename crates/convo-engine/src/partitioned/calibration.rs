//! The schedule's item costs calibrated from a flight of the form itself.
//!
//! The schedule ([`super`], "Spreading the work") gives every cycle the same
//! *estimated* work, the sum of the jobs' reserved rates, in the unit where
//! a transform of `n` points costs `n·log₂n + 2n`. What a cycle takes is
//!
//! ```text
//! T_cycle = T_head + Σ_{items i run in it} c_i · r_{ℓ(i), k(i)}
//! ```
//!
//! with `c_i` the item's estimate and `r_ℓk` the time per estimated unit of
//! its kind `k` ([`super::Item::kind`]: whole or staged transform, a unit's
//! first chunk of products or another, the ring addition) at its level `ℓ`.
//! One estimate cannot make `r` one number: on set (b) (72 × 7000 at
//! 1 kHz, blocks 32..1024), with the spectra stored term by term, the
//! products of the small levels, whose spectra stay in cache, took 0.12 ns
//! per unit, the transforms 0.30, the products of the 512- and 1024-point
//! blocks, whose spectra stream from memory, 0.39–0.50, and a cycle whose
//! items were mostly the large levels' products ran at 1.5–1.8 times its
//! share of the time: the worst cycle, 2.3–2.6 times the mean. Stored
//! bin-major the spread is smaller (0.28–0.47 ns: `cargo run --release -p
//! convo-engine --example schedule_costs` prints this machine's), yet it
//! is what the calibration corrects.
//!
//! [`PartitionedForm::calibrate`] flies a copy of the form off the cycle
//! thread, with the deterministic input of [`crate::measure::input`], for
//! two windows of the largest level after every level has reached its
//! steady state (cycles `2·B_max … 4·B_max`), times every item the schedule
//! runs, and takes per level and kind the median `r̂_ℓk` of time over
//! estimate — of two such flights, the lesser median (another process on
//! the machine only ever adds time, and a kind's items run in one stretch
//! of its level's window, where a burst of such time would move its whole
//! median; a bad calibration on a loaded machine once left a cycle at 2.4
//! times the mean). The factors are
//!
//! ```text
//! f_ℓk = r̂_ℓk / r̄,     r̄ = Σ_i c_i·r̂_{ℓ(i)k(i)} / Σ_i c_i     (over the items timed)
//! ```
//!
//! so the estimated total is kept (forms calibrated alike share one unit,
//! as a `continue` switch needs: the supply adds the rates of both forms'
//! jobs), and [`PartitionedForm::recost`] makes every item's cost
//! `c_i·f_ℓk(i)`: each cycle then gets the same *time*, up to the spread
//! within a kind. A kind or level the flight did not reach (the time budget
//! ran out first) keeps its level's median, or the flight's. The costs say
//! only *when* an item runs: any positive costs keep every deadline (an item
//! still left at its job's deadline is done then), so the answers are the
//! same to rounding however the calibration turns out.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::{Partitioned, PartitionedForm, KINDS};
use crate::Strategy;

/// Runs the items the schedule chooses (the schedule's only use of time).
pub(super) trait ItemClock {
    /// The items are timed (else `kind` need not be known).
    const TIMED: bool;
    /// Runs `step`, the next item of a job of `level`, of `kind` and
    /// (current) cost `cost`, in the advance into cycle `now`.
    fn time(&mut self, level: usize, kind: usize, cost: f64, now: u64, step: impl FnOnce());
}

/// The flight's clock: it runs the item, nothing more.
pub(super) struct Untimed;

impl ItemClock for Untimed {
    const TIMED: bool = false;

    #[inline(always)]
    fn time(&mut self, _: usize, _: usize, _: f64, _: u64, step: impl FnOnce()) {
        step()
    }
}

/// The calibration's clock: per level and kind, `(estimate, ns)` of every
/// item run from cycle `from` on.
struct Timed {
    from: u64,
    /// The factors the costs carry now, per level (so the estimates are recovered).
    factors: Vec<[f64; KINDS]>,
    samples: Vec<Samples>,
}

/// Per kind, `(estimate, ns)` of each item timed.
type Samples = [Vec<(f64, f64)>; KINDS];

impl ItemClock for Timed {
    const TIMED: bool = true;

    fn time(&mut self, level: usize, kind: usize, cost: f64, now: u64, step: impl FnOnce()) {
        if now < self.from {
            return step();
        }
        let t0 = Instant::now();
        step();
        let ns = t0.elapsed().as_nanos() as f64;
        self.samples[level][kind].push((cost / self.factors[level][kind], ns));
    }
}

/// Per level of a layout, each item kind's cost over its estimate, measured
/// by [`PartitionedForm::calibrate`] (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct ItemCosts {
    /// `(block size, factor of each kind)`, smallest block first.
    levels: Vec<(usize, [f64; KINDS])>,
    /// Items timed.
    timed: usize,
    /// `r̄`, ns per estimated unit over the items timed (0: none).
    ns_per_unit: f64,
}

impl ItemCosts {
    /// No correction: every factor 1 (the estimates as they are).
    pub fn estimated(form: &PartitionedForm) -> ItemCosts {
        let levels = form.layout.levels.iter().map(|l| (l.block, [1.0; KINDS])).collect();
        ItemCosts { levels, timed: 0, ns_per_unit: 0.0 }
    }

    /// Stated factors, per level `(block size, factor of each kind)` in the
    /// order of [`ItemCosts::factors`] (for tests and what-ifs: the schedule
    /// under costs one states). A factor outside `[1/FACTOR_RANGE,
    /// FACTOR_RANGE]` is held at that bound, one not finite is 1.
    pub fn from_factors(levels: Vec<(usize, [f64; KINDS])>) -> ItemCosts {
        let levels = levels.into_iter().map(|(b, f)| (b, f.map(bounded))).collect();
        ItemCosts { levels, timed: 0, ns_per_unit: 0.0 }
    }

    /// The time of one estimated unit over the items timed, ns (0 if none
    /// was): with a factor, what a unit of that kind took.
    pub fn ns_per_unit(&self) -> f64 {
        self.ns_per_unit
    }

    /// Items the calibration timed (0: none, the estimates kept).
    pub fn timed(&self) -> usize {
        self.timed
    }

    /// Per level, its block size and the factor of each kind, in the order
    /// whole forward transform, forward stage, a unit's first chunk of
    /// products, another chunk, whole inverse transform, inverse stage,
    /// addition into the ring.
    pub fn factors(&self) -> &[(usize, [f64; KINDS])] {
        &self.levels
    }

    /// The factors of the samples (module doc): per level and kind the
    /// median time over estimate, else the level's median, else the
    /// flight's, all over their estimate-weighted mean.
    fn of(blocks: &[usize], samples: &[Samples]) -> ItemCosts {
        let timed: usize = samples.iter().flatten().map(Vec::len).sum();
        let all = median_ratio(samples.iter().flatten().flatten());
        let Some(all) = all else {
            let levels = blocks.iter().map(|&b| (b, [1.0; KINDS])).collect();
            return ItemCosts { levels, timed, ns_per_unit: 0.0 };
        };
        let r: Vec<[f64; KINDS]> = samples
            .iter()
            .map(|level| {
                let own = median_ratio(level.iter().flatten()).unwrap_or(all);
                std::array::from_fn(|k| median_ratio(level[k].iter()).unwrap_or(own))
            })
            .collect();
        let (mut weighted, mut estimate) = (0.0, 0.0);
        for (level, r) in samples.iter().zip(&r) {
            for (kind, r) in level.iter().zip(r) {
                for &(c, _) in kind {
                    weighted += c * r;
                    estimate += c;
                }
            }
        }
        let mean = if weighted > 0.0 { weighted / estimate } else { 1.0 };
        let levels = blocks.iter().zip(r).map(|(&b, r)| (b, r.map(|r| bounded(r / mean)))).collect();
        ItemCosts { levels, timed, ns_per_unit: mean }
    }
}

/// The median of time over estimate of `samples` `(estimate, ns)` (those
/// with an estimate), if any.
fn median_ratio<'a>(samples: impl Iterator<Item = &'a (f64, f64)>) -> Option<f64> {
    let mut r: Vec<f64> = samples.filter(|s| s.0 > 0.0).map(|s| s.1 / s.0).collect();
    r.sort_by(f64::total_cmp);
    r.get(r.len() / 2).copied()
}

/// The most a factor may differ from 1 either way: a timer's zero or an
/// interruption cannot make an item free or unschedulable (the factors
/// measured on set (b) lie within 0.4–1.8).
pub const FACTOR_RANGE: f64 = 8.0;

/// Flights of a calibration: per level and kind, the one whose median is
/// the least counts (module doc).
const FLIGHTS: usize = 2;

/// `f` within `[1/FACTOR_RANGE, FACTOR_RANGE]` (1 if not finite).
fn bounded(f: f64) -> f64 {
    if f.is_finite() {
        f.clamp(1.0 / FACTOR_RANGE, FACTOR_RANGE)
    } else {
        1.0
    }
}

impl PartitionedForm {
    /// Times the schedule's items in a flight of a copy of this form
    /// (module doc): about `4·B_max` cycles, at most `budget` of flying.
    /// Off the cycle thread; it allocates. Apply the result with
    /// [`PartitionedForm::recost`], to this form and to every form flown
    /// with it.
    pub fn calibrate(&self, budget: Duration) -> ItemCosts {
        let blocks: Vec<usize> = self.layout.levels.iter().map(|l| l.block).collect();
        let Some(&b_max) = blocks.last() else { return ItemCosts::estimated(self) };
        let flights: Vec<Vec<Samples>> = (0..FLIGHTS)
            .map(|_| self.timed_flight(4 * b_max, 2 * b_max as u64, budget / FLIGHTS as u32))
            .collect();
        // Per level and kind, the flight whose median is the least (another
        // process only ever adds time).
        let median = |v: &[(f64, f64)]| median_ratio(v.iter()).unwrap_or(f64::INFINITY);
        let samples: Vec<Samples> = (0..blocks.len())
            .map(|l| {
                std::array::from_fn(|k| {
                    let best = flights.iter().min_by(|a, b| median(&a[l][k]).total_cmp(&median(&b[l][k])));
                    best.map(|f| f[l][k].clone()).unwrap_or_default()
                })
            })
            .collect();
        ItemCosts::of(&blocks, &samples)
    }

    /// The samples of one flight of a copy of this form over `cycles`
    /// cycles, items timed from cycle `from` on, stopped after `budget`.
    fn timed_flight(&self, cycles: usize, from: u64, budget: Duration) -> Vec<Samples> {
        let mut strategy = Partitioned::new(Box::new(self.clone()));
        let mut clock = Timed {
            from,
            factors: self.levels.iter().map(|k| k.factors).collect(),
            samples: self.levels.iter().map(|_| Default::default()).collect(),
        };
        let (m, p) = (self.kernels.n_inputs, self.kernels.n_outputs());
        let (mut f, mut z) = (vec![0.0; m], vec![0.0; p]);
        let start = Instant::now();
        for n in 0..cycles {
            f.iter_mut().enumerate().for_each(|(j, v)| *v = crate::measure::input(j, n));
            strategy.respond(&f, &mut z);
            strategy.advance_with(&mut clock);
            if start.elapsed() > budget {
                break;
            }
        }
        std::hint::black_box(&z);
        clock.samples
    }

    /// Makes every item's cost its estimate times its kind's factor in
    /// `costs` (module doc), for each level whose block size `costs` has at
    /// the same place (a form of another layout is left as it is). Off the
    /// cycle thread: a level whose kernels are shared with a clone of the
    /// form is copied first.
    pub fn recost(&mut self, costs: &ItemCosts) {
        let m = self.kernels.n_inputs;
        for ((kernels, level), &(block, factors)) in
            self.levels.iter_mut().zip(&self.layout.levels).zip(&costs.levels)
        {
            if block == level.block && kernels.factors != factors {
                let k = Arc::make_mut(kernels);
                k.factors = factors;
                k.schedule(m, block, k.largest);
            }
        }
        self.max_item = super::max_item(&self.levels);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(estimate, ns)` samples at `ns_per_unit` each.
    fn at(ns_per_unit: f64, estimates: &[f64]) -> Vec<(f64, f64)> {
        estimates.iter().map(|&c| (c, c * ns_per_unit)).collect()
    }

    #[test]
    fn factors_are_each_kinds_time_per_unit_over_the_weighted_mean() {
        // Level 0: kind 0 at 0.3 ns per unit (estimates 100, 100), kind 2
        // at 0.9 (estimate 200, plus one outlier an interruption made).
        // Level 1: only kind 3, at 0.6; every other kind takes the level's own median.
        let mut l0: Samples = Default::default();
        l0[0] = at(0.3, &[100.0, 100.0]);
        l0[2] = at(0.9, &[200.0, 200.0]);
        l0[2].push((200.0, 200.0 * 50.0));
        let mut l1: Samples = Default::default();
        l1[3] = at(0.6, &[400.0]);
        let costs = ItemCosts::of(&[32, 64], &[l0, l1]);
        assert_eq!(costs.timed(), 6);
        assert!((costs.ns_per_unit() - 0.7).abs() < 1e-12);
        // r̄ = (200·0.3 + 600·0.9 + 400·0.6) / 1200 = 840 / 1200 = 0.7.
        let f = costs.factors();
        assert_eq!((f[0].0, f[1].0), (32, 64));
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(f[0].1[0], 0.3 / 0.7), "{:?}", f[0]);
        assert!(close(f[0].1[2], 0.9 / 0.7), "{:?}", f[0]);
        // Kinds level 0 did not run take its median over all its samples (0.9).
        assert!(close(f[0].1[5], 0.9 / 0.7), "{:?}", f[0]);
        assert!(f[1].1.iter().all(|&x| close(x, 0.6 / 0.7)), "{:?}", f[1]);
    }

    /// Item counts per kind of every level of `form`.
    fn kinds_of(form: &PartitionedForm) -> Vec<[usize; KINDS]> {
        form.levels
            .iter()
            .map(|k| {
                let mut n = [0; KINDS];
                k.items.iter().for_each(|(item, _)| n[item.kind()] += 1);
                n
            })
            .collect()
    }

    #[test]
    fn recosting_cuts_the_cheaper_kinds_coarser_and_covers_the_same_work() {
        use crate::{EngineSpec, Kernels, Layout, PairKernel};
        // 2 inputs, 2 outputs, 600 taps: levels of 32, 64, 128 (the last 3 segments).
        let taps = |c: usize| (0..600).map(|k| ((k * (c + 3)) % 17) as f64 / 17.0 - 0.4).collect();
        let spec = EngineSpec {
            n_inputs: 2,
            n_outputs: 2,
            output_order: vec![0; 2],
            pairs: (0..4).map(|c| PairKernel { input: c % 2, output: c / 2, taps: taps(c) }).collect(),
            tail: None,
        };
        let kernels = Kernels::new(&spec).unwrap();
        let form = PartitionedForm::new(kernels, Layout::plan(600, 32, 128), 0);
        let before = kinds_of(&form);
        // On so small a set every chunk of products is at its least; twenty
        // times cheaper, they are cut coarser (one chunk per unit where 64
        // bins hold them, the 129 bins of a 128-block in two); the
        // transforms, already items of their own, and the first chunks
        // (one per unit) stay as they were.
        let cheap = [1.0, 1.0, 1.0 / FACTOR_RANGE, 1.0 / FACTOR_RANGE, 1.0, 1.0, 1.0];
        let mut recosted = form.clone();
        recosted
            .recost(&ItemCosts::from_factors(form.layout.levels.iter().map(|l| (l.block, cheap)).collect()));
        let after = kinds_of(&recosted);
        for (l, (b, a)) in before.iter().zip(&after).enumerate() {
            assert!(a[2] == b[2] && a[3] < b[3], "level {l}: {b:?} → {a:?}");
            assert_eq!((a[0], a[1], a[4], a[5]), (b[0], b[1], b[4], b[5]), "level {l}");
        }
        // Every bin of every unit is still multiplied exactly once.
        for k in &recosted.levels {
            for (u, unit) in k.units.iter().enumerate() {
                let mut bins: Vec<usize> = k
                    .items
                    .iter()
                    .filter_map(|(item, _)| match item {
                        super::super::Item::Products { unit: v, bins } if *v == u => Some(bins.clone()),
                        _ => None,
                    })
                    .flatten()
                    .collect();
                bins.sort_unstable();
                let b = k.spectra.len() / k.terms.len() - 1;
                assert_eq!(bins, (0..=b).collect::<Vec<_>>(), "unit {u} ({unit:?})");
            }
        }
        // Back to the estimates: the form as it was made.
        recosted.recost(&ItemCosts::estimated(&recosted));
        assert_eq!(kinds_of(&recosted), before);
    }

    #[test]
    fn no_samples_keeps_the_estimates() {
        let costs = ItemCosts::of(&[32], &[Default::default()]);
        assert_eq!(costs.factors(), &[(32, [1.0; KINDS])]);
        assert_eq!(costs.timed(), 0);
    }
}
