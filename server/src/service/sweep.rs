//! A sweep of the linkage over a crank turn (`exofit simulate`, `exofit dynamics`,
//! `POST /simulate`, `POST /dynamics`): its defaults, stated once.

use kinematics::mechanism::Side;

/// Equally spaced crank angles over the turn: one per degree.
pub const SAMPLES: u32 = 360;
/// Crank speed, rad/s: clockwise (negative), the walking direction.
pub const CRANK_SPEED: f64 = -2.0;
/// The leg: the left (the right crank is half a turn from it).
pub const SIDE: Side = Side::Left;
/// [`SIDE`] as the command line and the API spell it.
pub const SIDE_NAME: &str = "left";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_side_s_name_reads_as_the_side() {
        assert_eq!(crate::recording_query::parse_side(SIDE_NAME), Ok(SIDE));
    }
}
