//! Walking-like curves for the unit tests (not a model of gait): a hip most flexed at heel
//! strike and most extended at mid-cycle, a knee with a small stance flexion and one swing
//! flexion at 72 % of the cycle, as the plausibility stage expects of a walk.

use std::f64::consts::TAU;

/// Hip flexion (degrees) at `phase` (fraction of the cycle from heel strike): 20 at heel
/// strike, -20 at 50 %.
pub(crate) fn hip(phase: f64) -> f64 {
    20.0 * (TAU * phase).cos()
}

/// Knee flexion (degrees) at `phase`: 5 at heel strike, 17 at 15 %, 60 at 72 %.
pub(crate) fn knee(phase: f64) -> f64 {
    let p = phase.rem_euclid(1.0);
    let bump = |centre: f64, width: f64, height: f64| {
        // Round the cycle, so the curve is periodic.
        let d = (p - centre + 0.5).rem_euclid(1.0) - 0.5;
        height * (-(d / width).powi(2)).exp()
    };
    5.0 + bump(0.15, 0.06, 12.0) + bump(0.72, 0.1, 55.0)
}
