//! Reading logged runs: the time-series CSV that `fuzzytrack run` (and `control` on a real
//! rig) writes, or a plain CSV of time, measured angles and commands from any other rig.
//!
//! # The columns read
//!
//! A header row names the columns; their order does not matter, other columns are ignored,
//! lines starting with `#` are comments. Joints are numbered from 1.
//!
//! | quantity | fuzzytrack log | plain CSV | unit |
//! |---|---|---|---|
//! | time | `t_s` | `t` or `t_s` | s |
//! | measured angle of joint `i` | `q_meas_<i>_rad` | `q<i>` or `q<i>_rad`; `q<i>_deg` in degrees | rad |
//! | command of joint `i` | `command_<i>_<unit>` (`V` or `Nm`) | `u<i>` | the drive's: V or N m |
//! | motor current of joint `i` (optional) | `current_<i>_A` | `i<i>` | A |
//!
//! The format is recognised by its time column and its first angle column. Every value must
//! be a finite number; times must increase strictly; a gap of more than 1.5 median sampling
//! periods is a missing sample and is refused (the filters assume uniform sampling), as is a
//! log of fewer than [`MIN_ROWS`] rows. Every refusal names the file and the row (data rows
//! counted from 1, with the line of the file in brackets).

use std::path::Path;

/// Fewest rows a log may have.
pub const MIN_ROWS: usize = 50;

/// Which layout a log has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
#[cfg_attr(feature = "scenario", serde(rename_all = "snake_case"))]
pub enum LogFormat {
    /// The time-series CSV of `fuzzytrack run`.
    Fuzzytrack,
    /// `t`, `q<i>`, `u<i>`.
    Plain,
}

/// A logged run: time, measured angles and commands of every joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLog {
    /// Where it came from (the file name).
    pub origin: String,
    /// Its layout.
    pub format: LogFormat,
    /// Sample times [s], strictly increasing, as in the file.
    pub time: Vec<f64>,
    /// Measured angle per joint, one series each [rad].
    pub q_meas: Vec<Vec<f64>>,
    /// Command per joint [drive unit].
    pub command: Vec<Vec<f64>>,
    /// Motor current per joint [A], if the log has it.
    pub current: Option<Vec<Vec<f64>>>,
    /// The true angle per joint [rad], if the log has it (simulated runs only; never used by
    /// the identification, only to check it).
    pub q_true: Option<Vec<Vec<f64>>>,
}

/// Why a log cannot be used. Every variant names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// The file cannot be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// File name.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The CSV is malformed (a row with another number of fields, bad quoting).
    #[error("{file}: {message}")]
    Csv {
        /// File name.
        file: String,
        /// What the CSV reader found, with the line.
        message: String,
    },
    /// The header does not name the columns a log needs.
    #[error("{file}: missing column {column}; {hint}")]
    MissingColumn {
        /// File name.
        file: String,
        /// The column looked for.
        column: String,
        /// The formats accepted and what the header has.
        hint: String,
    },
    /// A value is not a number, or not finite.
    #[error("{file}: row {row} (line {line}), column {column}: {text:?} {problem}")]
    BadValue {
        /// File name.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// Line of the file, from 1.
        line: u64,
        /// Column name.
        column: String,
        /// The text found.
        text: String,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// Time does not increase.
    #[error(
        "{file}: row {row} (line {line}): time {t} s does not come after the previous row's {previous} s; times must increase strictly"
    )]
    TimeNotIncreasing {
        /// File name.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// Line of the file, from 1.
        line: u64,
        /// Its time [s].
        t: f64,
        /// The previous row's time [s].
        previous: f64,
    },
    /// A sample is missing.
    #[error(
        "{file}: row {row} (line {line}): {gap} s after the previous row, more than 1.5 sampling periods ({period} s): a sample is missing; the filters need uniform sampling"
    )]
    Gap {
        /// File name.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// Line of the file, from 1.
        line: u64,
        /// The gap [s].
        gap: f64,
        /// The median sampling period [s].
        period: f64,
    },
    /// Too few rows.
    #[error("{file}: {rows} rows; a log needs at least {need} (row {rows} is the last)")]
    TooShort {
        /// File name.
        file: String,
        /// Rows found.
        rows: usize,
        /// Rows needed.
        need: usize,
    },
    /// The log has angles for more joints than the robot.
    #[error("{file}: has a column {column} but the robot has {dof} joints")]
    TooManyJoints {
        /// File name.
        file: String,
        /// The column of the extra joint.
        column: String,
        /// Joints of the robot.
        dof: usize,
    },
}

