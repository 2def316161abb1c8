//! The planner: which strategy flies a set, chosen from a calibrated cost
//! model, as RustFFT's planner picks an algorithm behind one trait.
//!
//! ## The cost model
//!
//! Per cycle (ns), for the stored-form kernels of a set of `P` pairs:
//!
//! ```text
//! every strategy: t_cycle + P · t_pair + t_tail · (the modal tail's multiply-adds)
//! direct:       + t_tap · Σ L_ij
//! partitioned:  + t_tap · Σ head_ij                                 (head: whole pair, or its first H taps)
//!               + Σ_ℓ [ (m + U_ℓ) · t_fft(2B_ℓ) + T_ℓ · (B_ℓ + 1) · t_bin ] / B_ℓ
//! split:        + t_tap · (its multiply-adds per cycle, crate::split) + S · t_pair   (S pairs split)
//! ```
//!
//! with `U_ℓ` the units (output, segment) of level `ℓ` and `T_ℓ` their terms
//! (pairs reaching the segment), see [`crate::partitioned`], and `t_fft`
//! taken 1.35 times for a level whose transforms the schedule stages (one
//! costing more than half the levels' work per cycle); the engine runs
//! a modal tail ([`crate::tail`], [`Kernels::tail_multiply_adds`]) beside
//! whichever strategy flies the FIR heads. The schedule spends the levels'
//! mean every cycle, give or take one item, and keeps every item within
//! half of that mean (transforms staged, products and additions cut, the
//! costs calibrated by a flight: [`crate::partitioned`]), so the worst
//! cycle is predicted as the mean plus the smaller of half the levels'
//! mean and the largest whole transform; the split's is its head, one run
//! of its coarse taps and the seam.
//!
//! ## Calibration: once per process, a few milliseconds
//!
//! Every constant is the least time of several runs of the engine's own
//! code (on a shared machine other processes only add time): `t_cycle` a
//! cycle of one pair of one tap, `t_pair` from 64 pairs of 4 taps, `t_tap` a
//! direct fold of 12 inputs into an output *with the set's taps as its
//! working set* (the nearest power of two, 2¹² to 2²³: a set in the core's
//! caches folds faster per tap than one streamed from memory), `t_bin` a
//! spectrum multiply-add streaming as many bins of kernel spectra (by the
//! partitioned form's own products kernel, units of 12 terms bin-major),
//! `t_fft(n)` for every size the planner may use (16 to 4096 points, with
//! [`crate::fft::RealFft`]: the forward transform of a block copied in, the
//! inverse added out, as a level runs them), `t_tail` from a c172p-shaped
//! set's cycle with and without a 10-state tail. The fixed costs are
//! measured the first time a process asks for a model, each working-set
//! class the first time a set of that size asks, and kept for the rest of
//! the process ([`std::sync::OnceLock`]): a few milliseconds, written
//! nowhere (no cache file to go stale when the machine or its load
//! changes). BENCHMARKS.md compares the predictions with measured cycles
//! (`cargo run --release -p convo-cli --example planner_check`).
//!
//! ## The choice, per pair
//!
//! Every candidate layout (head and block sizes) is costed with every
//! threshold `direct_below` (a pair of at most that many taps is flown whole by
//! the direct form, where the FFT's fixed costs would not pay) among the
//! set's kernel lengths ([`cost`] costs any one choice); the cheapest
//! predicted mean wins, among those whose predicted worst cycle is within
//! twice their mean, except that means within 5 % of the cheapest are a
//! tie (the model's accuracy) won by the smaller largest block.
//!
//! ## Accuracy, and a forced strategy
//!
//! The exact strategies compute the same sum in real arithmetic; they
//! differ only by rounding. The plan reports the rounding bound relative to
//! `Σ_k |v[k]|·max|F|` of an output: `ε·L` for a direct sum of `L` terms,
//! `ε·(H + Σ_ℓ 3·log₂(2B_ℓ))` for the partitioned form (a head sum plus one
//! forward and one inverse transform per level, each `O(ε log n)`), `ε` the
//! double-precision unit roundoff. A [`Request`] may allow an error (a
//! tolerance, relative likewise): then the paper's two-speed split is
//! considered too (`n` of 2 to 8, heads `n` to 64 taps, costed as the direct
//! form's taps, [`crate::split`]), with its guaranteed bound as its
//! [`Candidate::error_bound`], and **no candidate whose bound (rounding plus
//! approximation) exceeds the tolerance is chosen**; a tolerance below every
//! bound is an error ([`PlanError::Unattainable`]), not a silent
//! approximation. A request may instead force a strategy (a flight
//! configuration's `[engine] strategy`, `convo inspect --strategy`): it is
//! used whatever its figures, the planner's own candidates costed beside it.
//! Every strategy considered is listed with its predicted cost and bounds
//! ([`Plan::considered`]), as `convo inspect` prints them.

