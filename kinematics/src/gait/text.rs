//! Goniometer exports (Biometrics DataLOG-style ASCII, CSV and the like): a table of numbers,
//! optionally preceded by header lines that may state the sample rate (`Sample rate: 1000 Hz`,
//! `Rate=100`) and the units (`Units: deg`); columns may carry their units (`L Knee (deg)`,
//! or a line of units under the names). Vicon Nexus exports are recognised here and read by
//! `nexus`; OpenSim marker files (TRC) are recognised and refused by `trc`.
//!
//! The time column is found by its name (`time`, `t`, `Time (s)`, `time_ms`), also as the
//! last part of a path (`Study.t`, `/time`, `results/time`), as analysis pipelines write it.
//! Columns that hold text (`True`/`False` flags, labels) are ignored and named in a warning,
//! unless the caller maps them or the analysis needs them (then the first bad cell is the
//! error).

use super::assemble::{self, Naming, RawColumn, RawTable, angle_units_word, strip_unit_suffix};
use super::error::{ImportError, quoted_name};
use super::nexus;
use super::recording::{AngleUnits, Format, ImportOptions, Recording, TimeSource};
use super::table::{self, NamesLine, Table};
use super::trc;
use super::warning::{Warning, WarningCode};
use crate::excerpt::excerpt;

pub(crate) fn import(text: &str, options: &ImportOptions) -> Result<Recording, ImportError> {
    if nexus::is_nexus(text) {
        return nexus::import(text, options);
    }
    if trc::is_trc(text) {
        return Err(trc::refusal(text));
    }
    let table = table::read_table(text, 1, NamesLine::Detect)?;
    let mut header_rate = None;
    let mut file_units = None;
    for &(line, text) in &table.header_lines {
        if header_rate.is_none() {
            header_rate = rate_in_header_line(text)
                .transpose()
                .map_err(|reason| ImportError::InvalidHeader { line, reason })?;
        }
        if file_units.is_none() {
            file_units = units_in_header_line(text);
        }
    }
    read_planned(
        &table,
        Format::Csv,
        header_rate,
        file_units,
        options,
        &assemble::recognise,
    )
}

/// Finds the time column (by name: `time`, `t`, `Time (s)`, `time_ms`, ...; or by a `s`/`ms`
/// in the line of units), decides which columns become channels before any value is read,
/// reads only those and the time, and assembles the recording. Shared with the OpenSim
/// reader.
pub(crate) fn read_planned(
    table: &Table<'_>,
    format: Format,
    rate_hz: Option<f64>,
    file_units: Option<AngleUnits>,
    options: &ImportOptions,
    naming: &Naming,
) -> Result<Recording, ImportError> {
    let unit_of = |index: usize| {
        table
            .units
            .as_ref()
            .and_then(|u| u.get(index))
            .map(String::as_str)
    };
    let time_index =
        (0..table.names.len()).find(|&i| time_scale(&table.names[i], unit_of(i)).is_some());
    let ids: Vec<(&str, usize)> = table
        .names
        .iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != time_index)
        .map(|(i, name)| (name.as_str(), i + 1))
        .collect();
    let time_id = time_index.map(|i| (table.names[i].as_str(), i + 1));
    let assignment = assemble::plan(&ids, time_id, options, naming)?;
    // The file's columns to read: time first, then the assigned ones.
    let mut wanted: Vec<usize> = time_index.into_iter().collect();
    let mut optional: Vec<bool> = time_index.iter().map(|_| false).collect();
    wanted.extend(assignment.iter().map(|a| ids[a.column].1 - 1));
    optional.extend(
        assignment
            .iter()
            .map(|a| assemble::is_optional(a.channel, a.explicit)),
    );
    let (mut values, row_lines) = table.read_columns(&wanted, &optional)?;
    let mut warnings = Vec::new();
    let mut time = None;
    let mut time_source = None;
    if let Some(index) = time_index {
        // Time is never optional: a bad cell in it was the error already.
        let mut times = values.remove(0)?;
        let scale = time_scale(&table.names[index], unit_of(index)).unwrap_or(1.0);
        if scale != 1.0 {
            times.iter_mut().for_each(|t| *t *= scale);
        }
        time = Some(times);
        time_source = Some(TimeSource::Column {
            name: table.names[index].clone(),
            milliseconds: scale != 1.0,
        });
    }
    let mut columns = Vec::with_capacity(assignment.len());
    for (a, read) in assignment.iter().zip(values) {
        let (name, number) = ids[a.column];
        let values = match read {
            Ok(values) => values,
            // Only optional columns come back failed: left out, named.
            Err(why) => {
                warnings.push(assemble::left_out(a.channel, name, why));
                continue;
            }
        };
        let unit = strip_unit_suffix(name)
            .1
            .or_else(|| unit_of(number - 1).and_then(angle_units_word));
        columns.push(RawColumn {
            name: name.to_string(),
            number,
            unit,
            values,
        });
    }
    // Text columns nobody asked for: named once, here, not again among the unused ones.
    let text: Vec<usize> = table
        .text_columns
        .iter()
        .copied()
        .filter(|c| !wanted.contains(c))
        .collect();
    if !text.is_empty() {
        warnings.push(text_columns_warning(table, &text));
    }
    let text_names: std::collections::HashSet<&str> =
        text.iter().map(|&c| table.names[c].as_str()).collect();
    let mut unread = assemble::unassigned(&ids, &assignment);
    unread.retain(|name| !text_names.contains(name.as_str()));
    let raw = RawTable {
        format,
        columns,
        time,
        time_column: time_index.map_or(0, |i| i + 1),
        time_source,
        rate_hz,
        file_units,
        row_lines: Some(row_lines),
        events: Vec::new(),
        warnings,
    };
    assemble::assemble_read(raw, options, naming, unread)
}

