//! `estimator`: the scenario's law runs on a state estimate from simulated sensors instead of
//! the simulator's state (issue 14 item 3, docs/scenarios.md#estimator).
//!
//! Setup (once, in f64): the sensors of `estimator.sensors` as `flex_dyn::sensors` channels on
//! the plant, the plant linearized at `estimator.at` and held at the control period
//! (`crate::linear`), the readings' output map C from the channels themselves (encoders and
//! tachometers read a coordinate or a rate, a strain gauge the row `c ∂κ/∂q`, all linear in the
//! state; a camera's tip and an accelerometer's specific force are not, and their rows of C
//! and D — the accelerometer reads the torque through q̈ — are their exact dual-number
//! linearization at the operating point, `nonlinear_rows`), the steady-state Kalman gain of
//! that model (`crate::linear::observer::kalman`: process noise an unknown generalized
//! acceleration of σ = `process_accel_std` on every coordinate, measurement noise each
//! channel's own — noise σ² plus an encoder's quantum²/12), and the start estimate from the
//! first reading at rest (`ObserverDesign::rest_estimator`; with nonlinear readings
//! `rest_start`). A sensor list that leaves a mode unobservable is refused here, naming the
//! mode.
//!
//! `kind = "luenberger"` places the error dynamics' poles instead ([`poles`],
//! `crate::linear::observer::luenberger`); `torque_bias = true` adds one constant torque
//! disturbance per joint to the model the observer runs on
//! (`crate::linear::observer::with_torque_bias`), and designs on the plant without its
//! `joint_friction`: the bias state is what estimates that torque (docs/estimation.md).
//!
//! Run: [`law::Measured`] runs the law on the estimate, reads the sensors with the command
//! applied and updates the observer (docs/estimation.md#tip-accelerometer-and-camera).

pub mod law;
pub mod poles;

use crate::linear::observer::{kalman, luenberger, with_torque_bias, ObserverError};
use crate::linear::{self, dual, At};
use crate::scenario::Scenario;
use crate::setup::{c, err, param, Setup};
use crate::{ScenarioError, SimResult, Table};
use flex_ctrl::observer::{Estimated, LinearObserver, ModelPredictor, ObserverGains};
use flex_dyn::nalgebra::{DMatrix, DVector, RealField, SMatrix, SVector};
use flex_dyn::sensors::{AccelerometerAxis, Channel, Quantity, SensorArray};
use flex_dyn::shape::LinkShapes;
use flex_dyn::{Method, ParamError, Plant, State};
use law::{Measured, ScenarioObserver, MAX_READINGS};
use serde::{Deserialize, Serialize};

/// `estimator = { kind, sensors, process_accel_std | poles, torque_bias, seed, at }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// Which observer.
    pub kind: EstimatorKind,
    /// What the arm measures (at most [`MAX_READINGS`] readings).
    pub sensors: Vec<ReadingSpec>,
    /// σ of the unknown generalized acceleration on every coordinate the Kalman design
    /// assumes (rad/s², m/s²), > 0: how much the observer trusts its model over the readings.
    /// Required by `kalman` and `model_predictor`; a `luenberger` design has no noise model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process_accel_std: Option<f64>,
    /// `kind = "luenberger"`: where the error dynamics go ([`poles`]: a list of
    /// `[freq_hz, zeta]` / `freq_hz` entries, or `{ speedup = k }`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles: Option<serde_json::Value>,
    /// One constant torque bias per joint in the observer's model (`d⁺ = d`, entering with the
    /// torque): its estimate is recorded as `SimResult::estimate_torque_bias`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub torque_bias: bool,
    /// With `torque_bias` and a Kalman design: σ of the bias's drift (N m/s), > 0 — the bias
    /// may change by about this much in a second (the random walk the filter assumes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_bias_drift_nm_s: Option<f64>,
    /// Seed of the sensors' noise.
    #[serde(default)]
    pub seed: u64,
    /// Where the design linearizes the plant: `"final"` (default: the static equilibrium at
    /// the pose the full-state run ends in), `"initial"`, or `{ q = [joint angles] }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<serde_json::Value>,
}

/// `estimator.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The steady-state Kalman filter of the linearized plant, predictor form
    /// (`flex_ctrl::observer::LinearObserver`).
    Kalman,
    /// The same Kalman gain correcting the controller's nonlinear model's one-period prediction
    /// (`flex_ctrl::observer::ModelPredictor`).
    ModelPredictor,
    /// The Luenberger observer of the linearized plant: its error poles placed at
    /// `estimator.poles` (`LinearObserver`, predictor form).
    Luenberger,
}

