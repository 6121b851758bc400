//! State observers on a linearized model, and the adapter that runs any law on their estimate.
//!
//! [`LinearObserver`] is the discrete steady-state Kalman filter or Luenberger observer of a
//! model linearized at an operating point `(x*, u*, y*)` and held at the control period
//! (`flexarm::linear`: exact linearization, zero-order hold; the gain designed on the host by
//! `flexarm::linear::observer`, or any other tool, and handed over as plain numbers). It
//! estimates the **deviation** from the operating point, `x = x* + δx`, `u = u* + δu`,
//! `y = y* + δy`, in the **predictor form**
//!
//! ```text
//! δx̂_{k+1} = A δx̂_k + B δu_k + L (δy_k − C δx̂_k − D δu_k),      x̂_k = x* + δx̂_k
//! ```
//!
//! so `x̂_k` is the estimate of `x_k` from the readings up to `y_{k−1}` (`x̂_{k|k−1}`).
//!
//! *Why the predictor form and not the current estimator* (`x̂_{k|k} = x̂_{k|k−1} +
//! M (y_k − C x̂_{k|k−1})`): in a control interrupt the estimate the law needs at sample k is
//! then ready when the sample starts — the law runs on `x̂_k` straight after the readings
//! arrive, and the observer's update (which needs the torque the law just chose) runs after
//! the command has gone out, off the sensor-to-actuator path. The current estimator uses
//! `y_k` one sample earlier but puts the observer's correction between the reading and the
//! command. At 1 kHz on arms whose fastest mode is tens of Hz, the predictor's one sample of
//! staleness costs little (its error dynamics `A − LC` are stable by design), and it is the
//! form the dual Riccati equation's gain is for: `L = A P Cᵀ (C P Cᵀ + V)⁻¹` with P the
//! steady prior covariance — `dlqr(Aᵀ, Cᵀ, W, V)`'s gain, transposed.
//!
//! Work per update: `Y (X + U)` multiply–adds for the innovation and `X (X + U + Y)` for the
//! prediction, the same every sample (no branch on the data, no allocation, no panic). The
//! update is linear in the deviations, so it loses nothing when `x*` is large: the operating
//! point is added only where an estimate is read.
//!
//! **Torque bias.** For a plant with an unknown slowly varying torque at its inputs (joint
//! friction, a cogging or gravity error the model lacks), the host augments the model with one
//! constant input disturbance per input, `d_{k+1} = d_k` entering through B:
//! `x = (q, q̇, d)`, `A = [[Φ, Γ], [0, I]]`, `B = [Γ; 0]`, `C = [C 0]` — `X = 2N + U` states,
//! which the observers here run unchanged; the estimate's last U entries are then d̂, the
//! torque the plant receives beyond the command (`u + d`). [`ModelPredictor`] drives its model
//! with `u + d̂` and holds d̂; [`FromEstimate`] for the joint sensors reads only the first 2N.
//!
//! [`Estimated`] turns a law that reads its sensor struct into one that reads a measurement
//! vector `y`: at each sample it builds the law's sensors from the estimate
//! ([`FromEstimate`]: for the flexible arm's [`JointSensors`] θ, θ̇ and the modal deflections
//! δ), runs the law unchanged, then updates the observer with the torque the law sent and `y`.
//!
//! [`JointSensors`]: crate::laws::deluca_siciliano::JointSensors

use crate::laws::deluca_siciliano::JointSensors;
use crate::laws::state_feedback::FullState;
use crate::time::Instant;
use crate::{ControlLaw, NamedTerms, Output, StateVector};
use flex_dyn::ParamError;
use nalgebra::{RealField, SMatrix, SVector};

/// What an observer does each sample: an estimate of the state from the readings so far, and
/// an update with this sample's input and readings.
pub trait Observer<T: RealField + Copy, const X: usize, const U: usize, const Y: usize> {
    /// The observer's mutable state.
    type State: Clone;

