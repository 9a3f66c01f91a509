//! Up to four digital twins integrating their periods together, one in each lane of an AVX2
//! register.
//!
//! The study runs four trials in lockstep (`study::lockstep`): each trial's control loop
//! reads and writes its own [`Twin`] as usual, but with deferred writes
//! ([`Twin::set_deferred`]): `write` applies the command (DAC, drive, current) and leaves the
//! period's integration, the expensive part, to [`TwinLanes::finish`], which integrates the
//! four twins' periods at once:
//!
//! ```text
//! x = [x_0 | x_1 | x_2 | x_3]  (state value i of each twin in lanes 0-3 of register i)
//! substeps × rk4_step(h, x, TwoLinkOf::<F64x4>::derivative_lanes)
//! a lane whose mass matrix stops being positive definite keeps the state before that step
//! ```
//!
//! The derivative, the RK4 stages and every kernel below them are the ones of the scalar twin,
//! written once over [`Real`](crate::numeric::Real), so each lane's result is the scalar
//! twin's to the bit: whether a trial ran alone or in a lane, and in which, changes nothing.
//! Four twins integrate together when the processor has AVX2 and their plants take the
//! two-link fast path with the same shape (drives, friction, gravity, state length), RK4 and
//! the same step; any other twin integrates alone, as `write` would have.

use super::HardwareError;
use super::twin::Twin;
use crate::model::Dynamics;
use crate::sim::{DivergenceCause, Integrator};

#[cfg(target_arch = "x86_64")]
use crate::numeric::lanes::{F64x4, M64x4, has_avx2};
#[cfg(target_arch = "x86_64")]
use crate::sim::plant::TwoLinkOf;

/// The twins of one lockstep group: their plants in lanes, when they can share them.
#[derive(Debug, Clone)]
pub struct TwinLanes {
    #[cfg(target_arch = "x86_64")]
    lanes: Option<Lanes>,
}

/// Four plants in the lanes of AVX2 registers, and the step they share.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone)]
struct Lanes {
    plant: TwoLinkOf<F64x4>,
    /// The twins in the lanes (the first ones of the group).
    count: usize,
    h: f64,
    substeps: usize,
}

