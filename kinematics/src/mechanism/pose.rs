//! The pose of one leg at a crank angle: every joint, hip and knee flexion, the dyads' margins,
//! and (for a given crank speed) the analytic rates and accelerations.

use serde::Serialize;

use super::dyad::{self, Apex, Dyad};
use super::{Geometry, Point};

/// Every moving joint of the leg, in mm, origin at the hip pivot F.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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

/// How far one dyad is from jamming at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DyadCheck {
    /// min(rp + rq - |PQ|, |PQ| - |rp - rq|), mm.
    pub margin_mm: f64,
    /// Angle at the apex between its two links, folded to 0..90 degrees.
    pub transmission_deg: f64,
}

impl From<Apex> for DyadCheck {
    fn from(a: Apex) -> Self {
        DyadCheck {
            margin_mm: a.margin,
            transmission_deg: a.transmission_sin.min(1.0).asin().to_degrees(),
        }
    }
}

/// The three dyads' checks, keyed by apex as in MECHANISM.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DyadChecks {
    #[serde(rename = "C")]
    pub c: DyadCheck,
    #[serde(rename = "G")]
    pub g: DyadCheck,
    #[serde(rename = "I")]
    pub i: DyadCheck,
}

impl DyadChecks {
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Motion {
    pub hip_rate_deg_s: f64,
    pub knee_rate_deg_s: f64,
    pub hip_accel_deg_s2: f64,
    pub knee_accel_deg_s2: f64,
    pub foot_velocity_mm_s: Point,
    pub foot_acceleration_mm_s2: Point,
}

/// The leg cannot be put together at this crank angle.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error, Serialize)]
#[error("the linkage cannot assemble at crank angle {crank_deg:.3} deg: dyad {} does not close", dyad.describe())]
pub struct PoseError {
    pub dyad: Dyad,
    pub crank_deg: f64,
}

/// Positions of every joint and the three apexes, the part every caller needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Positions {
    pub b: Point,
    pub c: Apex,
    pub d: Point,
    pub g: Apex,
    pub h: Point,
    pub i: Apex,
    pub m: Point,
}

impl Positions {
    /// Hip flexion in radians: -atan2(H.x - F.x, -(H.y - F.y)), F at the origin.
    #[inline]
    pub fn hip_rad(&self) -> f64 {
        -self.h.x.atan2(-self.h.y)
    }

    /// Knee flexion in radians: signed angle from F->H to H->M.
    #[inline]
    pub fn knee_rad(&self) -> f64 {
        let f = self.h;
        let t = self.m - self.h;
        f.cross(t).atan2(f.dot(t))
    }

    pub fn min_margin(&self) -> f64 {
        self.c.margin.min(self.g.margin).min(self.i.margin)
    }

    pub fn min_transmission_sin(&self) -> f64 {
        self.c
            .transmission_sin
            .min(self.g.transmission_sin)
            .min(self.i.transmission_sin)
    }
}

impl Geometry {
    /// Solves every joint from the crank direction (cos phi1, sin phi1), following the order of
    /// MECHANISM.md. Points on a link (D, H, M) are affine in the dyad apexes because the
    /// distance they are scaled by is the fixed link length.
    #[inline]
    pub(crate) fn positions(&self, cos: f64, sin: f64) -> Result<Positions, Dyad> {
        let b = self.a() + self.ab() * Point::new(cos, sin);
        let c = dyad::solve(b, self.bc(), self.e(), self.ec()).ok_or(Dyad::C)?;
        let d = b + (self.bd() / self.bc()) * (c.x - b);
        let g = dyad::solve(d, self.dg(), Point::ORIGIN, self.fg()).ok_or(Dyad::G)?;
        let h = (self.fh() / self.fg()) * g.x;
        let i = dyad::solve(d, self.di(), h, self.hi()).ok_or(Dyad::I)?;
        let m = h + (self.hm() / self.hi()) * (i.x - h);
        Ok(Positions {
            b,
            c,
            d,
            g,
            h,
            i,
            m,
        })
    }

    /// The leg's pose at its own crank angle (radians).
    pub fn pose(&self, crank_rad: f64) -> Result<Pose, PoseError> {
        let (sin, cos) = crank_rad.sin_cos();
        let p = self.positions(cos, sin).map_err(|dyad| PoseError {
            dyad,
            crank_deg: crank_rad.to_degrees(),
        })?;
        Ok(Pose::from_positions(crank_rad, &p))
    }

