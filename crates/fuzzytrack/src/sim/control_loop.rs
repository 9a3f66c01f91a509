//! The controller side of the loop: one period from a sensor sample to a command.
//!
//! A [`ControlLoop`] holds the reference, the safety supervisor and every buffer; the
//! controller, the hardware and the log sink are handed to it, so that each is a type
//! parameter (static dispatch, `?Sized` allowed for `dyn`). One period `k`:
//!
//! ```text
//! 1. read        sample_k = hardware.read()             (measured q, estimated qd, k)
//!                the row of period k-1 is complete now (what the hardware applied) -> sink
//! 2. supervise   sensor plausibility, position, velocity            (safety, may trip)
//! 3. reference   q_ref(t_k), qd_ref(t_k), qdd_ref(t_k)
//! 4. supervise   tracking error                                     (may trip)
//! 5. controller  u_k = C(q_meas,k, qd_est,k, reference)   (a non-finite u ends the run)
//! 6. supervise   slew and limit of u_k                    (clamp or trip)
//! 7. write       hardware.write(u_k)        (the twin integrates one period here)
//! 8. stage       the row of period k, completed at the next read or at the end
//! ```
//!
//! A trip replaces u_k by the safe command, writes it, stages the row and ends the run. Any
//! end (completed, diverged, tripped, a hardware fault, a stop from outside) completes the
//! last row with [`Hardware::last_applied`] and deactivates the hardware with the safe
//! command. After [`ControlLoop::start`], nothing allocates.

use super::log::Channel;
use super::{DivergenceCause, Outcome};
use crate::control::{ControlInput, Controller};
use crate::error::ParamError;
use crate::hardware::{Applied, Hardware, HardwareError, Reading, Report, Sample};
use crate::safety::{SafetyConfig, Supervisor, Trip};
use crate::trajectory::Trajectory;

/// One complete row of the log: time, every [`Channel`] of every joint, then the controller's
/// internal signals. Borrowed from the loop's buffers: recording it copies only what the sink
/// keeps.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// Sample time `t_k` [s].
    pub t: f64,
    /// Per channel, in [`Channel::ALL`] order, one value per joint.
    channels: [&'a [f64]; CHANNELS],
    internals: &'a [f64],
}

const CHANNELS: usize = Channel::ALL.len();

impl<'a> Row<'a> {
    /// A row from the values of each channel (in [`Channel::ALL`] order, one per joint) and
    /// the internals (`k * dof + joint` order).
    #[must_use]
    pub fn new(t: f64, channels: [&'a [f64]; CHANNELS], internals: &'a [f64]) -> Self {
        Self {
            t,
            channels,
            internals,
        }
    }

    /// A row from one flat slice: every channel in [`Channel::ALL`] order, `dof` values each.
    #[must_use]
    pub fn from_flat(t: f64, dof: usize, values: &'a [f64], internals: &'a [f64]) -> Self {
        debug_assert_eq!(values.len(), CHANNELS * dof);
        let mut channels: [&[f64]; CHANNELS] = [&[]; CHANNELS];
        for (c, chunk) in channels.iter_mut().zip(values.chunks_exact(dof.max(1))) {
            *c = chunk;
        }
        Self::new(t, channels, internals)
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.channels[0].len()
    }

    /// The values of `channel`, one per joint.
    #[inline]
    #[must_use]
    pub fn channel(&self, channel: Channel) -> &'a [f64] {
        self.channels[channel as usize]
    }

    /// The values of every channel, in [`Channel::ALL`] order, one per joint each.
    #[inline]
    #[must_use]
    pub fn channels(&self) -> &[&'a [f64]; CHANNELS] {
        &self.channels
    }

    /// The controller's internal signals, `k * dof + joint`.
    #[must_use]
    pub fn internals(&self) -> &'a [f64] {
        self.internals
    }
}

/// What a sink reads of each row beyond the values the loop holds anyway, so that the loop
/// computes only that: the true errors ([`Channel::E`], [`Channel::Ed`]) and the controller's
/// internal signals. A sink that does not read them sees unspecified values there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reads {
    /// The true errors `e = q_ref - q`, `ed = qd_ref - qd`.
    pub errors: bool,
    /// The controller's internal signals ([`Row::internals`]).
    pub internals: bool,
}

impl Reads {
    /// Every value of the row.
    pub const ALL: Self = Self {
        errors: true,
        internals: true,
    };

