//! Base inertial parameters: the combinations of inertial parameters that the joint torques
//! depend on, found numerically (Gautier 1991, "Numerical calculation of the base inertial
//! parameters of robots").
//!
//! Stack the regressor at many random states, `W = [Y(x_1); ...; Y(x_S)]` (`nS x p`). A
//! parameter whose column of `W` is zero never changes a torque (the first link's mass of a
//! robot turning about a vertical axis). A column that is a combination of earlier columns,
//! `w_j = Σ_k c_kj w_k`, regroups into them: the torques depend on `pi_k + c_kj pi_j` only.
//! The columns are visited in layout order and kept when they are independent of those kept
//! before (Gram-Schmidt with re-orthogonalisation on columns scaled to unit norm, a
//! QR factorisation that keeps the parameter order), so the parameters of a link regroup into
//! those of the links before it, as in Khalil & Dombre's rules: the planar arm's
//! `ZZ1R = izz1 + l1² m2`. With `K` the `r x p` matrix of these combinations,
//!
//! ```text
//! beta = K pi,    Y(x) pi = Y_B(x) beta    for every state x
//! ```
//!
//! where `Y_B` holds the kept columns of `Y`. The same construction applies to any stack of
//! rows that is linear in named parameters (the identification regressor adds friction and
//! armature columns to the rigid-body ones).

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::regressor::InertialRegressor;

/// A column whose residual after projection on the kept ones is below this fraction of its
/// own norm is a combination of them. Exact dependencies leave rounding noise (1e-15); an
/// independent column of a well-sampled stack keeps far more than this.
pub const DEPENDENCE_TOL: f64 = 1e-8;

/// Coefficients of a combination below this (relative to the column scales) are rounding
/// noise and dropped.
const COEFFICIENT_TOL: f64 = 1e-9;

/// The base parameters of a regressor: which parameters are kept, which regroup into them and
/// which have no effect at all.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    names: Vec<String>,
    /// Indices of the kept (independent) parameters, in layout order: base parameter `k` is
    /// parameter `base[k]` plus the parameters regrouped into it.
    pub base: Vec<usize>,
    /// Indices of the parameters that regroup into the kept ones.
    pub regrouped: Vec<usize>,
    /// Indices of the parameters whose column is zero: they never change the output.
    pub no_effect: Vec<usize>,
    /// `r x p`: `beta = combination * pi`.
    pub combination: DMatrix<f64>,
}

impl BaseParameters {
    /// The base parameters of a stack of rows `w` (`rows x p`) whose columns belong to the
    /// parameters `names`.
    ///
    /// # Panics
    /// When `names` does not have one entry per column.
    #[must_use]
    pub fn from_stack(w: &DMatrix<f64>, names: Vec<String>) -> Self {
        let p = w.ncols();
        assert_eq!(names.len(), p, "one name per column");
        let norms: Vec<f64> = (0..p).map(|j| w.column(j).norm()).collect();
        let largest = norms.iter().copied().fold(0.0, f64::max);
        let mut basis: Vec<DVector<f64>> = Vec::new();
        let (mut base, mut regrouped, mut no_effect) = (Vec::new(), Vec::new(), Vec::new());
        for (j, &norm) in norms.iter().enumerate() {
            // A NaN norm (a non-finite stack) counts as no effect rather than as a basis.
            if norm.is_nan() || norm <= 1e-12 * largest {
                no_effect.push(j);
                continue;
            }
            let mut r: DVector<f64> = w.column(j) / norm;
            // Twice is enough (Giraud et al. 2005).
            for _ in 0..2 {
                for b in &basis {
                    let c = b.dot(&r);
                    r.axpy(-c, b, 1.0);
                }
            }
            let left = r.norm();
            if left > DEPENDENCE_TOL {
                basis.push(r / left);
                base.push(j);
            } else {
                regrouped.push(j);
            }
        }
        let mut combination = DMatrix::zeros(base.len(), p);
        for (k, &j) in base.iter().enumerate() {
            combination[(k, j)] = 1.0;
        }
        if !regrouped.is_empty() && !base.is_empty() {
            // w_dep = W_base C, by least squares (W_base has full column rank).
            let wb = w.select_columns(base.iter());
            let wd = w.select_columns(regrouped.iter());
            let c = wb
                .svd(true, true)
                .solve(&wd, 1e-14)
                .expect("the SVD was computed with both factors");
            for (d, &j) in regrouped.iter().enumerate() {
                for (k, &b) in base.iter().enumerate() {
                    let v = c[(k, d)];
                    if (v * norms[b]).abs() > COEFFICIENT_TOL * norms[j] {
                        combination[(k, j)] = v;
                    }
                }
            }
        }
        Self {
            names,
            base,
            regrouped,
            no_effect,
            combination,
        }
    }

