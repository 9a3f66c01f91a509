//! Rigid-body dynamics of a serial manipulator with `n` revolute or prismatic joints.
//!
//! [`Chain`] is the immutable model (Pinocchio's `Model`), [`ChainData`] the workspace every
//! algorithm writes into (Pinocchio's `Data`), made once by [`Chain::make_data`]. The
//! algorithms are Featherstone's ("Rigid Body Dynamics Algorithms", 2008), named as in the
//! literature, and none of them allocates:
//!
//! | method | computes | reference |
//! |---|---|---|
//! | [`Chain::rnea`] | `tau = M(q) qdd + C(q, qd) qd + g(q)` | recursive Newton-Euler, Featherstone § 5.3 |
//! | [`Chain::crba`] | `M(q)` | composite rigid body, Featherstone § 6.2 |
//! | [`Chain::aba`] | `qdd = M⁻¹ (tau − C qd − g)` | articulated body, Featherstone § 7.3 |
//! | [`Chain::coriolis`] | `C(q, qd)` with `dM/dt = C + Cᵀ` | Echeandia & Wensing 2021; Pinocchio's `computeCoriolisMatrix` |
//! | [`Chain::gravity_torques`] | `g(q)` | RNEA at rest |
//! | [`Chain::kinetic_energy`], [`Chain::potential_energy`] | `½ qdᵀ M qd`, `−Σ mᵢ gᵀ cᵢ` | |
//! | [`Chain::forward_kinematics`], [`Chain::jacobian`] | link placements, geometric Jacobians | |
//! | [`Chain::regressor`] | `Y(q, qd, qdd)` with `Y pi = rnea` | Atkeson et al. 1986; Pinocchio's `computeJointTorqueRegressor` |
//!
//! Units: `q` [rad or m], `qd` [rad/s or m/s], `qdd` [rad/s² or m/s²], `tau` [N m or N].
//!
//! Internally each joint gets its own frame, with the same origin as the child link's frame
//! and its z axis along the joint axis, so that every joint is a rotation about (or a
//! translation along) z and its motion subspace is a unit vector: a joint transform costs a
//! sine, a cosine and twelve products, and `Sᵀ f` is one component. The link frames of the
//! source are kept for [`Chain::link_placement`] and [`Chain::jacobian`].
//!
//! `rnea`, `gravity_torques` and the energies run in the link frames (Pinocchio's `rnea`);
//! `crba`, `coriolis` and `aba` run in the base frame, where composite and articulated
//! inertias add without a transform per joint (Pinocchio 3's world-frame variants).

mod aba;
pub mod builtin;
mod coriolis;
mod crba;
mod energy;
mod kinematics;
mod params;
mod regressor;
mod rnea;
pub mod spatial;

pub use kinematics::JacobianFrame;
pub use params::{
    ChainParams, DEFAULT_GRAVITY, FrameParams, INERTIA_REL_TOL, JointKind, JointLimits,
    JointParams, LinkParams, check_inertia,
};
pub use regressor::PARAMS_PER_JOINT;
pub use spatial::{Force, Inertia, Motion, Se3};

/// The nalgebra of this API (`DMatrix` outputs, `Vector3` parameters), so that callers
/// without their own dependency on it name the same version.
pub use nalgebra;

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

use super::{Dynamics, DynamicsError};
use crate::error::{ParamError, check};

/// Shortest length an axis may have before normalisation.
const MIN_AXIS_NORM: f64 = 1e-9;

/// An `n`-joint serial manipulator: immutable model, built and validated by [`Chain::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    params: ChainParams,
    /// Joint kinds.
    kind: Vec<JointKind>,
    /// Placement of joint frame `i` in joint frame `i − 1` (the base for `i = 0`) at `q = 0`.
    x_tree: Vec<Se3>,
    /// Inertia of body `i` in joint frame `i`.
    inertia: Vec<Inertia>,
    /// Armature of joint `i`.
    armature: Vec<f64>,
    /// Orientation of link frame `i` in joint frame `i` (same origin).
    link_rot: Vec<Matrix3<f64>>,
    /// Frames, placed in their joint frame (or the base).
    frames: Vec<(Option<usize>, Se3)>,
    gravity: Vector3<f64>,
}

