//! The dyad: the one building block of the pose. A point X at distance `rp` from P and `rq`
//! from Q, on the left of the line P->Q (the assembly mode of MECHANISM.md's reference pose).
//!
//! Keeping the apex on a fixed side of P->Q is what keeps the assembly mode continuous: the apex
//! can only change side through `h = 0`, where the closure margin is zero, and a margin of zero
//! or less is reported as a failure rather than solved.

use serde::Serialize;

use super::Point;

/// The three dyads of the leg, named by their apex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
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

/// A solved apex with what the constraints need to know about it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Apex {
    pub x: Point,
    /// min(rp + rq - |PQ|, |PQ| - |rp - rq|), mm: how far the dyad is from failing to close.
    pub margin: f64,
    /// sin of the angle at X between X->P and X->Q, which is >= 0 and, folded to 0..90 degrees,
    /// grows with the transmission angle. Kept as a sine so a sweep takes one `asin` per sample.
    pub transmission_sin: f64,
}

/// Solves the apex, or `None` when the dyad cannot close (margin <= 0).
#[inline]
pub(crate) fn solve(p: Point, rp: f64, q: Point, rq: f64) -> Option<Apex> {
    let pq = q - p;
    let d2 = pq.norm_squared();
    let d = d2.sqrt();
    let margin = (rp + rq - d).min(d - (rp - rq).abs());
    // `!(margin > 0)` also catches NaN from coincident P and Q.
    if !(margin > 0.0) {
        return None;
    }
    let a = (rp * rp - rq * rq + d2) / (2.0 * d);
    let h = (rp * rp - a * a).max(0.0).sqrt();
    let x = p + (a / d) * pq + (h / d) * pq.perp();
    // |(P - X) x (Q - X)| = |PQ| * h, the doubled triangle area.
    let transmission_sin = d * h / (rp * rq);
    Some(Apex {
        x,
        margin,
        transmission_sin,
    })
}

/// Velocity of the apex from those of P and Q, by differentiating |X - P|² = rp² and
/// |X - Q|² = rq²: (X - P)·(Ẋ - Ṗ) = 0 and (X - Q)·(Ẋ - Q̇) = 0, a 2x2 linear system.
#[inline]
pub(crate) fn velocity(x: Point, p: Point, vp: Point, q: Point, vq: Point) -> Point {
    let u = x - p;
    let w = x - q;
    solve_2x2(u, w, u.dot(vp), w.dot(vq))
}

/// Acceleration of the apex: differentiating the velocity equations once more gives
/// (X - P)·Ẍ = (X - P)·P̈ - |Ẋ - Ṗ|², and the same for Q.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn acceleration(
    x: Point,
    vx: Point,
    p: Point,
    vp: Point,
    ap: Point,
    q: Point,
    vq: Point,
    aq: Point,
) -> Point {
    let u = x - p;
    let w = x - q;
    solve_2x2(
        u,
        w,
        u.dot(ap) - (vx - vp).norm_squared(),
        w.dot(aq) - (vx - vq).norm_squared(),
    )
}

/// Solves [u; w] X = [bu; bw] by Cramer's rule. The determinant is u x w, which is non-zero
/// whenever the dyad's margin is positive (X is then off the line P->Q).
#[inline]
fn solve_2x2(u: Point, w: Point, bu: f64, bw: f64) -> Point {
    let det = u.cross(w);
    Point::new((bu * w.y - bw * u.y) / det, (u.x * bw - w.x * bu) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apex_is_at_both_distances_and_on_the_left() {
        let p = Point::new(0.0, 0.0);
        let q = Point::new(10.0, 0.0);
        let a = solve(p, 6.0, q, 8.0).unwrap();
        assert!((a.x.distance(p) - 6.0).abs() < 1e-12);
        assert!((a.x.distance(q) - 8.0).abs() < 1e-12);
        assert!((q - p).cross(a.x - p) > 0.0);
        // 6-8-10 is a right triangle: the angle at X is 90 degrees.
        assert!((a.transmission_sin - 1.0).abs() < 1e-12);
        assert!((a.margin - 4.0).abs() < 1e-12);
    }

    #[test]
    fn too_far_apart_or_nested_does_not_close() {
        let p = Point::ORIGIN;
        assert!(solve(p, 3.0, Point::new(10.0, 0.0), 4.0).is_none());
        assert!(solve(p, 10.0, Point::new(1.0, 0.0), 2.0).is_none());
        assert!(solve(p, 3.0, p, 3.0).is_none());
    }
}
