//! The kinematics request types the service reads from JSON, from arbitrary and mutated JSON:
//! `DeviceProfile`, `RecordingFitRequest`, `FitOptions`, `BodyMeasurements`, `Geometry`.
//! Reading never panics; what is read holds only finite numbers, its own checks
//! (`DeviceProfile::validate`, `BodyMeasurements::segments`) answer without panicking and with
//! a message, and it writes back to JSON that reads as the same value.

use std::fmt::Debug;

use kinematics::fit::{BodyMeasurements, DeviceProfile, FitOptions, RecordingFitRequest};
use kinematics::mechanism::Geometry;
use proptest::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Value, json};

use super::json;

/// Every field name of the five types (and their nested ones).
const NAMES: &[&str] = json::with_profile_and_dimensions![
    "side",
    "body",
    "profile",
    "options",
    "weights",
    "hip",
    "knee",
    "min_transmission_deg",
    "min_margin_mm",
    "seed",
    "effort",
    "height_m",
    "mass_kg",
    "thigh_mm",
    "shank_mm",
];

/// A valid value of each type, to mutate.
fn valid() -> Vec<Value> {
    let profile = serde_json::to_value(DeviceProfile::default()).unwrap();
    let options = serde_json::to_value(FitOptions::default()).unwrap();
    let body = json!({"height_m": 1.7, "mass_kg": 70.0, "thigh_mm": 420.0, "shank_mm": 410.0});
    vec![
        profile.clone(),
        options.clone(),
        body.clone(),
        serde_json::to_value(Geometry::reference()).unwrap(),
        json!({"side": "both", "body": body, "profile": profile, "options": options}),
    ]
}

/// Reads `value` as `T`; what reads keeps every promise.
fn read<T>(
    value: &Value,
    check: impl Fn(&T) -> Result<(), TestCaseError>,
) -> Result<(), TestCaseError>
where
    T: DeserializeOwned + Serialize + PartialEq + Debug,
{
    let Ok(read) = serde_json::from_value::<T>(value.clone()) else {
        return Ok(());
    };
    let written = serde_json::to_value(&read).unwrap();
    let mut numbers = Vec::new();
    json::numbers(&written, &mut numbers);
    prop_assert!(numbers.iter().all(|x| x.is_finite()), "{written}");
    let again: T = serde_json::from_value(written.clone())
        .map_err(|e| TestCaseError::fail(format!("{written} does not read back: {e}")))?;
    prop_assert_eq!(&again, &read);
    check(&read)
}

fn message(text: String) -> Result<(), TestCaseError> {
    prop_assert!(!text.trim().is_empty());
    prop_assert!(text.len() < 4096, "{} bytes", text.len());
    Ok(())
}

fn profile_checks(profile: &DeviceProfile) -> Result<(), TestCaseError> {
    if let Err(e) = profile.validate() {
        message(e.to_string())?;
    }
    Ok(())
}

fn body_checks(body: &BodyMeasurements) -> Result<(), TestCaseError> {
    match body.segments() {
        Ok(s) => prop_assert!(s.thigh_mm.is_finite() && s.shank_mm.is_finite()),
        Err(e) => message(e.to_string())?,
    }
    Ok(())
}

/// Every type, from one value.
fn read_all(value: &Value) -> Result<(), TestCaseError> {
    read::<DeviceProfile>(value, profile_checks)?;
    read::<BodyMeasurements>(value, body_checks)?;
    read::<FitOptions>(value, |_| Ok(()))?;
    read::<Geometry>(value, |g| {
        prop_assert!(g.values().iter().all(|v| v.is_finite()));
        Ok(())
    })?;
    read::<RecordingFitRequest>(value, |r| {
        profile_checks(&r.profile)?;
        body_checks(&r.body)
    })?;
    // The same value as the text a client sends: the same outcome as from the value.
    let text = value.to_string();
    let from_value = serde_json::from_value::<RecordingFitRequest>(value.clone());
    let from_text = serde_json::from_str::<RecordingFitRequest>(&text);
    match (from_value, from_text) {
        (Ok(a), Ok(b)) => prop_assert_eq!(a, b, "{}", text),
        (Err(_), Err(_)) => {}
        (a, b) => prop_assert!(false, "{text}: from the value {a:?}, from the text {b:?}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(super::config(3000))]

    #[test]
    fn arbitrary_json_reads_as_a_valid_request_or_is_refused(value in json::value(NAMES)) {
        read_all(&value)?;
    }

    #[test]
    fn objects_of_the_real_fields_read_or_are_refused(value in json::object_of(NAMES)) {
        read_all(&value)?;
    }

    #[test]
    fn a_valid_request_with_changes_reads_or_is_refused(
        base in prop::sample::select(valid()),
        changes in prop::collection::vec(json::change(NAMES), 1..5),
    ) {
        read_all(&json::apply(&base, &changes))?;
    }

    #[test]
    fn damaged_json_text_reads_or_is_refused(bytes in json::raw_body(valid())) {
        let _ = serde_json::from_slice::<DeviceProfile>(&bytes);
        let _ = serde_json::from_slice::<Geometry>(&bytes);
        if let Ok(value) = serde_json::from_slice::<Value>(&bytes) {
            read_all(&value)?;
        }
    }
}
