//! # What is in a set and what it costs per cycle (`convo inspect`)
//!
//! One line per pair, columns:
//!
//! * `taps` — stored taps `L`; `seconds` — their span `L·dt`;
//! * `order` — the output's integration order `r`;
//! * `response`, `peak`, `final`, `units` — what a user reads off the pair's
//!   step response `H`. For `r = 0` the response is `H` itself: `peak` is
//!   `max |H((k+1)·dt)|` over the stored kernel and `final` its value at
//!   `L·dt`, the settled value, in `OUT per IN`. For an integrated output the
//!   step response keeps growing after the kernel (by design), so its value
//!   at `L·dt` says nothing; what settles is its `r`-th derivative, and that
//!   is shown: `dH/dt` for `r = 1` (the rate, `OUT/s per IN`), `d²H/dt²` for
//!   `r = 2` (`OUT/s² per IN`), … — computed from the stored taps as
//!   `u_r[k] / dt^r`, where `u_r` is the running sum of the taps (`u_1` is
//!   the kernel `w`, the step response's increment per cycle, so for `r = 1`
//!   the column is `w[k]/dt`, the mean rate over cycle `k`). `final` is then
//!   the rate (acceleration, …) the response settles to, `peak` its largest
//!   magnitude over the kernel;
//! * `bytes` — the taps' storage (8 per tap); `MAC/cycle` — multiply-adds per
//!   cycle, `L`: one in `respond` (`w[0]·F`, Eq. 4) and `L − 1` in `advance`
//!   (Eq. 5).
//!
//! Totals add an output's `r` integrator additions per cycle.
//!
//! The first line ends with the set's on-disk format version (1, or 2 for a
//! set with a modal tail; see [`crate::io`]).
//!
//! **Modal tails** ([`crate::tail`]). A pair with a tail row is marked `*`
//! after its name; its `peak` and `final` are read over the whole signature,
//! head and tail, over its span ([`crate::tail::span`]: until the slowest
//! mode has decayed to 10⁻¹² of its start, at most 2²⁰ cycles), so `final`
//! is the value the slow modes settle to; `taps`, `seconds`, `bytes` and
//! `MAC/cycle` are the FIR head's. Below the table, one line: the tail's
//! states `n`, its rows, the eigenvalue moduli of its transition `a`
//! (largest first; one is a pole at one, an integrator), the slowest mode's
//! time constant `−dt / ln|λ|max` (`inf` for a pole at one), and the tail's
//! multiply-adds per cycle besides the FIR taps, held densely:
//! `(inputs with a row)·(n² + n) + rows·n`.

use crate::SignatureSet;
use std::fmt;

/// One pair's line of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct PairInspection {
    /// `INPUT->OUTPUT`.
    pub pair: String,
    /// What `peak` and `final` are: `H` (order 0), `dH/dt` (order 1), `d²H/dt²`, `d³H/dt³`.
    pub response: &'static str,
    /// Their units: `OUT per IN`, `OUT/s per IN`, `OUT/s² per IN`, …
    pub units: String,
    /// Stored taps `L`.
    pub taps: usize,
    /// `L·dt`, seconds.
    pub seconds: f64,
    /// Integration order of the output.
    pub order: u8,
    /// Largest magnitude of the response (module doc) over the kernel.
    pub peak: f64,
    /// Its value at the end of the kernel: for order 0 `H(L·dt)`, else the settled derivative.
    pub final_value: f64,
    /// `8·L`.
    pub bytes: usize,
    /// Multiply-adds per cycle, `L`.
    pub macs_per_cycle: usize,
    /// Whether the pair has a modal tail row (`peak`, `final` include it).
    pub tail: bool,
}

/// A set's modal tail (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct TailInspection {
    /// Slow states `n`.
    pub states: usize,
    /// Rows (pairs with a tail).
    pub rows: usize,
    /// Eigenvalue moduli of the transition, largest first.
    pub moduli: Vec<f64>,
    /// The slowest mode's time constant, s (infinite for a pole at one).
    pub slowest_time_constant: f64,
    /// Multiply-adds per cycle besides the FIR taps.
    pub macs_per_cycle: usize,
}

/// The whole table.
#[derive(Clone, Debug, PartialEq)]
pub struct Inspection {
    /// Set name.
    pub name: String,
    /// Cycle, seconds.
    pub dt: f64,
    /// Number of inputs.
    pub n_inputs: usize,
    /// Number of outputs.
    pub n_outputs: usize,
    /// One entry per present pair, in the set's order.
    pub pairs: Vec<PairInspection>,
    /// Sum of taps.
    pub total_taps: usize,
    /// Sum of bytes.
    pub total_bytes: usize,
    /// Multiply-adds per cycle, all pairs.
    pub total_macs_per_cycle: usize,
    /// Integrator additions per cycle (`Σ r_i`).
    pub integrator_adds_per_cycle: usize,
    /// `total_macs_per_cycle / dt`.
    pub macs_per_second: f64,
    /// Longest kernel, seconds.
    pub longest_seconds: f64,
    /// The on-disk format version the set is written in (1, or 2 with a tail).
    pub format_version: u32,
    /// The modal tail, if any.
    pub tail: Option<TailInspection>,
}

