//! The fit's model: what a parameter vector predicts and how far that is from the target.
//!
//! Parameters are the optimised dimensions of each leg, leg after leg, and (for the local
//! refinement) the motor phase: the motor crank angle at the first leg's heel strike. The
//! model never decides anything; [`super::de`] and [`super::refine`] search it.
//!
//! Cycle point j (0..=100) of a leg whose heel strike comes `offset` cycles after the first
//! leg's is reached at motor angle `phase - 2 pi (offset + j / 100)` (the crank turns
//! clockwise), and the leg's own crank is that plus its side's offset.

use std::f64::consts::TAU;

use crate::mechanism::angle::AngleBlocks;
use crate::mechanism::chain::Positions;
use crate::mechanism::lanes::LANES;
use crate::mechanism::{CYCLE_POINTS, Dimension, Geometry, Side};

use super::de::Fitness;

/// Distinct crank angles in a cycle: point 100 is point 0 a turn later.
pub(crate) const TURN: usize = CYCLE_POINTS - 1;

/// A violation this large means the linkage does not assemble somewhere on the turn; the
/// number of failing crank angles is added so that fewer is better.
const DOES_NOT_ASSEMBLE: f64 = 1e3;

/// Weight of a constraint shortfall (per mm or per degree) in the least-squares residuals,
/// against residuals of joint angles in degrees.
const PENALTY: f64 = 30.0;

/// One leg of the problem.
#[derive(Debug, Clone)]
pub(crate) struct Leg {
    pub side: Side,
    /// The profile's base geometry with this patient's FH and HM.
    pub base: Geometry,
    pub dims: Vec<Dimension>,
    pub hip: [f64; CYCLE_POINTS],
    pub knee: [f64; CYCLE_POINTS],
    /// Cycles from the first leg's heel strike to this leg's, in [0, 1).
    pub offset: f64,
    /// The target in the first leg's timeline (shifted by `offset`), for the phase scan.
    scan_hip: [f64; CYCLE_POINTS],
    scan_knee: [f64; CYCLE_POINTS],
}

impl Leg {
    pub fn new(
        side: Side,
        base: Geometry,
        dims: Vec<Dimension>,
        hip: [f64; CYCLE_POINTS],
        knee: [f64; CYCLE_POINTS],
        offset: f64,
    ) -> Self {
        Leg {
            side,
            base,
            dims,
            hip,
            knee,
            offset,
            scan_hip: shift_cycle(&hip, offset),
            scan_knee: shift_cycle(&knee, offset),
        }
    }
}

/// The thresholds every dyad must keep over the whole turn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub min_margin_mm: f64,
    pub min_transmission_deg: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub legs: Vec<Leg>,
    pub hip_weight: f64,
    pub knee_weight: f64,
    pub limits: Limits,
    min_transmission_sin: f64,
}

/// A leg's hip and knee (degrees) at the motor angles 2 pi k / 100.
struct TurnCurve {
    hip: [f64; TURN],
    knee: [f64; TURN],
}

impl Model {
    pub fn new(legs: Vec<Leg>, hip_weight: f64, knee_weight: f64, limits: Limits) -> Self {
        Model {
            legs,
            hip_weight,
            knee_weight,
            limits,
            min_transmission_sin: limits.min_transmission_deg.to_radians().sin(),
        }
    }

    /// Number of dimension parameters (the phase comes after them in a full vector).
    pub fn dims(&self) -> usize {
        self.legs.iter().map(|l| l.dims.len()).sum()
    }

    /// Leg `k`'s geometry for the dimension parameters `x`.
    pub fn geometry(&self, k: usize, x: &[f64]) -> Option<Geometry> {
        let start: usize = self.legs[..k].iter().map(|l| l.dims.len()).sum();
        let leg = &self.legs[k];
        let values = leg.dims.iter().copied().zip(x[start..].iter().copied());
        leg.base.with_values(values).ok()
    }

