//! # flexarm — dynamics and control of flexible robot arms
//!
//! The root package: the `std` side of the project over the two `no_std` cores, re-exported
//! as [`dyn_core`] and [`ctrl`]:
//! - [`scenario`]: the scenario schema (TOML, JSON, `serde_json::Value`) and its validation;
//! - [`runner`]: [`simulate`] and the text/value front doors, building plant, controller and
//!   reference once and recording a [`SimResult`];
//! - [`metrics`]: the summary figures;
//! - [`closed_loop`]: the fixed-rate loop with zero-order hold.
//!
//! See `docs/scenarios.md` for every field, unit and default.

pub use flex_ctrl as ctrl;
pub use flex_dyn as dyn_core;

pub mod closed_loop;
pub mod metrics;
pub mod result;
pub mod runner;
pub mod scenario;

pub use result::{FlexarmError, Metrics, ScenarioError, SimResult, SimulationError, Table};
pub use runner::{simulate, simulate_json, simulate_toml, simulate_value, validate};
pub use scenario::Scenario;