/// Workspace of a [`Chain`]'s algorithms: every output and temporary, allocated once by
/// [`Chain::make_data`].
#[derive(Debug, Clone)]
pub struct ChainData {
    /// Placement of joint frame `i` in joint frame `i − 1`, at the last `q`.
    pub(crate) li_m_i: Vec<Se3>,
    /// Placement of joint frame `i` in the base, at the last `q` given to a base-frame
    /// algorithm or to [`Chain::forward_kinematics`].
    pub(crate) o_m_i: Vec<Se3>,
    /// Spatial velocities (link frames for rnea, base frame for coriolis and aba).
    pub(crate) v: Vec<Motion>,
    /// Spatial accelerations.
    pub(crate) a: Vec<Motion>,
    /// Spatial forces.
    pub(crate) f: Vec<Force>,
    /// Motion subspace of each joint in the base frame.
    pub(crate) o_s: Vec<Motion>,
    /// Its time derivative `v_i × S_i` (base frame).
    pub(crate) o_ds: Vec<Motion>,
    /// Composite inertias in the base frame.
    pub(crate) o_yc: Vec<Inertia>,
    /// Coriolis: angular block of the composite `B` matrices.
    pub(crate) b11: Vec<Matrix3<f64>>,
    /// Coriolis: composite linear momenta.
    pub(crate) p: Vec<Vector3<f64>>,
    /// Coriolis: `Yc Ṡ + Bc S` per joint.
    pub(crate) fc: Vec<Force>,
    /// ABA: articulated inertias (base frame).
    pub(crate) ia: Vec<Matrix6<f64>>,
    /// ABA: articulated bias forces (base frame).
    pub(crate) pa: Vec<Vector6<f64>>,
    /// ABA: `U = IA S`.
    pub(crate) u: Vec<Vector6<f64>>,
    /// ABA: `D = Sᵀ IA S + armature`.
    pub(crate) d: Vec<f64>,
    /// ABA: `tau − Sᵀ pA`.
    pub(crate) tau_bias: Vec<f64>,
    /// ABA: velocity-product accelerations `Ṡ qd`.
    pub(crate) c: Vec<Motion>,
}

impl Chain {
    /// Validates the description and builds the model.
    ///
    /// # Errors
    /// A [`ParamError`] whose key names the joint or link (`joint[shoulder].axis`,
    /// `link[upper_arm].inertia`) when: there is no joint; joints and links differ in number;
    /// a value is not finite; a mass, armature, damping or friction is negative; an inertia
    /// is not symmetric positive semi-definite or breaks the triangle inequality (see
    /// [`check_inertia`]); an axis has zero length; a rotation is not orthonormal; a lower
    /// limit exceeds its upper limit; a frame refers to a missing link; or the mass matrix
    /// at `q = 0` is singular (a joint that moves nothing with inertia about its axis).
    pub fn new(params: ChainParams) -> Result<Self, ParamError> {
        let n = params.joints.len();
        if n == 0 {
            return Err(ParamError::new(
                "joints",
                "0 joints",
                "a chain needs at least one revolute or prismatic joint",
            ));
        }
        check::len("links", params.links.len(), n)?;
        check::all_finite("gravity", params.gravity.as_slice())?;

        let mut kind = Vec::with_capacity(n);
        let mut x_tree = Vec::with_capacity(n);
        let mut inertia = Vec::with_capacity(n);
        let mut armature = Vec::with_capacity(n);
        let mut link_rot: Vec<Matrix3<f64>> = Vec::with_capacity(n);
        for (i, (j, l)) in params.joints.iter().zip(&params.links).enumerate() {
            let jkey = format!("joint[{}]", display_name(&j.name, i));
            let lkey = format!("link[{}]", display_name(&l.name, i));
            validate_joint(j).map_err(|e| e.within(&jkey))?;
            l.validate().map_err(|e| e.within(&lkey))?;

            // Joint frame in link frame: same origin, z along the axis.
            let r0 = frame_with_z(&j.axis);
            let parent_rot = if i == 0 {
                Matrix3::identity()
            } else {
                link_rot[i - 1]
            };
            // joint(i−1) ← link(i−1) ← link(i) ← joint(i)
            let x = Se3::from_rotation(parent_rot)
                .compose(&j.origin)
                .compose(&Se3::from_rotation(r0));
            kind.push(j.kind);
            x_tree.push(x);
            let r0t = r0.transpose();
            inertia.push(
                Se3::from_rotation(r0t).act_inertia(&Inertia::from_com(l.mass, l.com, l.inertia)),
            );
            armature.push(j.armature);
            link_rot.push(r0t);
        }
        let mut frames = Vec::with_capacity(params.frames.len());
        for (k, fr) in params.frames.iter().enumerate() {
            let key = format!("frame[{}]", display_name(&fr.name, k));
            validate_se3(&fr.placement).map_err(|e| e.within(&format!("{key}.placement")))?;
            let placed = match fr.link {
                None => fr.placement,
                Some(i) if i < n => Se3::from_rotation(link_rot[i]).compose(&fr.placement),
                Some(i) => {
                    return Err(ParamError::new(
                        format!("{key}.link"),
                        i,
                        format!("must name one of the {n} links"),
                    ));
                }
            };
            frames.push((fr.link, placed));
        }
        let gravity = params.gravity;
        let chain = Self {
            params,
            kind,
            x_tree,
            inertia,
            armature,
            link_rot,
            frames,
            gravity,
        };
        chain.check_mass_matrix_at_zero()?;
        Ok(chain)
    }

