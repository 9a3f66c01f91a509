//! What a tune reports: `tune.json` and `tune.md` (gains, objective and constraints per
//! controller, against the scenario's own gains), and the tuned scenario, `tuned.toml`: the
//! scenario's own text with the tuned gains written in place (comments and layout kept) and
//! a comment above each tuned controller saying how its gains were found.

use std::fmt::Write as _;

use fuzzytrack::tune::search::Record;
use fuzzytrack::tune::{Evaluation, Problem, Status};
use serde::Serialize;

/// One tuned gain.
#[derive(Serialize)]
pub struct GainInfo {
    /// `kp_1`.
    pub name: String,
    /// The search range.
    pub low: f64,
    /// The search range.
    pub high: f64,
    /// `log` or `linear`.
    pub scale: &'static str,
    /// The scenario's value.
    pub start: f64,
    /// The tuned value.
    pub tuned: f64,
    /// Within 1 % of the range (in search coordinates) of an end: widen the range.
    pub at_bound: bool,
}

/// A scored set of gains.
#[derive(Serialize)]
pub struct Score {
    /// `feasible`, `infeasible`, `diverged` or `invalid`.
    pub status: &'static str,
    /// The objective (its statistic over the cases).
    pub objective: f64,
    /// Each constraint's worst value over the cases.
    pub constraints: Vec<f64>,
    /// Sum of the relative constraint violations.
    pub violation: f64,
    /// Cases that diverged.
    pub diverged_cases: usize,
}

impl Score {
    /// From an evaluation.
    pub fn new(e: &Evaluation) -> Self {
        Self {
            status: e.status.as_str(),
            objective: e.objective,
            constraints: e.constraints.clone(),
            violation: e.violation,
            diverged_cases: e.diverged,
        }
    }
}

/// One controller's tune.
#[derive(Serialize)]
pub struct ControllerTune {
    /// Name.
    pub name: String,
    /// Evaluations made (the budget).
    pub evaluations: usize,
    /// Closed-loop runs made (evaluations times cases).
    pub runs: usize,
    /// Evaluations per status.
    pub feasible: usize,
    /// ...
    pub infeasible: usize,
    /// ...
    pub diverged: usize,
    /// ...
    pub invalid: usize,
    /// Index (0-based) of the evaluation kept.
    pub best_evaluation: usize,
    /// Whether a feasible set of gains was found.
    pub found_feasible: bool,
    /// The gains.
    pub gains: Vec<GainInfo>,
    /// The scenario's gains, scored the same way (one extra evaluation, not in the budget).
    pub scenario_gains: Score,
    /// The tuned gains.
    pub tuned: Score,
}

/// `tune.json`.
#[derive(Serialize)]
pub struct TuneSummary {
    /// `fuzzytrack`.
    pub program: &'static str,
    /// Version.
    pub version: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// Where it came from.
    pub origin: String,
    /// `twin` or `ideal`.
    pub plant: &'static str,
    /// The objective.
    pub objective: String,
    /// The statistic over the cases.
    pub statistic: String,
    /// The cases: `nominal` or the study trials.
    pub cases: String,
    /// Cases per evaluation.
    pub cases_per_evaluation: usize,
    /// The constraints.
    pub constraints: Vec<String>,
    /// Evaluations per controller.
    pub budget: usize,
    /// The optimizer.
    pub optimizer: String,
    /// Its seed.
    pub seed: u64,
    /// Per controller.
    pub controllers: Vec<ControllerTune>,
}

/// One controller's part of the summary.
pub fn controller(
    p: &Problem,
    records: &[Record],
    best: &Record,
    scenario: &Evaluation,
) -> ControllerTune {
    let count = |s: Status| records.iter().filter(|r| r.eval.status == s).count();
    ControllerTune {
        name: p.name.clone(),
        evaluations: records.len(),
        runs: records.len() * p.cases(),
        feasible: count(Status::Feasible),
        infeasible: count(Status::Infeasible),
        diverged: count(Status::Diverged),
        invalid: count(Status::Invalid),
        best_evaluation: best.index,
        found_feasible: best.eval.status == Status::Feasible,
        gains: p
            .params
            .iter()
            .zip(&best.values)
            .zip(&best.unit)
            .map(|((q, v), u)| GainInfo {
                name: q.label(),
                low: q.low,
                high: q.high,
                scale: q.scale.as_str(),
                start: q.start,
                tuned: *v,
                at_bound: !(0.01..=0.99).contains(u),
            })
            .collect(),
        scenario_gains: Score::new(scenario),
        tuned: Score::new(&best.eval),
    }
}

fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    format!("{x:.4e}")
}

