//! The options as text that are not one value of an enum, shared by the command line
//! (`--map`, `--events`) and the upload (`map=`, `events=`): one parser per option, so both
//! accept the same spellings and say the same when they refuse one. The enums (format, units,
//! knee sign, side, which sides) are read by their own `FromStr`, in the kinematics crate,
//! for both.

use kinematics::gait::{Channel, HeelStrike};
use kinematics::mechanism::Side;

/// A leg, by `Side`'s own `FromStr` (kept for the callers that want the message as text).
pub fn parse_side(s: &str) -> Result<Side, String> {
    s.parse()
        .map_err(|e: kinematics::mechanism::UnknownSide| e.to_string())
}

/// `COLUMN=CHANNEL`: a column name, number or C3D label, and a channel name.
pub fn parse_mapping(s: &str) -> Result<(String, Channel), String> {
    let (column, channel) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("expected COLUMN=CHANNEL, got {s:?}"))?;
    let channel: Channel = channel.parse().map_err(|e| format!("{e}"))?;
    if column.trim().is_empty() {
        return Err(format!("no column before = in {s:?}"));
    }
    Ok((column.trim().to_string(), channel))
}

/// `1.02`, `L:1.02` or `R:1.55`: a heel strike in seconds, optionally with its foot.
pub fn parse_heel_strike(s: &str) -> Result<HeelStrike, String> {
    let s = s.trim();
    let (side, time) = match s.split_once(':') {
        Some((foot, time)) => {
            let side = match foot.trim().to_ascii_lowercase().as_str() {
                "l" | "left" => Side::Left,
                "r" | "right" => Side::Right,
                other => return Err(format!("{other:?} is not a foot: use L or R")),
            };
            (Some(side), time)
        }
        None => (None, s),
    };
    let time_s: f64 = time
        .trim()
        .parse()
        .map_err(|_| format!("{time:?} is not a time in seconds"))?;
    if !time_s.is_finite() {
        return Err(format!("{time:?} is not a finite time"));
    }
    Ok(HeelStrike { side, time_s })
}

#[cfg(test)]
mod tests {
    use kinematics::fit::SideChoice;
    use kinematics::gait::{AngleUnits, Format, KneeSign};

    use super::*;

    /// What the upload and the command line read, through the enums' one `FromStr`.
    #[test]
    fn every_spelling_the_api_took_the_command_line_takes_too() {
        assert_eq!("degrees".parse(), Ok(AngleUnits::Degrees));
        assert_eq!("RAD".parse(), Ok(AngleUnits::Radians));
        assert_eq!("flexion_positive".parse(), Ok(KneeSign::FlexionPositive));
        assert_eq!("flexion-negative".parse(), Ok(KneeSign::FlexionNegative));
        assert_eq!("C3D".parse(), Ok(Format::C3d));
        assert_eq!("both".parse(), Ok(SideChoice::Both));
        assert_eq!("right".parse(), Ok(Side::Right));
        assert!("grad".parse::<AngleUnits>().is_err());
        assert!("sideways".parse::<KneeSign>().is_err());
        assert!("xlsx".parse::<Format>().is_err());
        assert!("both".parse::<Side>().is_err());
        assert!("up".parse::<SideChoice>().is_err());
        assert_eq!(
            parse_heel_strike("L:1.02"),
            Ok(HeelStrike {
                side: Some(Side::Left),
                time_s: 1.02
            })
        );
        assert!(parse_mapping("knee=knee_flexion_right").is_ok());
    }
}
