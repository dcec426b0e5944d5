//! The every-dimension device profile shared by the fit tests and the fit benchmark.

use kinematics::fit::{Adjustable, DeviceProfile};
use kinematics::mechanism::{Dimension, Geometry};

/// Every dimension adjustable: lengths 0.7..1.3 times the reference, pivots 50 mm either way,
/// FH and HM 250..550 mm, 1 mm steps.
pub fn every_dimension_profile() -> DeviceProfile {
    let base = Geometry::reference();
    let adjustable = Dimension::ALL
        .iter()
        .map(|&dimension| {
            let v = base.get(dimension);
            let (min_mm, max_mm) = match dimension {
                Dimension::FH | Dimension::HM => (250.0, 550.0),
                Dimension::Ax | Dimension::Ay | Dimension::Ex | Dimension::Ey => {
                    (v - 50.0, v + 50.0)
                }
                _ => (
                    (0.7 * v * 10.0).round() / 10.0,
                    (1.3 * v * 10.0).round() / 10.0,
                ),
            };
            Adjustable {
                dimension,
                min_mm,
                max_mm,
                step_mm: 1.0,
            }
        })
        .collect();
    DeviceProfile {
        name: "every dimension".into(),
        base,
        adjustable,
        motor_limits: None,
    }
}
