//! A data-acquisition card as the plant's interface: the potentiometers read through an
//! analog input subdevice, the motor drives commanded through an analog output subdevice, as
//! on the paper's rig (a Measurement Computing PCI-DAS6014: 16-bit ADC, ±10 V DAC, driven by
//! Linux Comedi's `cb_pcidas64`).
//!
//! ```text
//! configure   open the device; check each subdevice's kind, each channel, each range (and
//!             that it is in volts); read the card's conversion tables (range, maxdata);
//!             lock both subdevices against other programs
//! activate    every output at the zero command; the velocity estimates forget their history
//! read        per joint: ADC counts -> volts (the channel's range, comedi_to_phys's formula)
//!             -> q = (v - offset_volts) / volts_per_rad; qd from the rig's velocity
//!             estimator (the paper's backward difference)
//! write       per joint: v = offset_volts + volts_per_command u, clipped to the output range,
//!             -> DAC counts (rounded, comedi_from_phys's formula); what the DAC puts out is
//!             reported at once, in command units
//! deactivate  the safe command on every output; unlock; close
//! ```
//!
//! The card is behind the [`Daq`] trait; [`comedilib::Comedilib`] (feature `comedi`, linking
//! Debian's `libcomedi`) drives a real one. Nothing in `read` or `write` allocates. There is
//! no ground truth on a real rig: `q` and `qd` of a sample are the measured ones.
//!
//! The ADC saturates at the ends of its range: a pot beyond them reads as the end. Keep the
//! supervisor's `[safety.sensor] min_deg`/`max_deg` inside the range so that it trips first.

#[cfg(feature = "comedi")]
pub mod comedilib;

use super::{Applied, Fault, Hardware, HardwareError, Reading, Report, Sample};
use crate::rig::{DifferentiatorState, VelocityEstimator};

/// Analog reference of a channel (Comedi's `AREF_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Aref {
    /// Referenced to analog ground (`AREF_GROUND`): single-ended.
    #[default]
    Ground,
    /// Referenced to analog common (`AREF_COMMON`).
    Common,
    /// Differential (`AREF_DIFF`).
    Diff,
    /// Other (`AREF_OTHER`).
    Other,
}

impl Aref {
    /// Comedi's number for it (comedi.h).
    #[must_use]
    pub fn code(self) -> u32 {
        match self {
            Self::Ground => 0,
            Self::Common => 1,
            Self::Diff => 2,
            Self::Other => 3,
        }
    }

    /// From its name in a scenario (`ground`, `common`, `diff`, `other`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "ground" => Some(Self::Ground),
            "common" => Some(Self::Common),
            "diff" => Some(Self::Diff),
            "other" => Some(Self::Other),
            _ => None,
        }
    }
}

/// Kind of a subdevice (Comedi's `COMEDI_SUBD_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SubdeviceKind {
    /// Analog input (`COMEDI_SUBD_AI`).
    AnalogInput,
    /// Analog output (`COMEDI_SUBD_AO`).
    AnalogOutput,
    /// Any other kind, by Comedi's number (3 digital input, 5 digital I/O, 6 counter, ...).
    Other(i32),
}

impl std::fmt::Display for SubdeviceKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const NAMES: [&str; 13] = [
            "unused",
            "an analog input",
            "an analog output",
            "a digital input",
            "a digital output",
            "a digital input/output",
            "a counter",
            "a timer",
            "memory",
            "calibration DACs",
            "a processor",
            "a serial port",
            "a PWM output",
        ];
        match self {
            Self::AnalogInput => f.write_str(NAMES[1]),
            Self::AnalogOutput => f.write_str(NAMES[2]),
            Self::Other(k) => match usize::try_from(*k).ok().and_then(|k| NAMES.get(k)) {
                Some(name) => f.write_str(name),
                None => write!(f, "of kind {k}"),
            },
        }
    }
}

/// A physical range of a channel, from the card's table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysRange {
    /// Lowest value.
    pub min: f64,
    /// Highest value.
    pub max: f64,
    /// Comedi's unit: 0 volt, 1 mA, 2 none.
    pub unit: u32,
}

