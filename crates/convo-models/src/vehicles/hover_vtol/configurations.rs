//! The 13 configurations of `convo demo`.

use super::params::{AttitudeAxisParams, HoverVtolParams};

/// The 13 configurations of `convo demo`: the baseline and four variations
/// each of the onset, the magnitude and the duration of the adverse lateral
/// velocity, all through the model's parameters.
///
/// Each family moves one physical parameter; where a second one is named it
/// was re-solved (Newton iteration on the step response, then rounded) to
/// hold the other features at the baseline's.
///
/// | configuration | changes (lateral axis) | onset t½ (s) | peak (ft/s per in) | t(v̇ > 0) (s) | duration (s) | peak v̇ (ft/s² per in) |
/// |---|---|---|---|---|---|---|
/// | baseline    | τ_f = 0.05 s, h = 4.00 ft (ℓ = 9 ft), ω_n = 3.0 rad/s, τ_c = 0.100 s | 0.188 | 1.070 | 0.408 | 0.797 | −4.48 |
/// | onset-1     | fan lag τ_f = 0.10 s; h = 3.77 ft holds the peak | 0.220 | 1.069 | 0.456 | 0.852 | −3.98 |
/// | onset-2     | τ_f = 0.15 s; h = 3.51 ft | 0.243 | 1.069 | 0.495 | 0.905 | −3.66 |
/// | onset-3     | τ_f = 0.20 s; h = 3.27 ft | 0.260 | 1.069 | 0.527 | 0.953 | −3.43 |
/// | onset-4     | τ_f = 0.25 s; h = 3.05 ft | 0.274 | 1.071 | 0.554 | 0.996 | −3.27 |
/// | magnitude-1 | force height h = 8.0 ft (ℓ = 4.5 ft) | 0.180 | 0.492 | 0.377 | 0.682 | −2.20 |
/// | magnitude-2 | h = 6.0 ft (ℓ = 6 ft) | 0.184 | 0.683 | 0.391 | 0.730 | −2.96 |
/// | magnitude-3 | h = 3.0 ft (ℓ = 12 ft) | 0.191 | 1.461 | 0.417 | 0.842 | −6.00 |
/// | magnitude-4 | h = 2.25 ft (ℓ = 16 ft) | 0.193 | 1.985 | 0.425 | 0.886 | −8.03 |
/// | duration-1  | attitude ω_n = 2.5 rad/s; h = 3.40 ft, τ_c = 0.075 s hold peak and onset | 0.189 | 1.071 | 0.423 | 0.859 | −4.37 |
/// | duration-2  | ω_n = 2.2; h = 2.98 ft, τ_c = 0.061 s | 0.189 | 1.072 | 0.437 | 0.915 | −4.28 |
/// | duration-3  | ω_n = 1.95; h = 2.61 ft, τ_c = 0.049 s | 0.189 | 1.071 | 0.454 | 0.976 | −4.18 |
/// | duration-4  | ω_n = 1.75; h = 2.30 ft, τ_c = 0.039 s | 0.188 | 1.072 | 0.472 | 1.039 | −4.09 |
///
/// Features of the lateral-stick → `v` step response (one inch): *onset* is
/// the time the wrong-way velocity takes to reach half its peak, *peak* the
/// largest wrong-way velocity, *t(v̇ > 0)* the time at which the acceleration
/// turns to the commanded direction (the paper's redefined duration, Fig. 6b),
/// *duration* the time at which `v` crosses zero into the commanded direction,
/// *peak v̇* the adverse acceleration pulse (Fig. 6). Onset, peak and
/// duration are measured by the independent RK4 reference in
/// `tests/hover_vtol.rs` (which checks each family monotone and the held
/// features within 1 %); the other two columns by exact sampling at 1 ms.
/// The magnitude family brackets the baseline (two smaller, two larger).
/// Every configuration's signatures are 2.5–6.8 s long built at `--tol 1e-3` (FIR-only), the
/// heading's response to lateral stick 9.5–10.5 s.
pub fn demo_configurations() -> Vec<(String, HoverVtolParams)> {
    let base = HoverVtolParams::default();
    let with = |change: &dyn Fn(&mut AttitudeAxisParams)| {
        let mut p = base.clone();
        change(&mut p.lateral);
        p
    };
    let mut out = vec![("baseline".to_string(), base.clone())];
    for (k, (lag, height)) in [(0.10, 3.77), (0.15, 3.51), (0.20, 3.27), (0.25, 3.05)].into_iter().enumerate()
    {
        let p = with(&|l| {
            l.fan_lag_s = lag;
            l.control_force_height_ft = Some(height);
        });
        out.push((format!("onset-{}", k + 1), p));
    }
    for (k, height) in [8.0, 6.0, 3.0, 2.25].into_iter().enumerate() {
        out.push((format!("magnitude-{}", k + 1), with(&|l| l.control_force_height_ft = Some(height))));
    }
    for (k, (wn, height, prefilter)) in
        [(2.5, 3.40, 0.075), (2.2, 2.98, 0.061), (1.95, 2.61, 0.049), (1.75, 2.30, 0.039)]
            .into_iter()
            .enumerate()
    {
        let p = with(&|l| {
            l.attitude_frequency = wn;
            l.control_force_height_ft = Some(height);
            l.prefilter_s = prefilter;
        });
        out.push((format!("duration-{}", k + 1), p));
    }
    out
}
