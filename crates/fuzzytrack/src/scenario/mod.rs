//! Scenario files: robot, rig, reference, initial state, run settings, measures and
//! controllers of one experiment, in TOML.
//!
//! `scenarios/paper.toml` (embedded as [`PAPER`]) is the reference and the best documentation
//! of the format: every key is commented with its unit and, for the rig, the assumption behind
//! its value. In short:
//!
//! ```toml
//! [scenario]      name, description
//! [sim]           duration, period, substeps, integrator, computation_delay, seed,
//!                 runaway_position, runaway_velocity
//! [robot]         model = "planar2", mass, length, com, inertia, gravity
//! [rig.all]       hardware shared by every joint: dac, drive, motor, gear, friction,
//!                 sensor, velocity
//! [[rig.joint]]   per-joint overrides of rig.all (one table per joint, or none)
//! [trajectory.all] / [[trajectory.joint]]   kind = "cubic" | "quintic" | "lspb" |
//!                 "sinusoid" | "constant"
//! [initial]       q_deg, qd_deg_s
//! [metrics]       window_start, window_end, settling_fraction, settling_floor_deg
//! [[controller]]  kind = "pd" | "flc" | "ctc" | "smc", gains, name
//! [safety]        optional: the safety supervisor's limits (see [`safety`])
//! ```
//!
//! Loading checks, in order: TOML syntax (with line and column), non-finite numbers (`nan`,
//! `inf`), unknown and missing keys and wrong types (serde, with the key path), then every
//! physical rule (with the key path, the value and the rule). Every failure is a
//! [`ScenarioError`] that names the file and the key.

mod build;
mod merge;
pub mod safety;
pub mod schema;

pub use build::{ControllerSpec, NamedController};

use std::path::Path;

use crate::control::Controller;
use crate::error::ParamError;
use crate::metrics::MetricsConfig;
use crate::model::{Dynamics, Robot};
use crate::rig::RigParams;
use crate::safety::SafetyConfig;
use crate::sim::{InitialState, SimConfig, Simulation};
use crate::trajectory::Trajectory;

/// The paper's experiment, `scenarios/paper.toml`.
pub const PAPER: &str = include_str!("../../../../scenarios/paper.toml");

/// The paper's experiment with rule-base fuzzy controllers, `scenarios/paper-fis.toml`.
pub const PAPER_FIS: &str = include_str!("../../../../scenarios/paper-fis.toml");

/// The robustness study of the paper's experiment, `scenarios/robustness.toml`.
pub const ROBUSTNESS: &str = include_str!("../../../../scenarios/robustness.toml");

/// Built-in scenarios: name and TOML text.
pub const BUILTIN: &[(&str, &str)] = &[
    ("paper", PAPER),
    ("paper-fis", PAPER_FIS),
    ("robustness", ROBUSTNESS),
];

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{origin}: cannot read the file: {source}")]
    Io {
        /// File name.
        origin: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// File name.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type, or a number is not finite.
    #[error("{origin}: {key}: {message}")]
    Schema {
        /// File name.
        origin: String,
        /// Key path.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value breaks a physical or logical rule.
    #[error("{origin}: {error}")]
    Invalid {
        /// File name.
        origin: String,
        /// The rule broken, with key path and value.
        error: ParamError,
    },
}

impl ScenarioError {
    /// Key path of the problem, if there is one.
    #[must_use]
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Schema { key, .. } => Some(key),
            Self::Invalid { error, .. } => Some(&error.key),
            _ => None,
        }
    }
}

/// A loaded and validated experiment.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// `[scenario] name`.
    pub name: String,
    /// `[scenario] description`.
    pub description: String,
    /// Where it came from (file name or `builtin:NAME`).
    pub origin: String,
    /// The TOML text it was read from.
    pub source: String,
    /// The true robot.
    pub robot: Robot,
    /// The rig.
    pub rig: RigParams,
    /// The reference.
    pub trajectory: Trajectory,
    /// The initial state.
    pub initial: InitialState,
    /// Run settings.
    pub sim: SimConfig,
    /// Measure settings.
    pub metrics: MetricsConfig,
    /// The controllers, in file order.
    pub controllers: Vec<NamedController>,
    /// The raw `[study]` table, if the file has one (see `fuzzytrack::study`).
    pub study: Option<toml::Table>,
    /// The raw `[tune]` table, if the file has one (see `fuzzytrack::tune`).
    pub tune: Option<toml::Table>,
    /// The safety supervisor's limits (`[safety]`; nothing checked when absent).
    pub safety: SafetyConfig,
}

