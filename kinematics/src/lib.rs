//! # kinematics: everything exofit computes, and nothing else
//!
//! Pure computation: no HTTP, database, async or file I/O. Inputs are values and byte slices;
//! outputs are serialisable result types and errors precise enough to become API errors.
//!
//! - [`mechanism`]: the seven-link leg exoskeleton of MECHANISM.md: geometry, poses, analytic
//!   rates, crank sweeps, assembly failures.
//! - [`dynamics`]: motor power, drive torque and joint reaction forces of DYNAMICS.md for an
//!   unloaded leg (no ground contact), one leg and both on the motor, over a turn or a cycle.
//! - [`gait`]: goniometer recordings (CSV/TXT, OpenSim `.mot`/`.sto`, C3D) parsed from bytes,
//!   validated, and analysed into gait cycles. It lives here rather than in the server because
//!   it is pure computation that the fit consumes and the CLI and the service both expose.
//! - [`fit`]: the device setting and phase that bring the device's hip and knee curves closest
//!   to a patient's cycle.
//! - [`control`]: a caller's deadline and cancellation flag, which fits, imports and analyses
//!   check.
//! - [`excerpt`]: file or request text made short and safe to quote in an error message.
//! - `schema` (feature `schema`): the OpenAPI schemas of the types above, derived with utoipa
//!   (metadata only), for the service's document.

pub mod control;
pub mod dynamics;
pub mod excerpt;
pub mod fit;
pub mod gait;
pub mod mechanism;
#[cfg(feature = "schema")]
pub mod schema;
