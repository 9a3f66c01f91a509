//! Robustness studies: Monte Carlo, Latin hypercube and grid sweeps of uncertain parameters
//! over a scenario, every controller run on the same sampled truth (paired), with statistics
//! a reviewer accepts.
//!
//! A scenario's `[study]` section (see [`spec`] for the format) puts a distribution on any
//! numeric parameter by its key path ([`apply`]). Trial `K` of a study is the nominal scenario
//! with parameter draws applied:
//!
//! ```text
//! nominal  = expand(scenario text), then model = "robot" -> a copy of the nominal [robot]
//! trial K  = nominal with, for each [[study.param]] p (file order):
//!              value_p = F_p^-1(u_K,p)            u from ChaCha20 stream K (see `sample`)
//!              set:   x = value_p   scale: x = x_nominal * value_p   add: x = x_nominal + value_p
//!            and sim.seed = the trial's noise seed (noise = "per_trial")
//! run      = every [[controller]] on one Simulation of trial K, in file order
//! ```
//!
//! Uncertainty applies to the truth: a model-based controller whose scenario says
//! `model = "robot"` is frozen to the nominal robot before any draw (unless
//! `controller_model = "truth"`), and its own model changes only through keys under
//! `controller[i].model`.
//!
//! **Validity.** Before a study runs, [`Study::check_supports`] builds the scenario at the
//! extremes of each parameter's support (the bounds of uniform and truncated distributions,
//! every choice and grid point, ±8 standard deviations of an untruncated normal, the
//! log-normal at `exp(±8 σ)`), the others nominal: a distribution that can draw an invalid
//! value is an error up front that names the parameter, the value and the rule, and says to
//! truncate it. Each trial is then validated once more when it is built
//! ([`StudyError::InvalidTrial`] names the trial, the parameters drawn and the rule).
//!
//! Modules: [`spec`] (the `[study]` format), [`sample`] (generator, seeds, inverse CDFs,
//! Latin hypercube), [`apply`] (key paths), [`stats`] (percentiles, bootstrap, Wilson,
//! Wilcoxon), [`results`] (rows, journal, manifest, merge), [`summary`] (the report),
//! [`run`] (parallel execution), [`lockstep`] (four trials at a time in SIMD lanes).

pub mod apply;
pub mod digits;
pub mod lockstep;
pub mod results;
pub mod run;
pub mod sample;
pub mod spec;
pub mod stats;
pub mod summary;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use toml::{Table, Value};

use crate::metrics::{self, JointMetrics};
use crate::scenario::{Scenario, ScenarioError, expand};
use crate::sim::Outcome;

pub use spec::{Apply, ControllerModel, Dist, NoiseSeed, ParamSpec, Sampling, StudySpec};

/// Why a study cannot be set up or a trial not built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// The scenario has no `[study]` section.
    #[error("{origin}: the scenario has no [study] section (see scenarios/robustness.toml)")]
    NoStudy {
        /// The scenario's origin.
        origin: String,
    },
    /// The `[study]` section is malformed.
    #[error("{key}: {message}")]
    Spec {
        /// Key path in the `[study]` section.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter's distribution can draw a value the scenario rejects.
    #[error(
        "study.param[{index}] ({key}): {dist} can draw {value}, which is invalid: {error}; \
         narrow the distribution (low/high truncate a normal or log-normal)"
    )]
    Support {
        /// Index of the parameter.
        index: usize,
        /// Its key path.
        key: String,
        /// The distribution.
        dist: String,
        /// The value tried.
        value: String,
        /// Why the scenario rejects it.
        error: Box<ScenarioError>,
    },
    /// A key path does not lead to a parameter.
    #[error("study.param[{index}].key = \"{key}\": {message}")]
    Path {
        /// Index of the parameter.
        index: usize,
        /// Its key path.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A sampled trial is not a valid scenario.
    #[error("trial {trial} ({draws}) is invalid: {error}")]
    InvalidTrial {
        /// Trial number.
        trial: usize,
        /// The parameters drawn, `name = value, ...`.
        draws: String,
        /// Why the scenario rejects it.
        error: Box<ScenarioError>,
    },
    /// The scenario itself is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A trial number beyond the study.
    #[error("trial {trial} does not exist: the study has trials 0 to {last}")]
    NoSuchTrial {
        /// Asked for.
        trial: usize,
        /// The last one.
        last: usize,
    },
}

