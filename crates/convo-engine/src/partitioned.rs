//! Zero-latency non-uniformly partitioned convolution, MIMO-shared, with the
//! transform work of every block spread over the cycles it has.
//!
//! ## The split of a kernel
//!
//! Every stored-form kernel `v` (length `L ≤ C`, the output's ring capacity)
//! is cut at the boundaries of one [`Layout`] shared by all pairs:
//!
//! ```text
//! v = v[0 .. H)                      the head, folded by the direct form every cycle
//!   + Σ_ℓ Σ_{s<k_ℓ} v[o_ℓ + s·B_ℓ .. o_ℓ + (s+1)·B_ℓ)    segments of level ℓ
//! ```
//!
//! with `H = 2·B_0`, and levels of block size `B_ℓ = 2^ℓ·B_0` starting at
//! `o_ℓ = 2·B_ℓ` (two segments each) until the largest block `B_max`, whose
//! level covers the rest with uniform segments. The head keeps the paper's
//! split exactly (Eqs. 4–5): `respond` is the one multiply-add per pair with
//! `v[0]`; everything else is deferred.
//!
//! ## A level: partial answers by block FFT
//!
//! A level collects every input in blocks of `B` cycles, block `b` holding
//! `F_K`, `bB ≤ K < (b+1)B`. Its contribution through segment `s` is the
//! linear convolution of the block with the segment,
//!
//! ```text
//! PA[n] += Σ_j Σ_t F_{j,bB+t} · v_ij[o + sB + (n − bB − o − sB − t)]      (n ≥ bB + o + sB)
//! ```
//!
//! computed as `IFFT(Σ_j X_j · V_ijs)` with FFTs of `2B` points: one forward
//! transform per input and block ([`crate::fft`]), the products summed over
//! the inputs in the frequency domain, one inverse transform per (output,
//! segment), added into the output's partial-answer ring of the direct form.
//! The partial answers are thus the paper's `PA` (Eq. 4d) exactly, whichever
//! part of the kernel made them: export, import and the `continue` switch
//! work as in the direct form (below).
//!
//! ## Spreading the work (no spikes)
//!
//! A block's work is a *job*: `m` forward transforms, then per (output,
//! segment) present the products summed over the inputs, in chunks of
//! bins, and one inverse transform — a list of items with estimated costs:
//!
//! ```text
//! whole transform of n = 2B points      n·log₂n + 2n          (its copies in or out)
//! staged: leaf of M complex points      2M·log₂M + 4M          (crate::fft::staged)
//!         radix-2 butterfly             8,   split bin pair 16
//!         values of the inverse added   2 each
//! product chunk                         8 · terms · bins
//! ```
//!
//! each then multiplied by its kind's factor, which two flights of the form
//! measure before it flies ([`PartitionedForm::calibrate`]: the same
//! estimate took 0.12 ns where the spectra stay in cache and 0.3–0.5 ns
//! where they stream from memory). The transform and stage constants are least times against
//! realfft's whole transform (`benches/partitioned.rs` prints them). A
//! unit's spectra are stored bin-major (bin `k` of every term together), so
//! a chunk of products reads one stream of memory however many terms the
//! unit has: stored term by term, a unit's first chunk started one stream
//! per term and cost three to six times its estimate, the worst cycle. A
//! level whose whole transform would cost more than half the supply per
//! cycle (the sum of all levels' work per cycle with whole transforms) has
//! its transforms staged ([`crate::fft::staged`]): the real FFT as the
//! half-length complex one of the packed sequence by `s` radix-2
//! decimation-in-time steps over `2^s` rustfft leaves, then the real split
//! (the inverse in reverse), with the fewest steps that bring every stage
//! within that half (or the most there are, leaves of 8 points); each leaf,
//! each range of butterflies and of the split is an item, and the staged
//! inverse's addition into the ring is cut into ranges of values within
//! that half too. Products are cut finer, within a quarter of the supply
//! (at least 8 bins, at most 64), at little cost: a chunk is about as fast
//! per bin as the whole. On set (b) with blocks 32..1024 that stages the
//! 1024- and 2048-point transforms (one and two steps); the smaller levels
//! keep one item per transform. The
//! block starting at cycle `S` is complete at the `advance` into cycle
//! `S + B`; the earliest partial answer it makes is for cycle `S + o = S + 2B`,
//! so its job has the `B` advances up to the one into `S + 2B − 1` (its
//! *deadline*). Every job reserves the rate `(its total cost)/(its advances)`
//! for its whole window, and each `advance` spends the sum of the reserved
//! rates (plus 5 %) on the items of all levels together, earliest deadline
//! first (the jobs ordered once per cycle: no deadline changes within it),
//! one item at a time, starting an item while the credit left is at
//! least half its cost (the balance carries to the next cycle), and never
//! taking a cycle's work beyond the largest item or twice the supply (an
//! item that would waits to come first in the next cycle). Earliest
//! deadline first with a supply equal to the reserved rates meets every
//! deadline (the work of the jobs inside any window is at most what they
//! reserved in it), whatever the costs are; an item still left at its
//! job's deadline, by the rounding to whole items, is done then. In steady
//! state every level has one job in its window, so every cycle gets the
//! same budget: a cycle costs the head and the mean rate, give or take one
//! item of at most half the rate. Sealing a block is O(1) in steady flight
//! (the buffers change places; each configuration's positions in the
//! block are kept as a span as they are collected, not searched for).
//! Spreading each level on its own instead (the first version) let the
//! levels' largest items fall into one cycle at their common block
//! boundaries.
//!
//! ## Switching without a spike
//!
//! At a `continue` swap the work still pending — the jobs in progress and, in
//! every level, the inputs collected since the block began — belongs to the
//! old kernels. The jobs keep the spectra they were begun with (shared with
//! the form, [`std::sync::Arc`], so the old form comes back to the caller at
//! once). The inputs collected so far stay in the block: each position of a
//! level's block is marked with the configuration flown at its cycle (one of
//! [`JOB_SLOTS`] entries per level, the form's spectra shared), and the
//! block goes on collecting through the new form. At the block's end every
//! configuration in it becomes a job of its own — the block's inputs at its
//! positions, zero elsewhere, through its spectra — with the block's window
//! and deadline. By linearity the jobs' sum is the block's exact
//! contribution, `Σ_c Σ_{t ∈ c} F_{bB+t} · v_c[…]`, each input through the
//! kernels flown at its cycle, and a configuration's positions need not be
//! contiguous: switching back and forth between `A` and `B` every cycle
//! leaves two jobs per block, whatever the spacing. So the swap moves
//! pointers (O(levels)), and afterwards each level's window carries one job
//! per configuration that flew in the block: the cycle's supply is the sum
//! of their rates (two configurations: twice the level's steady rate, for
//! one block's window), and no job is ever completed at once. Only a block
//! that would hold more than [`JOB_SLOTS`] configurations seals the inputs
//! of the one flown so far early (as a job whose window starts at the swap),
//! and only if every job buffer is then taken is the earliest job completed
//! at once.
//!
//! ## Exporting without a spike
//!
//! The work pending at an export is the engine's memory of recent inputs not
//! yet in the rings. [`crate::Engine::export_state`] completes it at once with
//! the kernels it belongs to ([`Partitioned::flush`]: up to one block's work
//! of every level, milliseconds on set (b)).
//! [`crate::Engine::export_state_deferred`] (the `replay` switch's first step)
//! copies it instead: the rings as they are, and per level the collected
//! block with its configuration marks and every job with work left (inputs,
//! spectra of the inputs, progress, and an `Arc` of the spectra it belongs
//! to) into buffers of the [`crate::EngineState`] made beforehand — O(state),
//! no allocation, and the engine flies on unchanged. Off the cycle thread
//! [`crate::EngineState::complete_pending`] runs that copy to the end, each
//! job through the same items as the engine would, into the exported
//! partial answers (entry `k` for cycle `S + k`), so the state is exactly the
//! one the flushing export gives (to rounding: the same operations). Importing a
//! state (`Replace`) drops the pending work; adding one (`Add`) keeps it; a
//! state still holding pending work is refused by both
//! ([`crate::SwitchError::PendingWork`]).

