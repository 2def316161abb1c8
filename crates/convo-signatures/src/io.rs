//! # The set on disk
//!
//! One self-describing folder per set, `NAME.set/`, holding three files
//! (four for a set with a modal tail, format version 2, below):
//!
//! * **`manifest.toml`** — human-readable: `format_version`, `name`, `dt`
//!   (seconds), `[provenance]` (see [`Provenance`]), `[[inputs]]` (`name`,
//!   `unit`, `trim`, optional `role`), `[[outputs]]` (the same plus `order`, the
//!   output's integration order), `[data]` (the data files, their CRC-32
//!   checksums and the binary's size) and one `[[pairs]]` entry per present
//!   pair: `input`, `output` (channel names), `taps` (stored kernel length),
//!   `order` (equal to its output's), `column` (its column in `kernels.csv`,
//!   `INPUT->OUTPUT`) and `offset` (byte offset of its taps in `kernels.bin`).
//!   Unknown keys are errors.
//! * **`kernels.csv`** — the documented readable form, for standard tools:
//!   header `k,t,` then one column per pair named `INPUT->OUTPUT`, in manifest
//!   order; row `k` holds tap `k` of every pair (the stored form: the kernel
//!   `w` differenced `order` times, so tap `k` multiplies the input of `k`
//!   cycles ago), and `t = k·dt` in seconds — the age of that input. Shorter
//!   kernels leave their cells blank after their last tap. Values are written in
//!   the shortest form that reads back bit-exact.
//! * **`kernels.bin`** — the fast form: every pair's taps as little-endian IEEE
//!   754 `f64`, pairs one after another in manifest order, no header, no
//!   padding; pair `p` occupies bytes `offset_p .. offset_p + 8·taps_p`.
//!
//! * **`tail.toml`** (format version 2 only) — the set's modal tail
//!   ([`crate::tail`]): `states`, the transition `a`, one `[[b]]` column per
//!   input and one `[[rows]]` entry per pair with a tail, channels by name,
//!   numbers bit-exact (the layout: [`crate::tail_file`]). The manifest's
//!   `[data]` names it, `tail = "tail.toml"`, with its CRC-32, `tail_crc32`.
//!   A set with a tail is written as `format_version = 2`; a set without one
//!   is written as `format_version = 1`, byte for byte as before tails. A
//!   version-1 manifest that names a tail, a version-2 one that names none,
//!   a missing `tail.toml`, one that does not match its checksum (it is the
//!   tail's only copy: a damaged one cannot be told from an edited one; if
//!   you edited it on purpose, put the CRC-32 the error shows into
//!   `data.tail_crc32`) and every malformed one are refused, naming the file
//!   and the key.
//!
//! ## Which data file is read
//!
//! The manifest holds the CRC-32 (IEEE, as `crc32fast` and zlib compute it)
//! of both data files. On load:
//!
//! 1. If `kernels.csv` is present and does **not** match its checksum, it is
//!    taken to have been edited on purpose: the kernels come from it, the
//!    (now stale) binary is ignored, and a note on the result says so
//!    ([`Loaded::mismatch`]: how many taps differ from a binary that still
//!    matches its own checksum, and the first), since it may as well be
//!    damaged: `convo fly` and `convo simulate` print it as a warning, the
//!    flight recording's header holds it, and `convo library validate`
//!    counts it (the library is not "valid"). Its kernel lengths must still
//!    agree with the manifest's `taps`.
//! 2. Otherwise, if `kernels.bin` is present, it is read; its size and
//!    checksum must match the manifest, else the load fails (delete
//!    `kernels.bin` to fall back to the CSV, or save the set again).
//! 3. Otherwise `kernels.csv` is read.
//!
//! ## Writing
//!
//! By the rules of the `convo-files` crate (one place for every output
//! convo writes). [`save`] builds the set in a hidden temporary sibling
//! folder and swaps it into place, so a failed save leaves nothing partial.
//! An existing folder at the path is replaced only when it is empty or its
//! `manifest.toml` is a convo set manifest; then only `manifest.toml`,
//! `kernels.csv` and `kernels.bin` are removed, and every other file or
//! folder in it (`NOTES.txt`) is kept, moved into the new set. A folder
//! whose `manifest.toml` is not a set's, a file, a link, the working folder
//! or a parent of it is refused, saying what to do.
//!
//! Single files (the CLI's output CSVs, a library's `library.toml`, figures)
//! are written by [`write_file_atomically`] (`convo_files::write_file`):
//! into a temporary sibling file, synced, renamed over the target keeping
//! its mode; a device or FIFO is written in place, a link's file is
//! written and the link kept.

