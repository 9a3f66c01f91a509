//! Each stage of the rig, alone, against values worked out by hand from the equation in its
//! module doc: DAC, H-bridge and torque drive, DC motor (and its derivation from rated data),
//! gear and backlash, friction, potentiometer, ADC, differentiator, and the joint that chains
//! them. `tests/rig_physics.rs` checks the same stages through the whole loop.

use std::f64::consts::PI;

use fuzzytrack::rig::{
    ActuatorParams, AdcParams, DacParams, DcMotorParams, DifferentiatorState, FrictionModel,
    FrictionParams, GearParams, HBridgeParams, JointRigParams, PositionSensor, PotentiometerParams,
    RatedGearmotor, RigParams, TorqueDriveParams, VelocityEstimator,
};

/// 20 V over 2^16 codes.
const LSB16: f64 = 20.0 / 65536.0;

#[track_caller]
fn close(got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "got {got:.15e}, want {want:.15e}"
    );
}

// --- DAC: u_clip = clamp(u, ±limit); u_dac = lsb round(u_clip / lsb), codes -2^15 .. 2^15 - 1.

#[test]
fn dac_clips_rounds_to_the_nearest_code_and_has_an_asymmetric_top() {
    let d = DacParams::PAPER;
    assert_eq!(d.lsb(), LSB16);
    assert_eq!(d.output(0.0), 0.0);
    // Round to nearest: 0.49 lsb -> 0, 0.51 lsb -> 1 lsb, -0.51 lsb -> -1 lsb; 1.5 lsb -> 2 lsb
    // (half away from zero).
    assert_eq!(d.output(0.49 * LSB16), 0.0);
    assert_eq!(d.output(0.51 * LSB16), LSB16);
    assert_eq!(d.output(-0.51 * LSB16), -LSB16);
    assert_eq!(d.output(1.5 * LSB16), 2.0 * LSB16);
    // Two's-complement codes: the top code is 32767 lsb = 10 V - 1 lsb, the bottom -10 V.
    assert_eq!(d.output(9.9999), 10.0 - LSB16);
    assert_eq!(d.output(10.0), 10.0 - LSB16);
    assert_eq!(d.output(-10.0), -10.0);
    assert_eq!(d.output(-1e9), -10.0);
    assert_eq!(d.output(f64::INFINITY), 10.0 - LSB16);
    assert_eq!(d.output(f64::NAN), 0.0);
}

#[test]
fn dac_limit_without_quantisation_and_quantisation_without_limit() {
    let clip = DacParams {
        limit: Some(5.0),
        bits: 0,
        range: 10.0,
    };
    assert_eq!(clip.lsb(), 0.0);
    assert_eq!(clip.output(7.0), 5.0);
    assert_eq!(clip.output(-7.0), -5.0);
    assert_eq!(clip.output(1.234_567), 1.234_567);
    assert!(clip.saturates(5.0) && clip.saturates(-5.0) && !clip.saturates(4.999));
    // No limit: the quantiser's own range still bounds the output.
    let quant = DacParams {
        limit: None,
        bits: 8,
        range: 1.0,
    };
    let lsb = 2.0 / 256.0;
    assert_eq!(quant.lsb(), lsb);
    assert_eq!(quant.output(0.3), (0.3f64 / lsb).round() * lsb);
    assert_eq!(quant.output(3.0), 127.0 * lsb);
    assert_eq!(quant.output(-3.0), -1.0);
    assert!(!quant.saturates(1e9));
    let free = DacParams {
        limit: None,
        bits: 0,
        range: 0.0,
    };
    assert_eq!(free.output(1e6), 1e6);
    assert!(free.validate().is_ok());
}

#[test]
fn dac_validation_names_the_key() {
    let key = |d: DacParams| d.validate().unwrap_err().key;
    let p = DacParams::PAPER;
    assert_eq!(
        key(DacParams {
            limit: Some(0.0),
            ..p
        }),
        "limit"
    );
    assert_eq!(key(DacParams { bits: 33, ..p }), "bits");
    assert_eq!(key(DacParams { range: 0.0, ..p }), "range");
    assert!(DacParams { bits: 32, ..p }.validate().is_ok());
}

// --- Drives.

