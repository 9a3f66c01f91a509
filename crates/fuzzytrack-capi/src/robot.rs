//! Robot handles: a dynamics model with its preallocated workspace.

use std::ffi::c_char;

use fuzzytrack::model::{Dynamics, Robot, RobotData, dh, urdf};
use nalgebra::DMatrix;

use crate::error::{
    FT_ERROR_NUMERICAL, Failure, FtStatus, deref_mut, emit, expect_len, free, guard, quiet, slice,
    slice_mut, string,
};

/// A robot's rigid-body dynamics (opaque) with its workspace. Made by
/// [`ft_robot_from_urdf`], [`ft_robot_from_dh`] or [`ft_robot_builtin`]; freed by
/// [`ft_robot_free`].
pub struct FtRobot {
    pub(crate) robot: Robot,
    data: RobotData,
    /// `n x n` output buffer (nalgebra is column-major; the API is row-major).
    matrix: DMatrix<f64>,
}

impl FtRobot {
    fn new(robot: Robot) -> Self {
        let n = robot.dof();
        Self {
            data: robot.make_data(),
            matrix: DMatrix::zeros(n, n),
            robot,
        }
    }

    pub(crate) fn dof(&self) -> usize {
        self.robot.dof()
    }
}

fn made(out: *mut *mut FtRobot, load: impl FnOnce() -> Result<Robot, Failure>) -> FtStatus {
    guard(|| {
        // SAFETY: `out` is null or a writable pointer (caller's promise).
        let out = unsafe { deref_mut(out, "out") }?;
        let r = load()?;
        emit(out, FtRobot::new(r));
        Ok(())
    })
}

/// Loads a serial chain from a URDF file (fixed joints merged; limits, damping, friction read).
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_from_urdf(
    path: *const c_char,
    out: *mut *mut FtRobot,
) -> FtStatus {
    made(out, || {
        // SAFETY: forwarded caller promise.
        let path = unsafe { string(path, "path") }?;
        Ok(Robot::from(
            urdf::from_file(path).map_err(Failure::bad_input)?,
        ))
    })
}

/// Loads a serial chain from a standard or modified DH table in TOML.
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_from_dh(path: *const c_char, out: *mut *mut FtRobot) -> FtStatus {
    made(out, || {
        // SAFETY: forwarded caller promise.
        let path = unsafe { string(path, "path") }?;
        Ok(Robot::from(
            dh::from_file(path).map_err(Failure::bad_input)?,
        ))
    })
}

/// A robot by name, as `fuzzytrack dynamics NAME` takes it: `"planar2"` (the paper's arm in
/// closed form, Table 2), a built-in robot (`"paper-2link"`, `"puma560"`, `"panda"`, ...; see
/// `fuzzytrack robots`), or a path to a URDF or DH file.
///
/// # Safety
/// `name` is a NUL-terminated string; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_builtin(name: *const c_char, out: *mut *mut FtRobot) -> FtStatus {
    made(out, || {
        // SAFETY: forwarded caller promise.
        let name = unsafe { string(name, "name") }?;
        fuzzytrack::model::load(name, None).map_err(Failure::bad_input)
    })
}

/// Frees a robot; `NULL` is ignored. Controllers made from it keep their own copy.
///
/// # Safety
/// `robot` is null or a handle from this library, not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_free(robot: *mut FtRobot) {
    // SAFETY: forwarded caller promise.
    quiet((), || unsafe { free(robot) });
}

/// Number of joints (0 for `NULL`).
///
/// # Safety
/// `robot` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_dof(robot: *const FtRobot) -> usize {
    // SAFETY: forwarded caller promise.
    quiet(0, || unsafe { robot.as_ref() }.map_or(0, FtRobot::dof))
}

/// The handle and its joint count, checked against `dof`.
unsafe fn checked<'a>(robot: *mut FtRobot, dof: usize) -> Result<&'a mut FtRobot, Failure> {
    // SAFETY: forwarded caller promise.
    let r = unsafe { deref_mut(robot, "robot") }?;
    expect_len("dof", dof, r.dof())?;
    Ok(r)
}

fn write_row_major(m: &DMatrix<f64>, out: &mut [f64]) {
    let n = m.nrows();
    for i in 0..n {
        for j in 0..n {
            out[i * n + j] = m[(i, j)];
        }
    }
}