//! ## Versions
//!
//! `format_version` is written into every manifest: 1 for a set without a
//! tail, 2 ([`FORMAT_VERSION`]) for one with a tail. This version reads
//! both and refuses newer ones with an error asking for a newer convo.

use crate::tail_file;
pub use crate::tail_file::TAIL_TOML;
use crate::{Channel, Provenance, Signature, SignatureSet, FORMAT_VERSION};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

/// Manifest file name.
pub const MANIFEST: &str = "manifest.toml";
/// Readable data file name.
pub const KERNELS_CSV: &str = "kernels.csv";
/// Binary data file name.
pub const KERNELS_BIN: &str = "kernels.bin";

/// Why a set cannot be saved or loaded.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    #[error("{path}: {cause}")]
    Os { path: PathBuf, cause: std::io::Error },
    #[error("{path}: {message}")]
    Manifest { path: PathBuf, message: String },
    #[error("{path}: written in format version {found}, but this convo reads versions up to {FORMAT_VERSION}; use a newer convo")]
    NewerVersion { path: PathBuf, found: i64 },
    #[error("{path}: {message}")]
    Data { path: PathBuf, message: String },
    #[error("{path}, line {line}, column {column} ({name}): {message}")]
    Cell { path: PathBuf, line: u64, column: usize, name: String, message: String },
    #[error("cannot save set {name}: {message}")]
    Invalid { name: String, message: String },
    #[error("{path}: refusing to overwrite: it exists and is not a signature set (no manifest.toml); choose another path or remove it")]
    NotASet { path: PathBuf },
    /// `kernels.csv` is not readable as CSV (the crate's one CSV error).
    #[error(transparent)]
    Csv(#[from] crate::CsvError),
    /// The output would replace what convo did not write (`convo_files`).
    #[error("{path}: {reason}")]
    Refused { path: PathBuf, reason: String },
}

fn os(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
    move |cause| IoError::Os { path: path.to_path_buf(), cause }
}

/// The manifest as written (format versions 1 and 2).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    format_version: i64,
    name: String,
    dt: f64,
    provenance: Provenance,
    inputs: Vec<Channel>,
    outputs: Vec<OutputEntry>,
    data: DataFiles,
    #[serde(default)]
    pairs: Vec<PairEntry>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputEntry {
    name: String,
    #[serde(default = "unit_none")]
    unit: String,
    #[serde(default)]
    trim: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    role: Option<String>,
    #[serde(default)]
    order: u8,
}

fn unit_none() -> String {
    "1".to_string()
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DataFiles {
    csv: String,
    csv_crc32: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bin: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bin_crc32: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bin_bytes: Option<u64>,
    /// Format version 2: the modal tail's file and its CRC-32.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tail: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tail_crc32: Option<u32>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PairEntry {
    input: String,
    output: String,
    taps: usize,
    order: u8,
    column: String,
    offset: u64,
}

/// A loaded set and what the loader noticed (for the CLI to print).
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The set.
    pub set: SignatureSet,
    /// Notes, one line each (a hand-edited `kernels.csv`, a missing binary).
    pub notes: Vec<String>,
    /// When `kernels.csv` does not match its checksum: the note saying so
    /// (also in `notes`). Every command that uses the set says it, and
    /// `convo library validate` counts it.
    pub mismatch: Option<String>,
}

/// Loads the set in the folder `path`; the notes of [`load_with_notes`] are
/// also appended to the set's provenance warnings, so they are never lost.
pub fn load(path: impl AsRef<Path>) -> Result<SignatureSet, IoError> {
    let Loaded { mut set, notes, .. } = load_with_notes(path)?;
    set.provenance.warnings.extend(notes);
    Ok(set)
}