#[test]
fn h_bridge_dead_zone_gain_and_supply_by_hand() {
    let d = HBridgeParams {
        gain: 2.4,
        supply: 24.0,
        dead_zone: 0.5,
    };
    // v = clamp(k_a sgn(u) max(|u| - v_dz, 0), ±supply).
    assert_eq!(d.output(0.5), 0.0);
    assert_eq!(d.output(-0.5), 0.0);
    close(d.output(3.0), 2.4 * 2.5, 1e-15);
    close(d.output(-3.0), -2.4 * 2.5, 1e-15);
    // 2.4 (10.5 - 0.5) = 24 exactly at the supply; beyond, clipped.
    close(d.output(10.5), 24.0, 1e-14);
    assert_eq!(d.output(11.0), 24.0);
    assert_eq!(d.output(-11.0), -24.0);
    let key = |d: HBridgeParams| d.validate().unwrap_err().key;
    assert_eq!(key(HBridgeParams { gain: 0.0, ..d }), "gain");
    assert_eq!(key(HBridgeParams { supply: -1.0, ..d }), "supply_volts");
    assert_eq!(
        key(HBridgeParams {
            dead_zone: -0.1,
            ..d
        }),
        "dead_zone_volts"
    );
    assert!(d.validate().is_ok());
}

#[test]
fn torque_drive_gain_and_limit_by_hand() {
    let d = TorqueDriveParams {
        gain: 2.5,
        limit: Some(3.0),
    };
    assert_eq!(d.output(1.0), 2.5);
    assert_eq!(d.output(-1.0), -2.5);
    assert_eq!(d.output(2.0), 3.0);
    assert_eq!(d.output(-2.0), -3.0);
    let free = TorqueDriveParams {
        gain: 2.5,
        limit: None,
    };
    assert_eq!(free.output(1e4), 2.5e4);
    assert_eq!(
        TorqueDriveParams { gain: -1.0, ..d }
            .validate()
            .unwrap_err()
            .key,
        "gain"
    );
    assert_eq!(
        TorqueDriveParams {
            limit: Some(0.0),
            ..d
        }
        .validate()
        .unwrap_err()
        .key,
        "limit"
    );
}

// --- DC motor.

#[test]
fn dc_motor_circuit_by_hand() {
    let m = DcMotorParams {
        resistance: 2.0,
        inductance: 0.01,
        torque_constant: 0.1,
        back_emf_constant: 0.2,
        rotor_inertia: 1e-5,
    };
    // i = (v - K_e w) / R = (12 - 0.2 * 10) / 2 = 5 A.
    assert_eq!(m.static_current(12.0, 10.0), 5.0);
    assert_eq!(m.static_current(-12.0, -10.0), -5.0);
    // di/dt = (v - R i - K_e w) / L = (12 - 2 * 1 - 2) / 0.01 = 800 A/s.
    close(m.current_rate(12.0, 1.0, 10.0), 800.0, 1e-10);
    close(m.current_rate(0.0, -1.0, 0.0), 200.0, 1e-12);
    close(m.electrical_time_constant(), 0.005, 1e-18);
    assert!(m.validate().is_ok());
    let key = |m: DcMotorParams| m.validate().unwrap_err().key;
    assert_eq!(
        key(DcMotorParams {
            resistance: 0.0,
            ..m
        }),
        "resistance"
    );
    assert_eq!(
        key(DcMotorParams {
            inductance: -1.0,
            ..m
        }),
        "inductance"
    );
    assert_eq!(
        key(DcMotorParams {
            torque_constant: 0.0,
            ..m
        }),
        "torque_constant"
    );
    assert_eq!(
        key(DcMotorParams {
            back_emf_constant: 0.0,
            ..m
        }),
        "back_emf_constant"
    );
    assert_eq!(
        key(DcMotorParams {
            rotor_inertia: -1.0,
            ..m
        }),
        "rotor_inertia"
    );
}

