//! Body measurements (height, mass, thigh, shank) as request fields: each type reads a number
//! and checks it by the model's own rules ([`BodyMeasurements::problems`], the check
//! `exofit fit` makes of its flags), with the same hints (a height of 172 looks like
//! centimetres), and its schema states the model's range.

use kinematics::fit::{BodyMeasurements, HEIGHT_RANGE_M, MASS_RANGE_KG, SEGMENT_RANGE_MM};
use serde::Serialize;
use serde::de::{Deserialize, Deserializer};
use utoipa::__dev::ComposeSchema;
use utoipa::ToSchema;
use utoipa::openapi::schema::{ObjectBuilder, SchemaFormat, SchemaType, Type};
use utoipa::openapi::{KnownFormat, RefOr, Schema};

use crate::http::extract::valid::fault;
use crate::http::problem::FieldError;

/// An error per bad measurement, named by its field.
pub fn errors(measurements: &BodyMeasurements) -> Vec<FieldError> {
    measurements
        .problems()
        .iter()
        .map(|e| {
            let (field, message) = (e.field(), e.to_string());
            let message = message
                .strip_prefix(&format!("{field}: "))
                .unwrap_or(&message);
            FieldError::new(field, "out_of_range", message)
        })
        .collect()
}

macro_rules! measurement {
    ($(#[$doc:meta])* $name:ident, $field:ident, $range:expr, $description:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Serialize)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let value = f64::deserialize(d)?;
                let alone = BodyMeasurements {
                    $field: Some(value),
                    ..BodyMeasurements::default()
                };
                match errors(&alone).into_iter().next() {
                    Some(e) => Err(fault(&e.code, e.message)),
                    None => Ok($name(value)),
                }
            }
        }

        impl ComposeSchema for $name {
            fn compose(_: Vec<RefOr<Schema>>) -> RefOr<Schema> {
                let (lo, hi) = $range;
                ObjectBuilder::new()
                    .schema_type(SchemaType::Type(Type::Number))
                    .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)))
                    .minimum(Some(lo))
                    .maximum(Some(hi))
                    .description(Some($description))
                    .into()
            }
        }

        impl ToSchema for $name {}
    };
}

measurement!(
    /// `height_m`.
    HeightM,
    height_m,
    HEIGHT_RANGE_M,
    "Height, metres (a height of 172 is refused with a hint)."
);
measurement!(
    /// `mass_kg`.
    MassKg,
    mass_kg,
    MASS_RANGE_KG,
    "Body mass, kg."
);
measurement!(
    /// `thigh_mm`.
    ThighMm,
    thigh_mm,
    SEGMENT_RANGE_MM,
    "Hip to knee joint centre, mm."
);
measurement!(
    /// `shank_mm`.
    ShankMm,
    shank_mm,
    SEGMENT_RANGE_MM,
    "Knee to ankle joint centre, mm."
);