    /// Nothing beyond the values the loop holds anyway.
    pub const NOTHING: Self = Self {
        errors: false,
        internals: false,
    };

    /// What either reads.
    #[must_use]
    pub fn or(self, other: Self) -> Self {
        Self {
            errors: self.errors || other.errors,
            internals: self.internals || other.internals,
        }
    }
}

/// Where the loop's rows go: the preallocated [`Log`](super::Log), a lock-free ring drained by
/// another thread, a streaming writer.
pub trait LogSink {
    /// Called once before a run, with its joint count and the controller's internal signal
    /// names. May allocate.
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]);

    /// One row, once complete. Must not allocate, lock or block.
    fn record(&mut self, row: &Row<'_>);

    /// What this sink reads of a row (asked once, at the start of a run): every value unless
    /// it says otherwise.
    fn reads(&self) -> Reads {
        Reads::ALL
    }
}

/// A sink that keeps nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoLog;

impl LogSink for NoLog {
    fn begin(&mut self, _dof: usize, _internal_names: &'static [&'static str]) {}
    fn record(&mut self, _row: &Row<'_>) {}
    fn reads(&self) -> Reads {
        Reads::NOTHING
    }
}

/// Both sinks, each given every row (the measures of a run and its streamed time series, for
/// instance).
impl<A: LogSink, B: LogSink> LogSink for (A, B) {
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        self.0.begin(dof, internal_names);
        self.1.begin(dof, internal_names);
    }

    #[inline]
    fn record(&mut self, row: &Row<'_>) {
        self.0.record(row);
        self.1.record(row);
    }

    fn reads(&self) -> Reads {
        self.0.reads().or(self.1.reads())
    }
}

/// A borrowed sink.
impl<S: LogSink + ?Sized> LogSink for &mut S {
    fn begin(&mut self, dof: usize, internal_names: &'static [&'static str]) {
        (**self).begin(dof, internal_names);
    }

    #[inline]
    fn record(&mut self, row: &Row<'_>) {
        (**self).record(row);
    }

    fn reads(&self) -> Reads {
        (**self).reads()
    }
}

/// What the first half of a period found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReadPhase {
    /// A fresh sample: go on with [`ControlLoop::update`].
    Fresh,
    /// Nothing new this period; nothing to write.
    Stale,
    /// The run has ended (the hardware is deactivated, the log complete).
    Ended(Outcome),
}

/// Why [`ControlLoop::start`] refused to run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StartError {
    /// The controller and the loop drive different joint counts.
    #[error("controller {name} drives {controller} joints but the loop has {dof}")]
    DofMismatch {
        /// The controller's name.
        name: String,
        /// Its joints.
        controller: usize,
        /// The loop's.
        dof: usize,
    },
    /// The hardware has a different joint count.
    #[error("the hardware {name} has {hardware} joints but the loop has {dof}")]
    HardwareDof {
        /// The hardware's name.
        name: String,
        /// Its joints.
        hardware: usize,
        /// The loop's.
        dof: usize,
    },
    /// The hardware could not be activated.
    #[error("{0}")]
    Hardware(HardwareError),
}

/// The controller side of the loop: reference, safety supervisor and buffers.
#[derive(Debug, Clone)]
pub struct ControlLoop {
    dof: usize,
    period: f64,
    samples: usize,
    trajectory: Trajectory,
    supervisor: Supervisor,
    sample: Sample,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    qdd_ref: Vec<f64>,
    command: Vec<f64>,
    safe: Vec<f64>,
    e: Vec<f64>,
    ed: Vec<f64>,
    applied: Applied,
    internals: Vec<f64>,
    n_internals: usize,
    /// What the sink of the current run reads ([`LogSink::reads`]).
    reads: Reads,
    /// The row of a period whose applied values come later ([`Report::Later`]): every
    /// channel flat, then the internals.
    staged_row: Vec<f64>,
    staged: Option<f64>,
    /// Period index of the next sample expected.
    next_k: u64,
}