use std::sync::OnceLock;
use std::time::Instant;

use crate::fft::{Complex64, RealFft};
use crate::form::Choice;
use crate::{Engine, EngineSpec, Kernels, Layout, ModalTail, PairKernel, StrategyKind, TailRow};

/// The measured constants of the cost model (ns).
#[derive(Clone, Debug, PartialEq)]
pub struct CostModel {
    /// One tap folded by the direct form, the set's taps its working set
    /// ([`CostModel::calibrate`]'s argument).
    pub tap_ns: f64,
    /// One complex multiply-add of spectra, the set's segment spectra (about
    /// as many bins as it has taps) streamed through it.
    pub bin_ns: f64,
    /// One real transform (forward or inverse, with the copy of its block in
    /// or the addition of its answer out) per size `n`: `(n, ns)`.
    pub fft_ns: Vec<(usize, f64)>,
    /// What a cycle costs whatever it folds (respond's and advance's own
    /// work, the clock that times it), ns.
    pub cycle_ns: f64,
    /// What each pair flown by the direct form adds besides its taps (its
    /// first tap in `respond`, its part of a pass over the ring), ns.
    pub pair_ns: f64,
    /// One multiply-add of a modal tail's recursion ([`Kernels::tail_multiply_adds`]), ns.
    pub tail_ns: f64,
}

/// Transform sizes the planner considers: `2·B` for blocks 8 … 2048.
const FFT_SIZES: [usize; 9] = [16, 32, 64, 128, 256, 512, 1024, 2048, 4096];

