//! MECHANISM.md's reference table, reproduced to 1e-3 mm and 1e-3 degree (rates to the table's
//! two decimals), and its whole-turn extremes.

use kinematics::mechanism::{Geometry, Point, Side};

struct Row {
    crank_deg: f64,
    joints: [(f64, f64); 7],
    hip: f64,
    knee: f64,
    hip_rate: f64,
    knee_rate: f64,
}

#[rustfmt::skip]
const TABLE: [Row; 6] = [
    Row { crank_deg: 0.0, joints: [(194.770, -247.360), (155.140, -268.677), (122.555, -286.205), (-26.984, -85.860), (-134.919, -429.298), (-45.027, -549.379), (128.765, -781.535)], hip: 17.447, knee: 54.265, hip_rate: 11.33, knee_rate: 19.10 },
    Row { crank_deg: 60.0, joints: [(188.520, -236.535), (156.127, -267.771), (129.493, -293.454), (-14.197, -88.873), (-70.985, -444.366), (-0.813, -576.940), (134.853, -833.250)], hip: 9.076, knee: 36.969, hip_rate: 18.64, knee_rate: 44.11 },
    Row { crank_deg: 120.0, joints: [(176.020, -236.535), (149.742, -273.065), (128.136, -303.101), (-2.526, -89.965), (-12.631, -449.823), (20.788, -596.053), (85.397, -878.764)], hip: 1.608, knee: 14.481, hip_rate: 4.81, knee_rate: 27.66 },
    Row { crank_deg: 180.0, joints: [(169.770, -247.360), (138.529, -279.748), (112.842, -306.378), (-11.170, -89.304), (-55.850, -446.521), (-15.182, -590.903), (63.444, -870.041)], hip: 7.129, knee: 22.860, hip_rate: -21.77, knee_rate: -46.95 },
    Row { crank_deg: 240.0, joints: [(176.020, -258.185), (136.931, -280.481), (104.792, -298.812), (-26.443, -86.028), (-132.217, -430.138), (-61.827, -562.597), (74.260, -818.683)], hip: 17.087, knee: 45.073, hip_rate: -12.68, knee_rate: -32.24 },
    Row { crank_deg: 300.0, joints: [(188.520, -258.185), (146.817, -275.094), (112.529, -288.996), (-31.178, -84.427), (-155.888, -422.136), (-67.841, -543.576), (102.384, -778.360)], hip: 20.268, knee: 56.212, hip_rate: -0.28, knee_rate: -10.25 },
];

/// The table rounds to three decimals, so a correct value is within half a unit of the last
/// digit; 1e-3 is the tolerance.
const TOL: f64 = 1e-3;

fn close(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: got {got:.6}, table says {want}"
    );
}

#[test]
fn every_joint_and_angle_of_the_reference_table() {
    let g = Geometry::reference();
    for row in &TABLE {
        let (pose, motion) = g
            .pose_with_motion(row.crank_deg.to_radians(), -2.0)
            .unwrap();
        let j = pose.joints;
        let got: [Point; 7] = [j.b, j.c, j.d, j.g, j.h, j.i, j.m];
        for ((name, p), (x, y)) in ["B", "C", "D", "G", "H", "I", "M"]
            .iter()
            .zip(got)
            .zip(row.joints)
        {
            close(&format!("{name}.x at {}", row.crank_deg), p.x, x, TOL);
            close(&format!("{name}.y at {}", row.crank_deg), p.y, y, TOL);
        }
        close("hip", pose.hip_flexion_deg, row.hip, TOL);
        close("knee", pose.knee_flexion_deg, row.knee, TOL);
        close("hip rate", motion.hip_rate_deg_s, row.hip_rate, 0.005);
        close("knee rate", motion.knee_rate_deg_s, row.knee_rate, 0.005);
    }
}

#[test]
fn the_sweep_reproduces_the_table_at_its_crank_angles() {
    let sweep = Geometry::reference().sweep(Side::Left, 360, -2.0).unwrap();
    for row in &TABLE {
        let s = &sweep.samples[row.crank_deg as usize];
        close("crank", s.crank_deg, row.crank_deg, 1e-9);
        close("hip", s.hip_flexion_deg, row.hip, TOL);
        close("knee", s.knee_flexion_deg, row.knee, TOL);
        close("hip rate", s.hip_rate_deg_s, row.hip_rate, 0.005);
        close("knee rate", s.knee_rate_deg_s, row.knee_rate, 0.005);
        close("M.x", s.joints.m.x, row.joints[6].0, TOL);
    }
}

#[test]
fn the_right_leg_runs_half_a_turn_behind() {
    let sweep = Geometry::reference().sweep(Side::Right, 360, -2.0).unwrap();
    // The right leg's motor angle 0 is its own crank at 180 degrees.
    close("hip", sweep.samples[0].hip_flexion_deg, TABLE[3].hip, TOL);
    close(
        "knee",
        sweep.samples[180].knee_flexion_deg,
        TABLE[0].knee,
        TOL,
    );
}

/// Extremes over the whole turn, from MECHANISM.md, found on a 0.01-degree grid.
#[test]
fn whole_turn_extremes_and_margins() {
    let g = Geometry::reference();
    let n = 36_000;
    let sweep = g.sweep(Side::Left, n, -2.0).unwrap();
    let arg = |f: &dyn Fn(&kinematics::mechanism::Sample) -> f64, max: bool| {
        let s = sweep
            .samples
            .iter()
            .max_by(|a, b| {
                let (a, b) = (f(a), f(b));
                if max {
                    a.total_cmp(&b)
                } else {
                    b.total_cmp(&a)
                }
            })
            .unwrap();
        (f(s), s.crank_deg)
    };
    let (hip_min, at) = arg(&|s| s.hip_flexion_deg, false);
    close("hip min", hip_min, 1.413, TOL);
    close("hip min at", at, 129.15, 0.01);
    let (hip_max, at) = arg(&|s| s.hip_flexion_deg, true);
    close("hip max", hip_max, 20.270, TOL);
    close("hip max at", at, 301.56, 0.01);
    let (knee_min, at) = arg(&|s| s.knee_flexion_deg, false);
    close("knee min", knee_min, 12.165, TOL);
    close("knee min at", at, 138.12, 0.01);
    let (knee_max, at) = arg(&|s| s.knee_flexion_deg, true);
    close("knee max", knee_max, 57.283, TOL);
    close("knee max at", at, 323.24, 0.01);

    let min = |f: &dyn Fn(&kinematics::mechanism::Sample) -> f64| {
        sweep.samples.iter().map(f).fold(f64::INFINITY, f64::min)
    };
    close("margin C", min(&|s| s.dyads.c.margin_mm), 22.3, 0.05);
    close("margin G", min(&|s| s.dyads.g.margin_mm), 10.3, 0.05);
    close("margin I", min(&|s| s.dyads.i.margin_mm), 37.4, 0.05);
    assert!(sweep.min_transmission_deg() > 31.0);
}
