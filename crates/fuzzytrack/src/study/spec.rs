//! The `[study]` section of a scenario, read by hand from the raw TOML table so that every
//! error names its key path (`study.param[2].sd`).
//!
//! ```toml
//! [study]
//! seed = 7                     # master seed of every draw (required)
//! trials = 1000                # trial count for random and lhs (`--trials` overrides)
//! sampling = "lhs"             # "random" | "lhs" | "grid" (one parameter at a time)
//! repeats = 1                  # grid only: trials per grid point (noise realisations)
//! noise = "per_trial"          # sensor-noise seed: "per_trial" (drawn) or "fixed" (sim.seed)
//! controller_model = "nominal" # model = "robot" controllers keep the nominal robot, or
//!                              # "truth": they see the perturbed robot
//! failure_rms_deg = 5.0        # optional: a run whose RMS error exceeds this on any joint fails
//! failure_max_deg = 15.0       # optional: the same for the maximum error
//! bootstrap = 2000             # bootstrap resamples of the confidence intervals
//!
//! [[study.param]]
//! key = "rig.all.friction.coulomb"   # key path (or a list of them, each gets the same draw)
//! apply = "scale"                    # "set" (default), "scale" (factor) or "add" (offset)
//! dist = "uniform"                   # uniform | normal | lognormal | choice | grid
//! low = 0.5
//! high = 2.0
//! name = "friction"                  # optional column name (default: the key)
//! ```
//!
//! Distributions and their keys:
//!
//! | `dist` | keys | support |
//! |---|---|---|
//! | `uniform` | `low`, `high` | `[low, high]` |
//! | `normal` | `mean`, `sd`, optional `low`, `high` | truncated to `[low, high]` when given |
//! | `lognormal` | `median`, `sigma` (of the log), optional `low`, `high` | `(0, inf)`, truncated likewise |
//! | `choice` | `values` (any TOML values: numbers, strings, tables), optional `labels` | equally likely |
//! | `grid` | `values`, or `low`, `high`, `steps` (evenly spaced, both ends included) | the points |
//!
//! Truncation is exact: draws go through the inverse CDF restricted to `[F(low), F(high)]`,
//! so no draw is ever rejected and trial `K`'s values do not depend on any other trial.

use toml::{Table, Value};

use super::StudyError;
use super::apply::KeyPath;

/// How trials are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// Independent draws per trial and parameter.
    Random,
    /// Latin hypercube: each parameter's range is cut into `N` equally likely strata, and
    /// each stratum holds exactly one trial.
    Lhs,
    /// One parameter at a time over its grid, every other at its nominal value.
    Grid,
}

impl Sampling {
    /// The word used in files.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Lhs => "lhs",
            Self::Grid => "grid",
        }
    }
}

/// How a drawn value changes the parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Apply {
    /// The parameter takes the drawn value.
    Set,
    /// The parameter is multiplied by the drawn factor.
    Scale,
    /// The drawn offset is added to the parameter.
    Add,
}

impl Apply {
    /// The word used in files.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Set => "set",
            Self::Scale => "scale",
            Self::Add => "add",
        }
    }
}

/// A distribution over one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal, optionally truncated to `[low, high]`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower truncation (`-inf` when absent).
        low: f64,
        /// Upper truncation (`+inf` when absent).
        high: f64,
    },
    /// Log-normal with the given median and standard deviation of the log, optionally
    /// truncated to `[low, high]`.
    LogNormal {
        /// Median `exp(mu)` (> 0).
        median: f64,
        /// Standard deviation of `ln x` (> 0).
        sigma: f64,
        /// Lower truncation (0 when absent).
        low: f64,
        /// Upper truncation (`+inf` when absent).
        high: f64,
    },
    /// One of a list of values, equally likely.
    Choice {
        /// The values (numbers, strings or whole tables).
        values: Vec<Value>,
        /// One label per value, for the results.
        labels: Vec<String>,
    },
    /// Grid points (sampled in turn by `sampling = "grid"`, or uniformly among the points
    /// otherwise).
    Grid {
        /// The points.
        points: Vec<f64>,
    },
}

