//! Does each cycle hold a stance and one swing? A walking knee flexes once a cycle as much as
//! a swing does: about 60 degrees at 60 to 80 % of the cycle from heel strike (peak at 70 to
//! 73 %: Perry and Burnfield 2010; Winter 2009; Kadaba et al. 1990), after a stance in which it
//! stays within about 20 degrees of straight. Stiff-knee and crouch gaits keep the peak in
//! swing, late rather than early (Kerrigan et al. 1991; Goldberg et al. 2003); running too
//! (about 75 %, Novacheck 1998).
//!
//! Checks, on a side's mean knee cycle (heel strike to heel strike):
//! - **one swing**: the knee rises above 60 % of its range (from its minimum) once per cycle,
//!   counted round the cycle with a hysteresis (it must come back under 40 % in between); two
//!   are two strides in one cycle, or not walking;
//! - **in swing**: its largest flexion falls inside [`SWING_PEAK_PERCENT`] (50 to 90 %, the
//!   60 to 80 % of walking widened for pathology); earlier is stance, where walking keeps the
//!   knee nearly straight: heel strikes that are another event, or not walking.
//!
//! A failure refuses, `not_walking` (`no_swing`).

use crate::gait::normalise::CYCLE_POINTS;
use crate::mechanism::Side;

/// Where in the cycle (%) the knee's largest flexion may fall (module notes).
pub(crate) const SWING_PEAK_PERCENT: (f64, f64) = (50.0, 90.0);
const HIGH: f64 = 0.6;
const LOW: f64 = 0.4;

pub(super) fn check(side: Side, knee: &[f64; CYCLE_POINTS]) -> Result<(), String> {
    let (lo, hi) = knee
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let range = hi - lo;
    if range.is_nan() || range <= 0.0 {
        return Ok(());
    }
    let swings = large_flexions(knee, lo, range);
    if swings.len() > 1 {
        let at: Vec<String> = swings.iter().map(|p| format!("{p} %")).collect();
        return Err(format!(
            "the {side} knee flexes {} times per cycle as far as a swing (at {}), where a walking \
             knee swings once per cycle: the cycles hold more than one stride, or this is not \
             walking",
            swings.len(),
            at.join(", ")
        ));
    }
    let peak_at = knee
        .iter()
        .enumerate()
        .fold(0, |best, (i, &v)| if v > knee[best] { i } else { best }) as f64;
    if !(SWING_PEAK_PERCENT.0..=SWING_PEAK_PERCENT.1).contains(&peak_at) {
        return Err(format!(
            "the {side} knee flexes most at {peak_at:.0} % of the cycle ({hi:.0} degrees), where \
             a walking knee flexes most in swing, at 60 to 80 % after a stance in which it stays \
             nearly straight: no swing phase where walking has one (the heel strikes may mark \
             another event), not walking"
        ));
    }
    Ok(())
}

/// The % of the cycle at which each large flexion peaks: rises above `HIGH` of the range,
/// counted round the cycle from its minimum, each ending when it falls below `LOW`.
fn large_flexions(knee: &[f64; CYCLE_POINTS], lo: f64, range: f64) -> Vec<usize> {
    let start = knee
        .iter()
        .enumerate()
        .fold(0, |best, (i, &v)| if v < knee[best] { i } else { best });
    let level = |i: usize| (knee[i] - lo) / range;
    // The last point is the first of the next cycle: go round 100 points.
    let points = CYCLE_POINTS - 1;
    let mut peaks = Vec::new();
    let mut current: Option<usize> = None;
    for step in 0..=points {
        let i = (start + step) % points;
        match current {
            None if level(i) > HIGH => current = Some(i),
            Some(p) if level(i) < LOW => {
                peaks.push(p);
                current = None;
            }
            Some(p) if knee[i] > knee[p] => current = Some(i),
            _ => {}
        }
    }
    peaks.extend(current);
    peaks.sort_unstable();
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bump(p: f64, centre: f64, width: f64, height: f64) -> f64 {
        height * (-((p - centre) / width).powi(2)).exp()
    }

    /// Walking: 15 degrees in loading response, 60 in swing at `swing` (fraction).
    fn knee(swing: f64) -> [f64; CYCLE_POINTS] {
        std::array::from_fn(|i| {
            let p = i as f64 / 100.0;
            5.0 + bump(p, 0.15, 0.06, 12.0) + bump(p, swing, 0.1, 55.0)
        })
    }

    #[test]
    fn a_walking_knee_has_one_swing_in_swing() {
        assert!(check(Side::Left, &knee(0.72)).is_ok());
    }

    #[test]
    fn a_knee_flexing_most_in_stance_is_refused() {
        let reason = check(Side::Left, &knee(0.3)).unwrap_err();
        assert!(
            reason.contains("flexes most at 30 % of the cycle"),
            "{reason}"
        );
    }

    #[test]
    fn two_swings_per_cycle_are_refused() {
        let two: [f64; CYCLE_POINTS] = std::array::from_fn(|i| {
            let p = i as f64 / 100.0;
            5.0 + bump(p, 0.22, 0.08, 55.0) + bump(p, 0.72, 0.08, 55.0)
        });
        let reason = check(Side::Right, &two).unwrap_err();
        assert!(reason.contains("flexes 2 times per cycle"), "{reason}");
    }
}
