//! `fuzzytrack.Robot`: rigid-body dynamics on NumPy arrays.

use fuzzytrack::model::{Chain, Dynamics, JacobianFrame, Robot, dh, urdf};
use nalgebra::{DMatrix, Vector3};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn};
use pyo3::prelude::*;

use crate::arrays::{Samples, output, same_len};
use crate::errors;
use crate::robot_dh;

/// A robot's rigid-body dynamics ``M(q) qdd + C(q, qd) qd + g(q) = tau``.
///
/// Build it with ``Robot.builtin(name)`` (``"planar2"``: the paper's arm in closed form;
/// ``"paper-2link"``, ``"puma560"``, ``"panda"``, ...), ``Robot.from_urdf(path)``,
/// ``Robot.from_dh(path or arrays)`` or ``Robot.load(name_or_path)``. Every algorithm takes one state
/// ``(dof,)`` or a trajectory ``(n, dof)`` (time-major) and returns the same layout; matrices
/// come as ``(dof, dof)`` or ``(n, dof, dof)``. Units: rad, rad/s, rad/s², N m, kg m².
#[pyclass(module = "fuzzytrack", name = "Robot", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub(crate) robot: Robot,
    name: String,
}

fn gravity_vector(g: Option<[f64; 3]>) -> Option<Vector3<f64>> {
    g.map(Vector3::from)
}

fn with_gravity(chain: Chain, g: Option<[f64; 3]>) -> PyResult<Robot> {
    Ok(Robot::from(match gravity_vector(g) {
        Some(g) => chain.with_gravity(g).map_err(errors::robot)?,
        None => chain,
    }))
}

impl PyRobot {
    /// Wraps a library robot; `name` is shown in messages.
    pub(crate) fn wrap(robot: Robot, name: &str) -> Self {
        Self {
            robot,
            name: name.to_owned(),
        }
    }

    fn chain(&self, what: &str) -> PyResult<&Chain> {
        match &self.robot {
            Robot::Chain(c) => Ok(c),
            _ => Err(errors::robot(format!(
                "{}: {what} needs a serial-chain model; the closed form has none (use Robot.builtin(\"paper-2link\"), the same arm as URDF)",
                self.name
            ))),
        }
    }

    fn link(&self, chain: &Chain, link: Option<&str>) -> PyResult<usize> {
        match link {
            None => Ok(chain.dof() - 1),
            Some(name) => chain
                .link_index(name)
                .ok_or_else(|| errors::robot(format!("{}: no link called {name:?}", self.name))),
        }
    }

