//! When work must stop before it has finished: a deadline and a cancellation flag, set by the
//! caller (the command line's `--time-limit-s`, the service's time limit or a client that went
//! away).
//! - A fit checks them every generation of the global search and at every residual and
//!   Jacobian evaluation of the refinement; stopped, it returns its best feasible setting so
//!   far, marked as stopped early, or [`crate::fit::FitError::Stopped`] when it had found none.
//! - An import and an analysis ([`crate::gait::import_until`], [`crate::gait::analyze_until`])
//!   check them between their stages (decoding, parsing, each side, the plausibility stage) and
//!   give up with the reason.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

/// Why a fit stopped before its search had finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The deadline passed.
    TimeLimit,
    /// The caller set the cancellation flag.
    Cancelled,
}

impl StopReason {
    /// The words a message uses for it.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::TimeLimit => "its time limit was reached",
            StopReason::Cancelled => "it was cancelled",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::TimeLimit => "time_limit",
            StopReason::Cancelled => "cancelled",
        })
    }
}

/// The caller's hold on a running fit. The default never stops a fit (whose work is bounded
/// anyway by the validated `effort` and profile size: docs/fit.md).
#[derive(Debug, Clone, Default)]
pub struct FitControl {
    /// Stop at the first check after this instant.
    pub deadline: Option<Instant>,
    /// Stop at the first check after this flag is set (by another thread).
    pub cancel: Option<Arc<AtomicBool>>,
}

impl FitControl {
    /// A control whose deadline is `limit` from now.
    pub fn with_time_limit(limit: Duration) -> Self {
        FitControl {
            // `checked_add`: an absurd limit means no deadline rather than a panic.
            deadline: Instant::now().checked_add(limit),
            cancel: None,
        }
    }

    /// Why the fit must stop now, if it must. Cancellation wins over the deadline.
    pub fn should_stop(&self) -> Option<StopReason> {
        if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
        {
            return Some(StopReason::Cancelled);
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(StopReason::TimeLimit);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_for_a_passed_deadline_or_a_set_flag_and_not_otherwise() {
        assert_eq!(FitControl::default().should_stop(), None);
        let passed = FitControl {
            deadline: Some(Instant::now()),
            cancel: None,
        };
        assert_eq!(passed.should_stop(), Some(StopReason::TimeLimit));
        let later = FitControl::with_time_limit(Duration::from_secs(3600));
        assert_eq!(later.should_stop(), None);
        let flag = Arc::new(AtomicBool::new(false));
        let control = FitControl {
            cancel: Some(flag.clone()),
            ..passed
        };
        flag.store(true, Ordering::Relaxed);
        assert_eq!(control.should_stop(), Some(StopReason::Cancelled));
        // A limit past the end of time is no deadline, not a panic.
        assert!(
            FitControl::with_time_limit(Duration::MAX)
                .deadline
                .is_none()
        );
    }
}
