//! Why a fit was refused or found nothing: each error names the field it is about.

use serde::Serialize;

use crate::mechanism::{Dimension, GeometryError, Side};

#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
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
        dimension: Dimension,
        value_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
    #[error("the {side} leg's geometry is invalid for this patient: {source}")]
    Geometry {
        side: Side,
        #[source]
        source: GeometryError,
    },
    #[error(
        "no setting of the device keeps the {side} leg's linkage assembled with every dyad above {min_transmission_deg} deg transmission and {min_margin_mm} mm margin over the whole turn; {closest}"
    )]
    NoFeasibleSetting {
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
    NoDevicePosition { side: Side, steps: String },
    #[error("the {side} leg's linkage fails for the fitted setting: {message}")]
    Assembly { side: Side, message: String },
}
