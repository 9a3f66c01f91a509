//! `[study]`, `[study.param]`, `[tune]` and `[tune.param]` in the key table (`fuzzytrack
//! scenario keys study`). Their parsers read the raw tables by hand (`fuzzytrack::study::spec`,
//! `fuzzytrack::tune::spec`); the units and defaults here are theirs. The checker reads the
//! plain keys of `[study]` and `[tune]`; each `[[study.param]]` and `[[tune.param]]` table is
//! checked by its parser, which names the key path.

use super::keys::{Key, Kind, Section, Ty, opt, req};

/// `[study]` in the key table.
pub const STUDY_KEYS: Section = Section {
    id: "study",
    path: "study",
    doc: "a robustness study over this scenario (`fuzzytrack sweep`; a plain run ignores it)",
    keys: &[
        req(
            "seed",
            Ty::Int,
            "",
            "master seed of every draw, so that the study can be repeated",
        ),
        opt(
            "trials",
            Ty::Int,
            "",
            "none (give --trials)",
            "trial count for random and lhs (--trials overrides; not for grid)",
        ),
        opt(
            "sampling",
            Ty::Choice(&["random", "lhs", "grid"]),
            "",
            "\"random\"",
            "how trials are drawn (grid: one parameter point at a time)",
        ),
        opt(
            "repeats",
            Ty::Int,
            "",
            "1",
            "grid only: trials per grid point (noise realisations)",
        ),
        opt(
            "noise",
            Ty::Choice(&["per_trial", "fixed"]),
            "",
            "\"per_trial\"",
            "sensor-noise seed: drawn per trial, or sim.seed",
        ),
        opt(
            "controller_model",
            Ty::Choice(&["nominal", "truth"]),
            "",
            "\"nominal\"",
            "what model = \"robot\" controllers see: the nominal or the perturbed robot",
        ),
        opt(
            "failure_rms_deg",
            Ty::Num,
            "deg",
            "none",
            "a run whose RMS error exceeds this on any joint fails",
        ),
        opt(
            "failure_max_deg",
            Ty::Num,
            "deg",
            "none",
            "a run whose maximum error exceeds this on any joint fails",
        ),
        opt(
            "bootstrap",
            Ty::Int,
            "",
            "2000",
            "bootstrap resamples of the confidence intervals (at least 100)",
        ),
        req(
            "param",
            Ty::Any,
            "",
            "the uncertain parameters, one [[study.param]] table each (keys: [study.param])",
        ),
    ],
    tag: None,
};

const PARAM_LOW: Key = opt(
    "low",
    Ty::Num,
    "the key's unit",
    "none (not truncated)",
    "lower end of the support",
);
const PARAM_HIGH: Key = opt(
    "high",
    Ty::Num,
    "the key's unit",
    "none (not truncated)",
    "upper end of the support",
);

/// The keys of each `dist` of a `[[study.param]]`.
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
            opt(
                "low",
                Ty::Num,
                "the key's unit",
                "0",
                "lower end of the support",
            ),
            PARAM_HIGH,
        ],
    ),
    (
        "choice",
        &[
            req(
                "values",
                Ty::Any,
                "",
                "a list of any TOML values (numbers, strings, tables), equally likely",
            ),
            opt(
                "labels",
                Ty::Strings,
                "",
                "the values",
                "one column label per value",
            ),
        ],
    ),
    (
        "grid",
        &[
            opt(
                "values",
                Ty::Numbers,
                "the key's unit",
                "none (low, high, steps)",
                "the points, or instead:",
            ),
            opt("low", Ty::Num, "the key's unit", "none", "first point"),
            opt("high", Ty::Num, "the key's unit", "none", "last point"),
            opt(
                "steps",
                Ty::Int,
                "",
                "2",
                "evenly spaced points from low to high (both ends included)",
            ),
        ],
    ),
];

/// `[[study.param]]` in the key table.
pub const STUDY_PARAM_KEYS: Section = Section {
    id: "study.param",
    path: "study.param",
    doc: "one uncertain parameter ([[study.param]], one table each); values in the key's unit, \
          or a factor (apply = \"scale\") or an offset (apply = \"add\")",
    keys: &[
        req(
            "key",
            Ty::Str,
            "",
            "key path, e.g. \"rig.all.friction.coulomb\" (or a list of them, each gets the same draw)",
        ),
        opt(
            "apply",
            Ty::Choice(&["set", "scale", "add"]),
            "",
            "\"set\"",
            "the draw replaces the value, scales it or is added to it",
        ),
        opt("name", Ty::Str, "", "the key", "column name in the results"),
    ],
    tag: Some(("dist", STUDY_DISTS)),
};

/// `[tune]` in the key table.
pub const TUNE_KEYS: Section = Section {
    id: "tune",
    path: "tune",
    doc: "gain-tuning settings (`fuzzytrack tune`; a plain run ignores it)",
    keys: &[
        opt(
            "span_decades",
            Ty::Num,
            "decades",
            "2.0",
            "default range of every tuned gain g: [g / 10^span, g * 10^span], on a log scale",
        ),
        opt(
            "objective",
            Ty::Str,
            "",
            "none (--objective)",
            "default of --objective, e.g. \"sum(rms)\"",
        ),
        opt(
            "constraints",
            Ty::Strings,
            "",
            "[]",
            "default of --constraint, e.g. [\"max(tv) <= 200\"]",
        ),
        opt(
            "param",
            Ty::Any,
            "",
            "none (the default ranges)",
            "range overrides, one [[tune.param]] table each (keys: [tune.param])",
        ),
    ],
    tag: None,
};

/// `[[tune.param]]` in the key table.
pub const TUNE_PARAM_KEYS: Section = Section {
    id: "tune.param",
    path: "tune.param",
    doc: "the range of one tuned gain ([[tune.param]], one table each; give controller or kind)",
    keys: &[
        opt(
            "controller",
            Ty::Str,
            "",
            "none (give kind)",
            "a controller's name",
        ),
        opt(
            "kind",
            Ty::Str,
            "",
            "none (give controller)",
            "every controller of this kind, e.g. \"pd\"",
        ),
        req(
            "key",
            Ty::Str,
            "",
            "a tunable gain of that kind; \"kp[2]\" for joint 2 only (1-based)",
        ),
        opt(
            "low",
            Ty::Num,
            "the gain's unit",
            "none (required unless fixed)",
            "lower end of the range",
        ),
        opt(
            "high",
            Ty::Num,
            "the gain's unit",
            "none (required unless fixed)",
            "upper end of the range",
        ),
        opt(
            "scale",
            Ty::Choice(&["log", "linear"]),
            "",
            "\"log\"",
            "how the range is searched (log needs low > 0)",
        ),
        opt(
            "fixed",
            Ty::Bool,
            "",
            "false",
            "keep the scenario's value instead (no low or high)",
        ),
    ],
    tag: None,
};
