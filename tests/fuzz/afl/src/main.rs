//! One AFL++ target: the input as a recording, imported with every format and analysed, and
//! as JSON, read as each kinematics request type the service reads. A panic is a crash.
//! Allocations beyond what the importers' own limits allow show as AFL's out-of-memory hangs.

use kinematics::fit::{BodyMeasurements, DeviceProfile, FitOptions, RecordingFitRequest};
use kinematics::gait::{self, AnalysisOptions, Format, ImportOptions};
use kinematics::mechanism::Geometry;

fn main() {
    afl::fuzz!(|bytes: &[u8]| {
        for format in [Format::Auto, Format::Csv, Format::Mot, Format::C3d] {
            let options = ImportOptions {
                format,
                sample_rate_hz: Some(100.0),
                ..ImportOptions::default()
            };
            match gait::import(bytes, &options) {
                Ok(recording) => {
                    if let Err(e) = gait::analyze(&recording, &AnalysisOptions::default()) {
                        assert!(!e.to_string().is_empty());
                    }
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
        if let Ok(p) = serde_json::from_slice::<DeviceProfile>(bytes) {
            let _ = p.validate();
        }
        if let Ok(b) = serde_json::from_slice::<BodyMeasurements>(bytes) {
            let _ = b.segments();
        }
        let _ = serde_json::from_slice::<FitOptions>(bytes);
        let _ = serde_json::from_slice::<Geometry>(bytes);
        if let Ok(r) = serde_json::from_slice::<RecordingFitRequest>(bytes) {
            let _ = r.profile.validate();
        }
    });
}
