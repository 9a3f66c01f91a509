//! What an identification reports: `report.json` and `report.md` (the logs, the parameter
//! table with standard errors, 95 % intervals and correlations, the combinations the logs
//! cannot determine, fit and validation RMS side by side, the inertial least squares), the
//! per-log series of measured and simulated angles, and the header of the identified
//! scenario.

use std::fmt::Write as _;
use std::io::Write;

use fuzzytrack::identify::stats::Uncertainty;
use fuzzytrack::identify::{InertialFit, InitialMode, LogFormat, OutputErrorFit, RunLog, Twin};
use fuzzytrack::model::base_params::significant;
use fuzzytrack::scenario::Scenario;
use serde::Serialize;

use crate::commands::identify::IdentifyArgs;

/// Two-sided 95 % quantile of the normal distribution.
const Z95: f64 = 1.959_963_984_540_054;

/// One log, measured and simulated.
pub struct LogRun {
    /// `fit` or `validation`.
    pub kind: &'static str,
    /// Its place among the logs of its kind, from 1.
    pub index: usize,
    /// The file as given.
    pub file: String,
    /// Its file stem, safe as a file name.
    pub stem: String,
    /// Layout.
    pub format: LogFormat,
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Measured angles per joint [rad].
    pub measured: Vec<Vec<f64>>,
    /// Simulated angles at the start values, or why not.
    pub start: Result<Vec<Vec<f64>>, String>,
    /// Simulated angles at the estimate, or why not.
    pub simulated: Result<Vec<Vec<f64>>, String>,
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    (s / a.len().max(1) as f64).sqrt()
}

impl LogRun {
    /// Collects one log's runs.
    pub fn new(
        kind: &'static str,
        index: usize,
        file: &str,
        stem: &str,
        log: &RunLog,
        start: Result<Vec<Vec<f64>>, String>,
        simulated: Result<Vec<Vec<f64>>, String>,
    ) -> Self {
        Self {
            kind,
            index,
            file: file.to_owned(),
            stem: stem.to_owned(),
            format: log.format,
            time: log.time.clone(),
            measured: log.q_meas.clone(),
            start,
            simulated,
        }
    }

    /// `fit-1-NAME`: the name of its figure and series.
    pub fn label(&self) -> String {
        format!("{}-{}-{}", self.kind, self.index, self.stem)
    }

    /// RMS of simulated minus measured per joint [rad].
    pub fn rms(&self, sim: &Result<Vec<Vec<f64>>, String>) -> Option<Vec<f64>> {
        sim.as_ref().ok().map(|s| {
            s.iter()
                .zip(&self.measured)
                .map(|(a, b)| rms(a, b))
                .collect()
        })
    }

