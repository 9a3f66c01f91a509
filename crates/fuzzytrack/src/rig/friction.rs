//! Joint friction: viscous, Coulomb and static friction with a Stribeck curve.
//!
//! Sliding friction at joint speed `v` [rad/s]:
//!
//! ```text
//! F(v) = (F_c + (F_s - F_c) exp(-(v / v_s)²)) sgn(v) + b v
//! ```
//!
//! with `b` viscous [N m s/rad], `F_c` Coulomb [N m], `F_s >= F_c` static [N m] and `v_s` the
//! Stribeck velocity [rad/s]. Two ways to handle `v ≈ 0`:
//!
//! - [`FrictionModel::Smooth`]: `sgn(v)` is replaced by `tanh(v / v_eps)`. The force is a
//!   smooth function of the state, friendly to a fixed-step integrator; a joint under a small
//!   load creeps at about `v_eps` instead of sticking.
//! - [`FrictionModel::StickSlip`] (Karnopp): inside the band `|v| < v_eps` the joint sticks
//!   (`qdd = 0`) as long as the friction needed to hold it stays within `F_s`; the simulation
//!   solves for that friction with the coupled dynamics of all joints and releases the joint
//!   when the bound is exceeded, with the sliding level `F(v) sgn(load)` opposing the load.
//!
//! The exponential and `tanh` are the crate's inlined kernels ([`crate::numeric::exp`],
//! [`crate::numeric::tanh`]): this is the twin's hottest code.

use crate::error::{Broken, ParamError, check, first};
use crate::numeric::{Real, exp_lanes, tanh_lanes};

/// How friction handles zero velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionModel {
    /// `sgn(v)` smoothed by `tanh(v / v_eps)`.
    Smooth,
    /// Karnopp stick-slip with a velocity band `v_eps`.
    StickSlip,
}

/// Friction parameters of one joint (at the joint side of the gear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionParams {
    /// Zero-velocity handling.
    pub model: FrictionModel,
    /// Viscous coefficient `b` [N m s/rad].
    pub viscous: f64,
    /// Coulomb friction `F_c` [N m].
    pub coulomb: f64,
    /// Static friction `F_s` [N m], at least `F_c`.
    pub stiction: f64,
    /// Stribeck velocity `v_s` [rad/s] (used when `F_s > F_c`).
    pub stribeck_velocity: f64,
    /// Smoothing width (smooth model) or stick band (stick-slip) `v_eps` [rad/s].
    pub zero_velocity: f64,
}

impl FrictionParams {
    /// No friction at all.
    pub const NONE: Self = Self {
        model: FrictionModel::Smooth,
        viscous: 0.0,
        coulomb: 0.0,
        stiction: 0.0,
        stribeck_velocity: 1.0,
        zero_velocity: 1e-3,
    };

    /// Validates the parameters.
    ///
    /// # Errors
    /// A [`ParamError`] naming the parameter: the first of [`FrictionParams::problems`].
    pub fn validate(&self) -> Result<(), ParamError> {
        first(self.problems())
    }

    /// Every rule the parameters break (empty when they are valid). The rules between two
    /// values are checked when both values are valid on their own.
    #[must_use]
    pub fn problems(&self) -> Vec<ParamError> {
        let mut out = Broken::default();
        out.check(check::non_negative("viscous", self.viscous));
        let coulomb = out.check(check::non_negative("coulomb", self.coulomb));
        let stiction = out.check(check::non_negative("static", self.stiction));
        let (Some(coulomb), Some(stiction)) = (coulomb, stiction) else {
            return out.into_vec();
        };
        if stiction < coulomb {
            out.push(ParamError::new(
                "static",
                stiction,
                format!("static friction must be at least the Coulomb friction ({coulomb})"),
            ));
        }
        if stiction > coulomb {
            out.check(check::positive("stribeck_velocity", self.stribeck_velocity));
        }
        if coulomb > 0.0 || stiction > 0.0 {
            out.check(check::positive("zero_velocity", self.zero_velocity));
        }
        out.into_vec()
    }

    /// Whether this joint has any friction.
    #[must_use]
    pub fn is_none(&self) -> bool {
        self.viscous == 0.0 && self.coulomb == 0.0 && self.stiction == 0.0
    }

    /// Magnitude of the sliding (Coulomb + Stribeck) part at speed `v`, before its sign.
    #[inline]
    fn sliding_level(&self, v: f64) -> f64 {
        self.lanes().sliding_level(v)
    }

    /// The parameters of the friction law as numbers of a [`Real`] type (one lane).
    #[inline]
    #[must_use]
    pub fn lanes(&self) -> FrictionLanes<f64> {
        FrictionLanes {
            viscous: self.viscous,
            coulomb: self.coulomb,
            stiction: self.stiction,
            stribeck_velocity: self.stribeck_velocity,
            zero_velocity: self.zero_velocity,
        }
    }

