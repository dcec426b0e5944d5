//! Heel strikes from the knee flexion curve alone, for recordings without events.
//!
//! The method, in order:
//! 1. **Stride period** T: the first strong peak of the autocorrelation of the (detrended,
//!    decimated to at most 50 Hz) knee curve at lags of 0.4 to 3 s, over at most the central
//!    10 minutes: the first lag whose correlation is within 80 % of the best, refined by a
//!    parabola. The cost is bounded (130 lags over 30,000 samples) whatever the length.
//! 2. **Smoothing**: a centred moving average of about 4 % of T, applied twice (zero phase).
//! 3. **Swing peaks**: the largest knee flexion of each stride (about 70 % of the cycle),
//!    found greedily from the highest local maximum down, at least 0.6 T apart (each checked
//!    against its nearest kept neighbours in an ordered set: O(c log c)), keeping those at
//!    least half as prominent as a full swing (the 90th percentile of the prominences).
//! 4. **Anchors**: after each swing peak the knee extends steeply to its terminal-swing
//!    minimum. The instant it crosses halfway down (between the peak and the minimum within
//!    0.38 T) is a landmark that noise and drift barely move, because the curve is steep there.
//! 5. **Heel-strike phase**: the strides between consecutive anchors are averaged; in that mean
//!    stride the terminal-swing minimum of the knee is found (parabolic refinement), and heel
//!    contact is placed [`HEEL_STRIKE_AFTER_EXTENSION`] of a cycle later: the knee reaches its
//!    terminal-swing extension just before initial contact and flexes in loading response right
//!    after (Winter 2009's reference stride: minimum at frame 26, heel contact at frame 28 of a
//!    69-frame stride). Averaging first makes the phase immune to per-stride noise.
//! 6. Each heel strike is its anchor plus that phase of the anchor-to-anchor interval ending
//!    at the anchor (mostly the anchor's own stride; the first anchor uses the next interval).
//!
//! Measured accuracy is in `docs/gait.md` and asserted by `tests/gait_detection.rs`.
//!
//! Below [`MIN_DETECTION_RATE_HZ`] the swing peak and the steep extension after it are a few
//! samples wide and the method is refused: at 10 Hz heel strikes came out up to 22 % of the
//! cycle wrong, at 3 to 5 Hz the strides themselves were wrong (2.6 s for 0.9 s), with no sign
//! of failure.

use std::collections::BTreeSet;

use super::error::{seconds, significant};

/// Heel contact follows the knee's terminal-swing minimum by this fraction of the cycle.
pub const HEEL_STRIKE_AFTER_EXTENSION: f64 = 0.03;

/// Detection refuses recordings sampled more slowly (the low end of the rates gait
/// instruments use; see the module notes).
pub(crate) const MIN_DETECTION_RATE_HZ: f64 = 20.0;

/// The shortest stride searched for: a sprint's (stride frequencies up to about 2.4 Hz,
/// 0.42 s, in elite sprinting: Weyand et al. 2000; 259 steps/min, 0.46 s, in the corpus's
/// 9 m/s treadmill run). At 0.5 s the search missed it and found two strides.
const MIN_PERIOD_S: f64 = 0.4;
const MAX_PERIOD_S: f64 = 3.0;
const DECIMATED_RATE_HZ: f64 = 50.0;
/// The stride period is measured over at most this much of the recording, around its middle.
const CORRELATION_WINDOW_S: f64 = 600.0;
const MEAN_STRIDE_POINTS: usize = 200;

