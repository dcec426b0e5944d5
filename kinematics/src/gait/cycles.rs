//! One side's cycles: heel-strike pairs become cycles, each is normalised per channel, the
//! outliers are flagged with their reason, and the rest give the mean and SD.
//!
//! Outlier rules (with three or more cycles, so a median means something):
//! - **duration**: more than 25 % from the median cycle duration (a stumble, a turn, a stop);
//! - **shape**: for some channel, a root-mean-square distance from the pointwise median curve
//!   above max(5 degrees, 3 times the median of those distances) (a sensor slip, a step over
//!   something).
//!
//! Whatever their number, cycles that span a gap in the samples are left out.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::channel::Channel;
use super::detect::median;
use super::normalise::{CYCLE_POINTS, CycleCurve, normalise_cycle};

const DURATION_TOLERANCE: f64 = 0.25;
const SHAPE_FLOOR_DEG: f64 = 5.0;
const SHAPE_FACTOR: f64 = 3.0;
/// Consecutive heel strikes further apart than this many median strides missed one between.
const MISSED_STRIKE_FACTOR: f64 = 1.75;

/// One gait cycle: heel strike to the next heel strike of the same foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Cycle {
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
    /// Why the cycle is left out of the mean; None when it is included.
    pub excluded: Option<Exclusion>,
    /// What the cross-check of the heel strikes against the knee changed about this cycle
    /// (empty when nothing; always empty for detected heel strikes).
    #[serde(default)]
    pub flags: Vec<CycleFlag>,
}

/// A change the cross-check of events against the knee made to a cycle (`event_check`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum CycleFlag {
    /// Its first heel strike was moved to where the knee shows it.
    StartMoved,
    /// Its last heel strike was moved to where the knee shows it.
    EndMoved,
    /// Its first heel strike was read off the knee: the interval between two events held two
    /// swings (an event is missing) and was split there.
    StartFromKnee,
    /// Its last heel strike was read off the knee (as above).
    EndFromKnee,
}

