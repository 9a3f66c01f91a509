//! The `[tune]` section of a scenario and the `--bounds` overrides: which gains are tuned and
//! over which range, read by hand from the raw TOML table so that every error names its key
//! path (`tune.param[1].low`).
//!
//! ```toml
//! [tune]
//! span_decades = 2.0            # default range of every tuned gain g of the scenario:
//!                               # [g / 10^span, g * 10^span], searched on a log scale
//! objective = "sum(rms)"        # optional default of --objective (see `measure`)
//! constraints = ["max(tv) <= 200"]  # optional default of --constraint
//!
//! [[tune.param]]
//! controller = "PD"             # a controller's name, or kind = "pd" for every PD
//! key = "kp"                    # a tunable gain of that kind; "kp[2]" for joint 2 only
//! low = 1.0                     # the range, in the gain's unit
//! high = 1.0e4
//! scale = "log"                 # "log" (default; needs low > 0) or "linear"
//! # fixed = true                # keep the scenario's value instead (no low/high)
//! ```
//!
//! On the command line `--bounds NAME.KEY[J]=LOW:HIGH[:log|linear]` or `--bounds
//! NAME.KEY=fixed`, where NAME is a controller's name or kind; command-line bounds apply after
//! the scenario's. Joints on the command line and in `key` are 1-based, as in `results.json`.
//!
//! The gains tuned by default, per kind (one value per joint each):
//!
//! | kind | gains |
//! |---|---|
//! | `pd`, `pd_gravity` | `kp`, `kd` |
//! | `flc` | `a_u`, `a_ep`, `a_ev` |
//! | `ctc` | `kp`, `kv` |
//! | `smc` | `c1`, `c2`, `k`, `boundary_layer` (the estimates `m_hat`, `h_hat` stay) |
//! | `fis` | `e_scale`, `ed_scale`, `output_scale` |

use toml::{Table, Value};

use crate::study::apply::{self, Step};

/// The gains a kind of controller has, in order.
#[must_use]
pub fn tunable(kind: &str) -> &'static [&'static str] {
    match kind {
        "pd" | "pd_gravity" => &["kp", "kd"],
        "flc" => &["a_u", "a_ep", "a_ev"],
        "ctc" => &["kp", "kv"],
        "smc" => &["c1", "c2", "k", "boundary_layer"],
        "fis" => &["e_scale", "ed_scale", "output_scale"],
        _ => &[],
    }
}

/// How a gain is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Uniform in `log(value)`.
    Log,
    /// Uniform in the value.
    Linear,
}

impl Scale {
    /// The word used in files.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Log => "log",
            Self::Linear => "linear",
        }
    }

    fn parse(s: &str) -> Result<Self, String> {
        match s {
            "log" => Ok(Self::Log),
            "linear" => Ok(Self::Linear),
            other => Err(format!("\"{other}\": must be \"log\" or \"linear\"")),
        }
    }
}

/// What an override sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    /// Search over `[low, high]`.
    Range {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
        /// Scale (log unless given).
        scale: Scale,
    },
    /// Keep the scenario's value.
    Fixed,
}

/// Which controllers an override applies to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// By name (case-insensitive).
    Name(String),
    /// Every controller of a kind.
    Kind(String),
}

/// One bound override, from the scenario or the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The controllers it applies to.
    pub target: Target,
    /// The gain.
    pub key: String,
    /// One joint (0-based), or every joint.
    pub joint: Option<usize>,
    /// The bound.
    pub bound: Bound,
    /// Where it was given, for messages (`tune.param[1]`, `--bounds PD.kp=1:100`).
    pub origin: String,
}

/// The `[tune]` section, read.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSection {
    /// Default range in decades either side of the scenario's gain.
    pub span_decades: f64,
    /// Default objective.
    pub objective: Option<String>,
    /// Default constraints.
    pub constraints: Vec<String>,
    /// Bound overrides.
    pub params: Vec<Override>,
}

impl Default for TuneSection {
    fn default() -> Self {
        Self {
            span_decades: 2.0,
            objective: None,
            constraints: Vec::new(),
            params: Vec::new(),
        }
    }
}

/// A problem with the `[tune]` section or `--bounds`: the key and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecError {
    /// Key path or option.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

fn err(key: impl Into<String>, message: impl Into<String>) -> SpecError {
    SpecError {
        key: key.into(),
        message: message.into(),
    }
}

