//! `flexarm._native.shapes`: the link centerlines of a run (`flexarm::shapes`), as numpy arrays.
//!
//! The scenario crosses as JSON text and the coordinates are copied into a Rust table before the
//! GIL is released; the plant is built and drawn without it.

use flexarm::{FlexarmError, Table};
use numpy::ndarray::{Array2, Array4};
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The shapes of the plant of a scenario (JSON text) at each row of `q` (samples ×
/// coordinates): a dict with `points` (samples × links × points_per_link × 2, m, base frame)
/// and `motor_direction` (samples × links, rad from the x axis; `None` for plants whose
/// motors turn with their links). Raises `flexarm.ScenarioError` for an invalid scenario or a
/// `q` of the wrong width, `flexarm.SimulationError` for a plant without shapes.
#[pyfunction]
// The default is `flexarm::shapes::DEFAULT_POINTS_PER_LINK`, written as the literal so that the
// signature Python sees shows it (checked by `_DEFAULT_IS_THE_ROOTS` below).
#[pyo3(signature = (scenario_json, q, points_per_link = 21))]
pub(crate) fn shapes<'py>(
    py: Python<'py>,
    scenario_json: String,
    q: PyReadonlyArray2<'py, f64>,
    points_per_link: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let view = q.as_array();
    let table = Table {
        columns: view.ncols(),
        data: view.iter().copied().collect(),
    };
    let outcome = py.detach(move || {
        catch_unwind(AssertUnwindSafe(|| {
            flexarm::shapes::shapes_json(&scenario_json, &table, points_per_link)
        }))
        .unwrap_or_else(|_| {
            Err(FlexarmError::Simulation(flexarm::SimulationError {
                message: "internal error (Rust panic caught at the binding) in shapes".into(),
            }))
        })
    });
    let s = outcome.map_err(|e| crate::to_py_err(py, e))?;
    let points = Array4::from_shape_vec((s.samples, s.links, s.points, 2), s.xy)
        .map_err(|e| PyRuntimeError::new_err(format!("malformed shapes: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("points", points.into_pyarray(py))?;
    match s.motor_direction {
        Some(m) => {
            let rows = m.rows();
            let motor = Array2::from_shape_vec((rows, m.columns), m.data)
                .map_err(|e| PyRuntimeError::new_err(format!("malformed motor angles: {e}")))?;
            d.set_item("motor_direction", motor.into_pyarray(py))?;
        }
        None => d.set_item("motor_direction", py.None())?,
    }
    Ok(d)
}

/// The literal default of [`shapes`] is the root's.
const _DEFAULT_IS_THE_ROOTS: () = assert!(flexarm::shapes::DEFAULT_POINTS_PER_LINK == 21);
