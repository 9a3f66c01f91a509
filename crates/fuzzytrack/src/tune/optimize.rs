//! The optimizer: argmin's particle swarm (SPSO 2011, Zambrano-Bigiarini et al. 2013) over the
//! unit cube `[0, 1]^d`, then argmin's Nelder–Mead simplex (Nelder and Mead 1965) polishing the
//! best point, with an exact evaluation budget.
//!
//! ```text
//! budget B = swarm S + polish N     N = round(polish share x B), S = B - N (S >= P particles;
//!                                   N = 0 when N < d + 1, too few for one simplex)
//! swarm:  argmin's: P uniform points, then ceil((S - P) / P) generations; in the last one
//!         only the first S - P (1 + g) particles are evaluated, the others get +inf
//! polish: M simplexes side by side (M = `simplexes`), each of edges in [h/2, h] (h = 0.1 of
//!         the box): the first round of simplex i around the i-th best distinct point of the
//!         swarm (at least h apart in the max norm; the best again if there are fewer),
//!         argmin's Nelder-Mead until its costs agree to 1e-9 relative or it stalls, then
//!         again around the best point so far (its h halved after a round that found
//!         nothing better than its start), until the N evaluations are spent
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
//! **Parallel and deterministic.** Each batch (a swarm generation; in the polish, the new
//! points of every simplex at that step) is handed to the caller (`evaluate`) in order, so
//! the caller may evaluate it in parallel; the optimizer sees the costs in that order, so the
//! search depends on the seed and the settings alone, not on the thread count. argmin's
//! Nelder–Mead asks for one point at a time, so each simplex runs on its own thread and asks
//! a coordinator, which waits until every simplex still running has asked (a new point, or a
//! new simplex when its round ended), evaluates all their new points as one batch in the
//! order of the simplexes (a point asked for twice once), and answers; points already
//! evaluated are answered from a table that changes only while every simplex waits. With M
//! simplexes a polish step costs one batch of up to M points instead of M steps; with M = 1
//! the polish is the serial one. Random numbers come from a Xoshiro256++ generator seeded
//! with `seed`; the simplexes' edges are drawn in the order of the simplexes.
//!
//! Costs are minimised; NaN is taken as `+inf` (use `+inf` or a large penalty for a point that
//! cannot be evaluated).

use std::cell::Cell;
use std::collections::HashMap;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};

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
    /// Simplexes of the polish run side by side (at least 1), one point of each per batch.
    pub simplexes: usize,
}

impl Default for OptimizerSettings {
    /// 20 particles, SPSO 2011's weights, 60 % of the budget for the polish by one simplex.
    fn default() -> Self {
        Self {
            particles: 20,
            inertia: 1.0 / (2.0 * 2f64.ln()),
            cognitive: 0.5 + 2f64.ln(),
            social: 0.5 + 2f64.ln(),
            polish: 0.6,
            simplexes: 1,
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
    /// Every evaluated point's cost by its bits, shared with the simplexes' threads (which
    /// read it only while the ledger is idle, between batches).
    seen: Arc<Mutex<HashMap<Vec<u64>, f64>>>,
    /// Every evaluation in order.
    history: Vec<(f64, Vec<f64>)>,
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
        let mut seen = self.seen.lock().expect("not poisoned");
        for (x, c) in xs.iter().zip(&mut costs) {
            if c.is_nan() {
                *c = f64::INFINITY;
            }
            if self.best.as_ref().is_none_or(|(b, _)| *c < *b) {
                self.best = Some((*c, x.clone()));
            }
            seen.insert(bits(x), *c);
            self.history.push((*c, x.clone()));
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
    if settings.simplexes == 0 {
        return Err(OptimizeError::Settings(
            "the number of simplexes must be at least 1".into(),
        ));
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
        seen: Arc::new(Mutex::new(HashMap::new())),
        history: Vec::with_capacity(budget),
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
    let mut ledger = ledger.into_inner().expect("not poisoned");
    ledger.limit = budget;
    if let Err(e) = polish(&mut ledger, dim, settings.simplexes, &mut polish_rng) {
        return Err(match ledger.error.take() {
            Some(e) => OptimizeError::Evaluate(e),
            None => OptimizeError::Solver(e.to_string()),
        });
    }
    debug_assert_eq!(ledger.used, budget);
    Ok(())
}

/// What a simplex's thread asks the coordinator of the polish.
enum Ask {
    /// A new simplex; the best cost of the round that has just ended (`+inf`: the first).
    Start(f64),
    /// The cost of a point not evaluated before (folded into the cube).
    Eval(Vec<f64>),
    /// argmin failed otherwise than on the spent budget.
    Failed(String),
    /// The thread panicked.
    Gone,
}

/// The coordinator's answer.
enum Answer {
    /// The vertices (every one evaluated) and the round's tolerance on their costs.
    Simplex(Vec<Vec<f64>>, f64),
    /// The cost asked for.
    Cost(f64),
    /// The budget is spent (or the evaluation failed): the thread ends.
    Stop,
}

/// One simplex's view, on its own thread: points already evaluated are answered from the
/// shared table, any other is asked of the coordinator, which answers once every simplex
/// has asked (so the table does not change while any of them reads it).
struct SlotCost<'a> {
    id: usize,
    ask: &'a Sender<(usize, Ask)>,
    answer: &'a Receiver<Answer>,
    seen: &'a Mutex<HashMap<Vec<u64>, f64>>,
    best: &'a Cell<f64>,
    stopped: &'a Cell<bool>,
}

impl SlotCost<'_> {
    fn stop(&self) -> ArgminError {
        self.stopped.set(true);
        ArgminError::msg("budget spent")
    }
}

impl CostFunction for SlotCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        let y: Vec<f64> = x.iter().map(|v| fold(*v)).collect();
        let known = self
            .seen
            .lock()
            .expect("not poisoned")
            .get(&bits(&y))
            .copied();
        let c = match known {
            Some(c) => c,
            None => {
                self.ask
                    .send((self.id, Ask::Eval(y)))
                    .map_err(|_| self.stop())?;
                match self.answer.recv() {
                    Ok(Answer::Cost(c)) => c,
                    _ => return Err(self.stop()),
                }
            }
        };
        if c < self.best.get() {
            self.best.set(c);
        }
        Ok(c)
    }
}