impl Cycle {
    pub fn included(&self) -> bool {
        self.excluded.is_none()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum ExclusionCode {
    Duration,
    Shape,
    TimeGap,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Exclusion {
    pub code: ExclusionCode,
    pub reason: String,
}

/// One side's cycles and curves.
pub(crate) struct SideCycles {
    pub cycles: Vec<Cycle>,
    /// Per channel, one curve per entry of `cycles`.
    pub curves: BTreeMap<Channel, Vec<CycleCurve>>,
    pub mean: BTreeMap<Channel, CycleCurve>,
    pub sd: BTreeMap<Channel, CycleCurve>,
    /// Pairs of heel strikes too far apart to be one cycle.
    pub skipped_pairs: usize,
}

pub(crate) fn side_cycles(
    heel_strikes: &[f64],
    times: &[f64],
    rate_hz: f64,
    channels: &[(Channel, &[f64])],
) -> Result<SideCycles, String> {
    let pairs: Vec<(f64, f64)> = heel_strikes.windows(2).map(|w| (w[0], w[1])).collect();
    let typical = median(&pairs.iter().map(|(a, b)| b - a).collect::<Vec<_>>());
    let (pairs, skipped): (Vec<_>, Vec<_>) = pairs
        .into_iter()
        .partition(|(a, b)| b - a <= MISSED_STRIKE_FACTOR * typical);
    let mut cycles: Vec<Cycle> = pairs
        .iter()
        .map(|&(start_s, end_s)| Cycle {
            start_s,
            end_s,
            duration_s: end_s - start_s,
            excluded: gap_inside(times, rate_hz, start_s, end_s),
            flags: Vec::new(),
        })
        .collect();
    // The heel strikes reaching here are in order, inside the recording and apart, so every
    // cycle normalises; should one not, the side is refused rather than given a made-up curve.
    let curves: BTreeMap<Channel, Vec<CycleCurve>> = channels
        .iter()
        .map(|&(channel, values)| {
            let curves = cycles
                .iter()
                .map(|c| {
                    normalise_cycle(times, values, c.start_s, c.end_s).ok_or_else(|| {
                        format!(
                            "the cycle from {} to {} s cannot be normalised",
                            c.start_s, c.end_s
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok((channel, curves))
        })
        .collect::<Result<_, String>>()?;
    flag_outliers(&mut cycles, &curves);
    let mut mean = BTreeMap::new();
    let mut sd = BTreeMap::new();
    for (&channel, curves) in &curves {
        let included: Vec<&CycleCurve> = curves
            .iter()
            .zip(&cycles)
            .filter(|(_, c)| c.included())
            .map(|(curve, _)| curve)
            .collect();
        if let Some((m, s)) = mean_and_sd(&included) {
            mean.insert(channel, m);
            sd.insert(channel, s);
        }
    }
    Ok(SideCycles {
        cycles,
        curves,
        mean,
        sd,
        skipped_pairs: skipped.len(),
    })
}

fn gap_inside(times: &[f64], rate_hz: f64, start_s: f64, end_s: f64) -> Option<Exclusion> {
    let lo = times.partition_point(|&t| t < start_s).saturating_sub(1);
    let hi = (times.partition_point(|&t| t <= end_s) + 1).min(times.len());
    let longest = times[lo..hi]
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0, f64::max);
    (longest > 1.5 / rate_hz).then(|| Exclusion {
        code: ExclusionCode::TimeGap,
        reason: format!("the recording has a {longest:.3} s gap inside this cycle"),
    })
}

fn flag_outliers(cycles: &mut [Cycle], curves: &BTreeMap<Channel, Vec<CycleCurve>>) {
    let candidates: Vec<usize> = (0..cycles.len())
        .filter(|&i| cycles[i].included())
        .collect();
    if candidates.len() < 3 {
        return;
    }
    let durations: Vec<f64> = candidates.iter().map(|&i| cycles[i].duration_s).collect();
    let typical = median(&durations);
    let mut flags: Vec<Option<Exclusion>> = vec![None; cycles.len()];
    for &i in &candidates {
        let d = cycles[i].duration_s;
        if (d - typical).abs() > DURATION_TOLERANCE * typical {
            flags[i] = Some(Exclusion {
                code: ExclusionCode::Duration,
                reason: format!(
                    "lasts {d:.3} s, {:.0} % from the median {typical:.3} s (limit {:.0} %)",
                    100.0 * (d - typical).abs() / typical,
                    100.0 * DURATION_TOLERANCE
                ),
            });
        }
    }
    for (channel, curves) in curves {
        let median_curve = pointwise_median(candidates.iter().map(|&i| &curves[i]));
        let distances: Vec<f64> = candidates
            .iter()
            .map(|&i| rms_difference(&curves[i], &median_curve))
            .collect();
        let limit = SHAPE_FLOOR_DEG.max(SHAPE_FACTOR * median(&distances));
        for (&i, &d) in candidates.iter().zip(&distances) {
            if d > limit && flags[i].is_none() {
                flags[i] = Some(Exclusion {
                    code: ExclusionCode::Shape,
                    reason: format!(
                        "{channel} differs from the median cycle by {d:.1} degrees RMS \
                         (limit {limit:.1})"
                    ),
                });
            }
        }
    }
    for (cycle, flag) in cycles.iter_mut().zip(flags) {
        if flag.is_some() {
            cycle.excluded = flag;
        }
    }
}

/// The median at each point. The curves are transposed into one column per point first: read
/// point by point, thousands of curves would cost a cache miss per value.
fn pointwise_median<'a>(curves: impl Iterator<Item = &'a CycleCurve>) -> CycleCurve {
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); CYCLE_POINTS];
    for curve in curves {
        for (column, &v) in columns.iter_mut().zip(curve.iter()) {
            column.push(v);
        }
    }
    let mut out = [0.0; CYCLE_POINTS];
    for (slot, column) in out.iter_mut().zip(&columns) {
        *slot = median(column);
    }
    CycleCurve(out)
}

/// Root-mean-square difference of two curves over the cycle.
pub(crate) fn rms_difference(a: &CycleCurve, b: &CycleCurve) -> f64 {
    let sum: f64 = a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum();
    (sum / CYCLE_POINTS as f64).sqrt()
}

/// Pointwise mean and sample standard deviation (zero for a single cycle).
fn mean_and_sd(curves: &[&CycleCurve]) -> Option<(CycleCurve, CycleCurve)> {
    if curves.is_empty() {
        return None;
    }
    let n = curves.len() as f64;
    // Curve by curve (each contiguous), not point by point across curves.
    let mut mean = [0.0; CYCLE_POINTS];
    for curve in curves {
        for (m, v) in mean.iter_mut().zip(curve.iter()) {
            *m += v;
        }
    }
    for m in &mut mean {
        *m /= n;
    }
    let mut sd = [0.0; CYCLE_POINTS];
    if curves.len() > 1 {
        for curve in curves {
            for ((s, v), m) in sd.iter_mut().zip(curve.iter()).zip(&mean) {
                *s += (v - m).powi(2);
            }
        }
        for s in &mut sd {
            *s = (*s / (n - 1.0)).sqrt();
        }
    }
    Some((CycleCurve(mean), CycleCurve(sd)))
}

/// Mean and sample SD of durations (SD zero for one value).
pub(crate) fn mean_sd(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = if values.len() > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (mean, sd)
}
