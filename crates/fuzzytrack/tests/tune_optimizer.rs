//! The optimizer wrapper (argmin's particle swarm on the unit cube, exact budget) on standard
//! test functions whose optima are known in closed form: the shifted sphere (minimum 0 at the
//! shift), Rosenbrock's valley (0 at (1, 1), Rosenbrock 1960), Himmelblau's function (0 at
//! four points, one of them (3, 2), Himmelblau 1972) and Rastrigin's (0 at the origin among
//! about 10^d local minima, Rastrigin 1974), and a narrow rotated valley, where the swarm
//! alone crawls and the Nelder–Mead polish does not. Tolerances are on the distance to the
//! optimum.

use std::collections::HashSet;
use std::convert::Infallible;

use fuzzytrack::tune::optimize::{self, OptimizerSettings};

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
    run_with(&OptimizerSettings::default(), d, lo, hi, budget, seed, f)
}

fn run_with(
    settings: &OptimizerSettings,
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
    optimize::minimize(d, budget, settings, seed, &mut evaluate).unwrap();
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
    let err = optimize::minimize::<Infallible>(
        2,
        19,
        &OptimizerSettings::default(),
        1,
        &mut |_, _, p| Ok(vec![0.0; p.len()]),
    )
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
        optimize::minimize(2, 100, &OptimizerSettings::default(), seed, &mut evaluate).unwrap();
        pts
    };
    assert_eq!(trace(5), trace(5));
    assert_ne!(trace(5), trace(6));
}

/// A valley along the diagonal of the cube, 1000 times steeper across than along it: the
/// shape of an FLC's objective in `(log a_u, log a_ep)`, where only the product matters
/// much. Minimum 0 at `c`.
fn valley(x: &[f64], c: &[f64]) -> f64 {
    let d = x.len() as f64;
    let z: Vec<f64> = x.iter().zip(c).map(|(x, c)| x - c).collect();
    let along = z.iter().sum::<f64>() / d.sqrt();
    let across = z.iter().map(|z| z * z).sum::<f64>() - along * along;
    along * along + 1000.0 * across
}

#[test]
fn the_polish_walks_a_narrow_valley_the_swarm_crawls() {
    // The valley leaves the box [-2, 2]^6 through a face: the swarm's best often lies on it,
    // and a simplex that is clamped there (rather than folded back) stalls.
    let c = [0.8, -0.6, 0.5, 0.9, -0.3, 0.7];
    let swarm_only = OptimizerSettings {
        polish: 0.0,
        ..OptimizerSettings::default()
    };
    for seed in 1..=6 {
        let (_, ys, _) = run_with(&swarm_only, 6, -2.0, 2.0, 500, seed, |x| valley(x, &c));
        let (xh, yh, n) = run(6, -2.0, 2.0, 500, seed, |x| valley(x, &c));
        assert_eq!(n, 500);
        eprintln!("seed {seed}: swarm alone {ys:.2e}, with the polish {yh:.2e}");
        // Measured 2026-12-14: the swarm alone ends at f = 2 to 61, the polish at
        // 6e-4 to 0.14 for every seed; clamped at the faces, the polish stalls at 7 to 33.
        assert!(yh < 0.5, "seed {seed}: f = {yh:e} at {xh:?}");
        assert!(
            yh < 0.1 * ys,
            "seed {seed}: {yh:e} against the swarm alone {ys:e}"
        );
    }
}

#[test]
fn the_polish_finds_an_optimum_on_the_boundary_and_never_repeats_a_point() {
    // Minimum at the corner (0, ..., 0) of the box: the simplex must come back into the cube.
    let settings = OptimizerSettings::default();
    let (swarm, polish) = optimize::split(300, 4, &settings);
    assert_eq!((swarm, polish), (120, 180));
    let mut points: Vec<Vec<f64>> = Vec::new();
    let mut evaluate = |first: usize, _: usize, p: &[Vec<f64>]| -> Result<Vec<f64>, Infallible> {
        assert_eq!(first, points.len());
        points.extend_from_slice(p);
        Ok(p.iter().map(|u| u.iter().sum::<f64>() + 1.0).collect())
    };
    optimize::minimize(4, 300, &settings, 3, &mut evaluate).unwrap();
    assert_eq!(points.len(), 300);
    assert!(points.iter().flatten().all(|x| (0.0..=1.0).contains(x)));
    let best = points
        .iter()
        .map(|u| u.iter().sum::<f64>())
        .fold(f64::INFINITY, f64::min);
    assert!(best < 1e-3, "best sum {best:e}");
    let polished: HashSet<Vec<u64>> = points[swarm..]
        .iter()
        .map(|u| u.iter().map(|x| x.to_bits()).collect())
        .collect();
    assert_eq!(
        polished.len(),
        polish,
        "a point the simplex asks for again is not re-run"
    );
}

#[test]
fn the_split_is_exact_and_too_small_a_polish_goes_to_the_swarm() {
    let s = OptimizerSettings::default();
    assert_eq!(optimize::split(500, 8, &s), (200, 300));
    assert_eq!(optimize::split(501, 8, &s), (200, 301));
    // The swarm keeps at least one generation.
    assert_eq!(optimize::split(30, 2, &s), (20, 10));
    // Fewer polish evaluations than a simplex needs (d + 1): all to the swarm.
    assert_eq!(optimize::split(25, 8, &s), (25, 0));
    let none = OptimizerSettings { polish: 0.0, ..s };
    assert_eq!(optimize::split(500, 8, &none), (500, 0));
    let err = optimize::minimize::<Infallible>(
        2,
        100,
        &OptimizerSettings { polish: 1.0, ..s },
        1,
        &mut |_, _, p| Ok(vec![0.0; p.len()]),
    )
    .unwrap_err();
    assert!(err.to_string().contains("polish"), "{err}");
}

