//! Body measurements (height, mass, thigh, shank), checked by the model's own rules
//! ([`kinematics::fit::BodyMeasurements`]) so the API refuses what `exofit fit` refuses, with
//! the same hints (a height of 172 looks like centimetres).

use kinematics::fit::BodyMeasurements;

use crate::http::extract::body::Fields;

/// In-range stand-ins for the measurements not under test: the model checks height, then
/// mass, then thigh, then shank, and needs a thigh and a shank.
const GOOD_SEGMENT_MM: f64 = 400.0;

/// Checks each measurement given; an error per bad one, named by its field.
pub fn check(
    fields: &mut Fields,
    height_m: Option<f64>,
    mass_kg: Option<f64>,
    thigh_mm: Option<f64>,
    shank_mm: Option<f64>,
) {
    let good = BodyMeasurements {
        height_m: None,
        mass_kg: None,
        thigh_mm: Some(GOOD_SEGMENT_MM),
        shank_mm: Some(GOOD_SEGMENT_MM),
    };
    let one_at_a_time = [
        (
            "height_m",
            height_m.map(|h| BodyMeasurements {
                height_m: Some(h),
                ..good
            }),
        ),
        (
            "mass_kg",
            mass_kg.map(|m| BodyMeasurements {
                mass_kg: Some(m),
                ..good
            }),
        ),
        (
            "thigh_mm",
            thigh_mm.map(|t| BodyMeasurements {
                thigh_mm: Some(t),
                ..good
            }),
        ),
        (
            "shank_mm",
            shank_mm.map(|s| BodyMeasurements {
                shank_mm: Some(s),
                ..good
            }),
        ),
    ];
    for (field, measurements) in one_at_a_time {
        if let Some(Err(e)) = measurements.map(|m| m.segments()) {
            let message = e.to_string();
            let message = message
                .strip_prefix(&format!("{field}: "))
                .unwrap_or(&message)
                .to_string();
            fields.error(field, "out_of_range", message);
        }
    }
}
