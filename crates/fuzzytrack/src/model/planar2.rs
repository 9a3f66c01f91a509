//! Closed-form dynamics of the planar two-link arm of the paper (Fig. 3, Table 2).
//!
//! With `c2 = cos q2`, `s2 = sin q2` and the link parameters of [`Planar2Params`] (Spong,
//! "Robot Modeling and Control", § 7.4; the paper's reference [4]):
//!
//! ```text
//! M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 c2) + I1 + I2
//! M12 = M21 = m2 (lc2² + l1 lc2 c2) + I2
//! M22 = m2 lc2² + I2
//! hc  = -m2 l1 lc2 s2
//! C   = [[hc qd2, hc (qd1 + qd2)], [-hc qd1, 0]]
//! g1  = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2)
//! g2  = m2 lc2 g cos(q1 + q2)
//! ```
//!
//! `q1` is measured from the horizontal x axis, `q2` relative to link 1. The paper's rig is a
//! horizontal arm (`g = 0`); a non-zero `gravity` puts the arm in a vertical plane with gravity
//! along -y. `C` is the Christoffel-symbol choice, so `dM/dt - 2C` is skew-symmetric. The
//! trigonometry is the crate's inlined [`crate::numeric::sin_cos`] (within 1 ulp), which the
//! simulation's fast path and its general path share.

use nalgebra::DMatrix;

use super::{Dynamics, DynamicsError};
use crate::error::{ParamError, check};
use crate::numeric::{Real, cos, sin, sin_cos, sin_cos_lanes};

/// Physical parameters of the two-link arm, link 1 first. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "scenario", serde(deny_unknown_fields))]
pub struct Planar2Params {
    /// Link masses `m` [kg].
    pub mass: [f64; 2],
    /// Link lengths `l` (joint axis to joint axis) [m].
    pub length: [f64; 2],
    /// Distance of each link's centre of mass from its proximal joint, `l_c` [m].
    pub com: [f64; 2],
    /// Moment of inertia of each link about its centre of mass, normal to the plane [kg m²].
    pub inertia: [f64; 2],
    /// Gravitational acceleration in the plane of motion, along -y [m/s²]; 0 for a
    /// horizontal arm like the paper's.
    pub gravity: f64,
}

impl Planar2Params {
    /// The paper's arm, Table 2: horizontal, `m = (0.471, 0.096)` kg, `l = (0.154, 0.205)` m,
    /// `l_c = (0.154, 0.1025)` m, `I = (0.00093, 0.00033)` kg m².
    pub const PAPER: Self = Self {
        mass: [0.471, 0.096],
        length: [0.154, 0.205],
        com: [0.154, 0.1025],
        inertia: [0.00093, 0.00033],
        gravity: 0.0,
    };
}

impl Planar2Params {
    /// The same arm carrying a point mass `payload` [kg] at the tip of link 2: link 2's mass,
    /// centre of mass and inertia combine by the parallel-axis theorem,
    ///
    /// ```text
    /// m2' = m2 + m_p,  lc2' = (m2 lc2 + m_p l2) / m2',
    /// I2' = I2 + m2 (lc2 - lc2')² + m_p (l2 - lc2')²
    /// ```
    #[must_use]
    pub fn with_payload(mut self, payload: f64) -> Self {
        if payload == 0.0 {
            return self;
        }
        let (m2, lc2, l2) = (self.mass[1], self.com[1], self.length[1]);
        let m = m2 + payload;
        let lc = (m2 * lc2 + payload * l2) / m;
        self.inertia[1] += m2 * (lc2 - lc).powi(2) + payload * (l2 - lc).powi(2);
        self.mass[1] = m;
        self.com[1] = lc;
        self
    }
}