/// Loads the set in the folder `path` and returns the loader's notes beside it.
pub fn load_with_notes(path: impl AsRef<Path>) -> Result<Loaded, IoError> {
    let dir = path.as_ref();
    let mpath = dir.join(MANIFEST);
    if dir.is_file() {
        return Err(manifest_err(
            dir,
            "is a file, not a set folder; give the folder `convo build … -o SET` wrote (NAME.set)".into(),
        ));
    }
    let text = convo_budget::read_text(&mpath).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound if !dir.exists() => manifest_err(
            dir,
            "no such set folder; give the folder `convo build … -o SET` wrote (NAME.set)".into(),
        ),
        std::io::ErrorKind::NotFound => manifest_err(
            dir,
            format!("not a signature set: the folder has no {MANIFEST} (give the folder `convo build … -o SET` wrote)"),
        ),
        _ => os(&mpath)(e),
    })?;
    let m = parse_manifest(&mpath, &text)?;
    let mut set = manifest_to_set(&mpath, &m)?;
    let mut notes = Vec::new();

    let csv_path = dir.join(&m.data.csv);
    let csv = read_if_present(&csv_path)?;
    let csv_edited = csv.as_ref().is_some_and(|b| crc32fast::hash(b) != m.data.csv_crc32);
    let bin_path = m.data.bin.as_ref().map(|b| dir.join(b));
    let bin = match &bin_path {
        Some(p) => read_if_present(p)?,
        None => None,
    };
    let mut mismatch = None;
    let taps = match (csv, bin) {
        (Some(csv), bin) if csv_edited => {
            let taps = parse_csv(&csv_path, &csv, &m)?;
            let bin_name = m.data.bin.as_deref().unwrap_or(KERNELS_BIN);
            // Against a binary that matches its own checksum: say exactly what differs.
            let against_bin = bin
                .filter(|b| Some(b.len() as u64) == m.data.bin_bytes && Some(crc32fast::hash(b)) == m.data.bin_crc32)
                .and_then(|b| parse_bin(bin_path.as_deref().unwrap_or(dir), &b, &m).ok())
                .map(|from_bin| csv_against_bin(&set, &taps, &from_bin, bin_name));
            let message = format!(
                "{}: does not match its checksum in {MANIFEST}{}; the kernels were loaded from it, as if \
                 edited on purpose. If you did not edit it, it is damaged: delete it to fly {bin_name} (or \
                 restore the set); if you did, save the set again (convo convert) to refresh the checksum \
                 and the binary",
                csv_path.display(),
                against_bin.map_or(String::new(), |d| format!(" ({d})"))
            );
            notes.push(message.clone());
            mismatch = Some(message);
            taps
        }
        (csv, Some(bin)) => {
            let bin_path = bin_path.expect("bin read from a path");
            let what_to_do = if csv.is_some() {
                format!("delete it to load the set from {} (which matches its checksum), or save the set again", m.data.csv)
            } else {
                format!("{} is missing too: restore the set from a backup or build it again", m.data.csv)
            };
            let expected = m.data.bin_bytes.unwrap_or(0);
            if bin.len() as u64 != expected {
                return Err(IoError::Data {
                    path: bin_path,
                    message: format!("is {} bytes long but {MANIFEST} says data.bin_bytes = {expected}; {what_to_do}", bin.len()),
                });
            }
            let crc = crc32fast::hash(&bin);
            if Some(crc) != m.data.bin_crc32 {
                return Err(IoError::Data {
                    path: bin_path,
                    message: format!("checksum {crc} does not match data.bin_crc32 in {MANIFEST} (the file is damaged or stale); {what_to_do}"),
                });
            }
            if csv.is_none() {
                notes.push(format!("{}: missing; the kernels were loaded from {}", csv_path.display(), bin_path.display()));
            }
            parse_bin(&bin_path, &bin, &m)?
        }
        (Some(csv), None) => parse_csv(&csv_path, &csv, &m)?,
        (None, None) => {
            return Err(IoError::Data {
                path: csv_path,
                message: "missing, and there is no kernels.bin either: the set has no kernel data; restore it or build it again".to_string(),
            })
        }
    };
    for (s, t) in set.signatures.iter_mut().zip(taps) {
        s.taps = t;
    }
    if let (Some(file), Some(crc)) = (&m.data.tail, m.data.tail_crc32) {
        set.tail = Some(load_tail(&dir.join(file), crc, &set)?);
    }
    Ok(Loaded { set, notes, mismatch })
}

