//! Prints a synthetic walk of both legs as CSV (time, then hip and knee flexion of each leg in
//! degrees), built from Winter's (2009) stride with jitter, noise and drift, exactly as the
//! gait benchmark makes it. The service's load benchmark (tests/load/run) uploads it:
//!
//!     cargo run --release -p kinematics --example synthetic_walk -- 600 1000 > walk.csv
//!
//! (600 s at 1000 Hz: 600,000 rows, about 24 MB).

#[path = "../tests/gait_support/mod.rs"]
mod gait_support;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut number = |name: &str, default: f64| match args.next() {
        None => default,
        Some(text) => match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => v,
            _ => {
                eprintln!("synthetic_walk: {name} must be a positive number, got {text:?}");
                std::process::exit(2);
            }
        },
    };
    let duration_s = number("DURATION_S", 600.0);
    let rate_hz = number("RATE_HZ", 1000.0);
    let walk = gait_support::walk(rate_hz, duration_s, 0.5);
    print!("{}", gait_support::to_csv(&walk));
}