/// One reading of `estimator.sensors` (joints and links 0-based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReadingSpec {
    /// A joint encoder: θ quantized to 2π / counts_per_rev.
    Encoder {
        /// Joint (0-based).
        joint: usize,
        /// Counts per revolution, > 0.
        counts_per_rev: u32,
        /// Additive Gaussian noise σ (rad), ≥ 0.
        #[serde(default)]
        noise_std: f64,
        /// Constant bias (rad).
        #[serde(default)]
        bias: f64,
        /// Delivered one sample late.
        #[serde(default)]
        delayed: bool,
    },
    /// A joint tachometer: θ̇ (rad/s).
    Tachometer {
        /// Joint (0-based).
        joint: usize,
        /// Additive Gaussian noise σ (rad/s), ≥ 0.
        #[serde(default)]
        noise_std: f64,
        /// Constant bias (rad/s).
        #[serde(default)]
        bias: f64,
        /// Delivered one sample late.
        #[serde(default)]
        delayed: bool,
    },
    /// A strain gauge on `link` at `x_m` from its joint, `half_thickness_m` from the neutral
    /// axis: ε = c Σⱼ φᵢⱼ''(x) δᵢⱼ.
    StrainGauge {
        /// Link (0-based).
        link: usize,
        /// Distance from the link's joint (m), on the link.
        x_m: f64,
        /// Distance from the neutral axis (m), > 0.
        half_thickness_m: f64,
        /// Additive Gaussian noise σ (strain), ≥ 0.
        #[serde(default)]
        noise_std: f64,
        /// Constant bias (strain).
        #[serde(default)]
        bias: f64,
        /// Delivered one sample late.
        #[serde(default)]
        delayed: bool,
    },
    /// One axis of a body-fixed accelerometer at the tip of the last link: the specific
    /// force `p̈ − g` (m/s², gravity included) on `"tangential"` (across the beam) or
    /// `"normal"` (along it, outward) — `flex_dyn::sensors`, docs/estimation.md.
    Accelerometer {
        /// `"tangential"` or `"normal"`.
        axis: String,
        /// Additive Gaussian noise σ (m/s²), > 0 for the Kalman design.
        #[serde(default)]
        noise_std: f64,
        /// Constant bias (m/s²).
        #[serde(default)]
        bias: f64,
        /// Delivered one sample late.
        #[serde(default)]
        delayed: bool,
    },
    /// A camera's reading of the tip position in the base frame (m): `"x"` or `"y"`.
    Camera {
        /// `"x"` or `"y"`.
        axis: String,
        /// Additive Gaussian noise σ (m), > 0 for the Kalman design.
        #[serde(default)]
        noise_std: f64,
        /// Constant bias (m).
        #[serde(default)]
        bias: f64,
        /// Delivered one sample late.
        #[serde(default)]
        delayed: bool,
    },
}

impl ReadingSpec {
    fn chain(&self) -> (f64, f64, bool) {
        match *self {
            Self::Encoder {
                noise_std,
                bias,
                delayed,
                ..
            }
            | Self::Tachometer {
                noise_std,
                bias,
                delayed,
                ..
            }
            | Self::StrainGauge {
                noise_std,
                bias,
                delayed,
                ..
            }
            | Self::Accelerometer {
                noise_std,
                bias,
                delayed,
                ..
            }
            | Self::Camera {
                noise_std,
                bias,
                delayed,
                ..
            } => (noise_std, bias, delayed),
        }
    }

    /// The reading's name in the design's output list.
    fn name(&self) -> String {
        match self {
            Self::Encoder { joint, .. } => format!("encoder{}", joint + 1),
            Self::Tachometer { joint, .. } => format!("tachometer{}", joint + 1),
            Self::StrainGauge { link, x_m, .. } => format!("strain{}@{x_m}", link + 1),
            Self::Accelerometer { axis, .. } => format!("tip_accel_{axis}"),
            Self::Camera { axis, .. } => format!("tip_{axis}"),
        }
    }
}