impl Dist {
    /// Short description, e.g. `uniform(0, 0.3)`.
    #[must_use]
    pub fn describe(&self) -> String {
        let bounds = |low: f64, high: f64, default_low: f64| {
            let mut s = String::new();
            if low != default_low {
                s += &format!(", low {low}");
            }
            if high.is_finite() {
                s += &format!(", high {high}");
            }
            s
        };
        match self {
            Self::Uniform { low, high } => format!("uniform({low}, {high})"),
            Self::Normal {
                mean,
                sd,
                low,
                high,
            } => format!(
                "normal(mean {mean}, sd {sd}{})",
                bounds(*low, *high, f64::NEG_INFINITY)
            ),
            Self::LogNormal {
                median,
                sigma,
                low,
                high,
            } => format!(
                "lognormal(median {median}, sigma {sigma}{})",
                bounds(*low, *high, 0.0)
            ),
            Self::Choice { labels, .. } => format!("choice({})", labels.join(", ")),
            Self::Grid { points } => {
                if points.len() > 4 {
                    format!(
                        "grid({} points from {} to {})",
                        points.len(),
                        points[0],
                        points[points.len() - 1]
                    )
                } else {
                    let p: Vec<String> = points.iter().map(f64::to_string).collect();
                    format!("grid({})", p.join(", "))
                }
            }
        }
    }

    /// Number of discrete values (choice, grid), `None` for continuous distributions.
    #[must_use]
    pub fn discrete_len(&self) -> Option<usize> {
        match self {
            Self::Choice { values, .. } => Some(values.len()),
            Self::Grid { points } => Some(points.len()),
            _ => None,
        }
    }
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// The key path as written (several joined by ` + `).
    pub key: String,
    /// The parsed key paths: one draw is applied to each.
    pub paths: Vec<KeyPath>,
    /// How the draw is applied.
    pub apply: Apply,
    /// The distribution.
    pub dist: Dist,
    /// Column name in the results (`name`, or the key).
    pub label: String,
}

/// Where the sensor-noise seed of a trial comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseSeed {
    /// Drawn per trial: each trial sees another noise realisation.
    PerTrial,
    /// `sim.seed` of the scenario for every trial.
    Fixed,
}

/// What a controller with `model = "robot"` believes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerModel {
    /// The nominal `[robot]` (uncertainty applies to the truth only).
    Nominal,
    /// The perturbed robot of the trial (a perfect model).
    Truth,
}

/// The `[study]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpec {
    /// Master seed.
    pub seed: u64,
    /// Trial count for random and LHS sampling.
    pub trials: Option<usize>,
    /// Sampling scheme.
    pub sampling: Sampling,
    /// Trials per grid point.
    pub repeats: usize,
    /// Sensor noise per trial or fixed.
    pub noise: NoiseSeed,
    /// What `model = "robot"` controllers believe.
    pub controller_model: ControllerModel,
    /// RMS error above which a run counts as failed [rad].
    pub failure_rms: Option<f64>,
    /// Maximum error above which a run counts as failed [rad].
    pub failure_max: Option<f64>,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// The uncertain parameters, in file order.
    pub params: Vec<ParamSpec>,
}

fn bad(key: impl Into<String>, message: impl Into<String>) -> StudyError {
    StudyError::Spec {
        key: key.into(),
        message: message.into(),
    }
}

fn number(v: &Value, key: &str) -> Result<f64, StudyError> {
    match v {
        Value::Float(f) => Ok(*f),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(bad(
            key,
            format!("must be a number, not {}", other.type_str()),
        )),
    }
}

fn opt_number(t: &Table, at: &str, name: &str) -> Result<Option<f64>, StudyError> {
    t.get(name)
        .map(|v| number(v, &format!("{at}.{name}")))
        .transpose()
}

fn req_number(t: &Table, at: &str, name: &str, why: &str) -> Result<f64, StudyError> {
    opt_number(t, at, name)?.ok_or_else(|| bad(format!("{at}.{name}"), format!("missing: {why}")))
}

fn opt_str<'a>(t: &'a Table, at: &str, name: &str) -> Result<Option<&'a str>, StudyError> {
    match t.get(name) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(other) => Err(bad(
            format!("{at}.{name}"),
            format!("must be a string, not {}", other.type_str()),
        )),
    }
}

fn opt_count(t: &Table, at: &str, name: &str, min: i64) -> Result<Option<usize>, StudyError> {
    match t.get(name) {
        None => Ok(None),
        Some(Value::Integer(i)) if *i >= min => Ok(Some(*i as usize)),
        Some(v) => Err(bad(
            format!("{at}.{name}"),
            format!("must be an integer of at least {min}, not {v}"),
        )),
    }
}

