//! The dyad: the one building block of the pose. A point X at distance `rp` from P and `rq`
//! from Q, on the left of the line P->Q (the assembly mode of MECHANISM.md's reference pose).
//!
//! Keeping the apex on a fixed side of P->Q is what keeps the assembly mode continuous: the apex
//! can only change side through `h = 0`, where the closure margin is zero, and a margin of zero
//! or less is reported as a failure rather than solved.

use serde::{Deserialize, Serialize};

use super::lanes::{LanePoint, Lanes, Mask};

/// The three dyads of the leg, named by their apex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub enum Dyad {
    /// Apex C of (B, BC) and (E, EC): the Chebyshev four-bar's coupler and rocker.
    C,
    /// Apex G of (D, DG) and (F, FG): the femur bar.
    G,
    /// Apex I of (D, DI) and (H, HI): the tibia bar.
    I,
}

impl Dyad {
    pub const ALL: [Dyad; 3] = [Dyad::C, Dyad::G, Dyad::I];

    /// The two joints and links the dyad closes, for messages a person reads.
    pub fn describe(self) -> &'static str {
        match self {
            Dyad::C => "C (coupler BC meets rocker EC)",
            Dyad::G => "G (bar DG meets femur at FG)",
            Dyad::I => "I (bar DI meets tibia at HI)",
        }
    }
}

/// The two link lengths of a dyad and the constants the solver derives from them once per
/// geometry rather than once per crank angle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Links {
    rp2_minus_rq2: f64,
    rp2: f64,
    sum: f64,
    abs_diff: f64,
    inv_rp_rq: f64,
    half_rp2_plus_rq2: f64,
}

impl Links {
    pub fn new(rp: f64, rq: f64) -> Self {
        Links {
            rp2_minus_rq2: rp * rp - rq * rq,
            rp2: rp * rp,
            sum: rp + rq,
            abs_diff: (rp - rq).abs(),
            inv_rp_rq: 1.0 / (rp * rq),
            half_rp2_plus_rq2: 0.5 * (rp * rp + rq * rq),
        }
    }
}

/// The apex of a block of crank angles, with what the constraints need to know about it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Apex {
    pub x: LanePoint,
    /// min(rp + rq - |PQ|, |PQ| - |rp - rq|), mm: how far the dyad is from failing to close.
    pub margin: Lanes,
    /// Lanes where the dyad closes (margin > 0); elsewhere the other fields are meaningless.
    pub closes: Mask,
    /// sin of the angle at X between X->P and X->Q (>= 0).
    pub transmission_sin: Lanes,
    /// |cos| of that angle: with the sine it gives the angle folded to 0..90 degrees.
    pub transmission_abs_cos: Lanes,
}

impl Apex {
    /// The transmission angle folded to 0..90 degrees, in radians.
    #[inline(always)]
    pub fn transmission_rad(&self) -> Lanes {
        super::angle::atan2(self.transmission_sin, self.transmission_abs_cos)
    }
}

/// Solves the apex for every lane. With a = (rp² - rq² + d²) / 2d along P->Q and
/// h = sqrt(rp² - a²) across it, X = P + (a/d) PQ + (h/d) perp(PQ); both ratios need only
/// 1/d², so the square root of d² (for the margin) and the division run side by side.
#[inline(always)]
pub(crate) fn solve(p: LanePoint, q: LanePoint, links: &Links) -> Apex {
    let pq = q - p;
    let d2 = pq.norm_squared();
    let d = d2.sqrt();
    let inv_d2 = Lanes::splat(1.0) / d2;
    let margin = (Lanes::splat(links.sum) - d).min(d - Lanes::splat(links.abs_diff));
    // P = Q with rp = rq gives a NaN margin; it compares false, so it does not close either.
    let closes = margin.gt(Lanes::splat(0.0));
    let along = Lanes::splat(0.5) * (Lanes::splat(links.rp2_minus_rq2) + d2) * inv_d2;
    let across = (Lanes::splat(links.rp2) * inv_d2 - along * along)
        .max(Lanes::splat(0.0))
        .sqrt();
    // |(P - X) x (Q - X)| = d h, twice the triangle's area; the cosine is the law of cosines.
    Apex {
        x: p + pq.scale(along) + pq.perp().scale(across),
        margin,
        closes,
        transmission_sin: links.inv_rp_rq * (d2 * across),
        transmission_abs_cos: (links.inv_rp_rq
            * (Lanes::splat(links.half_rp2_plus_rq2) - Lanes::splat(0.5) * d2))
            .abs(),
    }
}