    /// The mass matrix must be positive definite at `q = 0`; the failing Cholesky pivot names
    /// the joint that moves nothing.
    fn check_mass_matrix_at_zero(&self) -> Result<(), ParamError> {
        let n = self.dof();
        let mut data = self.make_data();
        let mut mass = DMatrix::zeros(n, n);
        self.crba(&mut data, &vec![0.0; n], &mut mass);
        let scale = mass.diagonal().amax().max(f64::MIN_POSITIVE);
        // Pivots below this are rounding noise of a singular matrix.
        for i in 0..n {
            mass[(i, i)] -= 1e-12 * scale;
        }
        if let Err(DynamicsError::NotPositiveDefinite { pivot, value }) =
            super::cholesky_in_place(&mut mass)
        {
            let j = &self.params.joints[pivot];
            return Err(ParamError::new(
                format!("joint[{}]", display_name(&j.name, pivot)),
                format!("pivot {value:e}"),
                format!(
                    "the mass matrix at q = 0 is singular: the links this joint moves \
                     (from link {:?} on) have no mass or inertia it can act on, nor does it \
                     have armature",
                    self.params.links[pivot].name
                ),
            ));
        }
        Ok(())
    }

    /// The same model with another gravity vector [m/s²] in the base frame.
    ///
    /// # Errors
    /// A [`ParamError`] with key `gravity[i]` when a component is not finite.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self, ParamError> {
        check::all_finite("gravity", gravity.as_slice())?;
        self.gravity = gravity;
        self.params.gravity = gravity;
        Ok(self)
    }

    /// The same model with armature (reflected rotor inertia) `armature[i]` [kg m² or kg] on
    /// joint `i`.
    ///
    /// # Errors
    /// A [`ParamError`] when the length is not [`Chain::dof`] or a value is negative or not
    /// finite.
    pub fn with_armature(self, armature: &[f64]) -> Result<Self, ParamError> {
        check::len("armature", armature.len(), self.dof())?;
        check::all_non_negative("armature", armature)?;
        let mut params = self.params;
        for (j, &a) in params.joints.iter_mut().zip(armature) {
            j.armature = a;
        }
        Self::new(params)
    }

    /// The same model carrying a point mass `mass` [kg] at `position` [m] in the last link's
    /// frame (a payload): the last link's mass, centre of mass and inertia about its new centre
    /// of mass are combined by the parallel-axis theorem.
    ///
    /// # Errors
    /// A [`ParamError`] (`payload.mass`, `payload.position`) for a negative or non-finite mass
    /// or a non-finite position.
    pub fn with_payload(self, mass: f64, position: Vector3<f64>) -> Result<Self, ParamError> {
        check::non_negative("payload.mass", mass)?;
        check::all_finite("payload.position", position.as_slice())?;
        if mass == 0.0 {
            return Ok(self);
        }
        let mut params = self.params;
        let link = params.links.last_mut().ok_or_else(|| {
            ParamError::new(
                "payload",
                "a chain with no link",
                "needs a link to carry it",
            )
        })?;
        let total = link.mass + mass;
        let com = (link.com * link.mass + position * mass) / total;
        // Inertia of a point mass m at offset d from a point: m (|d|² E - d dᵀ).
        let point =
            |m: f64, d: Vector3<f64>| m * (Matrix3::identity() * d.dot(&d) - d * d.transpose());
        link.inertia += point(link.mass, link.com - com) + point(mass, position - com);
        link.mass = total;
        link.com = com;
        Self::new(params)
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.kind.len()
    }

    /// Name of the robot.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.params.name
    }

    /// The description this model was built from (axes as given, not normalised).
    #[must_use]
    pub fn params(&self) -> &ChainParams {
        &self.params
    }

    /// Joint `i`.
    #[must_use]
    pub fn joint(&self, i: usize) -> &JointParams {
        &self.params.joints[i]
    }

    /// Link `i`.
    #[must_use]
    pub fn link(&self, i: usize) -> &LinkParams {
        &self.params.links[i]
    }

    /// Index of the joint named `name`.
    #[must_use]
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.params.joints.iter().position(|j| j.name == name)
    }

    /// Index of the link named `name`.
    #[must_use]
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.params.links.iter().position(|l| l.name == name)
    }

    /// Index of the frame named `name`.
    #[must_use]
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.params.frames.iter().position(|f| f.name == name)
    }

    /// Gravitational acceleration in the base frame [m/s²].
    #[must_use]
    pub fn gravity_vector(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Armature of each joint [kg m² or kg].
    #[must_use]
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }

    /// Total mass of the moving links [kg].
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        self.inertia.iter().map(|y| y.m).sum()
    }

    /// Creates the workspace. Allocates; call once.
    #[must_use]
    pub fn make_data(&self) -> ChainData {
        let n = self.dof();
        ChainData {
            li_m_i: vec![Se3::IDENTITY; n],
            o_m_i: vec![Se3::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            o_s: vec![Motion::ZERO; n],
            o_ds: vec![Motion::ZERO; n],
            o_yc: vec![Inertia::ZERO; n],
            b11: vec![Matrix3::zeros(); n],
            p: vec![Vector3::zeros(); n],
            fc: vec![Force::ZERO; n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u: vec![Vector6::zeros(); n],
            d: vec![0.0; n],
            tau_bias: vec![0.0; n],
            c: vec![Motion::ZERO; n],
        }
    }

    /// Placement of joint frame `i` in joint frame `i − 1` at position `q` of joint `i`.
    #[inline(always)]
    pub(crate) fn joint_placement(&self, i: usize, q: f64) -> Se3 {
        let x = &self.x_tree[i];
        match self.kind[i] {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                let r = &x.rot;
                let c0 = r.column(0);
                let c1 = r.column(1);
                let col0 = c0 * c + c1 * s;
                let col1 = c1 * c - c0 * s;
                Se3 {
                    rot: Matrix3::from_columns(&[col0, col1, r.column(2).into_owned()]),
                    trans: x.trans,
                }
            }
            JointKind::Prismatic => Se3 {
                rot: x.rot,
                trans: x.trans + x.rot.column(2) * q,
            },
        }
    }

    /// Motion subspace of joint `i` in the base frame, from its base placement.
    #[inline(always)]
    pub(crate) fn world_axis(&self, i: usize, o_m_i: &Se3) -> Motion {
        let z: Vector3<f64> = o_m_i.rot.column(2).into_owned();
        match self.kind[i] {
            JointKind::Revolute => Motion {
                w: z,
                v: o_m_i.trans.cross(&z),
            },
            JointKind::Prismatic => Motion {
                w: Vector3::zeros(),
                v: z,
            },
        }
    }

    /// `Sᵀ f` for joint `i` in its own frame.
    #[inline(always)]
    pub(crate) fn project(&self, i: usize, f: &Force) -> f64 {
        match self.kind[i] {
            JointKind::Revolute => f.n.z,
            JointKind::Prismatic => f.f.z,
        }
    }
}

