//! The files of a study: rows, the append-only journal, the manifest, the canonical results
//! and the merge of shards.
//!
//! A study folder holds:
//!
//! ```text
//! manifest.toml   the study's identity: program version, SHA-256 of the scenario text, seed,
//!                 trial count, sampling, parameters, controllers, columns, shard K/N; and
//!                 where the scenario was read from (for the commands the hints print)
//! scenario.toml   the scenario text, byte for byte
//! journal.csv     rows appended as trials finish, in completion order (while running)
//! results.csv     the rows in trial order, written when the shard is complete; the journal
//!                 is then removed
//! ```
//!
//! One row per trial and controller: `trial, controller, <one column per parameter: the value
//! drawn (the factor for scale, the offset for add; empty when nominal)>, outcome (completed,
//! diverged, tripped: see `sim::Outcome`), diverged_at_s (the time of any early end),
//! cause, failed, <per joint j: rms_rad_j, max_abs_rad_j, iae_rad_s_j,
//! ise_rad2_s_j, itae_rad_s2_j, settling_time_s_j, measured_rms_rad_j, measured_max_abs_rad_j,
//! command_rms_j, command_peak_j, saturated_fraction_j, command_total_variation_j>`. Numbers
//! are written in the shortest form that reads back to the same `f64` (`{:e}`), empty for
//! none. A trial's rows are appended to the journal in one write, so a killed run leaves at
//! most one torn trial at the end, which a resume drops and runs again.
//!
//! Byte-identical results whatever the thread count, the interruptions and the sharding:
//! each row's text is a function of the trial alone, and `results.csv` is the header followed
//! by the trials' blocks sorted by trial number.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Shard, Study, TrialResult};
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// Version of the row format and manifest.
pub const FORMAT: u32 = 1;

/// File names inside a study folder.
pub const MANIFEST: &str = "manifest.toml";
/// The scenario copy.
pub const SCENARIO: &str = "scenario.toml";
/// The journal.
pub const JOURNAL: &str = "journal.csv";
/// The canonical rows.
pub const RESULTS: &str = "results.csv";

/// A number for CSV: shortest round-trip form, empty for NaN or infinite.
#[must_use]
pub fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        String::new()
    }
}

/// Names of the per-joint metric columns (without the joint suffix).
pub const JOINT_COLUMNS: [&str; 12] = [
    "rms_rad",
    "max_abs_rad",
    "iae_rad_s",
    "ise_rad2_s",
    "itae_rad_s2",
    "settling_time_s",
    "measured_rms_rad",
    "measured_max_abs_rad",
    "command_rms",
    "command_peak",
    "saturated_fraction",
    "command_total_variation",
];

/// The column layout of a study's rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Parameter labels.
    pub params: Vec<String>,
    /// Controller names, in order.
    pub controllers: Vec<String>,
    /// Joints.
    pub dof: usize,
}

impl Layout {
    /// The header line (with its newline).
    #[must_use]
    pub fn header(&self) -> String {
        let mut cols: Vec<String> = vec!["trial".into(), "controller".into()];
        cols.extend(self.params.iter().cloned());
        cols.extend(["outcome", "diverged_at_s", "cause", "failed"].map(String::from));
        for j in 1..=self.dof {
            cols.extend(JOINT_COLUMNS.iter().map(|c| format!("{c}_{j}")));
        }
        cols.join(",") + "\n"
    }

    /// Number of fields per row.
    #[must_use]
    pub fn width(&self) -> usize {
        2 + self.params.len() + 4 + JOINT_COLUMNS.len() * self.dof
    }

    /// Index of the first metric column.
    #[must_use]
    pub fn metrics_start(&self) -> usize {
        2 + self.params.len() + 4
    }
}

