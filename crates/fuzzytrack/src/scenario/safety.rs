//! The `[safety]` section: the safety supervisor's limits (see [`crate::safety`]).
//!
//! Absent, nothing is checked. Every limit is optional; a number applies to every joint, a
//! list gives one per joint. Angles in degrees, commands in the drive's unit (V or N m):
//!
//! ```toml
//! [safety]
//! safe_command = "zero"            # or "hold": what the drive is left at after a trip
//! position_min_deg = -150.0        # measured position limits
//! position_max_deg = 150.0
//! velocity_max_deg_s = 300.0       # |estimated velocity|
//! tracking_error_max_deg = 30.0    # |q_ref - q_meas|
//! command_max = 10.0               # |u|
//! command_slew_max = 20000.0       # |du/dt| [unit/s]
//! command_violation = "clamp"      # or "trip"
//! watchdog_periods = 5             # periods in a row without a fresh sample
//!
//! [safety.sensor]
//! min_deg = -150.0                 # plausible range of the reading
//! max_deg = 150.0
//! jump_max_deg = 5.0               # largest change in one period
//! stuck_periods = 200              # unchanged for this many samples ...
//! stuck_command = 2.0              # ... while |u| >= this on each: stuck
//! ```

use serde::Deserialize;

use super::build::per_joint;
use super::keys::{Section, Ty, opt};
use super::schema::PerJoint;
use crate::error::ParamError;
use crate::safety::{CommandViolation, SafeCommand, SafetyConfig};

/// `[safety]` in the key table (`fuzzytrack scenario keys safety`).
#[rustfmt::skip]
pub const KEYS: Section = Section {
    id: "safety",
    path: "safety",
    doc: "the safety supervisor's limits, each optional: a number for every joint or a list \
          with one per joint (absent: nothing checked)",
    keys: &[
        opt("safe_command", Ty::Choice(&["zero", "hold"]), "", "\"zero\"", "what the drive is left at after a trip"),
        opt("position_min_deg", Ty::PerJoint, "deg", "none", "lowest measured position"),
        opt("position_max_deg", Ty::PerJoint, "deg", "none", "highest measured position"),
        opt("velocity_max_deg_s", Ty::PerJoint, "deg/s", "none", "largest |estimated velocity|"),
        opt("tracking_error_max_deg", Ty::PerJoint, "deg", "none", "largest |q_ref - q_meas|"),
        opt("command_max", Ty::PerJoint, "V or N m", "none", "largest |command|, in the drive's unit"),
        opt("command_slew_max", Ty::PerJoint, "V/s or N m/s", "none", "largest |change of the command| per second"),
        opt("command_violation", Ty::Choice(&["clamp", "trip"]), "", "\"clamp\"", "a command beyond command_max or command_slew_max: clamp it, or trip"),
        opt("watchdog_periods", Ty::Int, "", "none", "periods in a row without a fresh sample that trip"),
        opt("sensor", Ty::Table("safety.sensor"), "", "none", "plausibility of the position readings"),
    ],
    tag: None,
};

/// `[safety.sensor]` in the key table.
#[rustfmt::skip]
pub const SENSOR_KEYS: Section = Section {
    id: "safety.sensor",
    path: "safety.sensor",
    doc: "plausibility of the position readings, each optional (absent: not checked)",
    keys: &[
        opt("min_deg", Ty::PerJoint, "deg", "none", "lowest plausible reading"),
        opt("max_deg", Ty::PerJoint, "deg", "none", "highest plausible reading"),
        opt("jump_max_deg", Ty::PerJoint, "deg", "none", "largest change of a reading in one period"),
        opt("stuck_periods", Ty::Int, "", "none", "a reading unchanged for this many periods while |command| >= stuck_command is stuck"),
        opt("stuck_command", Ty::PerJoint, "V or N m", "none", "the command above which an unchanging reading counts as stuck"),
    ],
    tag: None,
};

/// `[safety]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetySection {
    /// `"zero"` (default) or `"hold"`.
    #[serde(default)]
    pub safe_command: Option<String>,
    /// [deg]
    pub position_min_deg: Option<PerJoint>,
    /// [deg]
    pub position_max_deg: Option<PerJoint>,
    /// [deg/s]
    pub velocity_max_deg_s: Option<PerJoint>,
    /// [deg]
    pub tracking_error_max_deg: Option<PerJoint>,
    /// [drive unit]
    pub command_max: Option<PerJoint>,
    /// [drive unit/s]
    pub command_slew_max: Option<PerJoint>,
    /// `"clamp"` (default) or `"trip"`.
    #[serde(default)]
    pub command_violation: Option<String>,
    /// Periods.
    pub watchdog_periods: Option<i64>,
    /// Sensor plausibility.
    #[serde(default)]
    pub sensor: Option<SensorSafetySection>,
}

