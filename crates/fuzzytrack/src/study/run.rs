//! Running trials in parallel on a rayon pool, results handed to the caller as they finish.
//!
//! The trials are taken four at a time, in the order given: each worker builds the group's
//! scenarios (one TOML table and one validated `Scenario` per trial), one `Simulation` for
//! each, and runs every controller on them in turn, the four trials in lockstep with their
//! twins integrated in SIMD lanes ([`super::lockstep`]); the simulation loop itself allocates
//! nothing. Results arrive in completion order on the calling thread, which alone writes
//! files: what a trial produces does not depend on the thread that ran it, on the trials it
//! ran beside, or on its lane (each lane is the trial's own arithmetic, to the bit), so results
//! are the same for any thread count and any shard.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use rayon::prelude::*;

use super::lockstep::LANES;
use super::{Study, StudyError, TrialResult};

/// The thread count to use: `jobs`, else `SLURM_CPUS_PER_TASK` when set to a positive
/// number, else the machine's parallelism.
#[must_use]
pub fn default_threads(jobs: Option<usize>) -> usize {
    if let Some(j) = jobs {
        return j.max(1);
    }
    if let Some(n) = std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|n| *n > 0)
    {
        return n;
    }
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// Why a parallel run stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExecuteError<E: std::error::Error + 'static> {
    /// A trial could not be built.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The caller's sink failed (e.g. writing the journal).
    #[error(transparent)]
    Sink(E),
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Pool {
        /// Threads asked for.
        threads: usize,
        /// Why.
        message: String,
    },
}

/// Checks that every trial in `trials` builds a valid scenario, in parallel, before any
/// runs: the first invalid trial (lowest number) is returned.
///
/// # Errors
/// [`StudyError::InvalidTrial`] naming the trial, its draws and the rule.
pub fn validate(study: &Study, trials: &[usize], threads: usize) -> Result<(), StudyError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| StudyError::Spec {
            key: "--jobs".into(),
            message: e.to_string(),
        })?;
    let errors: Vec<(usize, StudyError)> = pool.install(|| {
        trials
            .par_iter()
            .filter_map(|&k| study.trial_scenario(k).err().map(|e| (k, e)))
            .collect()
    });
    match errors.into_iter().min_by_key(|e| e.0) {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}

/// Runs `trials` on `threads` threads and calls `sink` on the calling thread with each
/// result as it finishes (completion order). Stops early, with the sink's error, when the
/// sink fails; trials in flight then finish but are not handed over.
///
/// # Errors
/// [`ExecuteError`].
pub fn execute<E, F>(
    study: &Study,
    trials: &[usize],
    threads: usize,
    sink: F,
) -> Result<(), ExecuteError<E>>
where
    E: std::error::Error + Send + 'static,
    F: FnMut(TrialResult) -> Result<(), E>,
{
    execute_with(study, trials, threads, None, sink)
}

/// [`execute`], cancelled when `cancel` is set (from another thread, or by the sink): no
/// trial starts after it, the trials in flight stop within
/// [`CANCEL_POLL_PERIODS`](crate::sim::CANCEL_POLL_PERIODS) control periods and are dropped
/// (trials that had finished are still handed over), and it returns `Ok`. Results of trials
/// that ran to their end are those of [`execute`], to the bit.
///
/// # Errors
/// [`ExecuteError`].
pub fn execute_until<E, F>(
    study: &Study,
    trials: &[usize],
    threads: usize,
    cancel: &AtomicBool,
    sink: F,
) -> Result<(), ExecuteError<E>>
where
    E: std::error::Error + Send + 'static,
    F: FnMut(TrialResult) -> Result<(), E>,
{
    execute_with(study, trials, threads, Some(cancel), sink)
}

fn execute_with<E, F>(
    study: &Study,
    trials: &[usize],
    threads: usize,
    cancel: Option<&AtomicBool>,
    mut sink: F,
) -> Result<(), ExecuteError<E>>
where
    E: std::error::Error + Send + 'static,
    F: FnMut(TrialResult) -> Result<(), E>,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExecuteError::Pool {
            threads,
            message: e.to_string(),
        })?;
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<Result<TrialResult, StudyError>>();
    std::thread::scope(|scope| {
        let stop = &stop;
        let worker = scope.spawn(move || {
            pool.install(|| {
                trials.par_chunks(LANES).for_each_with(tx, |tx, group| {
                    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
                    if stop.load(Ordering::Relaxed) || cancelled() {
                        return;
                    }
                    match study.run_group(group, cancel) {
                        Ok(Some(results)) => {
                            for r in results {
                                let _ = tx.send(Ok(r));
                            }
                        }
                        Ok(None) => {}
                        Err(e) => {
                            stop.store(true, Ordering::Relaxed);
                            let _ = tx.send(Err(e));
                        }
                    }
                });
            });
        });
        let mut result = Ok(());
        for r in rx {
            if result.is_err() {
                continue;
            }
            match r {
                Ok(t) => {
                    if let Err(e) = sink(t) {
                        stop.store(true, Ordering::Relaxed);
                        result = Err(ExecuteError::Sink(e));
                    }
                }
                Err(e) => {
                    stop.store(true, Ordering::Relaxed);
                    result = Err(ExecuteError::Study(e));
                }
            }
        }
        worker.join().expect("a trial panicked");
        result
    })
}
