//! Objectives and constraints: expressions over the measures of a run, named as in
//! `results.json`.
//!
//! ```text
//! expression := term ('+' term)*
//! term       := [weight '*'] reducer
//! reducer    := AGG '(' measure ['^' power] ')'        AGG: sum | max | mean over the joints
//!             | measure '[' joint ']' ['^' power]        one joint, 1-based as in results.json
//! constraint := expression ('<=' | '>=') limit
//! ```
//!
//! Measures (the per-joint fields of `results.json`, see `crate::metrics`): `error.rms_rad`,
//! `error.max_abs_rad`, `error.iae_rad_s`, `error.ise_rad2_s`, `error.itae_rad_s2`,
//! `error.settling_time_s`, the same under `measured_error.`, and `command.rms`,
//! `command.peak`, `command.peak_requested`, `command.saturated_fraction`,
//! `command.total_variation` (chattering). Short names: `rms`, `e_max`, `iae`, `ise`, `itae`,
//! `settling_time` (true error), `u_rms`, `u_peak`, `u_peak_requested`, `saturated`, `tv`.
//!
//! A settling time that never comes (the error is still outside its band at the end) counts
//! as the run's duration. Weights are non-negative: the objective is minimised.
//!
//! Examples: `sum(rms)`, `max(error.itae_rad_s2) + 0.001*sum(tv)`,
//! `sum(ise) + 0.01*sum(command.rms^2)`; constraints `max(tv) <= 200`,
//! `max(u_peak_requested) <= 10`, `max(saturated) <= 0.05`.

use std::fmt;

use crate::metrics::JointMetrics;

/// One per-joint measure of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// An error measure, of the true (`measured = false`) or measured error.
    Error {
        /// From the measured angle.
        measured: bool,
        /// Which one.
        field: ErrorField,
    },
    /// A command measure.
    Command(CommandField),
}

/// The error measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorField {
    /// RMS, eq. (29) [rad].
    Rms,
    /// Maximum, eq. (30) [rad].
    MaxAbs,
    /// [rad s]
    Iae,
    /// [rad² s]
    Ise,
    /// [rad s²]
    Itae,
    /// [s]
    SettlingTime,
}

/// The command measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandField {
    /// RMS of the applied command.
    Rms,
    /// Peak applied command.
    Peak,
    /// Peak requested command, before the DAC limit.
    PeakRequested,
    /// Fraction of samples at the DAC limit.
    SaturatedFraction,
    /// Total variation (chattering).
    TotalVariation,
}

const ERROR_FIELDS: [(&str, ErrorField); 6] = [
    ("rms_rad", ErrorField::Rms),
    ("max_abs_rad", ErrorField::MaxAbs),
    ("iae_rad_s", ErrorField::Iae),
    ("ise_rad2_s", ErrorField::Ise),
    ("itae_rad_s2", ErrorField::Itae),
    ("settling_time_s", ErrorField::SettlingTime),
];

const COMMAND_FIELDS: [(&str, CommandField); 5] = [
    ("rms", CommandField::Rms),
    ("peak", CommandField::Peak),
    ("peak_requested", CommandField::PeakRequested),
    ("saturated_fraction", CommandField::SaturatedFraction),
    ("total_variation", CommandField::TotalVariation),
];

const SHORT: [(&str, &str); 11] = [
    ("rms", "error.rms_rad"),
    ("e_max", "error.max_abs_rad"),
    ("iae", "error.iae_rad_s"),
    ("ise", "error.ise_rad2_s"),
    ("itae", "error.itae_rad_s2"),
    ("settling_time", "error.settling_time_s"),
    ("u_rms", "command.rms"),
    ("u_peak", "command.peak"),
    ("u_peak_requested", "command.peak_requested"),
    ("saturated", "command.saturated_fraction"),
    ("tv", "command.total_variation"),
];

