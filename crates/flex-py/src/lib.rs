//! `flexarm._native`: the Python extension module, a thin layer over the root package.
//!
//! The scenario crosses the boundary as text (JSON or TOML), so the Rust side owns every value
//! before the GIL is released; the whole run then happens without the GIL (`Python::detach`),
//! which is what lets `flexarm.simulate_many` use a plain thread pool. Results come back as
//! numpy arrays built from the Rust buffers without a Python object per element.
//!
//! Errors: a [`flexarm::ScenarioError`] becomes `flexarm.ScenarioError` (a `ValueError`), a
//! [`flexarm::SimulationError`] — and any panic, caught here so that none reaches Python —
//! becomes `flexarm.SimulationError`. The exception classes are defined in Python
//! (`flexarm/_errors.py`) because `ScenarioError` derives from both `FlexarmError` and
//! `ValueError`, which `create_exception!` (single base) cannot express.

use std::panic::{catch_unwind, AssertUnwindSafe};

mod linear;
mod shapes;
mod shaping;
mod simulator;

use flexarm::{FlexarmError, SimResult, Table};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Which text format the scenario is written in.
#[derive(Clone, Copy)]
enum Format {
    Json,
    Toml,
}

/// Runs the scenario on the current thread; a panic is turned into a `SimulationError` value.
fn run_caught(text: &str, format: Format) -> Result<SimResult, FlexarmError> {
    let run = AssertUnwindSafe(|| match format {
        Format::Json => flexarm::simulate_json(text),
        Format::Toml => flexarm::simulate_toml(text),
    });
    match catch_unwind(run) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_owned());
            Err(FlexarmError::Simulation(flexarm::SimulationError {
                message: format!("internal error (Rust panic caught at the binding): {what}"),
            }))
        }
    }
}

/// The Python exception for a Rust error, instantiated from `flexarm._errors`.
pub(crate) fn to_py_err(py: Python<'_>, err: FlexarmError) -> PyErr {
    let raised = (|| -> PyResult<PyErr> {
        let errors = py.import("flexarm._errors")?;
        let instance = match &err {
            FlexarmError::Scenario(e) => errors.getattr("ScenarioError")?.call1((
                e.to_string(),
                e.path.as_str(),
                e.message.as_str(),
            ))?,
            FlexarmError::Simulation(e) => errors
                .getattr("SimulationError")?
                .call1((e.message.as_str(),))?,
        };
        Ok(PyErr::from_value(instance))
    })();
    // If the exception module itself cannot be imported (a broken install), say so with the
    // original message rather than hide it.
    raised.unwrap_or_else(|import_err| {
        PyRuntimeError::new_err(format!(
            "{err} (and flexarm._errors could not be used: {import_err})"
        ))
    })
}

/// A `rows × columns` numpy array that takes over the table's buffer.
fn table_array<'py>(py: Python<'py>, table: Table) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = table.rows();
    let columns = table.columns;
    let mut data = table.data;
    // The runner only pushes whole rows; a ragged tail would be a bug, not data to show.
    data.truncate(rows * columns);
    let array = Array2::from_shape_vec((rows, columns), data)
        .map_err(|e| PyRuntimeError::new_err(format!("malformed result table: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// The result as a dict of numpy arrays and plain values (the Python `Result` wraps it).
fn result_dict(py: Python<'_>, r: SimResult) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let t: Bound<'_, PyArray1<f64>> = r.t.into_pyarray(py);
    d.set_item("t", t)?;
    d.set_item("q", table_array(py, r.q)?)?;
    d.set_item("qd", table_array(py, r.qd)?)?;
    d.set_item("u", table_array(py, r.u)?)?;
    d.set_item("tip", table_array(py, r.tip)?)?;
    d.set_item("reference", table_array(py, r.reference)?)?;
    d.set_item("error", table_array(py, r.error)?)?;
    d.set_item("energy", r.energy.into_pyarray(py))?;
    d.set_item("coordinate_names", r.coordinate_names)?;
    // With an `estimator` only: the estimate the law ran on and its error.
    for (name, table) in [
        ("estimate_q", r.estimate_q),
        ("estimate_qd", r.estimate_qd),
        ("estimate_error_q", r.estimate_error_q),
        ("estimate_error_qd", r.estimate_error_qd),
        ("estimate_torque_bias", r.estimate_torque_bias),
    ] {
        if table.rows() > 0 {
            d.set_item(name, table_array(py, table)?)?;
        }
    }
    let terms = PyDict::new(py);
    for (name, table) in r.terms {
        terms.set_item(name, table_array(py, table)?)?;
    }
    d.set_item("terms", terms)?;
    let m = PyDict::new(py);
    m.set_item("max_error", r.metrics.max_error)?;
    m.set_item("rms_error", r.metrics.rms_error)?;
    m.set_item("error_2norm", r.metrics.error_2norm)?;
    m.set_item("settling_time", r.metrics.settling_time)?;
    m.set_item("peak_torque", r.metrics.peak_torque)?;
    m.set_item("final_energy", r.metrics.final_energy)?;
    d.set_item("metrics", m)?;
    d.set_item("diverged", r.diverged)?;
    d.set_item("diverged_at", r.diverged_at)?;
    d.set_item("diverged_reason", r.diverged_reason)?;
    Ok(d)
}

fn simulate_text(py: Python<'_>, text: String, format: Format) -> PyResult<Bound<'_, PyDict>> {
    // `text` is an owned Rust String: nothing below touches a Python object until the run ends.
    let outcome = py.detach(move || run_caught(&text, format));
    match outcome {
        Ok(result) => result_dict(py, result),
        Err(err) => Err(to_py_err(py, err)),
    }
}

/// Runs a scenario written as JSON text; returns a dict of numpy arrays, metrics and the
/// divergence flag. Raises `flexarm.ScenarioError` or `flexarm.SimulationError`.
#[pyfunction]
fn simulate_json(py: Python<'_>, text: String) -> PyResult<Bound<'_, PyDict>> {
    simulate_text(py, text, Format::Json)
}

/// Runs a scenario written as TOML text; otherwise as `simulate_json`.
#[pyfunction]
fn simulate_toml(py: Python<'_>, text: String) -> PyResult<Bound<'_, PyDict>> {
    simulate_text(py, text, Format::Toml)
}

/// The extension module `flexarm._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_toml, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::shapes, m)?)?;
    m.add_function(wrap_pyfunction!(linear::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(linear::modes, m)?)?;
    m.add_function(wrap_pyfunction!(linear::zoh, m)?)?;
    m.add_function(wrap_pyfunction!(shaping::design_shaper, m)?)?;
    m.add_function(wrap_pyfunction!(shaping::shaper_residual_vibration, m)?)?;
    m.add_function(wrap_pyfunction!(shaping::shaper_model_modes, m)?)?;
    m.add_class::<simulator::Simulator>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
