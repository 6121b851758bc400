//! Two-exponential joint reference of Taghirad–Khosravi (seed 004 eq. 88).

use super::{constant, Sample, Trajectory, MAX_DERIVATIVE_ORDER};
use crate::validate;
use flex_dyn::ParamError;
use nalgebra::{RealField, SVector};

/// `y(t) = c₀ + c₁ e^{−(t−t₀)/τ₁} + c₂ e^{−(t−t₀)/τ₂}` per axis for `t ≥ t₀`; for `t < t₀` it
/// rests at `y(t₀)` with zero derivatives.
///
/// Seed 004 eq. 88 drives both joints of the two-link elastic-joint arm with
/// `θᵢ = 1.57 + 7.8539 e^{−t} − 9.428 e^{−t/1.2}`, "from the zero state" to `π/2`
/// ([`ExponentialReference::taghirad_khosravi_two_link`]). Those are rounded values of the exact rest-to-rest
/// curve `π/2 · (1 + 5 e^{−t} − 6 e^{−t/1.2})` ([`ExponentialReference::rest_to_rest`]); as
/// printed, `θ(0) = −4.1 mrad` and `θ̇(0) = +2.8 mrad/s`.
///
/// The k-th derivative is `Σⱼ cⱼ (−1/τⱼ)ᵏ e^{−(t−t₀)/τⱼ}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialReference<T: RealField + Copy, const D: usize> {
    start_time_s: T,
    final_value: SVector<T, D>,
    weights: [SVector<T, D>; 2],
    time_constants_s: [T; 2],
}

impl<T: RealField + Copy, const D: usize> ExponentialReference<T, D> {
    /// The general form `final_value + weight_1 e^{−(t−t₀)/τ₁} + weight_2 e^{−(t−t₀)/τ₂}`.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field if `start_time_s` or an entry (`index` = axis) is not
    /// finite, or a time constant is not finite and > 0.
    pub fn new(
        start_time_s: T,
        final_value: SVector<T, D>,
        weight_1: SVector<T, D>,
        time_constant_1_s: T,
        weight_2: SVector<T, D>,
        time_constant_2_s: T,
    ) -> Result<Self, ParamError> {
        validate::finite("start_time_s", start_time_s)?;
        validate::finite_axes("final_value", &final_value)?;
        validate::finite_axes("weight_1", &weight_1)?;
        validate::positive("time_constant_1_s", time_constant_1_s)?;
        validate::finite_axes("weight_2", &weight_2)?;
        validate::positive("time_constant_2_s", time_constant_2_s)?;
        Ok(Self {
            start_time_s,
            final_value,
            weights: [weight_1, weight_2],
            time_constants_s: [time_constant_1_s, time_constant_2_s],
        })
    }

    /// From rest at `start_position` (zero velocity at `t₀`) towards `end_position`:
    /// `y = y_f + (y_f − y₀)(τ₁ e^{−s/τ₁} − τ₂ e^{−s/τ₂}) / (τ₂ − τ₁)`, `s = t − t₀`.
    ///
    /// The weights solve `y(t₀) = y₀`, `ẏ(t₀) = 0`; the acceleration at `t₀` is
    /// `(y_f − y₀)/(τ₁τ₂)` (a step, as in the paper). With `y₀ = 0`, `y_f = π/2`, `τ₁ = 1 s`,
    /// `τ₂ = 1.2 s` this is the exact curve behind seed 004 eq. 88.
    ///
    /// # Errors
    /// As [`ExponentialReference::new`], and `time_constant_2_s` if it equals
    /// `time_constant_1_s` (the weights are then undefined) or is so close that they overflow.
    pub fn rest_to_rest(
        start_time_s: T,
        start_position: SVector<T, D>,
        end_position: SVector<T, D>,
        time_constant_1_s: T,
        time_constant_2_s: T,
    ) -> Result<Self, ParamError> {
        validate::finite("start_time_s", start_time_s)?;
        validate::finite_axes("start_position", &start_position)?;
        validate::finite_axes("end_position", &end_position)?;
        let tau1 = validate::positive("time_constant_1_s", time_constant_1_s)?;
        let tau2 = validate::positive("time_constant_2_s", time_constant_2_s)?;
        let gap = tau2 - tau1;
        let (w1, w2) = (tau1 / gap, -tau2 / gap);
        if !(w1.is_finite() && w2.is_finite()) {
            return Err(validate::error(
                "time_constant_2_s",
                None,
                "must differ from time_constant_1_s",
                tau2,
            ));
        }
        let h = end_position - start_position;
        Self::new(start_time_s, end_position, h * w1, tau1, h * w2, tau2)
    }

    /// Seed 004 eq. 88 exactly as printed, on every axis:
    /// `1.57 + 7.8539 e^{−t} − 9.428 e^{−t/1.2}`, starting at `t = 0`.
    pub fn taghirad_khosravi_two_link() -> Self {
        Self {
            start_time_s: T::zero(),
            final_value: SVector::repeat(constant(1.57)),
            weights: [
                SVector::repeat(constant(7.8539)),
                SVector::repeat(constant(-9.428)),
            ],
            time_constants_s: [T::one(), constant(1.2)],
        }
    }

    /// Start time `t₀` (s).
    pub fn start_time_s(&self) -> T {
        self.start_time_s
    }
    /// Limit `c₀` as `t → ∞`.
    pub fn final_value(&self) -> &SVector<T, D> {
        &self.final_value
    }
    /// Weights `[c₁, c₂]`.
    pub fn weights(&self) -> &[SVector<T, D>; 2] {
        &self.weights
    }
    /// Time constants `[τ₁, τ₂]` (s).
    pub fn time_constants_s(&self) -> [T; 2] {
        self.time_constants_s
    }
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for ExponentialReference<T, D> {
    /// Branch-free like [`Polynomial`](super::Polynomial)'s: before `t₀` the curve is evaluated
    /// at `t₀` and its derivatives are replaced by zero by index, so every `t` takes the same
    /// path (the two `exp` calls are the platform's `exp`, whose cost may vary slightly with
    /// the argument).
    fn sample(&self, t_s: T) -> Sample<T, D> {
        // Before t₀ the curve at t₀: the local time and the derivatives chosen by an index, a
        // load rather than a jump (see `Polynomial::sample`).
        let before_start = usize::from(t_s < self.start_time_s);
        let s = [t_s - self.start_time_s, T::zero()][before_start];
        let mut derivatives = [SVector::zeros(); MAX_DERIVATIVE_ORDER + 1];
        derivatives[0] = self.final_value;
        for (weight, &tau) in self.weights.iter().zip(self.time_constants_s.iter()) {
            let rate = -T::one() / tau;
            let mut term = *weight * (rate * s).exp();
            for d in derivatives.iter_mut() {
                *d += term;
                term *= rate;
            }
        }
        // At rest before t₀: the position at t₀, every derivative +0.
        for d in derivatives.iter_mut().skip(1) {
            *d = [*d, SVector::zeros()][before_start];
        }
        Sample { derivatives }
    }
}