    /// The series as CSV: `t_s`, then per joint `q_meas_I_rad`, `q_sim_I_rad`,
    /// `residual_I_rad` (simulated minus measured, at the estimate).
    ///
    /// # Errors
    /// Writing fails.
    pub fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let n = self.measured.len();
        let mut header = vec!["t_s".to_owned()];
        for i in 1..=n {
            header.push(format!("q_meas_{i}_rad"));
            header.push(format!("q_sim_{i}_rad"));
            header.push(format!("residual_{i}_rad"));
        }
        writeln!(w, "{}", header.join(","))?;
        if let Err(why) = &self.simulated {
            writeln!(w, "# not simulated: {why}")?;
        }
        for k in 0..self.time.len() {
            write!(w, "{}", self.time[k])?;
            for i in 0..n {
                let m = self.measured[i][k];
                match &self.simulated {
                    Ok(s) => write!(w, ",{m},{},{}", s[i][k], s[i][k] - m)?,
                    Err(_) => write!(w, ",{m},,")?,
                }
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

/// One log in the report.
#[derive(Serialize)]
pub struct LogInfo {
    /// `fit` or `validation`.
    pub kind: &'static str,
    /// The file.
    pub file: String,
    /// Layout.
    pub format: LogFormat,
    /// Samples.
    pub samples: usize,
    /// First to last sample [s].
    pub duration_s: f64,
    /// RMS residual per joint at the start values [rad].
    pub rms_start_rad: Option<Vec<f64>>,
    /// RMS residual per joint at the estimate [rad].
    pub rms_rad: Option<Vec<f64>>,
    /// Why it could not be simulated.
    pub error: Option<String>,
    /// Its figure and series, in the folder.
    pub figure: String,
    /// ...
    pub series: String,
}

/// One identified parameter.
#[derive(Serialize)]
pub struct ParamRow {
    /// Key path.
    pub key: String,
    /// The scenario's value.
    pub nominal: Option<f64>,
    /// Where the fit started.
    pub start: f64,
    /// The estimate.
    pub estimate: f64,
    /// Standard error; `None` when the logs cannot determine it.
    pub std: Option<f64>,
    /// 95 % interval, `estimate ± 1.96 std`.
    pub ci95: Option<[f64; 2]>,
    /// `(estimate - nominal) / std`: how many standard errors the assumed value is off.
    pub z_nominal: Option<f64>,
}

/// A combination the data cannot determine.
#[derive(Serialize)]
pub struct UnidentifiableRow {
    /// In words.
    pub description: String,
    /// The parameters it moves, with the change of each per unit change of the first.
    pub params: Vec<(String, f64)>,
    /// Relative standard deviation along it.
    pub relative_std: f64,
    /// Its singular value over the largest.
    pub singular_ratio: f64,
}

/// Uncertainty of a set of estimates.
#[derive(Serialize)]
pub struct UncertaintyInfo {
    /// Residual standard deviation [residual unit].
    pub residual_std: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Correlations (`None` where unidentifiable).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Singular values of the scaled Jacobian, largest first.
    pub singular_values: Vec<f64>,
    /// Their ratio.
    pub condition: Option<f64>,
    /// What the data cannot determine.
    pub unidentifiable: Vec<UnidentifiableRow>,
}

impl UncertaintyInfo {
    fn new(u: &Uncertainty) -> Self {
        let p = u.correlation.nrows();
        Self {
            residual_std: u.residual_std,
            dof: u.dof,
            correlation: (0..p)
                .map(|a| {
                    (0..p)
                        .map(|b| Some(u.correlation[(a, b)]).filter(|c| c.is_finite()))
                        .collect()
                })
                .collect(),
            singular_values: u.singular_values.clone(),
            condition: Some(u.condition).filter(|c| c.is_finite()),
            unidentifiable: u
                .unidentifiable
                .iter()
                .map(|x| UnidentifiableRow {
                    description: x.describe(),
                    params: x.params.iter().map(|(_, n, c)| (n.clone(), *c)).collect(),
                    relative_std: x.relative_std,
                    singular_ratio: x.singular_ratio,
                })
                .collect(),
        }
    }
}

fn rows(
    names: &[String],
    nominal: &[Option<f64>],
    start: &[f64],
    estimate: &[f64],
    std: &[Option<f64>],
) -> Vec<ParamRow> {
    (0..names.len())
        .map(|k| ParamRow {
            key: names[k].clone(),
            nominal: nominal[k],
            start: start[k],
            estimate: estimate[k],
            std: std[k],
            ci95: std[k].map(|s| [estimate[k] - Z95 * s, estimate[k] + Z95 * s]),
            z_nominal: match (nominal[k], std[k]) {
                (Some(n), Some(s)) if s > 0.0 => Some((estimate[k] - n) / s),
                _ => None,
            },
        })
        .collect()
}

/// The output-error fit in the report.
#[derive(Serialize)]
pub struct OutputErrorInfo {
    /// The parameters.
    pub params: Vec<ParamRow>,
    /// Their uncertainty (residuals in rad).
    pub uncertainty: UncertaintyInfo,
    /// Why it stopped.
    pub termination: String,
    /// Whether it converged.
    pub converged: bool,
    /// Simulations of one log each.
    pub simulations: usize,
    /// Jacobians.
    pub jacobians: usize,
    /// Wall time [s].
    pub seconds: f64,
}

/// The inertial least squares in the report.
#[derive(Serialize)]
pub struct InertialInfo {
    /// The base parameters.
    pub params: Vec<ParamRow>,
    /// Their uncertainty (residuals in N m, weighted).
    pub uncertainty: UncertaintyInfo,
    /// Parameters that never change a torque.
    pub no_effect: Vec<String>,
    /// Torque source per joint.
    pub torque_source: Vec<fuzzytrack::identify::TorqueSource>,
    /// Rows used.
    pub rows: usize,
    /// Decimation.
    pub decimation: usize,
    /// Samples dropped at each end of each log.
    pub edge: usize,
    /// Filter cut-off [Hz].
    pub cutoff_hz: f64,
    /// Parallel filter cut-off [Hz].
    pub parallel_hz: f64,
    /// Residual standard deviation per joint [N m].
    pub residual_std_nm: Vec<f64>,
    /// Whether the logs were processed with the values identified by output error (which are
    /// then also the values held where the logs determine nothing), not the scenario's.
    pub after_output_error: bool,
    /// Condition number of the base regressor.
    pub condition: Option<f64>,
}

/// `report.json`.
#[derive(Serialize)]
pub struct Report {
    /// `fuzzytrack`.
    pub program: &'static str,
    /// Its version.
    pub version: &'static str,
    /// The scenario of the logs.
    pub scenario: String,
    /// The scenario the identified values were written into (`identified.toml`).
    pub identified_scenario: Option<String>,
    /// Where the simulated runs start.
    pub initial: InitialMode,
    /// The logs.
    pub logs: Vec<LogInfo>,
    /// The output-error fit.
    pub output_error: Option<OutputErrorInfo>,
    /// The inertial least squares.
    pub inertial: Option<InertialInfo>,
    /// Why the inertial least squares could not run.
    pub inertial_error: Option<String>,
    /// Joints of fit or validation logs whose residual at the estimate stays well above the
    /// sensor's noise and quantisation.
    pub residual_warnings: Vec<fuzzytrack::identify::floor::ResidualWarning>,
    /// Wall time of the whole identification [s].
    pub seconds: f64,
}

impl Report {
    /// Gathers the report.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        _a: &IdentifyArgs,
        scenario: &Scenario,
        applied: &Scenario,
        twin: &Twin,
        oe: Option<&OutputErrorFit>,
        inertial: Option<&Result<InertialFit, String>>,
        runs: &[LogRun],
        seconds: f64,
    ) -> Self {
        let logs = runs
            .iter()
            .map(|r| LogInfo {
                kind: r.kind,
                file: r.file.clone(),
                format: r.format,
                samples: r.time.len(),
                duration_s: r.time.last().copied().unwrap_or(0.0)
                    - r.time.first().copied().unwrap_or(0.0),
                rms_start_rad: r.rms(&r.start),
                rms_rad: r.rms(&r.simulated),
                error: r.simulated.as_ref().err().cloned(),
                figure: format!("figures/{}.svg", r.label()),
                series: format!("simulated/{}.csv", r.label()),
            })
            .collect();
        let output_error = oe.map(|f| {
            let nominal: Vec<Option<f64>> = twin.params().iter().map(|p| p.nominal).collect();
            OutputErrorInfo {
                params: rows(
                    &f.names,
                    &nominal,
                    &f.start,
                    &f.estimate,
                    &f.uncertainty.std,
                ),
                uncertainty: UncertaintyInfo::new(&f.uncertainty),
                termination: f.termination.clone(),
                converged: f.converged,
                simulations: f.simulations,
                jacobians: f.jacobians,
                seconds: f.seconds,
            }
        });
        let (inertial, inertial_error) = match inertial {
            None => (None, None),
            Some(Err(e)) => (None, Some(e.clone())),
            Some(Ok(f)) => {
                let nominal: Vec<Option<f64>> = f.nominal.iter().map(|&v| Some(v)).collect();
                (
                    Some(InertialInfo {
                        params: rows(
                            &f.names,
                            &nominal,
                            &f.nominal,
                            &f.estimate,
                            &f.uncertainty.std,
                        ),
                        uncertainty: UncertaintyInfo::new(&f.uncertainty),
                        no_effect: f.no_effect.clone(),
                        torque_source: f.torque_source.clone(),
                        rows: f.rows,
                        decimation: f.decimation,
                        edge: f.edge,
                        cutoff_hz: f.cutoff_hz,
                        parallel_hz: f.parallel_hz,
                        residual_std_nm: f.residual_std.clone(),
                        after_output_error: false,
                        condition: Some(f.condition).filter(|c| c.is_finite()),
                    }),
                    None,
                )
            }
        };
        Self {
            program: "fuzzytrack",
            version: env!("CARGO_PKG_VERSION"),
            scenario: scenario.origin.clone(),
            identified_scenario: oe.map(|_| applied.origin.clone()),
            initial: twin.initial_mode(),
            logs,
            output_error,
            inertial,
            inertial_error,
            residual_warnings: Vec::new(),
            seconds,
        }
    }

    /// `report.md`.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Identification from logged runs\n");
        let _ = writeln!(
            s,
            "Scenario of the logs: `{}`; simulated runs start from {}.\n",
            self.scenario,
            match self.initial {
                InitialMode::Scenario => "the scenario's [initial]",
                InitialMode::Log => "the first logged angles, at rest",
            }
        );
        if !self.residual_warnings.is_empty() {
            let _ = writeln!(s, "## Warnings\n");
            for w in &self.residual_warnings {
                let _ = writeln!(
                    s,
                    "- **Residual above the sensor's noise**: {}.",
                    w.describe()
                );
            }
            let _ = writeln!(
                s,
                "\nThe twin is simulated with quiet sensors, so with the right model a joint's \
                 residual is its sensor's noise and quantisation; above {} times that, something \
                 of the rig is missing from the model.\n",
                fuzzytrack::identify::floor::RESIDUAL_FACTOR
            );
        }
        if let Some(f) = &self.output_error {
            self.markdown_output_error(&mut s, f);
        }
        self.markdown_rms(&mut s);
        match (&self.inertial, &self.inertial_error) {
            (Some(i), _) => markdown_inertial(&mut s, i),
            (None, Some(e)) => {
                let _ = writeln!(s, "## Base inertial parameters\n\nNot estimated: {e}\n");
            }
            (None, None) => {}
        }
        let _ = writeln!(s, "## Figures and series\n");
        for l in &self.logs {
            let _ = writeln!(
                s,
                "- {} log `{}`: [{}]({}), [{}]({})",
                l.kind, l.file, l.figure, l.figure, l.series, l.series
            );
        }
        let _ = writeln!(s, "\nIdentification took {:.1} s.", self.seconds);
        s
    }

    fn markdown_output_error(&self, s: &mut String, f: &OutputErrorInfo) {
        let _ = writeln!(s, "## Rig parameters (output error)\n");
        let _ = writeln!(
            s,
            "Levenberg-Marquardt: {} after {} simulations ({} Jacobians, {:.1} s). Residual \
             standard deviation {} rad ({} deg) over {} degrees of freedom.{}\n",
            f.termination,
            f.simulations,
            f.jacobians,
            f.seconds,
            significant(f.uncertainty.residual_std, 4),
            significant(f.uncertainty.residual_std.to_degrees(), 4),
            f.uncertainty.dof,
            match &self.identified_scenario {
                Some(o) => format!(" The estimates are written into `identified.toml` ({o})."),
                None => String::new(),
            }
        );
        param_table(s, &f.params, "scenario");
        unidentifiable(s, &f.uncertainty);
        correlations(s, &f.params, &f.uncertainty);
    }

    fn markdown_rms(&self, s: &mut String) {
        let _ = writeln!(s, "## Fit and validation\n");
        let _ = writeln!(
            s,
            "RMS of simulated minus measured angle [deg], at the start values and at the \
             estimate.\n"
        );
        let dof = self
            .logs
            .iter()
            .find_map(|l| {
                l.rms_rad
                    .as_ref()
                    .or(l.rms_start_rad.as_ref())
                    .map(Vec::len)
            })
            .unwrap_or(0);
        let mut head = "| log | kind | samples | duration [s] |".to_owned();
        let mut rule = "|---|---|---:|---:|".to_owned();
        for i in 1..=dof {
            let _ = write!(head, " joint {i} start | joint {i} identified |");
            rule.push_str("---:|---:|");
        }
        let _ = writeln!(s, "{head}\n{rule}");
        let cell = |v: &Option<Vec<f64>>, i: usize| {
            v.as_ref().map_or("not simulated".to_owned(), |v| {
                significant(v[i].to_degrees(), 4)
            })
        };
        for l in &self.logs {
            let _ = write!(
                s,
                "| `{}` | {} | {} | {} |",
                l.file,
                l.kind,
                l.samples,
                significant(l.duration_s, 4)
            );
            for i in 0..dof {
                let _ = write!(
                    s,
                    " {} | {} |",
                    cell(&l.rms_start_rad, i),
                    cell(&l.rms_rad, i)
                );
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
        for l in &self.logs {
            if let Some(e) = &l.error {
                let _ = writeln!(s, "- `{}` could not be simulated: {e}", l.file);
            }
        }
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| significant(x, 4))
}

/// Significant digits that show `x` to two digits of its standard error `std`.
fn digits_for(x: f64, std: f64) -> usize {
    if std > 0.0 && x != 0.0 && x.is_finite() {
        ((x.abs() / std).log10().ceil() as i64 + 2).clamp(3, 15) as usize
    } else {
        4
    }
}

fn param_table(s: &mut String, params: &[ParamRow], nominal_name: &str) {
    let _ = writeln!(
        s,
        "| parameter | {nominal_name} | start | estimate | std | 95 % interval | (estimate - {nominal_name}) / std |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---|---:|");
    for p in params {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            p.key,
            opt(p.nominal),
            significant(p.start, 6),
            significant(
                p.estimate,
                digits_for(p.estimate, p.std.unwrap_or(0.0)).max(6)
            ),
            p.std
                .map_or("not identifiable".into(), |x| significant(x, 3)),
            p.ci95.map_or("-".into(), |[a, b]| {
                let digits = digits_for(p.estimate, p.std.unwrap_or(0.0));
                format!("[{}, {}]", significant(a, digits), significant(b, digits))
            }),
            p.z_nominal.map_or("-".into(), |z| format!("{z:.2}")),
        );
    }
    let _ = writeln!(s);
}

fn unidentifiable(s: &mut String, u: &UncertaintyInfo) {
    if u.unidentifiable.is_empty() {
        let _ = writeln!(
            s,
            "Every parameter is identifiable from these logs (condition number of the scaled \
             Jacobian {}).\n",
            opt(u.condition)
        );
        return;
    }
    let _ = writeln!(
        s,
        "**Not identifiable from these logs** (no standard error is given; the value written \
         is the start value, not a measurement):\n"
    );
    for x in &u.unidentifiable {
        let _ = writeln!(s, "- {}", x.description);
    }
    let _ = writeln!(s);
}

fn correlations(s: &mut String, params: &[ParamRow], u: &UncertaintyInfo) {
    let p = params.len();
    if p < 2 {
        return;
    }
    let _ = writeln!(s, "Correlations of the estimates:\n");
    let mut head = "| |".to_owned();
    let mut rule = "|---|".to_owned();
    for k in 0..p {
        let _ = write!(head, " {} |", k + 1);
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for (a, (param, row)) in params.iter().zip(&u.correlation).enumerate() {
        let _ = write!(s, "| {} `{}` |", a + 1, param.key);
        for c in row {
            let _ = write!(s, " {} |", c.map_or("-".into(), |c| format!("{c:.2}")));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s);
}

fn markdown_inertial(s: &mut String, i: &InertialInfo) {
    let _ = writeln!(s, "## Base inertial parameters (linear least squares)\n");
    let sources: Vec<String> = i
        .torque_source
        .iter()
        .enumerate()
        .map(|(k, t)| {
            format!(
                "joint {}: {}",
                k + 1,
                match t {
                    fuzzytrack::identify::TorqueSource::Current => "logged current",
                    fuzzytrack::identify::TorqueSource::MotorModel =>
                        "motor model from the logged command (estimates scale with the motor constants)",
                    fuzzytrack::identify::TorqueSource::TorqueDrive => "torque drive's output",
                }
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "Velocities and accelerations from a zero-phase Butterworth at {} Hz, torques and \
         regressor columns through a parallel one at {} Hz, {} rows ({} samples dropped at \
         each end, decimated by {}); residual standard deviation per joint {} N m; condition \
         number of the base regressor {}. Torques: {}.\n",
        significant(i.cutoff_hz, 4),
        significant(i.parallel_hz, 4),
        i.rows,
        i.edge,
        i.decimation,
        i.residual_std_nm
            .iter()
            .map(|v| significant(*v, 3))
            .collect::<Vec<_>>()
            .join(", "),
        opt(i.condition),
        sources.join("; ")
    );
    if i.after_output_error {
        let _ = writeln!(
            s,
            "The logs are processed with the rig's values identified above (drive, motor and \
             sensor), which are also the values (the \"prior\") held where the logs determine \
             nothing.\n"
        );
    }
    param_table(
        s,
        &i.params,
        if i.after_output_error {
            "prior"
        } else {
            "scenario"
        },
    );
    unidentifiable(s, &i.uncertainty);
    if !i.no_effect.is_empty() {
        let _ = writeln!(
            s,
            "Never change a joint torque (not estimable from any log): {}.\n",
            i.no_effect
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

/// The comment lines at the top of the identified scenario.
pub fn scenario_header(
    a: &IdentifyArgs,
    scenario: &Scenario,
    oe: Option<&OutputErrorFit>,
    runs: &[LogRun],
) -> Vec<String> {
    let mut h = vec![format!(
        "Identified by fuzzytrack {} from {} (scenario of the logs: {}).",
        env!("CARGO_PKG_VERSION"),
        a.logs
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        scenario.origin
    )];
    if let Some(f) = oe {
        h.push(format!(
            "Output error: {}; residual std {} rad.",
            f.termination,
            significant(f.uncertainty.residual_std, 3)
        ));
        if !f.uncertainty.unidentifiable.is_empty() {
            h.push("Not identifiable from these logs (kept at their start values):".into());
            for u in &f.uncertainty.unidentifiable {
                h.push(format!("  {}", u.describe()));
            }
        }
    }
    for r in runs.iter().filter(|r| r.kind == "validation") {
        if let Some(v) = r.rms(&r.simulated) {
            h.push(format!(
                "Validation on {}: RMS {} deg per joint.",
                r.file,
                v.iter()
                    .map(|x| significant(x.to_degrees(), 3))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    h
}