/// The least time of `reps` runs of `f` (ns): on a shared machine the other
/// processes only ever add time, so the least is the cost of the work.
fn least_ns(mut f: impl FnMut(), reps: usize) -> f64 {
    (0..reps.max(1))
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_nanos() as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// The least cycle (respond + advance) of the direct form flying `spec`
/// (its modal tail too), ns; 0 for a spec the engine refuses.
fn cycle_of(spec: &EngineSpec, reps: usize) -> f64 {
    let Ok(mut engine) = Engine::new(spec) else { return 0.0 };
    let (f, mut z) = (vec![0.5; spec.n_inputs], vec![0.0; spec.n_outputs]);
    // Warm: the rings and the taps in the caches they fit.
    for _ in 0..3 {
        engine.respond(&f, &mut z);
        engine.advance();
    }
    least_ns(
        || {
            engine.respond(&f, &mut z);
            engine.advance();
        },
        reps,
    )
}

/// `m × p` pairs of `len` taps each (the value 1/(2 + pair)), no tail.
fn pairs_spec(m: usize, p: usize, len: usize) -> EngineSpec {
    EngineSpec {
        n_inputs: m,
        n_outputs: p,
        output_order: vec![0; p],
        pairs: (0..m * p)
            .map(|c| PairKernel { input: c % m, output: c / m, taps: vec![1.0 / (2 + c) as f64; len] })
            .collect(),
        tail: None,
    }
}

/// The fixed cost of a cycle and each pair's, from one pair of one tap and
/// 64 pairs of 4 taps (taps at `tap_ns`), ns.
fn cycle_and_pair_ns(tap_ns: f64) -> (f64, f64) {
    let fixed = cycle_of(&pairs_spec(1, 1, 1), 201);
    let many = cycle_of(&pairs_spec(8, 8, 4), 201);
    (fixed, ((many - fixed - 256.0 * tap_ns) / 64.0).max(0.0))
}

/// The tap cost of a direct fold of `taps` taps (12 inputs into one output,
/// as the 6-DOF sets have them), ns.
fn fold_ns(taps: usize, reps: usize) -> f64 {
    cycle_of(&pairs_spec(12, 1, taps / 12), reps) / (taps / 12 * 12) as f64
}

/// The cost of one multiply-add of a modal tail: a set the shape of
/// JSBSim's c172p (4 inputs, 10 outputs, a 10-state tail in real Schur form
/// on every pair), its cycle less the same set's without the tail, ns.
fn tail_ns(reps: usize) -> f64 {
    let (m, p, n) = (4, 10, 10);
    let without = pairs_spec(m, p, 1);
    let a = (0..n * n)
        .map(|e| match (e / n, e % n) {
            (r, c) if r == c => 0.99,
            (r, c) if c == r + 1 => 0.01,
            _ => 0.0,
        })
        .collect();
    let rows = (0..m * p).map(|c| TailRow { input: c % m, output: c / m, c: vec![0.1; n] }).collect();
    let with =
        EngineSpec { tail: Some(ModalTail { n_states: n, a, b: vec![0.1; n * m], rows }), ..without.clone() };
    let Ok(kernels) = Kernels::new(&with) else { return 0.0 };
    let ns = cycle_of(&with, reps) - cycle_of(&without, reps);
    ns.max(0.0) / kernels.tail_multiply_adds().max(1) as f64
}

/// The cost of one complex multiply-add of spectra with `bins` bins of
/// kernel spectra streamed as the partitioned form's units read them
/// (units of 12 terms of 1025 bins, bin-major, by its own products
/// kernel), ns.
fn bin_ns(bins: usize, reps: usize) -> f64 {
    const TERMS: usize = 12;
    const PIECE: usize = 1025;
    let unit = TERMS * PIECE;
    let spectra = vec![Complex64::new(0.2, -0.4); bins.max(unit) / unit * unit];
    let (x, mut sum) = (vec![Complex64::new(0.3, 0.1); unit], vec![Complex64::new(0.0, 0.0); PIECE]);
    let inputs: Vec<usize> = (0..TERMS).collect();
    let ns = least_ns(
        || {
            for v in spectra.chunks_exact(unit) {
                crate::partitioned::unit_products(&mut sum, &x, PIECE, 0, &inputs, std::hint::black_box(v));
            }
        },
        reps,
    );
    std::hint::black_box(&sum);
    ns / spectra.len() as f64
}

/// One transform of `n` points as a partitioned level runs it, ns: the
/// forward transform of a block copied in (half the points, the rest zero)
/// and the inverse one added out into an answer, each the least of `reps`.
fn transform_ns(n: usize, reps: usize) -> f64 {
    let mut fft = RealFft::new(n);
    let (block, mut answer) = (vec![0.1; n / 2], vec![0.0; n]);
    let (mut real, mut spec) = (vec![0.0; n], vec![Complex64::new(0.0, 0.0); n / 2 + 1]);
    let forward = least_ns(
        || {
            real[..n / 2].copy_from_slice(std::hint::black_box(&block));
            real[n / 2..].iter_mut().for_each(|v| *v = 0.0);
            fft.forward(&mut real, &mut spec);
        },
        reps,
    );
    let inverse = least_ns(
        || {
            fft.inverse(&mut spec, &mut real);
            answer.iter_mut().zip(&real).for_each(|(a, r)| *a += r);
        },
        reps,
    );
    std::hint::black_box(&answer);
    (forward + inverse) / 2.0
}

/// Working sets measured: a power of two of taps (or bins) from 2¹² to 2²³.
const CLASSES: std::ops::RangeInclusive<u32> = 12..=23;

/// The working-set class of `count` taps or bins: the nearest power of two
/// in [`CLASSES`] (its exponent).
fn class(count: usize) -> u32 {
    let exponent = (count.max(1) as f64).log2().round() as u32;
    exponent.clamp(*CLASSES.start(), *CLASSES.end())
}

type Fixed = (f64, f64, f64, Vec<(usize, f64)>);

/// What is measured once per process (module doc): fixed and per-size
/// costs at once, the working-set dependent ones per class when first asked.
struct Measured {
    /// `t_cycle`, `t_pair`, `t_tail` and `t_fft` per size.
    fixed: OnceLock<Fixed>,
    taps: [OnceLock<f64>; 12],
    bins: [OnceLock<f64>; 12],
}

static MEASURED: Measured = Measured {
    fixed: OnceLock::new(),
    taps: [const { OnceLock::new() }; 12],
    bins: [const { OnceLock::new() }; 12],
};

impl CostModel {
    /// The model of this machine for a set of `taps` taps: measured the
    /// first time a process asks (a few ms), then taken from that
    /// measurement; the tap and bin costs are measured with the set's
    /// working set (the nearest power of two of taps, and as many bins),
    /// once per class per process (module doc).
    pub fn calibrate(taps: usize) -> CostModel {
        let k = class(taps);
        let at = (k - CLASSES.start()) as usize;
        // Repetitions: the least of 41 for a small working set, of 3 for the largest.
        let reps = (41usize >> (k.saturating_sub(15) as usize).min(4)).max(3);
        let tap_ns = *MEASURED.taps[at].get_or_init(|| fold_ns(1 << k, reps));
        let bin_ns = *MEASURED.bins[at].get_or_init(|| bin_ns(1 << k, reps));
        let (cycle_ns, pair_ns, tail_ns, fft_ns) = MEASURED
            .fixed
            .get_or_init(|| {
                let near = *MEASURED.taps[0].get_or_init(|| fold_ns(1 << CLASSES.start(), 41));
                let (cycle, pair) = cycle_and_pair_ns(near);
                let fft =
                    FFT_SIZES.iter().map(|&n| (n, transform_ns(n, (40_000 / n).clamp(9, 201)))).collect();
                (cycle, pair, tail_ns(101), fft)
            })
            .clone();
        CostModel { tap_ns, bin_ns, fft_ns, cycle_ns, pair_ns, tail_ns }
    }

    /// A model of given tap, bin and transform costs, with no fixed or
    /// per-pair cost and a tail multiply-add costing a tap (for tests and
    /// what-ifs: the planner's choice under costs one states).
    pub fn flat(tap_ns: f64, bin_ns: f64, fft_ns: Vec<(usize, f64)>) -> CostModel {
        CostModel { tap_ns, bin_ns, fft_ns, cycle_ns: 0.0, pair_ns: 0.0, tail_ns: tap_ns }
    }

    /// One transform of `n` points: the measured size, or the next measured
    /// size scaled by `n` (and the largest scaled beyond it).
    fn fft(&self, n: usize) -> f64 {
        self.fft_ns
            .iter()
            .find(|(s, _)| *s >= n)
            .or(self.fft_ns.last())
            .map_or(0.0, |&(s, t)| t * n as f64 / s as f64)
    }
}

/// What a user asks of the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Request {
    /// The error allowed per output, relative to `Σ_j Σ_k |v_ij[k]|·F̂`,
    /// rounding included: `None` for the exact strategies only (their
    /// rounding aside); with a tolerance, the two-speed split is considered
    /// too, and no strategy whose bound exceeds it is chosen.
    pub tolerance: Option<f64>,
    /// The largest step of an input from one cycle to the next, relative to
    /// its largest value `F̂` (`f64::INFINITY` if unknown): it tightens the
    /// split's bound ([`crate::split`]).
    pub max_step: f64,
    /// A strategy forced (`[engine] strategy`, `convo inspect --strategy`):
    /// used whatever its cost or bound, the others costed beside it.
    pub force: Option<Choice>,
}

