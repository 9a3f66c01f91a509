//! Trajectories meet their boundary conditions exactly, their derivatives agree with finite
//! differences, and they hold after the end time. The paper's cubic is `1.35 t² - 0.09 t³`
//! degrees.

use fuzzytrack::trajectory::{
    Cubic, Fourier, JointTrajectory, Lspb, Quintic, Sinusoid, quintic::Boundary,
};

const TOL: f64 = 1e-12;

fn fd_check(traj: &JointTrajectory, t_end: f64) {
    let h = 1e-6;
    let mut checked = 0;
    for k in 1..200 {
        let t = t_end * f64::from(k) / 200.0;
        let (a, b, s) = (traj.sample(t - h), traj.sample(t + h), traj.sample(t));
        let vel = (b.q - a.q) / (2.0 * h);
        let acc = (b.qd - a.qd) / (2.0 * h);
        assert!(
            (vel - s.qd).abs() < 1e-6,
            "{traj:?} t={t}: qd {} vs fd {vel}",
            s.qd
        );
        // Acceleration of an LSPB jumps at the blend ends; skip samples next to a jump. A
        // smooth acceleration moves by about jerk * 2h (a few 1e-6 here) across the stencil,
        // a jump by the blend acceleration (0.01 and more).
        if (b.qdd - a.qdd).abs() < 1e-3 {
            assert!(
                (acc - s.qdd).abs() < 1e-5,
                "{traj:?} t={t}: qdd {} vs fd {acc}",
                s.qdd
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 195,
        "{traj:?}: qdd checked at {checked} of 199 points"
    );
}

fn hold_check(traj: &JointTrajectory, t_end: f64, q_end: f64) {
    for t in [t_end, t_end + 0.5, t_end + 100.0] {
        let s = traj.sample(t);
        assert!(
            (s.q - q_end).abs() < TOL && s.qd == 0.0 && s.qdd == 0.0,
            "{traj:?} at {t}"
        );
    }
}

#[test]
fn paper_cubic_has_the_papers_coefficients() {
    let c = Cubic::paper();
    let [a0, a1, a2, a3] = c.coefficients().map(f64::to_degrees);
    assert!(a0.abs() < TOL && a1.abs() < TOL);
    assert!((a2 - 1.35).abs() < TOL, "a2 = {a2} deg/s²");
    assert!((a3 + 0.09).abs() < TOL, "a3 = {a3} deg/s³");
    for t in [0.0, 2.5, 7.0, 10.0] {
        let q = c.sample(t).q.to_degrees();
        assert!((q - (1.35 * t * t - 0.09 * t * t * t)).abs() < 1e-12);
    }
}

#[test]
fn cubic_meets_its_boundary_conditions() {
    let c = Cubic::new(0.3, -1.2, 0.5, -0.25, 3.0).unwrap();
    let (s0, s1) = (c.sample(0.0 + 1e-300), c.sample(3.0 - 1e-12));
    assert!((s0.q - 0.3).abs() < TOL && (s0.qd - 0.5).abs() < TOL);
    assert!((s1.q + 1.2).abs() < 1e-11 && (s1.qd + 0.25).abs() < 1e-11);
    assert_eq!(c.duration(), 3.0);
    let j = JointTrajectory::Cubic(c);
    fd_check(&j, 3.0);
    hold_check(&j, 3.0, -1.2);
}

#[test]
fn quintic_meets_its_boundary_conditions() {
    let start = Boundary {
        q: -0.2,
        qd: 0.4,
        qdd: 1.0,
    };
    let end = Boundary {
        q: 1.1,
        qd: -0.3,
        qdd: -2.0,
    };
    let c = Quintic::new(start, end, 2.0).unwrap();
    assert_eq!(c.duration(), 2.0);
    let (s0, s1) = (c.sample(1e-300), c.sample(2.0 - 1e-13));
    assert!((s0.q - start.q).abs() < TOL && (s0.qd - start.qd).abs() < TOL);
    assert!((s0.qdd - start.qdd).abs() < TOL);
    assert!((s1.q - end.q).abs() < 1e-11 && (s1.qd - end.qd).abs() < 1e-11);
    assert!((s1.qdd - end.qdd).abs() < 1e-10);
    let j = JointTrajectory::Quintic(c);
    fd_check(&j, 2.0);
    // Rest to rest over h = 1 in T = 2: the textbook a3 = 10 h / T^3, a4 = -15 h / T^4,
    // a5 = 6 h / T^5 (q = sum a_k t^k), the lower ones 0.
    let rest = Boundary::default();
    let up = Quintic::new(rest, Boundary { q: 1.0, ..rest }, 2.0).unwrap();
    let want = [0.0, 0.0, 0.0, 1.25, -0.9375, 0.1875];
    for (k, (a, w)) in up.coefficients().iter().zip(want).enumerate() {
        assert!((a - w).abs() < TOL, "a{k} = {a}, wanted {w}");
    }
    hold_check(&j, 2.0, end.q);
}

#[test]
fn lspb_blends_and_cruises() {
    let l = Lspb::new(0.0, 1.0, 0.15, 10.0).unwrap();
    // tb = T - h / V = 10 - 1 / 0.15.
    let tb = 10.0 - 1.0 / 0.15;
    assert!((l.blend_time() - tb).abs() < TOL);
    assert!((l.sample(5.0).qd - 0.15).abs() < TOL);
    assert!((l.sample(tb / 2.0).qdd - 0.15 / tb).abs() < TOL);
    assert!(l.sample(1e-300).q.abs() < TOL && (l.sample(10.0 - 1e-13).q - 1.0).abs() < 1e-11);
    // Position and velocity are continuous at the blend ends.
    for t in [tb, 10.0 - tb] {
        let (a, b) = (l.sample(t - 1e-9), l.sample(t + 1e-9));
        assert!((a.q - b.q).abs() < 1e-9 && (a.qd - b.qd).abs() < 1e-9);
    }
    let j = JointTrajectory::Lspb(l);
    fd_check(&j, 10.0);
    hold_check(&j, 10.0, 1.0);
    assert!(
        Lspb::new(0.0, 1.0, 0.05, 10.0).is_err(),
        "too slow to arrive"
    );
    assert!(Lspb::new(0.0, 1.0, 0.25, 10.0).is_err(), "beyond bang-bang");
    let f = Lspb::with_blend_fraction(0.0, -2.0, 0.25, 4.0).unwrap();
    assert!((f.blend_time() - 1.0).abs() < TOL);
    // h = V (T - tb): V = -2 / (4 - 1), the cruise speed of the sampled reference too.
    assert!((f.velocity() + 2.0 / 3.0).abs() < TOL);
    assert!((f.sample(2.0).qd + 2.0 / 3.0).abs() < TOL);
    assert!((Lspb::new(0.0, 1.0, -0.15, 10.0).unwrap().velocity() - 0.15).abs() < TOL);
}

/// From 0.5 to 1.5 rad in 2 s with blends of a quarter of the time: `V = h / (T (1 - f))
/// = 1 / 1.5 = 2/3` rad/s, `tb = 0.5` s, `a = V / tb = 4/3` rad/s², and by symmetry the
/// midpoint 1.0 rad at t = 1 s. At rest at q0 up to the start; inside the move a switching
/// time belongs to the segment that starts there: the cruise at `tb`, the braking at
/// `T - tb`, the rest at `T`.
#[test]
fn lspb_away_from_zero_by_hand_and_its_segments_start_at_their_switching_times() {
    let g = Lspb::with_blend_fraction(0.5, 1.5, 0.25, 2.0).unwrap();
    let (v, tb, a) = (2.0 / 3.0, 0.5, 4.0 / 3.0);
    assert!((g.velocity() - v).abs() < TOL && (g.blend_time() - tb).abs() < TOL);
    let mid = g.sample(1.0);
    assert!((mid.q - 1.0).abs() < TOL && (mid.qd - v).abs() < TOL && mid.qdd == 0.0);
    for t in [0.0, -1.0] {
        let s = g.sample(t);
        assert!(s.q == 0.5 && s.qd == 0.0 && s.qdd == 0.0, "t = {t}: {s:?}");
    }
    let cruise = g.sample(g.blend_time());
    assert!(
        (cruise.qd - v).abs() < TOL && cruise.qdd == 0.0,
        "{cruise:?}"
    );
    let braking = g.sample(2.0 - g.blend_time());
    assert!(
        (braking.qd - v).abs() < TOL && (braking.qdd + a).abs() < TOL,
        "{braking:?}"
    );
    let end = g.sample(2.0);
    assert!(end.q == 1.5 && end.qd == 0.0 && end.qdd == 0.0, "{end:?}");
}

#[test]
fn sinusoid_has_exact_derivatives_and_holds() {
    let s = Sinusoid::new(0.1, 0.5, 0.25, 0.3, 6.0).unwrap();
    let j = JointTrajectory::Sinusoid(s);
    fd_check(&j, 6.0);
    let at_end = 0.1 + 0.5 * (std::f64::consts::TAU * 0.25 * 6.0 + 0.3).sin();
    hold_check(&j, 6.0, at_end);
    // At t = 1 s the phase is w t + 0.3 = pi/2 + 0.3 (w = pi/2): q = 0.1 + 0.5 cos 0.3,
    // qd = -0.5 w sin 0.3, qdd = -0.5 w^2 cos 0.3.
    let w = std::f64::consts::FRAC_PI_2;
    let at = j.sample(1.0);
    assert!((at.q - (0.1 + 0.5 * 0.3f64.cos())).abs() < TOL, "{at:?}");
    assert!((at.qd + 0.5 * w * 0.3f64.sin()).abs() < TOL, "{at:?}");
    assert!((at.qdd + 0.5 * w * w * 0.3f64.cos()).abs() < TOL, "{at:?}");
}

/// A Fourier series `q = c + a sin(w t) + b cos(w t)` (one harmonic, `w = 2 pi f`), at rest
/// before its start and after its end: values by hand at a quarter and an eighth of a period.
#[test]
fn fourier_series_by_hand_and_at_rest_outside() {
    let (c, a, b, f, dur) = (0.3, 0.5, 0.2, 0.25, 8.0);
    let fs = Fourier::new(c, vec![a], vec![b], f, dur).unwrap();
    let w = std::f64::consts::TAU * f;
    // t = 1 s is a quarter period: sin = 1, cos = 0.
    let s = fs.sample(1.0);
    assert!((s.q - (c + a)).abs() < 1e-12, "{s:?}");
    assert!((s.qd - (-w * b)).abs() < 1e-12, "{s:?}");
    assert!((s.qdd - (-w * w * a)).abs() < 1e-12, "{s:?}");
    // t = 0.5 s, an eighth: sin = cos = 1/sqrt(2).
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let s = fs.sample(0.5);
    assert!((s.q - (c + (a + b) * h)).abs() < 1e-12, "{s:?}");
    assert!((s.qd - w * (a - b) * h).abs() < 1e-12, "{s:?}");
    // Before the start it holds q(0) = c + b, at rest; after the end q(T) (T = 2 periods).
    for t in [-1.0, 0.0] {
        let s = fs.sample(t);
        assert!(
            (s.q - (c + b)).abs() < 1e-12 && s.qd == 0.0 && s.qdd == 0.0,
            "{t}: {s:?}"
        );
    }
    let s = fs.sample(9.0);
    assert!(
        (s.q - (c + b)).abs() < 1e-12 && s.qd == 0.0 && s.qdd == 0.0,
        "{s:?}"
    );
}
