//! The rig's stages behave as their equations say, checked through the whole loop: motor
//! steady state and electrical time constant, stick-slip friction holding and breaking away,
//! backlash dead travel, ADC offset, computation delay, dead zone, seeded noise.

use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::model::Planar2;
use fuzzytrack::rig::{
    ActuatorParams, FrictionModel, FrictionParams, JointRigParams, PositionSensor, RigParams,
    VelocityEstimator,
};
use fuzzytrack::sim::{Channel, InitialState, SimConfig, Simulation};
use fuzzytrack::trajectory::{JointTrajectory, Trajectory};

/// Commands a constant value on every joint.
struct Constant(Vec<f64>);

impl Controller for Constant {
    fn name(&self) -> &str {
        "constant"
    }
    fn dof(&self) -> usize {
        self.0.len()
    }
    fn reset(&mut self) {}
    fn update(&mut self, _: &ControlInput<'_>, command: &mut [f64]) {
        command.copy_from_slice(&self.0);
    }
}

/// Commands `k` times the sample index on joint 1 (a ramp), zero elsewhere.
struct Ramp(usize);

impl Controller for Ramp {
    fn name(&self) -> &str {
        "ramp"
    }
    fn dof(&self) -> usize {
        2
    }
    fn reset(&mut self) {
        self.0 = 0;
    }
    fn update(&mut self, _: &ControlInput<'_>, command: &mut [f64]) {
        command[0] = 0.001 * self.0 as f64;
        command[1] = 0.0;
        self.0 += 1;
    }
}

fn ideal_paper_rig() -> RigParams {
    RigParams::paper().idealised()
}

fn sim(rig: RigParams, config: SimConfig) -> Simulation<Planar2> {
    Simulation::new(
        Planar2::paper(),
        rig,
        Trajectory::new(vec![JointTrajectory::Constant(0.0); 2]).unwrap(),
        InitialState {
            q: vec![0.0, 0.0],
            qd: vec![0.0, 0.0],
        },
        config,
    )
    .unwrap()
}

fn config(duration: f64) -> SimConfig {
    SimConfig {
        duration,
        ..SimConfig::paper()
    }
}

fn motor_constants(j: &JointRigParams) -> (f64, f64, f64) {
    let ActuatorParams::DcMotor { drive, motor, gear } = &j.actuator else {
        panic!("a DC motor")
    };
    (
        drive.gain,
        gear.ratio * motor.torque_constant,
        motor.resistance,
    )
}

#[test]
fn a_constant_voltage_settles_at_the_no_load_speed() {
    // Without friction a constant command v gives the speed k_a v / k at the joint
    // (k = N K_t = N K_e): 2.4 * 5 V / 91.67 V s/rad = 0.1309 rad/s.
    let rig = ideal_paper_rig();
    let (gain, k, _) = motor_constants(&rig.joints[0]);
    let mut s = sim(rig, config(1.0));
    s.run(&mut Constant(vec![5.0, -3.0])).unwrap();
    let qd = |j| *s.log().series(Channel::Qd, j).last().unwrap();
    assert!((qd(0) - gain * 5.0 / k).abs() < 1e-6, "{}", qd(0));
    assert!((qd(1) + gain * 3.0 / k).abs() < 1e-6, "{}", qd(1));
    // No current flows at no-load speed.
    assert!(s.log().series(Channel::Current, 0).last().unwrap().abs() < 1e-7);
}

#[test]
fn inductance_delays_the_current_by_l_over_r() {
    let mut rig = ideal_paper_rig();
    let r = motor_constants(&rig.joints[0]).2;
    let tau_e = 2e-3; // L/R = 2 ms
    for j in &mut rig.joints {
        if let ActuatorParams::DcMotor { motor, .. } = &mut j.actuator {
            motor.inductance = tau_e * motor.resistance;
        }
    }
    let mut s = sim(
        rig,
        SimConfig {
            substeps: 20,
            ..config(0.02)
        },
    );
    s.run(&mut Constant(vec![10.0, 0.0])).unwrap();
    let i = s.log().series(Channel::Current, 0);
    // Stall current 24 V / R; the arm barely moves in 2 ms, so i(t) ≈ (V/R)(1 - exp(-t/tau)).
    let i_stall = 24.0 / r;
    let at = |t: f64| i[(t / 1e-3).round() as usize];
    assert!(
        (at(0.002) / i_stall - (1.0 - (-1.0f64).exp())).abs() < 0.02,
        "{}",
        at(0.002) / i_stall
    );
    assert!(at(0.0).abs() < 1e-12);
}

