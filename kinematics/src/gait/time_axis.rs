//! The time axis of a recording: the file's time column, else the caller's rate, else the
//! file's; every stated rate within the limits, and a stated rate that disagrees with the
//! time column reported rather than obeyed.

use super::error::{ImportError, MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ, RateStatedBy};
use super::recording::TimeSource;
use super::validate;
use super::warning::{Warning, WarningCode};

/// Sample times: the file's time column when it has one, otherwise the caller's rate, otherwise
/// the header's. A stated rate that disagrees with the time column is reported, not obeyed.
pub(crate) fn time_axis(
    time: Option<(Vec<f64>, TimeSource)>,
    samples: usize,
    header_rate: Option<f64>,
    caller_rate: Option<f64>,
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<f64>, f64, TimeSource), ImportError> {
    for (rate_hz, source) in [
        (header_rate, RateStatedBy::FileHeader),
        (caller_rate, RateStatedBy::Caller),
    ] {
        if let Some(rate_hz) = rate_hz {
            check_rate(rate_hz, source)?;
        }
    }
    if let Some((times, source)) = time {
        let rate = validate::stepping_rate_hz(&times)
            .unwrap_or(caller_rate.or(header_rate).unwrap_or(0.0));
        for (who, stated) in [("caller", caller_rate), ("file header", header_rate)] {
            if let Some(stated) = stated
                && rate > 0.0
                && (stated - rate).abs() > 0.01 * rate
            {
                warnings.push(Warning::new(
                    WarningCode::SampleRateMismatch,
                    format!(
                        "the {who} states {stated} Hz but the time column steps at {rate:.3} Hz: \
                         the time column is used"
                    ),
                ));
            }
        }
        if rate > 0.0 {
            if let TimeSource::Column { name, .. } = &source {
                check_rate(rate, RateStatedBy::TimeColumn { name: name.clone() })?;
            }
            // A stated rate the column agrees with is the exact nominal rate.
            let agreeing = [caller_rate, header_rate]
                .into_iter()
                .flatten()
                .find(|stated| (stated - rate).abs() <= 0.01 * rate);
            return Ok((times, agreeing.unwrap_or(rate), source));
        }
        // A single sample: no step to measure, so a stated rate or nothing.
        return Ok((times, caller_rate.or(header_rate).unwrap_or(1.0), source));
    }
    let (rate, source) = match (caller_rate, header_rate) {
        (Some(caller), Some(header)) => {
            if (caller - header).abs() > 1e-9 * header {
                warnings.push(Warning::new(
                    WarningCode::SampleRateMismatch,
                    format!("the file header states {header} Hz; the caller's {caller} Hz is used"),
                ));
            }
            (caller, TimeSource::CallerRate)
        }
        (Some(rate), None) => (rate, TimeSource::CallerRate),
        (None, Some(rate)) => (rate, TimeSource::FileRate),
        (None, None) => return Err(ImportError::MissingSampleRate),
    };
    let times = (0..samples).map(|i| i as f64 / rate).collect();
    Ok((times, rate, source))
}

/// A rate the detector and the time axis can work with: finite, 1 Hz to 100 kHz.
fn check_rate(rate_hz: f64, source: RateStatedBy) -> Result<(), ImportError> {
    if (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&rate_hz) {
        Ok(())
    } else {
        Err(ImportError::SampleRateOutOfRange {
            rate_hz,
            stated_by: source,
        })
    }
}
