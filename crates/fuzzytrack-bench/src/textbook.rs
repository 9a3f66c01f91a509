//! The textbook plant of the C++ reference loop, `scenarios/textbook.toml`: the paper's
//! two-link arm in closed form, ideal torque drives (0.1 N m per command unit), exact sensors,
//! the paper's FLC, one RK4 step per 1 ms period.

use fuzzytrack::model::Robot;
use fuzzytrack::rig::{ActuatorParams, PositionSensor, VelocityEstimator};
use fuzzytrack::scenario::{ControllerSpec, Scenario};
use fuzzytrack::sim::{Channel, Integrator, LogSink, Reads, Row};
use fuzzytrack::trajectory::JointTrajectory;

use crate::cpp::{LOG_WIDTH, Textbook};

const TEXT: &str = include_str!("../scenarios/textbook.toml");

/// The textbook scenario.
///
/// # Panics
/// Never: the file is part of the crate and checked by its tests.
#[must_use]
pub fn scenario() -> Scenario {
    Scenario::from_toml(TEXT, "crates/fuzzytrack-bench/scenarios/textbook.toml")
        .expect("the textbook scenario is valid")
}

/// The parameters of the C++ loop, read from `scenario` (its first FLC controller), or why the
/// scenario is not a textbook plant that the C++ loop implements.
///
/// # Errors
/// A sentence naming the first setting the C++ loop does not implement.
pub fn cpp_parameters(scenario: &Scenario) -> Result<Textbook, String> {
    let Robot::Planar2(arm) = &scenario.robot else {
        return Err("the robot is not the closed-form planar2 arm".into());
    };
    let arm = arm.params();
    if arm.gravity != 0.0 {
        return Err("the arm is not horizontal".into());
    }
    let sim = &scenario.sim;
    if sim.substeps != 1 || sim.integrator != Integrator::Rk4 || sim.computation_delay {
        return Err("not one RK4 step per period without computation delay".into());
    }
    let mut p = Textbook {
        mass: arm.mass,
        length: arm.length,
        com: arm.com,
        inertia: arm.inertia,
        period: sim.period,
        samples: sim.samples(),
        ..Textbook::default()
    };
    for (i, joint) in scenario.rig.joints.iter().enumerate() {
        let ActuatorParams::Torque(drive) = &joint.actuator else {
            return Err(format!("joint {i} has no torque drive"));
        };
        if drive.limit.is_some() || joint.dac.bits != 0 {
            return Err(format!("joint {i}: a torque limit or a quantising DAC"));
        }
        if !joint.friction.is_none()
            || joint.sensor != PositionSensor::Exact
            || joint.velocity != VelocityEstimator::Exact
        {
            return Err(format!("joint {i} has friction or inexact sensors"));
        }
        p.drive_gain = drive.gain;
        p.dac_limit = joint.dac.limit.unwrap_or(f64::INFINITY);
        let JointTrajectory::Cubic(c) = &scenario.trajectory.joints()[i] else {
            return Err(format!("joint {i}'s reference is not a cubic"));
        };
        p.cubic[i] = c.coefficients();
        p.cubic_end = c.duration();
        p.q0[i] = scenario.initial.q[i];
        p.qd0[i] = scenario.initial.qd[i];
    }
    let Some(ControllerSpec::Flc(gains)) = scenario
        .controllers
        .iter()
        .map(|c| &c.spec)
        .find(|s| matches!(s, ControllerSpec::Flc(_)))
    else {
        return Err("no FLC controller".into());
    };
    for i in 0..2 {
        p.a_u[i] = gains.a_u[i];
        p.a_ep[i] = gains.a_ep[i];
        p.a_ev[i] = gains.a_ev[i];
    }
    Ok(p)
}

/// The log the C++ loop keeps, as a [`LogSink`]: [`LOG_WIDTH`] values per sample (t, q_ref,
/// q, qd, command of two joints) in one flat buffer preallocated for the run, row after row,
/// in the C++ loop's order. It reads neither the errors nor the controller's internal
/// signals, so the loop computes neither: the Rust loop then does the C++ loop's work.
#[derive(Debug, Clone)]
pub struct CppLog {
    rows: Vec<f64>,
}

impl CppLog {
    /// Room for `samples` rows.
    #[must_use]
    pub fn with_capacity(samples: usize) -> Self {
        Self {
            rows: Vec::with_capacity(LOG_WIDTH * samples),
        }
    }

    /// The rows, [`LOG_WIDTH`] values each.
    #[must_use]
    pub fn rows(&self) -> &[f64] {
        &self.rows
    }
}

impl LogSink for CppLog {
    fn begin(&mut self, dof: usize, _internal_names: &'static [&'static str]) {
        assert_eq!(dof, 2, "the C++ loop's log has two joints");
        self.rows.clear();
    }

    #[inline]
    fn record(&mut self, row: &Row<'_>) {
        if self.rows.len() + LOG_WIDTH > self.rows.capacity() {
            return;
        }
        let (q_ref, q, qd, u) = (
            row.channel(Channel::QRef),
            row.channel(Channel::Q),
            row.channel(Channel::Qd),
            row.channel(Channel::Command),
        );
        self.rows.extend_from_slice(&[
            row.t, q_ref[0], q_ref[1], q[0], q[1], qd[0], qd[1], u[0], u[1],
        ]);
    }

    fn reads(&self) -> Reads {
        Reads::NOTHING
    }
}