/// Overrides of the `[study]` section (command-line options).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StudyOptions {
    /// Trial count (random and LHS only).
    pub trials: Option<usize>,
    /// Master seed.
    pub seed: Option<u64>,
}

/// A drawn value, as recorded in the results.
#[derive(Debug, Clone, PartialEq)]
pub enum Drawn {
    /// A number (the factor for `scale`, the offset for `add`).
    Number(f64),
    /// A choice among non-numeric values, by label.
    Label(String),
}

impl std::fmt::Display for Drawn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Number(x) => write!(f, "{}", results::num(*x)),
            Self::Label(l) => f.write_str(l),
        }
    }
}

/// What one trial drew.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialDraws {
    /// Trial number.
    pub trial: usize,
    /// Sensor-noise seed (`sim.seed` of the trial).
    pub noise_seed: Option<u64>,
    /// One entry per parameter: `None` when it stays nominal (grid studies).
    pub values: Vec<Option<Drawn>>,
    /// The TOML value applied for each parameter (same indexing).
    applied: Vec<Option<Value>>,
}

/// One controller's run in a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerRun {
    /// The controller's name.
    pub name: String,
    /// How the run ended.
    pub outcome: Outcome,
    /// Per-joint measures.
    pub metrics: Vec<JointMetrics>,
}

/// Every controller's run on one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// The draws.
    pub draws: TrialDraws,
    /// One run per controller, in scenario order.
    pub runs: Vec<ControllerRun>,
}

/// A study ready to draw and run trials.
#[derive(Debug, Clone)]
pub struct Study {
    /// The `[study]` section.
    pub spec: StudySpec,
    /// The nominal scenario.
    pub scenario: Scenario,
    /// The scenario text the study was read from.
    pub source: String,
    /// SHA-256 of [`Study::source`], hex.
    pub source_sha256: String,
    /// Master seed in force.
    pub seed: u64,
    /// Trial count in force.
    pub trials: usize,
    /// Controllers frozen to the nominal robot (indices).
    pub frozen: Vec<usize>,
    nominal: Table,
    base: Option<PathBuf>,
    lhs: Vec<Vec<u32>>,
    grid_index: Vec<(usize, usize)>,
}

/// Hex SHA-256 of bytes.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

impl Study {
    /// The study of a loaded scenario (its `[study]` section and its source text); relative
    /// file names are taken from `base`.
    ///
    /// # Errors
    /// [`StudyError`] naming the key.
    pub fn new(
        scenario: &Scenario,
        base: Option<&Path>,
        options: StudyOptions,
    ) -> Result<Self, StudyError> {
        let Some(raw) = &scenario.study else {
            return Err(StudyError::NoStudy {
                origin: scenario.origin.clone(),
            });
        };
        let spec = StudySpec::parse(raw)?;
        let source = scenario.source.clone();
        let mut nominal = expand(&source, &scenario.origin, base)?;
        nominal.remove("study");
        let frozen = if spec.controller_model == ControllerModel::Nominal {
            apply::freeze_nominal_models(&mut nominal)
        } else {
            Vec::new()
        };
        let seed = options.seed.unwrap_or(spec.seed);
        if seed > i64::MAX as u64 {
            return Err(StudyError::Spec {
                key: "study.seed".into(),
                message: format!("{seed}: must be at most {}", i64::MAX),
            });
        }
        let mut grid_index = Vec::new();
        let trials = match spec.sampling {
            Sampling::Grid => {
                if options.trials.is_some() {
                    return Err(StudyError::Spec {
                        key: "--trials".into(),
                        message: "a grid study has one trial per grid point and repeat".into(),
                    });
                }
                for (p, param) in spec.params.iter().enumerate() {
                    for i in 0..param.dist.discrete_len().unwrap_or(0) {
                        for _ in 0..spec.repeats {
                            grid_index.push((p, i));
                        }
                    }
                }
                grid_index.len()
            }
            _ => options
                .trials
                .or(spec.trials)
                .ok_or_else(|| StudyError::Spec {
                    key: "study.trials".into(),
                    message: "missing: give the trial count here or with --trials".into(),
                })?,
        };
        if trials > u32::MAX as usize {
            return Err(StudyError::Spec {
                key: "study.trials".into(),
                message: format!("{trials}: at most {} trials", u32::MAX),
            });
        }
        let lhs = if spec.sampling == Sampling::Lhs {
            (0..spec.params.len())
                .map(|p| sample::lhs_permutation(seed, p, trials))
                .collect()
        } else {
            Vec::new()
        };
        let study = Self {
            source_sha256: sha256_hex(source.as_bytes()),
            source,
            spec,
            scenario: scenario.clone(),
            seed,
            trials,
            frozen,
            nominal,
            base: base.map(Path::to_path_buf),
            lhs,
            grid_index,
        };
        for (i, p) in study.spec.params.iter().enumerate() {
            if p.paths
                .iter()
                .any(|path| path.targets(&study.nominal).is_empty())
            {
                return Err(StudyError::Path {
                    index: i,
                    key: p.key.clone(),
                    message: "names no joint".into(),
                });
            }
            // Dry run at the first value, to check the path.
            let mut t = study.nominal.clone();
            let v = study.value_at(p, 0.5);
            study.apply_one(&mut t, i, &v)?;
        }
        Ok(study)
    }

