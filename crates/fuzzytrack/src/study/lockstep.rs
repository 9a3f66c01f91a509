//! Four trials in lockstep: their twins' integration, the expensive part of a run, in the four
//! lanes of AVX2 registers ([`crate::hardware::twin_lanes`]).
//!
//! A group is up to four trials. For each controller in turn, each trial of the group has its
//! own control loop, controller, twin and measures, and every period runs
//!
//! ```text
//! for each trial still running: read (sensors), update (supervisor, reference, controller,
//!                               write: DAC, drive, current; the integration is deferred)
//! the group's twins:            integrate the period together, check each for divergence
//! ```
//!
//! which is each trial's own sequence of operations, in its own order: a trial's results do
//! not depend on the group it ran in, its lane, or whether it ran alone ([`Study::run_trial`]),
//! to the bit. A trial that ends early (diverged, tripped) leaves the group; the others go on.

use std::sync::atomic::{AtomicBool, Ordering};

use super::{ControllerRun, Study, StudyError, TrialResult};
use crate::control::Controller;
use crate::hardware::twin_lanes::TwinLanes;
use crate::hardware::{HardwareError, Twin};
use crate::metrics::OnlineMetrics;
use crate::model::Robot;
use crate::sim::{
    CANCEL_POLL_PERIODS, ControlLoop, LogSink, Outcome, ReadPhase, Simulation, StopReason,
};

/// Trials per group: the lanes of an AVX2 register of `f64`.
pub const LANES: usize = 4;

impl Study {
    /// Runs every controller on each trial of `trials` (at most [`LANES`]) in lockstep, as
    /// [`Study::run_trial`] runs it alone: the same results to the bit, in the order of
    /// `trials`. `None` when `cancel` is set before the group ends.
    ///
    /// # Errors
    /// [`StudyError::InvalidTrial`] for the first trial (in `trials` order) that is not a valid
    /// scenario.
    ///
    /// # Panics
    /// With more than [`LANES`] trials.
    pub fn run_group(
        &self,
        trials: &[usize],
        cancel: Option<&AtomicBool>,
    ) -> Result<Option<Vec<TrialResult>>, StudyError> {
        assert!(trials.len() <= LANES, "at most {LANES} trials in lockstep");
        let built = trials
            .iter()
            .map(|&k| self.trial_scenario(k))
            .collect::<Result<Vec<_>, _>>()?;
        let mut sims: Vec<Simulation<Robot>> = built.iter().map(|(_, s)| s.simulation()).collect();
        let lanes = TwinLanes::new(&sims.iter().map(Simulation::twin).collect::<Vec<_>>());
        let mut runs: Vec<Vec<ControllerRun>> = built.iter().map(|_| Vec::new()).collect();
        for c in 0..self.scenario.controllers.len() {
            let mut controllers: Vec<_> = built
                .iter()
                .map(|(_, s)| {
                    s.controllers[c]
                        .instantiate()
                        .expect("validated with the trial's scenario")
                })
                .collect();
            let mut sinks: Vec<OnlineMetrics> = built
                .iter()
                .map(|(_, s)| OnlineMetrics::new(s.sim.period, &s.command_limits(), &s.metrics))
                .collect();
            let Some(outcomes) = lockstep(&mut sims, &mut controllers, &mut sinks, &lanes, cancel)
            else {
                return Ok(None);
            };
            for (((run, (_, s)), outcome), sink) in
                runs.iter_mut().zip(&built).zip(outcomes).zip(&sinks)
            {
                run.push(ControllerRun {
                    name: s.controllers[c].name.clone(),
                    outcome,
                    metrics: sink.finish(),
                });
            }
        }
        Ok(Some(
            built
                .into_iter()
                .zip(runs)
                .map(|((draws, _), runs)| TrialResult { draws, runs })
                .collect(),
        ))
    }
}

/// One controller's runs on the group's simulations, in lockstep; `None` when cancelled.
fn lockstep<C: Controller, S: LogSink>(
    sims: &mut [Simulation<Robot>],
    controllers: &mut [C],
    sinks: &mut [S],
    lanes: &TwinLanes,
    cancel: Option<&AtomicBool>,
) -> Option<Vec<Outcome>> {
    let (mut loops, mut twins): (Vec<&mut ControlLoop>, Vec<&mut Twin<Robot>>) =
        sims.iter_mut().map(Simulation::parts_mut).unzip();
    let n = loops.len();
    let mut outcomes: Vec<Option<Outcome>> = vec![None; n];
    for i in 0..n {
        twins[i].set_deferred(true);
        loops[i]
            .start(&mut controllers[i], &mut *twins[i], &mut sinks[i])
            .expect("the twin matches the loop and always activates");
    }
    let mut periods = 0u64;
    let result = loop {
        // Each running trial's period up to its write; the update's outcome is final unless
        // the deferred integration then fails.
        let mut updated: [Option<Option<Outcome>>; LANES] = [None, None, None, None];
        for i in 0..n {
            if outcomes[i].is_some() {
                continue;
            }
            let (control, twin, sink) = (&mut *loops[i], &mut *twins[i], &mut sinks[i]);
            match control.read(twin, sink) {
                ReadPhase::Fresh => {
                    updated[i] = Some(control.update(&mut controllers[i], twin, sink))
                }
                ReadPhase::Stale => {}
                ReadPhase::Ended(o) => outcomes[i] = Some(o),
            }
        }
        let mut integrated = lanes.finish(&mut twins);
        for i in 0..n {
            let Some(update) = updated[i].take() else {
                continue;
            };
            outcomes[i] = match (integrated[i].take(), update) {
                // No write (a non-finite command), or the write's period went well.
                (None | Some(Ok(())), update) => update,
                // The write failed: the loop ends on it as `update` would have, unless the
                // update had ended the run for another reason (a trip).
                (Some(Err(e)), None) => {
                    let o = diverged(e);
                    Some(loops[i].stop(&mut *twins[i], &mut sinks[i], o))
                }
                (Some(Err(e)), Some(Outcome::Completed)) => Some(diverged(e)),
                (Some(Err(_)), Some(o)) => Some(o),
            };
        }
        if outcomes.iter().all(Option::is_some) {
            break Some(outcomes.into_iter().map(Option::unwrap).collect());
        }
        periods += 1;
        if periods.is_multiple_of(CANCEL_POLL_PERIODS)
            && cancel.is_some_and(|c| c.load(Ordering::Relaxed))
        {
            for i in 0..n {
                if outcomes[i].is_none() {
                    let stopped = Outcome::Stopped {
                        time: loops[i].next_time(),
                        reason: StopReason::Cancelled,
                    };
                    loops[i].stop(&mut *twins[i], &mut sinks[i], stopped);
                }
            }
            break None;
        }
    };
    for twin in &mut twins {
        twin.set_deferred(false);
    }
    result
}

/// The outcome of a failed integration (what the loop makes of a failed write).
fn diverged(e: HardwareError) -> Outcome {
    match e {
        HardwareError::Diverged { time, joint, cause } => Outcome::Diverged { time, joint, cause },
        e => unreachable!("the twin's integration fails only by diverging: {e}"),
    }
}