    /// For the global search: the constraint violation of `x` and, if feasible, the cost at
    /// the best motor phase, found by trying the 100 whole-percent shifts and refining the best
    /// with a parabola. Returns the phase too.
    pub fn profiled(&self, x: &[f64]) -> (Fitness, f64) {
        let mut curves = Vec::with_capacity(self.legs.len());
        let mut violation = 0.0;
        for k in 0..self.legs.len() {
            // An invalid geometry (FG past FH, say) ranks with one that fails everywhere.
            let Some(g) = self.geometry(k, x) else {
                violation += DOES_NOT_ASSEMBLE + TURN as f64;
                continue;
            };
            match self.turn_curve(&g, self.legs[k].side) {
                Ok(c) => curves.push(c),
                Err(v) => violation += v,
            }
        }
        if violation > 0.0 {
            return (infeasible(violation), 0.0);
        }
        let mut costs = [0.0; TURN];
        for (leg, curve) in self.legs.iter().zip(&curves) {
            self.add_shift_costs(leg, curve, &mut costs);
        }
        let (s, _) = costs
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (s, &c)| if c < best.1 { (s, c) } else { best },
            );
        let (minus, here, plus) = (
            costs[(s + TURN - 1) % TURN],
            costs[s],
            costs[(s + 1) % TURN],
        );
        let curvature = minus - 2.0 * here + plus;
        let (delta, cost) = if curvature > 0.0 {
            let delta = (0.5 * (minus - plus) / curvature).clamp(-0.5, 0.5);
            (delta, here - 0.25 * (minus - plus) * delta)
        } else {
            (0.0, here)
        };
        let phase = TAU * (s as f64 + delta) / TURN as f64;
        // Validated weights (at most 100, scaled to sum to 2) and angles within a turn keep
        // the cost far from overflow: at most 2 x 101 x 360^2 per leg.
        debug_assert!(cost.is_finite(), "cost {cost} at {x:?}");
        (
            Fitness {
                violation: 0.0,
                cost: cost.max(0.0),
            },
            phase,
        )
    }

    /// Hip and knee over the turn on the motor grid, or the constraint violation.
    fn turn_curve(&self, g: &Geometry, side: Side) -> Result<TurnCurve, f64> {
        let chain = g.chain();
        let mut curve = TurnCurve {
            hip: [0.0; TURN],
            knee: [0.0; TURN],
        };
        let mut min_margin = f64::INFINITY;
        let mut min_sin = f64::INFINITY;
        let mut failing = 0usize;
        let blocks = AngleBlocks::new(side.crank_offset_rad(), TAU / TURN as f64, TURN);
        for (b, block) in blocks.enumerate() {
            let p = chain.positions(block.cos, block.sin);
            if !p.all_close() {
                failing += count_failing(&p, block.len);
                continue;
            }
            let (hip, knee) = (p.hip_rad(), p.knee_rad());
            let (margin, sin) = (p.min_margin(), p.min_transmission_sin());
            for k in 0..block.len {
                curve.hip[b * LANES + k] = hip.0[k].to_degrees();
                curve.knee[b * LANES + k] = knee.0[k].to_degrees();
                min_margin = min_margin.min(margin.0[k]);
                min_sin = min_sin.min(sin.0[k]);
            }
        }
        if failing > 0 {
            return Err(DOES_NOT_ASSEMBLE + failing as f64);
        }
        let violation = (self.limits.min_margin_mm - min_margin).max(0.0)
            + sin_shortfall_deg(self.min_transmission_sin, min_sin);
        if violation > 0.0 {
            Err(violation)
        } else {
            Ok(curve)
        }
    }

    /// Adds, for every whole-percent shift s, the weighted squared error of the leg when the
    /// first leg's heel strike is at motor angle 2 pi s / 100.
    fn add_shift_costs(&self, leg: &Leg, curve: &TurnCurve, costs: &mut [f64; TURN]) {
        // Cycle point j at shift s is turn sample (s - j) mod 100. Laying the curve out
        // reversed and repeated makes that a contiguous run: q[(j - s) mod 100 + ..].
        // Indices o + j reach 99 + 100: two turns of samples.
        let mut q_hip = [0.0; 2 * TURN];
        let mut q_knee = [0.0; 2 * TURN];
        for k in 0..q_hip.len() {
            let src = (TURN - k % TURN) % TURN;
            q_hip[k] = curve.hip[src];
            q_knee[k] = curve.knee[src];
        }
        for (s, cost) in costs.iter_mut().enumerate() {
            let o = (TURN - s) % TURN;
            let (wh, wk) = (self.hip_weight, self.knee_weight);
            let mut sum = 0.0;
            for j in 0..CYCLE_POINTS {
                let dh = q_hip[o + j] - leg.scan_hip[j];
                let dk = q_knee[o + j] - leg.scan_knee[j];
                sum += wh * dh * dh + wk * dk * dk;
            }
            *cost += sum;
        }
    }

    /// Least-squares residuals of the full parameter vector (dimensions, then motor phase):
    /// sqrt(weight) x error in degrees at each cycle point of each leg, then the constraint
    /// shortfalls over the turn. Returns false (and large residuals) where the linkage does not
    /// assemble, so a solver step into that region is refused rather than followed.
    pub fn residuals(&self, params: &[f64], out: &mut Vec<f64>) -> bool {
        out.clear();
        let phase = params[self.dims()];
        let mut ok = true;
        for k in 0..self.legs.len() {
            let assembled = match self.geometry(k, params) {
                Some(g) => self.leg_residuals(k, &g, phase, out),
                None => false,
            };
            if !assembled {
                out.resize(out.len() + Self::residuals_per_leg(), FAILED_RESIDUAL);
                ok = false;
            }
        }
        ok
    }

    /// Appends leg `k`'s residuals for geometry `g` at motor phase `phase`; on failure to
    /// assemble appends nothing and returns false.
    pub fn leg_residuals(&self, k: usize, g: &Geometry, phase: f64, out: &mut Vec<f64>) -> bool {
        let leg = &self.legs[k];
        let (sh, sk) = (self.hip_weight.sqrt(), self.knee_weight.sqrt());
        let chain = g.chain();
        let start = out.len();
        let mut penalties = Vec::with_capacity(6 * TURN);
        for (b, block) in cycle_blocks(leg, phase).enumerate() {
            let p = chain.positions(block.cos, block.sin);
            if !p.all_close() {
                out.truncate(start);
                return false;
            }
            let (hip, knee) = (p.hip_rad(), p.knee_rad());
            for lane in 0..block.len {
                let j = b * LANES + lane;
                out.push(sh * (hip.0[lane].to_degrees() - leg.hip[j]));
                out.push(sk * (knee.0[lane].to_degrees() - leg.knee[j]));
                if j < TURN {
                    for apex in [&p.c, &p.g, &p.i] {
                        let m = (self.limits.min_margin_mm - apex.margin.0[lane]).max(0.0);
                        let t = sin_shortfall_deg(
                            self.min_transmission_sin,
                            apex.transmission_sin.0[lane],
                        );
                        penalties.push(PENALTY * m);
                        penalties.push(PENALTY * t);
                    }
                }
            }
        }
        out.extend_from_slice(&penalties);
        true
    }

    /// Leg `k`'s weighted sum of squared angle errors at a motor phase, or `None` where it
    /// does not assemble.
    pub fn leg_cost(&self, k: usize, g: &Geometry, phase: f64) -> Option<f64> {
        let mut r = Vec::with_capacity(Self::residuals_per_leg());
        self.leg_residuals(k, g, phase, &mut r)
            .then(|| r[..2 * CYCLE_POINTS].iter().map(|v| v * v).sum())
    }

    /// The same model with stricter limits.
    pub fn with_limits(&self, limits: Limits) -> Model {
        Model::new(self.legs.clone(), self.hip_weight, self.knee_weight, limits)
    }

    pub fn residuals_per_leg() -> usize {
        2 * CYCLE_POINTS + 6 * TURN
    }

    /// Weighted sum of squared errors of the full parameter vector, without the penalties, or
    /// `None` where it does not assemble.
    pub fn cost(&self, params: &[f64]) -> Option<f64> {
        let phase = params[self.dims()];
        (0..self.legs.len())
            .map(|k| self.leg_cost(k, &self.geometry(k, params)?, phase))
            .sum()
    }

    /// Whether every leg of the full parameter vector keeps the constraints on `samples` crank
    /// angles.
    pub fn feasible(&self, params: &[f64], samples: usize) -> bool {
        (0..self.legs.len()).all(|k| {
            self.geometry(k, params)
                .is_some_and(|g| self.feasible_on(k, &g, samples))
        })
    }

    /// Whether the constraints hold on a fine grid over the turn (the search sees 100 crank
    /// angles; this checks `samples`).
    pub fn feasible_on(&self, k: usize, g: &Geometry, samples: usize) -> bool {
        let chain = g.chain();
        let side = self.legs[k].side;
        AngleBlocks::new(side.crank_offset_rad(), TAU / samples as f64, samples).all(|block| {
            let p = chain.positions(block.cos, block.sin);
            let (margin, sin) = (p.min_margin(), p.min_transmission_sin());
            p.all_close()
                && (0..block.len).all(|lane| {
                    margin.0[lane] >= self.limits.min_margin_mm
                        && sin.0[lane] >= self.min_transmission_sin
                })
        })
    }
}