    /// Controller names, in scenario order.
    #[must_use]
    pub fn controller_names(&self) -> Vec<String> {
        self.scenario
            .controllers
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// Joints of the robot.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.scenario.rig.dof()
    }

    /// The column layout of the results.
    #[must_use]
    pub fn layout(&self) -> results::Layout {
        results::Layout {
            params: self.spec.params.iter().map(|p| p.label.clone()).collect(),
            controllers: self.controller_names(),
            dof: self.dof(),
        }
    }

    /// The value drawn for parameter `p` at probability `u` and the TOML value to apply.
    fn value_at(&self, p: &ParamSpec, u: f64) -> (Drawn, Value) {
        match sample::quantile(&p.dist, u) {
            sample::Quantile::Number(x) => (Drawn::Number(x), Value::Float(x)),
            sample::Quantile::Index(i) => self.discrete(p, i),
        }
    }

    fn discrete(&self, p: &ParamSpec, i: usize) -> (Drawn, Value) {
        match &p.dist {
            Dist::Grid { points } => (Drawn::Number(points[i]), Value::Float(points[i])),
            Dist::Choice { values, labels } => match apply::as_number(&values[i]) {
                Some(x) => (Drawn::Number(x), values[i].clone()),
                None => (Drawn::Label(labels[i].clone()), values[i].clone()),
            },
            _ => unreachable!("discrete distributions only"),
        }
    }

    /// The draws of trial `trial`. Depends on the seed, the trial number and the parameter
    /// list only (see [`sample`]).
    ///
    /// # Errors
    /// [`StudyError::NoSuchTrial`] beyond the study.
    pub fn draws(&self, trial: usize) -> Result<TrialDraws, StudyError> {
        if trial >= self.trials {
            return Err(StudyError::NoSuchTrial {
                trial,
                last: self.trials.saturating_sub(1),
            });
        }
        let mut rng = sample::trial_rng(self.seed, trial as u64);
        let noise = rand::Rng::next_u64(&mut rng) >> 1;
        let n = self.trials as f64;
        let mut values = Vec::with_capacity(self.spec.params.len());
        let mut applied = Vec::with_capacity(self.spec.params.len());
        for (p, param) in self.spec.params.iter().enumerate() {
            let u = sample::unit(&mut rng);
            let drawn = match self.spec.sampling {
                Sampling::Random => Some(self.value_at(param, u)),
                Sampling::Lhs => {
                    let stratum = f64::from(self.lhs[p][trial]);
                    let v = ((stratum + u) / n).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
                    Some(self.value_at(param, v))
                }
                Sampling::Grid => {
                    let (gp, gi) = self.grid_index[trial];
                    (gp == p).then(|| self.discrete(param, gi))
                }
            };
            match drawn {
                Some((d, v)) => {
                    values.push(Some(d));
                    applied.push(Some(v));
                }
                None => {
                    values.push(None);
                    applied.push(None);
                }
            }
        }
        Ok(TrialDraws {
            trial,
            noise_seed: (self.spec.noise == NoiseSeed::PerTrial).then_some(noise),
            values,
            applied,
        })
    }