/// The rows of one trial, one line per controller, in controller order.
#[must_use]
pub fn rows(study: &Study, result: &TrialResult) -> String {
    let mut s = String::new();
    for run in &result.runs {
        let _ = write!(s, "{},{}", result.draws.trial, run.name);
        for v in &result.draws.values {
            s.push(',');
            if let Some(v) = v {
                s.push_str(&v.to_string());
            }
        }
        match run.outcome {
            Outcome::Completed => s.push_str(",completed,,"),
            ended => {
                let cause = ended.cause().unwrap_or_default();
                let cause = match ended.joint() {
                    Some(joint) => format!("joint {}: {cause}", joint + 1),
                    None => cause,
                }
                .replace([',', '"', '\n'], ";");
                let time = ended.time().unwrap_or(f64::NAN);
                let _ = write!(s, ",{},{},{cause}", ended.status(), num(time));
            }
        }
        s.push_str(if study.failed(run) { ",1" } else { ",0" });
        for m in &run.metrics {
            let e = &m.error;
            let c = &m.command;
            for x in [
                e.rms,
                e.max_abs,
                e.iae,
                e.ise,
                e.itae,
                e.settling_time.unwrap_or(f64::NAN),
                m.measured_error.rms,
                m.measured_error.max_abs,
                c.rms,
                c.peak,
                c.saturated_fraction,
                c.total_variation,
            ] {
                s.push(',');
                s.push_str(&num(x));
            }
        }
        s.push('\n');
    }
    s
}

/// The study's identity, written first into its folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Row format version.
    pub format: u32,
    /// `fuzzytrack`.
    pub program: String,
    /// Program version.
    pub version: String,
    /// Scenario name.
    pub scenario: String,
    /// SHA-256 of the scenario text (hex).
    pub scenario_sha256: String,
    /// Master seed (as a string: TOML integers are signed).
    pub seed: String,
    /// Trials in the whole study.
    pub trials: usize,
    /// `random`, `lhs` or `grid`.
    pub sampling: String,
    /// Parameter labels.
    pub params: Vec<String>,
    /// Controller names.
    pub controllers: Vec<String>,
    /// Joints.
    pub joints: usize,
    /// SHA-256 of the header line.
    pub columns_sha256: String,
    /// This folder's shard.
    pub shard: ShardInfo,
    /// Where the scenario was read from: its absolute path, or `builtin:NAME` (not part of
    /// the study's identity: the SHA-256 is; absent in folders of earlier versions). The hints
    /// that print a command to finish or replay the study name the scenario from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_file: Option<String>,
}

/// A shard, as written in the manifest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// 1-based index.
    pub index: usize,
    /// Shard count.
    pub count: usize,
}

impl Manifest {
    /// The manifest of `study`'s shard `shard`.
    #[must_use]
    pub fn new(study: &Study, shard: Shard) -> Self {
        let layout = study.layout();
        Self {
            format: FORMAT,
            program: "fuzzytrack".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            scenario: study.scenario.name.clone(),
            scenario_sha256: study.source_sha256.clone(),
            seed: study.seed.to_string(),
            trials: study.trials,
            sampling: study.spec.sampling.as_str().into(),
            params: layout.params.clone(),
            controllers: layout.controllers.clone(),
            joints: layout.dof,
            columns_sha256: super::sha256_hex(layout.header().as_bytes()),
            shard: ShardInfo {
                index: shard.index,
                count: shard.count,
            },
            scenario_file: scenario_file(&study.scenario.origin),
        }
    }

    /// The layout the manifest describes.
    #[must_use]
    pub fn layout(&self) -> Layout {
        Layout {
            params: self.params.clone(),
            controllers: self.controllers.clone(),
            dof: self.joints,
        }
    }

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
        toml::from_str(&text).map_err(|e| format!("{}: not a study manifest: {e}", p.display()))
    }

    /// What differs between the study identity of `self` (found) and `other` (expected),
    /// shard index aside; empty when they belong to the same study.
    #[must_use]
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let mut d = Vec::new();
        let mut cmp = |what: &str, a: String, b: String| {
            if a != b {
                d.push(format!("{what}: {a} here, {b} expected"));
            }
        };
        cmp("format", self.format.to_string(), other.format.to_string());
        cmp(
            "program version",
            self.version.clone(),
            other.version.clone(),
        );
        cmp(
            "scenario (SHA-256 of its text)",
            self.scenario_sha256.clone(),
            other.scenario_sha256.clone(),
        );
        cmp("seed", self.seed.clone(), other.seed.clone());
        cmp("trials", self.trials.to_string(), other.trials.to_string());
        cmp("sampling", self.sampling.clone(), other.sampling.clone());
        cmp(
            "parameters",
            self.params.join(", "),
            other.params.join(", "),
        );
        cmp(
            "controllers",
            self.controllers.join(", "),
            other.controllers.join(", "),
        );
        cmp(
            "columns",
            self.columns_sha256.clone(),
            other.columns_sha256.clone(),
        );
        cmp(
            "shard count",
            self.shard.count.to_string(),
            other.shard.count.to_string(),
        );
        d
    }
}

