//! # Libraries of configurations (`convo library`)
//!
//! "From the resulting set of basic motion signatures, only one or two are
//! chosen to be systematically modified … the rest remain unchanged" (the
//! paper, *Approach*). A **library** holds a vehicle's **baseline** set and
//! named **configurations**, each of which overrides some pairs of the
//! baseline; a flight loop holds every configuration resolved and ready, and
//! switches between them.
//!
//! ## On disk
//!
//! ```text
//! hover.lib/
//!   library.toml            the index (below)
//!   baseline.set/           the baseline: an ordinary set (crate::io)
//!   configs/
//!     NAME.set/             one per configuration: an ordinary set holding
//!                           ONLY the pairs it overrides (and the channels
//!                           those pairs use)
//! ```
//!
//! `library.toml`:
//!
//! ```toml
//! format_version = 1
//! name = "hover"
//! description = "tilt-fan VTOL at hover, attitude command"
//!
//! [[configurations]]
//! name = "slow-roll"                         # folder configs/slow-roll.set
//! description = "roll attitude bandwidth halved"
//! ```
//!
//! Configuration names are made of letters, digits, `-`, `_` and `.`, do not
//! start with `.`, and `baseline` is reserved: it resolves to the baseline
//! itself. Unknown keys are errors. A folder under `configs/` that is not
//! listed is ignored, with a note.
//!
//! ## Validation
//!
//! A configuration is valid when every pair it holds
//! * exists in the baseline (a configuration changes pairs; it cannot add
//!   any — an override of one tap `0.0` removes a pair's effect),
//! * uses channels of the same names, units and trims as the baseline's, and
//! * is sampled at the baseline's `dt` (to 10⁻¹² relative).
//!
//! Channels of a configuration's set that no pair of it uses are not checked
//! (they play no part in the resolved set).
//!
//! **Modal tails** ([`crate::tail`]). A configuration's set may hold a tail
//! of its own (its rows are for its own pairs; the set's loader checks its
//! sizes and channels). One more rule: a pair with a tail row — the
//! baseline's, kept, or the configuration's — must already be held at its
//! output's order in the resolved set (below): differencing a recursion
//! `c·a^(k−1)·b_j` once more is not of that form without inverting `a`, so
//! such a configuration is refused, saying to build it at the baseline's
//! order.
//!
//! Each problem is a [`LibraryError`] naming the configuration and the pair.
//!
//! ## Making one
//!
//! [`Library::create`] writes `library.toml` and the baseline;
//! [`Library::add`] takes pairs from another set (e.g. built from modified
//! parameters) — named ones, or those that differ from the baseline beyond
//! rounding ([`Pick`]) — writes them as `configs/NAME.set` holding only those
//! pairs and the channels they use, validated first, and lists the
//! configuration in `library.toml`.
//!
//! ## Resolving
//!
//! A configuration resolves to a full [`SignatureSet`] with the baseline's
//! channels, channel order, `dt` and pair order: each pair is the
//! configuration's where it overrides, else the baseline's, **bit for bit**
//! (a configuration that changes only gust pairs leaves every control
//! response identical, and vice versa — the paper's advantage 5).
//!
//! **Integration order.** An output's order in the resolved set is the
//! largest of the baseline's and the overriding pairs' orders for it. Every
//! pair into that output held at a lower order `r` is differenced up to it:
//! `v ↦ Δ^{r'−r} v`, with `Δ` the backward difference with a zero before the
//! first tap, which lengthens a finite kernel by `r' − r` taps and is exact —
//! summing `r'` times the `(r'−r)`-fold difference of `v` gives back the sum
//! of `v` `r` times (up to floating-point rounding in the differences). Pairs
//! already at the resolved order are untouched.
//!
//! **Modal tails.** A configuration overriding a pair replaces it *whole*:
//! its FIR head and its tail. The resolved set's tail is the block-diagonal
//! merge ([`crate::tail::block_diagonal`]) of the baseline's slow block,
//! keeping the rows of the pairs the configuration does not override, and
//! the configuration's own tail, with the rows of its pairs (its `b` columns
//! placed at the baseline's inputs of the same names, zero for inputs it
//! does not have). Each block keeps its own states, so every pair's kernel
//! is exactly the one of the set it came from; a block left without rows
//! adds no states, and with no rows at all the resolved set has no tail.
//! `library add` takes the tail rows of the pairs it takes (the new
//! configuration's set keeps the source's `a` and its inputs' columns of
//! `b`).
//!
//! **Provenance.** The resolved set's provenance says which pairs came from
//! the configuration (and its source) and which from the baseline, records
//! every order raise, and carries both sets' own steps and warnings,
//! prefixed `baseline:` and `NAME:`.

