//! Angles written modulo a turn: some exporters write a joint angle from 0 to 360 degrees, or
//! wrap it into -180..180 when an offset pushes it past 180, so the curve jumps by a whole
//! turn between two samples although the joint moved a few degrees. No joint moves 315
//! degrees in one sample at any rate a gait instrument uses, so such a jump is the writing,
//! not the motion: it is undone here, and the import says where.

/// A step between two samples this large (degrees) is a whole turn added or removed by the
/// writer: a turn give or take an eighth. Joints move at most about 700 degrees a second
/// (a running knee), 35 degrees a sample at the 20 Hz of the slowest instruments.
const WRAP_STEP_DEG: (f64, f64) = (315.0, 405.0);

fn is_turn(step: f64) -> bool {
    (WRAP_STEP_DEG.0..=WRAP_STEP_DEG.1).contains(&step.abs())
}

/// What [`unwrap_turns`] changed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Unwrapped {
    /// How many jumps of about a turn were undone, and the sample after the first one (with
    /// the two values as written).
    pub jumps: usize,
    pub first_jump: Option<(usize, f64, f64)>,
    /// Whole turns (degrees) added to every sample to bring the curve within -180..180.
    pub shift_deg: f64,
}

/// Undoes jumps of about a turn between consecutive samples (degrees), then, if the curve
/// lies beyond plus or minus 180 degrees, shifts it by the whole turns that centre it. None
/// when nothing needed changing. Only a curve that jumps is touched: one that is merely
/// beyond 180 degrees throughout (a marker position in mm mapped as an angle) is left for the
/// range check to refuse, and so is one that would span more than a turn once unwrapped
/// (noise, not a wrapped angle).
pub(crate) fn unwrap_turns(values: &mut [f64]) -> Option<Unwrapped> {
    // Most curves never jump: they are looked at once and not copied.
    if !values.windows(2).any(|w| is_turn(w[1] - w[0])) {
        return None;
    }
    let written = values.to_vec();
    let done = undo_jumps(values)?;
    let (min, max) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if max - min >= 360.0 {
        values.copy_from_slice(&written);
        return None;
    }
    Some(done)
}

fn undo_jumps(values: &mut [f64]) -> Option<Unwrapped> {
    let mut offset = 0.0;
    let mut jumps = 0;
    let mut first_jump = None;
    let mut previous = *values.first()?;
    for (i, v) in values.iter_mut().enumerate().skip(1) {
        let step = *v - previous;
        previous = *v;
        if is_turn(step) {
            offset -= 360.0 * step.signum();
            jumps += 1;
            first_jump.get_or_insert((i, *v - step, *v));
        }
        *v += offset;
    }
    if jumps == 0 {
        return None;
    }
    let mut shift_deg = 0.0;
    if values.iter().any(|v| v.abs() > 180.0) {
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        shift_deg = -360.0 * (mean / 360.0).round();
        if shift_deg != 0.0 {
            values.iter_mut().for_each(|v| *v += shift_deg);
        }
    }
    Some(Unwrapped {
        jumps,
        first_jump,
        shift_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_written_from_0_to_360_is_restored() {
        let truth = [5.0, 2.0, -1.0, -4.0, -2.0, 1.0, 3.0];
        let mut written: Vec<f64> = truth.iter().map(|v: &f64| v.rem_euclid(360.0)).collect();
        let done = unwrap_turns(&mut written).unwrap();
        assert_eq!(done.jumps, 2);
        assert_eq!(done.first_jump, Some((2, 2.0, 359.0)));
        assert_eq!(done.shift_deg, 0.0);
        for (w, t) in written.iter().zip(truth) {
            assert!((w - t).abs() < 1e-9, "{written:?}");
        }
    }

    #[test]
    fn a_wrapped_curve_that_starts_past_180_is_shifted_by_a_turn() {
        // -5, -2, 3, 8, 1, -4 written from 0 to 360.
        let mut written = vec![355.0, 358.0, 3.0, 8.0, 1.0, 356.0];
        let done = unwrap_turns(&mut written).unwrap();
        assert_eq!((done.jumps, done.shift_deg), (2, -360.0));
        assert_eq!(written, [-5.0, -2.0, 3.0, 8.0, 1.0, -4.0]);
    }

    #[test]
    fn a_curve_past_180_that_never_jumps_is_not_an_angle_to_shift() {
        // Marker positions in mm: beyond 180 throughout, never a turn's jump. Left for the
        // range check to refuse.
        let mut markers = vec![411.0, 405.0, 400.0, 398.0];
        assert_eq!(unwrap_turns(&mut markers), None);
        assert_eq!(markers, [411.0, 405.0, 400.0, 398.0]);
        // Steps short of a turn are not one; jumps that would leave a span of more than a
        // turn are noise: both left as written.
        let mut short = vec![0.0, 300.0, 600.0, 900.0];
        assert_eq!(unwrap_turns(&mut short), None);
        assert_eq!(short, [0.0, 300.0, 600.0, 900.0]);
        let mut noise = vec![
            0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 120.0, 140.0, 160.0, 180.0,
        ];
        noise.extend([200.0, 220.0, 240.0, 260.0, 280.0, 300.0, 320.0, 340.0, 0.0]);
        noise.extend([360.0, 380.0, 400.0, 420.0]);
        assert_eq!(unwrap_turns(&mut noise.clone()), None);
    }

    #[test]
    fn ordinary_curves_and_small_jumps_are_left_alone() {
        let mut walking = vec![10.0, 40.0, 65.0, 30.0, -5.0];
        assert_eq!(unwrap_turns(&mut walking), None);
        assert_eq!(walking, [10.0, 40.0, 65.0, 30.0, -5.0]);
        // A spike of 200 degrees is a bad sample, not a turn: left for the range check.
        let mut spike = vec![10.0, 210.0, 10.0];
        assert_eq!(unwrap_turns(&mut spike), None);
        assert_eq!(spike[1], 210.0);
        assert_eq!(unwrap_turns(&mut []), None);
    }
}