/// A card's operations, in Comedi's terms. The cycle's calls (`read`, `write`) return the
/// driver's error number and do not allocate; the others return the driver's message.
pub trait Daq {
    /// Opens `device` (e.g. `/dev/comedi0`).
    ///
    /// # Errors
    /// The driver's message.
    fn open(&mut self, device: &str) -> Result<(), String>;
    /// The driver's and the board's names (`cb_pcidas64`, `pci-das6014`).
    fn names(&self) -> (String, String);
    /// Number of subdevices.
    ///
    /// # Errors
    /// The driver's message.
    fn subdevices(&self) -> Result<u32, String>;
    /// The kind of `subdevice`.
    ///
    /// # Errors
    /// The driver's message.
    fn kind(&self, subdevice: u32) -> Result<SubdeviceKind, String>;
    /// Number of channels of `subdevice`.
    ///
    /// # Errors
    /// The driver's message.
    fn channels(&self, subdevice: u32) -> Result<u32, String>;
    /// Number of ranges of a channel.
    ///
    /// # Errors
    /// The driver's message.
    fn ranges(&self, subdevice: u32, channel: u32) -> Result<u32, String>;
    /// Range `range` of a channel.
    ///
    /// # Errors
    /// The driver's message.
    fn range(&self, subdevice: u32, channel: u32, range: u32) -> Result<PhysRange, String>;
    /// Largest sample value of a channel (65535 for 16 bits).
    ///
    /// # Errors
    /// The driver's message.
    fn maxdata(&self, subdevice: u32, channel: u32) -> Result<u32, String>;
    /// Reserves `subdevice` for this program.
    ///
    /// # Errors
    /// The driver's message (another program holds it).
    fn lock(&mut self, subdevice: u32) -> Result<(), String>;
    /// Releases `subdevice`.
    fn unlock(&mut self, subdevice: u32);
    /// Reads one sample.
    ///
    /// # Errors
    /// The driver's error number.
    fn read(&mut self, subdevice: u32, channel: u32, range: u32, aref: u32) -> Result<u32, i32>;
    /// Writes one sample.
    ///
    /// # Errors
    /// The driver's error number.
    fn write(
        &mut self,
        subdevice: u32,
        channel: u32,
        range: u32,
        aref: u32,
        value: u32,
    ) -> Result<(), i32>;
    /// Closes the device (idempotent).
    fn close(&mut self);
}

/// One side of the card: a subdevice and one channel per joint, with the calibration of the
/// volts on those channels.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqSide {
    /// Subdevice number.
    pub subdevice: u32,
    /// Channel of each joint.
    pub channels: Vec<u32>,
    /// Range index in the card's table (0 is ±10 V on the PCI-DAS6014).
    pub range: u32,
    /// Analog reference.
    pub aref: Aref,
    /// Volts per unit of the joint's quantity: per radian on the input (the pot's gain;
    /// negative when the voltage falls as the angle rises), per command unit on the output.
    pub gain: Vec<f64>,
    /// Volts at zero angle (input) or at the zero command (output).
    pub offset_volts: Vec<f64>,
}

/// How the card is wired to the arm (`[daq]` of a scenario, see `scenario::daq`).
#[derive(Debug, Clone, PartialEq)]
pub struct DaqConfig {
    /// Device file, e.g. `/dev/comedi0`.
    pub device: String,
    /// The potentiometers (`gain` in V/rad).
    pub input: DaqSide,
    /// The motor drives (`gain` in V per command unit).
    pub output: DaqSide,
}

impl DaqConfig {
    /// Joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.input.channels.len()
    }
}

/// A channel's conversion between counts and volts: comedilib's `comedi_to_phys` and
/// `comedi_from_phys` (linear over the range, rounded to the nearest count, clamped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Volts at 0 counts.
    pub min: f64,
    /// Volts at `maxdata` counts.
    pub max: f64,
    /// Largest count.
    pub maxdata: u32,
}

