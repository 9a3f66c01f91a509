//! Shared helpers of the `identify_*` tests: the paper's twin on an exciting reference, and
//! synthetic logs from it.

#![allow(dead_code)]

use fuzzytrack::identify::RunLog;
use fuzzytrack::scenario::Scenario;

/// The paper's scenario with an exciting reference: two sinusoids per joint would need the
/// Fourier kind; one sinusoid per joint with different frequencies, tracked by the PD, over
/// `duration` seconds, sensor noise seed `seed`.
pub fn exciting_paper(duration: f64, seed: u64) -> Scenario {
    let text = fuzzytrack::scenario::PAPER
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
    let traj = "[[trajectory.joint]]\nkind = \"sinusoid\"\noffset_deg = 10.0\namplitude_deg = 25.0\nfrequency_hz = 0.13\n\n[[trajectory.joint]]\nkind = \"sinusoid\"\noffset_deg = -10.0\namplitude_deg = 30.0\nfrequency_hz = 0.21\nphase_deg = 40.0\n\n";
    let text = format!("{}{}{}", &text[..start], traj, &text[end..]);
    Scenario::from_toml(&text, "exciting-paper").unwrap()
}

/// A synthetic log of `scenario` under its controller `controller`.
pub fn synthetic_log(scenario: &Scenario, controller: &str) -> RunLog {
    let mut sim = scenario.simulation();
    let mut c = scenario.controller(controller).unwrap().build().unwrap();
    let outcome = sim.run(&mut c).unwrap();
    assert!(outcome.is_completed(), "{outcome}");
    RunLog::from_sim(sim.log(), &format!("{}-{controller}", scenario.name))
}
