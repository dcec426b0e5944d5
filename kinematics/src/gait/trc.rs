//! OpenSim marker files (TRC): marker positions, never joint angles. They are recognised by
//! their first line (`PathFileType`) and refused naming the markers their header lists, so the
//! user learns what the file is and what to do (inverse kinematics first), instead of a list
//! of column numbers from a table whose names span three columns each.
//!
//! The header as OpenSim writes it (tab-separated):
//!
//! ```text
//! PathFileType  4  (X/Y/Z)  walk.trc
//! DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  ...
//! 60.00     60.00       151        41          mm     60.00         ...
//! Frame#  Time  R.ASIS        L.ASIS        ...     <- each name over its X, Y, Z
//!               X1  Y1  Z1    X2  Y2  Z2    ...
//! ```
//!
//! Other writers (pyomeca, spreadsheets) save the same layout comma-separated, every line
//! padded with empty fields, so each header line is split by the separator it uses.

use super::error::ImportError;
use super::table::{Separator, fields};

/// Whether text is a TRC file: its first non-empty line starts with `PathFileType`.
pub(crate) fn is_trc(text: &str) -> bool {
    text.split('\n')
        .map(str::trim)
        .find(|l| !l.is_empty())
        .is_some_and(|l| {
            l.get(..12)
                .is_some_and(|w| w.eq_ignore_ascii_case("PathFileType"))
        })
}

/// The refusal of a TRC file: its markers (from the `Frame#  Time` line), and the rate and
/// units its header states when it does.
pub(crate) fn refusal(text: &str) -> ImportError {
    let lines: Vec<&str> = text
        .split('\n')
        .take(64)
        .map(|l| l.trim_end_matches('\r'))
        .filter(|l| !l.trim().is_empty())
        .collect();
    // The keys line and the values line under it: `DataRate ... Units ...`.
    let stated = |key: &str| -> Option<String> {
        let k = lines
            .iter()
            .position(|l| header_fields(l).any(|f| f.trim().eq_ignore_ascii_case("DataRate")))?;
        let column = header_fields(lines[k]).position(|f| f.trim().eq_ignore_ascii_case(key))?;
        header_fields(lines.get(k + 1)?)
            .nth(column)
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(str::to_string)
    };
    let markers = lines
        .iter()
        .find(|l| {
            l.trim_start()
                .get(..6)
                .is_some_and(|w| w.eq_ignore_ascii_case("Frame#"))
        })
        .map(|l| {
            // A name sits over the first of its three columns, the other two empty.
            header_fields(l)
                .skip(2)
                .map(str::trim)
                .filter(|f| !f.is_empty())
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default();
    ImportError::MarkerFile {
        markers,
        rate_hz: stated("DataRate").and_then(|r| r.parse().ok()),
        units: stated("Units"),
    }
}

/// A header line's fields, split by the separator the line uses: a tab where there is one
/// (OpenSim; the empty fields between names matter), else a comma, else runs of spaces.
fn header_fields(line: &str) -> impl Iterator<Item = &str> {
    let separator = if line.contains('\t') {
        Separator::Byte(b'\t')
    } else if line.contains(',') {
        Separator::Byte(b',')
    } else {
        Separator::Whitespace
    };
    fields(line, separator)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trc_header_gives_its_markers_rate_and_units() {
        let text = "PathFileType\t4\t(X/Y/Z)\twalk.trc\r\n\
                    DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\r\n\
                    100.00\t100.00\t2\t2\tmm\r\n\
                    Frame#\tTime\tRASI\t\t\tLKNE\t\t\t\r\n\
                    \t\tX1\tY1\tZ1\tX2\tY2\tZ2\r\n\
                    \r\n\
                    1\t0.00\t1\t2\t3\t4\t5\t6\r\n";
        assert!(is_trc(text));
        assert!(!is_trc("time,hip,knee\n"));
        match refusal(text) {
            ImportError::MarkerFile {
                markers,
                rate_hz,
                units,
            } => {
                assert_eq!(markers, ["RASI", "LKNE"]);
                assert_eq!(rate_hz, Some(100.0));
                assert_eq!(units.as_deref(), Some("mm"));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_comma_separated_trc_header_gives_its_markers_rate_and_units() {
        // As pyomeca writes it: commas, every line padded with empty fields.
        let text = "PathFileType,4,(X/Y/Z),markers.trc,,,,,\n\
                    DataRate,CameraRate,NumFrames,NumMarkers,Units,OrigDataRate,,,\n\
                    100,100,2,2,mm,100,,,\n\
                    Frame#,Time,ASISl,,,ASISr,,,\n\
                    ,,X1,Y1,Z1,X2,Y2,Z2\n\
                    ,,,,,,,,\n\
                    1,0,1,2,3,4,5,6\n";
        assert!(is_trc(text));
        match refusal(text) {
            ImportError::MarkerFile {
                markers,
                rate_hz,
                units,
            } => {
                assert_eq!(markers, ["ASISl", "ASISr"]);
                assert_eq!(rate_hz, Some(100.0));
                assert_eq!(units.as_deref(), Some("mm"));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_space_separated_trc_header_still_gives_its_rate() {
        let text = "PathFileType 4 (X/Y/Z) walk.trc\n\
                    DataRate CameraRate NumFrames NumMarkers Units\n\
                    60.00 60.00 2 1 m\n\
                    Frame#\tTime\tRKNE\t\t\t\n";
        match refusal(text) {
            ImportError::MarkerFile {
                markers,
                rate_hz,
                units,
            } => {
                assert_eq!(markers, ["RKNE"]);
                assert_eq!(rate_hz, Some(60.0));
                assert_eq!(units.as_deref(), Some("m"));
            }
            other => panic!("{other:?}"),
        }
    }
}
