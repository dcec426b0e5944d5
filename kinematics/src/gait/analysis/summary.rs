//! Figures drawn from a side's cycles once they are cut: cycles no walk has (a warning), the
//! toe-off % from the file's foot-off events, and left/right symmetry of the mean cycles.

use std::collections::BTreeMap;

use crate::gait::channel::{Channel, Joint};
use crate::gait::cycles::{Cycle, rms_difference};
use crate::gait::normalise::CycleCurve;
use crate::gait::recording::{EventKind, Recording};
use crate::gait::warning::{Warning, WarningCode};
use crate::mechanism::Side;

use super::strikes::{PLAUSIBLE_CYCLE_S, source_name};
use super::types::{CycleSource, Symmetry};

/// A warning naming a side's cycles that no walk has (numbered from 1 in time order).
pub(super) fn implausible_cycles(
    side: Side,
    source: CycleSource,
    cycles: &[Cycle],
) -> Option<Warning> {
    let odd: Vec<String> = cycles
        .iter()
        .enumerate()
        .filter(|(_, c)| !(PLAUSIBLE_CYCLE_S.0..=PLAUSIBLE_CYCLE_S.1).contains(&c.duration_s))
        .map(|(k, c)| {
            format!(
                "cycle {} ({:.3} to {:.3} s) lasts {:.3} s",
                k + 1,
                c.start_s,
                c.end_s,
                c.duration_s
            )
        })
        .collect();
    if odd.is_empty() {
        return None;
    }
    const SHOWN: usize = 3;
    let mut list = odd[..odd.len().min(SHOWN)].join(", ");
    if odd.len() > SHOWN {
        list.push_str(&format!(" and {} more", odd.len() - SHOWN));
    }
    let source = source_name(source);
    Some(Warning::new(
        WarningCode::ImplausibleCycleDuration,
        format!(
            "{side} side: {list}, outside the {} to {} s a walking cycle takes (cadence {} to \
             {} steps/min): check {source}",
            PLAUSIBLE_CYCLE_S.0,
            PLAUSIBLE_CYCLE_S.1,
            120.0 / PLAUSIBLE_CYCLE_S.1,
            120.0 / PLAUSIBLE_CYCLE_S.0
        ),
    ))
}

/// The mean % of the cycle at which `side`'s foot comes off the ground, over the included
/// cycles holding exactly one of the file's foot-off events of that foot strictly between their
/// heel strikes (a cycle with two has an event wrong, and which one is a guess); None when no
/// included cycle holds one.
pub(super) fn toe_off_percent(recording: &Recording, side: Side, cycles: &[Cycle]) -> Option<f64> {
    let foot_offs: Vec<f64> = recording
        .events
        .iter()
        .filter(|e| e.side == side && e.kind == EventKind::FootOff)
        .map(|e| e.time_s)
        .collect();
    let percents: Vec<f64> = cycles
        .iter()
        .filter(|c| c.included())
        .filter_map(|c| {
            let mut inside = foot_offs.iter().filter(|&&t| c.start_s < t && t < c.end_s);
            match (inside.next(), inside.next()) {
                (Some(&t), None) => Some(100.0 * (t - c.start_s) / c.duration_s),
                _ => None,
            }
        })
        .collect();
    (!percents.is_empty()).then(|| percents.iter().sum::<f64>() / percents.len() as f64)
}

pub(super) fn symmetry(mean_cycle: &BTreeMap<Channel, CycleCurve>) -> BTreeMap<Joint, Symmetry> {
    Joint::ALL
        .into_iter()
        .filter_map(|joint| {
            let left = mean_cycle.get(&Channel::new(joint, Side::Left))?;
            let right = mean_cycle.get(&Channel::new(joint, Side::Right))?;
            let (l, r) = (left.range(), right.range());
            let average = 0.5 * (l + r);
            let index = if average > 0.0 {
                100.0 * (l - r) / average
            } else {
                0.0
            };
            Some((
                joint,
                Symmetry {
                    range_of_motion_left_deg: l,
                    range_of_motion_right_deg: r,
                    symmetry_index_pct: index,
                    rms_difference_deg: rms_difference(left, right),
                },
            ))
        })
        .collect()
}
