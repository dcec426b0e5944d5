//! The knee's sign convention: as the caller states it, or for OpenSim coordinates (whose
//! models disagree) read off the data, with a warning saying which was chosen.

use std::collections::BTreeMap;

use super::assemble::RawColumn;
use super::channel::{Channel, Joint};
use super::column_plan::Assignment;
use super::error::ImportError;
use super::recording::{Format, KneeSign};
use super::walking::{self, MIN_WALKING_KNEE_RANGE_DEG};
use super::warning::{Warning, WarningCode};

/// Below this share of positive samples a knee column is flexion negative, above one minus it
/// flexion positive; in between the data cannot say (a real knee flexion curve is positive
/// for 90 % of a cycle or more, in either convention's own sign).
const KNEE_SIGN_CLEAR_SHARE: f64 = 0.25;

/// The caller's knee sign, or for OpenSim coordinates the one the data show.
pub(crate) fn apply_knee_sign(
    format: Format,
    assignment: &[Assignment],
    columns: &[RawColumn],
    knee_sign: KneeSign,
    channels: &mut BTreeMap<Channel, Vec<f64>>,
    warnings: &mut Vec<Warning>,
) -> Result<(), ImportError> {
    let knees = assignment.iter().filter(|a| a.channel.joint == Joint::Knee);
    let negate: Vec<Channel> = match knee_sign {
        KneeSign::FlexionPositive => return Ok(()),
        KneeSign::FlexionNegative => knees.map(|a| a.channel).collect(),
        KneeSign::Auto if format != Format::Mot => return Ok(()),
        KneeSign::Auto => {
            let decided: Vec<&Assignment> = knees.filter(|a| !a.explicit).collect();
            if decided.is_empty() {
                return Ok(());
            }
            let (positive, total) = decided
                .iter()
                .filter_map(|a| channels.get(&a.channel))
                .flatten()
                .fold((0usize, 0usize), |(p, n), &v| {
                    (p + usize::from(v > 0.0), n + 1)
                });
            let share = positive as f64 / total.max(1) as f64;
            let names = decided
                .iter()
                .map(|a| columns[a.column].name.as_str())
                .collect::<Vec<_>>()
                .join(", ");
            if share >= 1.0 - KNEE_SIGN_CLEAR_SHARE {
                warnings.push(Warning::new(
                    WarningCode::KneeSignChosen,
                    format!(
                        "{names}: positive in {:.0} % of the samples, so read as flexion \
                         positive (the Rajagopal model's convention, as OpenCap writes it); if \
                         not, state it (knee_sign, --knee-sign flexion-negative)",
                        100.0 * share
                    ),
                ));
                return Ok(());
            }
            let still = decided.iter().all(|a| {
                channels.get(&a.channel).and_then(|v| walking::range_of(v))
                    < Some(walking::MIN_WALKING_KNEE_RANGE_DEG)
            });
            if share > KNEE_SIGN_CLEAR_SHARE && still {
                // A knee that barely moves (a static pose, a standing trial) straddles zero in
                // either convention: the data cannot tell, and the analysis refuses the trial
                // as not walking anyway. OpenSim's own models' convention is taken, and said.
                warnings.push(Warning::new(
                    WarningCode::KneeSignChosen,
                    format!(
                        "{names}: the knee moves less than {MIN_WALKING_KNEE_RANGE_DEG} degrees, \
                         too little to read its sign convention from the data; read as flexion \
                         negative (the gait2354/gait2392 models' convention) and negated; if \
                         not, state it (knee_sign, --knee-sign flexion-positive)"
                    ),
                ));
                negate_all(decided.iter().map(|a| a.channel), channels);
                return Ok(());
            }
            if share > KNEE_SIGN_CLEAR_SHARE {
                return Err(ImportError::KneeSignUndecided {
                    columns: names,
                    positive_share: share,
                });
            }
            warnings.push(Warning::new(
                WarningCode::KneeSignChosen,
                format!(
                    "{names}: negative in {:.0} % of the samples, so read as flexion negative \
                     (the gait2354/gait2392 models' convention) and negated; if not, state it \
                     (knee_sign, --knee-sign flexion-positive)",
                    100.0 * (1.0 - share)
                ),
            ));
            decided.iter().map(|a| a.channel).collect()
        }
    };
    negate_all(negate, channels);
    Ok(())
}

fn negate_all(
    negate: impl IntoIterator<Item = Channel>,
    channels: &mut BTreeMap<Channel, Vec<f64>>,
) {
    for channel in negate {
        if let Some(values) = channels.get_mut(&channel) {
            values.iter_mut().for_each(|v| *v = -*v);
        }
    }
}
