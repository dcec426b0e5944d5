//! The seven-link leg exoskeleton of MECHANISM.md.
//!
//! - [`geometry`]: the validated dimensions ([`Geometry`], [`Dimension`]).
//! - [`point`]: a point of the sagittal plane, serialised as `[x, y]`.
//! - [`dyad`]: circle-circle apex with its analytic velocity and acceleration.
//! - `chain`: the solver, MECHANISM.md's order B, C, D, G, H, I, M, for a block of crank angles,
//!   with every joint's analytic velocity and acceleration (the rates, and the dynamics' input).
//! - `lanes`: the block (eight crank angles side by side, so the compiler vectorises).
//! - `angle`: a vectorisable `atan2` and blocks of equally spaced crank angles.
//! - [`pose`]: one crank angle: every joint, hip and knee flexion, margins, analytic rates.
//! - [`sweep`]: a full crank turn or one gait cycle, or the dyads and crank ranges where the
//!   linkage fails.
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
pub use side::{Side, UnknownSide};
pub use sweep::{
    AssemblyError, CYCLE_POINTS, CrankRange, DyadFailure, MAX_SWEEP_SAMPLES, Sample, Sweep,
    SweepError,
};
