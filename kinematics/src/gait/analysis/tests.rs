//! Tests of the pipeline on synthetic recordings: file events merged, toe-off, still trials,
//! cycles too short, and (proptest) any file events give finite figures or an error.

use std::collections::BTreeMap;

use super::*;
use crate::gait::channel::{Channel, Joint};
use crate::gait::recording::{EventKind, Recording};
use crate::gait::warning::WarningCode;
use crate::gait::{synthetic, walking};

#[cfg(test)]
mod pipeline {
    use super::*;
    use crate::gait::recording::GaitEvent;

    /// 12 s of a left knee and hip cycling every 1.1 s, with the given foot-strike events.
    fn with_events(times: &[f64]) -> Recording {
        with_events_and_amplitude(times, 1.0)
    }

    /// The same, hip and knee scaled by `scale` (ranges 40 and about 55 degrees at 1).
    fn with_events_and_amplitude(times: &[f64], scale: f64) -> Recording {
        let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
        let wave = |curve: fn(f64) -> f64| -> Vec<f64> {
            t.iter().map(|t| scale * curve(t / 1.1)).collect()
        };
        let mut channels = BTreeMap::new();
        channels.insert(Channel::new(Joint::Hip, Side::Left), wave(synthetic::hip));
        channels.insert(Channel::new(Joint::Knee, Side::Left), wave(synthetic::knee));
        let mut recording = Recording::new(t, channels).unwrap();
        recording.events = times
            .iter()
            .map(|&time_s| GaitEvent {
                side: Side::Left,
                kind: EventKind::FootStrike,
                time_s,
            })
            .collect();
        recording
    }

    #[test]
    fn a_file_event_marked_twice_is_merged_with_a_warning() {
        // 2.2 s twice (and 1.1 s a thousandth of a sample later), out of order: three cycles.
        let recording = with_events(&[2.2, 1.1, 3.3, 2.2, 1.100_000_01, 4.4]);
        let analysis = analyze(&recording, &AnalysisOptions::default()).unwrap();
        assert_eq!(analysis.cycle_source.left, Some(CycleSource::FileEvents));
        assert_eq!(analysis.heel_strikes_s.left, vec![1.1, 2.2, 3.3, 4.4]);
        let warning = analysis
            .warnings
            .iter()
            .find(|w| w.code == WarningCode::DuplicateEvents)
            .unwrap();
        assert!(
            warning.message.starts_with(
                "left side: 2 heel strikes of the file's foot-strike events within half a \
                 sample interval (0.005 s) of the one before"
            ),
            "{}",
            warning.message
        );
        assert!((analysis.cadence_steps_per_min - 120.0 / 1.1).abs() < 1e-9);
    }

    fn foot_off(side: Side, time_s: f64) -> GaitEvent {
        GaitEvent {
            side,
            kind: EventKind::FootOff,
            time_s,
        }
    }

    #[test]
    fn toe_off_is_the_mean_percent_of_the_included_cycles_with_one_foot_off() {
        // Cycles 1.1-2.2, 2.2-3.3, 3.3-4.4, 4.4-5.5 (1.1 s) and 5.5-7.0 (1.5 s: left out on
        // duration). Foot offs at 60 % and 62 % of the first two; two in the third (neither
        // taken); none in the fourth; one in the excluded fifth; a right one (no right side).
        // Hip only: with a knee, the cross-check would move the strike at 7.0 s to the knee's
        // at 6.6 s (see `event_check`).
        let mut recording = with_events(&[1.1, 2.2, 3.3, 4.4, 5.5, 7.0]);
        recording
            .channels
            .remove(&Channel::new(Joint::Knee, Side::Left));
        recording.events.extend([
            foot_off(Side::Left, 1.1 + 0.60 * 1.1),
            foot_off(Side::Left, 2.2 + 0.62 * 1.1),
            foot_off(Side::Left, 3.5),
            foot_off(Side::Left, 4.0),
            foot_off(Side::Left, 6.4),
            foot_off(Side::Right, 1.8),
        ]);
        let analysis = analyze(&recording, &AnalysisOptions::default()).unwrap();
        let excluded: Vec<bool> = analysis.cycles.left.iter().map(|c| !c.included()).collect();
        assert_eq!(excluded, [false, false, false, false, true]);
        let toe_off = analysis.toe_off_percent.left.unwrap();
        assert!((toe_off - 61.0).abs() < 1e-9, "{toe_off}");
        assert_eq!(analysis.toe_off_percent.right, None);
        let json = serde_json::to_value(&analysis).unwrap();
        assert_eq!(json["toe_off_percent"]["right"], serde_json::Value::Null);
        assert!((json["toe_off_percent"]["left"].as_f64().unwrap() - 61.0).abs() < 1e-9);
    }