impl Measure {
    /// Parses a measure by its `results.json` name or short name.
    ///
    /// # Errors
    /// The message lists the names.
    pub fn parse(name: &str) -> Result<Self, String> {
        let full = SHORT
            .iter()
            .find(|(s, _)| *s == name)
            .map_or(name, |(_, f)| *f);
        let found = if let Some(f) = full.strip_prefix("error.") {
            ERROR_FIELDS
                .iter()
                .find(|(n, _)| *n == f)
                .map(|(_, field)| Self::Error {
                    measured: false,
                    field: *field,
                })
        } else if let Some(f) = full.strip_prefix("measured_error.") {
            ERROR_FIELDS
                .iter()
                .find(|(n, _)| *n == f)
                .map(|(_, field)| Self::Error {
                    measured: true,
                    field: *field,
                })
        } else if let Some(f) = full.strip_prefix("command.") {
            COMMAND_FIELDS
                .iter()
                .find(|(n, _)| *n == f)
                .map(|(_, field)| Self::Command(*field))
        } else {
            None
        };
        found.ok_or_else(|| format!("unknown measure \"{name}\"; the measures are {}", names()))
    }

    /// The value on one joint; `duration` stands for a settling time that never comes.
    #[must_use]
    pub fn value(self, m: &JointMetrics, duration: f64) -> f64 {
        match self {
            Self::Error { measured, field } => {
                let e = if measured {
                    &m.measured_error
                } else {
                    &m.error
                };
                match field {
                    ErrorField::Rms => e.rms,
                    ErrorField::MaxAbs => e.max_abs,
                    ErrorField::Iae => e.iae,
                    ErrorField::Ise => e.ise,
                    ErrorField::Itae => e.itae,
                    ErrorField::SettlingTime => e.settling_time.unwrap_or(duration),
                }
            }
            Self::Command(field) => {
                let c = &m.command;
                match field {
                    CommandField::Rms => c.rms,
                    CommandField::Peak => c.peak,
                    CommandField::PeakRequested => c.peak_requested,
                    CommandField::SaturatedFraction => c.saturated_fraction,
                    CommandField::TotalVariation => c.total_variation,
                }
            }
        }
    }
}

impl fmt::Display for Measure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Error { measured, field } => {
                let name = ERROR_FIELDS
                    .iter()
                    .find(|(_, x)| x == field)
                    .map_or("?", |(n, _)| n);
                write!(
                    f,
                    "{}.{name}",
                    if *measured { "measured_error" } else { "error" }
                )
            }
            Self::Command(field) => {
                let name = COMMAND_FIELDS
                    .iter()
                    .find(|(_, x)| x == field)
                    .map_or("?", |(n, _)| n);
                write!(f, "command.{name}")
            }
        }
    }
}

/// Every measure name, for messages.
#[must_use]
pub fn names() -> String {
    let mut v: Vec<String> = Vec::new();
    for prefix in ["error", "measured_error"] {
        for (n, _) in ERROR_FIELDS {
            v.push(format!("{prefix}.{n}"));
        }
    }
    for (n, _) in COMMAND_FIELDS {
        v.push(format!("command.{n}"));
    }
    let short: Vec<&str> = SHORT.iter().map(|(s, _)| *s).collect();
    format!("{} (short: {})", v.join(", "), short.join(", "))
}

/// How a term reduces the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduce {
    /// Sum over the joints.
    Sum,
    /// Largest joint.
    Max,
    /// Mean over the joints.
    Mean,
    /// One joint (0-based).
    Joint(usize),
}

/// `weight * reduce(measure^power)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// Non-negative weight.
    pub weight: f64,
    /// Over the joints.
    pub reduce: Reduce,
    /// The measure.
    pub measure: Measure,
    /// Exponent applied per joint before reducing (1 by default).
    pub power: f64,
}

/// A sum of terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// The terms.
    pub terms: Vec<Term>,
    /// The text it was parsed from.
    pub text: String,
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("\"{}\" is not a number ({what})", s.trim()))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} must be finite, got {x}"))
    }
}

/// Splits `measure^p` into the measure text and its power.
fn split_power(s: &str) -> Result<(&str, f64), String> {
    match s.split_once('^') {
        Some((m, p)) => {
            let p = number(p, "power")?;
            if p <= 0.0 {
                return Err(format!("the power must be positive, got {p}"));
            }
            Ok((m.trim(), p))
        }
        None => Ok((s.trim(), 1.0)),
    }
}