/// Reads and checks the tail file `path` (format version 2, module doc).
fn load_tail(path: &Path, crc: u32, set: &SignatureSet) -> Result<convo_engine::ModalTail, IoError> {
    let data_err = |message: String| IoError::Data { path: path.to_path_buf(), message };
    let Some(bytes) = read_if_present(path)? else {
        return Err(data_err(format!(
            "missing: the set's modal tail (its slow modes) is in it, named by data.tail in {MANIFEST}; restore it from a backup or build the set again"
        )));
    };
    let found = crc32fast::hash(&bytes);
    if found != crc {
        return Err(data_err(format!(
            "checksum {found} does not match data.tail_crc32 = {crc} in {MANIFEST}: the file is damaged or was edited; restore it (or build the set again), or, if you edited it on purpose, set data.tail_crc32 = {found}"
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        data_err(format!("byte {} is not UTF-8 text; restore the file", e.utf8_error().valid_up_to()))
    })?;
    let tail = tail_file::read(path, &text, set)?;
    // What the engine checks too (sizes, duplicates), named for this file.
    let spec = set.engine_spec();
    if let Err(e) = tail.validate(spec.n_inputs, spec.n_outputs, |j, i| {
        set.signatures.iter().any(|s| (s.input, s.output) == (j, i))
    }) {
        return Err(data_err(e.to_string()));
    }
    Ok(tail)
}

/// How the taps read from an edited `kernels.csv` differ from the binary's:
/// the number of taps that differ and the first one.
fn csv_against_bin(set: &SignatureSet, csv: &[Vec<f64>], bin: &[Vec<f64>], bin_name: &str) -> String {
    let mut differ = 0usize;
    let mut first = None;
    for ((s, a), b) in set.signatures.iter().zip(csv).zip(bin) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            if x.to_bits() != y.to_bits() {
                differ += 1;
                first.get_or_insert_with(|| {
                    format!("first {} tap {k}: {x:?} here, {y:?} in {bin_name}", set.pair_name(s))
                });
            }
        }
    }
    match first {
        Some(f) => format!("{differ} tap(s) differ from {bin_name}, which matches its checksum; {f}"),
        None => format!("its taps equal those of {bin_name}: only its text changed"),
    }
}

