//! The planner: which strategy flies a set, chosen from a calibrated cost
//! model, as RustFFT's planner picks an algorithm behind one trait.
//!
//! ## The cost model
//!
//! Per cycle (ns), for the stored-form kernels of a set:
//!
//! ```text
//! direct:       t_tap · Σ L_ij
//! partitioned:  t_tap · Σ head_ij                                   (head: whole pair, or its first H taps)
//!             + Σ_ℓ [ (m + U_ℓ) · t_fft(2B_ℓ) + T_ℓ · (B_ℓ + 1) · t_bin ] / B_ℓ
//! ```
//!
//! and, for a set with a modal tail ([`crate::tail`]), every strategy adds
//! `t_tap ·` the tail's multiply-adds per cycle ([`Kernels::tail_multiply_adds`]):
//! the engine runs the tail beside whichever strategy flies the FIR heads.
//!
//! with `U_ℓ` the units (output, segment) of level `ℓ` and `T_ℓ` their terms
//! (pairs reaching the segment), see [`crate::partitioned`]. The schedule
//! spends the mean every cycle, so the worst cycle is the mean plus at most
//! one largest item (a transform of `2·B_max` points, or 64 bins of a unit's
//! products). The constants are measured on the machine
//! ([`CostModel::calibrate`]: a direct fold over a small and a large working
//! set, the transforms at the sizes used, a spectrum multiply-add), so the
//! choice follows the machine, not a rule of thumb.
//!
//! ## Calibration: once per process, a few milliseconds
//!
//! The measurement is made the first time a process asks for a model and
//! kept for the rest of the process (a [`std::sync::OnceLock`]); it takes a
//! few milliseconds (BENCHMARKS.md), so `convo inspect`, `convo bench` and a
//! flight with `strategy = "auto"` pay it once, and nothing is written to
//! disk (no cache file to go stale when the machine or its load changes).
//! The tap cost depends on where the set's taps fit: it is measured with
//! 32 Ki taps (in the core's caches) and 512 Ki taps (4 MB, beyond them) and
//! interpolated on `log(taps)` between.
//!
//! ## The choice, per pair
//!
//! Every candidate layout (head and block sizes) is costed with every
//! threshold `direct_below` (a pair of at most that many taps is flown whole by
//! the direct form, where the FFT's fixed costs would not pay) among the
//! set's kernel lengths; the cheapest predicted mean wins, among those whose
//! predicted worst cycle is within twice their mean.
//!
//! ## Accuracy
//!
//! Every strategy computes the same sum exactly in real arithmetic; they
//! differ only by rounding. The plan reports the rounding bound relative to
//! `Σ_k |v[k]|·max|F|` of an output: `ε·L` for a direct sum of `L` terms,
//! `ε·(H + Σ_ℓ 3·log₂(2B_ℓ))` for the partitioned form (a head sum plus one
//! forward and one inverse transform per level, each `O(ε log n)`), `ε` the
//! double-precision unit roundoff. Every strategy considered is listed with
//! its predicted cost and bound ([`Plan::considered`]), as `convo inspect`
//! prints them.

use std::sync::OnceLock;
use std::time::Instant;

use crate::fft::{multiply_add, Complex64, RealFft};
use crate::form::Choice;
use crate::{DirectForm, EngineSpec, Kernels, Layout, PairKernel, Strategy, StrategyKind};

/// The measured constants of the cost model (ns).
#[derive(Clone, Debug, PartialEq)]
pub struct CostModel {
    /// One tap folded by the direct form.
    pub tap_ns: f64,
    /// One complex multiply-add of spectra.
    pub bin_ns: f64,
    /// One real transform (forward or inverse) per size `n`: `(n, ns)`.
    pub fft_ns: Vec<(usize, f64)>,
}

/// Transform sizes the planner considers: `2·B` for blocks 8 … 2048.
const FFT_SIZES: [usize; 9] = [16, 32, 64, 128, 256, 512, 1024, 2048, 4096];

fn median_ns(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_nanos() as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[reps / 2]
}

