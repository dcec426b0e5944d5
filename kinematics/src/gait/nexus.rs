//! Vicon Nexus CSV (and tab-separated TXT) exports. The file is a series of sections, each:
//!
//! ```text
//! Model Outputs                                   <- section title
//! 100                                             <- its rate, Hz
//! ,,Matt:LHipAngles,,,Matt:LKneeAngles,,,...      <- names, each over its X, Y, Z columns
//! Frame,Sub Frame,X,Y,Z,X,Y,Z,...                 <- components
//! ,,deg,deg,deg,deg,deg,deg,...                   <- units
//! 1,0,12.3,1.2,-3.4,5.6,,,...                     <- rows; cells may be empty
//! ```
//!
//! Only the `Model Outputs` section holds joint angles: `Trajectories` are marker positions
//! and `Devices` analog channels, never read as angles. An angle output's X component is its
//! flexion (Plug-in Gait), so the X column carries the output's name (`LKneeAngles`, the
//! subject prefix dropped) and the others `LKneeAngles Y`, `LKneeAngles Z`. The time is the
//! frame number over the section's rate. Empty cells of unused columns (kinetics, other
//! outputs) are ignored; an empty cell in a used column is a gap, named by line and column.

use super::assemble::{self, RawColumn, RawTable, angle_units_word};
use super::error::ImportError;
use super::recording::{Format, ImportOptions, Recording, TimeSource};
use super::table::{self, Layout, RowShape, Separator, fields};
use crate::excerpt::excerpt;

/// The section titles of a Nexus export.
const SECTIONS: [&str; 6] = [
    "model outputs",
    "trajectories",
    "devices",
    "joints",
    "segments",
    "events",
];

/// The separator of the title line: a comma (`.csv`) or a tab (`.txt`).
fn separator_of(line: &str) -> Separator {
    if line.contains('\t') {
        Separator::Byte(b'\t')
    } else {
        Separator::Byte(b',')
    }
}

/// A line of nothing but separators (`,,,,`): the end of a section.
fn blank(line: &str) -> bool {
    line.bytes()
        .all(|b| matches!(b, b',' | b'\t' | b' ' | b'\r'))
}

/// The section a line is the title of: its first field a section name, the rest empty.
fn title(line: &str) -> Option<&'static str> {
    let mut f = fields(line, separator_of(line));
    let first = f.next()?.to_ascii_lowercase();
    let name = SECTIONS.iter().find(|s| **s == first)?;
    f.all(str::is_empty).then_some(name)
}

/// Whether text is a Nexus export: its first non-empty line a section title, the next one a
/// rate.
pub(crate) fn is_nexus(text: &str) -> bool {
    let mut lines = text.split('\n').take(64).filter(|l| !blank(l));
    let (Some(first), Some(second)) = (lines.next(), lines.next()) else {
        return false;
    };
    first.len() < 1024
        && title(first).is_some()
        && fields(second, separator_of(second))
            .next()
            .and_then(|f| table::parse_number(f, false))
            .is_some()
}

