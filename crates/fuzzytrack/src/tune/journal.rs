//! The files of a tune: the manifest (the search's identity), one journal per controller
//! appended as generations finish, and the canonical evaluations once a controller is done.
//!
//! ```text
//! manifest.toml             program version, SHA-256 of the scenario (and study) text, the
//!                           objective, constraints, statistic, cases, plant, budget, swarm
//!                           settings (particles, polish share), seed, and each controller's search box
//! journal-NAME.csv          rows in index order within a generation, appended per generation
//! evaluations-NAME.csv      every row in index order, written when NAME's search is done
//! ```
//!
//! A row: `eval, generation, status, cost, objective, violation, diverged_cases, u_<gain>...
//! (unit coordinates), <gain>... (values), constraint_<k>... (worst value of constraint k),
//! note`. Numbers in the shortest form that reads back to the same `f64`; `inf` and `nan`
//! spelled out (they are meaningful here: an unevaluated or undefined value). A generation's
//! rows are appended in one write, so a kill leaves at most one torn line at the end; a
//! resume drops it and the replay evaluates that point again.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::evaluate::{Evaluation, Problem, Status};
use super::search::Record;

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.toml";

/// The journal of controller `name`.
#[must_use]
pub fn journal_name(name: &str) -> String {
    format!("journal-{name}.csv")
}

/// The canonical evaluations of controller `name`.
#[must_use]
pub fn evaluations_name(name: &str) -> String {
    format!("evaluations-{name}.csv")
}

fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:e}")
    }
}

/// The header line of `problem`'s rows (with its newline).
#[must_use]
pub fn header(problem: &Problem) -> String {
    let mut cols: Vec<String> = [
        "eval",
        "generation",
        "status",
        "cost",
        "objective",
        "violation",
        "diverged_cases",
    ]
    .map(String::from)
    .to_vec();
    cols.extend(problem.params.iter().map(|p| format!("u_{}", p.label())));
    cols.extend(problem.params.iter().map(super::spec::Param::label));
    cols.extend((1..=problem.constraints.len()).map(|k| format!("constraint_{k}")));
    cols.push("note".into());
    cols.join(",") + "\n"
}

/// One record as a row (with its newline).
#[must_use]
pub fn row(r: &Record) -> String {
    let e = &r.eval;
    let mut s = format!(
        "{},{},{},{},{},{},{}",
        r.index,
        r.generation,
        e.status.as_str(),
        num(e.cost),
        num(e.objective),
        num(e.violation),
        e.diverged
    );
    for x in r.unit.iter().chain(&r.values).chain(&e.constraints) {
        let _ = write!(s, ",{}", num(*x));
    }
    let _ = writeln!(s, ",{}", e.note.replace([',', '\n', '"'], ";"));
    s
}

fn parse_row(line: &str, d: usize, nc: usize) -> Option<Record> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != 7 + 2 * d + nc + 1 {
        return None;
    }
    let x = |s: &str| s.parse::<f64>().ok();
    let xs = |range: std::ops::Range<usize>| -> Option<Vec<f64>> {
        f[range].iter().map(|s| x(s)).collect()
    };
    Some(Record {
        index: f[0].parse().ok()?,
        generation: f[1].parse().ok()?,
        unit: xs(7..7 + d)?,
        values: xs(7 + d..7 + 2 * d)?,
        eval: Evaluation {
            status: Status::parse(f[2])?,
            cost: x(f[3])?,
            objective: x(f[4])?,
            violation: x(f[5])?,
            diverged: f[6].parse().ok()?,
            constraints: xs(7 + 2 * d..7 + 2 * d + nc)?,
            note: f[7 + 2 * d + nc].to_owned(),
        },
    })
}

/// Parses rows (without the header): complete lines that read back, by index; a torn or
/// malformed line is dropped (the replay evaluates it again). Returns the records and the
/// count of lines dropped.
#[must_use]
pub fn parse(text: &str, problem: &Problem) -> (BTreeMap<usize, Record>, usize) {
    let d = problem.params.len();
    let nc = problem.constraints.len();
    let mut out = BTreeMap::new();
    let mut dropped = 0;
    let mut rest = text;
    while !rest.is_empty() {
        let (line, next, complete) = match rest.find('\n') {
            Some(i) => (&rest[..i], &rest[i + 1..], true),
            None => (rest, "", false),
        };
        rest = next;
        match parse_row(line, d, nc).filter(|_| complete) {
            Some(r) => {
                out.insert(r.index, r);
            }
            None => dropped += 1,
        }
    }
    (out, dropped)
}

