//! Newton-Euler for a block of crank angles: what each link needs from its joints to move as the
//! closure equations say (its mass times the acceleration of its centre, against gravity, and
//! its inertia times its angular acceleration), the power balance, and the joint forces solved
//! dyad by dyad from the tip of the chain back to the crank.
//!
//! The 21 equations of the seven links are block-triangular in this order: the tibia dyad (bar
//! DI and tibia) carries only its own loads; the femur dyad (bar DG and femur) carries its own and
//! the tibia's at H; the four-bar dyad (coupler and rocker) carries the two bars at D; the crank
//! carries the coupler at B and the motor torque. Each dyad is a 2x2 solve (moments of its two
//! links about their outer joints, for the force at the apex) and two force balances, with the
//! same determinant as the dyad's velocities: non-zero wherever the dyad closes.

use super::model::Body;
use crate::mechanism::chain::{Chain, Motions, Positions, along};
use crate::mechanism::dyad::Motion;
use crate::mechanism::lanes::{LanePoint, Lanes};
use crate::mechanism::{Geometry, Point};

/// A link's motion and what its joints must supply, per lane (SI units).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkKinetics {
    /// Its centre of mass, m, m/s, m/s².
    pub com: Motion,
    /// Q - P, m: the direction of the link.
    pub axis: LanePoint,
    /// Angle of P->Q: rate, rad/s, and acceleration, rad/s².
    pub omega: Lanes,
    pub alpha: Lanes,
    /// m (a + g y): the sum of the joint forces on the link, N.
    pub force: LanePoint,
    /// I alpha + (c - P) x force: the sum of their moments about P (with the motor's on the
    /// crank), N m.
    pub moment: Lanes,
    /// The rate of change of the link's kinetic and potential energy, W.
    pub power: Lanes,
}

/// The joint forces of a block, N (as in [`super::JointForces`]), and the motor's torque on the
/// crank, N m, counter-clockwise positive.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reactions {
    pub a: LanePoint,
    pub b: LanePoint,
    pub c: LanePoint,
    pub e: LanePoint,
    pub d_dg: LanePoint,
    pub d_di: LanePoint,
    pub g: LanePoint,
    pub f: LanePoint,
    pub h: LanePoint,
    pub i: LanePoint,
    pub motor_torque: Lanes,
}

/// A geometry, its patient and its crank speed, prepared for blocks of crank angles.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared {
    pub chain: Chain,
    bodies: [Body; 7],
    a: Point,
    e: Point,
    omega: f64,
    gravity: f64,
}

/// One leg's block: every link's kinetics and the joints they are written about, in m.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Leg {
    /// In [`super::Link::ALL`] order.
    pub links: [LinkKinetics; 7],
    a: LanePoint,
    b: LanePoint,
    c: LanePoint,
    d: LanePoint,
    e: LanePoint,
    g: LanePoint,
    h: LanePoint,
    i: LanePoint,
}

const MM: f64 = 1e-3;

impl Prepared {
    pub fn new(g: &Geometry, bodies: [Body; 7], omega: f64, gravity: f64) -> Self {
        Prepared {
            chain: g.chain(),
            bodies,
            a: MM * g.a(),
            e: MM * g.e(),
            omega,
            gravity,
        }
    }

    /// Every link's kinetics for a block whose positions close in every lane.
    #[inline(always)]
    pub fn leg(&self, p: &Positions, cos: Lanes, sin: Lanes) -> Leg {
        let Motions {
            b,
            c,
            d,
            g,
            h,
            i,
            m,
        } = self.chain.motions(p, cos, sin, self.omega);
        let (b, c, d, g, h, i, m) = (
            metres(b),
            metres(c),
            metres(d),
            metres(g),
            metres(h),
            metres(i),
            metres(m),
        );
        let fixed = |at: Point| Motion {
            at: LanePoint::splat(at),
            ..Motion::FIXED_AT_ORIGIN
        };
        let (a, e, f) = (fixed(self.a), fixed(self.e), Motion::FIXED_AT_ORIGIN);
        // Each link on its reference line P->Q, as in `model::bodies`.
        let ends = [(a, b), (e, c), (b, c), (d, g), (d, i), (h, m), (f, h)];
        let links = std::array::from_fn(|k| {
            let (p, q) = ends[k];
            kinetics(&self.bodies[k], &p, &q, self.gravity)
        });
        Leg {
            links,
            a: a.at,
            b: b.at,
            c: c.at,
            d: d.at,
            e: e.at,
            g: g.at,
            h: h.at,
            i: i.at,
        }
    }
}

