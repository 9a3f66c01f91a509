//! `[study]`, `[study.param]`, `[tune]` and `[tune.param]` in the key table (`fuzzytrack
//! scenario keys study`). Their parsers read the raw tables by hand (`fuzzytrack::study::spec`,
//! `fuzzytrack::tune::spec`); the units and defaults here are theirs. The checker reads the
//! plain keys of `[study]` and `[tune]`; each `[[study.param]]` and `[[tune.param]]` table is
//! checked by its parser, which names the key path.

use toml::{Table, Value};

use super::check::Problem;
use super::keys::{self, Key, Kind, Section, Ty, opt, req};
use crate::study::apply::{self, render};
use crate::study::spec::parse_param;
use crate::study::{Apply, ParamSpec, StudySpec};
use crate::tune::spec::{TuneSection, override_problems};

/// A scenario file as the study and tune parameters see it.
#[derive(Debug, Clone, Copy)]
pub struct Expanded<'a> {
    /// The table with `rig` and `trajectory` expanded to one table per joint.
    pub table: &'a Table,
    /// The controllers' names and kinds, in file order.
    pub controllers: &'a [(String, String)],
    /// The robot's joint count.
    pub dof: usize,
}

/// Every problem of the `[study]` and `[tune]` sections of the file `raw` (as written) that
/// the key table cannot see: the rules of their parsers, each `[[study.param]]` key path
/// against the keys of the scenario, each `[[tune.param]]` against its controllers, gains
/// and joints. `known`: the keys of the problems already found (a table or key the key table
/// found wrong is not reported again by its parser). `scenario`: the file's expanded table,
/// its controllers (name, kind) and its joint count, when they can be built.
#[must_use]
pub fn problems(raw: &Table, known: &[String], scenario: Option<Expanded<'_>>) -> Vec<Problem> {
    let mut out = Vec::new();
    if let Some(Value::Table(study)) = raw.get("study") {
        if let Err(es) = StudySpec::parse_all(study) {
            out.extend(es.into_iter().map(|e| match e {
                crate::study::StudyError::Spec { key, message } => problem(key, message),
                e => Problem::new("study", e.to_string()),
            }));
        }
        // The key paths of every parameter that can be read, whatever else is wrong.
        if let Some(Expanded { table, dof, .. }) = scenario
            && let Some(Value::Array(params)) = study.get("param")
        {
            for (i, p) in params.iter().enumerate() {
                if let Some(Ok(p)) = p
                    .as_table()
                    .map(|p| parse_param(p, &format!("study.param[{i}]")))
                {
                    out.extend(paths(i, &p, table, dof));
                }
            }
        }
    }
    if let Some(Value::Table(tune)) = raw.get("tune") {
        let (section, es) = TuneSection::read(Some(tune));
        out.extend(es.into_iter().map(|e| problem(e.key, e.message)));
        if let Some(Expanded {
            controllers, dof, ..
        }) = scenario
        {
            out.extend(
                override_problems(&section.params, controllers, dof)
                    .into_iter()
                    .map(|e| problem(e.key, e.message)),
            );
        }
    }
    let known: Vec<&str> = known.iter().map(|k| scope(k)).collect();
    out.retain(|p| !known.contains(&scope(&p.key)));
    out
}

/// What a problem at `key` is about: its `[[study.param]]` or `[[tune.param]]` table, or the
/// key itself.
fn scope(key: &str) -> &str {
    for table in ["study.param[", "tune.param["] {
        if let Some(rest) = key.strip_prefix(table)
            && let Some(end) = rest.find(']')
        {
            return &key[..table.len() + end + 1];
        }
    }
    key
}

/// A parser's message as a problem: `VALUE: rule` as a broken rule, else as it is.
fn problem(key: String, message: String) -> Problem {
    match message.split_once(": ") {
        Some((value, rule))
            if value.parse::<f64>().is_ok()
                || (value.len() > 1 && value.starts_with('"') && value.ends_with('"')) =>
        {
            Problem::rule(key, value, rule)
        }
        _ => Problem::new(key, message),
    }
}