impl Term {
    fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if t.is_empty() {
            return Err("empty term".into());
        }
        // A weight is a leading number followed by '*'.
        let (weight, rest) = match t.split_once('*') {
            Some((w, r)) => (number(w, "weight")?, r.trim()),
            None => (1.0, t),
        };
        if weight < 0.0 {
            return Err(format!(
                "weight {weight}: weights must be non-negative (the objective is minimised)"
            ));
        }
        if let Some(open) = rest.find('(') {
            let agg = rest[..open].trim();
            let reduce = match agg {
                "sum" => Reduce::Sum,
                "max" => Reduce::Max,
                "mean" => Reduce::Mean,
                other => {
                    return Err(format!(
                        "unknown reduction \"{other}\": use sum(...), max(...), mean(...) or MEASURE[joint]"
                    ));
                }
            };
            let inner = rest[open + 1..]
                .strip_suffix(')')
                .ok_or_else(|| format!("\"{rest}\": missing closing parenthesis"))?;
            let (m, power) = split_power(inner)?;
            return Ok(Self {
                weight,
                reduce,
                measure: Measure::parse(m)?,
                power,
            });
        }
        let (m, power) = split_power(rest)?;
        let Some(open) = m.find('[') else {
            return Err(format!(
                "\"{rest}\": say how to combine the joints: sum({m}), max({m}), mean({m}) or {m}[1]"
            ));
        };
        let joint = m[open + 1..]
            .strip_suffix(']')
            .ok_or_else(|| format!("\"{m}\": missing ]"))?
            .trim()
            .parse::<usize>()
            .map_err(|_| format!("\"{m}\": the joint must be a number from 1"))?;
        if joint == 0 {
            return Err(format!("\"{m}\": joints are numbered from 1"));
        }
        Ok(Self {
            weight,
            reduce: Reduce::Joint(joint - 1),
            measure: Measure::parse(m[..open].trim())?,
            power,
        })
    }

    /// The term's value over the joints' measures.
    #[must_use]
    pub fn value(&self, joints: &[JointMetrics], duration: f64) -> f64 {
        let v = |m: &JointMetrics| {
            let x = self.measure.value(m, duration);
            if self.power == 1.0 {
                x
            } else {
                x.powf(self.power)
            }
        };
        let r = match self.reduce {
            Reduce::Sum => joints.iter().map(v).sum(),
            Reduce::Mean => joints.iter().map(v).sum::<f64>() / joints.len().max(1) as f64,
            Reduce::Max => joints.iter().map(v).fold(f64::NEG_INFINITY, f64::max),
            Reduce::Joint(j) => joints.get(j).map_or(f64::NAN, v),
        };
        self.weight * r
    }
}

/// Splits at the `+` between terms, not at the sign of an exponent (`1e+3`).
fn split_terms(text: &str) -> Vec<&str> {
    let b = text.as_bytes();
    let mut parts = Vec::new();
    let mut start = 0;
    for i in 0..b.len() {
        let exponent_sign = i >= 2
            && matches!(b[i - 1], b'e' | b'E')
            && (b[i - 2].is_ascii_digit() || b[i - 2] == b'.');
        if b[i] == b'+' && !exponent_sign {
            parts.push(&text[start..i]);
            start = i + 1;
        }
    }
    parts.push(&text[start..]);
    parts
}

impl Expr {
    /// Parses an expression (see the module doc).
    ///
    /// # Errors
    /// What is wrong, naming the term.
    pub fn parse(text: &str) -> Result<Self, String> {
        let terms = split_terms(text)
            .into_iter()
            .map(Term::parse)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            terms,
            text: text.trim().to_owned(),
        })
    }

    /// Checks joint indices against the robot's joint count.
    ///
    /// # Errors
    /// The term that names a joint the robot does not have.
    pub fn check_joints(&self, dof: usize) -> Result<(), String> {
        for t in &self.terms {
            if let Reduce::Joint(j) = t.reduce
                && j >= dof
            {
                return Err(format!(
                    "{}[{}]: the robot has {dof} joints",
                    t.measure,
                    j + 1
                ));
            }
        }
        Ok(())
    }

    /// The value over a run's per-joint measures (NaN if a measure is undefined).
    #[must_use]
    pub fn value(&self, joints: &[JointMetrics], duration: f64) -> f64 {
        self.terms.iter().map(|t| t.value(joints, duration)).sum()
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Which side of the limit is allowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `expr <= limit`.
    AtMost,
    /// `expr >= limit`.
    AtLeast,
}

