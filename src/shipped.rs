//! The shipped scenarios — the one definition of every paper experiment — embedded at build
//! time from `python/flexarm/scenarios/` (the files the Python wheel ships), by name.

include!(concat!(env!("OUT_DIR"), "/shipped.rs"));

use crate::{Scenario, ScenarioError};

/// The names of every shipped scenario, sorted.
pub fn names() -> impl Iterator<Item = &'static str> {
    SHIPPED.iter().map(|(n, _)| *n)
}

/// The TOML text of the shipped scenario `name`.
pub fn text(name: &str) -> Option<&'static str> {
    SHIPPED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The shipped scenario `name`, parsed.
pub fn scenario(name: &str) -> Result<Scenario, ScenarioError> {
    let text = text(name).ok_or_else(|| ScenarioError {
        path: String::new(),
        message: format!(
            "no shipped scenario `{name}`; shipped: {}",
            names().collect::<Vec<_>>().join(", ")
        ),
    })?;
    Scenario::from_toml_str(text)
}
