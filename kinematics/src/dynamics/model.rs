//! What moves and how heavy it is: the masses of DYNAMICS.md (steel bars, Winter's thigh, shank
//! and foot), validated once and reduced, per geometry, to one rigid body per link.

use serde::{Deserialize, Serialize};

use super::DynamicsError;
use crate::mechanism::Geometry;

/// One segment of the patient's leg, as a share of the body mass and of its link (Winter 2009,
/// Table 4.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Share of the body mass, 0..1.
    pub mass_fraction: f64,
    /// Centre of mass from the link's proximal joint (F for the thigh, H for the shank), as a
    /// share of the link's length, 0..1.
    pub com_fraction: f64,
    /// Radius of gyration about the centre of mass, as a share of the link's length, 0..1.
    pub gyration_fraction: f64,
}

/// The mass model of DYNAMICS.md, with gravity; a field left out takes the specification's
/// value. Switching gravity or the bars off isolates what the power scales with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(default, deny_unknown_fields)]
pub struct DynamicsModel {
    /// Mass of the device's bars per mm of length, kg/mm: 7850 kg/m³ x 20 mm x 6 mm = 9.42e-4.
    pub bar_kg_per_mm: f64,
    /// Gravity along -y, m/s².
    pub gravity_m_s2: f64,
    /// On the femur link (7), measured from F along FH.
    pub thigh: Segment,
    /// On the tibia link (6), measured from H along HM.
    pub shank: Segment,
    /// Share of the body mass carried as a point mass at the foot point M.
    pub foot_mass_fraction: f64,
}

impl Default for DynamicsModel {
    fn default() -> Self {
        DynamicsModel {
            bar_kg_per_mm: 7850.0 * 0.020 * 0.006 * 1e-3,
            gravity_m_s2: 9.81,
            thigh: Segment {
                mass_fraction: 0.100,
                com_fraction: 0.433,
                gyration_fraction: 0.323,
            },
            shank: Segment {
                mass_fraction: 0.0465,
                com_fraction: 0.433,
                gyration_fraction: 0.302,
            },
            foot_mass_fraction: 0.0145,
        }
    }
}

/// No patient weighs half a tonne; the bound keeps every force finite.
pub const MAX_BODY_MASS_KG: f64 = 500.0;

/// A bar of 1 kg per mm is a solid steel beam 35 cm across: far beyond any device.
const MAX_BAR_KG_PER_MM: f64 = 1.0;

/// Ten times Earth's gravity in either direction.
const MAX_GRAVITY_M_S2: f64 = 100.0;

