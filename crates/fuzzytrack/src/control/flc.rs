//! The paper's fuzzy logic controller in closed form, eq. (25):
//!
//! ```text
//! u_i = -a_u,i [tanh(2 a_ep,i e_i) + tanh(2 a_ev,i ed_i)]
//! ```
//!
//! It is the four-rule Mamdani system of Table 1 (Gaussian memberships `exp(-(x ∓ a)²)`,
//! product AND, singletons `-2 a_u, 0, 0, +2 a_u`, weighted-average defuzzification) collapsed
//! to a closed form.
//!
//! # Sign
//!
//! Eq. (24) takes the control proportional to the error's acceleration `edd = qdd_ref - qdd`,
//! so a positive `u` of eq. (25) *decelerates* the joint. The command sent to the actuator is
//! therefore `-u`:
//!
//! ```text
//! command_i = a_u,i [tanh(2 a_ep,i e_i) + tanh(2 a_ev,i ed_i)]
//! ```
//!
//! which pushes the joint towards the reference like the PD law. It is bounded:
//! `|command_i| < 2 a_u,i`.
//!
//! Inputs: `e` [rad], `ed` [rad/s]. Output: the command in the drive's units. No state. The
//! paper's gains: `a_u = (5, 5)` V, `a_ep = (10, 9)` 1/rad, `a_ev = (0.05, 0.045)` s/rad.
//! Internal signal for the log: `V`, the per-joint Lyapunov function of eq. (22),
//! `V_i = ½ (e_i² + ed_i²)`, from the controller's own view of the errors.

use super::{ControlInput, Controller, check_gains};
use crate::error::{ParamError, check};
use crate::numeric::tanh;

/// Gains of the closed-form FLC.
#[derive(Debug, Clone, PartialEq)]
pub struct FlcGains {
    /// Output scale `a_u` [command unit]; the command is bounded by `2 a_u`. Paper: 5, 5 V.
    pub a_u: Vec<f64>,
    /// Position-error scale `a_ep` [1/rad]. Paper: 10, 9.
    pub a_ep: Vec<f64>,
    /// Velocity-error scale `a_ev` [s/rad]. Paper: 0.05, 0.045.
    pub a_ev: Vec<f64>,
}

impl FlcGains {
    /// The paper's gains (Section 5).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            a_u: vec![5.0, 5.0],
            a_ep: vec![10.0, 9.0],
            a_ev: vec![0.05, 0.045],
        }
    }
}

/// The closed-form FLC of eq. (25), with the actuator sign of the module doc.
#[derive(Debug, Clone)]
pub struct Flc {
    /// Per joint `[a_u, 2 a_ep, 2 a_ev]`, precomputed.
    joints: Vec<[f64; 3]>,
    gains: FlcGains,
    /// Per joint `[e, ed]` of the last update: the logged `V` is computed from them only when
    /// it is logged ([`Controller::internals`]).
    errors: Vec<[f64; 2]>,
}

impl Flc {
    /// Validates the gains: one finite, non-negative value per joint.
    ///
    /// # Errors
    /// A [`ParamError`] naming `a_u`, `a_ep` or `a_ev`.
    pub fn new(gains: FlcGains) -> Result<Self, ParamError> {
        let n = gains.a_u.len();
        check_gains(
            n,
            &[
                ("a_u", &gains.a_u),
                ("a_ep", &gains.a_ep),
                ("a_ev", &gains.a_ev),
            ],
        )?;
        check::all_non_negative("a_u", &gains.a_u)?;
        check::all_non_negative("a_ep", &gains.a_ep)?;
        check::all_non_negative("a_ev", &gains.a_ev)?;
        Ok(Self {
            joints: (0..n)
                .map(|i| [gains.a_u[i], 2.0 * gains.a_ep[i], 2.0 * gains.a_ev[i]])
                .collect(),
            gains,
            errors: vec![[0.0; 2]; n],
        })
    }

    /// The gains.
    #[must_use]
    pub fn gains(&self) -> &FlcGains {
        &self.gains
    }

    /// The command of one joint for errors `e` [rad] and `ed` [rad/s].
    #[inline]
    #[must_use]
    pub fn command(&self, joint: usize, e: f64, ed: f64) -> f64 {
        law(&self.joints[joint], e, ed)
    }
}

/// Eq. (25) with the actuator sign for one joint's `[a_u, 2 a_ep, 2 a_ev]`.
#[inline]
fn law(&[a_u, two_a_ep, two_a_ev]: &[f64; 3], e: f64, ed: f64) -> f64 {
    a_u * (tanh(two_a_ep * e) + tanh(two_a_ev * ed))
}

impl Controller for Flc {
    fn name(&self) -> &str {
        "FLC"
    }

    fn dof(&self) -> usize {
        self.joints.len()
    }

    fn reset(&mut self) {
        self.errors.fill([0.0; 2]);
    }

    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        // Every slice cut to the joint count once: no check inside the loop.
        let n = self.joints.len();
        let (joints, kept, u) = (&self.joints[..n], &mut self.errors[..n], &mut command[..n]);
        let (q_ref, q_meas) = (&input.q_ref[..n], &input.q_meas[..n]);
        let (qd_ref, qd_est) = (&input.qd_ref[..n], &input.qd_est[..n]);
        for i in 0..n {
            let (e, ed) = (q_ref[i] - q_meas[i], qd_ref[i] - qd_est[i]);
            u[i] = law(&joints[i], e, ed);
            kept[i] = [e, ed];
        }
    }

    fn internal_names(&self) -> &'static [&'static str] {
        &["V"]
    }

    fn internals(&self, out: &mut [f64]) {
        for (v, &[e, ed]) in out.iter_mut().zip(&self.errors) {
            *v = 0.5 * (e * e + ed * ed);
        }
    }
}
