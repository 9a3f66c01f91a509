//! Warnings before a run: a scenario that is valid but whose set-up cannot do what it asks.
//! Each is a [`Problem`] named as the user wrote the key, with its line when the text is
//! known. None of them stops a run (the run may be meant to show exactly that); the commands
//! print them on stderr before they start.
//!
//! | warning | condition, per joint `i` |
//! |---|---|
//! | reference too fast | `max_t |qd_ref,i(t)| > w_nl,i`, the no-load speed `v_max / (K_e N)` of a DC-motor drive at its largest voltage (see `rig::capability`) |
//! | gravity beyond the actuator | `max |g_i(q)| > T_max,i` over the reference and the initial angle, with the robot's gravity model; `T_max` the stall torque `N K_t v_max / R` of a DC motor or the limit of a torque drive |
//! | window beyond the run | `window_start` after the last sample `(n - 1) T`: every measure empty; `window_end` after `sim.duration`: the window is cut |
//! | angle outside the sensor | the initial angle or the reference beyond the `|q|` a potentiometer and its ADC report |
//!
//! The reference is sampled at the control instants `t_k = k T` the controller sees (at most
//! 200 000 of them, evenly spread, for very long runs).

use toml::Table;

use super::Scenario;
use super::check::{self, Problem};
use crate::model::Dynamics;
use crate::rig::{ActuatorParams, JointRigParams};

/// At most this many reference samples are checked.
const MAX_SAMPLES: usize = 200_000;

/// Relative margin before a demand counts as beyond a limit (rounding of equal values).
const MARGIN: f64 = 1e-9;

/// The largest `|value|` of a joint over the samples, and where it occurs.
#[derive(Debug, Clone, Copy, Default)]
struct Peak {
    value: f64,
    /// Time on the reference [s]; `None` at the initial angle.
    at: Option<f64>,
}

impl Peak {
    fn offer(&mut self, value: f64, at: Option<f64>) {
        if value.abs() > self.value.abs() {
            *self = Self { value, at };
        }
    }

    /// `at t = 5 s` on the reference, `at the initial angle` else.
    fn when(&self) -> String {
        match self.at {
            Some(t) => format!("at t = {} s", round(t)),
            None => "at the initial angle".to_owned(),
        }
    }
}

/// The demands of the scenario on each joint: peak reference speed and angle, peak gravity
/// torque (reference and initial angle).
struct Demands {
    speed: Vec<Peak>,
    angle: Vec<Peak>,
    gravity: Vec<Peak>,
}

fn demands(s: &Scenario) -> Demands {
    let n = s.rig.dof();
    let samples = s.sim.samples().max(1);
    let stride = samples.div_ceil(MAX_SAMPLES).max(1);
    let mut d = Demands {
        speed: vec![Peak::default(); n],
        angle: vec![Peak::default(); n],
        gravity: vec![Peak::default(); n],
    };
    let mut data = s.robot.make_data();
    let (mut q, mut qd, mut qdd, mut g) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    s.robot.gravity(&mut data, &s.initial.q, &mut g);
    for (peak, gi) in d.gravity.iter_mut().zip(&g) {
        peak.offer(*gi, None);
    }
    let mut k = 0;
    loop {
        let t = k as f64 * s.sim.period;
        s.trajectory.sample_into(t, &mut q, &mut qd, &mut qdd);
        s.robot.gravity(&mut data, &q, &mut g);
        for i in 0..n {
            d.speed[i].offer(qd[i], Some(t));
            d.angle[i].offer(q[i], Some(t));
            d.gravity[i].offer(g[i], Some(t));
        }
        if k == samples - 1 {
            break;
        }
        k = (k + stride).min(samples - 1);
    }
    d
}

