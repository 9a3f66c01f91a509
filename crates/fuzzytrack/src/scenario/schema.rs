//! The scenario file's schema, as serde reads it. Every table rejects unknown keys; keys with
//! units other than SI and radians carry the unit in their name (`start_deg`, `span_deg`).
//! [`super::build`] turns these into validated library types.

use serde::{Deserialize, Deserializer};

/// A per-joint value: one number for every joint, or a list with one per joint.
#[derive(Debug, Clone, PartialEq)]
pub enum PerJoint {
    /// The same value on every joint.
    All(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerJoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a list of numbers, one per joint")
            }
            fn visit_f64<E>(self, v: f64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<PerJoint, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(PerJoint::Each(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// A square matrix as written: a number (times the identity), a list (the diagonal) or a
/// list of rows.
#[derive(Debug, Clone, PartialEq)]
pub enum MatrixValue {
    /// `x I`.
    Scalar(f64),
    /// `diag(d)`.
    Diagonal(Vec<f64>),
    /// Rows.
    Rows(Vec<Vec<f64>>),
}

impl<'de> Deserialize<'de> for MatrixValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Scalar(f64),
            Diagonal(Vec<f64>),
            Rows(Vec<Vec<f64>>),
        }
        Ok(
            match Raw::deserialize(d).map_err(|_| {
                serde::de::Error::custom(
                    "expected a number (times the identity), a list (the diagonal) or a list of rows",
                )
            })? {
                Raw::Scalar(x) => Self::Scalar(x),
                Raw::Diagonal(v) => Self::Diagonal(v),
                Raw::Rows(r) => Self::Rows(r),
            },
        )
    }
}

/// A number or the word `"none"` (for limits that can be absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// A limit.
    Value(f64),
    /// No limit.
    None,
}

