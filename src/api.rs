//! The public entry points: run a scenario (typed, TOML, JSON or a JSON value) or check it
//! without running. No panic escapes: one would be a bug, reported as
//! [`FlexarmError::Simulation`].

use crate::families::build;
use crate::record::Record;
use crate::setup::Setup;
use crate::{FlexarmError, Scenario, ScenarioError, SimResult, SimulationError};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs a scenario. Invalid scenarios give [`FlexarmError::Scenario`] naming the field; a
/// run that goes unstable is a result with `diverged = true`, not an error.
pub fn simulate(scenario: &Scenario) -> Result<SimResult, FlexarmError> {
    guarded(|| run(scenario))
}

fn run(scenario: &Scenario) -> Result<SimResult, FlexarmError> {
    let setup = Setup::new(scenario)?;
    Ok(build::<f64, _>(
        scenario,
        &setup,
        Record { setup: &setup },
    )??)
}

/// `f()`, with a panic turned into a [`SimulationError`].
pub(crate) fn guarded<R>(f: impl FnOnce() -> Result<R, FlexarmError>) -> Result<R, FlexarmError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(SimulationError {
                message: format!("internal error (please report): {what}"),
            }
            .into())
        }
    }
}

/// Parses JSON text and runs it.
pub fn simulate_json(text: &str) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_json_str(text)?)
}

/// Parses TOML text and runs it.
pub fn simulate_toml(text: &str) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_toml_str(text)?)
}

/// Runs a scenario given as a JSON value (a Python dict).
pub fn simulate_value(value: serde_json::Value) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_value(value)?)
}

/// Checks a scenario without running it (everything [`simulate`] would reject up front,
/// including the constructors' parameter checks): the same construction, and a one-period run
/// for the checks that need the first sample (the sensor channels).
pub fn validate(scenario: &Scenario) -> Result<(), ScenarioError> {
    let setup = Setup::new(scenario)?;
    // Modes from the model come from the whole run (its final state), not the dry one.
    let mut dry = crate::shaper::resolve_model_modes(scenario)?.unwrap_or_else(|| scenario.clone());
    dry.duration_s = setup.period_s;
    match simulate(&dry) {
        Ok(_) => Ok(()),
        Err(FlexarmError::Scenario(e)) => Err(e),
        Err(FlexarmError::Simulation(_)) => Ok(()),
    }
}
