//! Heel strikes from events (the file's, the caller's) cross-checked against the knee before
//! any cycle is cut: an event list with a strike missing, doubled or misplaced would otherwise
//! give a "cycle" of two strides, or one 13 % short, and a wrong cadence with no warning.
//!
//! The knee's own heel strikes ([`detect`](super::detect): the knee's extension after each
//! swing, plus 3 % of a cycle) are the reference. With at least two of them (a stride):
//! - an event more than [`TOLERANCE`] of a knee stride from every knee strike is out of place:
//!   it is **moved** to the nearest knee strike when no other event holds that one, else
//!   **dropped**;
//! - an interval between two events that holds a knee strike well inside it (more than the
//!   tolerance from both ends) holds two swings: it is **split** there (an event is missing).
//!
//! Events more than half a stride outside the knee strikes' span, or in a stretch where the
//! knee shows no strike for more than 1.5 strides (detection's gaps), are kept as they are:
//! there is no evidence against them. The source's own convention may place every strike a
//! little off the knee's (force plates against a marker method: tens of milliseconds): the
//! median offset of the events that match is allowed for, and given to the strikes read off
//! the knee. Each change is a warning `event_inconsistent` naming its time, and flags the
//! cycles it touches ([`CycleFlag`]).

use super::cycles::{Cycle, CycleFlag};
use super::detect::{self, median};
use super::warning::{Warning, WarningCode};
use crate::mechanism::Side;

/// How far (a fraction of the knee's median stride) an event may lie from the knee's heel
/// strike and still be the same one. Detection places a heel strike within 1.6 % of a cycle
/// of the force plates' (`docs/gait.md`, measured); the corpus's events and force-plate truths
/// lie within [measured below, in `tests`] of the knee's; a strike placed 0.13 s late in a 1 s
/// stride (issue 17) is 13 % off. 8 % leaves room both ways.
pub(crate) const TOLERANCE: f64 = 0.08;
/// Knee strikes further apart than this many strides have a swing missed between them.
const GAP_STRIDES: f64 = 1.5;
/// At most this many changes are named one by one; the rest are counted.
const NAMED_CHANGES: usize = 10;

/// Heel strikes after the cross-check, what changed, and the warnings saying so.
pub(crate) struct Checked {
    pub strikes: Vec<f64>,
    pub warnings: Vec<Warning>,
    /// Strikes moved to the knee's (their new times).
    moved: Vec<f64>,
    /// Strikes read off the knee where an interval held two swings.
    inserted: Vec<f64>,
}

impl Checked {
    pub(crate) fn unchanged(strikes: Vec<f64>) -> Checked {
        Checked {
            strikes,
            warnings: Vec::new(),
            moved: Vec::new(),
            inserted: Vec::new(),
        }
    }

    /// Flags each cycle whose start or end was moved or read off the knee.
    pub(crate) fn flag(&self, cycles: &mut [Cycle]) {
        let has = |list: &[f64], t: f64| list.contains(&t);
        for cycle in cycles {
            for (list, at_start, flag) in [
                (&self.moved, true, CycleFlag::StartMoved),
                (&self.moved, false, CycleFlag::EndMoved),
                (&self.inserted, true, CycleFlag::StartFromKnee),
                (&self.inserted, false, CycleFlag::EndFromKnee),
            ] {
                let t = if at_start { cycle.start_s } else { cycle.end_s };
                if has(list, t) {
                    cycle.flags.push(flag);
                }
            }
        }
    }
}

enum Change {
    Moved { from: f64, to: f64, stride: f64 },
    Dropped { at: f64, nearest: f64 },
    Split { start: f64, end: f64, at: f64 },
}

