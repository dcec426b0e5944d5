//! OpenSim `.mot` / `.sto`: `key=value` header lines up to `endheader` (`inDegrees=yes|no`),
//! then a tab-separated table with a `time` column. Coordinates keep OpenSim's names
//! (`hip_flexion_r`, `knee_angle_l`, `ankle_angle_r`); OpenSim 4 state files write them as
//! paths (`/jointset/knee_r/knee_angle_r/value`). The knee's sign depends on the model
//! (gait2354/gait2392: negative in flexion; Rajagopal, OpenCap: positive): the knee columns
//! are read as written here and `assemble` settles the sign from the data or the caller's
//! `knee_sign`. Only the columns used are parsed, so a 165-column result costs what its
//! angles do.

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
    text.lines()
        .take(64)
        .map(str::trim)
        .any(|l| l.eq_ignore_ascii_case("endheader"))
}

pub(crate) fn import(text: &str, options: &ImportOptions) -> Result<Recording, ImportError> {
    let (header, body, body_first_line) = split_header(text)?;
    let mut units = None;
    let mut rate = None;
    for (index, line) in header.lines().enumerate() {
        let Some((key, value)) = line.split_once('=') else {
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
        if line.trim().eq_ignore_ascii_case("endheader") {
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
}
