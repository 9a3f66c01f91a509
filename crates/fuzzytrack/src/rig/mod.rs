//! The digital twin of the test rig's hardware, joint by joint.
//!
//! One joint of the paper's rig (Section 4.1), from the controller's command to the measured
//! angle it reads back:
//!
//! ```text
//! command [V] -> DAC (clip ±10 V, 16 bit) -> H-bridge (gain, dead zone, supply)
//!   -> DC motor (R, L, K_t, K_e) -> gear (N, rotor inertia N² J_m, backlash) -> joint
//! joint angle -> potentiometer (0.033 V/°, 300°) -> ADC (16 bit, ±10 V, offset, noise)
//!   -> measured angle -> differentiator -> estimated velocity
//! ```
//!
//! with friction at the joint. Each stage is a module with its parameters and equations;
//! [`JointRigParams`] assembles one joint, [`RigParams`] the whole rig. A
//! [torque-commanded drive](ActuatorParams::Torque) with [exact sensors](PositionSensor::Exact)
//! gives the textbook plant other tools simulate; [`RigParams::idealised`] switches every
//! imperfection off while keeping the actuators and their limits.

pub mod adc;
mod capability;
pub mod dac;
pub mod dc_motor;
pub mod differentiator;
pub mod drive;
pub mod friction;
pub mod gear;
pub mod potentiometer;

pub use adc::AdcParams;
pub use dac::DacParams;
pub use dc_motor::{DcMotorParams, RatedGearmotor};
pub use differentiator::{DifferentiatorState, VelocityEstimator};
pub use drive::{HBridgeParams, TorqueDriveParams};
pub use friction::{FrictionModel, FrictionParams};
pub use gear::GearParams;
pub use potentiometer::PotentiometerParams;

use crate::error::ParamError;

/// What turns the held DAC output into joint torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ActuatorParams {
    /// H-bridge, brushed DC motor and gear (the paper's rig): the command is a voltage.
    DcMotor {
        /// The H-bridge.
        drive: HBridgeParams,
        /// The motor.
        motor: DcMotorParams,
        /// The gear.
        gear: GearParams,
    },
    /// Torque-commanded drive: the command is a torque (times the drive's gain).
    Torque(TorqueDriveParams),
}

impl ActuatorParams {
    /// Reflected rotor inertia that adds to the joint's mass-matrix diagonal [kg m²]: `N² J_m`
    /// for a rigid gear, 0 with backlash (the rotor is then a body of its own) or for a torque
    /// drive.
    #[must_use]
    pub fn armature(&self) -> f64 {
        match self {
            Self::DcMotor { motor, gear, .. } if gear.backlash == 0.0 => {
                gear.reflected_inertia(motor.rotor_inertia)
            }
            _ => 0.0,
        }
    }

    /// Whether the gear has backlash (the rotor then has its own state).
    #[must_use]
    pub fn has_backlash(&self) -> bool {
        matches!(self, Self::DcMotor { gear, .. } if gear.backlash > 0.0)
    }

    /// Whether the motor has inductance (the current then has its own state).
    #[must_use]
    pub fn has_inductance(&self) -> bool {
        matches!(self, Self::DcMotor { motor, .. } if motor.inductance > 0.0)
    }
}

/// How the joint angle is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PositionSensor {
    /// Potentiometer read by an ADC; the software converts volts back to radians with the
    /// potentiometer's nominal sensitivity.
    Potentiometer {
        /// The potentiometer.
        pot: PotentiometerParams,
        /// The converter.
        adc: AdcParams,
    },
    /// Incremental encoder: the angle in whole counts, `q_meas = floor(q / d) d` with
    /// `d = 2 pi / counts_per_rev` (counts per joint revolution, after any gear).
    Encoder {
        /// Counts per revolution of the joint.
        counts_per_rev: f64,
    },
    /// The true angle.
    Exact,
}

/// One joint of the rig.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRigParams {
    /// The DAC that outputs the command.
    pub dac: DacParams,
    /// Drive, motor and gear, or a torque drive.
    pub actuator: ActuatorParams,
    /// Friction at the joint.
    pub friction: FrictionParams,
    /// Position measurement.
    pub sensor: PositionSensor,
    /// Velocity estimation.
    pub velocity: VelocityEstimator,
}

/// The paper's motor derivation: rated 24 V, 2 rpm, 1.5 N m at the output, with the
/// assumptions of [`RigParams::paper`].
#[must_use]
pub fn paper_gearmotor() -> RatedGearmotor {
    RatedGearmotor {
        voltage: 24.0,
        speed: 2.0 * std::f64::consts::TAU / 60.0,
        torque: 1.5,
        no_load_speed_ratio: 1.25,
        gear_ratio: 1200.0,
        rotor_inertia: 2.0e-7,
    }
}

