//! The arguments `simulate` and `dynamics` share: the geometry (`--set NAME=VALUE` over the
//! reference design). Their `--side` is read by `Side`'s `FromStr`, as the API's.

use kinematics::mechanism::{Dimension, Geometry};

use super::CliError;

/// `--set NAME=VALUE`, repeatable, over the reference design.
#[derive(Debug, clap::Args)]
pub struct GeometryArgs {
    /// Override a dimension by its MECHANISM.md name, in mm: AB, BC, BD, EC, DG, DI, FG, FH, HI,
    /// HM, Ax, Ay, Ex, Ey. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    set: Vec<(Dimension, f64)>,
}

impl GeometryArgs {
    /// The reference design with every `--set` applied, in order; a bad value names its
    /// dimension.
    pub fn geometry(&self) -> Result<Geometry, CliError> {
        let mut geometry = Geometry::reference();
        for (dimension, value) in &self.set {
            geometry = geometry.with(*dimension, *value)?;
        }
        Ok(geometry)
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