    #[test]
    fn toe_off_is_null_without_foot_off_events_and_in_analyses_stored_before_it() {
        let analysis =
            analyze(&with_events(&[1.1, 2.2, 3.3]), &AnalysisOptions::default()).unwrap();
        assert_eq!(
            analysis.toe_off_percent,
            BySide {
                left: None,
                right: None
            }
        );
        // Given heel strikes: the file's foot offs still fall in their cycles.
        let mut recording = with_events(&[]);
        recording.events.push(foot_off(Side::Left, 1.1 + 0.6 * 1.1));
        let options = AnalysisOptions {
            heel_strikes: [1.1, 2.2, 3.3]
                .map(|time_s| HeelStrike { side: None, time_s })
                .to_vec(),
        };
        let given = analyze(&recording, &options).unwrap();
        assert!((given.toe_off_percent.left.unwrap() - 60.0).abs() < 1e-9);

        let mut stored = serde_json::to_value(&analysis).unwrap();
        stored.as_object_mut().unwrap().remove("toe_off_percent");
        let read: GaitAnalysis = serde_json::from_value(stored).unwrap();
        assert_eq!(read, analysis);
    }

    #[test]
    fn a_standing_trial_with_foot_strike_events_is_not_walking() {
        // Ranges 0.12 and about 0.17 degrees (too small to be a walk in radians either).
        let recording = with_events_and_amplitude(&[1.1, 2.2, 3.3, 4.4], 0.003);
        let err = analyze(&recording, &AnalysisOptions::default()).unwrap_err();
        let AnalysisError::NotWalking { sides, .. } = &err else {
            panic!("{err:?}");
        };
        assert_eq!(sides.len(), 1);
        assert!((sides[0].hip_range_deg.unwrap() - 0.12).abs() < 1e-9);
        let knee = walking::range_of(recording.channel(Side::Left, Joint::Knee).unwrap());
        assert_eq!(sides[0].knee_range_deg, knee);
    }

    /// Both sides' hips walking every 1.1 s (the right half a cycle later) over knees that do
    /// not move (fused knees: nothing to cross-check the heel strikes against).
    fn fused_knees() -> Recording {
        let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
        let hip = |later: f64| t.iter().map(|t| synthetic::hip(t / 1.1 - later)).collect();
        let mut channels = BTreeMap::new();
        channels.insert(Channel::new(Joint::Hip, Side::Left), hip(0.0));
        channels.insert(Channel::new(Joint::Hip, Side::Right), hip(0.5));
        for side in [Side::Left, Side::Right] {
            channels.insert(Channel::new(Joint::Knee, side), vec![5.0; t.len()]);
        }
        Recording::new(t, channels).unwrap()
    }

    fn given(left: &[f64], right: &[f64]) -> AnalysisOptions {
        let on = |side, times: &[f64]| {
            times
                .iter()
                .map(move |&time_s| HeelStrike {
                    side: Some(side),
                    time_s,
                })
                .collect::<Vec<_>>()
        };
        let mut heel_strikes = on(Side::Left, left);
        heel_strikes.extend(on(Side::Right, right));
        AnalysisOptions { heel_strikes }
    }

    #[test]
    fn sides_whose_cycles_differ_by_a_stride_are_refused_and_a_few_percent_warned() {
        let recording = fused_knees();
        // Every right strike but every other one: right cycles of 2.2 s against 1.1.
        let err = analyze(
            &recording,
            &given(&[1.1, 2.2, 3.3, 4.4, 5.5], &[1.65, 3.85, 6.05]),
        )
        .unwrap_err();
        let AnalysisError::InconsistentCycles { reason } = &err else {
            panic!("{err:?}");
        };
        assert!(
            reason.starts_with(
                "the left cycles last 1.100 s on average (109.1 steps/min), the right 2.200 s \
                 (54.5 steps/min): 100 % apart"
            ),
            "{reason}"
        );
        // 1.1 against 1.17 s: 6 % apart, a warning; 1.1 against 1.12: none.
        for (right, warned) in [(1.17, true), (1.12, false)] {
            let strikes: Vec<f64> = (0..4).map(|k| 1.65 + k as f64 * right).collect();
            let analysis =
                analyze(&recording, &given(&[1.1, 2.2, 3.3, 4.4, 5.5], &strikes)).unwrap();
            let found = analysis
                .warnings
                .iter()
                .any(|w| w.code == WarningCode::SideCadenceMismatch);
            assert_eq!(found, warned, "{right}: {:?}", analysis.warnings);
        }
    }

    #[test]
    fn two_cycles_a_stride_apart_are_never_averaged() {
        // Left: 1.1 and 2.2 s (a strike missing, no knee to find it): no median to tell.
        let err = analyze(&fused_knees(), &given(&[1.1, 2.2, 4.4], &[])).unwrap_err();
        assert!(
            err.to_string().starts_with(
                "the cycles are not one consistent gait: left side: its two cycles last 1.100 \
                 and 2.200 s"
            ),
            "{err}"
        );
    }