use std::sync::Arc;

use crate::direct::DirectForm;
use crate::fft::staged::{Stage, StagedRealFft};
use crate::fft::{Complex64, RealFft};
use crate::switch::{PartialAnswers, PendingWork, SwitchError};
use crate::{EngineSpec, Kernels, Load, PairKernel, Strategy};

mod calibration;
pub use calibration::ItemCosts;
use calibration::{ItemClock, Untimed};

/// One level of a [`Layout`]: segments of `block` taps from tap `offset` on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Level {
    /// Block size `B` (cycles per block, taps per segment).
    pub block: usize,
    /// First tap `o` of the level (`o ≥ 2B`, so the work has `B` cycles).
    pub offset: usize,
    /// Segments `k`: the level covers taps `o … o + k·B − 1`.
    pub segments: usize,
}

/// Where the kernels of a partitioned form are cut (module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    head: usize,
    levels: Vec<Level>,
}

impl Layout {
    /// The cuts for kernels up to `length` taps: head `2·first_block`, then
    /// levels doubling from `first_block` up to `max_block` (both rounded up
    /// to powers of two, `max_block ≥ first_block`).
    pub fn plan(length: usize, first_block: usize, max_block: usize) -> Layout {
        let first = first_block.max(1).next_power_of_two();
        let max = max_block.max(first).next_power_of_two();
        let head = (2 * first).min(length.max(1));
        let mut levels = Vec::new();
        let mut block = first;
        while 2 * block < length {
            let offset = 2 * block;
            let needed = (length - offset).div_ceil(block);
            let segments = if block < max { needed.min(2) } else { needed };
            levels.push(Level { block, offset, segments });
            if block == max {
                break;
            }
            block *= 2;
        }
        Layout { head, levels }
    }

    /// Taps folded by the direct form every cycle.
    pub fn head(&self) -> usize {
        self.head
    }

    /// The FFT levels, smallest block first.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// Multiply-adds (real, counting a complex one as 4) and transform points
    /// per cycle for `pairs` pairs of `length` taps, `m` inputs and `p`
    /// outputs: the cost model's counts (see [`crate::plan`](mod@crate::plan)).
    pub fn work_per_cycle(&self, pairs: usize, m: usize, p: usize) -> (f64, f64) {
        let mut mac = (pairs * self.head) as f64;
        let mut points = 0.0;
        for l in &self.levels {
            let b = l.block as f64;
            mac += (pairs * l.segments) as f64 * 4.0 * (b + 1.0) / b;
            points += ((m + p * l.segments) as f64) * 2.0 * b * (2.0 * b).log2() / b;
        }
        (mac, points)
    }
}

/// The kernels of one level: the segments' spectra, grouped by the unit
/// (output, segment) that sums them.
#[derive(Clone, Debug)]
struct LevelKernels {
    /// All spectra, `B + 1` bins each, scaled by `1/(2B)` (the inverse's
    /// normalisation); a unit's `T` terms bin-major from its `at`: bin `k`
    /// of term `t` at `at + k·T + t`, so a chunk of bins reads one stream.
    spectra: Vec<Complex64>,
    units: Vec<Unit>,
    /// The input of every term of every unit.
    terms: Vec<usize>,
    /// The block's work in the order it is done, each item with the
    /// estimated cost of all items up to and including it.
    items: Vec<(Item, f64)>,
    /// The level's transforms in stages, where one would cost more than the
    /// schedule's largest item ([`LevelKernels::schedule`]); `None`: whole.
    staged: Option<StagedRealFft>,
    /// The largest estimated item the transforms were staged for.
    largest: f64,
    /// Each kind's cost over its estimate ([`calibration`]; 1 until calibrated).
    factors: [f64; KINDS],
}

/// One indivisible piece of a block's work.
#[derive(Clone, Debug)]
enum Item {
    /// The forward transform of an input's block.
    Forward(usize),
    /// A stage of the forward transform of an input's block.
    ForwardStage(usize, Stage),
    /// Bins `bins` of a unit's sum of products.
    Products { unit: usize, bins: std::ops::Range<usize> },
    /// The unit's inverse transform, added into the ring.
    Inverse(usize),
    /// A stage of the inverse transform of the unit whose products precede it.
    InverseStage(Stage),
    /// Values `values` of the unit's staged inverse transform added into the ring.
    AddOut { unit: usize, values: std::ops::Range<usize> },
}