impl Scenario {
    /// Reads and validates a scenario file.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming the file and the key.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            origin: origin.clone(),
            source,
        })?;
        Self::from_toml_in(&text, &origin, path.parent())
    }

    /// A built-in scenario by name (see [`BUILTIN`]).
    #[must_use]
    pub fn builtin(name: &str) -> Option<Self> {
        BUILTIN.iter().find(|(n, _)| *n == name).map(|(n, text)| {
            Self::from_toml(text, &format!("builtin:{n}")).expect("built-in scenarios are valid")
        })
    }

    /// The paper's experiment.
    #[must_use]
    pub fn paper() -> Self {
        Self::builtin("paper").expect("paper is built in")
    }

    /// Parses and validates TOML text; `origin` names it in errors. Relative file names in it
    /// (robots, rule bases) are taken from the current folder.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming `origin` and the key.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_in(text, origin, None)
    }

    /// Parses and validates TOML text whose relative file names are relative to `base`.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming `origin` and the key.
    pub fn from_toml_in(
        text: &str,
        origin: &str,
        base: Option<&Path>,
    ) -> Result<Self, ScenarioError> {
        let mut s = Self::from_table(parse(text, origin)?, origin, base)?;
        s.source = text.to_owned();
        Ok(s)
    }

    /// Builds a scenario from a parsed table: as written, or as prepared by [`expand`] and
    /// possibly modified since (a study drawing uncertain parameters). The robot is built once,
    /// here. [`Scenario::source`] is the table written back as TOML.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming `origin` and the key.
    pub fn from_table(
        table: toml::Table,
        origin: &str,
        base: Option<&Path>,
    ) -> Result<Self, ScenarioError> {
        let schema = |key: String, message: String| ScenarioError::Schema {
            origin: origin.to_owned(),
            key,
            message,
        };
        let invalid = |error: ParamError| ScenarioError::Invalid {
            origin: origin.to_owned(),
            error,
        };
        let source = toml::to_string(&table).unwrap_or_default();
        let mut table = table;
        let robot = prepare(&mut table, origin, base)?;
        let dof = robot.dof();
        let file: schema::ScenarioFile =
            read(toml::Value::Table(table)).map_err(|(k, m)| schema(k, m))?;

        let sim = build::sim(&file.sim).map_err(invalid)?;
        let rig = build::rig(&file.rig).map_err(invalid)?;
        let trajectory = build::trajectory(&file.trajectory).map_err(invalid)?;
        let initial = build::initial(&file.initial, dof).map_err(invalid)?;
        let metrics = build::metrics(&file.metrics).map_err(invalid)?;
        let controllers = build::controllers(&file.controller, &robot, base).map_err(invalid)?;
        let safety = safety::build(file.safety.as_ref(), dof).map_err(invalid)?;
        // Everything together, as the simulation will see it. Checked on a run of one period:
        // the checks do not depend on the length, and the log of a long run is not allocated
        // just to validate it (a caller estimates its memory first, `sim::Log::bytes_for`).
        Simulation::new(
            robot.clone(),
            rig.clone(),
            trajectory.clone(),
            initial.clone(),
            SimConfig {
                duration: sim.period,
                ..sim.clone()
            },
        )
        .and_then(|s| s.with_safety(safety.clone()))
        .map_err(invalid)?;
        Ok(Self {
            name: file.scenario.name,
            description: file.scenario.description,
            origin: origin.to_owned(),
            source,
            robot,
            rig,
            trajectory,
            initial,
            sim,
            metrics,
            controllers,
            study: file.study,
            tune: file.tune,
            safety,
        })
    }

    /// The closed loop of this scenario, ready to run any of its controllers.
    #[must_use]
    pub fn simulation(&self) -> Simulation<Robot> {
        Simulation::new(
            self.robot.clone(),
            self.rig.clone(),
            self.trajectory.clone(),
            self.initial.clone(),
            self.sim.clone(),
        )
        .and_then(|s| s.with_safety(self.safety.clone()))
        .expect("validated when the scenario was loaded")
    }

    /// Instantiates every controller, in file order.
    #[must_use]
    pub fn build_controllers(&self) -> Vec<Box<dyn Controller>> {
        self.controllers
            .iter()
            .map(|c| c.build().expect("validated when the scenario was loaded"))
            .collect()
    }

    /// The controller called `name` (case-insensitive).
    #[must_use]
    pub fn controller(&self, name: &str) -> Option<&NamedController> {
        self.controllers
            .iter()
            .find(|c| c.name.eq_ignore_ascii_case(name))
    }

    /// The DAC limit of each joint (for the saturation measure).
    #[must_use]
    pub fn command_limits(&self) -> Vec<Option<f64>> {
        self.rig.joints.iter().map(|j| j.dac.limit).collect()
    }

    /// The same experiment on the idealised rig ([`RigParams::idealised`]): every imperfection
    /// off, actuators and limits kept, no computation delay.
    #[must_use]
    pub fn idealised(&self) -> Self {
        let mut s = self.clone();
        s.rig = self.rig.idealised();
        s.sim.computation_delay = false;
        s.name = format!("{}-ideal", self.name);
        s.description = format!(
            "{} (idealised rig: every imperfection off)",
            self.description
        );
        s
    }
}

