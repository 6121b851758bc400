//! Observer design on a discrete [`LinearModel`] (host side): the steady-state Kalman gain by
//! the dual Riccati equation, and the observability check that names the mode a sensor set
//! cannot see. The result becomes the plain numbers of a `flex_ctrl::observer::LinearObserver`
//! ([`ObserverDesign::gains`], [`ObserverDesign::observer`]), which the control loop runs.
//!
//! **Kalman.** For `x⁺ = A x + B u + w`, `y = C x + D u + v` with white `w ~ (0, W)`,
//! `v ~ (0, V)`, the steady prior covariance P solves the filter Riccati equation
//! `P = A P Aᵀ − A P Cᵀ (C P Cᵀ + V)⁻¹ C P Aᵀ + W`: the control one for `(Aᵀ, Cᵀ, W, V)`, so
//! [`design::dlqr`](super::design::dlqr) solves it and its gain transposed is the predictor
//! gain `L = A P Cᵀ (C P Cᵀ + V)⁻¹` of `x̂⁺ = A x̂ + B u + L (y − C x̂ − D u)` — the form
//! `LinearObserver` runs (its docs say why the predictor form).
//!
//! **Observability** (PBH test, Hautus): a mode of A with eigenvalue λ is unobservable exactly
//! when `[λI − A; C]` loses rank — some eigenvector `v` has `C v = 0`. Every eigenvalue is
//! tested, with `λI − A` and each output row scaled to unit size so that units (rad, m, strain)
//! do not decide; the smallest singular value below [`PBH_TOLERANCE`] of the largest means
//! "not observable", and the error names the mode (ascending by frequency, a conjugate pair
//! counted once), its frequency, damping and the state its null vector mostly moves.
//! The check is strict — observability, not just detectability: the estimate of a stable but
//! unobservable mode would run open loop from a wrong start, and a sensor set that cannot see
//! a mode is a configuration error to fix, not a filter to tune.
//!
//! **Luenberger.** [`luenberger`] places the error dynamics' eigenvalues where they are asked
//! for (z-plane) by the dual of state-feedback placement, `eig(Aᵀ − Cᵀ Lᵀ)`, through
//! [`placement::place`](super::placement::place) (the Sylvester-equation method).
//!
//! **Torque bias.** [`with_torque_bias`] augments a discrete model with one constant input
//! disturbance per input (`d⁺ = d`, entering through B): states `torque_bias1 …` after
//! `(q, q̇)`, zero at the operating point. Both designs run on it unchanged; whether the bias
//! is observable is the same PBH test on the augmented pair (it fails exactly when the plant
//! has a transmission zero at z = 1 from that input to the outputs).
//!
//! **Operating point.** The model is the linearization at `(x*, u*)`; the observer runs on
//! deviations with `y* = C x* + D u*`. That is exact for outputs linear in the state (the
//! coordinates, rates and curvatures, so encoders and strain gauges); for a tip output set
//! [`ObserverDesign::y_op`] to `h(x*)` before building the runtime observer.

use super::design::dlqr;
use super::model::LinearModel;
use super::placement;
use flex_ctrl::observer::{LinearObserver, ObserverGains};
use flex_dyn::nalgebra::{Complex, DMatrix, DVector, RealField, SMatrix, SVector, SymmetricEigen};
use std::fmt;

/// The PBH test's threshold on `σ_min / σ_max` of the scaled `[λI − A; C]`: round-off of an
/// exactly unobservable mode sits near 1e-15, a weakly observed one well above 1e-9.
pub const PBH_TOLERANCE: f64 = 1e-9;

/// A mode the outputs do not see.
#[derive(Debug, Clone, PartialEq)]
pub struct UnobservableMode {
    /// The mode's number (1-based, ascending by frequency, a conjugate pair counted once).
    pub mode: usize,
    /// Its eigenvalue of A (z-plane for a discrete model).
    pub pole: Complex<f64>,
    /// Natural frequency (Hz) of its continuous equivalent.
    pub frequency_hz: f64,
    /// Damping ratio of its continuous equivalent.
    pub damping_ratio: f64,
    /// The state the unobservable direction mostly moves (`delta21`, `theta1_rate`, …).
    pub dominant_state: String,
    /// The outputs it was tested against.
    pub outputs: Vec<String>,
    /// `σ_min / σ_max` of the scaled PBH matrix.
    pub residual: f64,
}

