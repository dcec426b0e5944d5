//! Do the two legs alternate? In walking (and running) the left and right knees go through the
//! same curve half a cycle apart: the interlimb phase is 50 % of the stride, within a few
//! percent in healthy adults and within about 10 % even in Parkinson's disease (Plotnik et al.
//! 2007, Exp Brain Res 181: phase 180 degrees, phase coordination index a few percent in
//! healthy adults, up to about 10 % in PD with freezing). In squats, sit-to-stand and jumps
//! the two knees bend together: their correlation at no delay is about +1.
//!
//! The check: the lag at which the two knee curves (the whole recording, decimated to at most
//! 50 Hz, means removed) correlate best, searched over 0.6 of a stride either way, as a
//! fraction of the stride, folded to 0..0.5. Below [`IN_PHASE`] (0.2, 72 degrees: far outside
//! any walk's) with a correlation above [`SHARED_RHYTHM`] (0.6, so noise cannot trigger it),
//! the knees move together: refused, `not_walking` (`knees_in_phase`).

use crate::gait::analysis::GaitAnalysis;
use crate::gait::channel::Joint;
use crate::gait::recording::Recording;
use crate::mechanism::Side;

use super::correlation;

/// Interlimb phase (fraction of a stride, folded to 0..0.5) below which the knees are in phase.
pub(crate) const IN_PHASE: f64 = 0.2;
/// The best correlation must be at least this for the phase to mean anything.
pub(crate) const SHARED_RHYTHM: f64 = 0.6;
const DECIMATED_RATE_HZ: f64 = 50.0;
/// At most this many decimated samples (10 minutes at 50 Hz), from the middle.
const MAX_SAMPLES: usize = 30_000;

/// How the knees move against each other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Alternation {
    /// The best correlation's lag as a fraction of the stride, folded to 0..0.5.
    pub phase: f64,
    pub best_correlation: f64,
    pub zero_lag_correlation: f64,
}

/// Err(the clinical sentence) when both sides are analysed and their knees bend together.
pub(super) fn check(recording: &Recording, analysis: &GaitAnalysis) -> Result<(), String> {
    let analysed = |side| analysis.mean_cycle(side, Joint::Knee).is_some();
    if !(analysed(Side::Left) && analysed(Side::Right)) {
        return Ok(());
    }
    let (Some(left), Some(right)) = (
        recording.channel(Side::Left, Joint::Knee),
        recording.channel(Side::Right, Joint::Knee),
    ) else {
        return Ok(());
    };
    let stride_s = analysis.cycle_duration_s.mean;
    let Some(found) = alternation(left, right, recording.sample_rate_hz, stride_s) else {
        return Ok(());
    };
    if found.phase < IN_PHASE && found.best_correlation > SHARED_RHYTHM {
        return Err(format!(
            "both knees bend together (correlation {:.2} at no delay, best {:.2} at {:.0} % of a \
             cycle apart), where in walking the two legs move half a cycle apart: this looks \
             like squats, sit-to-stand or jumps, not walking",
            found.zero_lag_correlation,
            found.best_correlation,
            100.0 * found.phase
        ));
    }
    Ok(())
}

/// The two knees' phase from their cross-correlation; None when a curve is constant, the
/// stride unknown, or the recording shorter than a stride.
pub(crate) fn alternation(
    left: &[f64],
    right: &[f64],
    rate_hz: f64,
    stride_s: f64,
) -> Option<Alternation> {
    if !(rate_hz > 0.0 && stride_s > 0.0 && rate_hz.is_finite() && stride_s.is_finite()) {
        return None;
    }
    let factor = ((rate_hz / DECIMATED_RATE_HZ).ceil() as usize).clamp(1, left.len().max(1));
    let dt = factor as f64 / rate_hz;
    let decimate = |x: &[f64]| -> Vec<f64> {
        x.chunks(factor)
            .map(|c| c.iter().sum::<f64>() / c.len() as f64)
            .collect()
    };
    let (mut l, mut r) = (decimate(left), decimate(right));
    if l.len() > MAX_SAMPLES {
        let skip = (l.len() - MAX_SAMPLES) / 2;
        l = l[skip..skip + MAX_SAMPLES].to_vec();
        r = r[skip..skip + MAX_SAMPLES].to_vec();
    }
    let n = l.len();
    let max_lag = ((0.6 * stride_s / dt).round() as usize).max(1);
    if n < 2 * max_lag + 2 {
        return None;
    }
    // Positive lag: the right knee later than the left.
    let at = |lag: isize| -> Option<f64> {
        let k = lag.unsigned_abs();
        if lag >= 0 {
            correlation(&l[..n - k], &r[k..])
        } else {
            correlation(&l[k..], &r[..n - k])
        }
    };
    let zero = at(0)?;
    let (best_lag, best) = (-(max_lag as isize)..=max_lag as isize)
        .filter_map(|lag| at(lag).map(|c| (lag, c)))
        .fold((0, f64::NEG_INFINITY), |acc, (lag, c)| {
            if c > acc.1 { (lag, c) } else { acc }
        });
    let fraction = (best_lag.unsigned_abs() as f64 * dt / stride_s).fract();
    Some(Alternation {
        phase: fraction.min(1.0 - fraction),
        best_correlation: best,
        zero_lag_correlation: zero,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A knee-like curve: one big flexion (60 degrees at 70 %) and a small one (15 at 15 %).
    fn knee(phase: f64) -> f64 {
        let p = phase.rem_euclid(1.0);
        let bump =
            |centre: f64, width: f64, height: f64| height * (-((p - centre) / width).powi(2)).exp();
        5.0 + bump(0.7, 0.1, 55.0) + bump(0.15, 0.06, 12.0)
    }

    fn curves(offset: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 / 100.0).collect();
        (
            t.iter().map(|t| knee(t / 1.1)).collect(),
            t.iter().map(|t| knee(t / 1.1 + offset)).collect(),
        )
    }

    #[test]
    fn walking_knees_are_half_a_cycle_apart() {
        let (l, r) = curves(0.5);
        let a = alternation(&l, &r, 100.0, 1.1).unwrap();
        assert!((a.phase - 0.5).abs() < 0.03, "{a:?}");
        assert!(a.zero_lag_correlation < 0.0, "{a:?}");
    }

    #[test]
    fn squatting_knees_are_in_phase() {
        // The same curve on both sides, and a hair apart: a squat or sit-to-stand.
        let t: Vec<f64> = (0..1000).map(|i| i as f64 / 100.0).collect();
        let squat: Vec<f64> = t
            .iter()
            .map(|t| 45.0 - 45.0 * (TAU * t / 3.0).cos())
            .collect();
        let later: Vec<f64> = t
            .iter()
            .map(|t| 45.0 - 45.0 * (TAU * (t - 0.05) / 3.0).cos())
            .collect();
        let a = alternation(&squat, &later, 100.0, 3.0).unwrap();
        assert!(a.phase < 0.05 && a.zero_lag_correlation > 0.95, "{a:?}");
        let (l, r) = curves(0.0);
        assert!(alternation(&l, &r, 100.0, 1.1).unwrap().phase < 0.01);
    }

    #[test]
    fn a_constant_knee_or_a_short_recording_says_nothing() {
        assert!(alternation(&[10.0; 500], &[10.0; 500], 100.0, 1.1).is_none());
        assert!(alternation(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0], 100.0, 1.1).is_none());
    }
}