/// Heel strikes from knee flexion (degrees) sampled at `times`; Err says why none were found.
pub(crate) fn heel_strikes(times: &[f64], knee: &[f64], rate_hz: f64) -> Result<Vec<f64>, String> {
    let duration_s = match (times.first(), times.last()) {
        (Some(first), Some(last)) => last - first,
        _ => 0.0,
    };
    let period_s = stride_period(knee, rate_hz, duration_s)?;
    let smooth = smooth(knee, ((0.02 * period_s * rate_hz).round() as usize).max(1));
    let peaks = swing_peaks(times, &smooth, period_s);
    let anchors: Vec<f64> = peaks
        .iter()
        .filter_map(|&p| anchor(times, &smooth, p, period_s))
        .collect();
    let strides: Vec<(f64, f64)> = anchors
        .windows(2)
        .map(|w| (w[0], w[1]))
        .filter(|(a, b)| (0.6 * period_s..=1.5 * period_s).contains(&(b - a)))
        .collect();
    if strides.is_empty() {
        return Err(format!(
            "the knee curve shows {} with a stride of about {period_s:.2} s (a swing counts \
             when its descent back to extension lies inside the recording); two consecutive \
             ones are needed",
            super::warning::counted(anchors.len(), "usable swing phase", "usable swing phases")
        ));
    }
    let phase = heel_strike_phase(times, &smooth, &strides)?;
    let end = *times.last().unwrap_or(&0.0);
    // The anchor sits late in its own stride, so the anchor-to-anchor interval ending at it
    // is mostly that stride: the best measure of its length. The first anchor has only the
    // interval after it; an anchor after a missed one, the overall period.
    let plausible = |d: f64| (0.6 * period_s..=1.5 * period_s).contains(&d);
    let mut heel_strikes = Vec::with_capacity(anchors.len());
    for (k, &a) in anchors.iter().enumerate() {
        let before = k
            .checked_sub(1)
            .map(|j| a - anchors[j])
            .filter(|&d| plausible(d));
        let after = anchors.get(k + 1).map(|b| b - a).filter(|&d| plausible(d));
        let stride = before.or(after).unwrap_or(period_s);
        let t = a + phase * stride;
        if t <= end {
            heel_strikes.push(t);
        }
    }
    Ok(heel_strikes)
}

