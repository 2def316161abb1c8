//! `tail.toml`: a set's modal tail on disk (format version 2, see [`crate::io`]).
//!
//! The tail `v_ij[k] += [k ≥ 1]·c_ij·a^(k−1)·b_j` ([`crate::tail`]) as
//! readable TOML, every number written in the shortest form that reads back
//! bit-exact (Rust's `{:?}` of an `f64`, a valid TOML float), channels named
//! by name:
//!
//! ```toml
//! states = 2                    # n, the slow states
//! a = [                         # the one-cycle transition, n rows of n numbers
//!   [0.5, 0.0],
//!   [0.0, 1.0],
//! ]
//!
//! [[b]]                         # one entry per input of the set, each once
//! input = "elevator"
//! column = [1.0, 0.25]          # b_j: n numbers
//!
//! [[rows]]                      # one entry per pair with a tail, at most once
//! input = "elevator"
//! output = "q"
//! c = [0.1, -0.2]               # c_ij: n numbers
//! ```
//!
//! Unknown keys are errors; so is a number that is not finite, a size that
//! does not match `states`, a channel the manifest does not have, a row for
//! a pair the manifest's `[[pairs]]` does not hold, and a transition with a
//! mode of modulus above one. Each error names the file and the key.

use crate::io::IoError;
use crate::SignatureSet;
use convo_engine::{ModalTail, TailRow};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::Path;