/// The manifest's record of a scenario's origin (a file name or `builtin:NAME`): the file's
/// absolute path, or the built-in's name; `None` for anything else (a study trial).
fn scenario_file(origin: &str) -> Option<String> {
    if origin.starts_with("builtin:") {
        return Some(origin.to_owned());
    }
    fs::canonicalize(origin)
        .ok()
        .filter(|p| p.is_file())
        .map(|p| p.display().to_string())
}

/// `text` as one word of a POSIX shell command line: as it is when it holds only characters
/// that mean nothing to the shell, else in single quotes.
#[must_use]
pub fn shell_word(text: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-./:=+,@%".contains(c);
    if !text.is_empty() && text.chars().all(plain) {
        text.to_owned()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

/// A path for a command line printed to the user: relative to the current folder when it is
/// inside it, as a shell word.
#[must_use]
pub fn shell_path(path: &Path) -> String {
    let shown = std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(&cwd).ok().map(Path::to_path_buf))
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| path.to_path_buf());
    shell_word(&shown.display().to_string())
}

/// Where the scenario of the study in `dir` can be read from: the scenario the study was
/// run from and the folder its relative file names refer to. It is the file the manifest
/// records, if it is still there and unchanged (same SHA-256); else the built-in it names;
/// else the folder's own copy, `dir/scenario.toml`, whose relative names then refer to the
/// recorded file's folder. `None` when the copy is missing or altered.
#[must_use]
pub fn study_scenario(dir: &Path, m: &Manifest) -> Option<StudyScenario> {
    let same = |text: &str| super::sha256_hex(text.as_bytes()) == m.scenario_sha256;
    let recorded = m.scenario_file.as_deref();
    if let Some(name) = recorded.and_then(|f| f.strip_prefix("builtin:")) {
        if crate::scenario::BUILTIN
            .iter()
            .any(|(n, text)| *n == name && same(text))
        {
            return Some(StudyScenario {
                argument: shell_word(name),
                path: None,
                base: None,
            });
        }
    } else if let Some(file) = recorded.map(PathBuf::from)
        && fs::read_to_string(&file).is_ok_and(|t| same(&t))
    {
        return Some(StudyScenario {
            argument: shell_path(&file),
            base: file.parent().map(Path::to_path_buf),
            path: Some(file),
        });
    }
    let copy = dir.join(SCENARIO);
    if !fs::read_to_string(&copy).is_ok_and(|t| same(&t)) {
        return None;
    }
    let base = recorded
        .filter(|f| !f.starts_with("builtin:"))
        .and_then(|f| Path::new(f).parent().map(Path::to_path_buf))
        .filter(|b| b.is_dir())
        .or_else(|| Some(dir.to_path_buf()));
    Some(StudyScenario {
        argument: shell_path(&copy),
        path: Some(copy),
        base,
    })
}

/// The complete shards of the study of `m` in the folders beside `dir` (its parent's
/// subfolders, `dir` included): for each shard index `1..=N`, a folder that holds it
/// complete, if one does. Finds what `fuzzytrack merge` needs when shards are written side
/// by side (`--out shards/1`, `--out shards/2`, ...).
#[must_use]
pub fn sibling_shards(dir: &Path, m: &Manifest) -> Vec<Option<PathBuf>> {
    let mut found: Vec<Option<PathBuf>> = vec![None; m.shard.count];
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut candidates: Vec<PathBuf> = fs::read_dir(&parent)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.is_dir())
                .collect()
        })
        .unwrap_or_default();
    candidates.sort();
    for p in candidates {
        let Ok(other) = Manifest::read(&p) else {
            continue;
        };
        let index = other.shard.index;
        if other.differences(m).is_empty()
            && (1..=m.shard.count).contains(&index)
            && p.join(RESULTS).is_file()
            && found[index - 1].is_none()
        {
            // Named as `dir` is (relative stays relative).
            found[index - 1] = Some(match p.file_name() {
                Some(name) => dir.parent().unwrap_or(Path::new("")).join(name),
                None => p.clone(),
            });
        }
    }
    found
}

