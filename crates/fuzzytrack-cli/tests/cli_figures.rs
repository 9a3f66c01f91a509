//! The run figures show what the analysis rests on: the commands with their limits (the CTC's
//! and SMC's saturation), the metric window, the SMC's boundary layer, and bars on a log axis
//! with their values, so that the CTC's errors are visible next to the others'.

use std::process::Command;

fn figures() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .env("NO_COLOR", "1")
        .args(["compare", "--digits", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (dir, out.join("figures"))
}

fn svg(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap()
}

#[test]
fn the_run_figures_mark_limits_window_band_and_values() {
    let (_tmp, dir) = figures();
    for name in ["PD", "FLC", "CTC", "SMC"] {
        let c = svg(&dir, &format!("command-{name}"));
        assert!(
            c.contains("DAC limit") && c.contains("zoom:"),
            "command-{name}"
        );
        assert!(c.contains("total variation"), "command-{name}");
        let t = svg(&dir, &format!("tracking-{name}"));
        assert!(t.contains("before the metric window"), "tracking-{name}");
    }
    // The central finding: the CTC's joint 1 sits at the limit 80 % of the window.
    assert!(svg(&dir, "command-CTC").contains("at the limit 80 %"));
    assert!(svg(&dir, "command-SMC").contains("at the limit 94 %"));
    let s = svg(&dir, "sliding-surfaces");
    assert!(s.contains("boundary layer") && s.contains("phi = 0.5 rad/s"));
    // Bars: log axis and each bar's value, to the digits the model supports.
    let rms = svg(&dir, "rms");
    assert!(rms.contains("log scale"));
    // (The CTC's RMS errors have four supported digits, the SMC's joint 1 two.)
    for v in ["0.002477", "0.002161", "0.091350", "0.092"] {
        assert!(rms.contains(v), "rms.svg lacks the label {v}");
    }
}
