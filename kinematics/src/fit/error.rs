//! Why a fit was refused or found nothing: each error names, in `field`, the part of the
//! request it is about (what the caller would change), and is tagged with its `code` in JSON.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::control::StopReason;
use crate::mechanism::{Dimension, Dyad, GeometryError, Side, SweepError};

#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum FitError {
    #[error("{field}: {message}")]
    Measurement { field: String, message: String },
    #[error("{field}: {message}")]
    Profile {
        field: String,
        /// The dimension the entry is about, when it is about one.
        dimension: Option<Dimension>,
        message: String,
    },
    #[error("{field}: {message}")]
    Target { field: String, message: String },
    #[error("{field}: {message}")]
    Options { field: String, message: String },
    #[error(
        "the patient's {dimension} of {value_mm:.1} mm is outside the device's range {min_mm}-{max_mm} mm"
    )]
    SegmentOutsideDevice {
        /// `thigh_mm` (for FH) or `shank_mm` (for HM).
        field: String,
        dimension: Dimension,
        value_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
    #[error("the {side} leg's geometry is invalid for this patient: {source}")]
    Geometry {
        /// `profile.base`: the source names the dimension.
        field: String,
        side: Side,
        #[source]
        source: GeometryError,
    },
    #[error(
        "no setting of the device keeps the {side} leg's linkage assembled with every dyad above {min_transmission_deg} deg transmission and {min_margin_mm} mm margin over the whole turn; {closest}"
    )]
    NoFeasibleSetting {
        /// The limit the closest setting falls furthest short of (`min_transmission_deg` or
        /// `min_margin_mm`), or `profile.adjustable` when it does not even assemble.
        field: String,
        side: Side,
        min_transmission_deg: f64,
        min_margin_mm: f64,
        /// What the best setting found does instead, for the person who must change a limit
        /// or the profile.
        closest: ClosestSetting,
    },
    #[error(
        "the best setting for the {side} leg keeps the limits, but none of the device positions around it does (steps: {}): a finer step or looser limits would let the device take it",
        steps.iter().map(|s| format!("{} {} mm", s.dimension, s.step_mm)).collect::<Vec<_>>().join(", ")
    )]
    NoDevicePosition {
        /// `profile.adjustable`: the steps.
        field: String,
        side: Side,
        steps: Vec<DeviceStep>,
    },
    #[error("the {side} leg's linkage fails for the fitted setting: {cause}")]
    Assembly {
        /// `profile`: unreachable for a setting checked on the fine grid.
        field: String,
        side: Side,
        /// The sweep's own error: for a linkage that does not assemble, each failing dyad and
        /// the crank ranges where it fails.
        cause: SweepError,
    },
    #[error(
        "the fit stopped before it found any setting that keeps the limits ({}, after {evaluations} evaluations): allow it more time, or loosen the limits", .reason.describe()
    )]
    Stopped {
        /// `time_limit_s` or `cancel`.
        field: String,
        reason: StopReason,
        evaluations: usize,
    },
    #[error("{field}: the fit produced a number that is not finite ({value}); nothing is returned")]
    NotFinite { field: String, value: f64 },
}

/// What the closest setting a failed search found does instead of keeping the limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ClosestSetting {
    /// The profile's ranges give no valid linkage for this patient's femur and tibia lengths.
    NoLinkage,
    /// It assembles over the whole turn but falls short of a limit; the smallest transmission
    /// angle and closure margin it reaches, and the dyad furthest below the limits.
    ShortOfLimits {
        transmission_deg: f64,
        margin_mm: f64,
        tightest_dyad: Dyad,
    },
    /// It does not assemble over the whole turn.
    DoesNotAssemble { cause: SweepError },
}

impl fmt::Display for ClosestSetting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClosestSetting::NoLinkage => f.write_str(
                "the profile's ranges give no valid linkage for this patient's FH and HM",
            ),
            ClosestSetting::ShortOfLimits {
                transmission_deg,
                margin_mm,
                tightest_dyad,
            } => write!(
                f,
                "the closest setting found reaches {transmission_deg:.1} deg transmission and {margin_mm:.1} mm margin, tightest at dyad {}",
                tightest_dyad.describe()
            ),
            ClosestSetting::DoesNotAssemble { cause } => write!(
                f,
                "the closest setting found does not assemble over the whole turn ({cause})"
            ),
        }
    }
}

/// One adjustable dimension's step, as the profile gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct DeviceStep {
    pub dimension: Dimension,
    pub step_mm: f64,
}

impl FitError {
    /// The part of the request this error is about, as the variant's `field` names it.
    pub fn field(&self) -> &str {
        match self {
            FitError::Profile { field, .. }
            | FitError::Target { field, .. }
            | FitError::NotFinite { field, .. } => field,
            FitError::Measurement { field, .. }
            | FitError::Options { field, .. }
            | FitError::SegmentOutsideDevice { field, .. }
            | FitError::Geometry { field, .. }
            | FitError::NoFeasibleSetting { field, .. }
            | FitError::NoDevicePosition { field, .. }
            | FitError::Assembly { field, .. }
            | FitError::Stopped { field, .. } => field,
        }
    }

    pub(crate) fn stopped(reason: StopReason, evaluations: usize) -> Self {
        FitError::Stopped {
            field: match reason {
                StopReason::TimeLimit => "time_limit_s".into(),
                StopReason::Cancelled => "cancel".into(),
            },
            reason,
            evaluations,
        }
    }
}
