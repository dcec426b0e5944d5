//! C3D motion-capture files: Plug-in Gait style angle points (`LHipAngles`, `RKneeAngles`, ...;
//! component 0 is flexion/extension, flexion positive), the point rate, `POINT:ANGLE_UNITS`,
//! and the `EVENT` group's Foot Strike / Foot Off events with their side (`CONTEXTS`).
//!
//! Sample `i` of the point data is frame `first_frame + i`, at `(first_frame - 1 + i) / rate`
//! seconds: Vicon's convention, in which frame 1 is at time 0 and event times are absolute.
//! Frames that the file marks invalid at the start or end of the trial (angles undefined
//! until every marker is seen) are trimmed with a warning; an invalid frame in between is an
//! error, because filling it would be a guess.

use super::assemble::{self, RawColumn, RawTable, angle_units_word};
use super::c3d_format::{C3dFile, PointLayout};
use super::error::{ImportError, Position};
use super::recording::{EventKind, Format, GaitEvent, ImportOptions, Recording, TimeSource};
use super::warning::{Warning, WarningCode};
use crate::mechanism::Side;

pub(crate) fn import(bytes: &[u8], options: &ImportOptions) -> Result<Recording, ImportError> {
    let file = C3dFile::parse(bytes)?;
    let layout = file.point_layout()?;
    let mut warnings = Vec::new();
    let selected = selected_points(&layout, options);
    let (columns, kept) = read_points(&file, &layout, &selected, &mut warnings)?;

    let file_rate = (layout.rate_hz.is_finite() && layout.rate_hz > 0.0).then_some(layout.rate_hz);
    let rate = file_rate
        .or(options.sample_rate_hz)
        .ok_or(ImportError::MissingSampleRate)?;
    let time = kept
        .map(|i| (layout.first_frame - 1 + i) as f64 / rate)
        .collect();
    let file_units = file
        .strings("POINT", "ANGLE_UNITS")
        .and_then(|s| s.first().and_then(|u| angle_units_word(u)));
    let raw = RawTable {
        format: Format::C3d,
        columns,
        time: Some(time),
        time_column: 0,
        time_source: Some(if file_rate.is_some() {
            TimeSource::FileRate
        } else {
            TimeSource::CallerRate
        }),
        rate_hz: file_rate,
        file_units,
        row_lines: None,
        events: events(&file, &mut warnings),
        warnings,
    };
    assemble::assemble(raw, options, &assemble::recognise)
}

/// A label without the subject prefix Vicon adds (`Patient01:LKneeAngles`).
fn bare_label(label: &str) -> &str {
    label.rsplit(':').next().unwrap_or(label).trim()
}

/// Points worth reading: recognised angle names, and those the caller maps by label.
fn selected_points(layout: &PointLayout, options: &ImportOptions) -> Vec<usize> {
    (0..layout.labels.len())
        .filter(|&p| {
            let label = bare_label(&layout.labels[p]);
            assemble::recognise(label).is_some()
                || options
                    .mapping
                    .iter()
                    .any(|(key, _)| key.trim().eq_ignore_ascii_case(label))
        })
        .collect()
}

/// The first components of the selected points, trimmed to the frames where all are valid;
/// also the range of frame indices kept.
fn read_points(
    file: &C3dFile<'_>,
    layout: &PointLayout,
    selected: &[usize],
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<RawColumn>, std::ops::Range<usize>), ImportError> {
    let valid_at = |frame: usize| {
        selected
            .iter()
            .all(|&p| file.point_x(layout, p, frame).is_some())
    };
    let first = (0..layout.frames)
        .find(|&f| valid_at(f))
        .unwrap_or(layout.frames);
    let end = (first..layout.frames)
        .rev()
        .find(|&f| valid_at(f))
        .map_or(first, |f| f + 1);
    let trimmed = layout.frames - (end - first);
    if trimmed > 0 && end > first {
        warnings.push(Warning::new(
            WarningCode::TimeGap,
            format!(
                "{trimmed} frames without valid angles at the start or end of the trial were \
                 left out (frames {} to {} kept)",
                layout.first_frame + first,
                layout.first_frame + end - 1
            ),
        ));
    }
    let mut columns = Vec::with_capacity(selected.len());
    for &p in selected {
        let label = bare_label(&layout.labels[p]).to_string();
        let mut values = Vec::with_capacity(end - first);
        for frame in first..end {
            let at = || Position::Sample {
                channel: label.clone(),
                sample: frame - first,
            };
            let value = file
                .point_x(layout, p, frame)
                .ok_or_else(|| ImportError::MissingValue { at: at() })?;
            if !value.is_finite() {
                return Err(ImportError::NotFinite {
                    at: at(),
                    text: value.to_string(),
                });
            }
            values.push(value);
        }
        columns.push(RawColumn {
            name: label,
            number: 0,
            unit: None,
            values,
        });
    }
    Ok((columns, first..end))
}

/// Foot Strike / Foot Off events with a Left or Right context. `EVENT:TIMES` is `[2, n]`
/// (minutes, seconds) by the C3D specification; a one-dimensional list is taken as seconds
/// (c3dio writes it so).
fn events(file: &C3dFile<'_>, warnings: &mut Vec<Warning>) -> Vec<GaitEvent> {
    let Some(values) = file.numbers("EVENT", "TIMES") else {
        return Vec::new();
    };
    let times: Vec<f64> = match file.dims("EVENT", "TIMES") {
        Some([2, _]) => values.chunks_exact(2).map(|m| 60.0 * m[0] + m[1]).collect(),
        _ => values,
    };
    let labels = file.strings("EVENT", "LABELS").unwrap_or_default();
    let contexts = file.strings("EVENT", "CONTEXTS").unwrap_or_default();
    let used = file
        .count("EVENT", "USED")
        .unwrap_or(times.len())
        .min(times.len());
    let mut events = Vec::new();
    let mut ignored = Vec::new();
    for (i, &time) in times.iter().enumerate().take(used) {
        let label = labels.get(i).map_or("", String::as_str);
        let context = contexts.get(i).map_or("", String::as_str);
        let kind = match label
            .to_ascii_lowercase()
            .replace([' ', '_', '-'], "")
            .as_str()
        {
            "footstrike" | "heelstrike" | "footcontact" | "initialcontact" => {
                Some(EventKind::FootStrike)
            }
            "footoff" | "toeoff" => Some(EventKind::FootOff),
            _ => None,
        };
        let side = match context.to_ascii_lowercase().as_str() {
            "left" | "l" => Some(Side::Left),
            "right" | "r" => Some(Side::Right),
            _ => None,
        };
        match (kind, side, time) {
            (Some(kind), Some(side), time_s) if time_s.is_finite() => {
                events.push(GaitEvent { side, kind, time_s })
            }
            _ => ignored.push(format!("{context} {label} at {time} s")),
        }
    }
    if !ignored.is_empty() {
        warnings.push(Warning::new(
            WarningCode::IgnoredEvents,
            format!(
                "events that are not a left or right foot strike or foot off: {}",
                ignored.join(", ")
            ),
        ));
    }
    events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    events
}
