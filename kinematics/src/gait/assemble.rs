//! From a parsed table (any format) to a [`Recording`]: columns matched to channels
//! (`column_plan`), units settled and converted (the caller's over a header's, with a
//! warning), angles written modulo a turn unwrapped (`unwrap`), the knee sign settled
//! (`knee_sign`), the time axis built within the rate limits (`time_axis`), and the value and
//! time checks applied. Every parser ends here, so every format gets the same rules and the
//! same error positions. Text readers call [`plan`] on the column names first and parse only
//! the columns it assigns; [`assemble_read`] then names the others as unused.
//!
//! Only hip and knee flexion are needed. A channel the analysis does not need (an ankle the
//! file names, not one the caller mapped) that cannot be used (a value beyond half a turn, a
//! cell that is not a number, units that contradict the caller) is left out with a warning
//! naming it (`channel_left_out`), never a reason to refuse the file.

use std::collections::BTreeMap;
use std::fmt;

use super::channel::{Channel, Joint};
use super::error::{
    ImportError, MAX_ABS_ANGLE_DEG, MAX_SAMPLES, Position, UnitsStatedBy, quoted_name,
};
use super::knee_sign::apply_knee_sign;
use super::recording::{
    AngleUnits, ChannelSource, Format, GaitEvent, ImportOptions, Recording, TimeSource,
};
use super::time_axis::time_axis;
use super::unwrap::{Unwrapped, unwrap_turns};
use super::validate;
use super::warning::{Warning, WarningCode};

pub(crate) use super::column_plan::{
    Assignment, Naming, angle_units_word, plan, recognise, strip_unit_suffix, unassigned,
};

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
/// Whether the analysis can do without a channel: one it does not need (only hip and knee
/// flexion are), found by its name rather than asked for by the caller.
pub(crate) fn is_optional(channel: Channel, explicit: bool) -> bool {
    !explicit && channel.joint == Joint::Ankle
}

/// The warning for an optional channel that could not be used: which, from which column, why.
pub(crate) fn left_out(channel: Channel, column: &str, reason: impl fmt::Display) -> Warning {
    Warning::new(
        WarningCode::ChannelLeftOut,
        format!(
            "{channel} (column {}) left out: {reason}; the analysis needs only hip and knee \
             flexion, so the rest of the file is used",
            quoted_name(column)
        ),
    )
}

pub(crate) fn assemble(
    raw: RawTable,
    options: &ImportOptions,
    naming: &Naming,
) -> Result<Recording, ImportError> {
    assemble_read(raw, options, naming, Vec::new())
}

/// A column's values in degrees, flexion positive, within half a turn, and what settling its
/// units and unwrapping it noticed.
struct Converted {
    values: Vec<f64>,
    units: AngleUnits,
    /// The caller's units replaced the header's.
    overridden: bool,
    /// Nobody stated the units: degrees assumed.
    assumed: bool,
    unwrapped: Option<Unwrapped>,
}

fn convert(
    column: &mut RawColumn,
    a: &Assignment,
    file_units: Option<AngleUnits>,
    options: &ImportOptions,
    position: &dyn Fn(&RawColumn, usize) -> Position,
) -> Result<Converted, ImportError> {
    let (mut overridden, mut assumed) = (false, false);
    let units = match (column.unit, file_units, options.units) {
        // A unit in the column's own name is specific: a caller who says otherwise has the
        // wrong file or the wrong column, and choosing would hide it.
        (Some(own), _, Some(caller)) if own != caller => {
            return Err(ImportError::UnitsConflict {
                column: column.name.clone(),
                file: own,
                caller,
            });
        }
        // A header's blanket statement is often wrong (`inDegrees=no` over degrees): the
        // caller's word wins, and the warning says so.
        (None, Some(header), Some(caller)) if header != caller => {
            overridden = true;
            caller
        }
        (_, _, Some(units)) | (Some(units), _, None) | (None, Some(units), None) => units,
        (None, None, None) => {
            assumed = true;
            AngleUnits::Degrees
        }
    };
    let stated_by_file = options.units.is_none() && (column.unit.is_some() || file_units.is_some());
    if units == AngleUnits::Radians && stated_by_file {
        let beyond = column
            .values
            .iter()
            .position(|v| v.abs() > std::f64::consts::PI);
        if let Some(sample) = beyond {
            return Err(ImportError::ImplausibleRadians {
                at: position(column, sample),
                value: column.values[sample],
                stated_by: if column.unit.is_some() {
                    UnitsStatedBy::ColumnName
                } else {
                    UnitsStatedBy::Header
                },
            });
        }
    }
    let factor = units.to_degrees_factor() * a.sign;
    let mut values = std::mem::take(&mut column.values);
    values.iter_mut().for_each(|v| *v *= factor);
    let unwrapped = unwrap_turns(&mut values);
    if let Some(sample) = values.iter().position(|v| v.abs() > MAX_ABS_ANGLE_DEG) {
        return Err(ImportError::AngleOutOfRange {
            at: position(column, sample),
            channel: a.channel,
            value_deg: values[sample],
        });
    }
    Ok(Converted {
        values,
        units,
        overridden,
        assumed,
        unwrapped,
    })
}

