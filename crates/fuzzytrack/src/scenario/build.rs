//! From the schema to validated library objects. Every error is a [`ParamError`] whose key is
//! the scenario's key path.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;

use super::controller::ScenarioController;
use super::schema::*;
use crate::control::{
    Controller, Ctc, CtcGains, Flc, FlcGains, FuzzyPd, FuzzyPdGains, NominalModel, OutputSign, Pd,
    PdGains, PdGravity, Smc, SmcEstimate, SmcGains, fuzzy_pd::BUILTIN_FIS,
};
use crate::error::{Broken, ParamError, check};
use crate::metrics::MetricsConfig;
use crate::model::{Dynamics, Planar2, Planar2Params, Robot, builtin, dh, urdf};
use crate::rig::{
    ActuatorParams, AdcParams, DacParams, DcMotorParams, FrictionModel, FrictionParams, GearParams,
    HBridgeParams, JointRigParams, PositionSensor, PotentiometerParams, RigParams,
    TorqueDriveParams, VelocityEstimator,
};
use crate::sim::{InitialState, Integrator, SimConfig};
use crate::trajectory::{self, JointTrajectory, Trajectory};

/// Builds the robot of a `[robot]` table; files are relative to `base` (the scenario file's
/// folder).
pub(super) fn robot(r: &RobotSection, base: Option<&Path>) -> Result<Robot, ParamError> {
    let resolve = |file: &str| -> PathBuf {
        match base {
            Some(b) if Path::new(file).is_relative() => b.join(file),
            _ => PathBuf::from(file),
        }
    };
    let load_error = |file: &str, e: &dyn std::fmt::Display| {
        ParamError::new(
            "file",
            format!("\"{file}\""),
            format!("cannot load the robot: {e}"),
        )
    };
    let (chain, gravity, armature, payload) = match r {
        RobotSection::Planar2 {
            mass,
            length,
            com,
            inertia,
            gravity,
            payload,
        } => {
            check::non_negative("payload", *payload)?;
            let params = Planar2Params {
                mass: *mass,
                length: *length,
                com: *com,
                inertia: *inertia,
                gravity: *gravity,
            };
            // Validate the arm as written before adding the payload, so errors name its keys.
            Planar2::new(params)?;
            return Ok(Robot::Planar2(Planar2::new(params.with_payload(*payload))?));
        }
        RobotSection::Urdf {
            file,
            tip,
            gravity,
            armature,
            payload,
        } => {
            let options = urdf::UrdfOptions {
                tip: tip.clone(),
                gravity: None,
            };
            let chain =
                urdf::from_file_with(resolve(file), &options).map_err(|e| load_error(file, &e))?;
            (chain, gravity, armature, payload)
        }
        RobotSection::Dh {
            file,
            gravity,
            armature,
            payload,
        } => {
            let chain = dh::from_file(resolve(file)).map_err(|e| load_error(file, &e))?;
            (chain, gravity, armature, payload)
        }
        RobotSection::Builtin {
            name,
            gravity,
            armature,
            payload,
        } => {
            let chain = builtin::load(name)
                .map_err(|e| ParamError::new("name", format!("\"{name}\""), e.to_string()))?;
            (chain, gravity, armature, payload)
        }
    };
    let mut chain = chain;
    if let Some(g) = gravity {
        chain = chain.with_gravity(nalgebra::Vector3::from(*g))?;
    }
    if let Some(a) = armature {
        let values = per_joint("armature", a, chain.dof())?;
        chain = chain.with_armature(&values)?;
    }
    if let Some(p) = payload {
        chain = chain.with_payload(p.mass, nalgebra::Vector3::from(p.position))?;
    }
    Ok(Robot::from(chain))
}

fn limit(l: Limit) -> Option<f64> {
    match l {
        Limit::Value(v) => Some(v),
        Limit::None => None,
    }
}

fn bits(key: &str, b: i64) -> Result<u32, ParamError> {
    u32::try_from(b)
        .ok()
        .filter(|b| *b <= 32)
        .ok_or_else(|| ParamError::new(key, b, "must lie between 0 (ideal) and 32"))
}

