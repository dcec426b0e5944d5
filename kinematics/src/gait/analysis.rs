//! The gait-cycle analysis of a recording: heel strikes per side (the caller's, the file's,
//! or detected), cycles, mean and SD curves, cadence, cycle duration, range of motion and
//! left/right symmetry. The result is what the fit consumes and the service returns.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::channel::{Channel, Joint};
use super::cycles::{self, Cycle, rms_difference};
use super::detect;
use super::error::{AnalysisError, seconds};
use super::normalise::CycleCurve;
use super::recording::{EventKind, Recording};
use super::validate;
use super::walking;
use super::warning::{Warning, WarningCode};
use crate::mechanism::Side;

/// A heel strike the caller knows (from a force plate, a foot switch, video). Without a side
/// it applies to the only side the recording has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeelStrike {
    pub side: Option<Side>,
    pub time_s: f64,
}

#[derive(Debug, Clone, Default)]
pub struct AnalysisOptions {
    /// Heel strikes given by the caller; a side with any of them ignores the file's events
    /// and detection. Those for a side the recording does not have are left out with an
    /// `ignored_events` warning; when none applies, the analysis fails (`no_applicable_event`)
    /// rather than fall back to detection.
    pub heel_strikes: Vec<HeelStrike>,
}

/// Where a side's heel strikes came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum CycleSource {
    /// The caller's list.
    Given,
    /// The file's foot-strike events (C3D `EVENT` group).
    FileEvents,
    /// Detected from the knee curve ([`detect`](super::detect)).
    Detected,
}

/// A value per side; serialised as `{"left": ..., "right": ...}`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BySide<T> {
    pub left: T,
    pub right: T,
}