impl DynamicsModel {
    /// Every figure finite and in its physical range, or the first that is not, named by its
    /// field path (`thigh.mass_fraction`).
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let fields = [
            ("bar_kg_per_mm", self.bar_kg_per_mm, 0.0, MAX_BAR_KG_PER_MM),
            (
                "gravity_m_s2",
                self.gravity_m_s2,
                -MAX_GRAVITY_M_S2,
                MAX_GRAVITY_M_S2,
            ),
            ("foot_mass_fraction", self.foot_mass_fraction, 0.0, 1.0),
            ("thigh.mass_fraction", self.thigh.mass_fraction, 0.0, 1.0),
            ("thigh.com_fraction", self.thigh.com_fraction, 0.0, 1.0),
            (
                "thigh.gyration_fraction",
                self.thigh.gyration_fraction,
                0.0,
                1.0,
            ),
            ("shank.mass_fraction", self.shank.mass_fraction, 0.0, 1.0),
            ("shank.com_fraction", self.shank.com_fraction, 0.0, 1.0),
            (
                "shank.gyration_fraction",
                self.shank.gyration_fraction,
                0.0,
                1.0,
            ),
        ];
        for (path, value, min, max) in fields {
            if !(value.is_finite() && value >= min && value <= max) {
                return Err(DynamicsError::InvalidModel {
                    field: path.to_string(),
                    value,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }
}

/// The seven moving links of MECHANISM.md, numbered as there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Link {
    /// 1: A to B, driven by the motor.
    Crank,
    /// 2: E to C.
    Rocker,
    /// 3: B to D through C.
    Coupler,
    /// 4: D to G.
    BarDg,
    /// 5: D to I.
    BarDi,
    /// 6: H to M through I, with the shank and the foot.
    Tibia,
    /// 7: F to H through G, with the thigh.
    Femur,
}

impl Link {
    pub const ALL: [Link; 7] = [
        Link::Crank,
        Link::Rocker,
        Link::Coupler,
        Link::BarDg,
        Link::BarDi,
        Link::Tibia,
        Link::Femur,
    ];
}

/// One link as a single rigid body on the line of its two reference points P -> Q (A->B, E->C,
/// B->C, D->G, D->I, H->M, F->H): every mass of DYNAMICS.md lies on that line, so the link's
/// centre of mass is a fixed fraction of P->Q and its kinematics is affine in those of P and Q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    pub mass_kg: f64,
    /// Centre of mass at P + com (Q - P).
    pub com: f64,
    /// Moment of inertia about the centre of mass, kg m².
    pub inertia: f64,
    /// 1 / |PQ|², m⁻²: turns the cross products of P->Q and its derivatives into angular rates.
    pub inv_len2: f64,
}

/// A piece of mass on a link: kg, fraction of P->Q, inertia about its own centre (kg m²).
struct Piece(f64, f64, f64);

impl Body {
    /// The pieces combined: total mass, mass-weighted centre, and the parallel-axis sum of their
    /// inertias about it. A massless link has no centre; its midpoint is as good as any.
    fn of(len_m: f64, pieces: &[Piece]) -> Body {
        let mass: f64 = pieces.iter().map(|p| p.0).sum();
        let com = if mass > 0.0 {
            pieces.iter().map(|p| p.0 * p.1).sum::<f64>() / mass
        } else {
            0.5
        };
        let inertia = pieces
            .iter()
            .map(|p| p.2 + p.0 * ((p.1 - com) * len_m).powi(2))
            .sum();
        Body {
            mass_kg: mass,
            com,
            inertia,
            inv_len2: 1.0 / (len_m * len_m),
        }
    }
}

/// The seven links' bodies for one geometry and patient, in [`Link::ALL`] order.
pub(crate) fn bodies(g: &Geometry, body_mass_kg: f64, model: &DynamicsModel) -> [Body; 7] {
    let mm = 1e-3;
    // A uniform bar from fraction `from` of P->Q, `len_mm` long: mass, centre, m L² / 12.
    let bar = |len_mm: f64, link_mm: f64, from: f64| {
        let m = model.bar_kg_per_mm * len_mm;
        Piece(
            m,
            from + 0.5 * len_mm / link_mm,
            m * (len_mm * mm).powi(2) / 12.0,
        )
    };
    let segment = |s: &Segment, link_mm: f64| {
        let m = s.mass_fraction * body_mass_kg;
        Piece(
            m,
            s.com_fraction,
            m * (s.gyration_fraction * link_mm * mm).powi(2),
        )
    };
    let simple = |len_mm: f64| Body::of(len_mm * mm, &[bar(len_mm, len_mm, 0.0)]);
    let (fh, hm) = (g.fh(), g.hm());
    [
        simple(g.ab()),
        simple(g.ec()),
        // The coupler's bar runs B to D; its reference line is B->C, of length BC.
        Body::of(g.bc() * mm, &[bar(g.bd(), g.bc(), 0.0)]),
        simple(g.dg()),
        simple(g.di()),
        Body::of(
            hm * mm,
            &[
                bar(hm, hm, 0.0),
                segment(&model.shank, hm),
                Piece(model.foot_mass_fraction * body_mass_kg, 1.0, 0.0),
            ],
        ),
        Body::of(fh * mm, &[bar(fh, fh, 0.0), segment(&model.thigh, fh)]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_specification() {
        let m = DynamicsModel::default();
        assert!((m.bar_kg_per_mm - 9.42e-4).abs() < 1e-15);
        assert!(m.validate().is_ok());
    }

    #[test]
    fn a_link_combines_its_pieces_about_their_common_centre() {
        let g = Geometry::reference();
        let b = bodies(&g, 75.0, &DynamicsModel::default());
        let femur = b[6];
        let (bar, thigh) = (9.42e-4 * 450.0, 7.5);
        assert!((femur.mass_kg - (bar + thigh)).abs() < 1e-12);
        let com = (bar * 0.5 + thigh * 0.433) / (bar + thigh);
        assert!((femur.com - com).abs() < 1e-12);
        let l = 0.45;
        let inertia = bar * l * l / 12.0
            + bar * ((0.5 - com) * l).powi(2)
            + thigh * (0.323 * l).powi(2)
            + thigh * ((0.433 - com) * l).powi(2);
        assert!((femur.inertia - inertia).abs() < 1e-12);
        // The coupler's bar centre is BD / 2 from B, beyond C.
        assert!((b[2].com - 41.0 / 45.0).abs() < 1e-12);
    }

    #[test]
    fn a_field_out_of_range_is_named() {
        let mut m = DynamicsModel::default();
        m.shank.com_fraction = 1.5;
        match m.validate() {
            Err(DynamicsError::InvalidModel { field, .. }) => {
                assert_eq!(field, "shank.com_fraction")
            }
            other => panic!("{other:?}"),
        }
        m = DynamicsModel {
            gravity_m_s2: f64::NAN,
            ..DynamicsModel::default()
        };
        assert!(m.validate().is_err());
    }
}