/// Why an observer could not be designed.
#[derive(Debug, Clone, PartialEq)]
pub enum ObserverError {
    /// A mode is not observable from the outputs.
    Unobservable(UnobservableMode),
    /// Anything else: sizes, noise covariances, a continuous model, no Riccati solution.
    Design(String),
}

impl fmt::Display for ObserverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unobservable(m) => write!(
                f,
                "mode {} ({:.3} Hz, ζ = {:.3}, mostly {}) is not observable from these sensors \
                 [{}]: PBH rank test at λ = {:.6}{:+.6}i, σ_min/σ_max = {:.1e}",
                m.mode,
                m.frequency_hz,
                m.damping_ratio,
                m.dominant_state,
                m.outputs.join(", "),
                m.pole.re,
                m.pole.im,
                m.residual
            ),
            Self::Design(why) => write!(f, "observer design: {why}"),
        }
    }
}

impl std::error::Error for ObserverError {}

fn design_err(why: impl Into<String>) -> ObserverError {
    ObserverError::Design(why.into())
}

/// A designed observer: the model it runs on, its gain and what the design found.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverDesign {
    /// State transition (X × X).
    pub a: DMatrix<f64>,
    /// Input matrix (X × U).
    pub b: DMatrix<f64>,
    /// Output matrix (Y × X).
    pub c: DMatrix<f64>,
    /// Feedthrough (Y × U).
    pub d: DMatrix<f64>,
    /// The predictor gain L (X × Y).
    pub gain: DMatrix<f64>,
    /// Steady prior error covariance P = E[(x − x̂)(x − x̂)ᵀ] (Kalman design; 0 × 0 for a
    /// Luenberger design, which assumes no noise).
    pub covariance: DMatrix<f64>,
    /// Eigenvalues of the error dynamics A − LC.
    pub error_poles: Vec<Complex<f64>>,
    /// max |eigenvalue of A − LC| (< 1: the error decays).
    pub spectral_radius: f64,
    /// `dlqr`'s relative Riccati residual (Kalman); the placement's largest pole miss
    /// (Luenberger).
    pub relative_residual: f64,
    /// Sample period (s).
    pub dt: f64,
    /// Operating-point state x* = (q*, q̇*).
    pub x_op: DVector<f64>,
    /// Operating-point input u*.
    pub u_op: DVector<f64>,
    /// Operating-point output y* (module docs).
    pub y_op: DVector<f64>,
    /// State names.
    pub state_names: Vec<String>,
    /// Output names.
    pub output_names: Vec<String>,
}

/// Every mode of `model` with its PBH residual, ascending by frequency (a conjugate pair once):
/// `(mode number, pole, frequency_hz, damping_ratio, dominant state, residual)`.
fn pbh(model: &LinearModel) -> Vec<UnobservableMode> {
    let n = model.a.nrows();
    let p = model.c.nrows();
    let mut poles: Vec<Complex<f64>> = model
        .a
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|z| z.im >= -1e-12 * z.norm().max(1.0))
        .collect();
    let continuous = |z: Complex<f64>| match model.dt {
        None => z,
        Some(dt) => z.ln() / dt,
    };
    poles.sort_by(|a, b| continuous(*a).norm().total_cmp(&continuous(*b).norm()));
    let a_scale = model.a.norm().max(f64::MIN_POSITIVE);
    // Each output row to unit norm (a zero row stays zero: it sees nothing).
    let mut c = model.c.clone();
    for mut row in c.row_iter_mut() {
        let norm = row.norm();
        if norm > 0.0 {
            row /= norm;
        }
    }
    poles
        .iter()
        .enumerate()
        .map(|(k, &z)| {
            let mut m = DMatrix::<Complex<f64>>::zeros(n + p, n);
            for i in 0..n {
                for j in 0..n {
                    let eye = if i == j { z } else { Complex::new(0.0, 0.0) };
                    m[(i, j)] = (eye - Complex::new(model.a[(i, j)], 0.0)) / a_scale;
                }
            }
            for i in 0..p {
                for j in 0..n {
                    m[(n + i, j)] = Complex::new(c[(i, j)], 0.0);
                }
            }
            let svd = m.svd(false, true);
            let (imin, smin) = svd.singular_values.iter().enumerate().fold(
                (0, f64::INFINITY),
                |(bi, bv), (i, v)| {
                    if *v < bv {
                        (i, *v)
                    } else {
                        (bi, bv)
                    }
                },
            );
            let smax = svd.singular_values.max().max(f64::MIN_POSITIVE);
            // The null direction: row `imin` of Vᴴ.
            let dominant = svd
                .v_t
                .as_ref()
                .map(|vt| {
                    (0..n)
                        .max_by(|&a, &b| vt[(imin, a)].norm().total_cmp(&vt[(imin, b)].norm()))
                        .unwrap_or(0)
                })
                .unwrap_or(0);
            let s = continuous(z);
            let w = s.norm();
            UnobservableMode {
                mode: k + 1,
                pole: z,
                frequency_hz: w / (2.0 * std::f64::consts::PI),
                damping_ratio: if w > 0.0 { -s.re / w } else { 1.0 },
                dominant_state: model
                    .state_names
                    .get(dominant)
                    .cloned()
                    .unwrap_or_else(|| format!("state {dominant}")),
                outputs: model.output_names.clone(),
                residual: smin / smax,
            }
        })
        .collect()
}

