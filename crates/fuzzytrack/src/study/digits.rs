//! The significant digits of a scenario's measures: how far each one moves under changes that
//! the model cannot resolve.
//!
//! Each perturbation is applied alone to the nominal scenario's truth (a model-based
//! controller keeps its own model):
//!
//! - every assumed constant of the rig's motors (resistance; torque and back-EMF constant
//!   together), of its friction (viscous; Coulomb and static together) and its ADC offsets,
//!   scaled by `1 + 1e-6`, where the rig has them;
//! - the initial angle of the first joint moved by `1e-6` rad;
//! - the sensor noise redrawn with five other seeds, where the rig is noisy.
//!
//! No datasheet or identification pins any of these down to one part in a million, and another
//! noise seed is another, equally likely, run of the same rig. For each controller, joint and
//! measure the spread is the largest relative change over the perturbations,
//!
//! ```text
//! r = max_p |m_p - m_0| / |m_0|      (infinite when m_0 = 0 but m_p is not, when a run
//!                                     diverges in one case only, or settles in one case only)
//! ```
//!
//! The spread of a measure `m` is `delta = r |m|`. As with a measurement uncertainty, the
//! number is cut at the leading digit of its spread: printed with `d` significant digits its
//! last digit is worth `u = 10^(floor(log10 |m|) + 1 - d)`, and the model supports the largest
//! `d` (between 1 and [`MAX_DIGITS`]) with `u >= 10^floor(log10 delta)`. A 0.0922 that moves by
//! 0.0010 is printed 0.092, a 18.9 that moves by 1.2 is 19. `fuzzytrack compare --digits`
//! prints every cell of its tables that way;
//! `cargo run --release -p fuzzytrack --example significant_digits` shows the spreads.

use rayon::prelude::*;

use crate::metrics::{self, CommandMetrics, ErrorMetrics, JointMetrics};
use crate::rig::{ActuatorParams, PositionSensor};
use crate::scenario::Scenario;

/// Relative size of the nudges of the rig's constants and absolute nudge of the initial angle
/// [rad].
pub const NUDGE: f64 = 1e-6;

/// Number of other noise seeds tried on a noisy rig.
pub const NOISE_SEEDS: u64 = 5;

/// Most digits ever claimed.
pub const MAX_DIGITS: usize = 5;

/// The perturbed scenarios, each with what was changed.
#[must_use]
pub fn perturbations(base: &Scenario) -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    let scale = 1.0 + NUDGE;
    let mut push = |what: &str, f: &dyn Fn(&mut Scenario) -> bool| {
        let mut s = base.clone();
        if f(&mut s) {
            out.push((what.to_owned(), s));
        }
    };
    push("motor resistance x (1 + 1e-6)", &|s| {
        let mut any = false;
        for j in &mut s.rig.joints {
            if let ActuatorParams::DcMotor { motor, .. } = &mut j.actuator {
                motor.resistance *= scale;
                any = true;
            }
        }
        any
    });
    push("motor constants x (1 + 1e-6)", &|s| {
        let mut any = false;
        for j in &mut s.rig.joints {
            if let ActuatorParams::DcMotor { motor, .. } = &mut j.actuator {
                motor.torque_constant *= scale;
                motor.back_emf_constant *= scale;
                any = true;
            }
        }
        any
    });
    push("viscous friction x (1 + 1e-6)", &|s| {
        let mut any = false;
        for j in &mut s.rig.joints {
            j.friction.viscous *= scale;
            any |= j.friction.viscous > 0.0;
        }
        any
    });
    push("Coulomb and static friction x (1 + 1e-6)", &|s| {
        let mut any = false;
        for j in &mut s.rig.joints {
            j.friction.coulomb *= scale;
            j.friction.stiction *= scale;
            any |= j.friction.stiction > 0.0;
        }
        any
    });
    push("ADC offset x (1 + 1e-6)", &|s| {
        let mut any = false;
        for j in &mut s.rig.joints {
            if let PositionSensor::Potentiometer { adc, .. } = &mut j.sensor {
                adc.offset *= scale;
                any |= adc.offset != 0.0;
            }
        }
        any
    });
    push("initial angle of joint 1 + 1e-6 rad", &|s| {
        s.initial.q[0] += NUDGE;
        true
    });
    if base.rig.joints.iter().any(|j| j.is_noisy()) {
        for k in 1..=NOISE_SEEDS {
            let seed = base.sim.seed.wrapping_add(k);
            push(&format!("noise seed {seed}"), &|s| {
                s.sim.seed = seed;
                true
            });
        }
    }
    out
}

/// Every joint's measures of every controller of `s`: `[controller][joint]`, and whether each
/// run completed.
#[must_use]
pub fn measures(s: &Scenario) -> Vec<(bool, Vec<JointMetrics>)> {
    let mut sim = s.simulation();
    let limits = s.command_limits();
    s.controllers
        .iter()
        .map(|c| {
            // As a study's trial: static dispatch, the measures as the run goes (the same
            // numbers to the bit as from the log), no samples kept.
            let mut ctl = c.instantiate().expect("validated with the scenario");
            let mut online = metrics::OnlineMetrics::new(s.sim.period, &limits, &s.metrics);
            let outcome = sim
                .run_into(&mut ctl, &mut online, None)
                .expect("controllers are built for the scenario's robot");
            (outcome.is_completed(), online.finish())
        })
        .collect()
}

