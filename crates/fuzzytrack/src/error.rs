//! Errors of the library.
//!
//! Construction validates and can fail; the control loop cannot. Every validation failure is a
//! [`ParamError`] that names the parameter by its key path (`rig.joint[1].gear.ratio`), the
//! offending value and the rule it breaks, so that a scenario loader can hand it to the user
//! unchanged.

use std::fmt;

/// A parameter that breaks a rule, found while building a model, rig, controller or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {rule}")]
pub struct ParamError {
    /// Key path of the parameter, e.g. `gear.ratio` or `rig.joint[1].gear.ratio`.
    pub key: String,
    /// The offending value, as written.
    pub value: String,
    /// The rule it breaks, e.g. `must be positive`.
    pub rule: String,
}

impl ParamError {
    /// A new error for `key` holding `value`, which breaks `rule`.
    pub fn new(key: impl Into<String>, value: impl fmt::Display, rule: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// The same error with `prefix.` put in front of its key path (`gear.ratio` in
    /// `rig.joint[1]` becomes `rig.joint[1].gear.ratio`).
    #[must_use]
    pub fn within(mut self, prefix: &str) -> Self {
        if !prefix.is_empty() {
            self.key = if self.key.is_empty() {
                prefix.to_owned()
            } else if self.key.starts_with('[') {
                format!("{prefix}{}", self.key)
            } else {
                format!("{prefix}.{}", self.key)
            };
        }
        self
    }
}

/// Every rule a set of parameters breaks, in the order checked: a validation that reports
/// all of its problems at once instead of stopping at the first (`validate` is then the first
/// of them).
#[derive(Debug, Default)]
pub(crate) struct Broken(Vec<ParamError>);

impl Broken {
    /// The value of `r`, or `None` with its error kept.
    pub fn check<T>(&mut self, r: Result<T, ParamError>) -> Option<T> {
        r.map_err(|e| self.0.push(e)).ok()
    }

    /// Keeps `e`.
    pub fn push(&mut self, e: ParamError) {
        self.0.push(e);
    }

    /// Every rule broken, in order.
    pub fn into_vec(self) -> Vec<ParamError> {
        self.0
    }
}

/// The first of `problems`, as a validation's result.
pub(crate) fn first(problems: Vec<ParamError>) -> Result<(), ParamError> {
    problems.into_iter().next().map_or(Ok(()), Err)
}

/// Checks applied to physical parameters when they are built; each returns a [`ParamError`]
/// naming `key`.
pub(crate) mod check {
    use super::ParamError;

    pub fn finite(key: &str, x: f64) -> Result<f64, ParamError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(ParamError::new(key, x, "must be a finite number"))
        }
    }

    pub fn positive(key: &str, x: f64) -> Result<f64, ParamError> {
        finite(key, x)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(ParamError::new(key, x, "must be positive"))
        }
    }

    pub fn non_negative(key: &str, x: f64) -> Result<f64, ParamError> {
        finite(key, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(ParamError::new(key, x, "must not be negative"))
        }
    }

    pub fn in_range(key: &str, x: f64, lo: f64, hi: f64) -> Result<f64, ParamError> {
        finite(key, x)?;
        if (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(ParamError::new(
                key,
                x,
                format!("must lie between {lo} and {hi}"),
            ))
        }
    }

    pub fn len(key: &str, got: usize, want: usize) -> Result<(), ParamError> {
        if got == want {
            Ok(())
        } else {
            Err(ParamError::new(
                key,
                format!("{got} value{}", if got == 1 { "" } else { "s" }),
                format!("must have one value per joint ({want})"),
            ))
        }
    }

    pub fn all_finite(key: &str, xs: &[f64]) -> Result<(), ParamError> {
        for (i, &x) in xs.iter().enumerate() {
            finite(&format!("{key}[{i}]"), x)?;
        }
        Ok(())
    }

    pub fn all_non_negative(key: &str, xs: &[f64]) -> Result<(), ParamError> {
        for (i, &x) in xs.iter().enumerate() {
            non_negative(&format!("{key}[{i}]"), x)?;
        }
        Ok(())
    }

    pub fn all_positive(key: &str, xs: &[f64]) -> Result<(), ParamError> {
        for (i, &x) in xs.iter().enumerate() {
            positive(&format!("{key}[{i}]"), x)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_builds_key_paths() {
        let e = ParamError::new("ratio", -1.0, "must be positive")
            .within("gear")
            .within("rig.joint[1]");
        assert_eq!(e.key, "rig.joint[1].gear.ratio");
        assert_eq!(
            e.to_string(),
            "rig.joint[1].gear.ratio = -1: must be positive"
        );
        let e = ParamError::new("[0]", 1.0, "x").within("mass");
        assert_eq!(e.key, "mass[0]");
    }

    #[test]
    fn checks_reject_non_finite_and_out_of_range() {
        assert!(check::positive("k", f64::NAN).is_err());
        assert!(check::positive("k", 0.0).is_err());
        assert!(check::non_negative("k", -1e-9).is_err());
        assert!(check::non_negative("k", f64::INFINITY).is_err());
        assert!(check::in_range("k", 2.0, 0.0, 1.0).is_err());
        assert_eq!(check::in_range("k", 1.0, 0.0, 1.0), Ok(1.0));
        assert!(check::len("k", 3, 2).is_err());
    }
}