impl Default for Request {
    fn default() -> Request {
        Request { tolerance: None, max_step: f64::INFINITY, force: None }
    }
}

/// Why no plan meets a request.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The tolerance is not a positive number.
    #[error("a tolerance must be a positive number, got {0}")]
    BadTolerance(f64),
    /// Every strategy's bound exceeds the tolerance.
    #[error(
        "no strategy is within a tolerance of {tolerance:e}: the tightest bound is {best:.1e} ({strategy}); \
         allow at least that much"
    )]
    Unattainable { tolerance: f64, best: f64, strategy: &'static str },
}

/// A plan: the choice and what the model predicts for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub choice: Choice,
    /// The layout, for a partitioned choice.
    pub layout: Option<Layout>,
    /// Predicted mean cycle (respond + advance), ns.
    pub mean_ns: f64,
    /// Predicted worst cycle, ns.
    pub worst_ns: f64,
    /// The direct form's predicted cycle, ns (the baseline).
    pub direct_ns: f64,
    /// Pairs flown whole by the direct form (or the split's head alone),
    /// and pairs cut into partitions or split.
    pub direct_pairs: usize,
    pub partitioned_pairs: usize,
    /// Rounding bound relative to `Σ|v|·max|F|` (module doc).
    pub rounding_bound: f64,
    /// The bound of what the strategy approximates, relative as the
    /// rounding bound: 0 for the exact strategies, the split's guaranteed
    /// bound ([`crate::split`]) for a split.
    pub error_bound: f64,
    /// True when the strategy was forced ([`Request::force`]).
    pub forced: bool,
    /// Every strategy considered, the chosen one among them, with its predicted
    /// cost and bound: the direct form, the cheapest partitioned layout (if
    /// any cuts a pair), even when its worst cycle is too high, with a
    /// tolerance the cheapest split within it (or, if none is, the tightest
    /// split), and a forced strategy.
    pub considered: Vec<Candidate>,
}