impl ControlLoop {
    /// A loop for `dof` joints following `trajectory` at `period` [s] for `samples` periods,
    /// supervised by `safety`.
    ///
    /// # Errors
    /// A [`ParamError`]: `trajectory` (joint count), `sim.period`, `safety.*`.
    pub fn new(
        dof: usize,
        trajectory: Trajectory,
        period: f64,
        samples: usize,
        safety: SafetyConfig,
    ) -> Result<Self, ParamError> {
        crate::error::check::len("trajectory", trajectory.dof(), dof)?;
        crate::error::check::positive("sim.period", period)?;
        let supervisor = Supervisor::new(safety, dof, period).map_err(|e| e.within("safety"))?;
        Ok(Self {
            dof,
            period,
            samples,
            trajectory,
            supervisor,
            sample: Sample::new(dof),
            q_ref: vec![0.0; dof],
            qd_ref: vec![0.0; dof],
            qdd_ref: vec![0.0; dof],
            command: vec![0.0; dof],
            safe: vec![0.0; dof],
            e: vec![0.0; dof],
            ed: vec![0.0; dof],
            applied: Applied::new(dof),
            internals: Vec::new(),
            n_internals: 0,
            reads: Reads::ALL,
            staged_row: Vec::new(),
            staged: None,
            next_k: 0,
        })
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Control period `T` [s].
    #[must_use]
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Periods in a run.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The reference.
    #[must_use]
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The supervisor (its settings, its clamp count).
    #[must_use]
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// The last sample read.
    #[must_use]
    pub fn sample(&self) -> &Sample {
        &self.sample
    }

    /// Period index of the next sample expected.
    #[must_use]
    pub fn next_k(&self) -> u64 {
        self.next_k
    }

    /// Time of the next period expected [s].
    #[must_use]
    pub fn next_time(&self) -> f64 {
        self.next_k as f64 * self.period
    }

    /// Runs a whole closed loop: [`start`](Self::start), [`step`](Self::step) until the run
    /// ends, then the end. The hardware must be configured.
    ///
    /// # Errors
    /// A [`StartError`] when the run cannot start (nothing ran).
    pub fn run<C, H, S>(
        &mut self,
        controller: &mut C,
        hardware: &mut H,
        sink: &mut S,
    ) -> Result<Outcome, StartError>
    where
        C: Controller + ?Sized,
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        self.start(controller, hardware, sink)?;
        loop {
            if let Some(outcome) = self.step(controller, hardware, sink) {
                return Ok(outcome);
            }
        }
    }