/// A data file's bytes (a regular file only, within the memory budget: a
/// `kernels.bin` linked to `/dev/zero` or a `kernels.csv` that is a FIFO is
/// refused, never read for ever), or `None` when it is not there.
fn read_if_present(path: &Path) -> Result<Option<Vec<u8>>, IoError> {
    match convo_budget::read_file(path) {
        Ok(b) => Ok(Some(b)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(os(path)(e)),
    }
}

fn manifest_err(path: &Path, message: String) -> IoError {
    IoError::Manifest { path: path.to_path_buf(), message }
}

fn parse_manifest(path: &Path, text: &str) -> Result<Manifest, IoError> {
    // The version first, so a newer file gets "use a newer convo", not an unknown-key error.
    let table: toml::Table = toml::from_str(text)
        .map_err(|e| manifest_err(path, convo_budget::TomlError::new(e, text).to_string()))?;
    match table.get("format_version") {
        None => {
            return Err(manifest_err(
                path,
                "missing key `format_version` (a convo set manifest starts with `format_version = 1`)".into(),
            ))
        }
        Some(toml::Value::Integer(v)) if *v > FORMAT_VERSION as i64 => {
            return Err(IoError::NewerVersion { path: path.to_path_buf(), found: *v })
        }
        Some(toml::Value::Integer(v)) if *v >= 1 => {}
        Some(v) => {
            return Err(manifest_err(
                path,
                format!("key `format_version` = {v} is not a format version (1, 2, …)"),
            ))
        }
    }
    toml::from_str(text).map_err(|e| manifest_err(path, convo_budget::TomlError::new(e, text).to_string()))
}

/// Validates the manifest and builds the set with empty kernels.
fn manifest_to_set(path: &Path, m: &Manifest) -> Result<SignatureSet, IoError> {
    let err = |message: String| Err(manifest_err(path, message));
    if !(m.dt.is_finite() && m.dt > 0.0) {
        return err(format!("key `dt` = {} is not a positive number of seconds", m.dt));
    }
    let outputs: Vec<Channel> = m
        .outputs
        .iter()
        .map(|o| Channel { name: o.name.clone(), unit: o.unit.clone(), trim: o.trim, role: o.role.clone() })
        .collect();
    if let Some(message) = check_set_name(&m.name)
        .or_else(|| check_channels("inputs", &m.inputs))
        .or_else(|| check_channels("outputs", &outputs))
    {
        return err(message);
    }
    for (i, o) in m.outputs.iter().enumerate() {
        if o.order as usize > convo_engine::MAX_ORDER {
            return err(format!(
                "key `outputs[{i}].order` = {} is above the highest supported order, {}",
                o.order,
                convo_engine::MAX_ORDER
            ));
        }
    }
    match (m.format_version, &m.data.tail) {
        (1, Some(_)) => {
            return err(
                "key `data.tail` names a modal tail, which format version 1 does not hold; a set with a tail is `format_version = 2`"
                    .into(),
            )
        }
        (v, None) if v >= 2 => {
            return err(format!(
                "key `data.tail` is missing: format version {v} is a set with a modal tail (`tail = \"{TAIL_TOML}\"` and `tail_crc32`); restore the line, or the set"
            ))
        }
        _ => {}
    }
    if m.data.tail.is_some() && m.data.tail_crc32.is_none() {
        return err("key `data.tail` needs `data.tail_crc32` beside it".into());
    }
    for (key, name) in [
        ("data.csv", Some(&m.data.csv)),
        ("data.bin", m.data.bin.as_ref()),
        ("data.tail", m.data.tail.as_ref()),
    ] {
        if let Some(n) = name {
            if n.is_empty() || n.contains(['/', '\\']) || n == ".." || n == "." {
                return err(format!("key `{key}` = {n:?} must be a plain file name inside the set folder"));
            }
        }
    }
    if m.data.bin.is_some() && (m.data.bin_crc32.is_none() || m.data.bin_bytes.is_none()) {
        return err("key `data.bin` needs `data.bin_crc32` and `data.bin_bytes` beside it".into());
    }
    let mut signatures = Vec::with_capacity(m.pairs.len());
    let mut offset = 0u64;
    for (k, p) in m.pairs.iter().enumerate() {
        let input = m.inputs.iter().position(|c| c.name == p.input);
        let output = outputs.iter().position(|c| c.name == p.output);
        let (Some(input), Some(output)) = (input, output) else {
            return err(format!(
                "key `pairs[{k}]` names {}->{} but {:?} is not {}",
                p.input,
                p.output,
                if input.is_none() { &p.input } else { &p.output },
                if input.is_none() { "an input" } else { "an output" }
            ));
        };
        let name = format!("{}->{}", p.input, p.output);
        if signatures.iter().any(|s: &Signature| s.input == input && s.output == output) {
            return err(format!("key `pairs[{k}]`: pair {name} appears twice; keep one entry per pair"));
        }
        if p.column != name {
            return err(format!("key `pairs[{k}].column` = {:?} must be {name:?}", p.column));
        }
        if p.taps == 0 {
            return err(format!(
                "key `pairs[{k}].taps` = 0 for pair {name}; a present pair has at least one tap"
            ));
        }
        if p.order != m.outputs[output].order {
            return err(format!(
                "key `pairs[{k}].order` = {} for pair {name} differs from `outputs[{output}].order` = {}",
                p.order, m.outputs[output].order
            ));
        }
        if m.data.bin.is_some() && p.offset != offset {
            return err(format!("key `pairs[{k}].offset` = {} for pair {name} should be {offset} (pairs lie one after another in kernels.bin)", p.offset));
        }
        // Checked: `8·taps` of a hostile manifest must not wrap past the size checks;
        // the total is held to the memory budget below.
        let Some(bytes) = (p.taps as u64).checked_mul(8).filter(|b| offset.checked_add(*b).is_some()) else {
            return err(format!(
                "key `pairs[{k}].taps` = {} for pair {name} is more than convo can hold; correct it, or restore the set",
                p.taps
            ));
        };
        offset += bytes;
        signatures.push(Signature { input, output, taps: Vec::new() });
    }
    convo_budget::bytes("the set's kernels", convo_budget::Resource::Memory, offset, 1)
        .map_err(|e| manifest_err(path, format!("the pairs' `taps` add up to {} taps: {e}", offset / 8)))?;
    if let Some(bytes) = m.data.bin_bytes {
        if bytes != offset {
            return err(format!("key `data.bin_bytes` = {bytes} but the pairs' taps take {offset} bytes"));
        }
    }
    Ok(SignatureSet {
        name: m.name.clone(),
        dt: m.dt,
        inputs: m.inputs.clone(),
        outputs,
        output_order: m.outputs.iter().map(|o| o.order).collect(),
        signatures,
        provenance: m.provenance.clone(),
        tail: None,
    })
}

/// A problem with a set's name, if any: control characters (escape
/// sequences would reach the terminal raw when the name is printed).
pub(crate) fn check_set_name(name: &str) -> Option<String> {
    name.chars().any(char::is_control).then(|| {
        format!(
            "the set's `name` = {} holds control characters; write it as plain text",
            convo_budget::echo(name)
        )
    })
}

/// A problem with a list of channels, if any: names unique, usable in a pair name, trims finite.
pub(crate) fn check_channels(key: &str, chans: &[Channel]) -> Option<String> {
    for (i, c) in chans.iter().enumerate() {
        if c.name.is_empty()
            || c.name.contains("->")
            || c.name.trim() != c.name
            || c.name.chars().any(char::is_control)
        {
            return Some(format!(
                "`{key}[{i}].name` = {:?} is not a usable channel name (non-empty, no `->`, no surrounding spaces or control characters)",
                c.name
            ));
        }
        if c.unit.chars().any(char::is_control) {
            return Some(format!(
                "`{key}[{i}].unit` = {} holds control characters (they would reach the terminal raw); write the unit as plain text",
                convo_budget::echo(&c.unit)
            ));
        }
        if chans[..i].iter().any(|d| d.name == c.name) {
            return Some(format!(
                "`{key}[{i}].name` = {:?} is used twice; channel names must be unique",
                c.name
            ));
        }
        if !c.trim.is_finite() {
            return Some(format!("`{key}[{i}].trim` = {} is not finite", c.trim));
        }
    }
    None
}

fn parse_bin(path: &Path, bytes: &[u8], m: &Manifest) -> Result<Vec<Vec<f64>>, IoError> {
    let mut out = Vec::with_capacity(m.pairs.len());
    for p in &m.pairs {
        let start = p.offset as usize;
        let raw = &bytes[start..start + 8 * p.taps];
        let taps: Vec<f64> =
            raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
        if let Some((k, v)) = taps.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(IoError::Data {
                path: path.to_path_buf(),
                message: format!(
                    "pair {}: tap {k} is {v}; every tap must be finite — rebuild the set",
                    p.column
                ),
            });
        }
        out.push(taps);
    }
    Ok(out)
}