/// The sensor channel of reading `k` on `plant`, in `T`.
fn channel<T, P, const N: usize>(
    plant: &P,
    joints: usize,
    k: usize,
    r: &ReadingSpec,
) -> Result<Channel<T, N>, ScenarioError>
where
    T: RealField + Copy,
    P: LinkShapes<T, N>,
{
    let path = format!("estimator.sensors[{k}]");
    let joint_ok = |j: usize| {
        if j < joints {
            Ok(j)
        } else {
            Err(err(
                format!("{path}.joint"),
                format!(
                    "must name a joint of the arm (0 ..= {}), got {j}",
                    joints - 1
                ),
            ))
        }
    };
    let ch = match r {
        ReadingSpec::Encoder {
            joint,
            counts_per_rev,
            ..
        } => Channel::encoder(joint_ok(*joint)?, *counts_per_rev)
            .map_err(|e| crate::setup::at(format!("{path}.{}", e.field), e))?,
        ReadingSpec::Tachometer { joint, .. } => Channel::tachometer(joint_ok(*joint)?),
        ReadingSpec::StrainGauge {
            link,
            x_m,
            half_thickness_m,
            ..
        } => Channel::strain_gauge(plant, *link, c(*x_m), c(*half_thickness_m))
            .map_err(|e| crate::setup::at(format!("{path}.{}", e.field), e))?,
        ReadingSpec::Accelerometer { axis, .. } => {
            let axis = match axis.as_str() {
                "tangential" => AccelerometerAxis::Tangential,
                "normal" => AccelerometerAxis::Normal,
                other => {
                    return Err(err(
                        format!("{path}.axis"),
                        format!("must be \"tangential\" or \"normal\", got {other:?}"),
                    ))
                }
            };
            Channel::tip_accelerometer(plant, axis)
                .map_err(|e| err(format!("{path}.kind"), e.to_string()))?
        }
        ReadingSpec::Camera { axis, .. } => match axis.as_str() {
            "x" => Channel::tip_x(),
            "y" => Channel::tip_y(),
            other => {
                return Err(err(
                    format!("{path}.axis"),
                    format!("must be \"x\" or \"y\", got {other:?}"),
                ))
            }
        },
    };
    let (noise_std, bias, delayed) = r.chain();
    let ch = ch.with_noise_std(c(noise_std)).with_bias(c(bias));
    let ch = if delayed { ch.with_delay() } else { ch };
    ch.model
        .validate(k)
        .map_err(|e| crate::setup::at(format!("{path}.{}", e.field), e))?;
    Ok(ch)
}

/// Whether the reading is linear in the state (its output row is exact everywhere).
fn is_linear<T: RealField + Copy, const N: usize>(ch: &Channel<T, N>) -> bool {
    matches!(
        ch.quantity,
        Quantity::Coordinate(_) | Quantity::Rate(_) | Quantity::Linear(_)
    )
}

/// Which coordinate or rate the reading is, or its row on q: the output map's row (2N wide).
/// Zero for the readings that are not linear in the state (their rows come from
/// `nonlinear_rows`).
fn output_row<const N: usize>(ch: &Channel<f64, N>) -> DVector<f64> {
    let mut row = DVector::zeros(2 * N);
    match &ch.quantity {
        Quantity::Coordinate(i) => row[*i] = 1.0,
        Quantity::Rate(i) => row[N + *i] = 1.0,
        Quantity::Linear(r) => row.rows_mut(0, N).copy_from(r),
        Quantity::TipX | Quantity::TipY | Quantity::TipAcceleration { .. } => {}
    }
    row
}

/// The exact linearization of the readings that are not linear in the state (a camera's tip,
/// an accelerometer), by dual numbers on the plant's own code (`crate::linear::dual`): the
/// reading `h(x, u)` at `x = (q, q̇)` with `q̈` the plant's forward dynamics under `u`, its
/// value and Jacobian `[∂h/∂x  ∂h/∂u]` at `(x*, u*)` (an accelerometer's `∂h/∂u` is the
/// D term: it reads the torque through q̈). With `rest`, the arm held still instead
/// (`q̇ = 0`, `q̈ = 0`: the start-up reading, module docs), differentiated in q alone.
fn nonlinear_rows<P, const N: usize, const U: usize>(
    plant: &P,
    channels: &[Channel<dual::D, N>],
    x_op: &[f64],
    u_op: &[f64],
    rest: bool,
) -> (Vec<f64>, DMatrix<f64>)
where
    P: LinkShapes<dual::D, N> + Plant<dual::D, N, U>,
{
    let z: Vec<f64> = if rest {
        x_op[..N].to_vec()
    } else {
        x_op.iter().chain(u_op).copied().collect()
    };
    dual::jacobian(&z, channels.len(), |z| {
        let at = |k: usize| z.get(k).copied().unwrap_or_else(|| dual::constant(0.0));
        let state = State::new(
            SVector::<dual::D, N>::from_fn(|i, _| at(i)),
            SVector::<dual::D, N>::from_fn(|i, _| if rest { at(usize::MAX) } else { at(N + i) }),
        );
        let u = SVector::<dual::D, U>::from_fn(|i, _| at(2 * N + i));
        let qdd = if rest || !channels.iter().any(|c| c.quantity.reads_acceleration()) {
            SVector::zeros()
        } else {
            plant
                .forward_dynamics(&state.q, &state.qd, &u)
                .unwrap_or_else(|_| SVector::from_element(dual::constant(f64::NAN)))
        };
        channels
            .iter()
            .map(|c| c.ideal_at(plant, &state, &qdd))
            .collect()
    })
}

