//! The example rule bases in the repository's `fis/` behave as their comments say.

mod common;

use approx::assert_abs_diff_eq;
use fuzzytrack_fis::{Fis, FisType, OutputStatus};

fn load(name: &str) -> Fis {
    Fis::load(common::fis_dir().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn eval(fis: &Fis, x: &[f64]) -> f64 {
    let mut d = fis.make_data();
    let mut y = [0.0];
    fis.evaluate(&mut d, x, &mut y);
    assert_eq!(d.status(0), OutputStatus::Fired, "{} at {x:?}", fis.name());
    y[0]
}

#[test]
fn paper_4rule_is_the_normalised_tanh_law_everywhere() {
    // fis(x, y) = -[tanh(2x) + tanh(2y)] for every input, clamped to +-10 or not.
    let fis = load("paper-4rule.fis");
    assert_eq!(fis.definition().kind, FisType::Sugeno);
    assert!(fis.uses_log_space());
    let mut rng = common::Rng::new(4);
    for _ in 0..20_000 {
        let x = rng.signed_log_uniform(1e-9, 1e4);
        let y = rng.signed_log_uniform(1e-9, 1e4);
        let want = -((2.0 * x).tanh() + (2.0 * y).tanh());
        assert_abs_diff_eq!(eval(&fis, &[x, y]), want, epsilon = 1e-14);
    }
}

/// The shipped file needs no log space: its inputs are clamped to ±10, where the smallest
/// firing strength is exp(-(10 + 1)²) = 3e-53 (far from underflow) and tanh(20) is 1 to
/// double precision. MATLAB's direct arithmetic reproduces the law for every input as well.
#[test]
fn paper_4rule_is_exact_in_direct_arithmetic_too() {
    let def = load("paper-4rule.fis").definition().clone();
    let direct = Fis::with_path(def, fuzzytrack_fis::EvalPath::Direct).unwrap();
    assert!(!direct.uses_log_space());
    let mut rng = common::Rng::new(5);
    for _ in 0..20_000 {
        let x = rng.signed_log_uniform(1e-9, 1e4);
        let y = rng.signed_log_uniform(1e-9, 1e4);
        let want = -((2.0 * x).tanh() + (2.0 * y).tanh());
        assert_abs_diff_eq!(eval(&direct, &[x, y]), want, epsilon = 1e-12);
    }
}

#[test]
fn paper_4rule_with_joint_gains_is_eq_25() {
    // u = a_u fis(a_ep e, a_ev ed) with the paper's joint-1 gains.
    let fis = load("paper-4rule.fis");
    let (a_u, a_ep, a_ev) = (5.0, 10.0, 0.05);
    for &(e, ed) in &[(0.175, 0.0), (-0.175, 0.3), (0.01, -2.0), (1e-4, 50.0)] {
        let u = a_u * eval(&fis, &[a_ep * e, a_ev * ed]);
        let want: f64 = -a_u * ((2.0 * a_ep * e).tanh() + (2.0 * a_ev * ed).tanh());
        assert_abs_diff_eq!(u, want, epsilon = 1e-13);
    }
}

#[test]
fn paper_4rule_triangular_is_the_saturated_linear_law() {
    // fis(x, y) = -[sat(2x) + sat(2y)], sat(s) = clamp(s, -1, 1), on the whole range and,
    // by clamping, beyond it.
    let fis = load("paper-4rule-triangular.fis");
    let sat = |s: f64| s.clamp(-1.0, 1.0);
    let mut rng = common::Rng::new(5);
    for _ in 0..20_000 {
        let x = rng.range(-12.0, 12.0);
        let y = rng.range(-12.0, 12.0);
        assert_abs_diff_eq!(
            eval(&fis, &[x, y]),
            -(sat(2.0 * x) + sat(2.0 * y)),
            epsilon = 1e-14
        );
    }
    // Same small-signal gain as the Gaussian version: slope -2 at the origin.
    let g = load("paper-4rule.fis");
    let h = 1e-6;
    let slope_t = (eval(&fis, &[h, 0.0]) - eval(&fis, &[-h, 0.0])) / (2.0 * h);
    let slope_g = (eval(&g, &[h, 0.0]) - eval(&g, &[-h, 0.0])) / (2.0 * h);
    assert_abs_diff_eq!(slope_t, -2.0, epsilon = 1e-8);
    assert_abs_diff_eq!(slope_g, -2.0, epsilon = 1e-8);
}

fn pd_checks(name: &str, n: i32) {
    let fis = load(name);
    let h = n / 2;
    let def = fis.definition();
    assert_eq!(def.rules.len() as i32, n * n);
    // The rule table is Toeplitz: term sat(i + j) for e term i, ed term j.
    for r in &def.rules {
        let (i, j) = (r.antecedents[0] - h - 1, r.antecedents[1] - h - 1);
        assert_eq!(r.consequents[0] - h - 1, (i + j).clamp(-h, h), "{name}");
    }
    // Odd symmetry, zero at the origin, the sign of the PD law, bounded by the range. (Not
    // monotone: with min implication and max aggregation a term's clip height can drop as an
    // input grows, the known ripple of min-max Mamdani controllers, e.g. pd-5x5 at e = 1.94.)
    assert_abs_diff_eq!(eval(&fis, &[0.0, 0.0]), 0.0, epsilon = 1e-12);
    let mut rng = common::Rng::new(n as u64);
    let hf = h as f64;
    for _ in 0..2000 {
        let e = rng.range(-hf, hf);
        let ed = rng.range(-hf, hf);
        let u = eval(&fis, &[e, ed]);
        assert_abs_diff_eq!(eval(&fis, &[-e, -ed]), -u, epsilon = 1e-12);
        assert!(u.abs() <= hf);
        if e > 0.05 && ed > 0.05 {
            assert!(u > 0.0, "{name} at ({e}, {ed}): {u}");
        }
    }
    // On the diagonal e = -ed the PD law is 0.
    assert_abs_diff_eq!(eval(&fis, &[1.3, -1.3]), 0.0, epsilon = 1e-12);
}

#[test]
fn pd_5x5_and_7x7_are_pd_like() {
    pd_checks("pd-5x5.fis", 5);
    pd_checks("pd-7x7.fis", 7);
}
