//! Test doubles around the digital twin: a hardware that misbehaves on cue, and one that
//! reports what it applied a period late (as a plant across a network does).

#![allow(dead_code)]

use fuzzytrack::hardware::{Applied, Hardware, HardwareError, Reading, Report, Sample, Twin};
use fuzzytrack::model::Robot;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{ControlLoop, Log};

/// What the faulty hardware does, from period `from` on (on the plant's clock).
#[derive(Debug, Clone, PartialEq)]
pub enum Misbehaviour {
    /// Joint `joint`'s reading is frozen at its value of period `from`.
    Stuck { joint: usize },
    /// Joint `joint`'s reading is offset by `by` [rad].
    Offset { joint: usize, by: f64 },
    /// Joint `joint` reads `value` [rad] (a wire off: the rail).
    Reads { joint: usize, value: f64 },
    /// No sample arrives.
    Silent,
    /// `read` fails.
    ReadFails(HardwareError),
    /// `write` fails.
    WriteFails(HardwareError),
}

/// The twin, misbehaving from period `from` on. Counts what was done to it.
pub struct Faulty<H> {
    pub inner: H,
    pub from: u64,
    pub what: Misbehaviour,
    frozen: Option<f64>,
    k: u64,
    pub reads: usize,
    pub writes: usize,
    pub deactivated_with: Option<Vec<f64>>,
}

impl<H: Hardware> Faulty<H> {
    pub fn new(inner: H, from: u64, what: Misbehaviour) -> Self {
        Self {
            inner,
            from,
            what,
            frozen: None,
            k: 0,
            reads: 0,
            writes: 0,
            deactivated_with: None,
        }
    }
}

impl<H: Hardware> Hardware for Faulty<H> {
    fn name(&self) -> &str {
        "faulty twin"
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn has_truth(&self) -> bool {
        self.inner.has_truth()
    }
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.frozen = None;
        self.k = 0;
        self.inner.activate()
    }
    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        self.reads += 1;
        let active = self.k >= self.from;
        match self.what {
            Misbehaviour::Silent if active => {
                self.k += 1;
                return Ok(Reading::Stale);
            }
            Misbehaviour::ReadFails(ref e) if active => return Err(e.clone()),
            _ => {}
        }
        let r = self.inner.read(sample)?;
        if active {
            match self.what {
                Misbehaviour::Stuck { joint } => {
                    let v = *self.frozen.get_or_insert(sample.q_meas[joint]);
                    sample.q_meas[joint] = v;
                }
                Misbehaviour::Offset { joint, by } => sample.q_meas[joint] += by,
                Misbehaviour::Reads { joint, value } => sample.q_meas[joint] = value,
                _ => {}
            }
        }
        Ok(r)
    }
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        self.writes += 1;
        if let Misbehaviour::WriteFails(ref e) = self.what
            && self.k >= self.from
        {
            return Err(e.clone());
        }
        self.k += 1;
        self.inner.write(command, applied)
    }
    fn last_applied(&mut self, applied: &mut Applied) {
        self.inner.last_applied(applied);
    }
    fn deactivate(&mut self, safe: &[f64]) {
        self.deactivated_with = Some(safe.to_vec());
        self.inner.deactivate(safe);
    }
}

/// The twin, reporting what it applied with the next sample instead of at once.
pub struct Late<H> {
    pub inner: H,
    last: Applied,
}

impl<H: Hardware> Late<H> {
    pub fn new(inner: H) -> Self {
        let n = inner.dof();
        Self {
            inner,
            last: Applied::new(n),
        }
    }
}

impl<H: Hardware> Hardware for Late<H> {
    fn name(&self) -> &str {
        "late twin"
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.last.clear();
        self.inner.activate()
    }
    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        let r = self.inner.read(sample)?;
        sample.applied.copy_from(&self.last);
        Ok(r)
    }
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        let r = self.inner.write(command, &mut self.last);
        if r.is_err() {
            // On an error, `applied` holds what was applied as far as the hardware got.
            applied.copy_from(&self.last);
            return r;
        }
        // A late plant tells nothing now; scribble to prove the loop does not look.
        applied.dac.fill(-1.0);
        Ok(Report::Later)
    }
    fn last_applied(&mut self, applied: &mut Applied) {
        applied.copy_from(&self.last);
    }
    fn deactivate(&mut self, safe: &[f64]) {
        self.inner.deactivate(safe);
    }
}

/// The scenario's loop in pieces: its twin, its control loop (with its `[safety]`) and a log.
pub fn parts(s: &Scenario) -> (Twin<Robot>, ControlLoop, Log) {
    let twin = Twin::new(
        s.robot.clone(),
        s.rig.clone(),
        s.initial.clone(),
        s.sim.clone(),
    )
    .unwrap();
    let n = fuzzytrack::model::Dynamics::dof(&s.robot);
    let control = s.control_loop();
    (twin, control, Log::with_capacity(n, s.sim.samples()))
}

/// Runs `controller` of scenario `s` on its twin misbehaving from period `from` on.
pub fn faulty_run(
    s: &Scenario,
    controller: &str,
    what: Misbehaviour,
    from: u64,
) -> (fuzzytrack::sim::Outcome, Log, Faulty<Twin<Robot>>) {
    let (twin, mut control, mut log) = parts(s);
    let mut hw = Faulty::new(twin, from, what);
    let mut c = s.controller(controller).unwrap().build().unwrap();
    let outcome = control.run(c.as_mut(), &mut hw, &mut log).unwrap();
    (outcome, log, hw)
}