/// Every key of `t` (at `at`) that is not one of `allowed`.
fn unknown_keys(t: &Table, at: &str, allowed: &[&str]) -> Vec<StudyError> {
    t.keys()
        .filter(|k| !allowed.contains(&k.as_str()))
        .map(|k| {
            bad(
                format!("{at}.{k}"),
                format!("unknown key (expected one of: {})", allowed.join(", ")),
            )
        })
        .collect()
}

impl StudySpec {
    /// Reads the raw `[study]` table.
    ///
    /// # Errors
    /// [`StudyError::Spec`] naming the key path: the first of [`StudySpec::parse_all`]'s.
    pub fn parse(t: &Table) -> Result<Self, StudyError> {
        Self::parse_all(t).map_err(|mut es| es.swap_remove(0))
    }

    /// Reads the raw `[study]` table, or says every problem it has: of its own keys and of
    /// every `[[study.param]]` table.
    ///
    /// # Errors
    /// Every problem, each a [`StudyError::Spec`] naming the key path; never empty.
    pub fn parse_all(t: &Table) -> Result<Self, Vec<StudyError>> {
        let at = "study";
        let mut errs = Collect(unknown_keys(
            t,
            at,
            &[
                "seed",
                "trials",
                "sampling",
                "repeats",
                "noise",
                "controller_model",
                "failure_rms_deg",
                "failure_max_deg",
                "bootstrap",
                "param",
            ],
        ));
        let seed = match t.get("seed") {
            Some(Value::Integer(i)) if *i >= 0 => *i as u64,
            Some(v) => errs.push(
                0,
                bad(
                    "study.seed",
                    format!("must be a non-negative integer, not {v}"),
                ),
            ),
            None => errs.push(
                0,
                bad(
                    "study.seed",
                    "missing: every study names its master seed, so that it can be repeated",
                ),
            ),
        };
        let sampling = match errs
            .or(opt_str(t, at, "sampling"), None)
            .unwrap_or("random")
        {
            "random" => Sampling::Random,
            "lhs" => Sampling::Lhs,
            "grid" => Sampling::Grid,
            other => errs.push(
                Sampling::Random,
                bad(
                    "study.sampling",
                    format!("\"{other}\": must be \"random\", \"lhs\" or \"grid\""),
                ),
            ),
        };
        let trials = errs.or(opt_count(t, at, "trials", 1), None);
        if sampling == Sampling::Grid && trials.is_some() {
            errs.push(
                (),
                bad(
                    "study.trials",
                    "a grid study has one trial per grid point and repeat; remove `trials`",
                ),
            );
        }
        let repeats = errs.or(opt_count(t, at, "repeats", 1), None);
        if sampling != Sampling::Grid && repeats.is_some() {
            errs.push((), bad("study.repeats", "only a grid study has repeats"));
        }
        let noise = match errs
            .or(opt_str(t, at, "noise"), None)
            .unwrap_or("per_trial")
        {
            "per_trial" => NoiseSeed::PerTrial,
            "fixed" => NoiseSeed::Fixed,
            other => errs.push(
                NoiseSeed::PerTrial,
                bad(
                    "study.noise",
                    format!("\"{other}\": must be \"per_trial\" or \"fixed\""),
                ),
            ),
        };
        let controller_model = match errs
            .or(opt_str(t, at, "controller_model"), None)
            .unwrap_or("nominal")
        {
            "nominal" => ControllerModel::Nominal,
            "truth" => ControllerModel::Truth,
            other => errs.push(
                ControllerModel::Nominal,
                bad(
                    "study.controller_model",
                    format!("\"{other}\": must be \"nominal\" or \"truth\""),
                ),
            ),
        };
        let threshold = |name: &str| -> Result<Option<f64>, StudyError> {
            match opt_number(t, at, name)? {
                Some(x) if x > 0.0 => Ok(Some(x.to_radians())),
                Some(x) => Err(bad(
                    format!("study.{name}"),
                    format!("{x}: must be positive"),
                )),
                None => Ok(None),
            }
        };
        let failure_rms = errs.or(threshold("failure_rms_deg"), None);
        let failure_max = errs.or(threshold("failure_max_deg"), None);
        let bootstrap = errs
            .or(opt_count(t, at, "bootstrap", 100), None)
            .unwrap_or(2000);
        let params: Vec<ParamSpec> = match t.get("param") {
            None => errs.push(
                Vec::new(),
                bad("study.param", "missing: give at least one [[study.param]]"),
            ),
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .enumerate()
                .filter_map(|(i, v)| {
                    let at = format!("study.param[{i}]");
                    match v {
                        Value::Table(p) => match parse_param(p, &at) {
                            Ok(p) => Some(p),
                            Err(es) => {
                                errs.0.extend(es);
                                None
                            }
                        },
                        _ => errs.push(None, bad(at, "must be a table ([[study.param]])")),
                    }
                })
                .collect(),
            Some(_) => errs.push(
                Vec::new(),
                bad(
                    "study.param",
                    "must be a non-empty array of tables ([[study.param]])",
                ),
            ),
        };
        for (i, p) in params.iter().enumerate() {
            if let Some(j) = params[..i].iter().position(|q| q.label == p.label) {
                errs.push(
                    (),
                    bad(
                        format!("study.param[{i}].name"),
                        format!(
                            "\"{}\" already names study.param[{j}]; give each parameter a distinct name",
                            p.label
                        ),
                    ),
                );
            }
            if sampling == Sampling::Grid && p.dist.discrete_len().is_none() {
                errs.push(
                    (),
                    bad(
                        format!("study.param[{i}].dist"),
                        "a grid study steps each parameter over its points: use dist = \"grid\" or \"choice\"",
                    ),
                );
            }
        }
        if !errs.0.is_empty() {
            return Err(errs.0);
        }
        Ok(Self {
            seed,
            trials,
            sampling,
            repeats: repeats.unwrap_or(1),
            noise,
            controller_model,
            failure_rms,
            failure_max,
            bootstrap,
            params,
        })
    }
}

