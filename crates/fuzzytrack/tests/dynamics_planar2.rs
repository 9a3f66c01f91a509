//! Physics of the closed-form two-link model, checked by independent computations: symmetry
//! and positive definiteness, the skew-symmetry of dM/dt - 2C by finite differences, the mass
//! matrix rebuilt from inverse dynamics, forward and inverse dynamics inverting each other,
//! energy conservation of the unforced arm with gravity under RK4, and RK4's order.

use fuzzytrack::model::{Dynamics, Planar2, Planar2Params};
use fuzzytrack::sim::{Integrator, IntegratorWorkspace};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn models() -> [Planar2; 2] {
    let mut vertical = Planar2Params::PAPER;
    vertical.gravity = 9.81;
    [Planar2::paper(), Planar2::new(vertical).unwrap()]
}

fn mass(m: &Planar2, q: &[f64]) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(2, 2);
    m.mass_matrix(&mut (), q, &mut out);
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q1 in -10.0..10.0f64, q2 in -10.0..10.0f64) {
        for m in models() {
            let mm = mass(&m, &[q1, q2]);
            prop_assert_eq!(mm[(0, 1)], mm[(1, 0)]);
            let eig = mm.clone().symmetric_eigen().eigenvalues;
            prop_assert!(eig.iter().all(|&l| l > 0.0), "eigenvalues {:?}", eig);
        }
    }

    #[test]
    fn dm_dt_minus_2c_is_skew_symmetric(
        q1 in -3.2..3.2f64, q2 in -3.2..3.2f64, qd1 in -5.0..5.0f64, qd2 in -5.0..5.0f64,
    ) {
        let m = Planar2::paper();
        let (q, qd) = ([q1, q2], [qd1, qd2]);
        let h = 1e-6;
        // dM/dt along the motion, by central differences.
        let plus = mass(&m, &[q1 + h * qd1, q2 + h * qd2]);
        let minus = mass(&m, &[q1 - h * qd1, q2 - h * qd2]);
        let mdot = (plus - minus) / (2.0 * h);
        let mut c = DMatrix::zeros(2, 2);
        m.coriolis_matrix(&mut (), &q, &qd, &mut c);
        let n = &mdot - 2.0 * &c;
        let skew = &n + n.transpose();
        prop_assert!(skew.amax() < 1e-8, "N + Nᵀ = {}", skew);
        // And dM/dt = C + Cᵀ.
        prop_assert!((&mdot - (&c + c.transpose())).amax() < 1e-8);
    }

    #[test]
    fn forward_and_inverse_dynamics_invert_each_other(
        q1 in -3.2..3.2f64, q2 in -3.2..3.2f64, qd1 in -5.0..5.0f64, qd2 in -5.0..5.0f64,
        qdd1 in -50.0..50.0f64, qdd2 in -50.0..50.0f64,
    ) {
        for m in models() {
            let (q, qd, qdd) = ([q1, q2], [qd1, qd2], [qdd1, qdd2]);
            let mut tau = [0.0; 2];
            m.inverse_dynamics(&mut (), &q, &qd, &qdd, &mut tau);
            let mut back = [0.0; 2];
            m.forward_dynamics(&mut (), &q, &qd, &tau, &mut back).unwrap();
            for i in 0..2 {
                prop_assert!((back[i] - qdd[i]).abs() < 1e-10 * (1.0 + qdd[i].abs()),
                    "qdd {:?} -> tau {:?} -> {:?}", qdd, tau, back);
            }
        }
    }

    #[test]
    fn mass_matrix_equals_inverse_dynamics_columns_and_bias_is_c_qd_plus_g(
        q1 in -3.2..3.2f64, q2 in -3.2..3.2f64, qd1 in -5.0..5.0f64, qd2 in -5.0..5.0f64,
    ) {
        for m in models() {
            let (q, qd) = ([q1, q2], [qd1, qd2]);
            let mut tau0 = [0.0; 2];
            m.inverse_dynamics(&mut (), &q, &qd, &[0.0, 0.0], &mut tau0);
            let mm = mass(&m, &q);
            for j in 0..2 {
                let mut e = [0.0; 2];
                e[j] = 1.0;
                let mut tau = [0.0; 2];
                m.inverse_dynamics(&mut (), &q, &qd, &e, &mut tau);
                for i in 0..2 {
                    prop_assert!((tau[i] - tau0[i] - mm[(i, j)]).abs() < 1e-12);
                }
            }
            let mut c = DMatrix::zeros(2, 2);
            m.coriolis_matrix(&mut (), &q, &qd, &mut c);
            let mut g = [0.0; 2];
            m.gravity(&mut (), &q, &mut g);
            let mut bias = [0.0; 2];
            m.bias(&mut (), &q, &qd, &mut bias);
            for i in 0..2 {
                let cqd = c[(i, 0)] * qd[0] + c[(i, 1)] * qd[1];
                prop_assert!((bias[i] - (cqd + g[i])).abs() < 1e-12);
                prop_assert!((bias[i] - tau0[i]).abs() < 1e-12);
            }
            let ke = m.kinetic_energy(&mut (), &q, &qd);
            let quad = 0.5 * (qd[0] * (mm[(0,0)] * qd[0] + mm[(0,1)] * qd[1])
                + qd[1] * (mm[(1,0)] * qd[0] + mm[(1,1)] * qd[1]));
            prop_assert!((ke - quad).abs() < 1e-14);
        }
    }

    #[test]
    fn gravity_is_the_gradient_of_potential_energy(q1 in -3.2..3.2f64, q2 in -3.2..3.2f64) {
        let m = &models()[1];
        let mut g = [0.0; 2];
        m.gravity(&mut (), &[q1, q2], &mut g);
        let h = 1e-6;
        let dp1 = (m.potential_energy(&mut (), &[q1 + h, q2]) - m.potential_energy(&mut (), &[q1 - h, q2])) / (2.0 * h);
        let dp2 = (m.potential_energy(&mut (), &[q1, q2 + h]) - m.potential_energy(&mut (), &[q1, q2 - h])) / (2.0 * h);
        prop_assert!((g[0] - dp1).abs() < 1e-7 && (g[1] - dp2).abs() < 1e-7);
    }
}