fn parse_csv(path: &Path, bytes: &[u8], m: &Manifest) -> Result<Vec<Vec<f64>>, IoError> {
    let data_err = |message: String| IoError::Data { path: path.to_path_buf(), message };
    let mut rdr = crate::csv_cell::reader(bytes);
    let header = rdr.byte_headers().map_err(|e| crate::csv_cell::parse_error(path, 1, e))?.clone();
    let names: Vec<String> = header.iter().map(|h| String::from_utf8_lossy(h).trim().to_string()).collect();
    if names.len() < 2 || names[0] != "k" || names[1] != "t" {
        return Err(data_err("line 1: the header must start with `k,t`".into()));
    }
    // Column of each manifest pair.
    let mut column = Vec::with_capacity(m.pairs.len());
    for p in &m.pairs {
        match names.iter().skip(2).position(|n| *n == p.column) {
            Some(c) => column.push(c + 2),
            None => {
                return Err(data_err(format!(
                    "line 1: no column {:?} for pair {} of {MANIFEST}",
                    p.column, p.column
                )))
            }
        }
    }
    for (c, n) in names.iter().enumerate().skip(2) {
        if !m.pairs.iter().any(|p| p.column == *n) {
            return Err(data_err(format!("line 1, column {}: {n:?} is not a pair of {MANIFEST}", c + 1)));
        }
        if names[..c].contains(n) {
            return Err(data_err(format!(
                "line 1, column {}: {n:?} appears twice; keep one column per pair",
                c + 1
            )));
        }
    }
    let mut taps: Vec<Vec<f64>> = m.pairs.iter().map(|p| Vec::with_capacity(p.taps)).collect();
    let mut ended = vec![false; m.pairs.len()];
    let mut record = csv::ByteRecord::new();
    let mut row = 0usize;
    loop {
        match rdr.read_byte_record(&mut record) {
            Ok(false) => {
                crate::csv_cell::at_end(path, &rdr)?;
                break;
            }
            Ok(true) => {}
            Err(e) => return Err(crate::csv_cell::parse_error(path, row as u64 + 2, e).into()),
        }
        let line = record.position().map_or(row as u64 + 2, |p| p.line());
        let cell_err = |column: usize, message: String| IoError::Cell {
            path: path.to_path_buf(),
            line,
            column: column + 1,
            name: names.get(column).cloned().unwrap_or_default(),
            message,
        };
        if record.len() != names.len() {
            return Err(IoError::Cell {
                path: path.to_path_buf(),
                line,
                column: record.len().min(names.len()) + 1,
                name: "row".into(),
                message: crate::csv_cell::row_width(record.len(), names.len()),
            });
        }
        let cell = |c: usize| std::str::from_utf8(&record[c]).unwrap_or("\u{fffd}").trim();
        if cell(0).parse::<usize>().ok() != Some(row) {
            return Err(cell_err(0, format!("{:?} should be the tap index {row}", cell(0))));
        }
        for (p, &c) in column.iter().enumerate() {
            let text = cell(c);
            if text.is_empty() {
                ended[p] = true;
                continue;
            }
            if ended[p] {
                return Err(cell_err(
                    c,
                    "a tap after a blank cell; a kernel's taps must be contiguous from k = 0".into(),
                ));
            }
            let v = crate::csv_cell::finite_number(text).map_err(|m| cell_err(c, m))?;
            taps[p].push(v);
        }
        row += 1;
    }
    for (p, t) in m.pairs.iter().zip(&taps) {
        if t.len() != p.taps {
            return Err(data_err(format!(
                "pair {} has {} taps but {MANIFEST} says taps = {}; correct `taps` for this pair in {MANIFEST}, or restore the file",
                p.column,
                t.len(),
                p.taps
            )));
        }
    }
    Ok(taps)
}

