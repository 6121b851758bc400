//! The runtime side of a scenario's `estimator`: the measurement chain and the observer
//! wrapped around the scenario's law, so the loop's law sees only sensor readings.
//!
//! [`Measured`] runs the law unchanged on the observer's estimate
//! (`flex_ctrl::observer::Estimated`'s steps), reads the plant's true state through a
//! `flex_dyn::sensors::SensorArray` (noise, quantization, bias, delay) and updates the
//! observer with the torque and the readings. The law's `Sensors` type is then [`TrueState`]:
//! what the simulator hands the measurement chain, never the law.
//!
//! **Sample timing of a reading that depends on the torque** (the tip accelerometer reads q̈):
//! at sample k the law's command `u_k` comes from the estimate `x̂_{k|k−1}`, which needs no
//! reading of sample k (the predictor form); the command goes out, and the readings of sample
//! k are taken with it applied: the accelerometer reads `q̈(x_k, u_k)`, the acceleration at
//! `t_k⁺`, at the start of the zero-order hold the plant then integrates. That is the
//! observer's `y_k = C x_k + D u_k` (its D multiplies the torque of the same update), and the
//! firmware order the observer's docs give: command first, then the observer's update with
//! that sample's readings. (The torque of the period before, `u_{k−1}`, would be the
//! acceleration at `t_k⁻`, a reading latched before the command; it would need the observer
//! to carry `u_{k−1}`, and reads the same plant only when the command is continuous.)

use crate::sensors::SensorChannels;
use flex_ctrl::laws::cheong_chung_youm::TipSensors;
use flex_ctrl::laws::deluca_siciliano::JointSensors;
use flex_ctrl::observer::ObserverGains;
use flex_ctrl::observer::{
    Estimated, EstimatedState, FromEstimate, LinearObserver, ModelPredictor, Observer,
    ObserverState,
};
use flex_ctrl::time::Instant;
use flex_ctrl::{ControlLaw, NamedTerms, Output, StateVector};
use flex_dyn::models::flexible_link::FlexibleLinkArm;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::sensors::{SensorArray, SensorArrayState};
use flex_dyn::shape::LinkShapes;
use flex_dyn::{Plant, State};

/// Readings an estimator carries at most (two encoders, two tachometers and four gauges on
/// the two-link arm). Fewer are padded with channels that read 0 and have zero gain, so one
/// monomorphized loop serves every sensor list: a padded channel's innovation is exactly 0
/// and adds nothing to the estimate.
pub const MAX_READINGS: usize = 8;

/// The plant's true state, handed to the measurement chain of a [`Measured`] law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueState<T: RealField + Copy, const N: usize>(pub State<T, N>);

/// No channel for the scenario's `sensors` noise: an estimator's sensors carry their own.
impl<T: RealField + Copy, const N: usize> SensorChannels<T> for TrueState<T, N> {
    const CHANNELS: &'static [&'static str] = &[];
    fn channel_mut(&mut self, _i: usize) -> &mut [T] {
        &mut []
    }
}

/// The two observers a scenario can choose, one type (one monomorphized loop).
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioObserver<P, T: RealField + Copy, const N: usize, const X: usize, const U: usize> {
    /// `kind = "kalman"`: the linear model predicts, and the linear output map
    /// `y* + C δx + D δu` explains the readings (the Kalman filter of the linearized model).
    Linear(LinearObserver<T, X, U, MAX_READINGS>),
    /// `kind = "model_predictor"`: the controller's nonlinear model predicts, the same gain
    /// corrects; with a [`ReadingModel`], the readings that are not linear in the state are
    /// explained by the model's own reading of them.
    Model(
        ModelPredictor<P, T, N, X, U, MAX_READINGS>,
        Option<ReadingModel<P, T, N>>,
    ),
}

/// The nonlinear reading model of a model predictor's innovation: a camera's tip and an
/// accelerometer's specific force evaluated on the controller's model at the estimate (and,
/// for the accelerometer, the model's q̈ under the torque sent), `y_k − h(x̂_k, u_k)`, in
/// place of the linear `y_k − y* − C δx̂_k − D δu_k`.
///
/// Why: the prediction of a model predictor is the nonlinear model's, so far from the
/// operating point (the shipped runs swing 45°) its estimate is right where the linear model
/// is not; an output map linearized at x* would then read a wrong ŷ for the tip (the camera
/// sees the arm's whole swing, centimetres off the tangent-plane map) or for the gravity an
/// accelerometer sees at another angle, and the fixed gain would turn that error into an
/// estimate error every sample. The readings linear in the state (encoders, tachometers,
/// strain gauges) keep the linear map, which is exact for them.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadingModel<P, T: RealField + Copy, const N: usize> {
    pub(crate) model: P,
    /// The readings on the model (their ideal values only).
    pub(crate) channels: SensorArray<T, N, MAX_READINGS>,
    /// Which readings are not linear in the state.
    pub(crate) nonlinear: [bool; MAX_READINGS],
}

