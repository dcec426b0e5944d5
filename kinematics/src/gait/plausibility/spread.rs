//! Are the cycle durations one gait? A heel strike missing from an event list gives a cycle
//! of two strides; a side with one such cycle and another normal one, or a side whose cycles
//! last twice the other side's, gives a mean that is no walk's cadence.
//!
//! Thresholds and their sources:
//! - **Variability**: the coefficient of variation (SD / mean) of stride time is 1 to 3 % in
//!   healthy adults (Hausdorff 2005, J NeuroEng Rehabil 2:19; Beauchet et al. 2009, Gait
//!   Posture 29: under 3 %; Hollman et al. 2011's normative data, Gait Posture 34: 1.5 to 2.5
//!   %), 4 to 8 % in older fallers and Parkinson's disease; above [`IRREGULAR_CV`] (10 %) is
//!   beyond even most pathological walking: a warning, `irregular_cycles`.
//! - **Left against right**: each stride holds one step of each foot, so in one walk the two
//!   sides' mean stride times agree to about 1 % even when the steps are asymmetric
//!   (Patterson et al. 2010, Gait Posture 31: step-time asymmetry, not stride time); beyond
//!   [`SIDE_MISMATCH`] (5 %) a warning, `side_cadence_mismatch`; beyond [`SIDE_REFUSAL`]
//!   (25 %, the tolerance that makes a cycle an outlier, `cycles`) a refusal,
//!   `inconsistent_cycles`: one side has strides missing or doubled.
//! - **Within a side**: with three cycles or more, those beyond 25 % of the median are left
//!   out (`cycles`); with two, there is no median, so two that differ by more than
//!   [`SIDE_REFUSAL`] refuse the recording: whichever is wrong, their mean is no walk's. An
//!   included cycle more than [`FAR_FROM_MEDIAN`] (10 %) from its side's median is named in
//!   a warning, `irregular_cycles` (a strike the knee could not check, at a trial's edge).

use crate::gait::analysis::GaitAnalysis;
use crate::gait::error::AnalysisError;
use crate::gait::warning::{Warning, WarningCode};
use crate::mechanism::Side;

/// Stride-time CV above which the cycles are irregular (module notes).
pub(crate) const IRREGULAR_CV: f64 = 0.10;
/// A cycle further than this from its side's median duration is named (about four SDs of a
/// healthy walk's stride time, Hausdorff 2005; cycles beyond 25 % are left out by `cycles`).
pub(crate) const FAR_FROM_MEDIAN: f64 = 0.10;
/// Relative difference of the sides' mean durations above which they are warned about.
pub(crate) const SIDE_MISMATCH: f64 = 0.05;
/// Relative difference of durations above which no mean is reported.
pub(crate) const SIDE_REFUSAL: f64 = 0.25;