fn at_of(spec: &EstimatorSpec) -> Result<At, ScenarioError> {
    match &spec.at {
        None => Ok(At::Final),
        Some(v) => At::from_json(v).map_err(|e| ScenarioError {
            path: e.path.replacen("linearize.at", "estimator.at", 1),
            message: e.message,
        }),
    }
}

/// The design of the module docs, in f64, for the plant whose sensors are `channels`.
struct Design {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    gain: DMatrix<f64>,
    x_op: DVector<f64>,
    u_op: DVector<f64>,
    y_op: DVector<f64>,
    rest: DMatrix<f64>,
}

/// The start estimate when some readings are not linear in the state: the state at rest
/// whose readings, the arm held still (q̇ = 0, q̈ = 0), explain the first reading `y0`, by
/// Gauss–Newton from q* with the steps of `ObserverDesign::rest_estimator` (the
/// pseudo-inverse of the coordinate columns, its tolerance: least squares over the readings,
/// the smallest step along the directions they do not fix). One linearized step is not
/// enough: an accelerometer at rest reads gravity on axes turned by the tip's angle, and the
/// shipped runs start 45° from the design pose, where the linear map is 10 % off and the
/// pseudo-inverse spreads the misfit over the modal coordinates (measured: a start δ error of
/// 0.16 m that the model predictor does not recover from).
fn rest_start<PD, const N: usize, const U: usize>(
    d: &Design,
    nonlinear: &Nonlinear<'_, PD, N>,
    y0: &DVector<f64>,
    from: DVector<f64>,
) -> Result<DVector<f64>, ScenarioError>
where
    PD: LinkShapes<dual::D, N> + Plant<dual::D, N, U>,
{
    let n = d.x_op.len();
    // The plant's coordinates (a torque bias's states, after (q, q̇), start at 0).
    let coords = N;
    let c_q = d.c.columns(0, coords).into_owned();
    let tolerance = 1e-12 * d.c.amax().max(f64::MIN_POSITIVE);
    let mut q = from;
    for _ in 0..50 {
        let x: Vec<f64> = q
            .iter()
            .copied()
            .chain(std::iter::repeat_n(0.0, coords))
            .collect();
        let (h, jac) =
            nonlinear_rows::<PD, N, U>(nonlinear.plant, &nonlinear.channels, &x, &[], true);
        // Linear readings: y* + C_q (q − q*); the others their own value and row.
        let mut y_model = &d.y_op + &c_q * (&q - d.x_op.rows(0, coords));
        let mut rows = c_q.clone();
        for (r, &k) in nonlinear.index.iter().enumerate() {
            y_model[k] = h[r];
            for j in 0..coords {
                rows[(k, j)] = jac[(r, j)];
            }
        }
        let step = rows
            .pseudo_inverse(tolerance)
            .map_err(|e| err("estimator", format!("the start-up estimator: {e}")))?
            * (y0 - y_model);
        q += &step;
        if step.amax() <= 1e-14 * (1.0 + q.amax()) {
            break;
        }
    }
    let mut x0 = DVector::zeros(n);
    x0.rows_mut(0, coords).copy_from(&q);
    Ok(x0)
}

/// The channels of the readings that are not linear in the state, in dual numbers on the
/// dual plant, and which readings they are.
struct Nonlinear<'a, PD, const N: usize> {
    plant: &'a PD,
    channels: Vec<Channel<dual::D, N>>,
    index: Vec<usize>,
}

