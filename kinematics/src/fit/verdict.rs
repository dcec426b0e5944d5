//! Is a fit good enough? A grade per joint and for the leg, from the two figures a clinician
//! reads a fit by: how far the device's curve lies from the recorded one (the RMSE) and how
//! much of the recorded range of motion the device moves the joint through.
//!
//! Thresholds ([`THRESHOLDS`], also in every verdict, with their sources in `docs/fit.md`):
//! - **RMSE**: the Gait Profile Score's per-variable score (the Gait Variable Score) is this
//!   RMSE against a reference cycle; typically developing children score about 5 degrees
//!   against their own group's mean (Baker et al. 2009, Gait & Posture 30: 265-269), so within
//!   5 degrees the device's curve is as close to the patient's as healthy walkers are to one
//!   another: **good**. Beyond twice that normal spread (10 degrees, exofit's choice),
//!   **poor**; between, **fair**.
//! - **Range share** (device range / recorded range): a device that moves the joint through
//!   80 % to 125 % of the recorded range follows the patient's amplitude (**good**); 50 % to
//!   200 %, **fair**; outside, it imposes half the motion the patient walks with, or twice it
//!   (**poor**). These two bounds are exofit's choice, not a published norm (docs/fit.md).
//!
//! A joint's grade is the worse of its two; the leg's (`overall`) the worse of hip and knee.

use serde::{Deserialize, Serialize};

use super::result::{PerJoint, RangeOfMotion};

/// A grade, best first (so the worse of two is the larger).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Grade {
    Good,
    Fair,
    Poor,
}

impl Grade {
    /// The word a clinician reads.
    pub fn word(self) -> &'static str {
        match self {
            Grade::Good => "good",
            Grade::Fair => "fair",
            Grade::Poor => "poor",
        }
    }
}

/// The bounds a grade is given by.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Thresholds {
    /// RMSE at most this is good, degrees.
    pub good_rmse_deg: f64,
    /// RMSE at most this is fair (above it, poor), degrees.
    pub fair_rmse_deg: f64,
    /// A range share inside these bounds is good.
    pub good_range_share: [f64; 2],
    /// Inside these, fair (outside, poor).
    pub fair_range_share: [f64; 2],
}

/// The thresholds of every verdict (module notes).
pub const THRESHOLDS: Thresholds = Thresholds {
    good_rmse_deg: 5.0,
    fair_rmse_deg: 10.0,
    good_range_share: [0.8, 1.25],
    fair_range_share: [0.5, 2.0],
};

/// One joint's grade and the figures it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct JointVerdict {
    pub grade: Grade,
    pub rmse_deg: f64,
    /// The device's range of motion over the recorded one (1 = the same range). `None` when
    /// the recorded joint does not move (no share of nothing).
    pub range_share: Option<f64>,
}

/// The leg's grade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct OverallVerdict {
    pub grade: Grade,
}

/// Whether a fitted leg is good enough, per joint and for the leg, with the thresholds used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Verdict {
    pub hip: JointVerdict,
    pub knee: JointVerdict,
    pub overall: OverallVerdict,
    pub thresholds: Thresholds,
}

impl Verdict {
    /// The verdict of a leg with these RMSEs and ranges of motion.
    pub fn of(rmse_deg: &PerJoint<f64>, range: &PerJoint<RangeOfMotion>) -> Verdict {
        let hip = joint(rmse_deg.hip, range.hip);
        let knee = joint(rmse_deg.knee, range.knee);
        Verdict {
            hip,
            knee,
            overall: OverallVerdict {
                grade: hip.grade.max(knee.grade),
            },
            thresholds: THRESHOLDS,
        }
    }

    /// One sentence: "Hip: poor, the device reaches 26 % of the recorded range (RMSE 13.0
    /// degrees). Knee: fair, ...".
    pub fn sentence(&self) -> String {
        let part = |name: &str, j: &JointVerdict| {
            let reach = match j.range_share {
                Some(share) => format!(
                    "the device moves it through {:.0} % of the recorded range",
                    100.0 * share
                ),
                None => "the recorded joint does not move".to_string(),
            };
            format!(
                "{name}: {}, {reach} (RMSE {:.1} degrees).",
                j.grade.word(),
                j.rmse_deg
            )
        };
        format!("{} {}", part("Hip", &self.hip), part("Knee", &self.knee))
    }
}

