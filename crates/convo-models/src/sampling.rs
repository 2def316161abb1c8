//! Exact sampling of step responses: zero-order hold through the matrix
//! exponential, no numerical integration.
//!
//! For a held input over a step `h` the state moves as
//!
//! ```text
//! x(t + h) = Φ(h) x(t) + Γ(h) u,    [Φ Γ; 0 I] = exp([A B; 0 0]·h)
//! ```
//!
//! (one `expm` of the augmented matrix, Padé with scaling and squaring). The
//! step response of input `j` on the cycle grid is then, from `x₀ = 0`,
//!
//! ```text
//! x_{k+1} = Φ x_k + Γ e_j,    H((k+1)·dt) = C x_{k+1} + D e_j
//! ```
//!
//! A pure delay `τ = (d + f)·dt` (`d` whole cycles, `0 ≤ f < 1`) is exact on
//! the same grid: `step[k] = H((k+1)·dt − τ)`, zero while `(k+1)·dt ≤ τ`
//! (the input is held over the cycle that ends at the sample, so a delayed
//! step arriving exactly at a sample time is not yet seen there). The first
//! non-zero sample is at the off-grid time `(1 − f)·dt` after the delayed
//! step, which takes one extra `expm` at that offset; the rest follow with the
//! full-cycle `Φ, Γ`. Delays within `1e-9·dt` of a whole number of cycles are
//! taken as that whole number.

use nalgebra::DMatrix;

/// `(Φ(h), Γ(h))` for `ẋ = A x + B u` with `u` held over `h`.
pub(crate) fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    if n == 0 {
        return (DMatrix::zeros(0, 0), DMatrix::zeros(0, m));
    }
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = aug.exp();
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned())
}

/// A delay split into whole cycles and the fraction of a cycle.
pub(crate) fn split_delay(delay_s: f64, dt: f64) -> (usize, f64) {
    let cycles = delay_s / dt;
    let whole = cycles.floor();
    let frac = cycles - whole;
    if frac < 1e-9 {
        (whole as usize, 0.0)
    } else if frac > 1.0 - 1e-9 {
        (whole as usize + 1, 0.0)
    } else {
        (whole as usize, frac)
    }
}

/// A model ready to sample: `ẋ = A x + B u, y = C x + D u` at cycle `dt`.
pub(crate) struct Sampler<'a> {
    a: &'a DMatrix<f64>,
    b: &'a DMatrix<f64>,
    c: &'a DMatrix<f64>,
    d: &'a DMatrix<f64>,
    dt: f64,
    phi: DMatrix<f64>,
    gamma: DMatrix<f64>,
}