/// The modes of `model` its outputs do not see (PBH test, module docs), ascending by frequency.
pub fn unobservable_modes(model: &LinearModel) -> Vec<UnobservableMode> {
    pbh(model)
        .into_iter()
        .filter(|m| m.residual.is_nan() || m.residual < PBH_TOLERANCE)
        .collect()
}

/// `Ok` when every mode of `model` is observable from its outputs.
///
/// # Errors
/// [`ObserverError::Unobservable`] naming the first (slowest) unobservable mode: "mode 3
/// (5.867 Hz, …, mostly delta21) is not observable from these sensors [theta1, theta2]".
pub fn check_observable(model: &LinearModel) -> Result<(), ObserverError> {
    match unobservable_modes(model).into_iter().next() {
        None => Ok(()),
        Some(m) => Err(ObserverError::Unobservable(m)),
    }
}

fn symmetric(name: &str, m: &DMatrix<f64>, size: usize) -> Result<(), ObserverError> {
    if m.shape() != (size, size) {
        return Err(design_err(format!(
            "{name} must be {size} × {size}, got {:?}",
            m.shape()
        )));
    }
    if !m.iter().all(|v| v.is_finite()) {
        return Err(design_err(format!("{name} must be finite")));
    }
    if (m - m.transpose()).amax() > 1e-12 * m.amax() {
        return Err(design_err(format!("{name} must be symmetric")));
    }
    Ok(())
}

/// The steady-state Kalman predictor of a discrete `model` for process noise covariance `w`
/// (X × X, symmetric ≥ 0, on the state: `x⁺ = A x + B u + w`) and measurement noise covariance
/// `v` (Y × Y, symmetric > 0), by the dual DARE (module docs).
///
/// # Errors
/// A continuous model; sizes; `w` not positive semidefinite or `v` not positive definite; an
/// unobservable mode ([`check_observable`]); no Riccati solution; an unstable `A − LC`.
pub fn kalman(
    model: &LinearModel,
    w: &DMatrix<f64>,
    v: &DMatrix<f64>,
) -> Result<ObserverDesign, ObserverError> {
    let dt = model.dt.ok_or_else(|| {
        design_err("the model is continuous: discretize it at the control period first")
    })?;
    let (n, p) = (model.a.nrows(), model.c.nrows());
    symmetric("the process noise W", w, n)?;
    symmetric("the measurement noise V", v, p)?;
    let lowest = SymmetricEigen::new(w.clone()).eigenvalues.min();
    if lowest < -1e-12 * w.amax().max(f64::MIN_POSITIVE) {
        return Err(design_err(format!(
            "the process noise W must be positive semidefinite (eigenvalue {lowest:.3e})"
        )));
    }
    check_observable(model)?;
    let dual = dlqr(&model.a.transpose(), &model.c.transpose(), w, v).map_err(design_err)?;
    let gain = dual.gain.transpose();
    finish(model, dt, gain, dual.riccati, dual.relative_residual)
}