impl LogError {
    /// The file the error is about.
    #[must_use]
    pub fn file(&self) -> &str {
        match self {
            Self::Io { file, .. }
            | Self::Csv { file, .. }
            | Self::MissingColumn { file, .. }
            | Self::BadValue { file, .. }
            | Self::TimeNotIncreasing { file, .. }
            | Self::Gap { file, .. }
            | Self::TooShort { file, .. }
            | Self::TooManyJoints { file, .. } => file,
        }
    }
}

/// The columns of one format.
struct Layout {
    format: LogFormat,
    time: usize,
    /// Column index and factor to radians, per joint.
    q: Vec<(usize, f64)>,
    command: Vec<usize>,
    current: Option<Vec<usize>>,
    q_true: Option<Vec<usize>>,
}

impl RunLog {
    /// Reads the log at `path` for a robot of `dof` joints.
    ///
    /// # Errors
    /// A [`LogError`] naming the file and, for a bad value, the row.
    pub fn read(path: &Path, dof: usize) -> Result<Self, LogError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| LogError::Io {
            file: file.clone(),
            source,
        })?;
        Self::parse(&text, &file, dof)
    }

    /// Parses log text; `file` names it in errors.
    ///
    /// # Errors
    /// A [`LogError`] naming the file and, for a bad value, the row.
    pub fn parse(text: &str, file: &str, dof: usize) -> Result<Self, LogError> {
        let csv_error = |e: csv::Error| LogError::Csv {
            file: file.to_owned(),
            message: e.to_string(),
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader
            .headers()
            .map_err(csv_error)?
            .iter()
            .map(str::to_owned)
            .collect();
        let layout = layout(&header, file, dof)?;
        let mut log = Self {
            origin: file.to_owned(),
            format: layout.format,
            time: Vec::new(),
            q_meas: vec![Vec::new(); dof],
            command: vec![Vec::new(); dof],
            current: layout.current.as_ref().map(|_| vec![Vec::new(); dof]),
            q_true: layout.q_true.as_ref().map(|_| vec![Vec::new(); dof]),
        };
        let mut lines = Vec::new();
        for (r, record) in reader.records().enumerate() {
            let record = record.map_err(csv_error)?;
            let row = r + 1;
            let line = record.position().map_or(0, csv::Position::line);
            let value = |col: usize| -> Result<f64, LogError> {
                let text = record.get(col).unwrap_or("");
                let bad = |problem| LogError::BadValue {
                    file: file.to_owned(),
                    row,
                    line,
                    column: header[col].clone(),
                    text: text.to_owned(),
                    problem,
                };
                let v: f64 = text.parse().map_err(|_| bad("is not a number"))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad("is not finite"))
                }
            };
            let t = value(layout.time)?;
            if let Some(&previous) = log.time.last()
                && t <= previous
            {
                return Err(LogError::TimeNotIncreasing {
                    file: file.to_owned(),
                    row,
                    line,
                    t,
                    previous,
                });
            }
            log.time.push(t);
            lines.push(line);
            for i in 0..dof {
                let (col, factor) = layout.q[i];
                log.q_meas[i].push(value(col)? * factor);
                log.command[i].push(value(layout.command[i])?);
                if let (Some(cols), Some(series)) = (&layout.current, &mut log.current) {
                    series[i].push(value(cols[i])?);
                }
                if let (Some(cols), Some(series)) = (&layout.q_true, &mut log.q_true) {
                    series[i].push(value(cols[i])?);
                }
            }
        }
        if log.time.len() < MIN_ROWS {
            return Err(LogError::TooShort {
                file: file.to_owned(),
                rows: log.time.len(),
                need: MIN_ROWS,
            });
        }
        let period = log.period();
        for (k, w) in log.time.windows(2).enumerate() {
            let gap = w[1] - w[0];
            if gap > 1.5 * period {
                return Err(LogError::Gap {
                    file: file.to_owned(),
                    row: k + 2,
                    line: lines[k + 1],
                    gap,
                    period,
                });
            }
        }
        Ok(log)
    }

    /// The log of a simulated run, as `fuzzytrack run` would write it (measured angles,
    /// commands, currents and the true angles); `origin` names it.
    #[must_use]
    pub fn from_sim(log: &crate::sim::Log, origin: &str) -> Self {
        use crate::sim::Channel;
        let n = log.dof();
        let series = |c: Channel| (0..n).map(|i| log.series(c, i).to_vec()).collect();
        Self {
            origin: origin.to_owned(),
            format: LogFormat::Fuzzytrack,
            time: log.time().to_vec(),
            q_meas: series(Channel::QMeas),
            command: series(Channel::Command),
            current: Some(series(Channel::Current)),
            q_true: Some(series(Channel::Q)),
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.q_meas.len()
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there is no sample (never true of a log that was read).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The median sampling period [s].
    #[must_use]
    pub fn period(&self) -> f64 {
        let mut d: Vec<f64> = self.time.windows(2).map(|w| w[1] - w[0]).collect();
        if d.is_empty() {
            return 0.0;
        }
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }

    /// Length of the run, from the first to the last sample [s].
    #[must_use]
    pub fn duration(&self) -> f64 {
        match (self.time.first(), self.time.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The rows from `start` to `end` (exclusive), as a log of their own with the same origin
    /// (for splitting one run into fit and validation parts).
    #[must_use]
    pub fn slice(&self, start: usize, end: usize) -> Self {
        let cut = |v: &Vec<Vec<f64>>| v.iter().map(|s| s[start..end].to_vec()).collect();
        Self {
            origin: format!("{} rows {}-{}", self.origin, start + 1, end),
            format: self.format,
            time: self.time[start..end].to_vec(),
            q_meas: cut(&self.q_meas),
            command: cut(&self.command),
            current: self.current.as_ref().map(cut),
            q_true: self.q_true.as_ref().map(cut),
        }
    }
}

/// Finds the columns of the fuzzytrack or the plain format in `header`.
fn layout(header: &[String], file: &str, dof: usize) -> Result<Layout, LogError> {
    let find = |name: &str| header.iter().position(|h| h == name);
    let find_prefix = |prefix: &str| header.iter().position(|h| h.starts_with(prefix));
    let missing = |column: String, format: &str| LogError::MissingColumn {
        file: file.to_owned(),
        column,
        hint: format!(
            "read as {format}. A fuzzytrack log has t_s, q_meas_<i>_rad and \
             command_<i>_<unit>; a plain log has t, q<i> (or q<i>_deg) and u<i>, for joints \
             i = 1..{dof}. The header has: {}",
            shorten(header)
        ),
    };
    let fuzzytrack = find("t_s").is_some() && find("q_meas_1_rad").is_some();
    if fuzzytrack {
        let time = find("t_s").expect("checked");
        let mut q = Vec::new();
        let mut command = Vec::new();
        let mut current = Vec::new();
        let mut q_true = Vec::new();
        for i in 1..=dof {
            let name = format!("q_meas_{i}_rad");
            q.push((
                find(&name).ok_or_else(|| missing(name, "a fuzzytrack log"))?,
                1.0,
            ));
            let prefix = format!("command_{i}_");
            command.push(
                find_prefix(&prefix)
                    .ok_or_else(|| missing(format!("{prefix}<unit>"), "a fuzzytrack log"))?,
            );
            if let Some(c) = find(&format!("current_{i}_A")) {
                current.push(c);
            }
            if let Some(c) = find(&format!("q_{i}_rad")) {
                q_true.push(c);
            }
        }
        let extra = format!("q_meas_{}_rad", dof + 1);
        if find(&extra).is_some() {
            return Err(LogError::TooManyJoints {
                file: file.to_owned(),
                column: extra,
                dof,
            });
        }
        return Ok(Layout {
            format: LogFormat::Fuzzytrack,
            time,
            q,
            command,
            current: (current.len() == dof).then_some(current),
            q_true: (q_true.len() == dof).then_some(q_true),
        });
    }
    let time = find("t")
        .or_else(|| find("t_s"))
        .ok_or_else(|| missing("t".into(), "a plain log (no t_s and q_meas_1_rad columns)"))?;
    let mut q = Vec::new();
    let mut command = Vec::new();
    let mut current = Vec::new();
    for i in 1..=dof {
        let angle = find(&format!("q{i}"))
            .or_else(|| find(&format!("q{i}_rad")))
            .map(|c| (c, 1.0))
            .or_else(|| find(&format!("q{i}_deg")).map(|c| (c, 1f64.to_radians())))
            .ok_or_else(|| missing(format!("q{i}"), "a plain log"))?;
        q.push(angle);
        command
            .push(find(&format!("u{i}")).ok_or_else(|| missing(format!("u{i}"), "a plain log"))?);
        if let Some(c) = find(&format!("i{i}")) {
            current.push(c);
        }
    }
    for extra in [format!("q{}", dof + 1), format!("q{}_deg", dof + 1)] {
        if find(&extra).is_some() {
            return Err(LogError::TooManyJoints {
                file: file.to_owned(),
                column: extra,
                dof,
            });
        }
    }
    Ok(Layout {
        format: LogFormat::Plain,
        time,
        q,
        command,
        current: (current.len() == dof).then_some(current),
        q_true: None,
    })
}

/// The header, cut to a readable length.
fn shorten(header: &[String]) -> String {
    const MAX: usize = 12;
    let mut s = header
        .iter()
        .take(MAX)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ");
    if header.len() > MAX {
        s.push_str(&format!(", ... ({} columns)", header.len()));
    }
    if s.is_empty() {
        s = "nothing".into();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(rows: usize) -> String {
        let mut s = String::from("# a rig\nt,q1_deg,q2,u1,u2\n");
        for k in 0..rows {
            let t = k as f64 * 0.01;
            s.push_str(&format!("{t},{},{},1.0,-1.0\n", 10.0 * t, 0.5 * t));
        }
        s
    }

    #[test]
    fn plain_logs_convert_degrees() {
        let log = RunLog::parse(&plain(60), "a.csv", 2).unwrap();
        assert_eq!(log.format, LogFormat::Plain);
        assert_eq!(log.len(), 60);
        assert!((log.q_meas[0][10] - 1f64.to_radians()).abs() < 1e-15);
        assert!((log.q_meas[1][10] - 0.05).abs() < 1e-15);
        assert_eq!(log.command[1][3], -1.0);
        assert!((log.period() - 0.01).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_row_and_line() {
        let mut text = plain(60);
        text = text.replace("0.2,2,0.1,1.0,-1.0", "0.2,NaN,0.1,1.0,-1.0");
        let e = RunLog::parse(&text, "a.csv", 2).unwrap_err().to_string();
        // Data row 21 is on line 23 (a comment and the header before it).
        assert!(e.contains("a.csv: row 21 (line 23), column q1_deg"), "{e}");
        assert!(e.contains("not finite"), "{e}");
    }
}
