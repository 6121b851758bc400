//! What every plant family shares when it turns a scenario into a typed closed loop: the
//! timing (rate, duration, sub-steps, integrator), the start state, the actuator limits, the
//! f64 → scalar conversions of the scenario's numbers, and the error constructors.

use crate::scenario::*;
use crate::ScenarioError;
use flex_ctrl::TorqueLimits;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{Method, ParamError, State};

/// A [`ScenarioError`] at `path`.
pub(crate) fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        path: path.into(),
        message: message.into(),
    }
}

/// A constructor's [`ParamError`] placed under the scenario path `prefix`: the core's
/// `group[index].field` (the parameter struct's own names, which the scenario schema spells
/// the same way) appended to it.
pub(crate) fn param(prefix: &str, e: ParamError) -> ScenarioError {
    let field = match (e.group.is_empty(), e.index) {
        (false, Some(i)) => format!("{}[{}].{}", e.group, i, e.field),
        (false, None) => format!("{}.{}", e.group, e.field),
        (true, Some(i)) => format!("{}[{}]", e.field, i),
        (true, None) => e.field.to_string(),
    };
    at(format!("{prefix}.{field}"), e)
}

/// A constructor's [`ParamError`] reported at exactly `path` (the family's table moved it).
pub(crate) fn at(path: impl Into<String>, e: ParamError) -> ScenarioError {
    err(path, format!("{}, got {}", e.requirement, e.value))
}

/// `x` in the scalar type of the loop (exact for f64).
pub(crate) fn c<T: RealField + Copy>(x: f64) -> T {
    flex_dyn::nalgebra::convert::<f64, T>(x)
}

fn finite(path: &str, x: f64) -> Result<f64, ScenarioError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(path, format!("must be finite, got {x}")))
    }
}

/// A scenario list as a fixed-size vector, every entry finite.
pub(crate) fn vector<T: RealField + Copy, const D: usize>(
    path: &str,
    v: &[f64],
) -> Result<SVector<T, D>, ScenarioError> {
    if v.len() != D {
        return Err(err(
            path,
            format!("expected {D} values, got {} ({v:?})", v.len()),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), *x)?;
    }
    Ok(SVector::from_fn(|i, _| c(v[i])))
}

/// Timing and options shared by every kind, validated.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Control period (s).
    pub period_s: f64,
    /// Control periods; the run records `periods + 1` samples, t = 0 … duration.
    pub periods: usize,
    /// Plant sub-steps per period.
    pub substeps: usize,
    /// Integration method.
    pub method: Method,
    /// Settling band of the metrics.
    pub band: Option<f64>,
    /// Seeded sensor noise and quantization.
    pub sensors: Option<SensorSpec>,
    /// |qᵢ|, |q̇ᵢ| beyond which a run is flagged as diverged.
    pub divergence_bound: f64,
}

impl Setup {
    /// Checks and converts the scenario's timing and options.
    pub fn new(s: &Scenario) -> Result<Self, ScenarioError> {
        let rate = s.control_rate_hz;
        if !(rate.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate)) {
            return Err(err(
                "control_rate_hz",
                format!("must be in [{MIN_RATE_HZ}, {MAX_RATE_HZ}] Hz, got {rate}"),
            ));
        }
        let d = s.duration_s;
        if !(d.is_finite() && d > 0.0) {
            return Err(err(
                "duration_s",
                format!("must be finite and > 0, got {d}"),
            ));
        }
        let periods_f = (d * rate).round();
        if periods_f < 1.0 {
            return Err(err(
                "duration_s",
                format!("must be at least one control period (1/{rate} s), got {d}"),
            ));
        }
        // A run of n periods records n + 1 samples (t = 0 and the end of each period).
        let samples_f = periods_f + 1.0;
        if samples_f > MAX_SAMPLES as f64 {
            return Err(err(
                "duration_s",
                format!(
                    "{d} s at {rate} Hz gives {samples_f} samples, more than the cap of {MAX_SAMPLES}"
                ),
            ));
        }
        if !(1..=MAX_SUBSTEPS).contains(&s.substeps) {
            return Err(err(
                "substeps",
                format!("must be in [1, {MAX_SUBSTEPS}], got {}", s.substeps),
            ));
        }
        if let Some(b) = s.metrics.settling_band {
            if !(b.is_finite() && b > 0.0) {
                return Err(err(
                    "metrics.settling_band",
                    format!("must be finite and > 0, got {b}"),
                ));
            }
        }
        let bound = s
            .metrics
            .divergence_bound
            .unwrap_or(DEFAULT_DIVERGENCE_BOUND);
        if bound.is_nan() || bound <= 0.0 {
            return Err(err(
                "metrics.divergence_bound",
                format!("must be > 0, got {bound}"),
            ));
        }
        Ok(Self {
            period_s: 1.0 / rate,
            periods: periods_f as usize,
            substeps: s.substeps,
            method: match s.integrator {
                Integrator::Rk4 => Method::Rk4,
                Integrator::SemiImplicitEuler => Method::SemiImplicitEuler,
                Integrator::ImexFriction => Method::ImexFriction,
            },
            band: s.metrics.settling_band,
            sensors: s.sensors.clone(),
            divergence_bound: bound,
        })
    }

    /// Recorded samples: t = 0, one per period, and t = duration.
    pub fn samples(&self) -> usize {
        self.periods + 1
    }
}

/// The scenario's start state (zeros where not given).
pub(crate) fn start<T: RealField + Copy, const N: usize>(
    s: &Scenario,
) -> Result<State<T, N>, ScenarioError> {
    let q = match &s.initial_state.q {
        Some(v) => vector::<T, N>("initial_state.q", v)?,
        None => SVector::zeros(),
    };
    let qd = match &s.initial_state.qd {
        Some(v) => vector::<T, N>("initial_state.qd", v)?,
        None => SVector::zeros(),
    };
    Ok(State::new(q, qd))
}

/// The actuator limits (unlimited when the scenario has no `actuator`).
pub(crate) fn limits<T: RealField + Copy, const U: usize>(
    s: &Scenario,
) -> Result<TorqueLimits<T, U>, ScenarioError> {
    match &s.actuator {
        None => Ok(TorqueLimits::unlimited()),
        Some(a) => {
            let v = vector::<T, U>("actuator.torque_limit_nm", &a.torque_limit_nm)?;
            TorqueLimits::symmetric(v).map_err(|e| {
                at(
                    format!("actuator.torque_limit_nm[{}]", e.index.unwrap_or(0)),
                    e,
                )
            })
        }
    }
}

/// `controller.kind` names a law of another plant family.
pub(crate) fn wrong_plant(s: &Scenario) -> ScenarioError {
    err(
        "controller.kind",
        format!(
            "`{}` does not run on a `{}` plant",
            s.controller.law.kind(),
            s.plant.kind()
        ),
    )
}

/// `controller.model` is of another kind than the plant.
pub(crate) fn model_of_another_kind(s: &Scenario, model: &PlantSpec) -> ScenarioError {
    err(
        "controller.model.kind",
        format!(
            "must be the plant's kind `{}`, got `{}`",
            s.plant.kind(),
            model.kind()
        ),
    )
}