    /// Friction torque [N m] opposing motion at speed `v` for the smooth model, or the sliding
    /// friction of the stick-slip model (outside the stick band).
    #[inline]
    #[must_use]
    pub fn torque(&self, v: f64) -> f64 {
        match self.model {
            FrictionModel::Smooth => self.lanes().smooth_torque(v),
            FrictionModel::StickSlip => {
                let dir = if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                self.sliding_level(v) * dir + self.viscous * v
            }
        }
    }

    /// Sliding friction [N m] of a joint breaking away at speed `v` (inside the stick band)
    /// under the net load `load` [N m]: it opposes the load, `F(v) sgn(load) + b v` with the
    /// Stribeck level `F(v)`, which is close to `F_s` at breakaway.
    #[inline]
    #[must_use]
    pub fn breakaway_torque(&self, v: f64, load: f64) -> f64 {
        self.sliding_level(v).copysign(load) + self.viscous * v
    }

    /// Whether the stick-slip model holds this joint stuck at speed `v` (in the band).
    #[inline]
    #[must_use]
    pub fn may_stick(&self, v: f64) -> bool {
        self.model == FrictionModel::StickSlip
            && self.stiction > 0.0
            && v.abs() < self.zero_velocity
    }
}

/// The numbers of [`FrictionParams`] for one lane (`f64`) or several (see
/// [`crate::numeric::lanes`]): the smooth law written once for both.
#[derive(Debug, Clone, Copy)]
pub struct FrictionLanes<T> {
    /// `b` [N m s/rad].
    pub viscous: T,
    /// `F_c` [N m].
    pub coulomb: T,
    /// `F_s` [N m].
    pub stiction: T,
    /// `v_s` [rad/s].
    pub stribeck_velocity: T,
    /// `v_eps` [rad/s].
    pub zero_velocity: T,
}

impl<T: Real> FrictionLanes<T> {
    /// `F_c + (F_s - F_c) exp(-(v / v_s)²)`, or `F_c` where `F_s <= F_c`.
    #[inline(always)]
    pub fn sliding_level(&self, v: T) -> T {
        let r = v / self.stribeck_velocity;
        let stribeck = self.coulomb + (self.stiction - self.coulomb) * exp_lanes(-r * r);
        T::select(self.stiction.gt(self.coulomb), stribeck, self.coulomb)
    }

    /// The smooth law's torque at speed `v`: `F(v) tanh(v / v_eps) + b v` (the `tanh` taken
    /// as 0 where the sliding level is 0).
    #[inline(always)]
    pub fn smooth_torque(&self, v: T) -> T {
        let zero = T::splat(0.0);
        let level = self.sliding_level(v);
        let dir = T::select(level.eq(zero), zero, tanh_lanes(v / self.zero_velocity));
        level * dir + self.viscous * v
    }

    /// The lanes of `lanes`, parameter by parameter.
    #[inline]
    pub fn gather(lanes: [&FrictionLanes<f64>; 4], pack: impl Fn([f64; 4]) -> T) -> Self {
        Self {
            viscous: pack(lanes.map(|f| f.viscous)),
            coulomb: pack(lanes.map(|f| f.coulomb)),
            stiction: pack(lanes.map(|f| f.stiction)),
            stribeck_velocity: pack(lanes.map(|f| f.stribeck_velocity)),
            zero_velocity: pack(lanes.map(|f| f.zero_velocity)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_friction_levels() {
        let f = FrictionParams {
            model: FrictionModel::Smooth,
            viscous: 0.1,
            coulomb: 1.0,
            stiction: 1.5,
            stribeck_velocity: 0.1,
            zero_velocity: 1e-4,
        };
        // Far beyond v_s: F_c + b v.
        assert!((f.torque(2.0) - (1.0 + 0.2)).abs() < 1e-9);
        assert!((f.torque(-2.0) + (1.0 + 0.2)).abs() < 1e-9);
        // At v = v_s: F_c + (F_s - F_c) / e + b v_s (tanh(1000) = 1).
        let expected = 1.0 + 0.5 / std::f64::consts::E + 0.01;
        assert!((f.torque(0.1) - expected).abs() < 1e-12);
        assert_eq!(f.torque(0.0), 0.0);
        assert!(f.validate().is_ok());
    }

    #[test]
    fn static_below_coulomb_is_rejected() {
        let f = FrictionParams {
            coulomb: 1.0,
            stiction: 0.5,
            ..FrictionParams::NONE
        };
        assert_eq!(f.validate().unwrap_err().key, "static");
    }
}