/// `[safety.sensor]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSafetySection {
    /// [deg]
    pub min_deg: Option<PerJoint>,
    /// [deg]
    pub max_deg: Option<PerJoint>,
    /// [deg per period]
    pub jump_max_deg: Option<PerJoint>,
    /// Samples.
    pub stuck_periods: Option<i64>,
    /// [drive unit]
    pub stuck_command: Option<PerJoint>,
}

/// The supervisor's settings for `dof` joints; keys in errors start with `safety`.
///
/// # Errors
/// A [`ParamError`] naming the key, the value and the rule.
pub fn build(s: Option<&SafetySection>, dof: usize) -> Result<SafetyConfig, ParamError> {
    let Some(s) = s else {
        return Ok(SafetyConfig::default());
    };
    // Checked in the file's units first, so that an error quotes the value as written.
    let as_written = build_section(s, dof, 1.0).map_err(|e| e.within("safety"))?;
    as_written
        .validate(dof)
        .map_err(|e| file_names(e).within("safety"))?;
    build_section(s, dof, 1f64.to_radians()).map_err(|e| e.within("safety"))
}

/// The supervisor's key names as the file spells them (with their units).
fn file_names(e: ParamError) -> ParamError {
    const NAMES: [(&str, &str); 7] = [
        ("position_min", "position_min_deg"),
        ("position_max", "position_max_deg"),
        ("velocity_max", "velocity_max_deg_s"),
        ("tracking_error_max", "tracking_error_max_deg"),
        ("sensor.min", "sensor.min_deg"),
        ("sensor.max", "sensor.max_deg"),
        ("sensor.jump_max", "sensor.jump_max_deg"),
    ];
    let rename = |text: &str| {
        let mut out = text.to_owned();
        for (lib, file) in NAMES {
            // Whole names only: `position_min[0]`, not the `position_min` of `position_min_deg`.
            out = out.replace(&format!("{lib}["), &format!("{file}["));
            if out == lib {
                out = file.to_owned();
            }
        }
        out
    };
    ParamError {
        key: rename(&e.key),
        value: e.value,
        rule: rename(&e.rule),
    }
}

fn build_section(s: &SafetySection, n: usize, deg: f64) -> Result<SafetyConfig, ParamError> {
    let list = |key: &str, v: &Option<PerJoint>, scale: f64| -> Result<_, ParamError> {
        v.as_ref()
            .map(|v| {
                Ok(per_joint(key, v, n)?
                    .into_iter()
                    .map(|x| x * scale)
                    .collect())
            })
            .transpose()
    };
    let count = |key: &str, v: Option<i64>| -> Result<Option<u32>, ParamError> {
        v.map(|p| {
            u32::try_from(p).ok().filter(|p| *p >= 1).ok_or_else(|| {
                ParamError::new(key, p, "must be a whole number of periods, at least 1")
            })
        })
        .transpose()
    };
    let safe_command = match s.safe_command.as_deref() {
        None | Some("zero") => SafeCommand::Zero,
        Some("hold") => SafeCommand::Hold,
        Some(other) => {
            return Err(ParamError::new(
                "safe_command",
                format!("\"{other}\""),
                "must be \"zero\" or \"hold\"",
            ));
        }
    };
    let command_violation = match s.command_violation.as_deref() {
        None | Some("clamp") => CommandViolation::Clamp,
        Some("trip") => CommandViolation::Trip,
        Some(other) => {
            return Err(ParamError::new(
                "command_violation",
                format!("\"{other}\""),
                "must be \"clamp\" or \"trip\"",
            ));
        }
    };
    let sensor = s.sensor.clone().unwrap_or_default();
    Ok(SafetyConfig {
        safe_command,
        position_min: list("position_min_deg", &s.position_min_deg, deg)?,
        position_max: list("position_max_deg", &s.position_max_deg, deg)?,
        velocity_max: list("velocity_max_deg_s", &s.velocity_max_deg_s, deg)?,
        tracking_error_max: list("tracking_error_max_deg", &s.tracking_error_max_deg, deg)?,
        command_max: list("command_max", &s.command_max, 1.0)?,
        command_slew_max: list("command_slew_max", &s.command_slew_max, 1.0)?,
        command_violation,
        sensor_min: list("sensor.min_deg", &sensor.min_deg, deg)?,
        sensor_max: list("sensor.max_deg", &sensor.max_deg, deg)?,
        sensor_jump_max: list("sensor.jump_max_deg", &sensor.jump_max_deg, deg)?,
        stuck_periods: count("sensor.stuck_periods", sensor.stuck_periods)?,
        stuck_command: list("sensor.stuck_command", &sensor.stuck_command, 1.0)?,
        watchdog_periods: count("watchdog_periods", s.watchdog_periods)?,
    })
}