impl<P, T: RealField + Copy, const N: usize> ReadingModel<P, T, N> {
    /// `y` with each nonlinear reading k replaced by `ŷ_lin,k + (y_k − h_k(x̂, u))`, so that
    /// the linear innovation of the result is `y − h(x̂, u)` there (and `y − ŷ_lin`
    /// elsewhere).
    fn equivalent_readings<const X: usize, const U: usize>(
        &self,
        gains: &ObserverGains<T, X, U, MAX_READINGS>,
        x_hat: &SVector<T, X>,
        u: &SVector<T, U>,
        y: &SVector<T, MAX_READINGS>,
    ) -> SVector<T, MAX_READINGS>
    where
        P: Plant<T, N, U> + LinkShapes<T, N>,
    {
        let at = |k: usize| x_hat.get(k).copied().unwrap_or_else(T::zero);
        let state = State::new(
            SVector::from_fn(|i, _| at(i)),
            SVector::from_fn(|i, _| at(N + i)),
        );
        let qdd = if self.channels.reads_acceleration() {
            self.model
                .forward_dynamics(&state.q, &state.qd, u)
                .unwrap_or_else(|_| SVector::zeros())
        } else {
            SVector::zeros()
        };
        let h = self.channels.ideal_at(&self.model, &state, &qdd);
        let linear = gains.y_op + gains.c * (x_hat - gains.x_op) + gains.d * (u - gains.u_op);
        SVector::from_fn(|k, _| {
            if self.nonlinear[k] {
                linear[k] + (y[k] - h[k])
            } else {
                y[k]
            }
        })
    }
}

impl<P, T, const N: usize, const X: usize, const U: usize> Observer<T, X, U, MAX_READINGS>
    for ScenarioObserver<P, T, N, X, U>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + LinkShapes<T, N>,
{
    type State = ObserverState<T, X>;
    fn initial_state(&self) -> ObserverState<T, X> {
        match self {
            Self::Linear(o) => o.initial_state(),
            Self::Model(o, _) => o.initial_state(),
        }
    }
    fn estimate(&self, state: &ObserverState<T, X>) -> SVector<T, X> {
        match self {
            Self::Linear(o) => o.estimate(state),
            Self::Model(o, _) => o.estimate(state),
        }
    }
    fn update(
        &self,
        state: &mut ObserverState<T, X>,
        u: &SVector<T, U>,
        y: &SVector<T, MAX_READINGS>,
    ) -> SVector<T, MAX_READINGS> {
        match self {
            Self::Linear(o) => o.update(state, u, y),
            Self::Model(o, None) => o.update(state, u, y),
            Self::Model(o, Some(r)) => {
                let x_hat = o.estimate(state);
                let y = r.equivalent_readings(o.linear().gains(), &x_hat, u, y);
                o.update(state, u, &y)
            }
        }
    }
}

/// A law run on an estimate from simulated sensors: measurement chain, observer, law.
#[derive(Debug, Clone)]
pub struct Measured<S, Law, Obs, T: RealField + Copy, const N: usize, const X: usize> {
    pub(crate) sensors: SensorArray<T, N, MAX_READINGS>,
    /// The measured plant: the sensors' kinematics (a camera's tip) and, for an accelerometer,
    /// its forward dynamics under the torque sent.
    pub(crate) arm: S,
    pub(crate) seed: u64,
    /// How many of the readings are the scenario's (the rest are padding).
    pub(crate) readings: usize,
    /// How many of the observer's states are the design's (2N, or 2N + U with a torque bias;
    /// the rest are padding that stays 0).
    pub(crate) states: usize,
    pub(crate) inner: Estimated<Law, Obs, X, MAX_READINGS>,
}

/// The state of a [`Measured`] law: the sensors' noise generator and held readings, the law's
/// and the observer's state.
#[derive(Debug, Clone)]
pub struct MeasuredState<T: RealField + Copy, LS, OS> {
    /// The measurement chain's state.
    pub sensors: SensorArrayState<T, MAX_READINGS>,
    /// The law's and the observer's.
    pub inner: EstimatedState<LS, OS>,
}

/// The law's and the observer's components (the noise generator is not a real of the loop).
impl<T, LS, OS> StateVector<T> for MeasuredState<T, LS, OS>
where
    T: RealField + Copy,
    LS: StateVector<T>,
    OS: StateVector<T>,
{
    const DIM: usize = <EstimatedState<LS, OS> as StateVector<T>>::DIM;
    fn component(&self, index: usize) -> T {
        self.inner.component(index)
    }
    fn set_component(&mut self, index: usize, value: T) {
        self.inner.set_component(index, value);
    }
    fn component_name(index: usize) -> &'static str {
        <EstimatedState<LS, OS> as StateVector<T>>::component_name(index)
    }
}

/// The terms of a [`Measured`] law: the law's, the observer's innovation, the readings and the
/// estimate the law ran on (lifted into `SimResult::estimate_q` … by the recorder).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredTerms<LT, T: RealField + Copy, const X: usize> {
    /// The law's own terms.
    pub law: LT,
    /// `y − ŷ` (the first `readings` entries are the scenario's sensors).
    pub innovation: SVector<T, MAX_READINGS>,
    /// The readings y.
    pub readings_values: SVector<T, MAX_READINGS>,
    /// How many readings the scenario has.
    pub readings: usize,
    /// x̂_k = (q̂, q̂̇): the estimate the law ran on at this sample (and d̂ after them).
    pub estimate: SVector<T, X>,
    /// How many entries of `estimate` are the design's.
    pub states: usize,
}