    /// The state at start-up (the configured initial estimate).
    fn initial_state(&self) -> Self::State;

    /// The current estimate x̂ (absolute, not the deviation).
    fn estimate(&self, state: &Self::State) -> SVector<T, X>;

    /// Advances the estimate with this sample's applied input `u` and readings `y` (both
    /// absolute); returns the innovation `y − ŷ` this sample.
    fn update(
        &self,
        state: &mut Self::State,
        u: &SVector<T, U>,
        y: &SVector<T, Y>,
    ) -> SVector<T, Y>;
}

/// A reference to an observer is one (a law can borrow an observer it does not own, or
/// choose one at run time through `&dyn Observer`).
impl<T, O, const X: usize, const U: usize, const Y: usize> Observer<T, X, U, Y> for &O
where
    T: RealField + Copy,
    O: Observer<T, X, U, Y> + ?Sized,
{
    type State = O::State;
    fn initial_state(&self) -> O::State {
        (**self).initial_state()
    }
    fn estimate(&self, state: &O::State) -> SVector<T, X> {
        (**self).estimate(state)
    }
    fn update(&self, state: &mut O::State, u: &SVector<T, U>, y: &SVector<T, Y>) -> SVector<T, Y> {
        (**self).update(state, u, y)
    }
}

/// The numbers a [`LinearObserver`] runs on: the discrete model (A, B, C, D) at the control
/// period, its gain L and the operating point it was linearized at. Designed on the host.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ObserverGains<T: RealField + Copy, const X: usize, const U: usize, const Y: usize> {
    /// State transition Φ (X × X).
    pub a: SMatrix<T, X, X>,
    /// Input matrix Γ (X × U).
    pub b: SMatrix<T, X, U>,
    /// Output matrix (Y × X).
    pub c: SMatrix<T, Y, X>,
    /// Feedthrough (Y × U).
    pub d: SMatrix<T, Y, U>,
    /// Observer gain L (X × Y), predictor form (module docs).
    pub l: SMatrix<T, X, Y>,
    /// Operating-point state x*.
    pub x_op: SVector<T, X>,
    /// Operating-point input u*.
    pub u_op: SVector<T, U>,
    /// Operating-point output y* = h(x*, u*).
    pub y_op: SVector<T, Y>,
}

/// The discrete steady-state Kalman / Luenberger observer of the module docs (configuration).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearObserver<T: RealField + Copy, const X: usize, const U: usize, const Y: usize> {
    gains: ObserverGains<T, X, U, Y>,
    initial_deviation: SVector<T, X>,
}

/// The state of a [`LinearObserver`]: the deviation estimate `δx̂_k = x̂_{k|k−1} − x*`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverState<T: RealField + Copy, const X: usize> {
    /// δx̂ (the state's units: rad, m, rad/s, m/s).
    pub deviation: SVector<T, X>,
}

fn all_finite<T: RealField + Copy, const R: usize, const C: usize>(
    field: &'static str,
    m: &SMatrix<T, R, C>,
) -> Result<(), ParamError> {
    match m.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(ParamError {
            field,
            index: Some(i),
            group: "observer",
            requirement: "must be finite (column-major entry index)",
            value: m[i].to_subset().unwrap_or(f64::NAN),
        }),
    }
}