/// The design of `gain` on `model`: error poles, stability, operating point.
fn finish(
    model: &LinearModel,
    dt: f64,
    gain: DMatrix<f64>,
    covariance: DMatrix<f64>,
    relative_residual: f64,
) -> Result<ObserverDesign, ObserverError> {
    let n = model.a.nrows();
    let error = &model.a - &gain * &model.c;
    let error_poles: Vec<Complex<f64>> = error.complex_eigenvalues().iter().copied().collect();
    let spectral_radius = error_poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if spectral_radius.is_nan() || spectral_radius >= 1.0 {
        return Err(design_err(format!(
            "A − LC is not stable: spectral radius {spectral_radius}"
        )));
    }
    let op = &model.operating_point;
    let bias = torque_bias_states(model);
    // (q*, q̇*) and the torque biases' zero.
    let x_op = DVector::from_iterator(
        2 * op.q.len() + bias,
        op.q.iter()
            .chain(&op.qd)
            .copied()
            .chain(std::iter::repeat_n(0.0, bias)),
    );
    let u_op = DVector::from_column_slice(&op.u);
    if x_op.len() != n || u_op.len() != model.b.ncols() {
        return Err(design_err(format!(
            "the operating point ({} states, {} inputs) does not fit the model ({n} states, {} \
             inputs): a closed-loop model carries law states; design on the plant",
            x_op.len(),
            u_op.len(),
            model.b.ncols()
        )));
    }
    let y_op = &model.c * &x_op + &model.d * &u_op;
    Ok(ObserverDesign {
        a: model.a.clone(),
        b: model.b.clone(),
        c: model.c.clone(),
        d: model.d.clone(),
        gain,
        covariance,
        error_poles,
        spectral_radius,
        relative_residual,
        dt,
        x_op,
        u_op,
        y_op,
        state_names: model.state_names.clone(),
        output_names: model.output_names.clone(),
    })
}

/// The name of torque-bias state i (1-based) of a [`with_torque_bias`] model.
pub const TORQUE_BIAS_STATE: &str = "torque_bias";

/// How many torque-bias states `model` carries (its states named `torque_bias…`).
pub fn torque_bias_states(model: &LinearModel) -> usize {
    model
        .state_names
        .iter()
        .filter(|s| s.starts_with(TORQUE_BIAS_STATE))
        .count()
}

/// The discrete `model` with one constant disturbance per input added to that input (module
/// docs): `[[A, B], [0, I]]`, `[B; 0]`, `[C, D]`, the same D; states `torque_bias1 …` last.
///
/// # Errors
/// A continuous model, or one that already carries torque-bias states.
pub fn with_torque_bias(model: &LinearModel) -> Result<LinearModel, ObserverError> {
    if model.dt.is_none() {
        return Err(design_err(
            "the model is continuous: discretize it at the control period first",
        ));
    }
    if torque_bias_states(model) > 0 {
        return Err(design_err("the model already carries torque-bias states"));
    }
    let (n, u, p) = (model.a.nrows(), model.b.ncols(), model.c.nrows());
    let mut a = DMatrix::identity(n + u, n + u);
    a.view_mut((0, 0), (n, n)).copy_from(&model.a);
    a.view_mut((0, n), (n, u)).copy_from(&model.b);
    let mut b = DMatrix::zeros(n + u, u);
    b.view_mut((0, 0), (n, u)).copy_from(&model.b);
    let mut c = DMatrix::zeros(p, n + u);
    c.view_mut((0, 0), (p, n)).copy_from(&model.c);
    // y = C x + D (u + d): a reading with feedthrough sees the bias as it sees the command.
    c.view_mut((0, n), (p, u)).copy_from(&model.d);
    let mut state_names = model.state_names.clone();
    state_names.extend((1..=u).map(|i| format!("{TORQUE_BIAS_STATE}{i}")));
    Ok(LinearModel {
        a,
        b,
        c,
        state_names,
        ..model.clone()
    })
}