/// Inspects a set.
pub fn inspect(set: &SignatureSet) -> Inspection {
    let pairs: Vec<PairInspection> = set
        .signatures
        .iter()
        .map(|s| {
            let taps = s.taps.len();
            let order = set.output_order[s.output];
            let tail = crate::tail::row(set, s.input, s.output).is_some();
            // u_r: the running sum of the stored kernel (tail included) over its span; per second^r.
            let scale = set.dt.powi(order as i32);
            let mut acc = 0.0;
            let h: Vec<f64> = crate::tail::stored_kernel(set, s, set.span(s))
                .iter()
                .map(|t| {
                    acc += t;
                    acc / scale
                })
                .collect();
            let per_s = match order {
                0 => String::new(),
                1 => "/s".to_string(),
                2 => "/s²".to_string(),
                _ => "/s³".to_string(),
            };
            PairInspection {
                pair: set.pair_name(s),
                response: ["H", "dH/dt", "d²H/dt²", "d³H/dt³"][(order as usize).min(3)],
                units: format!("{}{per_s} per {}", set.outputs[s.output].unit, set.inputs[s.input].unit),
                taps,
                seconds: taps as f64 * set.dt,
                order,
                peak: h.iter().fold(0.0f64, |m, v| m.max(v.abs())),
                final_value: h.last().copied().unwrap_or(0.0),
                bytes: 8 * taps,
                macs_per_cycle: taps,
                tail,
            }
        })
        .collect();
    let total_taps = pairs.iter().map(|p| p.taps).sum();
    Inspection {
        name: set.name.clone(),
        dt: set.dt,
        n_inputs: set.inputs.len(),
        n_outputs: set.outputs.len(),
        total_taps,
        total_bytes: 8 * total_taps,
        total_macs_per_cycle: total_taps,
        integrator_adds_per_cycle: set.output_order.iter().map(|&r| r as usize).sum(),
        macs_per_second: total_taps as f64 / set.dt,
        longest_seconds: pairs.iter().map(|p| p.seconds).fold(0.0, f64::max),
        pairs,
        format_version: if set.tail.is_some() { crate::FORMAT_VERSION } else { 1 },
        tail: set.tail.as_ref().map(|t| TailInspection {
            states: t.n_states,
            rows: t.rows.len(),
            moduli: crate::tail::moduli(t),
            slowest_time_constant: crate::tail::slowest_time_constant(t, set.dt).unwrap_or(0.0),
            macs_per_cycle: crate::tail::macs_per_cycle(t),
        }),
    }
}

/// A number to five significant digits, trailing zeros dropped.
fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-3..1e5).contains(&a) {
        let digits = if a == 0.0 { 0 } else { (4 - a.log10().floor() as i32).clamp(0, 7) as usize };
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.4e}")
    }
}

impl Inspection {
    /// The plain-text table `convo inspect` prints.
    pub fn render(&self) -> String {
        self.to_string()
    }
}

impl fmt::Display for Inspection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "set {}: {} inputs, {} outputs, {} pairs, dt = {} s ({} Hz), format version {}",
            self.name,
            self.n_inputs,
            self.n_outputs,
            self.pairs.len(),
            self.dt,
            num(1.0 / self.dt),
            self.format_version
        )?;
        let head =
            ["pair", "taps", "seconds", "order", "response", "peak", "final", "units", "bytes", "MAC/cycle"];
        let mut rows: Vec<[String; 10]> = self
            .pairs
            .iter()
            .map(|p| {
                [
                    if p.tail { format!("{}*", p.pair) } else { p.pair.clone() },
                    p.taps.to_string(),
                    num(p.seconds),
                    p.order.to_string(),
                    p.response.to_string(),
                    num(p.peak),
                    num(p.final_value),
                    p.units.clone(),
                    p.bytes.to_string(),
                    p.macs_per_cycle.to_string(),
                ]
            })
            .collect();
        rows.push([
            "total".into(),
            self.total_taps.to_string(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            self.total_bytes.to_string(),
            self.total_macs_per_cycle.to_string(),
        ]);
        let mut width: [usize; 10] = head.map(|h| h.chars().count());
        for r in &rows {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |f: &mut fmt::Formatter<'_>, cells: &[String]| -> fmt::Result {
            let mut s = String::new();
            for (c, (text, w)) in cells.iter().zip(width).enumerate() {
                // Names left, numbers right.
                if c == 0 || c == 4 || c == 7 {
                    s.push_str(&format!("{text:<w$}  "));
                } else {
                    s.push_str(&format!("{text:>w$}  "));
                }
            }
            writeln!(f, "{}", s.trim_end())
        };
        line(f, &head.map(String::from))?;
        line(f, &width.map(|w| "-".repeat(w)))?;
        let (total, pairs) = rows.split_last().expect("total row");
        for r in pairs {
            line(f, r)?;
        }
        line(f, &width.map(|w| "-".repeat(w)))?;
        line(f, total)?;
        writeln!(
            f,
            "per cycle: {} multiply-adds + {} integrator additions; {} multiply-adds/s; longest kernel {} s",
            self.total_macs_per_cycle,
            self.integrator_adds_per_cycle,
            num(self.macs_per_second),
            num(self.longest_seconds)
        )?;
        if let Some(t) = &self.tail {
            let moduli: Vec<String> = t.moduli.iter().map(|m| format!("{m:.9}")).collect();
            writeln!(
                f,
                "modal tail (pairs marked *: peak and final over head and tail): {} states, {} rows; eigenvalue moduli {}; slowest mode's time constant {} s; {} multiply-adds per cycle besides the FIR taps",
                t.states,
                t.rows,
                if moduli.is_empty() { "none".to_string() } else { moduli.join(", ") },
                if t.slowest_time_constant.is_finite() { num(t.slowest_time_constant) } else { "inf (a pole at one)".into() },
                t.macs_per_cycle
            )?;
        }
        writeln!(
            f,
            "peak and final: over the stored kernel, in the pair's units; H is the step response (final at taps·dt), dH/dt its rate for an integrated output (final: the rate it settles to)"
        )
    }
}