use crate::condition::difference;
use crate::io::{self, IoError};
use crate::{Channel, Provenance, Signature, SignatureSet};
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};

/// The index file of a library.
pub const LIBRARY_FILE: &str = "library.toml";
/// The baseline set's folder inside a library.
pub const BASELINE: &str = "baseline.set";
/// The folder of the configurations' sets.
pub const CONFIGS: &str = "configs";
/// The reserved configuration name that resolves to the baseline.
pub const BASELINE_NAME: &str = "baseline";
/// The version of `library.toml` this crate writes.
pub const LIBRARY_FORMAT_VERSION: i64 = 1;

/// Why a library cannot be read, written, validated or resolved.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    #[error("{path}: {cause}")]
    Os { path: PathBuf, cause: std::io::Error },
    #[error("{path}: {message}")]
    Index { path: PathBuf, message: String },
    #[error("library {library}: the baseline cannot be loaded: {cause}")]
    Baseline {
        library: String,
        #[source]
        cause: Box<IoError>,
    },
    #[error("library {library}, configuration {config}: its set cannot be loaded: {cause}")]
    ConfigSet {
        library: String,
        config: String,
        #[source]
        cause: Box<IoError>,
    },
    #[error("library {library}: no configuration {config:?}; it has: {valid}")]
    UnknownConfiguration { library: String, config: String, valid: String },
    #[error("library {library}, configuration {config}, pair {pair}: {detail}")]
    UnknownPair { library: String, config: String, pair: String, detail: String },
    #[error("library {library}, configuration {config}, pair {pair}: {detail}")]
    Dt { library: String, config: String, pair: String, detail: String },
    #[error("library {library}, configuration {config}, pair {pair}: {detail}")]
    Unit { library: String, config: String, pair: String, detail: String },
    #[error("library {library}, configuration {config}, pair {pair}: {detail}")]
    Trim { library: String, config: String, pair: String, detail: String },
    #[error("library {library}, configuration {config}, pair {pair}: {detail}")]
    Tail { library: String, config: String, pair: String, detail: String },
    #[error("library {library}: {message}")]
    Invalid { library: String, message: String },
    #[error("cannot write the set: {0}")]
    Save(#[source] Box<IoError>),
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Index {
    format_version: i64,
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    configurations: Vec<IndexEntry>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct IndexEntry {
    name: String,
    #[serde(default)]
    description: String,
}

/// One configuration: the pairs it overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    /// Name (its folder is `configs/NAME.set`).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The overriding pairs, as an ordinary set.
    pub overrides: SignatureSet,
}

/// A library as read from disk (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Library {
    /// The library folder.
    pub path: PathBuf,
    /// Name from `library.toml`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The baseline set.
    pub baseline: SignatureSet,
    /// The configurations, in `library.toml` order.
    pub configurations: Vec<Configuration>,
    /// What the reader noticed (unlisted folders, loader notes).
    pub notes: Vec<String>,
    /// The sets (baseline, configurations) whose `kernels.csv` does not
    /// match its checksum: the loader's note for each (`io::Loaded::mismatch`,
    /// also in `notes`). `convo library validate` counts them.
    pub mismatched: Vec<String>,
}

/// Which pairs of a set a new configuration takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pick<'a> {
    /// These pairs, by name (`INPUT->OUTPUT`).
    Pairs(&'a [String]),
    /// Every pair that differs from the baseline's: where `u_r` (the running
    /// sum of the stored taps at the higher of the two orders, held after the
    /// kernel — the step response for order 0) departs from the baseline's by
    /// more than this fraction of the larger peak. A set built from modified
    /// parameters differs from the baseline by rounding in pairs the change
    /// does not reach (the exact sampler works on the whole model); a
    /// threshold well above rounding ([`SAME_WITHIN`]) keeps those pairs the
    /// baseline's. With sets conditioned at a coarse tolerance, use that
    /// tolerance: a kernel length can move by a tap.
    Differing(f64),
}