impl JointRigParams {
    /// One joint of the paper's rig with the documented assumptions (see
    /// [`RigParams::paper`]). `adc_offset` is the card's offset error on this channel [V].
    #[must_use]
    pub fn paper(adc_offset: f64) -> Self {
        let rated = paper_gearmotor();
        Self {
            dac: DacParams::PAPER,
            actuator: ActuatorParams::DcMotor {
                drive: HBridgeParams {
                    gain: 2.4,
                    supply: 24.0,
                    dead_zone: 0.0,
                },
                motor: rated.derive().expect("the paper's rated data are valid"),
                gear: GearParams {
                    ratio: rated.gear_ratio,
                    backlash: 0.0,
                    stiffness: 500.0,
                    damping: 0.5,
                },
            },
            friction: FrictionParams {
                model: FrictionModel::Smooth,
                viscous: 0.02,
                coulomb: 0.10,
                stiction: 0.12,
                stribeck_velocity: 0.1,
                zero_velocity: 0.02,
            },
            sensor: PositionSensor::Potentiometer {
                pot: PotentiometerParams::paper(),
                adc: AdcParams {
                    bits: 16,
                    range: 10.0,
                    offset: adc_offset,
                    gain_error: 0.0,
                    noise_rms: 3.0e-4,
                },
            },
            velocity: VelocityEstimator::BackwardDifference,
        }
    }

    /// A textbook joint: torque drive with gain 1 and no limit, no friction, exact sensors.
    #[must_use]
    pub fn textbook() -> Self {
        Self {
            dac: DacParams {
                limit: None,
                bits: 0,
                range: 10.0,
            },
            actuator: ActuatorParams::Torque(TorqueDriveParams {
                gain: 1.0,
                limit: None,
            }),
            friction: FrictionParams::NONE,
            sensor: PositionSensor::Exact,
            velocity: VelocityEstimator::Exact,
        }
    }

    /// Validates every stage against the control period `dt` [s].
    ///
    /// # Errors
    /// A [`ParamError`] whose key names the stage (`dac.bits`, `motor.resistance`, ...): the
    /// first of [`JointRigParams::problems`].
    pub fn validate(&self, dt: f64) -> Result<(), ParamError> {
        self.problems(dt).into_iter().next().map_or(Ok(()), Err)
    }

    /// Every rule each stage breaks against the control period `dt` [s] (empty when the
    /// joint is valid), each key naming its stage, so that a scenario's author sees every
    /// problem of every stage at once.
    #[must_use]
    pub fn problems(&self, dt: f64) -> Vec<ParamError> {
        let mut out = Vec::new();
        let mut stage = |found: Vec<ParamError>, name: &str| {
            out.extend(found.into_iter().map(|e| e.within(name)));
        };
        stage(self.dac.problems(), "dac");
        match &self.actuator {
            ActuatorParams::DcMotor { drive, motor, gear } => {
                stage(drive.problems(), "drive");
                stage(motor.problems(), "motor");
                stage(gear.problems(), "gear");
            }
            ActuatorParams::Torque(t) => stage(t.problems(), "drive"),
        }
        stage(self.friction.problems(), "friction");
        match &self.sensor {
            PositionSensor::Potentiometer { pot, adc } => {
                stage(pot.problems(), "sensor");
                stage(adc.problems(), "sensor");
            }
            PositionSensor::Encoder { counts_per_rev } => stage(
                crate::error::check::positive("counts_per_rev", *counts_per_rev)
                    .err()
                    .into_iter()
                    .collect(),
                "sensor",
            ),
            PositionSensor::Exact => {}
        }
        stage(self.velocity.problems(dt), "velocity");
        out
    }

    /// The same joint with every imperfection switched off: no DAC or ADC quantisation, no
    /// dead zone, no backlash, no friction, exact position and velocity. Drive, motor, gear,
    /// rotor inertia and the command and supply limits stay.
    #[must_use]
    pub fn idealised(&self) -> Self {
        let mut j = *self;
        j.dac.bits = 0;
        if let ActuatorParams::DcMotor { drive, gear, .. } = &mut j.actuator {
            drive.dead_zone = 0.0;
            gear.backlash = 0.0;
        }
        j.friction = FrictionParams::NONE;
        j.sensor = PositionSensor::Exact;
        j.velocity = VelocityEstimator::Exact;
        j
    }

    /// Measured angle [rad] of the true angle `q` [rad] with the standard-normal sample
    /// `noise` (scaled here by the ADC's noise level).
    #[inline]
    #[must_use]
    pub fn measure(&self, q: f64, noise: f64) -> f64 {
        self.measure_with_counts(q, noise).0
    }

    /// [`measure`](Self::measure), and the sensor's raw reading in its counts: the ADC's
    /// signed code ([`AdcParams::code`]) or the encoder's count, an integer held in an `f64`;
    /// NaN for a sensor without counts (exact, or an ideal ADC). The angle is
    /// [`angle_of_counts`](Self::angle_of_counts) of the counts, to the bit.
    #[inline]
    #[must_use]
    pub fn measure_with_counts(&self, q: f64, noise: f64) -> (f64, f64) {
        match &self.sensor {
            PositionSensor::Potentiometer { pot, adc } => {
                let (v, noise) = (pot.voltage(q), noise * adc.noise_rms);
                match adc.code(v, noise) {
                    Some(code) => (pot.angle(adc.volts(code)), code),
                    None => (pot.angle(adc.read(v, noise)), f64::NAN),
                }
            }
            PositionSensor::Encoder { counts_per_rev } => {
                let count = (q / encoder_step(*counts_per_rev)).floor();
                (count * encoder_step(*counts_per_rev), count)
            }
            PositionSensor::Exact => (q, f64::NAN),
        }
    }