impl<T: RealField + Copy, const X: usize, const U: usize, const Y: usize>
    LinearObserver<T, X, U, Y>
{
    /// The observer of `gains`, starting from the operating point (δx̂₀ = 0).
    ///
    /// # Errors
    /// `observer.<matrix>[entry]` for an entry that is not finite. Stability of `A − LC` is
    /// the design's to check (it needs eigenvalues: host work).
    pub fn new(gains: ObserverGains<T, X, U, Y>) -> Result<Self, ParamError> {
        all_finite("a", &gains.a)?;
        all_finite("b", &gains.b)?;
        all_finite("c", &gains.c)?;
        all_finite("d", &gains.d)?;
        all_finite("l", &gains.l)?;
        all_finite("x_op", &gains.x_op)?;
        all_finite("u_op", &gains.u_op)?;
        all_finite("y_op", &gains.y_op)?;
        Ok(Self {
            gains,
            initial_deviation: SVector::zeros(),
        })
    }

    /// The same observer starting from the absolute estimate `x0` instead of x*.
    ///
    /// # Errors
    /// `observer.initial_estimate[i]` when not finite.
    pub fn with_initial_estimate(mut self, x0: SVector<T, X>) -> Result<Self, ParamError> {
        all_finite("initial_estimate", &x0)?;
        self.initial_deviation = x0 - self.gains.x_op;
        Ok(self)
    }

    /// The numbers it runs on.
    pub fn gains(&self) -> &ObserverGains<T, X, U, Y> {
        &self.gains
    }

    /// The state whose estimate is `x_hat` (absolute).
    pub fn state_at(&self, x_hat: &SVector<T, X>) -> ObserverState<T, X> {
        ObserverState {
            deviation: x_hat - self.gains.x_op,
        }
    }

    /// The innovation `δy − C δx̂ − D δu` for the applied input `u` and readings `y`.
    #[inline]
    pub fn innovation(
        &self,
        state: &ObserverState<T, X>,
        u: &SVector<T, U>,
        y: &SVector<T, Y>,
    ) -> SVector<T, Y> {
        let g = &self.gains;
        let du = u - g.u_op;
        (y - g.y_op) - g.c * state.deviation - g.d * du
    }
}

impl<T: RealField + Copy, const X: usize, const U: usize, const Y: usize> Observer<T, X, U, Y>
    for LinearObserver<T, X, U, Y>
{
    type State = ObserverState<T, X>;

    fn initial_state(&self) -> ObserverState<T, X> {
        ObserverState {
            deviation: self.initial_deviation,
        }
    }

    fn estimate(&self, state: &ObserverState<T, X>) -> SVector<T, X> {
        self.gains.x_op + state.deviation
    }

    fn update(
        &self,
        state: &mut ObserverState<T, X>,
        u: &SVector<T, U>,
        y: &SVector<T, Y>,
    ) -> SVector<T, Y> {
        let g = &self.gains;
        let du = u - g.u_op;
        let innovation = (y - g.y_op) - g.c * state.deviation - g.d * du;
        state.deviation = g.a * state.deviation + g.b * du + g.l * innovation;
        innovation
    }
}

/// The model-based predictor (issue 14 item 2's variant): the prediction is the nonlinear
/// model's own step, the correction the linear design's fixed gain,
///
/// ```text
/// x̂_{k+1} = F(x̂_k, u_k) + L (δy_k − C (x̂_k − x*) − D δu_k)
/// ```
///
/// with `F` one control period of `plant` (the same integrator and sub-steps as the simulated
/// or real loop's model) with `u_k` held. Far from the operating point the linear prediction
/// `x* + A δx̂ + B δu` is wrong by the model's nonlinearity (gravity at another pose, the
/// velocity forces of a fast move) and the gain must correct that error every sample; the
/// nonlinear prediction leaves the gain only the noise and the model's own error. The output
/// map stays the linear `y* + C δx + D δu`, exact for outputs linear in the state (encoders,
/// tachometers, strain gauges). `A` and `B` of the gains are the fallback: a prediction that
/// fails (a non-finite estimate, a mass matrix that is not positive definite) is replaced by
/// the linear one, so an update never fails. Work: one integration of the model per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPredictor<
    P,
    T: RealField + Copy,
    const N: usize,
    const X: usize,
    const U: usize,
    const Y: usize,
> {
    plant: P,
    linear: LinearObserver<T, X, U, Y>,
    period_s: T,
    substeps: usize,
    method: flex_dyn::Method,
}

impl<P, T, const N: usize, const X: usize, const U: usize, const Y: usize>
    ModelPredictor<P, T, N, X, U, Y>
