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
//! Block `b` is complete at the `advance` of cycle `(b+1)B − 1`. Its work —
//! `m` forward transforms, then per (output, segment) present the products
//! summed over the inputs, in chunks of 64 bins, and one inverse transform —
//! is a list of items with estimated costs (a transform `n·log₂n`, a complex
//! multiply-add 4), spread over the `B` advances from that one on: after the
//! `t`-th of them, the items within `t/B` of the block's total cost are done
//! (all of them after the `B`-th). The earliest partial answer it makes is
//! for cycle `bB + o ≥ (b+2)B`, after the last of those advances, so it is
//! always in time; and no cycle does more than its share plus one item. The
//! largest item is one transform of `2·B_max` points, which bounds the worst
//! cycle.
//!
//! ## Switching
//!
//! The work still pending at a boundary (blocks complete or begun whose
//! transforms are not all done) is the engine's memory of recent inputs not
//! yet in the rings. Before a `continue` swap or an export it is completed
//! at once with the kernels it belongs to ([`Partitioned::flush`]: a one-off
//! cost on the cycle of the switch, up to one block's work of every level),
//! so the rings then hold the whole memory and everything else is the
//! direct form's. Importing a state (`Replace`) drops the pending work.
//! Measured on set (b) (BENCHMARKS.md) that completion costs milliseconds on
//! the switch's cycle: a known spike of this strategy's switches, which
//! keeping the old form for its pending blocks would remove (not done).

use crate::direct::DirectForm;
use crate::fft::{multiply_add, Complex64, RealFft};
use crate::switch::{PartialAnswers, SwitchError};
use crate::{EngineSpec, Kernels, Load, PairKernel, Strategy};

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
    /// outputs: the cost model's counts (see [`crate::plan`]).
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
    /// All spectra, `B + 1` bins each, scaled by `1/(2B)` (the inverse's normalisation).
    spectra: Vec<Complex64>,
    units: Vec<Unit>,
    /// `(input, first bin in spectra)` of every term of every unit.
    terms: Vec<(usize, usize)>,
    /// The block's work in the order it is done, each item with the
    /// estimated cost of all items up to and including it.
    items: Vec<(Item, f64)>,
}

/// One indivisible piece of a block's work.
#[derive(Clone, Debug)]
enum Item {
    /// The forward transform of an input's block.
    Forward(usize),
    /// Bins `bins` of a unit's sum of products.
    Products { unit: usize, bins: std::ops::Range<usize> },
    /// The unit's inverse transform, added into the ring.
    Inverse(usize),
}

/// Bins multiplied per [`Item::Products`]: small enough that no item costs
/// much more than a transform.
const BINS_PER_ITEM: usize = 64;

impl LevelKernels {
    /// Orders the work: every forward transform, then unit by unit its
    /// products in chunks of bins and its inverse transform. Costs: a
    /// transform `n·log₂n`, a complex multiply-add 4 (flops, roughly).
    fn schedule(&mut self, m: usize, block: usize) {
        let n = (2 * block) as f64;
        let fft = n * n.log2();
        let mut total = 0.0;
        let mut push = |items: &mut Vec<(Item, f64)>, item, cost: f64| {
            total += cost;
            items.push((item, total));
        };
        let mut items = Vec::new();
        for j in 0..m {
            push(&mut items, Item::Forward(j), fft);
        }
        for (u, unit) in self.units.iter().enumerate() {
            let terms = unit.terms.len() as f64;
            let mut from = 0;
            while from <= block {
                let to = (from + BINS_PER_ITEM).min(block + 1);
                push(
                    &mut items,
                    Item::Products { unit: u, bins: from..to },
                    4.0 * terms * (to - from) as f64,
                );
                from = to;
            }
            push(&mut items, Item::Inverse(u), fft);
        }
        self.items = items;
    }
}

#[derive(Clone, Debug)]
struct Unit {
    output: usize,
    segment: usize,
    terms: std::ops::Range<usize>,
}

/// A configuration prepared for the partitioned strategy (made off the cycle
/// thread: it transforms every segment).
#[derive(Clone, Debug)]
pub struct PartitionedForm {
    kernels: Kernels,
    head: Kernels,
    layout: Layout,
    levels: Vec<LevelKernels>,
    direct_below: usize,
}

