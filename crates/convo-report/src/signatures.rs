//! # Signature plots (`convo plot`)
//!
//! For each selected pair, one figure `PAIR.svg` / `PAIR.png` (the pair name
//! with `->` written `-to-`, e.g. `lat_stick-to-v`) with three stacked panels
//! sharing the time axis, every configuration overlaid in its own colour with
//! a legend of configuration names (one whose pair is bit for bit an earlier
//! one's, and so hidden under it, is marked `NAME (= EARLIER)`):
//!
//! 1. the step response `H(t)`, the motion signature — the paper's Fig. 4 for
//!    `lat_stick->v` (the velocity responses of a family);
//! 2. the impulse response `dH/dt = w/dt` — the paper's Fig. 6 (the
//!    acceleration responses of the same family) for a velocity output;
//! 3. its rate `d²H/dt²` by the central second difference (the jerk, for a
//!    velocity output).
//!
//! Placement on the time axis and the accuracy of each curve are given in
//! [`crate::responses`]. The time axis spans the longest kernel of the
//! configurations (`N·dt`), in seconds, and every configuration is drawn over
//! all of it (a shorter kernel carried on as the engine holds it:
//! [`crate::responses::pair_responses_over`]), so no curve stops short of the
//! others; the value axes are in the channel units,
//! e.g. `v per unit lat_stick [ft/s / in]`, then `[ft/s² / in]`, `[ft/s³ / in]`.
//!
//! **Features.** Unless [`SetPlotOptions::marks`] is off, each curve of a
//! pair held at order 0 carries its features (`convo_authoring::features`)
//! as small circles in its colour: on the step response the wrong-way peak
//! `M`, the zero crossing `t_z`, the arrival `t_d + t_r` and the ±2 %
//! settling time `t_s`; on the acceleration the onset `t_o` and the time to
//! positive acceleration `t_d`. The legend gives each configuration its
//! values (`t_o 0.16 t_d 0.44 M 1.00 t_r 1.60 V 3.00`), so a family is read
//! by its parameters. Lines differ in style (solid, dashed, dotted, long
//! dashes, in turn) as well as colour, so the figures read in greyscale.
//! [`SetPlotOptions::window`] shows a chosen time range (the value axes
//! fit the curves within it).
//!
//! Everything is checked before anything is drawn (each configuration has
//! each pair, the units agree, the values are finite), so an error writes no
//! file.

use crate::figure::{
    self, color, draw_legend_with, draw_panel_with, stroke, DrawResult, Figure, Line, Mark, Panel, Stroke,
};
use crate::responses::{pair_responses_over, PairResponses};
use crate::ReportError;
use convo_authoring::features::{step_features, StepFeatures};
use convo_signatures::SignatureSet;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Options of [`plot_set_with`].
#[derive(Clone, Debug, PartialEq)]
pub struct SetPlotOptions {
    /// Put before every file stem (`"onset-"` gives `onset-lat_stick-to-v.svg`),
    /// so several families can share one folder.
    pub stem_prefix: String,
    /// Put after the pair name in the figure's heading (`"onset family"`).
    pub heading: String,
    /// Figure size in pixels.
    pub size: (u32, u32),
    /// Show only `t0 ≤ t ≤ t1`, s (default: the longest kernel's span).
    pub window: Option<(f64, f64)>,
    /// Mark the features on the curves and give them in the legend (module doc).
    pub marks: bool,
}

impl Default for SetPlotOptions {
    fn default() -> Self {
        SetPlotOptions {
            stem_prefix: String::new(),
            heading: String::new(),
            size: (1000, 1050),
            window: None,
            marks: true,
        }
    }
}

/// Plots `pairs` (names `INPUT->OUTPUT`; empty means every pair of the first
/// configuration) of the configurations `configs` (name, set; the sets may have
/// different cycles `dt`, each is drawn on its own grid) into `dir`, with
/// the default [`SetPlotOptions`]. Returns the files written (an SVG and a PNG
/// per pair).
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let baseline = convo_signatures::io::load("lib/baseline.set")?;
/// let onset1 = convo_signatures::io::load("lib/onset1.set")?;
/// let files = convo_report::plot_set(
///     &[("baseline", &baseline), ("onset 1", &onset1)],
///     &["lat_stick->v"],
///     std::path::Path::new("plots"),
/// )?;
/// assert_eq!(files.len(), 2); // plots/lat_stick-to-v.svg, plots/lat_stick-to-v.png
/// # Ok(()) }
/// ```
pub fn plot_set(
    configs: &[(&str, &SignatureSet)],
    pairs: &[&str],
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    plot_set_with(configs, pairs, dir, &SetPlotOptions::default())
}

