//! The optimizer: argmin's particle swarm (SPSO 2011, Zambrano-Bigiarini et al. 2013) over the
//! unit cube `[0, 1]^d`, then argmin's Nelder–Mead simplex (Nelder and Mead 1965) polishing the
//! best point, with an exact evaluation budget.
//!
//! ```text
//! budget B = swarm S + polish N     N = round(polish share x B), S = B - N (S >= P particles;
//!                                   N = 0 when N < d + 1, too few for one simplex)
//! swarm:  argmin's: P uniform points, then ceil((S - P) / P) generations; in the last one
//!         only the first S - P (1 + g) particles are evaluated, the others get +inf
//! polish: a simplex of edges in [h/2, h] (h = 0.1 of the box) around the best point so far,
//!         argmin's Nelder-Mead until its costs agree to 1e-9 relative or it stalls, then
//!         again around the best (h halved after a round that found nothing better), until
//!         the N evaluations are spent
//! ```
//!
//! Why both: a swarm explores the box but crawls along narrow valleys, and the tuning
//! objectives have them (an FLC's gain is the product `a_u a_ep`, a line in log space; an
//! optimum on a chattering constraint is a ridge). Measured on the paper's twin with a
//! total-variation constraint, the swarm alone is, after 500 evaluations, 4 % (PD, 4 gains)
//! to 174 % (FLC, 6 gains) above what it reaches after 3000, which favours the controllers
//! with fewer gains; the simplex walks such valleys with expanding steps (see
//! `docs/fair-comparison.md`). Every controller gets the same split.
//!
//! A simplex point outside the cube is folded back into it by mirroring at the faces (`1.1`
//! is evaluated at `0.9`). Clamping instead collapses the simplex onto a face, where it loses a
//! dimension and stalls (measured on the valley of `tests/tune_optimizer.rs`, which meets a
//! face: with clamping 3 of 6 seeds stall at f = 7 to 33, with folding they reach 1e-1 to
//! 1e-3). A point the simplex asks for again (bit for bit, after folding) is not
//! evaluated again and not counted. A round ends when its costs agree or when its best has not
//! improved by 1e-3 (relative) for `4 (d + 1)` iterations; a round that improved nothing makes
//! the next simplex half as large.
//!
//! Each batch (a swarm generation, the simplex's first vertices, then one point at a time) is
//! handed to the caller (`evaluate`) in order, so the caller may evaluate it in parallel; the
//! optimizer sees the costs in that order, so the search depends on the seed alone, not on the
//! thread count. Random numbers come from a Xoshiro256++ generator seeded with `seed`.
//!
//! Costs are minimised; NaN is taken as `+inf` (use `+inf` or a large penalty for a point that
//! cannot be evaluated).

use std::collections::HashMap;
use std::sync::Mutex;

use argmin::core::{
    CostFunction, Error as ArgminError, Executor, IterState, Problem, Solver, State as _,
};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore as _, SeedableRng as _};

/// Settings of the optimizer (the same for every controller of a tune).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerSettings {
    /// Particles per generation.
    pub particles: usize,
    /// Inertia weight (argmin's default `1 / (2 ln 2)`).
    pub inertia: f64,
    /// Cognitive acceleration (default `1/2 + ln 2`).
    pub cognitive: f64,
    /// Social acceleration (default `1/2 + ln 2`).
    pub social: f64,
    /// Share of the budget for the Nelder–Mead polish after the swarm, in `[0, 1)`.
    pub polish: f64,
}

impl Default for OptimizerSettings {
    /// 20 particles, SPSO 2011's weights, 60 % of the budget for the polish.
    fn default() -> Self {
        Self {
            particles: 20,
            inertia: 1.0 / (2.0 * 2f64.ln()),
            cognitive: 0.5 + 2f64.ln(),
            social: 0.5 + 2f64.ln(),
            polish: 0.6,
        }
    }
}

/// Why the optimizer could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OptimizeError<E: std::error::Error + 'static> {
    /// The budget cannot hold one generation.
    #[error("the budget ({budget}) must be at least the number of particles ({particles})")]
    Budget {
        /// Asked for.
        budget: usize,
        /// Particles per generation.
        particles: usize,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Settings(String),
    /// The evaluation failed (e.g. a journal that cannot be written).
    #[error(transparent)]
    Evaluate(E),
    /// argmin reported an error.
    #[error("the optimizer failed: {0}")]
    Solver(String),
}

/// The number of swarm generations after the initial one for `swarm` evaluations.
#[must_use]
pub fn generations(swarm: usize, particles: usize) -> usize {
    swarm.saturating_sub(particles).div_ceil(particles.max(1))
}

