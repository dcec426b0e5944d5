//! The options as text, shared by the command line (`--format`, `--units`, `--knee-sign`,
//! `--map`, `--events`, `--side`) and the service (the upload's `format=`, `units=`,
//! `knee_sign=`, `map=`, `events=`; a fit's `side`): one parser per option, so both accept the
//! same spellings and say the same when they refuse one.

use kinematics::excerpt::excerpt;
use kinematics::fit::SideChoice;
use kinematics::gait::{AngleUnits, Channel, Format, HeelStrike, KneeSign};
use kinematics::mechanism::Side;

/// `auto`, `csv`, `mot` or `c3d` (any letter case).
pub fn parse_format(s: &str) -> Result<Format, String> {
    match s.to_ascii_lowercase().as_str() {
        "auto" => Ok(Format::Auto),
        "csv" => Ok(Format::Csv),
        "mot" => Ok(Format::Mot),
        "c3d" => Ok(Format::C3d),
        _ => Err("expected auto, csv, mot or c3d".into()),
    }
}

/// `deg` (`degrees`) or `rad` (`radians`), any letter case.
pub fn parse_units(s: &str) -> Result<AngleUnits, String> {
    match s.to_ascii_lowercase().as_str() {
        "deg" | "degrees" => Ok(AngleUnits::Degrees),
        "rad" | "radians" => Ok(AngleUnits::Radians),
        _ => Err("expected deg or rad".into()),
    }
}

/// `auto`, `flexion_positive` or `flexion_negative` (`-` for `_` too, any letter case).
pub fn parse_knee_sign(s: &str) -> Result<KneeSign, String> {
    match s.to_ascii_lowercase().replace('-', "_").as_str() {
        "auto" => Ok(KneeSign::Auto),
        "flexion_positive" => Ok(KneeSign::FlexionPositive),
        "flexion_negative" => Ok(KneeSign::FlexionNegative),
        _ => Err("expected auto, flexion_positive or flexion_negative".into()),
    }
}

/// A leg of the linkage: `left` or `right`.
pub fn parse_side(s: &str) -> Result<Side, String> {
    match s {
        "left" => Ok(Side::Left),
        "right" => Ok(Side::Right),
        _ => Err(format!("{} is not a side: left or right", excerpt(s))),
    }
}

/// Which legs to fit: `left`, `right`, `both` or `auto`.
pub fn parse_side_choice(s: &str) -> Result<SideChoice, String> {
    match s {
        "auto" => Ok(SideChoice::Auto),
        "left" => Ok(SideChoice::Left),
        "right" => Ok(SideChoice::Right),
        "both" => Ok(SideChoice::Both),
        _ => Err(format!(
            "{} is not a side: left, right, both or auto",
            excerpt(s)
        )),
    }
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
    use super::*;

    #[test]
    fn every_spelling_the_api_took_the_command_line_takes_too() {
        assert_eq!(parse_units("degrees"), Ok(AngleUnits::Degrees));
        assert_eq!(parse_units("RAD"), Ok(AngleUnits::Radians));
        assert_eq!(
            parse_knee_sign("flexion_positive"),
            Ok(KneeSign::FlexionPositive)
        );
        assert_eq!(
            parse_knee_sign("flexion-negative"),
            Ok(KneeSign::FlexionNegative)
        );
        assert_eq!(parse_format("C3D"), Ok(Format::C3d));
        assert_eq!(parse_side_choice("both"), Ok(SideChoice::Both));
        assert_eq!(parse_side("right"), Ok(Side::Right));
        for bad in [
            parse_units("grad").err(),
            parse_knee_sign("sideways").err(),
            parse_format("xlsx").err(),
            parse_side("both").err(),
            parse_side_choice("up").err(),
        ] {
            assert!(bad.is_some_and(|m| m.contains("expected") || m.contains("not a side")));
        }
    }
}