/// The paper's gear-motor: 24 V, 2 rpm, 1.5 N m, no-load at 1.25 x rated, N = 1200.
/// By hand: `w_rated = 2 * 2 pi / 60 = pi / 15` rad/s, `w_nl = 1.25 pi / 15 = pi / 12`,
/// `k = V / w_nl = 288 / pi` V s/rad, `T_st = 1.5 / (1 - 0.8) = 7.5` N m,
/// `R = k V / T_st = 288 * 24 / (7.5 pi) = 921.6 / pi` Ω (293.35), `K_t = K_e = k / N = 0.24 / pi`
/// (0.07639).
#[test]
fn rated_gearmotor_derivation_by_hand() {
    let rated = fuzzytrack::rig::paper_gearmotor();
    close(rated.speed, PI / 15.0, 1e-15);
    let m = rated.derive().unwrap();
    close(m.resistance, 921.6 / PI, 1e-12);
    close(m.torque_constant, 0.24 / PI, 1e-16);
    close(m.back_emf_constant, 0.24 / PI, 1e-16);
    assert_eq!(m.inductance, 0.0);
    assert_eq!(m.rotor_inertia, 2e-7);
    // Another rated point: 12 V, 10 rad/s, 2 N m, r = 2, N = 10:
    // k = 12 / 20 = 0.6, T_st = 2 / 0.5 = 4, R = 0.6 * 12 / 4 = 1.8, K_t = 0.06.
    let other = RatedGearmotor {
        voltage: 12.0,
        speed: 10.0,
        torque: 2.0,
        no_load_speed_ratio: 2.0,
        gear_ratio: 10.0,
        rotor_inertia: 0.0,
    };
    let m = other.derive().unwrap();
    close(m.resistance, 1.8, 1e-15);
    close(m.torque_constant, 0.06, 1e-16);
    close(m.back_emf_constant, 0.06, 1e-16);
    let key = |r: RatedGearmotor| r.derive().unwrap_err().key;
    assert_eq!(
        key(RatedGearmotor {
            no_load_speed_ratio: 1.0,
            ..other
        }),
        "no_load_speed_ratio"
    );
    assert_eq!(
        key(RatedGearmotor {
            voltage: 0.0,
            ..other
        }),
        "voltage"
    );
    assert_eq!(
        key(RatedGearmotor {
            speed: 0.0,
            ..other
        }),
        "speed"
    );
    assert_eq!(
        key(RatedGearmotor {
            torque: 0.0,
            ..other
        }),
        "torque"
    );
    assert_eq!(
        key(RatedGearmotor {
            gear_ratio: 0.0,
            ..other
        }),
        "gear_ratio"
    );
    assert_eq!(
        key(RatedGearmotor {
            rotor_inertia: -1.0,
            ..other
        }),
        "rotor_inertia"
    );
}

// --- Gear and backlash.

#[test]
fn backlash_coupling_by_hand() {
    let g = GearParams {
        ratio: 100.0,
        backlash: 0.01,
        stiffness: 1000.0,
        damping: 2.0,
    };
    // In the gap (|theta - q| <= b/2 = 0.005): nothing, whatever the speeds.
    assert_eq!(g.coupling_torque(0.005, 3.0, 0.0, 0.0), 0.0);
    assert_eq!(g.coupling_torque(-0.005, 3.0, 0.0, 0.0), 0.0);
    assert_eq!(g.coupling_torque(0.104, 3.0, 0.1, -1.0), 0.0);
    // Contact on the positive side: delta = 0.006, d_eff = 0.001:
    // tau = 1000 * 0.001 + 2 * (1 - 0.25) = 2.5 N m.
    close(g.coupling_torque(0.006, 1.0, 0.0, 0.25), 2.5, 1e-12);
    // Negative side, relative to a moving joint: theta = -0.008, q = 0.001: delta = -0.009,
    // d_eff = -0.004: tau = -4 + 2 * (0.5 - 1.5) = -6 N m.
    close(g.coupling_torque(-0.008, 0.5, 0.001, 1.5), -6.0, 1e-12);
    // Reflected inertia N² J_m.
    close(g.reflected_inertia(3e-6), 0.03, 1e-17);
    // Rigid gear: a backlash of 0 needs no contact parameters.
    let rigid = GearParams {
        backlash: 0.0,
        stiffness: 0.0,
        damping: -1.0,
        ..g
    };
    assert!(rigid.validate().is_ok());
    let key = |g: GearParams| g.validate().unwrap_err().key;
    assert_eq!(key(GearParams { ratio: 0.0, ..g }), "ratio");
    assert_eq!(
        key(GearParams {
            backlash: -0.1,
            ..g
        }),
        "backlash_deg"
    );
    assert_eq!(
        key(GearParams {
            stiffness: 0.0,
            ..g
        }),
        "stiffness"
    );
    assert_eq!(key(GearParams { damping: -1.0, ..g }), "damping");
}

// --- Friction: F(v) = (F_c + (F_s - F_c) exp(-(v / v_s)²)) sgn(v) + b v.

