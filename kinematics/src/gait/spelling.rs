//! One spelling of each import option, for the command line and the HTTP API alike: `FromStr`
//! and `Display` of [`Format`], [`AngleUnits`] and [`KneeSign`]. `Display` writes the name
//! serde writes (snake_case); `FromStr` reads it in any case, with `-` for `_` (as clap
//! writes `flexion-positive`), and the short forms the upload has always accepted (`deg`,
//! `rad`).

use std::fmt;
use std::str::FromStr;

use super::recording::{AngleUnits, Format, KneeSign};

/// A value that is not one of an option's spellings: which option, what was given, and what
/// is accepted (for a field error or a command-line message).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{option} {value:?}: expected {expected}")]
pub struct UnknownSpelling {
    /// The option: `format`, `units`, `knee_sign`.
    pub option: &'static str,
    pub value: String,
    /// The accepted spellings, as a sentence: `auto, csv, mot or c3d`.
    pub expected: &'static str,
}

/// Lower case, trimmed, `-` read as `_`.
fn normalised(s: &str) -> String {
    s.trim().to_ascii_lowercase().replace('-', "_")
}

impl Format {
    pub const ALL: [Format; 4] = [Format::Auto, Format::Csv, Format::Mot, Format::C3d];

    /// The name serde writes: `auto`, `csv`, `mot`, `c3d`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Auto => "auto",
            Format::Csv => "csv",
            Format::Mot => "mot",
            Format::C3d => "c3d",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = UnknownSpelling;

    fn from_str(s: &str) -> Result<Format, UnknownSpelling> {
        let wanted = normalised(s);
        Format::ALL
            .into_iter()
            .find(|f| f.name() == wanted)
            .ok_or_else(|| UnknownSpelling {
                option: "format",
                value: s.to_string(),
                expected: "auto, csv, mot or c3d",
            })
    }
}

impl AngleUnits {
    pub const ALL: [AngleUnits; 2] = [AngleUnits::Degrees, AngleUnits::Radians];
}

// `Display` of AngleUnits (`degrees`, `radians`, as serde writes them) is in `recording`,
// where the messages that name units have always used it.

impl FromStr for AngleUnits {
    type Err = UnknownSpelling;

    fn from_str(s: &str) -> Result<AngleUnits, UnknownSpelling> {
        match normalised(s).as_str() {
            "degrees" | "degree" | "deg" => Ok(AngleUnits::Degrees),
            "radians" | "radian" | "rad" => Ok(AngleUnits::Radians),
            _ => Err(UnknownSpelling {
                option: "units",
                value: s.to_string(),
                expected: "deg (degrees) or rad (radians)",
            }),
        }
    }
}

impl KneeSign {
    pub const ALL: [KneeSign; 3] = [
        KneeSign::Auto,
        KneeSign::FlexionPositive,
        KneeSign::FlexionNegative,
    ];

    /// The name serde writes: `auto`, `flexion_positive`, `flexion_negative`.
    pub fn name(self) -> &'static str {
        match self {
            KneeSign::Auto => "auto",
            KneeSign::FlexionPositive => "flexion_positive",
            KneeSign::FlexionNegative => "flexion_negative",
        }
    }
}

impl fmt::Display for KneeSign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for KneeSign {
    type Err = UnknownSpelling;

    fn from_str(s: &str) -> Result<KneeSign, UnknownSpelling> {
        let wanted = normalised(s);
        KneeSign::ALL
            .into_iter()
            .find(|k| k.name() == wanted)
            .ok_or_else(|| UnknownSpelling {
                option: "knee_sign",
                value: s.to_string(),
                expected: "auto, flexion_positive or flexion_negative",
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Display writes what serde writes, and FromStr reads it back.
    #[test]
    fn every_value_round_trips_through_its_serde_name() {
        fn check<T>(all: &[T])
        where
            T: Copy + fmt::Display + FromStr<Err = UnknownSpelling> + PartialEq + fmt::Debug,
            T: serde::Serialize,
        {
            for &value in all {
                let serde_name = serde_json::to_value(value).unwrap();
                assert_eq!(serde_name.as_str(), Some(value.to_string().as_str()));
                assert_eq!(value.to_string().parse::<T>(), Ok(value));
                assert_eq!(value.to_string().to_uppercase().parse::<T>(), Ok(value));
            }
        }
        check(&Format::ALL);
        check(&AngleUnits::ALL);
        check(&KneeSign::ALL);
    }

    #[test]
    fn the_uploads_and_the_command_lines_spellings_are_read() {
        assert_eq!("deg".parse(), Ok(AngleUnits::Degrees));
        assert_eq!(" Degrees ".parse(), Ok(AngleUnits::Degrees));
        assert_eq!("rad".parse(), Ok(AngleUnits::Radians));
        assert_eq!("radians".parse(), Ok(AngleUnits::Radians));
        assert_eq!("flexion-positive".parse(), Ok(KneeSign::FlexionPositive));
        assert_eq!("FLEXION_NEGATIVE".parse(), Ok(KneeSign::FlexionNegative));
        assert_eq!("C3D".parse(), Ok(Format::C3d));
        assert_eq!("auto".parse(), Ok(Format::Auto));
    }

    #[test]
    fn anything_else_is_refused_naming_what_is_accepted() {
        let err = "grad".parse::<AngleUnits>().unwrap_err();
        assert_eq!(err.option, "units");
        assert_eq!(
            err.to_string(),
            "units \"grad\": expected deg (degrees) or rad (radians)"
        );
        let err = "xlsx".parse::<Format>().unwrap_err();
        assert_eq!(err.expected, "auto, csv, mot or c3d");
        assert!("positive".parse::<KneeSign>().is_err());
        assert!("".parse::<Format>().is_err());
    }
}
