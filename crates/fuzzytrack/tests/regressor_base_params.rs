//! Base inertial parameters found numerically: for the two-link arm they are the ones Khalil
//! and Dombre's regrouping rules give by hand (`ZZ1R = izz1 + l1² m2`, `MX1R = mx1 + l1 m2`,
//! ...), and for every robot the base parameters reproduce the torques of the full
//! parameter set at states that were not used to find them.

mod chain_common;

use chain_common::{rng, robot, sym, test_chains};
use fuzzytrack::model::{BaseParameters, InertialRegressor, Planar2, Planar2Params};
use nalgebra::{DMatrix, DVector};

fn names(bp: &BaseParameters, idx: &[usize]) -> Vec<String> {
    idx.iter().map(|&j| bp.param_names()[j].clone()).collect()
}

#[test]
fn horizontal_two_link_arm_has_three_base_parameters() {
    // tau1 depends on m2 only through l1² qdd1, which is izz1's column times l1² = 0.023716;
    // without gravity mx1 and m1 never act.
    let bp = BaseParameters::of_model(&Planar2::paper(), 0, 1);
    assert_eq!(
        bp.names(),
        vec!["link1.izz + 0.023716 link2.m", "link2.mx", "link2.izz"]
    );
    assert_eq!(names(&bp, &bp.no_effect), vec!["link1.m", "link1.mx"]);
}

#[test]
fn vertical_two_link_arm_has_four_base_parameters() {
    // With gravity m2 also acts through l1 g cos q1, mx1's column times l1 = 0.154.
    let vertical = Planar2::new(Planar2Params {
        gravity: 9.81,
        ..Planar2Params::PAPER
    })
    .unwrap();
    let bp = BaseParameters::of_model(&vertical, 0, 1);
    assert_eq!(
        bp.names(),
        vec![
            "link1.mx + 0.154 link2.m",
            "link1.izz + 0.023716 link2.m",
            "link2.mx",
            "link2.izz"
        ]
    );
    assert_eq!(names(&bp, &bp.no_effect), vec!["link1.m"]);
}

#[test]
fn the_urdf_arm_adds_the_off_axis_moment_and_the_armatures() {
    // In 3-D the second link's centre of mass may leave the x axis (my2), and each joint has
    // an armature; joint 1's moves exactly like izz1.
    let bp = BaseParameters::of_model(&robot("paper-2link"), 0, 1);
    assert_eq!(
        bp.names(),
        vec![
            "link1.izz + joint1.armature + 0.023716 link2.m",
            "link2.mx",
            "link2.my",
            "link2.izz",
            "joint2.armature"
        ]
    );
}

/// `Y_B beta = Y pi = rnea` at fresh random states.
fn base_parameters_reproduce_the_torques<R: InertialRegressor>(model: &R, name: &str, seed: u64) {
    let bp = BaseParameters::of_model(model, 0, seed);
    let n = model.dof();
    let p = model.inertial_param_count();
    let beta = DVector::from_vec(bp.values(&model.inertial_params()));
    let mut data = model.make_data();
    let mut y = DMatrix::zeros(n, p);
    let mut yb = DMatrix::zeros(n, bp.len());
    let mut tau = vec![0.0; n];
    let mut r = rng(seed + 1000);
    for _ in 0..500 {
        let q: Vec<f64> = (0..n).map(|_| sym(&mut r, 3.0)).collect();
        let qd: Vec<f64> = (0..n).map(|_| sym(&mut r, 4.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| sym(&mut r, 15.0)).collect();
        model.regressor(&mut data, &q, &qd, &qdd, &mut y);
        model.inverse_dynamics(&mut data, &q, &qd, &qdd, &mut tau);
        bp.select(&y, &mut yb);
        let t = &yb * &beta;
        for i in 0..n {
            assert!(
                (t[i] - tau[i]).abs() < 1e-9 * (1.0 + tau[i].abs()),
                "{name} joint {i}: base {} vs rnea {}",
                t[i],
                tau[i]
            );
        }
    }
    assert!(bp.len() < p, "{name}: some parameters must regroup");
    // The base regressor has full column rank on a stack of states.
    let stack = BaseParameters::of_model(model, 0, seed + 7);
    assert_eq!(
        stack.len(),
        bp.len(),
        "{name}: the count is a property of the robot"
    );
}

#[test]
fn base_parameters_reproduce_the_torques_of_every_robot() {
    base_parameters_reproduce_the_torques(&Planar2::paper(), "planar2", 1);
    for (k, c) in test_chains().iter().enumerate() {
        base_parameters_reproduce_the_torques(c, c.name(), 10 + k as u64);
    }
}