impl<'de> Deserialize<'de> for Limit {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Limit;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a positive number or \"none\"")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Limit, E> {
                Ok(Limit::Value(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Limit, E> {
                Ok(Limit::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Limit, E> {
                if v == "none" {
                    Ok(Limit::None)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name and description.
    pub scenario: ScenarioMeta,
    /// Run settings.
    pub sim: SimSection,
    /// The true robot.
    pub robot: RobotSection,
    /// The rig's hardware (merged from `rig.all` and `rig.joint[i]` before this is read).
    pub rig: RigSection,
    /// The reference (merged from `trajectory.all` and `trajectory.joint[i]`).
    pub trajectory: TrajectorySection,
    /// Initial state.
    pub initial: InitialSection,
    /// Performance measures.
    pub metrics: MetricsSection,
    /// Controllers to compare.
    pub controller: Vec<ControllerSection>,
    /// A robustness study over this scenario (read by `fuzzytrack::study`; a plain run
    /// ignores it).
    #[serde(default)]
    pub study: Option<toml::Table>,
    /// Gain-tuning settings (read by `fuzzytrack::tune`; a plain run ignores it).
    #[serde(default)]
    pub tune: Option<toml::Table>,
    /// The safety supervisor's limits (see `scenario::safety`); absent: nothing checked.
    #[serde(default)]
    pub safety: Option<super::safety::SafetySection>,
    /// How a DAQ card is wired to the arm (see `scenario::daq`); absent: no card.
    #[serde(default)]
    pub daq: Option<super::daq::DaqSection>,
}

/// `[scenario]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioMeta {
    /// Short name, used in output.
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
}

/// `[sim]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSection {
    /// Run length [s].
    pub duration: f64,
    /// Control period [s].
    pub period: f64,
    /// Integration steps per period.
    pub substeps: i64,
    /// `rk4`, `heun` or `euler`.
    pub integrator: String,
    /// One-sample computation delay.
    pub computation_delay: bool,
    /// Seed of the noise generator.
    pub seed: i64,
    /// Runaway limit on `|q|` [rad].
    pub runaway_position: f64,
    /// Runaway limit on `|qd|` [rad/s].
    pub runaway_velocity: f64,
}

/// `[robot]`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "model", deny_unknown_fields)]
pub enum RobotSection {
    /// The closed-form planar two-link arm.
    #[serde(rename = "planar2")]
    Planar2 {
        /// Link masses [kg].
        mass: [f64; 2],
        /// Link lengths [m].
        length: [f64; 2],
        /// Centre-of-mass distances [m].
        com: [f64; 2],
        /// Inertias about the centres of mass [kg m²].
        inertia: [f64; 2],
        /// In-plane gravity [m/s²]; 0 for a horizontal arm.
        gravity: f64,
        /// Point mass at the tip of link 2 [kg] (optional, default 0).
        #[serde(default)]
        payload: f64,
    },
    /// A serial chain from a URDF file.
    #[serde(rename = "urdf")]
    Urdf {
        /// Path, relative to the scenario file.
        file: String,
        /// Tip link, for a branching tree (optional).
        tip: Option<String>,
        /// Gravity in the base frame [m/s²] (optional; default: the file's, or (0, 0, -9.81)).
        gravity: Option<[f64; 3]>,
        /// Reflected rotor inertia per joint [kg m²] (optional; replaces the file's).
        armature: Option<PerJoint>,
        /// A point mass on the last link (optional).
        payload: Option<PayloadSection>,
    },
    /// A serial chain from a DH table (TOML).
    #[serde(rename = "dh")]
    Dh {
        /// Path, relative to the scenario file.
        file: String,
        /// Gravity in the base frame [m/s²] (optional; default: the file's, or (0, 0, -9.81)).
        gravity: Option<[f64; 3]>,
        /// Reflected rotor inertia per joint [kg m²] (optional; replaces the file's).
        armature: Option<PerJoint>,
        /// A point mass on the last link (optional).
        payload: Option<PayloadSection>,
    },
    /// A built-in robot (`fuzzytrack robots` lists them).
    #[serde(rename = "builtin")]
    Builtin {
        /// Its name, e.g. `puma560`.
        name: String,
        /// Gravity in the base frame [m/s²] (optional; default: the file's, or (0, 0, -9.81)).
        gravity: Option<[f64; 3]>,
        /// Reflected rotor inertia per joint [kg m²] (optional; replaces the file's).
        armature: Option<PerJoint>,
        /// A point mass on the last link (optional).
        payload: Option<PayloadSection>,
    },
}

/// A point mass carried by the last link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSection {
    /// [kg]
    pub mass: f64,
    /// Its position in the last link's frame [m].
    pub position: [f64; 3],
}

/// `[rig]` after merging: one table per joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSection {
    /// Per-joint hardware.
    pub joint: Vec<JointRigSection>,
}

/// `[[rig.joint]]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointRigSection {
    /// DAC (absent: ideal, no limit).
    #[serde(default)]
    pub dac: DacSection,
    /// Drive (absent: an ideal torque drive, gain 1, no limit).
    #[serde(default)]
    pub drive: DriveSection,
    /// Motor (voltage drives only).
    pub motor: Option<MotorSection>,
    /// Gear (voltage drives only).
    pub gear: Option<GearSection>,
    /// Friction (absent: none).
    pub friction: Option<FrictionSection>,
    /// Position sensor (absent: exact).
    #[serde(default)]
    pub sensor: SensorSection,
    /// Velocity estimator (absent: exact).
    #[serde(default)]
    pub velocity: VelocitySection,
}

impl Default for DacSection {
    /// An ideal converter: no limit, no quantisation.
    fn default() -> Self {
        Self {
            limit: Limit::None,
            bits: 0,
            range: 1.0,
        }
    }
}

impl Default for DriveSection {
    /// An ideal torque source: gain 1 N m per command unit, no limit.
    fn default() -> Self {
        Self::Torque {
            gain: 1.0,
            limit: Limit::None,
        }
    }
}

impl Default for SensorSection {
    fn default() -> Self {
        Self::Exact {}
    }
}

impl Default for VelocitySection {
    fn default() -> Self {
        Self::Exact {}
    }
}

/// `dac`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DacSection {
    /// Output limit [command unit] or `"none"`.
    pub limit: Limit,
    /// Resolution [bits], 0 for ideal.
    pub bits: i64,
    /// Half span of the quantiser [command unit].
    pub range: f64,
}

/// `drive`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum DriveSection {
    /// H-bridge feeding a DC motor.
    #[serde(rename = "h_bridge")]
    HBridge {
        /// Voltage gain [V/V].
        gain: f64,
        /// Supply [V].
        supply_volts: f64,
        /// Input dead zone [V].
        dead_zone_volts: f64,
    },
    /// Torque drive.
    #[serde(rename = "torque")]
    Torque {
        /// Torque per command unit [N m].
        gain: f64,
        /// Torque limit [N m] or `"none"`.
        limit: Limit,
    },
}

/// `motor`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSection {
    /// [Ω]
    pub resistance: f64,
    /// [H]
    pub inductance: f64,
    /// [N m/A]
    pub torque_constant: f64,
    /// [V s/rad]
    pub back_emf_constant: f64,
    /// [kg m²]
    pub rotor_inertia: f64,
}