impl Item {
    /// The kind of work (an index below [`KINDS`]) whose cost per estimated
    /// unit the calibration measures: a unit's first chunk of products,
    /// which starts the stream of the unit's spectra, apart from the others.
    fn kind(&self) -> usize {
        match self {
            Item::Forward(_) => 0,
            Item::ForwardStage(..) => 1,
            Item::Products { bins, .. } if bins.start == 0 => 2,
            Item::Products { .. } => 3,
            Item::Inverse(_) => 4,
            Item::InverseStage(_) => 5,
            Item::AddOut { .. } => 6,
        }
    }
}

/// Kinds of [`Item`] ([`Item::kind`]).
const KINDS: usize = 7;

/// Estimated cost of one complex multiply-add of the products, in the unit
/// where a transform of `n` points costs `n·log₂n + 2n`: timed item by item
/// in the bench's flight of set (b) (module doc), where the spectra of the
/// large levels come from memory; the calibration ([`calibration`])
/// corrects it per level and kind.
const PRODUCT_COST: f64 = 8.0;

/// The most bins multiplied per [`Item::Products`]; fewer where a chunk
/// would cost more than the schedule's largest item (down to
/// [`MIN_BINS_PER_ITEM`]).
const BINS_PER_ITEM: usize = 64;

/// The fewest bins per [`Item::Products`] (below it the item's own overhead
/// would dominate).
const MIN_BINS_PER_ITEM: usize = 8;

impl LevelKernels {
    /// Orders the work: every forward transform, then unit by unit its
    /// products in chunks of bins and its inverse transform (nothing at all
    /// for a level without units). Costs: a transform `n·log₂n` plus the `2n`
    /// values it copies in or adds out, a complex multiply-add 4 (flops,
    /// roughly; the ratio matches the planner's calibration on this machine).
    /// A transform dearer than `largest` is cut into stages
    /// ([`crate::fft::staged`]), as few radix-2 steps as bring every stage
    /// within `largest` (or the most there are), each stage an item of its
    /// own cost; the staged inverse's addition into the ring follows in
    /// ranges of values within `largest`. Every item's estimate is then multiplied by its kind's factor
    /// ([`calibration`]).
    fn schedule(&mut self, m: usize, block: usize, largest: f64) {
        let n = (2 * block) as f64;
        let fft = n * n.log2() + 2.0 * n;
        self.largest = largest;
        self.staged = None;
        let f = self.factors;
        if fft * f[0] > largest {
            let most = StagedRealFft::max_steps(2 * block);
            for steps in 1..=most {
                let plan = StagedRealFft::new(2 * block, steps);
                // The level keeps `block` values of scratch for the leaves.
                if plan.scratch_len() > block {
                    break;
                }
                let dearest = plan.forward_stages().iter().map(|s| plan.cost(s)).fold(0.0, f64::max);
                self.staged = Some(plan);
                if dearest * f[1].max(f[5]) <= largest {
                    break;
                }
            }
        }
        let mut total = 0.0;
        let mut push = |items: &mut Vec<(Item, f64)>, item: Item, cost: f64| {
            total += cost * f[item.kind()];
            items.push((item, total));
        };
        let mut items = Vec::new();
        if !self.units.is_empty() {
            for j in 0..m {
                match &self.staged {
                    None => push(&mut items, Item::Forward(j), fft),
                    Some(plan) => {
                        for stage in plan.forward_stages() {
                            let cost = plan.cost(&stage);
                            push(&mut items, Item::ForwardStage(j, stage), cost);
                        }
                    }
                }
            }
        }
        for (u, unit) in self.units.iter().enumerate() {
            let terms = unit.terms.len() as f64;
            // As many bins as keep a chunk within its share of the largest item.
            let bins = |factor: f64| {
                let most = PRODUCT_SHARE * largest / (PRODUCT_COST * terms * factor);
                (most as usize).clamp(MIN_BINS_PER_ITEM, BINS_PER_ITEM)
            };
            let (first, rest) = (bins(f[2]), bins(f[3]));
            let mut from = 0;
            while from <= block {
                let chunk = if from == 0 { first } else { rest };
                // The last chunk takes the odd bin (`B + 1` bins in all).
                let to = if from + chunk >= block { block + 1 } else { from + chunk };
                push(
                    &mut items,
                    Item::Products { unit: u, bins: from..to },
                    PRODUCT_COST * terms * (to - from) as f64,
                );
                from = to;
            }
            match &self.staged {
                None => push(&mut items, Item::Inverse(u), fft),
                Some(plan) => {
                    for stage in plan.inverse_stages() {
                        let cost = plan.cost(&stage);
                        push(&mut items, Item::InverseStage(stage), cost);
                    }
                    // The `2B − 1` values of the answer, in chunks within the largest item.
                    let chunk = ((largest / (2.0 * f[6])) as usize).max(64).min(2 * block);
                    let mut from = 0;
                    while from < 2 * block - 1 {
                        let to = (from + chunk).min(2 * block - 1);
                        push(
                            &mut items,
                            Item::AddOut { unit: u, values: from..to },
                            2.0 * (to - from) as f64,
                        );
                        from = to;
                    }
                }
            }
        }
        self.items = items;
    }

    /// The estimated cost of all the work.
    fn total(&self) -> f64 {
        self.items.last().map_or(0.0, |i| i.1)
    }

    /// The estimated cost of item `i`.
    fn cost(&self, i: usize) -> f64 {
        self.items[i].1 - if i == 0 { 0.0 } else { self.items[i - 1].1 }
    }
}

#[derive(Clone, Debug)]
struct Unit {
    output: usize,
    segment: usize,
    terms: std::ops::Range<usize>,
    /// Its spectra's first value in [`LevelKernels::spectra`].
    at: usize,
}

/// A configuration prepared for the partitioned strategy (made off the cycle
/// thread: it transforms every segment). Clones share the spectra.
#[derive(Clone, Debug)]
pub struct PartitionedForm {
    kernels: Kernels,
    head: Kernels,
    layout: Layout,
    /// Per level; shared with the jobs still computing with them after a swap.
    levels: Vec<Arc<LevelKernels>>,
    direct_below: usize,
    /// The estimated cost of the largest item of any level.
    max_item: f64,
}