impl Default for Planar2Params {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The planar two-link arm in closed form. Immutable; build it with [`Planar2::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planar2 {
    params: Planar2Params,
    // Constant groups of the closed form.
    /// `m1 lc1² + m2 (l1² + lc2²) + I1 + I2`
    a: f64,
    /// `m2 l1 lc2`
    b: f64,
    /// `m2 lc2² + I2`
    d: f64,
    /// `(m1 lc1 + m2 l1) g`
    g1: f64,
    /// `m2 lc2 g`
    g2: f64,
}

impl Planar2 {
    /// Validates the parameters and precomputes the closed form's constant groups.
    ///
    /// # Errors
    /// A [`ParamError`] naming the parameter when a value is non-finite, a mass, inertia or
    /// centre-of-mass distance is negative, a length is not positive, or the parameters give a
    /// mass matrix that is singular in some configuration.
    pub fn new(params: Planar2Params) -> Result<Self, ParamError> {
        let p = params;
        check::all_non_negative("mass", &p.mass)?;
        check::all_positive("length", &p.length)?;
        check::all_non_negative("com", &p.com)?;
        check::all_non_negative("inertia", &p.inertia)?;
        check::non_negative("gravity", p.gravity)?;
        let [m1, m2] = p.mass;
        let [l1, _] = p.length;
        let [lc1, lc2] = p.com;
        let [i1, i2] = p.inertia;
        let a = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + i1 + i2;
        let b = m2 * l1 * lc2;
        let d = m2 * lc2 * lc2 + i2;
        // det M = d (a - d) - b² cos² q2 is smallest at cos² q2 = 1.
        let det_min = d * (a - d) - b * b;
        if !(d > 0.0 && det_min > 1e-12 * a * a) {
            return Err(ParamError::new(
                "mass",
                format!("{:?}", p.mass),
                "with these inertias the mass matrix is singular in some configuration: \
                 each link needs mass off its joint axis or a positive inertia",
            ));
        }
        Ok(Self {
            params: p,
            a,
            b,
            d,
            g1: (m1 * lc1 + m2 * l1) * p.gravity,
            g2: m2 * lc2 * p.gravity,
        })
    }

    /// The paper's arm (Table 2).
    #[must_use]
    pub fn paper() -> Self {
        Self::new(Planar2Params::PAPER).expect("Table 2 is valid")
    }

    /// The parameters this model was built from.
    #[must_use]
    pub fn params(&self) -> &Planar2Params {
        &self.params
    }

    /// Mass matrix entries `(M11, M12, M22)` at `q2`.
    #[inline]
    fn mass_entries(&self, c2: f64) -> (f64, f64, f64) {
        self.terms().mass_entries(c2)
    }

    /// Bias `C qd + g` from precomputed trigonometry.
    #[inline]
    fn bias_entries(&self, q: &[f64], qd: &[f64], s2: f64) -> (f64, f64) {
        self.terms().bias_entries([q[0], q[1]], [qd[0], qd[1]], s2)
    }

    /// The closed form's constant groups as numbers of a [`Real`] type (one lane).
    #[inline]
    #[must_use]
    pub fn terms(&self) -> Planar2Terms<f64> {
        Planar2Terms {
            a: self.a,
            b: self.b,
            d: self.d,
            g1: self.g1,
            g2: self.g2,
            gravity: self.params.gravity != 0.0,
        }
    }
}

impl Planar2 {
    /// `((M11, M12, M22), (b1, b2))` at `(q, qd)`: [`Dynamics::mass_matrix_and_bias`] without
    /// the matrix, for the simulation's two-joint fast path. Does not allocate.
    #[inline]
    #[must_use]
    pub fn mass_and_bias(&self, q: &[f64], qd: &[f64]) -> ((f64, f64, f64), (f64, f64)) {
        self.terms().mass_and_bias([q[0], q[1]], [qd[0], qd[1]])
    }
}

/// The constant groups of the closed form (`a`, `b`, `d`, `g1`, `g2` of [`Planar2`]) for one
/// arm (`f64`) or several at once (see [`crate::numeric::lanes`]): the closed form written
/// once for both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planar2Terms<T> {
    /// `m1 lc1² + m2 (l1² + lc2²) + I1 + I2`
    pub a: T,
    /// `m2 l1 lc2`
    pub b: T,
    /// `m2 lc2² + I2`
    pub d: T,
    /// `(m1 lc1 + m2 l1) g`
    pub g1: T,
    /// `m2 lc2 g`
    pub g2: T,
    /// Whether there is gravity (the same for every lane).
    pub gravity: bool,
}

impl<T: Real> Planar2Terms<T> {
    /// `(M11, M12, M22)` from `c2 = cos q2`.
    #[inline(always)]
    pub fn mass_entries(&self, c2: T) -> (T, T, T) {
        let bc = self.b * c2;
        (self.a + T::splat(2.0) * bc, self.d + bc, self.d)
    }

    /// `C qd + g` from `s2 = sin q2`.
    #[inline(always)]
    pub fn bias_entries(&self, q: [T; 2], qd: [T; 2], s2: T) -> (T, T) {
        let hc = -self.b * s2;
        let [qd1, qd2] = qd;
        let (mut b1, mut b2) = (hc * qd2 * (T::splat(2.0) * qd1 + qd2), -hc * qd1 * qd1);
        if self.gravity {
            let c1 = sin_cos_lanes(q[0]).1;
            let c12 = sin_cos_lanes(q[0] + q[1]).1;
            b1 = b1 + (self.g1 * c1 + self.g2 * c12);
            b2 = b2 + self.g2 * c12;
        }
        (b1, b2)
    }

    /// `((M11, M12, M22), (b1, b2))` at `(q, qd)`.
    #[inline(always)]
    pub fn mass_and_bias(&self, q: [T; 2], qd: [T; 2]) -> ((T, T, T), (T, T)) {
        let (s2, c2) = sin_cos_lanes(q[1]);
        (self.mass_entries(c2), self.bias_entries(q, qd, s2))
    }
}

impl Dynamics for Planar2 {
    type Data = ();

    fn dof(&self) -> usize {
        2
    }

    fn as_planar2(&self) -> Option<&Planar2> {
        Some(self)
    }

    fn make_data(&self) -> Self::Data {}

    fn mass_matrix(&self, _: &mut (), q: &[f64], mass: &mut DMatrix<f64>) {
        let (m11, m12, m22) = self.mass_entries(cos(q[1]));
        mass[(0, 0)] = m11;
        mass[(0, 1)] = m12;
        mass[(1, 0)] = m12;
        mass[(1, 1)] = m22;
    }

    fn coriolis_matrix(&self, _: &mut (), q: &[f64], qd: &[f64], coriolis: &mut DMatrix<f64>) {
        let hc = -self.b * sin(q[1]);
        coriolis[(0, 0)] = hc * qd[1];
        coriolis[(0, 1)] = hc * (qd[0] + qd[1]);
        coriolis[(1, 0)] = -hc * qd[0];
        coriolis[(1, 1)] = 0.0;
    }

    fn gravity(&self, _: &mut (), q: &[f64], gravity: &mut [f64]) {
        if self.params.gravity == 0.0 {
            gravity[0] = 0.0;
            gravity[1] = 0.0;
            return;
        }
        let c1 = cos(q[0]);
        let c12 = cos(q[0] + q[1]);
        gravity[0] = self.g1 * c1 + self.g2 * c12;
        gravity[1] = self.g2 * c12;
    }

    fn bias(&self, _: &mut (), q: &[f64], qd: &[f64], bias: &mut [f64]) {
        let (b1, b2) = self.bias_entries(q, qd, sin(q[1]));
        bias[0] = b1;
        bias[1] = b2;
    }

    fn mass_matrix_and_bias(
        &self,
        _: &mut (),
        q: &[f64],
        qd: &[f64],
        mass: &mut DMatrix<f64>,
        bias: &mut [f64],
    ) {
        let ((m11, m12, m22), (b1, b2)) = self.mass_and_bias(q, qd);
        mass[(0, 0)] = m11;
        mass[(0, 1)] = m12;
        mass[(1, 0)] = m12;
        mass[(1, 1)] = m22;
        bias[0] = b1;
        bias[1] = b2;
    }

    fn inverse_dynamics(&self, _: &mut (), q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        let (s2, c2) = sin_cos(q[1]);
        let (m11, m12, m22) = self.mass_entries(c2);
        let (b1, b2) = self.bias_entries(q, qd, s2);
        tau[0] = m11 * qdd[0] + m12 * qdd[1] + b1;
        tau[1] = m12 * qdd[0] + m22 * qdd[1] + b2;
    }

    fn forward_dynamics(
        &self,
        _: &mut (),
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let (s2, c2) = sin_cos(q[1]);
        let (m11, m12, m22) = self.mass_entries(c2);
        let (b1, b2) = self.bias_entries(q, qd, s2);
        let det = m11 * m22 - m12 * m12;
        if !(det > 0.0 && m11 > 0.0) {
            // The failing pivot of a Cholesky factorisation, as `cholesky_in_place` reports it.
            return Err(DynamicsError::NotPositiveDefinite {
                pivot: usize::from(m11 > 0.0),
                value: if m11 > 0.0 { det / m11 } else { m11 },
            });
        }
        let (r1, r2) = (tau[0] - b1, tau[1] - b2);
        qdd[0] = (m22 * r1 - m12 * r2) / det;
        qdd[1] = (m11 * r2 - m12 * r1) / det;
        Ok(())
    }

    fn kinetic_energy(&self, _: &mut (), q: &[f64], qd: &[f64]) -> f64 {
        let (m11, m12, m22) = self.mass_entries(cos(q[1]));
        0.5 * (m11 * qd[0] * qd[0] + 2.0 * m12 * qd[0] * qd[1] + m22 * qd[1] * qd[1])
    }

    fn potential_energy(&self, _: &mut (), q: &[f64]) -> f64 {
        if self.params.gravity == 0.0 {
            return 0.0;
        }
        let p = &self.params;
        let s1 = sin(q[0]);
        let s12 = sin(q[0] + q[1]);
        p.gravity * (p.mass[0] * p.com[0] * s1 + p.mass[1] * (p.length[0] * s1 + p.com[1] * s12))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_mass_matrix_at_zero_matches_hand_computation() {
        let m = Planar2::paper();
        let mut mass = DMatrix::zeros(2, 2);
        m.mass_matrix(&mut (), &[0.0, 0.0], &mut mass);
        // By hand: m1 lc1² = 0.471 * 0.154² = 0.011170236; m2 (l1 + lc2)² = 0.096 * 0.2565²
        // = 0.0063161... ; I1 + I2 = 0.00126.
        let m11 = 0.471 * 0.154f64.powi(2) + 0.096 * (0.154f64 + 0.1025).powi(2) + 0.00126;
        let m12 = 0.096 * (0.1025f64.powi(2) + 0.154 * 0.1025) + 0.00033;
        let m22 = 0.096 * 0.1025f64.powi(2) + 0.00033;
        assert!((mass[(0, 0)] - m11).abs() < 1e-15);
        assert!((mass[(0, 1)] - m12).abs() < 1e-15);
        assert!((mass[(1, 1)] - m22).abs() < 1e-15);
    }

    #[test]
    fn payload_adds_its_inertia_about_joint_2() {
        // Link 2's inertia about joint 2, m lc² + I, grows by m_p l2² exactly.
        let p = Planar2Params::PAPER;
        let q = p.with_payload(0.3);
        let about_joint = |p: &Planar2Params| p.mass[1] * p.com[1] * p.com[1] + p.inertia[1];
        let grown = about_joint(&q) - about_joint(&p);
        assert!((grown - 0.3 * 0.205f64.powi(2)).abs() < 1e-15, "{grown}");
        assert!((q.mass[1] - 0.396).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters_naming_them() {
        let mut p = Planar2Params::PAPER;
        p.mass[1] = -0.1;
        assert_eq!(Planar2::new(p).unwrap_err().key, "mass[1]");
        let mut p = Planar2Params::PAPER;
        p.length[0] = f64::NAN;
        assert_eq!(Planar2::new(p).unwrap_err().key, "length[0]");
        let mut p = Planar2Params::PAPER;
        p.mass[1] = 0.0;
        p.inertia[1] = 0.0;
        assert!(Planar2::new(p).is_err());
    }
}