where
    T: RealField + Copy,
    P: flex_dyn::Plant<T, N, U>,
{
    const LAYOUT: () = assert!(
        X == 2 * N || X == 2 * N + U,
        "X must equal 2 N (the state (q, q̇)) or 2 N + U (and a torque bias per input)"
    );

    /// The predictor of `plant` stepped over `period_s` by `substeps` sub-steps of `method`,
    /// corrected with `linear`'s gain and output map (and its initial estimate).
    ///
    /// # Errors
    /// `observer.period_s` not finite and > 0.
    pub fn new(
        plant: P,
        linear: LinearObserver<T, X, U, Y>,
        period_s: T,
        substeps: usize,
        method: flex_dyn::Method,
    ) -> Result<Self, ParamError> {
        #[allow(clippy::let_unit_value)] // evaluating the constant is the compile-time size check
        let () = Self::LAYOUT;
        if !(period_s.is_finite() && period_s > T::zero()) {
            return Err(ParamError {
                field: "period_s",
                index: None,
                group: "observer",
                requirement: "must be finite and > 0",
                value: period_s.to_subset().unwrap_or(f64::NAN),
            });
        }
        Ok(Self {
            plant,
            linear,
            period_s,
            substeps,
            method,
        })
    }

    /// The linear observer whose gain, output map and fallback it uses.
    pub fn linear(&self) -> &LinearObserver<T, X, U, Y> {
        &self.linear
    }
}

impl<P, T, const N: usize, const X: usize, const U: usize, const Y: usize> Observer<T, X, U, Y>
    for ModelPredictor<P, T, N, X, U, Y>
where
    T: RealField + Copy,
    P: flex_dyn::Plant<T, N, U>,
{
    /// The deviation from x*, as the linear observer's (so the two are interchangeable).
    type State = ObserverState<T, X>;

    fn initial_state(&self) -> ObserverState<T, X> {
        self.linear.initial_state()
    }

    fn estimate(&self, state: &ObserverState<T, X>) -> SVector<T, X> {
        self.linear.estimate(state)
    }

    fn update(
        &self,
        state: &mut ObserverState<T, X>,
        u: &SVector<T, U>,
        y: &SVector<T, Y>,
    ) -> SVector<T, Y> {
        let g = self.linear.gains();
        let innovation = self.linear.innovation(state, u, y);
        let x = g.x_op + state.deviation;
        let at = |k: usize| x.get(k).copied().unwrap_or_else(T::zero);
        let now = flex_dyn::State::new(
            SVector::from_fn(|i, _| at(i)),
            SVector::from_fn(|i, _| at(N + i)),
        );
        // With a torque bias (X = 2N + U) the model is driven by u + d̂ and d̂ is held
        // (d_{k+1} = d_k); without one the entries past 2N do not exist and `at` reads 0.
        let driven = if X > 2 * N {
            SVector::<T, U>::from_fn(|i, _| {
                u.get(i).copied().unwrap_or_else(T::zero) + at(2 * N + i)
            })
        } else {
            *u
        };
        let predicted = match flex_dyn::integrate(
            &self.plant,
            self.method,
            &now,
            &driven,
            self.period_s,
            self.substeps,
        ) {
            Ok(next) if next.is_finite() => {
                let pick = |k: usize| {
                    if k < N {
                        next.q.get(k).copied().unwrap_or_else(T::zero)
                    } else if k < 2 * N {
                        next.qd.get(k - N).copied().unwrap_or_else(T::zero)
                    } else {
                        at(k)
                    }
                };
                SVector::<T, X>::from_fn(|k, _| pick(k)) - g.x_op
            }
            _ => g.a * state.deviation + g.b * (u - g.u_op),
        };
        state.deviation = predicted + g.l * innovation;
        innovation
    }
}