/// One strategy the planner costed.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub choice: Choice,
    /// The layout, for a partitioned candidate.
    pub layout: Option<Layout>,
    /// Predicted mean and worst cycle, ns.
    pub mean_ns: f64,
    pub worst_ns: f64,
    /// Rounding bound relative to `Σ|v|·max|F|`.
    pub rounding_bound: f64,
    /// The approximation's bound, relative likewise (0: exact).
    pub error_bound: f64,
    /// Pairs cut into partitions or split (the others flown whole).
    pub cut_pairs: usize,
    /// Why it was not chosen (`None` for the chosen one).
    pub rejected: Option<&'static str>,
}

impl Candidate {
    /// Rounding and approximation together: what a tolerance is held to.
    pub fn bound(&self) -> f64 {
        self.rounding_bound + self.error_bound
    }

    fn spiky(&self) -> bool {
        self.worst_ns > 2.0 * self.mean_ns
    }
}

impl Plan {
    /// A form of `kernels` for this plan.
    pub fn prepare(&self, kernels: Kernels) -> crate::Form {
        crate::Form::prepare_choice(kernels, self.choice)
    }

    /// The chosen candidate's bound, rounding and approximation together.
    pub fn bound(&self) -> f64 {
        self.rounding_bound + self.error_bound
    }

    fn of(
        kernels: &Kernels,
        c: &Candidate,
        direct_ns: f64,
        forced: bool,
        considered: Vec<Candidate>,
    ) -> Plan {
        Plan {
            choice: c.choice,
            layout: c.layout.clone(),
            mean_ns: c.mean_ns,
            worst_ns: c.worst_ns,
            direct_ns,
            direct_pairs: kernels.n_pairs() - c.cut_pairs,
            partitioned_pairs: c.cut_pairs,
            rounding_bound: c.rounding_bound,
            error_bound: c.error_bound,
            forced,
            considered,
        }
    }
}

