//! A robot named by a user: a URDF file, a DH table, a built-in robot, or `planar2` for the
//! paper's arm in closed form. One function, so that the command line, the C API and the Python
//! package accept the same names and give the same messages.

use std::path::Path;

use nalgebra::Vector3;

use super::{Planar2, Planar2Params, Robot, builtin, dh, urdf};
use crate::error::ParamError;

/// Why a named robot could not be loaded. The messages name the argument.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotLoadError {
    /// Neither a file nor a built-in name.
    #[error("{arg}: no such file, and {source}")]
    NotFound {
        /// The argument.
        arg: String,
        /// The built-in names.
        source: Box<builtin::BuiltinError>,
    },
    /// A file of another kind.
    #[error("{arg}: unknown robot file type (expected .urdf or a DH table in .toml)")]
    UnknownFormat {
        /// The argument.
        arg: String,
    },
    /// A URDF file that does not load.
    #[error(transparent)]
    Urdf(Box<urdf::UrdfError>),
    /// A DH table that does not load.
    #[error(transparent)]
    Dh(Box<dh::DhError>),
    /// A gravity the closed-form arm cannot have.
    #[error("planar2: --gravity must be 0,-g,0 (the closed form's plane is x-y, gravity along -y)")]
    PlanarGravity,
    /// A parameter (gravity) that breaks a rule.
    #[error(transparent)]
    Param(#[from] ParamError),
}

/// Loads the robot `arg`: `planar2` (the paper's arm in closed form, Table 2), an existing
/// `.urdf`/`.xml` file, a DH table in `.toml`, or a built-in robot
/// ([`builtin::list`]). `gravity` [m/s²] in the base frame replaces the file's.
///
/// # Errors
/// A [`RobotLoadError`] naming `arg`.
pub fn load(arg: &str, gravity: Option<Vector3<f64>>) -> Result<Robot, RobotLoadError> {
    if arg == "planar2" {
        let mut p = Planar2Params::PAPER;
        if let Some(g) = gravity {
            // The closed form is planar: only gravity along -y of its plane is meaningful.
            if g.x != 0.0 || g.z != 0.0 || g.y > 0.0 {
                return Err(RobotLoadError::PlanarGravity);
            }
            p.gravity = -g.y;
        }
        return Ok(Robot::Planar2(Planar2::new(p)?));
    }
    let path = Path::new(arg);
    let chain = if path.exists() {
        match path.extension().and_then(|e| e.to_str()) {
            Some("urdf" | "xml") => {
                urdf::from_file(path).map_err(|e| RobotLoadError::Urdf(Box::new(e)))?
            }
            Some("toml") => dh::from_file(path).map_err(|e| RobotLoadError::Dh(Box::new(e)))?,
            _ => {
                return Err(RobotLoadError::UnknownFormat {
                    arg: arg.to_owned(),
                });
            }
        }
    } else {
        builtin::load(arg).map_err(|source| RobotLoadError::NotFound {
            arg: arg.to_owned(),
            source: Box::new(source),
        })?
    };
    let chain = match gravity {
        Some(g) => chain.with_gravity(g)?,
        None => chain,
    };
    Ok(Robot::from(chain))
}
