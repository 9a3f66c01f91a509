//! The time series that `compare` streams to disk while its runs go is the text of each run's
//! whole log, byte for byte: a header, then per sample `t`, every channel of every joint and
//! the controller's internal signals, each as Rust's `{}` prints it (the shortest text that
//! reads back to the same `f64`). The expected text is built here from the library's recorded
//! run with the standard library's formatting, independently of the command line's writer,
//! for a run that completes and for runs that end early (runaways).

use std::path::Path;
use std::process::Command;

use fuzzytrack::scenario::report;
use fuzzytrack::sim::Channel;

/// The text of the whole log of `run`, formatted by the standard library.
fn whole_log_text(scenario: &fuzzytrack::scenario::Scenario, run: &report::RunResult) -> String {
    let log = &run.log;
    let n = log.dof();
    let mut text = report::timeseries_columns(scenario, log).join(",") + "\n";
    for (k, t) in log.time().iter().enumerate() {
        let mut row = vec![format!("{t}")];
        for ch in Channel::ALL {
            row.extend((0..n).map(|j| format!("{}", log.series(ch, j)[k])));
        }
        for m in 0..log.internal_names().len() {
            row.extend((0..n).map(|j| format!("{}", log.internal(m, j)[k])));
        }
        text += &row.join(",");
        text.push('\n');
    }
    text
}

fn compare(dir: &Path, scenario: &str, out: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .current_dir(dir)
        .env_remove("FUZZYTRACK_MAX_DISK")
        .args(["compare", scenario, "--out", out, "--no-figures"])
        .output()
        .expect("the binary runs")
}

#[test]
fn the_streamed_time_series_is_the_text_of_the_whole_log() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let paper = fuzzytrack::scenario::PAPER.replacen("duration = 10.0 ", "duration = 3.0 #", 1);
    // The reference reaches 0.118 rad/s: every run is stopped as a runaway, at its own time.
    let runaway = paper.replacen("runaway_velocity = 100.0", "runaway_velocity = 0.05", 1);
    assert_ne!(paper, runaway);
    for (file, text, completes) in [("s.toml", &paper, true), ("r.toml", &runaway, false)] {
        std::fs::write(d.join(file), text).unwrap();
        let o = compare(d, file, "o");
        assert_eq!(
            o.status.success(),
            completes,
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let scenario = fuzzytrack::scenario::load_named(d.join(file).to_str().unwrap()).unwrap();
        for c in &scenario.controllers {
            let run = report::run_one(&scenario, c);
            assert_eq!(run.outcome.is_completed(), completes, "{file} {}", c.name);
            let want = whole_log_text(&scenario, &run);
            let got =
                std::fs::read_to_string(d.join(format!("o/timeseries-{}.csv", c.name))).unwrap();
            if got != want {
                let line = got
                    .lines()
                    .zip(want.lines())
                    .position(|(a, b)| a != b)
                    .unwrap_or(got.lines().count().min(want.lines().count()));
                panic!(
                    "{file} {}: the streamed time series differs from the whole log's text at \
                     line {} (of {} and {}):\n  got  {:?}\n  want {:?}",
                    c.name,
                    line + 1,
                    got.lines().count(),
                    want.lines().count(),
                    got.lines().nth(line),
                    want.lines().nth(line)
                );
            }
        }
        std::fs::remove_dir_all(d.join("o")).unwrap();
    }
}