fn friction(model: FrictionModel) -> FrictionParams {
    FrictionParams {
        model,
        viscous: 0.1,
        coulomb: 1.0,
        stiction: 1.5,
        stribeck_velocity: 0.2,
        zero_velocity: 1e-3,
    }
}

#[test]
fn stribeck_curve_by_hand() {
    let f = friction(FrictionModel::Smooth);
    // At v = v_s sqrt(ln 2) the Stribeck term is halved: level = 1 + 0.5 / 2 = 1.25; tanh(v /
    // v_eps) = tanh(166) = 1.
    let v = 0.2 * 2f64.ln().sqrt();
    close(f.torque(v), 1.25 + 0.1 * v, 1e-12);
    close(f.torque(-v), -1.25 - 0.1 * v, 1e-12);
    // At v = v_eps ln(3) / 2 the smoothed sign is tanh(ln 3 / 2) = (3 - 1) / (3 + 1) = 0.5.
    let v = 1e-3 * 3f64.ln() / 2.0;
    let level = 1.0 + 0.5 * (-(v / 0.2) * (v / 0.2)).exp();
    close(f.torque(v), 0.5 * level + 0.1 * v, 1e-12);
    assert_eq!(f.torque(0.0), 0.0);
    // Far out, Coulomb plus viscous.
    close(f.torque(5.0), 1.0 + 0.5, 1e-12);
    // Without a Stribeck peak the level is F_c at every speed, and v_s is not used.
    let flat = FrictionParams {
        stiction: 1.0,
        stribeck_velocity: 0.0,
        ..f
    };
    assert!(flat.validate().is_ok());
    close(flat.torque(0.01), 1.0 * (10.0f64).tanh() + 0.001, 1e-12);
    // At rest it is 0 (not 0/0 from the unused v_s = 0).
    assert_eq!(flat.torque(0.0), 0.0);
    assert_eq!(
        FrictionParams {
            model: FrictionModel::StickSlip,
            ..flat
        }
        .torque(0.0),
        0.0
    );
    // Viscous only: linear, no smoothing width needed.
    let viscous = FrictionParams {
        coulomb: 0.0,
        stiction: 0.0,
        zero_velocity: 0.0,
        ..f
    };
    assert!(viscous.validate().is_ok());
    assert_eq!(viscous.torque(2.0), 0.2);
    assert!(!viscous.is_none() && FrictionParams::NONE.is_none());
    assert!(
        !FrictionParams {
            viscous: 0.0,
            stiction: 0.0,
            ..flat
        }
        .is_none()
    );
    assert!(
        !FrictionParams {
            viscous: 0.0,
            coulomb: 0.0,
            ..f
        }
        .is_none()
    );
}

#[test]
fn stick_slip_friction_by_hand() {
    let f = friction(FrictionModel::StickSlip);
    // Sliding: the exact sign, no smoothing.
    let v = 0.2 * 2f64.ln().sqrt();
    close(f.torque(v), 1.25 + 0.1 * v, 1e-12);
    close(
        f.torque(-1e-9),
        -(1.0 + 0.5 * (-(1e-9f64 / 0.2).powi(2)).exp()) - 1e-10,
        1e-12,
    );
    assert_eq!(f.torque(0.0), 0.0);
    // Breaking away opposes the load with the Stribeck level at v: close to F_s at v = 0.
    close(f.breakaway_torque(0.0, 3.0), 1.5, 1e-15);
    close(f.breakaway_torque(0.0, -3.0), -1.5, 1e-15);
    close(f.breakaway_torque(v, -3.0), -1.25 + 0.1 * v, 1e-12);
    // Stuck only inside the band, only for the stick-slip model, only with static friction.
    assert!(f.may_stick(0.0) && f.may_stick(-0.9e-3));
    assert!(!f.may_stick(1e-3) && !f.may_stick(-1.1e-3));
    assert!(!friction(FrictionModel::Smooth).may_stick(0.0));
    assert!(
        !FrictionParams {
            coulomb: 0.0,
            stiction: 0.0,
            ..f
        }
        .may_stick(0.0)
    );
}