impl Scale {
    /// Volts of `counts`.
    #[must_use]
    pub fn volts(&self, counts: u32) -> f64 {
        self.min + (self.max - self.min) * f64::from(counts) / f64::from(self.maxdata)
    }

    /// Counts nearest to `volts`, clamped to `[0, maxdata]` (NaN gives 0; a non-finite
    /// command never reaches the card, the control loop ends the run first).
    #[must_use]
    pub fn counts(&self, volts: f64) -> u32 {
        let x = (volts - self.min) / (self.max - self.min) * f64::from(self.maxdata);
        // In range after the clamp: the cast cannot truncate.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let c = (x + 0.5).floor().clamp(0.0, f64::from(self.maxdata)) as u32;
        c
    }
}

/// The arm behind a card.
#[derive(Debug)]
pub struct DaqRig<D: Daq> {
    name: String,
    config: DaqConfig,
    velocity: Vec<VelocityEstimator>,
    period: f64,
    daq: D,
    inputs: Vec<Scale>,
    outputs: Vec<Scale>,
    state: Vec<DifferentiatorState>,
    zeros: Vec<f64>,
    k: u64,
    open: bool,
    locked: Vec<u32>,
}

/// Where a key of `[daq]` is, for messages.
fn key(side: &str, what: &str) -> String {
    format!("daq.{side}.{what}")
}

impl<D: Daq> DaqRig<D> {
    /// The arm wired as `config` says behind `daq`, each joint's velocity estimated by
    /// `velocity` at the control `period` [s]. Nothing is opened yet.
    ///
    /// # Errors
    /// A message naming the key when the counts of joints disagree.
    pub fn new(
        config: DaqConfig,
        velocity: Vec<VelocityEstimator>,
        period: f64,
        daq: D,
    ) -> Result<Self, String> {
        let n = config.dof();
        for (k, len) in [
            ("daq.output.channels", config.output.channels.len()),
            ("daq.input.volts_per_rad", config.input.gain.len()),
            ("daq.input.offset_volts", config.input.offset_volts.len()),
            ("daq.output.volts_per_command", config.output.gain.len()),
            ("daq.output.offset_volts", config.output.offset_volts.len()),
            ("the rig's velocity estimators", velocity.len()),
        ] {
            if len != n {
                return Err(format!(
                    "{k}: {len} values for {n} joints (daq.input.channels)"
                ));
            }
        }
        Ok(Self {
            name: format!("comedi:{}", config.device),
            config,
            velocity,
            period,
            daq,
            inputs: Vec::with_capacity(n),
            outputs: Vec::with_capacity(n),
            state: vec![DifferentiatorState::default(); n],
            zeros: vec![0.0; n],
            k: 0,
            open: false,
            locked: Vec::with_capacity(2),
        })
    }

    /// The card.
    #[must_use]
    pub fn daq(&self) -> &D {
        &self.daq
    }

    /// The wiring.
    #[must_use]
    pub fn config(&self) -> &DaqConfig {
        &self.config
    }

    /// Each joint's input and output conversion, once configured.
    #[must_use]
    pub fn scales(&self) -> (&[Scale], &[Scale]) {
        (&self.inputs, &self.outputs)
    }

