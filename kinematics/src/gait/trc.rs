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
        let k = lines.iter().position(|l| {
            fields(l, Separator::Whitespace).any(|f| f.eq_ignore_ascii_case("DataRate"))
        })?;
        let column =
            fields(lines[k], Separator::Whitespace).position(|f| f.eq_ignore_ascii_case(key))?;
        fields(lines.get(k + 1)?, Separator::Whitespace)
            .nth(column)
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
            // Tabs separate the columns; a name sits over the first of its three.
            let separator = if l.contains('\t') {
                Separator::Byte(b'\t')
            } else {
                Separator::Whitespace
            };
            fields(l, separator)
                .skip(2)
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
}