pub(crate) fn import(text: &str, options: &ImportOptions) -> Result<Recording, ImportError> {
    let lines = table::lines(text, 1, true)?;
    let start = lines
        .iter()
        .position(|(_, l)| title(l) == Some("model outputs"))
        .ok_or_else(|| ImportError::NoData {
            reason: format!(
                "a Vicon Nexus export without a Model Outputs section (it has {}): \
                 trajectories are marker positions and devices analog channels, not joint \
                 angles; export the model outputs (joint angles) from Nexus",
                section_list(&lines)
            ),
        })?;
    let end = lines[start + 1..]
        .iter()
        .position(|(_, l)| title(l).is_some())
        .map_or(lines.len(), |p| start + 1 + p);
    let section = &lines[start..end];
    // The title may be alone on its line: the components line (`Frame,Sub Frame,...`) says.
    let separator = separator_of(section.get(3).map_or(section[0].1, |(_, l)| l));
    let header = |k: usize, what: &str| {
        section
            .get(k)
            .copied()
            .ok_or_else(|| ImportError::InvalidHeader {
                line: section[section.len() - 1].0,
                reason: format!("the Model Outputs section ends before its {what} line"),
            })
    };
    let (rate_line, rate_text) = header(1, "rate")?;
    let rate_field = fields(rate_text, separator).next().unwrap_or("");
    let rate =
        table::parse_number(rate_field, false).ok_or_else(|| ImportError::InvalidHeader {
            line: rate_line,
            reason: format!(
                "the Model Outputs rate must be a number of Hz, not {}",
                excerpt(rate_field)
            ),
        })?;
    let (_, names_text) = header(2, "names")?;
    let (components_line, components_text) = header(3, "components")?;
    let (_, units_text) = header(4, "units")?;
    let components: Vec<&str> = fields(components_text, separator).collect();
    let width = components
        .iter()
        .rposition(|c| !c.is_empty())
        .map_or(0, |p| p + 1);
    if components.len() < 2
        || !components[0].eq_ignore_ascii_case("frame")
        || !components[1].eq_ignore_ascii_case("sub frame")
    {
        return Err(ImportError::InvalidHeader {
            line: components_line,
            reason: "a Nexus section's fourth line must start with Frame, Sub Frame".into(),
        });
    }
    let names = column_names(names_text, &components[..width], separator);
    let units: Vec<&str> = fields(units_text, separator).collect();

    let ids: Vec<(&str, usize)> = names
        .iter()
        .enumerate()
        .skip(2)
        .map(|(i, n)| (n.as_str(), i + 1))
        .collect();
    let naming = |name: &str| assemble::recognise(name.rsplit(':').next().unwrap_or(name));
    let assignment = assemble::plan(&ids, Some(("Frame", 1)), options, &naming)?;
    let mut wanted = vec![0];
    wanted.extend(assignment.iter().map(|a| ids[a.column].1 - 1));
    let mut optional = vec![false];
    optional.extend(
        assignment
            .iter()
            .map(|a| assemble::is_optional(a.channel, a.explicit)),
    );
    let layout = Layout {
        separator,
        decimal_comma: false,
        width,
    };
    let rows = &section[5.min(section.len())..];
    let rows = &rows[..rows
        .iter()
        .position(|(_, l)| blank(l))
        .unwrap_or(rows.len())];
    if rows.is_empty() {
        return Err(ImportError::NoData {
            reason: format!(
                "the Model Outputs section has no rows after its units on line {}",
                section[section.len() - 1].0
            ),
        });
    }
    let (mut values, row_lines) =
        table::read_rows(rows, layout, &names, &wanted, &optional, RowShape::Ragged)?;
    // The frame column is never optional: a bad cell in it was the error already.
    let frames = values.remove(0)?;
    let time = frames.iter().map(|f| (f - 1.0) / rate).collect();
    let mut warnings = Vec::new();
    let mut columns = Vec::with_capacity(assignment.len());
    for (a, read) in assignment.iter().zip(values) {
        let (name, number) = ids[a.column];
        match read {
            Ok(values) => columns.push(RawColumn {
                name: name.to_string(),
                number,
                unit: units.get(number - 1).and_then(|u| angle_units_word(u)),
                values,
            }),
            Err(why) => warnings.push(assemble::left_out(a.channel, name, why)),
        }
    }
    let unread = assemble::unassigned(&ids, &assignment);
    let raw = RawTable {
        format: Format::Csv,
        columns,
        time: Some(time),
        time_column: 1,
        time_source: Some(TimeSource::FileRate),
        rate_hz: Some(rate),
        file_units: None,
        row_lines: Some(row_lines),
        events: Vec::new(),
        warnings,
    };
    assemble::assemble_read(raw, options, &naming, unread)
}

/// `Frame`, `Sub Frame`, then each output's name on its first component (X) and
/// `NAME Y`, `NAME Z` on the others; the subject prefix dropped.
fn column_names(names_line: &str, components: &[&str], separator: Separator) -> Vec<String> {
    let mut names_fields = fields(names_line, separator);
    let mut current = String::new();
    let mut out = Vec::with_capacity(components.len());
    for (c, component) in components.iter().enumerate() {
        let name = names_fields.next().unwrap_or("");
        if c < 2 {
            out.push(component.to_string());
            continue;
        }
        if !name.is_empty() {
            current = name.rsplit(':').next().unwrap_or(name).trim().to_string();
            out.push(current.clone());
        } else if current.is_empty() {
            out.push(format!("column {}", c + 1));
        } else {
            out.push(format!("{current} {component}"));
        }
    }
    out
}

/// `Trajectories, Devices` for a message.
fn section_list(lines: &[(usize, &str)]) -> String {
    let found: Vec<String> = lines
        .iter()
        .filter_map(|(_, l)| title(l))
        .map(|t| {
            let mut s = t.to_string();
            s[..1].make_ascii_uppercase();
            s
        })
        .collect();
    if found.is_empty() {
        "no section".into()
    } else {
        found.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_span_their_components() {
        let names = column_names(
            ",,Matt:LHipAngles,,,Matt:LKneeAngles,,",
            &["Frame", "Sub Frame", "X", "Y", "Z", "X", "Y", "Z"],
            Separator::Byte(b','),
        );
        assert_eq!(
            names,
            [
                "Frame",
                "Sub Frame",
                "LHipAngles",
                "LHipAngles Y",
                "LHipAngles Z",
                "LKneeAngles",
                "LKneeAngles Y",
                "LKneeAngles Z"
            ]
        );
    }

    #[test]
    fn a_nexus_export_is_told_by_its_first_lines() {
        assert!(is_nexus("Model Outputs\n100\n,,A:LHipAngles\n"));
        assert!(is_nexus("\r\nTrajectories,,,\r\n100,,,\r\n"));
        assert!(is_nexus("Devices\t\n1000\n"));
        assert!(!is_nexus("time,L Hip,L Knee\n0,1,2\n"));
        assert!(!is_nexus("Model Outputs\nsubject 1\n"));
    }
}
