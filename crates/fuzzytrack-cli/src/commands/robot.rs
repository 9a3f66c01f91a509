//! `fuzzytrack robots` and `fuzzytrack dynamics`: the built-in robots, and the dynamics of any
//! robot at one state.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::anyhow;
use fuzzytrack::model::{Dynamics, Robot, builtin};
use nalgebra::{DMatrix, Vector3};
use serde::Serialize;

use crate::{CliError, term};

/// `fuzzytrack dynamics` options.
#[derive(clap::Args)]
pub struct DynamicsArgs {
    /// A URDF file, a DH table (.toml), a built-in robot (`fuzzytrack robots`), or `planar2`
    /// for the paper's arm in closed form.
    pub robot: String,
    /// Joint positions, comma-separated, in the chain's joint order [rad, or m for prismatic
    /// joints].
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities [rad/s or m/s] (default: zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Joint accelerations: prints the torques `tau` of inverse dynamics.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "tau")]
    pub qdd: Option<String>,
    /// Joint torques [N m or N]: prints the accelerations `qdd` of forward dynamics.
    #[arg(long, allow_hyphen_values = true)]
    pub tau: Option<String>,
    /// Gravity in the base frame, `gx,gy,gz` [m/s²] (default: the robot file's, else
    /// (0, 0, -9.81)).
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Print JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(anyhow!("{e}"))
}

/// Lists the built-in robots.
pub fn robots() -> Result<ExitCode, CliError> {
    let mut s = format!(
        "{:<18} {:>6}  {:<30} description\n",
        "name", "joints", "file"
    );
    s += &format!(
        "{:<18} {:>6}  {:<30} the paper's arm in closed form (Table 2)\n",
        "planar2", 2, "-"
    );
    for b in builtin::list() {
        let dof = builtin::load(b.name).map_or(0, |c| c.dof());
        let _ = writeln!(
            s,
            "{:<18} {:>6}  {:<30} {}",
            b.name,
            dof,
            format!("robots/{}", b.file),
            b.summary
        );
    }
    term::print_stdout(&s).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

/// Loads a robot named on the command line, with an optional gravity override.
pub fn load_robot(arg: &str, gravity: Option<Vector3<f64>>) -> Result<Robot, CliError> {
    fuzzytrack::model::load(arg, gravity).map_err(bad)
}

/// Parses `a,b,c` into `n` finite numbers.
fn values(option: &str, text: &str, n: usize) -> Result<Vec<f64>, CliError> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("--{option}: {:?} is not a finite number", s.trim())))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != n {
        return Err(bad(format!(
            "--{option}: {} values given, the robot has {n} joints",
            v.len()
        )));
    }
    Ok(v)
}

#[derive(Serialize)]
struct DynamicsJson {
    robot: String,
    joints: Vec<String>,
    q: Vec<f64>,
    qd: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    coriolis_matrix: Vec<Vec<f64>>,
    gravity: Vec<f64>,
    bias: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    qdd: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau: Option<Vec<f64>>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// Prints the dynamics of a robot at one state.
pub fn dynamics(a: &DynamicsArgs) -> Result<ExitCode, CliError> {
    let gravity = a
        .gravity
        .as_deref()
        .map(|g| values("gravity", g, 3).map(|v| Vector3::new(v[0], v[1], v[2])))
        .transpose()?;
    let robot = load_robot(&a.robot, gravity)?;
    let n = robot.dof();
    let q = values("q", &a.q, n)?;
    let qd = match &a.qd {
        Some(t) => values("qd", t, n)?,
        None => vec![0.0; n],
    };
    let mut data = robot.make_data();
    let (mut mass, mut coriolis) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut g, mut bias) = (vec![0.0; n], vec![0.0; n]);
    robot.mass_matrix(&mut data, &q, &mut mass);
    robot.coriolis_matrix(&mut data, &q, &qd, &mut coriolis);
    robot.gravity(&mut data, &q, &mut g);
    robot.bias(&mut data, &q, &qd, &mut bias);
    let (mut qdd_out, mut tau_out) = (None, None);
    if let Some(t) = &a.qdd {
        let qdd = values("qdd", t, n)?;
        let mut tau = vec![0.0; n];
        robot.inverse_dynamics(&mut data, &q, &qd, &qdd, &mut tau);
        tau_out = Some(tau);
    }
    if let Some(t) = &a.tau {
        let tau = values("tau", t, n)?;
        let mut qdd = vec![0.0; n];
        robot
            .forward_dynamics(&mut data, &q, &qd, &tau, &mut qdd)
            .map_err(|e| CliError::Failed(anyhow!("forward dynamics failed: {e}")))?;
        qdd_out = Some(qdd);
    }
    let out = DynamicsJson {
        robot: a.robot.clone(),
        joints: robot.joint_names(),
        q,
        qd,
        mass_matrix: rows(&mass),
        coriolis_matrix: rows(&coriolis),
        gravity: g,
        bias,
        qdd: qdd_out,
        tau: tau_out,
    };
    let text = if a.json {
        serde_json::to_string_pretty(&out).map_err(|e| CliError::Failed(e.into()))? + "\n"
    } else {
        human(&out)
    };
    term::print_stdout(&text).map_err(|e| CliError::Failed(e.into()))?;
    Ok(ExitCode::SUCCESS)
}

fn human(d: &DynamicsJson) -> String {
    let vec = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:>13.6e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        "robot {} ({} joints: {})\n",
        d.robot,
        d.joints.len(),
        d.joints.join(", ")
    );
    let _ = writeln!(s, "q  [rad]      {}", vec(&d.q));
    let _ = writeln!(s, "qd [rad/s]    {}", vec(&d.qd));
    let _ = writeln!(s, "\nmass matrix M(q) [kg m^2]");
    for r in &d.mass_matrix {
        let _ = writeln!(s, "  {}", vec(r));
    }
    let _ = writeln!(s, "\nCoriolis matrix C(q, qd) [kg m^2/s], dM/dt = C + C^T");
    for r in &d.coriolis_matrix {
        let _ = writeln!(s, "  {}", vec(r));
    }
    let _ = writeln!(s, "\ngravity g(q) [N m]        {}", vec(&d.gravity));
    let _ = writeln!(s, "bias C qd + g [N m]       {}", vec(&d.bias));
    if let Some(t) = &d.tau {
        let _ = writeln!(s, "tau (inverse dyn.) [N m]  {}", vec(t));
    }
    if let Some(t) = &d.qdd {
        let _ = writeln!(s, "qdd (forward dyn.) [rad/s^2] {}", vec(t));
    }
    s
}