fn joint(rmse_deg: f64, range: RangeOfMotion) -> JointVerdict {
    let t = THRESHOLDS;
    let by_rmse = if rmse_deg <= t.good_rmse_deg {
        Grade::Good
    } else if rmse_deg <= t.fair_rmse_deg {
        Grade::Fair
    } else {
        Grade::Poor
    };
    // Under a tenth of a degree the recorded joint is still: a share would divide by noise.
    let range_share = (range.target > 0.1).then(|| range.predicted / range.target);
    let inside = |share: f64, [lo, hi]: [f64; 2]| (lo..=hi).contains(&share);
    let by_range = match range_share {
        Some(s) if inside(s, t.good_range_share) => Grade::Good,
        Some(s) if inside(s, t.fair_range_share) => Grade::Fair,
        Some(_) => Grade::Poor,
        None => Grade::Good,
    };
    JointVerdict {
        grade: by_rmse.max(by_range),
        rmse_deg,
        range_share,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn rom(target: f64, predicted: f64) -> RangeOfMotion {
        RangeOfMotion { target, predicted }
    }

    fn verdict(hip: (f64, f64, f64), knee: (f64, f64, f64)) -> Verdict {
        Verdict::of(
            &PerJoint {
                hip: hip.0,
                knee: knee.0,
            },
            &PerJoint {
                hip: rom(hip.1, hip.2),
                knee: rom(knee.1, knee.2),
            },
        )
    }

    #[test]
    fn the_demo_patients_hip_is_poor_and_the_sentence_says_why() {
        // DEMO-002's figures (issue 20): 26 % of the hip range, 13 degrees RMSE.
        let v = verdict((13.0, 40.0, 10.4), (8.0, 60.0, 42.0));
        assert_eq!(v.hip.grade, Grade::Poor);
        assert_eq!(v.knee.grade, Grade::Fair);
        assert_eq!(v.overall.grade, Grade::Poor);
        assert!((v.hip.range_share.unwrap() - 0.26).abs() < 1e-12);
        assert_eq!(
            v.sentence(),
            "Hip: poor, the device moves it through 26 % of the recorded range (RMSE 13.0 \
             degrees). Knee: fair, the device moves it through 70 % of the recorded range \
             (RMSE 8.0 degrees)."
        );
    }

    #[test]
    fn each_bound_belongs_to_the_better_grade() {
        let grade = |rmse, share| {
            verdict((rmse, 10.0, 10.0 * share), (0.0, 10.0, 10.0))
                .hip
                .grade
        };
        assert_eq!(grade(5.0, 1.0), Grade::Good);
        assert_eq!(grade(5.01, 1.0), Grade::Fair);
        assert_eq!(grade(10.0, 1.0), Grade::Fair);
        assert_eq!(grade(10.01, 1.0), Grade::Poor);
        assert_eq!(grade(0.0, 0.8), Grade::Good);
        assert_eq!(grade(0.0, 1.25), Grade::Good);
        assert_eq!(grade(0.0, 0.79), Grade::Fair);
        assert_eq!(grade(0.0, 2.0), Grade::Fair);
        assert_eq!(grade(0.0, 0.49), Grade::Poor);
        assert_eq!(grade(0.0, 2.01), Grade::Poor);
    }

    #[test]
    fn a_still_recorded_joint_has_no_share_and_is_graded_by_its_rmse() {
        let v = verdict((3.0, 0.0, 5.0), (12.0, 50.0, 50.0));
        assert_eq!(v.hip.range_share, None);
        assert_eq!(v.hip.grade, Grade::Good);
        assert_eq!(v.knee.grade, Grade::Poor);
        assert!(v.sentence().contains("the recorded joint does not move"));
    }

    proptest! {
        /// Worse figures never give a better grade, and the leg's grade is its worse joint's.
        #[test]
        fn grades_only_worsen_with_the_figures(
            rmse in 0.0f64..40.0, more in 0.0f64..10.0,
            share in 0.05f64..1.0, less in 0.0f64..0.9,
        ) {
            let a = verdict((rmse, 40.0, 40.0 * share), (1.0, 40.0, 40.0));
            let b = verdict((rmse + more, 40.0, 40.0 * share * (1.0 - less)), (1.0, 40.0, 40.0));
            prop_assert!(b.hip.grade >= a.hip.grade);
            prop_assert_eq!(a.overall.grade, a.hip.grade.max(a.knee.grade));
        }
    }
}