impl PartitionedForm {
    /// Cuts `kernels` by `layout` and transforms the segments (allocates).
    /// Pairs of at most `direct_below` taps are held whole in the head (the
    /// direct form), where that is cheaper ([`crate::plan`](mod@crate::plan)).
    pub fn new(kernels: Kernels, layout: Layout, direct_below: usize) -> PartitionedForm {
        let h = layout.head;
        let whole = |v: &[f64]| v.len() <= direct_below.max(h);
        let head_spec = EngineSpec {
            n_inputs: kernels.n_inputs,
            n_outputs: kernels.n_outputs(),
            output_order: kernels.order.clone(),
            pairs: kernels
                .iter()
                .map(|(output, input, v)| {
                    let keep = if whole(v) { v.len() } else { h };
                    PairKernel { input, output, taps: v[..keep].to_vec() }
                })
                .collect(),
            tail: None,
        };
        let mut head = Kernels::from_valid(&head_spec);
        head.capacity.clone_from(&kernels.capacity);
        let mut levels: Vec<LevelKernels> = layout
            .levels
            .iter()
            .map(|level| {
                let b = level.block;
                let mut fft = RealFft::new(2 * b);
                let scale = 1.0 / (2 * b) as f64;
                let mut lk = LevelKernels {
                    spectra: Vec::new(),
                    units: Vec::new(),
                    terms: Vec::new(),
                    items: Vec::new(),
                    staged: None,
                    largest: f64::INFINITY,
                    factors: [1.0; KINDS],
                };
                for output in 0..kernels.n_outputs() {
                    for segment in 0..level.segments {
                        let from = level.offset + segment * b;
                        let start = lk.terms.len();
                        let mut pieces = Vec::new();
                        for (o, input, v) in kernels.iter() {
                            if o != output || v.len() <= from || whole(v) {
                                continue;
                            }
                            let piece = &v[from..v.len().min(from + b)];
                            if piece.iter().all(|&x| x == 0.0) {
                                continue;
                            }
                            lk.terms.push(input);
                            pieces.push(fft.spectrum_of(piece, scale));
                        }
                        if !pieces.is_empty() {
                            let at = lk.spectra.len();
                            lk.spectra.extend((0..=b).flat_map(|k| pieces.iter().map(move |s| s[k])));
                            lk.units.push(Unit { output, segment, terms: start..lk.terms.len(), at });
                        }
                    }
                }
                lk.schedule(kernels.n_inputs, b, f64::INFINITY);
                lk
            })
            .collect();
        // The steady supply per cycle with whole transforms; items within a
        // share of it (module doc).
        let supply: f64 = levels.iter().zip(&layout.levels).map(|(k, l)| k.total() / l.block as f64).sum();
        for (k, l) in levels.iter_mut().zip(&layout.levels) {
            k.schedule(kernels.n_inputs, l.block, LARGEST_SHARE * supply);
        }
        let levels: Vec<Arc<LevelKernels>> = levels.into_iter().map(Arc::new).collect();
        let max_item = max_item(&levels);
        PartitionedForm { kernels, head, layout, levels, direct_below, max_item }
    }

    /// The stored-form kernels (whole, uncut).
    pub fn kernels(&self) -> &Kernels {
        &self.kernels
    }

    /// The cuts.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Pairs up to this length are flown whole by the direct form.
    pub fn direct_below(&self) -> usize {
        self.direct_below
    }

    /// Per level, the radix-2 steps its transforms are staged in
    /// ([`crate::fft::staged`]; `None`: each transform is one item).
    pub fn transform_steps(&self) -> Vec<Option<usize>> {
        self.levels.iter().map(|k| k.staged.as_ref().map(StagedRealFft::steps)).collect()
    }
}

/// The estimated cost of the largest item of any of `levels`.
fn max_item(levels: &[Arc<LevelKernels>]) -> f64 {
    levels.iter().flat_map(|k| (0..k.items.len()).map(|i| k.cost(i))).fold(0.0, f64::max)
}

/// The largest item the schedule cuts the transforms to, as a share of the
/// supply per cycle (module doc).
pub(crate) const LARGEST_SHARE: f64 = 0.5;

/// A chunk of products as a share of the largest item: the chunks are
/// cut finer than the transforms, as they can be at little cost (module doc).
const PRODUCT_SHARE: f64 = 0.5;

/// Configurations per block of a level whose inputs wait for the block's
/// end without a spike (module doc), and job buffers per level (a job per
/// configuration of the last complete block).
pub const JOB_SLOTS: usize = 4;

/// The owner mark of a position not yet collected.
const NO_FORM: u8 = u8::MAX;

/// Supply per cycle over the rates the jobs reserve: the margin that lets
/// earliest-deadline-first finish before the deadlines despite whole items.
const SUPPLY_MARGIN: f64 = 1.05;

/// One block's work (module doc), in a buffer of its level.
#[derive(Clone)]
struct Job {
    /// The spectra it computes with; `None`: the slot is free. Kept until
    /// the deadline even when every item is done (the job's reserved rate
    /// counts in the supply for its whole window).
    kernels: Option<Arc<LevelKernels>>,
    /// The block's inputs, `B` per input (rows as the level's `collect`);
    /// positions `from..to` are its own.
    work: Vec<f64>,
    from: usize,
    to: usize,
    /// The inputs' spectra, `B + 1` per input (rows of the level's `rows.1`).
    x: Vec<Complex64>,
    /// The sum of products of the unit in progress.
    sum: Vec<Complex64>,
    /// A staged transform in progress: its `B` complex points, and the
    /// inverse's `2B` real values.
    stage: Vec<Complex64>,
    out: Vec<f64>,
    /// The cycle of position 0 of the block.
    start: u64,
    /// The last cycle (of the rings' heads) by which it must be done.
    deadline: u64,
    /// Items done.
    done: usize,
    /// Reserved cost per advance.
    rate: f64,
}

impl Job {
    fn new(m: usize, b: usize) -> Job {
        Job {
            kernels: None,
            work: vec![0.0; m * rows(b, m).0],
            from: 0,
            to: 0,
            x: vec![Complex64::new(0.0, 0.0); m * rows(b, m).1],
            sum: vec![Complex64::new(0.0, 0.0); b + 1],
            stage: vec![Complex64::new(0.0, 0.0); b],
            out: vec![0.0; 2 * b],
            start: 0,
            deadline: 0,
            done: 0,
            rate: 0.0,
        }
    }