/// `expr <= limit` or `expr >= limit`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The constrained quantity.
    pub expr: Expr,
    /// Direction.
    pub sense: Sense,
    /// The limit.
    pub limit: f64,
    /// The text it was parsed from.
    pub text: String,
}

impl Constraint {
    /// Parses `EXPR <= LIMIT` or `EXPR >= LIMIT`.
    ///
    /// # Errors
    /// What is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (lhs, rhs, sense) = if let Some((l, r)) = text.split_once("<=") {
            (l, r, Sense::AtMost)
        } else if let Some((l, r)) = text.split_once(">=") {
            (l, r, Sense::AtLeast)
        } else {
            return Err(format!(
                "\"{}\": a constraint is EXPRESSION <= LIMIT or EXPRESSION >= LIMIT, e.g. max(tv) <= 200",
                text.trim()
            ));
        };
        Ok(Self {
            expr: Expr::parse(lhs)?,
            sense,
            limit: number(rhs, "limit")?,
            text: text.trim().to_owned(),
        })
    }

    /// How far `value` is beyond the limit, relative to the limit's size (0 when met; at
    /// least 1e-12 of scale so that a zero limit still ranks violations).
    #[must_use]
    pub fn violation(&self, value: f64) -> f64 {
        if value.is_nan() {
            return f64::INFINITY;
        }
        let excess = match self.sense {
            Sense::AtMost => value - self.limit,
            Sense::AtLeast => self.limit - value,
        };
        if excess <= 0.0 {
            0.0
        } else {
            excess / self.limit.abs().max(1e-12)
        }
    }
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{CommandMetrics, ErrorMetrics};

    fn joint(rms: f64, tv: f64) -> JointMetrics {
        JointMetrics {
            error: ErrorMetrics {
                rms,
                settling_time: None,
                ..ErrorMetrics::default()
            },
            measured_error: ErrorMetrics::default(),
            command: CommandMetrics {
                total_variation: tv,
                ..CommandMetrics::default()
            },
        }
    }

    #[test]
    fn expressions_sum_weighted_terms() {
        let j = [joint(1.0, 10.0), joint(3.0, 30.0)];
        let e = Expr::parse("sum(rms) + 0.5*max(command.total_variation)").unwrap();
        assert_eq!(e.value(&j, 10.0), 4.0 + 15.0);
        let e = Expr::parse("mean(error.rms_rad^2) + 2*rms[2]").unwrap();
        assert_eq!(e.value(&j, 10.0), 5.0 + 6.0);
        let e = Expr::parse("1e+1*sum(rms)+1E-1*tv[1]").unwrap();
        assert_eq!(e.value(&j, 10.0), 40.0 + 1.0);
        // A settling time that never comes is the duration.
        let e = Expr::parse("max(settling_time)").unwrap();
        assert_eq!(e.value(&j, 7.5), 7.5);
    }

    #[test]
    fn bad_expressions_name_the_problem() {
        assert!(
            Expr::parse("sum(rmss)")
                .unwrap_err()
                .contains("unknown measure \"rmss\"")
        );
        assert!(Expr::parse("rms").unwrap_err().contains("sum(rms)"));
        assert!(
            Expr::parse("-1*sum(rms)")
                .unwrap_err()
                .contains("non-negative")
        );
        assert!(
            Expr::parse("median(rms)")
                .unwrap_err()
                .contains("unknown reduction")
        );
        assert!(Expr::parse("rms[0]").unwrap_err().contains("from 1"));
        let e = Expr::parse("rms[3]").unwrap();
        assert!(e.check_joints(2).unwrap_err().contains("2 joints"));
        assert!(Constraint::parse("max(tv) < 3").is_err());
    }

    #[test]
    fn violations_are_relative_and_zero_when_met() {
        let c = Constraint::parse("max(tv) <= 200").unwrap();
        assert_eq!(c.violation(150.0), 0.0);
        assert_eq!(c.violation(300.0), 0.5);
        let c = Constraint::parse("sum(rms) >= 2").unwrap();
        assert_eq!(c.violation(1.0), 0.5);
        assert_eq!(c.violation(f64::NAN), f64::INFINITY);
    }
}