fn design<PD, const N: usize, const U: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &EstimatorSpec,
    channels: &[Channel<f64, N>],
    nonlinear: &Nonlinear<'_, PD, N>,
) -> Result<Design, ScenarioError>
where
    PD: LinkShapes<dual::D, N> + Plant<dual::D, N, U>,
{
    let luenberger_kind = spec.kind == EstimatorKind::Luenberger;
    let poles = match (&spec.poles, luenberger_kind) {
        (Some(p), true) => Some(poles::parse(p, setup.period_s)?),
        (None, true) => {
            return Err(err(
                "estimator.poles",
                "missing: a `luenberger` estimator places its error poles (a list of \
                 [freq_hz, zeta] / freq_hz entries, or { speedup = k })",
            ))
        }
        (Some(_), false) => {
            return Err(err(
                "estimator.poles",
                format!(
                    "only a `luenberger` estimator places poles; `{}` designs a Kalman gain \
                     from process_accel_std",
                    kind_name(spec.kind)
                ),
            ))
        }
        (None, false) => None,
    };
    let sigma = match (spec.process_accel_std, luenberger_kind) {
        (Some(v), false) if v.is_finite() && v > 0.0 => v,
        (Some(v), false) => {
            return Err(err(
                "estimator.process_accel_std",
                format!("must be finite and > 0, got {v}"),
            ))
        }
        (None, false) => {
            return Err(err(
                "estimator.process_accel_std",
                format!(
                    "missing: the Kalman design of `{}` needs it",
                    kind_name(spec.kind)
                ),
            ))
        }
        (Some(_), true) => {
            return Err(err(
                "estimator.process_accel_std",
                "a `luenberger` estimator has no noise model: its gain comes from \
                 estimator.poles",
            ))
        }
        (None, true) => 0.0,
    };
    let drift = match (
        spec.torque_bias,
        spec.torque_bias_drift_nm_s,
        luenberger_kind,
    ) {
        (true, Some(v), false) if v.is_finite() && v > 0.0 => v,
        (true, Some(v), false) => {
            return Err(err(
                "estimator.torque_bias_drift_nm_s",
                format!("must be finite and > 0, got {v}"),
            ))
        }
        (true, None, false) => {
            return Err(err(
                "estimator.torque_bias_drift_nm_s",
                "missing: a Kalman design with torque_bias needs how fast the bias drifts \
                 (N m/s)",
            ))
        }
        (false, Some(_), _) | (true, Some(_), true) => {
            return Err(err(
                "estimator.torque_bias_drift_nm_s",
                "only a Kalman design with torque_bias = true reads it",
            ))
        }
        _ => 0.0,
    };
    let mut variance = Vec::with_capacity(channels.len());
    for (k, ch) in channels.iter().enumerate() {
        let v =
            ch.model.noise_std * ch.model.noise_std + ch.model.quantum * ch.model.quantum / 12.0;
        if !luenberger_kind && (v.is_nan() || v <= 0.0) {
            return Err(err(
                format!("estimator.sensors[{k}].noise_std"),
                "must be > 0: the Kalman design needs every reading's noise variance > 0 \
                 (an encoder's quantization counts), got 0",
            ));
        }
        variance.push(v);
    }
    // The plant alone: the scenario without its estimator (and without the law's own sensor
    // noise, which an estimated loop does not read).
    let mut plain = Scenario {
        estimator: None,
        sensors: None,
        ..s.clone()
    };
    // With a torque bias the observer's model carries no joint friction: the bias is what
    // estimates it (linearized at rest, a tanh friction would be a viscous term of slope
    // F_c / v_s — hundreds of N m s — that the real joint has only inside its tanh band).
    if spec.torque_bias {
        if let crate::scenario::PlantSpec::FlexibleArm(p) = &mut plain.plant {
            p.joint_friction = None;
        }
    }
    let at = at_of(spec)?;
    let mut m = linear::linearize(&plain, &at, Some(&[]), false)
        .map_err(|e| match e.path.as_str() {
            "linearize.at" => ScenarioError {
                path: "estimator.at".into(),
                message: e.message,
            },
            _ => e,
        })?
        .discretize(setup.period_s)
        .map_err(|e| err("control_rate_hz", e))?;
    let n = m.a.nrows();
    let u = m.b.ncols();
    let p = channels.len();
    m.c = DMatrix::from_fn(p, n, |r, k| output_row(&channels[r])[k]);
    m.d = DMatrix::zeros(p, u);
    let op = &m.operating_point;
    let x_star: Vec<f64> = op.q.iter().chain(&op.qd).copied().collect();
    let u_star = op.u.clone();
    let mut h_star = Vec::new();
    if !nonlinear.index.is_empty() {
        let at_op = nonlinear_rows::<PD, N, U>(
            nonlinear.plant,
            &nonlinear.channels,
            &x_star,
            &u_star,
            false,
        );
        for (r, &k) in nonlinear.index.iter().enumerate() {
            for j in 0..n {
                m.c[(k, j)] = at_op.1[(r, j)];
            }
            for j in 0..u {
                m.d[(k, j)] = at_op.1[(r, n + j)];
            }
        }
        h_star = at_op.0;
    }
    m.output_names = spec.sensors.iter().map(ReadingSpec::name).collect();
    // Over one period an acceleration a moves q by a h²/2 and q̇ by a h.
    let h = setup.period_s;
    let mut g = DMatrix::zeros(n, n / 2);
    for k in 0..n / 2 {
        g[(k, k)] = h * h / 2.0;
        g[(n / 2 + k, k)] = h;
    }
    // A floor far below every covariance keeps W positive definite (the DARE's condition).
    let w = &g * g.transpose() * (sigma * sigma) + DMatrix::identity(n, n) * 1e-14;
    let v = DMatrix::from_diagonal(&DVector::from_vec(variance));
    let observer_err = |e: ObserverError| match &e {
        ObserverError::Unobservable(_) => err("estimator.sensors", e.to_string()),
        ObserverError::Design(_) => err("estimator", e.to_string()),
    };
    let bias = if spec.torque_bias { u } else { 0 };
    if spec.torque_bias {
        m = with_torque_bias(&m).map_err(observer_err)?;
    }
    let d = match &poles {
        Some(p) => {
            let z = poles::z_plane(p, n + bias, bias, || {
                let cl = linear::linearize(&plain, &at, Some(&[]), true)?;
                Ok(cl.a.complex_eigenvalues().iter().copied().collect())
            })?;
            luenberger(&m, &z).map_err(observer_err)?
        }
        None => {
            let mut w_full = DMatrix::zeros(n + bias, n + bias);
            w_full.view_mut((0, 0), (n, n)).copy_from(&w);
            for k in n..n + bias {
                // The bias's change over one period of a drift of σ N m/s.
                w_full[(k, k)] = (drift * h) * (drift * h);
            }
            kalman(&m, &w_full, &v).map_err(observer_err)?
        }
    };
    let mut y_op = d.y_op.clone();
    for (r, &k) in nonlinear.index.iter().enumerate() {
        y_op[k] = h_star[r];
    }
    // The start estimate of readings that are all linear in the state; with nonlinear ones,
    // `rest_start` solves the held-still reading model itself.
    let rest = d
        .rest_estimator()
        .map_err(|e| err("estimator", e.to_string()))?;
    Ok(Design {
        a: d.a,
        b: d.b,
        c: d.c,
        d: d.d,
        gain: d.gain,
        x_op: d.x_op,
        u_op: d.u_op,
        y_op,
        rest,
    })
}