/// A study's scenario, found by [`study_scenario`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyScenario {
    /// The scenario as one word of a command line (a path or a built-in name).
    pub argument: String,
    /// The file to read; `None` for a built-in.
    pub path: Option<PathBuf>,
    /// The folder its relative file names refer to.
    pub base: Option<PathBuf>,
}

/// Writes `bytes` to `path` through a temporary file and a rename, so that a reader never
/// sees half a file.
///
/// # Errors
/// The I/O error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// The trials found complete in a journal or results file, as blocks of text by trial.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Blocks {
    /// Trial number -> its rows (one line per controller, newline-terminated).
    pub trials: BTreeMap<usize, String>,
    /// Lines dropped (torn, malformed or of an incomplete trial).
    pub dropped: usize,
}

impl Blocks {
    /// Parses rows (without the header). Only trials with exactly one well-formed row per
    /// controller, in order, are kept; with `strict` any other line is an error.
    ///
    /// # Errors
    /// With `strict`, a message naming the first bad line.
    pub fn parse(text: &str, layout: &Layout, strict: bool) -> Result<Self, String> {
        let mut partial: BTreeMap<usize, Vec<&str>> = BTreeMap::new();
        let mut dropped = 0;
        let width = layout.width();
        let mut rest = text;
        let mut line_no = 1;
        while !rest.is_empty() {
            line_no += 1;
            let (line, next, complete) = match rest.find('\n') {
                Some(i) => (&rest[..i], &rest[i + 1..], true),
                None => (rest, "", false),
            };
            rest = next;
            let mut fields = line.split(',');
            let trial = fields.next().and_then(|t| t.parse::<usize>().ok());
            let controller = fields.next();
            let ok = complete && line.split(',').count() == width;
            match (ok, trial, controller) {
                (true, Some(t), Some(c)) => {
                    let rows = partial.entry(t).or_default();
                    if layout.controllers.get(rows.len()).map(String::as_str) == Some(c) {
                        rows.push(line);
                    } else {
                        if strict {
                            return Err(format!(
                                "line {line_no}: trial {t} has its controllers out of order or twice"
                            ));
                        }
                        dropped += rows.len() + 1;
                        rows.clear();
                    }
                }
                _ => {
                    if strict {
                        return Err(format!("line {line_no}: not a complete row"));
                    }
                    dropped += 1;
                }
            }
        }
        let mut trials = BTreeMap::new();
        for (t, rows) in partial {
            if rows.len() == layout.controllers.len() {
                let mut block = rows.join("\n");
                block.push('\n');
                trials.insert(t, block);
            } else {
                if strict {
                    return Err(format!(
                        "trial {t} has {} of {} rows",
                        rows.len(),
                        layout.controllers.len()
                    ));
                }
                dropped += rows.len();
            }
        }
        Ok(Self { trials, dropped })
    }

    /// The header followed by every block in trial order.
    #[must_use]
    pub fn to_csv(&self, layout: &Layout) -> String {
        let mut s = layout.header();
        for b in self.trials.values() {
            s.push_str(b);
        }
        s
    }
}

/// The append-only journal of a running shard.
pub struct Journal {
    file: fs::File,
    last_sync: std::time::Instant,
}

