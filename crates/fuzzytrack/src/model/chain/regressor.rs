//! The joint-torque regressor of a serial chain (Atkeson, An & Hollerbach 1986; Pinocchio's
//! `computeJointTorqueRegressor`).
//!
//! The forward pass of [`Chain::rnea`] gives each body's spatial velocity `v_j` and
//! acceleration `a_j` (gravity included as a base acceleration). Body `j`'s net force is
//! linear in its ten inertial parameters `pi_j = (m, mx, my, mz, ixx, ixy, iyy, ixz, iyz,
//! izz)`:
//!
//! ```text
//! f_j = I_j a_j + v_j ×* I_j v_j = Σ_k Y_body,k(v_j, a_j) pi_j,k
//! ```
//!
//! where column `k` is that same expression evaluated with the "inertia" whose only non-zero
//! parameter is `pi_j,k = 1` (the expression is linear, so this is exact). Joint `i` carries
//! the forces of every body `j >= i`, so the regressor's block `(i, j)` is
//! `S_iᵀ X*_{i<-j} Y_body(v_j, a_j)`: each column is carried from body `j` down to the base
//! one joint transform at a time and projected on every joint axis on the way. The
//! armature column of joint `i` is `qdd_i` in row `i`.
//!
//! Body regressors are formed in the link frames of the source, so that the parameters are
//! those of the URDF or DH file, and carried to the joint frames by a rotation.

use nalgebra::DMatrix;

use super::spatial::{Force, Inertia, Se3};
use super::{Chain, ChainData, display_name};
use crate::model::regressor::InertialRegressor;

/// Inertial parameters per joint: ten of the link, the joint's armature.
pub const PARAMS_PER_JOINT: usize = 11;

/// Names of the per-link parameters, in layout order.
const LINK_PARAMS: [&str; 10] = [
    "m", "mx", "my", "mz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz",
];

/// The "inertia" whose only non-zero parameter is number `k` of [`LINK_PARAMS`].
fn unit_inertia(k: usize) -> Inertia {
    let mut y = Inertia::ZERO;
    match k {
        0 => y.m = 1.0,
        1..=3 => y.h[k - 1] = 1.0,
        _ => {
            // ixx, ixy, iyy, ixz, iyz, izz: the (row, col) of each in the symmetric matrix.
            let (r, c) = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)][k - 4];
            y.i_o[(r, c)] = 1.0;
            y.i_o[(c, r)] = 1.0;
        }
    }
    y
}

impl InertialRegressor for Chain {
    fn inertial_param_count(&self) -> usize {
        PARAMS_PER_JOINT * self.dof()
    }

    fn inertial_param_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.inertial_param_count());
        for i in 0..self.dof() {
            let link = display_name(&self.link(i).name, i);
            names.extend(LINK_PARAMS.iter().map(|p| format!("{link}.{p}")));
            names.push(format!("{}.armature", display_name(&self.joint(i).name, i)));
        }
        names
    }

    fn inertial_params(&self) -> Vec<f64> {
        let mut pi = Vec::with_capacity(self.inertial_param_count());
        for i in 0..self.dof() {
            let l = self.link(i);
            let y = Inertia::from_com(l.mass, l.com, l.inertia);
            let o = &y.i_o;
            pi.extend([
                y.m,
                y.h.x,
                y.h.y,
                y.h.z,
                o[(0, 0)],
                o[(0, 1)],
                o[(1, 1)],
                o[(0, 2)],
                o[(1, 2)],
                o[(2, 2)],
                self.armature()[i],
            ]);
        }
        pi
    }

    /// Does not allocate.
    fn regressor(
        &self,
        data: &mut ChainData,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: &mut DMatrix<f64>,
    ) {
        Chain::regressor(self, data, q, qd, qdd, y);
    }
}

impl Chain {
    /// The joint-torque regressor `Y(q, qd, qdd)` into `y` (`dof x 11 dof`, see the module
    /// doc), so that `Y pi = rnea(q, qd, qdd)` with `pi` from
    /// [`InertialRegressor::inertial_params`]. Does not allocate.
    pub fn regressor(
        &self,
        data: &mut ChainData,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        y: &mut DMatrix<f64>,
    ) {
        let n = self.dof();
        debug_assert_eq!(y.nrows(), n);
        debug_assert_eq!(y.ncols(), PARAMS_PER_JOINT * n);
        // The forward pass of rnea leaves v_j, a_j and the joint placements in `data`; its
        // torques are not needed (the buffer is borrowed, not allocated).
        let mut tau = std::mem::take(&mut data.tau_bias);
        self.rnea(data, q, qd, qdd, &mut tau);
        data.tau_bias = tau;
        y.fill(0.0);
        for j in 0..n {
            // Link frame j in joint frame j: a rotation about their common origin.
            let link = Se3::from_rotation(self.link_rot[j]);
            let v = link.act_inv_motion(&data.v[j]);
            let a = link.act_inv_motion(&data.a[j]);
            for (k, _) in LINK_PARAMS.iter().enumerate() {
                let unit = unit_inertia(k);
                let h = unit.mul_motion(&v);
                let f_link: Force = unit.mul_motion(&a) + v.cross_force(&h);
                let mut f = link.act_force(&f_link);
                let col = PARAMS_PER_JOINT * j + k;
                for i in (0..=j).rev() {
                    y[(i, col)] = self.project(i, &f);
                    if i > 0 {
                        f = data.li_m_i[i].act_force(&f);
                    }
                }
            }
            y[(j, PARAMS_PER_JOINT * j + 10)] = qdd[j];
        }
    }
}
