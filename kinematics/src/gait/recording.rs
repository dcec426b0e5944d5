//! A recording after import: canonical channels in degrees on one time axis, the file's gait
//! events, and what the import noticed. The options that steer an import live here too.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use super::channel::{Channel, Joint};
use super::error::ImportError;
use super::warning::Warning;
use crate::mechanism::Side;

/// The file formats an import reads; `Auto` decides from the file name, then the content.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Format {
    #[default]
    Auto,
    /// Goniometer exports: CSV or tab/space-separated text, optional header lines.
    Csv,
    /// OpenSim `.mot` / `.sto`.
    Mot,
    C3d,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum AngleUnits {
    Degrees,
    Radians,
}

impl AngleUnits {
    pub(crate) fn to_degrees_factor(self) -> f64 {
        match self {
            AngleUnits::Degrees => 1.0,
            AngleUnits::Radians => 180.0 / std::f64::consts::PI,
        }
    }
}

impl fmt::Display for AngleUnits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            AngleUnits::Degrees => "degrees",
            AngleUnits::Radians => "radians",
        })
    }
}

/// How to read a file. Everything the caller states here wins over guessing. Units the
/// caller states override a file's header (`inDegrees`, `Units:`, `POINT:ANGLE_UNITS`) with a
/// warning; a unit in a column's own name (`hip_l [rad]`) is specific, and a caller who
/// contradicts it gets an error instead.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    pub format: Format,
    /// Used for auto-detection by extension (`.c3d`, `.mot`, `.sto`, anything else is text)
    /// when the content does not say (C3D signature, OpenSim header).
    pub file_name: Option<String>,
    /// For files without a time column (a time column, when present, is used instead).
    pub sample_rate_hz: Option<f64>,
    pub units: Option<AngleUnits>,
    /// Column name (or 1-based column number, or C3D point label) -> channel.
    pub mapping: Vec<(String, Channel)>,
    /// How the file writes knee flexion.
    pub knee_sign: KneeSign,
}

/// How a file writes knee flexion. OpenSim's models disagree: gait2354 and gait2392 write
/// `knee_angle_r` negative in flexion, the Rajagopal model (and OpenCap) positive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum KneeSign {
    /// OpenSim knee coordinates: read off the data (a knee flexion curve is positive for
    /// most of the cycle), with a warning saying which was chosen. Other formats, and
    /// explicitly mapped columns: flexion positive, as clinical exports write it.
    #[default]
    Auto,
    /// Every knee channel is taken as written.
    FlexionPositive,
    /// Every knee channel (mapped ones too) is negated.
    FlexionNegative,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    FootStrike,
    FootOff,
}

/// A gait event stored in the file (C3D `EVENT` group).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct GaitEvent {
    pub side: Side,
    pub kind: EventKind,
    pub time_s: f64,
}

/// Where the sample times came from, so a message about them can name what to fix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TimeSource {
    /// The file's time column, by name; `milliseconds` when its name says so (`time (ms)`,
    /// `time_ms`) and it was scaled to seconds.
    Column { name: String, milliseconds: bool },
    /// The rate the caller stated (`rate`, `--rate`).
    CallerRate,
    /// The rate the file states: a header line, OpenSim `DataRate`, C3D `POINT:RATE`.
    FileRate,
    /// Times given with a recording built in code ([`Recording::new`]).
    Given,
}

/// Where a channel came from, for summaries and error messages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct ChannelSource {
    pub channel: Channel,
    /// The column name or point label in the file.
    pub column: String,
    pub units_in_file: AngleUnits,
}