/// The default threshold of [`Pick::Differing`]: 10⁻⁹ of the peak.
pub const SAME_WITHIN: f64 = 1e-9;

fn os(path: &Path) -> impl FnOnce(std::io::Error) -> LibraryError + '_ {
    move |cause| LibraryError::Os { path: path.to_path_buf(), cause }
}

/// Whether `name` may name a configuration (module doc).
fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty()
        || name.starts_with('.')
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
    {
        return Err(format!(
            "{name:?} is not a usable configuration name (letters, digits, `-`, `_`, `.`; not starting with `.`)"
        ));
    }
    if name == BASELINE_NAME {
        return Err(format!("{BASELINE_NAME:?} is reserved for the baseline; choose another name"));
    }
    Ok(())
}

fn read_index(dir: &Path) -> Result<Index, LibraryError> {
    let path = dir.join(LIBRARY_FILE);
    let text = convo_budget::read_text(&path).map_err(os(&path))?;
    let err = |message: String| LibraryError::Index { path: path.clone(), message };
    let index: Index =
        toml::from_str(&text).map_err(|e| err(convo_budget::TomlError::new(e, &text).to_string()))?;
    if index.format_version > LIBRARY_FORMAT_VERSION {
        return Err(err(format!(
            "written in library format version {}, but this convo reads versions up to {LIBRARY_FORMAT_VERSION}; use a newer convo",
            index.format_version
        )));
    }
    if index.format_version < 1 {
        return Err(err(format!(
            "`format_version` = {} is not a format version (1, 2, …)",
            index.format_version
        )));
    }
    for (i, c) in index.configurations.iter().enumerate() {
        check_name(&c.name).map_err(|m| err(format!("`configurations[{i}].name`: {m}")))?;
        if index.configurations[..i].iter().any(|d| d.name == c.name) {
            return Err(err(format!("`configurations[{i}].name` = {:?} is listed twice", c.name)));
        }
    }
    Ok(index)
}

/// The files convo wrote in the existing library folder `dir` (relative to
/// it) and the configurations its index lists, if `dir` is a library convo
/// wrote: its `library.toml` reads as a library index and its baseline and
/// listed configurations are convo sets. The test `convo_files` replaces a
/// library folder by (else why not).
pub fn library_files(dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>), String> {
    if !dir.join(LIBRARY_FILE).is_file() {
        return Err(format!("it has no {LIBRARY_FILE}: it is not a library"));
    }
    let index =
        read_index(dir).map_err(|e| format!("its {LIBRARY_FILE} is not a convo library index ({e})"))?;
    let mut files = vec![PathBuf::from(LIBRARY_FILE)];
    let names: Vec<String> = index.configurations.iter().map(|c| c.name.clone()).collect();
    let sets = std::iter::once(PathBuf::from(BASELINE))
        .chain(names.iter().map(|n| Path::new(CONFIGS).join(format!("{n}.set"))));
    for rel in sets {
        if dir.join(&rel).exists() {
            let inside = io::set_files(&dir.join(&rel)).map_err(|why| format!("{}: {why}", rel.display()))?;
            files.extend(inside.into_iter().map(|f| rel.join(f)));
        }
    }
    Ok((files, names))
}

fn write_index(dir: &Path, index: &Index) -> Result<(), LibraryError> {
    let path = dir.join(LIBRARY_FILE);
    let text = toml::to_string_pretty(index)
        .map_err(|e| LibraryError::Index { path: path.clone(), message: format!("cannot write: {e}") })?;
    io::write_file_atomically(&path, |w| w.write_all(text.as_bytes())).map_err(os(&path))
}