    #[test]
    fn file_events_closer_than_any_cycle_are_refused() {
        // Two frames apart: not one strike marked twice, not a cycle either.
        let recording = with_events(&[1.1, 1.12, 2.2]);
        let err = analyze(&recording, &AnalysisOptions::default()).unwrap_err();
        let AnalysisError::CycleTooShort {
            side,
            start_s,
            end_s,
            ..
        } = &err
        else {
            panic!("{err:?}");
        };
        assert_eq!((*side, *start_s, *end_s), (Side::Left, 1.1, 1.12));
        assert!(
            err.to_string().starts_with(
                "left side: the cycle from 1.100 to 1.120 s lasts 0.020 s, shorter than the 0.1 \
                 s any gait cycle lasts: two of the file's foot-strike events"
            ),
            "{err}"
        );
    }
}

#[cfg(test)]
mod properties {
    use proptest::prelude::*;

    use super::*;
    use crate::gait::recording::GaitEvent;

    proptest! {
        /// Whatever foot-strike events a file holds (repeated, out of order, a hair apart), the
        /// analysis errs or holds only finite figures.
        #[test]
        fn any_file_events_give_finite_figures_or_an_error(
            times in prop::collection::vec(0.0..12.0f64, 0..12),
            repeats in prop::collection::vec((0usize..12, prop::sample::select(vec![0.0, 1e-9, 0.004, 0.02])), 0..4),
        ) {
            let mut recording = tests_support::walk();
            let mut all = times.clone();
            for (r, later) in repeats {
                if let Some(&t) = times.get(r) {
                    all.push(t + later);
                }
            }
            recording.events = all
                .into_iter()
                .map(|time_s| GaitEvent { side: Side::Left, kind: EventKind::FootStrike, time_s })
                .collect();
            if let Ok(a) = analyze(&recording, &AnalysisOptions::default()) {
                prop_assert!(a.cadence_steps_per_min.is_finite());
                prop_assert!(a.cycle_duration_s.mean > 0.0 && a.cycle_duration_s.sd.is_finite());
                for curve in a.mean_cycle.values().chain(a.sd_cycle.values()) {
                    prop_assert!(curve.iter().all(|v| v.is_finite()));
                }
                prop_assert!(a.range_of_motion_deg.values().all(|v| v.is_finite()));
            }
        }
    }

    mod tests_support {
        use super::*;

        /// 12 s of a left hip and knee cycling every 1.1 s at 100 Hz.
        pub fn walk() -> Recording {
            let t: Vec<f64> = (0..1200).map(|i| i as f64 / 100.0).collect();
            let wave =
                |curve: fn(f64) -> f64| -> Vec<f64> { t.iter().map(|t| curve(t / 1.1)).collect() };
            let mut channels = BTreeMap::new();
            channels.insert(Channel::new(Joint::Hip, Side::Left), wave(synthetic::hip));
            channels.insert(Channel::new(Joint::Knee, Side::Left), wave(synthetic::knee));
            Recording::new(t, channels).unwrap()
        }
    }
}

mod stopping {
    use super::*;
    use crate::control::FitControl;
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    use std::time::Instant;

    fn walk_csv() -> String {
        let mut csv = String::from("time,hip_flexion_left,knee_flexion_left\n");
        for i in 0..1200 {
            let t = i as f64 / 100.0;
            let p = t / 1.1;
            csv.push_str(&format!(
                "{t},{},{}\n",
                synthetic::hip(p),
                synthetic::knee(p)
            ));
        }
        csv
    }

    #[test]
    fn a_passed_deadline_or_a_set_flag_stops_the_import_and_the_analysis() {
        let bytes = walk_csv().into_bytes();
        let options = crate::gait::ImportOptions::default();
        let recording = crate::gait::import(&bytes, &options).unwrap();
        let passed = FitControl {
            deadline: Some(Instant::now()),
            cancel: None,
        };
        let cancelled = FitControl {
            deadline: None,
            cancel: Some(Arc::new(AtomicBool::new(true))),
        };
        for (control, reason) in [
            (&passed, StopReason::TimeLimit),
            (&cancelled, StopReason::Cancelled),
        ] {
            assert_eq!(
                crate::gait::import_until(&bytes, &options, control).unwrap_err(),
                reason
            );
            let analysed = analyze_until(&recording, &AnalysisOptions::default(), control);
            assert_eq!(analysed.unwrap_err(), reason);
        }
    }

    #[test]
    fn a_control_that_does_not_stop_gives_what_the_plain_calls_give() {
        let bytes = walk_csv().into_bytes();
        let options = crate::gait::ImportOptions::default();
        let control = FitControl::with_time_limit(std::time::Duration::from_secs(600));
        let recording = crate::gait::import_until(&bytes, &options, &control)
            .unwrap()
            .unwrap();
        assert_eq!(recording, crate::gait::import(&bytes, &options).unwrap());
        let analysed = analyze_until(&recording, &AnalysisOptions::default(), &control)
            .unwrap()
            .unwrap();
        let plain = analyze(&recording, &AnalysisOptions::default()).unwrap();
        assert_eq!(analysed, plain);
        assert!(analysed.cycle_duration_s.count >= 8, "{analysed:?}");
    }
}
