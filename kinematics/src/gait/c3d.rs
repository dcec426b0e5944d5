//! C3D motion-capture files: joint-angle points (component 0 is flexion/extension, flexion
//! positive), the point rate, `POINT:ANGLE_UNITS`, and the `EVENT` group's foot strikes and
//! foot offs with their side.
//!
//! Which points are angles: those `POINT:ANGLES` lists, those named in Plug-in Gait style
//! (`LKneeAngles`, `LKneeAnglesV`, `LKneeAngles_N18`, with or without a subject prefix
//! `Matt:`), or every point when `POINT:UNITS` is an angle unit. Marker trajectories
//! (`LKNE`, `l.hip`, `L.Knee`) and points the file lists as forces, moments or powers are never
//! read as angles unless the caller maps them by label (the key may include or omit the
//! subject prefix).
//!
//! Sample `i` of the point data is frame `first_frame + i`, at `(first_frame - 1 + i) / rate`
//! seconds: Vicon's convention, in which frame 1 is at time 0 and event times are absolute.
//! Frames that the file marks invalid at the start or end of the trial (angles undefined
//! until every marker is seen) are trimmed with a warning; an invalid frame in between is an
//! error, because filling it would be a guess. Only the points the analysis needs (hip and
//! knee, and any the caller maps) decide the trim and can fail the file: an ankle angle with
//! an invalid frame among the kept ones is left out with a warning naming it.
//!
//! Events: `EVENT:TIMES` holds (minutes, seconds) pairs, as a `[2, n]` array or, as Vicon
//! Nexus also writes it, as a flat list of `2n` numbers; c3dio writes a flat list of seconds.
//! Which one a flat list is follows from how many events there are (`EVENT:USED`, else the
//! number of labels). Side and kind come from `EVENT:CONTEXTS` and `EVENT:LABELS` (`Left`,
//! `Foot Strike`), or from the label alone (`LHS`, `RTO`: Qualisys). Events outside the
//! trial's frames (half a frame of tolerance) and duplicates are left out with a warning.

use std::collections::{HashMap, HashSet};
use std::ops::Range;

use super::assemble::{self, RawColumn, RawTable, angle_units_word};
use super::c3d_format::{C3dFile, PointLayout};
use super::channel::{Channel, plug_in_gait_angle_name};
use super::error::{ImportError, Position};
use super::recording::{EventKind, Format, GaitEvent, ImportOptions, Recording, TimeSource};
use super::warning::{Warning, WarningCode, counted};
use crate::excerpt::excerpt;
use crate::mechanism::Side;

/// The most point labels an error lists; a file may have thousands.
const MAX_LISTED_LABELS: usize = 200;

