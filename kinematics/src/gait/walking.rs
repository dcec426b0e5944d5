//! Is it walking? A standing or calibration trial moves the hip and knee by a degree or two,
//! and cut into "cycles" (detected from noise, or from events) it would give a cadence and
//! curves that mean nothing. A side is refused as not walking when every one of its hip and
//! knee flexion channels moves less than the least that walking moves it.
//!
//! The thresholds, 10 degrees at the hip and at the knee, with the evidence:
//! - Healthy walking: hip about 40 to 45 degrees of sagittal range (relative to the pelvis),
//!   knee about 60 (Perry and Burnfield 2010; Winter 2009's Table A.1, the fixture of our
//!   tests: 29 at a trunk-referenced hip and 61 at the knee over its cycle).
//! - The stiffest pathological gaits still move both well beyond 10: stiff-knee gait after a
//!   stroke keeps 15 to 20 degrees or more at the knee (Kerrigan et al. 1991; Goldberg et al.
//!   2003), crouch gait in cerebral palsy 20 to 40, Parkinson's disease about 30 at the hip and
//!   40 at the knee, severe hip osteoarthritis 15 to 25 at the hip (Hurwitz et al. 1997).
//! - A fused or braced joint can move almost nothing (a knee arthrodesis, a locked
//!   knee-ankle-foot orthosis), but then the other joint of the leg moves more, not less:
//!   hence a side is refused only when *both* of its joints stay under their threshold.
//! - Quiet standing sways the hip and knee by 1 to 3 degrees; a calibration pose by under one.
//!
//! So 10 degrees is about half the least a walking joint moves and three times or more what
//! standing does.

use serde::{Deserialize, Serialize};

use crate::mechanism::Side;

/// Below this range of motion (degrees) a hip does not walk (module notes).
pub const MIN_WALKING_HIP_RANGE_DEG: f64 = 10.0;
/// Below this range of motion (degrees) a knee does not walk (module notes).
pub const MIN_WALKING_KNEE_RANGE_DEG: f64 = 10.0;

/// The ranges of a side that does not move like walking, and what they were measured over.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct StillSide {
    pub side: Side,
    /// Range of motion of hip flexion, degrees (None: the side has no hip channel).
    pub hip_range_deg: Option<f64>,
    pub knee_range_deg: Option<f64>,
    pub measured_over: MeasuredOver,
}

/// What a still side's ranges were measured over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum MeasuredOver {
    /// Every sample of the recording.
    Recording,
    /// The side's mean cycle.
    MeanCycle,
}

/// Which check of a walk a `not_walking` refusal failed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum WalkingCheck {
    /// Hip and knee barely move (the ranges found are in `sides`). The default: refusals
    /// stored before the other checks were all of this kind.
    #[default]
    Still,
    /// Both knees bend together instead of half a cycle apart (squats, sit-to-stand).
    KneesInPhase,
    /// The hip and knee of a side flex and extend together through the cycle (squats,
    /// sit-to-stand), where in walking the hip extends through stance while the knee stays
    /// nearly straight, and flexes in swing after the knee.
    HipAndKneeTogether,
    /// The knee shows no single large flexion in the swing part of its cycle.
    NoSwing,
}

impl std::fmt::Display for MeasuredOver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MeasuredOver::Recording => "the recording",
            MeasuredOver::MeanCycle => "the mean cycle",
        })
    }
}

impl StillSide {
    /// `hip flexion 0.4, knee flexion 0.5 degrees over the recording`.
    pub fn ranges(&self) -> String {
        let ranges: Vec<String> = [("hip", self.hip_range_deg), ("knee", self.knee_range_deg)]
            .into_iter()
            .filter_map(|(joint, range)| range.map(|r| format!("{joint} flexion {r:.1}")))
            .collect();
        format!("{} degrees over {}", ranges.join(", "), self.measured_over)
    }
}

impl std::fmt::Display for StillSide {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} side: {}", self.side, self.ranges())
    }
}

/// Some(the side's ranges) when neither its hip nor its knee moves like walking; None when one
/// of them does, or when the side has neither (nothing to judge by).
pub(crate) fn still_side(
    side: Side,
    hip_range_deg: Option<f64>,
    knee_range_deg: Option<f64>,
    measured_over: MeasuredOver,
) -> Option<StillSide> {
    if hip_range_deg.is_none() && knee_range_deg.is_none() {
        return None;
    }
    let hip_still = hip_range_deg.is_none_or(|r| r < MIN_WALKING_HIP_RANGE_DEG);
    let knee_still = knee_range_deg.is_none_or(|r| r < MIN_WALKING_KNEE_RANGE_DEG);
    (hip_still && knee_still).then_some(StillSide {
        side,
        hip_range_deg,
        knee_range_deg,
        measured_over,
    })
}

/// Max minus min of some samples (None for none).
pub(crate) fn range_of(values: &[f64]) -> Option<f64> {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    (lo <= hi).then_some(hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_side_walks_when_either_joint_moves() {
        // A fused knee with a moving hip, a stiff hip with a moving knee: walking.
        assert!(still_side(Side::Left, Some(35.0), Some(2.0), MeasuredOver::Recording).is_none());
        assert!(still_side(Side::Left, Some(3.0), Some(18.0), MeasuredOver::Recording).is_none());
        // Both still: not walking, whatever joints the side has.
        assert!(still_side(Side::Left, Some(0.4), Some(0.5), MeasuredOver::Recording).is_some());
        assert!(still_side(Side::Right, None, Some(9.9), MeasuredOver::Recording).is_some());
        assert!(still_side(Side::Right, None, None, MeasuredOver::Recording).is_none());
    }
}
