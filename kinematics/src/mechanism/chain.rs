//! The solver: the order of MECHANISM.md ("Solving a pose") for a block of crank angles, with
//! every constant a geometry implies computed once.
//!
//! Positions first (all a fit needs), then, on request, velocities and accelerations along the
//! same chain by differentiating each closure equation (never by finite differences).

use super::dyad::{self, Apex, Dyad, Links, Motion};
use super::lanes::{LANES, LanePoint, Lanes};
use super::{Geometry, Point, angle};

/// A geometry prepared for solving.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chain {
    a: Point,
    e: Point,
    ab: f64,
    c_links: Links,
    g_links: Links,
    i_links: Links,
    /// D = B + (BD / BC)(C - B), H = (FH / FG) G, M = H + (HM / HI)(I - H): points on a link
    /// are affine in the apexes because the distance they are scaled by is a fixed length.
    k_d: f64,
    k_h: f64,
    k_m: f64,
    inv_fh2: f64,
    inv_hm2: f64,
}

/// Every joint for a block of crank angles, with the three apexes' margins.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Positions {
    pub b: LanePoint,
    pub c: Apex,
    pub d: LanePoint,
    pub g: Apex,
    pub h: LanePoint,
    pub i: Apex,
    pub m: LanePoint,
}

/// Every moving joint with its velocity and acceleration (mm, mm/s, mm/s²), for a block: what
/// the dynamics needs; the pivots A, E and F are fixed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motions {
    pub b: Motion,
    pub c: Motion,
    pub d: Motion,
    pub g: Motion,
    pub h: Motion,
    pub i: Motion,
    pub m: Motion,
}

/// Rates of the joint angles, rad/s and rad/s², and the foot's motion, for a block.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rates {
    pub hip: Lanes,
    pub knee: Lanes,
    pub hip_accel: Lanes,
    pub knee_accel: Lanes,
    pub foot_velocity: LanePoint,
    pub foot_acceleration: LanePoint,
}

impl Chain {
    pub fn new(g: &Geometry) -> Self {
        Chain {
            a: g.a(),
            e: g.e(),
            ab: g.ab(),
            c_links: Links::new(g.bc(), g.ec()),
            g_links: Links::new(g.dg(), g.fg()),
            i_links: Links::new(g.di(), g.hi()),
            k_d: g.bd() / g.bc(),
            k_h: g.fh() / g.fg(),
            k_m: g.hm() / g.hi(),
            inv_fh2: 1.0 / (g.fh() * g.fh()),
            inv_hm2: 1.0 / (g.hm() * g.hm()),
        }
    }

    /// Every joint for the crank directions (cos phi1, sin phi1) of a block. Lanes where a
    /// dyad does not close hold meaningless values: see [`Positions::first_failure`].
    #[inline(always)]
    pub fn positions(&self, cos: Lanes, sin: Lanes) -> Positions {
        let b = LanePoint::splat(self.a) + self.ab * LanePoint { x: cos, y: sin };
        let c = dyad::solve(b, LanePoint::splat(self.e), &self.c_links);
        let d = b + self.k_d * (c.x - b);
        let g = dyad::solve(d, LanePoint::ORIGIN, &self.g_links);
        let h = self.k_h * g.x;
        let i = dyad::solve(d, h, &self.i_links);
        let m = h + self.k_m * (i.x - h);
        Positions {
            b,
            c,
            d,
            g,
            h,
            i,
            m,
        }
    }

    /// Velocities and accelerations of every joint at a constant crank speed `omega` (rad/s),
    /// each from the one before it along the chain; the pivots E and F are fixed.
    #[inline(always)]
    pub fn motions(&self, p: &Positions, cos: Lanes, sin: Lanes, omega: f64) -> Motions {
        let b = Motion {
            at: p.b,
            velocity: (self.ab * omega) * LanePoint { x: -sin, y: cos },
            acceleration: (-self.ab * omega * omega) * LanePoint { x: cos, y: sin },
        };
        let e = Motion {
            at: LanePoint::splat(self.e),
            ..Motion::FIXED_AT_ORIGIN
        };
        let c = dyad::apex_motion(p.c.x, b, e);
        let d = along(b, c, self.k_d);
        let g = dyad::apex_motion(p.g.x, d, Motion::FIXED_AT_ORIGIN);
        let h = along(Motion::FIXED_AT_ORIGIN, g, self.k_h);
        let i = dyad::apex_motion(p.i.x, d, h);
        let m = along(h, i, self.k_m);
        Motions {
            b,
            c,
            d,
            g,
            h,
            i,
            m,
        }
    }

