//! `flexarm._native.Simulator`: a scenario stepped from Python one control period at a time
//! (the Rust side is `flexarm::simulator::Stepper`). The GIL is released inside `step(n)`;
//! every call catches panics like the rest of the binding.

use crate::to_py_err;
use flexarm::simulator::{stepper, Stepper};
use flexarm::{FlexarmError, Scenario};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// A scenario stepped by the caller.
#[pyclass(module = "flexarm._native")]
pub struct Simulator {
    core: Mutex<Box<dyn Stepper>>,
}

fn caught<R>(f: impl FnOnce() -> R) -> PyResult<R> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".to_owned());
        PyRuntimeError::new_err(format!(
            "internal error (Rust panic caught at the binding): {what}"
        ))
    })
}

impl Simulator {
    fn with<R>(&self, f: impl FnOnce(&mut dyn Stepper) -> R) -> PyResult<R> {
        let mut core = self
            .core
            .lock()
            .map_err(|_| PyRuntimeError::new_err("simulator poisoned by an earlier panic"))?;
        caught(|| f(core.as_mut()))
    }
}

#[pymethods]
impl Simulator {
    /// A simulator of the scenario written as JSON text, at its start.
    #[new]
    fn new(py: Python<'_>, json: String) -> PyResult<Self> {
        let built = py.detach(move || {
            caught(|| {
                Scenario::from_json_str(&json)
                    .map_err(FlexarmError::from)
                    .and_then(|s| stepper(&s))
            })
        })?;
        match built {
            Ok(core) => Ok(Self {
                core: Mutex::new(core),
            }),
            Err(e) => Err(to_py_err(py, e)),
        }
    }

    /// Back to the start state at t = 0.
    fn reset(&self) -> PyResult<()> {
        self.with(|c| c.reset())
    }

    /// Up to `n` periods of the scenario's law (GIL released); returns the periods done.
    fn step(&self, py: Python<'_>, n: usize) -> PyResult<usize> {
        py.detach(|| self.with(|c| c.step(n)))
    }

    /// One period with the torque `u` held instead of the law's; returns False if the run
    /// diverged (then `divergence()` says when and why).
    fn step_with(&self, u: Vec<f64>) -> PyResult<bool> {
        self.with(|c| c.step_with(&u))?
            .map_err(PyValueError::new_err)
    }

    /// Time of the current sample (s).
    fn time_s(&self) -> PyResult<f64> {
        self.with(|c| c.time_s())
    }

    /// Coordinates now.
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.with(|c| c.q())?.into_pyarray(py))
    }

    /// Rates now.
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.with(|c| c.qd())?.into_pyarray(py))
    }

    /// The controlled output now.
    fn output<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.with(|c| c.output())?.into_pyarray(py))
    }

    /// The law's sensor readings at the current sample, by channel.
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let channels = self.with(|c| c.sensors())?;
        let d = PyDict::new(py);
        for (name, values) in channels {
            d.set_item(name, values.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// Actuators.
    fn actuators(&self) -> PyResult<usize> {
        self.with(|c| c.actuators())
    }

    /// Coordinate names.
    fn coordinate_names(&self) -> PyResult<Vec<String>> {
        self.with(|c| c.coordinate_names())
    }

    /// `(time of the last good sample, reason)` once diverged, else None.
    fn divergence(&self) -> PyResult<Option<(f64, String)>> {
        self.with(|c| c.divergence())
    }
}