/// An imported recording: every channel has one value per entry of `times_s`, the times are
/// finite and strictly increasing, the rate is positive and finite, and the angles are finite
/// degrees within plus or minus 180. The fields are private so that nothing outside the crate
/// can break that: a recording is built only by an import or by [`Recording::new`], which
/// check it, and read through the accessors.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The format that was actually read (never `Auto`).
    pub(crate) format: Format,
    /// Nominal rate: the stated one, or the inverse of the mean time step.
    pub(crate) sample_rate_hz: f64,
    /// Seconds, strictly increasing.
    pub(crate) times_s: Vec<f64>,
    pub(crate) time_source: TimeSource,
    /// Degrees, flexion (dorsiflexion) positive; each as long as `times_s`.
    pub(crate) channels: BTreeMap<Channel, Vec<f64>>,
    pub(crate) sources: Vec<ChannelSource>,
    pub(crate) events: Vec<GaitEvent>,
    pub(crate) warnings: Vec<Warning>,
}

impl Recording {
    /// A recording built in code rather than read from a file (a reference cycle, a test, a
    /// benchmark). The same validation as an import applies, and every channel must have one
    /// finite value per sample time (refused as `channel_length_mismatch` or `not_finite`,
    /// naming the channel).
    pub fn new(
        times_s: Vec<f64>,
        channels: BTreeMap<Channel, Vec<f64>>,
    ) -> Result<Recording, ImportError> {
        if let Some((channel, values)) = channels.iter().find(|(_, v)| v.len() != times_s.len()) {
            return Err(ImportError::ChannelLengthMismatch {
                channel: *channel,
                values: values.len(),
                samples: times_s.len(),
            });
        }
        for (channel, values) in &channels {
            if let Some(sample) = values.iter().position(|v| !v.is_finite()) {
                return Err(ImportError::NotFinite {
                    at: super::error::Position::Sample {
                        channel: channel.name(),
                        sample,
                    },
                    text: format!("{}", values[sample]),
                });
            }
        }
        // Every channel is stated by the caller, as a mapping states it: none is optional, so
        // a bad one is refused rather than left out.
        let options = ImportOptions {
            mapping: channels.keys().map(|c| (c.name(), *c)).collect(),
            ..ImportOptions::default()
        };
        let columns = channels
            .into_iter()
            .map(|(channel, values)| super::assemble::RawColumn {
                name: channel.name(),
                number: 0,
                unit: Some(AngleUnits::Degrees),
                values,
            })
            .collect();
        let raw = super::assemble::RawTable {
            format: Format::Csv,
            columns,
            time: Some(times_s),
            time_column: 0,
            time_source: Some(TimeSource::Given),
            rate_hz: None,
            file_units: None,
            row_lines: None,
            events: Vec::new(),
            warnings: Vec::new(),
        };
        super::assemble::assemble(raw, &options, &super::assemble::recognise)
    }

    /// The format that was actually read (never `Auto`; `Csv` for [`Recording::new`]).
    pub fn format(&self) -> Format {
        self.format
    }

    /// Nominal rate: the stated one, or the inverse of the mean time step.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Sample times in seconds, strictly increasing.
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    pub fn time_source(&self) -> &TimeSource {
        &self.time_source
    }

    /// Every channel, in degrees, flexion (dorsiflexion) positive; one value per sample.
    pub fn channels(&self) -> &BTreeMap<Channel, Vec<f64>> {
        &self.channels
    }

    /// Where each channel came from in the file.
    pub fn sources(&self) -> &[ChannelSource] {
        &self.sources
    }

    /// The file's gait events (C3D `EVENT` group); none for text files.
    pub fn events(&self) -> &[GaitEvent] {
        &self.events
    }

    /// What the import noticed.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    pub fn samples(&self) -> usize {
        self.times_s.len()
    }

    pub fn duration_s(&self) -> f64 {
        match (self.times_s.first(), self.times_s.last()) {
            (Some(first), Some(last)) => last - first,
            _ => 0.0,
        }
    }

    pub fn channel(&self, side: Side, joint: Joint) -> Option<&[f64]> {
        self.channels
            .get(&Channel::new(joint, side))
            .map(Vec::as_slice)
    }
}