fn kind_name(kind: EstimatorKind) -> &'static str {
    match kind {
        EstimatorKind::Kalman => "kalman",
        EstimatorKind::ModelPredictor => "model_predictor",
        EstimatorKind::Luenberger => "luenberger",
    }
}

/// `x` (R × C, the design's) in `T`, padded with zero rows/columns to the runtime size.
fn padded<T: RealField + Copy, const R: usize, const C: usize>(
    x: &DMatrix<f64>,
) -> SMatrix<T, R, C> {
    SMatrix::from_fn(|i, j| {
        if i < x.nrows() && j < x.ncols() {
            c(x[(i, j)])
        } else {
            T::zero()
        }
    })
}

/// The parts of an estimated loop the family supplies.
pub(crate) struct Parts<T: RealField + Copy, SF, SD, S, M, const N: usize> {
    /// The simulated arm, in f64 (the design's sensor rows).
    pub arm_f64: SF,
    /// The simulated plant in dual numbers (the exact linearization of the readings that are
    /// not linear in the state).
    pub plant_dual: SD,
    /// The simulated plant in the loop's scalar (the runtime sensors; an accelerometer's q̈).
    pub arm: S,
    /// The controller's model (a `model_predictor`'s prediction).
    pub model: M,
    /// The number of joints.
    pub joints: usize,
    /// The start state (the first reading, the start estimate).
    pub start: State<T, N>,
}

