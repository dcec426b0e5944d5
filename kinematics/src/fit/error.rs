//! Why a fit was refused or found nothing: each error names, in `field`, the part of the
//! request it is about (what the caller would change), and is tagged with its `code` in JSON.

use serde::Serialize;

use super::control::StopReason;
use crate::mechanism::{Dimension, GeometryError, Side};

#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum FitError {
    #[error("{field}: {message}")]
    Measurement {
        field: &'static str,
        message: String,
    },
    #[error("{field}: {message}")]
    Profile { field: String, message: String },
    #[error("{field}: {message}")]
    Target { field: String, message: String },
    #[error("{field}: {message}")]
    Options {
        field: &'static str,
        message: String,
    },
    #[error(
        "the patient's {dimension} of {value_mm:.1} mm is outside the device's range {min_mm}-{max_mm} mm"
    )]
    SegmentOutsideDevice {
        /// `thigh_mm` (for FH) or `shank_mm` (for HM).
        field: &'static str,
        dimension: Dimension,
        value_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
    #[error("the {side} leg's geometry is invalid for this patient: {source}")]
    Geometry {
        /// `profile.base`: the source names the dimension.
        field: &'static str,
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
        field: &'static str,
        side: Side,
        min_transmission_deg: f64,
        min_margin_mm: f64,
        /// What the best setting found does instead, for the person who must change a limit
        /// or the profile.
        closest: String,
    },
    #[error(
        "the best setting for the {side} leg keeps the limits, but none of the device positions around it does (steps: {steps}): a finer step or looser limits would let the device take it"
    )]
    NoDevicePosition {
        /// `profile.adjustable`: the steps.
        field: &'static str,
        side: Side,
        steps: String,
    },
    #[error("the {side} leg's linkage fails for the fitted setting: {message}")]
    Assembly {
        /// `profile`: unreachable for a setting checked on the fine grid.
        field: &'static str,
        side: Side,
        message: String,
    },
    #[error(
        "the fit stopped before it found any setting that keeps the limits ({}, after {evaluations} evaluations): allow it more time, or loosen the limits", .reason.describe()
    )]
    Stopped {
        /// `time_limit_s` or `cancel`.
        field: &'static str,
        reason: StopReason,
        evaluations: usize,
    },
    #[error("{field}: the fit produced a number that is not finite ({value}); nothing is returned")]
    NotFinite { field: String, value: f64 },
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
                StopReason::TimeLimit => "time_limit_s",
                StopReason::Cancelled => "cancel",
            },
            reason,
            evaluations,
        }
    }
}
