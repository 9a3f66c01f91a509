//! Scenarios a person can write in one go: every problem of a file reported at once, with
//! its line and column, named by the key as written (`rig.all...`), the type and unit
//! expected, never a Rust type name; defaults for absent hardware; `m_hat` as a number, a
//! diagonal or rows; the built-ins listed; `scenario keys`.

use std::process::Output;

mod common;
use common::{bin, run, stderr};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn paper_with(edits: &[(&str, &str)]) -> String {
    let mut t = fuzzytrack::scenario::PAPER.to_owned();
    for (from, to) in edits {
        assert!(t.contains(from), "{from}");
        t = t.replacen(from, to, 1);
    }
    t
}

/// Line (1-based) of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines().position(|l| l.starts_with(start)).unwrap() + 1
}

fn check(text: &str) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("mine.toml");
    std::fs::write(&f, text).unwrap();
    run(&["scenario", "check", f.to_str().unwrap()])
}

#[test]
fn every_problem_of_a_file_is_reported_at_once_with_its_line() {
    let text = paper_with(&[
        ("bits = 16 ", "bitz = 16 "),
        ("resistance = 293.354391", "resistance = \"high\""),
        ("kind = \"h_bridge\"", "kind = \"hbridge\""),
        ("a_u = [5.0, 5.0]", "a_u = [5.0, nan]"),
        ("static = 0.12 ", "static = 0.05 "),
        ("window_start = 2.0", "window_start = -2.0"),
        ("[scenario]", "[scenarioo]\n[scenario]"),
    ]);
    let o = check(&text);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    for (key, words, line) in [
        ("scenarioo", "unknown key", line_of(&text, "[scenarioo]")),
        (
            "rig.all.dac.bitz",
            "did you mean `bits`",
            line_of(&text, "bitz"),
        ),
        (
            "rig.all.drive.kind",
            "did you mean \"h_bridge\"",
            line_of(&text, "kind = \"hbridge\""),
        ),
        (
            "rig.all.motor.resistance",
            "expected a number [ohm], found string \"high\"",
            line_of(&text, "resistance"),
        ),
        (
            "controller[1].a_u[1]",
            "not a finite number",
            line_of(&text, "a_u"),
        ),
    ] {
        let l = err
            .lines()
            .find(|l| l.contains(&format!("{key}: ")))
            .unwrap_or_else(|| panic!("{key} is not reported:\n{err}"));
        assert!(l.contains(words), "{key}: {l}");
        assert!(l.contains(&format!("(line {line}, column")), "{key}: {l}");
    }
    // Once the keys are right, every rule broken is reported at once too.
    let text = paper_with(&[
        ("static = 0.12 ", "static = 0.05 "),
        ("window_start = 2.0", "window_start = -2.0"),
        ("kp = [40.0, 30.0]", "kp = [40.0, 30.0, 1.0]"),
        (
            "sensor = { offset_volts = -0.0045 }",
            "sensor = { offset_volts = -0.0045 }\ngear = { ratio = -3.0 }",
        ),
    ]);
    let err = stderr(&check(&text));
    for key in [
        "rig.all.friction.static = 0.05 [N m]:",
        "metrics.window_start = -2 [s]:",
        "controller[0].kp = 3 values:",
        "rig.joint[1].gear.ratio = -3:",
    ] {
        assert!(err.contains(key), "{key}:\n{err}");
    }
    assert!(err.contains("4 problems"), "{err}");
}

