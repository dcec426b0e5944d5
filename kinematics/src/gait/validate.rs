//! Checks on an assembled recording: the hard rule on time (strictly increasing), and the
//! soft ones that become warnings: gaps, atypical values, radians posing as degrees,
//! implausible rates.

use super::error::{ImportError, Position, seconds, significant};
use super::recording::{Format, Recording, TimeSource};
use super::warning::{Warning, WarningCode};

/// A step longer than this many nominal steps is a gap (dropped samples, a paused logger).
const GAP_FACTOR: f64 = 1.5;
/// Goniometer loggers and motion capture sample at 50 Hz to 2 kHz; hand-digitised film at
/// 25 to 100. Outside this window the rate is more likely a typo.
const PLAUSIBLE_RATE_HZ: (f64, f64) = (20.0, 10_000.0);

/// Sample times beyond this many seconds either way are refused: no clock reads them, and
/// within it durations, their squares (for the SD) and rates stay finite (near 1e308 the
/// difference of two times overflows to infinity). A rate stated absurdly low (1e-30 Hz) still
/// gets the analysis's message about it.
pub(crate) const MAX_ABS_TIME_S: f64 = 1e100;

/// Every time finite, within [`MAX_ABS_TIME_S`], and after the one before.
pub(crate) fn check_times_increase(
    times: &[f64],
    position: impl Fn(usize) -> Position,
) -> Result<(), ImportError> {
    if let Some(&first) = times.first()
        && !first.is_finite()
    {
        return Err(ImportError::NotFinite {
            at: position(0),
            text: format!("{first}"),
        });
    }
    if let Some(i) = times.iter().position(|t| t.abs() > MAX_ABS_TIME_S) {
        return Err(ImportError::TimeOutOfRange {
            at: position(i),
            time_s: times[i],
            limit_s: MAX_ABS_TIME_S,
        });
    }
    for (i, pair) in times.windows(2).enumerate() {
        if pair[1] <= pair[0] || !pair[1].is_finite() {
            return Err(ImportError::TimeNotIncreasing {
                at: position(i + 1),
                previous_s: pair[0],
                time_s: pair[1],
            });
        }
    }
    Ok(())
}

/// The sample rate a time column steps at: the inverse of the mean step, leaving out gaps
/// (steps over 1.5 times the median). The mean rather than the median, because time columns
/// rounded to the millisecond alternate between two steps (0.014 and 0.015 s at 70 Hz).
/// None with fewer than two samples.
pub(crate) fn stepping_rate_hz(times: &[f64]) -> Option<f64> {
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return None;
    }
    let mid = steps.len() / 2;
    let median = *steps.select_nth_unstable_by(mid, f64::total_cmp).1;
    if median <= 0.0 {
        return None;
    }
    let (sum, count) = steps
        .iter()
        .filter(|&&s| s <= GAP_FACTOR * median)
        .fold((0.0, 0usize), |(sum, n), s| (sum + s, n + 1));
    Some(count as f64 / sum)
}

pub(crate) fn recording_warnings(
    recording: &Recording,
    row_lines: Option<&[usize]>,
) -> Vec<Warning> {
    let mut warnings = Vec::new();
    let rate = recording.sample_rate_hz;
    if let Some(message) = implausible_rate(recording) {
        warnings.push(Warning::new(WarningCode::ImplausibleSampleRate, message));
    }
    if let Some(w) = gap_warning(&recording.times_s, rate, row_lines) {
        warnings.push(w);
    }
    for (channel, values) in &recording.channels {
        let (low, high) = channel.joint.typical_range_deg();
        let (min, max) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let outside = values.iter().filter(|v| !(low..=high).contains(*v)).count();
        if outside > 0 {
            warnings.push(Warning::new(
                WarningCode::OutsideTypicalRange,
                format!(
                    "{channel}: {outside} samples outside the typical {low}..{high} degrees \
                     (range {min:.1}..{max:.1}); check the sensor offset and sign convention"
                ),
            ));
        }
        if max - min < std::f64::consts::TAU {
            warnings.push(Warning::new(
                WarningCode::ProbablyRadians,
                format!(
                    "{channel}: the whole range is {:.2} degrees, under 2 pi: if these are \
                     radians, state the units",
                    max - min
                ),
            ));
        }
    }
    warnings
}

/// When the sample rate is outside what gait instruments use, a sentence saying so, where the
/// rate came from and what to fix: a time column in milliseconds named as if in seconds (steps
/// of about 1 to 10 units), a rate stated wrongly. None for a plausible rate.
pub(crate) fn implausible_rate(recording: &Recording) -> Option<String> {
    let rate = recording.sample_rate_hz;
    let (low, high) = PLAUSIBLE_RATE_HZ;
    if (low..=high).contains(&rate) {
        return None;
    }
    let step = 1.0 / rate;
    let remedy = match &recording.time_source {
        TimeSource::Column {
            name,
            milliseconds: false,
        } if rate < low && (1000.0 / high..=1000.0 / low).contains(&step) => format!(
            "the time column {name:?} steps by {} per sample over {}, more like milliseconds \
             than seconds: if it is in milliseconds, say so in its name (`time (ms)` or \
             `time_ms`)",
            significant(step),
            significant(recording.duration_s())
        ),
        TimeSource::Column {
            name,
            milliseconds: true,
        } if rate > high && (low..=high).contains(&(rate / 1000.0)) => format!(
            "the time column {name:?} is read as milliseconds (its name says so) and steps by \
             {} ms: if it is in seconds, name it `time` or `time (s)`",
            significant(1000.0 * step)
        ),
        TimeSource::Column { name, .. } => format!(
            "the time column {name:?} steps by {} per sample: check its unit (`time (s)` or \
             `time (ms)` states it)",
            seconds(step)
        ),
        TimeSource::CallerRate => {
            "check the sample rate the caller stated (rate, --rate HZ on the command line)".into()
        }
        TimeSource::FileRate if recording.format == Format::C3d => {
            "the rate is the file's own (POINT:RATE): check how the file was exported".into()
        }
        TimeSource::FileRate => "the rate is the one the file states: if it is wrong, state the \
             sample rate (rate, --rate HZ on the command line)"
            .into(),
        TimeSource::Given => "check the sample times the recording was built with".into(),
    };
    Some(format!(
        "the sample rate, {} Hz, is outside the {low} to {high} Hz that gait instruments use: \
         {remedy}",
        significant(rate)
    ))
}

fn gap_warning(times: &[f64], rate_hz: f64, row_lines: Option<&[usize]>) -> Option<Warning> {
    let nominal = 1.0 / rate_hz;
    let mut gaps = times
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[1] - w[0] > GAP_FACTOR * nominal);
    let (first, w) = gaps.next()?;
    let count = 1 + gaps.count();
    let place = match row_lines {
        Some(lines) => format!("line {}", lines[first + 1]),
        None => format!("sample {}", first + 1),
    };
    Some(Warning::new(
        WarningCode::TimeGap,
        format!(
            "{} in time longer than {GAP_FACTOR} sample intervals; the first is \
             {:.4} s long, from {:.4} s to {:.4} s ({place}); cycles spanning a gap are left out",
            super::warning::counted(count, "gap", "gaps"),
            w[1] - w[0],
            w[0],
            w[1]
        ),
    ))
}