/// A rotation whose third column is the unit vector along `axis`: the first column is the
/// coordinate axis least aligned with it, made orthogonal; `e_z` gives the identity.
fn frame_with_z(axis: &Vector3<f64>) -> Matrix3<f64> {
    let a = axis / axis.norm();
    let m = a.abs();
    let e = if m.x <= m.y && m.x <= m.z {
        Vector3::x()
    } else if m.y <= m.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let x = (e - a * a.dot(&e)).normalize();
    let y = a.cross(&x);
    Matrix3::from_columns(&[x, y, a])
}

/// `name`, or the index when the name is empty.
fn display_name(name: &str, i: usize) -> String {
    if name.is_empty() {
        i.to_string()
    } else {
        name.to_owned()
    }
}

/// A rotation must be orthonormal with determinant +1 (within 1e-9) and the translation finite.
fn validate_se3(x: &Se3) -> Result<(), ParamError> {
    check::all_finite("trans", x.trans.as_slice())?;
    if x.rot.iter().any(|v| !v.is_finite()) {
        return Err(ParamError::new(
            "rot",
            format!("{:?}", x.rot.as_slice()),
            "must be finite numbers",
        ));
    }
    let err = (x.rot.transpose() * x.rot - Matrix3::identity())
        .abs()
        .max();
    if err > 1e-9 || x.rot.determinant() < 0.0 {
        return Err(ParamError::new(
            "rot",
            format!("{:?}", x.rot.as_slice()),
            "must be a rotation matrix (orthonormal, determinant +1)",
        ));
    }
    Ok(())
}

