//! Each control law, one update at a time, against values worked out by hand from its
//! equation (never from the controller's own output): PD (eq. 31), FLC (eq. 25 with the
//! actuator sign of the reading notes), CTC (eq. 6, with its own nominal model and its bias
//! term), SMC (eqs. 14, 16: surface, integral, boundary layer, constant and model estimates),
//! PD with gravity compensation and the fuzzy PD around a rule base.
//!
//! The model-based laws use a two-link arm with round numbers instead of Table 2, so that the
//! mass matrix and the bias can be written down by hand (see [`round_arm`]).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};
use std::sync::Arc;

use fuzzytrack::control::fuzzy_pd::BUILTIN_FIS;
use fuzzytrack::control::{
    ControlInput, Controller, Ctc, CtcGains, Flc, FlcGains, FuzzyPd, FuzzyPdGains, NominalModel,
    OutputSign, Pd, PdGains, PdGravity, Smc, SmcEstimate, SmcGains,
};
use fuzzytrack::model::{Planar2, Planar2Params};
use fuzzytrack_fis::Fis;
use nalgebra::DMatrix;

/// What a controller sees, from the reference and the measurement.
struct Sample {
    dt: f64,
    q_ref: [f64; 2],
    qd_ref: [f64; 2],
    qdd_ref: [f64; 2],
    q_meas: [f64; 2],
    qd_est: [f64; 2],
}

impl Sample {
    /// A sample with errors `e`, `ed` around a measured state `q_meas`, `qd_est`.
    fn with_errors(q_meas: [f64; 2], qd_est: [f64; 2], e: [f64; 2], ed: [f64; 2]) -> Self {
        Self {
            dt: 1e-3,
            q_ref: [q_meas[0] + e[0], q_meas[1] + e[1]],
            qd_ref: [qd_est[0] + ed[0], qd_est[1] + ed[1]],
            qdd_ref: [0.0, 0.0],
            q_meas,
            qd_est,
        }
    }

    fn input(&self) -> ControlInput<'_> {
        ControlInput {
            t: 0.0,
            dt: self.dt,
            q_ref: &self.q_ref,
            qd_ref: &self.qd_ref,
            qdd_ref: &self.qdd_ref,
            q_meas: &self.q_meas,
            qd_est: &self.qd_est,
        }
    }
}

fn update(c: &mut dyn Controller, s: &Sample) -> [f64; 2] {
    let mut u = [f64::NAN; 2];
    c.update(&s.input(), &mut u);
    u
}

#[track_caller]
fn assert_close(got: [f64; 2], want: [f64; 2], tol: f64) {
    for j in 0..2 {
        assert!(
            (got[j] - want[j]).abs() <= tol,
            "joint {}: got {:.15e}, want {:.15e} (all: {got:?} vs {want:?})",
            j + 1,
            got[j],
            want[j]
        );
    }
}

/// A two-link arm whose closed form has round numbers: `m = (1, 2)` kg, `l1 = 1` m,
/// `lc = (1, 0.5)` m, `I = (0.5, 0.25)` kg m². Its constant groups are
/// `a = m1 lc1² + m2 (l1² + lc2²) + I1 + I2 = 1 + 2.5 + 0.75 = 4.25`, `b = m2 l1 lc2 = 1`,
/// `d = m2 lc2² + I2 = 0.75`. At `q2 = pi/2` (`cos = 0`, `sin = 1`):
///
/// ```text
/// M = [[4.25, 0.75], [0.75, 0.75]],   hc = -b = -1,
/// h = C qd = (hc qd2 (2 qd1 + qd2), -hc qd1²),   at qd = (1, 2):  h = (-8, 1).
/// ```
///
/// With `g` [m/s²] along -y: `g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2)
/// = 3 g cos q1 + g cos(q1 + q2)`, `g2 = g cos(q1 + q2)`.
fn round_arm(gravity: f64) -> Planar2 {
    Planar2::new(Planar2Params {
        mass: [1.0, 2.0],
        length: [1.0, 1.0],
        com: [1.0, 0.5],
        inertia: [0.5, 0.25],
        gravity,
    })
    .unwrap()
}

/// The state at which [`round_arm`]'s M and h are given: `q = (0.3, pi/2)`, `qd = (1, 2)`.
const Q_ROUND: [f64; 2] = [0.3, FRAC_PI_2];
const QD_ROUND: [f64; 2] = [1.0, 2.0];