/// How `budget` evaluations in `dim` dimensions are split: `(swarm, polish)`.
#[must_use]
pub fn split(budget: usize, dim: usize, settings: &OptimizerSettings) -> (usize, usize) {
    let polish = (settings.polish * budget as f64).round() as usize;
    let swarm = budget
        .saturating_sub(polish)
        .max(settings.particles.min(budget));
    let polish = budget - swarm;
    if polish < dim + 1 {
        (budget, 0)
    } else {
        (swarm, polish)
    }
}

/// The caller's evaluation of one batch: `(first index, batch number, points) -> costs`.
pub type Evaluate<'a, E> = &'a mut dyn FnMut(usize, usize, &[Vec<f64>]) -> Result<Vec<f64>, E>;

/// Everything evaluated so far, and the budget of the current phase.
struct Ledger<'a, E> {
    limit: usize,
    used: usize,
    batch: usize,
    evaluate: Evaluate<'a, E>,
    error: Option<E>,
    best: Option<(f64, Vec<f64>)>,
    seen: HashMap<Vec<u64>, f64>,
}

impl<E> Ledger<'_, E> {
    /// Evaluates the first `min(len, limit - used)` points; returns their costs (NaN as inf).
    fn run(&mut self, xs: &[Vec<f64>]) -> Result<Vec<f64>, ArgminError> {
        let take = xs.len().min(self.limit - self.used);
        if take == 0 {
            return Ok(Vec::new());
        }
        let mut costs = match (self.evaluate)(self.used, self.batch, &xs[..take]) {
            Ok(c) => c,
            Err(e) => {
                self.error = Some(e);
                return Err(ArgminError::msg("evaluation failed"));
            }
        };
        assert_eq!(costs.len(), take, "one cost per point");
        self.used += take;
        self.batch += 1;
        for (x, c) in xs.iter().zip(&mut costs) {
            if c.is_nan() {
                *c = f64::INFINITY;
            }
            if self.best.as_ref().is_none_or(|(b, _)| *c < *b) {
                self.best = Some((*c, x.clone()));
            }
            self.seen.insert(bits(x), *c);
        }
        Ok(costs)
    }
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The swarm's view: a generation at a time, `+inf` beyond the phase's budget.
struct Swarm<'l, 'a, E>(&'l Mutex<Ledger<'a, E>>);

impl<E> CostFunction for Swarm<'_, '_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.bulk(std::slice::from_ref(p))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        let xs: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        self.bulk(&xs)
    }
}

impl<E> Swarm<'_, '_, E> {
    fn bulk(&self, xs: &[Vec<f64>]) -> Result<Vec<f64>, ArgminError> {
        let mut costs = self.0.lock().expect("not poisoned").run(xs)?;
        costs.resize(xs.len(), f64::INFINITY);
        Ok(costs)
    }
}

/// The simplex's view: one point at a time, clamped into the cube, repeats not evaluated, an
/// error once the budget is spent.
struct Simplex<'l, 'a, E>(&'l Mutex<Ledger<'a, E>>);

impl<E> CostFunction for Simplex<'_, '_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        let y: Vec<f64> = x.iter().map(|v| fold(*v)).collect();
        let mut l = self.0.lock().expect("not poisoned");
        let c = match l.seen.get(&bits(&y)) {
            Some(c) => *c,
            None if l.used == l.limit => return Err(ArgminError::msg("budget spent")),
            None => l.run(std::slice::from_ref(&y))?[0],
        };
        Ok(c)
    }
}

/// `x` folded into `[0, 1]` by mirroring at the faces.
fn fold(x: f64) -> f64 {
    let t = x.rem_euclid(2.0);
    if t > 1.0 { 2.0 - t } else { t }
}

