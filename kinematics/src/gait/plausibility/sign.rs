//! Are hip and knee flexion the right way up? A file that writes flexion negative (a sign
//! convention some models and exports use) gives a mean cycle that is the mirror of a walk's,
//! and a device fitted to the mirror.
//!
//! What walking looks like, over the cycle from heel strike (Perry and Burnfield 2010;
//! Winter 2009, Table A.1; Kadaba et al. 1989): the **hip** is flexed about 20 to 35 degrees
//! at heel strike, extends through stance to its most extended (about -10 to -20) at 50 to
//! 55 % (terminal stance, pre-swing), and flexes again through swing to its most flexed at 85
//! to 100 %. The **knee** is near straight at heel strike, flexes 15 to 20 degrees in loading
//! response and about 60 in swing: positive for most of the cycle.
//!
//! Checks, on a side's mean cycle:
//! - the hip is *most flexed* inside [`MID_CYCLE`] (35 to 65 %) and *most extended* within
//!   [`NEAR_HEEL_STRIKE`] (20 %) of a heel strike: the mirror of walking, `hip_sign_suspect`;
//! - the knee is below zero over more than half of the cycle and its largest excursion is
//!   negative: `knee_sign_suspect` (the plausibility stage then skips its swing check).

use crate::gait::normalise::CYCLE_POINTS;
use crate::gait::warning::{Warning, WarningCode};
use crate::mechanism::Side;

/// Where in the cycle (%) walking has the hip most extended (module notes).
pub(crate) const MID_CYCLE: (f64, f64) = (35.0, 65.0);
/// How near a heel strike (% of the cycle, either side) walking has the hip most flexed.
pub(crate) const NEAR_HEEL_STRIKE: f64 = 20.0;

/// The % of the cycle of a curve's largest and smallest values.
fn extremes_at(curve: &[f64; CYCLE_POINTS]) -> (f64, f64) {
    let (mut max_at, mut min_at) = (0, 0);
    for (i, &v) in curve.iter().enumerate() {
        if v > curve[max_at] {
            max_at = i;
        }
        if v < curve[min_at] {
            min_at = i;
        }
    }
    (max_at as f64, min_at as f64)
}

fn near_heel_strike(percent: f64) -> bool {
    percent <= NEAR_HEEL_STRIKE || percent >= 100.0 - NEAR_HEEL_STRIKE
}

/// A warning when the side's mean hip flexion is the mirror of walking's.
pub(super) fn hip_mirrored(side: Side, hip: &[f64; CYCLE_POINTS]) -> Option<Warning> {
    let (max_at, min_at) = extremes_at(hip);
    let mirrored = (MID_CYCLE.0..=MID_CYCLE.1).contains(&max_at) && near_heel_strike(min_at);
    mirrored.then(|| {
        Warning::new(
            WarningCode::HipSignSuspect,
            format!(
                "{side} hip flexion is at its most flexed at {max_at:.0} % of the cycle and most \
                 extended at {min_at:.0} %, the mirror of walking (the hip flexed near heel \
                 strike, most extended in terminal stance at 50 to 55 %): flexion is probably \
                 written negative, and the fit would follow the mirrored hip; export hip \
                 flexion positive"
            ),
        )
    })
}

/// A warning when the side's mean knee flexion is mostly negative.
pub(super) fn knee_negative(side: Side, knee: &[f64; CYCLE_POINTS]) -> Option<Warning> {
    let negative = knee.iter().filter(|&&v| v < 0.0).count();
    let (lo, hi) = knee
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    (2 * negative > CYCLE_POINTS && -lo > hi).then(|| {
        Warning::new(
            WarningCode::KneeSignSuspect,
            format!(
                "{side} knee flexion is negative over {:.0} % of the cycle, down to {lo:.1} \
                 degrees, where a walking knee flexes positive (about 60 degrees in swing): \
                 flexion is probably written negative; state the knee sign (knee_sign \
                 flexion_negative, --knee-sign on the command line)",
                100.0 * negative as f64 / CYCLE_POINTS as f64
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A walking-like hip: 30 degrees at heel strike, -10 at 50 %.
    fn hip() -> [f64; CYCLE_POINTS] {
        std::array::from_fn(|i| 10.0 + 20.0 * (TAU * i as f64 / 100.0).cos())
    }

    #[test]
    fn a_walking_hip_passes_and_its_mirror_is_named() {
        assert!(hip_mirrored(Side::Left, &hip()).is_none());
        let mirror = hip().map(|v| -v);
        let warning = hip_mirrored(Side::Left, &mirror).unwrap();
        assert_eq!(warning.code, WarningCode::HipSignSuspect);
        assert!(
            warning.message.starts_with(
                "left hip flexion is at its most flexed at 50 % of the cycle and most extended \
                 at 0 %"
            ),
            "{}",
            warning.message
        );
    }

    #[test]
    fn a_knee_mostly_negative_is_named() {
        let knee: [f64; CYCLE_POINTS] =
            std::array::from_fn(|i| 30.0 - 30.0 * (TAU * i as f64 / 100.0).cos());
        assert!(knee_negative(Side::Right, &knee).is_none());
        let warning = knee_negative(Side::Right, &knee.map(|v| -v)).unwrap();
        assert!(
            warning.message.contains("down to -60.0 degrees"),
            "{}",
            warning.message
        );
    }
}
