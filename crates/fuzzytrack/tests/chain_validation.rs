//! `Chain::new` rejects impossible descriptions with a `ParamError` naming the joint or link.

use fuzzytrack::model::Chain;
use fuzzytrack::model::chain::spatial::Se3;
use fuzzytrack::model::chain::{ChainParams, FrameParams, JointParams, LinkParams, check_inertia};
use nalgebra::{Matrix3, Vector3};

fn good() -> ChainParams {
    ChainParams {
        name: "two".into(),
        joints: vec![
            JointParams::revolute("shoulder", Se3::IDENTITY, Vector3::z()),
            JointParams::prismatic(
                "slide",
                Se3::from_translation(Vector3::new(0.3, 0.0, 0.0)),
                Vector3::x(),
            ),
        ],
        links: vec![
            LinkParams::new(
                "arm",
                1.0,
                Vector3::new(0.15, 0.0, 0.0),
                Matrix3::identity() * 0.01,
            ),
            LinkParams::new(
                "carriage",
                0.5,
                Vector3::zeros(),
                Matrix3::identity() * 0.001,
            ),
        ],
        ..ChainParams::default()
    }
}

fn key_of(p: ChainParams) -> String {
    let e = Chain::new(p).unwrap_err();
    format!("{} | {}", e.key, e)
}

fn expect(p: ChainParams, key: &str) {
    let got = key_of(p);
    assert!(
        got.starts_with(&format!("{key} |")),
        "wanted key {key}, got {got}"
    );
}

#[test]
fn a_good_description_builds() {
    let c = Chain::new(good()).unwrap();
    assert_eq!(c.dof(), 2);
    assert_eq!(c.joint_index("slide"), Some(1));
    assert_eq!(c.link_index("arm"), Some(0));
    assert!((c.total_mass() - 1.5).abs() < 1e-15);
    assert_eq!(c.gravity_vector(), Vector3::new(0.0, 0.0, -9.81));
}

#[test]
fn a_robot_names_its_joints_base_first() {
    use fuzzytrack::model::Robot;
    let robot = Robot::from(Chain::new(good()).unwrap());
    assert_eq!(robot.joint_names(), ["shoulder", "slide"]);
    let planar = fuzzytrack::model::load::load("planar2", None).unwrap();
    assert_eq!(planar.joint_names(), ["joint1", "joint2"]);
}

#[test]
fn rejects_bad_links() {
    let mut p = good();
    p.links[1].mass = -0.5;
    expect(p, "link[carriage].mass");
    let mut p = good();
    p.links[0].com.y = f64::NAN;
    expect(p, "link[arm].com[1]");
    let mut p = good();
    p.links[0].inertia[(2, 2)] = -0.01;
    expect(p, "link[arm].inertia");
    let mut p = good();
    p.links[0].inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.03));
    let got = key_of(p.clone());
    assert!(got.contains("triangle inequality"), "{got}");
    p.links[0].waive_triangle_inequality = true;
    assert!(
        Chain::new(p).is_ok(),
        "the waiver lets a published inconsistent inertia through"
    );
    let mut p = good();
    p.links[0].inertia[(0, 1)] = 0.001;
    let got = key_of(p);
    assert!(got.contains("symmetric"), "{got}");
}

#[test]
fn accepts_thin_rods_and_plates_at_the_boundary() {
    // Rod along x: (0, I, I); plate in the xy plane: (A, B, A + B); a point mass.
    for d in [
        [0.0, 0.00093, 0.00093],
        [0.0012, 0.0008, 0.002],
        [0.0, 0.0, 0.0],
    ] {
        let i = Matrix3::from_diagonal(&Vector3::from(d));
        assert!(check_inertia(&i, true).is_ok(), "{d:?}");
        // Turned arbitrarily, rounding must not reject it.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        assert!(
            check_inertia(&(r * i * r.transpose()), true).is_ok(),
            "{d:?} turned"
        );
    }
    // Just past the boundary is rejected.
    let i = Matrix3::from_diagonal(&Vector3::new(0.0012, 0.0008, 0.002 * (1.0 + 1e-6)));
    assert!(check_inertia(&i, true).is_err());
}

#[test]
fn rejects_bad_joints() {
    let mut p = good();
    p.joints[1].axis = Vector3::zeros();
    expect(p, "joint[slide].axis");
    let mut p = good();
    p.joints[0].axis.x = f64::INFINITY;
    expect(p, "joint[shoulder].axis[0]");
    let mut p = good();
    p.joints[0].armature = -1.0;
    expect(p, "joint[shoulder].armature");
    let mut p = good();
    p.joints[0].damping = -1.0;
    expect(p, "joint[shoulder].damping");
    let mut p = good();
    p.joints[1].limits.lower = 1.0;
    p.joints[1].limits.upper = 0.0;
    expect(p, "joint[slide].limits.lower");
    // Velocity and effort limits: NaN and negative values are both refused (+inf is "none").
    let mut p = good();
    p.joints[0].limits.velocity = -2.0;
    expect(p, "joint[shoulder].limits.velocity");
    let mut p = good();
    p.joints[1].limits.effort = f64::NAN;
    expect(p, "joint[slide].limits.effort");
    let mut p = good();
    p.joints[1].limits.effort = -1e-3;
    expect(p, "joint[slide].limits.effort");
    let mut p = good();
    p.joints[0].limits.velocity = f64::INFINITY;
    p.joints[1].limits.effort = 0.0;
    assert!(Chain::new(p).is_ok());
    let mut p = good();
    p.joints[1].origin.rot = Matrix3::identity() * 2.0;
    expect(p, "joint[slide].origin.rot");
    let mut p = good();
    p.joints[1].origin.trans.z = f64::NAN;
    expect(p, "joint[slide].origin.trans[2]");
}