impl Library {
    /// Reads `library.toml`, the baseline and every configuration's set.
    /// Does not validate: see [`Library::problems`], or use [`load`].
    pub fn open(dir: impl AsRef<Path>) -> Result<Library, LibraryError> {
        let dir = dir.as_ref();
        let index = read_index(dir)?;
        let mut notes = Vec::new();
        let mut mismatched = Vec::new();
        let mut load_set = |path: &Path| -> Result<SignatureSet, IoError> {
            let loaded = io::load_with_notes(path)?;
            notes.extend(loaded.notes.iter().cloned());
            mismatched.extend(loaded.mismatch.iter().cloned());
            let mut set = loaded.set;
            set.provenance.warnings.extend(loaded.notes);
            Ok(set)
        };
        let baseline = load_set(&dir.join(BASELINE))
            .map_err(|e| LibraryError::Baseline { library: index.name.clone(), cause: Box::new(e) })?;
        let mut configurations = Vec::with_capacity(index.configurations.len());
        for c in &index.configurations {
            let overrides =
                load_set(&config_path(dir, &c.name)).map_err(|cause| LibraryError::ConfigSet {
                    library: index.name.clone(),
                    config: c.name.clone(),
                    cause: Box::new(cause),
                })?;
            configurations.push(Configuration {
                name: c.name.clone(),
                description: c.description.clone(),
                overrides,
            });
        }
        if let Ok(entries) = fs::read_dir(dir.join(CONFIGS)) {
            for e in entries.flatten() {
                let file = e.file_name().to_string_lossy().into_owned();
                let listed = file
                    .strip_suffix(".set")
                    .is_some_and(|n| index.configurations.iter().any(|c| c.name == n));
                if !listed && !file.starts_with('.') {
                    notes.push(format!(
                        "{}: not listed in {LIBRARY_FILE}; ignored (add it with convo library add, or remove it)",
                        e.path().display()
                    ));
                }
            }
        }
        Ok(Library {
            path: dir.to_path_buf(),
            name: index.name,
            description: index.description,
            baseline,
            configurations,
            notes,
            mismatched,
        })
    }

    /// The configuration names, in order (not including `baseline`).
    pub fn names(&self) -> Vec<&str> {
        self.configurations.iter().map(|c| c.name.as_str()).collect()
    }

    /// Every validation problem of every configuration (module doc,
    /// *Validation*); empty when the library is valid.
    pub fn problems(&self) -> Vec<LibraryError> {
        self.configurations.iter().flat_map(|c| check_configuration(&self.name, &self.baseline, c)).collect()
    }

