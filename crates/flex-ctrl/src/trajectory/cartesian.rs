//! Point-to-point straight-line paths with a quintic time law.

use super::{Polynomial, Sample, Trajectory, MAX_DERIVATIVE_ORDER};
use crate::validate;
use flex_dyn::ParamError;
use nalgebra::{RealField, SVector, Vector1};

/// A straight segment from `start_point_m` to `end_point_m` in `D` Cartesian coordinates,
/// travelled rest to rest with a quintic time law `σ(t)` from 0 to 1 over
/// `[start_time_s, end_time_s]`: `p(t) = p₀ + (p₁ − p₀) σ(t)`, `p⁽ᵏ⁾ = (p₁ − p₀) σ⁽ᵏ⁾`.
///
/// The quintic is seed 002 eq. 24 rest to rest (`σ = 10u³ − 15u⁴ + 6u⁵`, `u = (t − t₀)/T`), so
/// the path starts and ends with zero velocity and acceleration, and the peak speed along the
/// path, at mid-time, is `15/8 · |p₁ − p₀| / T`. Outside the interval the point rests at the
/// ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine<T: RealField + Copy, const D: usize> {
    start_point_m: SVector<T, D>,
    displacement_m: SVector<T, D>,
    time_law: Polynomial<T, 1>,
}

/// A straight line in the x-y plane of a planar arm (`D = 2`).
pub type PlanarLine<T> = StraightLine<T, 2>;

impl<T: RealField + Copy, const D: usize> StraightLine<T, D> {
    /// The segment from `start_point_m` to `end_point_m` over `[start_time_s, end_time_s]`.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field if a time or coordinate (`index` = axis) is not finite
    /// or `end_time_s <= start_time_s`.
    pub fn new(
        start_time_s: T,
        end_time_s: T,
        start_point_m: SVector<T, D>,
        end_point_m: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        validate::time_interval(start_time_s, end_time_s)?;
        validate::finite_axes("start_point_m", &start_point_m)?;
        validate::finite_axes("end_point_m", &end_point_m)?;
        let displacement_m = end_point_m - start_point_m;
        validate::finite_axes("end_point_m", &displacement_m)?;
        let time_law = Polynomial::quintic_rest_to_rest(
            start_time_s,
            end_time_s,
            Vector1::zeros(),
            Vector1::repeat(T::one()),
        )?;
        Ok(Self {
            start_point_m,
            displacement_m,
            time_law,
        })
    }

    /// The path parameter `σ(t) ∈ [0, 1]` and its derivatives (the time law).
    pub fn path_parameter(&self, t_s: T) -> Sample<T, 1> {
        self.time_law.sample(t_s)
    }
    /// Start point `p₀` (m).
    pub fn start_point_m(&self) -> &SVector<T, D> {
        &self.start_point_m
    }
    /// End point `p₁ = p₀ + Δp` (m).
    pub fn end_point_m(&self) -> SVector<T, D> {
        self.start_point_m + self.displacement_m
    }
    /// Length of the segment `|p₁ − p₀|` (m).
    pub fn length_m(&self) -> T {
        self.displacement_m.norm()
    }
    /// The time law's interval start (s).
    pub fn start_time_s(&self) -> T {
        self.time_law.start_time_s()
    }
    /// The time law's interval end (s).
    pub fn end_time_s(&self) -> T {
        self.time_law.end_time_s()
    }
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for StraightLine<T, D> {
    fn sample(&self, t_s: T) -> Sample<T, D> {
        let sigma = self.time_law.sample(t_s);
        let mut derivatives = [SVector::zeros(); MAX_DERIVATIVE_ORDER + 1];
        for (d, s) in derivatives.iter_mut().zip(sigma.derivatives.iter()) {
            *d = self.displacement_m * s[0];
        }
        derivatives[0] += self.start_point_m;
        Sample { derivatives }
    }
}
