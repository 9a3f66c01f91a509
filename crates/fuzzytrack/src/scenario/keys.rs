//! Every key of a scenario file, with its type, unit, default and meaning: one table that the
//! checker ([`super::check`]) reads files against and `fuzzytrack scenario keys` prints. A
//! test compares it with the keys the parser ([`super::schema`]) accepts, so the two cannot
//! drift apart.
//!
//! A new section lives in its own file: its [`Section`] tables there, and one line in
//! [`SECTIONS`] (and its field in `schema::ScenarioFile`).

/// What a key holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    /// A number.
    Num,
    /// A whole number.
    Int,
    /// `true` or `false`.
    Bool,
    /// Any string.
    Str,
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// A number for every joint, or a list with one per joint.
    PerJoint,
    /// A list of exactly this many numbers.
    List(usize),
    /// A list of at least one number.
    Numbers,
    /// A number or `"none"`.
    Limit,
    /// A number (times the identity), a list (the diagonal) or a list of rows.
    Matrix,
    /// A sub-table of this section id.
    Table(&'static str),
    /// `"robot"` (a copy of `[robot]`) or a robot table.
    Model,
    /// A list of strings.
    Strings,
    /// A key path of the scenario, or a list of them.
    KeyPaths,
    /// Anything: read and checked by its own parser (a `[[study.param]]` list, say).
    Any,
}

impl Ty {
    /// The type for a person.
    #[must_use]
    pub fn describe(self) -> String {
        match self {
            Self::Num => "a number".into(),
            Self::Int => "a whole number".into(),
            Self::Bool => "true or false".into(),
            Self::Str => "a string".into(),
            Self::Choice(c) => format!(
                "one of {}",
                c.iter()
                    .map(|s| format!("\"{s}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Self::PerJoint => "a number, or a list with one number per joint".into(),
            Self::List(n) => format!("a list of {n} numbers"),
            Self::Numbers => "a list of numbers".into(),
            Self::Strings => "a list of strings".into(),
            Self::KeyPaths => "a key path (a string), or a list of them".into(),
            Self::Limit => "a positive number or \"none\"".into(),
            Self::Matrix => {
                "a number (times the identity), a list (the diagonal) or a list of rows".into()
            }
            Self::Table(_) => "a table".into(),
            Self::Model => "\"robot\" (a copy of [robot]) or a robot table like [robot]".into(),
            Self::Any => "see its meaning".into(),
        }
    }
}

/// One key.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// Its name.
    pub name: &'static str,
    /// What it holds.
    pub ty: Ty,
    /// Its unit (empty for none).
    pub unit: &'static str,
    /// Its default, as written in a file; `None` when it is required.
    pub default: Option<&'static str>,
    /// What it means.
    pub doc: &'static str,
}

/// A table of keys. A section with `tag` has one key set per value of the tag key.
#[derive(Debug, Clone, Copy)]
pub struct Section {
    /// Id, as used by [`Ty::Table`].
    pub id: &'static str,
    /// Where it is written (for `scenario keys`).
    pub path: &'static str,
    /// What it is.
    pub doc: &'static str,
    /// Keys common to every kind.
    pub keys: &'static [Key],
    /// The tag key (`kind`, `model`) and, per value, its own keys.
    pub tag: Option<(&'static str, &'static [Kind])>,
}

/// One value of a section's tag and its keys.
pub type Kind = (&'static str, &'static [Key]);

impl Section {
    /// The keys of this section for tag value `kind` (common keys first).
    #[must_use]
    pub fn keys_for(&self, kind: Option<&str>) -> Vec<&'static Key> {
        let mut v: Vec<&'static Key> = self.keys.iter().collect();
        if let (Some((_, kinds)), Some(k)) = (self.tag, kind)
            && let Some((_, keys)) = kinds.iter().find(|(n, _)| *n == k)
        {
            v.extend(keys.iter());
        }
        v
    }

    /// The values of the tag.
    #[must_use]
    pub fn kinds(&self) -> Vec<&'static str> {
        self.tag
            .map(|(_, k)| k.iter().map(|(n, _)| *n).collect())
            .unwrap_or_default()
    }
}

pub(super) const fn req(name: &'static str, ty: Ty, unit: &'static str, doc: &'static str) -> Key {
    Key {
        name,
        ty,
        unit,
        default: None,
        doc,
    }
}