impl Journal {
    /// Opens `DIR/journal.csv` for a (re)started shard: keeps the complete trials of an
    /// existing journal (rewritten without its torn end), or starts one with the header.
    /// Returns the journal and the trials already done.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn open(dir: &Path, layout: &Layout) -> Result<(Self, Blocks), String> {
        let path = dir.join(JOURNAL);
        let header = layout.header();
        let blocks = match fs::read_to_string(&path) {
            Ok(text) => {
                let Some(body) = text.strip_prefix(header.as_str()) else {
                    return Err(format!(
                        "{}: its header does not match this study's columns",
                        path.display()
                    ));
                };
                Blocks::parse(body, layout, false)?
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Blocks::default(),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        let mut compact = header;
        for b in blocks.trials.values() {
            compact.push_str(b);
        }
        write_atomic(&path, compact.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
        let file = fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok((
            Self {
                file,
                last_sync: std::time::Instant::now(),
            },
            blocks,
        ))
    }

    /// Appends one trial's rows in a single write; syncs to disk every few seconds.
    ///
    /// # Errors
    /// The I/O error.
    pub fn append(&mut self, block: &str) -> std::io::Result<()> {
        self.file.write_all(block.as_bytes())?;
        if self.last_sync.elapsed().as_secs_f64() > 5.0 {
            self.file.sync_data()?;
            self.last_sync = std::time::Instant::now();
        }
        Ok(())
    }

    /// Syncs the journal to disk.
    ///
    /// # Errors
    /// The I/O error.
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.file.sync_data()
    }
}

/// Completes a shard folder: `results.csv` from the journal (checked to hold every trial of
/// the shard), then the journal is removed. Returns the rows.
///
/// # Errors
/// A message naming the missing trials or the file.
pub fn finish(dir: &Path, layout: &Layout, expected: &[usize]) -> Result<Blocks, String> {
    let path = dir.join(JOURNAL);
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let body = text
        .strip_prefix(layout.header().as_str())
        .ok_or_else(|| format!("{}: its header does not match", path.display()))?;
    let blocks = Blocks::parse(body, layout, false)?;
    let missing: Vec<usize> = expected
        .iter()
        .copied()
        .filter(|t| !blocks.trials.contains_key(t))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "{}: {} trials missing ({})",
            path.display(),
            missing.len(),
            list(&missing)
        ));
    }
    let out = dir.join(RESULTS);
    write_atomic(&out, blocks.to_csv(layout).as_bytes())
        .map_err(|e| format!("{}: {e}", out.display()))?;
    fs::remove_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(blocks)
}

/// Reads the canonical `results.csv` of a complete folder.
///
/// # Errors
/// A message naming the file and the problem.
pub fn read_results(dir: &Path, layout: &Layout) -> Result<Blocks, String> {
    let path = dir.join(RESULTS);
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let body = text
        .strip_prefix(layout.header().as_str())
        .ok_or_else(|| format!("{}: its header does not match the manifest", path.display()))?;
    Blocks::parse(body, layout, true).map_err(|e| format!("{}: {e}", path.display()))
}

/// The trials a folder holds so far: `results.csv` when it is complete, else the complete
/// trials of its journal, else none.
///
/// # Errors
/// A message naming the file and the problem.
pub fn read_rows(dir: &Path, layout: &Layout) -> Result<Blocks, String> {
    if dir.join(RESULTS).exists() {
        return read_results(dir, layout);
    }
    let path = dir.join(JOURNAL);
    match fs::read_to_string(&path) {
        Ok(text) => text
            .strip_prefix(layout.header().as_str())
            .ok_or_else(|| format!("{}: its header does not match the manifest", path.display()))
            .and_then(|body| Blocks::parse(body, layout, false)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Blocks::default()),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// `0, 4, 8, ...` with at most ten numbers.
#[must_use]
pub fn list(trials: &[usize]) -> String {
    let mut s: Vec<String> = trials.iter().take(10).map(usize::to_string).collect();
    if trials.len() > 10 {
        s.push(format!("... {} more", trials.len() - 10));
    }
    s.join(", ")
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// A folder is not a readable study folder.
    #[error("{0}")]
    Unreadable(String),
    /// A shard is still running or was killed.
    #[error(
        "{dir}: shard {shard} is incomplete ({done} of {total} trials in its journal); finish it with `{resume}`"
    )]
    Incomplete {
        /// The folder.
        dir: String,
        /// Its shard.
        shard: String,
        /// Trials done.
        done: usize,
        /// Trials of the shard.
        total: usize,
        /// The command that finishes it.
        resume: String,
    },
    /// Two folders belong to different studies.
    #[error("{dir} does not belong to the same study as {first}: {differences}")]
    Mismatch {
        /// The odd folder.
        dir: String,
        /// The first folder.
        first: String,
        /// What differs.
        differences: String,
    },
    /// A trial is in two folders.
    #[error("trial {trial} appears in both {a} and {b} (the same shard given twice?)")]
    Duplicate {
        /// The trial.
        trial: usize,
        /// One folder.
        a: String,
        /// The other.
        b: String,
    },
    /// Trials are missing.
    #[error("{count} of {total} trials are missing ({trials}){shards}")]
    Missing {
        /// How many.
        count: usize,
        /// Of how many.
        total: usize,
        /// Which (the first few).
        trials: String,
        /// Which shards would hold them.
        shards: String,
    },
}

