//! Gear between motor and joint, with optional backlash.
//!
//! A gear of ratio `N` turns the rotor `N` times per joint turn. Referred to the joint side:
//!
//! ```text
//! tau_joint = N tau_m,     w_m = N qd_motor,     J_reflected = N² J_m
//! ```
//!
//! Without backlash the rotor is rigidly tied to the joint (`qd_motor = qd`) and `J_reflected`
//! adds to the joint's diagonal of the mass matrix ("armature"). With backlash of total width
//! `b` [rad at the joint] the rotor is a second body of inertia `J_reflected`, at angle
//! `theta` (referred to the joint), coupled to the joint through a dead-zone spring of
//! stiffness `k` and contact damping `c`:
//!
//! ```text
//! delta = theta - q
//! d_eff = delta - b/2  (delta > b/2),   delta + b/2  (delta < -b/2),   0  otherwise
//! tau_c = k d_eff + c (theta_d - qd)   in contact (d_eff != 0),   0  in the gap
//! J_reflected theta_dd = N tau_m - tau_c,      the joint receives tau_c
//! ```

use crate::error::{Broken, ParamError, check, first};
use crate::numeric::Real;

/// Gear parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearParams {
    /// Ratio `N` [-] (motor turns per joint turn).
    pub ratio: f64,
    /// Total backlash width `b` [rad at the joint]; 0 for a rigid gear.
    pub backlash: f64,
    /// Contact stiffness `k` [N m/rad at the joint], used with backlash.
    pub stiffness: f64,
    /// Contact damping `c` [N m s/rad at the joint], used with backlash.
    pub damping: f64,
}

impl GearParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming the parameter: the first of [`GearParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::positive("ratio", self.ratio));
        out.check(check::non_negative("backlash_deg", self.backlash));
        if self.backlash > 0.0 {
            out.check(check::positive("stiffness", self.stiffness));
            out.check(check::non_negative("damping", self.damping));
        }
        out.into_vec()
    }

    /// Reflected rotor inertia `N² J_m` [kg m²].
    #[must_use]
    pub fn reflected_inertia(&self, rotor_inertia: f64) -> f64 {
        self.ratio * self.ratio * rotor_inertia
    }

    /// Coupling torque `tau_c` [N m] for rotor angle/speed `theta`, `theta_d` and joint
    /// angle/speed `q`, `qd` (all at the joint side).
    #[inline]
    #[must_use]
    pub fn coupling_torque(&self, theta: f64, theta_d: f64, q: f64, qd: f64) -> f64 {
        self.contact().coupling_torque(theta, theta_d, q, qd)
    }

    /// The contact's numbers for the law written over [`Real`] (one lane).
    #[inline]
    #[must_use]
    pub fn contact(&self) -> Contact<f64> {
        Contact {
            half: 0.5 * self.backlash,
            stiffness: self.stiffness,
            damping: self.damping,
        }
    }
}

/// The backlash contact for one lane (`f64`) or several (see [`crate::numeric::lanes`]).
#[derive(Debug, Clone, Copy)]
pub struct Contact<T> {
    /// Half the backlash width `b/2` [rad].
    pub half: T,
    /// `k` [N m/rad].
    pub stiffness: T,
    /// `c` [N m s/rad].
    pub damping: T,
}

impl<T: Real> Contact<T> {
    /// `tau_c` of the module doc: 0 in the gap.
    #[inline(always)]
    pub fn coupling_torque(&self, theta: T, theta_d: T, q: T, qd: T) -> T {
        let delta = theta - q;
        let above = delta.gt(self.half);
        let below = delta.lt(-self.half);
        let d_eff = T::select(above, delta - self.half, delta + self.half);
        let torque = self.stiffness * d_eff + self.damping * (theta_d - qd);
        T::select(above | below, torque, T::splat(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backlash_gap_transmits_nothing() {
        let g = GearParams {
            ratio: 100.0,
            backlash: 0.01,
            stiffness: 1000.0,
            damping: 1.0,
        };
        assert_eq!(g.coupling_torque(0.004, 1.0, 0.0, 0.0), 0.0);
        assert!((g.coupling_torque(0.006, 0.0, 0.0, 0.0) - 1.0).abs() < 1e-12);
        assert!((g.coupling_torque(-0.006, 0.0, 0.0, 0.0) + 1.0).abs() < 1e-12);
        assert!((g.reflected_inertia(1e-6) - 0.01).abs() < 1e-15);
    }
}
