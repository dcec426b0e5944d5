//! OpenSim `.mot` / `.sto`: `key=value` header lines up to `endheader` (`inDegrees=yes|no`),
//! then a tab-separated table with a `time` column. Coordinates keep OpenSim's names
//! (`hip_flexion_r`, `knee_angle_l`, `ankle_angle_r`); OpenSim 4 state files write them as
//! paths (`/jointset/knee_r/knee_angle_r/value`). The knee's sign depends on the model
//! (gait2354/gait2392: negative in flexion; Rajagopal, OpenCap: positive): the knee columns
//! are read as written here and `assemble` settles the sign from the data or the caller's
//! `knee_sign`. Only the columns used are parsed, so a 165-column result costs what its
//! angles do. Some writers (pyomeca, spreadsheets) save the whole file comma-separated, the
//! header lines padded with empty fields (`endheader,,,`, `inDegrees=yes,,,`): the padding
//! is not part of a header line, and the table's separator is detected from its rows.

use super::assemble;
use super::channel::{Channel, Joint};
use super::error::ImportError;
use super::recording::{AngleUnits, Format, ImportOptions, Recording};
use super::table::{self, NamesLine};
use super::text;
use crate::excerpt::excerpt;
use crate::mechanism::Side;

/// Whether text starts as an OpenSim file does: `key=value` lines (or a title) up to an
/// `endheader` line within its first lines, before any row of data.
pub(crate) fn is_opensim(text: &str) -> bool {
    text.lines().take(64).any(is_endheader)
}

/// A header line without its padding: the trailing empty fields of a file saved
/// comma-separated (`inDegrees=yes,,,` is `inDegrees=yes`).
fn header_text(line: &str) -> &str {
    line.trim().trim_end_matches([',', ';', '\t', ' ']).trim()
}

fn is_endheader(line: &str) -> bool {
    header_text(line).eq_ignore_ascii_case("endheader")
}

pub(crate) fn import(text: &str, options: &ImportOptions) -> Result<Recording, ImportError> {
    let (header, body, body_first_line) = split_header(text)?;
    let mut units = None;
    let mut rate = None;
    for (index, line) in header.lines().enumerate() {
        let Some((key, value)) = header_text(line).split_once('=') else {
            continue;
        };
        let (key, value) = (key.trim().to_ascii_lowercase(), value.trim());
        match key.as_str() {
            "indegrees" => {
                units = Some(match value.to_ascii_lowercase().as_str() {
                    "yes" => AngleUnits::Degrees,
                    "no" => AngleUnits::Radians,
                    other => {
                        return Err(ImportError::InvalidHeader {
                            line: index + 1,
                            reason: format!("inDegrees must be yes or no, not {}", excerpt(other)),
                        });
                    }
                })
            }
            "datarate" => rate = table::parse_number(value, false),
            _ => {}
        }
    }
    let table = table::read_table(body, body_first_line, NamesLine::First)?;
    text::read_planned(&table, Format::Mot, rate, units, options, &opensim_naming)
}

/// (header, body, 1-based line number where the body starts).
fn split_header(text: &str) -> Result<(&str, &str, usize), ImportError> {
    let mut offset = 0;
    for (index, line) in text.split_inclusive('\n').enumerate() {
        offset += line.len();
        if is_endheader(line) {
            return Ok((&text[..offset - line.len()], &text[offset..], index + 2));
        }
    }
    Err(ImportError::InvalidHeader {
        line: 1,
        reason: "no `endheader` line: not an OpenSim .mot/.sto file".into(),
    })
}

/// OpenSim coordinate names (as written: the knee's sign is settled later), then the
/// spellings every format recognises.
fn opensim_naming(name: &str) -> Option<(Channel, f64)> {
    let coordinate = match name.rsplit_once('/') {
        Some((path, "value")) => path.rsplit('/').next().unwrap_or(path),
        Some((_, _other_state)) => return None, // speeds, activations: not angles
        None => name.trim(),
    };
    let (joint, sign, side) = match coordinate.to_ascii_lowercase().as_str() {
        "hip_flexion_r" => (Joint::Hip, 1.0, Side::Right),
        "hip_flexion_l" => (Joint::Hip, 1.0, Side::Left),
        "knee_angle_r" => (Joint::Knee, 1.0, Side::Right),
        "knee_angle_l" => (Joint::Knee, 1.0, Side::Left),
        "ankle_angle_r" => (Joint::Ankle, 1.0, Side::Right),
        "ankle_angle_l" => (Joint::Ankle, 1.0, Side::Left),
        _ => return assemble::recognise(coordinate),
    };
    Some((Channel::new(joint, side), sign))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opensim_names_and_paths() {
        let knee = Channel::new(Joint::Knee, Side::Right);
        assert_eq!(opensim_naming("knee_angle_r"), Some((knee, 1.0)));
        assert_eq!(
            opensim_naming("/jointset/knee_r/knee_angle_r/value"),
            Some((knee, 1.0))
        );
        assert_eq!(opensim_naming("/jointset/knee_r/knee_angle_r/speed"), None);
        assert_eq!(opensim_naming("pelvis_tilt"), None);
    }

    #[test]
    fn a_comma_separated_file_is_read_as_opensim() {
        // As pyomeca writes an IK result: every header line padded with commas.
        let text = "Coordinates,,,\nversion=1,,,\nnRows=2,,,\ninDegrees=no,,,\n,,,\n\
                    endheader,,,\ntime,hip_flexion_r,knee_angle_r,shoulder_elv\n\
                    0.00,0.1,0.2,0.3\n0.01,0.2,0.3,0.4\n";
        assert!(is_opensim(text));
        let (header, _, body_line) = split_header(text).unwrap();
        assert_eq!(body_line, 7);
        assert!(header.ends_with(",,,\n"));
        let recording = import(text, &ImportOptions::default()).unwrap();
        assert_eq!(recording.times_s(), [0.0, 0.01]);
        let values = recording.channel(Side::Right, Joint::Knee).unwrap();
        // inDegrees=no (padded) was read: radians become degrees.
        assert!(
            (values[0] - 0.2_f64.to_degrees()).abs() < 1e-9,
            "{values:?}"
        );
    }
}