    /// The base parameters of a model, from its regressor at `samples` random states drawn
    /// with `seed`: positions uniform in ±π, velocities and accelerations uniform in ±2
    /// (rad/s, rad/s²). `samples = 0` picks enough for the model (`2 p / dof + 20`).
    #[must_use]
    pub fn of_model<R: InertialRegressor>(model: &R, samples: usize, seed: u64) -> Self {
        let n = model.dof();
        let p = model.inertial_param_count();
        let samples = if samples == 0 {
            2 * p / n.max(1) + 20
        } else {
            samples
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut data = model.make_data();
        let mut y = DMatrix::zeros(n, p);
        let mut w = DMatrix::zeros(n * samples, p);
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for s in 0..samples {
            for i in 0..n {
                q[i] = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                qd[i] = rng.random_range(-2.0..2.0);
                qdd[i] = rng.random_range(-2.0..2.0);
            }
            model.regressor(&mut data, &q, &qd, &qdd, &mut y);
            w.view_mut((s * n, 0), (n, p)).copy_from(&y);
        }
        Self::from_stack(&w, model.inertial_param_names())
    }

    /// Number of base parameters.
    #[must_use]
    pub fn len(&self) -> usize {
        self.base.len()
    }

    /// Whether there is none (a regressor that is all zero).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.base.is_empty()
    }

    /// Names of all the parameters, in layout order.
    #[must_use]
    pub fn param_names(&self) -> &[String] {
        &self.names
    }

    /// Names of the base parameters, each the combination it stands for:
    /// `link1.izz + 0.023716 link2.m`.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        (0..self.len()).map(|k| self.describe(k)).collect()
    }

    /// Base parameter `k` as the combination of named parameters it stands for.
    #[must_use]
    pub fn describe(&self, k: usize) -> String {
        let mut s = self.names[self.base[k]].clone();
        for &j in &self.regrouped {
            let c = self.combination[(k, j)];
            if c == 0.0 {
                continue;
            }
            let sign = if c < 0.0 { '-' } else { '+' };
            let mag = significant(c.abs(), 6);
            if mag == "1" {
                s.push_str(&format!(" {sign} {}", self.names[j]));
            } else {
                s.push_str(&format!(" {sign} {mag} {}", self.names[j]));
            }
        }
        s
    }

    /// The base parameters `beta = K pi` of the parameters `pi`.
    #[must_use]
    pub fn values(&self, pi: &[f64]) -> Vec<f64> {
        let pi = DVector::from_column_slice(pi);
        (&self.combination * pi).iter().copied().collect()
    }

    /// The base regressor: the kept columns of `y` into `y_base` (`rows x r`). Does not
    /// allocate.
    pub fn select(&self, y: &DMatrix<f64>, y_base: &mut DMatrix<f64>) {
        for (k, &j) in self.base.iter().enumerate() {
            y_base.column_mut(k).copy_from(&y.column(j));
        }
    }
}

/// `x` with `digits` significant digits, without trailing zeros (`0.023716`, `1`, `2.5e-7`):
/// the numbers of the reports and of the comments written into scenarios.
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..=6).contains(&e) {
        let s = format!("{:.*e}", digits - 1, x);
        let (m, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{exp}");
    }
    let decimals = (digits as i32 - 1 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_six_significant_digits() {
        assert_eq!(significant(0.023716, 6), "0.023716");
        assert_eq!(significant(1.0, 6), "1");
        assert_eq!(significant(0.154, 6), "0.154");
        assert_eq!(significant(2.5e-7, 6), "2.5e-7");
        assert_eq!(significant(1234.5678, 6), "1234.57");
    }

    #[test]
    fn dependent_columns_regroup_into_earlier_ones() {
        // Columns: a, 2a, 0, b, a - 3b.
        let w = DMatrix::from_row_slice(
            3,
            5,
            &[
                1.0, 2.0, 0.0, 0.0, 1.0, //
                0.0, 0.0, 0.0, 1.0, -3.0, //
                1.0, 2.0, 0.0, 2.0, -5.0,
            ],
        );
        let names = ["a", "b", "c", "d", "e"].map(String::from).to_vec();
        let bp = BaseParameters::from_stack(&w, names);
        assert_eq!(bp.base, vec![0, 3]);
        assert_eq!(bp.regrouped, vec![1, 4]);
        assert_eq!(bp.no_effect, vec![2]);
        assert_eq!(bp.names(), vec!["a + 2 b + e", "d - 3 e"]);
        let beta = bp.values(&[1.0, 1.0, 5.0, 1.0, 1.0]);
        assert!((beta[0] - 4.0).abs() < 1e-12 && (beta[1] + 2.0).abs() < 1e-12);
    }
}
