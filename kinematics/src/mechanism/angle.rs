//! A fast, branch-light `atan2` for the solver's hot loop.
//!
//! A sweep takes five inverse tangents per crank angle (hip, knee, three transmission angles).
//! The C library's `atan2` is a call per angle that the compiler cannot vectorise; this one is
//! straight-line arithmetic on a block of lanes ([`super::lanes`]). It reduces the argument
//! to |u| <= tan(pi/8) and evaluates a degree-8 polynomial in u², fitted (least squares on
//! Chebyshev nodes, 50-digit arithmetic) to atan(u)/u: absolute error under 1e-14 rad (6e-13
//! degree), far inside every tolerance the model is held to.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::lanes::{LANES, Lanes};

const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// atan(u)/u as a polynomial in z = u², lowest degree first.
const ATAN_OVER_U: [f64; 9] = [
    0.999_999_999_999_973_5,
    -0.333_333_333_308_211_6,
    0.199_999_996_070_387_2,
    -0.142_856_905_231_602_7,
    0.111_103_873_059_812_17,
    -0.090_784_200_243_625_96,
    0.075_638_952_336_839_83,
    -0.058_751_905_306_643_24,
    0.030_672_387_580_474_945,
];

/// The angle of (x, y) in (-pi, pi] for each lane, as `f64::atan2(y, x)`; 0 at the origin.
/// Every branch is a per-lane select, so a block is computed without jumps.
#[inline(always)]
pub(crate) fn atan2(y: Lanes, x: Lanes) -> Lanes {
    let zero = Lanes::splat(0.0);
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay.gt(ax);
    let num = ay.select(steep, ax);
    let den = ax.select(steep, ay);
    // atan(t) = pi/4 + atan((t - 1) / (t + 1)) brings t in (tan(pi/8), 1] into |u| <= tan(pi/8).
    let reduced = num.gt(TAN_PI_8 * den);
    let u = num.select(reduced, num - den) / den.select(reduced, num + den);
    let z = u * u;
    let mut p = Lanes::splat(ATAN_OVER_U[8]);
    for &c in ATAN_OVER_U[..8].iter().rev() {
        p = p * z + Lanes::splat(c);
    }
    let mut r = u * p;
    r = r.select(reduced, r + Lanes::splat(FRAC_PI_4));
    r = r.select(steep, Lanes::splat(FRAC_PI_2) - r);
    r = r.select(zero.gt(x), Lanes::splat(PI) - r);
    r = r.select(zero.gt(y), -r);
    r.select(Lanes::splat(f64::MIN_POSITIVE).gt(den), zero)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atan2(y: f64, x: f64) -> f64 {
        super::atan2(Lanes::splat(y), Lanes::splat(x)).0[0]
    }

    #[test]
    fn agrees_with_the_library_atan2_around_the_circle() {
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let t = k as f64 * (std::f64::consts::TAU / 200_000.0) - PI;
            for r in [1e-3, 1.0, 450.0, 1e6] {
                let (y, x) = (r * t.sin(), r * t.cos());
                worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-14, "worst difference {worst:e} rad");
    }

    #[test]
    fn axes_and_origin() {
        assert_eq!(atan2(0.0, 1.0), 0.0);
        assert_eq!(atan2(1.0, 0.0), FRAC_PI_2);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-1.0, 0.0), -FRAC_PI_2);
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }
}

/// `count` equally spaced angles `start + k step`, in blocks of [`LANES`] with their cosines
/// and sines. A last, partial block repeats its last angle in the unused lanes (a real crank
/// angle, so it cannot fail where the used lanes do not); `len` says how many lanes are used.
pub(crate) struct AngleBlocks {
    start: f64,
    step: f64,
    step_cos: f64,
    step_sin: f64,
    k: usize,
    count: usize,
    cos: f64,
    sin: f64,
}

/// One block of angles.
pub(crate) struct AngleBlock {
    /// Index of lane 0's angle in the whole sequence.
    pub first: usize,
    pub len: usize,
    pub angle: [f64; LANES],
    pub cos: Lanes,
    pub sin: Lanes,
}

/// Rotating by the step is a complex multiplication, far cheaper than `sin_cos`; the exact
/// values are recomputed every `RESYNC` angles so rounding cannot accumulate (the drift over one
/// stretch stays below 1e-14).
const RESYNC: usize = 32;

impl AngleBlocks {
    pub fn new(start: f64, step: f64, count: usize) -> Self {
        let (step_sin, step_cos) = step.sin_cos();
        AngleBlocks {
            start,
            step,
            step_cos,
            step_sin,
            k: 0,
            count,
            cos: 1.0,
            sin: 0.0,
        }
    }

    #[inline(always)]
    fn advance(&mut self) -> f64 {
        let angle = self.start + self.step * self.k as f64;
        if self.k.is_multiple_of(RESYNC) {
            (self.sin, self.cos) = angle.sin_cos();
        } else {
            let (c, s) = (self.cos, self.sin);
            self.cos = c * self.step_cos - s * self.step_sin;
            self.sin = s * self.step_cos + c * self.step_sin;
        }
        self.k += 1;
        angle
    }
}

impl Iterator for AngleBlocks {
    type Item = AngleBlock;

    #[inline]
    fn next(&mut self) -> Option<AngleBlock> {
        if self.k >= self.count {
            return None;
        }
        let first = self.k;
        let len = (self.count - self.k).min(LANES);
        let mut angle = [0.0; LANES];
        let mut cos = [0.0; LANES];
        let mut sin = [0.0; LANES];
        for lane in 0..LANES {
            if lane < len {
                angle[lane] = self.advance();
            } else {
                angle[lane] = angle[len - 1];
            }
            let (c, s) = if lane < len {
                (self.cos, self.sin)
            } else {
                (cos[len - 1], sin[len - 1])
            };
            cos[lane] = c;
            sin[lane] = s;
        }
        Some(AngleBlock {
            first,
            len,
            angle,
            cos: Lanes(cos),
            sin: Lanes(sin),
        })
    }
}

#[cfg(test)]
mod block_tests {
    use super::*;

    #[test]
    fn blocks_match_sin_cos_and_pad_the_last_one() {
        let mut n = 0;
        let mut last_len = 0;
        for block in AngleBlocks::new(0.3, -std::f64::consts::TAU / 1001.0, 1001) {
            for lane in 0..LANES {
                let a = block.angle[lane];
                assert!((block.cos.0[lane] - a.cos()).abs() < 1e-14);
                assert!((block.sin.0[lane] - a.sin()).abs() < 1e-14);
            }
            n += block.len;
            last_len = block.len;
        }
        assert_eq!(n, 1001);
        assert_eq!(last_len, 1001 % LANES);
    }
}