// ---------------------------------------------------------------------------------------------
// PD, eq. (31): u = K_P e + K_D ed.

#[test]
fn pd_is_kp_e_plus_kd_ed() {
    let mut pd = Pd::new(PdGains::paper()).unwrap();
    // e = (0.2, -0.3) rad, ed = (2, -2) rad/s:
    // u1 = 40 * 0.2 + 0.01 * 2 = 8.02 V, u2 = 30 * (-0.3) + 0.005 * (-2) = -9.01 V.
    let s = Sample::with_errors([0.1, 0.1], [-1.5, 3.0], [0.2, -0.3], [2.0, -2.0]);
    assert_close(update(&mut pd, &s), [8.02, -9.01], 1e-12);
}

#[test]
fn pd_derivative_term_alone() {
    // No position error: only K_D ed is left, 0.01 * 100 = 1 V and 0.005 * (-100) = -0.5 V.
    let mut pd = Pd::new(PdGains::paper()).unwrap();
    let s = Sample::with_errors([0.4, -0.2], [3.0, 1.0], [0.0, 0.0], [100.0, -100.0]);
    assert_close(update(&mut pd, &s), [1.0, -0.5], 1e-12);
    // The velocity error is the reference velocity minus the *estimated* one: a reference
    // velocity equal to the estimate gives no derivative action.
    let s = Sample::with_errors([0.4, -0.2], [3.0, 1.0], [0.0, 0.0], [0.0, 0.0]);
    assert_close(update(&mut pd, &s), [0.0, 0.0], 0.0);
}

#[test]
fn pd_has_no_memory() {
    let mut pd = Pd::new(PdGains {
        kp: vec![2.0],
        kd: vec![0.5],
    })
    .unwrap();
    let input = |e: f64, ed: f64| (vec![e], vec![ed]);
    let mut u = [0.0];
    for (e, ed, want) in [(1.0, 0.0, 2.0), (0.0, 4.0, 2.0), (-1.0, -1.0, -2.5)] {
        let (q_ref, qd_ref) = input(e, ed);
        pd.update(
            &ControlInput {
                t: 0.0,
                dt: 1e-3,
                q_ref: &q_ref,
                qd_ref: &qd_ref,
                qdd_ref: &[0.0],
                q_meas: &[0.0],
                qd_est: &[0.0],
            },
            &mut u,
        );
        assert_eq!(u[0], want);
    }
    assert_eq!(pd.name(), "PD");
    assert_eq!(pd.dof(), 1);
}

// ---------------------------------------------------------------------------------------------
// FLC, eq. (25), sign of the notes: command = a_u [tanh(2 a_ep e) + tanh(2 a_ev ed)].

/// `tanh(ln 2) = (4 - 1) / (4 + 1) = 0.6` and `tanh(ln 3) = (9 - 1) / (9 + 1) = 0.8`, from
/// `tanh x = (e^2x - 1) / (e^2x + 1)`.
#[test]
fn flc_matches_eq_25_at_points_known_by_hand() {
    let (ln2, ln3) = (2f64.ln(), 3f64.ln());
    let mut flc = Flc::new(FlcGains::paper()).unwrap();
    // Joint 1 (a_ep = 10, a_ev = 0.05): 2 a_ep e = ln 2, 2 a_ev ed = ln 3:
    //   command = 5 (0.6 + 0.8) = 7 V.
    // Joint 2 (a_ep = 9, a_ev = 0.045): 2 a_ep e = -ln 2, 2 a_ev ed = ln 3:
    //   command = 5 (-0.6 + 0.8) = 1 V.
    let e = [ln2 / 20.0, -ln2 / 18.0];
    let ed = [ln3 / 0.1, ln3 / 0.09];
    let s = Sample::with_errors([0.2, -0.1], [0.5, 0.0], e, ed);
    assert_close(update(&mut flc, &s), [7.0, 1.0], 1e-12);
    // The same law one joint at a time, as the Python binding calls it.
    assert_close(
        [flc.command(0, e[0], ed[0]), flc.command(1, e[1], ed[1])],
        [7.0, 1.0],
        1e-12,
    );
    // The logged Lyapunov function of eq. (22), V = (e² + ed²) / 2 per joint.
    let mut v = [0.0; 2];
    flc.internals(&mut v);
    assert_eq!(flc.internal_names(), ["V"]);
    for j in 0..2 {
        let want = 0.5 * (e[j] * e[j] + ed[j] * ed[j]);
        assert!((v[j] - want).abs() <= 1e-12 * want, "V{}: {}", j + 1, v[j]);
    }
    flc.reset();
    flc.internals(&mut v);
    assert_eq!(v, [0.0, 0.0]);
}

