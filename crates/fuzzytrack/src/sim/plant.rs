//! The continuous-time plant: the true robot dynamics driven by the rig's actuators.
//!
//! State `x`, laid out as `[q | qd | i | theta | theta_d]` where the blocks after `qd` exist
//! only if some joint needs them: the motor current `i` [A] when a motor has inductance, and
//! the rotor angle and speed `theta`, `theta_d` (referred to the joint side) when a gear has
//! backlash. Joints that do not need a block keep a slot that tracks the joint (`theta = q`)
//! or stays 0 (current), so the layout is the same for every joint.
//!
//! With the drive outputs `v` held over the control period, the joint equation is
//!
//! ```text
//! (M(q) + diag(N² J_m)) qdd = tau_act - C(q, qd) qd - g(q) - F(qd)
//! tau_act = N K_t i               rigid gear (rotor inertia on the diagonal)
//!         = tau_c                 backlash (rotor is a body of its own, see rig::gear)
//!         = clamp(k_t u, ±limit)  torque drive
//! ```
//!
//! with the friction `F` of [`crate::rig::friction`]. Joints under the stick-slip model that
//! are inside their stick band are held (`qdd_i = 0`) while the friction needed to hold them,
//! solved from the coupled dynamics, stays within static friction.

// Loops over joints index several parallel per-joint arrays at once.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use crate::model::{
    Dynamics, DynamicsError, Planar2Terms, cholesky_in_place, cholesky_solve_in_place,
};
use crate::numeric::Real;
use crate::rig::dc_motor::static_current;
use crate::rig::friction::FrictionLanes;
use crate::rig::gear::Contact;
use crate::rig::{ActuatorParams, JointRigParams, RigParams};

/// Offsets of the state blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of joints.
    pub dof: usize,
    /// Offset of the current block, if any.
    pub current: Option<usize>,
    /// Offset of the rotor angle block (rotor speed follows), if any.
    pub rotor: Option<usize>,
    /// Total state length.
    pub len: usize,
}

impl StateLayout {
    fn new(rig: &RigParams) -> Self {
        let n = rig.dof();
        let mut len = 2 * n;
        let current = rig
            .joints
            .iter()
            .any(|j| j.actuator.has_inductance())
            .then(|| {
                len += n;
                len - n
            });
        let rotor = rig
            .joints
            .iter()
            .any(|j| j.actuator.has_backlash())
            .then(|| {
                len += 2 * n;
                len - 2 * n
            });
        Self {
            dof: n,
            current,
            rotor,
            len,
        }
    }
}

/// The fast path of [`Plant::derivative`] for the paper's rig and the robustness study's
/// variations of it: the closed-form two-link arm, each joint a torque drive, a DC motor with
/// quasi-static current behind a rigid gear, or the same motor behind a gear with backlash
/// (its rotor a body of its own), smooth or no friction. The state is a fixed-size array:
/// `[q1, q2, qd1, qd2]` (`N = 4`) or, when some gear has backlash, `[q | qd | theta | theta_d]`
/// (`N = 8`, the layout of [`StateLayout`] without a current block). The arithmetic is that of
/// the general path, operation for operation, so the results are the same to the bit
/// (`tests/sim_fast_path.rs`).
///
/// Its numbers are of a [`Real`] type: `TwoLink` (`f64`) is one plant; four plants of the same
/// shape ([`TwoLinkOf::gather`]) step together in the four lanes of an AVX2 register, each
/// lane the one plant's arithmetic to the bit (see [`crate::numeric::lanes`]).
#[derive(Debug, Clone)]
pub struct TwoLinkOf<T> {
    arm: Planar2Terms<T>,
    drives: [TwoLinkDrive<T>; 2],
    armature: [T; 2],
    friction: [Option<FrictionLanes<T>>; 2],
    /// State length: 4, or 8 with the rotor block.
    len: usize,
}

/// One plant on the fast path.
pub type TwoLink = TwoLinkOf<f64>;

/// What turns a joint's held drive output into joint torque on the fast path.
#[derive(Debug, Clone, Copy)]
enum TwoLinkDrive<T> {
    /// A torque drive: `tau = v`.
    Torque,
    /// A DC motor behind a rigid gear, quasi-static current: `tau = k_v v - k_w qd`.
    Motor { k_v: T, k_w: T },
    /// A DC motor behind a gear with backlash, quasi-static current (see [`crate::rig::gear`]).
    Backlash(BacklashDrive<T>),
}