fn float(v: &Value, key: &str) -> Result<f64, SpecError> {
    let x = apply::as_number(v).ok_or_else(|| err(key, format!("{v} is not a number")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(key, "must be finite"))
    }
}

/// Splits `kp[2]` into the gain and its 0-based joint.
fn gain_and_joint(text: &str, key: &str) -> Result<(String, Option<usize>), SpecError> {
    match text.split_once('[') {
        None => Ok((text.trim().to_owned(), None)),
        Some((g, rest)) => {
            let j: usize = rest
                .strip_suffix(']')
                .and_then(|s| s.trim().parse().ok())
                .ok_or_else(|| err(key, format!("\"{text}\": expected GAIN or GAIN[joint]")))?;
            if j == 0 {
                return Err(err(key, format!("\"{text}\": joints are numbered from 1")));
            }
            Ok((g.trim().to_owned(), Some(j - 1)))
        }
    }
}

fn range(low: f64, high: f64, scale: Scale, key: &str) -> Result<Bound, SpecError> {
    if low >= high {
        return Err(err(key, format!("low = {low} must be below high = {high}")));
    }
    if scale == Scale::Log && low <= 0.0 {
        return Err(err(
            key,
            format!("low = {low}: a log-scale range needs low > 0 (or scale = \"linear\")"),
        ));
    }
    Ok(Bound::Range { low, high, scale })
}

impl TuneSection {
    /// Reads the raw `[tune]` table (`None`: the defaults).
    ///
    /// # Errors
    /// [`SpecError`] naming the key: the first of [`TuneSection::parse_all`]'s.
    pub fn parse(raw: Option<&Table>) -> Result<Self, SpecError> {
        Self::parse_all(raw).map_err(|mut es| es.swap_remove(0))
    }

    /// Reads the raw `[tune]` table (`None`: the defaults), or says every problem it has: of
    /// its own keys and of every `[[tune.param]]` table.
    ///
    /// # Errors
    /// Every problem, each naming its key; never empty.
    pub fn parse_all(raw: Option<&Table>) -> Result<Self, Vec<SpecError>> {
        let (s, errs) = Self::read(raw);
        if errs.is_empty() { Ok(s) } else { Err(errs) }
    }

    /// What of the raw `[tune]` table can be read (a `[[tune.param]]` with a problem left
    /// out), and every problem.
    #[must_use]
    pub fn read(raw: Option<&Table>) -> (Self, Vec<SpecError>) {
        let mut s = Self::default();
        let Some(t) = raw else {
            return (s, Vec::new());
        };
        let mut errs = Vec::new();
        for (k, v) in t {
            let key = format!("tune.{k}");
            let found: Result<(), SpecError> = match k.as_str() {
                "span_decades" => float(v, &key).and_then(|x| {
                    s.span_decades = x;
                    if x <= 0.0 {
                        Err(err(&key, format!("{x}: must be positive")))
                    } else {
                        Ok(())
                    }
                }),
                "objective" => v
                    .as_str()
                    .map(|o| s.objective = Some(o.to_owned()))
                    .ok_or_else(|| err(&key, "must be a string, e.g. \"sum(rms)\"")),
                "constraints" => match v.as_array() {
                    None => Err(err(&key, "must be a list of strings")),
                    Some(a) => {
                        for (i, c) in a.iter().enumerate() {
                            match c.as_str() {
                                Some(c) => s.constraints.push(c.to_owned()),
                                None => errs.push(err(format!("{key}[{i}]"), "must be a string")),
                            }
                        }
                        Ok(())
                    }
                },
                "param" => match v.as_array() {
                    None => Err(err(&key, "must be a list of [[tune.param]] tables")),
                    Some(a) => {
                        for (i, p) in a.iter().enumerate() {
                            let at = format!("tune.param[{i}]");
                            match p.as_table() {
                                None => errs.push(err(&at, "must be a table")),
                                Some(p) => match Self::param(p, &at) {
                                    Ok(o) => s.params.push(o),
                                    Err(es) => errs.extend(es),
                                },
                            }
                        }
                        Ok(())
                    }
                },
                other => Err(err(
                    key,
                    format!(
                        "unknown key \"{other}\" (known: span_decades, objective, constraints, param)"
                    ),
                )),
            };
            if let Err(e) = found {
                errs.push(e);
            }
        }
        (s, errs)
    }