/// `hip_flexion_right (column hip_r): written modulo 360 degrees; ...`.
fn unwrapped_warning(channel: Channel, at: Position, done: &Unwrapped) -> Warning {
    let mut message = format!("{channel}: written modulo 360 degrees; ");
    if let Some((_, from, to)) = done.first_jump {
        message.push_str(&format!(
            "{} of about 360 degrees between samples undone, the first at {at} ({from:.1} to \
             {to:.1} degrees)",
            super::warning::counted(done.jumps, "jump", "jumps")
        ));
    }
    if done.shift_deg != 0.0 {
        if done.first_jump.is_some() {
            message.push_str(", and ");
        }
        message.push_str(&format!(
            "the curve shifted by {:+} degrees into -180..180 ({at})",
            done.shift_deg
        ));
    }
    Warning::new(WarningCode::AngleUnwrapped, message)
}

/// [`assemble`] for a reader that read only the columns [`plan`] assigned: `unread` names the
/// file's other columns (neither time nor a channel), for the warning that lists them.
pub(crate) fn assemble_read(
    raw: RawTable,
    options: &ImportOptions,
    naming: &Naming,
    unread: Vec<String>,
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
    let ids: Vec<(&str, usize)> = columns
        .iter()
        .map(|c| (c.name.as_str(), c.number))
        .collect();
    let assignment = plan(&ids, time_name, options, naming)?;
    let mut ignored: Vec<&str> = unread.iter().map(String::as_str).collect();
    ignored.extend(
        columns
            .iter()
            .enumerate()
            .filter(|(i, _)| !assignment.iter().any(|a| a.column == *i))
            .map(|(_, c)| c.name.as_str()),
    );
    if !ignored.is_empty() {
        // A wide export has hundreds: the first ones and a count say enough.
        const LISTED: usize = 30;
        let mut listed: Vec<String> = ignored
            .iter()
            .take(LISTED)
            .map(|n| quoted_name(n))
            .collect();
        if ignored.len() > LISTED {
            listed.push(format!("and {} more", ignored.len() - LISTED));
        }
        warnings.push(Warning::new(
            WarningCode::IgnoredColumns,
            format!(
                "columns not used (neither time nor a recognised or mapped channel): {}",
                listed.join(", ")
            ),
        ));
    }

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
    let mut overridden = Vec::new();
    let mut channels = BTreeMap::new();
    let mut sources = Vec::new();
    let mut columns = columns;
    for a in &assignment {
        let column = &mut columns[a.column];
        let converted = match convert(column, a, file_units, options, &position) {
            Ok(converted) => converted,
            Err(why) if is_optional(a.channel, a.explicit) => {
                warnings.push(left_out(a.channel, &column.name, why));
                continue;
            }
            Err(why) => return Err(why),
        };
        if converted.overridden {
            overridden.push(column.name.clone());
        }
        if converted.assumed {
            assumed_degrees.push(column.name.clone());
        }
        if let Some(done) = &converted.unwrapped {
            let sample = done.first_jump.map_or(0, |(sample, _, _)| sample);
            warnings.push(unwrapped_warning(a.channel, position(column, sample), done));
        }
        channels.insert(a.channel, converted.values);
        sources.push(ChannelSource {
            channel: a.channel,
            column: column.name.clone(),
            units_in_file: converted.units,
        });
    }
    if let (Some(header), Some(caller), false) = (file_units, options.units, overridden.is_empty())
    {
        warnings.push(Warning::new(
            WarningCode::UnitsOverridden,
            format!(
                "the file's header states {header}, the caller {caller}: {} read as {caller}",
                overridden.join(", ")
            ),
        ));
    }
    apply_knee_sign(
        format,
        &assignment,
        &columns,
        options.knee_sign,
        &mut channels,
        &mut warnings,
    )?;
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