/// The observer's estimate as a law's state vector: component i is δx̂ᵢ.
impl<T: RealField + Copy, const X: usize> StateVector<T> for ObserverState<T, X> {
    const DIM: usize = X;
    fn component(&self, index: usize) -> T {
        self.deviation.get(index).copied().unwrap_or_else(T::zero)
    }
    fn set_component(&mut self, index: usize, value: T) {
        if let Some(v) = self.deviation.get_mut(index) {
            *v = value;
        }
    }
    fn component_name(index: usize) -> &'static str {
        if index < X {
            "observer.deviation"
        } else {
            ""
        }
    }
}

/// A law's sensor struct built from a state estimate `x̂ = (q̂, q̂̇)` (2N entries: the
/// coordinates, then their rates, in the plant's order).
pub trait FromEstimate<T: RealField + Copy, const X: usize> {
    /// The sensors an ideal instrument would read at the state `x_hat`.
    fn from_estimate(x_hat: &SVector<T, X>) -> Self;
}

/// The flexible arm's joint sensors from `x̂ = (θ, δ₁₁ … δ_LM, θ̇, δ̇)`: θ, θ̇ and the modal
/// deflections δ (the `X = 2 L (1 + M)` layout of `FlexibleLinkArm`, or `2 L (1 + M) + L`
/// when a torque bias per joint follows, which a law does not read; checked at compile time).
impl<T: RealField + Copy, const L: usize, const M: usize, const X: usize> FromEstimate<T, X>
    for JointSensors<T, L, M>
{
    fn from_estimate(x_hat: &SVector<T, X>) -> Self {
        #[allow(clippy::let_unit_value)] // evaluating the constant is the compile-time size check
        let () = SizeCheck::<L, M, X>::LAYOUT;
        let n = L * (1 + M);
        let at = |k: usize| x_hat.get(k).copied().unwrap_or_else(T::zero);
        JointSensors {
            theta_rad: SVector::from_fn(|i, _| at(i)),
            theta_rate_rad_s: SVector::from_fn(|i, _| at(n + i)),
            deflection_m: SMatrix::from_fn(|j, i| at(L + i * M + j)),
        }
    }
}

struct SizeCheck<const L: usize, const M: usize, const X: usize>;

impl<const L: usize, const M: usize, const X: usize> SizeCheck<L, M, X> {
    const LAYOUT: () = assert!(
        X == 2 * L * (1 + M) || X == 2 * L * (1 + M) + L,
        "X must equal 2 L (1 + M), or 2 L (1 + M) + L with a torque bias per joint"
    );
}

/// The state-feedback law's full state is the estimate itself.
impl<T: RealField + Copy, const X: usize> FromEstimate<T, X> for FullState<T, X> {
    fn from_estimate(x_hat: &SVector<T, X>) -> Self {
        FullState(*x_hat)
    }
}

/// A law run on an observer's estimate (module docs): reads the measurement vector `y`
/// (`Y` readings) instead of the law's own sensor struct. `X` is the observer's state size.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimated<Law, Obs, const X: usize, const Y: usize> {
    law: Law,
    observer: Obs,
}

impl<Law, Obs, const X: usize, const Y: usize> Estimated<Law, Obs, X, Y> {
    /// `law` fed from `observer`'s estimate.
    pub fn new(law: Law, observer: Obs) -> Self {
        Self { law, observer }
    }

    /// The law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// The observer.
    pub fn observer(&self) -> &Obs {
        &self.observer
    }
}

/// The state of an [`Estimated`] law: the law's own and the observer's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedState<LawState, ObsState> {
    /// The law's state.
    pub law: LawState,
    /// The observer's state.
    pub observer: ObsState,
}

/// The law's components first, then the observer's.
impl<T, LS, OS> StateVector<T> for EstimatedState<LS, OS>
where
    T: RealField + Copy,
    LS: StateVector<T>,
    OS: StateVector<T>,
{
    const DIM: usize = LS::DIM + OS::DIM;
    fn component(&self, index: usize) -> T {
        if index < LS::DIM {
            self.law.component(index)
        } else {
            self.observer.component(index - LS::DIM)
        }
    }
    fn set_component(&mut self, index: usize, value: T) {
        if index < LS::DIM {
            self.law.set_component(index, value);
        } else {
            self.observer.set_component(index - LS::DIM, value);
        }
    }
    fn component_name(index: usize) -> &'static str {
        if index < LS::DIM {
            LS::component_name(index)
        } else {
            OS::component_name(index - LS::DIM)
        }
    }
}