/// [`plot_set`] with options.
pub fn plot_set_with(
    configs: &[(&str, &SignatureSet)],
    pairs: &[&str],
    dir: &Path,
    opts: &SetPlotOptions,
) -> Result<Vec<PathBuf>, ReportError> {
    let Some(&(_, first)) = configs.first() else {
        return Err(ReportError::BadData {
            what: "signatures".into(),
            problem: "no configuration given; give at least one set".into(),
        });
    };
    let mut names: Vec<String> = Vec::new();
    let asked: Vec<String> = if pairs.is_empty() {
        first.signatures.iter().map(|s| first.pair_name(s)).collect()
    } else {
        pairs.iter().map(|p| p.to_string()).collect()
    };
    for p in asked {
        if !names.contains(&p) {
            names.push(p); // a pair asked for twice is plotted once
        }
    }
    let figures = names.iter().map(|p| pair_figure(configs, p, opts)).collect::<Result<Vec<_>, _>>()?;
    let mut written = Vec::new();
    let stems = figure::unique_stems(
        names.iter().map(|name| format!("{}{}", opts.stem_prefix, figure::file_stem(name))),
    );
    for (stem, fig) in stems.iter().zip(&figures) {
        written.extend(figure::write_figure(fig, dir, stem)?);
    }
    Ok(written)
}

/// The units of a pair: (output unit, input unit).
fn pair_units(set: &SignatureSet, input: usize, output: usize) -> (String, String) {
    (set.outputs[output].unit.clone(), set.inputs[input].unit.clone())
}

/// `unit` differentiated `n` times with respect to time: `ft/s` → `ft/s²`,
/// `rad` → `rad/s`, `1` → `1/s`.
pub(crate) fn per_second(unit: &str, n: u32) -> String {
    if n == 0 {
        return unit.to_string();
    }
    let (base, p) = if let Some(b) = unit.strip_suffix("/s²") {
        (b, 2)
    } else if let Some(b) = unit.strip_suffix("/s^2") {
        (b, 2)
    } else if let Some(b) = unit.strip_suffix("/s") {
        (b, 1)
    } else {
        (unit, 0)
    };
    let sup = ["", "", "²", "³", "⁴", "⁵"];
    match p + n as usize {
        1 => format!("{base}/s"),
        k if k < sup.len() => format!("{base}/s{}", sup[k]),
        k => format!("{base}/s^{k}"),
    }
}

/// `[OUT / IN]`, or `[OUT]` for a dimensionless input.
fn unit_label(out: &str, inp: &str) -> String {
    if inp == "1" || inp.is_empty() {
        format!("[{out}]")
    } else {
        format!("[{out} / {inp}]")
    }
}

struct PairFigure {
    heading: String,
    size: (u32, u32),
    panels: [Panel; 3],
    legend: Vec<(String, RGBColor)>,
    strokes: Vec<Stroke>,
    marks: [Vec<Mark>; 3],
}

