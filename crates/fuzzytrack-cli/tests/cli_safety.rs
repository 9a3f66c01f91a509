//! A safety trip through the command line: an outcome like a divergence (exit code 1, the
//! cause, time and joint in results.json and the table, the time series kept up to the trip).

use std::process::Command;

#[test]
fn a_trip_is_reported_like_a_divergence() {
    let text = format!(
        "{}\n[safety]\nposition_max_deg = [20.0, 90.0]\n",
        fuzzytrack::scenario::PAPER
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("limited.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .env("NO_COLOR", "1")
        .args(["run", "-c", "FLC", file.to_str().unwrap(), "--json"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("tripped at t ="), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let outcome = &json["controllers"][0]["outcome"];
    assert_eq!(outcome["status"], "tripped");
    assert_eq!(outcome["joint"], 1);
    let cause = outcome["cause"].as_str().unwrap();
    assert!(cause.starts_with("position limit: 20.0"), "{cause}");
    assert!(cause.ends_with("° above the maximum 20.000°"), "{cause}");
    let time = outcome["time_s"].as_f64().unwrap();
    // The log runs up to and including the tripping sample, at which the command is zero.
    let ts = std::fs::read_to_string(out.join("timeseries-FLC.csv")).unwrap();
    let last = ts.lines().last().unwrap();
    let fields: Vec<&str> = last.split(',').collect();
    assert_eq!(fields[0].parse::<f64>().unwrap(), time);
    let header: Vec<&str> = ts.lines().next().unwrap().split(',').collect();
    let command = header.iter().position(|h| *h == "command_1_V").unwrap();
    assert_eq!(fields[command], "0");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("FLC,1,tripped,"),
        "{csv}"
    );
}
