//! From a parsed table (any format) to a [`Recording`]: columns matched to channels, units
//! settled and converted, the time axis built, and the value and time checks applied. Every
//! parser ends here, so every format gets the same rules and the same error positions.

use std::collections::BTreeMap;

use super::channel::{Channel, Joint};
use super::error::{ImportError, MAX_ABS_ANGLE_DEG, MAX_SAMPLES, Position};
use super::recording::{
    AngleUnits, ChannelSource, Format, GaitEvent, ImportOptions, Recording, TimeSource,
};
use super::validate;
use super::warning::{Warning, WarningCode};
use crate::mechanism::Side;

/// One data column as the parser found it.
pub(crate) struct RawColumn {
    pub name: String,
    /// 1-based field number in a text file (0 when the format has none).
    pub number: usize,
    /// Units the file states for this column (a `(deg)` suffix, say).
    pub unit: Option<AngleUnits>,
    pub values: Vec<f64>,
}

/// A parsed file before channel matching.
pub(crate) struct RawTable {
    pub format: Format,
    pub columns: Vec<RawColumn>,
    /// Seconds per sample, when the file has a time column (or C3D frame times).
    pub time: Option<Vec<f64>>,
    /// 1-based field number of the time column, for error positions.
    pub time_column: usize,
    /// Where `time` came from (Some whenever `time` is).
    pub time_source: Option<TimeSource>,
    /// Rate stated by the file's header.
    pub rate_hz: Option<f64>,
    /// Units the file states for all its angles.
    pub file_units: Option<AngleUnits>,
    /// Text formats: the 1-based line of each sample.
    pub row_lines: Option<Vec<usize>>,
    pub events: Vec<GaitEvent>,
    pub warnings: Vec<Warning>,
}

/// How a format names its columns: the channel and the sign that makes it flexion-positive.
pub(crate) type Naming = dyn Fn(&str) -> Option<(Channel, f64)>;

/// The naming of goniometer exports and C3D: the recognised spellings, signs as written.
pub(crate) fn recognise(name: &str) -> Option<(Channel, f64)> {
    Channel::recognise(strip_unit_suffix(name).0).map(|c| (c, 1.0))
}

/// `L Knee (deg)` -> (`L Knee`, Some(degrees)); also `[rad]`. Time units are not angle units.
pub(crate) fn strip_unit_suffix(name: &str) -> (&str, Option<AngleUnits>) {
    let trimmed = name.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let Some(inner) = trimmed.strip_suffix(close)
            && let Some(start) = inner.rfind(open)
        {
            let unit = angle_units_word(&inner[start + 1..]);
            return (inner[..start].trim_end(), unit);
        }
    }
    // `knee_flex_deg`: a unit word glued on with an underscore.
    if let Some((base, word)) = trimmed.rsplit_once('_')
        && let Some(unit) = angle_units_word(word)
    {
        return (base, Some(unit));
    }
    (trimmed, None)
}

/// `deg`, `degrees`, `°`, `rad`, `radians` (any case).
pub(crate) fn angle_units_word(word: &str) -> Option<AngleUnits> {
    match word.trim().to_ascii_lowercase().as_str() {
        "deg" | "degree" | "degrees" | "°" => Some(AngleUnits::Degrees),
        "rad" | "radian" | "radians" => Some(AngleUnits::Radians),
        _ => None,
    }
}