#[test]
fn friction_validation_names_the_key() {
    let f = friction(FrictionModel::Smooth);
    let key = |f: FrictionParams| f.validate().unwrap_err().key;
    assert_eq!(key(FrictionParams { viscous: -0.1, ..f }), "viscous");
    assert_eq!(key(FrictionParams { coulomb: -0.1, ..f }), "coulomb");
    assert_eq!(key(FrictionParams { stiction: 0.9, ..f }), "static");
    assert_eq!(
        key(FrictionParams {
            stribeck_velocity: 0.0,
            ..f
        }),
        "stribeck_velocity"
    );
    assert_eq!(
        key(FrictionParams {
            zero_velocity: 0.0,
            ..f
        }),
        "zero_velocity"
    );
    // Every broken rule at once: static below Coulomb, and the width that Coulomb friction
    // needs (even with the static friction 0).
    let keys =
        |f: FrictionParams| -> Vec<String> { f.problems().into_iter().map(|p| p.key).collect() };
    assert_eq!(
        keys(FrictionParams {
            coulomb: 1.0,
            stiction: 0.0,
            zero_velocity: 0.0,
            ..f
        }),
        ["static", "zero_velocity"]
    );
    // Static friction alone (no Coulomb) still needs the width.
    assert_eq!(
        key(FrictionParams {
            coulomb: 0.0,
            zero_velocity: 0.0,
            ..f
        }),
        "zero_velocity"
    );
}

// --- Potentiometer: v = clamp(S q, ±S span / 2).

#[test]
fn potentiometer_by_hand() {
    let p = PotentiometerParams::paper();
    // 0.033 V/deg over 300 deg: ±4.95 V at the ends of the track.
    close(p.sensitivity, 0.033 * 180.0 / PI, 1e-15);
    close(p.voltage(10f64.to_radians()), 0.33, 1e-15);
    close(p.voltage(-10f64.to_radians()), -0.33, 1e-15);
    close(p.voltage(149f64.to_radians()), 4.917, 1e-14);
    close(p.voltage(200f64.to_radians()), 4.95, 1e-14);
    close(p.voltage(-200f64.to_radians()), -4.95, 1e-14);
    let key = |p: PotentiometerParams| p.validate().unwrap_err().key;
    assert_eq!(
        key(PotentiometerParams {
            sensitivity: 0.0,
            ..p
        }),
        "volts_per_deg"
    );
    assert_eq!(key(PotentiometerParams { span: 0.0, ..p }), "span_deg");
}

// --- ADC: v_in = (1 + g) v + v_off + n; code = clamp(round(v_in / lsb), -2^15, 2^15 - 1).

#[test]
fn adc_gain_offset_noise_and_codes_by_hand() {
    let ideal = AdcParams {
        gain_error: 0.01,
        offset: 0.002,
        ..AdcParams::IDEAL
    };
    // (1.01) 1 + 0.002 + 0.01 = 1.022 V, unquantised.
    close(ideal.read(1.0, 0.01), 1.022, 1e-15);
    // The ideal converter still saturates at its range.
    assert_eq!(ideal.read(11.0, 0.0), 10.0);
    assert_eq!(ideal.read(-11.0, 0.0), -10.0);
    let a = AdcParams {
        bits: 16,
        offset: 2.0 * LSB16,
        ..AdcParams::IDEAL
    };
    assert_eq!(a.lsb(), LSB16);
    // 0.4 lsb + 2 lsb offset -> code 2; 0.6 lsb + 2 -> 3; -3.6 lsb + 2 -> -2.
    assert_eq!(a.read(0.4 * LSB16, 0.0), 2.0 * LSB16);
    assert_eq!(a.read(0.6 * LSB16, 0.0), 3.0 * LSB16);
    assert_eq!(a.read(-3.6 * LSB16, 0.0), -2.0 * LSB16);
    // Noise adds before quantising: 0.4 lsb + 0.3 lsb of noise -> code 3.
    assert_eq!(a.read(0.4 * LSB16, 0.3 * LSB16), 3.0 * LSB16);
    // End codes.
    assert_eq!(a.read(20.0, 0.0), 32767.0 * LSB16);
    assert_eq!(a.read(-20.0, 0.0), -32768.0 * LSB16);
    let key = |a: AdcParams| a.validate().unwrap_err().key;
    assert_eq!(key(AdcParams { bits: 40, ..a }), "bits");
    assert_eq!(key(AdcParams { range: 0.0, ..a }), "range_volts");
    assert_eq!(key(AdcParams { offset: 10.0, ..a }), "offset_volts");
    assert_eq!(
        key(AdcParams {
            offset: f64::NAN,
            ..a
        }),
        "offset_volts"
    );
    assert_eq!(
        key(AdcParams {
            gain_error: 0.6,
            ..a
        }),
        "gain_error"
    );
    assert_eq!(
        key(AdcParams {
            noise_rms: -1.0,
            ..a
        }),
        "noise_rms_volts"
    );
    assert!(a.validate().is_ok());
}