fn gain(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

impl TuneSummary {
    /// `tune.md`.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Tune: {} ({})\n", self.scenario, self.plant);
        let _ = writeln!(
            s,
            "Objective `{}`{}, minimised with {} evaluations per controller ({}, seed {}); {}.",
            self.objective,
            if self.cases_per_evaluation > 1 {
                format!(" ({} over {})", self.statistic, self.cases)
            } else {
                String::new()
            },
            self.budget,
            self.optimizer,
            self.seed,
            if self.constraints.is_empty() {
                "no constraints beyond completing the run".to_owned()
            } else {
                format!(
                    "constraints {} and completing every run",
                    self.constraints
                        .iter()
                        .map(|c| format!("`{c}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
        let _ = writeln!(
            s,
            "\n| controller | objective, scenario's gains | objective, tuned | status | evaluations (feasible / infeasible / diverged / invalid) | runs |\n|---|---|---|---|---|---|"
        );
        for c in &self.controllers {
            let _ = writeln!(
                s,
                "| {} | {} ({}) | {} | {} | {} ({} / {} / {} / {}) | {} |",
                c.name,
                sig(c.scenario_gains.objective),
                c.scenario_gains.status,
                sig(c.tuned.objective),
                if c.found_feasible {
                    "feasible".to_owned()
                } else {
                    format!(
                        "**no feasible gains found** (best: {}, violation {:.3})",
                        c.tuned.status, c.tuned.violation
                    )
                },
                c.evaluations,
                c.feasible,
                c.infeasible,
                c.diverged,
                c.invalid,
                c.runs
            );
        }
        if !self.constraints.is_empty() {
            let _ = writeln!(
                s,
                "\nConstraints at the tuned gains (worst case over the cases):\n\n| controller | {} |\n|---|{}",
                self.constraints.join(" | "),
                "---|".repeat(self.constraints.len())
            );
            for c in &self.controllers {
                let vals: Vec<String> = c.tuned.constraints.iter().map(|v| sig(*v)).collect();
                let _ = writeln!(s, "| {} | {} |", c.name, vals.join(" | "));
            }
        }
        let _ = writeln!(
            s,
            "\n## Gains\n\n| controller | gain | scenario | tuned | search range | |\n|---|---|---|---|---|---|"
        );
        for c in &self.controllers {
            for g in &c.gains {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} .. {} ({}) | {} |",
                    c.name,
                    g.name,
                    gain(g.start),
                    gain(g.tuned),
                    gain(g.low),
                    gain(g.high),
                    g.scale,
                    if g.at_bound { "at a bound" } else { "" }
                );
            }
        }
        s
    }
}

/// A number as TOML writes it back exactly.
fn toml_number(x: f64) -> toml_edit::Value {
    toml_edit::Value::from(x)
}

/// The tuned scenario: `source` with each tuned controller's gains replaced (per joint) and a
/// comment above it. `tuned` lists (controller index, problem, kept record, comment lines).
/// Falls back to the expanded table, without the file's comments, if the file does not hold
/// its controllers as `[[controller]]` tables.
pub fn tuned_toml(
    source: &str,
    header: &str,
    tuned: &[(usize, &Problem, &Record, Vec<String>)],
) -> String {
    let mut doc: toml_edit::DocumentMut = match source.parse() {
        Ok(d) => d,
        Err(_) => return source.to_owned(),
    };
    let Some(controllers) = doc
        .get_mut("controller")
        .and_then(toml_edit::Item::as_array_of_tables_mut)
    else {
        return source.to_owned();
    };
    for (index, problem, record, comment) in tuned {
        let Some(t) = controllers.get_mut(*index) else {
            continue;
        };
        for key in problem
            .params
            .iter()
            .map(|q| q.key.as_str())
            .collect::<std::collections::BTreeSet<_>>()
        {
            // Per joint: the tuned value, or the scenario's for a joint left fixed.
            let old = t.get(key).and_then(toml_edit::Item::as_value).cloned();
            let dof = problem_dof(problem, old.as_ref());
            let mut values: Vec<f64> = (0..dof)
                .map(|j| match &old {
                    Some(toml_edit::Value::Array(a)) => a
                        .get(j)
                        .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                        .unwrap_or(f64::NAN),
                    Some(v) => v
                        .as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .unwrap_or(f64::NAN),
                    None => f64::NAN,
                })
                .collect();
            for (q, v) in problem.params.iter().zip(&record.values) {
                if q.key == key && q.joint < values.len() {
                    values[q.joint] = *v;
                }
            }
            let mut arr = toml_edit::Array::new();
            for v in values {
                arr.push(toml_number(v));
            }
            let mut value = toml_edit::Value::Array(arr);
            if let Some(o) = &old {
                *value.decor_mut() = o.decor().clone();
            }
            t.insert(key, toml_edit::Item::Value(value));
        }
        let prefix = t
            .decor()
            .prefix()
            .and_then(|p| p.as_str())
            .unwrap_or("")
            .to_owned();
        let mut lines = String::new();
        for l in comment {
            let _ = writeln!(lines, "# {l}");
        }
        t.decor_mut().set_prefix(format!("{prefix}{lines}"));
    }
    let mut out = String::new();
    for l in header.lines() {
        let _ = writeln!(out, "# {l}");
    }
    out.push_str(&doc.to_string());
    out
}

fn problem_dof(p: &Problem, old: Option<&toml_edit::Value>) -> usize {
    let from_params = p.params.iter().map(|q| q.joint + 1).max().unwrap_or(1);
    let from_old = match old {
        Some(toml_edit::Value::Array(a)) => a.len(),
        _ => 0,
    };
    from_params.max(from_old).max(p.dof())
}