/// Uniform in `[0, 1)`.
fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Minimises over `[0, 1]^dim` with exactly `budget` evaluations.
///
/// `evaluate(first, batch, points)` returns one cost per point; `first` is the index of the
/// first point among all evaluations (0-based), `batch` the batch number (0 for the initial
/// swarm). The best point is for the caller to pick from what it was given.
///
/// # Errors
/// [`OptimizeError`]: a budget below one generation, settings out of range, or the caller's
/// error.
pub fn minimize<E: std::error::Error + 'static>(
    dim: usize,
    budget: usize,
    settings: &OptimizerSettings,
    seed: u64,
    evaluate: Evaluate<'_, E>,
) -> Result<(), OptimizeError<E>> {
    let p = settings.particles;
    if budget < p || p == 0 {
        return Err(OptimizeError::Budget {
            budget,
            particles: p,
        });
    }
    if !(0.0..1.0).contains(&settings.polish) {
        return Err(OptimizeError::Settings(format!(
            "the polish share {} must lie in [0, 1)",
            settings.polish
        )));
    }
    let (swarm, _) = split(budget, dim, settings);
    let ledger = Mutex::new(Ledger {
        limit: swarm,
        used: 0,
        batch: 0,
        evaluate,
        error: None,
        best: None,
        seen: HashMap::new(),
    });
    let fail = |ledger: &Mutex<Ledger<'_, E>>, e: ArgminError| match ledger
        .lock()
        .expect("not poisoned")
        .error
        .take()
    {
        Some(e) => OptimizeError::Evaluate(e),
        None => OptimizeError::Solver(e.to_string()),
    };
    let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    // The polish draws from the same stream 2^128 draws on: independent of the swarm's.
    let mut polish_rng = rng.clone();
    polish_rng.jump();
    let solver = ParticleSwarm::new((vec![0.0; dim], vec![1.0; dim]), p)
        .with_inertia_factor(settings.inertia)
        .and_then(|s| s.with_cognitive_factor(settings.cognitive))
        .and_then(|s| s.with_social_factor(settings.social))
        .map_err(|e| OptimizeError::Settings(e.to_string()))?
        .with_rng_generator(rng);
    Executor::new(Swarm(&ledger), solver)
        .configure(|state| state.max_iters(generations(swarm, p) as u64))
        .timer(false)
        .run()
        .map_err(|e| fail(&ledger, e))?;
    debug_assert_eq!(ledger.lock().expect("not poisoned").used, swarm);
    ledger.lock().expect("not poisoned").limit = budget;
    polish(&ledger, dim, &mut polish_rng).map_err(|e| fail(&ledger, e))?;
    debug_assert_eq!(ledger.lock().expect("not poisoned").used, budget);
    Ok(())
}

/// Nelder–Mead from the best point until the ledger's budget is spent (see the module doc).
fn polish<E>(
    ledger: &Mutex<Ledger<'_, E>>,
    dim: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<(), ArgminError> {
    let best = || {
        let l = ledger.lock().expect("not poisoned");
        l.best.clone().expect("the swarm evaluated its start")
    };
    let spent = || {
        let l = ledger.lock().expect("not poisoned");
        l.used == l.limit
    };
    let window = 4 * (dim + 1);
    let mut h = 0.1;
    while !spent() {
        let (f0, x0) = best();
        let mut simplex = vec![x0.clone()];
        // Edges of random length in [h/2, h] (towards the inside of the cube): a restart
        // around the same point never repeats a simplex, so every round evaluates new points.
        for d in 0..dim {
            let mut x = x0.clone();
            let step = h * (0.5 + 0.5 * uniform(rng));
            x[d] = if x0[d] + step <= 1.0 {
                x0[d] + step
            } else {
                x0[d] - step
            };
            simplex.push(x);
        }
        let fresh: Vec<Vec<f64>> = {
            let l = ledger.lock().expect("not poisoned");
            simplex
                .iter()
                .filter(|x| !l.seen.contains_key(&bits(x)))
                .cloned()
                .collect()
        };
        ledger.lock().expect("not poisoned").run(&fresh)?;
        if spent() {
            return Ok(());
        }
        let tolerance = 1e-9 * f0.abs().max(f64::MIN_POSITIVE);
        let mut nm = NelderMead::new(simplex).with_sd_tolerance(tolerance)?;
        let mut problem = Problem::new(Simplex(ledger));
        let (mut state, _) = nm.init(&mut problem, IterState::new())?;
        // Restart when the best has not improved by 1e-3 (relative) for `window` iterations:
        // a simplex that has flattened, or that only revisits points it has seen, makes no
        // progress long before its costs agree.
        let (mut mark, mut since) = (best().0, 0);
        while !Solver::<Simplex<'_, '_, E>, _>::terminate(&mut nm, &state).terminated()
            && since < window
        {
            state = match nm.next_iter(&mut problem, state) {
                Ok((s, _)) => s,
                Err(e) => {
                    let l = ledger.lock().expect("not poisoned");
                    return if l.error.is_none() && l.used == l.limit {
                        Ok(())
                    } else {
                        Err(e)
                    };
                }
            };
            let b = best().0;
            if b < mark - 1e-3 * mark.abs() {
                (mark, since) = (b, 0);
            } else {
                since += 1;
            }
            state.increment_iter();
        }
        // A round that improved nothing restarts smaller.
        if best().0 >= f0 {
            h = (h / 2.0).max(1e-6);
        }
    }
    Ok(())
}