pub(crate) fn assemble(
    raw: RawTable,
    options: &ImportOptions,
    naming: &Naming,
) -> Result<Recording, ImportError> {
    let RawTable {
        format,
        columns,
        time,
        time_column,
        time_source,
        rate_hz,
        file_units,
        row_lines,
        events,
        mut warnings,
    } = raw;
    let samples = time
        .as_ref()
        .map(Vec::len)
        .or_else(|| columns.first().map(|c| c.values.len()))
        .unwrap_or(0);
    if samples > MAX_SAMPLES {
        return Err(ImportError::TooManySamples {
            limit: MAX_SAMPLES,
            found: samples,
        });
    }
    if samples == 0 {
        return Err(ImportError::NoData {
            reason: "the file has no samples".into(),
        });
    }
    let time_name = match &time_source {
        Some(TimeSource::Column { name, .. }) => Some((name.as_str(), time_column)),
        _ => None,
    };
    let assignment = assign_channels(&columns, time_name, options, naming)?;
    let ignored: Vec<&str> = columns
        .iter()
        .enumerate()
        .filter(|(i, _)| !assignment.iter().any(|a| a.column == *i))
        .map(|(_, c)| c.name.as_str())
        .collect();
    if !ignored.is_empty() {
        warnings.push(Warning::new(
            WarningCode::IgnoredColumns,
            format!(
                "columns not used (neither time nor a recognised or mapped channel): {}",
                ignored.join(", ")
            ),
        ));
    }
    require_a_full_side(&assignment, &columns)?;

    let position = |column: &RawColumn, sample: usize| match &row_lines {
        Some(lines) => Position::Cell {
            line: lines[sample],
            column: column.number,
            column_name: column.name.clone(),
        },
        None => Position::Sample {
            channel: column.name.clone(),
            sample,
        },
    };

    let mut assumed_degrees = Vec::new();
    let mut channels = BTreeMap::new();
    let mut sources = Vec::new();
    let mut columns = columns;
    for a in &assignment {
        let column = &mut columns[a.column];
        let stated = column.unit.or(file_units);
        let units = match (stated, options.units) {
            (Some(file), Some(caller)) if file != caller => {
                return Err(ImportError::UnitsConflict {
                    column: column.name.clone(),
                    file,
                    caller,
                });
            }
            (_, Some(units)) | (Some(units), None) => units,
            (None, None) => {
                assumed_degrees.push(column.name.clone());
                AngleUnits::Degrees
            }
        };
        let factor = units.to_degrees_factor() * a.sign;
        let mut values = std::mem::take(&mut column.values);
        for (sample, v) in values.iter_mut().enumerate() {
            *v *= factor;
            if v.abs() > MAX_ABS_ANGLE_DEG {
                return Err(ImportError::AngleOutOfRange {
                    at: position(column, sample),
                    channel: a.channel.name(),
                    value_deg: *v,
                });
            }
        }
        channels.insert(a.channel, values);
        sources.push(ChannelSource {
            channel: a.channel,
            column: column.name.clone(),
            units_in_file: units,
        });
    }
    if !assumed_degrees.is_empty() {
        warnings.push(Warning::new(
            WarningCode::UnitsAssumedDegrees,
            format!(
                "neither the file nor the caller states the units of {}: assumed degrees \
                 (state them to silence this warning)",
                assumed_degrees.join(", ")
            ),
        ));
    }

    let (times_s, sample_rate_hz, time_source) = time_axis(
        time.map(|t| (t, time_source.unwrap_or(TimeSource::Given))),
        samples,
        rate_hz,
        options.sample_rate_hz,
        &mut warnings,
    )?;
    validate::check_times_increase(&times_s, |sample| match &row_lines {
        Some(lines) => Position::Cell {
            line: lines[sample],
            column: time_column,
            column_name: match &time_source {
                TimeSource::Column { name, .. } => name.clone(),
                _ => "time".into(),
            },
        },
        None => Position::Sample {
            channel: "time".into(),
            sample,
        },
    })?;
    let mut recording = Recording {
        format,
        sample_rate_hz,
        times_s,
        time_source,
        channels,
        sources,
        events,
        warnings,
    };
    let found = validate::recording_warnings(&recording, row_lines.as_deref());
    recording.warnings.extend(found);
    Ok(recording)
}

struct Assignment {
    column: usize,
    channel: Channel,
    sign: f64,
}

/// Explicit mappings first; then names the format recognises, for channels still free.
/// `time`: the name and 1-based number of the file's time column, which cannot be mapped.
fn assign_channels(
    columns: &[RawColumn],
    time: Option<(&str, usize)>,
    options: &ImportOptions,
    naming: &Naming,
) -> Result<Vec<Assignment>, ImportError> {
    let mut assignment: Vec<Assignment> = Vec::new();
    for (key, channel) in &options.mapping {
        let Some(column) = find_column(columns, key) else {
            if let Some((name, number)) = time
                && names_column(name, number, key)
            {
                return Err(ImportError::MappedTimeColumn {
                    column: key.clone(),
                    time_column: name.to_string(),
                });
            }
            let mut available: Vec<(usize, String)> =
                columns.iter().map(|c| (c.number, c.name.clone())).collect();
            if let Some((name, number)) = time {
                available.push((number, name.to_string()));
                available.sort_by_key(|(number, _)| *number);
            }
            return Err(ImportError::MappedColumnNotFound {
                column: key.clone(),
                available: available.into_iter().map(|(_, name)| name).collect(),
            });
        };
        if let Some(other) = assignment.iter().find(|a| a.channel == *channel) {
            return Err(ImportError::DuplicateChannel {
                channel: channel.name(),
                columns: [
                    columns[other.column].name.clone(),
                    columns[column].name.clone(),
                ],
            });
        }
        // An explicit mapping states the sign convention too: the values are taken as written.
        assignment.push(Assignment {
            column,
            channel: *channel,
            sign: 1.0,
        });
    }
    let explicit = assignment.len();
    for (index, column) in columns.iter().enumerate() {
        if assignment.iter().any(|a| a.column == index) {
            continue;
        }
        let Some((channel, sign)) = naming(&column.name) else {
            continue;
        };
        match assignment.iter().position(|a| a.channel == channel) {
            Some(p) if p < explicit => continue,
            Some(p) => {
                return Err(ImportError::DuplicateChannel {
                    channel: channel.name(),
                    columns: [
                        columns[assignment[p].column].name.clone(),
                        column.name.clone(),
                    ],
                });
            }
            None => assignment.push(Assignment {
                column: index,
                channel,
                sign,
            }),
        }
    }
    Ok(assignment)
}