/// The double-precision unit roundoff.
const EPS: f64 = f64::EPSILON / 2.0;

fn longest(kernels: &Kernels) -> usize {
    kernels.capacity.iter().copied().max().unwrap_or(1)
}

/// A staged transform's time over the whole one's (one or two radix-2
/// steps at 1024 to 4096 points: 1.24–1.42 in `benches/partitioned.rs`).
const STAGED_COST: f64 = 1.35;

/// Predicted `(mean, worst)` ns of `layout` with pairs up to `direct_below`
/// whole, without the modal tail, and the pairs cut.
fn partitioned_cost(
    k: &Kernels,
    layout: &Layout,
    direct_below: usize,
    model: &CostModel,
) -> (f64, f64, usize) {
    let whole = |l: usize| l <= direct_below.max(layout.head());
    let mut mean = 0.0;
    let mut cut = 0;
    for p in &k.pairs {
        if whole(p.len) {
            mean += model.tap_ns * p.len as f64;
        } else {
            mean += model.tap_ns * layout.head() as f64;
            cut += 1;
        }
    }
    // The worst cycle: the mean plus one largest item. A cycle spends the
    // levels' mean work give or take one item, and the schedule keeps every
    // item within a share of that work (`crate::partitioned`: transforms
    // staged, products cut into chunks, the costs calibrated by a flight),
    // unless one level's whole transform is smaller still.
    let mut largest_whole: f64 = 0.0;
    // Per level: transforms per block (inputs and units) and the products' ns per block.
    let mut levels = Vec::new();
    for level in layout.levels() {
        let b = level.block;
        let (mut units, mut terms) = (0usize, 0usize);
        for output in 0..k.n_outputs() {
            let pairs = &k.pairs[k.by_output[output]..k.by_output[output + 1]];
            for s in 0..level.segments {
                let from = level.offset + s * b;
                let t = pairs.iter().filter(|p| !whole(p.len) && p.len > from).count();
                if t > 0 {
                    units += 1;
                    terms += t;
                }
            }
        }
        if units == 0 {
            continue;
        }
        let fft = model.fft(2 * b);
        largest_whole = largest_whole.max(fft);
        levels.push((b as f64, fft, (k.n_inputs + units) as f64, (terms * (b + 1)) as f64 * model.bin_ns));
    }
    let whole: f64 = levels.iter().map(|&(b, fft, n, products)| (n * fft + products) / b).sum();
    // A level whose whole transform exceeds the largest item is staged,
    // which costs more (STAGED_COST).
    let share = crate::partitioned::LARGEST_SHARE * whole;
    let deferred: f64 = levels
        .iter()
        .map(|&(b, fft, n, products)| {
            let fft = if fft > share { STAGED_COST * fft } else { fft };
            (n * fft + products) / b
        })
        .sum();
    let largest_item = largest_whole.min(crate::partitioned::LARGEST_SHARE * deferred);
    (mean + deferred, mean + deferred + largest_item, cut)
}

/// `Σ_j Σ_k |v_ij[k]|` of every output: what the bounds are relative to.
fn output_scale(kernels: &Kernels) -> Vec<f64> {
    let mut scale = vec![0.0; kernels.n_outputs()];
    for (output, _, v) in kernels.iter() {
        scale[output] += v.iter().map(|x| x.abs()).sum::<f64>();
    }
    scale
}