/// Checks that a set can be written and read back as it is.
fn validate(set: &SignatureSet) -> Result<(), IoError> {
    let invalid = |message: String| Err(IoError::Invalid { name: set.name.clone(), message });
    if !(set.dt.is_finite() && set.dt > 0.0) {
        return invalid(format!("dt = {} is not a positive number of seconds", set.dt));
    }
    if let Some(message) = check_set_name(&set.name)
        .or_else(|| check_channels("inputs", &set.inputs))
        .or_else(|| check_channels("outputs", &set.outputs))
    {
        return invalid(message);
    }
    if let Err(e) = set.engine_spec().validate() {
        let pair = match &e {
            convo_engine::SpecError::DuplicatePair { index, .. }
            | convo_engine::SpecError::EmptyKernel { index, .. }
            | convo_engine::SpecError::NonFiniteTap { index, .. } => {
                format!(" (pair {})", set.pair_name(&set.signatures[*index]))
            }
            _ => String::new(),
        };
        return invalid(format!("{e}{pair}"));
    }
    let horizon = set.provenance.max_length_s.unwrap_or(600.0);
    if let Some(why) = set.tail.as_ref().and_then(|t| crate::tail::unstable(t, set.dt, horizon)) {
        return invalid(why);
    }
    Ok(())
}

/// Writes `set` into the folder `path` (see the module doc), atomically.
pub fn save(set: &SignatureSet, path: impl AsRef<Path>) -> Result<(), IoError> {
    validate(set)?;
    let target = path.as_ref();
    let plan = convo_files::FolderOutput::plan(target, "signature set", set_files).map_err(files_err)?;
    let staged = plan.stage().map_err(files_err)?;
    write_files(set, staged.path())?;
    staged.commit().map_err(files_err)
}

/// Checks, before a set is made, that [`save`] may write the folder `path`
/// (module doc, "Writing"): the same refusals, nothing written.
pub fn check_output(path: impl AsRef<Path>) -> Result<(), IoError> {
    convo_files::FolderOutput::plan(path.as_ref(), "signature set", set_files).map(drop).map_err(files_err)
}

/// The files convo wrote in the existing folder `dir` (relative to it), if
/// its manifest is a convo set manifest: the test `convo_files` replaces a
/// set folder by (else why not).
pub fn set_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mpath = dir.join(MANIFEST);
    let text = fs::read_to_string(&mpath)
        .map_err(|_| format!("it has no readable {MANIFEST}: it is not a signature set"))?;
    toml::from_str::<Manifest>(&text).map_err(|_| format!("its {MANIFEST} is not a convo set manifest"))?;
    Ok([MANIFEST, KERNELS_CSV, KERNELS_BIN, TAIL_TOML].iter().map(PathBuf::from).collect())
}

