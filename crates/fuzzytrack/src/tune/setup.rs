//! From a scenario and the command's options to one [`Problem`] per controller to tune:
//! objective, constraints, search box and cases, every setting checked before anything runs.

use std::path::Path;

use toml::Table;

use super::TuneError;
use super::evaluate::{Problem, Statistic};
use super::measure::{Constraint, Expr};
use super::spec::{self, TuneSection};
use crate::scenario::{Scenario, expand};
use crate::study::{Study, StudyError, StudyOptions};

/// The default objective: the paper's RMS error (eq. 29), summed over the joints.
pub const DEFAULT_OBJECTIVE: &str = "sum(error.rms_rad)";

/// What to tune and how.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// Controller names to tune (case-insensitive); empty: every controller.
    pub controllers: Vec<String>,
    /// The objective (default: `[tune] objective`, else [`DEFAULT_OBJECTIVE`]).
    pub objective: Option<String>,
    /// Constraints (default: `[tune] constraints`); given, they replace the scenario's.
    pub constraints: Option<Vec<String>>,
    /// `--bounds` overrides, applied after the scenario's `[[tune.param]]`.
    pub bounds: Vec<String>,
    /// Statistic over the cases.
    pub statistic: Statistic,
    /// Run on the idealised rig.
    pub ideal: bool,
    /// Default range in decades either side of each gain (default: `[tune] span_decades`,
    /// else 2).
    pub span_decades: Option<f64>,
}

/// A study whose first `trials` trials are the cases of a robust tune.
#[derive(Debug, Clone)]
pub struct Cases {
    /// The study (the scenario with the study's `[study]` section).
    pub study: Study,
    /// Trials per candidate.
    pub trials: usize,
}

fn spec_err(key: &str, message: impl Into<String>) -> TuneError {
    TuneError::Spec {
        key: key.to_owned(),
        message: message.into(),
    }
}

/// The study of a robust tune: `study_source`'s `[study]` section applied to `scenario`
/// (they may be the same file), with `trials` trials and the study's seed (or `seed`).
///
/// # Errors
/// [`TuneError::Spec`] naming the key: no `[study]`, no trials, or a study that does not
/// apply to the scenario.
pub fn robust_cases(
    scenario: &Scenario,
    base: Option<&Path>,
    study_source: &Scenario,
    trials: Option<usize>,
    seed: Option<u64>,
) -> Result<Cases, TuneError> {
    let Some(raw) = &study_source.study else {
        return Err(spec_err(
            "--robust",
            format!(
                "{}: has no [study] section (see scenarios/robustness.toml)",
                study_source.origin
            ),
        ));
    };
    let mut table: Table = scenario
        .source
        .parse()
        .map_err(|e| spec_err("scenario", format!("{e}")))?;
    table.insert("study".into(), toml::Value::Table(raw.clone()));
    let text = toml::to_string(&table).map_err(|e| spec_err("scenario", e.to_string()))?;
    let combined = Scenario::from_toml_in(&text, &scenario.origin, base)
        .map_err(|e| spec_err("scenario", e.to_string()))?;
    let study =
        Study::new(&combined, base, StudyOptions { trials, seed }).map_err(|e| match e {
            StudyError::Spec { key, message } => spec_err(
                &key,
                format!("{message} (the study of {})", study_source.origin),
            ),
            other => spec_err("--robust", other.to_string()),
        })?;
    study
        .check_supports()
        .map_err(|e| spec_err("--robust", e.to_string()))?;
    let trials = study.trials;
    if trials == 0 {
        return Err(spec_err("study.trials", "must be at least 1"));
    }
    Ok(Cases { study, trials })
}

