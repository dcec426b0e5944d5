//! From a gait analysis to the fit's targets: which legs, their mean cycles, the cadence and
//! the timing of the second leg against the first.

use serde::{Deserialize, Serialize};

use super::{FitError, LegTarget};
use crate::gait::{GaitAnalysis, Joint};
use crate::mechanism::Side;

/// Which legs to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SideChoice {
    /// The left leg when it is recorded, else the right.
    #[default]
    Auto,
    Left,
    Right,
    Both,
}

/// The targets and cadence a fit needs, taken from an analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaitTargets {
    pub legs: Vec<LegTarget>,
    pub cadence_steps_per_min: f64,
}

/// Builds the fit's targets from the analysis' mean cycles.
pub fn targets_from_analysis(
    analysis: &GaitAnalysis,
    choice: SideChoice,
) -> Result<GaitTargets, FitError> {
    let recorded = |side| {
        analysis.mean_cycle(side, Joint::Hip).is_some()
            && analysis.mean_cycle(side, Joint::Knee).is_some()
    };
    let missing = |side: Side| FitError::Target {
        field: "side".into(),
        message: format!(
            "the recording has no complete {side} hip and knee cycle to fit (recorded: {})",
            describe(analysis)
        ),
    };
    let sides = match choice {
        SideChoice::Auto if recorded(Side::Left) => vec![Side::Left],
        SideChoice::Auto if recorded(Side::Right) => vec![Side::Right],
        SideChoice::Auto => return Err(missing(Side::Left)),
        SideChoice::Left => vec![Side::Left],
        SideChoice::Right => vec![Side::Right],
        SideChoice::Both => vec![Side::Left, Side::Right],
    };
    if let Some(&side) = sides.iter().find(|&&s| !recorded(s)) {
        return Err(missing(side));
    }
    let offset = if sides.len() == 2 {
        heel_strike_offset(analysis).unwrap_or(0.5)
    } else {
        0.0
    };
    let legs = sides
        .iter()
        .enumerate()
        .map(|(k, &side)| LegTarget {
            side,
            hip_flexion_deg: analysis
                .mean_cycle(side, Joint::Hip)
                .map(|c| c.to_vec())
                .unwrap_or_default(),
            knee_flexion_deg: analysis
                .mean_cycle(side, Joint::Knee)
                .map(|c| c.to_vec())
                .unwrap_or_default(),
            heel_strike_offset_cycles: if k == 0 { 0.0 } else { offset },
        })
        .collect();
    Ok(GaitTargets {
        legs,
        cadence_steps_per_min: analysis.cadence_steps_per_min,
    })
}

/// Mean fraction of a left cycle from each left heel strike to the next right one (a
/// circular mean, so 0.98 and 0.02 average to 0, not 0.5); `None` without such pairs.
pub fn heel_strike_offset(analysis: &GaitAnalysis) -> Option<f64> {
    let left = analysis.heel_strikes(Side::Left);
    let right = analysis.heel_strikes(Side::Right);
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
    for pair in left.windows(2) {
        let (start, end) = (pair[0], pair[1]);
        if let Some(&r) = right.iter().find(|&&r| r >= start && r < end) {
            let angle = std::f64::consts::TAU * (r - start) / (end - start);
            sx += angle.cos();
            sy += angle.sin();
            n += 1;
        }
    }
    // rem_euclid can round a tiny negative up to exactly 1.0, which is 0 a cycle later.
    let fraction = (sy.atan2(sx) / std::f64::consts::TAU).rem_euclid(1.0);
    (n > 0).then_some(if fraction >= 1.0 { 0.0 } else { fraction })
}

fn describe(analysis: &GaitAnalysis) -> String {
    let sides: Vec<String> = analysis.sides().iter().map(|s| s.to_string()).collect();
    if sides.is_empty() {
        "no side".into()
    } else {
        sides.join(" and ")
    }
}
