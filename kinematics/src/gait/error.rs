//! Why a recording was refused: every error names where in the file the problem is (line and
//! column for text, channel and sample for C3D) so it can become an API error naming the row.

use std::fmt;

use serde::Serialize;

use super::recording::AngleUnits;

/// The most samples and channels a recording may have: a 10-minute trial at 1 kHz is 600,000
/// samples; beyond these limits the upload is more likely a mistake than a gait trial.
pub const MAX_SAMPLES: usize = 2_000_000;
pub const MAX_CHANNELS: usize = 64;
/// Beyond half a turn an angle is not a joint angle.
pub const MAX_ABS_ANGLE_DEG: f64 = 180.0;

/// A place in a recording: a cell of a text table, or a sample of a named binary channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Position {
    /// 1-based line and column (field) of a text file.
    Cell { line: usize, column: usize },
    /// A channel as the file labels it, and the 0-based sample index.
    Sample { channel: String, sample: usize },
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Position::Cell { line, column } => write!(f, "line {line}, column {column}"),
            Position::Sample { channel, sample } => {
                write!(f, "channel {channel}, sample {sample}")
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum ImportError {
    #[error("line {line}, column {column} ({column_name}): {text:?} is not a number")]
    NotANumber {
        line: usize,
        column: usize,
        column_name: String,
        text: String,
    },
    #[error("{at}: {text:?} is not a finite number (NaN and infinity are refused)")]
    NotFinite { at: Position, text: String },
    #[error("{at}: no value (the file marks the sample invalid); fill gaps before analysis")]
    MissingValue { at: Position },
    #[error("line {line}: expected {expected} fields like the column names, found {found}")]
    WrongFieldCount {
        line: usize,
        expected: usize,
        found: usize,
    },
    #[error("no data rows found: {reason}")]
    NoData { reason: String },
    #[error("{at}: time {time_s} s is not after the previous sample's {previous_s} s")]
    TimeNotIncreasing {
        at: Position,
        previous_s: f64,
        time_s: f64,
    },
    #[error(
        "missing required channels: {} (found: {}; unrecognised columns: {}); map a column \
         explicitly with COLUMN=CHANNEL",
        missing.join(", "), list_or_none(found), list_or_none(unrecognised_columns)
    )]
    MissingChannels {
        missing: Vec<String>,
        found: Vec<String>,
        unrecognised_columns: Vec<String>,
    },
    #[error("{found} samples, more than the {limit} a recording may have")]
    TooManySamples { limit: usize, found: usize },
    #[error("{found} channels, more than the {limit} a recording may have (line {line})")]
    TooManyChannels {
        limit: usize,
        found: usize,
        line: usize,
    },
    #[error("{at} ({channel}): {value_deg:.1} degrees is beyond plus or minus 180 degrees")]
    AngleOutOfRange {
        at: Position,
        channel: String,
        value_deg: f64,
    },
    #[error(
        "no sample rate: the file has no time column and no rate in its header; give the rate \
         (in Hz)"
    )]
    MissingSampleRate,
    #[error("sample rate {rate_hz} Hz is not a positive finite number")]
    InvalidSampleRate { rate_hz: f64 },
    #[error("column {column:?} is stated in {file} by the file but in {caller} by the caller")]
    UnitsConflict {
        column: String,
        file: AngleUnits,
        caller: AngleUnits,
    },
    #[error("mapped column {column:?} is not in the file (columns: {})", available.join(", "))]
    MappedColumnNotFound {
        column: String,
        available: Vec<String>,
    },
    #[error("channel {channel} comes from two columns: {} and {}", columns[0], columns[1])]
    DuplicateChannel {
        channel: String,
        columns: [String; 2],
    },
    #[error("line {line}: {reason}")]
    InvalidHeader { line: usize, reason: String },
    #[error("not a readable C3D file: {reason} (byte {offset})")]
    InvalidC3d { reason: String, offset: usize },
}

fn list_or_none(items: &[String]) -> String {
    if items.is_empty() {
        "none".into()
    } else {
        items.join(", ")
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum AnalysisError {
    #[error("no complete gait cycle: {reason}")]
    NoCompleteCycle { reason: String },
    #[error("heel-strike event {index} ({time_s} s): {reason}")]
    InvalidEvent {
        index: usize,
        time_s: f64,
        reason: String,
    },
}
