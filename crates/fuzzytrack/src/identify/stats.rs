//! Uncertainty and identifiability of least-squares estimates, from the Jacobian at the
//! optimum.
//!
//! With `m` residuals `r(θ)`, `p` parameters and the Jacobian `J = ∂r/∂θ` at the estimate,
//! the residual variance is `s² = |r|² / (m - p)` and, to first order and for white residuals,
//! the covariance of the estimate is `s² (JᵀJ)⁻¹`. Parameters of different units are compared
//! through the scaled Jacobian `J_s = J diag(c)` (`c_k` a typical size of parameter `k`: its
//! start value), whose singular value decomposition `J_s = U Σ Vᵀ` shows what the data pin
//! down: along the right singular vector `v_i` the estimate's standard deviation, relative to
//! the parameter sizes, is `s / σ_i`.
//!
//! A direction is **unidentifiable** when that relative standard deviation reaches 1 (the
//! data cannot tell the combination from zero: a change of the parameters by their own size
//! along it is hidden in the noise) or when `σ_i` is numerically zero (`σ_i <= 1e-9 σ_1`, a
//! parameter that never affects the output or an exact trade-off). Such a direction is
//! reported as the combination of the parameters it moves (every parameter with a component of
//! at least [`INVOLVED`] of the largest), and the parameters it moves get no standard error:
//! their values are whatever the fit started from, not a measurement. The covariance is the
//! pseudo-inverse over the identifiable directions only.

use nalgebra::{DMatrix, DVector};

/// A parameter takes part in an unidentifiable direction when its component is at least this
/// fraction of the direction's largest.
pub const INVOLVED: f64 = 0.1;

/// Singular values below this fraction of the largest are numerically zero.
pub const RANK_TOL: f64 = 1e-9;

/// A combination of parameters that the data cannot determine.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "scenario", derive(serde::Serialize))]
pub struct Unidentifiable {
    /// The parameters it moves (indices and names), largest component first, with the change
    /// of each [its unit] per unit change of the first.
    pub params: Vec<(usize, String, f64)>,
    /// Relative standard deviation along the direction (`s / σ_i`; infinite for a zero
    /// singular value).
    pub relative_std: f64,
    /// `σ_i / σ_1`.
    pub singular_ratio: f64,
}

