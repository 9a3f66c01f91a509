//! The `[safety]` section: read in the file's units and converted once; absent from the
//! shipped scenarios (whose results therefore do not move); every mistake named by its key;
//! a trip in a study is an outcome of its own that counts as a failure.

use fuzzytrack::safety::{CommandViolation, SafeCommand, SafetyConfig};
use fuzzytrack::scenario::{BUILTIN, PAPER, Scenario};
use fuzzytrack::study::results::rows;
use fuzzytrack::study::{Study, StudyOptions};

fn with_safety(section: &str) -> Result<Scenario, String> {
    Scenario::from_toml(&format!("{PAPER}\n{section}"), "mine.toml").map_err(|e| e.to_string())
}

#[test]
fn shipped_scenarios_supervise_nothing() {
    for (name, _) in BUILTIN {
        let s = Scenario::builtin(name).unwrap();
        assert!(!s.safety.is_active(), "{name}");
        assert_eq!(s.safety, SafetyConfig::default());
    }
}

#[test]
fn every_key_is_read_in_its_unit() {
    let s = with_safety(
        r#"
[safety]
safe_command = "hold"
position_min_deg = -90.0
position_max_deg = [90.0, 120.0]
velocity_max_deg_s = 180.0
tracking_error_max_deg = 30.0
command_max = 9.5
command_slew_max = [1e4, 2e4]
command_violation = "trip"
watchdog_periods = 3

[safety.sensor]
min_deg = -150
max_deg = 150
jump_max_deg = 2.0
stuck_periods = 100
stuck_command = 1.5
"#,
    )
    .unwrap();
    let d = |x: f64| x * std::f64::consts::PI / 180.0;
    assert_eq!(
        s.safety,
        SafetyConfig {
            safe_command: SafeCommand::Hold,
            position_min: Some(vec![d(-90.0); 2]),
            position_max: Some(vec![d(90.0), d(120.0)]),
            velocity_max: Some(vec![d(180.0); 2]),
            tracking_error_max: Some(vec![d(30.0); 2]),
            command_max: Some(vec![9.5; 2]),
            command_slew_max: Some(vec![1e4, 2e4]),
            command_violation: CommandViolation::Trip,
            sensor_min: Some(vec![d(-150.0); 2]),
            sensor_max: Some(vec![d(150.0); 2]),
            sensor_jump_max: Some(vec![d(2.0); 2]),
            stuck_periods: Some(100),
            stuck_command: Some(vec![1.5; 2]),
            watchdog_periods: Some(3),
        }
    );
    assert!(s.safety.is_active());
}

#[test]
fn mistakes_are_named_by_their_key() {
    for (section, expected) in [
        (
            "[safety]\nposition_max = 90.0",
            "mine.toml: safety.position_max: unknown key (did you mean `position_max_deg`?)",
        ),
        (
            "[safety]\nsafe_command = \"brake\"",
            "safety.safe_command: expected one of \"zero\", \"hold\", found string \"brake\"",
        ),
        (
            "[safety]\ncommand_violation = \"warn\"",
            "safety.command_violation: expected one of \"clamp\", \"trip\", found string \"warn\"",
        ),
        (
            "[safety]\nposition_min_deg = 10.0\nposition_max_deg = [90.0, 5.0]",
            "safety.position_max_deg[1] = 5 [deg]: must be above position_min_deg[1] = 10",
        ),
        (
            "[safety]\nvelocity_max_deg_s = [100.0, 100.0, 100.0]",
            "safety.velocity_max_deg_s",
        ),
        (
            "[safety]\ncommand_max = -1.0",
            "safety.command_max[0] = -1 [V or N m]: must be positive",
        ),
        (
            "[safety]\nwatchdog_periods = 0",
            "safety.watchdog_periods = 0: must be a whole number of periods, at least 1",
        ),
        (
            "[safety.sensor]\nstuck_periods = 10",
            "safety.sensor.stuck_periods = 10: needs sensor.stuck_command",
        ),
        (
            "[safety.sensor]\nmin_deg = 150\nmax_deg = -150",
            "safety.sensor.max_deg[0] = -150 [deg]: must be above sensor.min_deg[0] = 150",
        ),
        (
            "[safety.sensor]\njump_max = 1.0",
            "safety.sensor.jump_max: unknown key (did you mean `jump_max_deg`?)",
        ),
    ] {
        let e = with_safety(section).unwrap_err();
        assert!(
            e.contains(expected),
            "{section}\n  got: {e}\n  expected: {expected}"
        );
    }
}

#[test]
fn a_trip_in_a_study_is_an_outcome_and_a_failure() {
    // Trial draws of the initial angle of joint 1 over 0-20 degrees against a 15-degree
    // position floor of... the start: the supervisor trips at t = 0 on the trials that start
    // above 15 degrees, and only those.
    let text = format!(
        "{}\n[safety]\nposition_max_deg = [15.0, 90.0]\n\n[study]\nseed = 7\ntrials = 6\n\
         sampling = \"random\"\n\n[[study.param]]\nkey = \"initial.q_deg[0]\"\n\
         dist = \"uniform\"\nlow = 0.0\nhigh = 20.0\n",
        PAPER
            .replace(
                "duration = 10.0             # [s] [paper]",
                "duration = 0.05 #"
            )
            .replace("window_start = 2.0", "window_start = 0.0")
    );
    let s = Scenario::from_toml(&text, "study.toml").unwrap();
    let st = Study::new(&s, None, StudyOptions::default()).unwrap();
    let mut seen = [false; 2];
    for k in 0..st.trials {
        let (draws, trial) = st.trial_scenario(k).unwrap();
        let q0 = trial.initial.q[0].to_degrees();
        let r = st.run_trial(k).unwrap();
        let text = rows(&st, &r);
        for (run, line) in r.runs.iter().zip(text.lines()) {
            let tripped = q0 > 15.0;
            seen[usize::from(tripped)] = true;
            assert_eq!(
                run.outcome.status(),
                if tripped { "tripped" } else { "completed" }
            );
            assert_eq!(st.failed(run), tripped, "{line}");
            if tripped {
                assert!(
                    line.contains(",tripped,0e0,joint 1: position limit"),
                    "{line} ({draws:?})"
                );
            }
        }
    }
    assert_eq!(seen, [true, true], "both kinds of trial were drawn");
}
