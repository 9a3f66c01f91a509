//! Long computations that Ctrl-C interrupts, even in the middle of one run.
//!
//! Python runs its signal handlers on the main thread between bytecodes: while Rust code runs
//! with the GIL released, a SIGINT only marks the signal as pending. [`interruptible`] runs
//! the work on a worker thread and lets the calling thread wait for it with the GIL released,
//! looking at Python's pending signals every [`POLL`] (`PyErr_CheckSignals`). When a handler
//! raises (`KeyboardInterrupt` for Ctrl-C), the work's cancellation flag is set, the worker
//! stops at its next look at the flag (every 1024 control periods of a run, see
//! `fuzzytrack::sim::Simulation::run_until`), what it computed is dropped, and the exception
//! is raised: nothing partial reaches Python.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread looks at Python's pending signals.
pub const POLL: Duration = Duration::from_millis(20);

/// Set when the worker has finished (returned or panicked), with a wake-up for the waiter.
struct Done {
    done: Mutex<bool>,
    wake: Condvar,
}

impl Done {
    /// Whether the work has finished, after waiting at most `timeout` for it.
    fn wait(&self, timeout: Duration) -> bool {
        let guard = self.done.lock().unwrap_or_else(PoisonError::into_inner);
        let (guard, _) = self
            .wake
            .wait_timeout_while(guard, timeout, |done| !*done)
            .unwrap_or_else(PoisonError::into_inner);
        *guard
    }
}

/// Marks the work finished when dropped, also when it unwinds.
struct MarkDone<'a>(&'a Done);

impl Drop for MarkDone<'_> {
    fn drop(&mut self) {
        *self.0.done.lock().unwrap_or_else(PoisonError::into_inner) = true;
        self.0.wake.notify_all();
    }
}

/// Runs `work(cancel)` with the GIL released, on a worker thread, and returns its result; a
/// Python signal handler that raises meanwhile (Ctrl-C) sets `cancel`, waits for the worker
/// to stop and raises its exception instead. `work` may take the GIL (a progress callback).
/// A panic in `work` is resumed on the calling thread (PyO3 turns it into an exception).
///
/// # Errors
/// The exception of the signal handler (`KeyboardInterrupt`).
pub fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&AtomicBool) -> T + Send,
{
    let cancel = AtomicBool::new(false);
    let done = Done {
        done: Mutex::new(false),
        wake: Condvar::new(),
    };
    std::thread::scope(|scope| {
        let (cancel, done) = (&cancel, &done);
        let worker = scope.spawn(move || {
            let _mark = MarkDone(done);
            work(cancel)
        });
        let interrupted = loop {
            if py.detach(|| done.wait(POLL)) {
                break None;
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                break Some(e);
            }
        };
        // With the GIL released: the worker may be waiting for it (a progress callback).
        let result = py.detach(|| worker.join());
        match (interrupted, result) {
            (Some(e), _) => Err(e),
            (None, Ok(value)) => Ok(value),
            (None, Err(panic)) => std::panic::resume_unwind(panic),
        }
    })
}
