//! `controller.kind = "state_feedback"` on any plant: `u = u* + K (x* − x) [+ K_i ∫(y* − y)]`
//! (`flex_ctrl::laws::state_feedback`), the law an LQR or a pole placement on the linearized
//! arm exports (`flexarm.design` in Python). The law reads the full state `x = (q, q̇)`.

use super::{Experiment, Sense, Visit};
use crate::reference::Reference;
use crate::scenario::Scenario;
use crate::setup::{err, limits, param, start, vector, Setup};
use crate::ScenarioError;
use flex_ctrl::laws::state_feedback::{FullState, StateFeedback};
use flex_dyn::nalgebra::{RealField, SMatrix, SVector};
use flex_dyn::shape::LinkShapes;
use flex_dyn::{Plant, State};
use serde::{Deserialize, Serialize};

/// `state_feedback`: the gain and the operating point it was designed about.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFeedbackSpec {
    /// K, one row per actuator, one column per state `(q, q̇)` (2N).
    pub gain: Vec<Vec<f64>>,
    /// The operating point x* = (q*, q̇*) the law regulates to (2N).
    pub state: Vec<f64>,
    /// The holding torque u* there (N m, one per actuator).
    pub torque: Vec<f64>,
    /// Integral action on some coordinates (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integral: Option<IntegralSpec>,
}

/// `state_feedback.integral`: `K_i ∫(q* − q)` over the named coordinates, one per actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegralSpec {
    /// Coordinate names (`theta1`, …), one per actuator.
    pub coordinates: Vec<String>,
    /// K_i, one row per actuator, one column per integrated coordinate.
    pub gain: Vec<Vec<f64>>,
}

fn full_state<T: RealField + Copy, P, const N: usize, const X: usize>(
    _p: &P,
    s: &State<T, N>,
) -> FullState<T, X> {
    FullState(SVector::from_fn(
        |i, _| if i < N { s.q[i] } else { s.qd[i - N] },
    ))
}

fn matrix<T: RealField + Copy, const R: usize, const C: usize>(
    path: &str,
    rows: &[Vec<f64>],
) -> Result<SMatrix<T, R, C>, ScenarioError> {
    if rows.len() != R {
        return Err(err(path, format!("expected {R} rows, got {}", rows.len())));
    }
    let mut m = SMatrix::<T, R, C>::zeros();
    for (r, row) in rows.iter().enumerate() {
        let v = vector::<T, C>(&format!("{path}[{r}]"), row)?;
        m.set_row(r, &v.transpose());
    }
    Ok(m)
}

/// The state-feedback loop of `plant`: `X = 2N` states, `U` actuators; the output is the
/// family's, the reference its value at x*.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build<T, P, V, const N: usize, const U: usize, const X: usize, const Y: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &StateFeedbackSpec,
    plant: P,
    output: fn(&P, &State<T, N>) -> SVector<T, Y>,
    coordinate_names: Vec<String>,
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + LinkShapes<T, N> + Send + 'static,
    V: Visit<T>,
{
    debug_assert_eq!(X, 2 * N);
    let gain = matrix::<T, U, X>("controller.gain", &spec.gain)?;
    let x_star = vector::<T, X>("controller.state", &spec.state)?;
    let u_star = vector::<T, U>("controller.torque", &spec.torque)?;
    let at_star = State::new(
        SVector::from_fn(|i, _| x_star[i]),
        SVector::from_fn(|i, _| x_star[N + i]),
    );
    let reference = Reference::SetPoint(output(&plant, &at_star));
    let x0 = start::<T, N>(s)?;
    let period = crate::setup::c::<T>(setup.period_s);
    match &spec.integral {
        None => {
            let law = StateFeedback::<T, X, U, 0>::new(gain, x_star, u_star, limits(s)?)
                .map_err(|e| param("controller", e))?;
            let sense: Sense<T, P, StateFeedback<T, X, U, 0>, N, U> = full_state::<T, P, N, X>;
            Ok(v.visit(Experiment {
                closed_loop: super::closed_loop(s, setup, plant, law, sense, x0)?,
                output,
                reference,
                coordinate_names,
                law_kind: "state_feedback",
            }))
        }
        Some(integral) => {
            if integral.coordinates.len() != U {
                return Err(err(
                    "controller.integral.coordinates",
                    format!(
                        "one coordinate per actuator ({U}), got {:?}",
                        integral.coordinates
                    ),
                ));
            }
            let mut rows = SMatrix::<T, U, X>::zeros();
            for (k, name) in integral.coordinates.iter().enumerate() {
                let Some(i) = coordinate_names.iter().position(|c| c == name) else {
                    return Err(err(
                        format!("controller.integral.coordinates[{k}]"),
                        format!(
                            "not a coordinate of this plant ({coordinate_names:?}), got {name:?}"
                        ),
                    ));
                };
                rows[(k, i)] = T::one();
            }
            let ki = matrix::<T, U, U>("controller.integral.gain", &integral.gain)?;
            let law = StateFeedback::<T, X, U, U>::with_integral(
                gain,
                x_star,
                u_star,
                rows,
                ki,
                period,
                limits(s)?,
            )
            .map_err(|e| param("controller", e))?;
            let sense: Sense<T, P, StateFeedback<T, X, U, U>, N, U> = full_state::<T, P, N, X>;
            Ok(v.visit(Experiment {
                closed_loop: super::closed_loop(s, setup, plant, law, sense, x0)?,
                output,
                reference,
                coordinate_names,
                law_kind: "state_feedback",
            }))
        }
    }
}
