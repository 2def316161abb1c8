//! The editor's requests and their answers, apart from HTTP (so they are
//! tested without a browser).
//!
//! Every request names the configuration and pair it starts from and carries
//! the whole of the new shape, so the server keeps no per-page state:
//!
//! * a [`ShapeSpec::Knots`] — the acceleration's control points `(t, a)`
//!   after `(0, 0)` (`convo_authoring::jerk`, constant jerk between them);
//! * a [`ShapeSpec::Adverse`] — the features onset, duration, magnitude,
//!   final, rise (`convo_authoring::adverse`);
//! * a [`ShapeSpec::Samples`] — a freehand step response on the cycle grid,
//!   `H((k+1)·dt)`, `k = 0 … N−1`.
//!
//! [`Editor::evaluate`] returns the base and the new step response on the
//! cycle grid, the acceleration (mean over each cycle) and jerk (central
//! second difference), and the metrics of both (`convo_authoring::metrics`).
//! [`Editor::save`] makes the configuration's set with the new pair in place
//! of the old (`convo_authoring::sampled::replace_pair`) and adds it to the
//! library with `Library::add` — the validation of `convo library add`,
//! nothing else — overriding that one pair. The library folder is the one
//! given at start; the only name from a page is the configuration's, which
//! `Library::add` checks (letters, digits, `-`, `_`, `.`), so nothing is read
//! or written outside the folder.

use convo_authoring::adverse::Adverse;
use convo_authoring::jerk::JerkShape;
use convo_authoring::metrics::{columns, pair_metrics};
use convo_authoring::sampled::{horizon, replace_pair};
use convo_signatures::library::{Library, Pick};
use convo_signatures::SignatureSet;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Mutex;

/// The most knots or samples a request may carry.
pub const MAX_POINTS: usize = 100_000;

/// A new shape (module doc).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum ShapeSpec {
    /// Acceleration control points `[t, a]` after `(0, 0)`.
    Knots { knots: Vec<[f64; 2]> },
    /// The adverse family's features.
    Adverse { onset: f64, duration: f64, magnitude: f64, final_value: f64, rise: f64 },
    /// A drawn step response on the cycle grid.
    Samples { step: Vec<f64> },
}

/// What an evaluation or a save starts from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The configuration (`baseline` or one of the library's).
    pub config: String,
    /// `INPUT->OUTPUT`.
    pub pair: String,
    /// The new shape.
    pub shape: ShapeSpec,
}

/// A save: a request and the new configuration's name.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaveRequest {
    /// Where it starts from, and the shape.
    #[serde(flatten)]
    pub request: Request,
    /// The new configuration's name.
    pub name: String,
    /// Its description (default: what was drawn).
    #[serde(default)]
    pub description: String,
}

/// One response's curves on the grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curves {
    /// `H(k·dt)`, `k = 0 … N`.
    pub step: Vec<f64>,
    /// Mean acceleration over cycle `k` (at `(k+½)·dt`), `k = 0 … N−1`, then one more equal to the last.
    pub accel: Vec<f64>,
    /// Central second difference about `k·dt`, `k = 0 … N` (0 at the ends).
    pub jerk: Vec<f64>,
    /// The metrics, by name (absent ones left out).
    pub metrics: Vec<(String, f64)>,
}

/// The answer to an evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// The cycle, s.
    pub dt: f64,
    /// `k·dt`, `k = 0 … N`.
    pub t: Vec<f64>,
    /// The configuration's pair as it is.
    pub base: Curves,
    /// The new shape.
    pub edited: Curves,
    /// The new shape's acceleration knots (for the knots and features shapes).
    pub knots: Vec<[f64; 2]>,
    /// Output and input units.
    pub unit: String,
}

/// What the page lists.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Overview {
    /// The library's name.
    pub name: String,
    /// `baseline` and the configurations.
    pub configurations: Vec<String>,
    /// The baseline's pairs.
    pub pairs: Vec<String>,
    /// The cycle, s.
    pub dt: f64,
}

/// Why a request cannot be answered; the text is shown on the page.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct EditorError(pub String);

fn err(e: impl std::fmt::Display) -> EditorError {
    EditorError(e.to_string())
}

/// The configuration resolved, the set with the new shape in place of the
/// pair, the shape's knots, and the provenance line saying what was drawn.
type Edited = (SignatureSet, SignatureSet, Vec<[f64; 2]>, String);

/// The editor's state: the library folder, read again after each save.
pub struct Editor {
    dir: PathBuf,
    library: Mutex<Library>,
}