    /// Applies a per-sample vector function of `k` inputs.
    fn vector_fn<'py>(
        &self,
        py: Python<'py>,
        inputs: &[(&str, &PyArrayLikeDyn<'py, f64, AllowTypeChange>)],
        f: impl Fn(
            &Robot,
            &mut fuzzytrack::model::RobotData,
            &[&[f64]],
            &mut [f64],
        ) -> Result<(), String>
        + Send
        + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.dof();
        let (samples, len) = read_inputs(inputs, n)?;
        let robot = &self.robot;
        let out = py.detach(|| {
            let mut data = robot.make_data();
            let mut out = Array2::zeros((len, n));
            let mut args: Vec<&[f64]> = Vec::with_capacity(samples.len());
            for (k, mut row) in out.rows_mut().into_iter().enumerate() {
                args.clear();
                args.extend(samples.iter().map(|s| s.row(k)));
                f(
                    robot,
                    &mut data,
                    &args,
                    row.as_slice_mut().expect("standard layout"),
                )?;
            }
            Ok::<_, String>(out)
        });
        let out = out.map_err(PyErr::new::<pyo3::exceptions::PyArithmeticError, _>)?;
        Ok(output(py, out, samples[0].single))
    }

    /// Applies a per-sample matrix function.
    fn matrix_fn<'py>(
        &self,
        py: Python<'py>,
        inputs: &[(&str, &PyArrayLikeDyn<'py, f64, AllowTypeChange>)],
        rows: usize,
        f: impl Fn(&Robot, &mut fuzzytrack::model::RobotData, &[&[f64]], &mut DMatrix<f64>)
        + Send
        + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.dof();
        let (samples, len) = read_inputs(inputs, n)?;
        let robot = &self.robot;
        let out = py.detach(|| {
            let mut data = robot.make_data();
            let mut m = DMatrix::zeros(rows, n);
            let mut out = Array3::zeros((len, rows, n));
            let mut args: Vec<&[f64]> = Vec::with_capacity(samples.len());
            for k in 0..len {
                args.clear();
                args.extend(samples.iter().map(|s| s.row(k)));
                f(robot, &mut data, &args, &mut m);
                for i in 0..rows {
                    for j in 0..n {
                        out[(k, i, j)] = m[(i, j)];
                    }
                }
            }
            out
        });
        Ok(if samples[0].single {
            out.index_axis_move(numpy::ndarray::Axis(0), 0)
                .into_pyarray(py)
                .into_any()
        } else {
            out.into_pyarray(py).into_any()
        })
    }
}

#[pymethods]
impl PyRobot {
    /// A robot by name or path, as ``fuzzytrack dynamics ROBOT`` takes it: ``"planar2"``, a
    /// built-in name, a ``.urdf`` file or a DH table (``.toml``). ``gravity`` ``[gx, gy, gz]``
    /// [m/s²] replaces the file's.
    #[staticmethod]
    #[pyo3(signature = (name_or_path, gravity = None))]
    fn load(name_or_path: &str, gravity: Option<[f64; 3]>) -> PyResult<Self> {
        Ok(Self {
            robot: fuzzytrack::model::load(name_or_path, gravity_vector(gravity))
                .map_err(errors::robot)?,
            name: name_or_path.to_owned(),
        })
    }

    /// A built-in robot: ``"planar2"`` (closed form) or one of ``fuzzytrack robots``.
    #[staticmethod]
    #[pyo3(signature = (name, gravity = None))]
    fn builtin(name: &str, gravity: Option<[f64; 3]>) -> PyResult<Self> {
        if name != "planar2" && std::path::Path::new(name).exists() {
            return Err(errors::robot(format!(
                "{name}: Robot.builtin takes a built-in name; use Robot.load or Robot.from_urdf for files"
            )));
        }
        Self::load(name, gravity)
    }

    /// Loads a serial chain from URDF (fixed joints merged; limits, damping, friction read).
    #[staticmethod]
    #[pyo3(signature = (path, gravity = None))]
    fn from_urdf(path: std::path::PathBuf, gravity: Option<[f64; 3]>) -> PyResult<Self> {
        let chain = urdf::from_file(&path).map_err(errors::robot)?;
        Ok(Self {
            robot: with_gravity(chain, gravity)?,
            name: path.display().to_string(),
        })
    }

    /// A serial chain from Denavit-Hartenberg parameters: a DH table file in TOML (``table``
    /// a path, nothing else given), or arrays, one row per joint from the base out:
    ///
    /// - ``table`` ``(n, 4)``: ``[a, alpha, d, theta]`` [m, rad, m, rad]; ``theta`` (revolute)
    ///   or ``d`` (prismatic) is the offset the joint variable adds to;
    /// - ``masses`` ``(n,)`` [kg], ``coms`` ``(n, 3)`` [m] and ``inertias`` ``(n, 3, 3)`` (or
    ///   ``(n, 3)``, the diagonal) [kg m²] about each centre of mass, all in DH frame i;
    /// - ``convention``: ``"standard"`` (Denavit-Hartenberg, Corke's ``RevoluteDH``) or
    ///   ``"modified"`` (Craig, ``RevoluteMDH``: row i holds ``a_(i-1), alpha_(i-1), d_i,
    ///   theta_i``);
    /// - ``joints``: ``"RRP..."`` or a list of ``"revolute"``/``"prismatic"`` (default all
    ///   revolute); ``qlim`` ``(n, 2)``; ``velocity_max``, ``effort_max``, joint-side
    ///   ``armature`` [kg m²], ``damping`` [N m s/rad] and Coulomb ``friction`` [N m]: a number
    ///   or one per joint; ``waive_triangle_inequality``: a bool or one per link;
    ///   ``link_names``, ``joint_names``; ``base_xyz``, ``base_rpy``: frame 0 in the base.
    ///
    /// The arrays are checked by the DH file loader, with its messages: row i is ``link[i]``
    /// (``Robot.from_dh: link[1].mass = -1: ...``).
    ///
    /// >>> r = Robot.from_dh([[0.154, 0, 0, 0], [0.205, 0, 0, 0]], masses=[0.471, 0.096],
    /// ...                   coms=[[0, 0, 0], [-0.1025, 0, 0]],
    /// ...                   inertias=[[1e-6, 0.00093, 0.00093], [1e-6, 0.00033, 0.00033]])
    #[staticmethod]
    #[pyo3(signature = (
        table, masses = None, coms = None, inertias = None, *, convention = "standard",
        joints = None, qlim = None, velocity_max = None, effort_max = None, armature = None,
        damping = None, friction = None, waive_triangle_inequality = None, link_names = None,
        joint_names = None, name = "dh", base_xyz = None, base_rpy = None, gravity = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn from_dh<'py>(
        table: &Bound<'py, PyAny>,
        masses: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        coms: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        inertias: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        convention: &str,
        joints: Option<&Bound<'py, PyAny>>,
        qlim: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        velocity_max: Option<&Bound<'py, PyAny>>,
        effort_max: Option<&Bound<'py, PyAny>>,
        armature: Option<&Bound<'py, PyAny>>,
        damping: Option<&Bound<'py, PyAny>>,
        friction: Option<&Bound<'py, PyAny>>,
        waive_triangle_inequality: Option<&Bound<'py, PyAny>>,
        link_names: Option<Vec<String>>,
        joint_names: Option<Vec<String>>,
        name: &str,
        base_xyz: Option<[f64; 3]>,
        base_rpy: Option<[f64; 3]>,
        gravity: Option<[f64; 3]>,
    ) -> PyResult<Self> {
        if let Ok(path) = table.extract::<std::path::PathBuf>() {
            if masses.is_some() || coms.is_some() || inertias.is_some() {
                return Err(errors::robot(format!(
                    "{}: a DH file holds its masses, centres of mass and inertias; give either the file or the arrays",
                    path.display()
                )));
            }
            let chain = dh::from_file(&path).map_err(errors::robot)?;
            return Ok(Self {
                robot: with_gravity(chain, gravity)?,
                name: path.display().to_string(),
            });
        }
        let (Some(masses), Some(coms), Some(inertias)) = (masses, coms, inertias) else {
            return Err(errors::robot(format!(
                "{}: a DH table of arrays needs masses, coms and inertias",
                robot_dh::ORIGIN
            )));
        };
        let table: PyArrayLikeDyn<'py, f64, AllowTypeChange> = table.extract().map_err(|_| {
            errors::shape(
                "table: expected a DH file or an (n, 4) array of rows [a, alpha, d, theta]",
            )
        })?;
        let arrays = robot_dh::DhArrays {
            table: &table,
            masses: &masses,
            coms: &coms,
            inertias: &inertias,
            convention,
            joints,
            qlim: qlim.as_ref(),
            per_joint: [
                ("velocity_max", velocity_max),
                ("effort_max", effort_max),
                ("armature", armature),
                ("damping", damping),
                ("friction", friction),
            ],
            waive_triangle_inequality,
            link_names,
            joint_names,
            name,
            base_placement: (base_xyz.is_some() || base_rpy.is_some())
                .then(|| (base_xyz.unwrap_or_default(), base_rpy.unwrap_or_default())),
        };
        let chain = robot_dh::chain(&arrays)?;
        Ok(Self {
            robot: with_gravity(chain, gravity)?,
            name: name.to_owned(),
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Joint names, base first.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot.joint_names()
    }

    /// Inverse dynamics by recursive Newton-Euler: ``tau = M qdd + C qd + g`` [N m].
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        qd: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        qdd: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.vector_fn(
            py,
            &[("q", &q), ("qd", &qd), ("qdd", &qdd)],
            |r, d, a, out| {
                r.inverse_dynamics(d, a[0], a[1], a[2], out);
                Ok(())
            },
        )
    }

