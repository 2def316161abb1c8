//! Prepared forms: a configuration's kernels laid out for one strategy.
//!
//! A [`Form`] is what a strategy flies and what a `continue` switch
//! exchanges ([`crate::Engine::switch_form`]): for the direct form the
//! [`Kernels`] themselves, for the partitioned strategy the kernels cut by a
//! [`Layout`] with every segment's spectrum ([`PartitionedForm`]), for the
//! split the head kernels and block-averaged tails ([`SplitForm`]). A form is
//! made off the cycle thread (it allocates, and the partitioned one
//! transforms); swapping one into an engine moves pointers only, and the
//! form flown so far comes back in its place, so a library keeps every
//! configuration prepared and the cycle thread never frees one.
//!
//! Every form keeps the whole stored-form kernels ([`Form::kernels`]): the
//! `replay` correction ([`crate::EngineState::replay`]) and reports work on
//! them, whatever the strategy. The partial answers (the state exported and
//! imported, [`crate::EngineState`]) have the same shape for every strategy:
//! one entry per ring slot of [`Kernels::capacity`].

use std::time::Duration;

use crate::partitioned::{Layout, Partitioned, PartitionedForm};
use crate::split::{Split, SplitForm};
use crate::{DirectForm, EngineSpec, Kernels, SpecError, Strategy};

/// The most flying a partitioned form's calibration takes
/// ([`PartitionedForm::calibrate`]; about 40 ms for set (b), 72 × 7000, in a
/// release build; a debug build may stop it early, keeping the estimates of
/// what it did not reach).
pub const CALIBRATION_BUDGET: Duration = Duration::from_millis(200);

/// Which strategy a form is prepared for, with its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrategyKind {
    /// The paper's partial-answer array, every tap folded every cycle.
    Direct,
    /// Zero-latency partitioned FFT ([`crate::partitioned`]): a direct head
    /// of `2·first_block` taps, then FFT levels doubling up to `max_block`.
    Partitioned { first_block: usize, max_block: usize },
    /// The paper's two-speed split ([`crate::split`]): a head of `head` taps
    /// every cycle, the tail every `n`-th cycle (not exact: see its bound).
    Split { n: usize, head: usize },
}

/// A strategy with the per-pair choice the planner made ([`crate::plan`](mod@crate::plan)):
/// in the partitioned form, pairs of at most `direct_below` taps are flown
/// whole by the direct form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    pub kind: StrategyKind,
    pub direct_below: usize,
}

impl StrategyKind {
    /// The partitioned strategy with the block sizes the benchmarks chose
    /// (BENCHMARKS.md): head 64 taps, blocks 32 to 1024.
    pub const PARTITIONED: StrategyKind = StrategyKind::Partitioned { first_block: 32, max_block: 1024 };

    /// The strategy's short name, as [`crate::Strategy::name`] gives it.
    pub fn name(&self) -> &'static str {
        match self {
            StrategyKind::Direct => "direct",
            StrategyKind::Partitioned { .. } => "partitioned",
            StrategyKind::Split { .. } => "split",
        }
    }
}

/// A configuration prepared for one strategy (module doc).
#[derive(Clone, Debug)]
pub enum Form {
    Direct(Kernels),
    Partitioned(Box<PartitionedForm>),
    Split(Box<SplitForm>),
}

impl Form {
    /// Prepares `kernels` for `kind` (allocates; off the cycle thread). The
    /// partitioned layout is planned for the longest ring, so forms made from
    /// [`Kernels::for_configurations`] share one layout and can be swapped.
    pub fn prepare(kernels: Kernels, kind: StrategyKind) -> Form {
        Form::prepare_choice(kernels, Choice { kind, direct_below: 0 })
    }

    /// As [`Form::prepare`], with the planner's per-pair choice. A
    /// partitioned form's schedule is calibrated by a flight of it
    /// ([`PartitionedForm::calibrate`], at most [`CALIBRATION_BUDGET`]).
    pub fn prepare_choice(kernels: Kernels, choice: Choice) -> Form {
        Form::prepare_all(vec![kernels], choice).remove(0)
    }

    /// Every configuration of a library prepared for `choice` (kernels of
    /// [`Kernels::for_configurations`], mutually switchable): a partitioned
    /// library's schedule is calibrated once, by a flight of its largest
    /// configuration, and every form costed alike, so the forms' jobs share
    /// one unit of cost when a switch leaves both in flight.
    pub fn prepare_all(kernels: Vec<Kernels>, choice: Choice) -> Vec<Form> {
        let mut forms: Vec<Form> = kernels.into_iter().map(|k| Form::uncalibrated(k, choice)).collect();
        let largest = forms
            .iter()
            .filter_map(|f| match f {
                Form::Partitioned(p) => Some(p),
                _ => None,
            })
            .max_by_key(|p| p.kernels().total_taps());
        if let Some(costs) = largest.map(|p| p.calibrate(CALIBRATION_BUDGET)) {
            for form in &mut forms {
                if let Form::Partitioned(p) = form {
                    p.recost(&costs);
                }
            }
        }
        forms
    }

    /// The form with the schedule's estimated costs.
    fn uncalibrated(kernels: Kernels, choice: Choice) -> Form {
        match choice.kind {
            StrategyKind::Direct => Form::Direct(kernels),
            StrategyKind::Partitioned { first_block, max_block } => {
                let length = kernels.capacity.iter().copied().max().unwrap_or(1);
                let layout = Layout::plan(length, first_block, max_block);
                Form::Partitioned(Box::new(PartitionedForm::new(kernels, layout, choice.direct_below)))
            }
            StrategyKind::Split { n, head } => Form::Split(Box::new(SplitForm::new(kernels, n, head))),
        }
    }

    /// Every configuration of a library prepared for `kind`, mutually
    /// switchable ([`Kernels::for_configurations`]).
    pub fn for_configurations(specs: &[EngineSpec], kind: StrategyKind) -> Result<Vec<Form>, SpecError> {
        Form::for_configurations_choice(specs, Choice { kind, direct_below: 0 })
    }

    /// As [`Form::for_configurations`], with the planner's per-pair choice.
    pub fn for_configurations_choice(specs: &[EngineSpec], choice: Choice) -> Result<Vec<Form>, SpecError> {
        Ok(Form::prepare_all(Kernels::for_configurations(specs)?, choice))
    }

    /// The whole stored-form kernels.
    pub fn kernels(&self) -> &Kernels {
        match self {
            Form::Direct(k) => k,
            Form::Partitioned(f) => f.kernels(),
            Form::Split(f) => f.kernels(),
        }
    }

    /// The name of the strategy the form is for.
    pub fn strategy_name(&self) -> &'static str {
        match self {
            Form::Direct(_) => "direct",
            Form::Partitioned(_) => "partitioned",
            Form::Split(_) => "split",
        }
    }

    /// The strategy flying this form.
    pub(crate) fn into_strategy(self) -> Box<dyn Strategy> {
        match self {
            Form::Direct(k) => Box::new(DirectForm::from_kernels(k)),
            Form::Partitioned(f) => Box::new(Partitioned::new(f)),
            Form::Split(f) => Box::new(Split::new(f)),
        }
    }
}