pub(super) const fn opt(
    name: &'static str,
    ty: Ty,
    unit: &'static str,
    default: &'static str,
    doc: &'static str,
) -> Key {
    Key {
        name,
        ty,
        unit,
        default: Some(default),
        doc,
    }
}

/// Every section, the root first.
pub const SECTIONS: &[&Section] = &[
    &ROOT,
    &META,
    &SIM,
    &ROBOT,
    &PAYLOAD,
    &RIG,
    &JOINT_RIG,
    &DAC,
    &DRIVE,
    &MOTOR,
    &GEAR,
    &FRICTION,
    &SENSOR,
    &VELOCITY,
    &TRAJECTORY,
    &JOINT_TRAJECTORY,
    &INITIAL,
    &METRICS,
    &CONTROLLER,
    &super::safety::KEYS,
    &super::safety::SENSOR_KEYS,
    &super::daq::KEYS,
    &super::daq::INPUT_KEYS,
    &super::daq::OUTPUT_KEYS,
    &super::study_tune::STUDY_KEYS,
    &super::study_tune::STUDY_PARAM_KEYS,
    &super::study_tune::TUNE_KEYS,
    &super::study_tune::TUNE_PARAM_KEYS,
];

/// The section called `id`.
#[must_use]
pub fn section(id: &str) -> Option<&'static Section> {
    SECTIONS.iter().copied().find(|s| s.id == id)
}

/// The key at `path` (`rig.all.motor.resistance`, `controller[1].kp[0]`) of the file `file`
/// (whose tags, `kind = ...`, say which keys a table takes); `None` for a path the table does
/// not know. A table whose tag is not given in it (a `[[rig.joint]]` override of one key)
/// takes the key of any of its kinds.
#[must_use]
pub fn find(file: &toml::Table, path: &str) -> Option<&'static Key> {
    let mut here = Some((&ROOT, Some(file)));
    let mut found = None;
    for part in path.split('.') {
        let (sec, table) = here?;
        let mut pieces = part.split('[');
        let name = pieces.next()?;
        let index = pieces
            .next()
            .and_then(|i| i.trim_end_matches(']').parse::<usize>().ok());
        let kind = sec.tag.and_then(|(tag, _)| table?.get(tag)?.as_str());
        let key = match kind {
            Some(_) => sec.keys_for(kind).into_iter().find(|k| k.name == name),
            None => sec
                .keys
                .iter()
                .chain(
                    sec.tag
                        .into_iter()
                        .flat_map(|(_, kinds)| kinds.iter().flat_map(|(_, keys)| keys.iter())),
                )
                .find(|k| k.name == name),
        }?;
        found = Some(key);
        let value = table.and_then(|t| t.get(name));
        let value = match (value, index) {
            (Some(toml::Value::Array(a)), Some(i)) => a.get(i),
            (v, _) => v,
        };
        let table = value.and_then(toml::Value::as_table);
        here = match key.ty {
            Ty::Table(id) => Some((section(id)?, table)),
            Ty::Model => Some((&ROBOT, table)),
            _ => None,
        };
    }
    found
}

/// The file.
#[rustfmt::skip]
pub const ROOT: Section = Section {
    id: "root",
    path: "",
    doc: "a scenario file",
    keys: &[
        req("scenario", Ty::Table("scenario"), "", "name and description"),
        req("sim", Ty::Table("sim"), "", "run settings"),
        req("robot", Ty::Table("robot"), "", "the true robot"),
        opt("rig", Ty::Table("rig"), "", "an ideal torque-driven rig", "the hardware of the joints"),
        req("trajectory", Ty::Table("trajectory"), "", "the reference"),
        req("initial", Ty::Table("initial"), "", "the initial state"),
        req("metrics", Ty::Table("metrics"), "", "performance measures"),
        req("controller", Ty::Table("controller"), "", "the controllers to compare ([[controller]], one table each)"),
        opt("study", Ty::Table("study"), "", "none", "a robustness study (`fuzzytrack sweep`)"),
        opt("safety", Ty::Table("safety"), "", "none (nothing checked)", "the safety supervisor's limits"),
        opt("daq", Ty::Table("daq"), "", "none (no card)", "how a DAQ card is wired to the arm, for `control --rig comedi`"),
        opt("tune", Ty::Table("tune"), "", "none", "gain-tuning settings (`fuzzytrack tune`)"),
    ],
    tag: None,
};