pub(super) fn check(analysis: &GaitAnalysis) -> Result<Vec<Warning>, AnalysisError> {
    let mut warnings = Vec::new();
    for side in [Side::Left, Side::Right] {
        let durations: Vec<f64> = analysis
            .included_cycles(side)
            .map(|c| c.duration_s)
            .collect();
        if let Some(reason) = two_that_disagree(side, &durations) {
            return Err(AnalysisError::InconsistentCycles { reason });
        }
    }
    let stats = &analysis.cycle_duration_by_side_s;
    if let (Some(left), Some(right)) = (stats.left, stats.right) {
        let difference = relative_difference(left.mean, right.mean);
        let sentence = format!(
            "the left cycles last {:.3} s on average ({:.1} steps/min), the right {:.3} s \
             ({:.1} steps/min): {:.0} % apart, where in one walk the two sides' strides agree \
             to about 1 %",
            left.mean,
            120.0 / left.mean,
            right.mean,
            120.0 / right.mean,
            100.0 * difference
        );
        if difference > SIDE_REFUSAL {
            return Err(AnalysisError::InconsistentCycles {
                reason: format!(
                    "{sentence}: one side's heel strikes miss or double strides; check them, \
                     or give the heel strikes (heel_strikes; --events on the command line)"
                ),
            });
        }
        if difference > SIDE_MISMATCH {
            warnings.push(Warning::new(
                WarningCode::SideCadenceMismatch,
                format!("{sentence}; the cadence averages both: check the heel strikes"),
            ));
        }
    }
    for side in [Side::Left, Side::Right] {
        warnings.extend(far_from_median(side, analysis));
    }
    let pooled = &analysis.cycle_duration_s;
    if pooled.count >= 3 && pooled.mean > 0.0 && pooled.sd / pooled.mean > IRREGULAR_CV {
        warnings.push(Warning::new(
            WarningCode::IrregularCycles,
            format!(
                "the cycles last {:.3} s with an SD of {:.3} s: a variation of {:.0} %, where \
                 healthy walking varies by 1 to 3 % and even pathological walking rarely by \
                 more than {:.0} %: check the heel strikes",
                pooled.mean,
                pooled.sd,
                100.0 * pooled.sd / pooled.mean,
                100.0 * IRREGULAR_CV
            ),
        ));
    }
    Ok(warnings)
}

/// A warning naming a side's included cycles more than [`FAR_FROM_MEDIAN`] from its median
/// duration (with three or more: a median to compare with).
fn far_from_median(side: Side, analysis: &GaitAnalysis) -> Option<Warning> {
    let cycles: Vec<_> = analysis.included_cycles(side).collect();
    if cycles.len() < 3 {
        return None;
    }
    let durations: Vec<f64> = cycles.iter().map(|c| c.duration_s).collect();
    let median = crate::gait::detect::median(&durations);
    let far: Vec<String> = cycles
        .iter()
        .filter(|c| (c.duration_s - median).abs() > FAR_FROM_MEDIAN * median)
        .map(|c| {
            format!(
                "{:.3} to {:.3} s ({:.3} s, {:+.0} %)",
                c.start_s,
                c.end_s,
                c.duration_s,
                100.0 * (c.duration_s - median) / median
            )
        })
        .collect();
    (!far.is_empty()).then(|| {
        Warning::new(
            WarningCode::IrregularCycles,
            format!(
                "{side} side: the cycle{} from {} differ{} from the median {median:.3} s by more \
                 than {:.0} %, where a walk's strides vary by 1 to 3 %: a heel strike is likely \
                 misplaced; check the heel strikes",
                if far.len() == 1 { "" } else { "s" },
                far.join(", "),
                if far.len() == 1 { "s" } else { "" },
                100.0 * FAR_FROM_MEDIAN
            ),
        )
    })
}

/// |a - b| over the smaller of the two.
fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.min(b)
}

/// A side's two included cycles that differ by more than [`SIDE_REFUSAL`] (with three or
/// more, the outlier rule of `cycles` has already left such ones out).
fn two_that_disagree(side: Side, durations: &[f64]) -> Option<String> {
    let [a, b] = durations else { return None };
    (relative_difference(*a, *b) > SIDE_REFUSAL).then(|| {
        format!(
            "{side} side: its two cycles last {a:.3} and {b:.3} s, {:.0} % apart, and there is no \
             third to tell which is wrong (one may hold two strides, a heel strike missing): \
             check the heel strikes, or give them (heel_strikes; --events on the command line)",
            100.0 * relative_difference(*a, *b)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_cycles_a_stride_apart_are_refused_and_close_ones_pass() {
        let reason = two_that_disagree(Side::Right, &[1.02, 2.04]).unwrap();
        assert!(
            reason.starts_with("right side: its two cycles last 1.020 and 2.040 s, 100 % apart"),
            "{reason}"
        );
        assert!(two_that_disagree(Side::Right, &[1.02, 1.2]).is_none());
        assert!(two_that_disagree(Side::Right, &[1.0, 2.0, 1.0]).is_none());
    }
}
