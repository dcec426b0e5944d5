//! The dynamics of a fit (DYNAMICS.md): for the fitted setting, at the patient's cadence, what
//! each leg needs and what the one motor driving both must deliver over the gait cycle, and
//! whether the device profile's motor can ([`MotorLimits`]). They need the patient's body mass:
//! without it the fit says so ([`DynamicsUnavailable`]) and only the motor's speed is checked.
//!
//! Each leg's figures are over its own gait cycle (101 points, 0..100 %, from its heel strike:
//! `CrankAngles::Cycle` at the leg's fitted phase), with the other leg on the motor half a turn
//! away: the other fitted leg's setting in a fit of both legs, this leg's own in a fit of one
//! (the device's two sides are then assumed set alike, and the fit says so). The motor's are
//! both legs' together, over the first fitted leg's cycle. Every figure is for an unloaded leg.

use serde::{Deserialize, Serialize};

use super::body::BodyMeasurements;
use super::profile::MotorLimits;
use super::result::SideFit;
use crate::dynamics::{
    CrankAngles, DynamicsLoad, DynamicsModel, DynamicsSample, DynamicsSummary, UNLOADED_LEG_NOTE,
};
use crate::mechanism::Side;

/// The dynamics of a fit: each fitted leg and the motor, over the gait cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct FitDynamics {
    /// In plain words: the figures are for an unloaded leg (no ground contact), stance loads
    /// not included.
    pub note: String,
    pub body_mass_kg: f64,
    /// The fit's crank speed (the patient's cadence), rad/s, negative clockwise.
    pub crank_speed_rad_s: f64,
    /// The masses and gravity used (DYNAMICS.md's).
    pub model: DynamicsModel,
    /// Each fitted leg, in the fit's order.
    pub legs: Vec<LegDynamics>,
    /// Both legs on the one motor.
    pub motor: MotorDynamics,
}

/// One leg over its own gait cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct LegDynamics {
    pub side: Side,
    /// Whether the other leg on the motor was taken to have this leg's setting (a fit of one
    /// leg) rather than its own fitted one.
    pub other_leg_assumed_alike: bool,
    /// 101 samples, sample j at j % of this leg's gait cycle (from its heel strike); each with
    /// this leg's power, drive torque and joint forces and both legs' figures at that moment.
    pub samples: Vec<DynamicsSample>,
    /// Peaks, RMS, work and the largest force at each joint over the cycle.
    pub summary: DynamicsSummary,
}

/// The motor driving both legs, over the first fitted leg's gait cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct MotorDynamics {
    /// Whose cycle the curves' percentages are of (the first fitted leg).
    pub cycle_of: Side,
    /// Both legs' drive torque, N m at the crank, at 0..100 % of that cycle (101 points).
    pub drive_torque_nm: Vec<f64>,
    /// Both legs' power, W, at the same points.
    pub power_w: Vec<f64>,
    /// Largest |drive torque|, N m, and the motor angle (degrees) where it occurs.
    pub peak_drive_torque_nm: f64,
    pub peak_drive_torque_crank_deg: f64,
    /// RMS drive torque over the cycle, N m: what a motor's rated (continuous) torque must
    /// cover.
    pub rms_drive_torque_nm: f64,
    pub peak_power_w: f64,
    /// Work the motor does per cycle, J, and (negative) the work the legs do back on it.
    pub positive_work_j: f64,
    pub negative_work_j: f64,
}

/// Why a fit carries no dynamics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum DynamicsUnavailable {
    /// The patient's body mass was not given: the request field that would give it.
    BodyMassRequired { field: String, message: String },
    /// The dynamics could not be computed for the fitted setting (a dead point of the
    /// linkage on the way): the kinematics crate's reason.
    NotComputed { message: String },
}

/// A limit of [`MotorLimits`], named as the profile names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub enum MotorLimit {
    #[serde(rename = "rated_torque_nm")]
    RatedTorque,
    #[serde(rename = "peak_torque_nm")]
    PeakTorque,
    #[serde(rename = "top_speed_rpm")]
    TopSpeed,
}

impl MotorLimit {
    /// What the fit compares the limit with, in words.
    fn describe(self) -> &'static str {
        match self {
            MotorLimit::RatedTorque => "rated torque",
            MotorLimit::PeakTorque => "peak torque",
            MotorLimit::TopSpeed => "top speed",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            MotorLimit::RatedTorque | MotorLimit::PeakTorque => "N m",
            MotorLimit::TopSpeed => "rpm",
        }
    }
}

