//! The digital twin as hardware: the true robot and the rig's hardware, stepped one control
//! period per [`Hardware::write`].
//!
//! ```text
//! read (period k):  q_meas,k = ADC(pot(q(t_k)))        qd_est,k = differentiator(q_meas)
//!                   (and the ADC's or encoder's raw counts, for a plant serving counts)
//!                   (one standard-normal draw per noisy joint, ChaCha8 from the seed)
//! write (period k): applied = u_k, or u_(k-1) with a one-sample computation delay (u_(-1) = 0)
//!                   v = drive(DAC(applied)) held on [t_k, t_(k+1))       (zero-order hold)
//!                   i_k = motor current at t_k under v
//!                   integrate x over [t_k, t_(k+1)) in `substeps` fixed steps
//!                   a non-finite state or a runaway ends the run (HardwareError::Diverged)
//! ```
//!
//! [`Twin::new`] validates the rig, the initial state and the settings against the robot and
//! allocates every buffer; nothing after allocates.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{Applied, Hardware, HardwareError, Reading, Report, Sample};
use crate::error::{ParamError, check};
use crate::model::{Dynamics, DynamicsError};
use crate::rig::{ActuatorParams, DifferentiatorState, RigParams};
use crate::sim::integrator::rk4_step;
use crate::sim::{
    DivergenceCause, InitialState, Integrator, IntegratorWorkspace, Plant, PlantData, SimConfig,
    TwoLink,
};

/// The digital twin of the robot on its rig.
#[derive(Debug, Clone)]
pub struct Twin<D: Dynamics> {
    plant: Plant<D>,
    initial: InitialState,
    config: SimConfig,
    data: PlantData<D>,
    integrator: IntegratorWorkspace,
    rng: ChaCha8Rng,
    /// Period index of the current state.
    k: u64,
    x: Vec<f64>,
    pending: Vec<f64>,
    /// Drive outputs held over the current period.
    drive: Vec<f64>,
    differentiators: Vec<DifferentiatorState>,
    /// Whether `write` leaves the period's integration to the caller (the study's lockstep,
    /// [`super::twin_lanes`]).
    deferred: bool,
    /// The start time of a period written but not integrated yet (deferred writes).
    staged: Option<f64>,
}

impl<D: Dynamics> Twin<D> {
    /// Validates the rig, the initial state and the settings against the robot, and allocates
    /// every buffer.
    ///
    /// # Errors
    /// A [`ParamError`] whose key names the part: `rig.joint[i]...`, `initial.q`,
    /// `sim.substeps`, ...
    pub fn new(
        robot: D,
        rig: RigParams,
        initial: InitialState,
        config: SimConfig,
    ) -> Result<Self, ParamError> {
        config.validate().map_err(|e| e.within("sim"))?;
        rig.validate(config.period).map_err(|e| e.within("rig"))?;
        let n = robot.dof();
        check::len("initial.q", initial.q.len(), n)?;
        check::len("initial.qd", initial.qd.len(), n)?;
        check::all_finite("initial.q", &initial.q)?;
        check::all_finite("initial.qd", &initial.qd)?;
        let plant = Plant::new(robot, rig)?;
        check_stiffness(&plant, &config, &initial.q)?;
        let len = plant.layout().len;
        Ok(Self {
            data: plant.make_data(),
            integrator: IntegratorWorkspace::new(len),
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            k: 0,
            x: vec![0.0; len],
            pending: vec![0.0; n],
            drive: vec![0.0; n],
            differentiators: vec![DifferentiatorState::default(); n],
            deferred: false,
            staged: None,
            plant,
            initial,
            config,
        })
    }

    /// The plant.
    pub fn plant(&self) -> &Plant<D> {
        &self.plant
    }

    /// The settings.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The initial state.
    pub fn initial(&self) -> &InitialState {
        &self.initial
    }

    /// The plant state now (layout: [`Plant::layout`]).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// From now on, [`Hardware::write`] applies the command and leaves the period's
    /// integration to [`Twin::finish_period`] or to the lanes of [`super::twin_lanes`]; `false`
    /// goes back to integrating in `write`.
    pub(crate) fn set_deferred(&mut self, deferred: bool) {
        self.deferred = deferred;
        self.staged = None;
    }

    /// The start time of the period written and not integrated yet, taken (deferred writes).
    pub(super) fn take_staged(&mut self) -> Option<f64> {
        self.staged.take()
    }

    /// Integrates the period a deferred write left, as `write` would have: `None` when there
    /// is none.
    pub(crate) fn finish_period(&mut self) -> Option<Result<(), HardwareError>> {
        let t = self.take_staged()?;
        Some(self.integrate_period(t))
    }