#[test]
fn stick_slip_friction_holds_below_breakaway_and_slips_above() {
    let mut rig = ideal_paper_rig();
    for j in &mut rig.joints {
        j.friction = FrictionParams {
            model: FrictionModel::StickSlip,
            viscous: 0.0,
            coulomb: 0.10,
            stiction: 0.15,
            stribeck_velocity: 0.05,
            zero_velocity: 1e-4,
        };
    }
    let (gain, k, r) = motor_constants(&rig.joints[0]);
    // At rest the motor's stall torque per volt of command is gain k / R.
    let breakaway_volts = 0.15 * r / (gain * k);
    let mut s = sim(rig.clone(), config(0.5));
    s.run(&mut Constant(vec![0.8 * breakaway_volts, 0.0]))
        .unwrap();
    let q = s.log().series(Channel::Q, 0);
    assert!(
        q.last().unwrap().abs() < 1e-6,
        "held joint moved to {}",
        q.last().unwrap()
    );
    let mut s = sim(rig, config(0.5));
    s.run(&mut Constant(vec![1.5 * breakaway_volts, 0.0]))
        .unwrap();
    let q = s.log().series(Channel::Q, 0);
    assert!(
        *q.last().unwrap() > 1e-3,
        "released joint stayed at {}",
        q.last().unwrap()
    );
}

#[test]
fn backlash_gives_dead_travel() {
    // Joint 1 starts in the middle of a 0.5 deg gap; a slow voltage ramp turns the rotor. The
    // joint must not move before the rotor has crossed half the gap. The rotor (0.288 kg m²)
    // is much heavier than the link, so until contact it moves as the rigid arm would.
    let b = 0.5f64.to_radians();
    let rigid = ideal_paper_rig();
    let mut loose = rigid.clone();
    for j in &mut loose.joints {
        if let ActuatorParams::DcMotor { gear, .. } = &mut j.actuator {
            gear.backlash = b;
        }
    }
    let cfg = SimConfig {
        substeps: 8,
        ..config(1.0)
    };
    let mut s = sim(rigid, cfg.clone());
    s.run(&mut Ramp(0)).unwrap();
    let rotor_travel = s.log().series(Channel::Q, 0).to_vec();
    let mut s = sim(loose, cfg);
    s.run(&mut Ramp(0)).unwrap();
    assert!(s.plant().layout().rotor.is_some());
    let q = s.log().series(Channel::Q, 0);
    let first = q
        .iter()
        .position(|v| v.abs() > 1e-9)
        .expect("the joint moves eventually");
    let travel = rotor_travel[first];
    assert!(
        (travel - 0.5 * b).abs() < 0.1 * b,
        "the joint started when the rotor had turned {travel} rad (half gap {})",
        0.5 * b
    );
    // Afterwards the joint follows the rotor, a half gap behind on average.
    let lag: f64 = (800..1000).map(|k| rotor_travel[k] - q[k]).sum::<f64>() / 200.0;
    assert!((lag - 0.5 * b).abs() < 0.5 * b, "mean lag {lag}");
}

#[test]
fn the_adc_offset_shifts_the_measured_angle() {
    let mut rig = ideal_paper_rig();
    let offset = 4.5e-3;
    for j in &mut rig.joints {
        j.sensor = match RigParams::paper().joints[0].sensor {
            PositionSensor::Potentiometer { pot, mut adc } => {
                adc.offset = offset;
                adc.noise_rms = 0.0;
                PositionSensor::Potentiometer { pot, adc }
            }
            s => s,
        };
    }
    let mut s = sim(rig, config(0.01));
    s.run(&mut Constant(vec![0.0, 0.0])).unwrap();
    let q_meas = s.log().series(Channel::QMeas, 0)[0];
    // 4.5 mV / (0.033 V/deg) = 0.13636 deg, to one ADC count (20 V / 65536).
    let expected = (offset / 0.033f64).to_radians();
    let count = (20.0 / 65536.0 / 0.033f64).to_radians();
    assert!(
        (q_meas - expected).abs() <= 0.5 * count,
        "{q_meas} vs {expected}"
    );
}

