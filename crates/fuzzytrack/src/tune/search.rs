//! One controller's search: the swarm of [`super::optimize`] over the problem of
//! [`super::evaluate`], each generation evaluated in parallel, every evaluation recorded.
//!
//! **Resume by replay.** The swarm depends on its seed and on the costs it is given, nothing
//! else. Evaluations already journaled are handed to [`search`] as `known`; the swarm is
//! started again from its seed and, point by point, a known evaluation whose unit coordinates
//! are bit-identical is reused instead of run. The swarm therefore retraces its path exactly
//! and continues where it stopped: a resumed search equals an uninterrupted one, evaluation
//! for evaluation. A known evaluation at the same index with other coordinates means the
//! journal belongs to another search, and is an error.

use std::collections::BTreeMap;

pub use rayon::ThreadPool;

use super::TuneError;
use super::evaluate::{Evaluation, Problem, Status};
use super::optimize::{self, OptimizerSettings};

/// One evaluation of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// 0-based index among the controller's evaluations.
    pub index: usize,
    /// Generation (0: the initial swarm).
    pub generation: usize,
    /// Unit coordinates in the search box.
    pub unit: Vec<f64>,
    /// The gains.
    pub values: Vec<f64>,
    /// The scores.
    pub eval: Evaluation,
}

/// The settings of a search (the same for every controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// Evaluations per controller (a robust evaluation runs every case).
    pub budget: usize,
    /// The swarm.
    pub optimizer: OptimizerSettings,
    /// The swarm's seed.
    pub seed: u64,
}

/// Runs the search; `sink` receives each generation's new records (in index order) as soon
/// as they are evaluated, e.g. to journal them. Returns every record in index order.
///
/// # Errors
/// [`TuneError`]: a budget below one generation, a journal that does not match, or the
/// sink's error.
pub fn search(
    problem: &Problem,
    settings: &SearchSettings,
    pool: &rayon::ThreadPool,
    known: &BTreeMap<usize, Record>,
    sink: &mut dyn FnMut(&[Record]) -> Result<(), TuneError>,
) -> Result<Vec<Record>, TuneError> {
    let mut all: Vec<Record> = Vec::with_capacity(settings.budget);
    let mut evaluate =
        |first: usize, generation: usize, points: &[Vec<f64>]| -> Result<Vec<f64>, TuneError> {
            let mut fresh: Vec<(usize, Vec<f64>)> = Vec::new();
            let mut batch: Vec<Option<Record>> = Vec::with_capacity(points.len());
            for (i, u) in points.iter().enumerate() {
                let index = first + i;
                match known.get(&index) {
                    Some(r) if bits(&r.unit) == bits(u) => batch.push(Some(r.clone())),
                    Some(_) => {
                        return Err(TuneError::Journal(format!(
                            "{}: evaluation {index} in the journal was made at other gains than \
                             this search asks for; the journal belongs to another search",
                            problem.name
                        )));
                    }
                    None => {
                        fresh.push((i, u.clone()));
                        batch.push(None);
                    }
                }
            }
            let values: Vec<Vec<f64>> = fresh.iter().map(|(_, u)| problem.values(u)).collect();
            let evals = problem.evaluate_many(&values, pool);
            let mut new = Vec::with_capacity(fresh.len());
            for (((i, u), v), e) in fresh.into_iter().zip(values).zip(evals) {
                let r = Record {
                    index: first + i,
                    generation,
                    unit: u,
                    values: v,
                    eval: e,
                };
                batch[i] = Some(r.clone());
                new.push(r);
            }
            if !new.is_empty() {
                sink(&new)?;
            }
            let costs = batch
                .iter()
                .map(|r| r.as_ref().expect("filled").eval.cost)
                .collect();
            all.extend(batch.into_iter().map(|r| r.expect("filled")));
            Ok(costs)
        };
    optimize::minimize(
        problem.params.len(),
        settings.budget,
        &settings.optimizer,
        settings.seed,
        &mut evaluate,
    )
    .map_err(|e| match e {
        optimize::OptimizeError::Evaluate(e) => e,
        optimize::OptimizeError::Budget { budget, particles } => TuneError::Spec {
            key: "--budget".into(),
            message: format!(
                "{budget}: must be at least the number of particles ({particles}, --particles)"
            ),
        },
        other => TuneError::Optimizer(other.to_string()),
    })?;
    Ok(all)
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// The best record: the smallest cost (a feasible one if there is any), the earliest on ties.
#[must_use]
pub fn best(records: &[Record]) -> Option<&Record> {
    records.iter().min_by(|a, b| {
        a.eval
            .cost
            .total_cmp(&b.eval.cost)
            .then(a.index.cmp(&b.index))
    })
}

/// The best feasible objective after each evaluation (NaN until the first feasible one).
#[must_use]
pub fn best_so_far(records: &[Record]) -> Vec<f64> {
    let mut best = f64::NAN;
    records
        .iter()
        .map(|r| {
            if r.eval.status == Status::Feasible && (best.is_nan() || r.eval.objective < best) {
                best = r.eval.objective;
            }
            best
        })
        .collect()
}

/// A pool of `threads` threads for [`search`].
///
/// # Errors
/// [`TuneError::Spec`] on `--jobs` when the threads cannot be started.
pub fn pool(threads: usize) -> Result<ThreadPool, TuneError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| TuneError::Spec {
            key: "--jobs".into(),
            message: format!("cannot start {threads} threads: {e}"),
        })
}