/// A DC motor behind a gear with backlash, its rotor a body of its own.
#[derive(Debug, Clone, Copy)]
struct BacklashDrive<T> {
    /// `K_e` [V s/rad].
    back_emf: T,
    /// `R` [ohm].
    resistance: T,
    /// `N`.
    ratio: T,
    contact: Contact<T>,
    /// `N K_t` [N m/A at the joint].
    torque_per_amp: T,
    /// `N² J_m` [kg m²].
    rotor_inertia: T,
}

impl<T: Copy> BacklashDrive<T> {
    /// The numbers, in a fixed order (for [`TwoLinkOf::gather`]).
    fn to_array(self) -> [T; 8] {
        let c = self.contact;
        [
            self.back_emf,
            self.resistance,
            self.ratio,
            c.half,
            c.stiffness,
            c.damping,
            self.torque_per_amp,
            self.rotor_inertia,
        ]
    }

    /// The inverse of [`BacklashDrive::to_array`].
    fn from_array(
        [
            back_emf,
            resistance,
            ratio,
            half,
            stiffness,
            damping,
            torque_per_amp,
            rotor_inertia,
        ]: [T; 8],
    ) -> Self {
        Self {
            back_emf,
            resistance,
            ratio,
            contact: Contact {
                half,
                stiffness,
                damping,
            },
            torque_per_amp,
            rotor_inertia,
        }
    }
}

impl<T> TwoLinkOf<T> {
    /// State length of this path: 4, or 8 when some gear has backlash.
    #[must_use]
    pub fn state_len(&self) -> usize {
        self.len
    }
}

impl TwoLink {
    /// `dx = f(x)` under the held drive outputs `drive`, as [`Plant::derivative`], for the
    /// state length `N` = [`TwoLink::state_len`]. Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError`] when the mass matrix is not positive definite (non-finite state).
    ///
    /// # Panics
    /// If `N` is not [`TwoLink::state_len`].
    #[inline]
    pub fn derivative<const N: usize>(
        &self,
        drive: &[f64; 2],
        x: &[f64; N],
        dx: &mut [f64; N],
    ) -> Result<(), DynamicsError> {
        if self.derivative_lanes(drive, x, dx) {
            return Ok(());
        }
        // The reason, for the message: the pivot that is not positive.
        let ((m11, m12, m22), _) = self.arm.mass_and_bias([x[0], x[1]], [x[2], x[3]]);
        let (a11, a22) = (m11 + self.armature[0], m22 + self.armature[1]);
        solve_2x2(a11, m12, a22, [0.0, 0.0]).map(|_| ())
    }

    /// Whether `self` and `other` step the same way in lanes of one register: the same drive
    /// kinds, friction on the same joints, gravity or not, the same state length.
    fn same_shape(&self, other: &Self) -> bool {
        use std::mem::discriminant;
        self.len == other.len
            && self.arm.gravity == other.arm.gravity
            && (0..2).all(|i| {
                discriminant(&self.drives[i]) == discriminant(&other.drives[i])
                    && self.friction[i].is_some() == other.friction[i].is_some()
            })
    }
}

impl<T: Real> TwoLinkOf<T> {
    /// Four plants of the same shape in the lanes of `T` (`pack` puts four numbers into
    /// lanes), or `None` when their shapes differ.
    pub fn gather(plants: [&TwoLink; 4], pack: impl Fn([f64; 4]) -> T + Copy) -> Option<Self> {
        if !plants.iter().all(|p| p.same_shape(plants[0])) {
            return None;
        }
        let lanes = |f: &dyn Fn(&TwoLink) -> f64| pack(plants.map(f));
        let arm = Planar2Terms {
            a: lanes(&|p| p.arm.a),
            b: lanes(&|p| p.arm.b),
            d: lanes(&|p| p.arm.d),
            g1: lanes(&|p| p.arm.g1),
            g2: lanes(&|p| p.arm.g2),
            gravity: plants[0].arm.gravity,
        };
        let drive = |i: usize| match plants[0].drives[i] {
            TwoLinkDrive::Torque => TwoLinkDrive::Torque,
            TwoLinkDrive::Motor { .. } => {
                let pick = |k: usize| {
                    pack(plants.map(|p| match p.drives[i] {
                        TwoLinkDrive::Motor { k_v, k_w } => [k_v, k_w][k],
                        _ => unreachable!("the same shape"),
                    }))
                };
                TwoLinkDrive::Motor {
                    k_v: pick(0),
                    k_w: pick(1),
                }
            }
            TwoLinkDrive::Backlash(_) => {
                let each = plants.map(|p| match p.drives[i] {
                    TwoLinkDrive::Backlash(b) => b.to_array(),
                    _ => unreachable!("the same shape"),
                });
                let lanes = std::array::from_fn(|k| pack(each.map(|b| b[k])));
                TwoLinkDrive::Backlash(BacklashDrive::from_array(lanes))
            }
        };
        let friction = |i: usize| {
            plants[0].friction[i].map(|_| {
                let f = plants.map(|p| p.friction[i].as_ref().expect("the same shape"));
                FrictionLanes::gather(f, pack)
            })
        };
        Some(Self {
            arm,
            drives: [drive(0), drive(1)],
            armature: [lanes(&|p| p.armature[0]), lanes(&|p| p.armature[1])],
            friction: [friction(0), friction(1)],
            len: plants[0].len,
        })
    }

