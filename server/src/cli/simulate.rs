//! `exofit simulate`: the model without the service, for engineers and automated checks. The
//! JSON is the library's [`Sweep`] (geometry, side, crank speed, samples) through serde.

use std::io::Write;

use exofit::service::sweep;
use kinematics::mechanism::{MAX_SWEEP_SAMPLES, Side, Sweep};

use super::CliError;
use super::geometry_args::GeometryArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    geometry: GeometryArgs,
    /// Number of equally spaced crank angles over the turn (sample k at 360 k / N degrees),
    /// 2 to 36000 (a 0.01-degree grid: one answer stays near 50 MB of JSON).
    #[arg(long, default_value_t = sweep::SAMPLES, value_parser = clap::value_parser!(u32).range(2..=MAX_SWEEP_SAMPLES as i64))]
    samples: u32,
    /// Crank speed in rad/s; negative is clockwise, the walking direction.
    #[arg(long, default_value_t = sweep::CRANK_SPEED, allow_negative_numbers = true)]
    crank_speed: f64,
    /// Which leg: the right crank is half a turn from the left.
    #[arg(long, value_name = "SIDE", default_value = sweep::SIDE_NAME)]
    side: Side,
    /// json: the geometry and every sample with its joints and dyads; csv: one row of scalars
    /// per sample.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    format: Format,
}

/// How `simulate` and `dynamics` print: the library's answer as JSON, or a row per sample.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

impl Format {
    /// Prints `answer` on standard output: pretty JSON, or the rows `csv` writes.
    pub fn print<T: serde::Serialize>(
        self,
        answer: &T,
        csv: impl FnOnce(&mut dyn Write, &T) -> std::io::Result<()>,
    ) -> Result<(), CliError> {
        let stdout = std::io::stdout();
        let mut out = std::io::BufWriter::new(stdout.lock());
        match self {
            Format::Json => {
                serde_json::to_writer_pretty(&mut out, answer)?;
                writeln!(out)?;
            }
            Format::Csv => csv(&mut out, answer)?,
        }
        out.flush()?;
        Ok(())
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    let geometry = args.geometry.geometry()?;
    let sweep = geometry.sweep(args.side, args.samples as usize, args.crank_speed)?;
    args.format.print(&sweep, write_csv)
}

fn write_csv(out: &mut dyn Write, sweep: &Sweep) -> std::io::Result<()> {
    writeln!(
        out,
        "crank_deg,hip_flexion_deg,knee_flexion_deg,hip_rate_deg_s,knee_rate_deg_s,\
         hip_accel_deg_s2,knee_accel_deg_s2,foot_x_mm,foot_y_mm,min_transmission_deg,min_margin_mm"
    )?;
    for s in &sweep.samples {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            s.crank_deg,
            s.hip_flexion_deg,
            s.knee_flexion_deg,
            s.hip_rate_deg_s,
            s.knee_rate_deg_s,
            s.hip_accel_deg_s2,
            s.knee_accel_deg_s2,
            s.joints.m.x,
            s.joints.m.y,
            s.min_transmission_deg,
            s.min_margin_mm
        )?;
    }
    Ok(())
}
