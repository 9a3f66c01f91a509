//! The sampled-data simulation: the [`ControlLoop`] (controller side) against the digital
//! [`Twin`] (plant side), recording into a preallocated [`Log`].
//!
//! One control period `k`, at `t_k = k T` (Drake's discrete-time update, written out; steps
//! 1 and 4-8 are the twin's `read` and `write`, 2-3 the loop's, see [`control_loop`]):
//!
//! ```text
//! 1. sensors:    q_meas,k = ADC(pot(q(t_k)))         qd_est,k = differentiator(q_meas)
//! 2. reference:  q_ref(t_k), qd_ref(t_k), qdd_ref(t_k)
//! 3. controller: u_k = C(q_meas,k, qd_est,k, reference)     (sees nothing else)
//! 4. delay:      applied = u_k,  or u_(k-1) with a one-sample computation delay (u_(-1) = 0)
//! 5. hold:       v = drive(DAC(applied)) held on [t_k, t_(k+1))   (zero-order hold)
//! 6. record:     one row of the log
//! 7. plant:      integrate x over [t_k, t_(k+1)) in `substeps` fixed steps
//! 8. check:      non-finite state or runaway ends the run, keeping the log so far
//! ```
//!
//! [`Simulation::new`] validates everything and allocates every buffer; [`Simulation::run`]
//! then allocates nothing (beyond, once, room for a controller's internal signals) and
//! reports how the run ended in an [`Outcome`]. `fuzzytrack compare`, `run` and `sweep` run
//! this; `fuzzytrack control` runs the same [`ControlLoop`] against real time and real
//! hardware.

pub mod control_loop;
pub mod integrator;
pub mod log;
pub mod outcome;
pub mod plant;

pub use control_loop::{ControlLoop, LogSink, NoLog, ReadPhase, Reads, Row, StartError};
pub use integrator::{Integrator, IntegratorWorkspace};
pub use log::{Channel, Log};
pub use outcome::{DivergenceCause, Outcome, StopReason};
pub use plant::{Plant, PlantData, StateLayout, TwoLink, TwoLinkOf};

use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::Controller;
use crate::error::{ParamError, check};
use crate::hardware::Twin;
use crate::model::Dynamics;
use crate::rig::RigParams;
use crate::safety::SafetyConfig;
use crate::trajectory::Trajectory;

/// Settings of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Control period `T` [s]. The paper's: 1 ms.
    pub period: f64,
    /// Integration steps per control period (the integration step is `T / substeps`).
    pub substeps: usize,
    /// Integration method.
    pub integrator: Integrator,
    /// Apply each command one period late (a one-sample computation delay).
    pub computation_delay: bool,
    /// Length of the run [s].
    pub duration: f64,
    /// `|q_i|` above which the run is stopped as a runaway [rad].
    pub runaway_position: f64,
    /// `|qd_i|` above which the run is stopped as a runaway [rad/s].
    pub runaway_velocity: f64,
    /// Seed of the sensor-noise generator (ChaCha8).
    pub seed: u64,
}

impl SimConfig {
    /// The paper's experiment: 1 ms period, 10 s, RK4 with four steps per period (0.25 ms;
    /// halving it changes the paper's measures by less than 1e-6 rad, see
    /// `tests/sim_step_halving.rs`).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            period: 1e-3,
            substeps: 4,
            integrator: Integrator::Rk4,
            computation_delay: false,
            duration: 10.0,
            runaway_position: 10.0,
            runaway_velocity: 100.0,
            seed: 1,
        }
    }

    /// Number of control samples in a run.
    #[must_use]
    pub fn samples(&self) -> usize {
        (self.duration / self.period).round() as usize
    }

    /// Validates the settings.
    ///
    /// # Errors
    /// A [`ParamError`] naming the setting: the first of [`SimConfig::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }

    /// Every rule the settings break, each naming its setting (empty when they are valid),
    /// so that a scenario's author sees them all at once.
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Vec::new();
        let period = check::positive("period", self.period).map_err(|e| out.push(e));
        let duration = check::positive("duration", self.duration).map_err(|e| out.push(e));
        if self.substeps == 0 || self.substeps > 100_000 {
            out.push(ParamError::new(
                "substeps",
                self.substeps,
                "must lie between 1 and 100000",
            ));
        }
        if period.is_ok() && duration.is_ok() {
            if self.duration < self.period {
                out.push(ParamError::new(
                    "duration",
                    self.duration,
                    format!("must be at least one control period ({} s)", self.period),
                ));
            } else if self.samples() > 100_000_000 {
                out.push(ParamError::new(
                    "duration",
                    self.duration,
                    "gives more than 1e8 samples; lengthen the period or shorten the run",
                ));
            }
        }
        for (key, value) in [
            ("runaway_position", self.runaway_position),
            ("runaway_velocity", self.runaway_velocity),
        ] {
            if let Err(e) = check::positive(key, value) {
                out.push(e);
            }
        }
        out
    }
}

