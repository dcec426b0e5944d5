//! Which columns of a file become which channels, decided from the names alone before any
//! value is read: the caller's mapping first (by name, with or without a unit suffix or a
//! subject prefix, or by 1-based number), then the names the format recognises; at least the
//! hip and knee of one side. Also the unit a column's name states (`L Knee (deg)`).

use super::channel::{Channel, Joint};
use super::error::ImportError;
use super::recording::{AngleUnits, ImportOptions};
use crate::mechanism::Side;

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

/// A column of the file taken as a channel.
pub(crate) struct Assignment {
    /// Index into the columns given to [`plan`].
    pub column: usize,
    pub channel: Channel,
    pub sign: f64,
    /// Mapped by the caller (values as written) rather than recognised by name.
    pub explicit: bool,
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