// --- Differentiator.

#[test]
fn differentiators_by_hand() {
    let dt = 1e-3;
    // Backward difference: 0 at the first sample, then (q_k - q_(k-1)) / T.
    let bd = VelocityEstimator::BackwardDifference;
    let mut s = DifferentiatorState::default();
    assert_eq!(s.update(&bd, 0.5, 7.0, dt), 0.0);
    close(s.update(&bd, 0.503, 7.0, dt), 3.0, 1e-12);
    close(s.update(&bd, 0.502, 7.0, dt), -1.0, 1e-12);
    s.reset();
    assert_eq!(s.update(&bd, 0.9, 7.0, dt), 0.0);
    // Filtered, f_c = 50 Hz: a = exp(-2 pi 50 1e-3) = exp(-pi / 10);
    // qd_1 = 0, qd_2 = (1 - a) 3, qd_3 = a qd_2 + (1 - a) 3.
    let a = (-PI / 10.0).exp();
    let lp = VelocityEstimator::Filtered { cutoff_hz: 50.0 };
    let mut s = DifferentiatorState::default();
    assert_eq!(s.update(&lp, 0.5, 7.0, dt), 0.0);
    let q2 = s.update(&lp, 0.503, 7.0, dt);
    close(q2, (1.0 - a) * 3.0, 1e-12);
    close(
        s.update(&lp, 0.506, 7.0, dt),
        a * q2 + (1.0 - a) * 3.0,
        1e-12,
    );
    // Exact: the true velocity, from the first sample on.
    let mut s = DifferentiatorState::default();
    assert_eq!(s.update(&VelocityEstimator::Exact, 0.5, 7.0, dt), 7.0);
    assert_eq!(s.update(&VelocityEstimator::Exact, 0.6, -2.0, dt), -2.0);
    // The cutoff must lie below Nyquist (500 Hz at 1 ms).
    assert!(
        VelocityEstimator::Filtered { cutoff_hz: 499.0 }
            .validate(dt)
            .is_ok()
    );
    for bad in [500.0, 0.0] {
        assert_eq!(
            VelocityEstimator::Filtered { cutoff_hz: bad }
                .validate(dt)
                .unwrap_err()
                .key,
            "cutoff_hz"
        );
    }
}

// --- A whole joint.

#[test]
fn the_paper_joint_measures_through_pot_and_adc() {
    let j = JointRigParams::paper(4.5e-3);
    let s = 0.033 * 180.0 / PI;
    // 0.1 rad: v = 0.18908 V + 4.5 mV offset, to the nearest count, back through S.
    let q = 0.1;
    let want = ((s * q + 4.5e-3) / LSB16).round() * LSB16 / s;
    close(j.measure(q, 0.0), want, 1e-15);
    // One standard-normal noise sample is 0.3 mV at the input.
    let want = ((s * q + 4.5e-3 + 3e-4) / LSB16).round() * LSB16 / s;
    close(j.measure(q, 1.0), want, 1e-15);
    assert!(j.is_noisy());
    // Encoder: whole counts, rounded down. 4096 counts per turn: d = 2 pi / 4096.
    let d = 2.0 * PI / 4096.0;
    let enc = JointRigParams {
        sensor: PositionSensor::Encoder {
            counts_per_rev: 4096.0,
        },
        ..j
    };
    close(enc.measure(1.5 * d, 0.7), d, 1e-18);
    close(enc.measure(-0.1 * d, 0.0), -d, 1e-18);
    assert!(!enc.is_noisy());
    // Its raw reading is the count, and the count's angle is c d: 1 and -1 counts here,
    // 1024 counts a quarter turn.
    assert_eq!(enc.measure_with_counts(1.5 * d, 0.0).1, 1.0);
    assert_eq!(enc.measure_with_counts(-0.1 * d, 0.0).1, -1.0);
    close(enc.angle_of_counts(-1.0).unwrap(), -d, 1e-18);
    close(enc.angle_of_counts(1024.0).unwrap(), PI / 2.0, 1e-15);
    let exact = JointRigParams {
        sensor: PositionSensor::Exact,
        ..j
    };
    assert_eq!(exact.measure(0.123, 5.0), 0.123);
    // A noiseless ADC is not noisy.
    let quiet = JointRigParams {
        sensor: PositionSensor::Potentiometer {
            pot: PotentiometerParams::paper(),
            adc: AdcParams::IDEAL,
        },
        ..j
    };
    assert!(!quiet.is_noisy());
}

