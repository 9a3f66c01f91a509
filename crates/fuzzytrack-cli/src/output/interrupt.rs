//! Ctrl-C and termination: the temporary folders being written are removed, then the process
//! dies of the signal it received (exit status 128 + signal number in a shell: 130 for
//! SIGINT, 143 for SIGTERM, 129 for SIGHUP), as a program without a handler would.
//!
//! Every write into a temporary folder holds [`guard`] while it runs, and the handler holds
//! it while it removes the folders and until the process ends: no file is written into a
//! folder after it was removed.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Mutex, MutexGuard, Once};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

static ACTIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static ENDING: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();
static DEFER: AtomicBool = AtomicBool::new(false);

/// The first SIGINT or SIGTERM received while [`defer`] is on (0: none). A real-time run
/// (`fuzzytrack control`) polls it every period, sends the safe command, writes its log and
/// results and ends itself; a second signal ends the process as below.
pub static DEFERRED: AtomicI32 = AtomicI32::new(0);

/// From now on the first SIGINT or SIGTERM only sets [`DEFERRED`] (SIGHUP still ends the
/// process at once).
pub fn defer() {
    install();
    DEFER.store(true, Ordering::SeqCst);
}

/// The lock every writer of a temporary folder holds.
pub struct Guard(#[allow(dead_code)] MutexGuard<'static, Vec<PathBuf>>);

/// Takes the writers' lock; `None` when the process is ending on a signal (write nothing).
pub fn guard() -> Option<Guard> {
    let g = ACTIVE
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if ENDING.load(Ordering::SeqCst) {
        None
    } else {
        Some(Guard(g))
    }
}

/// Registers a temporary folder to remove on a signal (installs the handler the first time).
pub fn register(path: &Path) {
    install();
    ACTIVE
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .push(path.to_path_buf());
}

/// Forgets a temporary folder (renamed into place, or removed). Call while holding no guard.
pub fn forget(path: &Path) {
    forget_locked(
        &mut ACTIVE
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
        path,
    );
}

/// [`forget`] with the lock already held through `g`.
pub fn forget_in(g: &mut Guard, path: &Path) {
    forget_locked(&mut g.0, path);
}

fn forget_locked(v: &mut Vec<PathBuf>, path: &Path) {
    v.retain(|p| p != path);
}

fn install() {
    INSTALL.call_once(|| {
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        std::thread::Builder::new()
            .name("fuzzytrack-signals".into())
            .spawn(move || {
                for sig in signals.forever() {
                    if sig != SIGHUP
                        && DEFER.load(Ordering::SeqCst)
                        && DEFERRED
                            .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
                            .is_ok()
                    {
                        continue;
                    }
                    ENDING.store(true, Ordering::SeqCst);
                    let active = ACTIVE
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    for p in active.iter() {
                        remove_all(p);
                    }
                    // Dies of the signal, holding the lock: nothing is written any more.
                    let _ = signal_hook::low_level::emulate_default_handler(sig);
                    std::process::exit(128 + sig);
                }
            })
            .ok();
    });
}

/// Removes a folder, retrying while a writer that did not hold the lock adds files to it.
fn remove_all(p: &Path) {
    for _ in 0..5 {
        match std::fs::remove_dir_all(p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => continue,
            _ => return,
        }
    }
}