    /// Applies parameter `index`'s value to `table`.
    fn apply_one(
        &self,
        table: &mut Table,
        index: usize,
        (_, value): &(Drawn, Value),
    ) -> Result<(), StudyError> {
        let p = &self.spec.params[index];
        let dof = self.dof();
        let targets: Vec<_> = p
            .paths
            .iter()
            .flat_map(|path| path.targets(table))
            .collect();
        for target in targets {
            let mut f = |old: Option<&Value>| -> Result<Value, String> {
                match p.apply {
                    Apply::Set => Ok(value.clone()),
                    Apply::Scale | Apply::Add => {
                        let old = old.ok_or(
                            "has no nominal value to scale or offset (set it in the scenario)",
                        )?;
                        let x = apply::as_number(old)
                            .ok_or_else(|| format!("holds {}, not a number", old.type_str()))?;
                        let v = apply::as_number(value).expect("numeric draws for scale and add");
                        Ok(Value::Float(if p.apply == Apply::Scale {
                            x * v
                        } else {
                            x + v
                        }))
                    }
                }
            };
            apply::update(table, &target, dof, &mut f).map_err(|message| StudyError::Path {
                index,
                key: p.key.clone(),
                message,
            })?;
        }
        Ok(())
    }

    /// The scenario table of trial `trial`.
    ///
    /// # Errors
    /// [`StudyError`] for a trial beyond the study or a path that does not apply.
    pub fn trial_table(&self, trial: usize) -> Result<(TrialDraws, Table), StudyError> {
        let draws = self.draws(trial)?;
        let mut t = self.nominal.clone();
        for (i, v) in draws.applied.iter().enumerate() {
            if let (Some(v), Some(d)) = (v, &draws.values[i]) {
                self.apply_one(&mut t, i, &(d.clone(), v.clone()))?;
            }
        }
        if let Some(seed) = draws.noise_seed
            && let Some(Value::Table(sim)) = t.get_mut("sim")
        {
            sim.insert("seed".into(), Value::Integer(seed as i64));
        }
        Ok((draws, t))
    }

    /// The validated scenario of trial `trial`.
    ///
    /// # Errors
    /// [`StudyError::InvalidTrial`] naming the trial, its draws and the rule broken.
    pub fn trial_scenario(&self, trial: usize) -> Result<(TrialDraws, Scenario), StudyError> {
        let (draws, table) = self.trial_table(trial)?;
        let origin = format!("{} trial {trial}", self.scenario.origin);
        match Scenario::from_table(table, &origin, self.base.as_deref()) {
            Ok(mut s) => {
                s.name = format!("{}-trial{trial}", self.scenario.name);
                Ok((draws, s))
            }
            Err(e) => Err(StudyError::InvalidTrial {
                trial,
                draws: self.describe(&draws),
                error: Box::new(e),
            }),
        }
    }

    /// `name = value, ...` for a trial's draws.
    #[must_use]
    pub fn describe(&self, draws: &TrialDraws) -> String {
        let mut parts: Vec<String> = self
            .spec
            .params
            .iter()
            .zip(&draws.values)
            .filter_map(|(p, v)| {
                v.as_ref().map(|v| {
                    let how = match p.apply {
                        Apply::Set => "",
                        Apply::Scale => " (factor)",
                        Apply::Add => " (offset)",
                    };
                    format!("{} = {v}{how}", p.label)
                })
            })
            .collect();
        if let Some(s) = draws.noise_seed {
            parts.push(format!("noise seed {s}"));
        }
        parts.join(", ")
    }

    /// Runs every controller on trial `trial` (one simulation, reused for each).
    ///
    /// # Errors
    /// [`StudyError::InvalidTrial`] when the trial is not a valid scenario.
    pub fn run_trial(&self, trial: usize) -> Result<TrialResult, StudyError> {
        self.run_trial_with(trial, None)
            .map(|r| r.expect("only a cancellation flag ends a trial early"))
    }

    /// [`run_trial`](Self::run_trial), abandoned (`None`) when `cancel` is set before it
    /// ends (see [`Simulation::run_until`](crate::sim::Simulation::run_until)). A trial that
    /// is not cancelled gives the same result as [`run_trial`](Self::run_trial), to the bit.
    ///
    /// # Errors
    /// [`StudyError::InvalidTrial`] when the trial is not a valid scenario.
    pub fn run_trial_until(
        &self,
        trial: usize,
        cancel: &AtomicBool,
    ) -> Result<Option<TrialResult>, StudyError> {
        self.run_trial_with(trial, Some(cancel))
    }

