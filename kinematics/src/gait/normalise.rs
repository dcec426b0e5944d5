//! Time normalisation: one gait cycle resampled at 0, 1, ..., 100 % of its duration, so cycles
//! of different lengths (and recordings of different rates) can be averaged and compared.

use std::ops::Deref;

use serde::{Deserialize, Serialize};

/// Points of a normalised cycle: 0 % to 100 % in steps of 1 %.
pub const CYCLE_POINTS: usize = 101;

/// A curve over one gait cycle, at 0..=100 % (degrees for angle channels).
#[derive(Debug, Clone, PartialEq)]
pub struct CycleCurve(pub [f64; CYCLE_POINTS]);

impl Deref for CycleCurve {
    type Target = [f64; CYCLE_POINTS];

    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl Serialize for CycleCurve {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.0.iter())
    }
}

/// Read back from a list of exactly [`CYCLE_POINTS`] numbers (a stored analysis).
impl<'de> Deserialize<'de> for CycleCurve {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let values = Vec::<f64>::deserialize(deserializer)?;
        let found = values.len();
        values.try_into().map(CycleCurve).map_err(|_| {
            serde::de::Error::invalid_length(found, &"101 values, 0..100 % of the cycle")
        })
    }
}

impl CycleCurve {
    /// The smallest and largest value over the cycle.
    pub fn extremes(&self) -> (f64, f64) {
        self.0
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    pub fn range(&self) -> f64 {
        let (lo, hi) = self.extremes();
        hi - lo
    }
}

/// `values` (one per entry of the increasing `times`) between `start_s` and `end_s`, linearly
/// interpolated at 101 equally spaced instants. None when the interval is empty or leaves the
/// recorded span.
pub fn normalise_cycle(
    times: &[f64],
    values: &[f64],
    start_s: f64,
    end_s: f64,
) -> Option<CycleCurve> {
    let (first, last) = (*times.first()?, *times.last()?);
    if times.len() != values.len()
        || start_s.partial_cmp(&end_s) != Some(std::cmp::Ordering::Less)
        || start_s < first
        || end_s > last
    {
        return None;
    }
    let mut curve = [0.0; CYCLE_POINTS];
    // Index of the first sample after the instant; it only moves forward.
    let mut next = times.partition_point(|&t| t <= start_s);
    for (k, slot) in curve.iter_mut().enumerate() {
        let t = if k == CYCLE_POINTS - 1 {
            end_s
        } else {
            start_s + (end_s - start_s) * k as f64 / (CYCLE_POINTS - 1) as f64
        };
        while next < times.len() && times[next] <= t {
            next += 1;
        }
        *slot = interpolate(times, values, next, t);
    }
    Some(CycleCurve(curve))
}

/// The value at `t`, where `next` is the index of the first sample after `t`.
fn interpolate(times: &[f64], values: &[f64], next: usize, t: f64) -> f64 {
    if next == 0 {
        return values[0];
    }
    if next == times.len() {
        return values[next - 1];
    }
    let (t0, t1) = (times[next - 1], times[next]);
    let w = (t - t0) / (t1 - t0);
    values[next - 1] + w * (values[next] - values[next - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_ramp_normalises_to_a_linear_ramp() {
        let times: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
        let values: Vec<f64> = times.iter().map(|t| 10.0 * t).collect();
        let curve = normalise_cycle(&times, &values, 0.5, 1.5).unwrap();
        for (k, v) in curve.iter().enumerate() {
            assert!((v - (5.0 + 0.1 * k as f64)).abs() < 1e-9);
        }
        assert!(normalise_cycle(&times, &values, 2.5, 3.5).is_none());
    }
}