/// `[scenario]`
#[rustfmt::skip]
pub const META: Section = Section {
    id: "scenario",
    path: "scenario",
    doc: "name and description",
    keys: &[
        req("name", Ty::Str, "", "short name, used for the output folder"),
        opt("description", Ty::Str, "", "\"\"", "one line"),
    ],
    tag: None,
};

/// `[sim]`
#[rustfmt::skip]
pub const SIM: Section = Section {
    id: "sim",
    path: "sim",
    doc: "run settings",
    keys: &[
        req("duration", Ty::Num, "s", "run length"),
        req("period", Ty::Num, "s", "control period"),
        req("substeps", Ty::Int, "", "integration steps per control period"),
        req("integrator", Ty::Choice(&["rk4", "heun", "euler"]), "", "integration method"),
        req("computation_delay", Ty::Bool, "", "apply each command one period late"),
        req("seed", Ty::Int, "", "seed of the sensor-noise generator"),
        req("runaway_position", Ty::Num, "rad", "|q| beyond this ends the run"),
        req("runaway_velocity", Ty::Num, "rad/s", "|qd| beyond this ends the run"),
    ],
    tag: None,
};

#[rustfmt::skip]
const GRAVITY3: Key = opt("gravity", Ty::List(3), "m/s^2", "the file's, or [0, 0, -9.81]", "gravity in the base frame");
#[rustfmt::skip]
const ARMATURE: Key = opt("armature", Ty::PerJoint, "kg m^2", "the file's", "reflected rotor inertia per joint");
#[rustfmt::skip]
const PAYLOAD_KEY: Key = opt("payload", Ty::Table("payload"), "", "none", "a point mass on the last link");

/// `[robot]`
#[rustfmt::skip]
pub const ROBOT: Section = Section {
    id: "robot",
    path: "robot",
    doc: "the true robot (also a controller's own `model` table)",
    keys: &[],
    tag: Some((
        "model",
        &[
            (
                "planar2",
                &[
                    req("mass", Ty::List(2), "kg", "link masses"),
                    req("length", Ty::List(2), "m", "link lengths"),
                    req("com", Ty::List(2), "m", "centre-of-mass distances"),
                    req("inertia", Ty::List(2), "kg m^2", "inertias about the centres of mass"),
                    req("gravity", Ty::Num, "m/s^2", "in-plane gravity; 0 for a horizontal arm"),
                    opt("payload", Ty::Num, "kg", "0", "point mass at the tip of link 2"),
                ],
            ),
            (
                "urdf",
                &[
                    req("file", Ty::Str, "", "URDF file, relative to the scenario file"),
                    opt("tip", Ty::Str, "", "the only leaf", "tip link of a branching tree"),
                    GRAVITY3,
                    ARMATURE,
                    PAYLOAD_KEY,
                ],
            ),
            (
                "dh",
                &[
                    req("file", Ty::Str, "", "DH table (TOML), relative to the scenario file"),
                    GRAVITY3,
                    ARMATURE,
                    PAYLOAD_KEY,
                ],
            ),
            (
                "builtin",
                &[
                    req("name", Ty::Str, "", "a built-in robot (`fuzzytrack robots`)"),
                    GRAVITY3,
                    ARMATURE,
                    PAYLOAD_KEY,
                ],
            ),
        ],
    )),
};

/// `payload = { ... }` of a chain robot.
#[rustfmt::skip]
pub const PAYLOAD: Section = Section {
    id: "payload",
    path: "robot.payload",
    doc: "a point mass carried by the last link",
    keys: &[
        req("mass", Ty::Num, "kg", "its mass"),
        req("position", Ty::List(3), "m", "its position in the last link's frame"),
    ],
    tag: None,
};

/// `[rig]`
#[rustfmt::skip]
pub const RIG: Section = Section {
    id: "rig",
    path: "rig",
    doc: "the joints' hardware: `all` for every joint, `joint` to override it per joint",
    keys: &[
        opt("all", Ty::Table("joint_rig"), "", "ideal hardware", "hardware shared by every joint"),
        opt("joint", Ty::Table("joint_rig"), "", "none", "[[rig.joint]]: one table per joint, each key overriding rig.all"),
    ],
    tag: None,
};