    /// The held drive outputs and the state, for the lanes.
    pub(super) fn drive_and_state(&mut self) -> (&[f64], &mut [f64]) {
        (&self.drive, &mut self.x)
    }

    /// One period from `t` under the held drive, in substeps, then the divergence check.
    pub(super) fn integrate_period(&mut self, t: f64) -> Result<(), HardwareError> {
        let cfg = &self.config;
        let dt = cfg.period;
        let h = dt / cfg.substeps as f64;
        if let (Some(fast), Integrator::Rk4) = (self.plant.two_link(), cfg.integrator) {
            // The paper's arm on a rig without current states: the same steps on a fixed-size
            // state (the same bits, see `TwoLink`).
            let drive = [self.drive[0], self.drive[1]];
            let steps = match fast.state_len() {
                4 => fast_steps::<4>(fast, &drive, h, cfg.substeps, &mut self.x),
                _ => fast_steps::<8>(fast, &drive, h, cfg.substeps, &mut self.x),
            };
            if steps.is_err() {
                return Err(HardwareError::Diverged {
                    time: t + dt,
                    joint: 0,
                    cause: DivergenceCause::SingularMassMatrix,
                });
            }
            return self.check(t + dt);
        }
        let (plant, data, drive) = (&self.plant, &mut self.data, &self.drive);
        for _ in 0..cfg.substeps {
            let step = self
                .integrator
                .step(cfg.integrator, h, &mut self.x, &mut |x, dx| {
                    plant.derivative(data, drive, x, dx)
                });
            if step.is_err() {
                return Err(HardwareError::Diverged {
                    time: t + dt,
                    joint: 0,
                    cause: DivergenceCause::SingularMassMatrix,
                });
            }
        }
        self.check(t + dt)
    }

    /// Divergence check of the state at time `t`.
    pub(super) fn check(&self, t: f64) -> Result<(), HardwareError> {
        let n = self.plant.dof();
        let cfg = &self.config;
        if let Some(i) = self.x.iter().position(|v| !v.is_finite()) {
            return Err(HardwareError::Diverged {
                time: t,
                joint: i % n,
                cause: DivergenceCause::NonFiniteState,
            });
        }
        for i in 0..n {
            let (q, qd) = (self.x[i], self.x[n + i]);
            if q.abs() > cfg.runaway_position {
                return Err(HardwareError::Diverged {
                    time: t,
                    joint: i,
                    cause: DivergenceCause::PositionRunaway {
                        q,
                        limit: cfg.runaway_position,
                    },
                });
            }
            if qd.abs() > cfg.runaway_velocity {
                return Err(HardwareError::Diverged {
                    time: t,
                    joint: i,
                    cause: DivergenceCause::VelocityRunaway {
                        qd,
                        limit: cfg.runaway_velocity,
                    },
                });
            }
        }
        Ok(())
    }
}

impl<D: Dynamics> Hardware for Twin<D> {
    fn name(&self) -> &str {
        "twin"
    }

    fn dof(&self) -> usize {
        self.plant.dof()
    }

    fn has_truth(&self) -> bool {
        true
    }

    /// Back to the initial state at period 0; the noise generator restarts from the seed.
    fn activate(&mut self) -> Result<(), HardwareError> {
        self.rng = ChaCha8Rng::seed_from_u64(self.config.seed);
        self.plant
            .initial_state(&self.initial.q, &self.initial.qd, &mut self.x);
        self.pending.fill(0.0);
        self.drive.fill(0.0);
        for d in &mut self.differentiators {
            d.reset();
        }
        self.k = 0;
        self.staged = None;
        Ok(())
    }

    fn read(&mut self, sample: &mut Sample) -> Result<Reading, HardwareError> {
        let n = self.plant.dof();
        let dt = self.config.period;
        for i in 0..n {
            let joint = self.plant.joint(i);
            let noise = if joint.is_noisy() {
                StandardNormal.sample(&mut self.rng)
            } else {
                0.0
            };
            (sample.q_meas[i], sample.counts[i]) = joint.measure_with_counts(self.x[i], noise);
            sample.qd_est[i] = self.differentiators[i].update(
                &joint.velocity,
                sample.q_meas[i],
                self.x[n + i],
                dt,
            );
        }
        sample.k = self.k;
        sample.q.copy_from_slice(&self.x[..n]);
        sample.qd.copy_from_slice(&self.x[n..2 * n]);
        Ok(Reading::Fresh)
    }

