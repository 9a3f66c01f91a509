//! What one joint's hardware can do at most: the motor's largest voltage, the joint's
//! no-load speed and stall torque, the angles its sensor can report. The checks made before a
//! run (`scenario::warnings`) compare the scenario's demands with these.
//!
//! For the voltage-driven rig (DAC, H-bridge, DC motor, gear of ratio `N`):
//!
//! ```text
//! v_max = h(u_max)            u_max the DAC's largest output, h the H-bridge (gain, dead
//!                             zone, clipped to the supply); the supply for an unbounded DAC [V]
//! w_nl  = v_max / (K_e N)     no-load joint speed: the back-EMF equals v_max [rad/s]
//! T_st  = N K_t v_max / R     stall torque at the joint, lossless gear [N m]
//! ```
//!
//! A torque drive reaches `T_max = min(limit, k_t u_max)` (unbounded when both are) and has no
//! speed limit of its own. A potentiometer read by an ADC reports
//! `|q| <= min(span / 2, (range - |offset|) / ((1 + gain_error) S))`: beyond half its span the
//! wiper leaves the track, beyond the converter's range the reading clips. Encoders and exact
//! sensors report any angle.

use super::{ActuatorParams, JointRigParams, PositionSensor};

impl JointRigParams {
    /// The largest voltage the drive can put on the motor [V]; `None` for a torque drive.
    #[must_use]
    pub fn motor_voltage_max(&self) -> Option<f64> {
        match &self.actuator {
            ActuatorParams::DcMotor { drive, .. } => Some(match self.dac.max_output() {
                Some(u) => drive.output(u).abs(),
                None => drive.supply,
            }),
            ActuatorParams::Torque(_) => None,
        }
    }

    /// The joint's no-load speed [rad/s], `v_max / (K_e N)`; `None` for a torque drive (no
    /// speed limit of its own).
    #[must_use]
    pub fn no_load_speed(&self) -> Option<f64> {
        match &self.actuator {
            ActuatorParams::DcMotor { motor, gear, .. } => self
                .motor_voltage_max()
                .map(|v| v / (motor.back_emf_constant * gear.ratio)),
            ActuatorParams::Torque(_) => None,
        }
    }

    /// The largest torque the actuator can apply to the joint [N m]: the stall torque
    /// `N K_t v_max / R` of a DC motor, `min(limit, k_t u_max)` of a torque drive; `None`
    /// when nothing bounds it.
    #[must_use]
    pub fn peak_torque(&self) -> Option<f64> {
        match &self.actuator {
            ActuatorParams::DcMotor { motor, gear, .. } => self
                .motor_voltage_max()
                .map(|v| gear.ratio * motor.torque_constant * v / motor.resistance),
            ActuatorParams::Torque(t) => {
                let by_command = self.dac.max_output().map(|u| t.gain * u);
                match (t.limit, by_command) {
                    (Some(l), Some(c)) => Some(l.min(c)),
                    (l, c) => l.or(c),
                }
            }
        }
    }

    /// The largest `|q|` [rad] the position sensor reports without saturating; `None` when it
    /// reports any angle.
    #[must_use]
    pub fn angle_range(&self) -> Option<f64> {
        match &self.sensor {
            PositionSensor::Potentiometer { pot, adc } => {
                let by_adc =
                    (adc.range - adc.offset.abs()) / ((1.0 + adc.gain_error) * pot.sensitivity);
                Some((0.5 * pot.span).min(by_adc))
            }
            PositionSensor::Encoder { .. } | PositionSensor::Exact => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::{DacParams, TorqueDriveParams};

    #[test]
    fn the_paper_joint_reaches_its_rated_data() {
        // From the rated data alone (24 V, 2 rpm, 1.5 N m, no-load speed 1.25 x rated): the
        // no-load speed is 2.5 rpm and the stall torque 1.5 / (1 - 1/1.25) = 7.5 N m, at the
        // full 10 V command times the bridge's 2.4 V/V = 24 V.
        let j = JointRigParams::paper(0.0);
        assert!((j.motor_voltage_max().unwrap() - 24.0).abs() < 1e-12);
        let rpm = j.no_load_speed().unwrap() * 60.0 / std::f64::consts::TAU;
        assert!((rpm - 2.5).abs() < 1e-9, "{rpm}");
        assert!((j.peak_torque().unwrap() - 7.5).abs() < 1e-9);
        // 0.033 V/deg over 300 deg: +-150 deg (the +-10 V converter would allow 303 deg).
        assert!((j.angle_range().unwrap().to_degrees() - 150.0).abs() < 1e-9);
    }

    #[test]
    fn the_drive_and_the_converters_set_the_limits() {
        let mut j = JointRigParams::paper(0.0);
        // Half the bridge gain: half the voltage, half the speed, half the torque.
        if let ActuatorParams::DcMotor { drive, .. } = &mut j.actuator {
            drive.gain = 1.2;
        }
        assert!((j.no_load_speed().unwrap() * 60.0 / std::f64::consts::TAU - 1.25).abs() < 1e-9);
        assert!((j.peak_torque().unwrap() - 3.75).abs() < 1e-9);
        // A dead zone of 2 V loses 2 V of the command: 8 V x 1.2 = 9.6 V.
        if let ActuatorParams::DcMotor { drive, .. } = &mut j.actuator {
            drive.dead_zone = 2.0;
        }
        assert!((j.motor_voltage_max().unwrap() - 9.6).abs() < 1e-12);
        // Without a DAC limit the supply bounds the voltage.
        j.dac = DacParams {
            limit: None,
            bits: 0,
            range: 10.0,
        };
        assert_eq!(j.motor_voltage_max(), Some(24.0));
        // An ADC of +-2 V at 0.033 V/deg clips at 60.6 deg, before the pot's 150 deg; an
        // offset of 0.2 V takes 6.06 deg of it.
        if let PositionSensor::Potentiometer { adc, .. } = &mut j.sensor {
            adc.range = 2.0;
            adc.offset = 0.2;
        }
        assert!((j.angle_range().unwrap().to_degrees() - 1.8 / 0.033).abs() < 1e-9);

        let mut t = JointRigParams::textbook();
        assert_eq!(t.peak_torque(), None);
        assert_eq!(t.no_load_speed(), None);
        assert_eq!(t.angle_range(), None);
        t.actuator = ActuatorParams::Torque(TorqueDriveParams {
            gain: 3.0,
            limit: Some(40.0),
        });
        assert_eq!(t.peak_torque(), Some(40.0));
        t.dac.limit = Some(10.0);
        assert_eq!(t.peak_torque(), Some(30.0));
    }
}
