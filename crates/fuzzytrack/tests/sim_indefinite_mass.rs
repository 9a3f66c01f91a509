//! A mass matrix that is not positive definite is refused by the plant, and the error names
//! the quantity that failed: the first non-positive pivot of its Cholesky factorisation, the
//! same whether the plant solves a 2 x 2 system in closed form or factorises a larger one.
//!
//! No validated model reaches this (`Planar2::new` and the chain refuse inertias that can
//! make `M(q)` singular), so the models here are a constant matrix behind [`Dynamics`].

use fuzzytrack::model::{Dynamics, DynamicsError};
use fuzzytrack::rig::RigParams;
use fuzzytrack::sim::Plant;
use nalgebra::DMatrix;

/// A "robot" with a constant mass matrix and no bias torques.
#[derive(Debug, Clone)]
struct ConstantMass(DMatrix<f64>);

impl Dynamics for ConstantMass {
    type Data = ();
    fn dof(&self) -> usize {
        self.0.nrows()
    }
    fn make_data(&self) {}
    fn mass_matrix(&self, _: &mut (), _: &[f64], m: &mut DMatrix<f64>) {
        m.copy_from(&self.0);
    }
    fn coriolis_matrix(&self, _: &mut (), _: &[f64], _: &[f64], c: &mut DMatrix<f64>) {
        c.fill(0.0);
    }
    fn gravity(&self, _: &mut (), _: &[f64], g: &mut [f64]) {
        g.fill(0.0);
    }
    fn bias(&self, _: &mut (), _: &[f64], _: &[f64], b: &mut [f64]) {
        b.fill(0.0);
    }
    fn inverse_dynamics(&self, _: &mut (), _: &[f64], _: &[f64], qdd: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice((&self.0 * DMatrix::from_column_slice(qdd.len(), 1, qdd)).as_slice());
    }
    fn forward_dynamics(
        &self,
        _: &mut (),
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> Result<(), DynamicsError> {
        unreachable!("the plant solves M qdd = rhs itself")
    }
    fn kinetic_energy(&self, _: &mut (), _: &[f64], qd: &[f64]) -> f64 {
        let v = DMatrix::from_column_slice(qd.len(), 1, qd);
        0.5 * (v.transpose() * &self.0 * &v)[(0, 0)]
    }
    fn potential_energy(&self, _: &mut (), _: &[f64]) -> f64 {
        0.0
    }
}

/// `Plant::derivative` at rest with zero drive outputs, on torque drives (no rotor inertia
/// is added to the diagonal).
fn derivative(mass: DMatrix<f64>) -> Result<(), DynamicsError> {
    let n = mass.nrows();
    let plant = Plant::new(ConstantMass(mass), RigParams::textbook(n)).unwrap();
    assert!(plant.armature().iter().all(|&a| a == 0.0));
    let mut data = plant.make_data();
    let x = vec![0.0; plant.layout().len];
    let mut dx = vec![0.0; x.len()];
    plant.derivative(&mut data, &vec![0.0; n], &x, &mut dx)
}

/// `[[4, 4], [4, 3]]`: `a11 = 4 > 0`, `det = 12 - 16 = -4`. Cholesky: `l11 = 2`,
/// `l21 = 4 / 2 = 2`, pivot 1 `= 3 - 2² = -1` (`= det / a11`). Every number is exact in
/// binary, so the comparisons are too; `a11` (4) and `det` (-4) both differ from the pivot.
#[test]
fn an_indefinite_2x2_mass_matrix_names_its_second_pivot() {
    let m = DMatrix::from_row_slice(2, 2, &[4.0, 4.0, 4.0, 3.0]);
    let err = derivative(m).unwrap_err();
    assert_eq!(
        err,
        DynamicsError::NotPositiveDefinite {
            pivot: 1,
            value: -1.0
        }
    );
    let text = err.to_string();
    assert!(
        text.contains("not positive definite") && text.contains("pivot 1 is -1e0"),
        "{text}"
    );
}

/// The same block, with a third, decoupled joint of unit inertia after it: the plant now
/// factorises by Cholesky, which stops at the same pivot with the same value.
#[test]
fn the_cholesky_path_names_the_same_pivot() {
    let m = DMatrix::from_row_slice(3, 3, &[4.0, 4.0, 0.0, 4.0, 3.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(
        derivative(m).unwrap_err(),
        DynamicsError::NotPositiveDefinite {
            pivot: 1,
            value: -1.0
        }
    );
}

/// A singular matrix (`[[4, 4], [4, 4]]`, `det = 0`, pivot 1 `= 4 - 2² = 0`) is refused
/// too, and a non-positive first diagonal entry is pivot 0 with its own value.
#[test]
fn a_singular_matrix_and_a_bad_first_entry_are_refused() {
    let singular = DMatrix::from_row_slice(2, 2, &[4.0, 4.0, 4.0, 4.0]);
    assert_eq!(
        derivative(singular).unwrap_err(),
        DynamicsError::NotPositiveDefinite {
            pivot: 1,
            value: 0.0
        }
    );
    for n in [2, 3] {
        let mut m = DMatrix::identity(n, n);
        m[(0, 0)] = -2.0;
        assert_eq!(
            derivative(m).unwrap_err(),
            DynamicsError::NotPositiveDefinite {
                pivot: 0,
                value: -2.0
            },
            "{n} joints"
        );
    }
    // And a positive-definite one is solved: qdd = M⁻¹ 0 = 0.
    assert!(derivative(DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 3.0])).is_ok());
}
