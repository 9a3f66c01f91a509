//! The `fuzzytrack` binary end to end: the default experiment, a user-written scenario, JSON on
//! stdout, a closed pipe, output-folder protection, and every class of bad input (exit code 2
//! and a message that names the file and the key).

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1");
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn compare_on_the_default_scenario_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let o = run(&["compare", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    for name in ["PD", "FLC", "CTC", "SMC"] {
        assert!(table.contains(name), "{table}");
    }
    assert!(table.contains("RMS [rad]") && table.contains("RMS [deg]"));

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let controllers = json["controllers"].as_array().unwrap();
    assert_eq!(controllers.len(), 4);
    for c in controllers {
        assert_eq!(c["outcome"]["status"], "completed");
        assert_eq!(c["joints"].as_array().unwrap().len(), 2);
        assert!(c["joints"][0]["error"]["rms_rad"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(json["units"]["error"], "rad");

    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 2);
    for name in ["PD", "FLC", "CTC", "SMC"] {
        let ts = std::fs::read_to_string(out.join(format!("timeseries-{name}.csv"))).unwrap();
        let mut lines = ts.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header[0], "t_s");
        assert!(header.contains(&"q_ref_1_rad") && header.contains(&"current_2_A"));
        assert_eq!(lines.clone().count(), 10_000);
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(row.len(), header.len());
    }
    let ts = std::fs::read_to_string(out.join("timeseries-SMC.csv")).unwrap();
    assert!(
        ts.lines().next().unwrap().contains("s_1"),
        "the SMC logs its sliding surface"
    );
    for fig in [
        "tracking-PD",
        "tracking-FLC",
        "tracking-CTC",
        "tracking-SMC",
        "sliding-surfaces",
        "rms",
        "emax",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{fig}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"), "{fig}");
        assert!(
            svg.contains("time [s]") || svg.contains("controller"),
            "{fig} has axis labels"
        );
    }
    assert!(Path::new(&out.join("scenario.toml")).exists());
    // No temporary folder is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1);
}

#[test]
fn an_existing_output_folder_is_kept_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("mine.txt"), "keep me").unwrap();
    let o = run(&["compare", "--out", out.to_str().unwrap(), "--no-figures"]);
    assert_eq!(o.status.code(), Some(2));
    // --force would not replace it: the message does not suggest it.
    assert!(
        stderr(&o).contains("did not write") && !stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("mine.txt").exists());
    let o = run(&[
        "compare",
        "--out",
        out.to_str().unwrap(),
        "--no-figures",
        "--force",
    ]);
    // A folder fuzzytrack did not write is not replaced, even with --force
    // (tests/cli_output_safety.rs covers every command and kind of destination).
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(out.join("mine.txt").exists());
    // One it wrote is.
    let ours = dir.path().join("ours");
    let o = run(&["compare", "--out", ours.to_str().unwrap(), "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(ours.join("mine.txt"), "an earlier result").unwrap();
    let o = run(&[
        "compare",
        "--out",
        ours.to_str().unwrap(),
        "--no-figures",
        "--force",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(ours.join("results.json").exists() && !ours.join("mine.txt").exists());
}

#[test]
fn json_goes_alone_to_stdout() {
    let o = run(&["compare", "--json", "--no-files"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON only");
    assert_eq!(json["scenario"]["name"], "paper");
    assert!(stderr(&o).contains("running 4 controllers"));
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let mut child = bin()
        .args(["compare", "--json", "--no-files"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // stdout is dropped (closed) here, like `| head -c 16`.
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.code().is_some(), "killed by a signal");
}

#[test]
fn run_one_controller_and_the_ideal_rig() {
    let o = run(&[
        "run",
        "--controller",
        "flc",
        "--no-files",
        "--ideal",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scenario"]["plant"], "ideal");
    assert_eq!(json["controllers"][0]["name"], "FLC");
    let o = run(&["run", "--controller", "LQR", "--no-files"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no controller called LQR"));
}

#[test]
fn scenario_show_prints_the_embedded_default() {
    let o = run(&["scenario", "show"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert_eq!(text, fuzzytrack::scenario::PAPER);
    let o = run(&["scenario", "list"]);
    assert!(stdout(&o).contains("paper"));
}

/// A user's own scenario: three joints are not possible with the two-link model, but a shorter
/// run, another trajectory, per-joint rig overrides, scalar gains and a renamed controller are.
#[test]
fn a_user_written_scenario_runs_end_to_end() {
    let text = fuzzytrack::scenario::PAPER
        .replace("duration = 10.0             # [s] [paper]", "duration = 3.0 #")
        .replace(
            "[trajectory.all]            # [paper] eq. (27): q_ref = 1.35 t^2 - 0.09 t^3 deg for both joints\nkind = \"cubic\"\nstart_deg = 0.0\nend_deg = 45.0\nv_start_deg_s = 0.0         # optional, default 0\nv_end_deg_s = 0.0           # optional, default 0\nduration = 10.0             # [s]",
            "[trajectory.all]\nkind = \"sinusoid\"\noffset_deg = 0.0\namplitude_deg = 10.0\nfrequency_hz = 0.2",
        )
        .replace("kind = \"pd\"\nkp = [40.0, 30.0]", "kind = \"pd\"\nname = \"PD-hi\"\nkp = 80.0");
    assert!(
        text.contains("sinusoid") && text.contains("PD-hi"),
        "the edits applied"
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mine.toml");
    std::fs::write(&file, text).unwrap();
    let o = run(&[
        "compare",
        file.to_str().unwrap(),
        "--json",
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scenario"]["duration_s"], 3.0);
    assert_eq!(json["controllers"][0]["name"], "PD-hi");
    assert_eq!(json["controllers"][0]["samples"], 3000);
    assert!(dir.path().join("out/figures/tracking-PD-hi.svg").exists());
}

/// Writes `text` as a scenario file, runs `scenario check` on it and returns stderr, asserting
/// exit code 2.
fn rejected(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let o = run(&["compare", file.to_str().unwrap(), "--no-files"]);
    assert_eq!(o.status.code(), Some(2), "accepted:\n{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("bad.toml"),
        "the message names the file: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn paper_with(from: &str, to: &str) -> String {
    assert!(fuzzytrack::scenario::PAPER.contains(from), "{from}");
    fuzzytrack::scenario::PAPER.replacen(from, to, 1)
}

#[test]
fn every_class_of_bad_input_is_rejected_with_its_key() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown key",
            paper_with("bits = 16 ", "bitz = 16 "),
            "rig.all.dac.bitz",
        ),
        (
            "unknown key at the top",
            paper_with("[scenario]", "[scenarioo]"),
            "scenarioo",
        ),
        (
            "missing key",
            paper_with("resistance = 293.354391", ""),
            "resistance",
        ),
        (
            "missing section",
            paper_with("[initial]", "[initial_state]"),
            "initial",
        ),
        (
            "wrong type",
            paper_with("substeps = 4 ", "substeps = \"four\" "),
            "sim.substeps",
        ),
        (
            "non-finite",
            paper_with("ratio = 1200.0", "ratio = nan"),
            "rig.all.gear.ratio",
        ),
        (
            "infinite",
            paper_with("a_u = [5.0, 5.0]", "a_u = [5.0, inf]"),
            "controller[1].a_u[1]",
        ),
        (
            "negative mass",
            paper_with("mass = [0.471, 0.096]", "mass = [0.471, -0.096]"),
            "robot.mass[1]",
        ),
        (
            "out of range",
            paper_with("bits = 16 ", "bits = 40 "),
            "rig.all.dac.bits",
        ),
        (
            "impossible limit",
            paper_with("limit = 10.0 ", "limit = -10.0 "),
            "rig.all.dac.limit",
        ),
        (
            "wrong length",
            paper_with("kp = [40.0, 30.0]", "kp = [40.0, 30.0, 20.0]"),
            "controller[0].kp",
        ),
        (
            "per-joint count",
            paper_with("[[rig.joint]]\nsensor = { offset_volts = -0.0045 }", ""),
            "rig.joint",
        ),
        (
            "unknown kind",
            paper_with("kind = \"h_bridge\"", "kind = \"pwm\""),
            "rig.all.drive.kind",
        ),
        (
            "bad estimate",
            paper_with("estimate = \"constant\"", "estimate = \"guess\""),
            "controller[3].estimate",
        ),
        (
            "static below Coulomb",
            paper_with("static = 0.12 ", "static = 0.05 "),
            "rig.all.friction.static",
        ),
        (
            "window",
            paper_with("window_start = 2.0", "window_start = -2.0"),
            "metrics.window_start",
        ),
        (
            "period",
            paper_with("period = 0.001 ", "period = 0.0 "),
            "sim.period",
        ),
        (
            "duplicate names",
            paper_with("kind = \"flc\"", "kind = \"flc\"\nname = \"PD\""),
            "controller[1].name",
        ),
        (
            "stiff inductance",
            paper_with("inductance = 0.0 ", "inductance = 1e-6 "),
            "rig.all.motor.inductance",
        ),
        (
            "malformed TOML",
            paper_with("[robot]", "[robot"),
            "not valid TOML",
        ),
    ];
    // Keys are named as written: `rig.all...`, not the merged `rig.joint[0]...`.
    for (what, text, key) in cases {
        let err = rejected(&text);
        assert!(
            err.contains(key),
            "{what}: the message does not name `{key}`:\n{err}"
        );
    }
}

#[test]
fn a_missing_file_is_bad_input() {
    let o = run(&["compare", "no/such/file.toml", "--no-files"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.toml"));
    let o = run(&["compare", "--bogus-flag"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_diverging_run_exits_with_1_and_still_reports() {
    // The paper's gains on a torque-commanded textbook plant: the CTC runs away.
    let text = fuzzytrack::scenario::PAPER.to_owned()
        .replace(
            "[rig.all.drive]             # [paper] \"simple H-bridge drive circuit\"\nkind = \"h_bridge\"\ngain = 2.4                  # [V/V] [assumed] a 10 V command gives the motor's rated 24 V\nsupply_volts = 24.0         # [V] [paper] rated motor voltage, taken as the bridge supply\ndead_zone_volts = 0.0       # [V] [assumed] unknown; 0 switches the dead zone off",
            "[rig.all.drive]\nkind = \"torque\"\ngain = 1.0\nlimit = \"none\"",
        );
    let text = cut_table(&cut_table(&text, "[rig.all.motor]"), "[rig.all.gear]")
        .replace("limit = 10.0                # [V]", "limit = \"none\" #");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("torque.toml");
    std::fs::write(&file, &text).unwrap();
    let o = run(&["compare", file.to_str().unwrap(), "--json", "--no-files"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ctc = json["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "CTC")
        .unwrap();
    assert_eq!(ctc["outcome"]["status"], "diverged");
    assert!(
        ctc["outcome"]["cause"]
            .as_str()
            .unwrap()
            .contains("runaway")
            || ctc["outcome"]["cause"]
                .as_str()
                .unwrap()
                .contains("non-finite")
    );
}

/// Removes the TOML table starting at `header` up to the next table header.
fn cut_table(text: &str, header: &str) -> String {
    let start = text.find(header).unwrap_or_else(|| panic!("{header}"));
    let rest = &text[start + header.len()..];
    let end = rest
        .find("\n[")
        .map_or(text.len(), |e| start + header.len() + e + 1);
    format!("{}{}", &text[..start], &text[end..])
}
