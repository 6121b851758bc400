//! Sinusoidal reference per axis (seed 004 §6.1: `q_d = 2 sin 8t`, and a 20 rad/s test).

use super::{Sample, Trajectory, MAX_DERIVATIVE_ORDER};
use crate::validate;
use flex_dyn::{fixed_cost, ParamError};
use nalgebra::{RealField, SVector};

/// `y_i(t) = offset_i + amplitude_i · sin(ω_i t + phase_i)` on each axis `i`, for all `t`.
///
/// The k-th derivative is `amplitude_i · ω_iᵏ · sin(ω_i t + phase_i + k π/2)`; one `sin_cos`
/// per axis serves all six orders. Seed 004 §6.1 tracks `q_d = 2 sin 8t` (Fig. 3–7) and a
/// 20 rad/s sinusoid (Fig. 8) with the single-link elastic-joint arm.
///
/// In `f32` the phase `ω t` loses absolute precision as `t` grows (about `ω t · 6e-8` rad);
/// firmware running for hours should wrap its clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid<T: RealField + Copy, const D: usize> {
    offset: SVector<T, D>,
    amplitude: SVector<T, D>,
    angular_frequency_rad_s: SVector<T, D>,
    phase_rad: SVector<T, D>,
}

impl<T: RealField + Copy, const D: usize> Sinusoid<T, D> {
    /// A sinusoid per axis.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field (`index` = axis) if an entry is not finite or an
    /// `angular_frequency_rad_s` entry is negative (flip the amplitude or phase instead, so each
    /// signal has one representation). Amplitudes may have either sign; zero frequency gives a
    /// constant.
    pub fn new(
        offset: SVector<T, D>,
        amplitude: SVector<T, D>,
        angular_frequency_rad_s: SVector<T, D>,
        phase_rad: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        validate::finite_axes("offset", &offset)?;
        validate::finite_axes("amplitude", &amplitude)?;
        validate::non_negative_axes("angular_frequency_rad_s", &angular_frequency_rad_s)?;
        validate::finite_axes("phase_rad", &phase_rad)?;
        Ok(Self {
            offset,
            amplitude,
            angular_frequency_rad_s,
            phase_rad,
        })
    }

    /// The same `amplitude · sin(ω t)` on every axis, zero offset and phase — seed 004 §6.1's
    /// `q_d = 2 sin 8t` is `Sinusoid::<f64, 1>::zero_phase(2.0, 8.0)`.
    ///
    /// # Errors
    /// As [`Sinusoid::new`].
    pub fn zero_phase(amplitude: T, angular_frequency_rad_s: T) -> Result<Self, ParamError> {
        Self::new(
            SVector::zeros(),
            SVector::repeat(amplitude),
            SVector::repeat(angular_frequency_rad_s),
            SVector::zeros(),
        )
    }

    /// Offset per axis.
    pub fn offset(&self) -> &SVector<T, D> {
        &self.offset
    }
    /// Amplitude per axis.
    pub fn amplitude(&self) -> &SVector<T, D> {
        &self.amplitude
    }
    /// Angular frequency per axis (rad/s).
    pub fn angular_frequency_rad_s(&self) -> &SVector<T, D> {
        &self.angular_frequency_rad_s
    }
    /// Phase per axis (rad).
    pub fn phase_rad(&self) -> &SVector<T, D> {
        &self.phase_rad
    }
}

impl<T: RealField + Copy, const D: usize> Sinusoid<T, D> {
    /// Axis `i` of `sample` from `sin`, `cos` of its phase `ω t + φ`.
    fn fill_axis(&self, sample: &mut Sample<T, D>, i: usize, sin: T, cos: T) {
        let w = self.angular_frequency_rad_s[i];
        // d/dt cycles sin → cos → −sin → −cos, each step gaining a factor ω.
        let cycle = [sin, cos, -sin, -cos];
        let mut scale = self.amplitude[i];
        for (k, d) in sample.derivatives.iter_mut().enumerate() {
            d[i] = scale * cycle[k % 4];
            scale *= w;
        }
        sample.derivatives[0][i] += self.offset[i];
    }
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for Sinusoid<T, D> {
    fn sample(&self, t_s: T) -> Sample<T, D> {
        let mut sample = Sample {
            derivatives: [SVector::zeros(); MAX_DERIVATIVE_ORDER + 1],
        };
        for i in 0..D {
            let w = self.angular_frequency_rad_s[i];
            let (sin, cos) = fixed_cost::sin_cos(w * t_s + self.phase_rad[i]);
            self.fill_axis(&mut sample, i, sin, cos);
        }
        sample
    }

    /// Two `sin_cos` per axis instead of three: the phases at `t ± h` by the angle-addition
    /// identities `sin(x ± ωh) = sin x cos ωh ± cos x sin ωh`, `cos(x ± ωh) = cos x cos ωh ∓
    /// sin x sin ωh` (exact up to rounding).
    fn sample_stencil(&self, t_s: T, h_s: T) -> [Sample<T, D>; 3] {
        let zero = Sample {
            derivatives: [SVector::zeros(); MAX_DERIVATIVE_ORDER + 1],
        };
        let mut out = [zero; 3];
        for i in 0..D {
            let w = self.angular_frequency_rad_s[i];
            let (s, c) = fixed_cost::sin_cos(w * t_s + self.phase_rad[i]);
            let (sh, ch) = fixed_cost::sin_cos(w * h_s);
            let [behind, now, ahead] = &mut out;
            self.fill_axis(behind, i, s * ch - c * sh, c * ch + s * sh);
            self.fill_axis(now, i, s, c);
            self.fill_axis(ahead, i, s * ch + c * sh, c * ch - s * sh);
        }
        out
    }
}
