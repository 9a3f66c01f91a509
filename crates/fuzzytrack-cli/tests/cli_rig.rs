//! `fuzzytrack rig serve` and `fuzzytrack control --rig udp://...` as two processes over
//! loopback: in lockstep the controller's outputs are `run`'s to the byte; killing either
//! process gets the other's safe reaction within a bounded time; a wrong key, no plant, or a
//! non-loopback address without a key are clear errors with their exit codes. Every process
//! is bounded in time and killed if it overstays.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1").env_remove("FUZZYTRACK_KEY");
    c
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A served twin and the port it listens on (read from its first message).
struct Plant {
    child: Child,
    port: u16,
    stderr: std::sync::mpsc::Receiver<String>,
}

fn serve(args: &[&str], key: Option<&str>) -> Plant {
    let mut c = bin();
    c.args([
        "rig",
        "serve",
        "--listen",
        "127.0.0.1:0",
        "--idle-timeout",
        "20",
    ])
    .args(args)
    .stderr(Stdio::piped())
    .stdout(Stdio::null());
    if let Some(k) = key {
        c.env("FUZZYTRACK_KEY", k);
    }
    let mut child = c.spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    let first = rx.recv_timeout(Duration::from_secs(10)).unwrap();
    let port = first
        .rsplit_once("udp://127.0.0.1:")
        .and_then(|(_, p)| p.split([' ', ',']).next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {first:?}"));
    Plant {
        child,
        port,
        stderr: rx,
    }
}

impl Plant {
    /// Its messages after the first, until it exits (bounded).
    fn rest(&mut self, within: Duration) -> (Option<ExitStatus>, String) {
        let status = wait(&mut self.child, within);
        let mut text = String::new();
        while let Ok(line) = self.stderr.recv_timeout(Duration::from_millis(200)) {
            text += &line;
            text.push('\n');
        }
        (status, text)
    }
}

impl Drop for Plant {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Waits for `child` up to `within`; kills it and returns `None` if it overstays.
fn wait(child: &mut Child, within: Duration) -> Option<ExitStatus> {
    let started = Instant::now();
    while started.elapsed() < within {
        if let Some(s) = child.try_wait().unwrap() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

fn control(port: u16, out: &Path, extra: &[&str], key: Option<&str>) -> Command {
    let mut c = bin();
    c.args(["control", "-c", "FLC", "--rt", "ignore"])
        .arg("--rig")
        .arg(format!("udp://127.0.0.1:{port}"))
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(k) = key {
        c.env("FUZZYTRACK_KEY", k);
    }
    c
}

fn run_bounded(mut c: Command, within: Duration) -> (ExitStatus, String, Duration) {
    let started = Instant::now();
    let mut child = c.spawn().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut s).unwrap();
        s
    });
    let status = wait(&mut child, within).expect("the controller overstayed");
    (status, reader.join().unwrap(), started.elapsed())
}

#[test]
fn control_against_a_lockstep_rig_reproduces_run_to_the_byte() {
    let dir = tempfile::tempdir().unwrap();
    let (ctl, run) = (dir.path().join("ctl"), dir.path().join("run"));
    let o = bin()
        .args(["run", "-c", "FLC", "--out", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    // Angles, with and without a key, and the sensors' raw counts (`--counts`).
    for (key, counts) in [
        (None, false),
        (Some("a shared key for the lockstep test"), false),
        (None, true),
    ] {
        let args: &[&str] = if counts {
            &["--lockstep", "--once", "--counts"]
        } else {
            &["--lockstep", "--once"]
        };
        let mut plant = serve(args, key);
        let _ = std::fs::remove_dir_all(&ctl);
        let (status, err, _) =
            run_bounded(control(plant.port, &ctl, &[], key), Duration::from_secs(60));
        assert!(status.success(), "{err}");
        let (served, text) = plant.rest(Duration::from_secs(10));
        assert!(served.unwrap().success(), "{text}");
        assert!(text.contains("after 10000 periods"), "{text}");
        assert!(text.contains("the controller stopped the run"), "{text}");
        if key.is_some() {
            assert!(err.contains("FLC"), "{err}");
        }
        let a = std::fs::read(ctl.join("timeseries-FLC.csv")).unwrap();
        let b = std::fs::read(run.join("timeseries-FLC.csv")).unwrap();
        assert!(a == b, "the time series differ (counts {counts})");
        assert_eq!(
            std::fs::read(ctl.join("results.csv")).unwrap(),
            std::fs::read(run.join("results.csv")).unwrap()
        );
        let (c, r) = (
            json(&ctl.join("results.json")),
            json(&run.join("results.json")),
        );
        assert_eq!(c["controllers"], r["controllers"]);
        assert_eq!(c["rig"]["truth"], true);
        assert_eq!(c["rig"]["link"]["dropped_kind"], 0);
        assert_eq!(json(&ctl.join("timing.json"))["pacing"], "plant");
    }
}

#[test]
fn raw_counts_need_sensors_with_counts_on_both_ends() {
    // The idealised rig's sensors are exact: the plant refuses to serve counts ...
    let o = bin()
        .args([
            "rig",
            "serve",
            "--ideal",
            "--counts",
            "--listen",
            "127.0.0.1:0",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("rig.joint[0].sensor") && err.contains("--ideal"),
        "{err}"
    );
    // ... and a controller on it cannot convert a plant's counts: a clear error, exit 3.
    let dir = tempfile::tempdir().unwrap();
    let plant = serve(&["--lockstep", "--counts"], None);
    let (status, err, took) = run_bounded(
        control(
            plant.port,
            &dir.path().join("a"),
            &["--ideal", "--start-timeout", "1"],
            None,
        ),
        Duration::from_secs(10),
    );
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(
        err.contains("raw counts") && err.contains("rig.joint[0].sensor"),
        "{err}"
    );
    assert!(took < Duration::from_secs(4), "{took:?}");
}

#[test]
fn killing_the_plant_stops_the_controller_within_a_few_periods_and_keeps_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let ctl = dir.path().join("ctl");
    // A watchdog and a link timeout long enough that a busy machine does not trip them
    // before the kill (here the controller's reaction is tested, not the plant's).
    let mut plant = serve(&["--realtime", "--once", "--watchdog", "200"], None);
    let mut child = control(
        plant.port,
        &ctl,
        &["--duration", "20", "--link-timeout", "50"],
        None,
    )
    .spawn()
    .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    plant.child.kill().unwrap();
    let killed = Instant::now();
    let status = wait(&mut child, Duration::from_secs(10)).expect("the controller hung");
    let took = killed.elapsed();
    assert_eq!(status.code(), Some(1));
    // 50 silent periods of 1.5 ms each, and writing the results.
    assert!(took < Duration::from_secs(5), "{took:?}");
    let results = json(&ctl.join("results.json"));
    let text = results.to_string();
    assert!(text.contains("link lost"), "{text}");
    let rows = std::fs::read_to_string(ctl.join("timeseries-FLC.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows > 500, "the log so far is kept: {rows} lines");
}

#[test]
fn killing_the_controller_trips_the_plants_watchdog() {
    let dir = tempfile::tempdir().unwrap();
    let ctl = dir.path().join("ctl");
    // 100 periods: long enough not to trip on a busy machine before the kill.
    let mut plant = serve(&["--realtime", "--once", "--watchdog", "100"], None);
    let mut child = control(plant.port, &ctl, &["--duration", "20"], None)
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    child.kill().unwrap();
    let _ = child.wait();
    let (status, text) = plant.rest(Duration::from_secs(10));
    assert!(status.is_some(), "the plant hung: {text}");
    assert!(text.contains("fault bits 0x1"), "{text}");
    assert!(text.contains("safe state latched"), "{text}");
}

#[test]
fn a_wrong_key_or_no_plant_is_a_clear_error_within_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let plant = serve(&["--lockstep"], Some("the plant's key of 16+ bytes"));
    let (status, err, took) = run_bounded(
        control(
            plant.port,
            &dir.path().join("a"),
            &["--start-timeout", "1"],
            Some("not the plant's key at all"),
        ),
        Duration::from_secs(10),
    );
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("no plant answered within"), "{err}");
    assert!(took < Duration::from_secs(4), "{took:?}");
    drop(plant);
    // A port with nobody behind it.
    let free = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let (status, err, took) = run_bounded(
        control(free, &dir.path().join("b"), &["--start-timeout", "1"], None),
        Duration::from_secs(10),
    );
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("no plant answered within"), "{err}");
    assert!(took < Duration::from_secs(4), "{took:?}");
}

#[test]
fn other_addresses_than_loopback_need_a_key_and_keys_are_checked() {
    // Nothing is sent or bound: the checks come first.
    let o = bin()
        .args(["rig", "serve", "--listen", "0.0.0.0:0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not a loopback address") && err.contains("key"),
        "{err}"
    );
    let dir = tempfile::tempdir().unwrap();
    let o = bin()
        .args([
            "control",
            "-c",
            "FLC",
            "--rig",
            "udp://192.0.2.1:7700",
            "--out",
        ])
        .arg(dir.path().join("c"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a loopback address"));
    let o = bin()
        .args(["rig", "serve"])
        .env("FUZZYTRACK_KEY", "short")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at least 16"));
    let missing = dir.path().join("no-such-key");
    let o = bin()
        .args(["rig", "serve", "--key-file"])
        .arg(&missing)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--key-file"));
}

#[test]
fn rig_serve_real_time_settings_are_checked_and_what_is_refused_is_said() {
    // A CPU beyond any system's CPU set is refused with or without privileges, so the paths
    // of each policy are exercised the same as root and as a user.
    let serve_once = |args: &[&str]| {
        let o = bin()
            .args([
                "rig",
                "serve",
                "--listen",
                "127.0.0.1:0",
                "--idle-timeout",
                "0.2",
            ])
            .args(args)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    for (args, needle) in [
        (&["--rt", "sometimes"][..], "--rt"),
        (&["--priority", "0"][..], "--priority 0"),
        (&["--priority", "100"][..], "--priority 100"),
        (&["--cpu", "first"][..], "--cpu first"),
    ] {
        let (code, err) = serve_once(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let refused = "could not set affinity (CPU 5000): CPU 5000 is beyond the system's CPU set";
    // --realtime warns by default: it says what could not be set and why, and serves.
    let (code, err) = serve_once(&["--realtime", "--cpu", "5000"]);
    assert!(
        err.contains("serving the twin") && err.contains(refused),
        "{err}"
    );
    assert!(err.contains("no controller said hello"), "{err}");
    assert_eq!(code, Some(1), "{err}");
    // --rt enforce refuses to serve: exit code 3, naming the setting.
    let (code, err) = serve_once(&["--realtime", "--rt", "enforce", "--cpu", "5000"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("--rt enforce") && err.contains("affinity (CPU 5000)"),
        "{err}"
    );
    assert!(!err.contains("serving the twin"), "{err}");
    // --rt ignore, and lockstep by default, do not try.
    for args in [
        &["--realtime", "--rt", "ignore", "--cpu", "5000"][..],
        &["--cpu", "5000"][..],
    ] {
        let (_, err) = serve_once(args);
        assert!(err.contains("(no real-time set-up)"), "{args:?}: {err}");
        assert!(!err.contains("could not set"), "{args:?}: {err}");
    }
    // In lockstep it is tried when asked.
    let (_, err) = serve_once(&["--rt", "warn", "--cpu", "5000"]);
    assert!(err.contains(refused), "{err}");
}
