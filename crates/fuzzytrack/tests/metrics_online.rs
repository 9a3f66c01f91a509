//! The measures computed as a run goes (`OnlineMetrics`, what `sweep` and `--no-files` use)
//! are those of the recorded log (`metrics::from_log`), to the bit: every controller of every
//! built-in scenario, with the paper's window and with a closed window, on runs that complete
//! and on runs the safety supervisor ends early.

use fuzzytrack::metrics::{self, JointMetrics, MetricsConfig, OnlineMetrics};
use fuzzytrack::safety::{SafeCommand, SafetyConfig};
use fuzzytrack::scenario::{BUILTIN, Scenario};
use fuzzytrack::sim::Simulation;

/// Every number of a joint's measures, as bits (NaN compares too); the settling times as
/// `None` or bits.
fn bits(m: &[JointMetrics]) -> Vec<Option<u64>> {
    let mut out = Vec::new();
    for j in m {
        for e in [&j.error, &j.measured_error] {
            out.extend(
                [e.rms, e.max_abs, e.iae, e.ise, e.itae]
                    .iter()
                    .map(|x| Some(x.to_bits())),
            );
            out.push(e.settling_time.map(f64::to_bits));
        }
        let c = &j.command;
        out.extend(
            [
                c.rms,
                c.peak,
                c.peak_requested,
                c.saturated_fraction,
                c.total_variation,
            ]
            .iter()
            .map(|x| Some(x.to_bits())),
        );
    }
    out
}

/// Runs every controller of `s` on `sim` twice, recorded and online, and compares.
fn same_measures(s: &Scenario, mut sim: Simulation<fuzzytrack::model::Robot>, what: &str) {
    let limits = s.command_limits();
    for named in &s.controllers {
        let mut c = named.instantiate().unwrap();
        let recorded = sim.run(&mut c).unwrap();
        let want = metrics::from_log(sim.log(), s.sim.period, &limits, &s.metrics);
        let rows = sim.log().len();
        let mut online = OnlineMetrics::new(s.sim.period, &limits, &s.metrics);
        let outcome = sim.run_into(&mut c, &mut online, None).unwrap();
        assert_eq!(outcome, recorded, "{what} {}", named.name);
        assert_eq!(online.rows(), rows, "{what} {}", named.name);
        assert_eq!(sim.log().len(), rows, "run_into leaves the log alone");
        assert_eq!(
            bits(&online.finish()),
            bits(&want),
            "{what} {}: online {:?} recorded {:?}",
            named.name,
            online.finish(),
            want
        );
    }
}

fn scenarios() -> Vec<Scenario> {
    let mut all: Vec<Scenario> = BUILTIN
        .iter()
        .map(|(name, _)| Scenario::builtin(name).unwrap())
        .collect();
    all.push(Scenario::paper().idealised());
    for s in &mut all {
        s.sim.duration = s.sim.duration.min(4.0);
    }
    all
}

#[test]
fn online_measures_are_the_recorded_ones_to_the_bit() {
    for s in scenarios() {
        same_measures(&s, s.simulation(), &s.name);
    }
}

#[test]
fn the_same_with_a_closed_window_and_with_an_empty_one() {
    for s in scenarios() {
        for (start, end) in [(0.5, Some(1.25)), (0.0, Some(0.0105)), (7.0, None)] {
            let mut s = s.clone();
            s.metrics = MetricsConfig {
                window_start: start,
                window_end: end,
                ..s.metrics
            };
            let what = format!("{} [{start}, {end:?}]", s.name);
            same_measures(&s, s.simulation(), &what);
        }
    }
}

#[test]
fn the_same_on_runs_the_supervisor_ends_early() {
    let s = Scenario::paper();
    let d = f64::to_radians;
    let safety = SafetyConfig {
        safe_command: SafeCommand::Hold,
        // Trips every controller during its transient (both joints start 10 degrees off).
        tracking_error_max: Some(vec![d(10.1); 2]),
        ..SafetyConfig::default()
    };
    let mut s = s.clone();
    s.metrics.window_start = 0.0;
    let sim = s.simulation().with_safety(safety).unwrap();
    same_measures(&s, sim, "tripped");
}
