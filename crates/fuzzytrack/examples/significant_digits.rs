//! How many digits of the paper comparison's measures the model supports
//! (`fuzzytrack::study::digits`): every assumed constant of the rig nudged by one part in a
//! million, the initial angle by 1e-6 rad, the noise redrawn with other seeds. Prints, per
//! controller and joint, the largest relative change of each measure and, in brackets, the
//! significant digits of its value that survive it, for the full twin and for the idealised rig.
//!
//! `cargo run --release -p fuzzytrack --example significant_digits [SCENARIO]`

use fuzzytrack::metrics::JointMetrics;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::study::digits;

/// A measure of a joint, by name.
type Measure = (&'static str, fn(&JointMetrics) -> f64);

const MEASURES: [Measure; 7] = [
    ("RMS", |m| m.error.rms),
    ("e_max", |m| m.error.max_abs),
    ("meas. RMS", |m| m.measured_error.rms),
    ("command RMS", |m| m.command.rms),
    ("peak requested", |m| m.command.peak_requested),
    ("saturated", |m| m.command.saturated_fraction),
    ("total var.", |m| m.command.total_variation),
];

fn report(title: &str, s: &Scenario) {
    println!("\n{title}:");
    for (what, _) in digits::perturbations(s) {
        println!("  perturbation: {what}");
    }
    let nominal = digits::measures(s);
    let spread = digits::spreads(s, &nominal);
    print!("{:<10} {:>5}", "controller", "joint");
    for (name, _) in MEASURES {
        print!(" {name:>15}");
    }
    println!(" {:>15}", "settle");
    for (c, ctl) in s.controllers.iter().enumerate() {
        for (j, m) in spread[c].iter().enumerate() {
            let m0 = &nominal[c].1[j];
            print!("{:<10} {:>5}", ctl.name, j + 1);
            for (_, f) in MEASURES {
                print!(" {:>10.1e} ({})", f(m), digits::digits(f(m0), f(m)));
            }
            match (m.error.settling_time, m0.error.settling_time) {
                (Some(r), Some(t)) => println!(" {:>10.1e} ({})", r, digits::digits(t, r)),
                (Some(r), None) => println!(" {r:>15.1e}"),
                (None, _) => println!(" {:>15}", "never settles"),
            }
        }
    }
}

fn main() {
    let s = match std::env::args().nth(1) {
        Some(path) => Scenario::load(std::path::Path::new(&path)).expect("a valid scenario"),
        None => Scenario::paper(),
    };
    report("Full rig", &s);
    report("Idealised rig", &s.idealised());
}