/// A joint's hardware, or every rule it breaks: the keys of every stage, each as written
/// (`sensor.span_deg`, not the radians it becomes), and then every rule of every stage
/// ([`JointRigParams::problems`]) against the control period `period` (none: the period is
/// wrong itself, and the rules that need it are left out).
pub(super) fn joint_rig(
    j: &JointRigSection,
    period: Option<f64>,
) -> Result<JointRigParams, Vec<ParamError>> {
    let mut broken = Broken::default();
    // A value that cannot be converted is reported here and replaced by a valid one, so that
    // the stage's own rules are checked on the rest.
    let mut bits = |key: &str, b: i64| broken.check(bits(key, b)).unwrap_or(0);
    let dac_bits = bits("dac.bits", j.dac.bits);
    let adc_bits = match &j.sensor {
        SensorSection::Potentiometer { adc_bits, .. } => bits("sensor.adc_bits", *adc_bits),
        _ => 0,
    };
    let dac = DacParams {
        limit: limit(j.dac.limit),
        bits: dac_bits,
        range: j.dac.range,
    };
    // Stands in for an actuator that cannot be built, so that the other stages are checked.
    let no_actuator = ActuatorParams::Torque(TorqueDriveParams {
        gain: 1.0,
        limit: None,
    });
    let actuator = match (&j.drive, &j.motor, &j.gear) {
        (
            DriveSection::HBridge {
                gain,
                supply_volts,
                dead_zone_volts,
            },
            Some(m),
            Some(g),
        ) => {
            broken.check(check::non_negative("gear.backlash_deg", g.backlash_deg));
            ActuatorParams::DcMotor {
                drive: HBridgeParams {
                    gain: *gain,
                    supply: *supply_volts,
                    dead_zone: *dead_zone_volts,
                },
                motor: DcMotorParams {
                    resistance: m.resistance,
                    inductance: m.inductance,
                    torque_constant: m.torque_constant,
                    back_emf_constant: m.back_emf_constant,
                    rotor_inertia: m.rotor_inertia,
                },
                gear: GearParams {
                    ratio: g.ratio,
                    backlash: g.backlash_deg.to_radians(),
                    stiffness: g.stiffness,
                    damping: g.damping,
                },
            }
        }
        (DriveSection::HBridge { .. }, m, _) => {
            broken.push(ParamError::new(
                if m.is_none() { "motor" } else { "gear" },
                "missing",
                format!(
                    "an h_bridge drive needs a [{}] table",
                    if m.is_none() { "motor" } else { "gear" }
                ),
            ));
            no_actuator
        }
        (DriveSection::Torque { gain, limit: l }, m, g) => {
            if m.is_some() || g.is_some() {
                broken.push(ParamError::new(
                    if m.is_some() { "motor" } else { "gear" },
                    "present",
                    "a torque drive has no motor or gear: remove the table",
                ));
            }
            ActuatorParams::Torque(TorqueDriveParams {
                gain: *gain,
                limit: limit(*l),
            })
        }
    };
    let friction = match &j.friction {
        None => FrictionParams::NONE,
        Some(f) => broken.check(friction(f)).unwrap_or(FrictionParams::NONE),
    };
    let sensor = match &j.sensor {
        SensorSection::Potentiometer {
            volts_per_deg,
            span_deg,
            adc_bits: _,
            adc_range_volts,
            offset_volts,
            gain_error,
            noise_rms_volts,
        } => {
            // As written: the stage's own rules see V/rad and radians.
            broken.check(check::positive("sensor.volts_per_deg", *volts_per_deg));
            broken.check(check::positive("sensor.span_deg", *span_deg));
            PositionSensor::Potentiometer {
                pot: PotentiometerParams {
                    sensitivity: volts_per_deg / 1f64.to_radians(),
                    span: span_deg.to_radians(),
                },
                adc: AdcParams {
                    bits: adc_bits,
                    range: *adc_range_volts,
                    offset: *offset_volts,
                    gain_error: *gain_error,
                    noise_rms: *noise_rms_volts,
                },
            }
        }
        SensorSection::Encoder { counts_per_rev } => PositionSensor::Encoder {
            counts_per_rev: *counts_per_rev,
        },
        SensorSection::Exact {} => PositionSensor::Exact,
    };
    let velocity = match &j.velocity {
        VelocitySection::BackwardDifference {} => VelocityEstimator::BackwardDifference,
        VelocitySection::Filtered { cutoff_hz } => VelocityEstimator::Filtered {
            cutoff_hz: *cutoff_hz,
        },
        VelocitySection::Exact {} => VelocityEstimator::Exact,
    };
    let joint = JointRigParams {
        dac,
        actuator,
        friction,
        sensor,
        velocity,
    };
    // A period of zero has an infinite Nyquist frequency: no rule against it is broken.
    for e in joint.problems(period.unwrap_or(0.0)) {
        broken.push(e);
    }
    let mut problems = broken.into_vec();
    // A key checked as written above and again by its stage is reported once, as written.
    let mut seen = std::collections::HashSet::new();
    problems.retain(|e| seen.insert((e.key.clone(), e.rule.clone())));
    if problems.is_empty() {
        Ok(joint)
    } else {
        Err(problems)
    }
}