    /// Prepares a run: checks the joint counts, resets the controller and the supervisor,
    /// sizes the buffers for the controller's internal signals (the only allocation), opens
    /// the sink and activates the hardware.
    ///
    /// # Errors
    /// A [`StartError`]; nothing ran, the hardware is not active.
    pub fn start<C, H, S>(
        &mut self,
        controller: &mut C,
        hardware: &mut H,
        sink: &mut S,
    ) -> Result<(), StartError>
    where
        C: Controller + ?Sized,
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        if controller.dof() != self.dof {
            return Err(StartError::DofMismatch {
                name: controller.name().to_owned(),
                controller: controller.dof(),
                dof: self.dof,
            });
        }
        if hardware.dof() != self.dof {
            return Err(StartError::HardwareDof {
                name: hardware.name().to_owned(),
                hardware: hardware.dof(),
                dof: self.dof,
            });
        }
        controller.reset();
        self.supervisor.reset();
        let names = controller.internal_names();
        self.n_internals = names.len() * self.dof;
        if self.internals.len() < self.n_internals {
            self.internals.resize(self.n_internals, 0.0);
        }
        let width = CHANNELS * self.dof + self.n_internals;
        if self.staged_row.len() < width {
            self.staged_row.resize(width, 0.0);
        }
        self.staged = None;
        self.next_k = 0;
        self.command.fill(0.0);
        // Values the sink does not read are left as they are: zero from here.
        self.e.fill(0.0);
        self.ed.fill(0.0);
        self.internals.fill(0.0);
        self.reads = sink.reads();
        sink.begin(self.dof, names);
        hardware.activate().map_err(StartError::Hardware)
    }

    /// One period. Returns the outcome when the run has ended (the hardware is then
    /// deactivated and the log complete), `None` to go on. Does not allocate.
    pub fn step<C, H, S>(
        &mut self,
        controller: &mut C,
        hardware: &mut H,
        sink: &mut S,
    ) -> Option<Outcome>
    where
        C: Controller + ?Sized,
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        match self.read(hardware, sink) {
            ReadPhase::Fresh => self.update(controller, hardware, sink),
            ReadPhase::Stale => None,
            ReadPhase::Ended(outcome) => Some(outcome),
        }
    }

    /// The first half of a period, step 1: reads the sample (a real-time runner times the
    /// two halves apart). Does not allocate.
    pub fn read<H, S>(&mut self, hardware: &mut H, sink: &mut S) -> ReadPhase
    where
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        let reading = match hardware.read(&mut self.sample) {
            Ok(r) => r,
            Err(e) => return ReadPhase::Ended(self.fail(hardware, sink, e)),
        };
        if reading == Reading::Stale {
            let t = self.next_time();
            self.next_k += 1;
            if let Err(trip) = self.supervisor.stale(t) {
                return ReadPhase::Ended(self.end(hardware, sink, tripped(trip)));
            }
            if self.next_k >= self.samples as u64 {
                return ReadPhase::Ended(self.end(hardware, sink, Outcome::Completed));
            }
            return ReadPhase::Stale;
        }
        if self.staged.is_some() {
            self.emit_staged(sink);
        }
        if self.sample.k >= self.samples as u64 {
            // Periods were skipped up to or past the end of the run.
            return ReadPhase::Ended(self.end(hardware, sink, Outcome::Completed));
        }
        ReadPhase::Fresh
    }

    /// The second half of a period after a fresh [`read`](Self::read), steps 2-8: supervise,
    /// compute, write, record. Does not allocate.
    pub fn update<C, H, S>(
        &mut self,
        controller: &mut C,
        hardware: &mut H,
        sink: &mut S,
    ) -> Option<Outcome>
    where
        C: Controller + ?Sized,
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        let dt = self.period;
        let k = self.sample.k;
        let t = k as f64 * dt;
        // 2. Sensors, position, velocity.
        if let Err(trip) = self
            .supervisor
            .check_sample(t, &self.sample.q_meas, &self.sample.qd_est)
        {
            return Some(self.trip(controller, hardware, sink, t, trip));
        }
        // 3. Reference.
        self.trajectory
            .sample_into(t, &mut self.q_ref, &mut self.qd_ref, &mut self.qdd_ref);
        // 4. Tracking.
        if let Err(trip) = self
            .supervisor
            .check_tracking(t, &self.q_ref, &self.sample.q_meas)
        {
            return Some(self.trip(controller, hardware, sink, t, trip));
        }
        // 5. Controller.
        let input = ControlInput {
            t,
            dt,
            q_ref: &self.q_ref,
            qd_ref: &self.qd_ref,
            qdd_ref: &self.qdd_ref,
            q_meas: &self.sample.q_meas,
            qd_est: &self.sample.qd_est,
        };
        controller.update(&input, &mut self.command);
        if let Some(joint) = self.command.iter().position(|u| !u.is_finite()) {
            let outcome = Outcome::Diverged {
                time: t,
                joint,
                cause: DivergenceCause::NonFiniteCommand,
            };
            return Some(self.end(hardware, sink, outcome));
        }
        // 6. Slew and limit.
        if let Err(trip) = self.supervisor.limit_command(t, &mut self.command) {
            return Some(self.trip(controller, hardware, sink, t, trip));
        }
        // 7. Write.
        let written = hardware.write(&self.command, &mut self.applied);
        self.supervisor.sent(&self.command);
        // 8. Record the row, or stage it until the hardware reports what it applied.
        self.record(controller, sink, t, &written);
        self.next_k = k + 1;
        if let Err(e) = written {
            return Some(self.end(hardware, sink, outcome_of(e, t)));
        }
        if k + 1 >= self.samples as u64 {
            return Some(self.end(hardware, sink, Outcome::Completed));
        }
        None
    }

    /// Ends the run on a hardware error found in the current period (a runner's own call to
    /// the hardware failed): latches it as the outcome. Does not allocate.
    pub fn fail<H, S>(&mut self, hardware: &mut H, sink: &mut S, e: HardwareError) -> Outcome
    where
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        let t = self.next_time();
        self.end(hardware, sink, outcome_of(e, t))
    }

    /// Ends the run from outside (a signal, a deadline): completes the log, deactivates the
    /// hardware with the safe command and returns `outcome`. Does not allocate.
    pub fn stop<H, S>(&mut self, hardware: &mut H, sink: &mut S, outcome: Outcome) -> Outcome
    where
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        self.end(hardware, sink, outcome)
    }

    /// The trip at time `t`: the safe command is written and logged as this period's command,
    /// and the run ends.
    fn trip<C, H, S>(
        &mut self,
        controller: &mut C,
        hardware: &mut H,
        sink: &mut S,
        t: f64,
        trip: Trip,
    ) -> Outcome
    where
        C: Controller + ?Sized,
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        self.supervisor.safe_command(&mut self.command);
        // The trip is the cause of the end even if this write fails too.
        let written = hardware.write(&self.command, &mut self.applied);
        self.supervisor.sent(&self.command);
        self.record(controller, sink, t, &written);
        self.next_k = self.sample.k + 1;
        self.end(hardware, sink, tripped(trip))
    }

    /// Completes the last row, deactivates the hardware with the safe command.
    fn end<H, S>(&mut self, hardware: &mut H, sink: &mut S, outcome: Outcome) -> Outcome
    where
        H: Hardware + ?Sized,
        S: LogSink + ?Sized,
    {
        if self.staged.is_some() {
            hardware.last_applied(&mut self.sample.applied);
            self.emit_staged(sink);
        }
        self.supervisor.safe_command(&mut self.safe);
        hardware.deactivate(&self.safe);
        outcome
    }

    /// The row of the period at time `t` just written: recorded now if the hardware reported
    /// what it applied, else staged until it does.
    fn record<C, S>(
        &mut self,
        controller: &mut C,
        sink: &mut S,
        t: f64,
        written: &Result<Report, HardwareError>,
    ) where
        C: Controller + ?Sized,
        S: LogSink + ?Sized,
    {
        if self.reads.errors {
            let (n, s) = (self.dof, &self.sample);
            let (q_ref, qd_ref, q, qd) =
                (&self.q_ref[..n], &self.qd_ref[..n], &s.q[..n], &s.qd[..n]);
            let (e, ed) = (&mut self.e[..n], &mut self.ed[..n]);
            for i in 0..n {
                e[i] = q_ref[i] - q[i];
                ed[i] = qd_ref[i] - qd[i];
            }
        }
        if self.reads.internals && self.n_internals > 0 {
            controller.internals(&mut self.internals[..self.n_internals]);
        }
        match written {
            Ok(Report::Later) => {
                let (n, m) = (self.dof, self.n_internals);
                let mut staged = std::mem::take(&mut self.staged_row);
                for (c, values) in self.channels().iter().enumerate() {
                    staged[c * n..(c + 1) * n].copy_from_slice(values);
                }
                staged[CHANNELS * n..CHANNELS * n + m].copy_from_slice(&self.internals[..m]);
                self.staged_row = staged;
                self.staged = Some(t);
            }
            // What a failed write applied is in `applied` as far as the hardware got.
            Ok(Report::Now) | Err(_) => {
                let row = Row::new(t, self.channels(), &self.internals[..self.n_internals]);
                sink.record(&row);
            }
        }
    }

    /// The current period's channels, in [`Channel::ALL`] order.
    fn channels(&self) -> [&[f64]; CHANNELS] {
        let s = &self.sample;
        let a = &self.applied;
        [
            &self.q_ref,
            &self.qd_ref,
            &self.qdd_ref,
            &s.q,
            &s.qd,
            &s.q_meas,
            &s.qd_est,
            &self.e,
            &self.ed,
            &self.command,
            &a.dac,
            &a.drive,
            &a.current,
        ]
    }

    /// Completes the staged row with what the hardware reported it applied (`applied`), and
    /// records it.
    fn emit_staged<S: LogSink + ?Sized>(&mut self, sink: &mut S) {
        let Some(t) = self.staged.take() else {
            return;
        };
        let n = self.dof;
        let a: &Applied = &self.sample.applied;
        for (ch, values) in [
            (Channel::Dac, &a.dac),
            (Channel::Drive, &a.drive),
            (Channel::Current, &a.current),
        ] {
            let start = ch as usize * n;
            self.staged_row[start..start + n].copy_from_slice(values);
        }
        let (values, internals) = self.staged_row.split_at(CHANNELS * n);
        let row = Row::from_flat(t, n, values, &internals[..self.n_internals]);
        sink.record(&row);
    }
}

fn tripped(trip: Trip) -> Outcome {
    Outcome::Tripped {
        time: trip.time,
        joint: trip.joint,
        cause: trip.cause,
    }
}

/// The outcome of a hardware error found at time `t`.
fn outcome_of(e: HardwareError, t: f64) -> Outcome {
    match e {
        HardwareError::Diverged { time, joint, cause } => Outcome::Diverged { time, joint, cause },
        HardwareError::Fault(fault) => Outcome::Fault { time: t, fault },
        HardwareError::Setup(_) => Outcome::Fault {
            time: t,
            fault: crate::hardware::Fault::Io {
                kind: std::io::ErrorKind::Other,
            },
        },
    }
}