/// Inverse dynamics by recursive Newton-Euler: `tau = M(q) qdd + C(q, qd) qd + g(q)` [N m];
/// every array has `dof` entries. Allocates nothing.
///
/// # Safety
/// `robot` is a valid handle; the arrays have `dof` entries, `tau` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_rnea(
    robot: *mut FtRobot,
    dof: usize,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau: *mut f64,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let r = unsafe { checked(robot, dof) }?;
        let (q, qd) = unsafe { (slice(q, dof, "q")?, slice(qd, dof, "qd")?) };
        let qdd = unsafe { slice(qdd, dof, "qdd") }?;
        let tau = unsafe { slice_mut(tau, dof, "tau") }?;
        r.robot.inverse_dynamics(&mut r.data, q, qd, qdd, tau);
        Ok(())
    })
}

/// Forward dynamics `qdd = M(q)⁻¹ (tau - C(q, qd) qd - g(q))` [rad/s²]: the articulated-body
/// algorithm for chains, a solve with the closed-form mass matrix for `planar2`. Allocates
/// nothing.
///
/// # Safety
/// `robot` is a valid handle; the arrays have `dof` entries, `qdd` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_aba(
    robot: *mut FtRobot,
    dof: usize,
    q: *const f64,
    qd: *const f64,
    tau: *const f64,
    qdd: *mut f64,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let r = unsafe { checked(robot, dof) }?;
        let (q, qd) = unsafe { (slice(q, dof, "q")?, slice(qd, dof, "qd")?) };
        let tau = unsafe { slice(tau, dof, "tau") }?;
        let qdd = unsafe { slice_mut(qdd, dof, "qdd") }?;
        r.robot
            .forward_dynamics(&mut r.data, q, qd, tau, qdd)
            .map_err(|e| Failure::new(FT_ERROR_NUMERICAL, format!("forward dynamics failed: {e}")))
    })
}

/// Mass matrix `M(q)` by the composite rigid-body algorithm [kg m²], written row-major into
/// `mass` (`dof * dof` entries). Allocates nothing.
///
/// # Safety
/// `robot` is a valid handle; `q` has `dof` entries, `mass` `dof * dof` writable ones.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_crba(
    robot: *mut FtRobot,
    dof: usize,
    q: *const f64,
    mass: *mut f64,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let r = unsafe { checked(robot, dof) }?;
        let q = unsafe { slice(q, dof, "q") }?;
        let out = unsafe { slice_mut(mass, dof * dof, "mass") }?;
        r.robot.mass_matrix(&mut r.data, q, &mut r.matrix);
        write_row_major(&r.matrix, out);
        Ok(())
    })
}

/// Coriolis and centrifugal matrix `C(q, qd)` (with `dM/dt = C + Cᵀ`), row-major into
/// `coriolis` (`dof * dof` entries). Allocates nothing.
///
/// # Safety
/// `robot` is a valid handle; `q`, `qd` have `dof` entries, `coriolis` `dof * dof` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_coriolis(
    robot: *mut FtRobot,
    dof: usize,
    q: *const f64,
    qd: *const f64,
    coriolis: *mut f64,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let r = unsafe { checked(robot, dof) }?;
        let (q, qd) = unsafe { (slice(q, dof, "q")?, slice(qd, dof, "qd")?) };
        let out = unsafe { slice_mut(coriolis, dof * dof, "coriolis") }?;
        r.robot.coriolis_matrix(&mut r.data, q, qd, &mut r.matrix);
        write_row_major(&r.matrix, out);
        Ok(())
    })
}

/// Gravity torques `g(q)` [N m]. Allocates nothing.
///
/// # Safety
/// `robot` is a valid handle; `q` has `dof` entries, `gravity` `dof` writable ones.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_robot_gravity(
    robot: *mut FtRobot,
    dof: usize,
    q: *const f64,
    gravity: *mut f64,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let r = unsafe { checked(robot, dof) }?;
        let q = unsafe { slice(q, dof, "q") }?;
        let g = unsafe { slice_mut(gravity, dof, "gravity") }?;
        r.robot.gravity(&mut r.data, q, g);
        Ok(())
    })
}
