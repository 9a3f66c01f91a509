//! A run's time series, `timeseries-NAME.csv`, written as the run goes.
//!
//! [`CsvStream`] is a [`LogSink`]: each row is formatted at once into a buffer of
//! [`CHUNK`] bytes, which goes to the file whenever it is full, so that a run with files holds
//! the same memory for 10 s as for 10^5 s. The text is that of the whole log written at the
//! end (as the command line did before it streamed): a header of the columns of
//! [`fuzzytrack::scenario::report::timeseries_header`], then one line per sample, `t` and every
//! channel of every joint, then the controller's internal signals, each number in the shortest
//! form that reads back to the same `f64` (Rust's `{}`, see [`crate::float_text`]). So the file
//! loses nothing: [`replay_csv`] reads it back to the bit, `fuzzytrack identify` fits it, and
//! a replay of the same run compares byte for byte.
//!
//! `--log-every K` ([`LogEvery`]) thins the file to samples `0, K, 2K, ...`: each kept line is
//! the full file's line of that sample, byte for byte. Only the file is thinned: the measures
//! and the figures still see every sample (they are other sinks of the same run), and
//! `results.json` states the thinning.

use std::io::{BufRead, Write};
use std::path::Path;

use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, LogSink, Row};

use crate::float_text;

/// Bytes of text gathered before they are handed to the file.
pub const CHUNK: usize = 1 << 16;

/// `--log-every K`: how finely `run` and `compare` write their time series.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct LogEvery {
    /// Write every K-th sample to the time series (timeseries-NAME.csv: samples 0, K, 2K,
    /// ...), for a file K times smaller; the measures and the figures still use every
    /// sample, and results.json states K.
    #[arg(
        long = "log-every",
        value_name = "K",
        default_value = "1",
        value_parser = parse_every,
        allow_negative_numbers = true,
        conflicts_with = "no_files"
    )]
    pub every: usize,
}

/// A count of samples, 1 or more.
fn parse_every(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("0 keeps no sample: give 1 (every sample) or more".into()),
        Ok(k) => Ok(k),
        Err(_) => Err(format!(
            "{text:?} is not a whole number of samples: give 1 (every sample) or more"
        )),
    }
}

/// The CSV text of a run's rows, streamed to `out`.
pub struct CsvStream<'a, W: Write> {
    out: W,
    scenario: &'a Scenario,
    /// Every how many rows one is written (1: every row).
    every: usize,
    /// Rows seen so far.
    rows: usize,
    text: Vec<u8>,
    /// The first write that failed; nothing is written after it.
    error: Option<std::io::Error>,
}

impl<'a, W: Write> CsvStream<'a, W> {
    /// A stream of the time series of a run of `scenario` into `out`, every row.
    pub fn new(out: W, scenario: &'a Scenario) -> Self {
        Self::every(out, scenario, 1)
    }

    /// A stream of rows `0, every, 2 every, ...` of a run of `scenario` into `out`.
    ///
    /// # Panics
    /// If `every` is 0.
    pub fn every(out: W, scenario: &'a Scenario, every: usize) -> Self {
        assert!(every > 0, "a time series keeps at least every row");
        Self {
            out,
            scenario,
            every,
            rows: 0,
            text: Vec::with_capacity(CHUNK + 4096),
            error: None,
        }
    }

    /// Writes what is left and returns the writer, or the first error.
    ///
    /// # Errors
    /// The first write that failed.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.hand_over();
        if let Some(e) = self.error {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }

    fn hand_over(&mut self) {
        if self.error.is_none()
            && let Err(e) = self.out.write_all(&self.text)
        {
            self.error = Some(e);
        }
        self.text.clear();
    }
}

impl<W: Write> LogSink for CsvStream<'_, W> {
    /// The header line.
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        self.rows = 0;
        let header =
            fuzzytrack::scenario::report::timeseries_header(self.scenario, dof, internal_names);
        self.text.extend_from_slice(header.join(",").as_bytes());
        self.text.push(b'\n');
    }

    /// The row's line (if it is one of the rows kept); the buffer goes to the file once it
    /// holds [`CHUNK`] bytes.
    fn record(&mut self, row: &Row<'_>) {
        let kept = self.rows.is_multiple_of(self.every);
        self.rows += 1;
        if !kept {
            return;
        }
        let text = &mut self.text;
        float_text::push_display(text, row.t);
        for values in row.channels() {
            for &v in *values {
                text.push(b',');
                float_text::push_display(text, v);
            }
        }
        for &v in row.internals() {
            text.push(b',');
            float_text::push_display(text, v);
        }
        text.push(b'\n');
        if text.len() >= CHUNK {
            self.hand_over();
        }
    }
}

/// Reads the time series at `path` (as [`CsvStream`] wrote it for a run of `dof` joints whose
/// controller has `internal_names`) back into `sink`, row by row, every value to the bit, in
/// memory that does not depend on the file's length.
///
/// # Errors
/// The file cannot be read, or a line is not a row of such a run (the message names the
/// line).
pub fn replay_csv<S: LogSink + ?Sized>(
    path: &Path,
    dof: usize,
    internal_names: &'static [&'static str],
    sink: &mut S,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = std::io::BufReader::with_capacity(CHUNK, file).lines();
    lines
        .next()
        .transpose()
        .with_context(|| format!("cannot read {}", path.display()))?;
    let channels = Channel::ALL.len() * dof;
    let width = 1 + channels + internal_names.len() * dof;
    let mut values = Vec::with_capacity(width);
    sink.begin(dof, internal_names);
    for (number, line) in lines.enumerate() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        values.clear();
        for field in line.split(',') {
            values.push(field.parse::<f64>().with_context(|| {
                format!(
                    "{}:{}: {field:?} is not a number",
                    path.display(),
                    number + 2
                )
            })?);
        }
        anyhow::ensure!(
            values.len() == width,
            "{}:{}: {} values, not the {width} of a row",
            path.display(),
            number + 2,
            values.len()
        );
        let row = Row::from_flat(
            values[0],
            dof,
            &values[1..=channels],
            &values[1 + channels..],
        );
        sink.record(&row);
    }
    Ok(())
}
