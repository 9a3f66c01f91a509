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
//! [metrics]       window_start, window_end, settling_fraction, settling_floor_deg, settling_hold
//! [[controller]]  kind = "pd" | "flc" | "ctc" | "smc", gains, name
//! [safety]        optional: the safety supervisor's limits (see [`safety`])
//! [daq]           optional: how a DAQ card is wired to the arm (see [`daq`])
//! ```
//!
//! Loading checks, in order: TOML syntax (with line and column), non-finite numbers (`nan`,
//! `inf`), unknown and missing keys and wrong types (serde, with the key path), then every
//! physical rule (with the key path, the value and the rule). Every failure is a
//! [`ScenarioError`] that names the file and the key. A valid scenario whose set-up cannot do
//! what it asks (a reference faster than the motors, gravity beyond their torque, a measure
//! window past the run, angles the sensors cannot read) gets [`warnings::warnings`].

mod build;
pub mod check;
mod controller;
pub mod daq;
pub mod keys;
mod merge;
mod named;
pub mod report;
pub mod safety;
pub mod schema;
pub mod study_tune;
pub mod warnings;

pub use build::{ControllerSpec, NamedController, default_name as default_controller_name};
pub use check::Problem;
pub use controller::ScenarioController;
pub use named::{LookupError, load_named};

use std::path::Path;

use crate::control::Controller;
use crate::error::ParamError;
use crate::metrics::MetricsConfig;
use crate::model::{Dynamics, Robot};
use crate::rig::RigParams;
use crate::safety::SafetyConfig;
use crate::sim::{ControlLoop, InitialState, SimConfig, Simulation};
use crate::trajectory::Trajectory;

/// The paper's experiment, `scenarios/paper.toml`.
pub const PAPER: &str = include_str!("../../../../scenarios/paper.toml");

/// The paper's experiment with rule-base fuzzy controllers, `scenarios/paper-fis.toml`.
pub const PAPER_FIS: &str = include_str!("../../../../scenarios/paper-fis.toml");

/// The robustness study of the paper's experiment, `scenarios/robustness.toml`.
pub const ROBUSTNESS: &str = include_str!("../../../../scenarios/robustness.toml");

/// The paper's arm and reference on an ideal torque-driven plant with exact sensors,
/// `scenarios/textbook.toml`.
pub const TEXTBOOK: &str = include_str!("../../../../scenarios/textbook.toml");

/// The PUMA 560 under gravity, `scenarios/puma560.toml`.
pub const PUMA560: &str = include_str!("../../../../scenarios/puma560.toml");

/// Built-in scenarios: name and TOML text.
pub const BUILTIN: &[(&str, &str)] = &[
    ("paper", PAPER),
    ("textbook", TEXTBOOK),
    ("paper-fis", PAPER_FIS),
    ("puma560", PUMA560),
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
    /// Every problem found in the file: unknown, missing or mistyped keys, non-finite
    /// numbers, broken rules; each with the key as written and, from a file, its line.
    #[error("{}", problems_text(origin, problems))]
    Problems {
        /// File name.
        origin: String,
        /// The problems, in file order.
        problems: Vec<Problem>,
    },
}

fn problems_text(origin: &str, problems: &[Problem]) -> String {
    match problems {
        [one] => format!("{origin}: {one}"),
        _ => {
            let mut s = format!("{origin}: {} problems:", problems.len());
            for p in problems {
                s.push_str("\n  ");
                s.push_str(&p.to_string());
            }
            s
        }
    }
}