/// Cross-checks sorted event heel strikes against the knee's; `source` names where they came
/// from, for the warnings.
pub(crate) fn cross_check(
    side: Side,
    source: &str,
    events: Vec<f64>,
    times: &[f64],
    knee: &[f64],
    rate_hz: f64,
) -> Checked {
    let Ok(knee_strikes) = detect::heel_strikes(times, knee, rate_hz) else {
        return Checked::unchanged(events);
    };
    let (strikes, changes) = reconcile(&events, &knee_strikes);
    let mut checked = Checked::unchanged(strikes);
    for change in &changes {
        match *change {
            Change::Moved { to, .. } => checked.moved.push(to),
            Change::Split { at, .. } => checked.inserted.push(at),
            Change::Dropped { .. } => {}
        }
    }
    checked.warnings = changes
        .iter()
        .take(NAMED_CHANGES)
        .map(|c| Warning::new(WarningCode::EventInconsistent, describe(side, source, c)))
        .collect();
    if changes.len() > NAMED_CHANGES {
        checked.warnings.push(Warning::new(
            WarningCode::EventInconsistent,
            format!(
                "{side} side: {} more changes of {source} like those",
                changes.len() - NAMED_CHANGES
            ),
        ));
    }
    checked
}

fn describe(side: Side, source: &str, change: &Change) -> String {
    match *change {
        Change::Moved { from, to, stride } => format!(
            "{side} side: the heel strike at {from:.3} s ({source}) lies {:.3} s ({:.0} % of a \
             stride) from where the knee shows one, its extension after the swing at {to:.3} \
             s: moved there",
            (from - to).abs(),
            100.0 * (from - to).abs() / stride
        ),
        Change::Dropped { at, nearest } => format!(
            "{side} side: the heel strike at {at:.3} s ({source}) lies {:.3} s from the nearest \
             one the knee shows ({nearest:.3} s, which another event already marks): no swing \
             ends there, left out",
            (at - nearest).abs()
        ),
        Change::Split { start, end, at } => format!(
            "{side} side: the cycle from {start:.3} to {end:.3} s ({source}) holds two swings \
             of the knee: a heel strike is missing; split at {at:.3} s, where the knee shows one"
        ),
    }
}

