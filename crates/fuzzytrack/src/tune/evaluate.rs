//! Evaluating one candidate: the controller's gains set by key path on each case's scenario
//! table (the nominal scenario, or the K trials of a study: the same trials for every
//! candidate, common random numbers), one closed-loop run per case, and the objective and
//! constraints over the runs' measures.
//!
//! ```text
//! f_k   = objective(measures of case k)             (see `measure`)
//! F     = statistic(f_1 .. f_K)                      mean, quantile or CVaR
//! g_c   = worst over k of constraint c               max for <=, min for >=
//! cost  = F                                          every case completed, every g_c met
//!       = 1e100 (1 + Σ_c violation_c)                constraints not met (relative excess)
//!       = 1e200 (1 + mean_k (1 - t_end,k / T))       a case diverged (or tripped) at t_end
//!       = 1e300                                      the gains are rejected by the scenario
//! ```
//!
//! Any feasible candidate thus ranks before any infeasible one, a smaller violation before a
//! larger one, and a run that lasts longer before one that diverges sooner. A diverged run is
//! an outcome, never a crash.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use toml::{Table, Value};

use super::measure::{Constraint, Expr, Sense};
use super::spec::Param;
use crate::metrics;
use crate::scenario::{Scenario, ScenarioError};
use crate::study::{apply, stats};

/// Penalty base of a candidate that breaks a constraint.
pub const INFEASIBLE: f64 = 1e100;
/// Penalty base of a candidate whose run diverged.
pub const DIVERGED: f64 = 1e200;
/// Cost of gains the scenario rejects.
pub const INVALID: f64 = 1e300;

/// The statistic of a robust objective over the cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Statistic {
    /// The mean.
    Mean,
    /// The `p`-quantile (type 7, as the study summaries).
    Quantile(f64),
    /// Conditional value at risk at level `alpha`: the mean of the worst `1 - alpha` tail,
    /// `CVaR = c + Σ (f_k - c)+ / ((1 - alpha) K)` with `c = f_(ceil(alpha K))` (Rockafellar
    /// and Uryasev 2002, for K equally likely cases).
    Cvar(f64),
}

impl Statistic {
    /// Parses `mean`, `quantile:P` or `cvar:ALPHA` (0 < P, ALPHA < 1).
    ///
    /// # Errors
    /// What is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if t == "mean" {
            return Ok(Self::Mean);
        }
        let (name, level) = t.split_once(':').ok_or_else(|| {
            format!("\"{t}\": expected mean, quantile:P or cvar:ALPHA (e.g. cvar:0.8)")
        })?;
        let level: f64 = level
            .trim()
            .parse()
            .map_err(|_| format!("\"{level}\" is not a number"))?;
        if !(level > 0.0 && level < 1.0) {
            return Err(format!(
                "{name}:{level}: the level must lie strictly between 0 and 1"
            ));
        }
        match name.trim() {
            "quantile" => Ok(Self::Quantile(level)),
            "cvar" => Ok(Self::Cvar(level)),
            other => Err(format!(
                "unknown statistic \"{other}\": expected mean, quantile:P or cvar:ALPHA"
            )),
        }
    }

    /// The statistic of `xs` (NaN when empty).
    #[must_use]
    pub fn apply(&self, xs: &[f64]) -> f64 {
        if xs.is_empty() {
            return f64::NAN;
        }
        let mut sorted = xs.to_vec();
        sorted.sort_by(f64::total_cmp);
        match *self {
            Self::Mean => stats::mean(xs),
            Self::Quantile(p) => stats::percentile(&sorted, p),
            Self::Cvar(alpha) => {
                let k = sorted.len();
                let at = ((alpha * k as f64).ceil() as usize).clamp(1, k) - 1;
                let c = sorted[at];
                c + sorted.iter().map(|x| (x - c).max(0.0)).sum::<f64>()
                    / ((1.0 - alpha) * k as f64)
            }
        }
    }
}

impl std::fmt::Display for Statistic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Mean => f.write_str("mean"),
            Self::Quantile(p) => write!(f, "quantile:{p}"),
            Self::Cvar(a) => write!(f, "cvar:{a}"),
        }
    }
}

/// How a candidate fared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every case completed and every constraint holds.
    Feasible,
    /// Every case completed; a constraint does not hold.
    Infeasible,
    /// A case diverged (or was stopped by a safety limit).
    Diverged,
    /// The scenario rejects the gains (or a measure is undefined).
    Invalid,
}