/// Integrates the unforced arm for `t_end` seconds with step `h`; returns the final state and
/// the largest relative deviation of total energy.
fn unforced(m: &Planar2, h: f64, t_end: f64) -> ([f64; 4], f64) {
    let mut ws = IntegratorWorkspace::new(4);
    let mut x = [0.3, -0.5, 1.5, -2.0];
    let energy = |x: &[f64]| {
        m.kinetic_energy(&mut (), &x[..2], &x[2..]) + m.potential_energy(&mut (), &x[..2])
    };
    let e0 = energy(&x);
    let mut worst: f64 = 0.0;
    let steps = (t_end / h).round() as usize;
    for _ in 0..steps {
        ws.step(Integrator::Rk4, h, &mut x, &mut |x, dx| {
            dx[0] = x[2];
            dx[1] = x[3];
            let (q, rest) = dx.split_at_mut(2);
            let _ = q;
            m.forward_dynamics(&mut (), &x[..2], &x[2..], &[0.0, 0.0], rest)
        })
        .unwrap();
        worst = worst.max(((energy(&x) - e0) / e0).abs());
    }
    (x, worst)
}

#[test]
fn unforced_arm_with_gravity_conserves_total_energy() {
    let (_, drift) = unforced(&models()[1], 1e-4, 10.0);
    assert!(drift < 1e-9, "relative energy drift {drift:e}");
}

#[test]
fn rk4_is_fourth_order_on_the_arm() {
    let m = &models()[1];
    let reference = unforced(m, 1e-5, 1.0).0;
    let err = |h: f64| {
        let x = unforced(m, h, 1.0).0;
        x.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    // Least-squares slope of log(error) against log(h) over four halvings.
    let pts: Vec<(f64, f64)> = [2.5e-3, 1.25e-3, 6.25e-4, 3.125e-4]
        .iter()
        .map(|&h: &f64| (h.ln(), err(h).ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let order = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((order - 4.0).abs() < 0.3, "observed order {order}");
}

/// `load("planar2", gravity)`: the closed form lives in the x-y plane with gravity along -y,
/// so only `(0, -g, 0)` with `g >= 0` is accepted, and it sets the arm's gravity: the torques
/// are linear in `g`, so `(0, -19.62, 0)` doubles those of `(0, -9.81, 0)`, and the paper's
/// arm (horizontal, Table 2: `g = 0`) has none.
#[test]
fn planar2_accepts_only_gravity_along_minus_y() {
    use fuzzytrack::model::load::{RobotLoadError, load};
    use nalgebra::Vector3;
    for bad in [
        Vector3::new(0.5, -9.81, 0.0),
        Vector3::new(0.0, -9.81, 0.5),
        Vector3::new(0.0, 1.0, 0.0),
    ] {
        assert!(
            matches!(
                load("planar2", Some(bad)),
                Err(RobotLoadError::PlanarGravity)
            ),
            "{bad:?}"
        );
    }
    let torques = |g: Option<Vector3<f64>>| {
        let robot = load("planar2", g).unwrap();
        let mut data = robot.make_data();
        let mut tau = [0.0; 2];
        robot.gravity(&mut data, &[0.4, -0.9], &mut tau);
        tau
    };
    let earth = torques(Some(Vector3::new(0.0, -9.81, 0.0)));
    let double = torques(Some(Vector3::new(0.0, -19.62, 0.0)));
    assert!(earth.iter().all(|t| t.abs() > 1e-3), "{earth:?}");
    for j in 0..2 {
        assert!(
            (double[j] - 2.0 * earth[j]).abs() <= 1e-12 * earth[j].abs(),
            "{double:?} vs {earth:?}"
        );
    }
    assert_eq!(Planar2Params::PAPER.gravity, 0.0);
    assert_eq!(torques(None), [0.0, 0.0]);
}
