//! `fuzzytrack identify` end to end on real files: logs written by `fuzzytrack run` on the
//! paper's twin are identified from wrong start values; the estimates hold the twin's true
//! values within their intervals, the held-out log is reproduced to the sensor's noise, the
//! identified scenario runs; a parameter that never acts is reported by name; bad logs exit 2
//! naming the file and the row.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1");
    c
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The paper's scenario with one sinusoid per joint as reference (so that the logs excite
/// the rig), `duration` s long, sensor noise seed `seed`.
fn exciting(dir: &Path, name: &str, duration: f64, seed: u64) -> PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper.toml"
    ))
    .unwrap()
    .replace(
        "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
        &format!("duration = {duration:?}"),
    )
    .replace(
        "seed = 1                    # seed",
        &format!("seed = {seed}  # seed"),
    );
    let start = text.find("[trajectory.all]").unwrap();
    let end = text.find("[initial]").unwrap();
    let traj = "[[trajectory.joint]]\nkind = \"sinusoid\"\noffset_deg = 10.0\n\
                amplitude_deg = 25.0\nfrequency_hz = 0.13\n\n[[trajectory.joint]]\n\
                kind = \"sinusoid\"\noffset_deg = -10.0\namplitude_deg = 30.0\n\
                frequency_hz = 0.21\nphase_deg = 40.0\n\n";
    let text = format!("{}{traj}{}", &text[..start], &text[end..]);
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `controller` on `scenario` and returns its time-series log.
fn logged_run(scenario: &Path, controller: &str, out: &Path) -> PathBuf {
    let o = bin()
        .args(["run", scenario.to_str().unwrap(), "-c", controller, "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    out.join(format!("timeseries-{controller}.csv"))
}

fn identify(args: &[&str]) -> Output {
    bin().arg("identify").args(args).output().unwrap()
}

/// The true values in `scenarios/paper.toml`, and wrong start values.
const PARAMS: [(&str, f64, &str); 5] = [
    ("rig.all.drive.gain", 2.4, "2.2"),
    ("rig.all.motor.rotor_inertia", 2.0e-7, "2.3e-7"),
    ("rig.all.friction.coulomb", 0.10, "0.08"),
    ("rig.joint[0].sensor.offset_volts", 4.5e-3, "0.002"),
    ("rig.joint[1].sensor.offset_volts", -4.5e-3, "-0.002"),
];

/// The sensor chain's noise [rad]: 0.3 mV rms and a 0.305 mV LSB at 0.033 V/deg.
fn sensor_noise() -> f64 {
    let lsb = 20.0 / 65536.0;
    let volts = (3.0e-4f64.powi(2) + lsb * lsb / 12.0).sqrt();
    (volts / 0.033).to_radians()
}

#[test]
fn logs_of_the_twin_give_back_its_values_and_a_scenario_that_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fit_log = logged_run(&exciting(d, "fit.toml", 8.0, 1), "PD", &d.join("fit"));
    let val_log = logged_run(&exciting(d, "val.toml", 5.0, 7), "FLC", &d.join("val"));
    let out = d.join("identified");
    let params: Vec<String> = PARAMS.iter().map(|(k, _, s)| format!("{k}={s}")).collect();
    let mut args: Vec<&str> = vec![fit_log.to_str().unwrap(), "--scenario"];
    let scenario = d.join("fit.toml");
    args.push(scenario.to_str().unwrap());
    args.push("--params");
    args.extend(params.iter().map(String::as_str));
    args.extend([
        "--validate",
        val_log.to_str().unwrap(),
        "--apply-to",
        "paper",
    ]);
    args.extend(["--out", out.to_str().unwrap(), "--json"]);
    let o = identify(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report, on_disk);
    let oe = &report["output_error"];
    assert_eq!(oe["converged"], true, "{}", oe["termination"]);
    for (k, (key, truth, _)) in PARAMS.iter().enumerate() {
        let p = &oe["params"][k];
        assert_eq!(p["key"], *key);
        let est = p["estimate"].as_f64().unwrap();
        let std = p["std"].as_f64().unwrap();
        assert!(
            (est - truth).abs() < 4.0 * std,
            "{key}: {est} ± {std} vs {truth}"
        );
        let [lo, hi] = [
            p["ci95"][0].as_f64().unwrap(),
            p["ci95"][1].as_f64().unwrap(),
        ];
        // The two-sided 95 % normal quantile is 1.959964.
        assert!((lo - (est - 1.959964 * std)).abs() < 1e-6 * std, "{key}");
        assert!((hi - (est + 1.959964 * std)).abs() < 1e-6 * std, "{key}");
    }
    // Fit and validation residuals are the sensor's noise, from many times more at the start.
    let noise = sensor_noise();
    let logs = report["logs"].as_array().unwrap();
    assert_eq!(logs.len(), 2);
    assert_eq!(logs[0]["kind"], "fit");
    assert_eq!(logs[1]["kind"], "validation");
    for l in logs {
        for j in 0..2 {
            let rms = l["rms_rad"][j].as_f64().unwrap();
            let start = l["rms_start_rad"][j].as_f64().unwrap();
            assert!(
                (rms / noise - 1.0).abs() < 0.1,
                "{}: {rms} vs {noise}",
                l["file"]
            );
            assert!(start > 10.0 * noise, "{}: {start}", l["file"]);
        }
    }
    // The inertial least squares ran on the same log: 8 s less both filters' ends (2.1 s at
    // each end) at 10 rows per second (decimation by 100 behind the 2 Hz parallel filter) gives
    // about 38 rows per joint, fewer where a joint moves too slowly.
    let rows = report["inertial"]["rows"].as_u64().unwrap();
    assert!((40..=76).contains(&rows), "{rows}");

    // The identified values went into the paper's own scenario, which still runs.
    let text = std::fs::read_to_string(out.join("identified.toml")).unwrap();
    assert!(text.contains("[identified ±"), "{text}");
    assert!(
        text.contains("duration = 10.0"),
        "the paper's, not the log's: {text}"
    );
    let check = bin()
        .args(["scenario", "check"])
        .arg(out.join("identified.toml"))
        .output()
        .unwrap();
    assert!(check.status.success(), "{}", stderr(&check));

    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for (key, _, _) in PARAMS {
        assert!(md.contains(&format!("`{key}`")), "{md}");
    }
    for label in ["fit-1-timeseries-PD", "validation-1-timeseries-FLC"] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{label}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("residual"), "{label}");
        let csv = std::fs::read_to_string(out.join(format!("simulated/{label}.csv"))).unwrap();
        assert!(csv.starts_with("t_s,q_meas_1_rad,q_sim_1_rad,residual_1_rad,"));
    }
}