/// A limit the fit needs more than.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct LimitExceeded {
    pub limit: MotorLimit,
    /// The profile's value (N m or rpm).
    pub allowed: f64,
    /// What the fit needs: both legs' RMS drive torque (rated torque), peak drive torque
    /// (peak torque), or the motor speed (top speed).
    pub needed: f64,
}

/// The profile's motor limits against the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct MotorLimitsCheck {
    /// The profile's limits.
    pub limits: MotorLimits,
    /// Each given limit the fit needs more than; empty when the motor is enough.
    pub exceeded: Vec<LimitExceeded>,
    /// Given limits that could not be checked: the torques without the dynamics (no body
    /// mass).
    pub unchecked: Vec<MotorLimit>,
}

/// What a fit's result gains from its dynamics: the fields, the notes about the motor (for
/// every leg) and those about one leg.
pub(crate) struct Outcome {
    pub dynamics: Option<FitDynamics>,
    pub unavailable: Option<DynamicsUnavailable>,
    pub motor_limits: Option<MotorLimitsCheck>,
    pub notes: Vec<String>,
    pub leg_notes: Vec<(Side, String)>,
}

impl Outcome {
    /// The notes for the `side` leg: the motor's, then its own.
    pub fn notes_for(&self, side: Side) -> impl Iterator<Item = String> + '_ {
        let own = self.leg_notes.iter().filter(move |(s, _)| *s == side);
        self.notes.iter().chain(own.map(|(_, n)| n)).cloned()
    }
}

/// The dynamics of the fitted legs at `crank_speed_rad_s`, and the check of `limits`.
pub(crate) fn of_fit(
    legs: &[SideFit],
    body: &BodyMeasurements,
    crank_speed_rad_s: f64,
    motor_rpm: f64,
    limits: Option<&MotorLimits>,
) -> Outcome {
    let mut notes = Vec::new();
    let mut leg_notes = Vec::new();
    let (dynamics, unavailable) = match body.mass_kg {
        None => (
            None,
            Some(DynamicsUnavailable::BodyMassRequired {
                field: "mass_kg".into(),
                message: "the dynamics (the motor's torque and power, the joint loads) need the patient's body mass (mass_kg)".into(),
            }),
        ),
        Some(mass) => match compute(legs, mass, crank_speed_rad_s) {
            Ok(d) => (Some(d), None),
            Err(message) => (None, Some(DynamicsUnavailable::NotComputed { message })),
        },
    };
    match (&dynamics, &unavailable) {
        (Some(d), _) => {
            notes.extend(motor_notes(d, motor_rpm));
            leg_notes.extend(d.legs.iter().map(|l| (l.side, leg_note(l))));
        }
        (None, Some(DynamicsUnavailable::BodyMassRequired { .. })) => notes.push(
            "No dynamics: the motor's torque and power and the joint loads need the patient's body mass (mass_kg).".into(),
        ),
        (None, Some(DynamicsUnavailable::NotComputed { message })) => {
            notes.push(format!("No dynamics for this setting: {message}."));
        }
        (None, None) => {}
    }
    let motor_limits = limits
        .filter(|l| !l.is_empty())
        .map(|l| check(l, dynamics.as_ref().map(|d| &d.motor), motor_rpm));
    if let Some(c) = &motor_limits {
        notes.extend(limit_notes(c));
    }
    Outcome {
        dynamics,
        unavailable,
        motor_limits,
        notes,
        leg_notes,
    }
}

fn compute(legs: &[SideFit], mass: f64, speed: f64) -> Result<FitDynamics, String> {
    let load = DynamicsLoad::new(mass, speed);
    let mut out = Vec::with_capacity(legs.len());
    for leg in legs {
        // In a fit of both legs, the other is the other fitted leg; in a fit of one, this one.
        let other = legs.iter().find(|o| o.side != leg.side);
        let angles = CrankAngles::Cycle {
            phase_rad: leg.phase_deg.to_radians(),
        };
        let d = leg
            .geometry
            .dynamics_on_motor(leg.side, &other.unwrap_or(leg).geometry, &load, &angles)
            .map_err(|e| e.to_string())?;
        out.push(LegDynamics {
            side: leg.side,
            other_leg_assumed_alike: other.is_none(),
            samples: d.samples,
            summary: d.summary,
        });
    }
    let first = out.first().ok_or("a fit has at least one leg")?;
    let s = &first.summary;
    let motor = MotorDynamics {
        cycle_of: first.side,
        drive_torque_nm: first
            .samples
            .iter()
            .map(|x| x.both_legs_drive_torque_nm)
            .collect(),
        power_w: first.samples.iter().map(|x| x.both_legs_power_w).collect(),
        peak_drive_torque_nm: s.both_legs_peak_drive_torque_nm,
        peak_drive_torque_crank_deg: s.both_legs_peak_drive_torque_crank_deg,
        rms_drive_torque_nm: s.both_legs_rms_drive_torque_nm,
        peak_power_w: s.both_legs_peak_power_w,
        positive_work_j: s.both_legs_positive_work_j,
        negative_work_j: s.both_legs_negative_work_j,
    };
    Ok(FitDynamics {
        note: UNLOADED_LEG_NOTE.to_string(),
        body_mass_kg: mass,
        crank_speed_rad_s: speed,
        model: load.model,
        legs: out,
        motor,
    })
}