/// Every key path of `p` (`[[study.param]]` number `i`) that names no key of the scenario
/// `table` (expanded) or no joint of its `dof`, or (to scale or offset) no number: the path
/// is applied to a copy of the table, keeping its value.
fn paths(i: usize, p: &ParamSpec, table: &Table, dof: usize) -> Vec<Problem> {
    let mut out = Vec::new();
    {
        for (j, path) in p.paths.iter().enumerate() {
            let key = if p.paths.len() > 1 {
                format!("study.param[{i}].key[{j}]")
            } else {
                format!("study.param[{i}].key")
            };
            let written = format!("\"{path}\"");
            let targets = path.targets(table);
            if targets.is_empty() {
                out.push(Problem::rule(key, written, "names no joint"));
                continue;
            }
            let wrong = targets.iter().find_map(|target| {
                if keys::find(table, &render(target)).is_none() {
                    return Some(
                        "names no key of the scenario (`fuzzytrack scenario keys` lists them)"
                            .to_owned(),
                    );
                }
                let mut copy = table.clone();
                let mut keep = |old: Option<&Value>| -> Result<Value, String> {
                    match (old, p.apply) {
                        (Some(v), Apply::Set) => Ok(v.clone()),
                        (None, Apply::Set) => Ok(Value::Float(1.0)),
                        (None, _) => Err(
                            "has no nominal value to scale or offset (set it in the scenario)"
                                .into(),
                        ),
                        (Some(v), _) => apply::as_number(v)
                            .map(|_| v.clone())
                            .ok_or_else(|| format!("holds {}, not a number", v.type_str())),
                    }
                };
                apply::update(&mut copy, target, dof, &mut keep)
                    .err()
                    .map(|m| {
                        // The path as written is said already.
                        m.strip_prefix(&format!("{path}: "))
                            .map_or_else(|| m.clone(), str::to_owned)
                    })
            });
            if let Some(m) = wrong {
                out.push(Problem::rule(key, written, m));
            }
        }
    }
    out
}

/// `[study]` in the key table.
#[rustfmt::skip]
pub const STUDY_KEYS: Section = Section {
    id: "study",
    path: "study",
    doc: "a robustness study over this scenario (`fuzzytrack sweep`; a plain run ignores it)",
    keys: &[
        req("seed", Ty::Int, "", "master seed of every draw, so that the study can be repeated"),
        opt("trials", Ty::Int, "", "none (give --trials)", "trial count for random and lhs (--trials overrides; not for grid)"),
        opt("sampling", Ty::Choice(&["random", "lhs", "grid"]), "", "\"random\"", "how trials are drawn (grid: one parameter point at a time)"),
        opt("repeats", Ty::Int, "", "1", "grid only: trials per grid point (noise realisations)"),
        opt("noise", Ty::Choice(&["per_trial", "fixed"]), "", "\"per_trial\"", "sensor-noise seed: drawn per trial, or sim.seed"),
        opt("controller_model", Ty::Choice(&["nominal", "truth"]), "", "\"nominal\"", "what model = \"robot\" controllers see: the nominal or the perturbed robot"),
        opt("failure_rms_deg", Ty::Num, "deg", "none", "a run whose RMS error exceeds this on any joint fails"),
        opt("failure_max_deg", Ty::Num, "deg", "none", "a run whose maximum error exceeds this on any joint fails"),
        opt("bootstrap", Ty::Int, "", "2000", "bootstrap resamples of the confidence intervals (at least 100)"),
        req("param", Ty::Table("study.param"), "", "the uncertain parameters, one [[study.param]] table each (keys: [study.param])"),
    ],
    tag: None,
};

#[rustfmt::skip]
const PARAM_LOW: Key = opt("low", Ty::Num, "the key's unit", "none (not truncated)", "lower end of the support");
#[rustfmt::skip]
const PARAM_HIGH: Key = opt("high", Ty::Num, "the key's unit", "none (not truncated)", "upper end of the support");

