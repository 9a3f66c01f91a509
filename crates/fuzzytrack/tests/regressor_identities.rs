//! The joint-torque regressor against inverse dynamics: `Y(q, qd, qdd) pi = rnea(q, qd, qdd)`
//! to 1e-12 over seeded random states, for the closed-form two-link arm, the same arm read
//! from URDF, the PUMA 560, the Panda and random chains with prismatic joints. The regressor
//! is also shown not to depend on the inertias it multiplies, and the closed form's columns to
//! be the chain's.

mod chain_common;

use chain_common::{inertia, rng, robot, sym, test_chains};
use fuzzytrack::model::{Chain, InertialRegressor, PARAMS_PER_JOINT, Planar2, Planar2Params};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::RngExt;

/// Relative tolerance: |Y pi - tau| <= TOL (1 + |tau|).
const TOL: f64 = 1e-12;

/// `Y pi` against the model's own inverse dynamics at `count` random states.
fn regressor_matches_inverse_dynamics<R: InertialRegressor>(
    model: &R,
    count: usize,
    seed: u64,
) -> f64 {
    let n = model.dof();
    let p = model.inertial_param_count();
    let pi = DVector::from_vec(model.inertial_params());
    let mut data = model.make_data();
    let mut y = DMatrix::zeros(n, p);
    let mut tau = vec![0.0; n];
    let mut r = rng(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..count {
        let q: Vec<f64> = (0..n).map(|_| sym(&mut r, std::f64::consts::PI)).collect();
        let qd: Vec<f64> = (0..n).map(|_| sym(&mut r, 5.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| sym(&mut r, 20.0)).collect();
        model.regressor(&mut data, &q, &qd, &qdd, &mut y);
        model.inverse_dynamics(&mut data, &q, &qd, &qdd, &mut tau);
        let y_pi = &y * &pi;
        for i in 0..n {
            let err = (y_pi[i] - tau[i]).abs() / (1.0 + tau[i].abs());
            assert!(
                err < TOL,
                "joint {i} at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}: Y pi = {} but tau = {}",
                y_pi[i],
                tau[i]
            );
            worst = worst.max(err);
        }
    }
    worst
}

#[test]
fn closed_form_two_link_arm_horizontal_and_vertical() {
    regressor_matches_inverse_dynamics(&Planar2::paper(), 10_000, 1);
    let vertical = Planar2::new(Planar2Params {
        gravity: 9.81,
        ..Planar2Params::PAPER
    })
    .unwrap();
    regressor_matches_inverse_dynamics(&vertical, 10_000, 2);
}

#[test]
fn paper_arm_puma560_and_panda() {
    for (name, seed) in [
        ("paper-2link", 3),
        ("puma560", 4),
        ("panda", 5),
        ("panda-mdh", 6),
    ] {
        let c = robot(name);
        let worst = regressor_matches_inverse_dynamics(&c, 2_000, seed);
        assert!(worst < TOL, "{name}: {worst:e}");
    }
}

#[test]
fn every_test_chain_including_prismatic_joints() {
    for (k, c) in test_chains().iter().enumerate() {
        regressor_matches_inverse_dynamics(c, 300, 100 + k as u64);
    }
}

/// The same kinematics with other masses, centres of mass, inertias and armatures.
fn reweighted(c: &Chain, seed: u64) -> Chain {
    let mut r = rng(seed);
    let mut params = c.params().clone();
    for l in &mut params.links {
        l.mass = r.random_range(0.1..5.0);
        l.com = Vector3::new(sym(&mut r, 0.2), sym(&mut r, 0.2), sym(&mut r, 0.2));
        l.inertia = inertia(&mut r, 0.05);
        l.waive_triangle_inequality = false;
    }
    for j in &mut params.joints {
        j.armature = r.random_range(0.0..0.5);
    }
    Chain::new(params).unwrap()
}

#[test]
fn the_regressor_does_not_depend_on_the_inertias() {
    for (name, seed) in [("puma560", 11), ("panda", 12)] {
        let a = robot(name);
        let b = reweighted(&a, seed);
        let n = a.dof();
        let pi_b = DVector::from_vec(b.inertial_params());
        let (mut da, mut db) = (a.make_data(), b.make_data());
        let mut y = DMatrix::zeros(n, a.inertial_param_count());
        let mut tau = vec![0.0; n];
        let mut r = rng(seed);
        for _ in 0..500 {
            let q: Vec<f64> = (0..n).map(|_| sym(&mut r, 3.0)).collect();
            let qd: Vec<f64> = (0..n).map(|_| sym(&mut r, 3.0)).collect();
            let qdd: Vec<f64> = (0..n).map(|_| sym(&mut r, 10.0)).collect();
            a.regressor(&mut da, &q, &qd, &qdd, &mut y);
            b.rnea(&mut db, &q, &qd, &qdd, &mut tau);
            let y_pi = &y * &pi_b;
            for i in 0..n {
                assert!(
                    (y_pi[i] - tau[i]).abs() < TOL * (1.0 + tau[i].abs()),
                    "{name} joint {i}: {} vs {}",
                    y_pi[i],
                    tau[i]
                );
            }
        }
    }
}

#[test]
fn closed_form_columns_are_the_chains_columns() {
    // The URDF's link frames sit on the joints with x along the link, so the closed form's
    // (m, mx, izz) of link i are the chain's columns (m, mx, izz) of link i. The vertical arm
    // has gravity along -y in the plane of motion.
    for (g, gravity) in [
        (0.0, Vector3::new(0.0, 0.0, -9.81)),
        (9.81, Vector3::new(0.0, -9.81, 0.0)),
    ] {
        let planar = Planar2::new(Planar2Params {
            gravity: g,
            ..Planar2Params::PAPER
        })
        .unwrap();
        let chain = robot("paper-2link").with_gravity(gravity).unwrap();
        let (mut yp, mut yc) = (
            DMatrix::zeros(2, 6),
            DMatrix::zeros(2, 2 * PARAMS_PER_JOINT),
        );
        let mut dc = chain.make_data();
        let mut r = rng(21);
        for _ in 0..2_000 {
            let q = [sym(&mut r, 3.0), sym(&mut r, 3.0)];
            let qd = [sym(&mut r, 5.0), sym(&mut r, 5.0)];
            let qdd = [sym(&mut r, 20.0), sym(&mut r, 20.0)];
            planar.regressor(&mut (), &q, &qd, &qdd, &mut yp);
            chain.regressor(&mut dc, &q, &qd, &qdd, &mut yc);
            for link in 0..2 {
                for (k, col) in [(0, 0), (1, 1), (2, 9)] {
                    let a = yp.column(3 * link + k);
                    let b = yc.column(PARAMS_PER_JOINT * link + col);
                    assert!(
                        (a - b).abs().max() < TOL * (1.0 + a.abs().max()),
                        "g = {g}, link {link}, parameter {k}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn names_and_values_have_one_entry_per_parameter() {
    let c = robot("panda");
    assert_eq!(c.inertial_param_count(), 77);
    let names = c.inertial_param_names();
    assert_eq!(names.len(), 77);
    assert_eq!(c.inertial_params().len(), 77);
    assert!(names[0].ends_with(".m"), "{}", names[0]);
    assert!(names[10].ends_with(".armature"), "{}", names[10]);
    // Link 1's mass as the URDF gives it.
    assert_eq!(c.inertial_params()[0], c.link(0).mass);
}
