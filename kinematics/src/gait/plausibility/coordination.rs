//! Do the hip and knee of a leg move like walking? In walking the hip extends through stance
//! while the knee stays nearly straight, and the hip reaches its most flexed in terminal swing
//! after the knee has extended again (Perry and Burnfield 2010; Winter 2009): over the cycle,
//! their curves correlate weakly. In squats and sit-to-stand the hip and knee flex and extend
//! together: their correlation is close to +1. This is the check that still works with one
//! side recorded.
//!
//! Threshold: a correlation of the side's mean hip and knee cycles above [`TOGETHER`] (0.98)
//! refuses, `not_walking` (`hip_and_knee_together`). The walking corpus's highest is measured
//! in `tests/plausibility_real_files.rs` (well below); the gait the reference device imposes
//! (its own hip and knee curves, a legitimate recording of a patient in it) reaches 0.97, so
//! 0.9 refused it; squats and sit-to-stand reach 0.99 to 1.00.

use crate::gait::normalise::CYCLE_POINTS;
use crate::mechanism::Side;

use super::correlation;

/// Hip-knee correlation over the mean cycle above which they move together (module notes).
pub(crate) const TOGETHER: f64 = 0.98;

pub(super) fn check(
    side: Side,
    hip: &[f64; CYCLE_POINTS],
    knee: &[f64; CYCLE_POINTS],
) -> Result<(), String> {
    match correlation(hip, knee) {
        Some(r) if r > TOGETHER => Err(format!(
            "the {side} hip and knee flex and extend together through the cycle (correlation \
             {r:.2}), where in walking the hip extends through stance while the knee stays \
             nearly straight: this looks like squats or sit-to-stand, not walking"
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_squat_is_refused_and_a_walk_passes() {
        let squat_knee: [f64; CYCLE_POINTS] =
            std::array::from_fn(|i| 45.0 - 45.0 * (TAU * i as f64 / 100.0).cos());
        let squat_hip = squat_knee.map(|k| 0.8 * k + 5.0);
        let reason = check(Side::Left, &squat_hip, &squat_knee).unwrap_err();
        assert!(reason.contains("correlation 1.00"), "{reason}");
        // A walk: hip most flexed at heel strike, knee's swing peak at 70 %.
        let hip: [f64; CYCLE_POINTS] =
            std::array::from_fn(|i| 10.0 + 20.0 * (TAU * i as f64 / 100.0).cos());
        let knee: [f64; CYCLE_POINTS] =
            std::array::from_fn(|i| 5.0 + 55.0 * (-((i as f64 / 100.0 - 0.7) / 0.1).powi(2)).exp());
        assert!(check(Side::Left, &hip, &knee).is_ok());
    }
}