/// `law` run on the estimate of the scenario's `estimator`: the measurement chain and the
/// observer designed at setup (module docs).
pub(crate) fn wrap<T, SF, SD, S, M, Law, const N: usize, const X: usize, const U: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &EstimatorSpec,
    parts: Parts<T, SF, SD, S, M, N>,
    law: Law,
) -> Result<Measured<S, Law, ScenarioObserver<M, T, N, X, U>, T, N, X>, ScenarioError>
where
    T: RealField + Copy,
    SF: LinkShapes<f64, N>,
    SD: LinkShapes<dual::D, N> + Plant<dual::D, N, U>,
    S: LinkShapes<T, N>,
    M: Plant<T, N, U> + LinkShapes<T, N> + Clone,
{
    if s.sensors.is_some() {
        return Err(err(
            "sensors",
            "a loop with an `estimator` reads its own sensors: give their noise in \
             estimator.sensors[k].noise_std",
        ));
    }
    if spec.torque_bias && X < 2 * N + U {
        return Err(err(
            "estimator.torque_bias",
            format!(
                "not offered for `{}`: the torque bias is estimated for the Feliu laws \
                 (feliu_joint_pd, feliu_joint_pid, feliu_nested_loops), the friction plants",
                s.controller.law.kind()
            ),
        ));
    }
    let p = spec.sensors.len();
    if p == 0 || p > MAX_READINGS {
        return Err(err(
            "estimator.sensors",
            format!("must hold 1 ..= {MAX_READINGS} readings, got {p}"),
        ));
    }
    let mut design_channels: Vec<Channel<f64, N>> = Vec::with_capacity(p);
    let mut nonlinear = Nonlinear {
        plant: &parts.plant_dual,
        channels: Vec::new(),
        index: Vec::new(),
    };
    for (k, r) in spec.sensors.iter().enumerate() {
        let ch = channel::<f64, SF, N>(&parts.arm_f64, parts.joints, k, r)?;
        if !is_linear(&ch) {
            nonlinear.channels.push(channel::<dual::D, SD, N>(
                &parts.plant_dual,
                parts.joints,
                k,
                r,
            )?);
            nonlinear.index.push(k);
            if ch.quantity.reads_acceleration() && s.disturbance.is_some() {
                return Err(err(
                    format!("estimator.sensors[{k}].kind"),
                    "an accelerometer reads the plant's acceleration under the command;                      the loop's `disturbance` torque is not handed to the measurement chain,                      so the two cannot be combined",
                ));
            }
        }
        design_channels.push(ch);
    }
    let d = design::<SD, N, U>(s, setup, spec, &design_channels, &nonlinear)?;
    let mut runtime: Vec<Channel<T, N>> = Vec::with_capacity(MAX_READINGS);
    for (k, r) in spec.sensors.iter().enumerate() {
        runtime.push(channel::<T, S, N>(&parts.arm, parts.joints, k, r)?);
    }
    // Padding: channels that read 0 (a zero row), noise-free.
    runtime.resize(
        MAX_READINGS,
        Channel::new(Quantity::Linear(SVector::zeros())),
    );
    let channels: [Channel<T, N>; MAX_READINGS] = match runtime.try_into() {
        Ok(a) => a,
        Err(_) => return Err(err("estimator.sensors", "internal: channel count")),
    };
    let sensors = SensorArray::new(channels).map_err(|e| param("estimator.sensors", e))?;
    // The start estimate: the state at rest that explains the first reading (the same draw the
    // run's first sample makes, from the same seed).
    let y0 = sensors.read(
        &mut sensors.initial_state(spec.seed),
        &parts.arm,
        &parts.start,
    );
    let x0 = if nonlinear.index.is_empty() {
        let dy = DVector::from_fn(p, |k, _| crate::run::f64_of(y0[k]) - d.y_op[k]);
        &d.x_op + &d.rest * dy
    } else {
        let y0 = DVector::from_fn(p, |k, _| crate::run::f64_of(y0[k]));
        let coords = N;
        let first = rest_start::<SD, N, U>(&d, &nonlinear, &y0, d.x_op.rows(0, coords).into())?;
        // What the readings leave free (the modal coordinates, when no gauge reads them) is
        // taken from the static equilibrium at the pose they give, not from q* (an arm at
        // rest hangs in its static deflection; q*'s is the design pose's, 0.16 m off in the
        // modal coordinate at the shipped runs' start), then the readings solved again from
        // there.
        let plain = Scenario {
            estimator: None,
            sensors: None,
            ..s.clone()
        };
        // The flexible arm's pose: its joint angles, the first coordinates.
        let pose: Vec<f64> = first.iter().take(parts.joints).copied().collect();
        match linear::linearize(&plain, &At::Pose(pose), Some(&[]), false) {
            Ok(m) => rest_start::<SD, N, U>(
                &d,
                &nonlinear,
                &y0,
                DVector::from_column_slice(&m.operating_point.q),
            )?,
            Err(_) => first,
        }
    };
    let gains = ObserverGains::<T, X, U, MAX_READINGS> {
        a: padded(&d.a),
        b: padded(&d.b),
        c: padded(&d.c),
        d: padded(&d.d),
        l: padded(&d.gain),
        x_op: padded(&DMatrix::from_column_slice(
            d.x_op.len(),
            1,
            d.x_op.as_slice(),
        )),
        u_op: padded(&DMatrix::from_column_slice(
            d.u_op.len(),
            1,
            d.u_op.as_slice(),
        )),
        y_op: padded(&DMatrix::from_column_slice(p, 1, d.y_op.as_slice())),
    };
    let observer_error = |e: ParamError| err("estimator", e.to_string());
    let linear = LinearObserver::new(gains)
        .and_then(|o| {
            o.with_initial_estimate(SVector::from_fn(|i, _| {
                c(x0.get(i).copied().unwrap_or(0.0))
            }))
        })
        .map_err(observer_error)?;
    let observer = match spec.kind {
        EstimatorKind::Kalman | EstimatorKind::Luenberger => ScenarioObserver::Linear(linear),
        EstimatorKind::ModelPredictor => {
            // The model is stepped as the plant is, bar the implicit friction step (the model
            // carries no friction).
            let method = match setup.method {
                Method::ImexFriction => Method::Rk4,
                m => m,
            };
            let reading_model = if nonlinear.index.is_empty() {
                None
            } else {
                let mut on_model: Vec<Channel<T, N>> = Vec::with_capacity(MAX_READINGS);
                let mut flags = [false; MAX_READINGS];
                for (k, r) in spec.sensors.iter().enumerate() {
                    on_model.push(channel::<T, M, N>(&parts.model, parts.joints, k, r)?);
                    flags[k] = nonlinear.index.contains(&k);
                }
                on_model.resize(
                    MAX_READINGS,
                    Channel::new(Quantity::Linear(SVector::zeros())),
                );
                let on_model: [Channel<T, N>; MAX_READINGS] = match on_model.try_into() {
                    Ok(a) => a,
                    Err(_) => return Err(err("estimator.sensors", "internal: channel count")),
                };
                Some(law::ReadingModel {
                    model: parts.model.clone(),
                    channels: SensorArray::new(on_model)
                        .map_err(|e| param("estimator.sensors", e))?,
                    nonlinear: flags,
                })
            };
            ScenarioObserver::Model(
                ModelPredictor::new(
                    parts.model,
                    linear,
                    c(setup.period_s),
                    setup.substeps,
                    method,
                )
                .map_err(observer_error)?,
                reading_model,
            )
        }
    };
    Ok(Measured {
        sensors,
        arm: parts.arm,
        seed: spec.seed,
        readings: p,
        states: d.a.nrows().min(X),
        inner: Estimated::new(law, observer),
    })
}