    /// The configuration called `name`.
    pub fn configuration(&self, name: &str) -> Result<&Configuration, LibraryError> {
        self.configurations.iter().find(|c| c.name == name).ok_or_else(|| {
            LibraryError::UnknownConfiguration {
                library: self.name.clone(),
                config: name.to_string(),
                valid: std::iter::once(BASELINE_NAME).chain(self.names()).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// Resolves a configuration (or `baseline`) to a full set (module doc,
    /// *Resolving*); fails on the configuration's first validation problem.
    pub fn resolve(&self, name: &str) -> Result<SignatureSet, LibraryError> {
        if name == BASELINE_NAME {
            let mut set = self.baseline.clone();
            set.name = format!("{}/{BASELINE_NAME}", self.name);
            return Ok(set);
        }
        let config = self.configuration(name)?;
        if let Some(e) = check_configuration(&self.name, &self.baseline, config).into_iter().next() {
            return Err(e);
        }
        Ok(resolve(&self.name, &self.path, &self.baseline, config))
    }

    /// Every configuration resolved, `baseline` first, as the flight loop
    /// takes them: `(key, set)`.
    pub fn resolve_all(&self) -> Result<Vec<(String, SignatureSet)>, LibraryError> {
        std::iter::once(BASELINE_NAME)
            .chain(self.names())
            .map(|n| Ok((n.to_string(), self.resolve(n)?)))
            .collect()
    }

    /// Starts a library in `dir` (new, or an empty folder) with `baseline`.
    pub fn create(
        dir: impl AsRef<Path>,
        name: &str,
        description: &str,
        baseline: &SignatureSet,
    ) -> Result<(), LibraryError> {
        let dir = dir.as_ref();
        if dir.exists() && fs::read_dir(dir).map_err(os(dir))?.next().is_some() {
            return Err(LibraryError::Invalid {
                library: name.to_string(),
                message: format!("{} exists and is not empty; choose a new folder", dir.display()),
            });
        }
        fs::create_dir_all(dir).map_err(os(dir))?;
        // The baseline first: a refused set leaves the folder empty, ready for another try.
        io::save(baseline, dir.join(BASELINE)).map_err(|e| LibraryError::Save(Box::new(e)))?;
        fs::create_dir_all(dir.join(CONFIGS)).map_err(os(dir))?;
        write_index(
            dir,
            &Index {
                format_version: LIBRARY_FORMAT_VERSION,
                name: name.to_string(),
                description: description.to_string(),
                configurations: Vec::new(),
            },
        )
    }

    /// Adds the configuration `name` to the library in `dir`, its pairs
    /// taken from `from` as `pick` says (see [`Pick`]). The new configuration
    /// is validated before anything is written. Returns the names of the
    /// pairs taken.
    pub fn add(
        dir: impl AsRef<Path>,
        name: &str,
        description: &str,
        from: &SignatureSet,
        from_origin: &str,
        pick: Pick,
    ) -> Result<Vec<String>, LibraryError> {
        let dir = dir.as_ref();
        let lib = Library::open(dir)?;
        let invalid = |message: String| LibraryError::Invalid { library: lib.name.clone(), message };
        check_name(name).map_err(invalid)?;
        if lib.configurations.iter().any(|c| c.name == name) {
            return Err(invalid(format!("configuration {name:?} exists already; choose another name")));
        }
        let chosen: Vec<&Signature> = match pick {
            Pick::Pairs(list) => list
                .iter()
                .map(|p| {
                    from.signatures.iter().find(|s| from.pair_name(s) == p.trim()).ok_or_else(|| {
                        invalid(format!(
                            "configuration {name}: set {} ({from_origin}) has no pair {p}; its pairs: {}",
                            from.name,
                            pair_list(from)
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
            Pick::Differing(relative) => {
                // NaN compares false with everything: it would pick no pair, or every one, silently.
                if !(relative.is_finite() && relative >= 0.0) {
                    return Err(invalid(format!(
                        "configuration {name}: --differs-above {relative} is not a fraction of the peak (a finite number ≥ 0, e.g. 1e-9)"
                    )));
                }
                from.signatures.iter().filter(|s| differs(&lib.baseline, from, s, relative)).collect()
            }
        };
        if chosen.is_empty() {
            return Err(invalid(format!(
                "configuration {name}: no pair of {from_origin} differs from the baseline{}; nothing to override",
                match pick {
                    Pick::Differing(r) => format!(" by more than {r:e} of its peak"),
                    Pick::Pairs(_) => String::new(),
                }
            )));
        }
        let overrides = subset(from, &chosen, name, from_origin);
        let config =
            Configuration { name: name.to_string(), description: description.to_string(), overrides };
        if let Some(e) = check_configuration(&lib.name, &lib.baseline, &config).into_iter().next() {
            return Err(e);
        }
        fs::create_dir_all(dir.join(CONFIGS)).map_err(os(dir))?;
        io::save(&config.overrides, config_path(dir, name)).map_err(|e| LibraryError::Save(Box::new(e)))?;
        let mut index = read_index(dir)?;
        index
            .configurations
            .push(IndexEntry { name: name.to_string(), description: description.to_string() });
        write_index(dir, &index)?;
        Ok(chosen.iter().map(|s| from.pair_name(s)).collect())
    }
}

/// Opens, validates and resolves a whole library: every configuration ready
/// for a flight loop, `baseline` first (see [`Library::resolve_all`]).
pub fn load(dir: impl AsRef<Path>) -> Result<Vec<(String, SignatureSet)>, LibraryError> {
    Library::open(dir)?.resolve_all()
}

fn config_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(CONFIGS).join(format!("{name}.set"))
}

fn pair_list(set: &SignatureSet) -> String {
    set.signatures.iter().map(|s| set.pair_name(s)).collect::<Vec<_>>().join(", ")
}

/// `v` differenced `by` times (module doc, *Integration order*).
fn raise(taps: &[f64], by: u8) -> Vec<f64> {
    let mut v = taps.to_vec();
    for _ in 0..by {
        v.push(0.0);
        v = difference(&v);
    }
    v
}

/// Whether pair `s` of `from` differs from the baseline's by more than
/// `relative` of the larger peak (absent from the baseline counts as
/// different); see [`Pick::Differing`].
fn differs(baseline: &SignatureSet, from: &SignatureSet, s: &Signature, relative: f64) -> bool {
    let (i, o) = (&from.inputs[s.input].name, &from.outputs[s.output].name);
    let Some(b) = baseline.find(i, o) else { return true };
    let (rf, rb) = (from.output_order[s.output], baseline.output_order[b.output]);
    let r = rf.max(rb);
    // The whole stored kernels, tails included, over the longer span (crate::tail).
    let n = from.span(s).max(baseline.span(b));
    let (x, y) = (
        raise(&crate::tail::stored_kernel(from, s, n), r - rf),
        raise(&crate::tail::stored_kernel(baseline, b, n), r - rb),
    );
    // u_r: running sums of the stored taps, held after the kernel.
    let n = x.len().max(y.len());
    let (mut ux, mut uy, mut peak, mut gap) = (0.0, 0.0, 0.0f64, 0.0f64);
    for k in 0..n {
        ux += x.get(k).copied().unwrap_or(0.0);
        uy += y.get(k).copied().unwrap_or(0.0);
        peak = peak.max(ux.abs()).max(uy.abs());
        gap = gap.max((ux - uy).abs());
    }
    gap > relative * peak
}

/// The set holding only `chosen` pairs of `from`, and the channels they use.
fn subset(from: &SignatureSet, chosen: &[&Signature], config: &str, from_origin: &str) -> SignatureSet {
    let used_in: Vec<usize> =
        (0..from.inputs.len()).filter(|&j| chosen.iter().any(|s| s.input == j)).collect();
    let used_out: Vec<usize> =
        (0..from.outputs.len()).filter(|&i| chosen.iter().any(|s| s.output == i)).collect();
    let mut provenance = from.provenance.clone();
    provenance.steps.push(format!(
        "library add: configuration {config} takes {} from set {} ({from_origin})",
        chosen.iter().map(|s| from.pair_name(s)).collect::<Vec<_>>().join(", "),
        from.name
    ));
    let tail = from.tail.as_ref().and_then(|t| {
        let rows = chosen
            .iter()
            .filter_map(|s| crate::tail::row(from, s.input, s.output))
            .map(|r| convo_engine::TailRow {
                input: used_in.iter().position(|&j| j == r.input).expect("used"),
                output: used_out.iter().position(|&i| i == r.output).expect("used"),
                c: r.c.clone(),
            })
            .collect();
        let source_input = used_in.iter().map(|&j| Some(j)).collect();
        let block = crate::tail::Block { tail: t, n_inputs: from.inputs.len(), source_input, rows };
        crate::tail::block_diagonal(&[block], used_in.len())
    });
    SignatureSet {
        name: config.to_string(),
        dt: from.dt,
        inputs: used_in.iter().map(|&j| from.inputs[j].clone()).collect(),
        outputs: used_out.iter().map(|&i| from.outputs[i].clone()).collect(),
        output_order: used_out.iter().map(|&i| from.output_order[i]).collect(),
        signatures: chosen
            .iter()
            .map(|s| Signature {
                input: used_in.iter().position(|&j| j == s.input).expect("used"),
                output: used_out.iter().position(|&i| i == s.output).expect("used"),
                taps: s.taps.clone(),
            })
            .collect(),
        provenance,
        tail,
    }
}

/// The validation problems of one configuration (module doc, *Validation*).
fn check_configuration(library: &str, baseline: &SignatureSet, c: &Configuration) -> Vec<LibraryError> {
    let o = &c.overrides;
    let mut problems = Vec::new();
    let dt_ok = (o.dt - baseline.dt).abs() <= 1e-12 * baseline.dt;
    for s in &o.signatures {
        let pair = o.pair_name(s);
        let (library, config) = (library.to_string(), c.name.clone());
        if baseline.find(&o.inputs[s.input].name, &o.outputs[s.output].name).is_none() {
            let detail = format!(
                "not a pair of the baseline; a configuration can only override the baseline's pairs, which are: {}",
                pair_list(baseline)
            );
            problems.push(LibraryError::UnknownPair { library, config, pair, detail });
            continue;
        }
        if !dt_ok {
            let detail = format!(
                "sampled at dt = {} s but the baseline's dt is {} s; build the configuration's set at {} s",
                o.dt, baseline.dt, baseline.dt
            );
            problems.push(LibraryError::Dt { library, config, pair, detail });
            continue;
        }
        let sides: [(&str, &Channel, &[Channel]); 2] = [
            ("input", &o.inputs[s.input], &baseline.inputs),
            ("output", &o.outputs[s.output], &baseline.outputs),
        ];
        let resolved_order = resolved_order(baseline, o, s.output);
        let held = o.output_order[s.output];
        if crate::tail::row(o, s.input, s.output).is_some() && held < resolved_order {
            let detail = format!(
                "has a modal tail at order {held}, but its output is held at order {resolved_order} in the baseline; build the configuration's set at order {resolved_order} (FIR kernels alone: `convo build … --tail none`)"
            );
            problems.push(LibraryError::Tail {
                library: library.clone(),
                config: config.clone(),
                pair: pair.clone(),
                detail,
            });
        }
        for (side, ch, base) in sides {
            let b = base.iter().find(|b| b.name == ch.name).expect("pair found in the baseline");
            let (library, config, pair) = (library.clone(), config.clone(), pair.clone());
            if b.unit != ch.unit {
                let detail = format!(
                    "{side} {} is in {:?} but the baseline's is in {:?}; convert it (convo convert) to the baseline's unit",
                    ch.name, ch.unit, b.unit
                );
                problems.push(LibraryError::Unit { library, config, pair, detail });
            } else if b.trim != ch.trim {
                let detail = format!(
                    "{side} {} has trim {} but the baseline's is {}; a configuration is the same vehicle at the same trim point",
                    ch.name, ch.trim, b.trim
                );
                problems.push(LibraryError::Trim { library, config, pair, detail });
            }
        }
    }
    // The baseline's tailed pairs kept as they are: their outputs must not be raised.
    for b in &baseline.signatures {
        let (i, out) = (&baseline.inputs[b.input].name, &baseline.outputs[b.output].name);
        let overridden = o.find(i, out).is_some();
        let raised = o
            .signatures
            .iter()
            .filter(|s| &o.outputs[s.output].name == out)
            .map(|s| o.output_order[s.output])
            .max();
        if let Some(r) = raised.filter(|&r| r > baseline.output_order[b.output]) {
            if !overridden && crate::tail::row(baseline, b.input, b.output).is_some() {
                problems.push(LibraryError::Tail {
                    library: library.to_string(),
                    config: c.name.clone(),
                    pair: baseline.pair_name(b),
                    detail: format!(
                        "the baseline's pair has a modal tail at order {}, and the configuration raises output {out} to order {r}, which a tail cannot follow exactly; build the configuration's set at order {}",
                        baseline.output_order[b.output], baseline.output_order[b.output]
                    ),
                });
            }
        }
    }
    problems
}

/// The order of the baseline's output `output` of `o` (by name) in a
/// configuration overriding `o`'s pairs: the largest of the baseline's and
/// the configuration's orders for it.
fn resolved_order(baseline: &SignatureSet, o: &SignatureSet, output: usize) -> u8 {
    let name = &o.outputs[output].name;
    let base = baseline.output_index(name).map_or(0, |i| baseline.output_order[i]);
    let over = o
        .signatures
        .iter()
        .filter(|s| &o.outputs[s.output].name == name)
        .map(|s| o.output_order[s.output])
        .max();
    base.max(over.unwrap_or(0))
}

/// The full set of a valid configuration (module doc, *Resolving*).
fn resolve(library: &str, dir: &Path, baseline: &SignatureSet, c: &Configuration) -> SignatureSet {
    let o = &c.overrides;
    // The overriding signature of each baseline pair, if any.
    let overriding: Vec<Option<&Signature>> = baseline
        .signatures
        .iter()
        .map(|b| o.find(&baseline.inputs[b.input].name, &baseline.outputs[b.output].name))
        .collect();
    let order_of = |s: &Signature| o.output_order[s.output];
    let mut output_order = baseline.output_order.clone();
    for (b, over) in baseline.signatures.iter().zip(&overriding) {
        if let Some(s) = over {
            output_order[b.output] = output_order[b.output].max(order_of(s));
        }
    }
    let mut steps = vec![format!(
        "library {library} ({}), configuration {}: baseline {} (source: {})",
        dir.display(),
        c.name,
        dir.join(BASELINE).display(),
        baseline.provenance.source
    )];
    let (mut from_config, mut from_baseline) = (Vec::new(), Vec::new());
    let mut signatures = Vec::with_capacity(baseline.signatures.len());
    for (b, over) in baseline.signatures.iter().zip(&overriding) {
        let pair = baseline.pair_name(b);
        let target = output_order[b.output];
        let (taps, stored) = match over {
            Some(s) => {
                from_config.push(pair.clone());
                (&s.taps, order_of(s))
            }
            None => {
                from_baseline.push(pair.clone());
                (&b.taps, baseline.output_order[b.output])
            }
        };
        let taps = if stored == target {
            taps.clone()
        } else {
            steps.push(format!(
                "order: {pair} ({}) differenced from order {stored} to {target}, the output's order in this configuration (exact; {} more tap(s))",
                if over.is_some() { "configuration" } else { "baseline" },
                target - stored
            ));
            raise(taps, target - stored)
        };
        signatures.push(Signature { input: b.input, output: b.output, taps });
    }
    steps.insert(
        1,
        format!(
            "from configuration {} ({}, source: {}): {}",
            c.name,
            config_path(dir, &c.name).display(),
            o.provenance.source,
            from_config.join(", ")
        ),
    );
    steps.insert(
        2,
        format!(
            "from the baseline: {}",
            if from_baseline.is_empty() { "none".to_string() } else { from_baseline.join(", ") }
        ),
    );
    steps.extend(baseline.provenance.steps.iter().map(|s| format!("baseline: {s}")));
    steps.extend(o.provenance.steps.iter().map(|s| format!("{}: {s}", c.name)));
    let tail = merged_tail(baseline, o, &overriding);
    if let Some(t) = &tail {
        steps.push(format!(
            "modal tail: {} slow state(s), {} row(s) (the baseline's rows of the pairs it keeps, the configuration's of its own; block-diagonal, exact)",
            t.n_states,
            t.rows.len()
        ));
    }
    let warnings = baseline
        .provenance
        .warnings
        .iter()
        .map(|w| format!("baseline: {w}"))
        .chain(o.provenance.warnings.iter().map(|w| format!("{}: {w}", c.name)))
        .collect();
    SignatureSet {
        name: format!("{library}/{}", c.name),
        dt: baseline.dt,
        inputs: baseline.inputs.clone(),
        outputs: baseline.outputs.clone(),
        output_order,
        signatures,
        provenance: Provenance {
            tolerance: baseline.provenance.tolerance,
            max_length_s: baseline.provenance.max_length_s,
            steps,
            warnings,
            ..Provenance::made_now(format!("library {library}, configuration {}: {}", c.name, c.description))
        },
        tail,
    }
}

/// The resolved set's tail (module doc, *Resolving*): the baseline's block
/// with the rows of the pairs not overridden, the configuration's with its own.
fn merged_tail(
    baseline: &SignatureSet,
    o: &SignatureSet,
    overriding: &[Option<&Signature>],
) -> Option<convo_engine::ModalTail> {
    let m = baseline.inputs.len();
    let mut blocks = Vec::new();
    if let Some(t) = &baseline.tail {
        let rows = baseline
            .signatures
            .iter()
            .zip(overriding)
            .filter(|(_, over)| over.is_none())
            .filter_map(|(b, _)| crate::tail::row(baseline, b.input, b.output).cloned())
            .collect();
        blocks.push(crate::tail::Block {
            tail: t,
            n_inputs: m,
            source_input: (0..m).map(Some).collect(),
            rows,
        });
    }
    if let Some(t) = &o.tail {
        let rows = baseline
            .signatures
            .iter()
            .zip(overriding)
            .filter_map(|(b, over)| {
                let r = crate::tail::row(o, over.as_ref()?.input, over.as_ref()?.output)?;
                Some(convo_engine::TailRow { input: b.input, output: b.output, c: r.c.clone() })
            })
            .collect();
        let source_input = baseline.inputs.iter().map(|c| o.input_index(&c.name)).collect();
        blocks.push(crate::tail::Block { tail: t, n_inputs: o.inputs.len(), source_input, rows });
    }
    crate::tail::block_diagonal(&blocks, m)
}