/// The events reconciled with the knee's strikes (both sorted), and the changes made.
fn reconcile(events: &[f64], knee: &[f64]) -> (Vec<f64>, Vec<Change>) {
    if knee.len() < 2 {
        return (events.to_vec(), Vec::new());
    }
    let strides: Vec<f64> = knee.windows(2).map(|w| w[1] - w[0]).collect();
    let stride = median(&strides);
    let tol = TOLERANCE * stride;
    let nearest = |t: f64| -> usize {
        let i = knee.partition_point(|&k| k < t);
        match (i.checked_sub(1), knee.get(i)) {
            (Some(j), Some(&after)) if t - knee[j] <= after - t => j,
            (Some(j), None) => j,
            _ => i,
        }
    };
    // Evidence: within half a stride of the knee strikes' span, and not in a stretch where the
    // knee shows none.
    let judged = |t: f64| -> bool {
        if t < knee[0] - 0.5 * stride || t > knee[knee.len() - 1] + 0.5 * stride {
            return false;
        }
        let i = knee.partition_point(|&k| k < t);
        !(1..knee.len()).contains(&i)
            || knee[i] - knee[i - 1] <= GAP_STRIDES * stride
            || t - knee[i - 1] <= tol
            || knee[i] - t <= tol
    };
    // The source's own convention (force plates, foot switches, a marker method) may place
    // every strike a little earlier or later than the knee's: that offset, the median over the
    // events that match a knee strike, is allowed for, and given to strikes read off the knee.
    let raw_matches: Vec<f64> = events
        .iter()
        .map(|&e| e - knee[nearest(e)])
        .filter(|d| d.abs() <= tol)
        .collect();
    let bias = if raw_matches.len() >= 3 {
        median(&raw_matches)
    } else {
        0.0
    };
    let matches = |t: f64, k: usize| (t - knee[k] - bias).abs() <= tol;
    let mut changes = Vec::new();
    // Knee strikes an event holds as it stands.
    let mut held: Vec<bool> = vec![false; knee.len()];
    for &e in events {
        let k = nearest(e);
        if matches(e, k) {
            held[k] = true;
        }
    }
    let mut kept: Vec<f64> = Vec::with_capacity(events.len());
    for &e in events {
        let k = nearest(e);
        if !judged(e) || matches(e, k) {
            kept.push(e);
        } else if !held[k] {
            held[k] = true;
            let to = knee[k] + bias;
            changes.push(Change::Moved {
                from: e,
                to,
                stride,
            });
            kept.push(to);
        } else {
            changes.push(Change::Dropped {
                at: e,
                nearest: knee[k] + bias,
            });
        }
    }
    kept.sort_by(f64::total_cmp);
    kept.dedup();
    let mut strikes: Vec<f64> = Vec::with_capacity(kept.len());
    for (i, &a) in kept.iter().enumerate() {
        strikes.push(a);
        let Some(&b) = kept.get(i + 1) else { break };
        let inside: Vec<f64> = knee
            .iter()
            .map(|k| k + bias)
            .filter(|&k| a + tol < k && k < b - tol)
            .collect();
        for at in inside {
            changes.push(Change::Split {
                start: a,
                end: b,
                at,
            });
            strikes.push(at);
        }
    }
    (strikes, changes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times(changes: &[Change]) -> Vec<String> {
        changes
            .iter()
            .map(|c| match *c {
                Change::Moved { from, to, .. } => format!("moved {from} to {to}"),
                Change::Dropped { at, .. } => format!("dropped {at}"),
                Change::Split { at, .. } => format!("split at {at}"),
            })
            .collect()
    }

    const KNEE: [f64; 7] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];

    #[test]
    fn events_that_agree_with_the_knee_are_kept_as_they_are() {
        let events = [2.03, 2.98, 4.05, 5.0];
        let (strikes, changes) = reconcile(&events, &KNEE);
        assert_eq!(strikes, events);
        assert!(changes.is_empty());
    }

    #[test]
    fn a_missing_strike_is_read_off_the_knee() {
        let (strikes, changes) = reconcile(&[2.0, 4.0, 5.0], &KNEE);
        assert_eq!(strikes, [2.0, 3.0, 4.0, 5.0]);
        assert_eq!(times(&changes), ["split at 3"]);
    }

    #[test]
    fn a_late_strike_is_moved_and_a_doubled_one_dropped() {
        let (strikes, changes) = reconcile(&[2.0, 3.13, 4.0, 4.5, 5.0], &KNEE);
        assert_eq!(strikes, [2.0, 3.0, 4.0, 5.0]);
        assert_eq!(times(&changes), ["moved 3.13 to 3", "dropped 4.5"]);
    }

    #[test]
    fn a_constant_offset_of_the_source_is_kept_in_what_is_read_off_the_knee() {
        // Every event 40 ms before the knee's; one missing at 4 s and one 0.2 s late at 6.
        let (strikes, changes) = reconcile(&[1.96, 2.96, 4.96, 6.16, 6.96], &KNEE);
        assert_eq!(times(&changes), ["moved 6.16 to 5.96", "split at 3.96"]);
        let want = [1.96, 2.96, 3.96, 4.96, 5.96, 6.96];
        assert!(
            strikes.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9),
            "{strikes:?}"
        );
    }

    #[test]
    fn events_without_knee_evidence_are_kept() {
        // Before the knee's first strike (0.3 s), inside a stretch where it shows none (3 to
        // 6 s), or with too few knee strikes for a stride.
        let knee = [1.0, 2.0, 3.0, 6.0, 7.0, 8.0];
        let (strikes, changes) = reconcile(&[0.3, 1.0, 2.0, 3.0, 4.5, 6.0], &knee);
        assert_eq!(strikes, [0.3, 1.0, 2.0, 3.0, 4.5, 6.0]);
        assert!(changes.is_empty(), "{:?}", times(&changes));
        let (strikes, changes) = reconcile(&[1.0, 1.5, 3.0], &[1.0]);
        assert_eq!(strikes, [1.0, 1.5, 3.0]);
        assert!(changes.is_empty());
    }
}