/// The name of the estimate term (the recorder lifts it out of `terms`).
pub const ESTIMATE_TERM: &str = "estimate";

impl<LT: NamedTerms<T>, T: RealField + Copy, const X: usize> NamedTerms<T>
    for MeasuredTerms<LT, T, X>
{
    fn for_each_term(&self, f: &mut dyn FnMut(&'static str, &[T])) {
        self.law.for_each_term(f);
        let p = self.readings.min(MAX_READINGS);
        f("innovation", &self.innovation.as_slice()[..p]);
        f("readings", &self.readings_values.as_slice()[..p]);
        f(
            ESTIMATE_TERM,
            &self.estimate.as_slice()[..self.states.min(X)],
        );
    }
}

impl<S, Law, Obs, T, const N: usize, const X: usize, const U: usize> ControlLaw<T, U>
    for Measured<S, Law, Obs, T, N, X>
where
    T: RealField + Copy,
    S: LinkShapes<T, N> + Plant<T, N, U>,
    Law: ControlLaw<T, U>,
    Law::Sensors: FromEstimate<T, X>,
    Obs: Observer<T, X, U, MAX_READINGS>,
{
    type Sensors = TrueState<T, N>;
    type State = MeasuredState<T, Law::State, Obs::State>;
    type Terms = MeasuredTerms<Law::Terms, T, X>;

    fn initial_state(&self) -> Self::State {
        MeasuredState {
            sensors: self.sensors.initial_state(self.seed),
            inner: self.inner.initial_state(),
        }
    }

    /// The law on the estimate from the readings before, then this sample's readings of the
    /// true state with the command applied (module docs), then the observer's update with
    /// the torque sent and the readings (`Estimated::update`'s steps).
    fn update(
        &self,
        state: &mut Self::State,
        now: Instant<T>,
        truth: &TrueState<T, N>,
    ) -> Output<T, U, Self::Terms> {
        let observer = self.inner.observer();
        let estimate = observer.estimate(&state.inner.observer);
        let sensors = Law::Sensors::from_estimate(&estimate);
        let out = self.inner.law().update(&mut state.inner.law, now, &sensors);
        // The torque after the actuator limits: what the plant receives.
        let qdd = if self.sensors.reads_acceleration() {
            self.arm
                .forward_dynamics(&truth.0.q, &truth.0.qd, &out.torque)
                .unwrap_or_else(|_| SVector::zeros())
        } else {
            SVector::zeros()
        };
        let y = self
            .sensors
            .read_at(&mut state.sensors, &self.arm, &truth.0, &qdd);
        let innovation = observer.update(&mut state.inner.observer, &out.torque, &y);
        Output {
            torque: out.torque,
            unsaturated: out.unsaturated,
            terms: MeasuredTerms {
                law: out.terms,
                innovation,
                readings_values: y,
                readings: self.readings,
                estimate,
                states: self.states,
            },
        }
    }
}

/// A Cartesian law that reads the tip position, run on joint readings: the tip computed by
/// the controller's model from θ and the modal deflections δ (its forward kinematics). With
/// an observer this is the tip "from encoders and strain gauges" (issue 14's must-show 2):
/// no tip sensor.
#[derive(Debug, Clone)]
pub struct TipFromKinematics<Law, A> {
    pub(crate) law: Law,
    pub(crate) arm: A,
}

impl<T, Law> ControlLaw<T, 2> for TipFromKinematics<Law, FlexibleLinkArm<T, 2, 2, 6>>
where
    T: RealField + Copy,
    Law: ControlLaw<T, 2, Sensors = TipSensors<T>>,
{
    type Sensors = JointSensors<T, 2, 2>;
    type State = Law::State;
    type Terms = Law::Terms;

    fn initial_state(&self) -> Law::State {
        self.law.initial_state()
    }

    fn update(
        &self,
        state: &mut Law::State,
        now: Instant<T>,
        s: &JointSensors<T, 2, 2>,
    ) -> Output<T, 2, Law::Terms> {
        // q = (θ₁, θ₂, δ₁₁, δ₁₂, δ₂₁, δ₂₂): deflection_m[(j, i)] is δ_(i+1)(j+1).
        let q = SVector::<T, 6>::from_fn(|k, _| match k {
            0 | 1 => s.theta_rad[k],
            _ => s.deflection_m[((k - 2) % 2, (k - 2) / 2)],
        });
        let tip = TipSensors {
            theta_rad: s.theta_rad,
            theta_rate_rad_s: s.theta_rate_rad_s,
            tip_position_m: self.arm.tip_position(&q),
        };
        self.law.update(state, now, &tip)
    }

    fn reset(&self, state: &mut Law::State) {
        self.law.reset(state);
    }
}
