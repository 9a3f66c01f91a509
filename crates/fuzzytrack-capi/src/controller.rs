//! Controller handles: construction from gains or from a scenario, and the allocation-free
//! update of one control period.

use std::ffi::{CString, c_char};
use std::sync::Arc;

use fuzzytrack::control::{
    ControlInput, Controller, Ctc, CtcGains, Flc, FlcGains, FuzzyPd, FuzzyPdGains, NominalModel,
    OutputSign, Pd, PdGains, PdGravity, Smc, SmcEstimate, SmcGains,
};
use fuzzytrack::model::Robot;
use nalgebra::DMatrix;

use crate::error::{
    FT_ERROR_INVALID_ARGUMENT, Failure, FtStatus, deref, deref_mut, emit, expect_len, free, guard,
    quiet, slice, slice_mut, string,
};
use crate::fis::FtFis;
use crate::robot::FtRobot;

/// A tracking controller (opaque). Made by one of the `ft_controller_*_new` functions or
/// [`ft_controller_from_scenario`]; freed by [`ft_controller_free`].
pub struct FtController {
    inner: Box<dyn Controller>,
    name: CString,
    /// Zeros, used when the caller has no reference acceleration.
    zeros: Vec<f64>,
}

impl FtController {
    fn new(inner: Box<dyn Controller>) -> Self {
        let name = CString::new(inner.name().replace('\0', " ")).unwrap_or_default();
        let zeros = vec![0.0; inner.dof()];
        Self { inner, name, zeros }
    }
}

/// What a controller sees at one sampling instant. Every array has `dof` entries; `qdd_ref`
/// may be `NULL` (zero reference acceleration). The errors are `e = q_ref - q_meas`,
/// `ed = qd_ref - qd_est`.
#[repr(C)]
pub struct FtControlInput {
    /// Sampling instant `t_k` [s].
    pub t: f64,
    /// Control period `T` [s] (the SMC integrates its error with it).
    pub dt: f64,
    /// Number of joints in each array.
    pub dof: usize,
    /// Reference position [rad].
    pub q_ref: *const f64,
    /// Reference velocity [rad/s].
    pub qd_ref: *const f64,
    /// Reference acceleration [rad/s²], or `NULL` for zeros.
    pub qdd_ref: *const f64,
    /// Measured position [rad].
    pub q_meas: *const f64,
    /// Estimated velocity [rad/s].
    pub qd_est: *const f64,
}

/// Output sign of a fuzzy PD controller: the rule base's output is the command (PD sign).
pub const FT_OUTPUT_SIGN_COMMAND: i32 = 0;
/// Output sign of a fuzzy PD controller: the output is the paper's `u` of eq. (25); the
/// command is its negative.
pub const FT_OUTPUT_SIGN_PAPER: i32 = 1;

/// `dof` gains from a caller's array.
unsafe fn gains(ptr: *const f64, dof: usize, name: &str) -> Result<Vec<f64>, Failure> {
    // SAFETY: forwarded caller promise: `dof` readable doubles or null.
    Ok(unsafe { slice(ptr, dof, name) }?.to_vec())
}

fn model_of(robot: &FtRobot, dof: usize) -> Result<Robot, Failure> {
    expect_len("dof", dof, robot.dof())?;
    Ok(robot.robot.clone())
}

/// Builds, validates and returns a controller through `out`.
fn make(
    out: *mut *mut FtController,
    build: impl FnOnce() -> Result<Box<dyn Controller>, Failure>,
) -> FtStatus {
    guard(|| {
        // SAFETY: `out` is null or a valid place to store a pointer (caller's promise).
        let out = unsafe { deref_mut(out, "out") }?;
        let c = build()?;
        emit(out, FtController::new(c));
        Ok(())
    })
}

/// PD control `u = K_P e + K_D ed` (the paper's eq. 31): `kp` [command/rad] and `kd`
/// [command s/rad], `dof` entries each.
///
/// # Safety
/// `kp` and `kd` point to `dof` doubles; `out` to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_pd_new(
    dof: usize,
    kp: *const f64,
    kd: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        let g = PdGains {
            // SAFETY: forwarded caller promise.
            kp: unsafe { gains(kp, dof, "kp") }?,
            kd: unsafe { gains(kd, dof, "kd") }?,
        };
        Ok(Box::new(Pd::new(g).map_err(Failure::bad_input)?))
    })
}