/// Moves the estimate the law ran on out of `r.terms` into `estimate_q`, `estimate_qd` and
/// their errors `estimate − true`, and a torque bias's estimate into `estimate_torque_bias`
/// (a loop without an estimator leaves them empty).
pub(crate) fn lift_estimate(r: &mut SimResult) {
    let Some(est) = r.terms.remove(law::ESTIMATE_TERM) else {
        return;
    };
    let n = r.q.columns;
    let bias = r.u.columns;
    if est.columns != 2 * n && est.columns != 2 * n + bias {
        r.terms.insert(law::ESTIMATE_TERM.into(), est);
        return;
    }
    if est.columns == 2 * n + bias {
        let mut d = Table::with_capacity(bias, est.rows());
        for i in 0..est.rows() {
            d.data.extend_from_slice(&est.row(i)[2 * n..]);
        }
        r.estimate_torque_bias = d;
    }
    let rows = est.rows();
    let mut tables = [
        Table::with_capacity(n, rows),
        Table::with_capacity(n, rows),
        Table::with_capacity(n, rows),
        Table::with_capacity(n, rows),
    ];
    for i in 0..rows.min(r.q.rows()) {
        let e = est.row(i);
        let (q, qd) = (r.q.row(i), r.qd.row(i));
        tables[0].data.extend_from_slice(&e[..n]);
        tables[1].data.extend_from_slice(&e[n..2 * n]);
        tables[2]
            .data
            .extend(e[..n].iter().zip(q).map(|(a, b)| a - b));
        tables[3]
            .data
            .extend(e[n..2 * n].iter().zip(qd).map(|(a, b)| a - b));
    }
    let [q, qd, eq, eqd] = tables;
    r.estimate_q = q;
    r.estimate_qd = qd;
    r.estimate_error_q = eq;
    r.estimate_error_qd = eqd;
}
