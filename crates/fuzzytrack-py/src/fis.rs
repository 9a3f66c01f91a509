//! `fuzzytrack.Fis`: a fuzzy inference system with MATLAB's semantics.

use std::sync::Arc;

use fuzzytrack_fis::Fis;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{Samples, output};
use crate::errors;

/// A fuzzy inference system (Mamdani or Takagi-Sugeno), evaluated as MATLAB's ``evalfis``.
///
/// Build it with ``Fis.from_file(path)`` (a MATLAB ``.fis`` file or its TOML form) or
/// ``Fis.from_string(text, format="fis" | "toml")``. ``fis.eval(x)`` takes one input vector
/// ``(inputs,)`` or many ``(n, inputs)`` and returns ``(outputs,)`` or ``(n, outputs)``
/// float64. Inputs out of range are clamped unless the file says ``OutOfRange='extend'``.
///
/// >>> fis = Fis.from_file("fis/tipper.fis")
/// >>> round(float(fis.eval([2.0, 1.0])[0]), 4)
/// 7.0169
#[pyclass(module = "fuzzytrack", name = "Fis", frozen)]
pub struct PyFis {
    pub(crate) fis: Arc<Fis>,
}

#[pymethods]
impl PyFis {
    /// Reads a MATLAB ``.fis`` file or its TOML form (``.toml``).
    ///
    /// Raises ``FisError`` naming the file and the line or part at fault.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            fis: Arc::new(Fis::load(&path).map_err(errors::fis)?),
        })
    }

    /// Reads a rule base from text, ``format`` ``"fis"`` (MATLAB) or ``"toml"``.
    #[staticmethod]
    #[pyo3(signature = (text, format = "fis"))]
    fn from_string(text: &str, format: &str) -> PyResult<Self> {
        let fis = match format {
            "fis" => Fis::from_fis_str(text),
            "toml" => Fis::from_toml_str(text),
            other => {
                return Err(errors::fis(format!(
                    "format {other:?}: expected \"fis\" or \"toml\""
                )));
            }
        }
        .map_err(errors::fis)?;
        Ok(Self { fis: Arc::new(fis) })
    }

    /// The system's name.
    #[getter]
    fn name(&self) -> String {
        self.fis.name().to_owned()
    }

    /// Number of inputs.
    #[getter]
    fn num_inputs(&self) -> usize {
        self.fis.num_inputs()
    }

    /// Number of outputs.
    #[getter]
    fn num_outputs(&self) -> usize {
        self.fis.num_outputs()
    }

    /// Input names, in order.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        (0..self.fis.num_inputs())
            .map(|i| self.fis.input_name(i).to_owned())
            .collect()
    }

    /// Output names, in order.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        (0..self.fis.num_outputs())
            .map(|j| self.fis.output_name(j).to_owned())
            .collect()
    }

    /// Input ranges ``[(lo, hi), ...]``.
    #[getter]
    fn input_ranges(&self) -> Vec<(f64, f64)> {
        (0..self.fis.num_inputs())
            .map(|i| {
                let r = self.fis.input_range(i);
                (r[0], r[1])
            })
            .collect()
    }

    /// Evaluates the system at ``x``: shape ``(inputs,)`` gives ``(outputs,)``,
    /// ``(n, inputs)`` gives ``(n, outputs)``. Releases the GIL.
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let x = Samples::read(&x, self.fis.num_inputs(), "x")?;
        let fis = &*self.fis;
        let m = fis.num_outputs();
        let y = py.detach(|| {
            let mut data = fis.make_data();
            let mut y = Array2::zeros((x.len(), m));
            for (k, mut row) in y.rows_mut().into_iter().enumerate() {
                let out = row.as_slice_mut().expect("standard layout");
                fis.evaluate(&mut data, x.row(k), out);
            }
            y
        });
        Ok(output(py, y, x.single))
    }

    /// Every intermediate result at one input vector ``x``: a dict with ``inputs``,
    /// ``inputs_used`` (after clamping), ``memberships`` (``{input: {term: degree}}``),
    /// ``rules`` (rule, text, strength, ln_strength, relative), ``outputs``, ``status`` and
    /// ``log_space``; as ``fuzzytrack fis eval --explain``.
    fn explain<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        if x.len() != self.fis.num_inputs() {
            return Err(errors::shape(format!(
                "x: {} values, '{}' has {} inputs",
                x.len(),
                self.fis.name(),
                self.fis.num_inputs()
            )));
        }
        let e = self.fis.explain(&x);
        let d = PyDict::new(py);
        d.set_item("inputs", e.inputs.clone())?;
        d.set_item("inputs_used", e.inputs_used.clone())?;
        let memberships = PyDict::new(py);
        for (name, terms) in e.input_names.iter().zip(&e.memberships) {
            let t = PyDict::new(py);
            for (term, mu) in terms {
                t.set_item(term, mu)?;
            }
            memberships.set_item(name, t)?;
        }
        d.set_item("memberships", memberships)?;
        let rules = PyList::empty(py);
        for r in &e.rules {
            let rd = PyDict::new(py);
            rd.set_item("rule", r.rule)?;
            rd.set_item("text", &r.text)?;
            rd.set_item("strength", r.strength)?;
            rd.set_item("ln_strength", r.ln_strength)?;
            rd.set_item("relative", r.relative)?;
            rules.append(rd)?;
        }
        d.set_item("rules", rules)?;
        let outputs = PyDict::new(py);
        for (name, y) in e.output_names.iter().zip(&e.outputs) {
            outputs.set_item(name, y)?;
        }
        d.set_item("outputs", outputs)?;
        let status: Vec<String> = e.status.iter().map(|s| format!("{s:?}")).collect();
        d.set_item("status", status)?;
        d.set_item("log_space", e.log_space)?;
        Ok(d)
    }

    /// The system as MATLAB ``.fis`` text (as ``writefis`` lays it out).
    fn to_fis(&self) -> String {
        self.fis.definition().to_fis_string()
    }

    /// The system in fuzzytrack's TOML form.
    fn to_toml(&self) -> String {
        self.fis.definition().to_toml_string()
    }

    fn __str__(&self) -> String {
        self.fis.to_string()
    }

    pub(crate) fn __repr__(&self) -> String {
        format!(
            "Fis(name={:?}, inputs={:?}, outputs={:?}, rules={})",
            self.fis.name(),
            self.input_names(),
            self.output_names(),
            self.fis.num_rules()
        )
    }
}