/// Initial state of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Joint positions [rad].
    pub q: Vec<f64>,
    /// Joint velocities [rad/s].
    pub qd: Vec<f64>,
}

impl InitialState {
    /// The paper's: `q(0) = (10°, -10°)`, at rest.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            q: vec![10f64.to_radians(), -10f64.to_radians()],
            qd: vec![0.0, 0.0],
        }
    }
}

/// A mismatch between the simulation and the controller handed to [`Simulation::run`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("controller {name} drives {controller} joints but the plant has {plant}")]
pub struct DofMismatch {
    /// The controller's name.
    pub name: String,
    /// Joints of the controller.
    pub controller: usize,
    /// Joints of the plant.
    pub plant: usize,
}

/// A ready-to-run closed loop in simulation: the digital twin as the hardware, a
/// [`ControlLoop`] and a preallocated [`Log`].
#[derive(Debug, Clone)]
pub struct Simulation<D: Dynamics> {
    twin: Twin<D>,
    control: ControlLoop,
    log: Log,
}

impl<D: Dynamics> Simulation<D> {
    /// Validates the rig, the reference, the initial state and the settings against the
    /// robot, and allocates every buffer of the loop (the log's, at the first
    /// [`Simulation::run`]). No safety supervision (see
    /// [`Simulation::with_safety`]).
    ///
    /// # Errors
    /// A [`ParamError`] whose key names the part: `rig.joint[i]...`, `trajectory`,
    /// `initial.q`, `sim.period`, ...
    pub fn new(
        robot: D,
        rig: RigParams,
        trajectory: Trajectory,
        initial: InitialState,
        config: SimConfig,
    ) -> Result<Self, ParamError> {
        let n = robot.dof();
        let samples = config.samples();
        let period = config.period;
        let twin = Twin::new(robot, rig, initial, config)?;
        let control = ControlLoop::new(n, trajectory, period, samples, SafetyConfig::default())?;
        Ok(Self {
            twin,
            control,
            // Sized by the first `run` that records into it: a run into another sink
            // (`run_into`) needs no room for its samples.
            log: Log::with_capacity(n, 0),
        })
    }

    /// The same loop under the safety supervisor configured by `safety`.
    ///
    /// # Errors
    /// A [`ParamError`] whose key starts with `safety`.
    pub fn with_safety(mut self, safety: SafetyConfig) -> Result<Self, ParamError> {
        self.control = ControlLoop::new(
            self.control.dof(),
            self.control.trajectory().clone(),
            self.control.period(),
            self.control.samples(),
            safety,
        )?;
        Ok(self)
    }

    /// The plant.
    pub fn plant(&self) -> &Plant<D> {
        self.twin.plant()
    }

    /// The digital twin (the loop's hardware).
    pub fn twin(&self) -> &Twin<D> {
        &self.twin
    }

    /// The controller side of the loop.
    pub fn control_loop(&self) -> &ControlLoop {
        &self.control
    }

    /// The reference.
    pub fn trajectory(&self) -> &Trajectory {
        self.control.trajectory()
    }

    /// The settings.
    pub fn config(&self) -> &SimConfig {
        self.twin.config()
    }

    /// The initial state.
    pub fn initial(&self) -> &InitialState {
        self.twin.initial()
    }

    /// The log of the last run.
    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The plant state at the end of the last run.
    pub fn state(&self) -> &[f64] {
        self.twin.state()
    }

