//! The figures of a whole turn or gait cycle: peak and RMS drive torque and where they occur,
//! peak power, positive and negative work, the largest force at each joint; for one leg and for
//! both legs on the motor.

use serde::{Deserialize, Serialize};

use super::joints::{Joint, JointValues};
use super::solve::DynamicsSample;

/// Over the samples of one [`super::Dynamics`]. Peaks are of magnitudes (a drive torque of -2 N m
/// is a peak of 2 N m) and are the largest sampled value, at the motor angle of that sample;
/// RMS and work are time integrals by the trapezoid rule along the samples.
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

/// The largest magnitude and where it occurs.
#[derive(Clone, Copy)]
struct Peak {
    value: f64,
    at_deg: f64,
}

impl Peak {
    const NONE: Peak = Peak {
        value: -1.0,
        at_deg: 0.0,
    };

    fn see(&mut self, value: f64, at_deg: f64) {
        if value.abs() > self.value {
            *self = Peak {
                value: value.abs(),
                at_deg,
            };
        }
    }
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
pub(crate) fn summarise(samples: &[DynamicsSample], weights_s: &[f64]) -> DynamicsSummary {
    debug_assert_eq!(samples.len(), weights_s.len());
    let (mut torque, mut power, mut both_torque, mut both_power) =
        (Peak::NONE, Peak::NONE, Peak::NONE, Peak::NONE);
    let mut joints = [Peak::NONE; 10];
    let (mut leg, mut both) = (Integral::default(), Integral::default());
    for (s, &w) in samples.iter().zip(weights_s) {
        let at = s.crank_deg;
        torque.see(s.drive_torque_nm, at);
        power.see(s.power_w, at);
        both_torque.see(s.both_legs_drive_torque_nm, at);
        both_power.see(s.both_legs_power_w, at);
        for (peak, joint) in joints.iter_mut().zip(Joint::ALL) {
            peak.see(s.joint_forces_n.get(joint).norm(), at);
        }
        leg.add(w, s.drive_torque_nm, s.power_w);
        both.add(w, s.both_legs_drive_torque_nm, s.both_legs_power_w);
    }
    let time: f64 = weights_s.iter().sum();
    let (mut max_force, mut max_at) = (JointValues::default(), JointValues::default());
    for (peak, joint) in joints.iter().zip(Joint::ALL) {
        *max_force.get_mut(joint) = peak.value;
        *max_at.get_mut(joint) = peak.at_deg;
    }
    DynamicsSummary {
        peak_drive_torque_nm: torque.value,
        peak_drive_torque_crank_deg: torque.at_deg,
        rms_drive_torque_nm: (leg.square / time).sqrt(),
        peak_power_w: power.value,
        peak_power_crank_deg: power.at_deg,
        positive_work_j: leg.positive,
        negative_work_j: leg.negative,
        both_legs_peak_drive_torque_nm: both_torque.value,
        both_legs_peak_drive_torque_crank_deg: both_torque.at_deg,
        both_legs_rms_drive_torque_nm: (both.square / time).sqrt(),
        both_legs_peak_power_w: both_power.value,
        both_legs_positive_work_j: both.positive,
        both_legs_negative_work_j: both.negative,
        max_joint_force_n: max_force,
        max_joint_force_crank_deg: max_at,
    }
}