/// Residual value that stands for "does not assemble here".
const FAILED_RESIDUAL: f64 = 1e4;

/// The leg crank angles of a leg's 101 cycle points for a motor phase.
fn cycle_blocks(leg: &Leg, phase: f64) -> AngleBlocks {
    let start = phase - TAU * leg.offset + leg.side.crank_offset_rad();
    AngleBlocks::new(start, -TAU / TURN as f64, CYCLE_POINTS)
}

/// How far (about, in degrees) a transmission angle with sine `sin` falls below the one with
/// sine `min_sin`: d(asin s) = ds / cos, evaluated at the threshold.
fn sin_shortfall_deg(min_sin: f64, sin: f64) -> f64 {
    let cos = (1.0 - min_sin * min_sin).sqrt().max(1e-3);
    ((min_sin - sin).max(0.0) / cos).to_degrees()
}

fn count_failing(p: &Positions, len: usize) -> usize {
    (0..len).filter(|&k| p.first_failure(k).is_some()).count()
}

fn infeasible(violation: f64) -> Fitness {
    Fitness {
        violation,
        cost: f64::INFINITY,
    }
}

/// The cycle `c` seen from a timeline in which it starts `offset` cycles late: value at point
/// j is c at (j - 100 offset), periodic, linearly interpolated.
fn shift_cycle(c: &[f64; CYCLE_POINTS], offset: f64) -> [f64; CYCLE_POINTS] {
    let mut out = [0.0; CYCLE_POINTS];
    for (j, v) in out.iter_mut().enumerate() {
        let at = (j as f64 - offset * TURN as f64).rem_euclid(TURN as f64);
        let i = (at.floor() as usize).min(TURN - 1);
        let f = at - i as f64;
        *v = c[i] * (1.0 - f) + c[i + 1] * f;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference_cycle(phase: f64) -> ([f64; CYCLE_POINTS], [f64; CYCLE_POINTS]) {
        let g = Geometry::reference();
        let s = g.cycle(Side::Left, phase, -2.0).unwrap();
        let mut hip = [0.0; CYCLE_POINTS];
        let mut knee = [0.0; CYCLE_POINTS];
        for (j, sample) in s.samples.iter().enumerate() {
            hip[j] = sample.hip_flexion_deg;
            knee[j] = sample.knee_flexion_deg;
        }
        (hip, knee)
    }

    fn model_for(hip: [f64; CYCLE_POINTS], knee: [f64; CYCLE_POINTS]) -> Model {
        let leg = Leg::new(
            Side::Left,
            Geometry::reference(),
            vec![Dimension::FG, Dimension::HI],
            hip,
            knee,
            0.0,
        );
        Model::new(
            vec![leg],
            1.0,
            1.0,
            Limits {
                min_margin_mm: 2.0,
                min_transmission_deg: 30.0,
            },
        )
    }

    #[test]
    fn the_reference_curve_costs_nothing_at_its_own_phase() {
        let phase = 1.234;
        let (hip, knee) = reference_cycle(phase);
        let m = model_for(hip, knee);
        let cost = m.cost(&[90.0, 150.0, phase]).unwrap();
        assert!(cost < 1e-18, "{cost}");
        // The phase scan finds it to within a fraction of a percent of the cycle.
        let (fitness, found) = m.profiled(&[90.0, 150.0]);
        assert!(fitness.is_feasible());
        let diff = (found - phase + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
        assert!(diff.abs() < 0.2 * TAU / 100.0, "{found} vs {phase}");
        assert!(fitness.cost < 1.0, "{fitness:?}");
    }

    #[test]
    fn shifting_a_cycle_by_whole_points_moves_it() {
        let mut c = [0.0; CYCLE_POINTS];
        for (j, v) in c.iter_mut().enumerate() {
            *v = (TAU * j as f64 / 100.0).sin();
        }
        let s = shift_cycle(&c, 0.25);
        for (j, v) in s.iter().enumerate() {
            let expect = (TAU * (j as f64 - 25.0) / 100.0).sin();
            assert!((v - expect).abs() < 1e-12);
        }
    }

    #[test]
    fn a_geometry_that_jams_is_infeasible_with_a_graded_violation() {
        let (hip, knee) = reference_cycle(0.0);
        let m = model_for(hip, knee);
        let (near, _) = m.profiled(&[90.0, 150.0]);
        assert!(near.is_feasible());
        // FG = 60 with the reference bars does not assemble over part of the turn.
        let (far, _) = m.profiled(&[60.0, 150.0]);
        assert!(!far.is_feasible());
        assert!(m.cost(&[60.0, 150.0, 0.0]).is_none());
    }
}