fn validate_joint(j: &JointParams) -> Result<(), ParamError> {
    validate_se3(&j.origin).map_err(|e| e.within("origin"))?;
    check::all_finite("axis", j.axis.as_slice())?;
    if j.axis.norm() < MIN_AXIS_NORM {
        return Err(ParamError::new(
            "axis",
            format!("[{} {} {}]", j.axis.x, j.axis.y, j.axis.z),
            "must not have zero length",
        ));
    }
    check::non_negative("armature", j.armature)?;
    check::non_negative("damping", j.damping)?;
    check::non_negative("friction", j.friction)?;
    let l = &j.limits;
    for (key, v) in [("limits.lower", l.lower), ("limits.upper", l.upper)] {
        if v.is_nan() {
            return Err(ParamError::new(key, v, "must be a number (±inf for none)"));
        }
    }
    if l.lower > l.upper {
        return Err(ParamError::new(
            "limits.lower",
            l.lower,
            format!("must not exceed the upper limit {}", l.upper),
        ));
    }
    for (key, v) in [("limits.velocity", l.velocity), ("limits.effort", l.effort)] {
        if v.is_nan() || v < 0.0 {
            return Err(ParamError::new(
                key,
                v,
                "must not be negative (+inf for none)",
            ));
        }
    }
    Ok(())
}

impl Dynamics for Chain {
    type Data = ChainData;

    fn dof(&self) -> usize {
        Chain::dof(self)
    }

    fn make_data(&self) -> ChainData {
        Chain::make_data(self)
    }

    fn mass_matrix(&self, data: &mut ChainData, q: &[f64], mass: &mut DMatrix<f64>) {
        self.crba(data, q, mass);
    }

    fn coriolis_matrix(
        &self,
        data: &mut ChainData,
        q: &[f64],
        qd: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        self.coriolis(data, q, qd, coriolis);
    }

    fn gravity(&self, data: &mut ChainData, q: &[f64], gravity: &mut [f64]) {
        self.gravity_torques(data, q, gravity);
    }

    fn bias(&self, data: &mut ChainData, q: &[f64], qd: &[f64], bias: &mut [f64]) {
        self.nonlinear_effects(data, q, qd, bias);
    }

    fn inverse_dynamics(
        &self,
        data: &mut ChainData,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) {
        self.rnea(data, q, qd, qdd, tau);
    }

    fn forward_dynamics(
        &self,
        data: &mut ChainData,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.aba(data, q, qd, tau, qdd)
    }

    fn kinetic_energy(&self, data: &mut ChainData, q: &[f64], qd: &[f64]) -> f64 {
        Chain::kinetic_energy(self, data, q, qd)
    }

    fn potential_energy(&self, data: &mut ChainData, q: &[f64]) -> f64 {
        Chain::potential_energy(self, data, q)
    }
}