/// A simplex's thread: rounds of argmin's Nelder–Mead on the simplexes the coordinator
/// hands out, until it is told to stop.
fn simplex_thread(
    id: usize,
    dim: usize,
    ask: &Sender<(usize, Ask)>,
    answer: &Receiver<Answer>,
    seen: &Mutex<HashMap<Vec<u64>, f64>>,
) {
    struct Guard<'a>(usize, &'a Sender<(usize, Ask)>);
    impl Drop for Guard<'_> {
        fn drop(&mut self) {
            if std::thread::panicking() {
                let _ = self.1.send((self.0, Ask::Gone));
            }
        }
    }
    let _guard = Guard(id, ask);
    // A round ends when the best has not improved by 1e-3 (relative) for `window`
    // iterations: a simplex that has flattened, or that only revisits points it has seen,
    // makes no progress long before its costs agree.
    let window = 4 * (dim + 1);
    let mut last = f64::INFINITY;
    loop {
        if ask.send((id, Ask::Start(last))).is_err() {
            return;
        }
        let Ok(Answer::Simplex(simplex, tolerance)) = answer.recv() else {
            return;
        };
        let (best, stopped) = (Cell::new(f64::INFINITY), Cell::new(false));
        let cost = SlotCost {
            id,
            ask,
            answer,
            seen,
            best: &best,
            stopped: &stopped,
        };
        let round = || -> Result<(), ArgminError> {
            let mut nm = NelderMead::new(simplex).with_sd_tolerance(tolerance)?;
            let mut problem = Problem::new(cost);
            let (mut state, _) = nm.init(&mut problem, IterState::new())?;
            let (mut mark, mut since) = (best.get(), 0);
            while !Solver::<SlotCost<'_>, _>::terminate(&mut nm, &state).terminated()
                && since < window
            {
                state = nm.next_iter(&mut problem, state)?.0;
                let b = best.get();
                if b < mark - 1e-3 * mark.abs() {
                    (mark, since) = (b, 0);
                } else {
                    since += 1;
                }
                state.increment_iter();
            }
            Ok(())
        };
        match round() {
            Ok(()) => last = best.get(),
            Err(_) if stopped.get() => return,
            Err(e) => {
                let _ = ask.send((id, Ask::Failed(e.to_string())));
                return;
            }
        }
    }
}