/// `gear`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSection {
    /// Ratio [-].
    pub ratio: f64,
    /// Backlash [° at the joint].
    pub backlash_deg: f64,
    /// Contact stiffness [N m/rad].
    pub stiffness: f64,
    /// Contact damping [N m s/rad].
    pub damping: f64,
}

/// `friction`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSection {
    /// `smooth` or `stick_slip`.
    pub model: String,
    /// [N m s/rad]
    pub viscous: f64,
    /// [N m]
    pub coulomb: f64,
    /// Static friction [N m].
    #[serde(rename = "static")]
    pub stiction: f64,
    /// [rad/s]
    pub stribeck_velocity: f64,
    /// Smoothing width or stick band [rad/s].
    pub zero_velocity: f64,
}

/// `sensor`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum SensorSection {
    /// Potentiometer and ADC.
    #[serde(rename = "potentiometer")]
    Potentiometer {
        /// [V/°]
        volts_per_deg: f64,
        /// [°]
        span_deg: f64,
        /// ADC resolution [bits], 0 for ideal.
        adc_bits: i64,
        /// ADC half span [V].
        adc_range_volts: f64,
        /// ADC offset error [V].
        offset_volts: f64,
        /// ADC gain error [-].
        gain_error: f64,
        /// Input noise, standard deviation [V].
        noise_rms_volts: f64,
    },
    /// Incremental encoder.
    #[serde(rename = "encoder")]
    Encoder {
        /// Counts per joint revolution.
        counts_per_rev: f64,
    },
    /// The true angle.
    #[serde(rename = "exact")]
    Exact {},
}

/// `velocity`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum VelocitySection {
    /// `(q_k - q_(k-1)) / T`.
    #[serde(rename = "backward_difference")]
    BackwardDifference {},
    /// Low-passed backward difference.
    #[serde(rename = "filtered")]
    Filtered {
        /// [Hz]
        cutoff_hz: f64,
    },
    /// The true velocity.
    #[serde(rename = "exact")]
    Exact {},
}

/// `[trajectory]` after merging.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySection {
    /// Per-joint profiles.
    pub joint: Vec<JointTrajectorySection>,
}

/// `[[trajectory.joint]]`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum JointTrajectorySection {
    /// Cubic, eqs. (26)-(27).
    #[serde(rename = "cubic")]
    Cubic {
        /// [°]
        start_deg: f64,
        /// [°]
        end_deg: f64,
        /// [°/s]
        #[serde(default)]
        v_start_deg_s: f64,
        /// [°/s]
        #[serde(default)]
        v_end_deg_s: f64,
        /// [s]
        duration: f64,
    },
    /// Quintic.
    #[serde(rename = "quintic")]
    Quintic {
        /// [°]
        start_deg: f64,
        /// [°]
        end_deg: f64,
        /// [°/s]
        #[serde(default)]
        v_start_deg_s: f64,
        /// [°/s]
        #[serde(default)]
        v_end_deg_s: f64,
        /// [°/s²]
        #[serde(default)]
        a_start_deg_s2: f64,
        /// [°/s²]
        #[serde(default)]
        a_end_deg_s2: f64,
        /// [s]
        duration: f64,
    },
    /// Linear with parabolic blends.
    #[serde(rename = "lspb")]
    Lspb {
        /// [°]
        start_deg: f64,
        /// [°]
        end_deg: f64,
        /// [s]
        duration: f64,
        /// Cruise speed [°/s] (give this or `blend_fraction`).
        cruise_velocity_deg_s: Option<f64>,
        /// Blend time as a fraction of the duration (give this or the cruise speed).
        blend_fraction: Option<f64>,
    },
    /// Sinusoid.
    #[serde(rename = "sinusoid")]
    Sinusoid {
        /// [°]
        offset_deg: f64,
        /// [°]
        amplitude_deg: f64,
        /// [Hz]
        frequency_hz: f64,
        /// [°]
        #[serde(default)]
        phase_deg: f64,
        /// End time [s] (held afterwards); omit for none.
        duration: Option<f64>,
    },
    /// Finite Fourier series `offset + Σ_l (sin_l sin(2π l f t) + cos_l cos(2π l f t))`.
    #[serde(rename = "fourier")]
    Fourier {
        /// [°]
        offset_deg: f64,
        /// Base frequency `f` [Hz].
        frequency_hz: f64,
        /// Sine amplitudes of harmonics 1, 2, ... [°].
        sin_deg: Vec<f64>,
        /// Cosine amplitudes of harmonics 1, 2, ... [°].
        cos_deg: Vec<f64>,
        /// End time [s] (held afterwards); omit for none.
        duration: Option<f64>,
    },
    /// Constant position.
    #[serde(rename = "constant")]
    Constant {
        /// [°]
        position_deg: f64,
    },
}