    /// `dx = f(x)` under the held drive outputs `drive`, lane by lane as
    /// [`TwoLink::derivative`]; the lanes where the mass matrix is positive definite (where it
    /// is not, `dx` is not meaningful). Does not allocate.
    ///
    /// # Panics
    /// If `N` is not [`TwoLinkOf::state_len`].
    #[inline(always)]
    pub fn derivative_lanes<const N: usize>(
        &self,
        drive: &[T; 2],
        x: &[T; N],
        dx: &mut [T; N],
    ) -> T::Mask {
        assert_eq!(N, self.len, "state length of the two-link fast path");
        let (q, qd) = ([x[0], x[1]], [x[2], x[3]]);
        let mut rhs = [T::splat(0.0); 2];
        for i in 0..2 {
            rhs[i] = match &self.drives[i] {
                TwoLinkDrive::Torque => drive[i],
                TwoLinkDrive::Motor { k_v, k_w } => *k_v * drive[i] - *k_w * qd[i],
                TwoLinkDrive::Backlash(b) => {
                    // Plant::actuator_torque, with the rotor block at 4.
                    let (theta, w) = (x[4 + i], x[6 + i]);
                    let current = static_current(drive[i], b.ratio * w, b.back_emf, b.resistance);
                    let tau_m = b.torque_per_amp * current;
                    let tau_c = b.contact.coupling_torque(theta, w, q[i], qd[i]);
                    dx[4 + i] = w;
                    dx[6 + i] = (tau_m - tau_c) / b.rotor_inertia;
                    tau_c
                }
            };
        }
        let ((m11, m12, m22), (b1, b2)) = self.arm.mass_and_bias(q, qd);
        let bias = [b1, b2];
        let (a11, a22) = (m11 + self.armature[0], m22 + self.armature[1]);
        for i in 0..2 {
            rhs[i] = rhs[i] - bias[i];
            if let Some(f) = &self.friction[i] {
                rhs[i] = rhs[i] - f.smooth_torque(qd[i]);
            }
        }
        let (qdd, ok) = solve_2x2_lanes(a11, m12, a22, rhs);
        dx[..4].copy_from_slice(&[qd[0], qd[1], qdd[0], qdd[1]]);
        if N == 8 {
            // Rotor slots of rigid-gear joints follow their joint.
            for i in 0..2 {
                if !matches!(self.drives[i], TwoLinkDrive::Backlash(_)) {
                    dx[4 + i] = qd[i];
                    dx[6 + i] = qdd[i];
                }
            }
        }
        ok
    }
}

/// The true robot and the rig's hardware. Immutable.
#[derive(Debug, Clone)]
pub struct Plant<D: Dynamics> {
    robot: D,
    rig: RigParams,
    layout: StateLayout,
    armature: Vec<f64>,
    stick_slip: bool,
    /// Per joint, for a DC motor behind a rigid gear with quasi-static current, the joint
    /// torque `tau = k_v v - k_w qd` as `(k_v, k_w) = (N K_t / R, N² K_t K_e / R)`.
    static_motor: Vec<Option<(f64, f64)>>,
    /// Per joint, whether there is any friction.
    friction: Vec<bool>,
    /// The fixed-size fast path, where it applies.
    two_link: Option<TwoLink>,
}

/// Workspace of [`Plant::derivative`].
#[derive(Debug, Clone)]
pub struct PlantData<D: Dynamics> {
    robot: D::Data,
    mass: DMatrix<f64>,
    factor: DMatrix<f64>,
    bias: Vec<f64>,
    rhs: Vec<f64>,
    qdd: Vec<f64>,
    stuck: Vec<bool>,
}

