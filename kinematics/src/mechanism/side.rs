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