#[test]
fn computation_delay_applies_each_command_one_period_late() {
    let mut s = sim(
        ideal_paper_rig(),
        SimConfig {
            computation_delay: true,
            ..config(0.05)
        },
    );
    s.run(&mut Ramp(0)).unwrap();
    let (cmd, dac) = (
        s.log().series(Channel::Command, 0),
        s.log().series(Channel::Dac, 0),
    );
    assert_eq!(dac[0], 0.0);
    for k in 1..cmd.len() {
        assert_eq!(dac[k], cmd[k - 1]);
    }
}

#[test]
fn the_dead_zone_swallows_small_commands() {
    let mut rig = ideal_paper_rig();
    for j in &mut rig.joints {
        if let ActuatorParams::DcMotor { drive, .. } = &mut j.actuator {
            drive.dead_zone = 0.5;
        }
    }
    let mut s = sim(rig, config(0.01));
    s.run(&mut Constant(vec![0.4, 1.5])).unwrap();
    assert_eq!(s.log().series(Channel::Drive, 0)[0], 0.0);
    assert!((s.log().series(Channel::Drive, 1)[0] - 2.4).abs() < 1e-12);
}

#[test]
fn noise_is_seeded() {
    let rig = RigParams::paper();
    let run = |seed: u64| {
        let mut s = sim(
            rig.clone(),
            SimConfig {
                seed,
                ..config(0.2)
            },
        );
        s.run(&mut Constant(vec![1.0, 1.0])).unwrap();
        s.log().series(Channel::QMeas, 0).to_vec()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn the_filtered_differentiator_smooths_the_velocity() {
    let noisy = RigParams::paper();
    let mut filtered = noisy.clone();
    for j in &mut filtered.joints {
        j.velocity = VelocityEstimator::Filtered { cutoff_hz: 20.0 };
    }
    let tv = |rig: RigParams| {
        let mut s = sim(rig, config(1.0));
        s.run(&mut Constant(vec![3.0, 3.0])).unwrap();
        let v = s.log().series(Channel::QdEst, 0);
        v.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>()
    };
    assert!(tv(filtered) < 0.2 * tv(noisy));
}

/// A rigid gear's rotor moves with its joint: with backlash in gear 1 only, the rotor block
/// exists and the rates of joint 2's rotor slots are the joint's own velocity and
/// acceleration, at any state, in the general path (`Plant::derivative`) and in the
/// fixed-size one of the closed-form arm (`TwoLink`).
#[test]
fn a_rigid_gears_rotor_follows_its_joint() {
    use fuzzytrack::sim::Plant;
    let mut rig = ideal_paper_rig();
    if let ActuatorParams::DcMotor { gear, .. } = &mut rig.joints[0].actuator {
        gear.backlash = 0.3f64.to_radians();
    }
    let plant = Plant::new(Planar2::paper(), rig).unwrap();
    let r = plant
        .layout()
        .rotor
        .expect("a rotor block for the loose gear");
    let mut data = plant.make_data();
    let mut x = vec![0.0; plant.layout().len];
    let mut dx = vec![0.0; x.len()];
    for (q, qd) in [([0.3, -0.7], [0.8, -1.5]), ([-1.1, 2.0], [-0.2, 0.6])] {
        plant.initial_state(&q, &qd, &mut x);
        x[r] += 1e-3; // the loose gear's rotor inside its gap
        plant
            .derivative(&mut data, &[4.0, -6.0], &x, &mut dx)
            .unwrap();
        assert_eq!(
            dx[r + 1],
            qd[1],
            "joint 2's rotor angle rate is its velocity"
        );
        assert_eq!(
            dx[r + 3],
            dx[3],
            "joint 2's rotor speed rate is its acceleration"
        );
        assert!(dx[3] != 0.0);
        // The fixed-size path of the closed-form arm, the same law.
        let fast = plant.two_link().expect("the fast path applies");
        let (mut xf, mut dxf) = ([0.0; 8], [0.0; 8]);
        xf.copy_from_slice(&x);
        fast.derivative(&[4.0, -6.0], &xf, &mut dxf).unwrap();
        assert_eq!((dxf[r + 1], dxf[r + 3]), (qd[1], dxf[3]), "fixed-size path");
    }
}