/// `[rig.all]` and `[[rig.joint]]`
#[rustfmt::skip]
pub const JOINT_RIG: Section = Section {
    id: "joint_rig",
    path: "rig.all",
    doc: "one joint's hardware (the same keys in [[rig.joint]])",
    keys: &[
        opt("dac", Ty::Table("dac"), "", "an ideal DAC (no limit, no quantisation)", "the command's converter"),
        opt("drive", Ty::Table("drive"), "", "kind = \"torque\", gain = 1, limit = \"none\"", "the power stage"),
        opt("motor", Ty::Table("motor"), "", "none (h_bridge drives need one)", "the DC motor"),
        opt("gear", Ty::Table("gear"), "", "none (h_bridge drives need one)", "the gearbox"),
        opt("friction", Ty::Table("friction"), "", "no friction", "joint friction"),
        opt("sensor", Ty::Table("sensor"), "", "kind = \"exact\"", "the position sensor"),
        opt("velocity", Ty::Table("velocity"), "", "kind = \"exact\"", "the velocity estimate"),
    ],
    tag: None,
};

/// `dac`
#[rustfmt::skip]
pub const DAC: Section = Section {
    id: "dac",
    path: "rig.all.dac",
    doc: "the command's digital-to-analogue converter",
    keys: &[
        req("limit", Ty::Limit, "command unit", "output limit, or \"none\""),
        req("bits", Ty::Int, "", "resolution; 0 for ideal"),
        req("range", Ty::Num, "command unit", "half span of the quantiser"),
    ],
    tag: None,
};

/// `drive`
#[rustfmt::skip]
pub const DRIVE: Section = Section {
    id: "drive",
    path: "rig.all.drive",
    doc: "the power stage",
    keys: &[],
    tag: Some((
        "kind",
        &[
            (
                "h_bridge",
                &[
                    req("gain", Ty::Num, "V/V", "voltage gain"),
                    req("supply_volts", Ty::Num, "V", "supply voltage"),
                    req("dead_zone_volts", Ty::Num, "V", "input dead zone"),
                ],
            ),
            (
                "torque",
                &[
                    req("gain", Ty::Num, "N m per command unit", "torque gain"),
                    req("limit", Ty::Limit, "N m", "torque limit, or \"none\""),
                ],
            ),
        ],
    )),
};

/// `motor`
#[rustfmt::skip]
pub const MOTOR: Section = Section {
    id: "motor",
    path: "rig.all.motor",
    doc: "the DC motor (h_bridge drives)",
    keys: &[
        req("resistance", Ty::Num, "ohm", "armature resistance"),
        req("inductance", Ty::Num, "H", "armature inductance; 0 for a quasi-static current"),
        req("torque_constant", Ty::Num, "N m/A", "torque constant"),
        req("back_emf_constant", Ty::Num, "V s/rad", "back-EMF constant"),
        req("rotor_inertia", Ty::Num, "kg m^2", "rotor inertia"),
    ],
    tag: None,
};

/// `gear`
#[rustfmt::skip]
pub const GEAR: Section = Section {
    id: "gear",
    path: "rig.all.gear",
    doc: "the gearbox (h_bridge drives)",
    keys: &[
        req("ratio", Ty::Num, "", "reduction ratio"),
        req("backlash_deg", Ty::Num, "deg at the joint", "dead travel; 0 for none"),
        req("stiffness", Ty::Num, "N m/rad", "contact stiffness (with backlash)"),
        req("damping", Ty::Num, "N m s/rad", "contact damping (with backlash)"),
    ],
    tag: None,
};

/// `friction`
#[rustfmt::skip]
pub const FRICTION: Section = Section {
    id: "friction",
    path: "rig.all.friction",
    doc: "joint friction",
    keys: &[
        req("model", Ty::Choice(&["smooth", "stick_slip"]), "", "tanh-smoothed or Karnopp stick-slip"),
        req("viscous", Ty::Num, "N m s/rad", "viscous coefficient"),
        req("coulomb", Ty::Num, "N m", "Coulomb friction"),
        req("static", Ty::Num, "N m", "static (breakaway) friction"),
        req("stribeck_velocity", Ty::Num, "rad/s", "speed over which static friction decays"),
        req("zero_velocity", Ty::Num, "rad/s", "smoothing width, or stick band"),
    ],
    tag: None,
};

