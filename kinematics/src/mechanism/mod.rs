//! The seven-link leg exoskeleton of MECHANISM.md.
//!
//! - [`geometry`]: the validated dimensions ([`Geometry`], [`Dimension`]).
//! - [`dyad`]: circle-circle apex with its analytic velocity and acceleration.
//! - [`pose`]: the chain B, C, D, G, H, I, M at one crank angle; hip and knee flexion.
//! - [`sweep`]: a full crank turn, or the dyads and crank ranges where it fails.
//! - [`side`]: left and right legs on one motor shaft.

pub(crate) mod angle;
pub(crate) mod chain;
pub mod dyad;
pub mod geometry;
pub(crate) mod lanes;
pub mod point;
pub mod pose;
pub mod side;
pub mod sweep;

pub use dyad::Dyad;
pub use geometry::{Dimension, Geometry, GeometryError};
pub use point::Point;
pub use pose::{DyadCheck, DyadChecks, Joints, Motion, Pose, PoseError};
pub use side::Side;
pub use sweep::{AssemblyError, CYCLE_POINTS, CrankRange, DyadFailure, Sample, Sweep, SweepError};
