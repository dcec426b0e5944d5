//! The ten revolute joints as the dynamics names them, and per-joint values (a force vector, or a
//! number such as the largest force over a turn) serialised as an object keyed by joint name.

use serde::{Deserialize, Serialize};

use crate::mechanism::Point;

/// A joint of DYNAMICS.md's table; D, where three links meet, is two joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub enum Joint {
    A,
    B,
    C,
    E,
    #[serde(rename = "D_DG")]
    DDg,
    #[serde(rename = "D_DI")]
    DDi,
    G,
    F,
    H,
    I,
}

impl Joint {
    /// In the order of DYNAMICS.md's table.
    pub const ALL: [Joint; 10] = [
        Joint::A,
        Joint::B,
        Joint::C,
        Joint::E,
        Joint::DDg,
        Joint::DDi,
        Joint::G,
        Joint::F,
        Joint::H,
        Joint::I,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Joint::A => "A",
            Joint::B => "B",
            Joint::C => "C",
            Joint::E => "E",
            Joint::DDg => "D_DG",
            Joint::DDi => "D_DI",
            Joint::G => "G",
            Joint::F => "F",
            Joint::H => "H",
            Joint::I => "I",
        }
    }

    /// The two parts the joint connects, (from, on): its force is the one `from` exerts on `on`.
    pub fn between(self) -> (&'static str, &'static str) {
        match self {
            Joint::A => ("frame", "crank"),
            Joint::B => ("crank", "coupler"),
            Joint::C => ("coupler", "rocker"),
            Joint::E => ("frame", "rocker"),
            Joint::DDg => ("coupler", "bar DG"),
            Joint::DDi => ("coupler", "bar DI"),
            Joint::G => ("bar DG", "femur"),
            Joint::F => ("frame", "femur"),
            Joint::H => ("femur", "tibia"),
            Joint::I => ("bar DI", "tibia"),
        }
    }
}

/// One value per joint, serialised as `{"A": .., "B": .., .., "D_DG": .., ..}`.
macro_rules! per_joint {
    ($(#[$meta:meta])* $name:ident, $t:ty) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
        #[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
        pub struct $name {
            #[serde(rename = "A")]
            pub a: $t,
            #[serde(rename = "B")]
            pub b: $t,
            #[serde(rename = "C")]
            pub c: $t,
            #[serde(rename = "E")]
            pub e: $t,
            #[serde(rename = "D_DG")]
            pub d_dg: $t,
            #[serde(rename = "D_DI")]
            pub d_di: $t,
            #[serde(rename = "G")]
            pub g: $t,
            #[serde(rename = "F")]
            pub f: $t,
            #[serde(rename = "H")]
            pub h: $t,
            #[serde(rename = "I")]
            pub i: $t,
        }

        impl $name {
            pub fn get(&self, joint: Joint) -> $t {
                match joint {
                    Joint::A => self.a,
                    Joint::B => self.b,
                    Joint::C => self.c,
                    Joint::E => self.e,
                    Joint::DDg => self.d_dg,
                    Joint::DDi => self.d_di,
                    Joint::G => self.g,
                    Joint::F => self.f,
                    Joint::H => self.h,
                    Joint::I => self.i,
                }
            }

            pub fn get_mut(&mut self, joint: Joint) -> &mut $t {
                match joint {
                    Joint::A => &mut self.a,
                    Joint::B => &mut self.b,
                    Joint::C => &mut self.c,
                    Joint::E => &mut self.e,
                    Joint::DDg => &mut self.d_dg,
                    Joint::DDi => &mut self.d_di,
                    Joint::G => &mut self.g,
                    Joint::F => &mut self.f,
                    Joint::H => &mut self.h,
                    Joint::I => &mut self.i,
                }
            }
        }
    };
}

per_joint!(
    /// The reaction force at every joint, N, `[x, y]`: the force the joint's first part exerts
    /// on its second (A: frame on crank, B: crank on coupler, C: coupler on rocker, E: frame on
    /// rocker, D_DG and D_DI: coupler on bar DG and on bar DI, G: bar DG on femur, F: frame on
    /// femur, H: femur on tibia, I: bar DI on tibia).
    JointForces,
    Point
);

per_joint!(
    /// A number per joint: the largest force magnitude over a turn (N), or the motor angle where
    /// it occurs (degrees).
    JointValues,
    f64
);
