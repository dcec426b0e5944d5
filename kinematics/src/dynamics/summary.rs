//! The figures of a whole turn or gait cycle: peak and RMS drive torque and where they occur,
//! peak power, positive and negative work, the largest force at each joint; for one leg and for
//! both legs on the motor.

use serde::{Deserialize, Serialize};

use super::joints::{Joint, JointValues};
use super::solve::DynamicsSample;

/// Over the samples of one dynamics result. Peaks are of magnitudes (a drive torque of -2 N m
/// is a peak of 2 N m): over a turn or a cycle the largest sample refined by the parabola through
/// its neighbours, with the motor angle where that parabola peaks; over a list, the largest
/// sample and its angle. RMS and work are time integrals by the trapezoid rule along the samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct DynamicsSummary {
    /// Largest |drive torque| of this leg, N m.
    pub peak_drive_torque_nm: f64,
    /// Motor angle of that peak, degrees.
    pub peak_drive_torque_crank_deg: f64,
    pub rms_drive_torque_nm: f64,
    /// Largest |power| of this leg, W (the torque's peak times |crank speed|).
    pub peak_power_w: f64,
    pub peak_power_crank_deg: f64,
    /// Work the motor does on this leg, J (integral of the positive part of the power).
    pub positive_work_j: f64,
    /// Work the leg does back on the motor, J, as a negative number; over a whole turn it
    /// cancels the positive work (the model is conservative).
    pub negative_work_j: f64,
    /// The same for the motor driving both legs (the two cranks half a turn apart).
    pub both_legs_peak_drive_torque_nm: f64,
    pub both_legs_peak_drive_torque_crank_deg: f64,
    pub both_legs_rms_drive_torque_nm: f64,
    pub both_legs_peak_power_w: f64,
    pub both_legs_positive_work_j: f64,
    pub both_legs_negative_work_j: f64,
    /// Largest force magnitude at each joint of this leg, N.
    pub max_joint_force_n: JointValues,
    /// Motor angle of each of those, degrees.
    pub max_joint_force_crank_deg: JointValues,
}

/// Equally spaced samples of a whole turn: `period` distinct ones (sample k + period, if there
/// is one, repeats sample k), `step_deg` of motor angle apart. Peaks on such a grid are refined.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    pub period: usize,
    pub step_deg: f64,
}

/// The largest |value| over the samples and the motor angle where it occurs. On a [`Grid`] the
/// sampled peak is refined by the parabola through it and its two neighbours: the error of the
/// sampled peak is second order in the step (1.5e-4 N m on a 1-degree grid for the reference
/// design), the parabola's is third order.
fn peak(
    samples: &[DynamicsSample],
    grid: Option<Grid>,
    value: impl Fn(&DynamicsSample) -> f64,
) -> (f64, f64) {
    let Some((k, top)) = samples.iter().map(|s| value(s).abs()).enumerate().fold(
        None,
        |best: Option<(usize, f64)>, (k, v)| match best {
            Some((_, b)) if b >= v => best,
            _ => Some((k, v)),
        },
    ) else {
        return (0.0, 0.0);
    };
    let at = samples[k].crank_deg;
    let Some(grid) = grid.filter(|g| g.period >= 3) else {
        return (top, at);
    };
    let before = value(&samples[(k + grid.period - 1) % grid.period]).abs();
    let after = value(&samples[(k + 1) % grid.period]).abs();
    let curvature = before - 2.0 * top + after;
    if curvature >= 0.0 {
        // A flat top (or a kink where |value| passes zero): nothing to refine.
        return (top, at);
    }
    // Vertex of the parabola, in steps from sample k; within half a step since `top` is largest.
    let offset = 0.5 * (before - after) / curvature;
    let refined = top - 0.25 * (before - after) * offset;
    (refined, (at + offset * grid.step_deg).rem_euclid(360.0))
}

/// A time integral along the samples: RMS of a quantity and work of a power.
#[derive(Default, Clone, Copy)]
struct Integral {
    square: f64,
    positive: f64,
    negative: f64,
}

impl Integral {
    fn add(&mut self, weight_s: f64, torque: f64, power: f64) {
        self.square += weight_s * torque * torque;
        self.positive += weight_s * power.max(0.0);
        self.negative += weight_s * power.min(0.0);
    }
}

/// `weights_s[k]` is the time (s) sample k stands for; they sum to the time the samples span,
/// which is not zero (the caller gives equal weights to samples that span no time).
pub(crate) fn summarise(
    samples: &[DynamicsSample],
    weights_s: &[f64],
    grid: Option<Grid>,
) -> DynamicsSummary {
    debug_assert_eq!(samples.len(), weights_s.len());
    let (mut leg, mut both) = (Integral::default(), Integral::default());
    for (s, &w) in samples.iter().zip(weights_s) {
        leg.add(w, s.drive_torque_nm, s.power_w);
        both.add(w, s.both_legs_drive_torque_nm, s.both_legs_power_w);
    }
    let time: f64 = weights_s.iter().sum();
    let peak = |value: fn(&DynamicsSample) -> f64| peak(samples, grid, value);
    let torque = peak(|s| s.drive_torque_nm);
    let power = peak(|s| s.power_w);
    let both_torque = peak(|s| s.both_legs_drive_torque_nm);
    let both_power = peak(|s| s.both_legs_power_w);
    let (mut max_force, mut max_at) = (JointValues::default(), JointValues::default());
    for joint in Joint::ALL {
        let (force, at) = self::peak(samples, grid, |s| s.joint_forces_n.get(joint).norm());
        *max_force.get_mut(joint) = force;
        *max_at.get_mut(joint) = at;
    }
    DynamicsSummary {
        peak_drive_torque_nm: torque.0,
        peak_drive_torque_crank_deg: torque.1,
        rms_drive_torque_nm: (leg.square / time).sqrt(),
        peak_power_w: power.0,
        peak_power_crank_deg: power.1,
        positive_work_j: leg.positive,
        negative_work_j: leg.negative,
        both_legs_peak_drive_torque_nm: both_torque.0,
        both_legs_peak_drive_torque_crank_deg: both_torque.1,
        both_legs_rms_drive_torque_nm: (both.square / time).sqrt(),
        both_legs_peak_power_w: both_power.0,
        both_legs_positive_work_j: both.positive,
        both_legs_negative_work_j: both.negative,
        max_joint_force_n: max_force,
        max_joint_force_crank_deg: max_at,
    }
}
