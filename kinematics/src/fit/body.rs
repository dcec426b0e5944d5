//! The patient's body measurements and the femur and tibia link lengths they set.

use serde::{Deserialize, Serialize};

use super::FitError;

/// Plausible adult and child ranges; outside them a value is almost certainly in the wrong unit.
pub const HEIGHT_RANGE_M: (f64, f64) = (0.5, 2.5);
pub const SEGMENT_RANGE_MM: (f64, f64) = (150.0, 700.0);
pub const MASS_RANGE_KG: (f64, f64) = (10.0, 300.0);

/// Winter's segment ratios (MECHANISM.md): thigh and shank as fractions of height.
pub const THIGH_PER_HEIGHT: f64 = 0.245;
pub const SHANK_PER_HEIGHT: f64 = 0.246;

/// What the clinic measured. Thigh is hip to knee joint centre, shank knee to ankle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct BodyMeasurements {
    pub height_m: Option<f64>,
    pub mass_kg: Option<f64>,
    pub thigh_mm: Option<f64>,
    pub shank_mm: Option<f64>,
}

/// The femur (FH) and tibia (HM) link lengths for this patient, and where they came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct SegmentLengths {
    pub thigh_mm: f64,
    pub shank_mm: f64,
    /// True when the thigh length was estimated from height (0.245 x height).
    pub thigh_estimated: bool,
    /// True when the shank length was estimated from height (0.246 x height).
    pub shank_estimated: bool,
}

