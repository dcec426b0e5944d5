//! One side of a recording from its heel strikes to its cycles: refused as still when it
//! barely moves, heel strikes found and cross-checked against the knee, cycles cut, outliers
//! and odd durations named in warnings.

use crate::gait::channel::{Channel, Joint};
use crate::gait::cycles::{self, SideCycles};
use crate::gait::error::AnalysisError;
use crate::gait::event_check;
use crate::gait::recording::Recording;
use crate::gait::walking::{self, MeasuredOver, StillSide};
use crate::gait::warning::{Warning, WarningCode, counted};
use crate::mechanism::Side;

use super::strikes;
use super::summary;
use super::types::{CycleSource, DurationStats};

/// What became of a side.
pub(super) enum SideOutcome {
    Analysed(Box<SideResult>),
    /// Its hip and knee barely move: not walking.
    Still(StillSide),
    /// No cycle could be cut, and why (becomes a warning when another side is analysed).
    Failed(String),
}

pub(super) struct SideResult {
    pub source: CycleSource,
    pub strikes: Vec<f64>,
    pub cycles: SideCycles,
    pub toe_off_percent: Option<f64>,
    /// None when no cycle is included in the mean.
    pub durations: Option<DurationStats>,
    /// Why the side gives no figure although its cycles are listed (all left out).
    pub failure: Option<String>,
}

pub(super) fn analyse_side(
    recording: &Recording,
    side: Side,
    given: &[f64],
    warnings: &mut Vec<Warning>,
) -> Result<SideOutcome, AnalysisError> {
    // A side whose hip and knee barely move over the whole recording is not walking,
    // whatever the heel strikes say (its mean cycle cannot move more than that).
    let whole = |joint| recording.channel(side, joint).and_then(walking::range_of);
    if let Some(still) = walking::still_side(
        side,
        whole(Joint::Hip),
        whole(Joint::Knee),
        MeasuredOver::Recording,
    ) {
        return Ok(SideOutcome::Still(still));
    }
    let (source, found) = match strikes::heel_strikes_for(recording, side, given) {
        Ok(found) => found,
        Err(reason) => return Ok(SideOutcome::Failed(format!("{side} side: {reason}"))),
    };
    let merged = strikes::merge_duplicates(side, source, found, recording, warnings);
    strikes::refuse_short_cycles(side, source, &merged)?;
    let checked = match (source, recording.channel(side, Joint::Knee)) {
        (CycleSource::Detected, _) | (_, None) => event_check::Checked::unchanged(merged),
        (_, Some(knee)) => event_check::cross_check(
            side,
            strikes::source_name(source),
            merged,
            &recording.times_s,
            knee,
            recording.sample_rate_hz,
        ),
    };
    warnings.extend(checked.warnings.iter().cloned());
    let channels: Vec<(Channel, &[f64])> = recording
        .channels
        .iter()
        .filter(|(c, _)| c.side == side)
        .map(|(c, v)| (*c, v.as_slice()))
        .collect();
    let mut result = match cycles::side_cycles(
        &checked.strikes,
        &recording.times_s,
        recording.sample_rate_hz,
        &channels,
    ) {
        Ok(result) => result,
        Err(reason) => {
            let reason = format!("{side} side: {reason}");
            return Ok(SideOutcome::Failed(with_changes(reason, &checked)));
        }
    };
    checked.flag(&mut result.cycles);
    let mean_range = |joint| {
        result
            .mean
            .get(&Channel::new(joint, side))
            .map(|c| c.range())
    };
    if let Some(still) = walking::still_side(
        side,
        mean_range(Joint::Hip),
        mean_range(Joint::Knee),
        MeasuredOver::MeanCycle,
    ) {
        return Ok(SideOutcome::Still(still));
    }
    warnings.extend(cycle_warnings(side, source, &result));
    let included: Vec<f64> = result
        .cycles
        .iter()
        .filter(|c| c.included())
        .map(|c| c.duration_s)
        .collect();
    let failure = included.is_empty().then(|| {
        let reason = format!(
            "{side} side: {} heel strikes give no usable cycle",
            checked.strikes.len()
        );
        with_changes(reason, &checked)
    });
    if included.len() == 1 {
        warnings.push(Warning::new(
            WarningCode::SingleCycle,
            format!("{side} side: only one complete cycle: its mean has no spread (SD is zero)"),
        ));
    }
    let durations = (!included.is_empty()).then(|| {
        let (mean, sd) = cycles::mean_sd(&included);
        DurationStats {
            mean,
            sd,
            count: included.len(),
        }
    });
    Ok(SideOutcome::Analysed(Box::new(SideResult {
        source,
        toe_off_percent: summary::toe_off_percent(recording, side, &result.cycles),
        strikes: checked.strikes,
        cycles: result,
        durations,
        failure,
    })))
}

/// Warnings on a side's cycles: pairs of heel strikes skipped, durations no walk has, cycles
/// left out of the mean.
fn cycle_warnings(side: Side, source: CycleSource, result: &SideCycles) -> Vec<Warning> {
    let mut warnings = Vec::new();
    if result.skipped_pairs > 0 {
        warnings.push(Warning::new(
            WarningCode::IgnoredEvents,
            format!(
                "{side} side: {} of consecutive heel strikes too far apart to be one cycle \
                 (a heel strike is missing between them)",
                counted(result.skipped_pairs, "pair", "pairs")
            ),
        ));
    }
    warnings.extend(summary::implausible_cycles(side, source, &result.cycles));
    let excluded = result.cycles.iter().filter(|c| !c.included()).count();
    if excluded > 0 {
        warnings.push(Warning::new(
            WarningCode::OutlierCycles,
            format!(
                "{side} side: {excluded} of {} cycles left out of the mean",
                result.cycles.len()
            ),
        ));
    }
    warnings
}

/// A side's failure with what the cross-check changed in its heel strikes: a refusal that
/// counts fewer strikes than the caller gave must say where the others went.
fn with_changes(reason: String, checked: &event_check::Checked) -> String {
    let changes: Vec<&str> = checked
        .warnings
        .iter()
        .map(|w| w.message.as_str())
        .collect();
    if changes.is_empty() {
        reason
    } else {
        format!("{reason} ({})", changes.join("; "))
    }
}