impl ScenarioError {
    /// Key path of the problem, if there is one.
    #[must_use]
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Schema { key, .. } => Some(key),
            Self::Invalid { error, .. } => Some(&error.key),
            Self::Problems { problems, .. } => problems.first().map(|p| p.key.as_str()),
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
    /// How a DAQ card is wired to the arm (`[daq]`), for `control --rig comedi`.
    pub daq: Option<crate::hardware::daq::DaqConfig>,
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
        let raw = parse(text, origin)?;
        let loaded = Self::from_table(raw.clone(), origin, base);
        let mut s = with_study_tune(loaded, &raw, origin, base).map_err(|e| located(e, text))?;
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
        let source = toml::to_string(&table).unwrap_or_default();
        let raw = table.clone();
        let mut table = table;
        let (robot, mut problems) = prepare_all(&mut table, base);
        let fail = |problems: Vec<Problem>| ScenarioError::Problems {
            origin: origin.to_owned(),
            problems,
        };
        let Some(robot) = robot.filter(|_| problems.is_empty()) else {
            return Err(fail(problems));
        };
        let dof = robot.dof();
        let file: schema::ScenarioFile = read(toml::Value::Table(table))
            .map_err(|(k, m)| fail(vec![Problem::new(check::user_key(&raw, &k), m)]))?;
        let mut broken = |e: ParamError| {
            let key = check::user_key(&raw, &e.key);
            let value = check::with_unit(&raw, &key, e.value);
            problems.push(Problem::rule(key, value, e.rule));
        };
        // Each joint's hardware against the control period as written, even when another
        // [sim] setting is wrong.
        let period = Some(file.sim.period).filter(|&p| p > 0.0 && p.is_finite());
        let sim = kept(build::sim(&file.sim), &mut broken);
        let rig = kept(build::rig(&file.rig, period), &mut broken);
        let trajectory = kept(build::trajectory(&file.trajectory), &mut broken);
        let initial = kept(build::initial(&file.initial, dof), &mut broken);
        let metrics = kept(build::metrics(&file.metrics), &mut broken);
        let controllers = kept(
            build::controllers(&file.controller, &robot, base),
            &mut broken,
        );
        let safety = kept(
            safety::build(file.safety.as_ref(), dof).map_err(|e| vec![e]),
            &mut broken,
        );
        let daq = kept(
            daq::build(file.daq.as_ref(), dof).map_err(|e| vec![e]),
            &mut broken,
        );
        let (
            Some(sim),
            Some(rig),
            Some(trajectory),
            Some(initial),
            Some(metrics),
            Some(controllers),
            Some(safety),
            Some(daq),
        ) = (
            sim,
            rig,
            trajectory,
            initial,
            metrics,
            controllers,
            safety,
            daq,
        )
        else {
            check::dedupe(&mut problems);
            return Err(fail(problems));
        };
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
        .map_err(|e| {
            fail(vec![Problem::rule(
                check::user_key(&raw, &e.key),
                e.value,
                e.rule,
            )])
        })?;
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
            daq,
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

