//! The gait plausibility stage: between the cycles and the report, whatever the cycles came
//! from (the file's events, the caller's heel strikes, detection), is what was found a
//! consistent walk? One check per module, each with its thresholds and their sources:
//! - `spread`: cycle durations consistent within and between the sides;
//! - `sign`: hip and knee curves the right way up;
//! - `alternation`: the two knees half a cycle apart, not together;
//! - `coordination`: hip and knee of a leg not flexing together through the cycle;
//! - `swing`: one large knee flexion per cycle, in its swing part;
//! - `running`: running is gait, accepted with a warning;
//! - `radians`: a "still" recording whose ranges are a walk's in radians.
//!
//! A failed walking check refuses the recording (`not_walking`, naming the check in a
//! clinician's words); the others warn, or refuse where no figure could be right.

mod alternation;
mod coordination;
mod radians;
mod running;
mod sign;
mod spread;
mod swing;

pub(crate) use radians::radians_read_as_degrees;

use super::analysis::{GaitAnalysis, PLAUSIBLE_CYCLE_S};
use super::channel::Joint;
use super::error::AnalysisError;
use super::recording::Recording;
use super::walking::WalkingCheck;
use super::warning::Warning;
use crate::mechanism::Side;

/// The stage's warnings, or the refusal of the first check that fails.
pub(crate) fn judge(
    recording: &Recording,
    analysis: &GaitAnalysis,
) -> Result<Vec<Warning>, AnalysisError> {
    let mut warnings = spread::check(analysis)?;
    let mut upright_knees = Vec::new();
    for side in [Side::Left, Side::Right] {
        if let Some(hip) = analysis.mean_cycle(side, Joint::Hip) {
            warnings.extend(sign::hip_mirrored(side, hip));
        }
        if let Some(knee) = analysis.mean_cycle(side, Joint::Knee) {
            match sign::knee_negative(side, knee) {
                Some(warning) => warnings.push(warning),
                None => upright_knees.push((side, knee)),
            }
        }
    }
    alternation::check(recording, analysis)
        .map_err(|reason| refusal(WalkingCheck::KneesInPhase, reason))?;
    for &(side, knee) in &upright_knees {
        // A mean over cycles no walk has (a caller's 0.2 s "cycle") is a fragment of a stride:
        // its shape says nothing, and its duration is warned about already.
        if !analysis
            .included_cycles(side)
            .all(|c| (PLAUSIBLE_CYCLE_S.0..=PLAUSIBLE_CYCLE_S.1).contains(&c.duration_s))
        {
            continue;
        }
        if let Some(hip) = analysis.mean_cycle(side, Joint::Hip) {
            coordination::check(side, hip, knee)
                .map_err(|reason| refusal(WalkingCheck::HipAndKneeTogether, reason))?;
        }
        swing::check(side, knee).map_err(|reason| refusal(WalkingCheck::NoSwing, reason))?;
    }
    warnings.extend(running::check(analysis));
    Ok(warnings)
}

fn refusal(check: WalkingCheck, reason: String) -> AnalysisError {
    AnalysisError::NotWalking {
        sides: Vec::new(),
        check,
        reason,
    }
}

/// Pearson correlation of two equally long series (None when either is constant or they are
/// shorter than two).
pub(crate) fn correlation(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n < 2 {
        return None;
    }
    let (a, b) = (&a[..n], &b[..n]);
    let mean = |x: &[f64]| x.iter().sum::<f64>() / n as f64;
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    let var = saa * sbb;
    (var > 0.0).then(|| sab / var.sqrt())
}
