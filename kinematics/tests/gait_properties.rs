//! Properties: time normalisation reproduces a periodic signal from its samples; no input
//! makes an importer (or the analysis after it) panic.

mod gait_support;

use kinematics::gait::{self, AnalysisOptions, Format, ImportOptions, normalise_cycle};
use proptest::prelude::*;

/// A periodic signal: a mean plus up to four harmonics.
#[derive(Debug, Clone)]
struct Periodic {
    mean: f64,
    harmonics: Vec<(f64, f64)>,
    period_s: f64,
}

impl Periodic {
    fn at(&self, t: f64) -> f64 {
        let mut v = self.mean;
        for (k, (a, b)) in self.harmonics.iter().enumerate() {
            let w = std::f64::consts::TAU * (k + 1) as f64 * t / self.period_s;
            v += a * w.cos() + b * w.sin();
        }
        v
    }

    /// Bound on |f''|: the largest error of linear interpolation is h^2 / 8 times it.
    fn curvature_bound(&self) -> f64 {
        self.harmonics
            .iter()
            .enumerate()
            .map(|(k, (a, b))| {
                let w = std::f64::consts::TAU * (k + 1) as f64 / self.period_s;
                (a.abs() + b.abs()) * w * w
            })
            .sum()
    }
}

fn periodic() -> impl Strategy<Value = Periodic> {
    (
        -20.0..40.0f64,
        prop::collection::vec((-30.0..30.0f64, -30.0..30.0f64), 1..=4),
        0.5..2.0f64,
    )
        .prop_map(|(mean, harmonics, period_s)| Periodic {
            mean,
            harmonics,
            period_s,
        })
}

proptest! {
    #[test]
    fn normalising_a_resampled_periodic_signal_reproduces_it(
        signal in periodic(),
        rate_hz in 60.0..1000.0f64,
        start_fraction in 0.0..1.0f64,
    ) {
        let samples = (3.0 * signal.period_s * rate_hz) as usize;
        let times: Vec<f64> = (0..samples).map(|i| i as f64 / rate_hz).collect();
        let values: Vec<f64> = times.iter().map(|&t| signal.at(t)).collect();
        let start = start_fraction * signal.period_s;
        let curve = normalise_cycle(&times, &values, start, start + signal.period_s).unwrap();
        let h = 1.0 / rate_hz;
        let tolerance = h * h / 8.0 * signal.curvature_bound() + 1e-9;
        for (k, v) in curve.iter().enumerate() {
            let want = signal.at(start + signal.period_s * k as f64 / 100.0);
            prop_assert!((v - want).abs() <= tolerance, "point {}: {} vs {} (tol {})", k, v, want, tolerance);
        }
        // Periodic: the cycle ends where it starts.
        prop_assert!((curve[0] - curve[100]).abs() <= 2.0 * tolerance);
    }

    #[test]
    fn importers_never_panic_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        for format in [Format::Auto, Format::Csv, Format::Mot, Format::C3d] {
            import_and_analyse(&bytes, format);
        }
    }

    #[test]
    fn importers_never_panic_on_text_that_looks_like_a_table(
        text in "([0-9a-zA-Z.,;:=()\\-]{0,12}[\t ;,]{1,2}){0,6}[0-9a-z.,\\-]{0,8}(\n[0-9.,;\t \\-eNaif]{0,40}){0,40}"
    ) {
        for format in [Format::Csv, Format::Mot] {
            import_and_analyse(text.as_bytes(), format);
            import_and_analyse(format!("endheader\n{text}").as_bytes(), format);
        }
    }

    #[test]
    fn the_c3d_reader_never_panics_on_a_damaged_file(
        damage in prop::collection::vec((0usize..5000, any::<u8>()), 1..12),
        cut in 0usize..5000,
    ) {
        let mut bytes = gait_support::read_fixture("rejected/nan_in_c3d.c3d");
        for (at, value) in damage {
            let at = at % bytes.len();
            bytes[at] = value;
        }
        bytes.truncate(cut.max(1));
        import_and_analyse(&bytes, Format::C3d);
    }
}

/// Import, and when that succeeds analyse: either may fail, neither may panic.
fn import_and_analyse(bytes: &[u8], format: Format) {
    let options = ImportOptions {
        format,
        sample_rate_hz: Some(100.0),
        ..ImportOptions::default()
    };
    if let Ok(recording) = gait::import(bytes, &options) {
        let _ = gait::analyze(&recording, &AnalysisOptions::default());
    }
}

#[test]
fn a_damaged_c3d_with_a_valid_structure_still_imports() {
    // The undamaged fixture is only refused for its NaN: the reader got that far.
    let bytes = gait_support::read_fixture("rejected/nan_in_c3d.c3d");
    let err = gait::import(&bytes, &ImportOptions::default()).unwrap_err();
    assert!(err.to_string().contains("RKneeAngles"), "{err}");
}