/// The tap cost of a direct fold of `taps` taps (8 pairs into one output), ns.
fn fold_ns(taps: usize, reps: usize) -> f64 {
    let (m, len) = (8, taps / 8);
    let spec = EngineSpec {
        n_inputs: m,
        n_outputs: 1,
        output_order: vec![0],
        pairs: (0..m)
            .map(|j| PairKernel { input: j, output: 0, taps: vec![1.0 / (2 + j) as f64; len] })
            .collect(),
        tail: None,
    };
    let mut direct = DirectForm::new(&spec);
    let (f, mut z) = (vec![0.5; m], [0.0]);
    let cycle = median_ns(
        || {
            direct.respond(&f, &mut z);
            direct.advance();
        },
        reps,
    );
    cycle / (m * len) as f64
}

/// Working sets of the tap measurement: in the caches, and beyond them.
const SMALL_TAPS: usize = 1 << 15;
const LARGE_TAPS: usize = 1 << 19;

/// What is measured once per process (module doc).
#[derive(Clone, Debug)]
struct Measured {
    small_tap_ns: f64,
    large_tap_ns: f64,
    bin_ns: f64,
    fft_ns: Vec<(usize, f64)>,
}

impl Measured {
    fn take() -> Measured {
        let small_tap_ns = fold_ns(SMALL_TAPS, 41);
        let large_tap_ns = fold_ns(LARGE_TAPS, 5);
        let (a, b) = (vec![Complex64::new(0.3, 0.1); 1025], vec![Complex64::new(0.2, -0.4); 1025]);
        let mut acc = vec![Complex64::new(0.0, 0.0); 1025];
        let bin_ns = median_ns(|| multiply_add(&mut acc, &a, std::hint::black_box(&b)), 51) / 1025.0;
        std::hint::black_box(&acc);
        let fft_ns = FFT_SIZES
            .iter()
            .map(|&n| {
                let mut fft = RealFft::new(n);
                let (mut real, mut spec) = (vec![0.1; n], vec![Complex64::new(0.0, 0.0); n / 2 + 1]);
                let reps = (40_000 / n).clamp(9, 201);
                let t = median_ns(
                    || {
                        fft.forward(&mut real, &mut spec);
                        fft.inverse(&mut spec, &mut real);
                    },
                    reps,
                );
                (n, t / 2.0)
            })
            .collect();
        Measured { small_tap_ns, large_tap_ns, bin_ns, fft_ns }
    }
}

impl CostModel {
    /// The model of this machine for a set of `taps` taps: measured the
    /// first time a process asks (a few ms), then taken from that
    /// measurement, the tap cost interpolated for `taps` (module doc).
    pub fn calibrate(taps: usize) -> CostModel {
        static MEASURED: OnceLock<Measured> = OnceLock::new();
        let m = MEASURED.get_or_init(Measured::take);
        let at = |t: usize| (t.clamp(SMALL_TAPS, LARGE_TAPS) as f64).ln();
        let w = (at(taps) - at(SMALL_TAPS)) / (at(LARGE_TAPS) - at(SMALL_TAPS));
        CostModel {
            tap_ns: m.small_tap_ns + w * (m.large_tap_ns - m.small_tap_ns),
            bin_ns: m.bin_ns,
            fft_ns: m.fft_ns.clone(),
        }
    }

    fn fft(&self, n: usize) -> f64 {
        self.fft_ns
            .iter()
            .find(|(s, _)| *s >= n)
            .or(self.fft_ns.last())
            .map_or(0.0, |&(s, t)| t * n as f64 / s as f64)
    }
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
    /// Pairs flown whole by the direct form, and pairs cut into partitions.
    pub direct_pairs: usize,
    pub partitioned_pairs: usize,
    /// Rounding bound relative to `Σ|v|·max|F|` (module doc).
    pub rounding_bound: f64,
    /// Every strategy considered, the chosen one among them, with its predicted
    /// cost and bound: the direct form, and the cheapest partitioned layout
    /// (if any cuts a pair), even when its worst cycle is too high.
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
    /// Why it was not chosen (`None` for the chosen one).
    pub rejected: Option<&'static str>,
}

impl Plan {
    /// A form of `kernels` for this plan.
    pub fn prepare(&self, kernels: Kernels) -> crate::Form {
        crate::Form::prepare_choice(kernels, self.choice)
    }
}

