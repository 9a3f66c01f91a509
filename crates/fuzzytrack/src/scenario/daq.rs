//! The `[daq]` section: how a data-acquisition card is wired to the arm, for
//! `fuzzytrack control --rig comedi` (see [`crate::hardware::daq`]). Absent, the scenario has
//! no card. A number applies to every joint, a list gives one per joint:
//!
//! ```toml
//! [daq]
//! device = "/dev/comedi0"        # the PCI-DAS6014 (driver cb_pcidas64)
//!
//! [daq.input]                    # the potentiometers: analog input
//! subdevice = 0
//! channels = [0, 1]              # joint 1, joint 2
//! range = 0                      # index in the card's range table (0: +-10 V)
//! aref = "ground"                # "ground" (single-ended), "common", "diff" or "other"
//! volts_per_deg = 0.033          # the pot's gain; negative if the volts fall as q rises
//! offset_volts = [0.0, 0.0]      # volts read with the joint at q = 0
//!
//! [daq.output]                   # the motor drives: analog output
//! subdevice = 1
//! channels = [0, 1]
//! range = 0
//! aref = "ground"
//! volts_per_command = 1.0        # DAC volts per unit of command (1: commands are volts)
//! offset_volts = 0.0             # DAC volts at the zero command (nulls a drive's offset)
//! ```
//!
//! The angle of a joint is `q = (v - offset_volts) / volts_per_deg` degrees, `v` the volts of
//! its ADC counts on the channel's range; a command `u` is put out as
//! `offset_volts + volts_per_command u` volts, clipped to the output range.

use serde::Deserialize;

use super::build::per_joint;
use super::keys::{Key, Section, Ty, opt, req};
use super::schema::PerJoint;
use crate::error::ParamError;
use crate::hardware::daq::{Aref, DaqConfig, DaqSide};

/// `[daq]` in the key table (`fuzzytrack scenario keys daq`).
#[rustfmt::skip]
pub const KEYS: Section = Section {
    id: "daq",
    path: "daq",
    doc: "how a data-acquisition card is wired to the arm, for `control --rig comedi` \
          (absent: no card); a number applies to every joint, a list gives one per joint",
    keys: &[
        req("device", Ty::Str, "", "the card's device file, e.g. \"/dev/comedi0\""),
        req("input", Ty::Table("daq.input"), "", "the position sensors: analog input"),
        req("output", Ty::Table("daq.output"), "", "the drives: analog output"),
    ],
    tag: None,
};

/// The keys `[daq.input]` and `[daq.output]` share, before the side's own two.
#[rustfmt::skip]
const SIDE: [Key; 4] = [
    req("subdevice", Ty::Int, "", "subdevice number on the card"),
    req("channels", Ty::Numbers, "", "one channel per joint, joint 1 first"),
    opt("range", Ty::Int, "", "0", "index in the card's range table of the subdevice"),
    opt("aref", Ty::Choice(&["ground", "common", "diff", "other"]), "", "\"ground\"", "analog reference: single-ended (ground), common, differential or other"),
];

/// `[daq.input]` in the key table.
#[rustfmt::skip]
pub const INPUT_KEYS: Section = Section {
    id: "daq.input",
    path: "daq.input",
    doc: "the position sensors: analog input, q = (v - offset_volts) / volts_per_deg degrees",
    keys: &[
        SIDE[0],
        SIDE[1],
        SIDE[2],
        SIDE[3],
        req("volts_per_deg", Ty::PerJoint, "V/deg", "the sensor's gain; negative if the volts fall as q rises"),
        req("offset_volts", Ty::PerJoint, "V", "volts read with the joint at q = 0"),
    ],
    tag: None,
};

/// `[daq.output]` in the key table.
#[rustfmt::skip]
pub const OUTPUT_KEYS: Section = Section {
    id: "daq.output",
    path: "daq.output",
    doc: "the drives: analog output, offset_volts + volts_per_command u volts for a command u, \
          clipped to the range",
    keys: &[
        SIDE[0],
        SIDE[1],
        SIDE[2],
        SIDE[3],
        req("volts_per_command", Ty::PerJoint, "V per command unit", "output volts per unit of command (1: commands are volts)"),
        req("offset_volts", Ty::PerJoint, "V", "output volts at the zero command (nulls a drive's offset)"),
    ],
    tag: None,
};

/// `[daq]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaqSection {
    /// Device file.
    pub device: String,
    /// The potentiometers.
    pub input: InputSection,
    /// The drives.
    pub output: OutputSection,
}

