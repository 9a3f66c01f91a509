//! `fuzzytrack fis show | eval | plot`: look at a fuzzy rule base (MATLAB `.fis` or TOML).
//!
//! - `show FILE`: the system as the `fuzzytrack-fis` crate describes it (methods, variables
//!   with ranges and terms, rules in MATLAB's verbose form).
//! - `eval FILE X1 X2 ... [--explain] [--json]`: the outputs at one input vector; `--explain`
//!   adds every term's degree and every rule's firing strength ([`Fis::explain`]).
//! - `plot FILE [--out DIR] [--force] [--resolution N] [--alpha A] [--e-scale S]
//!   [--ed-scale S] [--output-scale S]`: SVG figures (see [`crate::plot_fis`]), written
//!   atomically to `results/fis-<file stem>` by default.
//!
//! Bad input (a missing or malformed file, a wrong number of inputs, a value that is not a
//! finite number, a bad option, an existing output folder) exits with code 2 and a message
//! that names the file or the input.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, anyhow};
use clap::{Args, Subcommand};
use fuzzytrack_fis::{Explanation, Fis, OutOfRange, OutputStatus};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use crate::output::OutputDir;
use crate::plot_fis::{self, Scaling, Side};
use crate::{CliError, term};

/// `fuzzytrack fis ...`.
#[derive(Subcommand)]
pub enum FisCommand {
    /// Print a rule base: type and methods, each variable with its range and terms, the rules.
    Show {
        /// Rule base: a MATLAB .fis file or its TOML form (.toml).
        file: PathBuf,
    },
    /// Evaluate a rule base at one input vector.
    Eval(EvalArgs),
    /// Write SVG figures: each variable's membership functions and, for two inputs, the
    /// control surface and where the Lyapunov condition of eq. (24) holds.
    Plot(PlotArgs),
}

/// `fuzzytrack fis eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Rule base: a MATLAB .fis file or its TOML form (.toml).
    file: PathBuf,
    /// One value per input, in the file's order (e.g. `0.3 -0.1`). Values outside an input's
    /// range are clamped unless the file says `OutOfRange='extend'`. Put `--` before the
    /// values if one starts with '-' and is not a plain number (`-- 0.3 -inf`).
    #[arg(value_name = "X", allow_negative_numbers = true)]
    inputs: Vec<String>,
    /// Also list every term's degree of membership and every rule's firing strength.
    #[arg(long)]
    explain: bool,
    /// Print JSON on stdout: {"inputs": {name: value}, "outputs": {name: value}, ...}; with
    /// --explain also "memberships" and "rules".
    #[arg(long)]
    json: bool,
}

/// `fuzzytrack fis plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// Rule base: a MATLAB .fis file or its TOML form (.toml).
    file: PathBuf,
    /// Output folder [default: results/fis-<file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Replace the output folder if it exists.
    #[arg(long)]
    force: bool,
    /// Grid points per axis of the control surface and the Lyapunov map (3 to 1001).
    #[arg(long, value_name = "N", default_value_t = 101)]
    resolution: usize,
    /// alpha of the Lyapunov condition e*ed + alpha*ed*u <= 0 (eq. 24 takes edd = alpha*u).
    /// Positive for a rule base whose output is the paper's u (a scenario's output_sign =
    /// "paper": paper-4rule.fis); negative for one whose output is the command with the PD
    /// sign (output_sign = "command": pd-5x5.fis, pd-7x7.fis).
    #[arg(
        long,
        value_name = "A",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    alpha: f64,
    /// Plot in physical units: the first input is e_scale * e, e [rad] (the FLC's a_ep
    /// [1/rad]). Any of the three scales switches to physical units (the others default to 1).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    e_scale: Option<f64>,
    /// Physical units: the second input is ed_scale * ed, ed [rad/s] (a_ev [s/rad]).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    ed_scale: Option<f64>,
    /// Physical units: the command is u = output_scale * output (a_u [command unit]).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    output_scale: Option<f64>,
}

/// Runs a `fuzzytrack fis` subcommand.
pub fn run(cmd: FisCommand) -> Result<ExitCode, CliError> {
    match cmd {
        FisCommand::Show { file } => show(&file),
        FisCommand::Eval(a) => eval(&a),
        FisCommand::Plot(a) => plot(&a),
    }
}