impl<'a> Sampler<'a> {
    pub(crate) fn new(
        a: &'a DMatrix<f64>,
        b: &'a DMatrix<f64>,
        c: &'a DMatrix<f64>,
        d: &'a DMatrix<f64>,
        dt: f64,
    ) -> Sampler<'a> {
        let (phi, gamma) = zoh(a, b, dt);
        Sampler { a, b, c, d, dt, phi, gamma }
    }

    /// The one-cycle transition `Φ`.
    pub(crate) fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }

    /// `(K₀, δ)` of input `j` behind `delay_s`: from cycle `K₀ = d + 1` on the
    /// state increment of the step response is `Φ^(k−K₀)·δ`, `δ = X_{K₀} −
    /// X_{K₀−1}` (`X` the state at the samples of [`Sampler::step_responses`];
    /// `δ = Φ·Γ e_j` without a delay), so the kernel is `w[k] = C·Φ^(k−K₀)·δ`.
    pub(crate) fn first_increment(&self, j: usize, delay_s: f64) -> (usize, Vec<f64>) {
        let (whole, frac) = split_delay(delay_s, self.dt);
        let first: DMatrix<f64> = if frac == 0.0 {
            self.gamma.columns(j, 1).into_owned()
        } else {
            zoh(self.a, &self.b.columns(j, 1).into_owned(), (1.0 - frac) * self.dt).1
        };
        let delta = &self.phi * &first + self.gamma.columns(j, 1) - &first;
        (whole + 1, delta.iter().copied().collect())
    }

    /// Kernels (order 0) of input `j` into the outputs `rows`, `n` taps each:
    /// `w[k] = s[k] − s[k−1]` of [`Sampler::step_responses`] up to `K₀`, then
    /// `w[k] = C·δ_k`, `δ_{k+1} = Φ·δ_k` ([`Sampler::first_increment`]): the
    /// increments are propagated themselves, not differenced from a step
    /// response whose rounding grows with its size (a heading or an altitude
    /// over minutes would bury the taps of a small rate in it).
    /// `reach[s]` is raised to the largest `|δ_k[s]|` seen (the size of each
    /// state's increments, for scaling the state).
    pub(crate) fn kernels(
        &self,
        j: usize,
        rows: &[usize],
        n: usize,
        delay_s: f64,
        reach: &mut [f64],
    ) -> Vec<Vec<f64>> {
        let (k0, mut delta) = self.first_increment(j, delay_s);
        let lead = self.step_responses(j, rows, n.min(k0 + 1), delay_s);
        let ns = self.a.nrows();
        let phi = self.phi.as_slice(); // column-major
        let c: Vec<Vec<f64>> = rows.iter().map(|&i| self.c.row(i).iter().copied().collect()).collect();
        let mut out: Vec<Vec<f64>> = lead
            .iter()
            .map(|s| {
                let mut w = Vec::with_capacity(n);
                let mut prev = 0.0;
                for &x in s {
                    w.push(x - prev);
                    prev = x;
                }
                w
            })
            .collect();
        let mut next = vec![0.0; ns];
        for _ in k0 + 1..n {
            next.iter_mut().for_each(|v| *v = 0.0);
            for (col, &d) in delta.iter().enumerate() {
                if d != 0.0 {
                    for (nr, p) in next.iter_mut().zip(&phi[col * ns..(col + 1) * ns]) {
                        *nr += p * d;
                    }
                }
            }
            std::mem::swap(&mut delta, &mut next);
            reach.iter_mut().zip(&delta).for_each(|(r, d)| *r = r.max(d.abs()));
            for (w, ci) in out.iter_mut().zip(&c) {
                w.push(ci.iter().zip(&delta).map(|(a, b)| a * b).sum());
            }
        }
        out
    }

    /// Step responses of input `j` into the outputs `rows`, `n` samples
    /// each, `step[k] = H((k+1)·dt − delay)`.
    pub(crate) fn step_responses(&self, j: usize, rows: &[usize], n: usize, delay_s: f64) -> Vec<Vec<f64>> {
        let (whole, frac) = split_delay(delay_s, self.dt);
        let first: Vec<f64> = if frac == 0.0 {
            self.gamma.column(j).iter().copied().collect()
        } else {
            zoh(self.a, &self.b.columns(j, 1).into_owned(), (1.0 - frac) * self.dt)
                .1
                .iter()
                .copied()
                .collect()
        };
        let ns = self.a.nrows();
        let phi = self.phi.as_slice(); // column-major
        let gamma: Vec<f64> = self.gamma.column(j).iter().copied().collect();
        let mut out: Vec<Vec<f64>> = rows.iter().map(|_| Vec::with_capacity(n)).collect();
        let mut x = vec![0.0; ns];
        let mut next = vec![0.0; ns];
        for k in 0..n {
            if k < whole {
                out.iter_mut().for_each(|o| o.push(0.0));
                continue;
            }
            if k == whole {
                x.copy_from_slice(&first);
            } else {
                next.copy_from_slice(&gamma);
                for (col, &xc) in x.iter().enumerate() {
                    if xc != 0.0 {
                        for (nr, p) in next.iter_mut().zip(&phi[col * ns..(col + 1) * ns]) {
                            *nr += p * xc;
                        }
                    }
                }
                std::mem::swap(&mut x, &mut next);
            }
            for (o, &i) in out.iter_mut().zip(rows) {
                let y: f64 = (0..ns).map(|s| self.c[(i, s)] * x[s]).sum::<f64>() + self.d[(i, j)];
                o.push(y);
            }
        }
        out
    }
}

/// Which (output, input) pairs have a step response that is not identically
/// zero: `D_ij ≠ 0` or some Markov parameter `C_i A^k b_j ≠ 0`, `k < n`
/// (Cayley–Hamilton), computed in the model's own coordinates so that
/// structural zeros stay exact zeros. `present[i][j]`.
pub(crate) fn present_pairs(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Vec<Vec<bool>> {
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    let mut present = vec![vec![false; m]; p];
    for j in 0..m {
        let mut v = b.column(j).into_owned();
        for _ in 0..n {
            let y = c * &v;
            for i in 0..p {
                present[i][j] |= y[i] != 0.0;
            }
            v = a * v;
            let scale = v.amax();
            if scale == 0.0 {
                break;
            }
            v /= scale; // keeps exact zeros, avoids overflow
        }
        for (i, row) in present.iter_mut().enumerate() {
            row[j] |= d[(i, j)] != 0.0;
        }
    }
    present
}