#[test]
fn flc_pushes_towards_the_reference_and_is_odd() {
    // The sign of the notes: a positive error (joint behind the reference) gives a positive
    // command, like the PD law; the law is odd in (e, ed).
    let mut flc = Flc::new(FlcGains::paper()).unwrap();
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.05, 0.01], [0.0, 0.0]);
    let u = update(&mut flc, &s);
    assert!(u[0] > 0.0 && u[1] > 0.0, "{u:?}");
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [-0.05, -0.01], [0.0, 0.0]);
    assert_close(update(&mut flc, &s), [-u[0], -u[1]], 1e-15);
    // Small-signal gains: 2 a_u a_ep = 100 and 90 V/rad; 2 a_u a_ev = 0.5 and 0.45 V s/rad.
    let small = 1e-7;
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [small, small], [0.0, 0.0]);
    assert_close(update(&mut flc, &s), [100.0 * small, 90.0 * small], 3e-15);
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [small, small]);
    assert_close(update(&mut flc, &s), [0.5 * small, 0.45 * small], 3e-15);
    // Saturated: both terms at their bound, 2 a_u = 10 V.
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [5.0, -5.0], [1e4, -1e4]);
    assert_close(update(&mut flc, &s), [10.0, -10.0], 1e-12);
}

#[test]
fn flc_rejects_negative_gains() {
    for (a_u, a_ep, a_ev, key) in [
        (-1.0, 1.0, 1.0, "a_u"),
        (1.0, -1.0, 1.0, "a_ep"),
        (1.0, 1.0, -1.0, "a_ev"),
    ] {
        let err = Flc::new(FlcGains {
            a_u: vec![a_u],
            a_ep: vec![a_ep],
            a_ev: vec![a_ev],
        })
        .unwrap_err();
        assert!(err.key.starts_with(key), "{}", err.key);
    }
}

// ---------------------------------------------------------------------------------------------
// CTC, eq. (6): u = M̂(q) (qdd_ref + K_v ed + K_p e) + ĥ(q, qd), at the measured state.

fn ctc_sample() -> Sample {
    // e = (0.01, -0.02), ed = (0.5, -1), qdd_ref = (1, -1); measured q = Q_ROUND, qd = QD_ROUND.
    let mut s = Sample::with_errors(Q_ROUND, QD_ROUND, [0.01, -0.02], [0.5, -1.0]);
    s.qdd_ref = [1.0, -1.0];
    s
}

#[test]
fn ctc_is_inverse_dynamics_of_its_own_model_at_the_measured_state() {
    let gains = CtcGains {
        kp: vec![100.0, 50.0],
        kv: vec![10.0, 4.0],
    };
    let mut ctc = Ctc::new(gains, round_arm(0.0)).unwrap();
    // Outer loop: a1 = 1 + 10 * 0.5 + 100 * 0.01 = 7, a2 = -1 + 4 * (-1) + 50 * (-0.02) = -6.
    // u = M a + h = (4.25 * 7 + 0.75 * (-6) - 8, 0.75 * 7 + 0.75 * (-6) + 1) = (17.25, 1.75).
    // M and h are those of the *measured* state: at the reference angle q2 = pi/2 - 0.02
    // M11 would be larger by 2 b cos q2 = 0.04 and u1 by 0.28.
    assert_close(update(&mut ctc, &ctc_sample()), [17.25, 1.75], 1e-12);
    assert_eq!(ctc.name(), "CTC");
    assert_eq!(ctc.model().params().mass, [1.0, 2.0]);
}

#[test]
fn ctc_bias_term_is_the_models_coriolis_torque() {
    // With no error and no reference acceleration, u = h(q, qd_est) = (-8, 1) N m.
    let mut ctc = Ctc::new(
        CtcGains {
            kp: vec![8e6, 7e6],
            kv: vec![3.0, 2.5],
        },
        round_arm(0.0),
    )
    .unwrap();
    let s = Sample::with_errors(Q_ROUND, QD_ROUND, [0.0, 0.0], [0.0, 0.0]);
    assert_close(update(&mut ctc, &s), [-8.0, 1.0], 1e-12);
    // At rest only the inertial term is left: u = M qdd_ref = M (1, -1) = (3.5, 0).
    let mut s = Sample::with_errors(Q_ROUND, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]);
    s.qdd_ref = [1.0, -1.0];
    assert_close(update(&mut ctc, &s), [3.5, 0.0], 1e-12);
}

