//! The pose of one leg at a crank angle: every joint, hip and knee flexion, the dyads' margins,
//! and (for a given crank speed) the analytic rates and accelerations.

use serde::{Deserialize, Serialize};

use super::Geometry;
use super::Point;
use super::chain::{Chain, Positions};
use super::dyad::{Apex, Dyad};
use super::lanes::Lanes;

/// Every moving joint of the leg, in mm, origin at the hip pivot F.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Joints {
    #[serde(rename = "B")]
    pub b: Point,
    #[serde(rename = "C")]
    pub c: Point,
    #[serde(rename = "D")]
    pub d: Point,
    #[serde(rename = "G")]
    pub g: Point,
    #[serde(rename = "H")]
    pub h: Point,
    #[serde(rename = "I")]
    pub i: Point,
    /// The foot (ankle) point.
    #[serde(rename = "M")]
    pub m: Point,
}

impl Joints {
    pub(crate) fn from_lane(p: &Positions, k: usize) -> Joints {
        Joints {
            b: p.b.lane(k),
            c: p.c.x.lane(k),
            d: p.d.lane(k),
            g: p.g.x.lane(k),
            h: p.h.lane(k),
            i: p.i.x.lane(k),
            m: p.m.lane(k),
        }
    }
}

/// How far one dyad is from jamming at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct DyadCheck {
    /// min(rp + rq - |PQ|, |PQ| - |rp - rq|), mm.
    pub margin_mm: f64,
    /// Angle at the apex between its two links, folded to 0..90 degrees.
    pub transmission_deg: f64,
}

/// The three dyads' checks, keyed by apex as in MECHANISM.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct DyadChecks {
    #[serde(rename = "C")]
    pub c: DyadCheck,
    #[serde(rename = "G")]
    pub g: DyadCheck,
    #[serde(rename = "I")]
    pub i: DyadCheck,
}

impl DyadChecks {
    /// Lane `k` of a block whose transmission angles (radians) are already computed.
    pub(crate) fn from_lanes(p: &Positions, transmission: &[Lanes; 3], k: usize) -> DyadChecks {
        let check = |apex: &Apex, t: &Lanes| DyadCheck {
            margin_mm: apex.margin.0[k],
            transmission_deg: t.0[k].to_degrees(),
        };
        DyadChecks {
            c: check(&p.c, &transmission[0]),
            g: check(&p.g, &transmission[1]),
            i: check(&p.i, &transmission[2]),
        }
    }

    fn from_lane(p: &Positions, k: usize) -> DyadChecks {
        let t = [
            p.c.transmission_rad(),
            p.g.transmission_rad(),
            p.i.transmission_rad(),
        ];
        DyadChecks::from_lanes(p, &t, k)
    }

    pub fn min_margin_mm(&self) -> f64 {
        self.c.margin_mm.min(self.g.margin_mm).min(self.i.margin_mm)
    }
    pub fn min_transmission_deg(&self) -> f64 {
        self.c
            .transmission_deg
            .min(self.g.transmission_deg)
            .min(self.i.transmission_deg)
    }
}

/// The leg at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Pose {
    /// The leg's own crank angle phi1, degrees from +x, counter-clockwise positive.
    pub crank_deg: f64,
    pub joints: Joints,
    /// Femur from the downward vertical, positive toward the walking direction (-x).
    pub hip_flexion_deg: f64,
    /// Femur to tibia, counter-clockwise positive (the foot swings behind the femur line).
    pub knee_flexion_deg: f64,
    pub dyads: DyadChecks,
}

/// Time derivatives of the pose at a constant crank speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Motion {
    pub hip_rate_deg_s: f64,
    pub knee_rate_deg_s: f64,
    pub hip_accel_deg_s2: f64,
    pub knee_accel_deg_s2: f64,
    pub foot_velocity_mm_s: Point,
    pub foot_acceleration_mm_s2: Point,
}

/// The leg cannot be put together at this crank angle.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[error("the linkage cannot assemble at crank angle {crank_deg:.3} deg: dyad {} does not close", dyad.describe())]
pub struct PoseError {
    pub dyad: Dyad,
    pub crank_deg: f64,
}

impl Geometry {
    /// The leg's pose at its own crank angle (radians).
    pub fn pose(&self, crank_rad: f64) -> Result<Pose, PoseError> {
        let p = self.positions_or_error(&self.chain(), crank_rad)?;
        Ok(Pose::from_lane(crank_rad, &p, 0))
    }

    /// The pose and its time derivatives when the crank turns at `crank_speed_rad_s`
    /// (negative is clockwise, the walking direction of MECHANISM.md).
    pub fn pose_with_motion(
        &self,
        crank_rad: f64,
        crank_speed_rad_s: f64,
    ) -> Result<(Pose, Motion), PoseError> {
        let chain = self.chain();
        let p = self.positions_or_error(&chain, crank_rad)?;
        let (sin, cos) = crank_rad.sin_cos();
        let r = chain.rates(&p, Lanes::splat(cos), Lanes::splat(sin), crank_speed_rad_s);
        let motion = Motion {
            hip_rate_deg_s: r.hip.0[0].to_degrees(),
            knee_rate_deg_s: r.knee.0[0].to_degrees(),
            hip_accel_deg_s2: r.hip_accel.0[0].to_degrees(),
            knee_accel_deg_s2: r.knee_accel.0[0].to_degrees(),
            foot_velocity_mm_s: r.foot_velocity.lane(0),
            foot_acceleration_mm_s2: r.foot_acceleration.lane(0),
        };
        Ok((Pose::from_lane(crank_rad, &p, 0), motion))
    }

    fn positions_or_error(&self, chain: &Chain, crank_rad: f64) -> Result<Positions, PoseError> {
        chain.positions_at(crank_rad).map_err(|dyad| PoseError {
            dyad,
            crank_deg: crank_rad.to_degrees(),
        })
    }
}

impl Pose {
    fn from_lane(crank_rad: f64, p: &Positions, k: usize) -> Pose {
        Pose {
            crank_deg: crank_rad.to_degrees(),
            joints: Joints::from_lane(p, k),
            hip_flexion_deg: p.hip_rad().0[k].to_degrees(),
            knee_flexion_deg: p.knee_rad().0[k].to_degrees(),
            dyads: DyadChecks::from_lane(p, k),
        }
    }
}
