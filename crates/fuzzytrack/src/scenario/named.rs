//! Scenarios and controllers named by a user: a file or a built-in name, a controller by its
//! name. One implementation for the command line, the C API and the Python package, so that
//! they accept the same names and give the same messages.

use std::path::Path;

use super::{BUILTIN, NamedController, Scenario, ScenarioError};

/// Why a named scenario or controller could not be found.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LookupError {
    /// The file exists but is not a valid scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Neither a file nor a built-in scenario.
    #[error("{arg}: no such file, and not a built-in scenario (built-in: {builtin})")]
    NoScenario {
        /// The argument.
        arg: String,
        /// The built-in names, comma-separated.
        builtin: String,
    },
    /// The scenario has no controller of that name.
    #[error("{origin}: no controller called {name} (it has: {known})")]
    NoController {
        /// The scenario's origin.
        origin: String,
        /// The name asked for.
        name: String,
        /// The controllers it has, comma-separated.
        known: String,
    },
}

/// Loads `arg`: an existing scenario file, else a built-in scenario ([`BUILTIN`]).
///
/// # Errors
/// [`LookupError::Scenario`] for an invalid file, [`LookupError::NoScenario`] for a name that
/// is neither.
pub fn load_named(arg: &str) -> Result<Scenario, LookupError> {
    let path = Path::new(arg);
    if path.exists() {
        return Ok(Scenario::load(path)?);
    }
    Scenario::builtin(arg).ok_or_else(|| LookupError::NoScenario {
        arg: arg.to_owned(),
        builtin: BUILTIN
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", "),
    })
}

impl Scenario {
    /// The controller called `name` (case-insensitive), or an error listing the ones there are.
    ///
    /// # Errors
    /// [`LookupError::NoController`].
    pub fn find_controller(&self, name: &str) -> Result<&NamedController, LookupError> {
        self.controller(name)
            .ok_or_else(|| LookupError::NoController {
                origin: self.origin.clone(),
                name: name.to_owned(),
                known: self
                    .controllers
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}