#[test]
fn ctc_with_gravity_adds_the_models_gravity_torque() {
    // g = 10 m/s², q = (pi/3, -pi/3), at rest, no error: u = g(q) =
    // (3 * 10 * cos(pi/3) + 10 * cos 0, 10 cos 0) = (25, 10) N m.
    let mut ctc = Ctc::new(
        CtcGains {
            kp: vec![1.0, 1.0],
            kv: vec![1.0, 1.0],
        },
        round_arm(10.0),
    )
    .unwrap();
    let s = Sample::with_errors([FRAC_PI_3, -FRAC_PI_3], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]);
    assert_close(update(&mut ctc, &s), [25.0, 10.0], 1e-12);
}

#[test]
fn ctc_uses_its_own_model_not_table_2() {
    // The paper's gains and the paper's arm: M11 at q2 = pi/2 is
    // m1 lc1² + m2 (l1² + lc2²) + I1 + I2 = 0.471 * 0.154² + 0.096 * (0.154² + 0.1025²)
    // + 0.00093 + 0.00033, M12 = m2 lc2² + I2; a pure position error e1 = 1e-6 rad gives
    // u = M (8, 0) (V, as the paper's gains map into volts).
    let m11 = 0.471 * 0.154 * 0.154 + 0.096 * (0.154 * 0.154 + 0.1025 * 0.1025) + 0.00093 + 0.00033;
    let m12 = 0.096 * 0.1025 * 0.1025 + 0.00033;
    let s = Sample::with_errors([0.0, FRAC_PI_2], [0.0, 0.0], [1e-6, 0.0], [0.0, 0.0]);
    let mut paper = Ctc::new(CtcGains::paper(), Planar2::paper()).unwrap();
    assert_close(update(&mut paper, &s), [8.0 * m11, 8.0 * m12], 1e-12);
    // The same law with the round arm as its belief: M = [[4.25, 0.75], ...], u = (34, 6).
    let mut believer = Ctc::new(CtcGains::paper(), round_arm(0.0)).unwrap();
    assert_close(update(&mut believer, &s), [34.0, 6.0], 1e-9);
}

// ---------------------------------------------------------------------------------------------
// SMC, eqs. (14), (16): s = ed + c1 e + c2 I,  I_k = I_(k-1) + T e_k,
// u = ĥ + M̂ (qdd_ref + c1 ed + c2 e + K sat(s / phi)).

fn smc_gains(phi: f64) -> SmcGains {
    SmcGains::paper(phi)
}

/// `M̂ = [[0.5, 0.1], [0.1, 0.3]]` (off-diagonal, so that the product is checked in full),
/// `ĥ = (0.01, 0.003)`.
fn smc_constant(phi: f64) -> Smc {
    Smc::new(
        smc_gains(phi),
        SmcEstimate::Constant {
            mass: DMatrix::from_row_slice(2, 2, &[0.5, 0.1, 0.1, 0.3]),
            bias: vec![0.01, 0.003],
        },
    )
    .unwrap()
}

fn smc_sample() -> Sample {
    // e = (0.01, -0.02), ed = (0.1, 0.05), qdd_ref = (0.2, -0.1), T = 1 ms.
    let mut s = Sample::with_errors([0.3, 0.1], [0.0, 0.0], [0.01, -0.02], [0.1, 0.05]);
    s.qdd_ref = [0.2, -0.1];
    s
}

