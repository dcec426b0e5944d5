//! From a parsed table (any format) to a [`Recording`]: columns matched to channels, units
//! settled and converted (the caller's over a header's, with a warning), the knee sign
//! settled (OpenSim: from the data), the time axis built within the rate limits, and the value
//! and time checks applied. Every parser ends here, so every format gets the same rules and
//! the same error positions. Text readers call [`plan`] on the column names first and parse
//! only the columns it assigns; [`assemble_read`] then names the others as unused.

use std::collections::BTreeMap;

use super::channel::{Channel, Joint};
use super::error::{
    ImportError, MAX_ABS_ANGLE_DEG, MAX_SAMPLE_RATE_HZ, MAX_SAMPLES, MIN_SAMPLE_RATE_HZ, Position,
    RateStatedBy, UnitsStatedBy, quoted_name,
};
use super::recording::{
    AngleUnits, ChannelSource, Format, GaitEvent, ImportOptions, KneeSign, Recording, TimeSource,
};
use super::validate;
use super::walking::{self, MIN_WALKING_KNEE_RANGE_DEG};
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
    assemble_read(raw, options, naming, Vec::new())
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
        let units = match (column.unit, file_units, options.units) {
            // A unit in the column's own name is specific: a caller who says otherwise has
            // the wrong file or the wrong column, and choosing would hide it.
            (Some(own), _, Some(caller)) if own != caller => {
                return Err(ImportError::UnitsConflict {
                    column: column.name.clone(),
                    file: own,
                    caller,
                });
            }
            // A header's blanket statement is often wrong (`inDegrees=no` over degrees):
            // the caller's word wins, and the warning says so.
            (None, Some(header), Some(caller)) if header != caller => {
                overridden.push(column.name.clone());
                caller
            }
            (_, _, Some(units)) | (Some(units), _, None) | (None, Some(units), None) => units,
            (None, None, None) => {
                assumed_degrees.push(column.name.clone());
                AngleUnits::Degrees
            }
        };
        let stated_by_file =
            options.units.is_none() && (column.unit.is_some() || file_units.is_some());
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
        for (sample, v) in values.iter_mut().enumerate() {
            *v *= factor;
            if v.abs() > MAX_ABS_ANGLE_DEG {
                return Err(ImportError::AngleOutOfRange {
                    at: position(column, sample),
                    channel: a.channel,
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

/// A column of the file taken as a channel.
pub(crate) struct Assignment {
    /// Index into the columns given to [`plan`].
    pub column: usize,
    pub channel: Channel,
    sign: f64,
    /// Mapped by the caller (values as written) rather than recognised by name.
    explicit: bool,
}

/// The names of the columns [`plan`] assigned no channel, in file order.
pub(crate) fn unassigned(columns: &[(&str, usize)], assignment: &[Assignment]) -> Vec<String> {
    columns
        .iter()
        .enumerate()
        .filter(|(i, _)| !assignment.iter().any(|a| a.column == *i))
        .map(|(_, (name, _))| name.to_string())
        .collect()
}

/// Which columns become which channels, checked before any value is read: the mapping and
/// the recognised names, and a full side (hip and knee) at least. `columns`: (name, 1-based
/// number) of each column but time; `time`: the time column's, which cannot be mapped.
pub(crate) fn plan(
    columns: &[(&str, usize)],
    time: Option<(&str, usize)>,
    options: &ImportOptions,
    naming: &Naming,
) -> Result<Vec<Assignment>, ImportError> {
    let assignment = assign_channels(columns, time, options, naming)?;
    require_a_full_side(&assignment, columns)?;
    Ok(assignment)
}

/// Explicit mappings first; then names the format recognises, for channels still free.
fn assign_channels(
    columns: &[(&str, usize)],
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
            let mut available: Vec<(usize, String)> = columns
                .iter()
                .map(|&(name, number)| (number, name.to_string()))
                .collect();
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
                channel: *channel,
                columns: [
                    columns[other.column].0.to_string(),
                    columns[column].0.to_string(),
                ],
            });
        }
        // An explicit mapping states the sign convention too: the values are taken as written.
        assignment.push(Assignment {
            column,
            channel: *channel,
            sign: 1.0,
            explicit: true,
        });
    }
    let explicit = assignment.len();
    for (index, &(name, _)) in columns.iter().enumerate() {
        if assignment.iter().any(|a| a.column == index) {
            continue;
        }
        let Some((channel, sign)) = naming(name) else {
            continue;
        };
        match assignment.iter().position(|a| a.channel == channel) {
            Some(p) if p < explicit => continue,
            Some(p) => {
                return Err(ImportError::DuplicateChannel {
                    channel,
                    columns: [
                        columns[assignment[p].column].0.to_string(),
                        name.to_string(),
                    ],
                });
            }
            None => assignment.push(Assignment {
                column: index,
                channel,
                sign,
                explicit: false,
            }),
        }
    }
    Ok(assignment)
}

