//! The optimizer: argmin's particle swarm (SPSO 2011, Zambrano-Bigiarini et al. 2013) over the
//! unit cube `[0, 1]^d`, with an exact evaluation budget.
//!
//! With `P` particles and a budget `B >= P`, the swarm is initialised (`P` evaluations) and
//! then moves for `ceil((B - P) / P)` generations of `P` evaluations each; in the last
//! generation only the first `B - P (1 + g)` particles are evaluated and the others are given
//! `+inf` (they are not counted and change nothing that is reported). Exactly `B` evaluations
//! are made, whatever the dimension.
//!
//! Each generation is handed to the caller as one batch (`evaluate`), in particle order, so
//! the caller may evaluate it in parallel; the swarm sees the costs in particle order, so the
//! search depends on the seed alone, not on the thread count. The swarm's random numbers come
//! from a Xoshiro256++ generator seeded with `seed`.
//!
//! Costs are minimised; they must not be NaN (use `+inf` or a large penalty for a point that
//! cannot be evaluated).

use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::rand_core::SeedableRng as _;

/// Settings of the swarm (the same for every controller of a tune).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsoSettings {
    /// Particles per generation.
    pub particles: usize,
    /// Inertia weight (argmin's default `1 / (2 ln 2)`).
    pub inertia: f64,
    /// Cognitive acceleration (default `1/2 + ln 2`).
    pub cognitive: f64,
    /// Social acceleration (default `1/2 + ln 2`).
    pub social: f64,
}

impl Default for PsoSettings {
    /// 20 particles and SPSO 2011's weights.
    fn default() -> Self {
        Self {
            particles: 20,
            inertia: 1.0 / (2.0 * 2f64.ln()),
            cognitive: 0.5 + 2f64.ln(),
            social: 0.5 + 2f64.ln(),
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
    /// The evaluation failed (e.g. a journal that cannot be written).
    #[error(transparent)]
    Evaluate(E),
    /// argmin reported an error.
    #[error("the particle swarm failed: {0}")]
    Solver(String),
}

/// The number of generations after the initial one for `budget` evaluations.
#[must_use]
pub fn generations(budget: usize, particles: usize) -> usize {
    budget.saturating_sub(particles).div_ceil(particles.max(1))
}

struct Batched<'a, E> {
    dim: usize,
    budget: usize,
    state: std::sync::Mutex<BatchState<'a, E>>,
    error: &'a std::sync::Mutex<Option<E>>,
}

/// The caller's evaluation of one batch: `(first index, generation, points) -> costs`.
pub type Evaluate<'a, E> = &'a mut dyn FnMut(usize, usize, &[Vec<f64>]) -> Result<Vec<f64>, E>;

struct BatchState<'a, E> {
    used: usize,
    generation: usize,
    evaluate: Evaluate<'a, E>,
}

impl<E> Batched<'_, E> {
    fn batch(&self, xs: Vec<Vec<f64>>) -> Result<Vec<f64>, ArgminError> {
        let mut st = self.state.lock().expect("not poisoned");
        let take = xs.len().min(self.budget - st.used);
        let first = st.used;
        let generation = st.generation;
        let mut costs = match (st.evaluate)(first, generation, &xs[..take]) {
            Ok(c) => c,
            Err(e) => {
                *self.error.lock().expect("not poisoned") = Some(e);
                return Err(ArgminError::msg("evaluation failed"));
            }
        };
        assert_eq!(costs.len(), take, "one cost per point");
        st.used += take;
        st.generation += 1;
        costs.resize(xs.len(), f64::INFINITY);
        for c in &mut costs {
            if c.is_nan() {
                *c = f64::INFINITY;
            }
        }
        Ok(costs)
    }
}

impl<E> CostFunction for Batched<'_, E> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        debug_assert_eq!(p.len(), self.dim);
        Ok(self.batch(vec![p.clone()])?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        self.batch(params.iter().map(|p| p.borrow().clone()).collect())
    }
}

/// Minimises over `[0, 1]^dim` with exactly `budget` evaluations.
///
/// `evaluate(first, generation, points)` returns one cost per point; `first` is the index of
/// the first point among all evaluations (0-based), `generation` the batch number (0 for the
/// initial swarm). The best point is for the caller to pick from what it was given.
///
/// # Errors
/// [`OptimizeError`]: a budget below one generation, or the caller's error.
pub fn minimize<E: std::error::Error + 'static>(
    dim: usize,
    budget: usize,
    settings: &PsoSettings,
    seed: u64,
    evaluate: Evaluate<'_, E>,
) -> Result<(), OptimizeError<E>> {
    if budget < settings.particles || settings.particles == 0 {
        return Err(OptimizeError::Budget {
            budget,
            particles: settings.particles,
        });
    }
    let error = std::sync::Mutex::new(None);
    let problem = Batched {
        dim,
        budget,
        state: std::sync::Mutex::new(BatchState {
            used: 0,
            generation: 0,
            evaluate,
        }),
        error: &error,
    };
    let solver = ParticleSwarm::new((vec![0.0; dim], vec![1.0; dim]), settings.particles)
        .with_inertia_factor(settings.inertia)
        .and_then(|s| s.with_cognitive_factor(settings.cognitive))
        .and_then(|s| s.with_social_factor(settings.social))
        .map_err(|e| OptimizeError::Solver(e.to_string()))?
        .with_rng_generator(rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed));
    let iters = generations(budget, settings.particles) as u64;
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(iters))
        .timer(false)
        .run();
    if let Some(e) = error.lock().expect("not poisoned").take() {
        return Err(OptimizeError::Evaluate(e));
    }
    let r = result.map_err(|e| OptimizeError::Solver(e.to_string()))?;
    let used = r
        .problem
        .problem
        .map(|p| p.state.into_inner().expect("not poisoned").used);
    debug_assert_eq!(used, Some(budget));
    Ok(())
}
