//! Trajectory-tracking controllers: the common trait, what a controller sees, and the error
//! sign.
//!
//! # The error sign
//!
//! Defined once, here, as in the paper (Section 2.1):
//!
//! ```text
//! e  = q_ref  - q_meas        [rad]
//! ed = qd_ref - qd_est        [rad/s]
//! ```
//!
//! A positive `e` means the joint lags behind the reference; a command that pushes the joint
//! towards the reference has the sign of `e` (PD: `u = K_P e + K_D ed`).
//!
//! # What a controller sees
//!
//! Only what the rig's sensors report ([`ControlInput::q_meas`], [`ControlInput::qd_est`]),
//! the reference and the clock; never the true state. Its command is in the units of the drive
//! it feeds: volts for the paper's voltage-commanded rig, newton-metres for a torque-commanded
//! drive. The drive clips the command and holds it for one control period.

pub mod ctc;
pub mod flc;
pub mod fuzzy_pd;
pub mod nominal;
pub mod pd;
pub mod pd_gravity;
pub mod smc;

pub use ctc::{Ctc, CtcGains};
pub use flc::{Flc, FlcGains};
pub use fuzzy_pd::{FuzzyPd, FuzzyPdGains, OutputSign};
pub use nominal::NominalModel;
pub use pd::{Pd, PdGains};
pub use pd_gravity::PdGravity;
pub use smc::{Smc, SmcEstimate, SmcGains};

/// What a controller sees at one sampling instant. All slices have one entry per joint.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// Sampling instant `t_k` [s].
    pub t: f64,
    /// Control period `T` [s].
    pub dt: f64,
    /// Reference position `q_ref(t_k)` [rad].
    pub q_ref: &'a [f64],
    /// Reference velocity [rad/s].
    pub qd_ref: &'a [f64],
    /// Reference acceleration [rad/s²].
    pub qdd_ref: &'a [f64],
    /// Measured position, as the sensor chain reports it [rad].
    pub q_meas: &'a [f64],
    /// Estimated velocity, from the rig's differentiator [rad/s].
    pub qd_est: &'a [f64],
}

impl ControlInput<'_> {
    /// Position error `e_i = q_ref_i - q_meas_i` [rad].
    #[inline]
    #[must_use]
    pub fn e(&self, i: usize) -> f64 {
        self.q_ref[i] - self.q_meas[i]
    }

    /// Velocity error `ed_i = qd_ref_i - qd_est_i` [rad/s].
    #[inline]
    #[must_use]
    pub fn ed(&self, i: usize) -> f64 {
        self.qd_ref[i] - self.qd_est[i]
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.q_ref.len()
    }

    /// The errors `(e_i, ed_i)` of [`ControlInput::e`] and [`ControlInput::ed`] for every
    /// joint in order, in one pass over the slices (no bounds check per joint).
    #[inline]
    pub fn errors(&self) -> impl ExactSizeIterator<Item = (f64, f64)> + '_ {
        let e = self.q_ref.iter().zip(self.q_meas).map(|(r, m)| r - m);
        let ed = self.qd_ref.iter().zip(self.qd_est).map(|(r, m)| r - m);
        e.zip(ed)
    }
}

/// A sampled-data tracking controller.
///
/// Construction validates the gains and allocates every buffer; [`Controller::update`] then
/// cannot fail and does not allocate.
pub trait Controller: Send {
    /// Short name used in tables and file names (`PD`, `FLC`, `CTC`, `SMC`, ...).
    fn name(&self) -> &str;

    /// Number of joints this controller drives.
    fn dof(&self) -> usize;

    /// Clears the internal state (integrators, memories) before a new run.
    fn reset(&mut self);

    /// Computes the command for the sampling instant `input.t` into `command` (one entry per
    /// joint, in the drive's units). Does not allocate.
    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]);

    /// Names of the per-joint internal signals this controller exposes for the log, e.g.
    /// `["s"]` for the sliding surface of the SMC.
    fn internal_names(&self) -> &'static [&'static str] {
        &[]
    }

    /// Writes the internal signals of the last update: `out[k * dof + i]` is signal `k` of
    /// joint `i`, in the order of [`Controller::internal_names`]. Does not allocate.
    fn internals(&self, out: &mut [f64]) {
        let _ = out;
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn reset(&mut self) {
        (**self).reset();
    }
    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        (**self).update(input, command);
    }
    fn internal_names(&self) -> &'static [&'static str] {
        (**self).internal_names()
    }
    fn internals(&self, out: &mut [f64]) {
        (**self).internals(out);
    }
}

/// Checks that per-joint gain vectors all have `n` entries and are finite, naming the key.
pub(crate) fn check_gains(
    n: usize,
    gains: &[(&str, &[f64])],
) -> Result<(), crate::error::ParamError> {
    use crate::error::check;
    if n == 0 {
        return Err(crate::error::ParamError::new(
            gains.first().map_or("gains", |g| g.0),
            "0 values",
            "a controller needs at least one joint",
        ));
    }
    for (key, v) in gains {
        check::len(key, v.len(), n)?;
        check::all_finite(key, v)?;
    }
    Ok(())
}
