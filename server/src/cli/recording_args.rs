//! The recording-input options shared by `exofit analyze` and `exofit fit`: which file, how to
//! read it, and which heel strikes to use. Flatten [`RecordingArgs`] into a subcommand's
//! arguments and call [`RecordingArgs::read`].

use std::path::PathBuf;

use kinematics::gait::{
    self, AnalysisOptions, AngleUnits, Channel, Format, GaitAnalysis, HeelStrike, ImportOptions,
    KneeSign, Recording,
};

use exofit::recording_query::{parse_heel_strike, parse_mapping};

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct RecordingArgs {
    /// The recording: a goniometer export (CSV or tab/space-separated text), an OpenSim
    /// .mot/.sto, or a C3D file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// The file's format; auto decides from the content (C3D signature, OpenSim header), then
    /// the extension. [possible values: auto, csv, mot, c3d]
    #[arg(long, value_name = "FORMAT", default_value = "auto")]
    pub format: Format,
    /// Sample rate in Hz, for files without a time column.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Angle units of the file. They override what the file's header states (OpenSim
    /// inDegrees, a Units: line, C3D ANGLE_UNITS), with a warning; a unit in a column's own
    /// name that says otherwise is refused. Unstated units are taken as degrees, with a warning.
    /// [possible values: deg (degrees), rad (radians), as the upload's `units=`]
    #[arg(long, value_name = "UNITS")]
    pub units: Option<AngleUnits>,
    /// How the file writes knee flexion. auto: OpenSim knee coordinates are read off the data
    /// (gait2354/gait2392 write flexion negative, Rajagopal/OpenCap positive) with a warning
    /// saying which; other files as written. flexion-positive: every knee channel as written;
    /// flexion-negative: every knee channel (mapped ones too) negated (`_` for `-` too, as the
    /// upload's `knee_sign=`: flexion_positive). [possible values: auto, flexion-positive,
    /// flexion-negative]
    #[arg(long, value_name = "SIGN", default_value = "auto")]
    pub knee_sign: KneeSign,
    /// Map a column (by name or 1-based number, or a C3D point label) to a channel:
    /// hip_flexion_left, hip_flexion_right, knee_flexion_left, knee_flexion_right,
    /// ankle_dorsiflexion_left, ankle_dorsiflexion_right. Values are taken as written
    /// (flexion positive). Repeatable.
    #[arg(long = "map", value_name = "COLUMN=CHANNEL", value_parser = parse_mapping)]
    pub map: Vec<(String, Channel)>,
    /// Heel-strike times in seconds, comma-separated, each optionally prefixed by its foot
    /// (L:1.02,R:1.55,...); without a prefix they apply to the recording's only side.
    #[arg(long, value_name = "S,S,...", value_delimiter = ',', value_parser = parse_heel_strike)]
    pub events: Vec<HeelStrike>,
}

impl RecordingArgs {
    pub fn import_options(&self) -> ImportOptions {
        ImportOptions {
            format: self.format,
            file_name: self
                .file
                .file_name()
                .map(|n| n.to_string_lossy().into_owned()),
            sample_rate_hz: self.rate,
            units: self.units,
            mapping: self.map.clone(),
            knee_sign: self.knee_sign,
        }
    }

    pub fn analysis_options(&self) -> AnalysisOptions {
        AnalysisOptions {
            heel_strikes: self.events.clone(),
        }
    }

    /// Reads, imports and analyses the file; errors name the file, then the place in it.
    pub fn read(&self) -> Result<(Recording, GaitAnalysis), CliError> {
        let name = self.file.display();
        let bytes = std::fs::read(&self.file)
            .map_err(|e| CliError::input(format!("{name}: cannot read the file: {e}")))?;
        let recording = gait::import(&bytes, &self.import_options())
            .map_err(|e| CliError::input(format!("{name}: {e}")))?;
        let analysis = gait::analyze(&recording, &self.analysis_options())
            .map_err(|e| CliError::input(format!("{name}: {e}")))?;
        Ok((recording, analysis))
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Debug, Parser)]
    struct Command {
        #[command(flatten)]
        recording: RecordingArgs,
    }

    fn parse(args: &[&str]) -> Result<RecordingArgs, clap::Error> {
        let argv = std::iter::once("exofit").chain(args.iter().copied());
        Command::try_parse_from(argv).map(|c| c.recording)
    }

    /// The upload's spellings (`units=degrees`, `knee_sign=flexion_positive`) are the flags'
    /// too, and the flags' (`deg`, `flexion-negative`) the upload's: one `FromStr` reads both.
    #[test]
    fn the_flags_take_the_uploads_spellings() {
        let args = parse(&[
            "--units",
            "degrees",
            "--knee-sign",
            "flexion_positive",
            "--format",
            "C3D",
            "trial.c3d",
        ])
        .unwrap();
        assert_eq!(args.units, Some(AngleUnits::Degrees));
        assert_eq!(args.knee_sign, KneeSign::FlexionPositive);
        assert_eq!(args.format, Format::C3d);
        let args = parse(&["--units", "rad", "--knee-sign", "flexion-negative", "t.csv"]).unwrap();
        assert_eq!(args.units, Some(AngleUnits::Radians));
        assert_eq!(args.knee_sign, KneeSign::FlexionNegative);
        let refused = parse(&["--units", "grad", "t.csv"])
            .unwrap_err()
            .to_string();
        assert!(
            refused.contains("deg (degrees) or rad (radians)"),
            "{refused}"
        );
    }
}
