//! Radians read as degrees. A file in radians that does not say so is read as degrees, and a
//! walk then moves its hip by about 0.7 "degrees" and its knee by 1: too still for walking,
//! and the refusal would call it a standing trial. When every still side's ranges, read as
//! radians, are a walk's, and its knee repeats with a stride's rhythm, the refusal says so and
//! names the fix instead (code `implausible_radians`, as for degrees read as radians).
//!
//! A walk's ranges (Perry and Burnfield 2010; Winter 2009; pathological gaits in `walking`):
//! the hip about 40 to 45 degrees, the knee about 60. [`HIP_WALK_DEG`] and [`KNEE_WALK_DEG`]
//! take from about half of that up to what no walk exceeds (in radians: hip 0.35 to 1.4,
//! knee 0.6 to 1.75): lower, a rhythmic sway of half a degree would pass for radians, and
//! the stiffest gaits in radians are refused as still, with the standing trial's message.

use crate::gait::channel::Joint;
use crate::gait::detect;
use crate::gait::error::AnalysisError;
use crate::gait::recording::Recording;
use crate::gait::walking::StillSide;

/// Hip ranges (degrees, once read as radians) a walk may have.
pub(crate) const HIP_WALK_DEG: (f64, f64) = (20.0, 80.0);
/// Knee ranges (degrees, once read as radians) a walk may have.
pub(crate) const KNEE_WALK_DEG: (f64, f64) = (35.0, 100.0);

/// Two strides of a slow walk (about 1.25 s each, Winter 2009): a shorter recording cannot
/// show the knee's rhythm.
const TWO_STRIDES_S: f64 = 2.5;

/// The refusal when every still side moves like a walk in radians.
pub(crate) fn radians_read_as_degrees(
    recording: &Recording,
    still: &[StillSide],
) -> Option<AnalysisError> {
    let walks = |s: &StillSide| {
        let fits = |range: Option<f64>, (lo, hi): (f64, f64)| {
            range.is_none_or(|r| (lo..=hi).contains(&r.to_degrees()))
        };
        // A clip shorter than two strides cannot show a rhythm either way; its ranges alone
        // then decide, and the refusal names the fix rather than calling it a standing trial.
        let rhythm = recording.duration_s() < TWO_STRIDES_S
            || recording.channel(s.side, Joint::Knee).is_some_and(|knee| {
                let degrees: Vec<f64> = knee.iter().map(|v| v.to_degrees()).collect();
                detect::heel_strikes(&recording.times_s, &degrees, recording.sample_rate_hz)
                    .is_ok_and(|strikes| strikes.len() >= 2)
            });
        s.knee_range_deg.is_some()
            && fits(s.hip_range_deg, HIP_WALK_DEG)
            && fits(s.knee_range_deg, KNEE_WALK_DEG)
            && rhythm
    };
    (!still.is_empty() && still.iter().all(walks)).then(|| AnalysisError::RadiansReadAsDegrees {
        sides: still.to_vec(),
    })
}