/// `[daq.input]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSection {
    /// Subdevice number.
    pub subdevice: i64,
    /// One channel per joint.
    pub channels: Vec<i64>,
    /// Range index (default 0).
    #[serde(default)]
    pub range: i64,
    /// Analog reference (default `"ground"`).
    #[serde(default)]
    pub aref: Option<String>,
    /// [V/deg]
    pub volts_per_deg: PerJoint,
    /// [V]
    pub offset_volts: PerJoint,
}

/// `[daq.output]`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Subdevice number.
    pub subdevice: i64,
    /// One channel per joint.
    pub channels: Vec<i64>,
    /// Range index (default 0).
    #[serde(default)]
    pub range: i64,
    /// Analog reference (default `"ground"`).
    #[serde(default)]
    pub aref: Option<String>,
    /// [V per command unit]
    pub volts_per_command: PerJoint,
    /// [V]
    pub offset_volts: PerJoint,
}

fn index(key: &str, v: i64) -> Result<u32, ParamError> {
    u32::try_from(v).map_err(|_| ParamError::new(key, v, "must be a whole number, 0 or more"))
}

fn aref(key: &str, v: Option<&str>) -> Result<Aref, ParamError> {
    match v {
        None => Ok(Aref::Ground),
        Some(name) => Aref::from_name(name).ok_or_else(|| {
            ParamError::new(
                key,
                format!("\"{name}\""),
                "must be \"ground\", \"common\", \"diff\" or \"other\"",
            )
        }),
    }
}

fn finite(key: &str, xs: &[f64], nonzero: bool) -> Result<(), ParamError> {
    for (i, &x) in xs.iter().enumerate() {
        if !x.is_finite() || (nonzero && x == 0.0) {
            let rule = if nonzero {
                "must be a finite, non-zero gain"
            } else {
                "must be finite"
            };
            return Err(ParamError::new(format!("{key}[{i}]"), x, rule));
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn side(
    which: &str,
    subdevice: i64,
    channels: &[i64],
    range: i64,
    aref_name: Option<&str>,
    (gain_key, gain): (&str, &PerJoint),
    offset: &PerJoint,
    n: usize,
) -> Result<DaqSide, ParamError> {
    let k = |name: &str| format!("{which}.{name}");
    if channels.len() != n {
        return Err(ParamError::new(
            k("channels"),
            format!("{} channels", channels.len()),
            format!("must name one channel per joint ({n})"),
        ));
    }
    let chans = channels
        .iter()
        .enumerate()
        .map(|(i, &c)| index(&format!("{}[{i}]", k("channels")), c))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, c) in chans.iter().enumerate() {
        if chans[..i].contains(c) {
            return Err(ParamError::new(
                format!("{}[{i}]", k("channels")),
                c,
                "is wired to two joints",
            ));
        }
    }
    let gain_v = per_joint(&k(gain_key), gain, n)?;
    finite(&k(gain_key), &gain_v, true)?;
    let offset_v = per_joint(&k("offset_volts"), offset, n)?;
    finite(&k("offset_volts"), &offset_v, false)?;
    Ok(DaqSide {
        subdevice: index(&k("subdevice"), subdevice)?,
        channels: chans,
        range: index(&k("range"), range)?,
        aref: aref(&k("aref"), aref_name)?,
        gain: gain_v,
        offset_volts: offset_v,
    })
}

/// The card's wiring for `dof` joints; keys in errors start with `daq`. The input gain is
/// converted to volts per radian.
///
/// # Errors
/// A [`ParamError`] naming the key, the value and the rule.
pub fn build(s: Option<&DaqSection>, dof: usize) -> Result<Option<DaqConfig>, ParamError> {
    let Some(s) = s else {
        return Ok(None);
    };
    let within = |e: ParamError| e.within("daq");
    if s.device.is_empty() {
        return Err(within(ParamError::new(
            "device",
            "\"\"",
            "must name a device file",
        )));
    }
    let i = &s.input;
    let mut input = side(
        "input",
        i.subdevice,
        &i.channels,
        i.range,
        i.aref.as_deref(),
        ("volts_per_deg", &i.volts_per_deg),
        &i.offset_volts,
        dof,
    )
    .map_err(within)?;
    for g in &mut input.gain {
        *g = g.to_degrees();
    }
    let o = &s.output;
    let output = side(
        "output",
        o.subdevice,
        &o.channels,
        o.range,
        o.aref.as_deref(),
        ("volts_per_command", &o.volts_per_command),
        &o.offset_volts,
        dof,
    )
    .map_err(within)?;
    Ok(Some(DaqConfig {
        device: s.device.clone(),
        input,
        output,
    }))
}