#[test]
fn the_papers_rig_has_the_documented_constants() {
    // The values README.md, ARCHITECTURE.md and scenarios/paper.toml state for the assumed
    // rig (RigParams::paper's doc): R = 293 Ω, K_t = K_e = 0.0764, stall torque 7.5 N m at the
    // output, reflected rotor inertia N² J_m = 1200² 2e-7 = 0.288 kg m².
    let rig = RigParams::paper();
    assert_eq!(rig.dof(), 2);
    for (j, offset) in rig.joints.iter().zip([4.5e-3, -4.5e-3]) {
        let ActuatorParams::DcMotor { drive, motor, gear } = &j.actuator else {
            panic!("a DC motor")
        };
        assert_eq!(
            (drive.gain, drive.supply, drive.dead_zone),
            (2.4, 24.0, 0.0)
        );
        close(motor.resistance, 293.354, 1e-3);
        close(motor.torque_constant, 0.076_394, 1e-6);
        let stall = gear.ratio * motor.torque_constant * drive.supply / motor.resistance;
        close(stall, 7.5, 1e-12);
        close(j.actuator.armature(), 0.288, 1e-15);
        assert!(!j.actuator.has_backlash() && !j.actuator.has_inductance());
        assert_eq!(j.dac, DacParams::PAPER);
        let PositionSensor::Potentiometer { adc, .. } = j.sensor else {
            panic!("a potentiometer")
        };
        assert_eq!((adc.bits, adc.offset, adc.noise_rms), (16, offset, 3e-4));
        assert_eq!(
            (
                j.friction.viscous,
                j.friction.coulomb,
                j.friction.stiction,
                j.friction.stribeck_velocity,
                j.friction.zero_velocity
            ),
            (0.02, 0.10, 0.12, 0.1, 0.02)
        );
        assert_eq!(j.velocity, VelocityEstimator::BackwardDifference);
    }
    assert!(rig.validate(1e-3).is_ok());
}

#[test]
fn armature_backlash_and_inductance_by_hand() {
    let j = JointRigParams::paper(0.0);
    let ActuatorParams::DcMotor { drive, motor, gear } = j.actuator else {
        panic!("a DC motor")
    };
    let with_backlash = ActuatorParams::DcMotor {
        drive,
        motor,
        gear: GearParams {
            backlash: 0.01,
            ..gear
        },
    };
    // With backlash the rotor is its own body: nothing adds to the link's diagonal.
    assert_eq!(with_backlash.armature(), 0.0);
    assert!(with_backlash.has_backlash());
    let with_l = ActuatorParams::DcMotor {
        drive,
        motor: DcMotorParams {
            inductance: 1e-3,
            ..motor
        },
        gear,
    };
    assert!(with_l.has_inductance() && !with_l.has_backlash());
    let torque = ActuatorParams::Torque(TorqueDriveParams {
        gain: 1.0,
        limit: None,
    });
    assert_eq!(torque.armature(), 0.0);
    assert!(!torque.has_backlash() && !torque.has_inductance());
}

#[test]
fn idealised_switches_off_imperfections_and_keeps_the_actuator() {
    let mut j = JointRigParams::paper(4.5e-3);
    if let ActuatorParams::DcMotor { drive, gear, .. } = &mut j.actuator {
        drive.dead_zone = 0.3;
        gear.backlash = 0.01;
    }
    let i = j.idealised();
    assert_eq!(i.dac.bits, 0);
    assert_eq!(i.dac.limit, Some(10.0));
    let ActuatorParams::DcMotor { drive, motor, gear } = i.actuator else {
        panic!("a DC motor")
    };
    assert_eq!(
        (drive.dead_zone, drive.gain, drive.supply),
        (0.0, 2.4, 24.0)
    );
    assert_eq!((gear.backlash, gear.ratio), (0.0, 1200.0));
    close(motor.resistance, 921.6 / PI, 1e-12);
    assert!(i.friction.is_none());
    assert_eq!(i.sensor, PositionSensor::Exact);
    assert_eq!(i.velocity, VelocityEstimator::Exact);
    let rig = RigParams::paper().idealised();
    assert!(rig.joints.iter().all(|j| j.sensor == PositionSensor::Exact));
    // The textbook joint: torque drive, gain 1, no limits, exact sensors, no friction.
    let t = RigParams::textbook(3);
    assert_eq!(t.dof(), 3);
    let tj = t.joints[2];
    assert_eq!(
        tj.actuator,
        ActuatorParams::Torque(TorqueDriveParams {
            gain: 1.0,
            limit: None
        })
    );
    assert_eq!(tj.dac.limit, None);
    assert_eq!(tj.dac.output(123.0), 123.0);
    assert!(tj.friction.is_none());
}