pub(crate) fn import(bytes: &[u8], options: &ImportOptions) -> Result<Recording, ImportError> {
    let file = C3dFile::parse(bytes)?;
    let layout = file.point_layout()?;
    let mut warnings = Vec::new();
    if let Some(stated) = layout.stated_frames {
        warnings.push(Warning::new(
            WarningCode::MissingFrames,
            format!(
                "the file states {stated} frames but its data section holds {} whole frames: \
                 those were read (the file may have been cut short)",
                layout.frames
            ),
        ));
    }
    let angle_channels = angle_points(&file, &layout);
    let mapped = mapped_points(&layout, options)?;
    let selected: Vec<usize> = (0..layout.labels.len())
        .filter(|p| angle_channels.contains_key(p) || mapped.contains(p))
        .collect();
    // The channel of each selected point the analysis can do without.
    let optional: Vec<Option<Channel>> = selected
        .iter()
        .map(|p| {
            angle_channels
                .get(p)
                .copied()
                .filter(|&c| assemble::is_optional(c, mapped.contains(p)))
        })
        .collect();
    let (columns, kept) = read_points(&file, &layout, &selected, &optional, &mut warnings)?;

    let file_rate = (layout.rate_hz.is_finite() && layout.rate_hz > 0.0).then_some(layout.rate_hz);
    let rate = file_rate
        .or(options.sample_rate_hz)
        .ok_or(ImportError::MissingSampleRate)?;
    let time: Vec<f64> = kept
        .clone()
        .map(|i| (layout.first_frame - 1 + i) as f64 / rate)
        .collect();
    let file_units = file
        .strings("POINT", "ANGLE_UNITS")
        .and_then(|s| s.first().and_then(|u| angle_units_word(u)))
        .or_else(|| point_units_are_angles(&file));
    let trial = Trial {
        first_s: (layout.first_frame - 1) as f64 / rate,
        last_s: (layout.first_frame - 1 + layout.frames.max(1) - 1) as f64 / rate,
        kept_s: time.first().copied().zip(time.last().copied()),
        frame_s: 1.0 / rate,
    };
    let events = events(&file, &trial, &mut warnings);
    // The caller's keys may omit the subject prefix: assemble matches the file's own labels.
    let options = ImportOptions {
        mapping: options
            .mapping
            .iter()
            .zip(&mapped)
            .map(|((_, channel), &p)| (column_name(&layout.labels[p]), *channel))
            .collect(),
        ..options.clone()
    };
    let naming: HashMap<String, Channel> = angle_channels
        .iter()
        .map(|(&p, &channel)| (column_name(&layout.labels[p]), channel))
        .collect();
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
        events,
        warnings,
    };
    let name_to_channel = move |name: &str| naming.get(name.trim()).map(|&c| (c, 1.0));
    assemble::assemble(raw, &options, &name_to_channel).map_err(|e| match e {
        ImportError::MissingChannels {
            missing,
            found,
            unrecognised_columns,
        } => ImportError::MissingChannels {
            missing,
            found,
            unrecognised_columns: labels_not_read(&layout, &selected, &unrecognised_columns),
        },
        other => other,
    })
}

/// A point's label as its column is named (and as messages quote it): as the file writes it,
/// or as a short escaped excerpt when it holds control characters or is long, so that no
/// message echoes a terminal escape sequence from a file.
fn column_name(label: &str) -> String {
    let label = label.trim();
    let plain = label.chars().count() <= 64 && !label.chars().any(|c| c.is_control());
    if plain {
        label.to_string()
    } else {
        excerpt(label)
    }
}

/// A label without the subject prefix Vicon adds (`Patient01:LKneeAngles`).
fn bare_label(label: &str) -> &str {
    label.rsplit(':').next().unwrap_or(label).trim()
}

/// `POINT:UNITS` when it is an angle unit: then every point is an angle.
fn point_units_are_angles(file: &C3dFile<'_>) -> Option<super::recording::AngleUnits> {
    file.strings("POINT", "UNITS")
        .and_then(|s| s.first().and_then(|u| angle_units_word(u)))
}

/// The points that are joint angles and the channel each one is, by its label.
fn angle_points(file: &C3dFile<'_>, layout: &PointLayout) -> HashMap<usize, Channel> {
    // Sets: a file may list as many names as it has bytes, and each label is looked up.
    let listed = |name: &str| -> HashSet<String> {
        file.strings("POINT", name)
            .unwrap_or_default()
            .iter()
            .map(|l| bare_label(l).to_ascii_lowercase())
            .collect()
    };
    let angles = listed("ANGLES");
    let not_angles: HashSet<String> = ["MARKERS", "FORCES", "MOMENTS", "POWERS", "SCALARS"]
        .iter()
        .flat_map(|name| listed(name))
        .collect();
    let all_angles = point_units_are_angles(file).is_some();
    let mut found = HashMap::new();
    for (p, label) in layout.labels.iter().enumerate() {
        let bare = bare_label(label);
        let lower = bare.to_ascii_lowercase();
        let pig_name = plug_in_gait_angle_name(bare);
        let is_angle = angles.contains(&lower)
            || (!not_angles.contains(&lower) && (pig_name.is_some() || all_angles));
        if !is_angle {
            continue;
        }
        if let Some(channel) = Channel::recognise(pig_name.unwrap_or(bare)) {
            found.insert(p, channel);
        }
    }
    found
}