/// Merges complete shard folders of one study: returns the manifest of the whole study
/// (shard 1/1), its scenario text and its rows, the same as a single-machine run's.
///
/// # Errors
/// [`MergeError`] naming the folder and the problem.
pub fn merge(dirs: &[PathBuf]) -> Result<(Manifest, String, Blocks), MergeError> {
    let mut first: Option<(Manifest, String, PathBuf)> = None;
    let mut all = Blocks::default();
    let mut owner: BTreeMap<usize, usize> = BTreeMap::new();
    for (di, dir) in dirs.iter().enumerate() {
        let m = Manifest::read(dir).map_err(MergeError::Unreadable)?;
        let scenario_path = dir.join(SCENARIO);
        let scenario = fs::read_to_string(&scenario_path)
            .map_err(|e| MergeError::Unreadable(format!("{}: {e}", scenario_path.display())))?;
        if super::sha256_hex(scenario.as_bytes()) != m.scenario_sha256 {
            return Err(MergeError::Unreadable(format!(
                "{}: does not match the SHA-256 in its manifest",
                scenario_path.display()
            )));
        }
        if let Some((f, _, fdir)) = &first {
            let d = m.differences(f);
            if !d.is_empty() {
                return Err(MergeError::Mismatch {
                    dir: dir.display().to_string(),
                    first: fdir.display().to_string(),
                    differences: d.join("; "),
                });
            }
        }
        let layout = m.layout();
        if !dir.join(RESULTS).exists() {
            let done = fs::read_to_string(dir.join(JOURNAL))
                .ok()
                .and_then(|t| {
                    t.strip_prefix(layout.header().as_str())
                        .and_then(|b| Blocks::parse(b, &layout, false).ok())
                })
                .map_or(0, |b| b.trials.len());
            let total = (m.shard.index - 1..m.trials).step_by(m.shard.count).count();
            let shard = format!("{}/{}", m.shard.index, m.shard.count);
            // The folder's copy names its files relative to itself on a command line.
            let copy = dir.join(SCENARIO);
            let scenario = match study_scenario(dir, &m) {
                Some(s) if s.path.as_ref() != Some(&copy) || Scenario::load(&copy).is_ok() => {
                    s.argument
                }
                _ => "SCENARIO".to_owned(),
            };
            return Err(MergeError::Incomplete {
                dir: dir.display().to_string(),
                resume: format!(
                    "fuzzytrack sweep {scenario} --resume --shard {shard} --out {}",
                    shell_path(dir)
                ),
                shard,
                done,
                total,
            });
        }
        let blocks = read_results(dir, &layout).map_err(MergeError::Unreadable)?;
        for (t, b) in blocks.trials {
            if t >= m.trials {
                return Err(MergeError::Unreadable(format!(
                    "{}: trial {t} is beyond the study's {} trials",
                    dir.join(RESULTS).display(),
                    m.trials
                )));
            }
            if let Some(prev) = owner.insert(t, di) {
                return Err(MergeError::Duplicate {
                    trial: t,
                    a: dirs[prev].display().to_string(),
                    b: dir.display().to_string(),
                });
            }
            all.trials.insert(t, b);
        }
        if first.is_none() {
            first = Some((m, scenario, dir.clone()));
        }
    }
    let Some((mut m, scenario, _)) = first else {
        return Err(MergeError::Unreadable("no folders to merge".into()));
    };
    let missing: Vec<usize> = (0..m.trials)
        .filter(|t| !all.trials.contains_key(t))
        .collect();
    if !missing.is_empty() {
        let mut shards: Vec<usize> = missing.iter().map(|t| t % m.shard.count + 1).collect();
        shards.dedup();
        shards.sort_unstable();
        shards.dedup();
        let shards: Vec<String> = shards
            .iter()
            .map(|k| format!("{k}/{}", m.shard.count))
            .collect();
        return Err(MergeError::Missing {
            count: missing.len(),
            total: m.trials,
            trials: list(&missing),
            shards: format!("; they belong to shard {}", shards.join(", ")),
        });
    }
    m.shard = ShardInfo { index: 1, count: 1 };
    Ok((m, scenario, all))
}
