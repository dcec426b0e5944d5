//! `exofit simulate`: the model without the service, for engineers and automated checks. The
//! JSON is the library's [`Sweep`] (geometry, side, crank speed, samples) through serde.

use std::io::Write;

use kinematics::mechanism::{Dimension, Geometry, MAX_SWEEP_SAMPLES, Side, Sweep};

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Override a dimension by its MECHANISM.md name, in mm: AB, BC, BD, EC, DG, DI, FG, FH, HI,
    /// HM, Ax, Ay, Ex, Ey. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    set: Vec<(Dimension, f64)>,
    /// Number of equally spaced crank angles over the turn (sample k at 360 k / N degrees),
    /// 2 to 36000 (a 0.01-degree grid: one answer stays near 50 MB of JSON).
    #[arg(long, default_value_t = 360, value_parser = clap::value_parser!(u32).range(2..=MAX_SWEEP_SAMPLES as i64))]
    samples: u32,
    /// Crank speed in rad/s; negative is clockwise, the walking direction.
    #[arg(long, default_value_t = -2.0, allow_negative_numbers = true)]
    crank_speed: f64,
    /// Which leg: the right crank is half a turn from the left.
    #[arg(long, value_enum, default_value_t = SideArg::Left)]
    side: SideArg,
    /// json: the geometry and every sample with its joints and dyads; csv: one row of scalars
    /// per sample.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    format: Format,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Format {
    Json,
    Csv,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SideArg {
    Left,
    Right,
}

impl From<SideArg> for Side {
    fn from(s: SideArg) -> Side {
        match s {
            SideArg::Left => Side::Left,
            SideArg::Right => Side::Right,
        }
    }
}

fn parse_setting(s: &str) -> Result<(Dimension, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let dimension: Dimension = name.parse().map_err(|e| format!("{e}"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("{dimension}: {value:?} is not a number (mm)"))?;
    Ok((dimension, value))
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut geometry = Geometry::reference();
    for (dimension, value) in &args.set {
        geometry = geometry.with(*dimension, *value)?;
    }
    let sweep = geometry.sweep(args.side.into(), args.samples as usize, args.crank_speed)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match args.format {
        Format::Json => {
            serde_json::to_writer_pretty(&mut out, &sweep)?;
            writeln!(out)?;
        }
        Format::Csv => write_csv(&mut out, &sweep)?,
    }
    out.flush()?;
    Ok(())
}

fn write_csv(out: &mut impl Write, sweep: &Sweep) -> std::io::Result<()> {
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