    /// Makes this buffer (of the same level) a copy of `other`, without
    /// allocating: every field (the destructuring lists them all, so a new
    /// field must be copied here too).
    fn copy_from(&mut self, other: &Job) {
        let Job { kernels, work, from, to, x, sum, stage, out, start, deadline, done, rate } = other;
        self.kernels.clone_from(kernels);
        self.work.copy_from_slice(work);
        self.x.copy_from_slice(x);
        self.sum.copy_from_slice(sum);
        self.stage.copy_from_slice(stage);
        self.out.copy_from_slice(out);
        (self.from, self.to, self.start, self.deadline, self.done, self.rate) =
            (*from, *to, *start, *deadline, *done, *rate);
    }

    /// The kind of the next item ([`Item::kind`]; 0 if none is left).
    fn next_kind(&self) -> usize {
        self.kernels.as_ref().and_then(|k| k.items.get(self.done)).map_or(0, |i| i.0.kind())
    }

    /// The cost of the next item, if any is left.
    fn next_cost(&self) -> Option<f64> {
        let k = self.kernels.as_ref()?;
        (self.done < k.items.len()).then(|| k.cost(self.done))
    }
}

/// The positions `from..to` of a block where one configuration's inputs
/// lie, `count` of them (the others in between are other configurations').
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Span {
    from: usize,
    to: usize,
    count: usize,
}

/// The running state of one level (shaped by its [`Level`] alone).
#[derive(Clone)]
struct LevelState {
    level: Level,
    fft: RealFft,
    /// The strides of the rows of inputs and of their spectra ([`rows`]).
    rows: (usize, usize),
    /// The block being collected, `B` per input, a row of `rows.0` each.
    collect: Vec<f64>,
    /// Inputs in `collect` (its position in the block).
    filled: usize,
    /// The configurations whose inputs the block holds (module doc):
    /// position `t < filled` belongs to `forms[owner[t]]` while it is in
    /// that entry's span, and is sealed (its input in a job, or forgotten)
    /// otherwise.
    forms: Vec<Option<Arc<LevelKernels>>>,
    owner: Vec<u8>,
    /// Per entry of `forms`, the positions it holds not yet sealed.
    spans: [Span; JOB_SLOTS],
    /// The entry of `forms` flown now.
    flown: usize,
    /// Transform scratch, `2B`.
    real: Vec<f64>,
    /// The staged transforms' leaf scratch, `B`.
    scratch: Vec<Complex64>,
    jobs: Vec<Job>,
}

impl LevelState {
    fn new(level: Level, m: usize, kernels: &Arc<LevelKernels>, slots: usize) -> LevelState {
        let b = level.block;
        let mut forms = vec![None; JOB_SLOTS];
        forms[0] = Some(kernels.clone());
        LevelState {
            level,
            fft: RealFft::new(2 * b),
            rows: rows(b, m),
            collect: vec![0.0; m * rows(b, m).0],
            filled: 0,
            forms,
            owner: vec![NO_FORM; b],
            spans: [Span::default(); JOB_SLOTS],
            flown: 0,
            real: vec![0.0; 2 * b],
            scratch: vec![Complex64::new(0.0, 0.0); b],
            jobs: (0..slots).map(|_| Job::new(m, b)).collect(),
        }
    }

    /// Runs the next item of job `j` (which has one); `now` is the cycle of the rings' heads.
    fn step(&mut self, j: usize, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        let b = self.level.block;
        let (row, spectrum_row) = self.rows;
        let Job { kernels, work, from, to, x, sum, stage, out, start, done, .. } = &mut self.jobs[j];
        let Some(k) = kernels.as_deref() else { return };
        // The unit's product, whose first value is for cycle start + o + sB, into its ring.
        let level = self.level;
        let mut add = |u: usize, values: &[f64], range: std::ops::Range<usize>| {
            let unit = &k.units[u];
            let first = *start + (level.offset + unit.segment * b + range.start) as u64;
            debug_assert!(first >= now, "a partitioned block finished late");
            let ahead = first.saturating_sub(now) as usize;
            add_ahead(rings.output_mut(unit.output), heads[unit.output], ahead, &values[range]);
        };
        let scratch = &mut self.scratch;
        match (&k.items[*done].0, &k.staged) {
            (&Item::Forward(j), _) => {
                let real = &mut self.real;
                real[..*from].iter_mut().for_each(|v| *v = 0.0);
                real[*from..*to].copy_from_slice(&work[j * row + *from..j * row + *to]);
                real[*to..].iter_mut().for_each(|v| *v = 0.0);
                self.fft.forward(real, &mut x[j * spectrum_row..j * spectrum_row + b + 1]);
            }
            (Item::ForwardStage(j, s), Some(plan)) => {
                let input = &work[j * row + *from..j * row + *to];
                let spectrum = &mut x[j * spectrum_row..j * spectrum_row + b + 1];
                plan.forward_stage(s, input, *from, stage, spectrum, &mut scratch[..plan.scratch_len()]);
            }
            (Item::InverseStage(s), Some(plan)) => {
                plan.inverse_stage(s, sum, stage, out, &mut scratch[..plan.scratch_len()]);
            }
            (Item::AddOut { unit, values }, _) => add(*unit, out, values.clone()),
            (Item::ForwardStage(..) | Item::InverseStage(..), None) => {
                debug_assert!(false, "a staged item without a staged transform");
            }
            (Item::Products { unit, bins }, _) => {
                let unit = &k.units[*unit];
                let inputs = &k.terms[unit.terms.clone()];
                let t = inputs.len();
                let v = &k.spectra[unit.at + bins.start * t..unit.at + bins.end * t];
                unit_products(&mut sum[bins.clone()], x, spectrum_row, bins.start, inputs, v);
            }
            (&Item::Inverse(u), _) => {
                self.fft.inverse(sum, &mut self.real);
                add(u, &self.real, 0..2 * b - 1);
            }
        }
        *done += 1;
    }

    /// Runs every item left of job `j`.
    fn complete(&mut self, j: usize, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        while self.jobs[j].next_cost().is_some() {
            self.step(j, rings, heads, now);
        }
    }