/// Reads the records of controller `problem.name` in `dir`: its evaluations if complete,
/// else its journal (dropping a torn end). Returns the records, whether they are complete,
/// and the lines dropped.
///
/// # Errors
/// A message naming the file.
pub fn read(
    dir: &Path,
    problem: &Problem,
) -> Result<(BTreeMap<usize, Record>, bool, usize), String> {
    let header = header(problem);
    for (name, complete) in [
        (evaluations_name(&problem.name), true),
        (journal_name(&problem.name), false),
    ] {
        let path = dir.join(&name);
        match fs::read_to_string(&path) {
            Ok(text) => {
                let body = text.strip_prefix(header.as_str()).ok_or_else(|| {
                    format!(
                        "{}: its header does not match this search's columns",
                        path.display()
                    )
                })?;
                let (records, dropped) = parse(body, problem);
                return Ok((records, complete, dropped));
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(format!("{}: {e}", path.display())),
        }
    }
    Ok((BTreeMap::new(), false, 0))
}

/// The append-only journal of one controller's search.
pub struct Journal {
    file: fs::File,
}

impl Journal {
    /// Opens the journal for `records` already known (rewritten without any torn end).
    ///
    /// # Errors
    /// The I/O error, naming the file.
    pub fn open(
        dir: &Path,
        problem: &Problem,
        records: &BTreeMap<usize, Record>,
    ) -> Result<Self, String> {
        let path = dir.join(journal_name(&problem.name));
        let mut text = header(problem);
        for r in records.values() {
            text.push_str(&row(r));
        }
        crate::study::results::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let file = fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { file })
    }

    /// Appends one generation's records in a single write and syncs.
    ///
    /// # Errors
    /// The I/O error.
    pub fn append(&mut self, records: &[Record]) -> std::io::Result<()> {
        let text: String = records.iter().map(row).collect();
        self.file.write_all(text.as_bytes())?;
        self.file.sync_data()
    }
}

/// Writes the canonical evaluations of a finished search and removes its journal.
///
/// # Errors
/// A message naming the file.
pub fn finish(dir: &Path, problem: &Problem, records: &[Record]) -> Result<(), String> {
    let mut text = header(problem);
    for r in records {
        text.push_str(&row(r));
    }
    let path = dir.join(evaluations_name(&problem.name));
    crate::study::results::write_atomic(&path, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let j = dir.join(journal_name(&problem.name));
    if j.exists() {
        fs::remove_file(&j).map_err(|e| format!("{}: {e}", j.display()))?;
    }
    Ok(())
}

/// One controller's search box, as recorded in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxInfo {
    /// The controller.
    pub controller: String,
    /// `gain_joint: low..high (scale)`, one per tuned gain.
    pub params: Vec<String>,
}

fn one() -> usize {
    1
}

/// A tune's identity, written first into its folder; a resume must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// `fuzzytrack`.
    pub program: String,
    /// Program version.
    pub version: String,
    /// Scenario name.
    pub scenario: String,
    /// SHA-256 of the scenario text.
    pub scenario_sha256: String,
    /// SHA-256 of the study's scenario text (robust tunes).
    pub study_sha256: String,
    /// Study seed and trials used (robust tunes), e.g. `20261213 x 16`.
    pub cases: String,
    /// `twin` or `ideal`.
    pub plant: String,
    /// The objective.
    pub objective: String,
    /// The statistic over the cases.
    pub statistic: String,
    /// The constraints.
    pub constraints: Vec<String>,
    /// Evaluations per controller.
    pub budget: usize,
    /// Particles per generation.
    pub particles: usize,
    /// Share of the budget for the Nelder–Mead polish.
    pub polish: f64,
    /// Simplexes of the polish side by side (1 in manifests written before there could be
    /// more).
    #[serde(default = "one")]
    pub simplexes: usize,
    /// The swarm's seed (as a string: TOML integers are signed).
    pub seed: String,
    /// Each controller's search box.
    pub boxes: Vec<BoxInfo>,
}

impl Manifest {
    /// The manifest as TOML text.
    #[must_use]
    pub fn to_text(&self) -> String {
        toml::to_string(self).expect("a manifest serialises")
    }

    /// Reads `DIR/manifest.toml`.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let p = dir.join(MANIFEST);
        let text = fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        toml::from_str(&text).map_err(|e| format!("{}: not a tune manifest: {e}", p.display()))
    }

    /// What differs between `self` (found) and `other` (asked for).
    #[must_use]
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let a = toml::Table::try_from(self).expect("serialises");
        let b = toml::Table::try_from(other).expect("serialises");
        let mut d = Vec::new();
        for (k, v) in &a {
            let w = b.get(k);
            if w != Some(v) {
                d.push(format!(
                    "{k}: {v} here, {} asked",
                    w.map_or_else(|| "nothing".to_owned(), ToString::to_string)
                ));
            }
        }
        d
    }
}