/// `sensor`
#[rustfmt::skip]
pub const SENSOR: Section = Section {
    id: "sensor",
    path: "rig.all.sensor",
    doc: "the position sensor",
    keys: &[],
    tag: Some((
        "kind",
        &[
            (
                "potentiometer",
                &[
                    req("volts_per_deg", Ty::Num, "V/deg", "sensitivity"),
                    req("span_deg", Ty::Num, "deg", "electrical span (the reading saturates beyond half of it)"),
                    req("adc_bits", Ty::Int, "", "ADC resolution; 0 for ideal"),
                    req("adc_range_volts", Ty::Num, "V", "ADC half span"),
                    req("offset_volts", Ty::Num, "V", "ADC offset error"),
                    req("gain_error", Ty::Num, "", "ADC gain error"),
                    req("noise_rms_volts", Ty::Num, "V", "input noise, standard deviation"),
                ],
            ),
            (
                "encoder",
                &[req("counts_per_rev", Ty::Num, "counts per joint revolution", "resolution")],
            ),
            ("exact", &[]),
        ],
    )),
};

/// `velocity`
#[rustfmt::skip]
pub const VELOCITY: Section = Section {
    id: "velocity",
    path: "rig.all.velocity",
    doc: "the velocity estimate the controller sees",
    keys: &[],
    tag: Some((
        "kind",
        &[
            ("backward_difference", &[]),
            (
                "filtered",
                &[req("cutoff_hz", Ty::Num, "Hz", "first-order low-pass cut-off")],
            ),
            ("exact", &[]),
        ],
    )),
};

/// `[trajectory]`
#[rustfmt::skip]
pub const TRAJECTORY: Section = Section {
    id: "trajectory",
    path: "trajectory",
    doc: "the reference: `all` for every joint, `joint` per joint",
    keys: &[
        opt("all", Ty::Table("joint_trajectory"), "", "none", "the profile of every joint"),
        opt("joint", Ty::Table("joint_trajectory"), "", "none", "[[trajectory.joint]]: one per joint, overriding trajectory.all"),
    ],
    tag: None,
};

/// `[trajectory.all]` and `[[trajectory.joint]]`
#[rustfmt::skip]
pub const JOINT_TRAJECTORY: Section = Section {
    id: "joint_trajectory",
    path: "trajectory.all",
    doc: "one joint's reference (held after its end)",
    keys: &[],
    tag: Some((
        "kind",
        &[
            (
                "cubic",
                &[
                    req("start_deg", Ty::Num, "deg", "start position"),
                    req("end_deg", Ty::Num, "deg", "end position"),
                    opt("v_start_deg_s", Ty::Num, "deg/s", "0", "start velocity"),
                    opt("v_end_deg_s", Ty::Num, "deg/s", "0", "end velocity"),
                    req("duration", Ty::Num, "s", "length of the move"),
                ],
            ),
            (
                "quintic",
                &[
                    req("start_deg", Ty::Num, "deg", "start position"),
                    req("end_deg", Ty::Num, "deg", "end position"),
                    opt("v_start_deg_s", Ty::Num, "deg/s", "0", "start velocity"),
                    opt("v_end_deg_s", Ty::Num, "deg/s", "0", "end velocity"),
                    opt("a_start_deg_s2", Ty::Num, "deg/s^2", "0", "start acceleration"),
                    opt("a_end_deg_s2", Ty::Num, "deg/s^2", "0", "end acceleration"),
                    req("duration", Ty::Num, "s", "length of the move"),
                ],
            ),
            (
                "lspb",
                &[
                    req("start_deg", Ty::Num, "deg", "start position"),
                    req("end_deg", Ty::Num, "deg", "end position"),
                    req("duration", Ty::Num, "s", "length of the move"),
                    opt("cruise_velocity_deg_s", Ty::Num, "deg/s", "none (give this or blend_fraction)", "cruise speed"),
                    opt("blend_fraction", Ty::Num, "", "none (give this or cruise_velocity_deg_s)", "blend time as a fraction of the duration"),
                ],
            ),
            (
                "sinusoid",
                &[
                    req("offset_deg", Ty::Num, "deg", "centre"),
                    req("amplitude_deg", Ty::Num, "deg", "amplitude"),
                    req("frequency_hz", Ty::Num, "Hz", "frequency"),
                    opt("phase_deg", Ty::Num, "deg", "0", "phase"),
                    opt("duration", Ty::Num, "s", "none (forever)", "end time, held afterwards"),
                ],
            ),
            (
                "fourier",
                &[
                    req("offset_deg", Ty::Num, "deg", "centre q0"),
                    req("frequency_hz", Ty::Num, "Hz", "base frequency f"),
                    req("sin_deg", Ty::Numbers, "deg", "sine amplitudes of harmonics 1, 2, ... (as many as cos_deg)"),
                    req("cos_deg", Ty::Numbers, "deg", "cosine amplitudes of harmonics 1, 2, ..."),
                    opt("duration", Ty::Num, "s", "none (forever)", "end time, held afterwards"),
                ],
            ),
            (
                "constant",
                &[req("position_deg", Ty::Num, "deg", "the position")],
            ),
        ],
    )),
};

