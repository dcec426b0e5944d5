//! Each link's mass and motion at one crank angle, in SI units: the inputs of the Newton-Euler
//! equations, public so that tests (and a curious caller) can check them against the positions.

use serde::{Deserialize, Serialize};

use super::kinetics::Prepared;
use super::model::{self, Link};
use super::solve::{DynamicsError, DynamicsLoad};
use crate::mechanism::lanes::Lanes;
use crate::mechanism::{Geometry, Point};

/// One link at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct LinkState {
    pub link: Link,
    /// Everything on the link: the bar, and the patient's segments on the femur and tibia.
    pub mass_kg: f64,
    /// About the centre of mass, kg m².
    pub inertia_kg_m2: f64,
    /// Centre of mass, m, origin at F.
    pub com_m: Point,
    pub com_velocity_m_s: Point,
    pub com_acceleration_m_s2: Point,
    /// Direction of the link's reference line (A->B, E->C, B->C, D->G, D->I, H->M, F->H), from
    /// +x, counter-clockwise positive.
    pub angle_rad: f64,
    pub angular_velocity_rad_s: f64,
    pub angular_acceleration_rad_s2: f64,
}

impl Geometry {
    /// Every link's state at the leg's own crank angle `crank_rad`, in [`Link::ALL`] order.
    pub fn link_states(
        &self,
        crank_rad: f64,
        load: &DynamicsLoad,
    ) -> Result<[LinkState; 7], DynamicsError> {
        load.validate()?;
        let bodies = model::bodies(self, load.body_mass_kg, &load.model);
        let prepared = Prepared::new(
            self,
            bodies,
            load.crank_speed_rad_s,
            load.model.gravity_m_s2,
        );
        let p = prepared.chain.positions_at(crank_rad).map_err(|dyad| {
            DynamicsError::CannotAssembleAt {
                side: crate::mechanism::Side::Left,
                motor_deg: crank_rad.to_degrees(),
                dyad,
            }
        })?;
        let (sin, cos) = crank_rad.sin_cos();
        let leg = prepared.leg(&p, Lanes::splat(cos), Lanes::splat(sin));
        Ok(std::array::from_fn(|k| {
            let l = &leg.links[k];
            let axis = l.axis.lane(0);
            LinkState {
                link: Link::ALL[k],
                mass_kg: bodies[k].mass_kg,
                inertia_kg_m2: bodies[k].inertia,
                com_m: l.com.at.lane(0),
                com_velocity_m_s: l.com.velocity.lane(0),
                com_acceleration_m_s2: l.com.acceleration.lane(0),
                angle_rad: axis.y.atan2(axis.x),
                angular_velocity_rad_s: l.omega.0[0],
                angular_acceleration_rad_s2: l.alpha.0[0],
            }
        }))
    }
}
