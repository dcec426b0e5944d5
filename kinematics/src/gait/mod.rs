//! # Gait recordings and cycle analysis
//!
//! Bytes in, a validated [`Recording`] out ([`import`]); a recording in, a [`GaitAnalysis`]
//! out ([`analyze`]). No file or network I/O: the CLI and the service read the upload and
//! pass the bytes.
//!
//! Import, one module per job:
//! - [`channel`]: the canonical channels (`hip_flexion_left`, ...) and the header spellings
//!   that map to them.
//! - `table`: rows of numbers in text (separator, decimal comma, column-name line).
//! - `text`: goniometer CSV/TXT exports (header rate and units, time column).
//! - `mot`: OpenSim `.mot` / `.sto` (`endheader`, `inDegrees`, knee sign).
//! - `c3d_format`: the C3D binary layout, bounds-checked; `c3d`: angle points and events.
//! - `assemble`: any parsed table to a [`Recording`]: mapping, units, time axis, checks.
//! - `validate`: time must increase; warnings for gaps, atypical values, radians, rates.
//!
//! Analysis:
//! - `detect`: heel strikes from the knee curve when there are no events (method described
//!   there, accuracy measured in `tests/gait_detection.rs` and `docs/gait.md`).
//! - [`normalise`]: one cycle resampled at 101 points.
//! - `cycles`: a side's cycles, outliers with their reason, mean and SD.
//! - `walking`: a side whose hip and knee barely move is not walking (thresholds there).
//! - `analysis`: cadence, durations, range of motion, symmetry: the [`GaitAnalysis`].
//!
//! Shared: `recording` (the [`Recording`] and the import options), `error` (the errors and
//! the limits they enforce), `warning` (warning codes and sentences).
//!
//! Errors ([`ImportError`], [`AnalysisError`]) name the line and column or the channel and
//! sample; warnings ([`Warning`]) carry a code and a sentence. All results serialise without
//! NaN.

mod analysis;
mod assemble;
mod c3d;
mod c3d_format;
pub mod channel;
mod cycles;
mod detect;
mod error;
mod mot;
pub mod normalise;
mod recording;
mod table;
mod text;
mod validate;
mod walking;
mod warning;

pub use analysis::{
    AnalysisOptions, BySide, ChannelSummary, CycleSource, DurationStats, GaitAnalysis, HeelStrike,
    Symmetry, analyze,
};
pub use channel::{Channel, Joint, UnknownChannel};
pub use cycles::{Cycle, Exclusion, ExclusionCode};
pub use detect::HEEL_STRIKE_AFTER_EXTENSION;
pub use error::{
    AnalysisError, ImportError, MAX_ABS_ANGLE_DEG, MAX_CHANNELS, MAX_SAMPLES, Position,
};
pub use normalise::{CYCLE_POINTS, CycleCurve, normalise_cycle};
pub use recording::{
    AngleUnits, ChannelSource, EventKind, Format, GaitEvent, ImportOptions, Recording, TimeSource,
};
pub use walking::{MIN_WALKING_HIP_RANGE_DEG, MIN_WALKING_KNEE_RANGE_DEG, StillSide};
pub use warning::{Warning, WarningCode};

/// Reads a recording from the bytes of a file in any supported format.
pub fn import(bytes: &[u8], options: &ImportOptions) -> Result<Recording, ImportError> {
    match resolve_format(bytes, options) {
        Format::C3d => c3d::import(bytes, options),
        Format::Mot => mot::import(bytes, options),
        Format::Csv | Format::Auto => text::import(bytes, options),
    }
}

/// The caller's format; else the file name's extension; else the content (the C3D header's
/// 0x50 signature, an OpenSim `endheader` line); else text.
pub fn resolve_format(bytes: &[u8], options: &ImportOptions) -> Format {
    if options.format != Format::Auto {
        return options.format;
    }
    let extension = options
        .file_name
        .as_deref()
        .and_then(|n| n.rsplit_once('.'))
        .map(|(_, e)| e.to_ascii_lowercase());
    match extension.as_deref() {
        Some("c3d") => return Format::C3d,
        Some("mot" | "sto") => return Format::Mot,
        Some("csv" | "txt" | "tsv" | "dat" | "asc") => return Format::Csv,
        _ => {}
    }
    if bytes.len() >= 512 && bytes[1] == 0x50 && bytes[0] >= 2 {
        return Format::C3d;
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(64 * 1024)]);
    if head
        .lines()
        .any(|l| l.trim().eq_ignore_ascii_case("endheader"))
    {
        return Format::Mot;
    }
    Format::Csv
}
