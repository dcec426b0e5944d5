//! From a gait analysis to the fit's targets: which legs, their mean cycles, the cadence and
//! the timing of the second leg against the first.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use super::{
    BodyMeasurements, DeviceProfile, FitControl, FitError, FitOptions, FitRequest, FitResult,
    LegTarget,
};
use crate::gait::{GaitAnalysis, Joint, Warning};
use crate::mechanism::Side;

/// Which legs to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum SideChoice {
    /// The left leg when it is recorded, else the right.
    #[default]
    Auto,
    Left,
    Right,
    Both,
}

/// A value that is not one of [`SideChoice`]'s names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{value} is not a side: left, right, both or auto")]
pub struct UnknownSideChoice {
    /// The value, as an escaped excerpt.
    pub value: String,
}

impl std::str::FromStr for SideChoice {
    type Err = UnknownSideChoice;

    /// `auto`, `left`, `right` or `both`, as serde writes them.
    fn from_str(s: &str) -> Result<SideChoice, UnknownSideChoice> {
        match s {
            "auto" => Ok(SideChoice::Auto),
            "left" => Ok(SideChoice::Left),
            "right" => Ok(SideChoice::Right),
            "both" => Ok(SideChoice::Both),
            _ => Err(UnknownSideChoice {
                value: crate::excerpt::excerpt(s),
            }),
        }
    }
}

/// The targets and cadence a fit needs, taken from an analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct GaitTargets {
    pub legs: Vec<LegTarget>,
    pub cadence_steps_per_min: f64,
    /// For two legs: how the second leg's timing was found.
    pub timing: Option<LegTiming>,
}

/// When the right heel strikes, in cycles after the left, and how that was found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct LegTiming {
    pub right_after_left_cycles: f64,
    pub source: TimingSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TimingSource {
    /// Right heel strikes inside the left cycles the analysis kept.
    WithinLeftCycles { pairs: usize },
    /// No right heel strike falls inside a kept left cycle (the sides were recorded apart):
    /// each right strike's time after the nearest earlier left one, modulo the mean cycle.
    AcrossCycles { strikes: usize },
    /// Nothing to relate the sides by: half a cycle, symmetric walking, is assumed.
    Assumed,
}

impl LegTiming {
    /// A sentence for the clinician, when the timing is not simply measured.
    pub fn note(&self) -> Option<String> {
        match self.source {
            TimingSource::WithinLeftCycles { .. } => None,
            TimingSource::AcrossCycles { strikes } => Some(format!(
                "No right heel strike falls inside a left cycle; the right leg's timing ({:.2} of a cycle after the left) comes from {strikes} right heel strikes taken modulo the mean cycle.",
                self.right_after_left_cycles
            )),
            TimingSource::Assumed => Some(
                "The recording does not relate the two sides in time; the right heel strike is assumed half a cycle after the left."
                    .into(),
            ),
        }
    }
}

/// The fit of a recording's analysis: the fit itself and what the recording adds to it. One leg
/// or both, the same shape (`fit.legs`). What `exofit fit --json` prints and the service stores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct RecordingFit {
    pub fit: FitResult,
    /// For two legs: when the right heel strikes after the left, and how that was found.
    pub timing: Option<LegTiming>,
    /// The analysis's warnings, for whoever acts on the fit.
    pub recording_warnings: Vec<Warning>,
}

/// What a fit of a recording is asked besides the analysis: which legs, the patient, the
/// device and the options (a [`FitRequest`] without its targets, which the analysis gives).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct RecordingFitRequest {
    #[serde(default)]
    pub side: SideChoice,
    pub body: BodyMeasurements,
    #[serde(default)]
    pub profile: DeviceProfile,
    #[serde(default)]
    pub options: FitOptions,
}

/// Fits the legs `request.side` names to the analysis' mean cycles at its cadence.
pub fn fit_recording(
    analysis: &GaitAnalysis,
    request: &RecordingFitRequest,
    control: &FitControl,
) -> Result<RecordingFit, FitError> {
    let targets = targets_from_analysis(analysis, request.side)?;
    let fit_request = FitRequest {
        legs: targets.legs,
        cadence_steps_per_min: targets.cadence_steps_per_min,
        body: request.body,
        profile: request.profile.clone(),
        options: request.options,
    };
    Ok(RecordingFit {
        fit: super::fit_with(&fit_request, control)?,
        timing: targets.timing,
        recording_warnings: analysis.warnings.clone(),
    })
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
    let timing = (sides.len() == 2).then(|| leg_timing(analysis));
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
            heel_strike_offset_cycles: match (k, timing) {
                (1, Some(t)) => t.right_after_left_cycles,
                _ => 0.0,
            },
        })
        .collect();
    Ok(GaitTargets {
        legs,
        cadence_steps_per_min: analysis.cadence_steps_per_min,
        timing,
    })
}

/// When the right heel strikes relative to the left. Only the left cycles the analysis kept
/// count (a pair of heel strikes spanning a gap or a missed strike is not a cycle); the mean is
/// circular, so 0.98 and 0.02 average to 0, not 0.5.
pub fn leg_timing(analysis: &GaitAnalysis) -> LegTiming {
    let right = analysis.heel_strikes(Side::Right);
    let cycles: Vec<_> = analysis.included_cycles(Side::Left).collect();
    let within: Vec<f64> = cycles
        .iter()
        .filter_map(|c| {
            right
                .iter()
                .find(|&&r| r >= c.start_s && r < c.end_s)
                .map(|&r| (r - c.start_s) / c.duration_s)
        })
        .collect();
    if !within.is_empty() {
        return LegTiming {
            right_after_left_cycles: circular_mean(&within),
            source: TimingSource::WithinLeftCycles {
                pairs: within.len(),
            },
        };
    }
    let left = analysis.heel_strikes(Side::Left);
    let mean_cycle = cycles.iter().map(|c| c.duration_s).sum::<f64>() / cycles.len().max(1) as f64;
    let across: Vec<f64> = right
        .iter()
        .filter_map(|&r| {
            let before = left
                .iter()
                .copied()
                .filter(|&l| l <= r)
                .fold(f64::NAN, f64::max);
            let start = if before.is_nan() {
                *left.first()?
            } else {
                before
            };
            (mean_cycle > 0.0).then(|| ((r - start) / mean_cycle).rem_euclid(1.0))
        })
        .collect();
    if across.is_empty() {
        LegTiming {
            right_after_left_cycles: 0.5,
            source: TimingSource::Assumed,
        }
    } else {
        LegTiming {
            right_after_left_cycles: circular_mean(&across),
            source: TimingSource::AcrossCycles {
                strikes: across.len(),
            },
        }
    }
}

/// Mean of fractions of a cycle on the circle, in [0, 1).
fn circular_mean(fractions: &[f64]) -> f64 {
    let (sx, sy) = fractions.iter().fold((0.0, 0.0), |(x, y), f| {
        let a = TAU * f;
        (x + a.cos(), y + a.sin())
    });
    // rem_euclid can round a tiny negative up to exactly 1.0, which is 0 a cycle later.
    let fraction = (sy.atan2(sx) / TAU).rem_euclid(1.0);
    if fraction >= 1.0 { 0.0 } else { fraction }
}

fn describe(analysis: &GaitAnalysis) -> String {
    let sides: Vec<String> = analysis.sides().iter().map(|s| s.to_string()).collect();
    if sides.is_empty() {
        "no side".into()
    } else {
        sides.join(" and ")
    }
}