/// A column by name (case-insensitive, with or without its unit suffix) or 1-based number.
fn find_column(columns: &[(&str, usize)], key: &str) -> Option<usize> {
    columns
        .iter()
        .position(|&(name, _)| names_column(name, 0, key))
        .or_else(|| {
            columns
                .iter()
                .position(|&(_, number)| names_column("", number, key))
        })
}

/// Whether a mapping key names a column: its name (case-insensitive, with or without its unit
/// suffix) or its 1-based number (0: none).
/// A subject prefix (`Patient 1:LKneeAngles`, as Vicon shows labels) may be on either side.
fn names_column(name: &str, number: usize, key: &str) -> bool {
    let key = key.trim();
    let bare = |s: &str| s.rsplit(':').next().unwrap_or(s).trim().to_string();
    (!name.is_empty()
        && (name.trim().eq_ignore_ascii_case(key)
            || strip_unit_suffix(name).0.eq_ignore_ascii_case(key)
            || (key.contains(':') || name.contains(':'))
                && bare(name).eq_ignore_ascii_case(&bare(key))))
        || (number > 0 && key.parse() == Ok(number))
}

/// The fit needs the hip and the knee of at least one leg.
fn require_a_full_side(
    assignment: &[Assignment],
    columns: &[(&str, usize)],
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
                    missing.push(Channel::new(joint, side));
                }
            }
        }
    }
    let mut found: Vec<Channel> = assignment.iter().map(|a| a.channel).collect();
    found.sort();
    Err(ImportError::MissingChannels {
        missing,
        found,
        unrecognised_columns: columns
            .iter()
            .enumerate()
            .filter(|(i, _)| !assignment.iter().any(|a| a.column == *i))
            .map(|(_, &(name, _))| name.to_string())
            .collect(),
    })
}

/// Below this share of positive samples a knee column is flexion negative, above one minus it
/// flexion positive; in between the data cannot say (a real knee flexion curve is positive
/// for 90 % of a cycle or more, in either convention's own sign).
const KNEE_SIGN_CLEAR_SHARE: f64 = 0.25;

