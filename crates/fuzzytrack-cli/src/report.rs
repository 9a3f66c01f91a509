//! Describing the results of a scenario's runs for files and people: the rows of
//! `results.csv`, the per-controller time series and the table printed for a person. The runs
//! and the data model of `results.json` live in the library (`fuzzytrack::scenario::report`),
//! shared with the Python package.

use std::fmt::Write as _;

use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::Log;

use crate::float_text;

pub use fuzzytrack::scenario::report::{
    Record, RunResult, add_spreads, command_unit, results, run_all, run_all_into, run_all_keeping,
};

// ---------------------------------------------------------------------------------------------
// CSV

/// A number for CSV: shortest round-trip form, empty for "none".
fn num(x: f64) -> String {
    if x.is_finite() {
        let mut s = Vec::new();
        float_text::push_exp(&mut s, x);
        String::from_utf8(s).expect("ASCII")
    } else {
        String::new()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, num)
}

/// `results.csv`: one row per controller and joint.
pub fn results_csv(scenario: &Scenario, runs: &[RunResult]) -> String {
    let u = command_unit(scenario).replace(' ', "");
    let mut s = format!(
        "controller,joint,outcome,rms_rad,max_abs_rad,iae_rad_s,ise_rad2_s,itae_rad_s2,settling_time_s,\
         measured_rms_rad,measured_max_abs_rad,command_rms_{u},command_peak_{u},\
         command_peak_requested_{u},saturated_fraction,command_total_variation_{u}\n"
    );
    for r in runs {
        let outcome = r.outcome.status();
        for (i, m) in r.metrics.iter().enumerate() {
            let e = &m.error;
            let c = &m.command;
            let _ = writeln!(
                s,
                "{},{},{outcome},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.name,
                i + 1,
                num(e.rms),
                num(e.max_abs),
                num(e.iae),
                num(e.ise),
                num(e.itae),
                opt(e.settling_time),
                num(m.measured_error.rms),
                num(m.measured_error.max_abs),
                num(c.rms),
                num(c.peak),
                num(c.peak_requested),
                num(c.saturated_fraction),
                num(c.total_variation),
            );
        }
    }
    s
}

/// The time series of one run as CSV: `t` and every channel of every joint (`q_ref_1`, ...),
/// then the controller's internal signals; written to `w` in chunks, without holding the
/// text in memory (the text of [`crate::timeseries::CsvStream`], which writes it as a run
/// goes).
pub fn write_timeseries_csv(
    w: &mut dyn std::io::Write,
    scenario: &Scenario,
    log: &Log,
) -> std::io::Result<()> {
    let mut csv = crate::timeseries::CsvStream::new(w, scenario);
    log.replay(&mut csv);
    csv.finish().map(|_| ())
}

// ---------------------------------------------------------------------------------------------
// The table for a person