/// The motor's figures a clinician or engineer acts on, saying the leg is unloaded. The same
/// sentences go on every leg (the page shows each once).
fn motor_notes(d: &FitDynamics, motor_rpm: f64) -> Vec<String> {
    let m = &d.motor;
    let mut notes = vec![format!(
        "Motor at {motor_rpm:.1} rpm for a {:.1} kg patient, unloaded leg (no ground contact; stance loads not included): both legs need up to {:.2} N m at the crank (RMS {:.2} N m) and {:.1} W.",
        d.body_mass_kg, m.peak_drive_torque_nm, m.rms_drive_torque_nm, m.peak_power_w
    )];
    if d.legs.iter().any(|l| l.other_leg_assumed_alike) {
        notes.push(
            "The motor's figures assume the other side of the device has the same setting (only one leg was fitted).".into(),
        );
    }
    notes
}

/// One leg's own figures, on that leg's notes.
fn leg_note(leg: &LegDynamics) -> String {
    let s = &leg.summary;
    let largest = crate::dynamics::Joint::ALL
        .iter()
        .map(|&j| s.max_joint_force_n.get(j))
        .fold(0.0, f64::max);
    format!(
        "{} leg alone, unloaded: up to {:.2} N m at the crank and {:.1} W; the largest joint load is {largest:.0} N.",
        capitalised(leg.side),
        s.peak_drive_torque_nm,
        s.peak_power_w,
    )
}

fn capitalised(side: Side) -> &'static str {
    match side {
        Side::Left => "Left",
        Side::Right => "Right",
    }
}

fn check(limits: &MotorLimits, motor: Option<&MotorDynamics>, motor_rpm: f64) -> MotorLimitsCheck {
    let mut exceeded = Vec::new();
    let mut unchecked = Vec::new();
    for (limit, allowed, needed) in [
        (
            MotorLimit::RatedTorque,
            limits.rated_torque_nm,
            motor.map(|m| m.rms_drive_torque_nm),
        ),
        (
            MotorLimit::PeakTorque,
            limits.peak_torque_nm,
            motor.map(|m| m.peak_drive_torque_nm),
        ),
        (MotorLimit::TopSpeed, limits.top_speed_rpm, Some(motor_rpm)),
    ] {
        match (allowed, needed) {
            (None, _) => {}
            (Some(_), None) => unchecked.push(limit),
            (Some(allowed), Some(needed)) if needed > allowed => exceeded.push(LimitExceeded {
                limit,
                allowed,
                needed,
            }),
            (Some(_), Some(_)) => {}
        }
    }
    MotorLimitsCheck {
        limits: *limits,
        exceeded,
        unchecked,
    }
}

fn limit_notes(c: &MotorLimitsCheck) -> Vec<String> {
    let mut notes: Vec<String> = c
        .exceeded
        .iter()
        .map(|e| {
            let unit = e.limit.unit();
            let (needed, why) = match e.limit {
                MotorLimit::RatedTorque => (
                    "the RMS drive torque of both legs",
                    " (unloaded leg: stance adds to it)",
                ),
                MotorLimit::PeakTorque => (
                    "the peak drive torque of both legs",
                    " (unloaded leg: stance adds to it)",
                ),
                MotorLimit::TopSpeed => ("the motor speed of this cadence", ""),
            };
            format!(
                "The motor's {} ({} {unit}) is exceeded: {needed} is {:.2} {unit}{why}.",
                e.limit.describe(),
                e.allowed,
                e.needed
            )
        })
        .collect();
    if c.exceeded.is_empty() && c.unchecked.is_empty() {
        notes.push(
            "The motor is within every limit the device profile states (unloaded leg).".into(),
        );
    }
    if !c.unchecked.is_empty() {
        let names: Vec<&str> = c.unchecked.iter().map(|l| l.describe()).collect();
        notes.push(format!(
            "The motor's {} could not be checked: it needs the patient's body mass (mass_kg).",
            names.join(" and ")
        ));
    }
    notes
}