impl Unidentifiable {
    /// The combination in words: `a, b move together (Δb = -0.5 Δa)`, or `a has no effect`.
    #[must_use]
    pub fn describe(&self) -> String {
        match self.params.as_slice() {
            [] => String::new(),
            [(_, name, _)] => {
                if self.singular_ratio <= RANK_TOL {
                    format!("{name} has no effect on the logged angles")
                } else {
                    format!(
                        "{name} is not determined by the logs (relative standard deviation {:.3})",
                        self.relative_std
                    )
                }
            }
            [(_, first, _), rest @ ..] => {
                let ratios: Vec<String> = rest
                    .iter()
                    .map(|(_, n, c)| {
                        format!(
                            "Δ{n} = {} Δ{first}",
                            crate::model::base_params::significant(*c, 4)
                        )
                    })
                    .collect();
                format!(
                    "{first} and {} trade off: moving them together with {} leaves the fit unchanged",
                    rest.iter()
                        .map(|(_, n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    ratios.join(", ")
                )
            }
        }
    }
}

/// Standard errors, correlations and identifiability of an estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Residual standard deviation `s` [residual unit].
    pub residual_std: f64,
    /// Degrees of freedom `m - p`.
    pub dof: usize,
    /// Standard error of each parameter; `None` when it takes part in an unidentifiable
    /// direction.
    pub std: Vec<Option<f64>>,
    /// Correlation matrix over the identifiable subspace (`NaN` for unidentifiable rows).
    pub correlation: DMatrix<f64>,
    /// Singular values of the scaled Jacobian, largest first.
    pub singular_values: Vec<f64>,
    /// Condition number `σ_1 / σ_p` of the scaled Jacobian.
    pub condition: f64,
    /// The combinations the data cannot determine.
    pub unidentifiable: Vec<Unidentifiable>,
}

/// Whether a direction of the scaled Jacobian with `σ_i / σ_1 = ratio` and relative standard
/// deviation `s / σ_i = rel_std` is determined by the data (see the module's rule).
fn identifiable(ratio: f64, rel_std: f64) -> bool {
    ratio > RANK_TOL && rel_std < 1.0
}

/// The linear least-squares estimate of `θ` in `a θ ≈ b` with the parameters the data do not
/// determine held at the prior `prior`, and its uncertainty (`scale` and `names` as for
/// [`uncertainty`]).
///
/// The full least squares (the pseudo-inverse) would move the combinations the data do not
/// determine by whatever the noise and any model error put into them, and with them every
/// parameter correlated to them, far beyond the standard errors, which [`uncertainty`] takes
/// over the identifiable directions only. Here every parameter taking part in an
/// unidentifiable direction is held at its prior and the others are fitted given them, again
/// until the fitted ones are all identifiable; their standard errors are those of that fit.
/// The [`Uncertainty`] returned names the unidentifiable combinations of the full problem
/// (and any found among the fitted ones), gives no standard error to the held parameters and
/// keeps the full problem's singular values and condition number.
#[must_use]
pub fn estimate_holding_unidentifiable(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    prior: &[f64],
    scale: &[f64],
    names: &[String],
) -> (Vec<f64>, Uncertainty) {
    let p = a.ncols();
    let full = lstsq(a, b);
    let mut u = uncertainty(a, (b - a * &full).as_slice(), scale, names);
    if u.unidentifiable.is_empty() {
        return (full.iter().copied().collect(), u);
    }
    let mut held: Vec<bool> = u.std.iter().map(Option::is_none).collect();
    loop {
        let free: Vec<usize> = (0..p).filter(|&k| !held[k]).collect();
        let mut estimate = prior.to_vec();
        let mut rhs = b.clone();
        for k in (0..p).filter(|&k| held[k]) {
            rhs.axpy(-prior[k], &a.column(k), 1.0);
        }
        let a_free = a.select_columns(&free);
        if !free.is_empty() {
            let x = lstsq(&a_free, &rhs);
            for (j, &k) in free.iter().enumerate() {
                estimate[k] = x[j];
            }
        }
        let residuals = b - a * DVector::from_column_slice(&estimate);
        let sub_scale: Vec<f64> = free.iter().map(|&k| scale[k]).collect();
        let sub_names: Vec<String> = free.iter().map(|&k| names[k].clone()).collect();
        let sub = uncertainty(&a_free, residuals.as_slice(), &sub_scale, &sub_names);
        if !sub.unidentifiable.is_empty() && !free.is_empty() {
            for (j, &k) in free.iter().enumerate() {
                held[k] |= sub.std[j].is_none();
            }
            for mut c in sub.unidentifiable {
                for m in &mut c.params {
                    m.0 = free[m.0];
                }
                u.unidentifiable.push(c);
            }
            continue;
        }
        let mut std = vec![None; p];
        let mut correlation = DMatrix::from_element(p, p, f64::NAN);
        for (j, &k) in free.iter().enumerate() {
            std[k] = sub.std[j];
            for (l, &kl) in free.iter().enumerate() {
                correlation[(k, kl)] = sub.correlation[(j, l)];
            }
        }
        u.residual_std = sub.residual_std;
        u.dof = sub.dof;
        u.std = std;
        u.correlation = correlation;
        return (estimate, u);
    }
}

/// Least squares by singular value decomposition.
fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    a.clone()
        .svd(true, true)
        .solve(b, 1e-14)
        .expect("the SVD was computed with both factors")
}