impl TwinLanes {
    /// The lanes for `twins` (at most four), or none when they cannot share them (then every
    /// twin integrates alone).
    ///
    /// # Panics
    /// With more than four twins.
    #[must_use]
    pub fn new<D: Dynamics>(twins: &[&Twin<D>]) -> Self {
        assert!(twins.len() <= 4, "at most four lanes");
        #[cfg(target_arch = "x86_64")]
        {
            Self {
                lanes: Lanes::new(twins),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = twins;
            Self {}
        }
    }

    /// Whether the twins integrate in lanes.
    #[must_use]
    pub fn vectorised(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            self.lanes.is_some()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// Integrates the period each twin's last (deferred) write left, the twins of the lanes
    /// together, and checks each for divergence: per twin, `None` when it had no period to
    /// integrate, else the result its `write` would have given.
    pub fn finish<D: Dynamics>(
        &self,
        twins: &mut [&mut Twin<D>],
    ) -> [Option<Result<(), HardwareError>>; 4] {
        let mut out = [None, None, None, None];
        #[cfg(target_arch = "x86_64")]
        if let Some(lanes) = &self.lanes {
            lanes.finish(twins, &mut out);
        }
        for (twin, o) in twins.iter_mut().zip(&mut out) {
            if o.is_none() {
                *o = twin.finish_period();
            }
        }
        out
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes {
    fn new<D: Dynamics>(twins: &[&Twin<D>]) -> Option<Self> {
        if twins.len() < 2 || !has_avx2() {
            return None;
        }
        let first = twins[0].config();
        let fast: Vec<_> = twins
            .iter()
            .map(|t| {
                let c = t.config();
                let same_step = c.integrator == Integrator::Rk4
                    && c.period.to_bits() == first.period.to_bits()
                    && c.substeps == first.substeps;
                t.plant().two_link().filter(|_| same_step)
            })
            .collect::<Option<_>>()?;
        // Empty lanes compute a copy of the first plant, and are ignored.
        let plants = std::array::from_fn(|i| fast.get(i).copied().unwrap_or(fast[0]));
        let plant = TwoLinkOf::gather(plants, F64x4::from_array)?;
        Some(Self {
            plant,
            count: twins.len(),
            h: first.period / first.substeps as f64,
            substeps: first.substeps,
        })
    }

    fn finish<D: Dynamics>(
        &self,
        twins: &mut [&mut Twin<D>],
        out: &mut [Option<Result<(), HardwareError>>; 4],
    ) {
        let mut starts = [None; 4];
        for (i, twin) in twins.iter_mut().enumerate().take(self.count) {
            starts[i] = twin.take_staged();
        }
        let Some(lead) = starts.iter().position(Option::is_some) else {
            return;
        };
        match self.plant.state_len() {
            4 => self.steps::<4, D>(twins, &starts, lead, out),
            _ => self.steps::<8, D>(twins, &starts, lead, out),
        }
    }

    /// The lanes' periods on states of length `N`: lanes without a period compute a copy of
    /// lane `lead` and are ignored.
    fn steps<const N: usize, D: Dynamics>(
        &self,
        twins: &mut [&mut Twin<D>],
        starts: &[Option<f64>; 4],
        lead: usize,
        out: &mut [Option<Result<(), HardwareError>>; 4],
    ) {
        let mut drive = [[0.0; 2]; 4];
        let mut x = [[0.0; N]; 4];
        for lane in 0..4 {
            let from = if starts[lane].is_some() { lane } else { lead };
            let (d, state) = twins[from].drive_and_state();
            drive[lane] = [d[0], d[1]];
            x[lane].copy_from_slice(state);
        }
        // SAFETY: `Lanes` exists only where the processor has AVX2 (`Lanes::new`).
        let failed = unsafe { steps_avx2(&self.plant, &drive, &mut x, self.h, self.substeps) };
        for (lane, start) in starts.iter().enumerate() {
            let Some(t) = *start else { continue };
            let twin = &mut twins[lane];
            let dt = twin.config().period;
            twin.drive_and_state().1.copy_from_slice(&x[lane]);
            out[lane] = Some(if failed[lane] {
                Err(HardwareError::Diverged {
                    time: t + dt,
                    joint: 0,
                    cause: DivergenceCause::SingularMassMatrix,
                })
            } else {
                twin.check(t + dt)
            });
        }
    }
}

/// `substeps` RK4 steps of the four lanes' plants on their states `x` under their drives;
/// per lane, whether a step failed (its state is then the one before that step, as
/// `fast_steps` leaves it).
///
/// # Safety
/// The processor must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn steps_avx2<const N: usize>(
    plant: &TwoLinkOf<F64x4>,
    drive: &[[f64; 2]; 4],
    x: &mut [[f64; N]; 4],
    h: f64,
    substeps: usize,
) -> [bool; 4] {
    use crate::numeric::Real;
    use crate::sim::integrator::rk4_step;
    // Plain loops: `array::from_fn` and `map` do not inline into a function compiled for AVX2.
    let mut state = [F64x4::splat(0.0); N];
    for (i, s) in state.iter_mut().enumerate() {
        *s = F64x4::from_array([x[0][i], x[1][i], x[2][i], x[3][i]]);
    }
    let mut lanes = [F64x4::splat(0.0); 2];
    for (j, l) in lanes.iter_mut().enumerate() {
        *l = F64x4::from_array([drive[0][j], drive[1][j], drive[2][j], drive[3][j]]);
    }
    let drive = lanes;
    let h = F64x4::splat(h);
    let mut dead = M64x4::from_lanes([false; 4]);
    for _ in 0..substeps {
        let before = state;
        let mut ok = M64x4::from_lanes([true; 4]);
        let _ = rk4_step(h, &mut state, |x, dx| {
            ok = ok & plant.derivative_lanes(&drive, x, dx);
            Ok::<(), std::convert::Infallible>(())
        });
        dead = dead | !ok;
        for (s, b) in state.iter_mut().zip(before) {
            *s = F64x4::select(dead, b, *s);
        }
    }
    for (i, s) in state.iter().enumerate() {
        let v = s.to_array();
        for lane in 0..4 {
            x[lane][i] = v[lane];
        }
    }
    dead.into()
}