#[test]
fn smc_surface_integral_and_boundary_layer_by_hand() {
    let mut smc = smc_constant(0.5);
    let s = smc_sample();
    // Step 1: I = T e = (1e-5, -2e-5).
    //   s1 = 0.1 + 0.3 * 0.01 + 50 * 1e-5 = 0.1035,  s2 = 0.05 + 0.2 * (-0.02) + 40 * (-2e-5) = 0.0452;
    //   inside the layer: sat = s / 0.5 = (0.207, 0.0904);
    //   a1 = 0.2 + 0.3 * 0.1 + 50 * 0.01 + 40 * 0.207 = 9.01,
    //   a2 = -0.1 + 0.2 * 0.05 + 40 * (-0.02) + 30 * 0.0904 = 1.822;
    //   u = ĥ + M̂ a = (0.01 + 0.5 * 9.01 + 0.1 * 1.822, 0.003 + 0.1 * 9.01 + 0.3 * 1.822)
    //     = (4.6972, 1.4506).
    assert_close(update(&mut smc, &s), [4.6972, 1.4506], 1e-12);
    assert_close(
        [smc.surface()[0], smc.surface()[1]],
        [0.1035, 0.0452],
        1e-15,
    );
    let mut logged = [0.0; 2];
    smc.internals(&mut logged);
    assert_eq!(logged, [smc.surface()[0], smc.surface()[1]]);
    assert_eq!(smc.internal_names(), ["s"]);
    // Step 2, same errors: the integral doubles, I = (2e-5, -4e-5), so s grows by c2 T e:
    //   s = (0.1035 + 0.0005, 0.0452 - 0.0008) = (0.104, 0.0444),
    //   a = (9.01 + 40 * 0.001, 1.822 + 30 * (-0.0016)) = (9.05, 1.774),
    //   u = (0.01 + 4.525 + 0.1774, 0.003 + 0.905 + 0.5322) = (4.7124, 1.4402).
    assert_close(update(&mut smc, &s), [4.7124, 1.4402], 1e-12);
    assert_close([smc.surface()[0], smc.surface()[1]], [0.104, 0.0444], 1e-15);
    // Reset forgets the integral: the next update is step 1 again.
    smc.reset();
    assert_eq!(smc.surface(), [0.0, 0.0]);
    assert_close(update(&mut smc, &s), [4.6972, 1.4506], 1e-12);
}

#[test]
fn smc_integral_is_the_rectangle_rule_with_the_control_period() {
    // A period of 0.1 s and a constant error: I_k = k T e, s_k = c1 e + c2 k T e (ed = 0).
    let mut smc = smc_constant(1e9);
    let mut s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.02, -0.01], [0.0, 0.0]);
    s.dt = 0.1;
    for k in 1..=5 {
        update(&mut smc, &s);
        let kf = f64::from(k);
        let want = [
            0.3 * 0.02 + 50.0 * kf * 0.1 * 0.02,
            0.2 * -0.01 + 40.0 * kf * 0.1 * -0.01,
        ];
        assert_close([smc.surface()[0], smc.surface()[1]], want, 1e-14);
    }
    // The integral integrates e, not ed or s: a velocity error alone leaves it at zero.
    let mut smc = smc_constant(1e9);
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.3, -0.4]);
    for _ in 0..3 {
        update(&mut smc, &s);
        assert_close([smc.surface()[0], smc.surface()[1]], [0.3, -0.4], 1e-15);
    }
}

#[test]
fn smc_outside_the_layer_switches_with_full_gain() {
    let mut smc = smc_constant(0.5);
    // ed = (10, -10): s far outside ±0.5, sat = (+1, -1).
    // a1 = 0 + 0.3 * 10 + 50 * 0.01 + 40 = 43.5, a2 = 0 + 0.2 * (-10) + 40 * (-0.02) - 30 = -32.8;
    // u = (0.01 + 0.5 * 43.5 + 0.1 * (-32.8), 0.003 + 0.1 * 43.5 + 0.3 * (-32.8))
    //   = (18.48, -5.487).
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.01, -0.02], [10.0, -10.0]);
    assert_close(update(&mut smc, &s), [18.48, -5.487], 1e-12);
}

#[test]
fn smc_without_boundary_layer_uses_the_sign() {
    // phi = 0: sgn(s). With the errors of `smc_sample` s > 0 on both joints: sat -> +1.
    // a1 = 0.2 + 0.03 + 0.5 + 40 = 40.73, a2 = -0.1 + 0.01 - 0.8 + 30 = 29.11;
    // u = (0.01 + 0.5 * 40.73 + 0.1 * 29.11, 0.003 + 0.1 * 40.73 + 0.3 * 29.11)
    //   = (23.286, 12.809).
    let mut smc = smc_constant(0.0);
    assert_close(update(&mut smc, &smc_sample()), [23.286, 12.809], 1e-12);
    // And sgn(0) = 0: on the surface, only ĥ + M̂ qdd_ref is left:
    // (0.01 + 0.5 * 0.2 + 0.1 * (-0.1), 0.003 + 0.1 * 0.2 + 0.3 * (-0.1)) = (0.1, -0.007).
    let mut smc = smc_constant(0.0);
    let mut s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]);
    s.qdd_ref = [0.2, -0.1];
    assert_close(update(&mut smc, &s), [0.1, -0.007], 1e-15);
    // A small negative s: -1, not 0 (a1 = -40 + c1 ed, ed = -1e-9).
    let mut smc = smc_constant(0.0);
    let s = Sample::with_errors([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [-1e-9, 1e-9]);
    let u = update(&mut smc, &s);
    assert_close(
        u,
        [
            0.01 + 0.5 * -40.0 + 0.1 * 30.0,
            0.003 + 0.1 * -40.0 + 0.3 * 30.0,
        ],
        1e-9,
    );
}