#[test]
fn rig_validation_names_joint_and_stage() {
    let mut rig = RigParams::paper();
    if let ActuatorParams::DcMotor { motor, .. } = &mut rig.joints[1].actuator {
        motor.resistance = -3.0;
    }
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[1].motor.resistance"
    );
    let mut rig = RigParams::paper();
    rig.joints[0].dac.bits = 40;
    assert_eq!(rig.validate(1e-3).unwrap_err().key, "joint[0].dac.bits");
    let mut rig = RigParams::paper();
    rig.joints[0].friction.coulomb = -1.0;
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[0].friction.coulomb"
    );
    let mut rig = RigParams::paper();
    if let ActuatorParams::DcMotor { drive, .. } = &mut rig.joints[0].actuator {
        drive.gain = 0.0;
    }
    assert_eq!(rig.validate(1e-3).unwrap_err().key, "joint[0].drive.gain");
    let mut rig = RigParams::paper();
    if let ActuatorParams::DcMotor { gear, .. } = &mut rig.joints[0].actuator {
        gear.ratio = 0.0;
    }
    assert_eq!(rig.validate(1e-3).unwrap_err().key, "joint[0].gear.ratio");
    let mut rig = RigParams::paper();
    if let PositionSensor::Potentiometer { adc, .. } = &mut rig.joints[1].sensor {
        adc.range = 0.0;
    }
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[1].sensor.range_volts"
    );
    let mut rig = RigParams::paper();
    if let PositionSensor::Potentiometer { pot, .. } = &mut rig.joints[1].sensor {
        pot.span = 0.0;
    }
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[1].sensor.span_deg"
    );
    let mut rig = RigParams::paper();
    rig.joints[0].sensor = PositionSensor::Encoder {
        counts_per_rev: 0.0,
    };
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[0].sensor.counts_per_rev"
    );
    let mut rig = RigParams::paper();
    rig.joints[0].velocity = VelocityEstimator::Filtered { cutoff_hz: 600.0 };
    assert_eq!(
        rig.validate(1e-3).unwrap_err().key,
        "joint[0].velocity.cutoff_hz"
    );
    let mut rig = RigParams::textbook(2);
    rig.joints[1].actuator = ActuatorParams::Torque(TorqueDriveParams {
        gain: 0.0,
        limit: None,
    });
    assert_eq!(rig.validate(1e-3).unwrap_err().key, "joint[1].drive.gain");
}

/// The inverse of the noise-free sensor: a potentiometer of 0.033 V/deg read by an ideal ADC
/// with a 4.5 mV offset and a 1 % gain error reads 10 deg where the joint is at
/// (10 * 0.033 - 0.0045) / (1.01 * 0.033) = 9.7660 deg; the encoder and the exact
/// sensor read the angle itself.
#[test]
fn unmeasure_undoes_the_offset_and_gain_error_of_a_noise_free_reading() {
    let mut j = JointRigParams::paper(0.0045);
    if let PositionSensor::Potentiometer { adc, .. } = &mut j.sensor {
        adc.bits = 0;
        adc.noise_rms = 0.0;
        adc.gain_error = 0.01;
    }
    let q = j.unmeasure(10f64.to_radians());
    close(q.to_degrees(), 0.3255 / 1.01 / 0.033, 1e-12);
    close(j.measure(q, 0.0), 10f64.to_radians(), 1e-15);
    j.sensor = PositionSensor::Encoder {
        counts_per_rev: 4096.0,
    };
    assert_eq!(j.unmeasure(0.3), 0.3);
    j.sensor = PositionSensor::Exact;
    assert_eq!(j.unmeasure(-0.3), -0.3);
}