    /// The measured angle [rad] of a raw reading in the sensor's counts (see
    /// [`measure_with_counts`](Self::measure_with_counts)): `lsb c / S` for a potentiometer
    /// read by an ADC of `bits` bits on `±range` (`lsb = 2 range / 2^bits`, `S` the nominal
    /// V/rad), `2 pi c / counts_per_rev` for an encoder; `None` for a sensor without counts.
    #[inline]
    #[must_use]
    pub fn angle_of_counts(&self, counts: f64) -> Option<f64> {
        match &self.sensor {
            PositionSensor::Potentiometer { pot, adc } if adc.bits > 0 => {
                Some(pot.angle(adc.volts(counts)))
            }
            PositionSensor::Encoder { counts_per_rev } => {
                Some(counts * encoder_step(*counts_per_rev))
            }
            _ => None,
        }
    }

    /// The true angle [rad] that the sensor, without noise or quantisation, reads as `q_meas`
    /// [rad]: the inverse of [`measure`](Self::measure) of a noise-free ideal ADC inside the
    /// span (the offset and the gain error undone); `q_meas` itself for an encoder or exact
    /// sensor.
    #[must_use]
    pub fn unmeasure(&self, q_meas: f64) -> f64 {
        match &self.sensor {
            PositionSensor::Potentiometer { pot, adc } => {
                let v_read = q_meas * pot.sensitivity;
                (v_read - adc.offset) / ((1.0 + adc.gain_error) * pot.sensitivity)
            }
            PositionSensor::Encoder { .. } | PositionSensor::Exact => q_meas,
        }
    }

    /// Whether the position sensor reads in counts (a potentiometer read by a quantising ADC,
    /// or an encoder).
    #[must_use]
    pub fn has_counts(&self) -> bool {
        self.angle_of_counts(0.0).is_some()
    }

    /// Whether the position measurement draws noise.
    #[must_use]
    pub fn is_noisy(&self) -> bool {
        matches!(&self.sensor, PositionSensor::Potentiometer { adc, .. } if adc.noise_rms > 0.0)
    }
}

/// One count of an encoder of `counts_per_rev` counts per revolution [rad].
#[inline]
fn encoder_step(counts_per_rev: f64) -> f64 {
    std::f64::consts::TAU / counts_per_rev
}

/// The whole rig: one [`JointRigParams`] per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RigParams {
    /// Per-joint hardware, base joint first.
    pub joints: Vec<JointRigParams>,
}

impl RigParams {
    /// The paper's two-joint rig with the assumptions that complete it. Known from the paper:
    /// ±10 V 16-bit DAC and ADC, H-bridge, 24 V / 2 rpm / 1.5 N m gear-motors, 0.033 V/° 300°
    /// potentiometers, backward-difference velocity. Assumed (the paper does not say):
    ///
    /// - H-bridge gain 2.4 V/V (full ±10 V command gives the 24 V rated voltage), no dead zone;
    /// - linear torque-speed line with the no-load speed 1.25 x the rated speed (rated at 80 %
    ///   of no-load), a lossless gear of ratio 1200 and a rotor inertia of 2e-7 kg m², which
    ///   give `R = 293 Ω`, `K_t = K_e = 0.0764` (N m/A, V s/rad), stall torque 7.5 N m at the
    ///   output and a reflected rotor inertia of 0.288 kg m² per joint; no inductance
    ///   (`L/R` is far below the 1 ms period for a motor of this size);
    /// - joint friction: viscous 0.02 N m s/rad, Coulomb 0.10 N m, static 0.12 N m (Stribeck
    ///   velocity 0.1 rad/s), smooth model with width 0.02 rad/s;
    /// - no backlash;
    /// - ADC offsets of +4.5 mV (joint 1) and -4.5 mV (joint 2), half the card's 8.984 mV
    ///   absolute-accuracy bound, and 0.3 mV rms input noise (about one count).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            joints: vec![
                JointRigParams::paper(4.5e-3),
                JointRigParams::paper(-4.5e-3),
            ],
        }
    }

    /// A textbook rig of `n` joints: torque drives, no friction, exact sensors.
    #[must_use]
    pub fn textbook(n: usize) -> Self {
        Self {
            joints: vec![JointRigParams::textbook(); n],
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Validates every joint against the control period `dt` [s].
    ///
    /// # Errors
    /// A [`ParamError`] whose key starts with `joint[i]`.
    pub fn validate(&self, dt: f64) -> Result<(), ParamError> {
        for (i, j) in self.joints.iter().enumerate() {
            j.validate(dt)
                .map_err(|e| e.within(&format!("joint[{i}]")))?;
        }
        Ok(())
    }

    /// Every joint [idealised](JointRigParams::idealised).
    #[must_use]
    pub fn idealised(&self) -> Self {
        Self {
            joints: self.joints.iter().map(JointRigParams::idealised).collect(),
        }
    }
}