/// The problems found so far.
struct Collect(Vec<StudyError>);

impl Collect {
    /// Keeps `e` and goes on with `instead`.
    fn push<T>(&mut self, instead: T, e: StudyError) -> T {
        self.0.push(e);
        instead
    }

    /// The value of `r`, or `instead` with its error kept.
    fn or<T>(&mut self, r: Result<T, StudyError>, instead: T) -> T {
        r.unwrap_or_else(|e| self.push(instead, e))
    }
}

/// One `[[study.param]]` table (at key path `at`), or every problem it has (its keys, its
/// distribution, its name), each naming its key path.
///
/// # Errors
/// Every problem, each a [`StudyError::Spec`]; never empty.
pub fn parse_param(p: &Table, at: &str) -> Result<ParamSpec, Vec<StudyError>> {
    let mut errs = Collect(Vec::new());
    let keys: Vec<String> = match p.get("key") {
        Some(Value::String(k)) => vec![k.clone()],
        Some(Value::Array(a)) if !a.is_empty() && a.iter().all(Value::is_str) => a
            .iter()
            .filter_map(|v| v.as_str().map(str::to_owned))
            .collect(),
        Some(_) => errs.push(
            Vec::new(),
            bad(format!("{at}.key"), "must be a key path or a list of them"),
        ),
        None => errs.push(
            Vec::new(),
            bad(
                format!("{at}.key"),
                "missing: the key path of the parameter",
            ),
        ),
    };
    let paths: Vec<KeyPath> = keys
        .iter()
        .enumerate()
        .filter_map(|(i, k)| match KeyPath::parse(k) {
            Ok(path) => Some(path),
            Err(m) => {
                let at_key = if keys.len() > 1 {
                    format!("{at}.key[{i}]")
                } else {
                    format!("{at}.key")
                };
                errs.push(None, bad(at_key, format!("\"{k}\": {m}")))
            }
        })
        .collect();
    let key = keys.join(" + ");
    let apply = match errs.or(opt_str(p, at, "apply"), None).unwrap_or("set") {
        "set" => Apply::Set,
        "scale" => Apply::Scale,
        "add" => Apply::Add,
        other => errs.push(
            Apply::Set,
            bad(
                format!("{at}.apply"),
                format!("\"{other}\": must be \"set\", \"scale\" or \"add\""),
            ),
        ),
    };
    let dist = match errs.or(opt_str(p, at, "dist"), None) {
        Some(name) => dist(p, at, name, apply)
            .map_err(|es| errs.0.extend(es))
            .ok(),
        None => errs.push(
            None,
            bad(
                format!("{at}.dist"),
                "missing: uniform, normal, lognormal, choice or grid",
            ),
        ),
    };
    let label = match errs.or(opt_str(p, at, "name"), None) {
        Some(n) if n.is_empty() || n.contains([',', '"', '\n']) => errs.push(
            String::new(),
            bad(
                format!("{at}.name"),
                format!("\"{n}\": must be non-empty, without commas or quotes"),
            ),
        ),
        Some(n) => n.to_owned(),
        None => keys.first().cloned().unwrap_or_default(),
    };
    match dist {
        Some(dist) if errs.0.is_empty() => Ok(ParamSpec {
            key,
            paths,
            apply,
            dist,
            label,
        }),
        _ => Err(errs.0),
    }
}

