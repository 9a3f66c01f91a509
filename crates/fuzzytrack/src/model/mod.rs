//! Rigid-body dynamics of a manipulator.
//!
//! The equation of motion is the paper's eq. (1) without the friction term (friction belongs to
//! the rig, not to the rigid body):
//!
//! ```text
//! M(q) qdd + C(q, qd) qd + g(q) = tau
//! ```
//!
//! with `q`, `qd`, `qdd` joint positions [rad, or m for prismatic joints], velocities and
//! accelerations, `M` the symmetric positive-definite mass matrix [kg m²], `C` the Coriolis and
//! centrifugal matrix (chosen so that `dM/dt - 2C` is skew-symmetric), `g` the gravity torques
//! [N m] and `tau` the joint torques [N m].
//!
//! A model is immutable; every computation writes into caller-provided outputs and uses a
//! workspace ([`Dynamics::Data`]) made once by [`Dynamics::make_data`]. No method allocates.

pub mod base_params;
pub mod chain;
#[cfg(feature = "dh")]
pub mod dh;
#[cfg(all(feature = "urdf", feature = "dh"))]
pub mod load;
pub mod planar2;
pub mod regressor;
pub mod robot;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use base_params::BaseParameters;
pub use chain::builtin;
pub use chain::{Chain, ChainData, ChainParams, JacobianFrame, PARAMS_PER_JOINT};
#[cfg(all(feature = "urdf", feature = "dh"))]
pub use load::{RobotLoadError, load};
pub use planar2::{Planar2, Planar2Params, Planar2Terms};
pub use regressor::InertialRegressor;
pub use robot::{Robot, RobotData};

use nalgebra::DMatrix;

/// Numerical trouble that a dynamics computation can meet at run time.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The mass matrix (possibly with added armature) is not positive definite at this state,
    /// which only happens for non-finite states.
    #[error("the mass matrix is not positive definite (pivot {pivot} is {value:e})")]
    NotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
        /// Value of the failing pivot: the diagonal entry `a_jj - Σ_{k<j} l_jk²` of the
        /// Cholesky factor before its square root (for 2 x 2: `a11`, then `det / a11`).
        value: f64,
    },
}

/// Rigid-body dynamics of an `n`-joint manipulator, `n` a run-time value.
///
/// All slices have length [`Dynamics::dof`]; all matrices are `dof x dof`. Implementations may
/// panic on wrong lengths (a programming error, checked once at set-up by the callers in this
/// crate), never on values.
pub trait Dynamics: Clone + Send + Sync + std::fmt::Debug {
    /// Preallocated workspace for this model's algorithms.
    type Data: Clone + Send + std::fmt::Debug;

    /// Number of joints.
    fn dof(&self) -> usize;

    /// The closed-form two-link arm, if this model is one (the simulation then takes a
    /// fixed-size fast path). `None` by default.
    fn as_planar2(&self) -> Option<&Planar2> {
        None
    }

    /// Creates the workspace. Allocates; call once.
    fn make_data(&self) -> Self::Data;

    /// Mass matrix `M(q)` [kg m²]. Does not allocate.
    fn mass_matrix(&self, data: &mut Self::Data, q: &[f64], mass: &mut DMatrix<f64>);

    /// Coriolis and centrifugal matrix `C(q, qd)`, with `dM/dt = C + Cᵀ`. Does not allocate.
    fn coriolis_matrix(
        &self,
        data: &mut Self::Data,
        q: &[f64],
        qd: &[f64],
        coriolis: &mut DMatrix<f64>,
    );

    /// Gravity torques `g(q)` [N m]. Does not allocate.
    fn gravity(&self, data: &mut Self::Data, q: &[f64], gravity: &mut [f64]);

    /// Bias torques `C(q, qd) qd + g(q)` [N m]: the inverse dynamics at zero acceleration.
    /// Does not allocate.
    fn bias(&self, data: &mut Self::Data, q: &[f64], qd: &[f64], bias: &mut [f64]);

    /// `M(q)` and `C(q, qd) qd + g(q)` together, for forward dynamics by a solve (the
    /// simulated plant's hot path). Models override it when both share work (the closed form
    /// shares its trigonometry). Does not allocate.
    fn mass_matrix_and_bias(
        &self,
        data: &mut Self::Data,
        q: &[f64],
        qd: &[f64],
        mass: &mut DMatrix<f64>,
        bias: &mut [f64],
    ) {
        self.mass_matrix(data, q, mass);
        self.bias(data, q, qd, bias);
    }

    /// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` [N m]. Does not allocate.
    fn inverse_dynamics(
        &self,
        data: &mut Self::Data,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    );

    /// Forward dynamics `qdd = M(q)⁻¹ (tau - C(q, qd) qd - g(q))`. Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError::NotPositiveDefinite`] when the state is such that the mass matrix
    /// cannot be factorised (only for non-finite input).
    fn forward_dynamics(
        &self,
        data: &mut Self::Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError>;

    /// Kinetic energy `½ qdᵀ M(q) qd` [J]. Does not allocate.
    fn kinetic_energy(&self, data: &mut Self::Data, q: &[f64], qd: &[f64]) -> f64;

    /// Potential energy in the gravity field [J], zero at the configuration where every link
    /// frame sits at the base height. Does not allocate.
    fn potential_energy(&self, data: &mut Self::Data, q: &[f64]) -> f64;
}

/// In-place Cholesky factorisation `A = L Lᵀ` of a symmetric positive-definite matrix stored
/// column-major in `a` (`n x n`); the lower triangle is overwritten by `L`, the strict upper
/// triangle is left alone. Does not allocate.
///
/// nalgebra's `Cholesky` consumes its matrix, which would allocate a copy on every control
/// period; this is the same algorithm on borrowed storage.
///
/// # Errors
/// [`DynamicsError::NotPositiveDefinite`] with the failing pivot.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> Result<(), DynamicsError> {
    let n = a.nrows();
    debug_assert_eq!(n, a.ncols());
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(DynamicsError::NotPositiveDefinite { pivot: j, value: d });
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`x` overwrites `b`) with the factor from
/// [`cholesky_in_place`]. Does not allocate.
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_known_system() {
        // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]], x = (1, -2, 0.5).
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0]);
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[(i, j)] * x[j]).sum())
            .collect();
        let mut l = a.clone();
        cholesky_in_place(&mut l).unwrap();
        cholesky_solve_in_place(&l, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(matches!(
            cholesky_in_place(&mut a),
            Err(DynamicsError::NotPositiveDefinite { pivot: 1, .. })
        ));
        let mut a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert!(cholesky_in_place(&mut a).is_err());
    }
}