/// `[initial]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// Joint positions [°].
    pub q_deg: PerJoint,
    /// Joint velocities [°/s].
    pub qd_deg_s: PerJoint,
}

/// `[metrics]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSection {
    /// [s]
    pub window_start: f64,
    /// [s]; omit for the end of the run.
    pub window_end: Option<f64>,
    /// [-]
    pub settling_fraction: f64,
    /// [°]
    pub settling_floor_deg: f64,
    /// [s]; optional, default 1 s.
    #[serde(default = "default_settling_hold")]
    pub settling_hold: f64,
}

fn default_settling_hold() -> f64 {
    crate::metrics::MetricsConfig::default().settling_hold
}

/// Where a model-based controller's model comes from.
#[derive(Debug, Clone)]
pub enum ModelSource {
    /// A copy of the scenario's `[robot]`.
    Robot,
    /// Its own robot table (same keys as `[robot]`).
    Own(RobotSection),
}

impl<'de> Deserialize<'de> for ModelSource {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Word(String),
            Table(RobotSection),
        }
        match Raw::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
                "expected \"robot\" (a copy of [robot]) or a robot table like [robot]",
            )
        })? {
            Raw::Word(w) if w == "robot" => Ok(Self::Robot),
            Raw::Word(w) => Err(serde::de::Error::custom(format!(
                "unknown model source \"{w}\": expected \"robot\" or a robot table"
            ))),
            Raw::Table(t) => Ok(Self::Own(t)),
        }
    }
}

/// `[[controller]]`
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum ControllerSection {
    /// PD, eq. (31).
    #[serde(rename = "pd")]
    Pd {
        /// Display name (defaults to `PD`).
        name: Option<String>,
        /// [command unit / rad]
        kp: PerJoint,
        /// [command unit s / rad]
        kd: PerJoint,
    },
    /// Closed-form FLC, eq. (25).
    #[serde(rename = "flc")]
    Flc {
        /// Display name (defaults to `FLC`).
        name: Option<String>,
        /// [command unit]
        a_u: PerJoint,
        /// [1/rad]
        a_ep: PerJoint,
        /// [s/rad]
        a_ev: PerJoint,
    },
    /// Computed torque, eq. (6).
    #[serde(rename = "ctc")]
    Ctc {
        /// Display name (defaults to `CTC`).
        name: Option<String>,
        /// [1/s²]
        kp: PerJoint,
        /// [1/s]
        kv: PerJoint,
        /// The controller's own model.
        model: ModelSource,
    },
    /// A fuzzy PD controller around a rule base (`.fis` or TOML file).
    #[serde(rename = "fis")]
    Fis {
        /// Display name (defaults to `FIS`).
        name: Option<String>,
        /// Rule base: a path relative to the scenario file, or `builtin:NAME`.
        file: String,
        /// Scale of `e` into the first input [1/rad].
        e_scale: PerJoint,
        /// Scale of `ed` into the second input [s/rad].
        ed_scale: PerJoint,
        /// Scale of the output [command unit].
        output_scale: PerJoint,
        /// `command` (the output pushes towards the reference) or `paper` (the output is
        /// eq. 25's u; the command is its negative).
        output_sign: String,
    },
    /// PD with gravity compensation from the controller's model.
    #[serde(rename = "pd_gravity")]
    PdGravity {
        /// Display name (defaults to `PD+G`).
        name: Option<String>,
        /// [command unit / rad]
        kp: PerJoint,
        /// [command unit s / rad]
        kd: PerJoint,
        /// The controller's own model.
        model: ModelSource,
    },
    /// Sliding mode, eqs. (14), (16).
    #[serde(rename = "smc")]
    Smc {
        /// Display name (defaults to `SMC`).
        name: Option<String>,
        /// [1/s]
        c1: PerJoint,
        /// [1/s²]
        c2: PerJoint,
        /// [rad/s²]
        k: PerJoint,
        /// [rad/s]
        boundary_layer: PerJoint,
        /// `constant` (with `m_hat`, `h_hat`) or `model` (with `model`).
        estimate: String,
        /// Constant `M̂` [kg m²]: a number (times the identity), the diagonal, or rows.
        m_hat: Option<MatrixValue>,
        /// Constant `ĥ` [N m].
        h_hat: Option<PerJoint>,
        /// The model for `estimate = "model"`.
        model: Option<ModelSource>,
    },
}