/// The tail's file name inside a set folder.
pub const TAIL_TOML: &str = "tail.toml";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TailFile {
    states: usize,
    a: Vec<Vec<f64>>,
    #[serde(default)]
    b: Vec<Column>,
    #[serde(default)]
    rows: Vec<Row>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Column {
    input: String,
    column: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Row {
    input: String,
    output: String,
    c: Vec<f64>,
}

fn name(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn numbers(v: &[f64]) -> String {
    let mut s = String::from("[");
    for (k, x) in v.iter().enumerate() {
        let _ = write!(s, "{}{x:?}", if k == 0 { "" } else { ", " });
    }
    s.push(']');
    s
}

/// The text of `tail.toml` for `set`'s tail (module doc).
pub fn write(set: &SignatureSet, tail: &ModalTail) -> String {
    let (n, m) = (tail.n_states, set.inputs.len());
    let mut out = format!(
        "# The modal tail of set {}: v_ij[k] = h_ij[k] + [k >= 1] c_ij a^(k-1) b_j (convo, format version 2)\n\
         states = {n}\na = [\n",
        set.name.escape_debug()
    );
    for q in 0..n {
        let _ = writeln!(out, "  {},", numbers(&tail.a[q * n..(q + 1) * n]));
    }
    out.push_str("]\n");
    for (j, c) in set.inputs.iter().enumerate() {
        let column: Vec<f64> = (0..n).map(|q| tail.b[q * m + j]).collect();
        let _ = write!(out, "\n[[b]]\ninput = {}\ncolumn = {}\n", name(&c.name), numbers(&column));
    }
    for r in &tail.rows {
        let _ = write!(
            out,
            "\n[[rows]]\ninput = {}\noutput = {}\nc = {}\n",
            name(&set.inputs[r.input].name),
            name(&set.outputs[r.output].name),
            numbers(&r.c)
        );
    }
    out
}

/// Reads `tail.toml` (`text`, from `path`) for `set` (its channels and pairs
/// already read from the manifest), checking everything the module doc lists.
pub fn read(path: &Path, text: &str, set: &SignatureSet) -> Result<ModalTail, IoError> {
    let err = |message: String| IoError::Data { path: path.to_path_buf(), message };
    let f: TailFile =
        toml::from_str(text).map_err(|e| err(convo_budget::TomlError::new(e, text).to_string()))?;
    let (n, m) = (f.states, set.inputs.len());
    let fix = "correct it, or restore the set (or build it again)";
    // Sizes first, against what the file holds, before anything is allocated from `states`.
    if f.a.len() != n {
        return Err(err(format!("key `a` has {} rows but `states` = {n} needs {n}; {fix}", f.a.len())));
    }
    if let Some((q, r)) = f.a.iter().enumerate().find(|(_, r)| r.len() != n) {
        return Err(err(format!("key `a[{q}]` has {} numbers but `states` = {n}; {fix}", r.len())));
    }
    let count = (n as u64)
        .checked_mul(n as u64 + m as u64 + f.rows.len() as u64)
        .ok_or_else(|| err(format!("key `states` = {n} is more than convo can hold; {fix}")))?;
    convo_budget::bytes("the modal tail", convo_budget::Resource::Memory, count, 8)
        .map_err(|e| err(format!("key `states` = {n}: {e}")))?;
    let finite = |key: String, v: &[f64]| match v.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(err(format!(
            "key `{key}[{k}]` = {} is not finite; every number of the tail must be; {fix}",
            v[k]
        ))),
        None => Ok(()),
    };
    for (q, r) in f.a.iter().enumerate() {
        finite(format!("a[{q}]"), r)?;
    }
    let mut b = vec![0.0; n * m];
    let mut given = vec![false; m];
    for (k, col) in f.b.iter().enumerate() {
        let Some(j) = set.input_index(&col.input) else {
            return Err(err(format!(
                "key `b[{k}].input` = {:?} is not an input of the set (its inputs: {}); {fix}",
                col.input,
                set.inputs.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
            )));
        };
        if std::mem::replace(&mut given[j], true) {
            return Err(err(format!(
                "key `b[{k}]`: input {:?} has a column already; give each input one",
                col.input
            )));
        }
        if col.column.len() != n {
            return Err(err(format!(
                "key `b[{k}].column` has {} numbers but `states` = {n}; {fix}",
                col.column.len()
            )));
        }
        finite(format!("b[{k}].column"), &col.column)?;
        for (q, v) in col.column.iter().enumerate() {
            b[q * m + j] = *v;
        }
    }
    if let Some(j) = given.iter().position(|g| !g) {
        return Err(err(format!(
            "no `[[b]]` entry for input {:?}: every input of the set has its column of b (zeros if it drives no slow mode); {fix}",
            set.inputs[j].name
        )));
    }
    let mut rows = Vec::with_capacity(f.rows.len());
    for (k, r) in f.rows.iter().enumerate() {
        let (Some(input), Some(output)) = (set.input_index(&r.input), set.output_index(&r.output)) else {
            let (key, what, value) = match set.input_index(&r.input) {
                None => ("input", "an input", &r.input),
                Some(_) => ("output", "an output", &r.output),
            };
            return Err(err(format!("key `rows[{k}].{key}` = {value:?} is not {what} of the set; {fix}")));
        };
        if set.signatures.iter().all(|s| (s.input, s.output) != (input, output)) {
            return Err(err(format!(
                "key `rows[{k}]`: pair {}->{} is not among the `[[pairs]]` of manifest.toml; a pair with a tail keeps its FIR head there — add the pair or remove the row",
                r.input, r.output
            )));
        }
        if rows.iter().any(|x: &TailRow| (x.input, x.output) == (input, output)) {
            return Err(err(format!(
                "key `rows[{k}]`: pair {}->{} has a row already; keep one row per pair",
                r.input, r.output
            )));
        }
        if r.c.len() != n {
            return Err(err(format!(
                "key `rows[{k}].c` has {} numbers but `states` = {n}; {fix}",
                r.c.len()
            )));
        }
        finite(format!("rows[{k}].c"), &r.c)?;
        rows.push(TailRow { input, output, c: r.c.clone() });
    }
    let tail = ModalTail { n_states: n, a: f.a.concat(), b, rows };
    let horizon = set.provenance.max_length_s.unwrap_or(600.0);
    if let Some(why) = crate::tail::unstable(&tail, set.dt, horizon) {
        return Err(err(format!("key `a`: {why}")));
    }
    Ok(tail)
}