/// The comparison as text tables.
pub fn table(scenario: &Scenario, ideal: bool, runs: &[RunResult]) -> String {
    let mut s = String::new();
    let w = &scenario.metrics;
    let window = match w.window_end {
        Some(e) => format!("{} s to {e} s", w.window_start),
        None => format!("t >= {} s", w.window_start),
    };
    let _ = writeln!(
        s,
        "Scenario {} ({}){}: {} joints, {} s at {} ms",
        scenario.name,
        scenario.origin,
        if ideal { ", idealised rig" } else { "" },
        scenario.rig.dof(),
        scenario.sim.duration,
        scenario.sim.period * 1e3
    );
    let _ = writeln!(
        s,
        "\nTracking error of the true joint angle over {window} (RMS: eq. 29, e_max: eq. 30;\n\
         meas.: from the measured angle, as the rig's software sees it)"
    );
    let _ = writeln!(
        s,
        "{}\n",
        if runs.iter().all(|r| r.spread.is_some()) {
            "Every number to the digits the model supports (--digits): cut at the leading digit\n\
             of the largest change that 1e-6 in an assumed rig constant or the initial angle, or\n\
             another noise seed, makes."
        } else {
            "Five significant digits, not all of which the model supports: compare --digits\n\
             keeps only those that survive 1e-6 changes of the rig's assumed constants."
        }
    );
    let _ = writeln!(
        s,
        "{:<10} {:>5}  {:>11} {:>9}  {:>11} {:>11}  {:>15} {:>10}",
        "controller",
        "joint",
        "RMS [rad]",
        "RMS [deg]",
        "e_max [rad]",
        "e_max [deg]",
        "meas. RMS [deg]",
        "settle [s]"
    );
    for r in runs {
        for (i, m) in r.metrics.iter().enumerate() {
            let e = &m.error;
            let spread = r.spread.as_ref().map(|s| &s[i]);
            let (sp, mp) = (spread.map(|s| s.error), spread.map(|s| s.measured_error));
            let _ = writeln!(
                s,
                "{:<10} {:>5}  {:>11} {:>9}  {:>11} {:>11}  {:>15} {:>10}",
                r.name,
                i + 1,
                sci(e.rms, sp.map(|p| p.rms)),
                fixed(e.rms.to_degrees(), sp.map(|p| p.rms), 4),
                sci(e.max_abs, sp.map(|p| p.max_abs)),
                fixed(e.max_abs.to_degrees(), sp.map(|p| p.max_abs), 4),
                fixed(m.measured_error.rms.to_degrees(), mp.map(|p| p.rms), 4),
                e.settling_time.map_or_else(
                    || "not settled".to_owned(),
                    |t| fixed(t, sp.map(|p| p.settling_time.unwrap_or(f64::INFINITY)), 3)
                ),
            );
        }
    }
    let unit = command_unit(scenario);
    let _ = writeln!(s, "\nCommand over {window} [{unit}]\n");
    let _ = writeln!(
        s,
        "{:<10} {:>5}  {:>9} {:>9} {:>14} {:>10} {:>12}",
        "controller", "joint", "RMS", "peak", "peak requested", "saturated", "total var."
    );
    for r in runs {
        for (i, m) in r.metrics.iter().enumerate() {
            let c = &m.command;
            let sp = r.spread.as_ref().map(|s| s[i].command);
            let _ = writeln!(
                s,
                "{:<10} {:>5}  {:>9} {:>9} {:>14} {:>9}% {:>12}",
                r.name,
                i + 1,
                fixed(c.rms, sp.map(|p| p.rms), 4),
                fixed(c.peak, sp.map(|p| p.peak), 4),
                sci(c.peak_requested, sp.map(|p| p.peak_requested)),
                fixed(
                    100.0 * c.saturated_fraction,
                    sp.map(|p| p.saturated_fraction),
                    1
                ),
                sci(c.total_variation, sp.map(|p| p.total_variation)),
            );
        }
    }
    let diverged: Vec<String> = runs
        .iter()
        .filter(|r| !r.outcome.is_completed())
        .map(|r| format!("{}: {}", r.name, r.outcome))
        .collect();
    if !diverged.is_empty() {
        let _ = writeln!(
            s,
            "\nRuns that did not complete (measures cover the samples before):"
        );
        for d in diverged {
            let _ = writeln!(s, "  {d}");
        }
    }
    s
}

/// `v` in scientific notation: five significant digits, or those a relative `spread` leaves.
fn sci(v: f64, spread: Option<f64>) -> String {
    let d = spread.map_or(5, |r| fuzzytrack::study::digits::digits(v, r));
    format!("{:.*e}", d - 1, v)
}

/// `v` with `decimals` decimals, or fewer: those a relative `spread` leaves (in scientific
/// notation when even the units digit is not supported, `2e1`).
fn fixed(v: f64, spread: Option<f64>, decimals: usize) -> String {
    match spread {
        Some(r) if v != 0.0 && v.is_finite() => {
            let d = fuzzytrack::study::digits::digits(v, r) as i32;
            let magnitude = v.abs().log10().floor() as i32;
            if d - 1 - magnitude < 0 {
                format!("{:.*e}", (d - 1) as usize, v)
            } else {
                let decimals = (d - 1 - magnitude).min(decimals as i32) as usize;
                format!("{v:.decimals$}")
            }
        }
        _ => format!("{v:.decimals$}"),
    }
}