/// Predicted `(mean, worst)` ns of `layout` with pairs up to `direct_below` whole.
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
    // The schedule's largest indivisible item: a transform or 64 bins of products.
    let mut largest_item: f64 = 0.0;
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
                    largest_item = largest_item.max(model.fft(2 * b)).max((t * 64) as f64 * model.bin_ns);
                }
            }
        }
        if units == 0 {
            continue;
        }
        let fft = model.fft(2 * b);
        mean += ((k.n_inputs + units) as f64 * fft + (terms * (b + 1)) as f64 * model.bin_ns) / b as f64;
    }
    (mean, mean + largest_item, cut)
}

/// Chooses the strategy for `kernels` (module doc).
pub fn plan(kernels: &Kernels, model: &CostModel) -> Plan {
    let eps = f64::EPSILON / 2.0;
    let longest = kernels.capacity.iter().copied().max().unwrap_or(1);
    // The modal tail runs beside every strategy: the same cost in each (module doc).
    let tail_ns = model.tap_ns * kernels.tail_multiply_adds() as f64;
    let direct_ns = model.tap_ns * kernels.total_taps() as f64 + tail_ns;
    let direct = Candidate {
        choice: Choice { kind: StrategyKind::Direct, direct_below: 0 },
        layout: None,
        mean_ns: direct_ns,
        worst_ns: direct_ns,
        rounding_bound: eps * longest as f64,
        rejected: None,
    };
    let mut lengths: Vec<usize> = kernels.pairs.iter().map(|p| p.len).collect();
    lengths.push(0);
    lengths.sort_unstable();
    lengths.dedup();
    // The cheapest partitioned candidate, and how many pairs it cuts.
    let mut cheapest: Option<(Candidate, usize)> = None;
    for first in [8, 16, 32, 64, 128] {
        for max in [64, 128, 256, 512, 1024, 2048] {
            if max < first || 2 * first >= longest {
                continue;
            }
            let layout = Layout::plan(longest, first, max);
            for &below in &lengths {
                let (mean, worst, cut) = partitioned_cost(kernels, &layout, below, model);
                let (mean, worst) = (mean + tail_ns, worst + tail_ns);
                if cut == 0 {
                    continue;
                }
                // Among layouts whose worst cycle is within 2× the mean, the
                // cheapest mean; a spiky layout only if there is no other.
                let spiky = worst > 2.0 * mean;
                if let Some((c, _)) = &cheapest {
                    if (spiky, mean) >= (c.worst_ns > 2.0 * c.mean_ns, c.mean_ns) {
                        continue;
                    }
                }
                let levels: f64 = layout.levels().iter().map(|l| 3.0 * ((2 * l.block) as f64).log2()).sum();
                let candidate = Candidate {
                    choice: Choice {
                        kind: StrategyKind::Partitioned { first_block: first, max_block: max },
                        direct_below: below,
                    },
                    layout: Some(layout.clone()),
                    mean_ns: mean,
                    worst_ns: worst,
                    rounding_bound: eps * (below.max(layout.head()) as f64 + levels),
                    rejected: None,
                };
                cheapest = Some((candidate, cut));
            }
        }
    }
    let mut considered = vec![direct];
    let mut chosen = (0, 0);
    if let Some((mut c, cut)) = cheapest {
        if c.worst_ns > 2.0 * c.mean_ns {
            c.rejected = Some("its worst cycle exceeds twice its mean");
        } else if c.mean_ns >= direct_ns {
            c.rejected = Some("not cheaper than the direct form");
        } else {
            considered[0].rejected = Some("dearer than the partitioned form");
            chosen = (1, cut);
        }
        considered.push(c);
    }
    let c = considered[chosen.0].clone();
    Plan {
        choice: c.choice,
        layout: c.layout,
        mean_ns: c.mean_ns,
        worst_ns: c.worst_ns,
        direct_ns,
        direct_pairs: kernels.n_pairs() - chosen.1,
        partitioned_pairs: chosen.1,
        rounding_bound: c.rounding_bound,
        considered,
    }
}