fn friction(f: &FrictionSection) -> Result<FrictionParams, ParamError> {
    Ok(FrictionParams {
        model: match f.model.as_str() {
            "smooth" => FrictionModel::Smooth,
            "stick_slip" => FrictionModel::StickSlip,
            other => {
                return Err(ParamError::new(
                    "friction.model",
                    format!("\"{other}\""),
                    "must be \"smooth\" or \"stick_slip\"",
                ));
            }
        },
        viscous: f.viscous,
        coulomb: f.coulomb,
        stiction: f.stiction,
        stribeck_velocity: f.stribeck_velocity,
        zero_velocity: f.zero_velocity,
    })
}

/// Every joint's hardware, or every rule every joint breaks (see [`joint_rig`]).
pub(super) fn rig(r: &RigSection, period: Option<f64>) -> Result<RigParams, Vec<ParamError>> {
    let mut joints = Vec::new();
    let mut errors = Vec::new();
    for (i, j) in r.joint.iter().enumerate() {
        match joint_rig(j, period) {
            Ok(j) => joints.push(j),
            Err(es) => {
                let at = format!("rig.joint[{i}]");
                errors.extend(es.into_iter().map(|e| e.within(&at)));
            }
        }
    }
    if errors.is_empty() {
        Ok(RigParams { joints })
    } else {
        Err(errors)
    }
}

/// The values and the errors of `results`.
fn split<T>(results: impl Iterator<Item = Result<T, ParamError>>) -> (Vec<T>, Vec<ParamError>) {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(v) => ok.push(v),
            Err(e) => errors.push(e),
        }
    }
    (ok, errors)
}