fn pair_figure(
    configs: &[(&str, &SignatureSet)],
    pair: &str,
    opts: &SetPlotOptions,
) -> Result<PairFigure, ReportError> {
    let mut found = Vec::new();
    let mut units: Option<(String, String, &str)> = None;
    let mut channel_names = (String::new(), String::new());
    for &(config, set) in configs {
        let unknown = || ReportError::UnknownPair {
            config: config.to_string(),
            pair: pair.to_string(),
            valid: set.signatures.iter().map(|s| set.pair_name(s)).collect::<Vec<_>>().join(", "),
        };
        let (inp, out) = pair.split_once("->").ok_or_else(unknown)?;
        let s = set.find(inp, out).ok_or_else(unknown)?;
        if !(set.dt.is_finite() && set.dt > 0.0) {
            return Err(ReportError::BadData {
                what: format!("configuration `{config}`"),
                problem: format!("its cycle dt = {} s is not a positive number", set.dt),
            });
        }
        if let Some(k) = s.taps.iter().position(|v| !v.is_finite()) {
            return Err(ReportError::BadData {
                what: format!("configuration `{config}` pair `{pair}`"),
                problem: format!("tap {k} is {}; rebuild or repair the set", s.taps[k]),
            });
        }
        let (ou, iu) = pair_units(set, s.input, s.output);
        match &units {
            None => {
                units = Some((ou, iu, config));
                channel_names = (set.inputs[s.input].name.clone(), set.outputs[s.output].name.clone());
            }
            Some((fo, fi, fc)) if (fo, fi) != (&ou, &iu) => {
                return Err(ReportError::UnitMismatch {
                    pair: pair.to_string(),
                    first: fc.to_string(),
                    first_units: format!("{fo} / {fi}"),
                    other: config.to_string(),
                    other_units: format!("{ou} / {iu}"),
                })
            }
            Some(_) => {}
        }
        found.push((set, s));
    }
    // Every configuration over the longest kernel's span (in cycles of its own dt).
    // A pair's span: its taps, or with a modal tail the tail's slow modes too (convo_signatures::tail).
    let span = found.iter().map(|(set, s)| set.span(s) as f64 * set.dt).fold(0.0, f64::max);
    let curves: Vec<PairResponses> = found
        .iter()
        .map(|&(set, s)| {
            let cycles = ((span / set.dt) * (1.0 - 1e-12)).ceil() as usize;
            pair_responses_over(set, s, cycles.saturating_sub(s.taps.len()))
        })
        .collect();
    let (out_unit, in_unit, _) = units.expect("at least one configuration");
    let (inp, out) = channel_names;
    let t_end = curves.iter().map(|c| c.step.last().map_or(0.0, |p| p.0)).fold(0.0, f64::max);
    let x_range = match opts.window {
        Some((t0, t1)) if t0.is_finite() && t1.is_finite() && t1 > t0 && t0 >= 0.0 => (t0, t1),
        Some((t0, t1)) => {
            return Err(ReportError::BadData {
                what: "the window".into(),
                problem: format!("{t0}:{t1} is not a time range T0:T1 with 0 <= T0 < T1 (s)"),
            })
        }
        None => (0.0, t_end),
    };
    // Features of each configuration's pair (order 0 only: an integrated
    // output has no final value).
    let features: Vec<StepFeatures> = found
        .iter()
        .map(|&(set, s)| {
            if set.output_order[s.output] == 0 && opts.marks {
                // Past the kernel as the engine holds it, as `convo metrics` measures.
                let span = set.span(s);
                step_features(&set.step_response(s, span - s.taps.len() + (span / 4).max(10)), set.dt)
            } else {
                StepFeatures::default()
            }
        })
        .collect();
    let marks = if opts.marks { feature_marks(&features, &curves) } else { [vec![], vec![], vec![]] };
    let time = "time [s]".to_string();
    let panel = |title: String, y_desc: String, pick: &dyn Fn(&PairResponses) -> &Vec<(f64, f64)>| Panel {
        title,
        x_desc: time.clone(),
        y_desc,
        x_range,
        lines: curves
            .iter()
            .enumerate()
            .map(|(i, c)| Line { color: color(i), points: pick(c).clone() })
            .collect(),
    };
    let panels = [
        panel(
            format!("Step response H(t) of {out} to a unit {inp} step"),
            format!("{out} per unit {inp} {}", unit_label(&out_unit, &in_unit)),
            &|c| &c.step,
        ),
        panel(
            "Impulse response dH/dt = kernel/dt (at mid-cycle)".into(),
            format!("d{out}/dt per unit {inp} {}", unit_label(&per_second(&out_unit, 1), &in_unit)),
            &|c| &c.rate,
        ),
        panel(
            "Rate of the impulse response d²H/dt² (central difference)".into(),
            format!("d²{out}/dt² per unit {inp} {}", unit_label(&per_second(&out_unit, 2), &in_unit)),
            &|c| &c.second,
        ),
    ];
    let heading =
        if opts.heading.is_empty() { pair.to_string() } else { format!("{pair} — {}", opts.heading) };
    let mut legend = legend_entries(configs, &found);
    if opts.marks {
        for ((label, _), f) in legend.iter_mut().zip(&features) {
            if let Some(line) = feature_line(f) {
                label.push('\n');
                label.push_str(&line);
            }
        }
    }
    let strokes = (0..configs.len()).map(stroke).collect();
    Ok(PairFigure { heading, size: opts.size, panels, legend, strokes, marks })
}

/// `t_o 0.16 t_d 0.44 M 1.00 t_r 1.60 V 3.00`: the features in a legend line.
fn feature_line(f: &StepFeatures) -> Option<String> {
    let mut parts = Vec::new();
    let mut put = |name: &str, v: Option<f64>| {
        if let Some(v) = v {
            parts.push(format!("{name} {v:.2}"));
        }
    };
    put("t_o", f.onset);
    put("t_d", f.positive_acceleration.filter(|_| f.wrong_way.is_some()));
    put("M", f.wrong_way);
    put("t_r", f.rise);
    put("V", f.final_value);
    (!parts.is_empty()).then(|| parts.join(" "))
}