/// One problem per controller to tune, in scenario order.
///
/// # Errors
/// [`TuneError::Spec`] naming the key or option: unknown controller, objective or
/// constraint, bad bounds, a gain with no default range, gains the scenario rejects at a
/// corner of the box.
pub fn problems(
    scenario: &Scenario,
    base: Option<&Path>,
    options: &TuneOptions,
    cases: Option<&Cases>,
) -> Result<Vec<Problem>, TuneError> {
    let mut section = TuneSection::parse(scenario.tune.as_ref())?;
    if let Some(span) = options.span_decades {
        if !(span.is_finite() && span > 0.0) {
            return Err(spec_err(
                "--span",
                format!("{span}: must be a positive number of decades"),
            ));
        }
        section.span_decades = span;
    }
    let dof = scenario.rig.dof();
    let objective_text = options
        .objective
        .clone()
        .or_else(|| section.objective.clone())
        .unwrap_or_else(|| DEFAULT_OBJECTIVE.to_owned());
    let objective = Expr::parse(&objective_text)
        .and_then(|e| e.check_joints(dof).map(|()| e))
        .map_err(|m| spec_err("--objective", m))?;
    let constraint_texts = options
        .constraints
        .clone()
        .unwrap_or_else(|| section.constraints.clone());
    let constraints = constraint_texts
        .iter()
        .map(|c| {
            Constraint::parse(c)
                .and_then(|k| k.expr.check_joints(dof).map(|()| k))
                .map_err(|m| spec_err(&format!("--constraint \"{c}\""), m))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut overrides = section.params.clone();
    for b in &options.bounds {
        overrides.push(spec::parse_bounds_option(b)?);
    }
    let nominal = expand(&scenario.source, &scenario.origin, base)
        .map_err(|e| spec_err("scenario", e.to_string()))?;
    let kinds: Vec<(String, String)> = scenario
        .controllers
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let kind = nominal
                .get("controller")
                .and_then(|cs| cs.get(i))
                .and_then(|c| c.get("kind"))
                .and_then(toml::Value::as_str)
                .unwrap_or("")
                .to_owned();
            (c.name.clone(), kind)
        })
        .collect();
    spec::check_overrides(&overrides, &kinds, dof)?;
    let chosen: Vec<usize> = if options.controllers.is_empty() {
        (0..kinds.len()).collect()
    } else {
        options
            .controllers
            .iter()
            .map(|n| {
                kinds
                    .iter()
                    .position(|(k, _)| k.eq_ignore_ascii_case(n))
                    .ok_or_else(|| {
                        let names: Vec<&str> = kinds.iter().map(|(n, _)| n.as_str()).collect();
                        spec_err(
                            "--controller",
                            format!("no controller \"{n}\" (controllers: {})", names.join(", ")),
                        )
                    })
            })
            .collect::<Result<_, _>>()?
    };
    let tables: Vec<Table> = match cases {
        Some(c) => (0..c.trials)
            .map(|k| {
                c.study
                    .trial_table(k)
                    .map(|(_, t)| t)
                    .map_err(|e| spec_err("--robust", e.to_string()))
            })
            .collect::<Result<_, _>>()?,
        None => vec![nominal.clone()],
    };
    let mut out = Vec::with_capacity(chosen.len());
    for index in chosen {
        let (name, kind) = &kinds[index];
        if spec::tunable(kind).is_empty() {
            return Err(spec_err(
                &format!("controller[{index}]"),
                format!("{name} is of kind \"{kind}\", which has no tunable gains"),
            ));
        }
        let params = spec::space(&nominal, index, name, dof, &section, &overrides)?;
        let problem = Problem::new(
            tables.clone(),
            index,
            name,
            params,
            objective.clone(),
            constraints.clone(),
            options.statistic,
            &scenario.origin,
            base,
            options.ideal,
            dof,
            scenario.sim.duration,
        );
        check_corners(&problem)?;
        out.push(problem);
    }
    Ok(out)
}

/// Builds case 0 at each end of each gain's range (the others at the start): a range the
/// scenario cannot take is an error up front, naming the gain.
fn check_corners(p: &Problem) -> Result<(), TuneError> {
    let start: Vec<f64> = p.params.iter().map(|q| q.start).collect();
    for (i, q) in p.params.iter().enumerate() {
        for end in [q.low, q.high] {
            let mut v = start.clone();
            v[i] = end;
            if let Err(e) = p.scenario(&v, 0) {
                return Err(spec_err(
                    &format!("{}.{}", p.name, q.label()),
                    format!(
                        "the range {}..{} cannot be searched: at {end} the scenario is invalid: {e}",
                        q.low, q.high
                    ),
                ));
            }
        }
    }
    Ok(())
}