/// Two rules broken in `[sim]` and two in different stages of the same joint's hardware are
/// four problems, reported together: a wrong `[sim]` setting (other than the period the
/// hardware is checked against) does not hide the rig's, nor one stage the next.
#[test]
fn rules_broken_in_one_section_and_one_joint_are_all_reported() {
    let text = paper_with(&[
        (
            "duration = 10.0             # [s] [paper]",
            "duration = -1.0 #",
        ),
        ("runaway_velocity = 100.0", "runaway_velocity = -5.0"),
        ("resistance = 293.354391", "resistance = -2.0"),
        ("coulomb = 0.10 ", "coulomb = -1.0 "),
    ]);
    let o = check(&text);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    for (key, line) in [
        ("sim.duration = -1 [s]: must be positive", "duration = -1.0"),
        (
            "sim.runaway_velocity = -5 [rad/s]: must be positive",
            "runaway_velocity",
        ),
        (
            "rig.all.motor.resistance = -2 [ohm]: must be positive",
            "resistance",
        ),
        (
            "rig.all.friction.coulomb = -1 [N m]: must not be negative",
            "coulomb",
        ),
    ] {
        let l = err
            .lines()
            .find(|l| l.contains(key))
            .unwrap_or_else(|| panic!("{key} is not reported:\n{err}"));
        let line = line_of(&text, line);
        assert!(l.contains(&format!("(line {line}, column")), "{key}: {l}");
    }
    assert!(err.contains("4 problems"), "{err}");
}

/// Every rule broken in one stage (three in the motor, two in the friction, two in the
/// sensor) comes out together with the other stages', the other joint's and the other
/// sections' (`[sim]`, `[initial]`, `[metrics]`, two gains of one controller), in one
/// report: each with the key as written, the value with its unit, the rule and the line.
/// Before, a stage stopped at its first broken rule, and a DAC resolution out of range hid
/// every other stage.
#[test]
fn every_rule_of_every_stage_and_section_is_reported_at_once() {
    let text = paper_with(&[
        (
            "duration = 10.0             # [s] [paper]",
            "duration = -1.0 #",
        ),
        ("bits = 16 ", "bits = 40 "),
        ("resistance = 293.354391", "resistance = -2.0"),
        ("inductance = 0.0 ", "inductance = -1.0 "),
        ("torque_constant = 0.0763944", "torque_constant = 0.0"),
        ("ratio = 1200.0", "ratio = -3.0"),
        ("viscous = 0.02 ", "viscous = -1.0 "),
        ("static = 0.12 ", "static = 0.05 "),
        ("span_deg = 300.0", "span_deg = -300.0"),
        ("noise_rms_volts = 3.0e-4", "noise_rms_volts = -1.0"),
        (
            "sensor = { offset_volts = -0.0045 }",
            "sensor = { offset_volts = 20.0 }",
        ),
        ("q_deg = [10.0, -10.0]", "q_deg = [10.0, -10.0, 0.0]"),
        ("qd_deg_s = [0.0, 0.0]", "qd_deg_s = [0.0]"),
        ("window_start = 2.0", "window_start = -2.0"),
        ("settling_fraction = 0.05", "settling_fraction = 2.0"),
        ("kp = [40.0, 30.0]", "kp = [40.0, 30.0, 1.0]"),
        ("kd = [0.01, 0.005]", "kd = [0.01]"),
    ]);
    let o = check(&text);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    let expected = [
        ("sim.duration = -1 [s]: must be positive", "duration = -1.0"),
        (
            "rig.all.dac.bits = 40: must lie between 0 (ideal) and 32",
            "bits = 40",
        ),
        (
            "rig.all.motor.resistance = -2 [ohm]: must be positive",
            "resistance",
        ),
        (
            "rig.all.motor.inductance = -1 [H]: must not be negative",
            "inductance",
        ),
        (
            "rig.all.motor.torque_constant = 0 [N m/A]: must be positive",
            "torque_constant",
        ),
        ("rig.all.gear.ratio = -3: must be positive", "ratio"),
        (
            "rig.all.friction.viscous = -1 [N m s/rad]: must not be negative",
            "viscous",
        ),
        (
            "rig.all.friction.static = 0.05 [N m]: static friction must be at least the \
             Coulomb friction (0.1)",
            "static",
        ),
        (
            "rig.all.sensor.span_deg = -300 [deg]: must be positive",
            "span_deg",
        ),
        (
            "rig.all.sensor.noise_rms_volts = -1 [V]: must not be negative",
            "noise_rms_volts",
        ),
        (
            "rig.joint[1].sensor.offset_volts = 20 [V]: must be smaller than the range (10 V)",
            "sensor = { offset_volts = 20.0 }",
        ),
        (
            "initial.q_deg = 3 values: must have one value per joint (2)",
            "q_deg",
        ),
        (
            "initial.qd_deg_s = 1 value: must have one value per joint (2)",
            "qd_deg_s",
        ),
        (
            "metrics.window_start = -2 [s]: must not be negative",
            "window_start",
        ),
        (
            "metrics.settling_fraction = 2: must lie between 0 and 1",
            "settling_fraction",
        ),
        (
            "controller[0].kp = 3 values: must have one value per joint (2)",
            "kp = [40.0, 30.0, 1.0]",
        ),
        (
            "controller[0].kd = 1 value: must have one value per joint (2)",
            "kd = [0.01]",
        ),
    ];
    for (problem, line) in expected {
        let l = err
            .lines()
            .find(|l| l.contains(problem))
            .unwrap_or_else(|| panic!("{problem} is not reported:\n{err}"));
        let line = line_of(&text, line);
        assert!(
            l.contains(&format!("(line {line}, column")),
            "{problem}: {l}"
        );
    }
    assert!(
        err.contains(&format!("{} problems:", expected.len())),
        "exactly these problems, each once:\n{err}"
    );
    assert!(!err.contains("f64") && !err.contains("struct"), "{err}");
}