fn joint_trajectory(t: &JointTrajectorySection) -> Result<JointTrajectory, ParamError> {
    let r = f64::to_radians;
    Ok(match *t {
        JointTrajectorySection::Cubic {
            start_deg,
            end_deg,
            v_start_deg_s,
            v_end_deg_s,
            duration,
        } => JointTrajectory::Cubic(
            trajectory::Cubic::new(
                r(start_deg),
                r(end_deg),
                r(v_start_deg_s),
                r(v_end_deg_s),
                duration,
            )
            .map_err(rename_deg)?,
        ),
        JointTrajectorySection::Quintic {
            start_deg,
            end_deg,
            v_start_deg_s,
            v_end_deg_s,
            a_start_deg_s2,
            a_end_deg_s2,
            duration,
        } => JointTrajectory::Quintic(
            trajectory::Quintic::new(
                trajectory::quintic::Boundary {
                    q: r(start_deg),
                    qd: r(v_start_deg_s),
                    qdd: r(a_start_deg_s2),
                },
                trajectory::quintic::Boundary {
                    q: r(end_deg),
                    qd: r(v_end_deg_s),
                    qdd: r(a_end_deg_s2),
                },
                duration,
            )
            .map_err(rename_deg)?,
        ),
        JointTrajectorySection::Lspb {
            start_deg,
            end_deg,
            duration,
            cruise_velocity_deg_s,
            blend_fraction,
        } => JointTrajectory::Lspb(match (cruise_velocity_deg_s, blend_fraction) {
            (Some(v), None) => trajectory::Lspb::new(r(start_deg), r(end_deg), r(v), duration)
                .map_err(|e| {
                    if e.key == "velocity" {
                        ParamError::new(
                            "cruise_velocity_deg_s",
                            v,
                            format!(
                                "cruise speed must lie in ({}, {}] °/s for this move and duration",
                                (end_deg - start_deg).abs() / duration,
                                2.0 * (end_deg - start_deg).abs() / duration
                            ),
                        )
                    } else {
                        rename_deg(e)
                    }
                })?,
            (None, Some(f)) => {
                trajectory::Lspb::with_blend_fraction(r(start_deg), r(end_deg), f, duration)
                    .map_err(rename_deg)?
            }
            _ => {
                return Err(ParamError::new(
                    "cruise_velocity_deg_s",
                    "both or neither",
                    "give exactly one of cruise_velocity_deg_s and blend_fraction",
                ));
            }
        }),
        JointTrajectorySection::Sinusoid {
            offset_deg,
            amplitude_deg,
            frequency_hz,
            phase_deg,
            duration,
        } => JointTrajectory::Sinusoid(
            trajectory::Sinusoid::new(
                r(offset_deg),
                r(amplitude_deg),
                frequency_hz,
                r(phase_deg),
                duration.unwrap_or(f64::INFINITY),
            )
            .map_err(|e| match e.key.as_str() {
                "frequency" => ParamError::new("frequency_hz", frequency_hz, e.rule),
                _ => rename_deg(e),
            })?,
        ),
        JointTrajectorySection::Fourier {
            offset_deg,
            frequency_hz,
            ref sin_deg,
            ref cos_deg,
            duration,
        } => JointTrajectory::Fourier(
            trajectory::Fourier::new(
                r(offset_deg),
                sin_deg.iter().map(|&d| r(d)).collect(),
                cos_deg.iter().map(|&d| r(d)).collect(),
                frequency_hz,
                duration.unwrap_or(f64::INFINITY),
            )
            .map_err(|e| match e.key.as_str() {
                "frequency" => ParamError::new("frequency_hz", frequency_hz, e.rule),
                "sin" => ParamError::new("sin_deg", e.value, e.rule),
                "cos" => ParamError::new("cos_deg", e.value, e.rule),
                _ => rename_deg(e),
            })?,
        ),
        JointTrajectorySection::Constant { position_deg } => {
            JointTrajectory::Constant(r(position_deg))
        }
    })
}

/// Maps the library's key names of trajectory parameters to the scenario's.
fn rename_deg(e: ParamError) -> ParamError {
    let key = match e.key.as_str() {
        "start" => "start_deg",
        "end" => "end_deg",
        "v_start" => "v_start_deg_s",
        "v_end" => "v_end_deg_s",
        "a_start" => "a_start_deg_s2",
        "a_end" => "a_end_deg_s2",
        "offset" => "offset_deg",
        "amplitude" => "amplitude_deg",
        "phase" => "phase_deg",
        other => other,
    };
    ParamError {
        key: key.to_owned(),
        ..e
    }
}

/// Every joint's reference, or every joint's first error.
pub(super) fn trajectory(t: &TrajectorySection) -> Result<Trajectory, Vec<ParamError>> {
    let (joints, errors) = split(t.joint.iter().enumerate().map(|(i, j)| {
        joint_trajectory(j).map_err(|e| e.within(&format!("trajectory.joint[{i}]")))
    }));
    if errors.is_empty() {
        Trajectory::new(joints).map_err(|e| vec![e])
    } else {
        Err(errors)
    }
}

