//! Several crank angles solved at once.
//!
//! The pose is a serial chain (C, then D, then G, then H, then I), each step waiting on a
//! square root or a division, so one crank angle at a time leaves the processor idle between
//! them. Solving [`LANES`] independent crank angles side by side in plain arrays lets the
//! compiler interleave them and use packed SIMD instructions; nothing here is
//! platform-specific or `unsafe`.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Crank angles per block.
pub(crate) const LANES: usize = 8;

/// One `f64` per crank angle of a block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lanes(pub [f64; LANES]);

/// One flag per crank angle of a block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mask(pub [bool; LANES]);

macro_rules! lanewise {
    ($a:expr, $b:expr, |$x:ident, $y:ident| $body:expr) => {{
        let (a, b) = ($a, $b);
        let mut out = [0.0; LANES];
        for k in 0..LANES {
            let ($x, $y) = (a.0[k], b.0[k]);
            out[k] = $body;
        }
        Lanes(out)
    }};
}

impl Lanes {
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Lanes([v; LANES])
    }

    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(self.0.map(f))
    }

    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    #[inline(always)]
    pub fn min(self, o: Lanes) -> Self {
        lanewise!(self, o, |a, b| if a < b { a } else { b })
    }

    #[inline(always)]
    pub fn max(self, o: Lanes) -> Self {
        lanewise!(self, o, |a, b| if a > b { a } else { b })
    }

    #[inline(always)]
    pub fn gt(self, o: Lanes) -> Mask {
        let mut m = [false; LANES];
        for (k, flag) in m.iter_mut().enumerate() {
            *flag = self.0[k] > o.0[k];
        }
        Mask(m)
    }

    /// `then` where the mask is set, `self` elsewhere.
    #[inline(always)]
    pub fn select(self, mask: Mask, then: Lanes) -> Self {
        let mut out = self.0;
        for (k, v) in out.iter_mut().enumerate() {
            if mask.0[k] {
                *v = then.0[k];
            }
        }
        Lanes(out)
    }
}

impl Mask {
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.iter().all(|&m| m)
    }

    #[inline(always)]
    pub fn and(self, o: Mask) -> Mask {
        let mut m = self.0;
        for (k, flag) in m.iter_mut().enumerate() {
            *flag &= o.0[k];
        }
        Mask(m)
    }
}

impl Add for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn add(self, o: Lanes) -> Lanes {
        lanewise!(self, o, |a, b| a + b)
    }
}

impl Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(self, o: Lanes) -> Lanes {
        lanewise!(self, o, |a, b| a - b)
    }
}

impl Mul for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, o: Lanes) -> Lanes {
        lanewise!(self, o, |a, b| a * b)
    }
}

impl Div for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn div(self, o: Lanes) -> Lanes {
        lanewise!(self, o, |a, b| a / b)
    }
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        self.map(|a| -a)
    }
}

impl Mul<Lanes> for f64 {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, o: Lanes) -> Lanes {
        o.map(|a| self * a)
    }
}

/// A point of the plane per crank angle of a block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LanePoint {
    pub x: Lanes,
    pub y: Lanes,
}

impl LanePoint {
    pub const ORIGIN: LanePoint = LanePoint {
        x: Lanes([0.0; LANES]),
        y: Lanes([0.0; LANES]),
    };

    #[inline(always)]
    pub fn splat(p: super::Point) -> Self {
        LanePoint {
            x: Lanes::splat(p.x),
            y: Lanes::splat(p.y),
        }
    }

    #[inline(always)]
    pub fn dot(self, o: LanePoint) -> Lanes {
        self.x * o.x + self.y * o.y
    }

    /// z of the cross product: positive when `o` is counter-clockwise of `self`.
    #[inline(always)]
    pub fn cross(self, o: LanePoint) -> Lanes {
        self.x * o.y - self.y * o.x
    }

    #[inline(always)]
    pub fn norm_squared(self) -> Lanes {
        self.dot(self)
    }

    /// Rotated a quarter turn counter-clockwise.
    #[inline(always)]
    pub fn perp(self) -> LanePoint {
        LanePoint {
            x: -self.y,
            y: self.x,
        }
    }

    #[inline(always)]
    pub fn scale(self, k: Lanes) -> LanePoint {
        LanePoint {
            x: k * self.x,
            y: k * self.y,
        }
    }

    /// The point of lane `k`.
    #[inline(always)]
    pub fn lane(&self, k: usize) -> super::Point {
        super::Point::new(self.x.0[k], self.y.0[k])
    }
}

impl Add for LanePoint {
    type Output = LanePoint;
    #[inline(always)]
    fn add(self, o: LanePoint) -> LanePoint {
        LanePoint {
            x: self.x + o.x,
            y: self.y + o.y,
        }
    }
}

impl Sub for LanePoint {
    type Output = LanePoint;
    #[inline(always)]
    fn sub(self, o: LanePoint) -> LanePoint {
        LanePoint {
            x: self.x - o.x,
            y: self.y - o.y,
        }
    }
}

impl Mul<LanePoint> for f64 {
    type Output = LanePoint;
    #[inline(always)]
    fn mul(self, p: LanePoint) -> LanePoint {
        LanePoint {
            x: self * p.x,
            y: self * p.y,
        }
    }
}