fn files_err(e: convo_files::FilesError) -> IoError {
    match e {
        convo_files::FilesError::Io { path, source } => IoError::Os { path, cause: source },
        convo_files::FilesError::Refused { path, reason } => IoError::Refused { path, reason },
    }
}

/// Writes the file `path` atomically by the rules of `convo_files`
/// (`convo_files::write_file`): `body` writes into a temporary sibling,
/// which is flushed, synced and renamed over `path` keeping its mode; a
/// device or FIFO is written in place. On any error the temporary is
/// removed and `path` is untouched. The error is the operating system's
/// (or `body`'s), or why convo refused; callers name `path` with it.
pub fn write_file_atomically(
    path: &Path,
    body: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    convo_files::write_file(path, body).map_err(convo_files::FilesError::into_cause)
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    use std::io::Write;
    let mut f = fs::File::create(path).map_err(os(path))?;
    f.write_all(bytes).map_err(os(path))?;
    f.sync_all().map_err(os(path))
}

fn write_files(set: &SignatureSet, dir: &Path) -> Result<(), IoError> {
    let bin = kernels_bin(set);
    let csv = kernels_csv(set);
    let mut offset = 0u64;
    let pairs = set
        .signatures
        .iter()
        .map(|s| {
            let p = PairEntry {
                input: set.inputs[s.input].name.clone(),
                output: set.outputs[s.output].name.clone(),
                taps: s.taps.len(),
                order: set.output_order[s.output],
                column: set.pair_name(s),
                offset,
            };
            offset += 8 * s.taps.len() as u64;
            p
        })
        .collect();
    let tail = set.tail.as_ref().map(|t| tail_file::write(set, t));
    let manifest = Manifest {
        // A set without a tail is written as before tails existed (module doc).
        format_version: if tail.is_some() { FORMAT_VERSION as i64 } else { 1 },
        name: set.name.clone(),
        dt: set.dt,
        provenance: set.provenance.clone(),
        inputs: set.inputs.clone(),
        outputs: set
            .outputs
            .iter()
            .zip(&set.output_order)
            .map(|(c, &order)| OutputEntry {
                name: c.name.clone(),
                unit: c.unit.clone(),
                trim: c.trim,
                role: c.role.clone(),
                order,
            })
            .collect(),
        data: DataFiles {
            csv: KERNELS_CSV.into(),
            csv_crc32: crc32fast::hash(csv.as_bytes()),
            bin: Some(KERNELS_BIN.into()),
            bin_crc32: Some(crc32fast::hash(&bin)),
            bin_bytes: Some(bin.len() as u64),
            tail: tail.as_ref().map(|_| TAIL_TOML.into()),
            tail_crc32: tail.as_ref().map(|t| crc32fast::hash(t.as_bytes())),
        },
        pairs,
    };
    let text = toml::to_string_pretty(&manifest).map_err(|e| IoError::Invalid {
        name: set.name.clone(),
        message: format!("cannot write the manifest: {e}"),
    })?;
    write_synced(&dir.join(KERNELS_BIN), &bin)?;
    write_synced(&dir.join(KERNELS_CSV), csv.as_bytes())?;
    if let Some(t) = &tail {
        write_synced(&dir.join(TAIL_TOML), t.as_bytes())?;
    }
    write_synced(&dir.join(MANIFEST), text.as_bytes())
}

fn kernels_bin(set: &SignatureSet) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 * set.signatures.iter().map(|s| s.taps.len()).sum::<usize>());
    for s in &set.signatures {
        for t in &s.taps {
            out.extend_from_slice(&t.to_le_bytes());
        }
    }
    out
}

fn kernels_csv(set: &SignatureSet) -> String {
    let rows = set.signatures.iter().map(|s| s.taps.len()).max().unwrap_or(0);
    let mut out = String::with_capacity(24 * (rows + 1) * (set.signatures.len() + 2));
    let names = set.signatures.iter().map(|s| set.pair_name(s));
    out.push_str(&crate::csv_cell::header_line(["k".to_string(), "t".to_string()].into_iter().chain(names)));
    for k in 0..rows {
        // t = k·dt, rounded to 1 ns: informative only, never read back.
        let t = (k as f64 * set.dt * 1e9).round() / 1e9;
        let _ = write!(out, "{k},{t:?}");
        for s in &set.signatures {
            out.push(',');
            if let Some(v) = s.taps.get(k) {
                let _ = write!(out, "{v:?}");
            }
        }
        out.push('\n');
    }
    out
}
