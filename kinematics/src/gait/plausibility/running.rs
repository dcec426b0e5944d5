//! Running is gait: it is analysed like walking, with a warning saying it was recognised.
//!
//! What tells running from walking (Novacheck 1998, Gait Posture 7:77; Perry and Burnfield
//! 2010): cadence, about 80 to 130 steps/min walking and above 150 running (160 to 180 and
//! more); toe-off, at about 60 % of the cycle walking and 30 to 40 % running (the stance is
//! shorter than the swing); swing knee flexion, about 60 degrees walking and 80 to 105
//! running. The warning `running` is given when the cadence is above [`RUNNING_CADENCE`] and
//! either the toe-off (from the file's foot-off events) is before [`RUNNING_TOE_OFF_PERCENT`]
//! or the swing knee flexion reaches [`RUNNING_KNEE_DEG`].

use crate::gait::analysis::GaitAnalysis;
use crate::gait::channel::Joint;
use crate::gait::warning::{Warning, WarningCode};
use crate::mechanism::Side;

pub(crate) const RUNNING_CADENCE: f64 = 150.0;
pub(crate) const RUNNING_TOE_OFF_PERCENT: f64 = 50.0;
pub(crate) const RUNNING_KNEE_DEG: f64 = 80.0;

pub(super) fn check(analysis: &GaitAnalysis) -> Option<Warning> {
    let cadence = analysis.cadence_steps_per_min;
    if cadence.is_nan() || cadence <= RUNNING_CADENCE {
        return None;
    }
    let mut signs = Vec::new();
    let toe_offs: Vec<f64> = [Side::Left, Side::Right]
        .into_iter()
        .filter_map(|s| *analysis.toe_off_percent.get(s))
        .collect();
    if let Some(early) = toe_offs
        .iter()
        .copied()
        .filter(|&t| t < RUNNING_TOE_OFF_PERCENT)
        .reduce(f64::min)
    {
        signs.push(format!(
            "the foot leaves the ground at {early:.0} % of the cycle (walking about 60 %)"
        ));
    }
    let knee_peak = [Side::Left, Side::Right]
        .into_iter()
        .filter_map(|s| analysis.mean_cycle(s, Joint::Knee))
        .map(|k| k.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        .reduce(f64::max);
    if let Some(peak) = knee_peak.filter(|&p| p >= RUNNING_KNEE_DEG) {
        signs.push(format!(
            "the knee flexes to {peak:.0} degrees in swing (walking about 60)"
        ));
    }
    (!signs.is_empty()).then(|| {
        Warning::new(
            WarningCode::Running,
            format!(
                "this looks like running: {cadence:.0} steps/min (walking 80 to 130), {}; it is \
                 analysed as gait, and a fit follows the running pattern",
                signs.join(", ")
            ),
        )
    })
}