impl PartitionedForm {
    /// Cuts `kernels` by `layout` and transforms the segments (allocates).
    /// Pairs of at most `direct_below` taps are held whole in the head (the
    /// direct form), where that is cheaper ([`crate::plan`]).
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
        let levels = layout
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
                };
                for output in 0..kernels.n_outputs() {
                    for segment in 0..level.segments {
                        let from = level.offset + segment * b;
                        let start = lk.terms.len();
                        for (o, input, v) in kernels.iter() {
                            if o != output || v.len() <= from || whole(v) {
                                continue;
                            }
                            let piece = &v[from..v.len().min(from + b)];
                            if piece.iter().all(|&x| x == 0.0) {
                                continue;
                            }
                            lk.terms.push((input, lk.spectra.len()));
                            lk.spectra.extend(fft.spectrum_of(piece, scale));
                        }
                        if lk.terms.len() > start {
                            lk.units.push(Unit { output, segment, terms: start..lk.terms.len() });
                        }
                    }
                }
                lk.schedule(kernels.n_inputs, b);
                lk
            })
            .collect();
        PartitionedForm { kernels, head, layout, levels, direct_below }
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
}

/// The running state of one level (shaped by its [`Level`] alone).
struct LevelState {
    level: Level,
    fft: RealFft,
    /// The block being collected, `B` per input.
    collect: Vec<f64>,
    /// The block being transformed.
    work: Vec<f64>,
    /// Its spectra, `B + 1` per input.
    x: Vec<Complex64>,
    real: Vec<f64>,
    sum: Vec<Complex64>,
    /// Inputs in `collect` (its position in the block).
    filled: usize,
    /// Inputs put in `collect` since it was last sealed or flushed (a flush
    /// with none has nothing to do).
    unflushed: usize,
    job: Option<Job>,
}

/// A block being transformed: the cycle of its first input, units done, advances had.
#[derive(Clone, Copy)]
struct Job {
    start: u64,
    done: usize,
    steps: usize,
}

impl LevelState {
    fn new(level: Level, m: usize) -> LevelState {
        let b = level.block;
        LevelState {
            level,
            fft: RealFft::new(2 * b),
            collect: vec![0.0; m * b],
            work: vec![0.0; m * b],
            x: vec![Complex64::new(0.0, 0.0); m * (b + 1)],
            real: vec![0.0; 2 * b],
            sum: vec![Complex64::new(0.0, 0.0); b + 1],
            filled: 0,
            unflushed: 0,
            job: None,
        }
    }

    /// Runs items `job.done .. until` of the job; `now` is the cycle of the rings' heads.
    fn run(&mut self, k: &LevelKernels, until: usize, rings: &mut PartialAnswers, heads: &[usize], now: u64) {
        let Some(mut job) = self.job else { return };
        let b = self.level.block;
        let until = until.min(k.items.len());
        while job.done < until {
            match &k.items[job.done].0 {
                &Item::Forward(j) => {
                    self.real[..b].copy_from_slice(&self.work[j * b..(j + 1) * b]);
                    self.real[b..].iter_mut().for_each(|v| *v = 0.0);
                    self.fft.forward(&mut self.real, &mut self.x[j * (b + 1)..(j + 1) * (b + 1)]);
                }
                Item::Products { unit, bins } => {
                    let sum = &mut self.sum[bins.clone()];
                    sum.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
                    for &(input, at) in &k.terms[k.units[*unit].terms.clone()] {
                        let x = &self.x[input * (b + 1) + bins.start..input * (b + 1) + bins.end];
                        multiply_add(sum, x, &k.spectra[at + bins.start..at + bins.end]);
                    }
                }
                &Item::Inverse(u) => {
                    let unit = &k.units[u];
                    self.fft.inverse(&mut self.sum, &mut self.real);
                    // The product's first value is for cycle start + o + sB.
                    let first = job.start + (self.level.offset + unit.segment * b) as u64;
                    debug_assert!(first >= now, "a partitioned block finished late");
                    let ahead = (first - now) as usize;
                    add_ahead(
                        rings.output_mut(unit.output),
                        heads[unit.output],
                        ahead,
                        &self.real[..2 * b - 1],
                    );
                }
            }
            job.done += 1;
        }
        self.job = (job.done < k.items.len()).then_some(job);
    }

