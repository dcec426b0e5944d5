//! Gait recordings and cycle analysis (issue 3).