    /// A job buffer for a new job: a free one, else one whose work is done
    /// (it gives up the rest of its window), else the earliest deadline's,
    /// completed now (only with more than [`JOB_SLOTS`] configurations in
    /// one block: module doc).
    fn take_slot(&mut self, rings: &mut PartialAnswers, heads: &[usize], now: u64) -> usize {
        let free = self.jobs.iter().position(|job| job.kernels.is_none());
        match free.or_else(|| self.jobs.iter().position(|job| job.next_cost().is_none())) {
            Some(j) => j,
            None => {
                let j = (0..self.jobs.len()).min_by_key(|&j| self.jobs[j].deadline).unwrap_or(0);
                self.complete(j, rings, heads, now);
                j
            }
        }
    }

    /// Seals the positions of the collected block (whose first cycle is
    /// `now − filled`) that belong to `forms[f]` as a job with its spectra,
    /// the other positions zero, its first advance being into cycle
    /// `first_step`; the entry's span is emptied.
    fn seal_form(
        &mut self,
        f: usize,
        now: u64,
        first_step: u64,
        rings: &mut PartialAnswers,
        heads: &[usize],
    ) {
        let filled = self.filled;
        let Some(kernels) = self.forms[f].clone() else { return };
        let own = f as u8;
        // Sealed from here on: a later span of the entry starts after `to`.
        let Span { from, to, count } = std::mem::take(&mut self.spans[f]);
        if count == 0 || kernels.items.is_empty() {
            return;
        }
        let j = self.take_slot(rings, heads, now);
        let b = self.level.block;
        let job = &mut self.jobs[j];
        if count == b {
            // The whole block (steady flight): the buffers change places.
            std::mem::swap(&mut self.collect, &mut job.work);
        } else {
            let row = self.rows.0;
            for (dst, src) in job.work.chunks_exact_mut(row).zip(self.collect.chunks_exact(row)) {
                for t in from..to {
                    dst[t] = if self.owner[t] == own { src[t] } else { 0.0 };
                }
            }
        }
        let start = now - filled as u64;
        let deadline = start + self.level.offset as u64 - 1;
        job.kernels = Some(kernels.clone());
        (job.from, job.to, job.start, job.deadline, job.done) = (from, to, start, deadline, 0);
        job.rate = kernels.total() / (deadline + 1 - first_step) as f64;
    }

    /// Seals the inputs of every configuration in the block (module doc).
    fn seal_all(&mut self, now: u64, first_step: u64, rings: &mut PartialAnswers, heads: &[usize]) {
        for f in 0..self.forms.len() {
            self.seal_form(f, now, first_step, rings, heads);
        }
    }

    /// Records this cycle's inputs `f` in the block, for the flown form.
    fn collect(&mut self, f: &[f64]) {
        let row = self.rows.0;
        for (j, &x) in f.iter().enumerate() {
            self.collect[j * row + self.filled] = x;
        }
        let t = self.filled;
        self.owner[t] = self.flown as u8;
        let span = &mut self.spans[self.flown];
        if span.count == 0 {
            span.from = t;
        }
        (span.to, span.count) = (t + 1, span.count + 1);
        self.filled += 1;
    }

    /// The block is complete (at the advance into cycle `now`): a job per
    /// configuration in it, every one with the block's window; the next
    /// block starts with the flown form alone.
    fn end_block(&mut self, now: u64, rings: &mut PartialAnswers, heads: &[usize]) {
        self.seal_all(now, now, rings, heads);
        self.filled = 0;
        self.spans = [Span::default(); JOB_SLOTS];
        if self.flown != 0 {
            self.forms.swap(0, self.flown);
            self.flown = 0;
        }
        self.forms[1..].iter_mut().for_each(|k| *k = None);
    }

    /// Makes `kernels` the flown form from the next input on: its entry of
    /// `forms` if it has one, else a free one; with every entry taken, the
    /// inputs of the form flown so far are sealed now, as a job whose window
    /// starts at the swap, and its entry taken.
    fn fly(&mut self, kernels: &Arc<LevelKernels>, now: u64, rings: &mut PartialAnswers, heads: &[usize]) {
        let same = |k: &Option<Arc<LevelKernels>>| k.as_ref().is_some_and(|k| Arc::ptr_eq(k, kernels));
        let idle = |l: &LevelState, f: usize| l.forms[f].is_none() || l.spans[f].count == 0;
        let f = match self.forms.iter().position(same) {
            Some(f) => f,
            None => {
                let f = (0..self.forms.len()).find(|&f| idle(self, f)).unwrap_or_else(|| {
                    self.seal_form(self.flown, now, now + 1, rings, heads);
                    self.flown
                });
                self.forms[f] = Some(kernels.clone());
                f
            }
        };
        self.flown = f;
    }

    /// Forgets the pending work and the collected inputs.
    fn drop_pending(&mut self) {
        self.spans = [Span::default(); JOB_SLOTS];
        self.jobs.iter_mut().for_each(|j| j.kernels = None);
    }

    /// Makes this level (of the same shape, with at least `2·JOB_SLOTS` job
    /// buffers) a copy of `other`'s pending work: its collected block and
    /// its jobs with work left. No allocation.
    fn copy_pending(&mut self, other: &LevelState) {
        self.collect.copy_from_slice(&other.collect);
        self.owner.copy_from_slice(&other.owner);
        (self.filled, self.flown, self.spans) = (other.filled, other.flown, other.spans);
        for (dst, src) in self.forms.iter_mut().zip(&other.forms) {
            dst.clone_from(src);
        }
        let mut k = 0;
        for job in other.jobs.iter().filter(|j| j.next_cost().is_some()) {
            self.jobs[k].copy_from(job);
            k += 1;
        }
        self.jobs[k..].iter_mut().for_each(|j| j.kernels = None);
    }

    /// Completes a copy made by [`LevelState::copy_pending`] into the partial
    /// answers `pa` of the boundary `now` (in future-cycle order), and lets
    /// go of every spectrum.
    fn complete_copy(&mut self, now: u64, pa: &mut PartialAnswers, heads: &[usize]) {
        self.seal_all(now, now + 1, pa, heads);
        for j in 0..self.jobs.len() {
            self.complete(j, pa, heads, now);
            self.jobs[j].kernels = None;
        }
        self.forms.iter_mut().for_each(|k| *k = None);
    }
}

