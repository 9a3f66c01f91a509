//! `fuzzytrack._fuzzytrack`: the native part of the Python package `fuzzytrack`
//! (`python/fuzzytrack/`, with type stubs). Every class wraps the Rust library; time series
//! are NumPy arrays, time-major (rows are samples, columns joints), `float64`.
//!
//! - [`fis`]: `Fis` (MATLAB `.fis` or TOML rule bases, vectorised evaluation);
//! - [`robot`]: `Robot` (URDF, DH, built-in; rnea, crba, aba, Coriolis, gravity, kinematics);
//! - [`controller`]: `Controller` and its laws `Pd`, `Flc`, `Ctc`, `Smc`, `PdGravity`,
//!   `FuzzyPd`;
//! - [`scenario`]: `Scenario`, `RunResult`, `Comparison` (the CLI's `results.json`, shared
//!   with it through `fuzzytrack::scenario::report`);
//! - [`study`]: robustness studies with a progress callback;
//! - [`errors`]: the exception classes, all subclasses of `fuzzytrack.Error`, itself a
//!   `ValueError`.
//!
//! Long computations release the GIL; runs, comparisons and studies stop on Ctrl-C within
//! a few milliseconds of computing ([`interrupt`]).

use pyo3::prelude::*;

mod arrays;
mod controller;
mod errors;
mod fis;
mod interrupt;
mod robot;
mod robot_dh;
mod scenario;
mod study;

#[pymodule]
fn _fuzzytrack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<fis::PyFis>()?;
    m.add_class::<robot::PyRobot>()?;
    controller::register(m)?;
    scenario::register(m)?;
    study::register(m)?;
    Ok(())
}