/// The distribution `dist_name` of the `[[study.param]]` table `p` at `at`, or every problem
/// of its keys.
fn dist(p: &Table, at: &str, dist_name: &str, apply: Apply) -> Result<Dist, Vec<StudyError>> {
    let mut errs = Collect(Vec::new());
    let common = ["key", "apply", "dist", "name"];
    let allow = |extra: &[&str], errs: &mut Collect| {
        let all: Vec<&str> = common.iter().chain(extra).copied().collect();
        errs.0.extend(unknown_keys(p, at, &all));
    };
    let k = |name: &str| format!("{at}.{name}");
    let dist = match dist_name {
        "uniform" => {
            allow(&["low", "high"], &mut errs);
            let low = errs.or(
                req_number(p, at, "low", "uniform needs low and high").map(Some),
                None,
            );
            let high = errs.or(
                req_number(p, at, "high", "uniform needs low and high").map(Some),
                None,
            );
            match (low, high) {
                (Some(low), Some(high)) if low >= high => errs.push(
                    None,
                    bad(k("high"), format!("{high}: must be above low ({low})")),
                ),
                (Some(low), Some(high)) => Some(Dist::Uniform { low, high }),
                _ => None,
            }
        }
        "normal" => {
            allow(&["mean", "sd", "low", "high"], &mut errs);
            let mean = errs.or(
                req_number(p, at, "mean", "normal needs mean and sd").map(Some),
                None,
            );
            let sd = match errs.or(
                req_number(p, at, "sd", "normal needs mean and sd").map(Some),
                None,
            ) {
                Some(sd) if sd <= 0.0 => {
                    errs.push(None, bad(k("sd"), format!("{sd}: must be positive")))
                }
                sd => sd,
            };
            let low = errs.or(opt_number(p, at, "low").map(Some), None);
            let high = errs.or(opt_number(p, at, "high").map(Some), None);
            match (mean, sd, low, high) {
                (Some(mean), Some(sd), Some(low), Some(high)) => {
                    let low = low.unwrap_or(f64::NEG_INFINITY);
                    let high = high.unwrap_or(f64::INFINITY);
                    errs.or(truncation(&k("high"), low, high, mean, sd).map(Some), None)
                        .map(|()| Dist::Normal {
                            mean,
                            sd,
                            low,
                            high,
                        })
                }
                _ => None,
            }
        }
        "lognormal" => {
            allow(&["median", "sigma", "low", "high"], &mut errs);
            let positive = |name: &str, errs: &mut Collect| match errs.or(
                req_number(p, at, name, "lognormal needs median and sigma").map(Some),
                None,
            ) {
                Some(x) if x <= 0.0 => {
                    errs.push(None, bad(k(name), format!("{x}: must be positive")))
                }
                x => x,
            };
            let median = positive("median", &mut errs);
            let sigma = positive("sigma", &mut errs);
            let low = match errs.or(opt_number(p, at, "low").map(Some), None) {
                Some(Some(low)) if low < 0.0 => errs.push(
                    None,
                    bad(k("low"), format!("{low}: a log-normal is positive")),
                ),
                low => low.map(|l| l.unwrap_or(0.0)),
            };
            let high = errs.or(opt_number(p, at, "high").map(Some), None);
            match (median, sigma, low, high) {
                (Some(median), Some(sigma), Some(low), Some(high)) => {
                    let high = high.unwrap_or(f64::INFINITY);
                    let (lo_z, hi_z) = (
                        if low > 0.0 {
                            (low / median).ln()
                        } else {
                            f64::NEG_INFINITY
                        },
                        (high / median).ln(),
                    );
                    errs.or(
                        truncation(&k("high"), lo_z, hi_z, 0.0, sigma).map(Some),
                        None,
                    )
                    .map(|()| Dist::LogNormal {
                        median,
                        sigma,
                        low,
                        high,
                    })
                }
                _ => None,
            }
        }
        "choice" => {
            allow(&["values", "labels"], &mut errs);
            errs.or(choice(p, at, apply).map(Some), None)
        }
        "grid" => {
            allow(&["values", "low", "high", "steps"], &mut errs);
            errs.or(grid(p, at).map(Some), None)
        }
        other => errs.push(
            None,
            bad(
                k("dist"),
                format!("\"{other}\": must be uniform, normal, lognormal, choice or grid"),
            ),
        ),
    };
    match dist {
        Some(d) if errs.0.is_empty() => Ok(d),
        _ => Err(errs.0),
    }
}

