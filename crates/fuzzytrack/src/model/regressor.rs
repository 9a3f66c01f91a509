//! The joint-torque regressor: inverse dynamics written as a product that is linear in the
//! inertial parameters,
//!
//! ```text
//! tau = M(q) qdd + C(q, qd) qd + g(q) = Y(q, qd, qdd) pi
//! ```
//!
//! with `Y` the `n x p` regressor and `pi` the `p` inertial parameters of the model (Atkeson,
//! An & Hollerbach 1986; Pinocchio's `computeJointTorqueRegressor`). The regressor does not
//! depend on the masses and inertias at all, only on the kinematics, so a model with other
//! inertial parameters but the same geometry has the same `Y`.
//!
//! Parameter layouts:
//!
//! - [`Chain`](super::Chain): 11 per joint `i`, in this order:
//!   - link `i`'s mass `m` [kg];
//!   - its first moments `mx, my, mz = m c` [kg m];
//!   - its inertia about the origin of its own frame, `ixx, ixy, iyy, ixz, iyz, izz` [kg m²]
//!     (Pinocchio's order of `toDynamicParameters`), in the frame of its source (URDF link or
//!     DH frame);
//!   - the joint's `armature` [kg m²].
//! - [`Planar2`](super::Planar2): 3 per link, `m`, `mx = m l_c`, `izz = I + m l_c²` (the
//!   inertia about the link's joint axis); the closed form has no `my` (its centres of mass
//!   lie on the links).
//!
//! Not every parameter changes the torques, and some change them only in fixed combinations:
//! [`super::base_params`] finds the base parameters, the combinations that do.

use nalgebra::DMatrix;

use super::{Dynamics, Planar2, Robot, RobotData};

/// A model whose inverse dynamics is linear in its inertial parameters.
pub trait InertialRegressor: Dynamics {
    /// Number of inertial parameters `p`.
    fn inertial_param_count(&self) -> usize;

    /// Names of the inertial parameters, in layout order (`upper_arm.m`, `shoulder.armature`,
    /// ...; see the module doc).
    fn inertial_param_names(&self) -> Vec<String>;

    /// This model's inertial parameters `pi`, in layout order. Allocates.
    fn inertial_params(&self) -> Vec<f64>;

    /// The regressor `Y(q, qd, qdd)` into `y` (`dof x p`), so that `Y pi` is the inverse
    /// dynamics. Does not allocate.
    fn regressor(
        &self,
        data: &mut Self::Data,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: &mut DMatrix<f64>,
    );
}

impl InertialRegressor for Planar2 {
    fn inertial_param_count(&self) -> usize {
        6
    }

    fn inertial_param_names(&self) -> Vec<String> {
        [
            "link1.m",
            "link1.mx",
            "link1.izz",
            "link2.m",
            "link2.mx",
            "link2.izz",
        ]
        .map(String::from)
        .to_vec()
    }

    fn inertial_params(&self) -> Vec<f64> {
        let p = self.params();
        let mut pi = Vec::with_capacity(6);
        for i in 0..2 {
            let (m, c) = (p.mass[i], p.com[i]);
            pi.extend([m, m * c, p.inertia[i] + m * c * c]);
        }
        pi
    }

    /// The closed form, from the equations of [`super::planar2`] written with
    /// `mx_i = m_i lc_i` and `izz_i = I_i + m_i lc_i²`:
    ///
    /// ```text
    /// tau1 = izz1 qdd1 + mx1 g c1 + m2 (l1² qdd1 + l1 g c1) + izz2 (qdd1 + qdd2)
    ///      + mx2 (l1 (c2 (2 qdd1 + qdd2) - s2 qd2 (2 qd1 + qd2)) + g c12)
    /// tau2 = izz2 (qdd1 + qdd2) + mx2 (l1 (c2 qdd1 + s2 qd1²) + g c12)
    /// ```
    ///
    /// `m1` never appears: the first link's mass acts only through `mx1` and `izz1`.
    fn regressor(&self, _: &mut (), q: &[f64], qd: &[f64], qdd: &[f64], y: &mut DMatrix<f64>) {
        let p = self.params();
        let l1 = p.length[0];
        let g = p.gravity;
        let (s2, c2) = q[1].sin_cos();
        let (c1, c12) = if g == 0.0 {
            (0.0, 0.0)
        } else {
            (q[0].cos(), (q[0] + q[1]).cos())
        };
        let (qd1, qd2) = (qd[0], qd[1]);
        let (qdd1, qdd2) = (qdd[0], qdd[1]);
        let both = qdd1 + qdd2;
        // Row 1.
        y[(0, 0)] = 0.0;
        y[(0, 1)] = g * c1;
        y[(0, 2)] = qdd1;
        y[(0, 3)] = l1 * l1 * qdd1 + l1 * g * c1;
        y[(0, 4)] = l1 * (c2 * (2.0 * qdd1 + qdd2) - s2 * qd2 * (2.0 * qd1 + qd2)) + g * c12;
        y[(0, 5)] = both;
        // Row 2.
        y[(1, 0)] = 0.0;
        y[(1, 1)] = 0.0;
        y[(1, 2)] = 0.0;
        y[(1, 3)] = 0.0;
        y[(1, 4)] = l1 * (c2 * qdd1 + s2 * qd1 * qd1) + g * c12;
        y[(1, 5)] = both;
    }
}

impl InertialRegressor for Robot {
    fn inertial_param_count(&self) -> usize {
        match self {
            Self::Planar2(m) => m.inertial_param_count(),
            Self::Chain(m) => m.inertial_param_count(),
        }
    }

    fn inertial_param_names(&self) -> Vec<String> {
        match self {
            Self::Planar2(m) => m.inertial_param_names(),
            Self::Chain(m) => m.inertial_param_names(),
        }
    }

    fn inertial_params(&self) -> Vec<f64> {
        match self {
            Self::Planar2(m) => m.inertial_params(),
            Self::Chain(m) => m.inertial_params(),
        }
    }

    fn regressor(
        &self,
        data: &mut RobotData,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: &mut DMatrix<f64>,
    ) {
        match (self, data) {
            (Self::Planar2(m), RobotData::Planar2(d)) => m.regressor(d, q, qd, qdd, y),
            (Self::Chain(m), RobotData::Chain(d)) => m.regressor(d, q, qd, qdd, y),
            #[allow(unreachable_patterns)]
            _ => panic!("robot workspace of another model"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar2_parameters_follow_their_definitions() {
        let m = Planar2::paper();
        let pi = m.inertial_params();
        // Table 2: link 2 has m = 0.096, lc = 0.1025, I = 0.00033.
        assert_eq!(pi[3], 0.096);
        assert!((pi[4] - 0.096 * 0.1025).abs() < 1e-16);
        assert!((pi[5] - (0.00033 + 0.096 * 0.1025 * 0.1025)).abs() < 1e-16);
        assert_eq!(m.inertial_param_names().len(), m.inertial_param_count());
    }
}