/// Expands a per-joint value to `n` values.
pub(super) fn per_joint(key: &str, v: &PerJoint, n: usize) -> Result<Vec<f64>, ParamError> {
    match v {
        PerJoint::All(x) => Ok(vec![*x; n]),
        PerJoint::Each(xs) => {
            check::len(key, xs.len(), n)?;
            Ok(xs.clone())
        }
    }
}

pub(super) fn initial(i: &InitialSection, n: usize) -> Result<InitialState, Vec<ParamError>> {
    let mut broken = Broken::default();
    let q = broken.check(per_joint("initial.q_deg", &i.q_deg, n));
    let qd = broken.check(per_joint("initial.qd_deg_s", &i.qd_deg_s, n));
    match (q, qd) {
        (Some(q), Some(qd)) => Ok(InitialState {
            q: q.into_iter().map(f64::to_radians).collect(),
            qd: qd.into_iter().map(f64::to_radians).collect(),
        }),
        _ => Err(broken.into_vec()),
    }
}

pub(super) fn sim(s: &SimSection) -> Result<SimConfig, Vec<ParamError>> {
    let mut problems = Vec::new();
    let integrator = match s.integrator.as_str() {
        "rk4" => Integrator::Rk4,
        "heun" => Integrator::Heun,
        "euler" => Integrator::Euler,
        other => {
            problems.push(ParamError::new(
                "sim.integrator",
                format!("\"{other}\""),
                "must be \"rk4\", \"heun\" or \"euler\"",
            ));
            Integrator::Rk4
        }
    };
    let substeps = usize::try_from(s.substeps).unwrap_or_else(|_| {
        problems.push(ParamError::new(
            "sim.substeps",
            s.substeps,
            "must be positive",
        ));
        1
    });
    let seed = u64::try_from(s.seed).unwrap_or_else(|_| {
        problems.push(ParamError::new("sim.seed", s.seed, "must not be negative"));
        0
    });
    let c = SimConfig {
        period: s.period,
        substeps,
        integrator,
        computation_delay: s.computation_delay,
        duration: s.duration,
        runaway_position: s.runaway_position,
        runaway_velocity: s.runaway_velocity,
        seed,
    };
    problems.extend(c.problems().into_iter().map(|e| e.within("sim")));
    if problems.is_empty() {
        Ok(c)
    } else {
        Err(problems)
    }
}

pub(super) fn metrics(m: &MetricsSection) -> Result<MetricsConfig, Vec<ParamError>> {
    let c = MetricsConfig {
        window_start: m.window_start,
        window_end: m.window_end,
        settling_fraction: m.settling_fraction,
        settling_floor: m.settling_floor_deg.to_radians(),
        settling_hold: m.settling_hold,
    };
    let problems: Vec<ParamError> = c
        .problems()
        .into_iter()
        .map(|e| match e.key.as_str() {
            // As written: the config holds radians.
            "settling_floor" => ParamError::new("settling_floor_deg", m.settling_floor_deg, e.rule),
            _ => e,
        })
        .map(|e| e.within("metrics"))
        .collect();
    if problems.is_empty() {
        Ok(c)
    } else {
        Err(problems)
    }
}

/// A validated controller of a scenario, ready to be instantiated (once per run thread).
#[derive(Debug, Clone)]
pub enum ControllerSpec {
    /// PD.
    Pd(PdGains),
    /// Closed-form FLC.
    Flc(FlcGains),
    /// Computed torque with its own model.
    Ctc(CtcGains, Robot),
    /// A fuzzy PD controller around a rule base.
    Fis(std::sync::Arc<fuzzytrack_fis::Fis>, FuzzyPdGains),
    /// PD with gravity compensation from its own model.
    PdGravity(PdGains, Robot),
    /// Sliding mode with constant estimates.
    SmcConstant(SmcGains, DMatrix<f64>, Vec<f64>),
    /// Sliding mode with a model.
    SmcModel(SmcGains, Robot),
}

