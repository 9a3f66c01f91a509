//! The optimizer wrapper (argmin's particle swarm on the unit cube, exact budget) on standard
//! test functions whose optima are known in closed form: the shifted sphere (minimum 0 at the
//! shift), Rosenbrock's valley (0 at (1, 1), Rosenbrock 1960), Himmelblau's function (0 at
//! four points, one of them (3, 2), Himmelblau 1972) and Rastrigin's (0 at the origin among
//! about 10^d local minima, Rastrigin 1974). Tolerances are on the distance to the optimum.

use std::convert::Infallible;

use fuzzytrack::tune::optimize::{self, PsoSettings};

/// Minimises `f` over the box `[lo, hi]^d` (mapped to the unit cube) with `budget` evaluations;
/// returns the best point, its value and the number of evaluations made.
fn run(
    d: usize,
    lo: f64,
    hi: f64,
    budget: usize,
    seed: u64,
    f: impl Fn(&[f64]) -> f64,
) -> (Vec<f64>, f64, usize) {
    let mut best = (vec![], f64::INFINITY);
    let mut count = 0;
    let mut evaluate =
        |first: usize, _g: usize, pts: &[Vec<f64>]| -> Result<Vec<f64>, Infallible> {
            assert_eq!(first, count, "batches are contiguous");
            count += pts.len();
            Ok(pts
                .iter()
                .map(|u| {
                    assert!(u.iter().all(|x| (0.0..=1.0).contains(x)), "inside the cube");
                    let x: Vec<f64> = u.iter().map(|u| lo + (hi - lo) * u).collect();
                    let y = f(&x);
                    if y < best.1 {
                        best = (x, y);
                    }
                    y
                })
                .collect())
        };
    optimize::minimize(d, budget, &PsoSettings::default(), seed, &mut evaluate).unwrap();
    (best.0, best.1, count)
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn shifted_sphere_in_six_dimensions() {
    let c = [0.3, -1.2, 2.0, 0.7, -0.4, 1.5];
    let (x, y, n) = run(6, -5.0, 5.0, 1000, 1, |x| {
        x.iter().zip(&c).map(|(x, c)| (x - c).powi(2)).sum()
    });
    assert_eq!(n, 1000);
    // 0.2 % of the box's width after 50 generations (the swarm contracts slowly in 6-D).
    assert!(dist(&x, &c) < 2e-2, "best {x:?}, f = {y:e}");
}

#[test]
fn rosenbrock_valley() {
    let (x, y, _) = run(2, -2.0, 2.0, 2000, 1, |x| {
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    });
    assert!(dist(&x, &[1.0, 1.0]) < 2e-2, "best {x:?}, f = {y:e}");
}

#[test]
fn himmelblau_finds_a_global_minimum() {
    // The four global minima (all f = 0).
    let minima = [
        [3.0, 2.0],
        [-2.805_118, 3.131_312],
        [-3.779_310, -3.283_186],
        [3.584_428, -1.848_126],
    ];
    let (x, y, _) = run(2, -5.0, 5.0, 1000, 3, |x| {
        (x[0] * x[0] + x[1] - 11.0).powi(2) + (x[0] + x[1] * x[1] - 7.0).powi(2)
    });
    let nearest = minima
        .iter()
        .map(|m| dist(&x, m))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest < 1e-2, "best {x:?}, f = {y:e}");
}

#[test]
fn rastrigin_escapes_local_minima() {
    let (x, y, _) = run(2, -5.12, 5.12, 2000, 1, |x| {
        20.0 + x
            .iter()
            .map(|x| x * x - 10.0 * (2.0 * std::f64::consts::PI * x).cos())
            .sum::<f64>()
    });
    // The nearest local minima are at distance ~1 with f ~ 1: below 0.1 is the global one.
    assert!(
        dist(&x, &[0.0, 0.0]) < 1e-2 && y < 0.1,
        "best {x:?}, f = {y:e}"
    );
}

#[test]
fn the_budget_is_exact_for_any_remainder() {
    for budget in [20, 21, 39, 40, 41, 137, 500] {
        let (_, _, n) = run(3, 0.0, 1.0, budget, 7, |x| x.iter().sum());
        assert_eq!(n, budget);
    }
    let err =
        optimize::minimize::<Infallible>(2, 19, &PsoSettings::default(), 1, &mut |_, _, p| {
            Ok(vec![0.0; p.len()])
        })
        .unwrap_err();
    assert!(
        err.to_string().contains("at least the number of particles"),
        "{err}"
    );
}

#[test]
fn a_seed_fixes_the_search() {
    let trace = |seed| {
        let mut pts = Vec::new();
        let mut evaluate = |_: usize, _: usize, p: &[Vec<f64>]| -> Result<Vec<f64>, Infallible> {
            pts.extend_from_slice(p);
            Ok(p.iter().map(|u| (u[0] - 0.3).powi(2) + u[1]).collect())
        };
        optimize::minimize(2, 100, &PsoSettings::default(), seed, &mut evaluate).unwrap();
        pts
    };
    assert_eq!(trace(5), trace(5));
    assert_ne!(trace(5), trace(6));
}