/// What the scenario asks that its set-up cannot do (see the module doc), in file order.
#[must_use]
pub fn warnings(s: &Scenario) -> Vec<Problem> {
    let raw: Table = s.source.parse().unwrap_or_default();
    let key = |k: &str| check::user_key(&raw, k);
    let d = demands(s);
    let mut out = Vec::new();
    for (i, joint) in s.rig.joints.iter().enumerate() {
        let trajectory = key(&format!("trajectory.joint[{i}]"));
        let speed = d.speed[i];
        if let Some(w) = joint.no_load_speed()
            && speed.value.abs() > w * (1.0 + MARGIN)
        {
            out.push(Problem::new(
                trajectory.clone(),
                format!(
                    "the reference reaches {} {}, above joint {}'s no-load speed of {} \
                     ({}): the motor cannot turn that fast even unloaded; slow the reference, \
                     or give the drive more volts or the gear a lower ratio",
                    per_second(speed.value.abs()),
                    speed.when(),
                    i + 1,
                    per_second(w),
                    motor_sum(joint, false)
                ),
            ));
        }
        if let Some(range) = joint.angle_range() {
            let q0 = s.initial.q[i];
            if q0.abs() > range * (1.0 + MARGIN) {
                out.push(Problem::rule(
                    format!("initial.q_deg[{i}]"),
                    round(q0.to_degrees()),
                    format!(
                        "outside the +-{} deg that joint {}'s sensor reports (its \
                         potentiometer's span and ADC's range): the measured angle starts \
                         saturated",
                        round(range.to_degrees()),
                        i + 1
                    ),
                ));
            }
            let angle = d.angle[i];
            if angle.value.abs() > range * (1.0 + MARGIN) {
                out.push(Problem::new(
                    trajectory.clone(),
                    format!(
                        "the reference reaches {} deg {}, outside the +-{} deg that joint {}'s \
                         sensor reports (its potentiometer's span and ADC's range): the \
                         measured angle saturates there",
                        round(angle.value.to_degrees()),
                        angle.when(),
                        round(range.to_degrees()),
                        i + 1
                    ),
                ));
            }
        }
        let gravity = d.gravity[i];
        if let Some(limit) = joint.peak_torque()
            && gravity.value.abs() > limit * (1.0 + MARGIN)
        {
            let (section, what) = match &joint.actuator {
                ActuatorParams::DcMotor { .. } => (
                    "motor",
                    format!(
                        "its motor's stall torque of {} N m ({})",
                        round(limit),
                        motor_sum(joint, true)
                    ),
                ),
                ActuatorParams::Torque(_) => (
                    "drive",
                    format!("the {} N m its drive can apply", round(limit)),
                ),
            };
            out.push(Problem::new(
                key(&format!("rig.joint[{i}].{section}")),
                format!(
                    "gravity needs up to {} N m at joint {} {}, more than {what}: the actuator \
                     cannot hold the arm there",
                    round(gravity.value.abs()),
                    i + 1,
                    match gravity.at {
                        Some(_) => format!("on the reference {}", gravity.when()),
                        None => gravity.when(),
                    }
                ),
            ));
        }
    }
    window(s, &mut out);
    check::locate(&mut out, &s.source);
    out
}

/// The measure window against the run.
fn window(s: &Scenario, out: &mut Vec<Problem>) {
    let duration = s.sim.duration;
    let last = (s.sim.samples().max(1) - 1) as f64 * s.sim.period;
    let m = &s.metrics;
    if m.window_start > last + 1e-9 {
        out.push(Problem::rule(
            "metrics.window_start",
            format!("{}", m.window_start),
            format!(
                "after the last sample of the run (t = {} s; sim.duration = {duration} s): every \
                 measure would be empty",
                round(last)
            ),
        ));
    } else if let Some(end) = m.window_end
        && end > duration * (1.0 + MARGIN) + 1e-9
    {
        out.push(Problem::rule(
            "metrics.window_end",
            format!("{end}"),
            format!(
                "beyond the end of the run (sim.duration = {duration} s): the measures cover \
                 {} s to {duration} s only",
                m.window_start
            ),
        ));
    }
}

/// `0.262 rad/s (15.0 deg/s)`.
fn per_second(w: f64) -> String {
    format!("{} rad/s ({} deg/s)", round(w), round(w.to_degrees()))
}

/// Where a DC motor's limit comes from: `24 V at most on the motor, K_e = 0.07639 V s/rad,
/// gear 1200:1` for its speed, with `K_t` and `R` for its torque; empty for a torque drive.
fn motor_sum(joint: &JointRigParams, torque: bool) -> String {
    match &joint.actuator {
        ActuatorParams::DcMotor { motor, gear, .. } => {
            let v = round(joint.motor_voltage_max().unwrap_or(0.0));
            let n = round(gear.ratio);
            if torque {
                format!(
                    "{v} V at most on the motor, K_t = {} N m/A, R = {} ohm, gear {n}:1",
                    round(motor.torque_constant),
                    round(motor.resistance)
                )
            } else {
                format!(
                    "{v} V at most on the motor, K_e = {} V s/rad, gear {n}:1",
                    round(motor.back_emf_constant)
                )
            }
        }
        ActuatorParams::Torque(_) => String::new(),
    }
}

/// `x` to four significant digits, without trailing zeros.
fn round(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::round;

    #[test]
    fn four_significant_digits() {
        assert_eq!(round(0.2617993877991494), "0.2618");
        assert_eq!(round(15.0), "15");
        assert_eq!(round(7.499999), "7.5");
        assert_eq!(round(1200.0), "1200");
        assert_eq!(round(-150.0), "-150");
        assert_eq!(round(293.354391), "293.4");
    }
}