/// `|b - a| / |a|`, infinite when `a = 0` but `b` is not (and for NaN).
fn relative(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        0.0
    } else if a == 0.0 || !a.is_finite() || !b.is_finite() {
        f64::INFINITY
    } else {
        ((b - a) / a).abs()
    }
}

fn relative_option(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (None, None) => None,
        (Some(a), Some(b)) => Some(relative(a, b)),
        _ => Some(f64::INFINITY),
    }
}

fn error_change(a: &ErrorMetrics, b: &ErrorMetrics) -> ErrorMetrics {
    ErrorMetrics {
        rms: relative(a.rms, b.rms),
        max_abs: relative(a.max_abs, b.max_abs),
        iae: relative(a.iae, b.iae),
        ise: relative(a.ise, b.ise),
        itae: relative(a.itae, b.itae),
        settling_time: relative_option(a.settling_time, b.settling_time),
    }
}

fn command_change(a: &CommandMetrics, b: &CommandMetrics) -> CommandMetrics {
    CommandMetrics {
        rms: relative(a.rms, b.rms),
        peak: relative(a.peak, b.peak),
        peak_requested: relative(a.peak_requested, b.peak_requested),
        saturated_fraction: relative(a.saturated_fraction, b.saturated_fraction),
        total_variation: relative(a.total_variation, b.total_variation),
    }
}

fn error_max(a: &mut ErrorMetrics, b: &ErrorMetrics) {
    a.rms = a.rms.max(b.rms);
    a.max_abs = a.max_abs.max(b.max_abs);
    a.iae = a.iae.max(b.iae);
    a.ise = a.ise.max(b.ise);
    a.itae = a.itae.max(b.itae);
    a.settling_time = match (a.settling_time, b.settling_time) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, y) => x.or(y),
    };
}

fn command_max(a: &mut CommandMetrics, b: &CommandMetrics) {
    a.rms = a.rms.max(b.rms);
    a.peak = a.peak.max(b.peak);
    a.peak_requested = a.peak_requested.max(b.peak_requested);
    a.saturated_fraction = a.saturated_fraction.max(b.saturated_fraction);
    a.total_variation = a.total_variation.max(b.total_variation);
}

/// The relative spread of every measure, `[controller][joint]`, as a [`JointMetrics`] whose
/// fields hold `r` instead of the measure (a `settling_time` of `None`: never settles in any
/// case). `nominal` is [`measures`] of `base`. The perturbed runs go in parallel.
#[must_use]
pub fn spreads(base: &Scenario, nominal: &[(bool, Vec<JointMetrics>)]) -> Vec<Vec<JointMetrics>> {
    let perturbed: Vec<Vec<(bool, Vec<JointMetrics>)>> = perturbations(base)
        .par_iter()
        .map(|(_, s)| measures(s))
        .collect();
    nominal
        .iter()
        .enumerate()
        .map(|(c, (completed, joints))| {
            joints
                .iter()
                .enumerate()
                .map(|(j, m0)| {
                    // No change yet: zeros (and a settling time that is None where it is).
                    let mut worst = JointMetrics {
                        error: error_change(&m0.error, &m0.error),
                        measured_error: error_change(&m0.measured_error, &m0.measured_error),
                        command: CommandMetrics::default(),
                    };
                    for p in &perturbed {
                        let (done, pj) = &p[c];
                        let mp = &pj[j];
                        if done != completed {
                            worst = infinite();
                            break;
                        }
                        error_max(&mut worst.error, &error_change(&m0.error, &mp.error));
                        error_max(
                            &mut worst.measured_error,
                            &error_change(&m0.measured_error, &mp.measured_error),
                        );
                        command_max(
                            &mut worst.command,
                            &command_change(&m0.command, &mp.command),
                        );
                    }
                    worst
                })
                .collect()
        })
        .collect()
}

fn infinite() -> JointMetrics {
    let e = ErrorMetrics {
        rms: f64::INFINITY,
        max_abs: f64::INFINITY,
        iae: f64::INFINITY,
        ise: f64::INFINITY,
        itae: f64::INFINITY,
        settling_time: Some(f64::INFINITY),
    };
    JointMetrics {
        error: e,
        measured_error: e,
        command: CommandMetrics {
            rms: f64::INFINITY,
            peak: f64::INFINITY,
            peak_requested: f64::INFINITY,
            saturated_fraction: f64::INFINITY,
            total_variation: f64::INFINITY,
        },
    }
}

/// Significant digits of `value` that a relative spread `r` leaves (see the module doc): the
/// number is cut at the leading digit of its spread `r |value|`,
/// `d = floor(log10 |value|) - floor(log10 (r |value|)) + 1`, between 1 and [`MAX_DIGITS`].
/// A zero or non-finite value, or no spread, has [`MAX_DIGITS`]; an infinite spread 1.
#[must_use]
pub fn digits(value: f64, r: f64) -> usize {
    if value == 0.0 || !value.is_finite() || r <= 0.0 {
        return MAX_DIGITS;
    }
    if !r.is_finite() {
        return 1;
    }
    let d = value.abs().log10().floor() - (r * value.abs()).log10().floor() + 1.0;
    d.clamp(1.0, MAX_DIGITS as f64) as usize
}