/// The Luenberger (pole-placement) predictor of a discrete `model`: the gain L for which the
/// error dynamics `A − LC` have the eigenvalues `poles` (z-plane, conjugate pairs complete),
/// by the dual placement (module docs).
///
/// # Errors
/// A continuous model; the count of `poles` not the state count; an unobservable mode
/// ([`check_observable`], named); the placement's own (a pole of A asked for, a miss).
pub fn luenberger(
    model: &LinearModel,
    poles: &[Complex<f64>],
) -> Result<ObserverDesign, ObserverError> {
    let dt = model.dt.ok_or_else(|| {
        design_err("the model is continuous: discretize it at the control period first")
    })?;
    let n = model.a.nrows();
    if poles.len() != n {
        return Err(design_err(format!(
            "{} poles for the {n} states of the model",
            poles.len()
        )));
    }
    if let Some(z) = poles.iter().find(|z| z.norm().is_nan() || z.norm() >= 1.0) {
        return Err(design_err(format!(
            "the pole {:.6}{:+.6}i is not inside the unit circle: the error would not decay",
            z.re, z.im
        )));
    }
    check_observable(model)?;
    let dual = placement::place(&model.a.transpose(), &model.c.transpose(), poles)
        .map_err(|e| design_err(format!("pole placement: {e}")))?;
    finish(
        model,
        dt,
        dual.gain.transpose(),
        DMatrix::zeros(0, 0),
        dual.miss,
    )
}

fn fixed<T: RealField + Copy, const R: usize, const C: usize>(
    name: &str,
    m: &DMatrix<f64>,
) -> Result<SMatrix<T, R, C>, ObserverError> {
    if m.shape() != (R, C) {
        return Err(design_err(format!(
            "{name} is {:?}, the runtime observer wants ({R}, {C})",
            m.shape()
        )));
    }
    Ok(SMatrix::from_fn(|i, j| {
        flex_dyn::nalgebra::convert::<f64, T>(m[(i, j)])
    }))
}

fn fixed_vector<T: RealField + Copy, const R: usize>(
    name: &str,
    v: &DVector<f64>,
) -> Result<SVector<T, R>, ObserverError> {
    let m = DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    fixed::<T, R, 1>(name, &m)
}

impl ObserverDesign {
    /// The error dynamics `A − LC` (e⁺ = (A − LC) e without noise).
    pub fn error_dynamics(&self) -> DMatrix<f64> {
        &self.a - &self.gain * &self.c
    }

    /// The start-up estimator: the matrix R (X × Y) for which `x̂₀ = x* + R (y₀ − y*)` is the
    /// state at rest (q̇ = 0) that best explains a first reading `y₀` — least squares over
    /// the coordinates, and the smallest deviation from q* along the directions the readings do
    /// not fix (the pseudo-inverse of C's coordinate columns). An arm switched on at rest
    /// starts its observer there instead of at the operating point: two encoders and two
    /// gauges per link fix every coordinate of the two-link arm, so the estimate starts right.
    /// Host or setup work (an SVD); the firmware holds R as constants.
    ///
    /// # Errors
    /// The pseudo-inverse failing (non-finite C).
    pub fn rest_estimator(&self) -> Result<DMatrix<f64>, ObserverError> {
        let (n, p) = (self.a.nrows(), self.c.nrows());
        let bias = self
            .state_names
            .iter()
            .filter(|s| s.starts_with(TORQUE_BIAS_STATE))
            .count();
        // The torque biases start at 0 (rows left zero).
        let coords = (n - bias.min(n)) / 2;
        let cq = self.c.columns(0, coords).into_owned();
        let pinv = cq
            .pseudo_inverse(1e-12 * self.c.amax().max(f64::MIN_POSITIVE))
            .map_err(|e| design_err(format!("the start-up estimator: {e}")))?;
        let mut r = DMatrix::zeros(n, p);
        r.view_mut((0, 0), (coords, p)).copy_from(&pinv);
        Ok(r)
    }

    /// The design as the runtime observer's plain numbers, in `T` (f64 on the desktop, f32 on
    /// a microcontroller), `X` states, `U` inputs, `Y` outputs.
    ///
    /// # Errors
    /// The matrix whose size is not the one asked for.
    pub fn gains<T: RealField + Copy, const X: usize, const U: usize, const Y: usize>(
        &self,
    ) -> Result<ObserverGains<T, X, U, Y>, ObserverError> {
        Ok(ObserverGains {
            a: fixed("A", &self.a)?,
            b: fixed("B", &self.b)?,
            c: fixed("C", &self.c)?,
            d: fixed("D", &self.d)?,
            l: fixed("L", &self.gain)?,
            x_op: fixed_vector("x*", &self.x_op)?,
            u_op: fixed_vector("u*", &self.u_op)?,
            y_op: fixed_vector("y*", &self.y_op)?,
        })
    }