/// A named controller of a scenario.
#[derive(Debug, Clone)]
pub struct NamedController {
    /// Display name (unique within the scenario).
    pub name: String,
    /// What to build.
    pub spec: ControllerSpec,
}

impl NamedController {
    /// Instantiates the controller (allocates its buffers), for static dispatch in the loop.
    ///
    /// # Errors
    /// Never for a spec made by [`super::Scenario`] (it was validated by building it once).
    pub fn instantiate(&self) -> Result<ScenarioController, ParamError> {
        let name = self.name.clone();
        Ok(match &self.spec {
            ControllerSpec::Pd(g) => ScenarioController::new(name, Pd::new(g.clone())?),
            ControllerSpec::Flc(g) => ScenarioController::new(name, Flc::new(g.clone())?),
            ControllerSpec::Fis(fis, g) => {
                ScenarioController::new(name, FuzzyPd::new(fis.clone(), g.clone())?)
            }
            ControllerSpec::PdGravity(g, m) => {
                ScenarioController::new(name, PdGravity::new(g.clone(), m.clone())?)
            }
            ControllerSpec::Ctc(g, m) => {
                ScenarioController::new(name, Ctc::new(g.clone(), m.clone())?)
            }
            ControllerSpec::SmcConstant(g, mass, bias) => ScenarioController::new(
                name,
                Smc::<Robot>::new(
                    g.clone(),
                    SmcEstimate::Constant {
                        mass: mass.clone(),
                        bias: bias.clone(),
                    },
                )?,
            ),
            ControllerSpec::SmcModel(g, m) => ScenarioController::new(
                name,
                Smc::new(g.clone(), SmcEstimate::Model(NominalModel::new(m.clone())))?,
            ),
        })
    }

    /// Instantiates the controller behind a `dyn Controller`.
    ///
    /// # Errors
    /// Never for a spec made by [`super::Scenario`] (it was validated by building it once).
    pub fn build(&self) -> Result<Box<dyn Controller>, ParamError> {
        Ok(Box::new(self.instantiate()?))
    }
}

fn model_source(
    m: &ModelSource,
    truth: &Robot,
    key: &str,
    base: Option<&Path>,
) -> Result<Robot, ParamError> {
    let model = match m {
        ModelSource::Robot => truth.clone(),
        ModelSource::Own(r) => robot(r, base).map_err(|e| e.within(key))?,
    };
    if model.dof() != truth.dof() {
        return Err(ParamError::new(
            key,
            format!("{} joints", model.dof()),
            format!("the robot has {} joints", truth.dof()),
        ));
    }
    Ok(model)
}

/// The name of a controller of kind `kind` that has no `name` (`""` for an unknown kind).
#[must_use]
pub fn default_name(kind: &str) -> &'static str {
    match kind {
        "pd" => "PD",
        "flc" => "FLC",
        "fis" => "FIS",
        "pd_gravity" => "PD+G",
        "ctc" => "CTC",
        "smc" => "SMC",
        _ => "",
    }
}