impl<D: Dynamics> Plant<D> {
    /// Joins a robot and a rig with the same number of joints. The rig must already be
    /// validated (the simulation does it against its control period).
    ///
    /// # Errors
    /// A message when the joint counts differ.
    pub fn new(robot: D, rig: RigParams) -> Result<Self, crate::ParamError> {
        if robot.dof() != rig.dof() {
            return Err(crate::ParamError::new(
                "rig.joint",
                format!("{} joints", rig.dof()),
                format!("the robot has {} joints", robot.dof()),
            ));
        }
        let layout = StateLayout::new(&rig);
        let armature: Vec<f64> = rig.joints.iter().map(|j| j.actuator.armature()).collect();
        let stick_slip = rig
            .joints
            .iter()
            .any(|j| j.friction.model == crate::rig::FrictionModel::StickSlip);
        let static_motor: Vec<Option<(f64, f64)>> = rig
            .joints
            .iter()
            .map(|j| match &j.actuator {
                ActuatorParams::DcMotor { motor, gear, .. }
                    if gear.backlash == 0.0 && motor.inductance == 0.0 =>
                {
                    let k_v = gear.ratio * motor.torque_constant / motor.resistance;
                    Some((k_v, k_v * gear.ratio * motor.back_emf_constant))
                }
                _ => None,
            })
            .collect();
        let friction: Vec<bool> = rig.joints.iter().map(|j| !j.friction.is_none()).collect();
        let two_link = robot
            .as_planar2()
            .filter(|_| layout.current.is_none() && !stick_slip)
            .and_then(|arm| {
                let drive = |i: usize| match (&rig.joints[i].actuator, static_motor[i]) {
                    (ActuatorParams::Torque(_), _) => Some(TwoLinkDrive::Torque),
                    (ActuatorParams::DcMotor { .. }, Some((k_v, k_w))) => {
                        Some(TwoLinkDrive::Motor { k_v, k_w })
                    }
                    (ActuatorParams::DcMotor { motor, gear, .. }, None)
                        if gear.backlash > 0.0 && motor.inductance == 0.0 =>
                    {
                        Some(TwoLinkDrive::Backlash(BacklashDrive {
                            back_emf: motor.back_emf_constant,
                            resistance: motor.resistance,
                            ratio: gear.ratio,
                            contact: gear.contact(),
                            torque_per_amp: gear.ratio * motor.torque_constant,
                            rotor_inertia: gear.reflected_inertia(motor.rotor_inertia),
                        }))
                    }
                    (ActuatorParams::DcMotor { .. }, None) => None,
                };
                let friction = |i: usize| friction[i].then(|| rig.joints[i].friction.lanes());
                Some(TwoLink {
                    arm: arm.terms(),
                    drives: [drive(0)?, drive(1)?],
                    armature: [armature[0], armature[1]],
                    friction: [friction(0), friction(1)],
                    len: layout.len,
                })
            });
        Ok(Self {
            robot,
            rig,
            layout,
            armature,
            stick_slip,
            static_motor,
            friction,
            two_link,
        })
    }

    /// The fixed-size fast path of [`Plant::derivative`], if this plant is the closed-form
    /// two-link arm on a rig without current states and without stick-slip friction.
    pub fn two_link(&self) -> Option<&TwoLink> {
        self.two_link.as_ref()
    }

    /// The true robot.
    pub fn robot(&self) -> &D {
        &self.robot
    }

    /// The rig.
    pub fn rig(&self) -> &RigParams {
        &self.rig
    }