/// `[[study.param]]` and `[[tune.param]]` tables are checked with the rest of the file, by
/// `scenario check` as by every command: an unknown `dist`, bounds the wrong way round, an
/// unknown key, a non-finite value, two broken rules in one table, a key path that names no
/// key of the scenario; a `[tune]` setting out of range, a controller, a gain and a joint the
/// scenario does not have. All of them in one report, with the problems of the file's keys
/// elsewhere (a misspelt `[metrics]` key), each with its key and line.
#[test]
fn study_and_tune_params_are_checked_with_the_rest_of_the_file() {
    let robustness = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/robustness.toml"
    ))
    .unwrap();
    let text = robustness.replacen("# window_end = 10.0 ", "window_ned = 10.0 ", 1)
        + r#"
[[study.param]]
key = "robot.payload"
name = "p10"
dist = "uniformm"

[[study.param]]
key = "robot.payload"
name = "p11"
dist = "uniform"
low = 2.0
high = 1.0

[[study.param]]
key = "robot.payload"
name = "p12"
dist = "uniform"
low = 0.0
high = 1.0
hihg = 2.0

[[study.param]]
key = "robot.payload"
name = "p13"
dist = "normal"
mean = 0.1
sd = nan

[[study.param]]
key = "rig.all.friction.coulombb"
name = "p14"
dist = "uniform"
low = 0.0
high = 1.0

[[study.param]]
key = "robot.payload"
name = "p15"
dist = "lognormal"
median = -1.0
sigma = 0.0

[[study.param]]
key = ["robot.mass[0]", "controller[0].kp[5]"]
name = "p16"
apply = "scale"
dist = "uniform"
low = 0.5
high = 2.0

[tune]
span_decades = -1.0

[[tune.param]]
controller = "PDX"
key = "kp"
low = 1.0
high = 10.0

[[tune.param]]
kind = "pd"
key = "kq"
low = 1.0
high = 10.0

[[tune.param]]
controller = "FLC"
key = "a_u"
low = 10.0
high = 1.0

[[tune.param]]
controller = "FLC"
key = "a_ep"
low = 1.0
hgh = 10.0