/// The paper's fuzzy controller in closed form (eq. 25), with the actuator sign:
/// `command = a_u [tanh(2 a_ep e) + tanh(2 a_ev ed)]`; `a_u` [command], `a_ep` [1/rad],
/// `a_ev` [s/rad], `dof` entries each.
///
/// # Safety
/// The gain arrays point to `dof` doubles; `out` to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_flc_new(
    dof: usize,
    a_u: *const f64,
    a_ep: *const f64,
    a_ev: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        let g = FlcGains {
            // SAFETY: forwarded caller promise.
            a_u: unsafe { gains(a_u, dof, "a_u") }?,
            a_ep: unsafe { gains(a_ep, dof, "a_ep") }?,
            a_ev: unsafe { gains(a_ev, dof, "a_ev") }?,
        };
        Ok(Box::new(Flc::new(g).map_err(Failure::bad_input)?))
    })
}

/// Computed torque (eq. 6) `u = M̂(q)(qdd_ref + K_v ed + K_p e) + ĥ(q, qd)` with its own copy
/// of `model` (copied: the robot handle may be freed afterwards); `kp` [1/s²], `kv` [1/s].
/// `dof` must be the model's joint count.
///
/// # Safety
/// `model` is a valid robot handle; the gain arrays point to `dof` doubles; `out` to a
/// writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_ctc_new(
    model: *const FtRobot,
    dof: usize,
    kp: *const f64,
    kv: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let m = model_of(unsafe { deref(model, "model") }?, dof)?;
        let g = CtcGains {
            kp: unsafe { gains(kp, dof, "kp") }?,
            kv: unsafe { gains(kv, dof, "kv") }?,
        };
        Ok(Box::new(Ctc::new(g, m).map_err(Failure::bad_input)?))
    })
}

/// Sliding mode (eqs. 14, 16) with constant estimates, as in the paper's experiment:
/// `m_hat` is `dof x dof` row-major [kg m²], `h_hat` has `dof` entries [N m]; gains `c1`
/// [1/s], `c2` [1/s²], `k` [rad/s²] and the boundary-layer width `boundary_layer` [rad/s]
/// (0: `sgn(s)`).
///
/// # Safety
/// The arrays have the stated lengths; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_smc_new(
    dof: usize,
    c1: *const f64,
    c2: *const f64,
    k: *const f64,
    boundary_layer: *const f64,
    m_hat: *const f64,
    h_hat: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let g = unsafe { smc_gains(dof, c1, c2, k, boundary_layer) }?;
        let mass = unsafe { slice(m_hat, dof * dof, "m_hat") }?;
        let estimate = SmcEstimate::<Robot>::Constant {
            mass: DMatrix::from_row_slice(dof, dof, mass),
            bias: unsafe { gains(h_hat, dof, "h_hat") }?,
        };
        Ok(Box::new(Smc::new(g, estimate).map_err(Failure::bad_input)?))
    })
}

/// Sliding mode whose estimates `M̂`, `ĥ` come from its own copy of `model`, evaluated at
/// the measured state. Gains as for [`ft_controller_smc_new`].
///
/// # Safety
/// `model` is a valid robot handle; the arrays have `dof` entries; `out` points to a
/// writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_smc_model_new(
    model: *const FtRobot,
    dof: usize,
    c1: *const f64,
    c2: *const f64,
    k: *const f64,
    boundary_layer: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let m = model_of(unsafe { deref(model, "model") }?, dof)?;
        let g = unsafe { smc_gains(dof, c1, c2, k, boundary_layer) }?;
        let estimate = SmcEstimate::Model(NominalModel::new(m));
        Ok(Box::new(Smc::new(g, estimate).map_err(Failure::bad_input)?))
    })
}