impl BodyMeasurements {
    /// Every measurement given that is out of its range, each on its own (a measurement left
    /// out is no error here: [`segments`](Self::segments) says which a fit needs). The one
    /// check of the values, for the API's bodies and the command line's flags alike.
    pub fn problems(&self) -> Vec<FitError> {
        [
            self.height_m.and_then(|h| check_height(h).err()),
            self.mass_kg.and_then(|m| check_mass(m).err()),
            self.thigh_mm
                .and_then(|t| check_segment("thigh_mm", t).err()),
            self.shank_mm
                .and_then(|s| check_segment("shank_mm", s).err()),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// Validates the measurements and resolves the segment lengths, estimating a missing one
    /// from height.
    pub fn segments(&self) -> Result<SegmentLengths, FitError> {
        if let Some(h) = self.height_m {
            check_height(h)?;
        }
        if let Some(m) = self.mass_kg {
            check_mass(m)?;
        }
        if self.height_m.is_none() && self.thigh_mm.is_none() && self.shank_mm.is_none() {
            return Err(FitError::Measurement {
                field: "thigh_mm".into(),
                message: "thigh_mm and shank_mm are required (or height_m to estimate them)".into(),
            });
        }
        let (thigh_mm, thigh_estimated) =
            segment("thigh_mm", self.thigh_mm, self.height_m, THIGH_PER_HEIGHT)?;
        let (shank_mm, shank_estimated) =
            segment("shank_mm", self.shank_mm, self.height_m, SHANK_PER_HEIGHT)?;
        Ok(SegmentLengths {
            thigh_mm,
            shank_mm,
            thigh_estimated,
            shank_estimated,
        })
    }
}

fn check_height(h: f64) -> Result<(), FitError> {
    let (lo, hi) = HEIGHT_RANGE_M;
    if h.is_finite() && (lo..=hi).contains(&h) {
        return Ok(());
    }
    let hint = if h.is_finite() && (50.0..=250.0).contains(&h) {
        format!(
            ": it looks like centimetres; height is in metres ({h} cm = {} m)",
            h / 100.0
        )
    } else if h.is_finite() && (500.0..=2500.0).contains(&h) {
        format!(
            ": it looks like millimetres; height is in metres ({h} mm = {} m)",
            h / 1000.0
        )
    } else {
        String::new()
    };
    Err(FitError::Measurement {
        field: "height_m".into(),
        message: format!("{h} m is outside {lo}-{hi} m{hint}"),
    })
}

fn check_mass(m: f64) -> Result<(), FitError> {
    let (lo, hi) = MASS_RANGE_KG;
    if m.is_finite() && (lo..=hi).contains(&m) {
        return Ok(());
    }
    Err(FitError::Measurement {
        field: "mass_kg".into(),
        message: format!("{m} kg is outside {lo}-{hi} kg"),
    })
}

/// A measured thigh or shank length, with a hint when it looks like metres or centimetres.
fn check_segment(field: &str, v: f64) -> Result<(), FitError> {
    let (lo, hi) = SEGMENT_RANGE_MM;
    if v.is_finite() && (lo..=hi).contains(&v) {
        return Ok(());
    }
    let hint = if v.is_finite() && (0.15..=0.7).contains(&v) {
        format!(
            ": it looks like metres; lengths are in mm ({v} m = {} mm)",
            v * 1000.0
        )
    } else if v.is_finite() && (15.0..=70.0).contains(&v) {
        format!(
            ": it looks like centimetres; lengths are in mm ({v} cm = {} mm)",
            v * 10.0
        )
    } else {
        String::new()
    };
    Err(FitError::Measurement {
        field: field.into(),
        message: format!("{v} mm is outside {lo}-{hi} mm{hint}"),
    })
}

fn segment(
    field: &'static str,
    measured: Option<f64>,
    height_m: Option<f64>,
    per_height: f64,
) -> Result<(f64, bool), FitError> {
    let (lo, hi) = SEGMENT_RANGE_MM;
    match (measured, height_m) {
        (Some(v), _) => check_segment(field, v).map(|()| (v, false)),
        (None, Some(h)) => {
            // An estimate is good to centimetres; 0.1 mm keeps it readable.
            let v = (per_height * h * 10_000.0).round() / 10.0;
            if (lo..=hi).contains(&v) {
                Ok((v, true))
            } else {
                Err(FitError::Measurement {
                    field: field.into(),
                    message: format!(
                        "estimated from height {h} m it would be {v:.0} mm, outside {lo}-{hi} mm: measure it"
                    ),
                })
            }
        }
        (None, None) => Err(FitError::Measurement {
            field: field.into(),
            message: "required when height_m is not given".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(
        height_m: Option<f64>,
        thigh_mm: Option<f64>,
        shank_mm: Option<f64>,
    ) -> BodyMeasurements {
        BodyMeasurements {
            height_m,
            mass_kg: None,
            thigh_mm,
            shank_mm,
        }
    }

    #[test]
    fn measured_lengths_win_and_missing_ones_come_from_height() {
        let s = body(Some(1.80), Some(430.0), None).segments().unwrap();
        assert_eq!(s.thigh_mm, 430.0);
        assert!(!s.thigh_estimated);
        assert!((s.shank_mm - 442.8).abs() < 1e-9);
        assert!(s.shank_estimated);
    }

    #[test]
    fn height_in_centimetres_is_caught_with_a_hint() {
        let err = body(Some(180.0), Some(430.0), Some(440.0))
            .segments()
            .unwrap_err();
        let FitError::Measurement { field, message } = err else {
            panic!("{err:?}")
        };
        assert_eq!(field, "height_m");
        assert!(message.contains("centimetres"), "{message}");
    }

    #[test]
    fn lengths_in_metres_and_missing_lengths_are_named() {
        let err = body(None, Some(0.45), Some(440.0)).segments().unwrap_err();
        assert!(err.to_string().contains("thigh_mm") && err.to_string().contains("metres"));
        let err = body(None, Some(450.0), None).segments().unwrap_err();
        assert!(err.to_string().contains("shank_mm"), "{err}");
        let err = body(None, Some(f64::NAN), Some(440.0))
            .segments()
            .unwrap_err();
        assert!(err.to_string().contains("thigh_mm"), "{err}");
    }

    #[test]
    fn problems_names_every_bad_measurement_and_only_those() {
        let all_bad = BodyMeasurements {
            height_m: Some(172.0),
            mass_kg: Some(0.0),
            thigh_mm: Some(0.42),
            shank_mm: Some(41.0),
        };
        let fields: Vec<String> = all_bad
            .problems()
            .iter()
            .map(|e| e.field().to_string())
            .collect();
        assert_eq!(fields, ["height_m", "mass_kg", "thigh_mm", "shank_mm"]);
        assert!(all_bad.problems()[3].to_string().contains("centimetres"));
        assert!(body(None, None, None).problems().is_empty());
        assert!(body(Some(1.7), Some(420.0), None).problems().is_empty());
        assert_eq!(body(Some(1.7), Some(f64::NAN), None).problems().len(), 1);
    }
}
