//! Stability derivatives → state space → set.
//!
//! The case is the Navion (North American L-17 / Ryan Navion, sea level,
//! U0 = 176 ft/s) with the dimensional derivatives tabulated in R. C. Nelson,
//! *Flight Stability and Automatic Control*, 2nd ed., McGraw-Hill 1998 (after
//! Teper, STI TR-176-1, 1969). The library's eigenvalues are checked three ways:
//!
//! (a) against the roots of the characteristic polynomial of Nelson's matrix,
//!     written out by hand below, found by Faddeev–LeVerrier and Durand–Kerner
//!     (within 1e-9) — this is the exact check of the library's assembly;
//! (b) against the classical mode approximations, computed here from the same
//!     derivatives (short period ω² ≈ Z_w M_q − U0 M_w; phugoid by
//!     residualising w, q, and Lanchester's ω ≈ √2·g/U0; roll ≈ L_p; spiral
//!     ≈ −E/D of the lateral quartic and stable since L_β N_r > N_β L_r; Dutch
//!     roll from the β–r approximation), each within the accuracy such an
//!     approximation has for a light aircraft — an independent check of
//!     physical plausibility, and of the values in (c);
//! (c) against the roots quoted for Nelson's Examples 4.2 / 5.2 (short period
//!     −2.51 ± 2.59i, phugoid −0.017 ± 0.213i; roll −8.435, Dutch roll
//!     −0.487 ± 2.335i, spiral −0.0088, all 1/s), within 1 %. These figures
//!     were written from memory of the book and are NOT verified against it;
//!     (b) shows they are consistent with the derivatives, nothing more.

#![allow(clippy::needless_range_loop)] // matrix code reads best with indices

mod common;
use common::*;
use convo_models::{build_model, parse_model, BuildOptions, Format, Model};
use nalgebra::{Complex, DMatrix};

const G: f64 = 32.2;
const U0: f64 = 176.0;
// Longitudinal (Nelson Table 4.x, Navion): X_u, X_w, Z_u, Z_w (1/s), M_u = 0,
// M_w = M_α/U0, M_ẇ = M_α̇/U0, M_q.
const XU: f64 = -0.045;
const XW: f64 = 0.036;
const ZU: f64 = -0.369;
const ZW: f64 = -2.02;
const MW: f64 = -0.05;
const MWD: f64 = -0.0051;
const MQ: f64 = -2.05;
// Lateral: Y_β (ft/s²), L_β, N_β (1/s²), L_p, L_r, N_p, N_r (1/s).
const YB: f64 = -45.72;
const LB: f64 = -15.98;
const LP: f64 = -8.4;
const LR: f64 = 2.19;
const NB: f64 = 4.49;
const NP: f64 = -0.35;
const NR: f64 = -0.76;
// Control derivatives: illustrative magnitudes (they do not enter the roots).
const ZDE: f64 = -28.17;
const MDE: f64 = -11.87;
const LDA: f64 = -28.98;
const NDA: f64 = -0.224;
const YDR: f64 = 12.1;
const LDR: f64 = 2.55;
const NDR: f64 = -4.6;

fn navion_toml(gusts: &str) -> String {
    format!(
        r#"
name = "Navion"
description = "Nelson (1998) Navion, sea level, 176 ft/s"
axes = "stability"
gusts = {gusts}

[trim]
speed = {U0}
g = {G}

[longitudinal]
x_u = {XU}
x_w = {XW}
z_u = {ZU}
z_w = {ZW}
m_u = 0.0
m_w = {MW}
m_wdot = {MWD}
m_q = {MQ}

[lateral]
y_beta = {YB}
l_beta = {LB}
l_p = {LP}
l_r = {LR}
n_beta = {NB}
n_p = {NP}
n_r = {NR}

[[controls]]
name = "elevator"
z = {ZDE}
m = {MDE}

[[controls]]
name = "aileron"
l = {LDA}
n = {NDA}

[[controls]]
name = "rudder"
y = {YDR}
l = {LDR}
n = {NDR}
"#
    )
}