    /// Runs the closed loop from the initial state with `controller` (reset first), recording
    /// every sample. Repeatable: the noise generator restarts from the seed.
    ///
    /// # Errors
    /// [`DofMismatch`] when the controller drives a different number of joints (checked before
    /// anything runs).
    pub fn run<C: Controller + ?Sized>(
        &mut self,
        controller: &mut C,
    ) -> Result<Outcome, DofMismatch> {
        self.size_log();
        run_into_until(
            &mut self.control,
            &mut self.twin,
            controller,
            &mut self.log,
            None,
        )
    }

    /// [`run`](Self::run), stopped early when `cancel` is set: the flag is read every
    /// [`CANCEL_POLL_PERIODS`] periods, and a run that sees it set ends as
    /// [`Outcome::Stopped`] ([`StopReason::Cancelled`]) with the log up to that period. Set
    /// it from another thread (a Ctrl-C handler, a watcher, a deadline). Until then the run is
    /// the same, to the bit, as [`run`](Self::run); it does not allocate either.
    ///
    /// # Errors
    /// [`DofMismatch`], as [`run`](Self::run).
    pub fn run_until<C: Controller + ?Sized>(
        &mut self,
        controller: &mut C,
        cancel: &AtomicBool,
    ) -> Result<Outcome, DofMismatch> {
        self.size_log();
        let (control, twin, log) = (&mut self.control, &mut self.twin, &mut self.log);
        run_into_until(control, twin, controller, log, Some(cancel))
    }

    /// Runs the closed loop as [`run`](Self::run) does, handing every row to `sink` instead
    /// of the simulation's own log (left as it was): with a sink that keeps no samples, such
    /// as [`crate::metrics::OnlineMetrics`], the run's memory does not depend on its length.
    /// With `cancel`, stopped early as [`run_until`](Self::run_until).
    ///
    /// # Errors
    /// [`DofMismatch`], as [`run`](Self::run).
    pub fn run_into<C: Controller + ?Sized, S: LogSink + ?Sized>(
        &mut self,
        controller: &mut C,
        sink: &mut S,
        cancel: Option<&AtomicBool>,
    ) -> Result<Outcome, DofMismatch> {
        run_into_until(&mut self.control, &mut self.twin, controller, sink, cancel)
    }

    /// The controller side and the twin, each borrowed mutably (a runner that drives the
    /// loop's phases itself, such as the study's lockstep).
    pub fn parts_mut(&mut self) -> (&mut ControlLoop, &mut Twin<D>) {
        (&mut self.control, &mut self.twin)
    }

    /// Makes room in the log for a whole run (once).
    fn size_log(&mut self) {
        let samples = self.control.samples();
        if self.log.capacity() < samples {
            self.log = Log::with_capacity(self.control.dof(), samples);
        }
    }
}

/// The loop against the twin into `sink`, polling `cancel` (if any) every
/// [`CANCEL_POLL_PERIODS`] periods.
fn run_into_until<D: Dynamics, C: Controller + ?Sized, S: LogSink + ?Sized>(
    control: &mut ControlLoop,
    twin: &mut Twin<D>,
    controller: &mut C,
    sink: &mut S,
    cancel: Option<&AtomicBool>,
) -> Result<Outcome, DofMismatch> {
    let Some(cancel) = cancel else {
        return control.run(controller, twin, sink).map_err(dof_mismatch);
    };
    control
        .start(controller, twin, sink)
        .map_err(dof_mismatch)?;
    let mut periods = 0u64;
    loop {
        if let Some(outcome) = control.step(controller, twin, sink) {
            return Ok(outcome);
        }
        periods += 1;
        if periods.is_multiple_of(CANCEL_POLL_PERIODS) && cancel.load(Ordering::Relaxed) {
            let stopped = Outcome::Stopped {
                time: control.next_time(),
                reason: StopReason::Cancelled,
            };
            return Ok(control.stop(twin, sink, stopped));
        }
    }
}

/// Periods between two reads of the flag of [`Simulation::run_until`] (a few ms of
/// computing on the paper's arm).
pub const CANCEL_POLL_PERIODS: u64 = 1024;

/// The loop's refusal to start, for a simulation whose twin always matches and activates.
fn dof_mismatch(e: StartError) -> DofMismatch {
    match e {
        StartError::DofMismatch {
            name,
            controller,
            dof,
        } => DofMismatch {
            name,
            controller,
            plant: dof,
        },
        e => unreachable!("the twin matches the loop and always activates: {e}"),
    }
}