#[test]
fn smc_with_model_estimates_evaluates_the_model_at_the_measured_state() {
    // M̂, ĥ from the round arm at Q_ROUND, QD_ROUND: M = [[4.25, 0.75], [0.75, 0.75]],
    // h = (-8, 1). Gains c1 = (0.3, 0.2), c2 = (50, 40), K = (40, 30), phi = 1e9 (so that the
    // switching term is K s / phi, negligible), errors zero but for ed = (1, -1):
    // s = ed, a = (0.3, -0.2) + K ed / 1e9; u = h + M a.
    let mut smc = Smc::new(
        smc_gains(1e9),
        SmcEstimate::Model(NominalModel::new(round_arm(0.0))),
    )
    .unwrap();
    let s = Sample::with_errors(Q_ROUND, QD_ROUND, [0.0, 0.0], [1.0, -1.0]);
    let a = [0.3 + 40.0 / 1e9, -0.2 - 30.0 / 1e9];
    let want = [
        -8.0 + 4.25 * a[0] + 0.75 * a[1],
        1.0 + 0.75 * a[0] + 0.75 * a[1],
    ];
    assert_close(update(&mut smc, &s), want, 1e-12);
}

#[test]
fn smc_paper_estimates_are_the_papers_constants() {
    let SmcEstimate::Constant { mass, bias } = SmcEstimate::paper() else {
        panic!("constant estimates")
    };
    assert_eq!(mass, DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.3]));
    assert_eq!(bias, vec![0.01, 0.003]);
    let g = SmcGains::paper(0.5);
    assert_eq!(
        (g.c1, g.c2, g.k, g.boundary_layer),
        (
            vec![0.3, 0.2],
            vec![50.0, 40.0],
            vec![40.0, 30.0],
            vec![0.5, 0.5]
        )
    );
}

#[test]
fn smc_rejects_bad_estimates_and_gains() {
    let bad_mass = Smc::<Planar2>::new(
        smc_gains(0.5),
        SmcEstimate::Constant {
            mass: DMatrix::zeros(3, 2),
            bias: vec![0.0, 0.0],
        },
    )
    .unwrap_err();
    assert_eq!(bad_mass.key, "m_hat");
    let mut g = smc_gains(0.5);
    g.boundary_layer[1] = -0.1;
    let err = Smc::<Planar2>::new(g, SmcEstimate::paper()).unwrap_err();
    assert_eq!(err.key, "boundary_layer[1]");
    let err = Smc::<Planar2>::new(
        smc_gains(0.5),
        SmcEstimate::Constant {
            mass: DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, f64::NAN]),
            bias: vec![0.0, 0.0],
        },
    )
    .unwrap_err();
    assert!(err.key.starts_with("m_hat"), "{}", err.key);
}

// ---------------------------------------------------------------------------------------------
// PD with gravity compensation: u = K_P e + K_D ed + ĝ(q_meas).