/// A copy of a partitioned strategy's pending work at a deferred export
/// (module doc): every level's collected block and jobs with work left,
/// with the spectra they belong to.
#[derive(Clone)]
pub(crate) struct Pending {
    /// The boundary of the export (the cycle of entry 0 of the partial answers).
    now: u64,
    levels: Vec<LevelState>,
    /// Zeros, one per output: the exported partial answers start at entry 0.
    heads: Vec<usize>,
    /// It holds work not yet added.
    pub(crate) active: bool,
}

impl Pending {
    /// Made by `pending_buffer` of a strategy with these levels.
    fn fits(&self, levels: &[LevelState]) -> bool {
        self.levels.len() == levels.len()
            && self.levels.iter().zip(levels).all(|(a, b)| {
                a.level == b.level && a.collect.len() == b.collect.len() && a.jobs.len() >= 2 * JOB_SLOTS
            })
    }

    /// Adds the pending work into `pa` (the exported partial answers) and
    /// lets go of its spectra. No allocation; the work of up to a block of
    /// every level, so off the cycle thread.
    pub(crate) fn complete(&mut self, pa: &mut PartialAnswers) {
        if self.active {
            for level in &mut self.levels {
                level.complete_copy(self.now, pa, &self.heads);
            }
            self.active = false;
        }
    }
}

/// The strides `(inputs, spectra)` of a level's rows: the `m` inputs' `B`
/// values of a block (`collect`, a job's `work`) and their spectra's
/// `B + 1` bins (`x`). A row of a page or more is padded so that the rows
/// cross page boundaries at different positions: with rows whole pages
/// apart, every input's row crossed into a new page in the same cycle
/// (and the products read every input's spectrum across one in the same
/// chunk), each a TLB miss, together several µs in one cycle.
fn rows(b: usize, m: usize) -> (usize, usize) {
    const PAGE: usize = 4096;
    let pad = |len: usize, size: usize| if len * size >= PAGE { (PAGE / m.max(1)).div_ceil(size) } else { 0 };
    (b + pad(b, 8), b + 1 + pad(b + 1, 16))
}

/// `sum[q] = Σ_t x[inputs[t]·stride + first + q] · v[q·T + t]`, `T` the
/// number of terms: a chunk of a unit's sum of products, its spectra
/// bin-major ([`LevelKernels::spectra`]), the inputs' spectra `stride` apart.
pub(crate) fn unit_products(
    sum: &mut [Complex64],
    x: &[Complex64],
    stride: usize,
    first: usize,
    inputs: &[usize],
    v: &[Complex64],
) {
    for (q, (s, w)) in sum.iter_mut().zip(v.chunks_exact(inputs.len())).enumerate() {
        let mut acc = Complex64::new(0.0, 0.0);
        for (&input, w) in inputs.iter().zip(w) {
            let x = x[input * stride + first + q];
            acc.re += x.re * w.re - x.im * w.im;
            acc.im += x.re * w.im + x.im * w.re;
        }
        *s = acc;
    }
}

/// `ring[(head + ahead + t) mod C] += values[t]` for the `t` with `ahead + t < C`
/// (beyond the ring the exact values are zero: no kernel is longer than `C`).
fn add_ahead(ring: &mut [f64], head: usize, ahead: usize, values: &[f64]) {
    let c = ring.len();
    if ahead >= c {
        return;
    }
    let values = &values[..values.len().min(c - ahead)];
    let start = (head + ahead) % c;
    let first = values.len().min(c - start);
    for (d, v) in ring[start..start + first].iter_mut().zip(&values[..first]) {
        *d += v;
    }
    for (d, v) in ring[..values.len() - first].iter_mut().zip(&values[first..]) {
        *d += v;
    }
}

/// The partitioned strategy (module doc).
pub struct Partitioned {
    direct: DirectForm,
    /// The flown form; its `head` field holds the head kernels given back at
    /// the last swap (the flown head kernels are in `direct`).
    form: Box<PartitionedForm>,
    levels: Vec<LevelState>,
    /// Cycles advanced since reset: the cycle of the rings' heads.
    cycle: u64,
    /// Work (estimated cost) the schedule may still spend, carried between cycles.
    credit: f64,
    /// The largest item of the forms flown since the strategy was made.
    max_item: f64,
    /// `(deadline, level, job buffer)` of the jobs with work left
    /// ([`Partitioned::schedule`]; room for every job buffer, made once).
    order: Vec<(u64, usize, usize)>,
}

impl Partitioned {
    /// The strategy around a prepared form.
    pub fn new(mut form: Box<PartitionedForm>) -> Partitioned {
        let m = form.kernels.n_inputs;
        let placeholder = Kernels::from_valid(&EngineSpec {
            n_inputs: m,
            n_outputs: form.kernels.n_outputs(),
            output_order: form.kernels.order.clone(),
            pairs: Vec::new(),
            tail: None,
        });
        let head = std::mem::replace(&mut form.head, placeholder);
        let levels = form
            .layout
            .levels
            .iter()
            .zip(&form.levels)
            .map(|(&l, k)| LevelState::new(l, m, k, JOB_SLOTS))
            .collect();
        let max_item = form.max_item;
        let order = Vec::with_capacity(form.layout.levels.len() * JOB_SLOTS);
        Partitioned {
            direct: DirectForm::from_kernels(head),
            form,
            levels,
            cycle: 0,
            credit: 0.0,
            max_item,
            order,
        }
    }

    /// Completes all pending block work, each job with its own kernels, and
    /// the inputs collected so far with theirs (module doc).
    pub fn flush(&mut self) {
        let now = self.cycle;
        let (rings, heads) = self.direct.rings_mut();
        for s in &mut self.levels {
            s.seal_all(now, now + 1, rings, heads);
            for j in 0..s.jobs.len() {
                s.complete(j, rings, heads, now);
            }
        }
        self.direct.gather_next();
    }

    /// A buffer for the deferred export (allocates: make it
    /// before flying).
    fn pending_copy(&self) -> Pending {
        let m = self.form.kernels.n_inputs;
        let levels = self
            .levels
            .iter()
            .zip(&self.form.levels)
            .map(|(s, k)| {
                let mut copy = LevelState::new(s.level, m, k, 2 * JOB_SLOTS);
                copy.forms[0] = None;
                copy
            })
            .collect();
        Pending { now: 0, levels, heads: vec![0; self.form.kernels.n_outputs()], active: false }
    }

    /// The form flown.
    pub fn form(&self) -> &PartitionedForm {
        &self.form
    }