/// The predicted cost and bounds of flying `kernels` by `choice`, without
/// choosing anything: what [`plan_for`] compares, and what a forced
/// strategy costs. `max_step` as in [`Request::max_step`].
pub fn cost(kernels: &Kernels, choice: Choice, model: &CostModel, max_step: f64) -> Candidate {
    // The modal tail runs beside every strategy: the same cost in each (module
    // doc), and so do a cycle's fixed costs and every pair's first pass.
    let tail_ns = model.tail_ns * kernels.tail_multiply_adds() as f64;
    let fixed_ns = model.cycle_ns + model.pair_ns * kernels.n_pairs() as f64 + tail_ns;
    let direct_rounding = EPS * longest(kernels) as f64;
    let (mean, worst, rounding_bound, error_bound, cut, layout) = match choice.kind {
        StrategyKind::Direct => {
            let ns = model.tap_ns * kernels.total_taps() as f64;
            (ns, ns, direct_rounding, 0.0, 0, None)
        }
        StrategyKind::Partitioned { first_block, max_block } => {
            let layout = Layout::plan(longest(kernels), first_block, max_block);
            let (mean, worst, cut) = partitioned_cost(kernels, &layout, choice.direct_below, model);
            let levels: f64 = layout.levels().iter().map(|l| 3.0 * ((2 * l.block) as f64).log2()).sum();
            let rounding = EPS * (choice.direct_below.max(layout.head()) as f64 + levels);
            (mean, worst, rounding, 0.0, cut, Some(layout))
        }
        StrategyKind::Split { n, head } => {
            let (mean, worst, bound, cut) = crate::split::candidate(kernels, n.max(1), head, max_step);
            let relative = bound
                .iter()
                .zip(output_scale(kernels))
                .map(|(b, s)| if s > 0.0 { b / s } else { 0.0 })
                .fold(0.0, f64::max);
            // A split pair's coarse tail is a second pass, every cycle.
            let passes = model.pair_ns * cut as f64;
            (
                model.tap_ns * mean + passes,
                model.tap_ns * worst + passes,
                direct_rounding,
                relative,
                cut,
                None,
            )
        }
    };
    Candidate {
        choice,
        layout,
        mean_ns: mean + fixed_ns,
        worst_ns: worst + fixed_ns,
        rounding_bound,
        error_bound,
        cut_pairs: cut,
        rejected: None,
    }
}

/// Chooses the exact strategy for `kernels`: [`plan_for`] with no
/// tolerance and nothing forced (module doc).
pub fn plan(kernels: &Kernels, model: &CostModel) -> Plan {
    plan_for(kernels, model, &Request::default()).expect("the exact plan always exists")
}

/// Of the candidates that cut a pair: the cheapest by (spiky, mean) among
/// those `within` the tolerance, and the tightest bound among the others.
/// Among them, predicted means within this ratio of the cheapest are a tie
/// for the model (its measured ÷ predicted spread on one set, BENCHMARKS.md),
/// won by the smaller largest block: smaller items and less pending work
/// (on set (b) blocks to 2048 were predicted 3 % cheaper than to 1024 and
/// measured 3 % dearer, with a worst cycle 1.3 times as long).
const TIE: f64 = 1.05;

fn cheapest(
    candidates: impl Iterator<Item = Candidate>,
    within: impl Fn(&Candidate) -> bool,
) -> (Option<Candidate>, Option<Candidate>) {
    let mut tightest: Option<Candidate> = None;
    let mut eligible = Vec::new();
    for c in candidates.filter(|c| c.cut_pairs > 0) {
        if within(&c) {
            eligible.push(c);
        } else if tightest.as_ref().is_none_or(|t| c.bound() < t.bound()) {
            tightest = Some(c);
        }
    }
    let Some(least) =
        eligible.iter().min_by(|a, b| a.spiky().cmp(&b.spiky()).then(a.mean_ns.total_cmp(&b.mean_ns)))
    else {
        return (None, tightest);
    };
    let (spiky, mean) = (least.spiky(), least.mean_ns);
    let largest_block =
        |c: &Candidate| c.layout.as_ref().and_then(|l| l.levels().last()).map_or(0, |l| l.block);
    let best = eligible
        .iter()
        .filter(|c| c.spiky() == spiky && c.mean_ns <= TIE * mean)
        .min_by(|a, b| largest_block(a).cmp(&largest_block(b)).then(a.mean_ns.total_cmp(&b.mean_ns)))
        .cloned();
    (best, tightest)
}