#[test]
fn rejects_bad_chains() {
    let mut p = good();
    p.links.pop();
    expect(p, "links");
    let mut p = good();
    p.joints.clear();
    p.links.clear();
    expect(p, "joints");
    let mut p = good();
    p.gravity.z = f64::NAN;
    expect(p, "gravity[2]");
    let mut p = good();
    p.frames.push(FrameParams {
        name: "tool".into(),
        link: Some(5),
        placement: Se3::IDENTITY,
    });
    expect(p, "frame[tool].link");
    // A joint that moves nothing: a massless, inertia-free last link.
    let mut p = good();
    p.links[1].mass = 0.0;
    p.links[1].inertia = Matrix3::zeros();
    let got = key_of(p.clone());
    assert!(
        got.starts_with("joint[slide] |") && got.contains("singular"),
        "{got}"
    );
    // Armature alone makes it a valid model again.
    p.joints[1].armature = 0.1;
    assert!(Chain::new(p).is_ok());
    // A revolute joint whose link's mass sits on its axis with no inertia about it.
    let mut p = good();
    p.links[0].com = Vector3::zeros();
    p.links[0].inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.0));
    p.links[1].com = Vector3::zeros();
    p.joints[1].origin = Se3::IDENTITY;
    p.links[1].inertia = Matrix3::from_diagonal(&Vector3::new(0.001, 0.001, 0.0));
    let got = key_of(p);
    assert!(got.starts_with("joint[shoulder] |"), "{got}");
}

#[test]
fn with_gravity_and_with_armature_validate() {
    let c = Chain::new(good()).unwrap();
    assert!(
        c.clone()
            .with_gravity(Vector3::new(0.0, f64::NAN, 0.0))
            .is_err()
    );
    assert_eq!(
        c.clone()
            .with_gravity(Vector3::zeros())
            .unwrap()
            .gravity_vector(),
        Vector3::zeros()
    );
    assert_eq!(c.clone().with_armature(&[0.1]).unwrap_err().key, "armature");
    assert_eq!(
        c.clone().with_armature(&[0.1, -1.0]).unwrap_err().key,
        "armature[1]"
    );
    assert_eq!(
        c.with_armature(&[0.1, 0.2]).unwrap().armature(),
        &[0.1, 0.2]
    );
}

/// An axis a hair off −z (where a rotation "between z and the axis" is ill-conditioned) gives
/// the dynamics of the exact −z axis.
#[test]
fn nearly_antiparallel_axes_are_well_conditioned() {
    let mut exact = good();
    exact.joints[0].axis = -Vector3::z();
    let mut off = exact.clone();
    off.joints[0].axis = Vector3::new(1e-13, -1e-14, -1.0);
    let (a, b) = (Chain::new(exact).unwrap(), Chain::new(off).unwrap());
    let q = [0.7, 0.2];
    let (mut ta, mut tb) = ([0.0; 2], [0.0; 2]);
    a.rnea(&mut a.make_data(), &q, &[0.3, -0.4], &[1.0, 2.0], &mut ta);
    b.rnea(&mut b.make_data(), &q, &[0.3, -0.4], &[1.0, 2.0], &mut tb);
    assert!(
        (ta[0] - tb[0]).abs() < 1e-11 && (ta[1] - tb[1]).abs() < 1e-11,
        "{ta:?} {tb:?}"
    );
    let (mut da, mut db) = (a.make_data(), b.make_data());
    a.forward_kinematics(&mut da, &q);
    b.forward_kinematics(&mut db, &q);
    let (xa, xb) = (a.link_placement(&da, 1), b.link_placement(&db, 1));
    assert!((xa.rot - xb.rot).abs().max() < 1e-12 && (xa.trans - xb.trans).norm() < 1e-12);
}

/// Spatial inertias about one frame add field by field: two point masses, 2 kg at (1, 0, 0)
/// and 3 kg at (0, 2, 0), have m = 5, h = sum m c = (2, 6, 0) and, from m (|c|² 1 - c cᵀ),
/// I_o = diag(0, 2, 2) + diag(12, 0, 12).
#[test]
fn spatial_inertias_add_by_hand() {
    use fuzzytrack::model::chain::spatial::Inertia;
    let a = Inertia::from_com(2.0, Vector3::new(1.0, 0.0, 0.0), Matrix3::zeros());
    let b = Inertia::from_com(3.0, Vector3::new(0.0, 2.0, 0.0), Matrix3::zeros());
    let sum = a + b;
    assert_eq!(sum.m, 5.0);
    assert!(
        (sum.h - Vector3::new(2.0, 6.0, 0.0)).norm() < 1e-15,
        "{:?}",
        sum.h
    );
    let want = Matrix3::from_diagonal(&Vector3::new(12.0, 2.0, 14.0));
    assert!((sum.i_o - want).norm() < 1e-14, "{:?}", sum.i_o);
}