impl Status {
    /// The word used in files.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Feasible => "feasible",
            Self::Infeasible => "infeasible",
            Self::Diverged => "diverged",
            Self::Invalid => "invalid",
        }
    }

    /// Reads the word back.
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        [
            Self::Feasible,
            Self::Infeasible,
            Self::Diverged,
            Self::Invalid,
        ]
        .into_iter()
        .find(|x| x.as_str() == s)
    }
}

/// One run of a candidate on one case.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseResult {
    /// The gains are rejected, or a measure is undefined.
    Invalid(String),
    /// The run happened.
    Ran {
        /// Whether it completed.
        completed: bool,
        /// When it ended [s].
        end_time: f64,
        /// The objective of this case.
        objective: f64,
        /// Each constraint's quantity on this case.
        constraints: Vec<f64>,
    },
}

/// What a candidate scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Feasible or why not.
    pub status: Status,
    /// The objective's statistic over the cases (NaN unless every case completed).
    pub objective: f64,
    /// Each constraint's worst value over the completed cases.
    pub constraints: Vec<f64>,
    /// Sum of the relative violations.
    pub violation: f64,
    /// Cases that diverged.
    pub diverged: usize,
    /// What the optimizer minimises (see the module doc).
    pub cost: f64,
    /// Why a candidate is invalid (empty otherwise).
    pub note: String,
}

/// One controller's tuning problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The controller's name.
    pub name: String,
    /// The tuned gains.
    pub params: Vec<Param>,
    /// What is minimised.
    pub objective: Expr,
    /// What must hold.
    pub constraints: Vec<Constraint>,
    /// Over the cases.
    pub statistic: Statistic,
    cases: Vec<Table>,
    origin: String,
    base: Option<PathBuf>,
    ideal: bool,
    dof: usize,
    duration: f64,
}

impl Problem {
    /// The problem of controller `index` over `cases` (expanded scenario tables, e.g.
    /// [`crate::study::Study::trial_table`]); each case keeps only that controller.
    /// `ideal` runs each case on its idealised rig.
    #[allow(clippy::too_many_arguments)]
    #[must_use]
    pub fn new(
        cases: Vec<Table>,
        index: usize,
        name: &str,
        params: Vec<Param>,
        objective: Expr,
        constraints: Vec<Constraint>,
        statistic: Statistic,
        origin: &str,
        base: Option<&Path>,
        ideal: bool,
        dof: usize,
        duration: f64,
    ) -> Self {
        let cases = cases
            .into_iter()
            .map(|mut t| {
                if let Some(Value::Array(cs)) = t.get_mut("controller") {
                    let one = cs.swap_remove(index);
                    *cs = vec![one];
                }
                t.remove("study");
                t.remove("tune");
                t
            })
            .collect();
        Self {
            name: name.to_owned(),
            params,
            objective,
            constraints,
            statistic,
            cases,
            origin: origin.to_owned(),
            base: base.map(Path::to_path_buf),
            ideal,
            dof,
            duration,
        }
    }

    /// Joints of the robot.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of cases (1 nominal, K robust).
    #[must_use]
    pub fn cases(&self) -> usize {
        self.cases.len()
    }

