//! Random valid geometries near the reference design, with room to spare: shared by the
//! mechanism's and the dynamics' property tests.

use kinematics::mechanism::{Dimension, Geometry, Side};
use proptest::prelude::*;

/// Every dimension scaled by a factor near 1 (lengths up to ±8 %, pivots up to ±3 %), kept
/// when it assembles over the whole turn with some room: every dyad above 15 degrees of
/// transmission and 1 mm of margin on a 0.5-degree grid. Closer to a dead point the linkage
/// is still valid, but finite differences stop being a fair check of the analytic rates
/// (their truncation error grows with the higher derivatives there).
pub fn roomy_geometry() -> impl Strategy<Value = Geometry> {
    prop::collection::vec(-1.0f64..1.0, 14).prop_filter_map("does not assemble", |u| {
        let reference = Geometry::reference().values();
        let mut values = reference;
        for (k, d) in Dimension::ALL.iter().enumerate() {
            let spread = if d.is_length() { 0.08 } else { 0.03 };
            values[k] = reference[k] * (1.0 + spread * u[k]);
        }
        let g = Geometry::new(values).ok()?;
        let turn = g.sweep(Side::Left, 720, -2.0).ok()?;
        (turn.min_transmission_deg() > 15.0 && turn.min_margin_mm() > 1.0).then_some(g)
    })
}