/// Every controller, or every controller's errors: every gain of the wrong length, else the
/// first rule its law breaks.
pub(super) fn controllers(
    cs: &[ControllerSection],
    truth: &Robot,
    base: Option<&Path>,
) -> Result<Vec<NamedController>, Vec<ParamError>> {
    if cs.is_empty() {
        return Err(vec![ParamError::new(
            "controller",
            "none",
            "a scenario needs at least one [[controller]]",
        )]);
    }
    let mut errors = Vec::new();
    let n = truth.dof();
    let mut out: Vec<NamedController> = Vec::with_capacity(cs.len());
    for (idx, c) in cs.iter().enumerate() {
        let at = format!("controller[{idx}]");
        // Every gain's length is checked (a wrong one stands in as zeros until reported).
        let short = std::cell::RefCell::new(Vec::<ParamError>::new());
        let pj = |key: &str, v: &PerJoint| -> Result<Vec<f64>, ParamError> {
            Ok(per_joint(key, v, n).unwrap_or_else(|e| {
                short.borrow_mut().push(e);
                vec![0.0; n]
            }))
        };
        let built = (|| -> Result<(String, ControllerSpec), ParamError> {
            Ok(match c {
                ControllerSection::Pd { name, kp, kd } => (
                    name.clone().unwrap_or_else(|| default_name("pd").into()),
                    ControllerSpec::Pd(PdGains {
                        kp: pj("kp", kp)?,
                        kd: pj("kd", kd)?,
                    }),
                ),
                ControllerSection::Flc {
                    name,
                    a_u,
                    a_ep,
                    a_ev,
                } => (
                    name.clone().unwrap_or_else(|| default_name("flc").into()),
                    ControllerSpec::Flc(FlcGains {
                        a_u: pj("a_u", a_u)?,
                        a_ep: pj("a_ep", a_ep)?,
                        a_ev: pj("a_ev", a_ev)?,
                    }),
                ),
                ControllerSection::Fis {
                    name,
                    file,
                    e_scale,
                    ed_scale,
                    output_scale,
                    output_sign,
                } => (
                    name.clone().unwrap_or_else(|| default_name("fis").into()),
                    ControllerSpec::Fis(
                        load_fis(file, base)?,
                        FuzzyPdGains {
                            e_scale: pj("e_scale", e_scale)?,
                            ed_scale: pj("ed_scale", ed_scale)?,
                            output_scale: pj("output_scale", output_scale)?,
                            sign: match output_sign.as_str() {
                                "command" => OutputSign::Command,
                                "paper" => OutputSign::Paper,
                                other => {
                                    return Err(ParamError::new(
                                        "output_sign",
                                        format!("\"{other}\""),
                                        "must be \"command\" (the output pushes the joint \
                                         towards the reference) or \"paper\" (the output is \
                                         eq. 25's u, the command is its negative)",
                                    ));
                                }
                            },
                        },
                    ),
                ),
                ControllerSection::PdGravity {
                    name,
                    kp,
                    kd,
                    model,
                } => (
                    name.clone()
                        .unwrap_or_else(|| default_name("pd_gravity").into()),
                    ControllerSpec::PdGravity(
                        PdGains {
                            kp: pj("kp", kp)?,
                            kd: pj("kd", kd)?,
                        },
                        model_source(model, truth, "model", base)?,
                    ),
                ),
                ControllerSection::Ctc {
                    name,
                    kp,
                    kv,
                    model,
                } => (
                    name.clone().unwrap_or_else(|| default_name("ctc").into()),
                    ControllerSpec::Ctc(
                        CtcGains {
                            kp: pj("kp", kp)?,
                            kv: pj("kv", kv)?,
                        },
                        model_source(model, truth, "model", base)?,
                    ),
                ),
                ControllerSection::Smc {
                    name,
                    c1,
                    c2,
                    k,
                    boundary_layer,
                    estimate,
                    m_hat,
                    h_hat,
                    model,
                } => {
                    let gains = SmcGains {
                        c1: pj("c1", c1)?,
                        c2: pj("c2", c2)?,
                        k: pj("k", k)?,
                        boundary_layer: pj("boundary_layer", boundary_layer)?,
                    };
                    let name = name.clone().unwrap_or_else(|| default_name("smc").into());
                    match estimate.as_str() {
                        "constant" => {
                            let (Some(m), Some(h)) = (m_hat, h_hat) else {
                                return Err(ParamError::new(
                                    if m_hat.is_none() { "m_hat" } else { "h_hat" },
                                    "missing",
                                    "estimate = \"constant\" needs m_hat and h_hat",
                                ));
                            };
                            if model.is_some() {
                                return Err(ParamError::new(
                                    "model",
                                    "present",
                                    "estimate = \"constant\" uses m_hat and h_hat, not a model",
                                ));
                            }
                            let mass = match m {
                                MatrixValue::Scalar(x) => DMatrix::from_diagonal_element(n, n, *x),
                                MatrixValue::Diagonal(d) => {
                                    check::len("m_hat", d.len(), n)?;
                                    DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(d))
                                }
                                MatrixValue::Rows(m) => {
                                    if m.len() != n || m.iter().any(|r| r.len() != n) {
                                        return Err(ParamError::new(
                                            "m_hat",
                                            format!("{} rows", m.len()),
                                            format!(
                                                "must be a {n} x {n} matrix (a list of {n} rows), \
                                                 its diagonal, or a number"
                                            ),
                                        ));
                                    }
                                    DMatrix::from_fn(n, n, |i, j| m[i][j])
                                }
                            };
                            (
                                name,
                                ControllerSpec::SmcConstant(gains, mass, pj("h_hat", h)?),
                            )
                        }
                        "model" => {
                            if m_hat.is_some() || h_hat.is_some() {
                                return Err(ParamError::new(
                                    "m_hat",
                                    "present",
                                    "estimate = \"model\" uses the model, not m_hat and h_hat",
                                ));
                            }
                            let Some(model) = model else {
                                return Err(ParamError::new(
                                    "model",
                                    "missing",
                                    "estimate = \"model\" needs model = \"robot\" or a robot table",
                                ));
                            };
                            (
                                name,
                                ControllerSpec::SmcModel(
                                    gains,
                                    model_source(model, truth, "model", base)?,
                                ),
                            )
                        }
                        other => {
                            return Err(ParamError::new(
                                "estimate",
                                format!("\"{other}\""),
                                "must be \"constant\" or \"model\"",
                            ));
                        }
                    }
                }
            })
        })();
        let short = short.into_inner();
        if !short.is_empty() {
            errors.extend(short.into_iter().map(|e| e.within(&at)));
            if let Err(e) = built {
                errors.push(e.within(&at));
            }
            continue;
        }
        let (name, spec) = match built {
            Ok(x) => x,
            Err(e) => {
                errors.push(e.within(&at));
                continue;
            }
        };
        if let Err(e) = check_name(&name) {
            errors.push(e.within(&at));
            continue;
        }
        if out.iter().any(|o| o.name.eq_ignore_ascii_case(&name)) {
            errors.push(ParamError::new(
                format!("{at}.name"),
                &name,
                "two controllers have this name; give each a distinct `name`",
            ));
            continue;
        }
        let named = NamedController { name, spec };
        match named.build() {
            Ok(_) => out.push(named),
            Err(e) => errors.push(e.within(&at)),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// A rule base from `builtin:NAME` or a file relative to `base`.
fn load_fis(
    file: &str,
    base: Option<&Path>,
) -> Result<std::sync::Arc<fuzzytrack_fis::Fis>, ParamError> {
    let fis = if let Some(name) = file.strip_prefix("builtin:") {
        let Some((_, text)) = BUILTIN_FIS.iter().find(|(n, _)| *n == name) else {
            let known: Vec<&str> = BUILTIN_FIS.iter().map(|(n, _)| *n).collect();
            return Err(ParamError::new(
                "file",
                format!("\"{file}\""),
                format!(
                    "no built-in rule base of that name (there are: {})",
                    known.join(", ")
                ),
            ));
        };
        fuzzytrack_fis::Fis::from_fis_str(text)
    } else {
        let path = match base {
            Some(b) if Path::new(file).is_relative() => b.join(file),
            _ => PathBuf::from(file),
        };
        fuzzytrack_fis::Fis::load(&path)
    }
    .map_err(|e| ParamError::new("file", format!("\"{file}\""), e.to_string()))?;
    Ok(std::sync::Arc::new(fis))
}

/// Names become file names: keep them portable.
fn check_name(name: &str) -> Result<(), ParamError> {
    let ok = !name.is_empty()
        && name.len() <= 40
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '+' | '.'))
        && !name.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(
            "name",
            format!("\"{name}\""),
            "must be 1-40 characters among A-Z a-z 0-9 - _ + . (it names output files)",
        ))
    }
}