fn choice(p: &Table, at: &str, apply: Apply) -> Result<Dist, StudyError> {
    let k = |name: &str| format!("{at}.{name}");
    let values = match p.get("values") {
        Some(Value::Array(a)) if !a.is_empty() => a.clone(),
        _ => {
            return Err(bad(
                k("values"),
                "missing or empty: choice needs a list of values",
            ));
        }
    };
    let labels = match p.get("labels") {
        None => values
            .iter()
            .enumerate()
            .map(|(i, v)| match v {
                Value::Float(_) | Value::Integer(_) | Value::String(_) | Value::Boolean(_) => {
                    v.to_string().trim_matches('"').to_owned()
                }
                Value::Table(t) => match t.get("kind").and_then(Value::as_str) {
                    Some(kind) => kind.to_owned(),
                    None => format!("value{i}"),
                },
                _ => format!("value{i}"),
            })
            .collect::<Vec<_>>(),
        Some(Value::Array(a)) if a.len() == values.len() => a
            .iter()
            .map(|l| {
                l.as_str()
                    .map(str::to_owned)
                    .ok_or_else(|| bad(k("labels"), "must be a list of strings"))
            })
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(bad(
                k("labels"),
                format!("must be a list of {} strings, one per value", values.len()),
            ));
        }
    };
    for (i, l) in labels.iter().enumerate() {
        if l.is_empty() || l.contains([',', '"', '\n']) {
            return Err(bad(
                format!("{at}.labels[{i}]"),
                format!("\"{l}\": labels must be non-empty, without commas or quotes"),
            ));
        }
        if labels[..i].contains(l) {
            return Err(bad(
                format!("{at}.labels[{i}]"),
                format!("\"{l}\" appears twice: give distinct labels"),
            ));
        }
    }
    if apply != Apply::Set
        && values
            .iter()
            .any(|v| !matches!(v, Value::Float(_) | Value::Integer(_)))
    {
        return Err(bad(k("apply"), "scale and add need numeric values"));
    }
    Ok(Dist::Choice { values, labels })
}

fn grid(p: &Table, at: &str) -> Result<Dist, StudyError> {
    let k = |name: &str| format!("{at}.{name}");
    let points = match (p.get("values"), p.get("steps")) {
        (Some(Value::Array(a)), None) if !a.is_empty() => a
            .iter()
            .enumerate()
            .map(|(i, v)| number(v, &format!("{at}.values[{i}]")))
            .collect::<Result<Vec<_>, _>>()?,
        (None, Some(_)) => {
            let low = req_number(p, at, "low", "a grid needs values, or low, high and steps")?;
            let high = req_number(p, at, "high", "a grid needs values, or low, high and steps")?;
            let steps = opt_count(p, at, "steps", 2)?.unwrap_or(2);
            if low >= high {
                return Err(bad(k("high"), format!("{high}: must be above low ({low})")));
            }
            (0..steps)
                .map(|i| {
                    if i + 1 == steps {
                        high
                    } else {
                        low + (high - low) * i as f64 / (steps - 1) as f64
                    }
                })
                .collect()
        }
        _ => {
            return Err(bad(
                k("values"),
                "a grid needs either values = [...] or low, high and steps",
            ));
        }
    };
    Ok(Dist::Grid { points })
}

/// A truncation `[low, high]` of a normal with this mean and sd must keep enough probability
/// that the inverse CDF stays accurate.
fn truncation(key: &str, low: f64, high: f64, mean: f64, sd: f64) -> Result<(), StudyError> {
    if low >= high {
        return Err(bad(key, format!("{high}: must be above low ({low})")));
    }
    let mass = super::sample::normal_cdf((high - mean) / sd)
        - super::sample::normal_cdf((low - mean) / sd);
    if mass.is_nan() || mass <= 1e-9 {
        return Err(bad(
            key,
            format!(
                "[{low}, {high}] holds almost none of the distribution (probability {mass:.1e})"
            ),
        ));
    }
    Ok(())
}
