//! The exceptions: `fuzzytrack.Error` (a `ValueError`) and one subclass per kind of bad
//! input. Messages are the command line's.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    fuzzytrack,
    Error,
    PyValueError,
    "Base of every fuzzytrack error; a ValueError."
);
create_exception!(
    fuzzytrack,
    ScenarioError,
    Error,
    "A scenario file or text that cannot be loaded: the message names the file, the key path, the value and the rule."
);
create_exception!(
    fuzzytrack,
    FisError,
    Error,
    "A fuzzy rule base that cannot be read or built: the message names the file, the line, the variable or the rule."
);
create_exception!(
    fuzzytrack,
    RobotError,
    Error,
    "A robot that cannot be loaded (URDF, DH table or built-in name)."
);
create_exception!(
    fuzzytrack,
    ParameterError,
    Error,
    "A gain or parameter that breaks a rule: the message names the key, the value and the rule."
);
create_exception!(
    fuzzytrack,
    ShapeError,
    Error,
    "An array of the wrong shape for the robot, controller or rule base."
);
create_exception!(
    fuzzytrack,
    StudyError,
    Error,
    "A robustness study that cannot be set up, run or read."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("FisError", py.get_type::<FisError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    Ok(())
}

/// `e` as a [`ScenarioError`].
pub fn scenario(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// `e` as a [`FisError`].
pub fn fis(e: impl std::fmt::Display) -> PyErr {
    FisError::new_err(e.to_string())
}

/// `e` as a [`RobotError`].
pub fn robot(e: impl std::fmt::Display) -> PyErr {
    RobotError::new_err(e.to_string())
}

/// `e` as a [`ParameterError`].
pub fn param(e: impl std::fmt::Display) -> PyErr {
    ParameterError::new_err(e.to_string())
}

/// A [`ShapeError`].
pub fn shape(message: impl Into<String>) -> PyErr {
    ShapeError::new_err(message.into())
}

/// `e` as a [`StudyError`].
pub fn study(e: impl std::fmt::Display) -> PyErr {
    StudyError::new_err(e.to_string())
}