    /// The state layout.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.layout.dof
    }

    /// Reflected rotor inertia on each joint's diagonal [kg m²].
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }

    /// Allocates the workspace.
    pub fn make_data(&self) -> PlantData<D> {
        let n = self.dof();
        PlantData {
            robot: self.robot.make_data(),
            mass: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
            bias: vec![0.0; n],
            rhs: vec![0.0; n],
            qdd: vec![0.0; n],
            stuck: vec![false; n],
        }
    }

    /// Writes the initial state for joint positions `q0` [rad] and velocities `qd0` [rad/s]
    /// (rotors aligned with their joints, zero current).
    pub fn initial_state(&self, q0: &[f64], qd0: &[f64], x: &mut [f64]) {
        let n = self.dof();
        x.fill(0.0);
        x[..n].copy_from_slice(q0);
        x[n..2 * n].copy_from_slice(qd0);
        if let Some(r) = self.layout.rotor {
            x[r..r + n].copy_from_slice(q0);
            x[r + n..r + 2 * n].copy_from_slice(qd0);
        }
    }

    /// Motor current [A] of joint `i` in state `x` with drive output `v`; 0 for a torque
    /// drive.
    #[inline]
    pub fn current(&self, i: usize, x: &[f64], v: f64) -> f64 {
        let n = self.dof();
        match &self.rig.joints[i].actuator {
            ActuatorParams::DcMotor { motor, gear, .. } => {
                if motor.inductance > 0.0 {
                    x[self.layout.current.expect("layout has currents") + i]
                } else {
                    let w = if gear.backlash > 0.0 {
                        x[self.layout.rotor.expect("layout has rotors") + n + i]
                    } else {
                        x[n + i]
                    };
                    motor.static_current(v, gear.ratio * w)
                }
            }
            ActuatorParams::Torque(_) => 0.0,
        }
    }

    /// The joint hardware.
    pub fn joint(&self, i: usize) -> &JointRigParams {
        &self.rig.joints[i]
    }

    /// State derivative `dx = f(x)` under held drive outputs `drive` (terminal voltage [V] or
    /// torque [N m] per joint). Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError`] when the mass matrix cannot be factorised (non-finite state).
    pub fn derivative(
        &self,
        data: &mut PlantData<D>,
        drive: &[f64],
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let n = self.dof();
        let (q, rest) = x.split_at(n);
        let qd = &rest[..n];
        let lay = self.layout;

        // Actuator torques at the joints, and the motor-side derivatives.
        for (i, ((rhs, motor), (&v, &w))) in data
            .rhs
            .iter_mut()
            .zip(&self.static_motor)
            .zip(drive.iter().zip(qd))
            .enumerate()
        {
            *rhs = match *motor {
                Some((k_v, k_w)) => {
                    if let Some(c) = lay.current {
                        dx[c + i] = 0.0;
                    }
                    k_v * v - k_w * w
                }
                None => self.actuator_torque(i, v, x, dx),
            };
        }

        self.robot
            .mass_matrix_and_bias(&mut data.robot, q, qd, &mut data.mass, &mut data.bias);
        let solve_here = !self.stick_slip;
        for (i, (rhs, (&bias, &w))) in data
            .rhs
            .iter_mut()
            .zip(data.bias.iter().zip(qd))
            .enumerate()
        {
            data.mass[(i, i)] += self.armature[i];
            *rhs -= bias;
            if solve_here && self.friction[i] {
                *rhs -= self.rig.joints[i].friction.torque(w);
            }
        }

        let (x_rate, rest) = dx.split_at_mut(n);
        let qdd = &mut rest[..n];
        // Element copies: for a handful of joints they beat a call to memcpy.
        for (o, &v) in x_rate.iter_mut().zip(qd) {
            *o = v;
        }
        let solution = if self.stick_slip {
            self.solve_with_stiction(data, qd)?;
            &data.qdd
        } else {
            solve_spd(&mut data.mass, &mut data.rhs)?;
            &data.rhs
        };
        for (o, &v) in qdd.iter_mut().zip(solution) {
            *o = v;
        }
        // Rotor slots of rigid-gear joints follow their joint.
        if let Some(r) = lay.rotor {
            for i in 0..n {
                if !self.rig.joints[i].actuator.has_backlash() {
                    dx[r + i] = qd[i];
                    dx[r + n + i] = dx[n + i];
                }
            }
        }
        Ok(())
    }

    /// Torque at joint `i` from its actuator in the general case (inductance, backlash, torque
    /// drive), writing the motor-side derivatives into `dx`.
    fn actuator_torque(&self, i: usize, drive: f64, x: &[f64], dx: &mut [f64]) -> f64 {
        let n = self.dof();
        let lay = self.layout;
        let (q, qd) = (x[i], x[n + i]);
        match &self.rig.joints[i].actuator {
            ActuatorParams::DcMotor { motor, gear, .. } => {
                let backlash = gear.backlash > 0.0;
                let w = if backlash {
                    x[lay.rotor.expect("rotor block") + n + i]
                } else {
                    qd
                };
                let w_m = gear.ratio * w;
                let current = if motor.inductance > 0.0 {
                    let c = lay.current.expect("current block") + i;
                    dx[c] = motor.current_rate(drive, x[c], w_m);
                    x[c]
                } else {
                    if let Some(c) = lay.current {
                        dx[c + i] = 0.0;
                    }
                    motor.static_current(drive, w_m)
                };
                let tau_m = gear.ratio * motor.torque_constant * current;
                if backlash {
                    let r = lay.rotor.expect("rotor block");
                    let tau_c = gear.coupling_torque(x[r + i], w, q, qd);
                    dx[r + i] = w;
                    dx[r + n + i] = (tau_m - tau_c) / gear.reflected_inertia(motor.rotor_inertia);
                    tau_c
                } else {
                    tau_m
                }
            }
            ActuatorParams::Torque(_) => {
                if let Some(c) = lay.current {
                    dx[c + i] = 0.0;
                }
                drive
            }
        }
    }

    /// Solves for `qdd` (into `data.qdd`) with Karnopp stick-slip friction: `data.rhs` holds
    /// `tau_act - h` and `data.mass` the total mass matrix on entry.
    fn solve_with_stiction(
        &self,
        data: &mut PlantData<D>,
        qd: &[f64],
    ) -> Result<(), DynamicsError> {
        let n = self.dof();
        for i in 0..n {
            let f = &self.rig.joints[i].friction;
            data.stuck[i] = f.may_stick(qd[i]);
            if !data.stuck[i] {
                data.rhs[i] -= f.torque(qd[i]);
            }
        }
        // Each pass either accepts every stuck joint or releases at least one: at most n + 1.
        for _ in 0..=n {
            data.factor.copy_from(&data.mass);
            data.qdd.copy_from_slice(&data.rhs);
            for i in 0..n {
                if data.stuck[i] {
                    for j in 0..n {
                        data.factor[(i, j)] = 0.0;
                        data.factor[(j, i)] = 0.0;
                    }
                    data.factor[(i, i)] = 1.0;
                    data.qdd[i] = 0.0;
                }
            }
            solve_spd(&mut data.factor, &mut data.qdd)?;
            let mut released = false;
            for i in 0..n {
                if !data.stuck[i] {
                    continue;
                }
                // Friction needed to hold joint i: what is left of its equation.
                let mut hold = data.rhs[i];
                for j in 0..n {
                    hold -= data.mass[(i, j)] * data.qdd[j];
                }
                let f = &self.rig.joints[i].friction;
                if hold.abs() > f.stiction {
                    data.stuck[i] = false;
                    data.rhs[i] -= f.breakaway_torque(qd[i], hold);
                    released = true;
                }
            }
            if !released {
                return Ok(());
            }
        }
        Ok(())
    }
}

