//! Brushed DC motor, armature circuit and torque:
//!
//! ```text
//! L di/dt = v - R i - K_e w_m          (L > 0)
//!       i = (v - K_e w_m) / R          (L = 0, quasi-static current)
//!   tau_m = K_t i
//! ```
//!
//! `v` [V] terminal voltage, `i` [A] current, `w_m` [rad/s] rotor speed, `tau_m` [N m] rotor
//! torque. Rotor inertia `J_m` [kg m²] is reflected through the [gear](super::gear).
//!
//! # From rated data
//!
//! Gear-motor datasheets, like the paper's (24 V, 2 rpm, 1.5 N m), give one operating point at
//! the output shaft. [`RatedGearmotor::derive`] turns it into motor constants under stated
//! assumptions: a linear torque-speed line through the rated point, a lossless gear (gear
//! losses go to the rig's friction), `K_t = K_e` in SI units, and the no-load speed as a given
//! multiple of the rated speed:
//!
//! ```text
//! w_nl  = r w_rated                       output no-load speed      (r > 1 assumed)
//! k     = V / w_nl                        output torque constant = N K_t = N K_e
//! T_st  = T_rated / (1 - 1/r)             output stall torque
//! R     = k V / T_st
//! ```

use crate::error::{Broken, ParamError, check, first};
use crate::numeric::Real;

/// DC motor parameters (motor side of the gear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcMotorParams {
    /// Armature resistance `R` [Ω].
    pub resistance: f64,
    /// Armature inductance `L` [H]; 0 for a quasi-static current.
    pub inductance: f64,
    /// Torque constant `K_t` [N m/A].
    pub torque_constant: f64,
    /// Back-EMF constant `K_e` [V s/rad].
    pub back_emf_constant: f64,
    /// Rotor inertia `J_m` [kg m²].
    pub rotor_inertia: f64,
}

impl DcMotorParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming the parameter: the first of [`DcMotorParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::positive("resistance", self.resistance));
        out.check(check::non_negative("inductance", self.inductance));
        out.check(check::positive("torque_constant", self.torque_constant));
        out.check(check::positive("back_emf_constant", self.back_emf_constant));
        out.check(check::non_negative("rotor_inertia", self.rotor_inertia));
        out.into_vec()
    }

    /// Quasi-static current `(v - K_e w_m) / R` [A] at terminal voltage `v` [V] and rotor speed
    /// `w_m` [rad/s].
    #[inline]
    #[must_use]
    pub fn static_current(&self, v: f64, w_m: f64) -> f64 {
        static_current(v, w_m, self.back_emf_constant, self.resistance)
    }

    /// `di/dt` [A/s] for `L > 0`.
    #[inline]
    #[must_use]
    pub fn current_rate(&self, v: f64, i: f64, w_m: f64) -> f64 {
        (v - self.resistance * i - self.back_emf_constant * w_m) / self.inductance
    }

    /// Electrical time constant `L / R` [s].
    #[must_use]
    pub fn electrical_time_constant(&self) -> f64 {
        self.inductance / self.resistance
    }
}

/// Quasi-static current `(v - K_e w_m) / R` for one lane (`f64`) or several (see
/// [`crate::numeric::lanes`]).
#[inline(always)]
pub fn static_current<T: Real>(v: T, w_m: T, back_emf: T, resistance: T) -> T {
    (v - back_emf * w_m) / resistance
}

/// A gear-motor's rated point at the output shaft and the assumptions that complete it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatedGearmotor {
    /// Rated voltage [V]. Paper: 24.
    pub voltage: f64,
    /// Rated output speed [rad/s]. Paper: 2 rpm.
    pub speed: f64,
    /// Rated output torque [N m]. Paper: 1.5.
    pub torque: f64,
    /// Assumed ratio of no-load to rated speed `r` (> 1).
    pub no_load_speed_ratio: f64,
    /// Assumed gear ratio `N` (motor turns per output turn).
    pub gear_ratio: f64,
    /// Assumed rotor inertia [kg m²].
    pub rotor_inertia: f64,
}

impl RatedGearmotor {
    /// Motor constants under the assumptions of the module doc.
    ///
    /// # Errors
    /// A [`ParamError`] for non-positive values or `r <= 1`.
    pub fn derive(&self) -> Result<DcMotorParams, ParamError> {
        let v = check::positive("voltage", self.voltage)?;
        let w = check::positive("speed", self.speed)?;
        let t = check::positive("torque", self.torque)?;
        let r = check::finite("no_load_speed_ratio", self.no_load_speed_ratio)?;
        if r <= 1.0 {
            return Err(ParamError::new(
                "no_load_speed_ratio",
                r,
                "must exceed 1 (the no-load speed is above the rated speed)",
            ));
        }
        let n = check::positive("gear_ratio", self.gear_ratio)?;
        check::non_negative("rotor_inertia", self.rotor_inertia)?;
        let k = v / (r * w);
        let stall = t / (1.0 - 1.0 / r);
        Ok(DcMotorParams {
            resistance: k * v / stall,
            inductance: 0.0,
            torque_constant: k / n,
            back_emf_constant: k / n,
            rotor_inertia: self.rotor_inertia,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_motor_passes_through_the_rated_point() {
        let rated = RatedGearmotor {
            voltage: 24.0,
            speed: 2.0 * std::f64::consts::TAU / 60.0,
            torque: 1.5,
            no_load_speed_ratio: 1.25,
            gear_ratio: 1200.0,
            rotor_inertia: 2e-7,
        };
        let m = rated.derive().unwrap();
        let n = rated.gear_ratio;
        // Output torque at the rated speed and voltage, from the motor equations.
        let i = m.static_current(24.0, n * rated.speed);
        let torque = n * m.torque_constant * i;
        assert!((torque - 1.5).abs() < 1e-12, "{torque}");
        // No-load speed: zero current.
        let w_nl = 24.0 / (n * m.back_emf_constant);
        assert!((w_nl - 1.25 * rated.speed).abs() < 1e-12);
    }
}
