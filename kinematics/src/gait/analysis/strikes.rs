//! Where a side's heel strikes come from, checked before any cycle is cut: the caller's list
//! (finite, inside the recording, sides clear, none twice), else the file's foot-strike
//! events, else detection from the knee; strikes marked twice merged; cycles too short for any
//! gait refused.

use crate::gait::channel::Joint;
use crate::gait::detect;
use crate::gait::error::{AnalysisError, seconds};
use crate::gait::recording::{EventKind, Recording};
use crate::gait::warning::{Warning, WarningCode};
use crate::mechanism::Side;

use super::types::{AnalysisOptions, BySide, CycleSource};

/// Cycles of a walk last 0.4 to 4 s (cadence 30 to 300 steps per minute); outside that, the
/// heel strikes are most likely wrong (a typo, a second strike of the same step).
pub(crate) const PLAUSIBLE_CYCLE_S: (f64, f64) = (0.4, 4.0);

/// The caller's heel strikes per side, checked: finite, inside the recording, sides clear,
/// none given twice. Heel strikes for a side the recording does not have are left out with a
/// warning naming them; when that leaves none at all, the caller's list is refused rather than
/// replaced by detection. Events are numbered from 1 in the caller's order.
pub(super) fn given_heel_strikes(
    recording: &Recording,
    options: &AnalysisOptions,
    sides_present: &[Side],
    warnings: &mut Vec<Warning>,
) -> Result<BySide<Vec<f64>>, AnalysisError> {
    let mut given: BySide<Vec<(f64, usize)>> = BySide::default();
    let mut dropped: Vec<(usize, Side, f64)> = Vec::new();
    let (first, last) = (
        recording.times_s.first().copied().unwrap_or(0.0),
        recording.times_s.last().copied().unwrap_or(0.0),
    );
    for (index, strike) in options.heel_strikes.iter().enumerate() {
        let event = index + 1;
        let invalid = |reason: String| AnalysisError::InvalidEvent {
            event,
            time_s: strike.time_s,
            reason,
        };
        let side = match (strike.side, sides_present) {
            (Some(side), _) => side,
            (None, [only]) => *only,
            (None, _) => {
                return Err(invalid(
                    "the recording has both sides: say which foot it is (a side; L:TIME or \
                     R:TIME on the command line)"
                        .into(),
                ));
            }
        };
        if !sides_present.contains(&side) {
            dropped.push((event, side, strike.time_s));
            continue;
        }
        if !strike.time_s.is_finite() || strike.time_s < first || strike.time_s > last {
            return Err(invalid(format!(
                "outside the recording, which spans {first:.3} to {last:.3} s"
            )));
        }
        given.get_mut(side).push((strike.time_s, event));
    }
    if !dropped.is_empty() {
        let present: Vec<String> = sides_present.iter().map(|s| s.to_string()).collect();
        let channels: Vec<String> = recording.channels.keys().map(|c| c.name()).collect();
        let list: Vec<String> = dropped
            .iter()
            .map(|(event, side, time)| format!("event {event} ({side} {time} s)"))
            .collect();
        let reason = format!(
            "{} for a side without channels: the recording has only the {} side ({})",
            list.join(", "),
            present.join(" and "),
            channels.join(", ")
        );
        if given.left.is_empty() && given.right.is_empty() {
            return Err(AnalysisError::NoApplicableEvent {
                events: dropped.iter().map(|d| d.0).collect(),
                reason: format!("{reason}; give heel strikes of that side, or none to detect them"),
            });
        }
        warnings.push(Warning::new(
            WarningCode::IgnoredEvents,
            format!("given heel strikes left out: {reason}"),
        ));
    }
    let mut times: BySide<Vec<f64>> = BySide::default();
    for side in [Side::Left, Side::Right] {
        let strikes = given.get_mut(side);
        strikes.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some(w) = strikes.windows(2).find(|w| w[1].0 - w[0].0 < MIN_CYCLE_S) {
            let reason = if w[0].0 == w[1].0 {
                format!(
                    "the same {side} heel strike as event {} (given twice)",
                    w[0].1
                )
            } else {
                format!(
                    "{} after the {side} heel strike of event {}: no gait cycle is shorter than \
                     {MIN_CYCLE_S} s (a walking one lasts {} to {} s)",
                    seconds(w[1].0 - w[0].0),
                    w[0].1,
                    PLAUSIBLE_CYCLE_S.0,
                    PLAUSIBLE_CYCLE_S.1
                )
            };
            return Err(AnalysisError::InvalidEvent {
                event: w[1].1,
                time_s: w[1].0,
                reason,
            });
        }
        *times.get_mut(side) = strikes.iter().map(|s| s.0).collect();
    }
    Ok(times)
}