/// The point each of the caller's mapping keys names, in the mapping's order: by the label
/// as the file writes it or without its subject prefix, case-insensitively.
fn mapped_points(layout: &PointLayout, options: &ImportOptions) -> Result<Vec<usize>, ImportError> {
    let mut by_label = HashMap::new();
    let mut by_bare_label = HashMap::new();
    for (p, label) in layout.labels.iter().enumerate().rev() {
        // Reversed: the first point of a label is the one kept.
        by_label.insert(label.trim().to_lowercase(), p);
        by_bare_label.insert(bare_label(label).to_lowercase(), p);
    }
    options
        .mapping
        .iter()
        .map(|(key, _)| {
            let key = key.trim();
            by_label
                .get(&key.to_lowercase())
                .or_else(|| by_bare_label.get(&bare_label(key).to_lowercase()))
                .copied()
                .ok_or_else(|| ImportError::MappedColumnNotFound {
                    column: key.to_string(),
                    available: listed_labels(layout.labels.iter().map(String::as_str)),
                })
        })
        .collect()
}

/// Non-empty labels, at most [`MAX_LISTED_LABELS`] of them and then how many more there are.
fn listed_labels<'a>(labels: impl Iterator<Item = &'a str>) -> Vec<String> {
    let labels: Vec<&str> = labels.map(str::trim).filter(|l| !l.is_empty()).collect();
    let mut listed: Vec<String> = labels
        .iter()
        .take(MAX_LISTED_LABELS)
        .map(|l| column_name(l))
        .collect();
    if labels.len() > MAX_LISTED_LABELS {
        listed.push(format!("... and {} more", labels.len() - MAX_LISTED_LABELS));
    }
    listed
}

/// For a missing-channels error: the labels of the points that were not read as a channel,
/// in the file's order (those read but not recognised, and every other point).
fn labels_not_read(layout: &PointLayout, selected: &[usize], unassigned: &[String]) -> Vec<String> {
    let mut read = vec![false; layout.labels.len()];
    for &p in selected {
        read[p] = true;
    }
    // A set: every point may be read and none recognised (POINT:UNITS in degrees).
    let unassigned: HashSet<&str> = unassigned.iter().map(String::as_str).collect();
    listed_labels(
        layout
            .labels
            .iter()
            .enumerate()
            .filter(|(p, label)| !read[*p] || unassigned.contains(column_name(label).as_str()))
            .map(|(_, label)| label.as_str()),
    )
}

