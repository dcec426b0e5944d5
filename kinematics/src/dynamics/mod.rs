//! Dynamics of the leg exoskeleton (DYNAMICS.md): what the motor must deliver and what each
//! joint carries while the device moves the patient's leg at a constant crank speed.
//!
//! **What is modelled.** Seven rigid planar links, frictionless revolute joints, gravity along
//! -y; the crank turns at a constant speed; the pivots A, E and F are fixed (the pelvis is held).
//! The device's links are uniform steel bars; the patient's thigh, shank and foot (Winter's
//! table) move with the femur and tibia links. **The leg is unloaded**: no ground contact, as on
//! a treadmill with full body-weight support or with the leg lifted. Stance loads come on top of
//! these figures and are not modelled; the muscles are passive.
//!
//! **Signs and units.** SI units throughout (the geometry's millimetres are converted). Motor
//! power is positive when the motor drives the leg; the drive torque is power / |crank speed|,
//! the torque in the direction of rotation, so negative means the leg back-drives the motor. The
//! Newton-Euler motor torque is the motor's torque on the crank, counter-clockwise positive; times
//! the crank speed (negative clockwise) it equals the power. A joint force is the force its first
//! part exerts on its second ([`Joint::between`]: the frame on the crank at A, the crank on the
//! coupler at B, ..). Both legs on one motor: the right crank is half a turn from the left, and
//! the motor carries the sum of the two drive torques at the same motor angle.
//!
//! Velocities and accelerations are the analytic ones of the closure equations
//! (`mechanism::chain`), never finite differences.
//!
//! - [`model`]: the masses and gravity ([`DynamicsModel`]) and the seven links ([`Link`]).
//! - [`joints`]: the ten joints ([`Joint`]) and per-joint values ([`JointForces`], [`JointValues`]).
//! - `kinetics`: Newton-Euler and the power balance for a block of crank angles; the joint forces
//!   solved dyad by dyad.
//! - [`solve`]: [`Geometry::dynamics`] over a turn, a gait cycle or a list of angles.
//! - [`summary`]: peaks, RMS and work over the samples ([`DynamicsSummary`]).
//! - [`state`]: each link's mass and motion at one angle ([`Geometry::link_states`]).
//!
//! [`Geometry::dynamics`]: crate::mechanism::Geometry::dynamics
//! [`Geometry::link_states`]: crate::mechanism::Geometry::link_states

pub mod joints;
pub(crate) mod kinetics;
pub mod model;
pub mod solve;
pub mod state;
pub mod summary;

pub use joints::{Joint, JointForces, JointValues};
pub use model::{DynamicsModel, Link, MAX_BODY_MASS_KG, Segment};
pub use solve::{
    CrankAngles, Dynamics, DynamicsError, DynamicsLoad, DynamicsSample, UNLOADED_LEG_NOTE,
};
pub use state::LinkState;
pub use summary::DynamicsSummary;
