//! The zero-phase Butterworth filter and the differentiation of the inertial least squares:
//! the sections' response against the closed form of a bilinear Butterworth, the forward-
//! backward filter's gain |H|² and zero phase on sinusoids, and derivatives of a filtered
//! signal against the analytic ones.

use fuzzytrack::identify::filter::{Butterworth, derivatives, filtfilt};

const RATE: f64 = 1000.0;

/// |H(f)| of an order-N Butterworth designed by the bilinear transform with pre-warping:
/// 1 / sqrt(1 + (tan(π f / fs) / tan(π fc / fs))^2N), exact for the digital filter.
fn closed_form(order: usize, fc: f64, f: f64) -> f64 {
    let r = (std::f64::consts::PI * f / RATE).tan() / (std::f64::consts::PI * fc / RATE).tan();
    1.0 / (1.0 + r.powi(2 * order as i32)).sqrt()
}

#[test]
fn sections_have_the_butterworth_response() {
    for order in [1, 2, 3, 4, 6] {
        for fc in [2.0, 5.0, 40.0] {
            let b = Butterworth::low_pass(order, fc, RATE).unwrap();
            for f in [0.0, 0.3 * fc, fc, 2.0 * fc, 7.0 * fc] {
                if f >= 0.5 * RATE {
                    continue;
                }
                let (got, want) = (b.gain(f), closed_form(order, fc, f));
                assert!(
                    (got - want).abs() < 1e-12,
                    "order {order}, fc {fc}, f {f}: {got} vs {want}"
                );
            }
            assert!((b.gain(fc) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        }
    }
}

/// Amplitude and phase of `y` against sin(2π f t), by least squares on sin and cos.
fn amplitude_phase(y: &[f64], f: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, v) in y.iter().enumerate() {
        let w = std::f64::consts::TAU * f * k as f64 / RATE;
        let (s, c) = w.sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += v * s;
        yc += v * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

#[test]
fn forward_backward_filtering_has_gain_h_squared_and_no_phase() {
    let fc = 5.0;
    let b = Butterworth::low_pass(4, fc, RATE).unwrap();
    for f in [1.0, 5.0, 8.0] {
        let x: Vec<f64> = (0..20_000)
            .map(|k| (std::f64::consts::TAU * f * k as f64 / RATE).sin())
            .collect();
        let y = filtfilt(&b, &x);
        // Away from the ends, where the start-up is gone.
        let (amp, phase) = amplitude_phase(&y[3000..17_000], f);
        let want = closed_form(4, fc, f).powi(2);
        // The window does not start at t = 0: compare the phase with the input's.
        let (_, phase_in) = amplitude_phase(&x[3000..17_000], f);
        assert!((amp - want).abs() < 1e-4, "f {f}: gain {amp} vs {want}");
        assert!(
            (phase - phase_in).abs() < 1e-4,
            "f {f}: phase {phase} vs {phase_in}"
        );
    }
}

#[test]
fn the_ends_carry_no_start_up_transient() {
    // A ramp plus a slow sinusoid is passed nearly unchanged, ends included, thanks to the odd
    // reflection and the steady-state start.
    let b = Butterworth::low_pass(4, 5.0, RATE).unwrap();
    let x: Vec<f64> = (0..5000)
        .map(|k| {
            let t = k as f64 / RATE;
            1.0 + 0.3 * t + 0.2 * (std::f64::consts::TAU * 0.2 * t).sin()
        })
        .collect();
    let y = filtfilt(&b, &x);
    let worst = x
        .iter()
        .zip(&y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn derivatives_of_a_filtered_sinusoid_match_the_analytic_ones() {
    let b = Butterworth::low_pass(4, 5.0, RATE).unwrap();
    let w = std::f64::consts::TAU * 0.5;
    let x: Vec<f64> = (0..10_000).map(|k| (w * k as f64 / RATE).sin()).collect();
    let y = filtfilt(&b, &x);
    let (d1, d2) = derivatives(&y, 1.0 / RATE);
    for k in (1000..9000).step_by(250) {
        let t = k as f64 / RATE;
        assert!((d1[k] - w * (w * t).cos()).abs() < 1e-4 * w, "qd at {t}");
        assert!(
            (d2[k] + w * w * (w * t).sin()).abs() < 1e-3 * w * w,
            "qdd at {t}"
        );
    }
}

#[test]
fn impossible_cut_offs_are_refused() {
    assert_eq!(
        Butterworth::low_pass(4, 600.0, RATE).unwrap_err().key,
        "cutoff_hz"
    );
    assert_eq!(
        Butterworth::low_pass(4, 0.0, RATE).unwrap_err().key,
        "cutoff_hz"
    );
    assert_eq!(
        Butterworth::low_pass(0, 5.0, RATE).unwrap_err().key,
        "order"
    );
}
