//! # flexarm — dynamics and control of flexible robot arms
//!
//! The root package: the `std` side of the project (scenario schema, runner and metrics land
//! here) over the two `no_std` cores, re-exported as [`dyn_core`] and [`ctrl`].

pub use flex_ctrl as ctrl;
pub use flex_dyn as dyn_core;

pub mod closed_loop;
pub mod experiments;
pub mod result;

pub use result::{FlexarmError, Metrics, ScenarioError, SimResult, SimulationError, Table};
