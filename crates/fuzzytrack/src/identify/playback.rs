//! A controller that plays back logged commands: the input of an output-error fit.
//!
//! At the sampling instant `t` it outputs the command of the last logged row at or before
//! `t` (times relative to the log's first row), a zero-order hold of the log: on the same
//! sampling grid as the log, sample `k` of the simulation gets row `k`. What the controller
//! sees (measured angles, reference) is ignored: the commands are the experiment's input.

use crate::control::{ControlInput, Controller};

/// Logged commands played back by time.
#[derive(Debug, Clone)]
pub struct Playback {
    /// Row times relative to the first row [s].
    time: Vec<f64>,
    /// Commands per joint [drive unit].
    command: Vec<Vec<f64>>,
    /// Tolerance on "at or before" [s]: a millionth of the sampling period.
    tol: f64,
    cursor: usize,
}

impl Playback {
    /// Plays back `command[joint][row]` at `time[row]` [s] (any origin; strictly increasing).
    ///
    /// # Panics
    /// When there is no row, or a joint's series does not have one value per row.
    #[must_use]
    pub fn new(time: &[f64], command: &[Vec<f64>]) -> Self {
        assert!(!time.is_empty(), "a playback needs at least one row");
        assert!(command.iter().all(|c| c.len() == time.len()));
        let t0 = time[0];
        let period = if time.len() > 1 {
            (time[time.len() - 1] - t0) / (time.len() - 1) as f64
        } else {
            1.0
        };
        Self {
            time: time.iter().map(|t| t - t0).collect(),
            command: command.to_vec(),
            tol: 1e-6 * period,
            cursor: 0,
        }
    }
}

impl Controller for Playback {
    fn name(&self) -> &str {
        "playback"
    }

    fn dof(&self) -> usize {
        self.command.len()
    }

    fn reset(&mut self) {
        self.cursor = 0;
    }

    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        while self.cursor + 1 < self.time.len() && self.time[self.cursor + 1] <= input.t + self.tol
        {
            self.cursor += 1;
        }
        for (c, series) in command.iter_mut().zip(&self.command) {
            *c = series[self.cursor];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_the_last_row_at_or_before_the_instant() {
        let mut p = Playback::new(&[5.0, 5.1, 5.2], &[vec![1.0, 2.0, 3.0]]);
        let mut out = [0.0];
        let at = |t: f64| ControlInput {
            t,
            dt: 0.05,
            q_ref: &[0.0],
            qd_ref: &[0.0],
            qdd_ref: &[0.0],
            q_meas: &[0.0],
            qd_est: &[0.0],
        };
        let mut seen = Vec::new();
        for t in [0.0, 0.05, 0.1, 0.15, 0.2, 0.3] {
            p.update(&at(t), &mut out);
            seen.push(out[0]);
        }
        assert_eq!(seen, vec![1.0, 1.0, 2.0, 2.0, 3.0, 3.0]);
        p.reset();
        p.update(&at(0.0), &mut out);
        assert_eq!(out[0], 1.0);
    }
}