/// The uncertainty of a least-squares estimate with Jacobian `jacobian` (`m x p`, physical
/// units), residuals `residuals` and parameter sizes `scale` (positive).
#[must_use]
pub fn uncertainty(
    jacobian: &DMatrix<f64>,
    residuals: &[f64],
    scale: &[f64],
    names: &[String],
) -> Uncertainty {
    let (m, p) = jacobian.shape();
    let dof = m.saturating_sub(p).max(1);
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let s = (ssr / dof as f64).sqrt();
    let mut js = jacobian.clone();
    for (k, &c) in scale.iter().enumerate() {
        js.column_mut(k).scale_mut(c);
    }
    let svd = js.svd(false, true);
    let v_t = svd.v_t.expect("V was asked for");
    // Sort singular values, largest first, with their vectors.
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let sv: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let largest = sv.first().copied().unwrap_or(0.0);
    let mut unidentifiable = Vec::new();
    let mut involved = vec![false; p];
    let mut cov = DMatrix::zeros(p, p);
    for (rank, &i) in order.iter().enumerate() {
        let sigma = sv[rank];
        let v: DVector<f64> = v_t.row(i).transpose();
        let ratio = if largest > 0.0 { sigma / largest } else { 0.0 };
        let rel_std = if sigma > 0.0 {
            s / sigma
        } else {
            f64::INFINITY
        };
        if !identifiable(ratio, rel_std) {
            let vmax = v.amax();
            let mut members: Vec<(usize, f64)> = (0..p)
                .filter(|&k| v[k].abs() >= INVOLVED * vmax)
                .map(|k| (k, v[k]))
                .collect();
            members.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let (k0, v0) = members[0];
            let params = members
                .iter()
                .map(|&(k, vk)| {
                    involved[k] = true;
                    // Physical change of parameter k per unit physical change of k0.
                    let c = (vk * scale[k]) / (v0 * scale[k0]);
                    (k, names[k].clone(), c)
                })
                .collect();
            unidentifiable.push(Unidentifiable {
                params,
                relative_std: rel_std,
                singular_ratio: ratio,
            });
        } else {
            cov += (&v * v.transpose()) * (s * s / (sigma * sigma));
        }
    }
    let mut std = vec![None; p];
    for k in 0..p {
        if !involved[k] {
            std[k] = Some(scale[k] * cov[(k, k)].sqrt());
        }
    }
    let mut correlation = DMatrix::from_element(p, p, f64::NAN);
    for a in 0..p {
        for b in 0..p {
            if !involved[a] && !involved[b] {
                let d = (cov[(a, a)] * cov[(b, b)]).sqrt();
                correlation[(a, b)] = if d > 0.0 { cov[(a, b)] / d } else { 0.0 };
            }
        }
    }
    let smallest = sv.last().copied().unwrap_or(0.0);
    Uncertainty {
        residual_std: s,
        dof,
        std,
        correlation,
        singular_values: sv,
        condition: if smallest > 0.0 {
            largest / smallest
        } else {
            f64::INFINITY
        },
        unidentifiable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|k| format!("p{k}")).collect()
    }

    #[test]
    fn straight_line_fit_has_the_textbook_standard_errors() {
        // y = a + b x at x = 0..9 with residuals of known size: var(b) = s² / Σ(x - x̄)².
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let j = DMatrix::from_fn(10, 2, |r, c| if c == 0 { 1.0 } else { x[r] });
        let res: Vec<f64> = (0..10)
            .map(|k| if k % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let u = uncertainty(&j, &res, &[1.0, 1.0], &names(2));
        let s2 = 0.1f64 * 0.1 * 10.0 / 8.0;
        let sxx: f64 = x.iter().map(|v| (v - 4.5).powi(2)).sum();
        assert!((u.std[1].unwrap() - (s2 / sxx).sqrt()).abs() < 1e-12);
        let var_a = s2 * (1.0 / 10.0 + 4.5 * 4.5 / sxx);
        assert!((u.std[0].unwrap() - var_a.sqrt()).abs() < 1e-12);
        // cov(a, b) = -x̄ s² / Sxx.
        let corr = -4.5 * s2 / sxx / (var_a.sqrt() * (s2 / sxx).sqrt());
        assert!((u.correlation[(0, 1)] - corr).abs() < 1e-12);
        assert!(u.unidentifiable.is_empty());
    }

    #[test]
    fn a_zero_column_and_a_trade_off_are_named() {
        // p0 and p1 enter only as p0 + 2 p1; p2 never.
        let j = DMatrix::from_fn(20, 4, |r, c| match c {
            0 => (r as f64).sin(),
            1 => 2.0 * (r as f64).sin(),
            2 => 0.0,
            _ => (r as f64 * 0.3).cos(),
        });
        let res = vec![1e-3; 20];
        let u = uncertainty(&j, &res, &[1.0, 1.0, 1.0, 1.0], &names(4));
        assert_eq!(u.unidentifiable.len(), 2);
        assert_eq!(u.std[0], None);
        assert_eq!(u.std[1], None);
        assert_eq!(u.std[2], None);
        assert!(u.std[3].is_some());
        let text: Vec<String> = u
            .unidentifiable
            .iter()
            .map(Unidentifiable::describe)
            .collect();
        assert!(
            text.iter()
                .any(|t| t == "p2 has no effect on the logged angles"),
            "{text:?}"
        );
        // Along the null direction Δp0 = -2 Δp1.
        assert!(
            text.iter()
                .any(|t| t.contains("Δp0 = -2 Δp1") || t.contains("Δp1 = -0.5 Δp0")),
            "{text:?}"
        );
    }
}
