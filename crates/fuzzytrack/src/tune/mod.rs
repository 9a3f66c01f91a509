//! Tuning a scenario's controllers with an equal budget: for each controller, a particle
//! swarm over its gains (log scale by default) minimises an objective over the measures of
//! its closed-loop runs, subject to constraints on what a rig can take; with a study, over K
//! of its trials at once (common random numbers), with a mean, quantile or CVaR.
//!
//! ```text
//! for each controller c (same budget B, same swarm settings and seed for all):
//!   box      = its tunable gains (see `spec`), [g/100, 100 g] on a log scale by default
//!   repeat until B evaluations: the swarm proposes a generation of points u in [0, 1]^d,
//!     gains = box(u), each case run once (in parallel), cost as in `evaluate`
//!   result   = the feasible evaluation with the smallest objective (if any)
//! ```
//!
//! Modules: [`measure`] (objective and constraint expressions over `results.json`'s
//! measures), [`spec`] (the `[tune]` section, bounds, the search box), [`evaluate`] (one
//! candidate: runs, statistic, feasibility, cost), [`optimize`] (argmin's particle swarm with
//! an exact budget), [`search`] (one controller's search, resumable by replay), [`journal`]
//! (the folder's files), [`setup`] (from a scenario and options to the problems).

pub mod evaluate;
pub mod journal;
pub mod measure;
pub mod optimize;
pub mod search;
pub mod setup;
pub mod spec;

pub use evaluate::{Evaluation, Problem, Statistic, Status};
pub use optimize::OptimizerSettings;
pub use search::{Record, SearchSettings};
pub use setup::{Cases, TuneOptions};

/// Why a tune cannot be set up or go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TuneError {
    /// A setting is wrong: the key or option and what is wrong.
    #[error("{key}: {message}")]
    Spec {
        /// Key path or command-line option.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The journal cannot be read or written, or belongs to another search.
    #[error("{0}")]
    Journal(String),
    /// The optimizer failed.
    #[error("{0}")]
    Optimizer(String),
}

impl From<spec::SpecError> for TuneError {
    fn from(e: spec::SpecError) -> Self {
        Self::Spec {
            key: e.key,
            message: e.message,
        }
    }
}
