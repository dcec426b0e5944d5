//! Left and right legs: one motor shaft, the two cranks half a turn apart.

use std::f64::consts::PI;
use std::fmt;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// The leg's crank angle minus the motor angle. The motor angle is the left crank's, so the
    /// right leg runs half a gait cycle behind the left (MECHANISM.md).
    pub fn crank_offset_rad(self) -> f64 {
        match self {
            Side::Left => 0.0,
            Side::Right => PI,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::Left => "left",
            Side::Right => "right",
        })
    }
}

/// A value that is neither leg's name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{value} is not a side: left or right")]
pub struct UnknownSide {
    pub value: String,
}

impl std::str::FromStr for Side {
    type Err = UnknownSide;

    /// `left` or `right`, as serde writes them (the command line's `--side` and the API's
    /// `side` alike).
    fn from_str(s: &str) -> Result<Side, UnknownSide> {
        match s {
            "left" => Ok(Side::Left),
            "right" => Ok(Side::Right),
            _ => Err(UnknownSide {
                value: crate::excerpt::excerpt(s),
            }),
        }
    }
}

#[cfg(test)]
mod spelling_tests {
    use super::*;

    #[test]
    fn a_side_reads_back_what_it_writes_and_nothing_else() {
        for side in [Side::Left, Side::Right] {
            assert_eq!(side.to_string().parse(), Ok(side));
        }
        assert!(
            "both"
                .parse::<Side>()
                .unwrap_err()
                .to_string()
                .contains("not a side")
        );
    }
}
