//! The recording options as text, shared by the command line (`--map`, `--events`) and the
//! service's upload query (`map=`, `events=`): one parser, so both accept the same spellings.

use kinematics::gait::{Channel, HeelStrike};
use kinematics::mechanism::Side;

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