/// Parses scenario TOML into a table ready for [`Scenario::from_table`]: syntax checked,
/// non-finite numbers rejected, and the per-joint sections `rig` and `trajectory` expanded to
/// one `joint` table per joint (from `all` and `joint`, see the module doc). Tools that change
/// parameters by key path (`rig.joint[1].friction.coulomb`) work on this table.
///
/// # Errors
/// A [`ScenarioError`] naming `origin` and the key.
pub fn expand(text: &str, origin: &str, base: Option<&Path>) -> Result<toml::Table, ScenarioError> {
    let mut table = parse(text, origin)?;
    prepare(&mut table, origin, base)?;
    Ok(table)
}

/// TOML text as a table, or its syntax error with line and column.
fn parse(text: &str, origin: &str) -> Result<toml::Table, ScenarioError> {
    text.parse()
        .map_err(|e: toml::de::Error| ScenarioError::Syntax {
            origin: origin.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })
}

/// The steps every table goes through before it is read: non-finite numbers rejected, the
/// robot built (its joint count shapes the per-joint sections), `rig` and `trajectory`
/// expanded to one table per joint (idempotent). Returns the robot, built once.
fn prepare(
    table: &mut toml::Table,
    origin: &str,
    base: Option<&Path>,
) -> Result<Robot, ScenarioError> {
    let schema = |key: String, message: String| ScenarioError::Schema {
        origin: origin.to_owned(),
        key,
        message,
    };
    if let Some(p) = merge::find_non_finite(table, "") {
        return Err(schema(p.key, p.message));
    }
    let robot_value = table
        .get("robot")
        .cloned()
        .ok_or_else(|| schema("robot".into(), "missing section [robot]".into()))?;
    let robot_section: schema::RobotSection =
        read(robot_value).map_err(|(k, m)| schema(merge::join("robot", &k), m))?;
    let robot = build::robot(&robot_section, base).map_err(|e| ScenarioError::Invalid {
        origin: origin.to_owned(),
        error: e.within("robot"),
    })?;
    for section in ["rig", "trajectory"] {
        merge::expand_joints(table, section, robot.dof()).map_err(|p| schema(p.key, p.message))?;
    }
    Ok(robot)
}

/// Deserialises `value` as `T`, returning the key path and message of the first problem.
fn read<T: serde::de::DeserializeOwned>(value: toml::Value) -> Result<T, (String, String)> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        // toml's message ends with a line "in `a.b`" that repeats the path without indices.
        let message = e
            .inner()
            .to_string()
            .lines()
            .filter(|l| !l.starts_with("in `") && !l.trim().is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        let hint = if path.starts_with("rig.joint[") || path.starts_with("trajectory.joint[") {
            " (keys of [rig.all] and [trajectory.all] are checked on every joint)"
        } else {
            ""
        };
        (
            if path == "." { String::new() } else { path },
            format!("{message}{hint}"),
        )
    })
}