/// `columns that hold text, not numbers, ignored: in_contact_r (line 2: False)`.
fn text_columns_warning(table: &Table<'_>, text: &[usize]) -> Warning {
    const LISTED: usize = 30;
    let mut listed: Vec<String> = text
        .iter()
        .take(LISTED)
        .map(|&c| {
            let name = quoted_name(&table.names[c]);
            match table.first_cell(c) {
                Some((line, cell)) => format!("{name} (line {line}: {})", excerpt(cell)),
                None => name,
            }
        })
        .collect();
    if text.len() > LISTED {
        listed.push(format!("and {} more", text.len() - LISTED));
    }
    Warning::new(
        WarningCode::NonNumericColumns,
        format!(
            "columns that hold text, not numbers, ignored: {}; map one to a channel only if it \
             holds angles",
            listed.join(", ")
        ),
    )
}

/// Seconds per unit of a time column, from its name (and the unit a line of units gives it),
/// or None when the column is not time.
pub(crate) fn time_scale(name: &str, unit_line: Option<&str>) -> Option<f64> {
    let scale = time_scale_of_name(name)?;
    match unit_line.map(|u| u.trim().to_ascii_lowercase()).as_deref() {
        Some("ms") => Some(0.001),
        _ => Some(scale),
    }
}

/// The time unit of a column name, or None when it does not name time. A path's last part
/// names the column (`Study.t`, `/time`, `results/time (s)`): a name with spaces or a unit in
/// brackets is not a path, so only the part before the unit is split.
fn time_scale_of_name(name: &str) -> Option<f64> {
    let lower = name.trim().to_ascii_lowercase();
    let lower = match lower.find(['(', '[']) {
        Some(unit_at) => {
            let (path, unit) = lower.split_at(unit_at);
            format!("{} {unit}", last_part(path.trim_end()))
        }
        None => last_part(&lower).to_string(),
    };
    let (base, unit) = match lower.rfind(['(', '[']) {
        Some(start) => (
            lower[..start].trim(),
            lower[start + 1..].trim_end_matches([')', ']']).trim(),
        ),
        None => match lower.rsplit_once(['_', ' ']) {
            Some((base, unit @ ("s" | "sec" | "ms"))) => (base, unit),
            _ => (lower.as_str(), ""),
        },
    };
    if !matches!(base, "time" | "t" | "zeit" | "seconds" | "sec") {
        return None;
    }
    match unit {
        "" | "s" | "sec" | "seconds" => Some(1.0),
        "ms" => Some(0.001),
        _ => None,
    }
}