fn bad(msg: String) -> CliError {
    CliError::BadInput(anyhow!(msg))
}

/// Loads a rule base; every failure is bad input and its message names the file.
fn load(path: &Path) -> Result<Fis, CliError> {
    // The crate's messages already contain their causes (`path: line 3: ...`); keep them
    // as one message so that `{:#}` does not print the cause twice.
    Fis::load(path).map_err(|e| bad(e.to_string()))
}

fn print(text: &str) -> Result<(), CliError> {
    term::print_stdout(text)
        .context("cannot write to stdout")
        .map_err(CliError::Failed)
}

fn show(file: &Path) -> Result<ExitCode, CliError> {
    let fis = load(file)?;
    print(&fis.to_string())?;
    Ok(ExitCode::SUCCESS)
}

/// Parses one value per input; the message names the input by number and name.
fn parse_inputs(fis: &Fis, file: &Path, values: &[String]) -> Result<Vec<f64>, CliError> {
    let n = fis.num_inputs();
    let names: Vec<&str> = (0..n).map(|i| fis.input_name(i)).collect();
    if values.len() != n {
        return Err(bad(format!(
            "{}: '{}' has {n} input{} ({}), got {} value{}",
            file.display(),
            fis.name(),
            if n == 1 { "" } else { "s" },
            names.join(", "),
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        )));
    }
    values
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let v: f64 = s.trim().parse().map_err(|_| {
                bad(format!(
                    "input {} ('{}'): '{s}' is not a number",
                    i + 1,
                    names[i]
                ))
            })?;
            if !v.is_finite() {
                return Err(bad(format!(
                    "input {} ('{}'): '{s}' is not a finite number",
                    i + 1,
                    names[i]
                )));
            }
            Ok(v)
        })
        .collect()
}

/// `(name, value)` pairs serialised as a JSON object in their order.
struct Named<T>(Vec<(String, T)>);

impl<T: Serialize> Serialize for Named<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

fn status_name(s: OutputStatus) -> &'static str {
    match s {
        OutputStatus::Fired => "fired",
        OutputStatus::NoRuleFired => "no_rule_fired",
        OutputStatus::EmptyOutputSet => "empty_output_set",
        OutputStatus::NonFinite => "non_finite",
        OutputStatus::NanInput => "nan_input",
    }
}

#[derive(Serialize)]
struct RuleJson<'a> {
    rule: usize,
    text: &'a str,
    /// Firing strength, weight included.
    strength: f64,
    /// Its natural log (null where the strength is exactly 0).
    ln_strength: f64,
    /// Relative to the strongest rule.
    relative: f64,
}

#[derive(Serialize)]
struct EvalJson<'a> {
    system: &'a str,
    file: String,
    inputs: Named<f64>,
    /// The inputs as evaluated (after clamping to their ranges).
    inputs_used: Named<f64>,
    outputs: Named<f64>,
    status: Named<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    memberships: Option<Named<Named<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rules: Option<Vec<RuleJson<'a>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    log_space: Option<bool>,
}

fn eval_json<'a>(fis: &'a Fis, file: &Path, x: &'a Explanation, explain: bool) -> EvalJson<'a> {
    let by_input = |v: &[f64]| {
        Named(
            x.input_names
                .iter()
                .cloned()
                .zip(v.iter().copied())
                .collect(),
        )
    };
    EvalJson {
        system: fis.name(),
        file: file.display().to_string(),
        inputs: by_input(&x.inputs),
        inputs_used: by_input(&x.inputs_used),
        outputs: Named(
            x.output_names
                .iter()
                .cloned()
                .zip(x.outputs.iter().copied())
                .collect(),
        ),
        status: Named(
            x.output_names
                .iter()
                .cloned()
                .zip(x.status.iter().map(|&s| status_name(s)))
                .collect(),
        ),
        memberships: explain.then(|| {
            Named(
                x.input_names
                    .iter()
                    .cloned()
                    .zip(x.memberships.iter().map(|m| Named(m.clone())))
                    .collect(),
            )
        }),
        rules: explain.then(|| {
            x.rules
                .iter()
                .map(|r| RuleJson {
                    rule: r.rule,
                    text: &r.text,
                    strength: r.strength,
                    ln_strength: r.ln_strength,
                    relative: r.relative,
                })
                .collect()
        }),
        log_space: explain.then_some(x.log_space),
    }
}