#[test]
fn pd_gravity_adds_the_models_gravity_at_the_measured_angle() {
    // The round arm with g = 10 m/s² at q_meas = (pi/3, -pi/3): ĝ = (25, 10) N m (see
    // round_arm). e = (0.1, -0.2), ed = (1, 2), K_P = (40, 30), K_D = (0.5, 0.25):
    // u = (4 + 0.5 + 25, -6 + 0.5 + 10) = (29.5, 4.5). Velocity does not enter ĝ.
    let mut c = PdGravity::new(
        PdGains {
            kp: vec![40.0, 30.0],
            kd: vec![0.5, 0.25],
        },
        round_arm(10.0),
    )
    .unwrap();
    let s = Sample::with_errors(
        [FRAC_PI_3, -FRAC_PI_3],
        [3.0, -1.0],
        [0.1, -0.2],
        [1.0, 2.0],
    );
    assert_close(update(&mut c, &s), [29.5, 4.5], 1e-12);
    assert_eq!(c.name(), "PD+G");
    assert_eq!(c.dof(), 2);
    // Without gravity it is the PD law.
    let mut c = PdGravity::new(PdGains::paper(), round_arm(0.0)).unwrap();
    let s = Sample::with_errors([0.1, 0.1], [-1.5, 3.0], [0.2, -0.3], [2.0, -2.0]);
    assert_close(update(&mut c, &s), [8.02, -9.01], 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Fuzzy PD: command = sign k_u fis(k_e e, k_ed ed).

fn triangular() -> Arc<Fis> {
    let text = BUILTIN_FIS
        .iter()
        .find(|(n, _)| *n == "paper-4rule-triangular")
        .unwrap()
        .1;
    Arc::new(Fis::from_fis_str(text).unwrap())
}

/// The triangular rule base is `fis(x, y) = -[sat(2x) + sat(2y)]`: on |x|, |y| <= 0.5 the
/// memberships are `P = x + 1/2`, `N = 1/2 - x` (summing to 1) and the weighted average of the
/// four rules is `-2 (Px Py - Nx Ny) = -2 (x + y)`; for x < -0.5 only N fires on x and the
/// average is `2 Ny = 1 - 2y`.
#[test]
fn fuzzy_pd_scales_and_signs_by_hand() {
    let gains = |sign| FuzzyPdGains {
        e_scale: vec![10.0, 9.0],
        ed_scale: vec![0.05, 0.045],
        output_scale: vec![5.0, 4.0],
        sign,
    };
    // Joint 1: x = 10 * 0.01 = 0.1, y = 0.05 * 1 = 0.05: fis = -(0.2 + 0.1) = -0.3.
    // Joint 2: x = 9 * (-0.1) = -0.9, y = 0.045 * 0 = 0: fis = 1 - 0 = 1.
    let s = Sample::with_errors([0.2, 0.3], [0.0, 1.0], [0.01, -0.1], [1.0, 0.0]);
    // Paper sign: command = -k_u fis = (1.5, -4); command sign: (-1.5, 4).
    let mut paper = FuzzyPd::new(triangular(), gains(OutputSign::Paper)).unwrap();
    assert_close(update(&mut paper, &s), [1.5, -4.0], 1e-12);
    let mut command = FuzzyPd::new(triangular(), gains(OutputSign::Command)).unwrap();
    assert_close(update(&mut command, &s), [-1.5, 4.0], 1e-12);
    assert_eq!(paper.dof(), 2);
    assert_eq!(paper.name(), "FIS");
}

#[test]
fn fuzzy_pd_refuses_a_rule_base_of_the_wrong_shape() {
    let text = BUILTIN_FIS
        .iter()
        .find(|(n, _)| *n == "paper-4rule")
        .unwrap()
        .1;
    let mut def = Fis::from_fis_str(text).unwrap().definition().clone();
    def.inputs.pop();
    for r in &mut def.rules {
        r.antecedents.pop();
    }
    let one_input = Arc::new(Fis::new(def).unwrap());
    let err = FuzzyPd::new(
        one_input,
        FuzzyPdGains {
            e_scale: vec![1.0],
            ed_scale: vec![1.0],
            output_scale: vec![1.0],
            sign: OutputSign::Paper,
        },
    )
    .unwrap_err();
    assert_eq!(err.key, "file");
}

// ---------------------------------------------------------------------------------------------
// The paper's scenario builds these laws with the paper's gains.

#[test]
fn paper_scenario_controllers_compute_the_papers_laws() {
    let scenario = fuzzytrack::scenario::Scenario::paper();
    let s = Sample::with_errors([0.0, FRAC_PI_2], [0.0, 0.0], [1e-6, 0.0], [0.0, 0.0]);
    let mut got = std::collections::BTreeMap::new();
    for c in &scenario.controllers {
        got.insert(c.name.clone(), update(c.build().unwrap().as_mut(), &s));
    }
    // PD: 40 * 1e-6; FLC: 5 tanh(20e-6) = 1e-4 to 1e-14; CTC: M(q) (8e6 * 1e-6, 0) as above;
    // SMC: s1 = c1 e1 + c2 T e1 = 0.3e-6 + 50e-9 = 3.5e-7, inside the 0.5 rad/s layer:
    // u1 = 0.01 + 0.5 (50 * 1e-6 + 40 * 3.5e-7 / 0.5) = 0.010039, u2 = 0.003.
    let m11 = 0.471 * 0.154 * 0.154 + 0.096 * (0.154 * 0.154 + 0.1025 * 0.1025) + 0.00093 + 0.00033;
    let m12 = 0.096 * 0.1025 * 0.1025 + 0.00033;
    assert_close(got["PD"], [40e-6, 0.0], 1e-18);
    assert_close(got["FLC"], [1e-4, 0.0], 1e-13);
    assert_close(got["CTC"], [8.0 * m11, 8.0 * m12], 1e-12);
    assert_close(got["SMC"], [0.010039, 0.003], 1e-15);
}

// ---------------------------------------------------------------------------------------------
// The trait around the laws.

#[test]
fn a_boxed_controller_forwards_every_method() {
    let mut direct = smc_constant(0.5);
    let mut boxed: Box<dyn Controller> = Box::new(smc_constant(0.5));
    // Through the `impl Controller for Box<C>`, not through `dyn Controller`.
    fn via<C: Controller + ?Sized>(c: &mut C, s: &Sample) -> ([f64; 2], [f64; 2]) {
        let mut u = [0.0; 2];
        c.update(&s.input(), &mut u);
        let mut internals = [0.0; 2];
        c.internals(&mut internals);
        (u, internals)
    }
    let s = smc_sample();
    assert_eq!(via(&mut boxed, &s), via(&mut direct, &s));
    assert_eq!(via(&mut boxed, &s), via(&mut direct, &s));
    assert_eq!(Controller::name(&boxed), "SMC");
    assert_eq!(Controller::dof(&boxed), 2);
    assert_eq!(Controller::internal_names(&boxed), ["s"]);
    Controller::reset(&mut boxed);
    direct.reset();
    assert_eq!(via(&mut boxed, &s), via(&mut direct, &s));
    assert_close(via(&mut boxed, &s).1, [0.104, 0.0444], 1e-15);
}

#[test]
fn laws_without_internal_signals_log_none() {
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(Pd::new(PdGains::paper()).unwrap()),
        Box::new(Ctc::new(CtcGains::paper(), round_arm(0.0)).unwrap()),
        Box::new(PdGravity::new(PdGains::paper(), round_arm(9.81)).unwrap()),
    ];
    for c in &mut controllers {
        assert!(c.internal_names().is_empty(), "{}", c.name());
        let mut out = [7.0; 2];
        c.internals(&mut out);
        assert_eq!(out, [7.0; 2], "{} wrote internals", c.name());
        c.reset();
    }
    assert_eq!(controllers[1].name(), "CTC");
    assert_eq!(Flc::new(FlcGains::paper()).unwrap().name(), "FLC");
    assert_eq!(smc_constant(0.5).name(), "SMC");
    assert_eq!(smc_constant(0.5).dof(), 2);
}

#[test]
fn the_input_knows_its_joint_count_and_errors() {
    let s = Sample::with_errors([0.1, 0.2], [1.0, 2.0], [0.5, -0.25], [3.0, -4.0]);
    let input = s.input();
    assert_eq!(input.dof(), 2);
    assert!((input.e(0) - 0.5).abs() < 1e-15 && (input.e(1) + 0.25).abs() < 1e-15);
    assert!((input.ed(0) - 3.0).abs() < 1e-15 && (input.ed(1) + 4.0).abs() < 1e-15);
}

#[test]
fn gains_are_checked_for_count_and_finiteness() {
    let err = Pd::new(PdGains {
        kp: vec![1.0, 2.0],
        kd: vec![1.0],
    })
    .unwrap_err();
    assert_eq!(err.key, "kd");
    let err = Pd::new(PdGains {
        kp: vec![],
        kd: vec![],
    })
    .unwrap_err();
    assert_eq!(err.key, "kp");
    let err = Pd::new(PdGains {
        kp: vec![1.0, f64::NAN],
        kd: vec![1.0, 1.0],
    })
    .unwrap_err();
    assert!(err.key.starts_with("kp"), "{}", err.key);
    let err = Ctc::new(
        CtcGains {
            kp: vec![1.0],
            kv: vec![1.0],
        },
        round_arm(0.0),
    )
    .unwrap_err();
    assert_eq!(err.key, "kp");
    let err = Flc::new(FlcGains {
        a_u: vec![1.0],
        a_ep: vec![1.0, 2.0],
        a_ev: vec![1.0],
    })
    .unwrap_err();
    assert_eq!(err.key, "a_ep");
}