    /// One `[[tune.param]]` table, or every problem it has.
    fn param(p: &Table, at: &str) -> Result<Override, Vec<SpecError>> {
        let mut errs: Vec<SpecError> = p
            .keys()
            .filter(|k| {
                !["controller", "kind", "key", "low", "high", "scale", "fixed"]
                    .contains(&k.as_str())
            })
            .map(|k| {
                err(
                    format!("{at}.{k}"),
                    "unknown key (known: controller or kind, key, low, high, scale, fixed)",
                )
            })
            .collect();
        let text = |k: &str| -> Result<Option<String>, SpecError> {
            p.get(k)
                .map(|v| {
                    v.as_str()
                        .map(str::to_owned)
                        .ok_or_else(|| err(format!("{at}.{k}"), "must be a string"))
                })
                .transpose()
        };
        let target = match (
            keep(&mut errs, text("controller")),
            keep(&mut errs, text("kind")),
        ) {
            (Some(Some(n)), Some(None)) => Some(Target::Name(n)),
            (Some(None), Some(Some(k))) => Some(Target::Kind(k)),
            (Some(_), Some(_)) => keep(
                &mut errs,
                Err(err(
                    at,
                    "give either controller = \"NAME\" or kind = \"KIND\"",
                )),
            ),
            _ => None,
        };
        let key = keep(&mut errs, text("key"))
            .and_then(|k| {
                keep(
                    &mut errs,
                    k.ok_or_else(|| err(format!("{at}.key"), "missing")),
                )
            })
            .and_then(|k| keep(&mut errs, gain_and_joint(&k, &format!("{at}.key"))));
        let fixed = match p.get("fixed") {
            None => Some(false),
            Some(v) => keep(
                &mut errs,
                v.as_bool()
                    .ok_or_else(|| err(format!("{at}.fixed"), "must be true or false")),
            ),
        };
        let bound = match fixed {
            Some(true) if p.contains_key("low") || p.contains_key("high") => {
                keep(&mut errs, Err(err(at, "fixed = true takes no low or high")))
            }
            Some(true) => Some(Bound::Fixed),
            Some(false) => {
                let get = |k: &str, errs: &mut Vec<SpecError>| {
                    keep(
                        errs,
                        p.get(k)
                            .ok_or_else(|| {
                                err(format!("{at}.{k}"), "missing (or set fixed = true)")
                            })
                            .and_then(|v| float(v, &format!("{at}.{k}"))),
                    )
                };
                let (low, high) = (get("low", &mut errs), get("high", &mut errs));
                let scale = match keep(&mut errs, text("scale")) {
                    Some(Some(s)) => keep(
                        &mut errs,
                        Scale::parse(&s).map_err(|m| err(format!("{at}.scale"), m)),
                    ),
                    Some(None) => Some(Scale::Log),
                    None => None,
                };
                match (low, high, scale) {
                    (Some(low), Some(high), Some(scale)) => {
                        keep(&mut errs, range(low, high, scale, at))
                    }
                    _ => None,
                }
            }
            None => None,
        };
        match (target, key, bound) {
            (Some(target), Some((key, joint)), Some(bound)) if errs.is_empty() => Ok(Override {
                target,
                key,
                joint,
                bound,
                origin: at.to_owned(),
            }),
            _ => Err(errs),
        }
    }
}

/// The value of `r`, or `None` with its error kept in `errs`.
fn keep<T>(errs: &mut Vec<SpecError>, r: Result<T, SpecError>) -> Option<T> {
    r.map_err(|e| errs.push(e)).ok()
}