/// Every batch of a search as (batch number, points' bits, batch size), evaluating each
/// batch on `pool` (as the tune does) with `f` on the unit cube.
fn trace(
    settings: &OptimizerSettings,
    d: usize,
    budget: usize,
    seed: u64,
    pool: &rayon::ThreadPool,
    f: impl Fn(&[f64]) -> f64 + Sync,
) -> Vec<(usize, Vec<Vec<u64>>)> {
    use rayon::prelude::*;
    let mut batches = Vec::new();
    let mut evaluate =
        |_first: usize, g: usize, pts: &[Vec<f64>]| -> Result<Vec<f64>, Infallible> {
            let costs: Vec<f64> = pool.install(|| pts.par_iter().map(|u| f(u)).collect());
            batches.push((
                g,
                pts.iter()
                    .map(|u| u.iter().map(|x| x.to_bits()).collect())
                    .collect(),
            ));
            Ok(costs)
        };
    optimize::minimize(d, budget, settings, seed, &mut evaluate).unwrap();
    batches
}

#[test]
fn side_by_side_simplexes_batch_their_points_and_do_not_depend_on_threads() {
    // Four simplexes on a rotated valley: after the swarm, the polish hands over batches of up
    // to four points (one per simplex), so they can be evaluated in parallel; the sequence
    // of points is the same, bit for bit, whatever the number of threads evaluating them and
    // however the simplexes' threads are scheduled (repeated runs).
    let c = [0.3, 0.7, 0.45, 0.6];
    let f = |u: &[f64]| valley(u, &c);
    let s = OptimizerSettings {
        simplexes: 4,
        ..OptimizerSettings::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let reference = trace(&s, 4, 400, 7, &one, f);
    let total: usize = reference.iter().map(|(_, b)| b.len()).sum();
    assert_eq!(total, 400, "the budget is exact");
    let (swarm, _) = optimize::split(400, 4, &s);
    let mut seen_points = 0;
    let polish: Vec<usize> = reference
        .iter()
        .filter_map(|(_, b)| {
            seen_points += b.len();
            (seen_points > swarm).then_some(b.len())
        })
        .collect();
    assert!(polish.iter().all(|&n| n <= 4 * (4 + 1)), "{polish:?}");
    let steps = polish.iter().filter(|&&n| n == 4).count();
    assert!(
        steps * 2 > polish.len(),
        "most polish batches hold one point of each of the four simplexes: {polish:?}"
    );
    for run in 0..6 {
        let pool = if run % 2 == 0 { &three } else { &one };
        assert_eq!(trace(&s, 4, 400, 7, pool, f), reference, "run {run}");
    }
    // One simplex is the serial polish: one point per batch after its first simplex.
    let serial = OptimizerSettings {
        simplexes: 1,
        ..OptimizerSettings::default()
    };
    let t = trace(&serial, 4, 400, 7, &three, f);
    let mut n = 0;
    let sizes: Vec<usize> = t
        .iter()
        .filter_map(|(_, b)| {
            n += b.len();
            (n > swarm).then_some(b.len())
        })
        .collect();
    assert_eq!(sizes[0], 4, "the first simplex's new vertices at once");
    assert!(
        sizes.iter().filter(|&&k| k == 1).count() * 2 > sizes.len(),
        "{sizes:?}"
    );
}

#[test]
fn side_by_side_simplexes_still_walk_the_valley() {
    // The valley of `the_polish_walks_a_narrow_valley_the_swarm_crawls` with three simplexes
    // sharing the polish's evaluations (a third each, two of them starting away from the
    // best point): each still improves on the swarm. The price of the parallel steps:
    // measured 2026-12-15, three simplexes end at f = 0.03 to 15 where one ends at 6e-4 to
    // 0.14 (seeds 1-6), because each walks a third as far along the valley.
    let c = [0.8, -0.6, 0.5, 0.9, -0.3, 0.7];
    let swarm_only = OptimizerSettings {
        polish: 0.0,
        ..OptimizerSettings::default()
    };
    let three = OptimizerSettings {
        simplexes: 3,
        ..OptimizerSettings::default()
    };
    for seed in 1..=6 {
        let (_, ys, _) = run_with(&swarm_only, 6, -2.0, 2.0, 500, seed, |x| valley(x, &c));
        let (x, y, n) = run_with(&three, 6, -2.0, 2.0, 500, seed, |x| valley(x, &c));
        eprintln!("seed {seed}: swarm alone {ys:.2e}, three simplexes {y:.2e}");
        assert_eq!(n, 500);
        assert!(
            y < ys,
            "seed {seed}: {y:e} at {x:?} against the swarm alone {ys:e}"
        );
    }
}

#[test]
fn no_simplex_is_refused() {
    let s = OptimizerSettings {
        simplexes: 0,
        ..OptimizerSettings::default()
    };
    let mut evaluate = |_: usize, _: usize, p: &[Vec<f64>]| -> Result<Vec<f64>, Infallible> {
        Ok(vec![0.0; p.len()])
    };
    assert!(matches!(
        optimize::minimize(2, 100, &s, 1, &mut evaluate),
        Err(optimize::OptimizeError::Settings(_))
    ));
}
