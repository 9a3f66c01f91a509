//! A robot chosen at run time: one type over every dynamics model of the crate, so that
//! scenarios, controllers and the simulation can hold "whatever robot the file names" without
//! generics leaking into them. Dispatch is one `match` per call.

use nalgebra::DMatrix;

use super::{Chain, ChainData, Dynamics, DynamicsError, Planar2};

/// Any of the crate's dynamics models.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Robot {
    /// The closed-form planar two-link arm.
    Planar2(Planar2),
    /// A serial chain (from URDF, DH or a built-in robot).
    Chain(Box<Chain>),
}

/// Workspace of a [`Robot`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum RobotData {
    /// Workspace of [`Robot::Planar2`].
    Planar2(()),
    /// Workspace of [`Robot::Chain`].
    Chain(Box<ChainData>),
}

impl From<Planar2> for Robot {
    fn from(m: Planar2) -> Self {
        Self::Planar2(m)
    }
}

impl From<Chain> for Robot {
    fn from(m: Chain) -> Self {
        Self::Chain(Box::new(m))
    }
}

impl Robot {
    /// Joint names, base first (`joint1`, `joint2` for the closed-form arm).
    #[must_use]
    pub fn joint_names(&self) -> Vec<String> {
        match self {
            Self::Planar2(_) => vec!["joint1".into(), "joint2".into()],
            Self::Chain(c) => (0..c.dof()).map(|i| c.joint(i).name.clone()).collect(),
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $data:ident, $m:ident, $d:ident => $e:expr) => {
        match ($self, $data) {
            (Robot::Planar2($m), RobotData::Planar2($d)) => $e,
            (Robot::Chain($m), RobotData::Chain($d)) => $e,
            #[allow(unreachable_patterns)]
            _ => panic!("robot workspace of another model"),
        }
    };
}

impl Dynamics for Robot {
    type Data = RobotData;

    fn dof(&self) -> usize {
        match self {
            Self::Planar2(m) => m.dof(),
            Self::Chain(m) => m.dof(),
        }
    }

    fn as_planar2(&self) -> Option<&Planar2> {
        match self {
            Self::Planar2(m) => Some(m),
            Self::Chain(_) => None,
        }
    }

    fn make_data(&self) -> RobotData {
        match self {
            Self::Planar2(m) => {
                let () = m.make_data();
                RobotData::Planar2(())
            }
            Self::Chain(m) => RobotData::Chain(Box::new(m.make_data())),
        }
    }

    fn mass_matrix(&self, data: &mut RobotData, q: &[f64], mass: &mut DMatrix<f64>) {
        dispatch!(self, data, m, d => m.mass_matrix(d, q, mass));
    }

    fn coriolis_matrix(
        &self,
        data: &mut RobotData,
        q: &[f64],
        qd: &[f64],
        coriolis: &mut DMatrix<f64>,
    ) {
        dispatch!(self, data, m, d => m.coriolis_matrix(d, q, qd, coriolis));
    }

    fn gravity(&self, data: &mut RobotData, q: &[f64], gravity: &mut [f64]) {
        dispatch!(self, data, m, d => m.gravity(d, q, gravity));
    }

    fn bias(&self, data: &mut RobotData, q: &[f64], qd: &[f64], bias: &mut [f64]) {
        dispatch!(self, data, m, d => m.bias(d, q, qd, bias));
    }

    fn mass_matrix_and_bias(
        &self,
        data: &mut RobotData,
        q: &[f64],
        qd: &[f64],
        mass: &mut DMatrix<f64>,
        bias: &mut [f64],
    ) {
        dispatch!(self, data, m, d => m.mass_matrix_and_bias(d, q, qd, mass, bias));
    }

    fn inverse_dynamics(
        &self,
        data: &mut RobotData,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) {
        dispatch!(self, data, m, d => m.inverse_dynamics(d, q, qd, qdd, tau));
    }

    fn forward_dynamics(
        &self,
        data: &mut RobotData,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        dispatch!(self, data, m, d => m.forward_dynamics(d, q, qd, tau, qdd))
    }

    fn kinetic_energy(&self, data: &mut RobotData, q: &[f64], qd: &[f64]) -> f64 {
        dispatch!(self, data, m, d => m.kinetic_energy(d, q, qd))
    }

    fn potential_energy(&self, data: &mut RobotData, q: &[f64]) -> f64 {
        dispatch!(self, data, m, d => m.potential_energy(d, q))
    }
}