impl Leg {
    /// The motor power of the power balance, W: the rate of change of the leg's energy.
    #[inline(always)]
    pub fn power(&self) -> Lanes {
        self.links
            .iter()
            .fold(Lanes::splat(0.0), |sum, l| sum + l.power)
    }

    /// The joint forces and the motor torque, dyad by dyad from the tip (module comment).
    #[inline(always)]
    pub fn reactions(&self) -> Reactions {
        let [crank, rocker, coupler, bar_dg, bar_di, tibia, femur] = &self.links;

        // Tibia dyad: bar DI (D->I) and the tibia about H. f_i acts on bar DI at I.
        let f_i = apex_force(
            self.i - self.d,
            self.i - self.h,
            bar_di.moment,
            tibia.moment,
        );
        let d_di = bar_di.force - f_i;
        let h = tibia.force + f_i;

        // Femur dyad: bar DG (D->G) and the femur about F (the origin), which also carries the
        // tibia's reaction -h at H.
        let femur_force = femur.force + h;
        let femur_moment = femur.moment + self.h.cross(h);
        let f_g = apex_force(self.g - self.d, self.g, bar_dg.moment, femur_moment);
        let d_dg = bar_dg.force - f_g;
        let f = femur_force + f_g;

        // Four-bar dyad: the coupler about B, which also carries both bars' reactions at D, and
        // the rocker about E. f_c acts on the coupler at C.
        let at_d = d_dg + d_di;
        let coupler_force = coupler.force + at_d;
        let coupler_moment = coupler.moment + (self.d - self.b).cross(at_d);
        let f_c = apex_force(
            self.c - self.b,
            self.c - self.e,
            coupler_moment,
            rocker.moment,
        );
        let b = coupler_force - f_c;
        let e = rocker.force + f_c;

        // The crank carries the coupler's reaction -b at B and the motor torque.
        let a = crank.force + b;
        let motor_torque = crank.moment + (self.b - self.a).cross(b);
        Reactions {
            a,
            b,
            c: -1.0 * f_c,
            e,
            d_dg,
            d_di,
            g: -1.0 * f_g,
            f,
            h,
            i: -1.0 * f_i,
            motor_torque,
        }
    }
}

fn metres(m: Motion) -> Motion {
    Motion {
        at: MM * m.at,
        velocity: MM * m.velocity,
        acceleration: MM * m.acceleration,
    }
}

/// What the joints of one link must supply for it to move as P and Q do.
#[inline(always)]
fn kinetics(body: &Body, p: &Motion, q: &Motion, gravity: f64) -> LinkKinetics {
    let r = q.at - p.at;
    let vr = q.velocity - p.velocity;
    let ar = q.acceleration - p.acceleration;
    // For a fixed length, r x v = |r|² w and r x a = |r|² alpha (r . v = 0 removes the rest).
    let omega = body.inv_len2 * r.cross(vr);
    let alpha = body.inv_len2 * r.cross(ar);
    let com = along(*p, *q, body.com);
    let force = body.mass_kg
        * LanePoint {
            x: com.acceleration.x,
            y: com.acceleration.y + Lanes::splat(gravity),
        };
    let spin = body.inertia * alpha;
    LinkKinetics {
        com,
        axis: r,
        omega,
        alpha,
        force,
        moment: spin + body.com * r.cross(force),
        power: force.dot(com.velocity) + spin * omega,
    }
}

/// The force on a dyad's first link at its apex X, from the two links' moment equations about
/// their outer joints P and Q: u x f = k1 and w x (-f) = k2 with u = X - P, w = X - Q, so
/// f = (k1 w + k2 u) / (u x w).
#[inline(always)]
fn apex_force(u: LanePoint, w: LanePoint, k1: Lanes, k2: Lanes) -> LanePoint {
    let inv_det = Lanes::splat(1.0) / u.cross(w);
    (w.scale(k1) + u.scale(k2)).scale(inv_det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_apex_force_satisfies_both_moment_equations() {
        let lane = |x: f64, y: f64| LanePoint::splat(Point::new(x, y));
        let (u, w) = (lane(0.3, 0.1), lane(-0.05, 0.4));
        let (k1, k2) = (Lanes::splat(2.5), Lanes::splat(-1.25));
        let f = apex_force(u, w, k1, k2);
        assert!((u.cross(f).0[0] - 2.5).abs() < 1e-12);
        assert!((w.cross(-1.0 * f).0[0] + 1.25).abs() < 1e-12);
    }
}