unsafe fn smc_gains(
    dof: usize,
    c1: *const f64,
    c2: *const f64,
    k: *const f64,
    boundary_layer: *const f64,
) -> Result<SmcGains, Failure> {
    // SAFETY: forwarded caller promises.
    Ok(SmcGains {
        c1: unsafe { gains(c1, dof, "c1") }?,
        c2: unsafe { gains(c2, dof, "c2") }?,
        k: unsafe { gains(k, dof, "k") }?,
        boundary_layer: unsafe { gains(boundary_layer, dof, "boundary_layer") }?,
    })
}

/// PD with gravity compensation `u = K_P e + K_D ed + ĝ(q_meas)` from its own copy of
/// `model` (for torque-commanded drives, N m).
///
/// # Safety
/// `model` is a valid robot handle; `kp`, `kd` have `dof` entries; `out` points to a
/// writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_pd_gravity_new(
    model: *const FtRobot,
    dof: usize,
    kp: *const f64,
    kd: *const f64,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let m = model_of(unsafe { deref(model, "model") }?, dof)?;
        let g = PdGains {
            kp: unsafe { gains(kp, dof, "kp") }?,
            kd: unsafe { gains(kd, dof, "kd") }?,
        };
        Ok(Box::new(PdGravity::new(g, m).map_err(Failure::bad_input)?))
    })
}

/// A fuzzy PD controller around a two-input rule base:
/// `command = s k_u fis(k_e e, k_ed ed)` with `s = +1` for [`FT_OUTPUT_SIGN_COMMAND`] and
/// `-1` for [`FT_OUTPUT_SIGN_PAPER`]. The rule base is shared, not copied; the FIS handle may
/// be freed afterwards.
///
/// # Safety
/// `fis` is a valid FIS handle; the scale arrays have `dof` entries; `out` points to a
/// writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_fuzzy_pd_new(
    fis: *const FtFis,
    dof: usize,
    e_scale: *const f64,
    ed_scale: *const f64,
    output_scale: *const f64,
    output_sign: i32,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let fis = Arc::clone(&unsafe { deref(fis, "fis") }?.fis);
        let sign = match output_sign {
            FT_OUTPUT_SIGN_COMMAND => OutputSign::Command,
            FT_OUTPUT_SIGN_PAPER => OutputSign::Paper,
            other => {
                return Err(Failure::new(
                    FT_ERROR_INVALID_ARGUMENT,
                    format!(
                        "output_sign = {other}: must be FT_OUTPUT_SIGN_COMMAND (0) or FT_OUTPUT_SIGN_PAPER (1)"
                    ),
                ));
            }
        };
        let g = FuzzyPdGains {
            e_scale: unsafe { gains(e_scale, dof, "e_scale") }?,
            ed_scale: unsafe { gains(ed_scale, dof, "ed_scale") }?,
            output_scale: unsafe { gains(output_scale, dof, "output_scale") }?,
            sign,
        };
        Ok(Box::new(FuzzyPd::new(fis, g).map_err(Failure::bad_input)?))
    })
}

/// The controller called `name` (case-insensitive) of a scenario: `scenario` is a TOML file
/// or a built-in name (`"paper"`, `"paper-fis"`, ...). The controller is built exactly as the
/// command line builds it for `fuzzytrack run --controller NAME`.
///
/// # Safety
/// `scenario` and `name` are NUL-terminated strings; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_from_scenario(
    scenario: *const c_char,
    name: *const c_char,
    out: *mut *mut FtController,
) -> FtStatus {
    make(out, || {
        // SAFETY: forwarded caller promises.
        let arg = unsafe { string(scenario, "scenario") }?;
        let name = unsafe { string(name, "name") }?;
        let s = fuzzytrack::scenario::load_named(arg).map_err(Failure::bad_input)?;
        let c = s.find_controller(name).map_err(Failure::bad_input)?;
        c.build().map_err(Failure::bad_input)
    })
}

/// Frees a controller; `NULL` is ignored.
///
/// # Safety
/// `controller` is null or a handle from this library, not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_free(controller: *mut FtController) {
    // SAFETY: forwarded caller promise.
    quiet((), || unsafe { free(controller) });
}

/// Number of joints the controller drives (0 for `NULL`).
///
/// # Safety
/// `controller` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_dof(controller: *const FtController) -> usize {
    // SAFETY: forwarded caller promise.
    quiet(0, || {
        unsafe { controller.as_ref() }.map_or(0, |c| c.inner.dof())
    })
}