/// Parses `--bounds NAME.KEY[J]=LOW:HIGH[:log|linear]` or `NAME.KEY[J]=fixed`.
///
/// # Errors
/// [`SpecError`] naming the option.
pub fn parse_bounds_option(text: &str) -> Result<Override, SpecError> {
    let at = format!("--bounds {text}");
    let (lhs, rhs) = text
        .split_once('=')
        .ok_or_else(|| err(&at, "expected NAME.KEY=LOW:HIGH or NAME.KEY=fixed"))?;
    let (name, key_text) = lhs.split_once('.').ok_or_else(|| {
        err(
            &at,
            "expected NAME.KEY (a controller's name or kind, then the gain)",
        )
    })?;
    let (key, joint) = gain_and_joint(key_text, &at)?;
    let name = name.trim();
    let target = if ["pd", "pd_gravity", "flc", "ctc", "smc", "fis"].contains(&name) {
        Target::Kind(name.to_owned())
    } else {
        Target::Name(name.to_owned())
    };
    let rhs = rhs.trim();
    let bound = if rhs == "fixed" {
        Bound::Fixed
    } else {
        let parts: Vec<&str> = rhs.split(':').collect();
        if !(2..=3).contains(&parts.len()) {
            return Err(err(
                &at,
                "expected LOW:HIGH or LOW:HIGH:log|linear or fixed",
            ));
        }
        let num = |s: &str| -> Result<f64, SpecError> {
            let x: f64 = s
                .trim()
                .parse()
                .map_err(|_| err(&at, format!("\"{s}\" is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(err(&at, "bounds must be finite"))
            }
        };
        let scale = match parts.get(2) {
            Some(s) => Scale::parse(s.trim()).map_err(|m| err(&at, m))?,
            None => Scale::Log,
        };
        range(num(parts[0])?, num(parts[1])?, scale, &at)?
    };
    Ok(Override {
        target,
        key,
        joint,
        bound,
        origin: at,
    })
}

/// One tuned gain of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The gain (`kp`).
    pub key: String,
    /// 0-based joint.
    pub joint: usize,
    /// Lower end of the search.
    pub low: f64,
    /// Upper end.
    pub high: f64,
    /// Search scale.
    pub scale: Scale,
    /// The scenario's value.
    pub start: f64,
}

impl Param {
    /// Column label: `kp_1` (1-based joint).
    #[must_use]
    pub fn label(&self) -> String {
        format!("{}_{}", self.key, self.joint + 1)
    }

    /// The value at unit coordinate `u` in `[0, 1]`.
    #[must_use]
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self.scale {
            Scale::Log => self.low * (self.high / self.low).powf(u),
            Scale::Linear => self.low + (self.high - self.low) * u,
        }
    }

    /// The unit coordinate of `value` (may lie outside `[0, 1]` for a value out of range).
    #[must_use]
    pub fn unit(&self, value: f64) -> f64 {
        match self.scale {
            Scale::Log => (value / self.low).ln() / (self.high / self.low).ln(),
            Scale::Linear => (value - self.low) / (self.high - self.low),
        }
    }

    /// The key path of this gain within controller `index` of a scenario table.
    #[must_use]
    pub fn path(&self, index: usize) -> Vec<Step> {
        vec![
            Step::Key("controller".into()),
            Step::Index(index),
            Step::Key(self.key.clone()),
            Step::Index(self.joint),
        ]
    }
}

/// The search space of one controller: its tuned gains, in kind order then joint order.
///
/// `table` is the expanded scenario table, `index` the controller's position, `name` its
/// name, `dof` the robot's joints; `overrides` in the order given (later ones win).
///
/// # Errors
/// [`SpecError`] naming the key: a gain with no default range (zero or negative in the
/// scenario), or nothing left to tune.
pub fn space(
    table: &Table,
    index: usize,
    name: &str,
    dof: usize,
    section: &TuneSection,
    overrides: &[Override],
) -> Result<Vec<Param>, SpecError> {
    let c = table
        .get("controller")
        .and_then(|c| c.get(index))
        .and_then(Value::as_table)
        .ok_or_else(|| err(format!("controller[{index}]"), "no such controller"))?;
    let kind = c.get("kind").and_then(Value::as_str).unwrap_or("");
    let applies = |o: &Override| match &o.target {
        Target::Name(n) => n.eq_ignore_ascii_case(name),
        Target::Kind(k) => k == kind,
    };
    let mut out = Vec::new();
    for key in tunable(kind) {
        for joint in 0..dof {
            let path = Param {
                key: (*key).to_owned(),
                joint,
                low: 0.0,
                high: 0.0,
                scale: Scale::Log,
                start: 0.0,
            }
            .path(index);
            let start = apply::get(table, &path)
                .and_then(apply::as_number)
                .ok_or_else(|| {
                    err(
                        format!("controller[{index}].{key}"),
                        format!("{name} has no numeric value for joint {}", joint + 1),
                    )
                })?;
            let chosen = overrides
                .iter()
                .rev()
                .find(|o| applies(o) && o.key == *key && o.joint.is_none_or(|j| j == joint));
            let bound = match chosen {
                Some(o) => o.bound.clone(),
                None => {
                    if start <= 0.0 {
                        return Err(err(
                            format!("controller[{index}].{key}"),
                            format!(
                                "{name}'s {key} is {start} on joint {}: there is no default range \
                                 around it; give one with [[tune.param]] or --bounds {name}.{key}=LOW:HIGH",
                                joint + 1
                            ),
                        ));
                    }
                    let f = 10f64.powf(section.span_decades);
                    Bound::Range {
                        low: start / f,
                        high: start * f,
                        scale: Scale::Log,
                    }
                }
            };
            if let Bound::Range { low, high, scale } = bound {
                out.push(Param {
                    key: (*key).to_owned(),
                    joint,
                    low,
                    high,
                    scale,
                    start,
                });
            }
        }
    }
    if out.is_empty() {
        return Err(err(
            format!("controller[{index}]"),
            format!("{name} ({kind}) has no gain left to tune"),
        ));
    }
    Ok(out)
}