    /// The runtime observer of [`gains`](Self::gains), starting at the operating point.
    ///
    /// # Errors
    /// As [`gains`](Self::gains); a non-finite number.
    pub fn observer<T: RealField + Copy, const X: usize, const U: usize, const Y: usize>(
        &self,
    ) -> Result<LinearObserver<T, X, U, Y>, ObserverError> {
        LinearObserver::new(self.gains()?).map_err(|e| design_err(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{ModelKind, OperatingPoint};

    /// Two undamped oscillators (2 Hz, 5 Hz) held at 1 ms; the output reads `which` of them.
    fn two_oscillators(which: &[usize]) -> LinearModel {
        let tau = 2.0 * std::f64::consts::PI;
        let (w1, w2) = (tau * 2.0, tau * 5.0);
        let mut a = DMatrix::zeros(4, 4);
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        a[(2, 0)] = -w1 * w1;
        a[(3, 1)] = -w2 * w2;
        a[(2, 2)] = -0.1;
        a[(3, 3)] = -0.2;
        let b = DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 1.0, 1.0]);
        let mut c = DMatrix::zeros(which.len(), 4);
        for (r, &k) in which.iter().enumerate() {
            c[(r, k)] = 1.0;
        }
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        LinearModel {
            kind: ModelKind::Plant,
            a,
            b,
            c,
            d: DMatrix::zeros(which.len(), 1),
            dt: None,
            state_names: names(&["x1", "x2", "x1_rate", "x2_rate"]),
            input_names: names(&["force"]),
            output_names: which.iter().map(|k| format!("x{}", k + 1)).collect(),
            coordinate_names: names(&["x1", "x2"]),
            operating_point: OperatingPoint {
                q: vec![0.1, 0.2],
                qd: vec![0.0, 0.0],
                u: vec![0.0],
                law_state: vec![],
                time_s: 0.0,
                residual: 0.0,
            },
        }
        .discretize(1e-3)
        .unwrap()
    }

    #[test]
    fn the_unseen_oscillator_is_named() {
        let m = two_oscillators(&[0]);
        let e = check_observable(&m).unwrap_err();
        let ObserverError::Unobservable(u) = &e else {
            panic!("{e}")
        };
        assert_eq!(u.mode, 2);
        assert!((u.frequency_hz - 5.0).abs() < 0.01, "{e}");
        assert!(u.dominant_state.starts_with("x2"), "{e}");
        assert!(e.to_string().starts_with("mode 2 (5.000 Hz"), "{e}");
        assert!(kalman(&m, &DMatrix::identity(4, 4), &DMatrix::identity(1, 1)).is_err());
        // Both read: observable, and the Kalman predictor's error dynamics are stable.
        let m = two_oscillators(&[0, 1]);
        check_observable(&m).unwrap();
        let d = kalman(
            &m,
            &(DMatrix::identity(4, 4) * 1e-6),
            &(DMatrix::identity(2, 2) * 1e-4),
        )
        .unwrap();
        assert!(d.spectral_radius < 1.0);
        // The gain is the filter Riccati equation's: L = A P Cᵀ (C P Cᵀ + V)⁻¹.
        let v = DMatrix::identity(2, 2) * 1e-4;
        let s = &d.c * &d.covariance * d.c.transpose() + &v;
        let l = &d.a * &d.covariance * d.c.transpose() * s.clone().try_inverse().unwrap();
        assert!(
            (&l - &d.gain).amax() < 1e-9 * d.gain.amax(),
            "{l} vs {}",
            d.gain
        );
        let p = &d.covariance;
        let riccati = &d.a * p * d.a.transpose()
            - &d.a * p * d.c.transpose() * s.try_inverse().unwrap() * &d.c * p * d.a.transpose()
            + DMatrix::identity(4, 4) * 1e-6
            - p;
        assert!(riccati.amax() < 1e-9 * p.amax(), "{}", riccati.amax());
        assert_eq!(d.y_op.as_slice(), &[0.1, 0.2]);
        // Wrong sizes are named.
        let e = d.gains::<f64, 4, 1, 1>().unwrap_err();
        assert!(e.to_string().contains("C is (2, 4)"), "{e}");
        d.observer::<f32, 4, 1, 2>().unwrap();
    }
}