    /// The gains at unit coordinates `u`.
    #[must_use]
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(u)
            .map(|(p, x)| p.value(*x))
            .collect()
    }

    /// Case `case`'s scenario with the gains `values` (one controller).
    ///
    /// # Errors
    /// The scenario's error when it rejects the gains.
    pub fn scenario(&self, values: &[f64], case: usize) -> Result<Scenario, ScenarioError> {
        let mut t = self.cases[case].clone();
        for (p, v) in self.params.iter().zip(values) {
            apply::update(&mut t, &p.path(0), self.dof, &mut |_| Ok(Value::Float(*v))).map_err(
                |message| ScenarioError::Schema {
                    origin: self.origin.clone(),
                    key: format!("controller.{}", p.key),
                    message,
                },
            )?;
        }
        let s = Scenario::from_table(t, &self.origin, self.base.as_deref())?;
        Ok(if self.ideal { s.idealised() } else { s })
    }

    /// One closed-loop run of the gains `values` on case `case`.
    #[must_use]
    pub fn run_case(&self, values: &[f64], case: usize) -> CaseResult {
        let s = match self.scenario(values, case) {
            Ok(s) => s,
            Err(e) => return CaseResult::Invalid(e.to_string()),
        };
        let mut sim = s.simulation();
        let mut controller = s.controllers[0]
            .build()
            .expect("validated with the scenario");
        let outcome = sim
            .run(controller.as_mut())
            .expect("controllers are built for the scenario's robot");
        let m = metrics::from_log(sim.log(), s.sim.period, &s.command_limits(), &s.metrics);
        let objective = self.objective.value(&m, self.duration);
        let end_time = sim.log().time().last().copied().unwrap_or(0.0);
        if outcome.is_completed() && objective.is_nan() {
            return CaseResult::Invalid(format!(
                "the objective {} is undefined (is the metrics window empty?)",
                self.objective
            ));
        }
        CaseResult::Ran {
            completed: outcome.is_completed(),
            end_time,
            objective,
            constraints: self
                .constraints
                .iter()
                .map(|c| c.expr.value(&m, self.duration))
                .collect(),
        }
    }

    /// Combines the cases of one candidate (see the module doc).
    #[must_use]
    pub fn combine(&self, results: &[CaseResult]) -> Evaluation {
        let nc = self.constraints.len();
        if let Some(note) = results.iter().find_map(|r| match r {
            CaseResult::Invalid(n) => Some(n.clone()),
            CaseResult::Ran { .. } => None,
        }) {
            return Evaluation {
                status: Status::Invalid,
                objective: f64::NAN,
                constraints: vec![f64::NAN; nc],
                violation: f64::INFINITY,
                diverged: 0,
                cost: INVALID,
                note: note.replace([',', '\n', '"'], ";"),
            };
        }
        let mut objectives = Vec::with_capacity(results.len());
        let mut worst = vec![f64::NAN; nc];
        let mut diverged = 0;
        let mut lost = 0.0;
        for r in results {
            let CaseResult::Ran {
                completed,
                end_time,
                objective,
                constraints,
            } = r
            else {
                unreachable!("invalid cases handled above");
            };
            if !completed {
                diverged += 1;
                lost += (1.0 - end_time / self.duration).clamp(0.0, 1.0);
                continue;
            }
            objectives.push(*objective);
            for (c, (w, v)) in self
                .constraints
                .iter()
                .zip(worst.iter_mut().zip(constraints))
            {
                let worse = match c.sense {
                    Sense::AtMost => w.is_nan() || v > w,
                    Sense::AtLeast => w.is_nan() || v < w,
                };
                if worse {
                    *w = *v;
                }
            }
        }
        let violation: f64 = self
            .constraints
            .iter()
            .zip(&worst)
            .map(|(c, v)| if v.is_nan() { 0.0 } else { c.violation(*v) })
            .sum::<f64>()
            + 0.0; // an empty sum is -0.0
        if diverged > 0 {
            return Evaluation {
                status: Status::Diverged,
                objective: f64::NAN,
                constraints: worst,
                violation,
                diverged,
                cost: DIVERGED * (1.0 + lost / results.len() as f64),
                note: String::new(),
            };
        }
        let objective = self.statistic.apply(&objectives);
        let (status, cost) = if violation > 0.0 {
            (Status::Infeasible, INFEASIBLE * (1.0 + violation.min(1e50)))
        } else {
            (Status::Feasible, objective)
        };
        Evaluation {
            status,
            objective,
            constraints: worst,
            violation,
            diverged: 0,
            cost,
            note: String::new(),
        }
    }

    /// Evaluates candidates (gains) in parallel on `pool`: every (candidate, case) run is one
    /// task. The result is in candidate order and does not depend on the thread count.
    #[must_use]
    pub fn evaluate_many(
        &self,
        candidates: &[Vec<f64>],
        pool: &rayon::ThreadPool,
    ) -> Vec<Evaluation> {
        let k = self.cases();
        let runs: Vec<CaseResult> = pool.install(|| {
            (0..candidates.len() * k)
                .into_par_iter()
                .map(|i| self.run_case(&candidates[i / k], i % k))
                .collect()
        });
        runs.chunks(k).map(|r| self.combine(r)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_match_hand_values() {
        let xs = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(Statistic::Mean.apply(&xs), 2.5);
        // Type 7: h = 3 * 0.5 = 1.5 between 2 and 3.
        assert_eq!(Statistic::Quantile(0.5).apply(&xs), 2.5);
        // CVaR 0.5 of four equally likely values: the mean of the worst two.
        assert_eq!(Statistic::Cvar(0.5).apply(&xs), 3.5);
        // CVaR 0.6: c = x_(3) = 3, 3 + (4 - 3) / (0.4 * 4) = 3.625 (a fractional tail atom).
        assert!((Statistic::Cvar(0.6).apply(&xs) - 3.625).abs() < 1e-12);
        assert!(Statistic::parse("cvar:1").is_err());
        assert!(Statistic::parse("median").is_err());
        assert_eq!(
            Statistic::parse("quantile:0.9"),
            Ok(Statistic::Quantile(0.9))
        );
    }
}