/// The stride period from the autocorrelation of the decimated, detrended curve. `duration_s`
/// is the recording's, for the messages.
fn stride_period(values: &[f64], rate_hz: f64, duration_s: f64) -> Result<f64, String> {
    if rate_hz.is_nan() || rate_hz < MIN_DETECTION_RATE_HZ {
        return Err(format!(
            "{} samples over {}: one every {}, too coarse to follow a stride of \
             {MIN_PERIOD_S} to {MAX_PERIOD_S} s (detection needs at least {MIN_DETECTION_RATE_HZ} \
             Hz; this is {} Hz)",
            values.len(),
            seconds(duration_s),
            seconds(1.0 / rate_hz),
            significant(rate_hz)
        ));
    }
    // The recording must last a stride before any lag arithmetic (a rate of 1e300 with a
    // handful of samples would overflow it).
    if !rate_hz.is_finite() || duration_s.is_nan() || duration_s < MIN_PERIOD_S {
        return Err(too_short(duration_s));
    }
    // Decimated to at most 50 Hz, so at most 130 lags are tried whatever the rate: the cost
    // is one pass over the decimated samples per lag, linear in the recording's length.
    let factor = ((rate_hz / DECIMATED_RATE_HZ)
        .ceil()
        .min(values.len() as f64) as usize)
        .max(1);
    let dt = factor as f64 / rate_hz;
    // At most the central 10 minutes: enough strides for the period, and a bounded cost
    // (130 lags over 30,000 samples) however long the recording.
    let window = ((CORRELATION_WINDOW_S / dt) as usize).saturating_mul(factor);
    let skip = values.len().saturating_sub(window) / 2;
    let central = &values[skip..values.len() - skip];
    let mut x: Vec<f64> = central
        .chunks(factor)
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    detrend(&mut x);
    let n = x.len();
    let min_lag = (MIN_PERIOD_S / dt).ceil();
    let max_lag = ((MAX_PERIOD_S.min(0.75 * n as f64 * dt)) / dt).floor();
    if max_lag.is_nan() || max_lag < min_lag + 2.0 {
        return Err(too_short(duration_s));
    }
    let (min_lag, max_lag) = (min_lag as usize, max_lag as usize);
    let sums = PrefixSums::new(&x);
    let r: Vec<f64> = (min_lag - 1..=max_lag + 1)
        .map(|lag| sums.correlation(&x, lag))
        .collect();
    let peaks: Vec<usize> = (1..r.len() - 1)
        .filter(|&i| r[i] > r[i - 1] && r[i] >= r[i + 1])
        .collect();
    let best = peaks
        .iter()
        .map(|&i| r[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let Some(&i) = peaks.iter().find(|&&i| r[i] >= 0.8 * best && r[i] > 0.3) else {
        return Err(format!(
            "the knee curve does not repeat with a stride of {MIN_PERIOD_S} to {MAX_PERIOD_S} s \
             over the recording's {}: no gait rhythm was found",
            seconds(duration_s)
        ));
    };
    let offset = parabola_vertex(r[i - 1], r[i], r[i + 1]);
    Ok((min_lag - 1 + i) as f64 * dt + offset * dt)
}

/// Removes the least-squares line, so slow drift does not dominate the correlation.
fn detrend(x: &mut [f64]) {
    let n = x.len() as f64;
    if n < 2.0 {
        return;
    }
    let mean_i = (n - 1.0) / 2.0;
    let mean_x = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let di = i as f64 - mean_i;
        sxy += di * (v - mean_x);
        sxx += di * di;
    }
    let slope = sxy / sxx;
    for (i, v) in x.iter_mut().enumerate() {
        *v -= mean_x + slope * (i as f64 - mean_i);
    }
}

fn too_short(duration_s: f64) -> String {
    format!(
        "the recording lasts {}, too short to show a stride of {MIN_PERIOD_S} to {MAX_PERIOD_S} s",
        seconds(duration_s)
    )
}

/// Running sums of a series and of its squares, so the Pearson correlation of the series with
/// itself shifted by a lag costs one pass of products instead of five sums.
struct PrefixSums {
    sum: Vec<f64>,
    squares: Vec<f64>,
}

impl PrefixSums {
    fn new(x: &[f64]) -> PrefixSums {
        let mut sum = Vec::with_capacity(x.len() + 1);
        let mut squares = Vec::with_capacity(x.len() + 1);
        let (mut s, mut q) = (0.0, 0.0);
        sum.push(s);
        squares.push(q);
        for v in x {
            s += v;
            q += v * v;
            sum.push(s);
            squares.push(q);
        }
        PrefixSums { sum, squares }
    }

    /// Pearson correlation of `x[..n - lag]` with `x[lag..]` (0 when either is constant).
    fn correlation(&self, x: &[f64], lag: usize) -> f64 {
        let n = x.len();
        let m = (n - lag) as f64;
        let (sa, saa) = (self.sum[n - lag], self.squares[n - lag]);
        let (sb, sbb) = (
            self.sum[n] - self.sum[lag],
            self.squares[n] - self.squares[lag],
        );
        let sab: f64 = x[..n - lag].iter().zip(&x[lag..]).map(|(a, b)| a * b).sum();
        let cov = sab - sa * sb / m;
        let var = (saa - sa * sa / m) * (sbb - sb * sb / m);
        if var > 0.0 { cov / var.sqrt() } else { 0.0 }
    }
}

/// Offset (in samples, within -0.5..0.5) of the vertex of the parabola through three points.
fn parabola_vertex(left: f64, centre: f64, right: f64) -> f64 {
    let curvature = left - 2.0 * centre + right;
    if curvature.abs() < 1e-12 {
        return 0.0;
    }
    (0.5 * (left - right) / curvature).clamp(-0.5, 0.5)
}

/// Centred moving average over 2h+1 samples, twice (a triangular kernel, zero phase).
fn smooth(values: &[f64], h: usize) -> Vec<f64> {
    let once = moving_average(values, h);
    moving_average(&once, h)
}

fn moving_average(values: &[f64], h: usize) -> Vec<f64> {
    let n = values.len();
    let h = h.min(n);
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let mut sum = 0.0;
    for v in values {
        sum += v;
        prefix.push(sum);
    }
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(h);
            let hi = (i + h + 1).min(n);
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Indices of the swing-phase knee peaks, in time order.
fn swing_peaks(times: &[f64], smooth: &[f64], period_s: f64) -> Vec<usize> {
    let mut candidates: Vec<usize> = (1..smooth.len().saturating_sub(1))
        .filter(|&i| smooth[i] > smooth[i - 1] && smooth[i] >= smooth[i + 1])
        .collect();
    candidates.sort_by(|&a, &b| smooth[b].total_cmp(&smooth[a]));
    // Greedy from the highest: a candidate is kept when it is far enough from its nearest kept
    // neighbours in time (the kept ones are far enough from each other, so those two are the
    // only ones to check), found in an ordered set: O(c log c) for c candidates.
    let mut kept: BTreeSet<usize> = BTreeSet::new();
    let far = |p: usize, i: usize| (times[p] - times[i]).abs() >= 0.6 * period_s;
    for i in candidates {
        let before = kept.range(..i).next_back().is_none_or(|&p| far(p, i));
        let after = kept.range(i..).next().is_none_or(|&p| far(p, i));
        if before && after {
            kept.insert(i);
        }
    }
    let peaks: Vec<usize> = kept.into_iter().collect();
    let prominence = |p: usize| {
        let lo = times.partition_point(|&t| t < times[p] - 0.5 * period_s);
        let hi = times.partition_point(|&t| t <= times[p] + 0.5 * period_s);
        smooth[p] - smooth[lo..hi].iter().copied().fold(f64::INFINITY, f64::min)
    };
    let prominences: Vec<f64> = peaks.iter().map(|&p| prominence(p)).collect();
    // A swing is at least half as prominent as a full swing of this trial, taken as the 90th
    // percentile of the prominences: robust to a stray spike in a long trial, and in a short
    // one the largest swing, so a loading-response bump (a third of a swing) beside the only
    // swing is not taken for a second one. A swing missed is a stride missed; a bump taken is
    // a wrong stride.
    let mut sorted = prominences.clone();
    sorted.sort_by(f64::total_cmp);
    let typical = percentile(&sorted, 0.9);
    peaks
        .into_iter()
        .zip(prominences)
        .filter(|&(_, prom)| prom >= 0.5 * typical && prom > 0.0)
        .map(|(p, _)| p)
        .collect()
}

/// The time the knee crosses halfway from the swing peak down to its terminal-swing minimum.
fn anchor(times: &[f64], smooth: &[f64], peak: usize, period_s: f64) -> Option<f64> {
    let window_end = times[peak] + 0.38 * period_s;
    if window_end > *times.last()? {
        return None;
    }
    let hi = times.partition_point(|&t| t <= window_end);
    let minimum = smooth[peak..hi]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let level = 0.5 * (smooth[peak] + minimum);
    let i = (peak + 1..hi).find(|&i| smooth[i] < level)?;
    let w = (smooth[i - 1] - level) / (smooth[i - 1] - smooth[i]);
    Some(times[i - 1] + w * (times[i] - times[i - 1]))
}

/// Heel strike as a fraction of the anchor-to-anchor stride, from the mean stride.
fn heel_strike_phase(times: &[f64], smooth: &[f64], strides: &[(f64, f64)]) -> Result<f64, String> {
    let mut mean = vec![0.0; MEAN_STRIDE_POINTS];
    for &(a, b) in strides {
        let mut next = times.partition_point(|&t| t <= a);
        for (k, slot) in mean.iter_mut().enumerate() {
            let t = a + (b - a) * k as f64 / MEAN_STRIDE_POINTS as f64;
            while next < times.len() && times[next] <= t {
                next += 1;
            }
            let i = next.clamp(1, times.len().max(2) - 1);
            let w = ((t - times[i - 1]) / (times[i] - times[i - 1])).clamp(0.0, 1.0);
            *slot += smooth[i - 1] + w * (smooth[i] - smooth[i - 1]);
        }
    }
    for slot in &mut mean {
        *slot /= strides.len() as f64;
    }
    let search = (0.4 * MEAN_STRIDE_POINTS as f64) as usize;
    let k = (1..search)
        .min_by(|&a, &b| mean[a].total_cmp(&mean[b]))
        .ok_or("no terminal-swing extension found")?;
    let offset = parabola_vertex(mean[k - 1], mean[k], mean[k + 1]);
    let phase = (k as f64 + offset) / MEAN_STRIDE_POINTS as f64 + HEEL_STRIKE_AFTER_EXTENSION;
    if phase >= 0.6 {
        return Err("the knee does not extend after its swing peak".into());
    }
    Ok(phase)
}

/// The median (0 for none), by selection: linear time, as it runs per point of the cycle
/// over every cycle.
/// The `q` quantile of sorted values, interpolated between neighbours (0 for none).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else {
        return 0.0;
    };
    let at = q * last as f64;
    let (below, w) = (at.floor() as usize, at.fract());
    let above = (below + 1).min(last);
    sorted[below] + w * (sorted[above] - sorted[below])
}

