//! The power stage between the DAC and the joint.
//!
//! - [`HBridgeParams`], the paper's: a voltage amplifier with gain `k_a`, an optional dead zone
//!   `v_dz` on its input and its supply as limit:
//!
//!   ```text
//!   v_motor = clamp(k_a sgn(u) max(|u| - v_dz, 0), -v_supply, +v_supply)        [V]
//!   ```
//!
//!   It feeds a [DC motor](super::dc_motor) through a [gear](super::gear).
//! - [`TorqueDriveParams`]: an ideal current-controlled drive, the textbook plant that other
//!   tools simulate: `tau = clamp(k_t u, -tau_max, +tau_max)` [N m] at the joint, no motor
//!   dynamics.

use crate::error::{Broken, ParamError, check, first};

/// Voltage-commanded H-bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HBridgeParams {
    /// Voltage gain `k_a` [V/V].
    pub gain: f64,
    /// Supply voltage, the output limit [V].
    pub supply: f64,
    /// Input dead zone `v_dz` [V]; 0 for none.
    pub dead_zone: f64,
}

impl HBridgeParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming `gain`, `supply_volts` or `dead_zone_volts`: the first of
    /// [`HBridgeParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::positive("gain", self.gain));
        out.check(check::positive("supply_volts", self.supply));
        out.check(check::non_negative("dead_zone_volts", self.dead_zone));
        out.into_vec()
    }

    /// Motor terminal voltage [V] for the DAC output `u` [V].
    #[inline]
    #[must_use]
    pub fn output(&self, u: f64) -> f64 {
        let mag = (u.abs() - self.dead_zone).max(0.0);
        (self.gain * mag.copysign(u)).clamp(-self.supply, self.supply)
    }
}

/// Torque-commanded drive (ideal current control).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueDriveParams {
    /// Torque per command unit `k_t` [N m / command unit].
    pub gain: f64,
    /// Torque limit [N m]; `None` for none.
    pub limit: Option<f64>,
}

impl TorqueDriveParams {
    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming `gain` or `limit`: the first of
    /// [`TorqueDriveParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid).
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::positive("gain", self.gain));
        if let Some(l) = self.limit {
            out.check(check::positive("limit", l));
        }
        out.into_vec()
    }

    /// Joint torque [N m] for the DAC output `u`.
    #[inline]
    #[must_use]
    pub fn output(&self, u: f64) -> f64 {
        let tau = self.gain * u;
        match self.limit {
            Some(l) => tau.clamp(-l, l),
            None => tau,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn h_bridge_gain_dead_zone_and_supply() {
        let d = HBridgeParams {
            gain: 2.4,
            supply: 24.0,
            dead_zone: 0.5,
        };
        assert_eq!(d.output(0.4), 0.0);
        assert!((d.output(1.5) - 2.4).abs() < 1e-15);
        assert!((d.output(-1.5) + 2.4).abs() < 1e-15);
        assert_eq!(d.output(20.0), 24.0);
    }

    #[test]
    fn torque_drive_limits() {
        let d = TorqueDriveParams {
            gain: 2.0,
            limit: Some(3.0),
        };
        assert_eq!(d.output(1.0), 2.0);
        assert_eq!(d.output(-5.0), -3.0);
    }
}