#[test]
fn a_parameter_that_never_acts_is_named_and_not_written_as_measured() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = exciting(d, "s.toml", 4.0, 3);
    let log = logged_run(&scenario, "PD", &d.join("run"));
    let out = d.join("id");
    let o = identify(&[
        log.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--params",
        "rig.all.drive.gain=2.3",
        "rig.joint[0].gear.stiffness",
        "--no-inertial",
        "--no-figures",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = String::from_utf8_lossy(&o.stdout);
    assert!(md.contains("**Not identifiable from these logs**"), "{md}");
    assert!(
        md.contains("rig.joint[0].gear.stiffness has no effect on the logged angles"),
        "{md}"
    );
    let text = std::fs::read_to_string(out.join("identified.toml")).unwrap();
    assert!(
        text.contains("[not identifiable from these logs: kept at 500]"),
        "{text}"
    );
    assert!(!out.join("figures").exists());
}

/// A plain log of `rows` rows: t, q1, q2, u1, u2.
fn plain(rows: usize) -> String {
    let mut s = String::from("t,q1,q2,u1,u2\n");
    for k in 0..rows {
        let t = k as f64 * 0.001;
        s.push_str(&format!("{t},{},{},1.5,-1.5\n", 0.17 + t, -0.17 - t));
    }
    s
}

#[test]
fn bad_logs_exit_2_naming_the_file_and_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = plain(200);
    // Data row `r` (from 1) replaced by `f(row)`.
    let edit = |r: usize, f: &dyn Fn(&str) -> String| -> String {
        good.lines()
            .enumerate()
            .map(|(l, line)| if l == r { f(line) } else { line.to_owned() })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let field = |r: usize, col: usize, v: &str| {
        edit(r, &|line| {
            let mut f: Vec<&str> = line.split(',').collect();
            f[col] = v;
            f.join(",")
        })
    };
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "missing.csv",
            good.replace("t,q1,q2,u1,u2", "t,q1,q2,u1,v2"),
            &["missing column u2", "The header has: t, q1, q2, u1, v2"],
        ),
        (
            "backwards.csv",
            field(41, 0, "0.0385"),
            &["row 41 (line 42)", "does not come after"],
        ),
        (
            "nan.csv",
            field(18, 1, "NaN"),
            &["row 18 (line 19), column q1", "not finite"],
        ),
        (
            "short.csv",
            plain(20),
            &["20 rows; a log needs at least 50"],
        ),
        (
            "text.csv",
            field(101, 2, "oops"),
            &["row 101 (line 102), column q2", "not a number"],
        ),
    ];
    for (name, text, expected) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let validate = d.join("ok.csv");
        std::fs::write(&validate, &good).unwrap();
        // As a fit log and as a validation log.
        for args in [
            vec![
                p.to_str().unwrap(),
                "--validate",
                validate.to_str().unwrap(),
            ],
            vec![
                validate.to_str().unwrap(),
                "--validate",
                p.to_str().unwrap(),
            ],
        ] {
            let mut a = args.clone();
            a.extend([
                "--scenario",
                "paper",
                "--params",
                "rig.all.drive.gain",
                "--out",
            ]);
            let out = d.join(format!("out-{name}"));
            a.push(out.to_str().unwrap());
            let o = identify(&a);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{name}: {e}");
            assert!(e.contains(p.to_str().unwrap()), "{name}: {e}");
            for x in expected {
                assert!(e.contains(x), "{name}: {x:?} not in {e}");
            }
            assert!(!out.exists(), "{name}: nothing written");
            assert!(!e.contains("panicked"), "{e}");
        }
    }
}