pub(crate) fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let odd = !values.len().is_multiple_of(2);
    let mut values = values.to_vec();
    let mid = values.len() / 2;
    let (lower, &mut upper, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    if odd {
        upper
    } else {
        // The largest of the lower half is the other middle value.
        let below = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + upper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A knee-like periodic curve: `stride_s` per cycle, `samples` at `rate_hz`.
    fn walk(rate_hz: f64, samples: usize, stride_s: f64) -> (Vec<f64>, Vec<f64>) {
        let times: Vec<f64> = (0..samples).map(|i| i as f64 / rate_hz).collect();
        let knee = times
            .iter()
            .map(|t| {
                let phase = (t / stride_s).fract();
                30.0 + 25.0 * (std::f64::consts::TAU * phase).sin()
            })
            .collect();
        (times, knee)
    }

    fn failure(rate_hz: f64, samples: usize, stride_s: f64) -> String {
        let (times, knee) = walk(rate_hz, samples, stride_s);
        heel_strikes(&times, &knee, rate_hz).unwrap_err()
    }

    #[test]
    fn a_long_coarse_recording_is_not_called_short() {
        // A millisecond time column read as seconds: 661 samples, 10 "s" apart.
        let reason = failure(0.1, 661, 1100.0);
        assert!(!reason.contains("too short"), "{reason}");
        assert!(
            reason.contains("661 samples over 6600 s: one every 10 s, too coarse"),
            "{reason}"
        );
        assert!(failure(0.5, 600, 2.2).contains("over 1198 s: one every 2 s, too coarse"));
        let absurd = failure(1e-30, 600, 1.1e30);
        assert!(absurd.contains("over 5.99e32 s"), "{absurd}");
    }

    #[test]
    fn a_short_recording_states_its_real_duration() {
        // 600 samples at 100 kHz last 0.00599 s (not one decimated sample's 0.02 s).
        let reason = failure(1e5, 600, 1.1);
        assert_eq!(
            reason,
            "the recording lasts 0.00599 s, too short to show a stride of 0.4 to 3 s"
        );
        let reason = failure(1e9, 600, 1.1);
        assert!(reason.contains("lasts 5.99e-7 s, too short"), "{reason}");
        // A rate of 1e300 (the lag arithmetic once overflowed): refused, not a panic.
        let reason = failure(1e300, 600, 1.1);
        assert!(reason.contains("lasts 5.99e-298 s, too short"), "{reason}");
    }

    #[test]
    fn no_rhythm_in_strides_of_four_tenths_of_a_second_to_three() {
        // A 6 s stride: periodic, but slower than any walk.
        let reason = failure(100.0, 3000, 6.0);
        assert!(
            reason
                .contains("does not repeat with a stride of 0.4 to 3 s over the recording's 30 s"),
            "{reason}"
        );
    }

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_two() {
        assert_eq!(median(&[]), 0.0);
        assert_eq!(median(&[3.0]), 3.0);
        assert_eq!(median(&[5.0, 1.0, 4.0]), 4.0);
        assert_eq!(median(&[5.0, 1.0, 4.0, 2.0]), 3.0);
        assert_eq!(median(&[2.0, 2.0, 9.0, -1.0, 7.0, 2.0]), 2.0);
    }

    #[test]
    fn a_walk_at_the_lowest_rate_is_still_detected() {
        let (times, knee) = walk(MIN_DETECTION_RATE_HZ, 400, 1.1);
        assert!(heel_strikes(&times, &knee, MIN_DETECTION_RATE_HZ).is_ok());
    }
}