    /// The controller side of this scenario's loop (reference, safety supervisor, log
    /// bookkeeping), for running one of its controllers against any hardware interface.
    #[must_use]
    pub fn control_loop(&self) -> ControlLoop {
        ControlLoop::new(
            self.rig.dof(),
            self.trajectory.clone(),
            self.sim.period,
            self.sim.samples(),
            self.safety.clone(),
        )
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

/// `loaded` (the scenario of the file `raw`) with the problems of its `[study]` and `[tune]`
/// sections that only their parsers see ([`study_tune::problems`]): every command that loads
/// a file refuses them up front, with the rest of the file's problems.
fn with_study_tune(
    loaded: Result<Scenario, ScenarioError>,
    raw: &toml::Table,
    origin: &str,
    base: Option<&Path>,
) -> Result<Scenario, ScenarioError> {
    let known: Vec<String> = match &loaded {
        Ok(_) => Vec::new(),
        Err(ScenarioError::Problems { problems, .. }) => {
            problems.iter().map(|p| p.key.clone()).collect()
        }
        Err(_) => return loaded,
    };
    // The paths and controllers are checked against the expanded table when the robot and
    // the per-joint sections can be built, whatever else is wrong.
    let mut table = raw.clone();
    let (robot, _) = prepare_all(&mut table, base);
    let robot = robot.filter(|r| {
        ["rig", "trajectory"].iter().all(|s| {
            table
                .get(*s)
                .and_then(|t| t.get("joint"))
                .and_then(toml::Value::as_array)
                .is_some_and(|j| j.len() == r.dof() && j.iter().all(toml::Value::is_table))
        })
    });
    let controllers: Vec<(String, String)> = table
        .get("controller")
        .and_then(toml::Value::as_array)
        .map(|cs| {
            cs.iter()
                .map(|c| {
                    let kind = c.get("kind").and_then(toml::Value::as_str).unwrap_or("");
                    let name = c
                        .get("name")
                        .and_then(toml::Value::as_str)
                        .unwrap_or_else(|| build::default_name(kind));
                    (name.to_owned(), kind.to_owned())
                })
                .collect()
        })
        .unwrap_or_default();
    let scenario = robot.map(|r| study_tune::Expanded {
        table: &table,
        controllers: &controllers,
        dof: r.dof(),
    });
    let found = study_tune::problems(raw, &known, scenario);
    if found.is_empty() {
        return loaded;
    }
    let mut problems = match loaded {
        Err(ScenarioError::Problems { problems, .. }) => problems,
        _ => Vec::new(),
    };
    problems.extend(found);
    check::dedupe(&mut problems);
    Err(ScenarioError::Problems {
        origin: origin.to_owned(),
        problems,
    })
}

/// The value of `r`, or `None` with each of its errors handed to `broken`.
fn kept<T>(r: Result<T, Vec<ParamError>>, broken: &mut impl FnMut(ParamError)) -> Option<T> {
    r.map_err(|es| es.into_iter().for_each(broken)).ok()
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
    prepare(&mut table, origin, base).map_err(|e| located(e, text))?;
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
/// robot built (its joint count shapes the per-joint sections), `rig` (ideal when absent) and
/// `trajectory` expanded to one table per joint (idempotent). Returns the robot, built once.
fn prepare(
    table: &mut toml::Table,
    origin: &str,
    base: Option<&Path>,
) -> Result<Robot, ScenarioError> {
    let (robot, problems) = prepare_all(table, base);
    match robot {
        Some(r) if problems.is_empty() => Ok(r),
        _ => Err(ScenarioError::Problems {
            origin: origin.to_owned(),
            problems,
        }),
    }
}

/// [`prepare`], collecting every problem of the table: non-finite numbers, the robot, the
/// per-joint expansion, and every key against [`keys`] (named as the user wrote it).
fn prepare_all(table: &mut toml::Table, base: Option<&Path>) -> (Option<Robot>, Vec<Problem>) {
    let raw = table.clone();
    let mut problems: Vec<Problem> = merge::all_non_finite(table, "")
        .into_iter()
        .map(|p| Problem::new(p.key, p.message))
        .collect();
    let robot = match table.get("robot") {
        None => None,
        Some(toml::Value::Table(t)) => {
            let mut found = Vec::new();
            check::table(t, &keys::ROBOT, "robot", &mut found);
            if found.is_empty() {
                match read::<schema::RobotSection>(toml::Value::Table(t.clone())) {
                    Err((k, m)) => {
                        problems.push(Problem::new(merge::join("robot", &k), m));
                        None
                    }
                    Ok(section) => match build::robot(&section, base) {
                        Ok(r) => Some(r),
                        Err(e) => {
                            let e = e.within("robot");
                            problems.push(Problem::rule(e.key, e.value, e.rule));
                            None
                        }
                    },
                }
            } else {
                problems.extend(found);
                None
            }
        }
        Some(_) => None,
    };
    if !table.contains_key("rig") {
        let mut all = toml::Table::new();
        all.insert("all".into(), toml::Value::Table(toml::Table::new()));
        table.insert("rig".into(), toml::Value::Table(all));
    }
    let mut skip = vec!["robot"];
    for section in ["rig", "trajectory"] {
        let dof = robot
            .as_ref()
            .map_or_else(|| guess_dof(table, section), Robot::dof);
        if let Err(p) = merge::expand_joints(table, section, dof) {
            if robot.is_some() || !p.message.contains("joints") {
                problems.push(Problem::new(p.key, p.message));
            }
            skip.push(section);
        }
    }
    let mut found = Vec::new();
    check::table(table, &keys::ROOT, "", &mut found);
    for p in found {
        let first = p.key.split(['.', '[']).next().unwrap_or("");
        if p.key == "robot" || !skip.contains(&first) {
            problems.push(Problem::new(check::user_key(&raw, &p.key), p.message));
        }
    }
    check::dedupe(&mut problems);
    (robot, problems)
}

/// The joint count a section implies when the robot could not be built.
fn guess_dof(table: &toml::Table, section: &str) -> usize {
    table
        .get(section)
        .and_then(|s| s.get("joint"))
        .and_then(toml::Value::as_array)
        .map_or(1, Vec::len)
        .max(1)
}

/// `e` with the line and column of each problem in `text`.
fn located(e: ScenarioError, text: &str) -> ScenarioError {
    match e {
        ScenarioError::Problems {
            origin,
            mut problems,
        } => {
            check::locate(&mut problems, text);
            ScenarioError::Problems { origin, problems }
        }
        e => e,
    }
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
        (
            if path == "." { String::new() } else { path },
            plain_words(&message),
        )
    })
}

/// A serde message without Rust type names (`expected struct FrictionSection` becomes
/// `expected a table`, `u32` a whole number, `f64` a number).
fn plain_words(message: &str) -> String {
    let mut out = Vec::new();
    let mut words = message.split(' ').peekable();
    while let Some(w) = words.next() {
        match w {
            "struct" | "enum" | "map" if words.peek().is_some() => {
                words.next();
                out.push("a table".to_owned());
            }
            "f64" | "f32" => out.push("a number".to_owned()),
            "i64" | "u64" | "u32" | "usize" | "i32" => out.push("a whole number".to_owned()),
            "sequence" => out.push("a list".to_owned()),
            _ => out.push(w.to_owned()),
        }
    }
    out.join(" ").replace("a a ", "a ")
}