/// Up to `m` start points: the best evaluation, then the next best ones at least `radius`
/// (max norm) from every one chosen (the earliest on equal costs).
fn distinct_starts(history: &[(f64, Vec<f64>)], m: usize, radius: f64) -> Vec<(f64, Vec<f64>)> {
    let mut order: Vec<usize> = (0..history.len()).collect();
    order.sort_by(|&a, &b| history[a].0.total_cmp(&history[b].0).then(a.cmp(&b)));
    let mut chosen: Vec<(f64, Vec<f64>)> = Vec::with_capacity(m);
    for i in order {
        let x = &history[i].1;
        let far = chosen.iter().all(|(_, c)| {
            c.iter()
                .zip(x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                >= radius
        });
        if far {
            chosen.push(history[i].clone());
            if chosen.len() == m {
                break;
            }
        }
    }
    chosen
}

/// Where one simplex of the polish stands.
struct Slot {
    /// Edge length of its next simplex.
    h: f64,
    /// Cost of the point its current round started from.
    start_cost: f64,
    /// Whether it has had a round.
    started: bool,
}

/// Nelder–Mead from the best points until the ledger's budget is spent (see the module doc):
/// `m` simplexes on their own threads, one point of each per batch.
fn polish<E>(
    ledger: &mut Ledger<'_, E>,
    dim: usize,
    m: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<(), ArgminError> {
    if ledger.used == ledger.limit {
        return Ok(());
    }
    let starts = distinct_starts(&ledger.history, m, 0.1);
    let seen = Arc::clone(&ledger.seen);
    let (ask, asked) = channel::<(usize, Ask)>();
    std::thread::scope(|scope| {
        let mut answers = Vec::with_capacity(m);
        for id in 0..m {
            let (answer, answered) = channel();
            answers.push(answer);
            let (ask, seen) = (ask.clone(), &seen);
            scope.spawn(move || simplex_thread(id, dim, &ask, &answered, seen));
        }
        drop(ask);
        // Dropping `answers` on return ends every thread still waiting.
        coordinate(ledger, &asked, &answers, &starts, dim, rng)
    })
}

/// The polish's loop: wait for one request of every simplex still running, evaluate the new
/// points of all of them as one batch (in the order of the simplexes, each point once),
/// answer, until the budget is spent.
fn coordinate<E>(
    ledger: &mut Ledger<'_, E>,
    asked: &Receiver<(usize, Ask)>,
    answers: &[Sender<Answer>],
    starts: &[(f64, Vec<f64>)],
    dim: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<(), ArgminError> {
    enum Want {
        Start(Vec<Vec<f64>>, f64),
        Eval(Vec<f64>),
    }
    let m = answers.len();
    let mut slots: Vec<Slot> = (0..m)
        .map(|_| Slot {
            h: 0.1,
            start_cost: f64::INFINITY,
            started: false,
        })
        .collect();
    let mut live = m;
    while live > 0 {
        let mut asks: Vec<Option<Ask>> = (0..m).map(|_| None).collect();
        for _ in 0..live {
            let (id, a) = asked
                .recv()
                .map_err(|_| ArgminError::msg("a simplex's thread ended unexpectedly"))?;
            asks[id] = Some(a);
        }
        let mut wants: Vec<Option<Want>> = (0..m).map(|_| None).collect();
        let mut batch: Vec<Vec<f64>> = Vec::new();
        {
            let seen = ledger.seen.lock().expect("not poisoned");
            let add = |x: &Vec<f64>, batch: &mut Vec<Vec<f64>>| {
                let b = bits(x);
                if !seen.contains_key(&b) && !batch.iter().any(|y| bits(y) == b) {
                    batch.push(x.clone());
                }
            };
            for (id, a) in asks.into_iter().enumerate() {
                match a {
                    None => {}
                    Some(Ask::Failed(e)) => return Err(ArgminError::msg(e)),
                    Some(Ask::Gone) => {
                        return Err(ArgminError::msg("a simplex's thread panicked"));
                    }
                    Some(Ask::Eval(y)) => {
                        add(&y, &mut batch);
                        wants[id] = Some(Want::Eval(y));
                    }
                    Some(Ask::Start(last)) => {
                        let slot = &mut slots[id];
                        // The first round starts from the id-th distinct start, later ones
                        // from the best point so far; a round that improved nothing makes
                        // the simplex's next one half as large.
                        let (f0, x0) = if slot.started {
                            if last >= slot.start_cost {
                                slot.h = (slot.h / 2.0).max(1e-6);
                            }
                            ledger.best.clone().expect("the swarm evaluated its start")
                        } else {
                            starts[id % starts.len()].clone()
                        };
                        slot.started = true;
                        slot.start_cost = f0;
                        let simplex = around(&x0, slot.h, dim, rng);
                        for v in &simplex {
                            add(v, &mut batch);
                        }
                        let tolerance = 1e-9 * f0.abs().max(f64::MIN_POSITIVE);
                        wants[id] = Some(Want::Start(simplex, tolerance));
                    }
                }
            }
        }
        ledger.run(&batch)?;
        let spent = ledger.used == ledger.limit;
        let seen = ledger.seen.lock().expect("not poisoned");
        for (id, w) in wants.into_iter().enumerate() {
            let reply = match w {
                None => continue,
                Some(Want::Start(..)) if spent => Answer::Stop,
                Some(Want::Start(simplex, tolerance)) => Answer::Simplex(simplex, tolerance),
                Some(Want::Eval(y)) => match seen.get(&bits(&y)) {
                    Some(c) => Answer::Cost(*c),
                    None => Answer::Stop,
                },
            };
            if matches!(reply, Answer::Stop) {
                live -= 1;
            }
            // A thread that has ended cannot be stopped again.
            let _ = answers[id].send(reply);
        }
    }
    Ok(())
}

/// A simplex around `x0`: edges of random length in `[h/2, h]` along each axis (towards the
/// inside of the cube), so that a restart around the same point never repeats a simplex and
/// every round evaluates new points.
fn around(x0: &[f64], h: f64, dim: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<Vec<f64>> {
    let mut simplex = vec![x0.to_vec()];
    for d in 0..dim {
        let mut x = x0.to_vec();
        let step = h * (0.5 + 0.5 * uniform(rng));
        x[d] = if x0[d] + step <= 1.0 {
            x0[d] + step
        } else {
            x0[d] - step
        };
        simplex.push(x);
    }
    simplex
}