    /// The pose and its time derivatives when the crank turns at `crank_speed_rad_s`
    /// (negative is clockwise, the walking direction of MECHANISM.md).
    pub fn pose_with_motion(
        &self,
        crank_rad: f64,
        crank_speed_rad_s: f64,
    ) -> Result<(Pose, Motion), PoseError> {
        let (sin, cos) = crank_rad.sin_cos();
        let p = self.positions(cos, sin).map_err(|dyad| PoseError {
            dyad,
            crank_deg: crank_rad.to_degrees(),
        })?;
        Ok((
            Pose::from_positions(crank_rad, &p),
            self.motion(&p, cos, sin, crank_speed_rad_s),
        ))
    }

    /// Velocities and accelerations along the same chain as [`Geometry::positions`]; the fixed
    /// pivots E and F have zero velocity and acceleration.
    #[inline]
    pub(crate) fn motion(&self, p: &Positions, cos: f64, sin: f64, omega: f64) -> Motion {
        let zero = Point::ORIGIN;
        let e = self.e();
        let ab = self.ab();
        let vb = (ab * omega) * Point::new(-sin, cos);
        let ab_ = (-ab * omega * omega) * Point::new(cos, sin);

        let vc = dyad::velocity(p.c.x, p.b, vb, e, zero);
        let ac = dyad::acceleration(p.c.x, vc, p.b, vb, ab_, e, zero, zero);

        let k_d = self.bd() / self.bc();
        let vd = vb + k_d * (vc - vb);
        let ad = ab_ + k_d * (ac - ab_);

        let vg = dyad::velocity(p.g.x, p.d, vd, zero, zero);
        let ag = dyad::acceleration(p.g.x, vg, p.d, vd, ad, zero, zero, zero);

        let k_h = self.fh() / self.fg();
        let vh = k_h * vg;
        let ah = k_h * ag;

        let vi = dyad::velocity(p.i.x, p.d, vd, p.h, vh);
        let ai = dyad::acceleration(p.i.x, vi, p.d, vd, ad, p.h, vh, ah);

        let k_m = self.hm() / self.hi();
        let vm = vh + k_m * (vi - vh);
        let am = ah + k_m * (ai - ah);

        // Femur f = H - F and tibia t = M - H directions and their derivatives.
        let (f, vf, af) = (p.h, vh, ah);
        let (t, vt, at) = (p.m - p.h, vm - vh, am - ah);
        let (wf, alpha_f) = angular_rate(f, vf, af);
        let (wt, alpha_t) = angular_rate(t, vt, at);
        // hip = -(angle of f) + const, knee = angle of t - angle of f.
        Motion {
            hip_rate_deg_s: (-wf).to_degrees(),
            knee_rate_deg_s: (wt - wf).to_degrees(),
            hip_accel_deg_s2: (-alpha_f).to_degrees(),
            knee_accel_deg_s2: (alpha_t - alpha_f).to_degrees(),
            foot_velocity_mm_s: vm,
            foot_acceleration_mm_s2: am,
        }
    }
}

/// Rate and acceleration of the direction angle of a vector v: d/dt atan2(v.y, v.x).
#[inline]
fn angular_rate(v: Point, dv: Point, ddv: Point) -> (f64, f64) {
    let r2 = v.norm_squared();
    let w = v.cross(dv) / r2;
    let alpha = v.cross(ddv) / r2 - 2.0 * w * v.dot(dv) / r2;
    (w, alpha)
}

impl Pose {
    pub(crate) fn from_positions(crank_rad: f64, p: &Positions) -> Pose {
        Pose {
            crank_deg: crank_rad.to_degrees(),
            joints: Joints {
                b: p.b,
                c: p.c.x,
                d: p.d,
                g: p.g.x,
                h: p.h,
                i: p.i.x,
                m: p.m,
            },
            hip_flexion_deg: p.hip_rad().to_degrees(),
            knee_flexion_deg: p.knee_rad().to_degrees(),
            dyads: DyadChecks {
                c: p.c.into(),
                g: p.g.into(),
                i: p.i.into(),
            },
        }
    }
}