    #[allow(clippy::needless_range_loop)] // several per-joint arrays at once
    fn write(&mut self, command: &[f64], applied: &mut Applied) -> Result<Report, HardwareError> {
        let n = self.plant.dof();
        let cfg = &self.config;
        let dt = cfg.period;
        let t = self.k as f64 * dt;
        for i in 0..n {
            let u = if cfg.computation_delay {
                std::mem::replace(&mut self.pending[i], command[i])
            } else {
                command[i]
            };
            let joint = self.plant.joint(i);
            let dac = joint.dac.output(u);
            let drive = match &joint.actuator {
                ActuatorParams::DcMotor { drive, .. } => drive.output(dac),
                ActuatorParams::Torque(drive) => drive.output(dac),
            };
            applied.dac[i] = dac;
            applied.drive[i] = drive;
            applied.current[i] = self.plant.current(i, &self.x, drive);
        }
        self.drive.copy_from_slice(&applied.drive);
        self.k += 1;
        if self.deferred {
            self.staged = Some(t);
            return Ok(Report::Now);
        }
        self.integrate_period(t).map(|()| Report::Now)
    }

    /// Integrates the missed periods under the drive held from the last write (the command a
    /// real plant would have kept applying); no sensor is read.
    fn skip(&mut self, periods: u64) -> Result<(), HardwareError> {
        for _ in 0..periods {
            let t = self.k as f64 * self.config.period;
            self.k += 1;
            self.integrate_period(t)?;
        }
        Ok(())
    }

    /// A simulated plant needs nothing to be left safe.
    fn deactivate(&mut self, _safe: &[f64]) {}
}

/// `substeps` RK4 steps of length `h` of the two-link fast path on the state `x` of length
/// `N`, held in a fixed-size array meanwhile. On an error `x` holds the state before the
/// failed step, as on the general path.
#[inline]
pub(super) fn fast_steps<const N: usize>(
    fast: &TwoLink,
    drive: &[f64; 2],
    h: f64,
    substeps: usize,
    x: &mut [f64],
) -> Result<(), DynamicsError> {
    let mut state: [f64; N] = x.try_into().expect("the fast path's state length");
    let mut result = Ok(());
    for _ in 0..substeps {
        result = rk4_step(h, &mut state, |x, dx| fast.derivative(drive, x, dx));
        if result.is_err() {
            break;
        }
    }
    x.copy_from_slice(&state);
    result
}

/// Rejects settings whose integration step cannot resolve the rig's fastest dynamics: the
/// electrical time constant `L/R` of a motor and the contact frequency of a backlash spring.
/// RK4 is stable for `|lambda h| < 2.78` on the negative real axis; we ask for `|lambda h| <= 1`
/// so that the result is also accurate.
///
/// The backlash spring of stiffness `k` joins the rotor (`J_r = N² J_m`) and the link (the
/// joint's diagonal of the mass matrix at the initial position, `M_ii`); in contact the two
/// bodies oscillate at `sqrt(k / mu)` with the reduced inertia `mu = J_r M_ii / (J_r + M_ii)`,
/// set by the lighter body.
fn check_stiffness<D: Dynamics>(
    plant: &Plant<D>,
    config: &SimConfig,
    q0: &[f64],
) -> Result<(), ParamError> {
    let h = config.period / config.substeps as f64;
    let n = plant.dof();
    let mut mass = nalgebra::DMatrix::zeros(n, n);
    let mut data = plant.robot().make_data();
    plant.robot().mass_matrix(&mut data, q0, &mut mass);
    for i in 0..n {
        if let ActuatorParams::DcMotor { motor, gear, .. } = &plant.joint(i).actuator {
            if motor.inductance > 0.0 {
                let tau = motor.electrical_time_constant();
                if h > tau {
                    let need = (config.period / tau).ceil();
                    return Err(ParamError::new(
                        format!("rig.joint[{i}].motor.inductance"),
                        motor.inductance,
                        format!(
                            "the electrical time constant L/R = {tau:.3e} s is shorter than the \
                             integration step {h:.3e} s; set sim.substeps to at least {need} or \
                             set the inductance to 0 (quasi-static current)"
                        ),
                    ));
                }
            }
            if gear.backlash > 0.0 {
                let rotor = gear.reflected_inertia(motor.rotor_inertia);
                let link = mass[(i, i)];
                let mu = if rotor > 0.0 {
                    rotor * link / (rotor + link)
                } else {
                    link
                };
                let omega = (gear.stiffness / mu).sqrt();
                if omega * h > 1.0 {
                    let need = (omega * config.period).ceil();
                    return Err(ParamError::new(
                        format!("rig.joint[{i}].gear.stiffness"),
                        gear.stiffness,
                        format!(
                            "the backlash contact frequency {omega:.1} rad/s is too fast for the \
                             integration step {h:.3e} s; set sim.substeps to at least {need}"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