/// The marks of each panel: on the step response the wrong-way peak `M`,
/// the zero crossing `t_z`, the arrival `t_d + t_r` and the settling time
/// `t_s`; on the acceleration the onset `t_o` and `t_d`.
fn feature_marks(features: &[StepFeatures], curves: &[PairResponses]) -> [Vec<Mark>; 3] {
    let mut step = Vec::new();
    let mut accel = Vec::new();
    for (i, (f, c)) in features.iter().zip(curves).enumerate() {
        let color = color(i);
        let h_at = |t: f64| interpolate(&c.step, t);
        let a_at = |t: f64| interpolate(&c.rate, t);
        let put = |to: &mut Vec<Mark>, t: Option<f64>, v: &dyn Fn(f64) -> f64, label: &str| {
            if let Some(t) = t {
                to.push(Mark { color, at: (t, v(t)), label: label.to_string() });
            }
        };
        put(&mut step, f.wrong_way_time, &h_at, "M");
        put(&mut step, f.zero_crossing, &|_| 0.0, "t_z");
        put(&mut step, f.positive_acceleration.zip(f.rise).map(|(a, b)| a + b), &h_at, "t_r");
        put(&mut step, f.settling, &h_at, "t_s");
        put(&mut accel, f.onset, &a_at, "t_o");
        put(&mut accel, f.positive_acceleration.filter(|_| f.wrong_way.is_some()), &|_| 0.0, "t_d");
    }
    [step, accel, Vec::new()]
}

/// `points` at `t`, linear between points (held beyond the ends).
fn interpolate(points: &[(f64, f64)], t: f64) -> f64 {
    let k = points.partition_point(|p| p.0 <= t);
    match (k.checked_sub(1).and_then(|j| points.get(j)), points.get(k)) {
        (Some(a), Some(b)) if b.0 > a.0 => a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0),
        (Some(a), _) => a.1,
        (None, Some(b)) => b.1,
        (None, None) => 0.0,
    }
}

/// Legend entries: each configuration's name in its colour; one whose pair is
/// the same as an earlier configuration's (same cycle, order and taps, bit for
/// bit), and so drawn exactly under it, says so: `duration-3 (= baseline)`.
fn legend_entries(
    configs: &[(&str, &SignatureSet)],
    found: &[(&SignatureSet, &convo_signatures::Signature)],
) -> Vec<(String, RGBColor)> {
    let same = |a: (&SignatureSet, &convo_signatures::Signature),
                b: (&SignatureSet, &convo_signatures::Signature)| {
        a.0.dt == b.0.dt
            && a.0.output_order[a.1.output] == b.0.output_order[b.1.output]
            && a.1.taps.len() == b.1.taps.len()
            && a.1.taps.iter().zip(&b.1.taps).all(|(x, y)| x.to_bits() == y.to_bits())
    };
    configs
        .iter()
        .enumerate()
        .map(|(i, (name, _))| {
            let label = match (0..i).find(|&j| same(found[j], found[i])) {
                Some(j) => format!("{name} (= {})", configs[j].0),
                None => name.to_string(),
            };
            (label, color(i))
        })
        .collect()
}

impl Figure for PairFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(&self.heading, (crate::font::FAMILY, 22))?;
        let wide = self.legend.iter().any(|(l, _)| l.contains('\n'));
        let legend_w = if wide { 300 } else { 190 }.min(self.size.0 / 3);
        let (plots, legend) = root.split_horizontally(self.size.0 - legend_w);
        for ((area, p), marks) in plots.split_evenly((3, 1)).iter().zip(&self.panels).zip(&self.marks) {
            draw_panel_with(area, p, &self.strokes, marks)?;
        }
        draw_legend_with(&legend, "Configuration", &self.legend, &self.strokes)
    }
}

#[cfg(test)]
mod tests {
    use super::{per_second, unit_label};

    #[test]
    fn units_gain_a_per_second_per_derivative() {
        assert_eq!(per_second("ft/s", 1), "ft/s²");
        assert_eq!(per_second("ft/s", 2), "ft/s³");
        assert_eq!(per_second("ft", 1), "ft/s");
        assert_eq!(per_second("ft", 2), "ft/s²");
        assert_eq!(per_second("rad/s²", 1), "rad/s³");
        assert_eq!(per_second("deg/s^2", 1), "deg/s³");
        assert_eq!(per_second("1", 1), "1/s");
        assert_eq!(per_second("in", 0), "in");
        assert_eq!(unit_label("ft/s", "in"), "[ft/s / in]");
        assert_eq!(unit_label("ft/s", "1"), "[ft/s]");
    }
}