/// The terms of an [`Estimated`] law: the law's, and the observer's innovation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedTerms<LawTerms, T: RealField + Copy, const Y: usize> {
    /// The law's own terms.
    pub law: LawTerms,
    /// `y − ŷ` this sample (the readings' units).
    pub innovation: SVector<T, Y>,
}

impl<LT: NamedTerms<T>, T: RealField + Copy, const Y: usize> NamedTerms<T>
    for EstimatedTerms<LT, T, Y>
{
    fn for_each_term(&self, f: &mut dyn FnMut(&'static str, &[T])) {
        self.law.for_each_term(f);
        f("innovation", self.innovation.as_slice());
    }
}

impl<T, Law, Obs, const X: usize, const U: usize, const Y: usize> ControlLaw<T, U>
    for Estimated<Law, Obs, X, Y>
where
    T: RealField + Copy,
    Law: ControlLaw<T, U>,
    Law::Sensors: FromEstimate<T, X>,
    Obs: Observer<T, X, U, Y>,
{
    type Sensors = SVector<T, Y>;
    type State = EstimatedState<Law::State, Obs::State>;
    type Terms = EstimatedTerms<Law::Terms, T, Y>;

    fn initial_state(&self) -> Self::State {
        EstimatedState {
            law: self.law.initial_state(),
            observer: self.observer.initial_state(),
        }
    }

    /// The law on the estimate x̂_k (from the readings up to k − 1), then the observer's
    /// update with the torque sent and this sample's readings `y`.
    fn update(
        &self,
        state: &mut Self::State,
        now: Instant<T>,
        y: &SVector<T, Y>,
    ) -> Output<T, U, Self::Terms> {
        let sensors = Law::Sensors::from_estimate(&self.observer.estimate(&state.observer));
        let out = self.law.update(&mut state.law, now, &sensors);
        // The torque after the actuator limits: what the plant receives.
        let innovation = self.observer.update(&mut state.observer, &out.torque, y);
        Output {
            torque: out.torque,
            unsaturated: out.unsaturated,
            terms: EstimatedTerms {
                law: out.terms,
                innovation,
            },
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::*;
    use crate::laws::deluca_siciliano::JointSensors;
    use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};

    /// A discrete double integrator (position measured), dt = 0.1, with a deadbeat gain:
    /// A − LC nilpotent, so the error vanishes after two samples, whatever it started at.
    fn double_integrator() -> LinearObserver<f64, 2, 1, 1> {
        let h = 0.1;
        let a = Matrix2::new(1.0, h, 0.0, 1.0);
        // det(zI − A + LC) = z²: l₁ = 2, l₂ = 1/h.
        let l = SMatrix::<f64, 2, 1>::new(2.0, 1.0 / h);
        LinearObserver::new(ObserverGains {
            a,
            b: SMatrix::<f64, 2, 1>::new(h * h / 2.0, h),
            c: SMatrix::<f64, 1, 2>::new(1.0, 0.0),
            d: Matrix1::zeros(),
            l,
            x_op: Vector2::new(3.0, 0.0),
            u_op: Vector1::new(0.5),
            y_op: Vector1::new(3.0),
        })
        .unwrap()
    }

    #[test]
    fn deadbeat_observer_finds_the_state_in_two_samples() {
        let obs = double_integrator();
        let g = *obs.gains();
        let mut s = obs.initial_state();
        // The true deviation from the operating point, driven by δu.
        let mut x = Vector2::new(0.7, -1.3);
        for k in 0..6 {
            let du = Vector1::new(0.2 * k as f64 - 0.3);
            let y = g.y_op + g.c * x;
            let e = (obs.estimate(&s) - g.x_op) - x;
            if k >= 2 {
                assert!(e.norm() < 1e-12, "sample {k}: error {e}");
            } else {
                assert!(e.norm() > 0.1);
            }
            obs.update(&mut s, &(g.u_op + du), &y);
            x = g.a * x + g.b * du;
        }
    }

    /// A unit mass on a spring of stiffness `k` (mass `m`: a non-positive one fails the solve).
    struct Spring {
        m: f64,
        k: f64,
    }

    impl flex_dyn::Plant<f64, 1, 1> for Spring {
        fn mass_matrix(&self, _: &Vector1<f64>) -> Matrix1<f64> {
            Matrix1::new(self.m)
        }
        fn velocity_forces(&self, _: &Vector1<f64>, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::zeros()
        }
        fn gravity_forces(&self, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::zeros()
        }
        fn elastic_forces(&self, q: &Vector1<f64>) -> Vector1<f64> {
            q * self.k
        }
        fn dissipative_forces(&self, _: &Vector1<f64>, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::zeros()
        }
        fn input_map(&self, _: &Vector1<f64>) -> Matrix1<f64> {
            Matrix1::identity()
        }
        fn gravity_energy(&self, _: &Vector1<f64>) -> f64 {
            0.0
        }
        fn elastic_energy(&self, q: &Vector1<f64>) -> f64 {
            0.5 * self.k * q[0] * q[0]
        }
    }

    #[test]
    fn model_predictor_steps_the_model_and_falls_back_to_the_linear_prediction() {
        // Gains with A = I, B = 0, L = 0: the linear prediction holds the estimate still, so
        // any motion of the estimate is the model's.
        let gains = ObserverGains::<f64, 2, 1, 1> {
            a: SMatrix::identity(),
            b: SMatrix::zeros(),
            c: SMatrix::<f64, 1, 2>::new(1.0, 0.0),
            d: SMatrix::zeros(),
            l: SMatrix::zeros(),
            x_op: Vector2::new(0.0, 0.0),
            u_op: Vector1::zeros(),
            y_op: Vector1::zeros(),
        };
        let linear = LinearObserver::new(gains)
            .unwrap()
            .with_initial_estimate(Vector2::new(1.0, 0.0))
            .unwrap();
        let (h, k) = (1e-3, 4.0);
        let good = ModelPredictor::new(
            Spring { m: 1.0, k },
            linear.clone(),
            h,
            1,
            flex_dyn::Method::Rk4,
        )
        .unwrap();
        let mut s = good.initial_state();
        for _ in 0..1000 {
            good.update(&mut s, &Vector1::zeros(), &Vector1::zeros());
        }
        // x(t) = cos(2 t) from rest at 1: one RK4 step per ms is exact to ~1e-12 over 1 s.
        let x = good.estimate(&s);
        assert!((x[0] - (2.0f64).cos()).abs() < 1e-10, "{x}");
        assert!((x[1] + 2.0 * (2.0f64).sin()).abs() < 1e-10, "{x}");
        // A model whose solve fails: the linear prediction (here: hold) instead, no failure.
        let bad = ModelPredictor::new(Spring { m: -1.0, k }, linear, h, 1, flex_dyn::Method::Rk4)
            .unwrap();
        let mut s = bad.initial_state();
        bad.update(&mut s, &Vector1::zeros(), &Vector1::zeros());
        assert_eq!(bad.estimate(&s), Vector2::new(1.0, 0.0));
        assert!(ModelPredictor::new(
            Spring { m: 1.0, k },
            bad.linear().clone(),
            0.0,
            1,
            flex_dyn::Method::Rk4
        )
        .is_err());
    }

    #[test]
    fn model_predictor_with_a_torque_bias_drives_the_model_with_it_and_holds_it() {
        // x = (q, q̇, d): the spring held at q = 1 by a bias d = k, no command, no gain: the
        // model driven by u + d̂ stays at rest and d̂ stays put (A, B, L of the gains unused).
        let (h, k) = (1e-3, 4.0);
        let gains = ObserverGains::<f64, 3, 1, 1> {
            a: SMatrix::identity(),
            b: SMatrix::zeros(),
            c: SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0),
            d: SMatrix::zeros(),
            l: SMatrix::zeros(),
            x_op: SVector::<f64, 3>::zeros(),
            u_op: Vector1::zeros(),
            y_op: Vector1::zeros(),
        };
        let linear = LinearObserver::new(gains)
            .and_then(|o| o.with_initial_estimate(SVector::<f64, 3>::new(1.0, 0.0, k)))
            .unwrap();
        let obs =
            ModelPredictor::new(Spring { m: 1.0, k }, linear, h, 1, flex_dyn::Method::Rk4).unwrap();
        let mut s = obs.initial_state();
        for _ in 0..100 {
            obs.update(&mut s, &Vector1::zeros(), &Vector1::new(1.0));
        }
        let x = obs.estimate(&s);
        assert!((x[0] - 1.0).abs() < 1e-12 && x[1].abs() < 1e-12, "{x}");
        assert_eq!(x[2], k);
        // Half the bias from the command instead: the same rest.
        let mut s = obs.initial_state();
        s.deviation[2] = k / 2.0;
        obs.update(&mut s, &Vector1::new(k / 2.0), &Vector1::new(1.0));
        let x = obs.estimate(&s);
        assert!((x[0] - 1.0).abs() < 1e-12 && x[1].abs() < 1e-12, "{x}");
    }

    #[test]
    fn estimated_law_reads_the_estimate_through_its_sensor_struct() {
        // A law that returns −θ₁ − θ̇₁ − δ₁₁ as its torque, on a 1-link, 1-mode arm layout
        // (X = 4: θ, δ, θ̇, δ̇), and an observer that holds its estimate (A = I, L = 0).
        #[derive(Clone)]
        struct Probe;
        impl ControlLaw<f64, 1> for Probe {
            type Sensors = JointSensors<f64, 1, 1>;
            type State = ();
            type Terms = ();
            fn initial_state(&self) {}
            fn update(&self, _: &mut (), _: Instant<f64>, s: &Self::Sensors) -> Output<f64, 1, ()> {
                let u = -(s.theta_rad[0] + s.theta_rate_rad_s[0] + s.deflection_m[(0, 0)]);
                Output {
                    torque: Vector1::new(u),
                    unsaturated: Vector1::new(u),
                    terms: (),
                }
            }
        }
        let obs = LinearObserver::new(ObserverGains::<f64, 4, 1, 1> {
            a: SMatrix::identity(),
            b: SMatrix::zeros(),
            c: SMatrix::zeros(),
            d: SMatrix::zeros(),
            l: SMatrix::zeros(),
            x_op: SVector::<f64, 4>::new(1.0, 0.01, 0.0, 0.0),
            u_op: Vector1::zeros(),
            y_op: Vector1::zeros(),
        })
        .and_then(|o| o.with_initial_estimate(SVector::<f64, 4>::new(2.0, 0.5, 10.0, 100.0)))
        .unwrap();
        let law = Estimated::<_, _, 4, 1>::new(Probe, obs);
        let mut s = law.initial_state();
        let out = law.update(&mut s, Instant::at_seconds(0.0), &Vector1::new(0.25));
        assert_eq!(out.torque[0], -(2.0 + 10.0 + 0.5));
        assert_eq!(out.terms.innovation[0], 0.25);
        assert_eq!(<EstimatedState<(), ObserverState<f64, 4>>>::DIM, 4);
        assert_eq!(s.component(1), 0.5 - 0.01);
        // A non-finite gain is refused, naming the matrix.
        let mut bad = *law.observer().gains();
        bad.l[(2, 0)] = f64::NAN;
        let e = LinearObserver::new(bad).unwrap_err();
        assert_eq!((e.group, e.field, e.index), ("observer", "l", Some(2)));
    }
}