impl Editor {
    /// The editor of the library in `dir` (opened and validated now).
    pub fn open(dir: PathBuf) -> Result<Editor, EditorError> {
        let library = Library::open(&dir).map_err(err)?;
        if let Some(p) = library.problems().into_iter().next() {
            return Err(err(p));
        }
        Ok(Editor { dir, library: Mutex::new(library) })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Library> {
        self.library.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The library's configurations and pairs.
    pub fn overview(&self) -> Overview {
        let lib = self.lock();
        Overview {
            name: lib.name.clone(),
            configurations: std::iter::once("baseline".to_string())
                .chain(lib.names().into_iter().map(String::from))
                .collect(),
            pairs: lib.baseline.signatures.iter().map(|s| lib.baseline.pair_name(s)).collect(),
            dt: lib.baseline.dt,
        }
    }

    /// The configuration resolved, and the new set with the shape in place of the pair.
    fn edited(&self, r: &Request) -> Result<Edited, EditorError> {
        let base = self.lock().resolve(&r.config).map_err(err)?;
        let s = r
            .pair
            .split_once("->")
            .and_then(|(i, o)| base.find(i, o))
            .ok_or_else(|| EditorError(format!("configuration {} has no pair {}", r.config, r.pair)))?;
        let dt = base.dt;
        // Over the pair's whole span, a modal tail's slow modes included.
        let base_n = base.span(s) + (base.span(s) / 4).max(10);
        let (step, knots, what) = match &r.shape {
            ShapeSpec::Knots { knots } => {
                if knots.len() > MAX_POINTS {
                    return Err(EditorError(format!("{} knots: at most {MAX_POINTS}", knots.len())));
                }
                let k: Vec<(f64, f64)> = knots.iter().map(|p| (p[0], p[1])).collect();
                let shape = JerkShape::from_acceleration_knots(&k).map_err(err)?;
                let n = horizon(shape.end(), dt).map_err(err)?.max(base_n);
                let what = format!("drawn in convo edit: constant-jerk knots (t, a) {k:?}");
                (shape.sample(dt, n), knots.clone(), what)
            }
            ShapeSpec::Adverse { onset, duration, magnitude, final_value, rise } => {
                let a = Adverse {
                    onset: *onset,
                    duration: *duration,
                    magnitude: *magnitude,
                    final_value: *final_value,
                    rise: *rise,
                };
                let shape = a.shape().map_err(err)?;
                let n = horizon(shape.end(), dt).map_err(err)?.max(base_n);
                let knots = shape.acceleration_knots().into_iter().skip(1).map(|(t, a)| [t, a]).collect();
                (
                    shape.sample(dt, n),
                    knots,
                    format!("drawn in convo edit: adverse {}", a.describe("per unit input")),
                )
            }
            ShapeSpec::Samples { step } => {
                if step.len() > MAX_POINTS || step.is_empty() {
                    return Err(EditorError(format!("{} samples: give 1 … {MAX_POINTS}", step.len())));
                }
                if let Some(k) = step.iter().position(|v| !v.is_finite()) {
                    return Err(EditorError(format!("sample {k} is not finite")));
                }
                (step.clone(), Vec::new(), format!("drawn in convo edit: freehand, {} samples", step.len()))
            }
        };
        let edited = replace_pair(&base, &r.pair, step, what.clone()).map_err(err)?;
        Ok((base, edited, knots, what))
    }

    /// The curves and metrics of the base and the new shape (module doc).
    pub fn evaluate(&self, r: &Request) -> Result<Evaluation, EditorError> {
        let (base, edited, knots, _) = self.edited(r)?;
        let (i, o) = r.pair.split_once("->").expect("checked");
        let sb = base.find(i, o).expect("checked");
        let se = edited.find(i, o).expect("checked");
        let n = [(&base, sb), (&edited, se)]
            .iter()
            .map(|(set, s)| set.span(s) + (set.span(s) / 4).max(10))
            .max()
            .unwrap_or(1);
        let curves = |set: &SignatureSet, s: &convo_signatures::Signature| {
            let mut h = set.step_response(s, n.saturating_sub(s.taps.len()));
            h.truncate(n);
            let step: Vec<f64> = std::iter::once(0.0).chain(h).collect();
            let dt = set.dt;
            let mut accel: Vec<f64> = step.windows(2).map(|p| (p[1] - p[0]) / dt).collect();
            accel.push(*accel.last().unwrap_or(&0.0));
            let mut jerk = vec![0.0; step.len()];
            for k in 1..step.len() - 1 {
                jerk[k] = (step[k + 1] - 2.0 * step[k] + step[k - 1]) / (dt * dt);
            }
            let m = pair_metrics("", set, s);
            Curves { step, accel, jerk, metrics: named(&m) }
        };
        Ok(Evaluation {
            dt: base.dt,
            t: (0..=n).map(|k| k as f64 * base.dt).collect(),
            base: curves(&base, sb),
            edited: curves(&edited, se),
            knots,
            unit: format!("{} / {}", base.outputs[sb.output].unit, base.inputs[sb.input].unit),
        })
    }

    /// Adds the new configuration to the library (module doc); returns its name.
    pub fn save(&self, s: &SaveRequest) -> Result<String, EditorError> {
        let (_, edited, _, what) = self.edited(&s.request)?;
        let description = if s.description.trim().is_empty() {
            format!("{what} (from {})", s.request.config)
        } else {
            s.description.clone()
        };
        Library::add(
            &self.dir,
            &s.name,
            &description,
            &edited,
            "convo edit",
            Pick::Pairs(std::slice::from_ref(&s.request.pair)),
        )
        .map_err(err)?;
        *self.lock() = Library::open(&self.dir).map_err(err)?;
        Ok(s.name.clone())
    }
}

/// The metrics by name, as the page lists them (absent ones left out).
fn named(m: &convo_authoring::metrics::PairMetrics) -> Vec<(String, f64)> {
    columns(m).into_iter().filter_map(|(name, v)| v.map(|v| (name.to_string(), v))).collect()
}