/// The first components of the selected points, trimmed to the frames where all the needed
/// ones (`optional` None) are valid; also the range of frame indices kept. An optional point
/// with an invalid or non-finite value among those frames is left out, with a warning.
fn read_points(
    file: &C3dFile<'_>,
    layout: &PointLayout,
    selected: &[usize],
    optional: &[Option<Channel>],
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<RawColumn>, Range<usize>), ImportError> {
    let valid_at = |frame: usize| {
        selected
            .iter()
            .zip(optional)
            .filter(|(_, optional)| optional.is_none())
            .all(|(&p, _)| file.point_x(layout, p, frame).is_some())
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
    for (&p, &optional) in selected.iter().zip(optional) {
        let label = column_name(&layout.labels[p]);
        match point_values(file, layout, p, &label, first..end) {
            Ok(values) => columns.push(RawColumn {
                name: label,
                number: 0,
                unit: None,
                values,
            }),
            Err(why) => match optional {
                Some(channel) => warnings.push(assemble::left_out(channel, &label, why)),
                None => return Err(why),
            },
        }
    }
    Ok((columns, first..end))
}

/// A point's first component over `frames`, every value valid and finite.
fn point_values(
    file: &C3dFile<'_>,
    layout: &PointLayout,
    point: usize,
    label: &str,
    frames: Range<usize>,
) -> Result<Vec<f64>, ImportError> {
    let first = frames.start;
    let mut values = Vec::with_capacity(frames.len());
    for frame in frames {
        let at = || Position::Sample {
            channel: label.to_string(),
            sample: frame - first,
        };
        let value = file
            .point_x(layout, point, frame)
            .ok_or_else(|| ImportError::MissingValue { at: at() })?;
        if !value.is_finite() {
            return Err(ImportError::NotFinite {
                at: at(),
                text: value.to_string(),
            });
        }
        values.push(value);
    }
    Ok(values)
}

/// The trial's time span, for checking event times.
struct Trial {
    /// Times of the file's first and last frames.
    first_s: f64,
    last_s: f64,
    /// Times of the first and last frames kept (None: none kept).
    kept_s: Option<(f64, f64)>,
    frame_s: f64,
}

/// The times of `EVENT:TIMES` in seconds, `count` of them: (minutes, seconds) pairs when the
/// parameter is `[2, n]` or a flat list of twice the count; otherwise seconds (c3dio).
fn event_times(values: &[f64], dims: &[usize], count: Option<usize>) -> Vec<f64> {
    let pairs = match (dims, count) {
        (_, Some(n)) if n > 0 && values.len().is_multiple_of(2) && values.len() / 2 == n => true,
        (_, Some(n)) if values.len() == n => false,
        ([2, _], _) => true,
        _ => false,
    };
    if pairs {
        values.chunks_exact(2).map(|m| 60.0 * m[0] + m[1]).collect()
    } else {
        values.to_vec()
    }
}

/// What an event label and context say: `Foot Strike` + `Left`, or `LHS` alone.
fn side_and_kind(label: &str, context: &str) -> (Option<Side>, Option<EventKind>) {
    let kind_of = |word: &str| match word {
        "footstrike" | "heelstrike" | "footcontact" | "initialcontact" | "hs" | "fs" | "ic" => {
            Some(EventKind::FootStrike)
        }
        "footoff" | "toeoff" | "to" | "fo" => Some(EventKind::FootOff),
        _ => None,
    };
    let side_of = |word: &str| match word {
        "left" | "l" => Some(Side::Left),
        "right" | "r" => Some(Side::Right),
        _ => None,
    };
    let label = label.to_ascii_lowercase().replace([' ', '_', '-', '.'], "");
    let context = context.trim().to_ascii_lowercase();
    if let Some(kind) = kind_of(&label) {
        return (side_of(&context), Some(kind));
    }
    // The side written in the label (`LHS`, `Left Foot Strike`); a context, if any, must agree.
    for prefix in ["left", "right", "l", "r"] {
        if let Some(rest) = label.strip_prefix(prefix)
            && let Some(kind) = kind_of(rest)
        {
            let side = side_of(prefix);
            let agrees = context.is_empty() || side_of(&context) == side;
            return (side.filter(|_| agrees), Some(kind));
        }
    }
    (side_of(&context), None)
}

/// The file's foot strikes and foot offs with a side, inside the trial, without duplicates.
fn events(file: &C3dFile<'_>, trial: &Trial, warnings: &mut Vec<Warning>) -> Vec<GaitEvent> {
    let Some(values) = file.numbers("EVENT", "TIMES") else {
        return Vec::new();
    };
    let labels = file.strings("EVENT", "LABELS").unwrap_or_default();
    let contexts = file.strings("EVENT", "CONTEXTS").unwrap_or_default();
    let stated = file
        .count("EVENT", "USED")
        .or_else(|| (!labels.is_empty()).then_some(labels.len()));
    let times = event_times(&values, file.dims("EVENT", "TIMES").unwrap_or(&[]), stated);
    let used = stated.unwrap_or(times.len()).min(times.len());
    let half_frame = 0.5 * trial.frame_s;
    let describe = |i: usize, time: f64| {
        let text = |list: &[String]| list.get(i).map_or(String::new(), |s| excerpt(s));
        format!("{} {} at {time} s", text(&contexts), text(&labels))
            .trim()
            .to_string()
    };
    let mut events: Vec<GaitEvent> = Vec::new();
    let (mut ignored, mut outside) = (Vec::new(), Vec::new());
    for (i, &time) in times.iter().enumerate().take(used) {
        let label = labels.get(i).map_or("", String::as_str);
        let context = contexts.get(i).map_or("", String::as_str);
        let (Some(side), Some(kind)) = side_and_kind(label, context) else {
            ignored.push(describe(i, time));
            continue;
        };
        if !time.is_finite()
            || time < trial.first_s - half_frame
            || time > trial.last_s + half_frame
        {
            outside.push(describe(i, time));
            continue;
        }
        // An event on the first or last frame, stored as a float32 a little past it, is on it.
        let time_s = match trial.kept_s {
            Some((first, _)) if time < first && time >= first - half_frame => first,
            Some((_, last)) if time > last && time <= last + half_frame => last,
            _ => time,
        };
        events.push(GaitEvent { side, kind, time_s });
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
    if !outside.is_empty() {
        warnings.push(Warning::new(
            WarningCode::EventsOutsideTrial,
            format!(
                "{} outside the trial's frames ({} to {} s) left out: {}",
                counted(outside.len(), "event", "events"),
                trial.first_s,
                trial.last_s,
                outside.join(", ")
            ),
        ));
    }
    events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let mut unique: Vec<GaitEvent> = Vec::with_capacity(events.len());
    let mut duplicates = Vec::new();
    for event in events {
        // Sorted by time: a duplicate is within half a frame of the last one of its kind.
        let twin = unique
            .iter()
            .rev()
            .find(|e| e.side == event.side && e.kind == event.kind);
        match twin {
            Some(t) if event.time_s - t.time_s < half_frame => duplicates.push(event),
            _ => unique.push(event),
        }
    }
    if !duplicates.is_empty() {
        warnings.push(Warning::new(
            WarningCode::DuplicateEvents,
            format!(
                "{} given twice (same side and kind, less than half a frame apart) kept once: {}",
                counted(duplicates.len(), "event", "events"),
                duplicates
                    .iter()
                    .map(|e| format!("{} {:?} at {} s", e.side, e.kind, e.time_s))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    unique
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_event_times_are_pairs_when_there_are_twice_as_many_as_events() {
        // Vicon Nexus: 2n numbers, (minutes, seconds) pairs.
        assert_eq!(
            event_times(&[0.0, 3.05, 1.0, 2.02], &[4], Some(2)),
            vec![3.05, 62.02]
        );
        // c3dio: n seconds.
        assert_eq!(
            event_times(&[0.0, 3.05, 1.0, 2.02], &[4], Some(4)),
            vec![0.0, 3.05, 1.0, 2.02]
        );
        // The specification's [2, n] array.
        assert_eq!(
            event_times(&[0.0, 3.05, 1.0, 2.02], &[2, 2], None),
            vec![3.05, 62.02]
        );
        assert_eq!(event_times(&[0.5, 1.5], &[2], None), vec![0.5, 1.5]);
    }

    #[test]
    fn sides_and_kinds_come_from_the_context_or_the_label() {
        use EventKind::{FootOff, FootStrike};
        let cases = [
            ("Foot Strike", "Left", Some(Side::Left), Some(FootStrike)),
            ("Foot Off", "Right", Some(Side::Right), Some(FootOff)),
            ("LHS", "", Some(Side::Left), Some(FootStrike)),
            ("RHS", "", Some(Side::Right), Some(FootStrike)),
            ("LTO", "", Some(Side::Left), Some(FootOff)),
            ("RTO", "", Some(Side::Right), Some(FootOff)),
            ("Left Foot Strike", "", Some(Side::Left), Some(FootStrike)),
            ("RHS", "Left", None, Some(FootStrike)),
            ("Event", "Left", Some(Side::Left), None),
            ("General", "", None, None),
        ];
        for (label, context, side, kind) in cases {
            assert_eq!(
                side_and_kind(label, context),
                (side, kind),
                "{label} {context}"
            );
        }
    }
}