/// `[initial]`
#[rustfmt::skip]
pub const INITIAL: Section = Section {
    id: "initial",
    path: "initial",
    doc: "the initial state",
    keys: &[
        req("q_deg", Ty::PerJoint, "deg", "joint positions"),
        req("qd_deg_s", Ty::PerJoint, "deg/s", "joint velocities"),
    ],
    tag: None,
};

/// `[metrics]`
#[rustfmt::skip]
pub const METRICS: Section = Section {
    id: "metrics",
    path: "metrics",
    doc: "performance measures",
    keys: &[
        req("window_start", Ty::Num, "s", "start of the measure window"),
        opt("window_end", Ty::Num, "s", "the end of the run", "end of the measure window"),
        req("settling_fraction", Ty::Num, "", "settling band as a fraction of |e(0)|"),
        req("settling_floor_deg", Ty::Num, "deg", "smallest settling band"),
        opt("settling_hold", Ty::Num, "s", "1", "time inside the band, before the end of the window, for a run to count as settled"),
    ],
    tag: None,
};

#[rustfmt::skip]
const NAME: Key = opt("name", Ty::Str, "", "the kind in capitals (PD, FLC, ...)", "display name, unique, used in file names");
#[rustfmt::skip]
const MODEL: Key = req("model", Ty::Model, "", "the controller's own model of the robot");

/// `[[controller]]`
#[rustfmt::skip]
pub const CONTROLLER: Section = Section {
    id: "controller",
    path: "controller",
    doc: "one controller ([[controller]]); commands are in the drive's unit (V or N m)",
    keys: &[NAME],
    tag: Some((
        "kind",
        &[
            (
                "pd",
                &[
                    req("kp", Ty::PerJoint, "command unit/rad", "proportional gain"),
                    req("kd", Ty::PerJoint, "command unit s/rad", "derivative gain"),
                ],
            ),
            (
                "flc",
                &[
                    req("a_u", Ty::PerJoint, "command unit", "output scale"),
                    req("a_ep", Ty::PerJoint, "1/rad", "position-error scale"),
                    req("a_ev", Ty::PerJoint, "s/rad", "velocity-error scale"),
                ],
            ),
            (
                "ctc",
                &[
                    req("kp", Ty::PerJoint, "1/s^2", "position gain"),
                    req("kv", Ty::PerJoint, "1/s", "velocity gain"),
                    MODEL,
                ],
            ),
            (
                "fis",
                &[
                    req("file", Ty::Str, "", "rule base: a path relative to the scenario file, or builtin:NAME"),
                    req("e_scale", Ty::PerJoint, "1/rad", "scale of e into input 1"),
                    req("ed_scale", Ty::PerJoint, "s/rad", "scale of ed into input 2"),
                    req("output_scale", Ty::PerJoint, "command unit", "output scale"),
                    req("output_sign", Ty::Choice(&["command", "paper"]), "", "\"paper\": the output is eq. 25's u, the command its negative"),
                ],
            ),
            (
                "pd_gravity",
                &[
                    req("kp", Ty::PerJoint, "command unit/rad", "proportional gain"),
                    req("kd", Ty::PerJoint, "command unit s/rad", "derivative gain"),
                    MODEL,
                ],
            ),
            (
                "smc",
                &[
                    req("c1", Ty::PerJoint, "1/s", "surface: ed + c1 e + c2 int(e)"),
                    req("c2", Ty::PerJoint, "1/s^2", "integral weight of the surface"),
                    req("k", Ty::PerJoint, "rad/s^2", "switching gain"),
                    req("boundary_layer", Ty::PerJoint, "rad/s", "saturation width phi"),
                    req("estimate", Ty::Choice(&["constant", "model"]), "", "constant M_hat, h_hat, or the model's"),
                    opt("m_hat", Ty::Matrix, "kg m^2", "none (needed with estimate = \"constant\")", "constant inertia estimate"),
                    opt("h_hat", Ty::PerJoint, "N m", "none (needed with estimate = \"constant\")", "constant bias estimate"),
                    opt("model", Ty::Model, "", "none (needed with estimate = \"model\")", "the controller's own model of the robot"),
                ],
            ),
        ],
    )),
};