    /// Forward dynamics ``qdd = M⁻¹ (tau - C qd - g)`` [rad/s²]: the articulated-body
    /// algorithm for chains, a solve with the closed-form mass matrix for ``planar2``.
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        qd: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        tau: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.vector_fn(
            py,
            &[("q", &q), ("qd", &qd), ("tau", &tau)],
            |r, d, a, out| {
                r.forward_dynamics(d, a[0], a[1], a[2], out)
                    .map_err(|e| format!("forward dynamics failed: {e}"))
            },
        )
    }

    /// Mass matrix ``M(q)`` by the composite rigid-body algorithm [kg m²].
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.dof();
        self.matrix_fn(py, &[("q", &q)], n, |r, d, a, m| r.mass_matrix(d, a[0], m))
    }

    /// Coriolis and centrifugal matrix ``C(q, qd)``, with ``dM/dt = C + Cᵀ``.
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        qd: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.robot.dof();
        self.matrix_fn(py, &[("q", &q), ("qd", &qd)], n, |r, d, a, m| {
            r.coriolis_matrix(d, a[0], a[1], m);
        })
    }

    /// Gravity torques ``g(q)`` [N m].
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.vector_fn(py, &[("q", &q)], |r, d, a, out| {
            r.gravity(d, a[0], out);
            Ok(())
        })
    }

    /// Bias torques ``C(q, qd) qd + g(q)`` [N m].
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        qd: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.vector_fn(py, &[("q", &q), ("qd", &qd)], |r, d, a, out| {
            r.bias(d, a[0], a[1], out);
            Ok(())
        })
    }

    /// Placement of a link (default: the last) in the base frame at ``q``: a 4x4
    /// homogeneous transform ``(4, 4)``, or ``(n, 4, 4)`` for ``(n, dof)`` positions.
    #[pyo3(signature = (q, link = None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        link: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let chain = self.chain("fk")?;
        let i = self.link(chain, link)?;
        let q = Samples::read(&q, chain.dof(), "q")?;
        let mut data = chain.make_data();
        let mut out = Array3::zeros((q.len(), 4, 4));
        for k in 0..q.len() {
            chain.forward_kinematics(&mut data, q.row(k));
            let x = chain.link_placement(&data, i);
            for r in 0..3 {
                for c in 0..3 {
                    out[(k, r, c)] = x.rot[(r, c)];
                }
                out[(k, r, 3)] = x.trans[r];
            }
            out[(k, 3, 3)] = 1.0;
        }
        Ok(if q.single {
            out.index_axis_move(numpy::ndarray::Axis(0), 0)
                .into_pyarray(py)
                .into_any()
        } else {
            out.into_pyarray(py).into_any()
        })
    }

    /// Geometric Jacobian ``(6, dof)`` of a link (default: the last), rows angular then
    /// linear; ``frame`` ``"local_world_aligned"`` (the textbook's, default), ``"world"`` or
    /// ``"local"`` (Pinocchio's names).
    #[pyo3(signature = (q, link = None, frame = "local_world_aligned"))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        link: Option<&str>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let chain = self.chain("jacobian")?;
        let i = self.link(chain, link)?;
        let n = chain.dof();
        if q.len() != n {
            return Err(errors::shape(format!(
                "q: {} values, the robot has {n} joints",
                q.len()
            )));
        }
        let frame = match frame {
            "local_world_aligned" => JacobianFrame::LocalWorldAligned,
            "world" => JacobianFrame::World,
            "local" => JacobianFrame::Local,
            other => {
                return Err(errors::param(format!(
                    "frame {other:?}: expected \"local_world_aligned\", \"world\" or \"local\""
                )));
            }
        };
        let mut data = chain.make_data();
        let mut jac = DMatrix::zeros(6, n);
        chain.jacobian(&mut data, &q, i, frame, &mut jac);
        let out = Array2::from_shape_fn((6, n), |(r, c)| jac[(r, c)]);
        Ok(out.into_pyarray(py).into_any())
    }

    pub(crate) fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, dof={}, joints={:?})",
            self.name,
            self.robot.dof(),
            self.robot.joint_names()
        )
    }
}

/// Reads every named input as `n`-wide samples and checks they have one length.
fn read_inputs<'a, 'py>(
    inputs: &'a [(&str, &'a PyArrayLikeDyn<'py, f64, AllowTypeChange>)],
    n: usize,
) -> PyResult<(Vec<Samples<'a>>, usize)> {
    let samples: Vec<Samples> = inputs
        .iter()
        .map(|(name, x)| Samples::read(x, n, name))
        .collect::<PyResult<_>>()?;
    let named: Vec<(&str, &Samples)> = inputs.iter().map(|(k, _)| *k).zip(samples.iter()).collect();
    let len = same_len(&named)?;
    Ok((samples, len))
}