/// The caller's knee sign, or for OpenSim coordinates the one the data show.
fn apply_knee_sign(
    format: Format,
    assignment: &[Assignment],
    columns: &[RawColumn],
    knee_sign: KneeSign,
    channels: &mut BTreeMap<Channel, Vec<f64>>,
    warnings: &mut Vec<Warning>,
) -> Result<(), ImportError> {
    let knees = assignment.iter().filter(|a| a.channel.joint == Joint::Knee);
    let negate: Vec<Channel> = match knee_sign {
        KneeSign::FlexionPositive => return Ok(()),
        KneeSign::FlexionNegative => knees.map(|a| a.channel).collect(),
        KneeSign::Auto if format != Format::Mot => return Ok(()),
        KneeSign::Auto => {
            let decided: Vec<&Assignment> = knees.filter(|a| !a.explicit).collect();
            if decided.is_empty() {
                return Ok(());
            }
            let (positive, total) = decided
                .iter()
                .filter_map(|a| channels.get(&a.channel))
                .flatten()
                .fold((0usize, 0usize), |(p, n), &v| {
                    (p + usize::from(v > 0.0), n + 1)
                });
            let share = positive as f64 / total.max(1) as f64;
            let names = decided
                .iter()
                .map(|a| columns[a.column].name.as_str())
                .collect::<Vec<_>>()
                .join(", ");
            if share >= 1.0 - KNEE_SIGN_CLEAR_SHARE {
                warnings.push(Warning::new(
                    WarningCode::KneeSignChosen,
                    format!(
                        "{names}: positive in {:.0} % of the samples, so read as flexion \
                         positive (the Rajagopal model's convention, as OpenCap writes it); if \
                         not, state it (knee_sign, --knee-sign flexion-negative)",
                        100.0 * share
                    ),
                ));
                return Ok(());
            }
            let still = decided.iter().all(|a| {
                channels.get(&a.channel).and_then(|v| walking::range_of(v))
                    < Some(walking::MIN_WALKING_KNEE_RANGE_DEG)
            });
            if share > KNEE_SIGN_CLEAR_SHARE && still {
                // A knee that barely moves (a static pose, a standing trial) straddles zero in
                // either convention: the data cannot tell, and the analysis refuses the trial
                // as not walking anyway. OpenSim's own models' convention is taken, and said.
                warnings.push(Warning::new(
                    WarningCode::KneeSignChosen,
                    format!(
                        "{names}: the knee moves less than {MIN_WALKING_KNEE_RANGE_DEG} degrees, \
                         too little to read its sign convention from the data; read as flexion \
                         negative (the gait2354/gait2392 models' convention) and negated; if \
                         not, state it (knee_sign, --knee-sign flexion-positive)"
                    ),
                ));
                negate_all(decided.iter().map(|a| a.channel), channels);
                return Ok(());
            }
            if share > KNEE_SIGN_CLEAR_SHARE {
                return Err(ImportError::KneeSignUndecided {
                    columns: names,
                    positive_share: share,
                });
            }
            warnings.push(Warning::new(
                WarningCode::KneeSignChosen,
                format!(
                    "{names}: negative in {:.0} % of the samples, so read as flexion negative \
                     (the gait2354/gait2392 models' convention) and negated; if not, state it \
                     (knee_sign, --knee-sign flexion-positive)",
                    100.0 * (1.0 - share)
                ),
            ));
            decided.iter().map(|a| a.channel).collect()
        }
    };
    negate_all(negate, channels);
    Ok(())
}

fn negate_all(
    negate: impl IntoIterator<Item = Channel>,
    channels: &mut BTreeMap<Channel, Vec<f64>>,
) {
    for channel in negate {
        if let Some(values) = channels.get_mut(&channel) {
            values.iter_mut().for_each(|v| *v = -*v);
        }
    }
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
    for (rate_hz, source) in [
        (header_rate, RateStatedBy::FileHeader),
        (caller_rate, RateStatedBy::Caller),
    ] {
        if let Some(rate_hz) = rate_hz {
            check_rate(rate_hz, source)?;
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
            if let TimeSource::Column { name, .. } = &source {
                check_rate(rate, RateStatedBy::TimeColumn { name: name.clone() })?;
            }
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

/// A rate the detector and the time axis can work with: finite, 1 Hz to 100 kHz.
fn check_rate(rate_hz: f64, source: RateStatedBy) -> Result<(), ImportError> {
    if (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&rate_hz) {
        Ok(())
    } else {
        Err(ImportError::SampleRateOutOfRange {
            rate_hz,
            stated_by: source,
        })
    }
}