    /// The counts-to-volts table of each channel of one side, every problem named by its key.
    fn side_scales(
        &self,
        side: &DaqSide,
        want: SubdeviceKind,
        which: &str,
    ) -> Result<Vec<Scale>, String> {
        let dev = &self.config.device;
        let sub = side.subdevice;
        let count = self.daq.subdevices().map_err(|e| format!("{dev}: {e}"))?;
        if sub >= count {
            return Err(format!(
                "{} = {sub}: {dev} has subdevices 0 to {}",
                key(which, "subdevice"),
                count.saturating_sub(1)
            ));
        }
        let kind = self
            .daq
            .kind(sub)
            .map_err(|e| format!("{} = {sub}: {e}", key(which, "subdevice")))?;
        if kind != want {
            return Err(format!(
                "{} = {sub}: subdevice {sub} of {dev} is {kind}, not {want}",
                key(which, "subdevice")
            ));
        }
        let channels = self
            .daq
            .channels(sub)
            .map_err(|e| format!("{} = {sub}: {e}", key(which, "subdevice")))?;
        let mut scales = Vec::with_capacity(side.channels.len());
        for (j, &ch) in side.channels.iter().enumerate() {
            let at = format!("{}[{j}] = {ch}", key(which, "channels"));
            if ch >= channels {
                return Err(format!(
                    "{at}: subdevice {sub} of {dev} has channels 0 to {}",
                    channels.saturating_sub(1)
                ));
            }
            let ranges = self.daq.ranges(sub, ch).map_err(|e| format!("{at}: {e}"))?;
            if side.range >= ranges {
                let table = (0..ranges)
                    .filter_map(|r| self.daq.range(sub, ch, r).ok().map(|p| (r, p)))
                    .map(|(r, p)| format!("{r} [{}, {}]{}", p.min, p.max, unit(p.unit)))
                    .collect::<Vec<_>>()
                    .join(", ");
                return Err(format!(
                    "{} = {}: channel {ch} of subdevice {sub} has {ranges} ranges: {table}",
                    key(which, "range"),
                    side.range
                ));
            }
            let r = self
                .daq
                .range(sub, ch, side.range)
                .map_err(|e| format!("{} = {}: {e}", key(which, "range"), side.range))?;
            if r.unit != 0 {
                return Err(format!(
                    "{} = {}: range [{}, {}]{} of channel {ch} is not in volts",
                    key(which, "range"),
                    side.range,
                    r.min,
                    r.max,
                    unit(r.unit)
                ));
            }
            let maxdata = self
                .daq
                .maxdata(sub, ch)
                .map_err(|e| format!("{at}: {e}"))?;
            if maxdata == 0 || !(r.min.is_finite() && r.max.is_finite() && r.max > r.min) {
                return Err(format!(
                    "{at}: an unusable range [{}, {}] V over {maxdata} counts",
                    r.min, r.max
                ));
            }
            scales.push(Scale {
                min: r.min,
                max: r.max,
                maxdata,
            });
        }
        Ok(scales)
    }

    /// Writes one command per joint; fills `applied` (command units) when given. The first
    /// error is returned after every channel was tried, so that one failed channel does not
    /// keep the others from their command.
    fn write_all(&mut self, command: &[f64], mut applied: Option<&mut Applied>) -> Result<(), i32> {
        let out = &self.config.output;
        let mut result = Ok(());
        for (i, &u) in command.iter().enumerate() {
            let scale = self.outputs[i];
            let counts = scale.counts(out.offset_volts[i] + out.gain[i] * u);
            let r = self.daq.write(
                out.subdevice,
                out.channels[i],
                out.range,
                out.aref.code(),
                counts,
            );
            if let Some(a) = applied.as_deref_mut() {
                a.dac[i] = if r.is_ok() {
                    (scale.volts(counts) - out.offset_volts[i]) / out.gain[i]
                } else {
                    f64::NAN
                };
            }
            if r.is_err() && result.is_ok() {
                result = r;
            }
        }
        result
    }

    fn close(&mut self) {
        if self.open {
            for sub in std::mem::take(&mut self.locked) {
                self.daq.unlock(sub);
            }
            self.daq.close();
            self.open = false;
        }
    }

    fn setup(&mut self) -> Result<(), String> {
        let inputs = self.side_scales(&self.config.input, SubdeviceKind::AnalogInput, "input")?;
        let outputs =
            self.side_scales(&self.config.output, SubdeviceKind::AnalogOutput, "output")?;
        for (which, sub) in [
            ("input", self.config.input.subdevice),
            ("output", self.config.output.subdevice),
        ] {
            if !self.locked.contains(&sub) {
                self.daq.lock(sub).map_err(|e| {
                    format!(
                        "{} = {sub}: cannot lock it (another program using the card?): {e}",
                        key(which, "subdevice")
                    )
                })?;
                self.locked.push(sub);
            }
        }
        self.inputs = inputs;
        self.outputs = outputs;
        Ok(())
    }
}

