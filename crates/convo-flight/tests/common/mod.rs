//! Helpers shared by the flight-loop tests: sets made from physical kernels,
//! a small deterministic random source, an independent convolution sum, and
//! a reader for the recording.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::Path;

use convo_signatures::{Channel, Provenance, Signature, SignatureSet};

/// A tiny linear congruential generator (deterministic, no dependency).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [-1, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// One pair's *physical* kernel `w` (the step-response increments): for an
/// output of order 0 it is zero after its last tap; for order 1 it stays at
/// its last value forever (an integrator).
#[derive(Clone, Debug)]
pub struct PhysicalPair {
    pub input: usize,
    pub output: usize,
    pub w: Vec<f64>,
}

/// The physical kernel at lag `k`.
pub fn w_at(pair: &PhysicalPair, order: u8, k: usize) -> f64 {
    match (order, pair.w.get(k)) {
        (_, Some(&v)) => v,
        (0, None) => 0.0,
        (_, None) => *pair.w.last().unwrap(),
    }
}

/// A set with named channels whose stored taps are the `order`-th difference
/// of the physical kernels (order 0 or 1).
pub fn make_set(
    name: &str,
    inputs: &[&str],
    outputs: &[&str],
    orders: &[u8],
    pairs: &[PhysicalPair],
    dt: f64,
) -> SignatureSet {
    let signatures = pairs
        .iter()
        .map(|p| {
            let taps = match orders[p.output] {
                0 => p.w.clone(),
                1 => (0..p.w.len()).map(|k| if k == 0 { p.w[0] } else { p.w[k] - p.w[k - 1] }).collect(),
                r => panic!("test sets use orders 0 and 1, not {r}"),
            };
            Signature { input: p.input, output: p.output, taps }
        })
        .collect();
    SignatureSet {
        name: name.into(),
        dt,
        inputs: inputs.iter().map(|n| Channel::new(*n, "1")).collect(),
        outputs: outputs.iter().map(|n| Channel::new(*n, "1")).collect(),
        output_order: orders.to_vec(),
        signatures,
        provenance: Provenance::default(),
        tail: None,
    }
}

/// Random physical kernels for every pair of an `m × p` set (lengths vary).
pub fn random_pairs(rng: &mut Lcg, m: usize, p: usize, max_len: usize) -> Vec<PhysicalPair> {
    let mut pairs = Vec::new();
    for output in 0..p {
        for input in 0..m {
            let len = 1 + ((rng.next().abs() * max_len as f64) as usize).min(max_len - 1);
            let w = (0..len).map(|k| rng.next() * (-(k as f64) / len as f64).exp()).collect();
            pairs.push(PhysicalPair { input, output, w });
        }
    }
    pairs
}

/// Output `i` at cycle `n` of the plain convolution sum `Σ_K F_K w[n−K]`,
/// with the kernels of `pairs_at(K)` for the input of cycle `K` (so a switch
/// is expressed by which kernels each past input went through).
pub fn convolve<'a>(
    inputs: &[Vec<f64>],
    orders: &[u8],
    pairs_at: impl Fn(usize) -> &'a [PhysicalPair],
    n: usize,
    i: usize,
) -> f64 {
    let mut g = 0.0;
    for (k, f) in inputs.iter().enumerate().take(n + 1) {
        for pair in pairs_at(k).iter().filter(|p| p.output == i) {
            g += f[pair.input] * w_at(pair, orders[i], n - k);
        }
    }
    g
}

/// Writes a script CSV (`t`, then the input names).
pub fn write_script(path: &Path, names: &[&str], dt: f64, inputs: &[Vec<f64>]) {
    let mut s = format!("t,{}\n", names.join(","));
    for (n, row) in inputs.iter().enumerate() {
        s.push_str(&format!("{}", n as f64 * dt));
        for v in row {
            s.push_str(&format!(",{v}"));
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

/// A recording read back: metadata, trailer comments, columns by name.
pub struct Recording {
    pub meta: Vec<String>,
    pub trailer: Vec<String>,
    pub columns: HashMap<String, Vec<f64>>,
    pub names: Vec<String>,
}

impl Recording {
    pub fn read(path: &Path) -> Recording {
        let text = std::fs::read_to_string(path).unwrap();
        let mut meta = Vec::new();
        let mut trailer = Vec::new();
        let mut names: Vec<String> = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for line in text.lines() {
            if let Some(c) = line.strip_prefix("# ") {
                if names.is_empty() {
                    meta.push(c.to_string())
                } else {
                    trailer.push(c.to_string())
                }
            } else if names.is_empty() {
                names = line.split(',').map(String::from).collect();
            } else {
                rows.push(line.split(',').map(|v| v.parse::<f64>().unwrap()).collect());
            }
        }
        let mut columns = HashMap::new();
        for (c, name) in names.iter().enumerate() {
            columns.insert(name.clone(), rows.iter().map(|r| r[c]).collect());
        }
        Recording { meta, trailer, columns, names }
    }

    pub fn col(&self, name: &str) -> &[f64] {
        self.columns.get(name).unwrap_or_else(|| panic!("no column {name} in {:?}", self.names))
    }
}

/// Gives output `ch` the kinematic role `role` and that role's unit in the
/// stage's own units (rad, rad/s, ft, ft/s, ft/s^2), so no conversion applies.
#[allow(dead_code)]
pub fn give_role(ch: &mut Channel, role: &str) {
    ch.role = Some(role.into());
    ch.unit = match role {
        "phi" | "theta" | "psi" => "rad",
        "p" | "q" | "r" => "rad/s",
        "u" | "v" | "w" => "ft/s",
        "udot" | "vdot" | "wdot" => "ft/s^2",
        _ => "ft",
    }
    .into();
}