/// Nelson's longitudinal matrix (states u, w, q, θ), written out by hand.
fn nelson_longitudinal() -> Mat {
    vec![
        vec![XU, XW, 0.0, -G],
        vec![ZU, ZW, U0, 0.0],
        vec![MWD * ZU, MW + MWD * ZW, MQ + MWD * U0, 0.0],
        vec![0.0, 0.0, 1.0, 0.0],
    ]
}

/// Nelson's lateral matrix (states v, p, r, φ) plus the heading ψ̇ = r.
fn nelson_lateral() -> Mat {
    vec![
        vec![YB / U0, 0.0, -U0, G, 0.0],
        vec![LB / U0, LP, LR, 0.0, 0.0],
        vec![NB / U0, NP, NR, 0.0, 0.0],
        vec![0.0, 1.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, 1.0, 0.0, 0.0],
    ]
}

fn navion() -> convo_models::StateSpace {
    let Model::Derivatives(m) = parse_model(&navion_toml("[]"), Format::Toml, "navion.toml").unwrap() else {
        panic!("not read as derivatives")
    };
    m.to_state_space().unwrap()
}

fn eigenvalues(a: DMatrix<f64>) -> Vec<Complex<f64>> {
    a.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn navion_eigenvalues_match_the_characteristic_polynomial_and_the_published_roots() {
    let ss = navion();
    assert_eq!(ss.states, ["u", "w", "q", "theta", "v", "p", "r", "phi", "psi"]);
    let long = eigenvalues(ss.a.view((0, 0), (4, 4)).into_owned());
    let lat = eigenvalues(ss.a.view((4, 4), (5, 5)).into_owned());
    // The coupling blocks are zero: the two axes are decoupled.
    assert_eq!(
        ss.a.view((0, 4), (4, 5))
            .iter()
            .chain(ss.a.view((4, 0), (5, 4)).iter())
            .map(|v| v.abs())
            .sum::<f64>(),
        0.0
    );
    // (a) roots of Nelson's characteristic polynomials.
    let long_roots = polynomial_roots(&faddeev_leverrier(&nelson_longitudinal()).0);
    let lat_roots = polynomial_roots(&faddeev_leverrier(&nelson_lateral()).0);
    assert_same_roots(&long, &long_roots, 1e-9, 1e-12);
    assert_same_roots(&lat, &lat_roots, 1e-9, 1e-12);
    // (c) the quoted roots (short period, phugoid; roll, Dutch roll, spiral, heading), from
    // memory of Nelson's examples, unverified (module doc).
    let c = Complex::new;
    let published_long = [c(-2.51, 2.59), c(-2.51, -2.59), c(-0.017, 0.213), c(-0.017, -0.213)];
    let published_lat = [c(-8.435, 0.0), c(-0.487, 2.335), c(-0.487, -2.335), c(-0.0088, 0.0), c(0.0, 0.0)];
    assert_same_roots(&long, &published_long, 0.01, 1e-9);
    assert_same_roots(&lat, &published_lat, 0.01, 1e-9);
}

/// The nearest eigenvalue of `roots` to `want`.
fn nearest(roots: &[Complex<f64>], want: Complex<f64>) -> Complex<f64> {
    *roots.iter().min_by(|a, b| (*a - want).norm().total_cmp(&(*b - want).norm())).unwrap()
}

/// The roots of `λ² + b λ + c` with `b² < 4c` (the upper one).
fn complex_root(b: f64, c: f64) -> Complex<f64> {
    Complex::new(-b / 2.0, (c - b * b / 4.0).sqrt())
}

/// (b) of the module doc: the library's modes against the textbook
/// approximations, computed from the derivatives alone. Tolerances are the
/// known accuracy of each approximation for this class of aircraft, not fits.
#[test]
fn navion_modes_agree_with_the_classical_approximations() {
    let ss = navion();
    let long = eigenvalues(ss.a.view((0, 0), (4, 4)).into_owned());
    let lat = eigenvalues(ss.a.view((4, 4), (5, 5)).into_owned());
    let close = |got: f64, want: f64, rel: f64, what: &str| {
        assert!((got - want).abs() <= rel * want.abs(), "{what}: {got} vs the approximation {want} (±{rel})");
    };

    // Short period (w, q with u = 0, θ free): λ² − (Z_w + M_q + U0 M_ẇ) λ + (Z_w M_q − U0 M_w) = 0.
    let sp = complex_root(-(ZW + MQ + U0 * MWD), ZW * MQ - U0 * MW);
    let got = nearest(&long, sp);
    close(got.norm(), (ZW * MQ - U0 * MW).sqrt(), 0.01, "short-period frequency");
    close(got.re, sp.re, 0.01, "short-period decay rate");

    // Phugoid, residualised: ẇ = q̇ = 0 solved for w and q in terms of u (M_u = 0):
    // 0 = Z_u u + Z_w w + U0 q and 0 = M_ẇ Z_u u + (M_w + M_ẇ Z_w) w + (M_q + M_ẇ U0) q.
    let (mw1, mq1) = (MW + MWD * ZW, MQ + MWD * U0); // the q row's w and q terms
    let mu1 = MWD * ZU; // and its u term
                        // Solve [ZW U0; mw1 mq1] [w q]ᵀ = −[ZU; mu1] u.
    let det = ZW * mq1 - U0 * mw1;
    let wu = -(ZU * mq1 - U0 * mu1) / det;
    // Reduced: u̇ = (X_u + X_w·w_u) u − g θ, θ̇ = q_u u with q_u = −(ZU + ZW·w_u)/U0.
    let qu = -(ZU + ZW * wu) / U0;
    let (a11, a12, a21) = (XU + XW * wu, -G, qu);
    let ph = complex_root(-a11, -a12 * a21);
    let got = nearest(&long, ph);
    close(got.norm(), ph.norm(), 0.02, "phugoid frequency (residualised)");
    close(got.re, ph.re, 0.5, "phugoid decay rate (residualised)");
    // Lanchester: ω ≈ √2·g/U0 — a crude estimate (about 20 % high for the Navion).
    close(got.norm(), 2f64.sqrt() * G / U0, 0.25, "phugoid frequency (Lanchester)");
    assert!(got.re < 0.0 && got.re > -0.1, "lightly damped phugoid: {got}");

    // Roll subsidence ≈ L_p.
    close(nearest(&lat, Complex::new(LP, 0.0)).re, LP, 0.01, "roll mode");
    // Spiral: the small root of the lateral quartic (v, p, r, φ) ≈ −E/D; stable because
    // L_β N_r − N_β L_r > 0.
    let (quartic, _) = faddeev_leverrier(&nelson_lateral()[..4].iter().map(|r| r[..4].to_vec()).collect());
    let (d, e) = (quartic[quartic.len() - 2], quartic[quartic.len() - 1]);
    // E = (g/U0)(L_β N_r − N_β L_r) for these derivatives (Y_p = Y_r = 0).
    assert!((e - G / U0 * (LB * NR - NB * LR)).abs() <= 1e-12 * e.abs(), "E = {e}");
    assert!(e > 0.0 && d > 0.0, "spirally stable by the derivatives: E = {e}, D = {d}");
    let spiral = -e / d;
    let got = nearest(&lat, Complex::new(spiral, 0.0));
    close(got.re, spiral, 0.02, "spiral mode");
    assert!(got.im == 0.0 && got.re < 0.0, "spiral {got}");
    // Dutch roll, β–r approximation: λ² − (Y_β/U0 + N_r) λ + (N_β + Y_β N_r / U0) = 0.
    let dr = complex_root(-(YB / U0 + NR), NB + YB * NR / U0);
    let got = nearest(&lat, dr);
    close(got.norm(), dr.norm(), 0.12, "Dutch-roll frequency");
    close(got.re, dr.re, 0.1, "Dutch-roll decay rate");
}

/// The set from the derivative file, run through the engine, matches the
/// reference recursion of Nelson's hand-written matrices (with B written out
/// by hand too), gusts included.
#[test]
fn the_navion_set_reproduces_the_hand_written_equations() {
    let model = parse_model(&navion_toml(r#"["u_g", "w_g", "v_g"]"#), Format::Toml, "navion.toml").unwrap();
    let opts = BuildOptions { dt: Some(0.05), tol: 1e-12, ..BuildOptions::default() };
    let built = build_model(&model, &opts).unwrap();
    let set = &built.set;
    let names: Vec<&str> = set.inputs.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["elevator", "aileron", "rudder", "u_g", "w_g", "v_g"]);
    assert_eq!(set.inputs[4].role.as_deref(), Some("w_g"));
    assert_eq!(set.outputs[0].trim, U0);
    let psi = set.output_index("psi").unwrap();
    // The heading integrator is a pole at one of the modal tail: every output of order 0, no warning.
    assert_eq!(set.output_order[psi], 0, "a set with a tail is of order 0");
    let tail = set.tail.as_ref().expect("a modal tail");
    assert!(tail.rows.iter().any(|r| r.output == psi), "the heading reads the tail");
    assert!(built.warnings.is_empty(), "{:?}", built.warnings);
    assert!(set.provenance.source.contains("stability-derivative model navion.toml"));
    // Hand-written reference: A from Nelson; B columns elevator, aileron,
    // rudder, u_g = −(u column), w_g = −(w column), v_g = −(v column) of the
    // aerodynamic rows, with the M_ẇ·ẇ term carried into the q row.
    let mut a = zeros(9, 9);
    let (al, at) = (nelson_longitudinal(), nelson_lateral());
    for i in 0..4 {
        a[i][..4].copy_from_slice(&al[i]);
    }
    for i in 0..5 {
        a[4 + i][4..].copy_from_slice(&at[i]);
    }
    let mut b = zeros(9, 6);
    let long_col = |x: f64, z: f64, m: f64| [x, z, m + MWD * z];
    for (j, col) in [(0, long_col(0.0, ZDE, MDE)), (3, long_col(-XU, -ZU, 0.0)), (4, long_col(-XW, -ZW, -MW))]
    {
        for r in 0..3 {
            b[r][j] = col[r];
        }
    }
    for (j, col) in [(1, [0.0, LDA, NDA]), (2, [YDR, LDR, NDR]), (5, [-YB / U0, -LB / U0, -NB / U0])] {
        for r in 0..3 {
            b[4 + r][j] = col[r];
        }
    }
    let plant = Plant { a, b, c: eye(9), d: zeros(9, 6) };
    let mut rng = Rng::new(8);
    let u: Vec<Vec<f64>> =
        held_inputs(&mut rng, 6, 400).into_iter().map(|v| v.iter().map(|x| 0.05 * x).collect()).collect();
    let errs = relative_errors(&run_engine(set, &u), &plant.simulate(0.05, &u));
    assert!(errs.iter().all(|e| *e < 1e-9), "{errs:?}");
}

/// The library's A and B satisfy the textbook equations (module doc of
/// `derivatives`) term by term, for arbitrary values of every derivative,
/// body axes with W0 ≠ 0, θ0 ≠ 0, Z_ẇ, Z_q, X_q and unprimed L, N with I_xz.
#[test]
fn general_derivatives_satisfy_the_small_perturbation_equations() {
    let mut rng = Rng::new(12);
    let mut r = || rng.uniform(-1.0, 1.0);
    let (u0, w0, th, g): (f64, f64, f64, f64) = (300.0, 12.0, 0.12, 32.174);
    let d: Vec<f64> = (0..22).map(|_| r()).collect();
    let (xu, xw, xq, zu, zw, zwd, zq, mu, mw, mwd, mq) =
        (d[0], d[1], d[2], d[3], d[4], 0.1 * d[5], d[6], d[7], d[8], 0.01 * d[9], d[10]);
    let (yv, yp, yr, lv, lp, lr, nv, np, nr) =
        (d[11], d[12], d[13], d[14], d[15], d[16], d[17], d[18], d[19]);
    let (ix, iz, ixz) = (1200.0, 3500.0, 150.0 * d[20]);
    let (cx, cz, cm, cy, cl, cn) = (r(), r(), r(), r(), r(), r());
    let text = format!(
        r#"name = "general"
axes = "body"
gusts = ["u_g", "v_g", "w_g"]
[trim]
speed = {u0}
w0 = {w0}
theta = {th}
g = {g}
[longitudinal]
x_u = {xu}
x_w = {xw}
x_q = {xq}
z_u = {zu}
z_w = {zw}
z_wdot = {zwd}
z_q = {zq}
m_u = {mu}
m_w = {mw}
m_wdot = {mwd}
m_q = {mq}
[lateral]
y_v = {yv}
y_p = {yp}
y_r = {yr}
l_v = {lv}
l_p = {lp}
l_r = {lr}
n_v = {nv}
n_p = {np}
n_r = {nr}
inertia = {{ i_x = {ix}, i_z = {iz}, i_xz = {ixz} }}
[[controls]]
name = "all"
x = {cx}
z = {cz}
m = {cm}
y = {cy}
l = {cl}
n = {cn}
"#
    );
    let Model::Derivatives(m) = parse_model(&text, Format::Toml, "g.toml").unwrap() else { panic!() };
    let ss = m.to_state_space().unwrap();
    for trial in 0..5 {
        let x: Vec<f64> = (0..9).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let inp: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let xd: Vec<f64> = (0..9)
            .map(|i| {
                (0..9).map(|j| ss.a[(i, j)] * x[j]).sum::<f64>()
                    + (0..4).map(|j| ss.b[(i, j)] * inp[j]).sum::<f64>()
            })
            .collect();
        let [u, w, q, t, v, p, rr, phi, _] = x[..] else { panic!() };
        let [de, ug, vg, wg] = inp[..] else { panic!() };
        let (ua, wa, va) = (u - ug, w - wg, v - vg);
        let residuals = [
            xd[0] - (xu * ua + xw * wa + (xq - w0) * q - g * th.cos() * t + cx * de),
            (1.0 - zwd) * xd[1] - (zu * ua + zw * wa + (zq + u0) * q - g * th.sin() * t + cz * de),
            xd[2] - mwd * xd[1] - (mu * ua + mw * wa + mq * q + cm * de),
            xd[3] - q,
            xd[4] - (yv * va + (yp + w0) * p + (yr - u0) * rr + g * th.cos() * phi + cy * de),
            xd[5] - ixz / ix * xd[6] - (lv * va + lp * p + lr * rr + cl * de),
            xd[6] - ixz / iz * xd[5] - (nv * va + np * p + nr * rr + cn * de),
            xd[7] - p - th.tan() * rr,
            xd[8] - rr / th.cos(),
        ];
        for (k, res) in residuals.iter().enumerate() {
            assert!(res.abs() < 1e-11 * (1.0 + u0), "trial {trial}: equation {k} residual {res:.3e}");
        }
    }
}

fn deriv_err(text: &str) -> String {
    parse_model(text, Format::Toml, "d.toml").expect_err("must fail").to_string()
}

#[test]
fn bad_derivative_files_are_named() {
    let base = navion_toml("[]");
    let msg = deriv_err(&base.replace("l_beta = -15.98", "l_beta = -15.98\nl_v = -0.09"));
    assert!(msg.contains("both `l_v` and `l_beta`"), "{msg}");
    let msg = deriv_err(&base.replace("n_r = -0.76", "n_r = -0.76\nn_rr = 1.0"));
    assert!(msg.contains("d.toml: line") && msg.contains("unknown field `n_rr`"), "{msg}");
    let msg = deriv_err(&base.replace("speed = 176", "speed = -176"));
    assert!(msg.contains("trim speed U0 > 0"), "{msg}");
    let msg = deriv_err(&base.replace("m_q = -2.05", "m_q = nan"));
    assert!(msg.contains("[longitudinal] m_q is NaN"), "{msg}");
    let msg = deriv_err(&base.replace("axes = \"stability\"", "axes = \"wind\""));
    assert!(msg.contains("\"stability\" or \"body\""), "{msg}");
    let no_lateral: String = {
        let start = base.find("[lateral]").unwrap();
        let end = base.find("[[controls]]").unwrap();
        format!("{}{}", &base[..start], &base[end..])
    };
    let msg = deriv_err(&no_lateral);
    assert!(msg.contains("control `aileron` gives `l` but the model has no [lateral] table"), "{msg}");
    let msg = deriv_err(&base.replace("gusts = []", "gusts = [\"q_g\"]"));
    assert!(msg.contains("gust `q_g` is not one of u_g, v_g, w_g"), "{msg}");
}