/// A column by name (case-insensitive, with or without its unit suffix) or 1-based number.
fn find_column(columns: &[RawColumn], key: &str) -> Option<usize> {
    columns
        .iter()
        .position(|c| names_column(&c.name, 0, key))
        .or_else(|| columns.iter().position(|c| names_column("", c.number, key)))
}

/// Whether a mapping key names a column: its name (case-insensitive, with or without its unit
/// suffix) or its 1-based number (0: none).
fn names_column(name: &str, number: usize, key: &str) -> bool {
    let key = key.trim();
    (!name.is_empty()
        && (name.trim().eq_ignore_ascii_case(key)
            || strip_unit_suffix(name).0.eq_ignore_ascii_case(key)))
        || (number > 0 && key.parse() == Ok(number))
}

/// The fit needs the hip and the knee of at least one leg.
fn require_a_full_side(
    assignment: &[Assignment],
    columns: &[RawColumn],
) -> Result<(), ImportError> {
    let has = |joint, side| {
        assignment
            .iter()
            .any(|a| a.channel == Channel::new(joint, side))
    };
    let complete = |side| has(Joint::Hip, side) && has(Joint::Knee, side);
    if complete(Side::Left) || complete(Side::Right) {
        return Ok(());
    }
    let mut missing = Vec::new();
    for side in [Side::Left, Side::Right] {
        let started = has(Joint::Hip, side) || has(Joint::Knee, side);
        let nothing_started = !has(Joint::Hip, Side::Left)
            && !has(Joint::Knee, Side::Left)
            && !has(Joint::Hip, Side::Right)
            && !has(Joint::Knee, Side::Right);
        if started || nothing_started {
            for joint in [Joint::Hip, Joint::Knee] {
                if !has(joint, side) {
                    missing.push(Channel::new(joint, side).name());
                }
            }
        }
    }
    let mut found: Vec<Channel> = assignment.iter().map(|a| a.channel).collect();
    found.sort();
    Err(ImportError::MissingChannels {
        missing,
        found: found.iter().map(|c| c.name()).collect(),
        unrecognised_columns: columns
            .iter()
            .enumerate()
            .filter(|(i, _)| !assignment.iter().any(|a| a.column == *i))
            .map(|(_, c)| c.name.clone())
            .collect(),
    })
}

/// Sample times: the file's time column when it has one, otherwise the caller's rate, otherwise
/// the header's. A stated rate that disagrees with the time column is reported, not obeyed.
fn time_axis(
    time: Option<(Vec<f64>, TimeSource)>,
    samples: usize,
    header_rate: Option<f64>,
    caller_rate: Option<f64>,
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<f64>, f64, TimeSource), ImportError> {
    for rate_hz in [header_rate, caller_rate].into_iter().flatten() {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(ImportError::InvalidSampleRate { rate_hz });
        }
    }
    if let Some((times, source)) = time {
        let rate = validate::stepping_rate_hz(&times)
            .unwrap_or(caller_rate.or(header_rate).unwrap_or(0.0));
        for (who, stated) in [("caller", caller_rate), ("file header", header_rate)] {
            if let Some(stated) = stated
                && rate > 0.0
                && (stated - rate).abs() > 0.01 * rate
            {
                warnings.push(Warning::new(
                    WarningCode::SampleRateMismatch,
                    format!(
                        "the {who} states {stated} Hz but the time column steps at {rate:.3} Hz: \
                         the time column is used"
                    ),
                ));
            }
        }
        if rate > 0.0 {
            // A stated rate the column agrees with is the exact nominal rate.
            let agreeing = [caller_rate, header_rate]
                .into_iter()
                .flatten()
                .find(|stated| (stated - rate).abs() <= 0.01 * rate);
            return Ok((times, agreeing.unwrap_or(rate), source));
        }
        // A single sample: no step to measure, so a stated rate or nothing.
        return Ok((times, caller_rate.or(header_rate).unwrap_or(1.0), source));
    }
    let (rate, source) = match (caller_rate, header_rate) {
        (Some(caller), Some(header)) => {
            if (caller - header).abs() > 1e-9 * header {
                warnings.push(Warning::new(
                    WarningCode::SampleRateMismatch,
                    format!("the file header states {header} Hz; the caller's {caller} Hz is used"),
                ));
            }
            (caller, TimeSource::CallerRate)
        }
        (Some(rate), None) => (rate, TimeSource::CallerRate),
        (None, Some(rate)) => (rate, TimeSource::FileRate),
        (None, None) => return Err(ImportError::MissingSampleRate),
    };
    let times = (0..samples).map(|i| i as f64 / rate).collect();
    Ok((times, rate, source))
}