/// Checks that every override names a controller of the scenario, a gain of its kind and a
/// joint of the robot. `controllers` are (name, kind) in scenario order.
///
/// # Errors
/// [`SpecError`] naming where the override was given: the first of [`override_problems`].
pub fn check_overrides(
    overrides: &[Override],
    controllers: &[(String, String)],
    dof: usize,
) -> Result<(), SpecError> {
    match override_problems(overrides, controllers, dof)
        .into_iter()
        .next()
    {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Every override that names no controller of the scenario, no gain of its kind or no joint
/// of the robot (see [`check_overrides`]). One from a `[[tune.param]]` table is named by the
/// key at fault (`tune.param[1].controller`, `.kind` or `.key`).
#[must_use]
pub fn override_problems(
    overrides: &[Override],
    controllers: &[(String, String)],
    dof: usize,
) -> Vec<SpecError> {
    let mut out = Vec::new();
    for o in overrides {
        let at = |key: &str| {
            if o.origin.starts_with("tune.") {
                format!("{}.{key}", o.origin)
            } else {
                o.origin.clone()
            }
        };
        let matching: Vec<&(String, String)> = controllers
            .iter()
            .filter(|(n, k)| match &o.target {
                Target::Name(t) => t.eq_ignore_ascii_case(n),
                Target::Kind(t) => t == k,
            })
            .collect();
        if matching.is_empty() {
            let names: Vec<&str> = controllers.iter().map(|(n, _)| n.as_str()).collect();
            let (key, what) = match &o.target {
                Target::Name(n) => ("controller", format!("named \"{n}\"")),
                Target::Kind(k) => ("kind", format!("of kind \"{k}\"")),
            };
            out.push(err(
                at(key),
                format!(
                    "no controller {what} in the scenario (controllers: {})",
                    names.join(", ")
                ),
            ));
        }
        for (n, k) in matching {
            let keys = tunable(k);
            if !keys.contains(&o.key.as_str()) {
                out.push(err(
                    at("key"),
                    format!(
                        "\"{}\" is not a tunable gain of {n} ({k}); its gains are {}",
                        o.key,
                        keys.join(", ")
                    ),
                ));
                break;
            }
        }
        if let Some(j) = o.joint
            && j >= dof
        {
            out.push(err(
                at("key"),
                format!("joint {}: the robot has {dof} joints", j + 1),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_linear_maps_invert() {
        let p = Param {
            key: "kp".into(),
            joint: 0,
            low: 0.1,
            high: 1000.0,
            scale: Scale::Log,
            start: 40.0,
        };
        assert!((p.value(0.5) - 10.0).abs() < 1e-12);
        assert!((p.value(p.unit(40.0)) - 40.0).abs() < 1e-12);
        let q = Param {
            scale: Scale::Linear,
            ..p
        };
        assert!((q.value(0.5) - 500.05).abs() < 1e-9);
    }

    #[test]
    fn bounds_options_parse_and_refuse() {
        let o = parse_bounds_option("PD.kp[2]=1:1e4").unwrap();
        assert_eq!(o.target, Target::Name("PD".into()));
        assert_eq!(o.joint, Some(1));
        assert_eq!(
            o.bound,
            Bound::Range {
                low: 1.0,
                high: 1e4,
                scale: Scale::Log
            }
        );
        let o = parse_bounds_option("smc.boundary_layer=fixed").unwrap();
        assert_eq!(o.target, Target::Kind("smc".into()));
        assert_eq!(o.bound, Bound::Fixed);
        assert!(
            parse_bounds_option("PD.kp=5:1")
                .unwrap_err()
                .message
                .contains("below")
        );
        assert!(
            parse_bounds_option("PD.kp=0:1")
                .unwrap_err()
                .message
                .contains("log")
        );
        assert!(parse_bounds_option("PD.kp=0:1:linear").is_ok());
        assert!(parse_bounds_option("PD.kp=1:nan").is_err());
    }
}
