//! `fuzzytrack control` end to end on the wall-clock-paced twin: the outputs of `run` plus the
//! timing; the same time series as `run` when no period was missed; Ctrl-C sends the safe
//! command, keeps the log and results, and exits with 130; bad options are bad input.

use std::path::Path;
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1");
    c
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn control_on_the_twin_writes_what_run_writes_and_the_timing() {
    let dir = tempfile::tempdir().unwrap();
    let (ctl, run) = (dir.path().join("ctl"), dir.path().join("run"));
    let o = bin()
        .args([
            "control",
            "-c",
            "FLC",
            "--duration",
            "0.3",
            "--rt",
            "ignore",
        ])
        .args(["--out", ctl.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let timing = json(&ctl.join("timing.json"));
    assert_eq!(timing["pacing"], "clock");
    assert_eq!(timing["period_us"], 1000.0);
    let missed = timing["missed_periods"].as_u64().unwrap();
    let cycles = timing["cycles"].as_u64().unwrap();
    assert_eq!(cycles + missed, 300, "{timing}");
    let lateness = &timing["lateness_us"];
    // One wake-up per cycle, and one more when the last one finds the run over.
    assert!(lateness["samples"].as_u64().unwrap() >= cycles);
    let (min, median, max) = (
        lateness["min"].as_f64().unwrap(),
        lateness["median"].as_f64().unwrap(),
        lateness["max"].as_f64().unwrap(),
    );
    assert!(0.0 <= min && min <= median && median <= max, "{lateness}");
    let histogram = std::fs::read_to_string(ctl.join("timing-histogram.csv")).unwrap();
    let counted: u64 = histogram
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(
        counted,
        lateness["samples"].as_u64().unwrap(),
        "every wake-up's lateness is in one bin"
    );
    let results = json(&ctl.join("results.json"));
    assert_eq!(results["controllers"][0]["outcome"]["status"], "completed");
    assert_eq!(results["rig"]["name"], "twin");

    // The same loop as `run`: on the same scenario the rows are the same to the bit, as long
    // as no period was missed (a skipped period integrates the twin under the held command).
    let o = bin()
        .args(["run", "-c", "FLC", "--out", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let a = std::fs::read_to_string(ctl.join("timeseries-FLC.csv")).unwrap();
    let b = std::fs::read_to_string(run.join("timeseries-FLC.csv")).unwrap();
    assert_eq!(a.lines().count() as u64, 1 + cycles);
    assert_eq!(a.lines().next(), b.lines().next(), "same columns");
    if missed == 0 {
        for (x, y) in a.lines().zip(b.lines()) {
            assert_eq!(x, y);
        }
    }
}

#[test]
fn ctrl_c_sends_the_safe_command_and_keeps_everything() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ctl");
    let mut child = bin()
        .args(["control", "-c", "PD", "--rt", "ignore"])
        .args(["--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The run says it starts once Ctrl-C is deferred to the loop: signal after that line
    // (and a few hundred periods), not after a guess at how long start-up takes.
    let (started, rx) = std::sync::mpsc::channel();
    let err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        for line in std::io::BufRead::lines(std::io::BufReader::new(err)) {
            let line = line.unwrap();
            if line.contains("in real time") {
                let _ = started.send(());
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    if rx.recv_timeout(std::time::Duration::from_secs(60)).is_err() {
        let _ = child.kill();
        panic!("the run never started: {}", reader.join().unwrap());
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: signalling our own child.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    let err = reader.join().unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    let results = json(&out.join("results.json"));
    let outcome = &results["controllers"][0]["outcome"];
    assert_eq!(outcome["status"], "stopped");
    assert_eq!(outcome["cause"], "interrupted (SIGINT)");
    let time = outcome["time_s"].as_f64().unwrap();
    assert!(time > 0.0 && time < 9.0, "{time}");
    // The log runs up to the stop.
    let ts = std::fs::read_to_string(out.join("timeseries-PD.csv")).unwrap();
    let last: f64 = ts
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last < time && last > time - 0.05, "{last} vs {time}");
    assert!(out.join("timing.json").exists());
}

#[test]
fn bad_options_are_bad_input() {
    for (args, message) in [
        (&["--rig", "serial:/dev/ttyS0"][..], "unknown rig"),
        (&["--rt", "maybe"][..], "--rt"),
        (&["--priority", "120"][..], "--priority 120"),
        (&["--duration", "0"][..], "--duration 0"),
        (&["--cpu", "x"][..], "--cpu x"),
    ] {
        let o = bin()
            .args(["control", "-c", "FLC", "--no-files"])
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
}