#[test]
fn bad_keys_and_options_exit_2_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("ok.csv");
    std::fs::write(&log, plain(100)).unwrap();
    for (extra, expected) in [
        (
            vec!["--params", "controller[0].kp"],
            "--params controller[0].kp:",
        ),
        (
            vec!["--params", "rig.all.nothing"],
            "is not in the scenario",
        ),
        (
            vec!["--params", "rig.all.drive.gain=abc"],
            "is not a number",
        ),
        (
            vec!["--params", "rig.all.drive.gain", "--cutoff-hz", "0"],
            "--cutoff-hz 0: must be a positive number",
        ),
        (vec!["--no-inertial"], "nothing to identify"),
    ] {
        let mut a = vec![log.to_str().unwrap(), "--scenario", "paper", "--out"];
        let out = dir.path().join("out");
        a.push(out.to_str().unwrap());
        a.extend(extra);
        let o = identify(&a);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(expected), "{expected:?} not in {e}");
        assert!(!out.exists());
    }
}

#[test]
fn excite_writes_a_runnable_scenario_and_replaces_only_its_own_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("excite.toml");
    let excite = |extra: &[&str]| {
        bin()
            .args([
                "excite",
                "paper",
                "--budget",
                "400",
                "--periods",
                "1",
                "--out",
            ])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = excite(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# Exciting trajectory by fuzzytrack excite"));
    assert!(text.contains("kind = \"fourier\""), "{text}");
    let run = bin()
        .args(["run", "-c", "PD", "--no-files"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    // Not replaced without --force; replaced with it.
    let o = excite(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already exists"), "{}", stderr(&o));
    assert!(excite(&["--force"]).status.success());
    // A file fuzzytrack excite did not write is never replaced.
    std::fs::write(&out, "# my notes\n").unwrap();
    let o = excite(&["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not written by fuzzytrack excite"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "# my notes\n");
}
