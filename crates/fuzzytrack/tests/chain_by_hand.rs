//! One-joint chains whose dynamics are worked out by hand: a prismatic joint carries its
//! link's mass and weight whatever the link's inertia and centre of mass, and a revolute joint
//! carries the inertia about its axis and the weight's moment.

use fuzzytrack::model::chain::spatial::Se3;
use fuzzytrack::model::chain::{ChainParams, JointKind, JointParams, LinkParams};
use fuzzytrack::model::{Chain, Dynamics};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A 2 kg link, centre of mass 0.1 m along its x axis, inertia `0.01 I` kg m² about it.
fn one_joint(joint: JointParams) -> Chain {
    Chain::new(ChainParams {
        name: "one".into(),
        joints: vec![joint],
        links: vec![LinkParams::new(
            "link",
            2.0,
            Vector3::new(0.1, 0.0, 0.0),
            Matrix3::identity() * 0.01,
        )],
        ..ChainParams::default()
    })
    .unwrap()
}

/// `M(q)`, `g(q)` and the inverse dynamics at rest with `qdd = 1`.
fn dynamics(c: &Chain, q: f64) -> (f64, f64, f64) {
    let mut data = c.make_data();
    let mut m = DMatrix::zeros(1, 1);
    c.mass_matrix(&mut data, &[q], &mut m);
    let mut g = [0.0];
    c.gravity(&mut data, &[q], &mut g);
    let mut tau = [0.0];
    c.inverse_dynamics(&mut data, &[q], &[0.0], &[1.0], &mut tau);
    (m[(0, 0)], g[0], tau[0])
}

#[test]
fn a_prismatic_joint_carries_the_mass_and_the_weight() {
    let joint = JointParams::prismatic("lift", Se3::IDENTITY, Vector3::z());
    assert_eq!(joint.kind, JointKind::Prismatic);
    let c = one_joint(joint);
    // Lifting along world z against g = 9.81 m/s² downwards: M = m = 2 kg, g = m g =
    // 19.62 N, tau = m qdd + m g = 21.62 N, at any q.
    for q in [0.0, 0.3, -1.0] {
        let (m, g, tau) = dynamics(&c, q);
        assert!((m - 2.0).abs() < 1e-12, "M = {m} at q = {q}");
        assert!((g - 19.62).abs() < 1e-12, "g = {g} at q = {q}");
        assert!((tau - 21.62).abs() < 1e-12, "tau = {tau} at q = {q}");
    }
}

#[test]
fn a_revolute_joint_carries_the_inertia_about_its_axis_and_the_moment_of_the_weight() {
    let joint = JointParams::revolute("hinge", Se3::IDENTITY, Vector3::y());
    assert_eq!(joint.kind, JointKind::Revolute);
    let c = one_joint(joint);
    // About y, a positive q turns x towards -z: the centre of mass is at
    // (r cos q, 0, -r sin q), V = -m g r sin q, g(q) = dV/dq = -m g r cos q.
    // M = I_yy + m r² = 0.01 + 2 · 0.1² = 0.03 kg m².
    for q in [0.0, 0.5, 2.0] {
        let (m, g, tau) = dynamics(&c, q);
        let g_hand = -2.0 * 9.81 * 0.1 * f64::cos(q);
        assert!((m - 0.03).abs() < 1e-12, "M = {m} at q = {q}");
        assert!((g - g_hand).abs() < 1e-12, "g = {g} at q = {q}");
        assert!(
            (tau - (0.03 + g_hand)).abs() < 1e-12,
            "tau = {tau} at q = {q}"
        );
    }
}