/// `study.t` -> `t`, `/time` -> `time`; a name without a separator as it is. A trailing
/// separator (`time.`) leaves the name whole.
fn last_part(path: &str) -> &str {
    match path.rsplit_once(['.', '/']) {
        Some((_, last)) if !last.is_empty() => last,
        _ => path,
    }
}

/// The sample rate a header line states, if it talks about one: `Sample rate: 1000 Hz`,
/// `Rate=100`, `Sampling frequency 1 kHz`. Err when it names a rate but gives no number.
fn rate_in_header_line(line: &str) -> Option<Result<f64, String>> {
    let lower = line.to_ascii_lowercase();
    // The keyword must end a word: `Generated by ...` does not state a rate.
    let keyword_end = ["frequency", "rate"].iter().find_map(|k| {
        lower
            .match_indices(k)
            .map(|(i, _)| i + k.len())
            .find(|&end| !lower[end..].starts_with(|c: char| c.is_alphabetic()))
    })?;
    let rest = &lower[keyword_end..];
    let start = rest.find(|c: char| c.is_ascii_digit())?;
    let number: String = rest[start..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == ',')
        .collect();
    let after = rest[start + number.len()..].trim_start();
    let Some(value) = table::parse_number(&number, true) else {
        return Some(Err(format!(
            "cannot read the sample rate {}",
            crate::excerpt::excerpt(&number)
        )));
    };
    let scale = if after.starts_with("khz") {
        1000.0
    } else {
        1.0
    };
    Some(Ok(value * scale))
}

/// `Units: deg`, `Angle units = radians`: a header line about units naming an angle unit.
fn units_in_header_line(line: &str) -> Option<AngleUnits> {
    let lower = line.to_ascii_lowercase();
    if !lower.contains("unit") {
        return None;
    }
    lower
        .split(|c: char| !c.is_alphanumeric() && c != '°')
        .find_map(angle_units_word)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_in_header_lines() {
        assert_eq!(
            rate_in_header_line("Sample rate: 1000 Hz"),
            Some(Ok(1000.0))
        );
        assert_eq!(rate_in_header_line("Rate=100"), Some(Ok(100.0)));
        assert_eq!(
            rate_in_header_line("Sampling frequency 1 kHz"),
            Some(Ok(1000.0))
        );
        assert_eq!(rate_in_header_line("Abtastrate; 148,5"), Some(Ok(148.5)));
        assert_eq!(rate_in_header_line("Subject: P12"), None);
        assert_eq!(rate_in_header_line("Generated by DataLOG 5.0"), None);
    }

    #[test]
    fn time_column_names() {
        assert_eq!(time_scale("Time", None), Some(1.0));
        assert_eq!(time_scale("time (s)", None), Some(1.0));
        assert_eq!(time_scale("Time [ms]", None), Some(0.001));
        assert_eq!(time_scale("time_ms", None), Some(0.001));
        assert_eq!(time_scale("Time", Some("ms")), Some(0.001));
        assert_eq!(time_scale("L Knee", None), None);
        assert_eq!(time_scale("time (deg)", None), None);
        assert_eq!(time_scale("Study.t", None), Some(1.0));
        assert_eq!(time_scale("/time", None), Some(1.0));
        assert_eq!(time_scale("results/Time (ms)", None), Some(0.001));
        assert_eq!(time_scale("trial.time_ms", None), Some(0.001));
        assert_eq!(time_scale("Study.tilt", None), None);
        assert_eq!(time_scale("L.Knee", None), None);
    }

    #[test]
    fn units_in_header() {
        assert_eq!(
            units_in_header_line("Units: deg"),
            Some(AngleUnits::Degrees)
        );
        assert_eq!(
            units_in_header_line("Angle units = radians"),
            Some(AngleUnits::Radians)
        );
        assert_eq!(units_in_header_line("Subject: P12"), None);
    }
}