impl<T> BySide<T> {
    pub fn get(&self, side: Side) -> &T {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    fn get_mut(&mut self, side: Side) -> &mut T {
        match side {
            Side::Left => &mut self.left,
            Side::Right => &mut self.right,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct ChannelSummary {
    pub name: Channel,
    pub samples: usize,
    /// The column or point label it was read from.
    pub source: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct DurationStats {
    pub mean: f64,
    pub sd: f64,
    /// Cycles the figures are computed from (outliers left out).
    pub count: usize,
}

/// Left against right for one joint, from the two sides' mean cycles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Symmetry {
    pub range_of_motion_left_deg: f64,
    pub range_of_motion_right_deg: f64,
    /// Robinson's symmetry index on range of motion: 100 (L - R) / ((L + R) / 2); 0 is
    /// perfect symmetry, positive means the left moves more.
    pub symmetry_index_pct: f64,
    /// Root-mean-square difference of the left and right mean cycles, each from its own heel
    /// strike.
    pub rms_difference_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct GaitAnalysis {
    pub channels: Vec<ChannelSummary>,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub cycle_source: BySide<Option<CycleSource>>,
    /// Every heel strike used, per side, in seconds.
    pub heel_strikes_s: BySide<Vec<f64>>,
    pub cycles: BySide<Vec<Cycle>>,
    /// Per side, the mean % of the gait cycle at which that foot leaves the ground (toe-off):
    /// over the side's included cycles that hold exactly one of the file's foot-off events of
    /// that foot (C3D `EVENT` group: `Foot Off` with context `Left`/`Right`, or `LTO`/`RTO`),
    /// each at 100 (foot off - heel strike) / cycle duration, from the cycle's heel strikes
    /// wherever they came from. Null for a side where no included cycle holds one: files
    /// without foot-off events (every text format), and analyses stored before this field.
    #[serde(default)]
    pub toe_off_percent: BySide<Option<f64>>,
    /// Steps per minute: two steps per cycle, 120 / mean cycle duration.
    pub cadence_steps_per_min: f64,
    /// Both sides' included cycles together.
    pub cycle_duration_s: DurationStats,
    pub cycle_duration_by_side_s: BySide<Option<DurationStats>>,
    /// Per channel, over the included cycles, 101 values (0..100 %).
    pub mean_cycle: BTreeMap<Channel, CycleCurve>,
    pub sd_cycle: BTreeMap<Channel, CycleCurve>,
    /// Per channel, every cycle (included or not), in the order of `cycles` of its side.
    pub every_cycle: BTreeMap<Channel, Vec<CycleCurve>>,
    /// Max minus min of the mean cycle.
    pub range_of_motion_deg: BTreeMap<Channel, f64>,
    /// Per joint with both sides' mean cycles.
    pub symmetry: BTreeMap<Joint, Symmetry>,
    /// The import's warnings, then the analysis's.
    pub warnings: Vec<Warning>,
}

impl GaitAnalysis {
    /// Sides with a mean cycle for both hip and knee: what a fit can use.
    pub fn sides(&self) -> Vec<Side> {
        [Side::Left, Side::Right]
            .into_iter()
            .filter(|&s| {
                self.mean_cycle(s, Joint::Hip).is_some()
                    && self.mean_cycle(s, Joint::Knee).is_some()
            })
            .collect()
    }

    pub fn mean_cycle(&self, side: Side, joint: Joint) -> Option<&[f64; 101]> {
        self.mean_cycle
            .get(&Channel::new(joint, side))
            .map(|c| &c.0)
    }

    pub fn sd_cycle(&self, side: Side, joint: Joint) -> Option<&[f64; 101]> {
        self.sd_cycle.get(&Channel::new(joint, side)).map(|c| &c.0)
    }

    pub fn heel_strikes(&self, side: Side) -> &[f64] {
        self.heel_strikes_s.get(side)
    }

    pub fn included_cycles(&self, side: Side) -> impl Iterator<Item = &Cycle> {
        self.cycles.get(side).iter().filter(|c| c.included())
    }
}

pub fn analyze(
    recording: &Recording,
    options: &AnalysisOptions,
) -> Result<GaitAnalysis, AnalysisError> {
    let sides_present: Vec<Side> = [Side::Left, Side::Right]
        .into_iter()
        .filter(|&s| recording.channels.keys().any(|c| c.side == s))
        .collect();
    let mut warnings = recording.warnings.clone();
    let given = given_heel_strikes(recording, options, &sides_present, &mut warnings)?;
    let mut analysis = GaitAnalysis {
        channels: recording
            .sources
            .iter()
            .map(|s| ChannelSummary {
                name: s.channel,
                samples: recording.samples(),
                source: s.column.clone(),
            })
            .collect(),
        sample_rate_hz: recording.sample_rate_hz,
        duration_s: recording.duration_s(),
        cycle_source: BySide::default(),
        heel_strikes_s: BySide::default(),
        cycles: BySide::default(),
        toe_off_percent: BySide::default(),
        cadence_steps_per_min: 0.0,
        cycle_duration_s: DurationStats {
            mean: 0.0,
            sd: 0.0,
            count: 0,
        },
        cycle_duration_by_side_s: BySide::default(),
        mean_cycle: BTreeMap::new(),
        sd_cycle: BTreeMap::new(),
        every_cycle: BTreeMap::new(),
        range_of_motion_deg: BTreeMap::new(),
        symmetry: BTreeMap::new(),
        warnings: Vec::new(),
    };
    let mut failures = Vec::new();
    let mut still_sides = Vec::new();
    for &side in &sides_present {
        // A side whose hip and knee barely move over the whole recording is not walking,
        // whatever the heel strikes say (its mean cycle cannot move more than that).
        let whole = |joint| recording.channel(side, joint).and_then(walking::range_of);
        if let Some(still) = walking::still_side(
            side,
            whole(Joint::Hip),
            whole(Joint::Knee),
            walking::MeasuredOver::Recording,
        ) {
            failures.push(format!("{side} side: not walking ({})", still.ranges()));
            still_sides.push(still);
            continue;
        }
        let (source, strikes) = match heel_strikes_for(recording, side, given.get(side)) {
            Ok(found) => found,
            Err(reason) => {
                failures.push(format!("{side} side: {reason}"));
                continue;
            }
        };
        let strikes = merge_duplicates(side, source, strikes, recording, &mut warnings);
        refuse_short_cycles(side, source, &strikes)?;
        let channels: Vec<(Channel, &[f64])> = recording
            .channels
            .iter()
            .filter(|(c, _)| c.side == side)
            .map(|(c, v)| (*c, v.as_slice()))
            .collect();
        let result = match cycles::side_cycles(
            &strikes,
            &recording.times_s,
            recording.sample_rate_hz,
            &channels,
        ) {
            Ok(result) => result,
            Err(reason) => {
                failures.push(format!("{side} side: {reason}"));
                continue;
            }
        };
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
            walking::MeasuredOver::MeanCycle,
        ) {
            failures.push(format!("{side} side: not walking ({})", still.ranges()));
            still_sides.push(still);
            continue;
        }
        if result.skipped_pairs > 0 {
            warnings.push(Warning::new(
                WarningCode::IgnoredEvents,
                format!(
                    "{side} side: {} of consecutive heel strikes too far apart to be one cycle \
                     (a heel strike is missing between them)",
                    super::warning::counted(result.skipped_pairs, "pair", "pairs")
                ),
            ));
        }
        warnings.extend(implausible_cycles(side, source, &result.cycles));
        let included: Vec<f64> = result
            .cycles
            .iter()
            .filter(|c| c.included())
            .map(|c| c.duration_s)
            .collect();
        let excluded = result.cycles.len() - included.len();
        if excluded > 0 {
            warnings.push(Warning::new(
                WarningCode::OutlierCycles,
                format!(
                    "{side} side: {excluded} of {} cycles left out of the mean",
                    result.cycles.len()
                ),
            ));
        }
        match included.len() {
            0 => failures.push(format!(
                "{side} side: {} heel strikes give no usable cycle",
                strikes.len()
            )),
            1 => warnings.push(Warning::new(
                WarningCode::SingleCycle,
                format!(
                    "{side} side: only one complete cycle: its mean has no spread (SD is zero)"
                ),
            )),
            _ => {}
        }
        if !included.is_empty() {
            let (mean, sd) = cycles::mean_sd(&included);
            *analysis.cycle_duration_by_side_s.get_mut(side) = Some(DurationStats {
                mean,
                sd,
                count: included.len(),
            });
        }
        *analysis.cycle_source.get_mut(side) = Some(source);
        *analysis.heel_strikes_s.get_mut(side) = strikes;
        *analysis.toe_off_percent.get_mut(side) = toe_off_percent(recording, side, &result.cycles);
        *analysis.cycles.get_mut(side) = result.cycles;
        analysis.every_cycle.extend(result.curves);
        analysis.mean_cycle.extend(result.mean);
        analysis.sd_cycle.extend(result.sd);
    }
    let durations: Vec<f64> = [Side::Left, Side::Right]
        .into_iter()
        .flat_map(|s| {
            analysis
                .included_cycles(s)
                .map(|c| c.duration_s)
                .collect::<Vec<_>>()
        })
        .collect();
    if durations.is_empty() {
        if !still_sides.is_empty() && still_sides.len() == failures.len() {
            return Err(AnalysisError::NotWalking { sides: still_sides });
        }
        let mut reason = if failures.is_empty() {
            "the recording has no channels".to_string()
        } else {
            failures.join("; ")
        };
        // A time axis no gait instrument has (a millisecond column read as seconds, a rate
        // off by a factor) is the likeliest cause: say so and name the fix.
        if let Some(hint) = validate::implausible_rate(recording) {
            reason.push_str("; ");
            reason.push_str(&hint);
        }
        return Err(AnalysisError::NoCompleteCycle { reason });
    }
    for failure in failures {
        warnings.push(Warning::new(WarningCode::SideNotAnalysed, failure));
    }
    let (mean, sd) = cycles::mean_sd(&durations);
    analysis.cycle_duration_s = DurationStats {
        mean,
        sd,
        count: durations.len(),
    };
    analysis.cadence_steps_per_min = 120.0 / mean;
    analysis.range_of_motion_deg = analysis
        .mean_cycle
        .iter()
        .map(|(c, curve)| (*c, curve.range()))
        .collect();
    analysis.symmetry = symmetry(&analysis.mean_cycle);
    analysis.warnings = warnings;
    Ok(analysis)
}

/// The caller's heel strikes per side, checked: finite, inside the recording, sides clear,
/// none given twice. Heel strikes for a side the recording does not have are left out with a
/// warning naming them; when that leaves none at all, the caller's list is refused rather than
/// replaced by detection. Events are numbered from 1 in the caller's order.
fn given_heel_strikes(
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
fn merge_duplicates(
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
                super::warning::counted(dropped.len(), "heel strike", "heel strikes"),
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
fn refuse_short_cycles(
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

fn source_name(source: CycleSource) -> &'static str {
    match source {
        CycleSource::Given => "the given heel strikes",
        CycleSource::FileEvents => "the file's foot-strike events",
        CycleSource::Detected => "the detected heel strikes",
    }
}

/// Cycles of a walk last 0.4 to 4 s (cadence 30 to 300 steps per minute); outside that, the
/// heel strikes are most likely wrong (a typo, a second strike of the same step).
const PLAUSIBLE_CYCLE_S: (f64, f64) = (0.4, 4.0);

/// A warning naming a side's cycles that no walk has (numbered from 1 in time order).
fn implausible_cycles(side: Side, source: CycleSource, cycles: &[Cycle]) -> Option<Warning> {
    let odd: Vec<String> = cycles
        .iter()
        .enumerate()
        .filter(|(_, c)| !(PLAUSIBLE_CYCLE_S.0..=PLAUSIBLE_CYCLE_S.1).contains(&c.duration_s))
        .map(|(k, c)| {
            format!(
                "cycle {} ({:.3} to {:.3} s) lasts {:.3} s",
                k + 1,
                c.start_s,
                c.end_s,
                c.duration_s
            )
        })
        .collect();
    if odd.is_empty() {
        return None;
    }
    const SHOWN: usize = 3;
    let mut list = odd[..odd.len().min(SHOWN)].join(", ");
    if odd.len() > SHOWN {
        list.push_str(&format!(" and {} more", odd.len() - SHOWN));
    }
    let source = source_name(source);
    Some(Warning::new(
        WarningCode::ImplausibleCycleDuration,
        format!(
            "{side} side: {list}, outside the {} to {} s a walking cycle takes (cadence {} to \
             {} steps/min): check {source}",
            PLAUSIBLE_CYCLE_S.0,
            PLAUSIBLE_CYCLE_S.1,
            120.0 / PLAUSIBLE_CYCLE_S.1,
            120.0 / PLAUSIBLE_CYCLE_S.0
        ),
    ))
}

fn heel_strikes_for(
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

/// The mean % of the cycle at which `side`'s foot comes off the ground, over the included
/// cycles holding exactly one of the file's foot-off events of that foot strictly between their
/// heel strikes (a cycle with two has an event wrong, and which one is a guess); None when no
/// included cycle holds one.
fn toe_off_percent(recording: &Recording, side: Side, cycles: &[Cycle]) -> Option<f64> {
    let foot_offs: Vec<f64> = recording
        .events
        .iter()
        .filter(|e| e.side == side && e.kind == EventKind::FootOff)
        .map(|e| e.time_s)
        .collect();
    let percents: Vec<f64> = cycles
        .iter()
        .filter(|c| c.included())
        .filter_map(|c| {
            let mut inside = foot_offs.iter().filter(|&&t| c.start_s < t && t < c.end_s);
            match (inside.next(), inside.next()) {
                (Some(&t), None) => Some(100.0 * (t - c.start_s) / c.duration_s),
                _ => None,
            }
        })
        .collect();
    (!percents.is_empty()).then(|| percents.iter().sum::<f64>() / percents.len() as f64)
}

fn symmetry(mean_cycle: &BTreeMap<Channel, CycleCurve>) -> BTreeMap<Joint, Symmetry> {
    Joint::ALL
        .into_iter()
        .filter_map(|joint| {
            let left = mean_cycle.get(&Channel::new(joint, Side::Left))?;
            let right = mean_cycle.get(&Channel::new(joint, Side::Right))?;
            let (l, r) = (left.range(), right.range());
            let average = 0.5 * (l + r);
            let index = if average > 0.0 {
                100.0 * (l - r) / average
            } else {
                0.0
            };
            Some((
                joint,
                Symmetry {
                    range_of_motion_left_deg: l,
                    range_of_motion_right_deg: r,
                    symmetry_index_pct: index,
                    rms_difference_deg: rms_difference(left, right),
                },
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::recording::GaitEvent;

    /// 12 s of a left knee and hip cycling every 1.1 s, with the given foot-strike events.
    fn with_events(times: &[f64]) -> Recording {
        with_events_and_amplitude(times, 1.0)
    }

    /// The same, hip and knee amplitudes scaled by `scale` (20 and 30 degrees at 1).
    fn with_events_and_amplitude(times: &[f64], scale: f64) -> Recording {
        let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
        let wave = |amplitude: f64| -> Vec<f64> {
            t.iter()
                .map(|t| amplitude * (std::f64::consts::TAU * t / 1.1).sin())
                .collect()
        };
        let mut channels = BTreeMap::new();
        channels.insert(Channel::new(Joint::Hip, Side::Left), wave(20.0 * scale));
        channels.insert(Channel::new(Joint::Knee, Side::Left), wave(30.0 * scale));
        let mut recording = Recording::new(t, channels).unwrap();
        recording.events = times
            .iter()
            .map(|&time_s| GaitEvent {
                side: Side::Left,
                kind: EventKind::FootStrike,
                time_s,
            })
            .collect();
        recording
    }

    #[test]
    fn a_file_event_marked_twice_is_merged_with_a_warning() {
        // 2.2 s twice (and 1.1 s a thousandth of a sample later), out of order: three cycles.
        let recording = with_events(&[2.2, 1.1, 3.3, 2.2, 1.100_000_01, 4.4]);
        let analysis = analyze(&recording, &AnalysisOptions::default()).unwrap();
        assert_eq!(analysis.cycle_source.left, Some(CycleSource::FileEvents));
        assert_eq!(analysis.heel_strikes_s.left, vec![1.1, 2.2, 3.3, 4.4]);
        let warning = analysis
            .warnings
            .iter()
            .find(|w| w.code == WarningCode::DuplicateEvents)
            .unwrap();
        assert!(
            warning.message.starts_with(
                "left side: 2 heel strikes of the file's foot-strike events within half a \
                 sample interval (0.005 s) of the one before"
            ),
            "{}",
            warning.message
        );
        assert!((analysis.cadence_steps_per_min - 120.0 / 1.1).abs() < 1e-9);
    }

    fn foot_off(side: Side, time_s: f64) -> GaitEvent {
        GaitEvent {
            side,
            kind: EventKind::FootOff,
            time_s,
        }
    }

    #[test]
    fn toe_off_is_the_mean_percent_of_the_included_cycles_with_one_foot_off() {
        // Cycles 1.1-2.2, 2.2-3.3, 3.3-4.4, 4.4-5.5 (1.1 s) and 5.5-7.0 (1.5 s: left out on
        // duration). Foot offs at 60 % and 62 % of the first two; two in the third (neither
        // taken); none in the fourth; one in the excluded fifth; a right one (no right side).
        let mut recording = with_events(&[1.1, 2.2, 3.3, 4.4, 5.5, 7.0]);
        recording.events.extend([
            foot_off(Side::Left, 1.1 + 0.60 * 1.1),
            foot_off(Side::Left, 2.2 + 0.62 * 1.1),
            foot_off(Side::Left, 3.5),
            foot_off(Side::Left, 4.0),
            foot_off(Side::Left, 6.4),
            foot_off(Side::Right, 1.8),
        ]);
        let analysis = analyze(&recording, &AnalysisOptions::default()).unwrap();
        let excluded: Vec<bool> = analysis.cycles.left.iter().map(|c| !c.included()).collect();
        assert_eq!(excluded, [false, false, false, false, true]);
        let toe_off = analysis.toe_off_percent.left.unwrap();
        assert!((toe_off - 61.0).abs() < 1e-9, "{toe_off}");
        assert_eq!(analysis.toe_off_percent.right, None);
        let json = serde_json::to_value(&analysis).unwrap();
        assert_eq!(json["toe_off_percent"]["right"], serde_json::Value::Null);
        assert!((json["toe_off_percent"]["left"].as_f64().unwrap() - 61.0).abs() < 1e-9);
    }

    #[test]
    fn toe_off_is_null_without_foot_off_events_and_in_analyses_stored_before_it() {
        let analysis =
            analyze(&with_events(&[1.1, 2.2, 3.3]), &AnalysisOptions::default()).unwrap();
        assert_eq!(
            analysis.toe_off_percent,
            BySide {
                left: None,
                right: None
            }
        );
        // Given heel strikes: the file's foot offs still fall in their cycles.
        let mut recording = with_events(&[]);
        recording.events.push(foot_off(Side::Left, 1.1 + 0.6 * 1.1));
        let options = AnalysisOptions {
            heel_strikes: [1.1, 2.2, 3.3]
                .map(|time_s| HeelStrike { side: None, time_s })
                .to_vec(),
        };
        let given = analyze(&recording, &options).unwrap();
        assert!((given.toe_off_percent.left.unwrap() - 60.0).abs() < 1e-9);

        let mut stored = serde_json::to_value(&analysis).unwrap();
        stored.as_object_mut().unwrap().remove("toe_off_percent");
        let read: GaitAnalysis = serde_json::from_value(stored).unwrap();
        assert_eq!(read, analysis);
    }

    #[test]
    fn a_standing_trial_with_foot_strike_events_is_not_walking() {
        // Plus or minus 0.2 and 0.3 degrees: ranges 0.4 and 0.6 (a hair under, sampled).
        let recording = with_events_and_amplitude(&[1.1, 2.2, 3.3, 4.4], 0.01);
        let err = analyze(&recording, &AnalysisOptions::default()).unwrap_err();
        let AnalysisError::NotWalking { sides } = &err else {
            panic!("{err:?}");
        };
        assert_eq!(sides.len(), 1);
        assert!((sides[0].hip_range_deg.unwrap() - 0.4).abs() < 0.001);
        assert!((sides[0].knee_range_deg.unwrap() - 0.6).abs() < 0.001);
    }

    #[test]
    fn file_events_closer_than_any_cycle_are_refused() {
        // Two frames apart: not one strike marked twice, not a cycle either.
        let recording = with_events(&[1.1, 1.12, 2.2]);
        let err = analyze(&recording, &AnalysisOptions::default()).unwrap_err();
        let AnalysisError::CycleTooShort {
            side,
            start_s,
            end_s,
            ..
        } = &err
        else {
            panic!("{err:?}");
        };
        assert_eq!((*side, *start_s, *end_s), (Side::Left, 1.1, 1.12));
        assert!(
            err.to_string().starts_with(
                "left side: the cycle from 1.100 to 1.120 s lasts 0.020 s, shorter than the 0.1 \
                 s any gait cycle lasts: two of the file's foot-strike events"
            ),
            "{err}"
        );
    }
}

#[cfg(test)]
mod properties {
    use proptest::prelude::*;

    use super::*;
    use crate::gait::recording::GaitEvent;

    proptest! {
        /// Whatever foot-strike events a file holds (repeated, out of order, a hair apart), the
        /// analysis errs or holds only finite figures.
        #[test]
        fn any_file_events_give_finite_figures_or_an_error(
            times in prop::collection::vec(0.0..12.0f64, 0..12),
            repeats in prop::collection::vec((0usize..12, prop::sample::select(vec![0.0, 1e-9, 0.004, 0.02])), 0..4),
        ) {
            let mut recording = tests_support::walk();
            let mut all = times.clone();
            for (r, later) in repeats {
                if let Some(&t) = times.get(r) {
                    all.push(t + later);
                }
            }
            recording.events = all
                .into_iter()
                .map(|time_s| GaitEvent { side: Side::Left, kind: EventKind::FootStrike, time_s })
                .collect();
            if let Ok(a) = analyze(&recording, &AnalysisOptions::default()) {
                prop_assert!(a.cadence_steps_per_min.is_finite());
                prop_assert!(a.cycle_duration_s.mean > 0.0 && a.cycle_duration_s.sd.is_finite());
                for curve in a.mean_cycle.values().chain(a.sd_cycle.values()) {
                    prop_assert!(curve.iter().all(|v| v.is_finite()));
                }
                prop_assert!(a.range_of_motion_deg.values().all(|v| v.is_finite()));
            }
        }
    }

    mod tests_support {
        use super::*;

        /// 12 s of a left hip and knee cycling every 1.1 s at 100 Hz.
        pub fn walk() -> Recording {
            let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
            let wave = |amplitude: f64| -> Vec<f64> {
                t.iter()
                    .map(|t| amplitude * (std::f64::consts::TAU * t / 1.1).sin())
                    .collect()
            };
            let mut channels = BTreeMap::new();
            channels.insert(Channel::new(Joint::Hip, Side::Left), wave(20.0));
            channels.insert(Channel::new(Joint::Knee, Side::Left), wave(30.0));
            Recording::new(t, channels).unwrap()
        }
    }
}
