//! NumPy in and out: array-likes of one sample `(n,)` or many `(samples, n)`, checked
//! against the width the callee needs, and `float64` results of the same layout.

use numpy::ndarray::{Array2, Axis, CowArray, Ix1, Ix2};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn};
use pyo3::prelude::*;

use crate::errors;

/// An input of `width` columns: one sample (1-D) or many (2-D, time-major). Borrowed from
/// the NumPy array when it is already C-ordered float64, copied otherwise; either way it can
/// be read with the GIL released.
pub struct Samples<'a> {
    /// `samples x width`, standard layout.
    pub data: CowArray<'a, f64, Ix2>,
    /// Whether the caller passed one sample (results are then 1-D).
    pub single: bool,
}

impl<'a> Samples<'a> {
    /// Reads `value` (anything `numpy.asarray` accepts) as samples of `width` columns.
    pub fn read(
        value: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        width: usize,
        name: &str,
    ) -> PyResult<Self> {
        let view = value.as_array();
        let shape = view.shape().to_vec();
        let bad = |e: &dyn std::fmt::Display| errors::shape(format!("{name}: {e}"));
        let (single, data) = match shape.as_slice() {
            [n] if *n == width => {
                let v = view.into_dimensionality::<Ix1>().map_err(|e| bad(&e))?;
                (true, CowArray::from(v.to_owned().insert_axis(Axis(0))))
            }
            [_, n] if *n == width => {
                let v = view.into_dimensionality::<Ix2>().map_err(|e| bad(&e))?;
                if v.is_standard_layout() {
                    (false, CowArray::from(v))
                } else {
                    (false, CowArray::from(v.as_standard_layout().into_owned()))
                }
            }
            _ => {
                return Err(errors::shape(format!(
                    "{name}: shape {shape:?}; expected ({width},) for one sample or (samples, {width})"
                )));
            }
        };
        Ok(Self { data, single })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.nrows()
    }

    /// Row `k` as a slice.
    pub fn row(&self, k: usize) -> &[f64] {
        let w = self.data.ncols();
        let all = self.data.as_slice().expect("standard layout");
        &all[k * w..(k + 1) * w]
    }
}

/// Checks that several inputs have the same number of samples.
pub fn same_len(inputs: &[(&str, &Samples<'_>)]) -> PyResult<usize> {
    let n = inputs[0].1.len();
    for (name, s) in inputs {
        if s.len() != n || s.single != inputs[0].1.single {
            return Err(errors::shape(format!(
                "{name}: {} samples, {} has {n}",
                s.len(),
                inputs[0].0
            )));
        }
    }
    Ok(n)
}

/// A `samples x width` result as a NumPy array: 1-D if the input was one sample.
pub fn output<'py>(py: Python<'py>, data: Array2<f64>, single: bool) -> Bound<'py, PyAny> {
    if single {
        data.index_axis_move(Axis(0), 0).into_pyarray(py).into_any()
    } else {
        data.into_pyarray(py).into_any()
    }
}

/// A value that is either a number for every joint or one per joint.
pub fn per_joint(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    if let Ok(x) = value.extract::<f64>() {
        return Ok(vec![x]);
    }
    value.extract::<Vec<f64>>().map_err(|_| {
        errors::param(format!(
            "{name}: expected a number or a sequence of numbers, got {}",
            value
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })
}

/// Broadcasts per-joint values to `n` joints (a single number is repeated).
pub fn broadcast(values: Vec<f64>, n: usize) -> Vec<f64> {
    if values.len() == 1 && n > 1 {
        vec![values[0]; n]
    } else {
        values
    }
}