/// Chooses the strategy for `kernels` under `request` (module doc): among
/// the candidates within the tolerance whose predicted worst cycle is within
/// twice their mean, the cheapest predicted mean; a forced strategy whatever
/// its figures. Fails only for a tolerance no strategy meets (or not a
/// positive number), never with a forced strategy.
pub fn plan_for(kernels: &Kernels, model: &CostModel, request: &Request) -> Result<Plan, PlanError> {
    if let Some(t) = request.tolerance {
        if t.is_nan() || t <= 0.0 {
            return Err(PlanError::BadTolerance(t));
        }
    }
    let within = |c: &Candidate| request.tolerance.is_none_or(|t| c.bound() <= t);
    let direct =
        cost(kernels, Choice { kind: StrategyKind::Direct, direct_below: 0 }, model, request.max_step);
    let direct_ns = direct.mean_ns;
    let mut lengths: Vec<usize> = kernels.pairs.iter().map(|p| p.len).collect();
    lengths.push(0);
    lengths.sort_unstable();
    lengths.dedup();
    let long = longest(kernels);
    let layouts = [8, 16, 32, 64, 128].into_iter().flat_map(|first| {
        [64, 128, 256, 512, 1024, 2048]
            .into_iter()
            .filter(move |&max| max >= first && 2 * first < long)
            .map(move |max| StrategyKind::Partitioned { first_block: first, max_block: max })
    });
    let partitioned = layouts.flat_map(|kind| {
        lengths
            .iter()
            .map(move |&below| cost(kernels, Choice { kind, direct_below: below }, model, request.max_step))
    });
    let (cut, cut_outside) = cheapest(partitioned, within);
    let mut considered = vec![direct];
    considered.extend(cut.or(cut_outside));
    if request.tolerance.is_some() {
        let splits = [2, 3, 4, 5, 6, 8].into_iter().flat_map(|n| {
            [n, 8, 16, 32, 64].into_iter().filter(move |&h| h >= n).map(move |head| {
                cost(
                    kernels,
                    Choice { kind: StrategyKind::Split { n, head }, direct_below: 0 },
                    model,
                    request.max_step,
                )
            })
        });
        let (split, tightest) = cheapest(splits, within);
        considered.extend(split.or(tightest));
    }
    // The planner's choice: the cheapest eligible mean.
    let eligible = |c: &Candidate| within(c) && !c.spiky();
    let chosen = (0..considered.len())
        .filter(|&i| eligible(&considered[i]))
        .min_by(|&a, &b| considered[a].mean_ns.total_cmp(&considered[b].mean_ns));
    for (i, c) in considered.iter_mut().enumerate() {
        c.rejected = if Some(i) == chosen {
            None
        } else if !within(c) {
            Some("its error bound exceeds the tolerance")
        } else if c.spiky() {
            Some("its worst cycle exceeds twice its mean")
        } else {
            Some("dearer than the chosen strategy")
        };
    }
    if let Some(force) = request.force {
        let forced = cost(kernels, force, model, request.max_step);
        for c in considered.iter_mut() {
            c.rejected = Some(if c.rejected.is_none() {
                "the planner's choice, but a strategy is forced"
            } else {
                "a strategy is forced"
            });
        }
        considered.push(forced.clone());
        return Ok(Plan::of(kernels, &forced, direct_ns, true, considered));
    }
    let Some(chosen) = chosen else {
        let tightest =
            considered.iter().min_by(|a, b| a.bound().total_cmp(&b.bound())).expect("the direct form");
        return Err(PlanError::Unattainable {
            tolerance: request.tolerance.unwrap_or(0.0),
            best: tightest.bound(),
            strategy: tightest.choice.kind.name(),
        });
    };
    let c = considered[chosen].clone();
    Ok(Plan::of(kernels, &c, direct_ns, false, considered))
}