[[tune.param]]
controller = "SMC"
key = "k[3]"
low = 1.0
high = inf
"#;
    let o = check(&text);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    // The line (1-based) of the `nth` line of the appended text that starts with `start`.
    let line_after = |start: &str, nth: usize| {
        let skip = robustness.lines().count();
        text.lines()
            .enumerate()
            .skip(skip)
            .filter(|(_, l)| l.starts_with(start))
            .nth(nth)
            .map(|(i, _)| i + 1)
            .unwrap_or_else(|| panic!("{start} #{nth}"))
    };
    let expected = [
        (
            "metrics.window_ned: unknown key (did you mean `window_end`?)".to_owned(),
            line_of(&text, "window_ned"),
        ),
        (
            "study.param[10].dist: unknown dist \"uniformm\": expected one of".to_owned(),
            line_after("dist = \"uniformm\"", 0),
        ),
        (
            "study.param[11].high = 1: must be above low (2)".to_owned(),
            line_after("high = 1.0", 0),
        ),
        (
            "study.param[12].hihg: unknown key (did you mean `high`?)".to_owned(),
            line_after("hihg", 0),
        ),
        (
            "study.param[13].sd: NaN is not a finite number".to_owned(),
            line_after("sd = nan", 0),
        ),
        (
            "study.param[14].key = \"rig.all.friction.coulombb\": names no key of the scenario"
                .to_owned(),
            line_after("key = \"rig.all.friction.coulombb\"", 0),
        ),
        (
            "study.param[15].median = -1: must be positive".to_owned(),
            line_after("median", 0),
        ),
        (
            "study.param[15].sigma = 0: must be positive".to_owned(),
            line_after("sigma", 0),
        ),
        (
            "study.param[16].key[1] = \"controller[0].kp[5]\": index out of range (the list has 2 entries)"
                .to_owned(),
            line_after("key = [\"robot.mass[0]\"", 0),
        ),
        (
            "tune.span_decades = -1: must be positive".to_owned(),
            line_after("span_decades", 0),
        ),
        (
            "tune.param[0].controller: no controller named \"PDX\" in the scenario (controllers: PD, FLC, CTC, SMC)"
                .to_owned(),
            line_after("controller = \"PDX\"", 0),
        ),
        (
            "tune.param[1].key: \"kq\" is not a tunable gain of PD (pd); its gains are kp, kd"
                .to_owned(),
            line_after("key = \"kq\"", 0),
        ),
        (
            "tune.param[2]: low = 10 must be below high = 1".to_owned(),
            line_after("[[tune.param]]", 2),
        ),
        (
            "tune.param[3].hgh: unknown key (did you mean `high`?)".to_owned(),
            line_after("hgh", 0),
        ),
        (
            "tune.param[4].high: inf is not a finite number".to_owned(),
            line_after("high = inf", 0),
        ),
    ];
    for (problem, line) in &expected {
        let l = err
            .lines()
            .find(|l| l.contains(problem.as_str()))
            .unwrap_or_else(|| panic!("{problem} is not reported:\n{err}"));
        assert!(
            l.contains(&format!("(line {line}, column")),
            "{problem}: {l}"
        );
    }
    assert!(
        err.contains(&format!("{} problems:", expected.len())),
        "exactly these problems, each once:\n{err}"
    );
    // The same problems stop every command before it runs.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("mine.toml");
    std::fs::write(&f, &text).unwrap();
    for args in [
        &["sweep", "mine.toml", "--trials", "2", "--out", "x"][..],
        &["tune", "mine.toml", "--all", "--budget", "4", "--out", "y"][..],
        &["compare", "mine.toml", "--no-files"][..],
    ] {
        let o = bin().args(args).current_dir(dir.path()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains(&format!("{} problems:", expected.len())),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert!(!dir.path().join("x").exists() && !dir.path().join("y").exists());
}

/// The README's two examples of `scenario check` are its output, word for word, for the
/// edits the README describes.
#[test]
fn the_readmes_examples_are_what_scenario_check_prints() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    let blocks: Vec<&str> = readme
        .split("```\n")
        .filter(|b| b.starts_with("error: mine.toml: "))
        .collect();
    assert_eq!(
        blocks.len(),
        2,
        "the README's two `scenario check` examples"
    );
    for (edits, block) in [
        (
            &[
                ("bits = 16 ", "bitz = 16 "),
                ("resistance = 293.354391", "resistance = \"high\""),
                ("a_u = [5.0, 5.0]", "a_u = [5.0, nan]"),
            ][..],
            blocks[0],
        ),
        (
            &[
                ("duration = 10.0 ", "duration = -1.0 "),
                ("static = 0.12 ", "static = 0.05 "),
            ][..],
            blocks[1],
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("mine.toml"), paper_with(edits)).unwrap();
        let o = bin()
            .args(["scenario", "check", "mine.toml"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert_eq!(stderr(&o), block, "README.md's example for {edits:?}");
    }
}

#[test]
fn no_rust_type_names_reach_the_user() {
    for edit in [
        (
            "[rig.all.friction]          #",
            "[rig.all.friction.x]          #",
        ),
        ("friction]          #", "friction]\nmodel = 3 #"),
        ("q_deg = [10.0, -10.0]", "q_deg = \"ten\""),
        ("m_hat = [[0.5, 0.0], [0.0, 0.3]]", "m_hat = \"big\""),
        ("model = \"robot\"", "model = 3"),
        ("[[controller]]              # eq. (31)", "[controller]"),
        ("[robot] ", "[robot.x]\n[robot] "),
    ] {
        let o = check(&paper_with(&[edit]));
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{edit:?}: {err}");
        for rust in [
            "struct",
            "enum ",
            "Section",
            "f64",
            "i64",
            "usize",
            "Vec<",
            "invalid type",
        ] {
            assert!(!err.contains(rust), "{edit:?}: `{rust}` in\n{err}");
        }
    }
}

#[test]
fn absent_hardware_takes_sensible_defaults_and_m_hat_has_three_forms() {
    // No [rig] at all: an ideal torque-driven plant with exact sensors.
    let text = fuzzytrack::scenario::TEXTBOOK;
    let start = text.find("[rig.all.drive]").unwrap();
    let end = text.find("[trajectory.all]").unwrap();
    let no_rig = format!("{}{}", &text[..start], &text[end..]);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bare.toml");
    for m_hat in [
        "m_hat = 0.001\nh_hat = 0.0",
        "m_hat = [0.0015, 0.0004]\nh_hat = [0.0, 0.0]",
        "m_hat = [[0.0015, 0.0], [0.0, 0.0004]]\nh_hat = 0.0",
    ] {
        let t = no_rig.replacen(
            "estimate = \"model\"",
            &format!("estimate = \"constant\"\n{m_hat}"),
            1,
        );
        let t = t.replacen("model = \"robot\"             # estimate", "# estimate", 1);
        std::fs::write(&f, &t).unwrap();
        let o = run(&["compare", f.to_str().unwrap(), "--no-files", "--json"]);
        assert!(o.status.success(), "{m_hat}: {}", stderr(&o));
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(json["units"]["command"], "N m", "a torque drive by default");
    }
    // The same plant written out (the built-in textbook) gives the same numbers.
    std::fs::write(&f, &no_rig).unwrap();
    let bare = run(&["compare", f.to_str().unwrap(), "--no-files", "--json"]);
    let full = run(&["compare", "textbook", "--no-files", "--json"]);
    assert!(bare.status.success() && full.status.success());
    let a: serde_json::Value = serde_json::from_slice(&bare.stdout).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&full.stdout).unwrap();
    assert_eq!(a["controllers"], b["controllers"]);
    // A wrong m_hat size is named with its forms.
    let t = no_rig.replacen(
        "estimate = \"model\"",
        "estimate = \"constant\"\nm_hat = [1.0, 2.0, 3.0]\nh_hat = 0.0",
        1,
    );
    let t = t.replacen("model = \"robot\"             # estimate", "# estimate", 1);
    let err = stderr(&check(&t));
    assert!(err.contains("controller[3].m_hat"), "{err}");
}

#[test]
fn every_built_in_is_listed_shown_and_valid() {
    let list = stdout(&run(&["scenario", "list"]));
    for (name, _) in fuzzytrack::scenario::BUILTIN {
        assert!(list.lines().any(|l| l.starts_with(name)), "{name}: {list}");
        let o = run(&["scenario", "check", name]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let o = run(&["scenario", "show", name]);
        assert!(o.status.success() && !o.stdout.is_empty(), "{name}");
    }
    for name in ["paper", "textbook", "puma560", "paper-fis", "robustness"] {
        assert!(list.contains(name), "{name}");
    }
}

#[test]
fn scenario_keys_prints_each_kind_with_units_and_defaults() {
    let o = run(&["scenario", "keys"]);
    assert!(o.status.success());
    let all = stdout(&o);
    for needle in [
        "[rig.all.motor]",
        "resistance",
        "[ohm]",
        "kind = \"h_bridge\"",
        "kind = \"smc\"",
        "default: an ideal DAC",
        "m_hat",
    ] {
        assert!(all.contains(needle), "{needle}");
    }
    let o = run(&["scenario", "keys", "controller"]);
    let one = stdout(&o);
    assert!(
        one.contains("kind = \"pd\"") && !one.contains("[sim]"),
        "{one}"
    );
    let o = run(&["scenario", "keys", "nosuch"]);
    assert_eq!(o.status.code(), Some(2));
}

/// `[safety]` and `[daq]` are in the key table like every other section: `scenario keys`
/// prints their keys with units and defaults, and a mistake in them is reported with the
/// rest of the file's, with its line and a suggestion.
#[test]
fn the_safety_and_daq_sections_are_listed_and_checked_with_the_rest() {
    for (section, needles) in [
        (
            "safety",
            &[
                "position_min_deg",
                "a number, or a list with one number per joint [deg]; default: none",
                "safe_command",
                "default: \"zero\"",
            ][..],
        ),
        ("safety.sensor", &["jump_max_deg", "stuck_periods"][..]),
        ("daq", &["device", "a string; required"][..]),
        (
            "daq.input",
            &[
                "volts_per_deg",
                "[V/deg]",
                "aref",
                "one of \"ground\", \"common\", \"diff\", \"other\"",
            ][..],
        ),
        (
            "daq.output",
            &["volts_per_command", "[V per command unit]"][..],
        ),
    ] {
        let o = run(&["scenario", "keys", section]);
        assert!(o.status.success(), "{section}");
        let text = stdout(&o);
        assert!(
            text.starts_with(&format!("[{section}]")),
            "{section}:\n{text}"
        );
        for needle in needles {
            assert!(text.contains(needle), "{section}: {needle}\n{text}");
        }
    }
    let text = paper_with(&[("bits = 16 ", "bitz = 16 ")])
        + "\n[safety]\nvelocity_max_deg = 300.0\nsafe_command = \"stop\"\n";
    let err = stderr(&check(&text));
    for (key, words, line) in [
        ("rig.all.dac.bitz", "did you mean `bits`", "bitz"),
        (
            "safety.velocity_max_deg",
            "did you mean `velocity_max_deg_s`",
            "velocity_max_deg",
        ),
        (
            "safety.safe_command",
            "expected one of \"zero\", \"hold\", found string \"stop\"",
            "safe_command",
        ),
    ] {
        let l = err
            .lines()
            .find(|l| l.contains(&format!("{key}: ")))
            .unwrap_or_else(|| panic!("{key} is not reported:\n{err}"));
        assert!(l.contains(words), "{key}: {l}");
        let line = line_of(&text, line);
        assert!(l.contains(&format!("(line {line}, column")), "{key}: {l}");
    }
}