    pub(crate) fn run_trial_with(
        &self,
        trial: usize,
        cancel: Option<&AtomicBool>,
    ) -> Result<Option<TrialResult>, StudyError> {
        let (draws, s) = self.trial_scenario(trial)?;
        let mut sim = s.simulation();
        let limits = s.command_limits();
        let mut runs = Vec::with_capacity(s.controllers.len());
        for c in &s.controllers {
            // Static dispatch, and the measures as the run goes: no samples are kept, so a
            // trial's memory does not depend on the run's length.
            let mut controller = c
                .instantiate()
                .expect("validated with the trial's scenario");
            let mut online = metrics::OnlineMetrics::new(s.sim.period, &limits, &s.metrics);
            let outcome = sim
                .run_into(&mut controller, &mut online, cancel)
                .expect("controllers are built for the scenario's robot");
            if let Outcome::Stopped { .. } = outcome {
                return Ok(None);
            }
            runs.push(ControllerRun {
                name: c.name.clone(),
                outcome,
                metrics: online.finish(),
            });
        }
        Ok(Some(TrialResult { draws, runs }))
    }

    /// Builds the scenario at the extremes of each parameter's support, the others nominal
    /// (see the module doc).
    ///
    /// # Errors
    /// [`StudyError::Support`] naming the parameter, the value and the rule.
    pub fn check_supports(&self) -> Result<(), StudyError> {
        for (i, p) in self.spec.params.iter().enumerate() {
            let probes: Vec<(Drawn, Value)> = match &p.dist {
                Dist::Uniform { low, high } => vec![*low, *high]
                    .into_iter()
                    .map(|x| (Drawn::Number(x), Value::Float(x)))
                    .collect(),
                Dist::Normal {
                    mean,
                    sd,
                    low,
                    high,
                } => vec![low.max(mean - 8.0 * sd), high.min(mean + 8.0 * sd)]
                    .into_iter()
                    .map(|x| (Drawn::Number(x), Value::Float(x)))
                    .collect(),
                Dist::LogNormal {
                    median,
                    sigma,
                    low,
                    high,
                } => vec![
                    low.max(median * (-8.0 * sigma).exp()),
                    high.min(median * (8.0 * sigma).exp()),
                ]
                .into_iter()
                .map(|x| (Drawn::Number(x), Value::Float(x)))
                .collect(),
                Dist::Choice { values, .. } => {
                    (0..values.len()).map(|k| self.discrete(p, k)).collect()
                }
                Dist::Grid { points } => (0..points.len()).map(|k| self.discrete(p, k)).collect(),
            };
            for probe in probes {
                let mut t = self.nominal.clone();
                self.apply_one(&mut t, i, &probe)?;
                if let Err(e) = Scenario::from_table(t, &self.scenario.origin, self.base.as_deref())
                {
                    return Err(StudyError::Support {
                        index: i,
                        key: p.key.clone(),
                        dist: p.dist.describe(),
                        value: probe.0.to_string(),
                        error: Box::new(e),
                    });
                }
            }
        }
        Ok(())
    }

    /// Whether run `run` of a trial counts as failed: diverged, or over a threshold of the
    /// study on any joint.
    #[must_use]
    pub fn failed(&self, run: &ControllerRun) -> bool {
        !run.outcome.is_completed()
            || run.metrics.iter().any(|m| {
                self.spec
                    .failure_rms
                    .is_some_and(|t| m.error.rms.is_nan() || m.error.rms > t)
                    || self
                        .spec
                        .failure_max
                        .is_some_and(|t| m.error.max_abs.is_nan() || m.error.max_abs > t)
            })
    }

    /// The trials of shard `index` of `count` (1-based): `k` with `k % count == index - 1`.
    #[must_use]
    pub fn shard_trials(&self, shard: Shard) -> Vec<usize> {
        (shard.index - 1..self.trials)
            .step_by(shard.count)
            .collect()
    }
}

/// A deterministic slice of a study: shard `index` of `count` (1-based) holds the trials
/// `k` with `k % count == index - 1`, so that every shard gets a spread of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Self = Self { index: 1, count: 1 };

    /// Parses `K/N`.
    ///
    /// # Errors
    /// What is wrong with the text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("\"{text}\": expected K/N, e.g. 2/8"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("\"{k}\" is not a shard number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("\"{n}\" is not a shard count"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("\"{text}\": need 1 <= K <= N"));
        }
        Ok(Self { index: k, count: n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