/// The keys of each `dist` of a `[[study.param]]`.
#[rustfmt::skip]
const STUDY_DISTS: &[Kind] = &[
    (
        "uniform",
        &[
            req("low", Ty::Num, "the key's unit", "lower end"),
            req("high", Ty::Num, "the key's unit", "upper end"),
        ],
    ),
    (
        "normal",
        &[
            req("mean", Ty::Num, "the key's unit", "mean"),
            req("sd", Ty::Num, "the key's unit", "standard deviation"),
            PARAM_LOW,
            PARAM_HIGH,
        ],
    ),
    (
        "lognormal",
        &[
            req("median", Ty::Num, "the key's unit", "median"),
            req("sigma", Ty::Num, "", "standard deviation of the log"),
            opt("low", Ty::Num, "the key's unit", "0", "lower end of the support"),
            PARAM_HIGH,
        ],
    ),
    (
        "choice",
        &[
            req("values", Ty::Any, "", "a list of any TOML values (numbers, strings, tables), equally likely"),
            opt("labels", Ty::Strings, "", "the values", "one column label per value"),
        ],
    ),
    (
        "grid",
        &[
            opt("values", Ty::Numbers, "the key's unit", "none (low, high, steps)", "the points, or instead:"),
            opt("low", Ty::Num, "the key's unit", "none", "first point"),
            opt("high", Ty::Num, "the key's unit", "none", "last point"),
            opt("steps", Ty::Int, "", "2", "evenly spaced points from low to high (both ends included)"),
        ],
    ),
];

/// `[[study.param]]` in the key table.
#[rustfmt::skip]
pub const STUDY_PARAM_KEYS: Section = Section {
    id: "study.param",
    path: "study.param",
    doc: "one uncertain parameter ([[study.param]], one table each); values in the key's unit, \
          or a factor (apply = \"scale\") or an offset (apply = \"add\")",
    keys: &[
        req("key", Ty::KeyPaths, "", "key path, e.g. \"rig.all.friction.coulomb\" (or a list of them, each gets the same draw)"),
        opt("apply", Ty::Choice(&["set", "scale", "add"]), "", "\"set\"", "the draw replaces the value, scales it or is added to it"),
        opt("name", Ty::Str, "", "the key", "column name in the results"),
    ],
    tag: Some(("dist", STUDY_DISTS)),
};

/// `[tune]` in the key table.
#[rustfmt::skip]
pub const TUNE_KEYS: Section = Section {
    id: "tune",
    path: "tune",
    doc: "gain-tuning settings (`fuzzytrack tune`; a plain run ignores it)",
    keys: &[
        opt("span_decades", Ty::Num, "decades", "2.0", "default range of every tuned gain g: [g / 10^span, g * 10^span], on a log scale"),
        opt("objective", Ty::Str, "", "none (--objective)", "default of --objective, e.g. \"sum(rms)\""),
        opt("constraints", Ty::Strings, "", "[]", "default of --constraint, e.g. [\"max(tv) <= 200\"]"),
        opt("param", Ty::Table("tune.param"), "", "none (the default ranges)", "range overrides, one [[tune.param]] table each (keys: [tune.param])"),
    ],
    tag: None,
};

/// `[[tune.param]]` in the key table.
#[rustfmt::skip]
pub const TUNE_PARAM_KEYS: Section = Section {
    id: "tune.param",
    path: "tune.param",
    doc: "the range of one tuned gain ([[tune.param]], one table each; give controller or kind)",
    keys: &[
        opt("controller", Ty::Str, "", "none (give kind)", "a controller's name"),
        opt("kind", Ty::Str, "", "none (give controller)", "every controller of this kind, e.g. \"pd\""),
        req("key", Ty::Str, "", "a tunable gain of that kind; \"kp[2]\" for joint 2 only (1-based)"),
        opt("low", Ty::Num, "the gain's unit", "none (required unless fixed)", "lower end of the range"),
        opt("high", Ty::Num, "the gain's unit", "none (required unless fixed)", "upper end of the range"),
        opt("scale", Ty::Choice(&["log", "linear"]), "", "\"log\"", "how the range is searched (log needs low > 0)"),
        opt("fixed", Ty::Bool, "", "false", "keep the scenario's value instead (no low or high)"),
    ],
    tag: None,
};