fn unit(code: u32) -> &'static str {
    match code {
        0 => " V",
        1 => " mA",
        _ => "",
    }
}

impl<D: Daq> Hardware for DaqRig<D> {
    fn name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.config.dof()
    }

    fn configure(&mut self) -> Result<(), HardwareError> {
        let dev = self.config.device.clone();
        self.daq.open(&dev).map_err(|e| {
            HardwareError::Setup(format!("daq.device = \"{dev}\": cannot open it: {e}"))
        })?;
        self.open = true;
        self.setup().map_err(|e| {
            let (driver, board) = self.daq.names();
            self.close();
            HardwareError::Setup(format!("{e} (driver {driver}, board {board})"))
        })
    }

    fn activate(&mut self) -> Result<(), HardwareError> {
        if !self.open {
            return Err(HardwareError::Setup(format!(
                "{}: not configured (or already deactivated)",
                self.config.device
            )));
        }
        for s in &mut self.state {
            s.reset();
        }
        self.k = 0;
        let zeros = std::mem::take(&mut self.zeros);
        let r = self.write_all(&zeros, None);
        self.zeros = zeros;
        r.map_err(|code| HardwareError::Fault(Fault::Device { code }))
    }

    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        let inp = &self.config.input;
        for i in 0..self.config.dof() {
            let counts = self
                .daq
                .read(inp.subdevice, inp.channels[i], inp.range, inp.aref.code())
                .map_err(|code| Fault::Device { code })?;
            let v = self.inputs[i].volts(counts);
            let q = (v - inp.offset_volts[i]) / inp.gain[i];
            let qd = self.state[i].update(&self.velocity[i], q, f64::NAN, self.period);
            sample.q_meas[i] = q;
            sample.qd_est[i] = qd;
            sample.q[i] = q;
            sample.qd[i] = qd;
        }
        sample.k = self.k;
        sample.applied.clear();
        Ok(Reading::Fresh)
    }

    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        applied.clear();
        let r = self.write_all(command, Some(applied));
        self.k += 1;
        r.map(|()| Report::Now)
            .map_err(|code| Fault::Device { code }.into())
    }

    fn skip(&mut self, periods: u64) -> Result<(), HardwareError> {
        // The DAC held the command meanwhile; the sample index follows the wall clock.
        self.k += periods;
        Ok(())
    }

    fn deactivate(&mut self, safe: &[f64]) {
        if self.open && self.outputs.len() == safe.len() {
            let _ = self.write_all(safe, None);
        }
        self.close();
    }
}

impl<D: Daq> Drop for DaqRig<D> {
    /// A rig dropped without `deactivate` (a panic on the way) is left at the zero command.
    fn drop(&mut self) {
        if self.open && self.outputs.len() == self.zeros.len() {
            let zeros = std::mem::take(&mut self.zeros);
            let _ = self.write_all(&zeros, None);
        }
        self.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_volts_are_comedilibs_conversions() {
        let s = Scale {
            min: -10.0,
            max: 10.0,
            maxdata: 65535,
        };
        assert_eq!(s.volts(0), -10.0);
        assert_eq!(s.volts(65535), 10.0);
        assert_eq!(s.counts(-20.0), 0);
        assert_eq!(s.counts(20.0), 65535);
        assert_eq!(s.counts(f64::NAN), 0);
        // 0 V is half-way between counts 32767 and 32768 (-0.15 mV and +0.15 mV): it rounds up.
        assert_eq!(s.counts(0.0), 32768);
        for c in [0, 1, 12345, 32767, 32768, 65534, 65535] {
            assert_eq!(s.counts(s.volts(c)), c);
        }
        // One count is 20 V / 65535 = 0.305 mV.
        assert!((s.volts(32768) - s.volts(32767) - 20.0 / 65535.0).abs() < 1e-12);
    }
}