    /// Jobs with work left, over all levels (a switch's pending blocks among them).
    pub fn pending_jobs(&self) -> usize {
        self.levels.iter().flat_map(|s| &s.jobs).filter(|j| j.next_cost().is_some()).count()
    }

    /// Spends this cycle's supply on the items of all levels, earliest
    /// deadline first, then completes what is due now (module doc); every
    /// item scheduled runs through `clock` (in flight [`Untimed`]).
    fn schedule<C: ItemClock>(&mut self, now: u64, clock: &mut C) {
        let (rings, heads) = self.direct.rings_mut();
        let supply: f64 =
            self.levels.iter().flat_map(|s| &s.jobs).filter(|j| j.kernels.is_some()).map(|j| j.rate).sum();
        self.credit += SUPPLY_MARGIN * supply;
        // No cycle does more than the largest item or twice the supply: an
        // item that would take it beyond waits for the next cycle, where it
        // comes first (otherwise a large item would fall on top of the
        // smaller levels' items of the same cycle).
        let cap = self.max_item.max(2.0 * SUPPLY_MARGIN * supply);
        // The jobs with work left, earliest deadline first (ties: the smaller
        // level, then the job buffer); no deadline changes within the cycle,
        // so each is worked on until it has nothing left.
        self.order.clear();
        for (l, s) in self.levels.iter().enumerate() {
            for (j, job) in s.jobs.iter().enumerate() {
                if job.next_cost().is_some() {
                    self.order.push((job.deadline, l, j));
                }
            }
        }
        self.order.sort_unstable();
        let mut work = 0.0;
        let mut idle = true;
        'jobs: for &(_, l, j) in &self.order {
            let level = &mut self.levels[l];
            while let Some(cost) = level.jobs[j].next_cost() {
                if self.credit < 0.5 * cost || (work > 0.0 && work + cost > cap) {
                    idle = false;
                    break 'jobs;
                }
                self.credit -= cost;
                work += cost;
                let kind = if C::TIMED { level.jobs[j].next_kind() } else { 0 };
                clock.time(l, kind, cost, now, || level.step(j, rings, heads, now));
            }
        }
        if idle {
            // Nothing left: an idle supply is not banked.
            self.credit = self.credit.min(0.0);
        }
        for s in &mut self.levels {
            for j in 0..s.jobs.len() {
                if s.jobs[j].kernels.is_some() && s.jobs[j].deadline <= now {
                    s.complete(j, rings, heads, now);
                    s.jobs[j].kernels = None;
                }
            }
        }
    }
}

impl Partitioned {
    /// One `advance` (the [`Strategy`] method) with every scheduled item run
    /// through `clock`.
    fn advance_with<C: ItemClock>(&mut self, clock: &mut C) {
        self.direct.fold_advance();
        // The rings' heads are now at the next cycle.
        let now = self.cycle + 1;
        let f = self.direct.inputs();
        for s in &mut self.levels {
            s.collect(f);
        }
        let (rings, heads) = self.direct.rings_mut();
        for s in &mut self.levels {
            if s.filled == s.level.block {
                s.end_block(now, rings, heads);
            }
        }
        self.schedule(now, clock);
        self.cycle = now;
        self.direct.gather_next();
    }
}

impl Strategy for Partitioned {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        self.direct.respond(f, z);
    }

    fn advance(&mut self) {
        self.advance_with(&mut Untimed);
    }

    fn reset(&mut self) {
        self.direct.reset();
        for s in &mut self.levels {
            s.drop_pending();
            s.filled = 0;
        }
        self.cycle = 0;
        self.credit = 0.0;
    }

    fn name(&self) -> &'static str {
        "partitioned"
    }

    fn ring_capacity(&self) -> &[usize] {
        self.direct.ring_capacity()
    }

    fn swap_kernels(&mut self, kernels: &mut Kernels) -> Result<(), SwitchError> {
        let _ = kernels;
        Err(SwitchError::NeedsForm { strategy: self.name() })
    }

    /// The `continue` swap without a spike (module doc): every level's block
    /// goes on collecting, its inputs so far marked as the old form's, whose
    /// spectra it shares with the form given back. Keep that form (a library
    /// does) until its jobs are done, about `2·B_max` cycles: should the
    /// caller drop it before, the last job frees it on the cycle thread.
    fn swap_form(&mut self, form: &mut crate::Form) -> Result<(), SwitchError> {
        let crate::Form::Partitioned(other) = form else {
            return Err(SwitchError::FormDiffers { engine: self.name(), other: form.strategy_name() });
        };
        self.direct.check_swap(&other.head)?;
        if other.layout != self.form.layout {
            return Err(SwitchError::LayoutDiffers);
        }
        let now = self.cycle;
        let (rings, heads) = self.direct.rings_mut();
        for (s, k) in self.levels.iter_mut().zip(&other.levels) {
            s.fly(k, now, rings, heads);
        }
        self.direct.swap_kernels(&mut other.head)?;
        self.max_item = self.max_item.max(other.max_item);
        std::mem::swap(&mut self.form, other);
        std::mem::swap(&mut self.form.head, &mut other.head);
        // A completed job may have added to the next cycle's partial answer.
        self.direct.gather_next();
        Ok(())
    }

    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        self.flush();
        self.direct.export_partial_answers(pa)
    }

    fn pending_buffer(&self) -> PendingWork {
        PendingWork { partitioned: Some(Box::new(self.pending_copy())), ..PendingWork::default() }
    }

    /// The rings as they are, and a copy of the pending work (module doc);
    /// into a buffer not made by this strategy's `pending_buffer`, the
    /// pending work is completed first, as by `export_partial_answers`.
    fn export_deferred(
        &mut self,
        pa: &mut PartialAnswers,
        pending: &mut PendingWork,
    ) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        pending.deactivate();
        match pending.partitioned.as_deref_mut().filter(|p| p.fits(&self.levels)) {
            Some(copy) => {
                for (dst, src) in copy.levels.iter_mut().zip(&self.levels) {
                    dst.copy_pending(src);
                }
                (copy.now, copy.active) = (self.cycle, true);
            }
            None => self.flush(),
        }
        self.direct.export_partial_answers(pa)
    }

    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        if load == Load::Replace {
            self.levels.iter_mut().for_each(LevelState::drop_pending);
        }
        self.direct.load_partial_answers(pa, load)
    }
}