fn eval(a: &EvalArgs) -> Result<ExitCode, CliError> {
    let fis = load(&a.file)?;
    let x = parse_inputs(&fis, &a.file, &a.inputs)?;
    let ex = fis.explain(&x);
    for (i, &xi) in x.iter().enumerate() {
        let [lo, hi] = fis.input_range(i);
        if xi < lo || xi > hi {
            let what = match fis.definition().out_of_range {
                OutOfRange::Clamp => format!("evaluated at {} (clamped)", ex.inputs_used[i]),
                OutOfRange::Extend => "evaluated there (the file extends the ranges)".into(),
            };
            term::note(&format!(
                "note: input {} ('{}') = {} is outside its range [{lo}, {hi}]; {what}",
                i + 1,
                fis.input_name(i),
                xi
            ));
        }
    }
    for (j, s) in ex.status.iter().enumerate() {
        if *s != OutputStatus::Fired {
            term::note(&format!(
                "note: output '{}': {}; its default value {} was used",
                fis.output_name(j),
                match s {
                    OutputStatus::NoRuleFired => "no rule fired",
                    OutputStatus::EmptyOutputSet => "the aggregated output set is empty",
                    _ => "the result overflowed",
                },
                ex.outputs[j]
            ));
        }
    }
    if a.json {
        let json = serde_json::to_string_pretty(&eval_json(&fis, &a.file, &ex, a.explain))
            .context("cannot encode the result")
            .map_err(CliError::Failed)?;
        print(&(json + "\n"))?;
    } else if a.explain {
        let sum: f64 = ex.rules.iter().map(|r| r.strength).sum();
        print(&format!("{ex}sum of firing strengths: {sum:e}\n"))?;
    } else {
        let mut s = String::new();
        for (name, v) in ex.output_names.iter().zip(&ex.outputs) {
            s.push_str(&format!("{name} = {v}\n"));
        }
        print(&s)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A variable name as part of a file name.
fn file_part(name: &str) -> String {
    crate::output::safe_name(name, "var")
}

fn check_plot_args(a: &PlotArgs) -> Result<Option<Scaling>, CliError> {
    if !(3..=1001).contains(&a.resolution) {
        return Err(bad(format!(
            "--resolution {}: must be between 3 and 1001 grid points per axis",
            a.resolution
        )));
    }
    if !a.alpha.is_finite() {
        return Err(bad(format!("--alpha {}: must be a finite number", a.alpha)));
    }
    for (flag, v) in [
        ("--e-scale", a.e_scale),
        ("--ed-scale", a.ed_scale),
        ("--output-scale", a.output_scale),
    ] {
        if let Some(v) = v
            && (!v.is_finite() || v == 0.0)
        {
            return Err(bad(format!(
                "{flag} {v}: must be a finite, non-zero number"
            )));
        }
    }
    let any = a.e_scale.is_some() || a.ed_scale.is_some() || a.output_scale.is_some();
    Ok(any.then(|| Scaling {
        e: a.e_scale.unwrap_or(1.0),
        ed: a.ed_scale.unwrap_or(1.0),
        u: a.output_scale.unwrap_or(1.0),
    }))
}

/// Eq. (24) reads the output as the error's acceleration, `edd = alpha u`: a positive `u`
/// decelerates the joint (the paper's sign, as `paper-4rule.fis`). A rule base whose output
/// grows with both inputs has the sign of a PD command instead (`pd-5x5.fis`), and then the
/// condition can only hold with `alpha < 0`. Says so when `alpha` and the surface disagree.
fn sign_hint(s: &plot_fis::Surface, alpha: f64) {
    let (nx, ny) = (s.x.len(), s.y.len());
    let at = |i: usize, k: usize| s.z[k * nx + i];
    let de = at(nx - 1, ny / 2) - at(0, ny / 2);
    let ded = at(nx / 2, ny - 1) - at(nx / 2, 0);
    let pd_sign = de > 0.0 && ded > 0.0;
    let paper_sign = de < 0.0 && ded < 0.0;
    if (alpha > 0.0 && pd_sign) || (alpha < 0.0 && paper_sign) {
        term::note(&format!(
            "note: the output {} with both inputs (output_sign = \"{}\"), so with \
             edd = alpha*u (eq. 24) the Lyapunov condition needs alpha {} 0; --alpha {} is \
             plotted as given",
            if pd_sign { "grows" } else { "falls" },
            if pd_sign { "command" } else { "paper" },
            if pd_sign { "<" } else { ">" },
            alpha
        ));
    }
}

fn plot(a: &PlotArgs) -> Result<ExitCode, CliError> {
    let scaling = check_plot_args(a)?;
    let fis = load(&a.file)?;
    let stem = crate::output::safe_name(
        &a.file
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
        "fis",
    );
    let dest = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("fis-{stem}")));
    let out = OutputDir::create(&dest, a.force)?;
    let (ni, no) = (fis.num_inputs(), fis.num_outputs());
    if ni != 2 {
        let ignored: Vec<&str> = [
            (scaling.is_some(), "the scales"),
            (a.alpha != 1.0, "--alpha"),
            (a.resolution != 101 && ni != 1, "--resolution"),
        ]
        .iter()
        .filter(|(set, _)| *set)
        .map(|(_, n)| *n)
        .collect();
        if !ignored.is_empty() {
            term::note(&format!(
                "note: '{}' has {ni} input{}: no control surface or Lyapunov map; {} ignored",
                fis.name(),
                if ni == 1 { "" } else { "s" },
                ignored.join(", ")
            ));
        }
    }
    let mut summary = Vec::new();
    let mut write = |name: String, svg: String, what: String| -> Result<(), CliError> {
        out.write(&name, svg.as_bytes()).map_err(CliError::Failed)?;
        summary.push(format!("  {name:<24} {what}\n"));
        Ok(())
    };
    let def = fis.definition();
    for (i, v) in def.inputs.iter().enumerate() {
        let svg = plot_fis::variable(&fis, Side::Input, i, scaling)?;
        let n = v.terms.len();
        write(
            format!("input{}-{}.svg", i + 1, file_part(&v.name)),
            svg,
            format!(
                "input '{}': {n} term{}",
                v.name,
                if n == 1 { "" } else { "s" }
            ),
        )?;
    }
    for (j, v) in def.outputs.iter().enumerate() {
        let svg = plot_fis::variable(&fis, Side::Output, j, scaling)?;
        let n = v.terms.len();
        write(
            format!("output{}-{}.svg", j + 1, file_part(&v.name)),
            svg,
            format!(
                "output '{}': {n} term{}",
                v.name,
                if n == 1 { "" } else { "s" }
            ),
        )?;
    }
    let suffix = |j: usize| {
        if no == 1 {
            String::new()
        } else {
            format!("-{}-{}", j + 1, file_part(fis.output_name(j)))
        }
    };
    if ni == 2 {
        let n = a.resolution;
        for j in 0..no {
            let s = plot_fis::sample_surface(&fis, j, n, scaling);
            let svg = plot_fis::surface(&s)?;
            write(
                format!("surface{}.svg", suffix(j)),
                svg,
                format!(
                    "{}({}, {}) on {n} x {n} points{}",
                    s.symbols[2],
                    s.symbols[0],
                    s.symbols[1],
                    if scaling.is_some() {
                        ", physical units"
                    } else {
                        ""
                    }
                ),
            )?;
            if j == 0 {
                sign_hint(&s, a.alpha);
                let (svg, l) = plot_fis::lyapunov(&s, a.alpha)?;
                write(
                    "lyapunov.svg".into(),
                    svg,
                    format!(
                        "eq. (24) with alpha = {}: fails (e*ed + alpha*ed*u > 0) on {:.1} % of the plane shown",
                        a.alpha,
                        100.0 * l.fails_fraction
                    ),
                )?;
            }
        }
    } else if ni == 1 {
        for j in 0..no {
            let svg = plot_fis::response(&fis, j)?;
            write(
                format!("response{}.svg", suffix(j)),
                svg,
                format!("{}({})", fis.output_name(j), fis.input_name(0)),
            )?;
        }
    }
    let dest = out.commit().map_err(CliError::Failed)?;
    term::note(&format!(
        "fuzzytrack: figures of {} written to {}",
        a.file.display(),
        dest.display()
    ));
    print(&format!("{}:\n{}", dest.display(), summary.concat()))?;
    Ok(ExitCode::SUCCESS)
}