    /// Rates of the joint angles and the foot at a constant crank speed `omega` (rad/s).
    #[inline(always)]
    pub fn rates(&self, p: &Positions, cos: Lanes, sin: Lanes, omega: f64) -> Rates {
        let Motions { h, m, .. } = self.motions(p, cos, sin, omega);

        // Femur f = H - F and tibia t = M - H; their lengths are FH and HM.
        let (wf, alpha_f) = angular_rate(h.at, h.velocity, h.acceleration, self.inv_fh2);
        let (wt, alpha_t) = angular_rate(
            m.at - h.at,
            m.velocity - h.velocity,
            m.acceleration - h.acceleration,
            self.inv_hm2,
        );
        // hip = -(direction of f) + constant; knee = direction of t - direction of f.
        Rates {
            hip: -wf,
            knee: wt - wf,
            hip_accel: -alpha_f,
            knee_accel: alpha_t - alpha_f,
            foot_velocity: m.velocity,
            foot_acceleration: m.acceleration,
        }
    }

    /// Positions of one crank angle (the lane-0 answer of a block filled with it), or the
    /// first dyad that fails there. For single poses and searches, not for sweeps.
    pub fn positions_at(&self, crank_rad: f64) -> Result<Positions, Dyad> {
        let (sin, cos) = crank_rad.sin_cos();
        let p = self.positions(Lanes::splat(cos), Lanes::splat(sin));
        match p.first_failure(0) {
            Some(dyad) => Err(dyad),
            None => Ok(p),
        }
    }
}

impl Positions {
    /// Hip flexion, radians: -atan2(H.x - F.x, -(H.y - F.y)) with F at the origin.
    #[inline(always)]
    pub fn hip_rad(&self) -> Lanes {
        -angle::atan2(self.h.x, -self.h.y)
    }

    /// Knee flexion, radians: the signed angle from F->H to H->M.
    #[inline(always)]
    pub fn knee_rad(&self) -> Lanes {
        let f = self.h;
        let t = self.m - self.h;
        angle::atan2(f.cross(t), f.dot(t))
    }

    #[inline(always)]
    pub fn min_margin(&self) -> Lanes {
        self.c.margin.min(self.g.margin).min(self.i.margin)
    }

    /// The sine of the smallest transmission angle (the sine grows with the folded angle).
    #[inline(always)]
    pub fn min_transmission_sin(&self) -> Lanes {
        self.c
            .transmission_sin
            .min(self.g.transmission_sin)
            .min(self.i.transmission_sin)
    }

    /// Whether every dyad closes in every lane.
    #[inline(always)]
    pub fn all_close(&self) -> bool {
        self.c.closes.and(self.g.closes).and(self.i.closes).all()
    }

    /// The first dyad of the chain that does not close in lane `k`.
    pub fn first_failure(&self, k: usize) -> Option<Dyad> {
        debug_assert!(k < LANES);
        [(Dyad::C, &self.c), (Dyad::G, &self.g), (Dyad::I, &self.i)]
            .into_iter()
            .find(|(_, apex)| !apex.closes.0[k])
            .map(|(dyad, _)| dyad)
    }
}

/// The point `from + k (to - from)`, with its derivatives.
#[inline(always)]
pub(crate) fn along(from: Motion, to: Motion, k: f64) -> Motion {
    Motion {
        at: from.at + k * (to.at - from.at),
        velocity: from.velocity + k * (to.velocity - from.velocity),
        acceleration: from.acceleration + k * (to.acceleration - from.acceleration),
    }
}

/// Rate and acceleration of the direction angle of a vector v of fixed length (1/|v|² given):
/// w = v x v̇ / |v|², and its derivative v x v̈ / |v|² - 2 w (v · v̇) / |v|². The last term
/// vanishes for a fixed length; it is kept because it costs one multiply and guards rounding.
#[inline(always)]
fn angular_rate(v: LanePoint, dv: LanePoint, ddv: LanePoint, inv_r2: f64) -> (Lanes, Lanes) {
    let w = inv_r2 * v.cross(dv);
    let alpha = inv_r2 * v.cross(ddv) - (2.0 * inv_r2) * (w * v.dot(dv));
    (w, alpha)
}

impl Geometry {
    pub(crate) fn chain(&self) -> Chain {
        Chain::new(self)
    }
}