/// The controller's name (`"PD"`, `"FLC"`, or the scenario's name for it), valid as long as
/// the handle; `""` for `NULL`.
///
/// # Safety
/// `controller` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_name(controller: *const FtController) -> *const c_char {
    // SAFETY: forwarded caller promise.
    quiet(c"".as_ptr(), || {
        unsafe { controller.as_ref() }.map_or(c"".as_ptr(), |c| c.name.as_ptr())
    })
}

/// Clears the controller's state (the SMC's error integral) before a new run.
///
/// # Safety
/// `controller` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_reset(controller: *mut FtController) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promise.
        unsafe { deref_mut(controller, "controller") }?
            .inner
            .reset();
        Ok(())
    })
}

/// Computes the command of one control period into `command` (`command_len` = the
/// controller's joint count), in the drive's units. Allocates nothing and takes no lock.
/// Fails, leaving `command` unwritten, on a `NULL` pointer, a length that is not the
/// controller's joint count, or a non-finite number in the input.
///
/// # Safety
/// `controller` is a valid handle; `input` points to an [`FtControlInput`] whose arrays
/// have `input->dof` entries; `command` points to `command_len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_update(
    controller: *mut FtController,
    input: *const FtControlInput,
    command: *mut f64,
    command_len: usize,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let c = unsafe { deref_mut(controller, "controller") }?;
        let input = unsafe { deref(input, "input") }?;
        let n = c.inner.dof();
        expect_len("input->dof", input.dof, n)?;
        expect_len("command_len", command_len, n)?;
        let q_ref = unsafe { slice(input.q_ref, n, "input->q_ref") }?;
        let qd_ref = unsafe { slice(input.qd_ref, n, "input->qd_ref") }?;
        let qdd_ref = if input.qdd_ref.is_null() {
            c.zeros.as_slice()
        } else {
            unsafe { slice(input.qdd_ref, n, "input->qdd_ref") }?
        };
        let q_meas = unsafe { slice(input.q_meas, n, "input->q_meas") }?;
        let qd_est = unsafe { slice(input.qd_est, n, "input->qd_est") }?;
        let command = unsafe { slice_mut(command, n, "command") }?;
        finite("input->t", &[input.t, input.dt])?;
        for (name, v) in [
            ("input->q_ref", q_ref),
            ("input->qd_ref", qd_ref),
            ("input->qdd_ref", qdd_ref),
            ("input->q_meas", q_meas),
            ("input->qd_est", qd_est),
        ] {
            finite(name, v)?;
        }
        let input = ControlInput {
            t: input.t,
            dt: input.dt,
            q_ref,
            qd_ref,
            qdd_ref,
            q_meas,
            qd_est,
        };
        c.inner.update(&input, command);
        Ok(())
    })
}

fn finite(name: &str, v: &[f64]) -> Result<(), Failure> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Failure::new(
            FT_ERROR_INVALID_ARGUMENT,
            format!("{name}[{i}] = {}: must be a finite number", v[i]),
        )),
    }
}

/// Number of internal signals per joint the controller exposes (1 for the FLC's Lyapunov
/// function `V` and the SMC's sliding surface `s`, else 0).
///
/// # Safety
/// `controller` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_internal_count(controller: *const FtController) -> usize {
    // SAFETY: forwarded caller promise.
    quiet(0, || {
        unsafe { controller.as_ref() }.map_or(0, |c| c.inner.internal_names().len())
    })
}

/// The internal signals of the last update: `out[k * dof + i]` is signal `k` of joint `i`;
/// `out_len` must be `internal_count * dof`. Allocates nothing.
///
/// # Safety
/// `controller` is a valid handle; `out` points to `out_len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_controller_internals(
    controller: *const FtController,
    out: *mut f64,
    out_len: usize,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let c = unsafe { deref(controller, "controller") }?;
        let want = c.inner.internal_names().len() * c.inner.dof();
        expect_len("out_len", out_len, want)?;
        if want > 0 {
            c.inner.internals(unsafe { slice_mut(out, want, "out") }?);
        }
        Ok(())
    })
}