    /// Items due after `steps` of the `B` advances a job has: those whose
    /// cumulative cost is within `steps/B` of the total (all at `steps = B`).
    fn due(&self, k: &LevelKernels, steps: usize) -> usize {
        let total = k.items.last().map_or(0.0, |i| i.1);
        let budget = total * steps as f64 / self.level.block as f64;
        if steps >= self.level.block {
            return k.items.len();
        }
        // Items starting within the budget (an item is begun if its predecessors fit).
        k.items.partition_point(|&(_, upto)| upto <= budget) + 1
    }

    fn units(&self, k: &LevelKernels) -> usize {
        k.items.len()
    }

    /// Seals the collected block as the job starting at cycle `start`.
    fn seal(&mut self, start: u64) {
        std::mem::swap(&mut self.collect, &mut self.work);
        self.collect.iter_mut().for_each(|v| *v = 0.0);
        self.job = Some(Job { start, done: 0, steps: 0 });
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
        let levels = form.layout.levels.iter().map(|&l| LevelState::new(l, m)).collect();
        Partitioned { direct: DirectForm::from_kernels(head), form, levels, cycle: 0 }
    }

    /// Completes all pending block work with the kernels flown now (module doc).
    pub fn flush(&mut self) {
        let now = self.cycle;
        let (rings, heads) = self.direct.rings_mut();
        for (state, k) in self.levels.iter_mut().zip(&self.form.levels) {
            state.run(k, state.units(k), rings, heads, now);
            if state.unflushed > 0 {
                state.unflushed = 0;
                state.seal(now - state.filled as u64);
                state.run(k, state.units(k), rings, heads, now);
            }
        }
        self.direct.gather_next();
    }

    /// The form flown.
    pub fn form(&self) -> &PartitionedForm {
        &self.form
    }
}

impl Strategy for Partitioned {
    fn respond(&mut self, f: &[f64], z: &mut [f64]) {
        self.direct.respond(f, z);
    }

    fn advance(&mut self) {
        self.direct.fold_advance();
        // The rings' heads are now at the next cycle.
        let now = self.cycle + 1;
        let f = self.direct.inputs();
        for s in &mut self.levels {
            let b = s.level.block;
            for (j, &x) in f.iter().enumerate() {
                s.collect[j * b + s.filled] = x;
            }
            s.filled += 1;
            s.unflushed += 1;
        }
        let (rings, heads) = self.direct.rings_mut();
        for (s, k) in self.levels.iter_mut().zip(&self.form.levels) {
            let (b, items) = (s.level.block, s.units(k));
            if s.filled == b {
                // A job ends within its B advances, so the last one is done by now.
                s.run(k, items, rings, heads, now);
                s.filled = 0;
                s.unflushed = 0;
                s.seal(now - b as u64);
            }
            if let Some(job) = s.job.as_mut() {
                job.steps += 1;
                let steps = job.steps;
                let until = s.due(k, steps);
                s.run(k, until, rings, heads, now);
            }
        }
        self.cycle = now;
        self.direct.gather_next();
    }

    fn reset(&mut self) {
        self.direct.reset();
        for s in &mut self.levels {
            s.collect.iter_mut().for_each(|v| *v = 0.0);
            s.filled = 0;
            s.unflushed = 0;
            s.job = None;
        }
        self.cycle = 0;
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

    fn swap_form(&mut self, form: &mut crate::Form) -> Result<(), SwitchError> {
        let crate::Form::Partitioned(other) = form else {
            return Err(SwitchError::FormDiffers { engine: self.name(), other: form.strategy_name() });
        };
        self.direct.check_swap(&other.head)?;
        if other.layout != self.form.layout {
            return Err(SwitchError::LayoutDiffers);
        }
        self.flush();
        self.direct.swap_kernels(&mut other.head)?;
        std::mem::swap(&mut self.form, other);
        std::mem::swap(&mut self.form.head, &mut other.head);
        Ok(())
    }

    fn export_partial_answers(&mut self, pa: &mut PartialAnswers) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        self.flush();
        self.direct.export_partial_answers(pa)
    }

    fn load_partial_answers(&mut self, pa: &PartialAnswers, load: Load) -> Result<(), SwitchError> {
        self.direct.rings_mut().0.check_shape(pa.capacity())?;
        if load == Load::Replace {
            for s in &mut self.levels {
                s.collect.iter_mut().for_each(|v| *v = 0.0);
                s.unflushed = 0;
                s.job = None;
            }
        }
        self.direct.load_partial_answers(pa, load)
    }
}
