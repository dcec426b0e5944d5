//! `exofit dynamics`: motor power, drive torque and joint reaction forces over a crank turn
//! (DYNAMICS.md), for a geometry given as `simulate` takes it and a patient's body mass. The
//! JSON is the library's [`Dynamics`] through serde, its `note` saying the figures are for an
//! unloaded leg; the CSV says so in its first line, a `#` comment.

use std::io::Write;

use exofit::service::sweep;
use kinematics::dynamics::{CrankAngles, Dynamics, DynamicsLoad, Joint, UNLOADED_LEG_NOTE};
use kinematics::mechanism::{MAX_SWEEP_SAMPLES, Side};

use super::CliError;
use super::geometry_args::GeometryArgs;
use super::simulate::Format;

/// What `--help` says after the options: the model's scope, in the same words as the output.
const AFTER_HELP: &str = "Unloaded leg: the figures are for the device moving the patient's leg with \
    no ground contact (full body-weight support or the leg lifted); stance loads are not included.";

#[derive(Debug, clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    #[command(flatten)]
    geometry: GeometryArgs,
    /// The patient's body mass, kg (0 to 500; 0 is the device alone): the thigh, shank and foot
    /// follow Winter's tables.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    mass_kg: f64,
    /// Number of equally spaced crank angles over the turn (sample k at 360 k / N degrees),
    /// 2 to 36000.
    #[arg(long, default_value_t = sweep::SAMPLES, value_parser = clap::value_parser!(u32).range(2..=MAX_SWEEP_SAMPLES as i64))]
    samples: u32,
    /// Crank speed in rad/s, not 0; negative is clockwise, the walking direction.
    #[arg(long, default_value_t = sweep::CRANK_SPEED, allow_negative_numbers = true)]
    crank_speed: f64,
    /// Which leg: the right crank is half a turn from the left (the other leg is on the same
    /// motor, with the same setting).
    #[arg(long, value_name = "SIDE", default_value = sweep::SIDE_NAME)]
    side: Side,
    /// json: every sample (power, drive torques, joint forces) and the summary of the turn;
    /// csv: one row per sample, after a `#` line saying the leg is unloaded.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    format: Format,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let geometry = args.geometry.geometry()?;
    let load = DynamicsLoad::new(args.mass_kg, args.crank_speed);
    let turn = CrankAngles::Turn {
        samples: args.samples as usize,
    };
    let dynamics = geometry.dynamics(args.side, &load, &turn)?;
    args.format.print(&dynamics, write_csv)
}

/// A `#` line with the model's scope, the header, then a row per sample: the scalars, then
/// each joint's force as `A_x_n,A_y_n,...` in DYNAMICS.md's order.
fn write_csv(out: &mut dyn Write, dynamics: &Dynamics) -> std::io::Result<()> {
    writeln!(out, "# {UNLOADED_LEG_NOTE}")?;
    write!(
        out,
        "crank_deg,power_w,drive_torque_nm,motor_torque_nm,both_legs_power_w,both_legs_drive_torque_nm"
    )?;
    for joint in Joint::ALL {
        let name = joint.name();
        write!(out, ",{name}_x_n,{name}_y_n")?;
    }
    writeln!(out)?;
    for s in &dynamics.samples {
        write!(
            out,
            "{},{},{},{},{},{}",
            s.crank_deg,
            s.power_w,
            s.drive_torque_nm,
            s.motor_torque_nm,
            s.both_legs_power_w,
            s.both_legs_drive_torque_nm
        )?;
        for joint in Joint::ALL {
            let f = s.joint_forces_n.get(joint);
            write!(out, ",{},{}", f.x, f.y)?;
        }
        writeln!(out)?;
    }
    Ok(())
}