/// A block of points with their velocities and accelerations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Motion {
    pub at: LanePoint,
    pub velocity: LanePoint,
    pub acceleration: LanePoint,
}

impl Motion {
    pub const FIXED_AT_ORIGIN: Motion = Motion {
        at: LanePoint::ORIGIN,
        velocity: LanePoint::ORIGIN,
        acceleration: LanePoint::ORIGIN,
    };
}

/// Velocity and acceleration of the apex X from those of P and Q. Differentiating
/// |X - P|² = rp² and |X - Q|² = rq² once gives (X - P)·(Ẋ - Ṗ) = 0 and (X - Q)·(Ẋ - Q̇) = 0;
/// twice, (X - P)·Ẍ = (X - P)·P̈ - |Ẋ - Ṗ|² and the same for Q. Both are 2x2 systems with the
/// matrix [X - P; X - Q], whose determinant is non-zero wherever the dyad closes.
#[inline(always)]
pub(crate) fn apex_motion(x: LanePoint, p: Motion, q: Motion) -> Motion {
    let u = x - p.at;
    let w = x - q.at;
    let inv_det = Lanes::splat(1.0) / u.cross(w);
    let solve = |bu: Lanes, bw: Lanes| LanePoint {
        x: (bu * w.y - bw * u.y) * inv_det,
        y: (u.x * bw - w.x * bu) * inv_det,
    };
    let velocity = solve(u.dot(p.velocity), w.dot(q.velocity));
    let acceleration = solve(
        u.dot(p.acceleration) - (velocity - p.velocity).norm_squared(),
        w.dot(q.acceleration) - (velocity - q.velocity).norm_squared(),
    );
    Motion {
        at: x,
        velocity,
        acceleration,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::Point;

    fn solve1(p: Point, q: Point, rp: f64, rq: f64) -> Option<(Point, f64, f64, f64)> {
        let a = solve(
            LanePoint::splat(p),
            LanePoint::splat(q),
            &Links::new(rp, rq),
        );
        a.closes.0[0].then(|| {
            (
                a.x.lane(0),
                a.margin.0[0],
                a.transmission_sin.0[0],
                a.transmission_rad().0[0].to_degrees(),
            )
        })
    }

    #[test]
    fn apex_is_at_both_distances_and_on_the_left() {
        let p = Point::new(0.0, 0.0);
        let q = Point::new(10.0, 0.0);
        let (x, margin, sin, deg) = solve1(p, q, 6.0, 8.0).unwrap();
        assert!((x.distance(p) - 6.0).abs() < 1e-12);
        assert!((x.distance(q) - 8.0).abs() < 1e-12);
        assert!((q - p).cross(x - p) > 0.0);
        // 6-8-10 is a right triangle: the angle at X is 90 degrees.
        assert!((sin - 1.0).abs() < 1e-12);
        assert!((deg - 90.0).abs() < 1e-9);
        assert!((margin - 4.0).abs() < 1e-12);
    }

    #[test]
    fn an_obtuse_apex_folds_to_its_supplement() {
        // Sides 3, 3 and a base of 3 sqrt 3: the apex angle is 120 degrees.
        let (_, _, _, deg) =
            solve1(Point::ORIGIN, Point::new(27f64.sqrt(), 0.0), 3.0, 3.0).unwrap();
        assert!((deg - 60.0).abs() < 1e-9);
    }

    #[test]
    fn too_far_apart_or_nested_does_not_close() {
        let p = Point::ORIGIN;
        assert!(solve1(p, Point::new(10.0, 0.0), 3.0, 4.0).is_none());
        assert!(solve1(p, Point::new(1.0, 0.0), 10.0, 2.0).is_none());
        assert!(solve1(p, p, 3.0, 3.0).is_none());
    }
}