/// No gait cycle is shorter than this, a quarter of the shortest walking cycle (below): two
/// heel strikes of one foot closer than that are one strike marked twice, or a mistake, and the
/// cycle between them has next to no samples to normalise.
const MIN_CYCLE_S: f64 = 0.1;

/// Heel strikes in time order, those within half a sample interval of the previous one merged
/// into it (a file that marks one strike twice), with a warning naming them. The caller's are
/// already checked (`given_heel_strikes` refuses any closer than [`MIN_CYCLE_S`]).
pub(super) fn merge_duplicates(
    side: Side,
    source: CycleSource,
    mut strikes: Vec<f64>,
    recording: &Recording,
    warnings: &mut Vec<Warning>,
) -> Vec<f64> {
    strikes.sort_by(f64::total_cmp);
    let tolerance = 0.5 / recording.sample_rate_hz;
    let mut merged: Vec<f64> = Vec::with_capacity(strikes.len());
    let mut dropped: Vec<f64> = Vec::new();
    for t in strikes {
        match merged.last() {
            Some(&previous) if t - previous <= tolerance => dropped.push(t),
            _ => merged.push(t),
        }
    }
    if !dropped.is_empty() {
        const SHOWN: usize = 5;
        let mut list: Vec<String> = dropped.iter().take(SHOWN).map(|t| format!("{t}")).collect();
        if dropped.len() > SHOWN {
            list.push(format!("{} more", dropped.len() - SHOWN));
        }
        warnings.push(Warning::new(
            WarningCode::DuplicateEvents,
            format!(
                "{side} side: {} of {} within half a sample interval ({}) of the one before, \
                 taken as the same heel strike and left out: {} s",
                crate::gait::warning::counted(dropped.len(), "heel strike", "heel strikes"),
                source_name(source),
                seconds(tolerance),
                list.join(", ")
            ),
        ));
    }
    merged
}

/// Refuses a side whose heel strikes (after merging duplicates) leave a cycle shorter than
/// [`MIN_CYCLE_S`]: its cadence and curves would be meaningless, and cannot be left out
/// quietly when it is one of two cycles.
pub(super) fn refuse_short_cycles(
    side: Side,
    source: CycleSource,
    strikes: &[f64],
) -> Result<(), AnalysisError> {
    let Some(w) = strikes.windows(2).find(|w| w[1] - w[0] < MIN_CYCLE_S) else {
        return Ok(());
    };
    let remedy = match source {
        CycleSource::Given => "check the given heel strikes",
        CycleSource::FileEvents => {
            "two of the file's foot-strike events mark the same heel strike, or one is wrong: \
             give the heel strikes instead (heel_strikes; --events on the command line)"
        }
        CycleSource::Detected => {
            "the detection went wrong: give the heel strikes (heel_strikes; --events on the \
             command line)"
        }
    };
    Err(AnalysisError::CycleTooShort {
        side,
        start_s: w[0],
        end_s: w[1],
        duration_s: w[1] - w[0],
        min_s: MIN_CYCLE_S,
        reason: remedy.into(),
    })
}

pub(crate) fn source_name(source: CycleSource) -> &'static str {
    match source {
        CycleSource::Given => "the given heel strikes",
        CycleSource::FileEvents => "the file's foot-strike events",
        CycleSource::Detected => "the detected heel strikes",
    }
}

pub(super) fn heel_strikes_for(
    recording: &Recording,
    side: Side,
    given: &[f64],
) -> Result<(CycleSource, Vec<f64>), String> {
    if !given.is_empty() {
        return Ok((CycleSource::Given, given.to_vec()));
    }
    let (first, last) = (
        recording.times_s.first().copied().unwrap_or(0.0),
        recording.times_s.last().copied().unwrap_or(0.0),
    );
    let from_file: Vec<f64> = recording
        .events
        .iter()
        .filter(|e| e.side == side && e.kind == EventKind::FootStrike)
        .map(|e| e.time_s)
        .filter(|t| (first..=last).contains(t))
        .collect();
    if !from_file.is_empty() {
        return Ok((CycleSource::FileEvents, from_file));
    }
    let knee = recording
        .channel(side, Joint::Knee)
        .ok_or("no heel strikes given and no knee flexion to detect them from")?;
    let detected = detect::heel_strikes(&recording.times_s, knee, recording.sample_rate_hz)?;
    Ok((CycleSource::Detected, detected))
}
