//! Shared by the gait tests and the benchmark: the Winter (2009) recording (CC BY 4.0, see
//! tests/fixtures/recordings/winter2009/README.md), and longer recordings built from its curves
//! with known heel strikes.

#![allow(dead_code)]

use std::path::PathBuf;

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/recordings")
        .join(name)
}

pub fn read_fixture(name: &str) -> Vec<u8> {
    let path = fixture(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Winter's filtered hip and knee flexion (degrees), frames 1..=106 at 1/0.0143 s... as rows
/// (time, hip, knee).
pub fn winter_rows() -> Vec<(f64, f64, f64)> {
    let text = String::from_utf8(read_fixture("winter2009/sagittal_angles.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (f[1], f[4], f[5])
        })
        .collect()
}

/// Frame 28 (index 27) is Winter's right heel contact; the stride is 69 frames.
pub const WINTER_HEEL_STRIKE_INDEX: usize = 27;
pub const WINTER_STRIDE_FRAMES: usize = 69;

/// One joint's Winter cycle as a periodic function of the phase (0 = heel strike), a Fourier
/// series of the 69 samples from heel strike to the next, truncated to 15 harmonics.
pub struct PeriodicCurve {
    mean: f64,
    harmonics: Vec<(f64, f64)>,
}

impl PeriodicCurve {
    pub fn from_samples(samples: &[f64], harmonics: usize) -> PeriodicCurve {
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let harmonics = (1..=harmonics)
            .map(|k| {
                let (mut a, mut b) = (0.0, 0.0);
                for (j, v) in samples.iter().enumerate() {
                    let w = std::f64::consts::TAU * k as f64 * j as f64 / n;
                    a += v * w.cos();
                    b += v * w.sin();
                }
                (2.0 * a / n, 2.0 * b / n)
            })
            .collect();
        PeriodicCurve { mean, harmonics }
    }

    pub fn at(&self, phase: f64) -> f64 {
        let mut v = self.mean;
        for (k, (a, b)) in self.harmonics.iter().enumerate() {
            let w = std::f64::consts::TAU * (k + 1) as f64 * phase;
            v += a * w.cos() + b * w.sin();
        }
        v
    }

    pub fn mean(&self) -> f64 {
        self.mean
    }
}

/// Winter's hip and knee cycles, phase 0 at heel contact.
pub fn winter_curves() -> (PeriodicCurve, PeriodicCurve) {
    let rows = winter_rows();
    let cycle = &rows[WINTER_HEEL_STRIKE_INDEX..WINTER_HEEL_STRIKE_INDEX + WINTER_STRIDE_FRAMES];
    let hip: Vec<f64> = cycle.iter().map(|r| r.1).collect();
    let knee: Vec<f64> = cycle.iter().map(|r| r.2).collect();
    (
        PeriodicCurve::from_samples(&hip, 15),
        PeriodicCurve::from_samples(&knee, 15),
    )
}

/// A small deterministic generator (SplitMix64), so the tests need no random crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// How a synthetic recording varies from Winter's stride.
#[derive(Debug, Clone, Copy)]
pub struct Variation {
    pub rate_hz: f64,
    pub duration_s: f64,
    /// Mean stride time; cadence = 120 / stride.
    pub stride_s: f64,
    /// Stride-to-stride variability (fraction, standard deviation).
    pub stride_jitter: f64,
    /// Amplitude scale, and its slow variation (fraction).
    pub amplitude: f64,
    pub amplitude_wobble: f64,
    /// Gaussian sensor noise, degrees.
    pub noise_deg: f64,
    /// Slow drift: a sinusoid of this amplitude (degrees, 40 s period) plus a linear trend
    /// (degrees per minute).
    pub drift_deg: f64,
    pub trend_deg_per_min: f64,
    /// Stance as a fraction of the cycle (Winter's is about 0.6): the curve is warped in
    /// time so toe-off moves there, changing its shape, not just its speed.
    pub stance_fraction: f64,
}

/// Real phase -> Winter phase, moving Winter's toe-off (0.6) to `stance`.
fn warp(phase: f64, stance: f64) -> f64 {
    if phase < stance {
        0.6 * phase / stance
    } else {
        0.6 + 0.4 * (phase - stance) / (1.0 - stance)
    }
}

pub struct Synthetic {
    pub times: Vec<f64>,
    pub hip_left: Vec<f64>,
    pub knee_left: Vec<f64>,
    pub hip_right: Vec<f64>,
    pub knee_right: Vec<f64>,
    /// Every heel strike of each side, including those before the first sample.
    pub strikes_left: Vec<f64>,
    pub strikes_right: Vec<f64>,
}

/// Both legs walking Winter's stride with the given variation; the right leg half a stride
/// behind the left. Heel strikes are known exactly.
pub fn synthetic(v: Variation, seed: u64) -> Synthetic {
    let (hip, knee) = winter_curves();
    let mut rng = Rng::new(seed);
    // Left heel strikes: start up to a stride before t = 0, so the recording begins mid-cycle.
    let mut strikes_left = vec![-rng.range(0.0, v.stride_s)];
    while *strikes_left.last().unwrap() < v.duration_s + 2.0 * v.stride_s {
        let stride = v.stride_s * (1.0 + v.stride_jitter * rng.normal()).clamp(0.7, 1.3);
        strikes_left.push(strikes_left.last().unwrap() + stride);
    }
    let strikes_right: Vec<f64> = strikes_left
        .windows(2)
        .map(|w| 0.5 * (w[0] + w[1]))
        .collect();
    let samples = (v.duration_s * v.rate_hz).round() as usize;
    let times: Vec<f64> = (0..samples).map(|i| i as f64 / v.rate_hz).collect();
    let drift_phase = rng.range(0.0, std::f64::consts::TAU);
    let wobble_phase = rng.range(0.0, std::f64::consts::TAU);
    let series = |strikes: &[f64], curve: &PeriodicCurve, rng: &mut Rng| -> Vec<f64> {
        let mut k = 0;
        times
            .iter()
            .map(|&t| {
                while strikes[k + 1] <= t {
                    k += 1;
                }
                let phase = warp(
                    (t - strikes[k]) / (strikes[k + 1] - strikes[k]),
                    v.stance_fraction,
                );
                let amplitude = v.amplitude
                    * (1.0
                        + v.amplitude_wobble
                            * (std::f64::consts::TAU * t / 23.0 + wobble_phase).sin());
                let drift = v.drift_deg * (std::f64::consts::TAU * t / 40.0 + drift_phase).sin()
                    + v.trend_deg_per_min * t / 60.0;
                curve.mean()
                    + amplitude * (curve.at(phase) - curve.mean())
                    + drift
                    + v.noise_deg * rng.normal()
            })
            .collect()
    };
    let hip_left = series(&strikes_left, &hip, &mut rng);
    let knee_left = series(&strikes_left, &knee, &mut rng);
    let hip_right = series(&strikes_right, &hip, &mut rng);
    let knee_right = series(&strikes_right, &knee, &mut rng);
    Synthetic {
        times,
        hip_left,
        knee_left,
        hip_right,
        knee_right,
        strikes_left,
        strikes_right,
    }
}

/// The recording as a CSV goniometer export with a time column.
pub fn to_csv(s: &Synthetic) -> String {
    let mut out = String::from("time,L Hip (deg),L Knee (deg),R Hip (deg),R Knee (deg)\n");
    for i in 0..s.times.len() {
        out.push_str(&format!(
            "{:.4},{:.3},{:.3},{:.3},{:.3}\n",
            s.times[i], s.hip_left[i], s.knee_left[i], s.hip_right[i], s.knee_right[i]
        ));
    }
    out
}

/// Both legs walking Winter's stride with noise and drift, as the benchmarks and the service's
/// load test use it; `trend_deg_per_min` of linear drift (none for hours-long recordings, whose
/// angles it would carry beyond 180 degrees).
pub fn walk(rate_hz: f64, duration_s: f64, trend_deg_per_min: f64) -> Synthetic {
    let variation = Variation {
        rate_hz,
        duration_s,
        stride_s: 1.1,
        stride_jitter: 0.03,
        amplitude: 1.0,
        amplitude_wobble: 0.1,
        noise_deg: 0.5,
        drift_deg: 2.0,
        trend_deg_per_min,
        stance_fraction: 0.6,
    };
    synthetic(variation, 1)
}
