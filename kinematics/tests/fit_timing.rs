//! The right leg's timing against the left, from a two-sided analysis.

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use kinematics::fit::{self, SideChoice, TimingSource};
use kinematics::gait::{self, AnalysisOptions, Channel, HeelStrike, Joint, Recording};
use kinematics::mechanism::Side;

const CYCLE_S: f64 = 1.1;

/// Ten cycles of a smooth gait-like curve on both sides, the right `offset` cycles later.
fn recording(offset: f64) -> Recording {
    let times: Vec<f64> = (0..1100).map(|k| k as f64 / 100.0).collect();
    let hip = |t: f64| 20.0 * (TAU * t / CYCLE_S).sin();
    let knee = |t: f64| 30.0 - 30.0 * (TAU * t / CYCLE_S).cos();
    let shifted = |f: &dyn Fn(f64) -> f64| {
        times
            .iter()
            .map(|&t| f(t - offset * CYCLE_S))
            .collect::<Vec<_>>()
    };
    let mut channels = BTreeMap::new();
    channels.insert(
        Channel::new(Joint::Hip, Side::Left),
        times.iter().map(|&t| hip(t)).collect(),
    );
    channels.insert(
        Channel::new(Joint::Knee, Side::Left),
        times.iter().map(|&t| knee(t)).collect(),
    );
    channels.insert(Channel::new(Joint::Hip, Side::Right), shifted(&hip));
    channels.insert(Channel::new(Joint::Knee, Side::Right), shifted(&knee));
    Recording::new(times, channels).unwrap()
}

fn strikes(side: Side, times: impl IntoIterator<Item = f64>) -> Vec<HeelStrike> {
    times
        .into_iter()
        .map(|time_s| HeelStrike {
            side: Some(side),
            time_s,
        })
        .collect()
}

fn timing(offset: f64, left: Vec<f64>, right: Vec<f64>) -> fit::LegTiming {
    let mut heel_strikes = strikes(Side::Left, left);
    heel_strikes.extend(strikes(Side::Right, right));
    let analysis = gait::analyze(&recording(offset), &AnalysisOptions { heel_strikes }).unwrap();
    let targets = fit::targets_from_analysis(&analysis, SideChoice::Both).unwrap();
    assert_eq!(
        targets.legs[1].heel_strike_offset_cycles,
        targets.timing.unwrap().right_after_left_cycles
    );
    targets.timing.unwrap()
}

fn every_cycle(from: f64, count: usize) -> Vec<f64> {
    (0..count).map(|k| from + k as f64 * CYCLE_S).collect()
}

#[test]
fn right_heel_strikes_inside_left_cycles_give_the_offset() {
    let t = timing(0.4, every_cycle(0.0, 10), every_cycle(0.44, 9));
    assert!((t.right_after_left_cycles - 0.4).abs() < 1e-9, "{t:?}");
    assert!(matches!(
        t.source,
        TimingSource::WithinLeftCycles { pairs: 9 }
    ));
    assert!(t.note().is_none());
}

#[test]
fn a_missed_left_heel_strike_does_not_shift_the_timing() {
    let mut left = every_cycle(0.0, 10);
    left.remove(4); // the "cycle" from 3.3 to 5.5 s is two cycles: it must not count
    let t = timing(0.4, left, every_cycle(0.44, 9));
    assert!((t.right_after_left_cycles - 0.4).abs() < 1e-9, "{t:?}");
}

#[test]
fn sides_recorded_apart_are_related_modulo_the_cycle_and_say_so() {
    // Left strikes only in the first seconds, right ones only later.
    let t = timing(0.4, every_cycle(0.0, 3), every_cycle(5.94, 4));
    assert!((t.right_after_left_cycles - 0.4).abs() < 1e-6, "{t:?}");
    assert!(matches!(
        t.source,
        TimingSource::AcrossCycles { strikes: 4 }
    ));
    assert!(t.note().unwrap().contains("modulo"));
}