/// Solves `A x = b` in place for symmetric positive-definite `A` (overwritten by its factor),
/// with a closed form for 2 x 2. Does not allocate.
#[inline]
fn solve_spd(a: &mut DMatrix<f64>, b: &mut [f64]) -> Result<(), DynamicsError> {
    if a.nrows() == 2 {
        let x = solve_2x2(a[(0, 0)], a[(0, 1)], a[(1, 1)], [b[0], b[1]])?;
        b[..2].copy_from_slice(&x);
        return Ok(());
    }
    cholesky_in_place(a)?;
    cholesky_solve_in_place(a, b);
    Ok(())
}

/// Solves `[[a11, a12], [a12, a22]] x = b` for a positive-definite matrix, by Cramer's rule.
/// A matrix that is not positive definite is reported as [`cholesky_in_place`] reports it:
/// the first pivot that is not positive, `a11` or `a22 - a12² / a11 = det / a11`.
#[inline]
fn solve_2x2(a11: f64, a12: f64, a22: f64, b: [f64; 2]) -> Result<[f64; 2], DynamicsError> {
    let (x, positive) = solve_2x2_lanes(a11, a12, a22, b);
    if !positive {
        let det = a11 * a22 - a12 * a12;
        return Err(DynamicsError::NotPositiveDefinite {
            pivot: usize::from(a11 > 0.0),
            value: if a11 > 0.0 { det / a11 } else { a11 },
        });
    }
    Ok(x)
}

/// [`solve_2x2`] lane by lane, with the lanes whose matrix is positive definite.
#[inline(always)]
fn solve_2x2_lanes<T: Real>(a11: T, a12: T, a22: T, [b1, b2]: [T; 2]) -> ([T; 2], T::Mask) {
    let det = a11 * a22 - a12 * a12;
    let zero = T::splat(0.0);
    let positive = a11.gt(zero) & det.gt(zero);
    (
        [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det],
        positive,
    )
}
