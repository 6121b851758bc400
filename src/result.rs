//! What a simulation returns: arrays sized before the loop, metrics, and the divergence flag.
//!
//! This is the interface between the runner (`runner.rs`) and its front ends (the Rust CLI,
//! the Python binding in `crates/flex-py`): every array is a row-major `Table` of f64, one row
//! per control sample.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// A row-major table: `rows` samples of `columns` values each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Table {
    /// Number of columns (values per sample).
    pub columns: usize,
    /// `rows × columns` values, row after row.
    pub data: Vec<f64>,
}

impl Table {
    /// An empty table with `columns` columns and room for `rows` rows.
    pub fn with_capacity(columns: usize, rows: usize) -> Self {
        Self {
            columns,
            data: Vec::with_capacity(columns * rows),
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len().checked_div(self.columns).unwrap_or(0)
    }

    /// Appends one row (its length must be `columns`).
    pub fn push_row(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns);
        self.data.extend_from_slice(row);
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.columns..(i + 1) * self.columns]
    }
}

/// Summary figures of a run. Error norms are over the tracking error of the scenario's
/// controlled output (documented per controller kind in `docs/scenarios.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Metrics {
    /// max over samples and components of |e|.
    pub max_error: f64,
    /// sqrt(mean over samples of |e|²), |e| the Euclidean norm of the error vector.
    pub rms_error: f64,
    /// sqrt(Σ over samples of |e|² · Δt): the L2 norm of the error signal.
    pub error_2norm: f64,
    /// First time after which |e| stays within the scenario's settling band, if it does.
    pub settling_time: Option<f64>,
    /// max over samples and actuators of |u|.
    pub peak_torque: f64,
    /// Total mechanical energy of the plant at the last sample.
    pub final_energy: f64,
}

/// The result of one simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SimResult {
    /// Sample times (s), one per control period.
    pub t: Vec<f64>,
    /// Generalized coordinates at each sample.
    pub q: Table,
    /// Generalized velocities.
    pub qd: Table,
    /// Actuator torques applied from each sample on (after limits).
    pub u: Table,
    /// The controlled output (tip position, tip angle or link angles — per plant kind).
    pub tip: Table,
    /// The reference for the controlled output.
    pub reference: Table,
    /// reference − output.
    pub error: Table,
    /// Total mechanical energy at each sample.
    pub energy: Vec<f64>,
    /// Names of the columns of `q` (e.g. `theta1`, `delta11`).
    pub coordinate_names: Vec<String>,
    /// What each part of the law did, one table per name and a row per sample: the command
    /// before the actuator limits (`unsaturated`) and the law's own terms (`proportional`,
    /// `gravity`, `fast`, … — per law, `flex_ctrl::NamedTerms`; flags as 0/1).
    pub terms: BTreeMap<String, Table>,
    /// With an `estimator`: the estimate q̂ the law ran on at each sample (from the readings
    /// up to the sample before); empty without one.
    #[serde(default)]
    pub estimate_q: Table,
    /// The estimate of q̇.
    #[serde(default)]
    pub estimate_qd: Table,
    /// q̂ − q at each sample.
    #[serde(default)]
    pub estimate_error_q: Table,
    /// q̂̇ − q̇ at each sample.
    #[serde(default)]
    pub estimate_error_qd: Table,
    /// With `estimator.torque_bias`: the estimated torque bias d̂ per joint (N m) at each
    /// sample — the torque the joint receives beyond the command (a joint friction's, with its
    /// sign: −F_c tanh(θ̇ / v_s) for a tanh Coulomb friction). Empty otherwise.
    #[serde(default)]
    pub estimate_torque_bias: Table,
    /// Summary figures.
    pub metrics: Metrics,
    /// True when the state stopped being finite before the end.
    pub diverged: bool,
    /// When diverged: the time of the last finite sample, or the start time if even the first
    /// sample could not be computed (arrays then empty).
    pub diverged_at: Option<f64>,
    /// When diverged: why (the torque, a recorded value or the integration not finite, or the
    /// state beyond `metrics.divergence_bound`, naming the coordinate).
    pub diverged_reason: Option<String>,
}

/// A scenario that cannot be run as written: `path` names the field (`plant.links[1].length_m`),
/// `message` says what is wrong and quotes the value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioError {
    /// Dotted path of the offending field; empty for the document as a whole.
    pub path: String,
    /// What is wrong, with the bad value.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A failure while running a valid scenario (not divergence, which is a result).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SimulationError {
    /// What went wrong.
    pub message: String,
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for SimulationError {}

/// Either failure of [`crate::simulate_json`] and friends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FlexarmError {
    /// The scenario is invalid.
    Scenario(ScenarioError),
    /// The run failed.
    Simulation(SimulationError),
}

impl fmt::Display for FlexarmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Scenario(e) => e.fmt(f),
            Self::Simulation(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for FlexarmError {}

impl From<ScenarioError> for FlexarmError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

impl From<SimulationError> for FlexarmError {
    fn from(e: SimulationError) -> Self {
        Self::Simulation(e)
    }
}
