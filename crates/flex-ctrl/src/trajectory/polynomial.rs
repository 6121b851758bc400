//! Cubic and quintic polynomials from boundary conditions (seed 002 eq. 22–24).

use super::{constant, Sample, Trajectory, MAX_DERIVATIVE_ORDER};
use crate::validate;
use flex_dyn::ParamError;
use nalgebra::{RealField, SVector};

/// Position, velocity and acceleration at one end of a [`Polynomial::quintic`], per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Endpoint<T: RealField + Copy, const D: usize> {
    /// Position (rad or m).
    pub position: SVector<T, D>,
    /// Velocity (per s).
    pub velocity: SVector<T, D>,
    /// Acceleration (per s²).
    pub acceleration: SVector<T, D>,
}

impl<T: RealField + Copy, const D: usize> Endpoint<T, D> {
    /// At rest at `position`: zero velocity and acceleration (seed 002 eq. 42).
    pub fn at_rest(position: SVector<T, D>) -> Self {
        Self {
            position,
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }
}

/// `j! / (j − k)!`: the factor the k-th derivative puts on the coefficient of `s^j`.
const FALLING_FACTORIAL: [[f64; 6]; 6] = [
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
    [0.0, 0.0, 2.0, 6.0, 12.0, 20.0],
    [0.0, 0.0, 0.0, 6.0, 24.0, 60.0],
    [0.0, 0.0, 0.0, 0.0, 24.0, 120.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 120.0],
];

/// A polynomial of degree ≤ 5 per axis on `[start_time_s, end_time_s]`, held at its end values
/// with all derivatives zero outside that interval.
///
/// `y(t) = Σₖ aₖ (t − t₀)ᵏ`, seed 002 eq. 22 shifted to start at `t₀`. Outside the interval the
/// reference rests at the start or end position, the "exosystem reset" of seed 002 §5: if the
/// boundary velocity or acceleration is not zero, those derivatives jump to zero there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polynomial<T: RealField + Copy, const D: usize> {
    start_time_s: T,
    end_time_s: T,
    /// `a₀ … a₅` in local time `s = t − t₀`.
    coefficients: [SVector<T, D>; 6],
    end_position: SVector<T, D>,
}

impl<T: RealField + Copy, const D: usize> Polynomial<T, D> {
    /// The cubic through `start_position`, `start_velocity` at `start_time_s` and
    /// `end_position`, `end_velocity` at `end_time_s`.
    ///
    /// With `s = t − t₀`, `T = t_f − t₀`, `h = y_f − y₀`: `a₀ = y₀`, `a₁ = y'₀`,
    /// `a₂ = (3h − (2y'₀ + y'_f) T) / T²`, `a₃ = (−2h + (y'₀ + y'_f) T) / T³` — the cubic of
    /// seed 002 §5 (Fig. 9–10, rest to rest). Rest to rest its peak velocity is `3/2 · h/T`.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field if a time is not finite, `end_time_s <= start_time_s`,
    /// an entry is not finite (`index` = axis), or the interval is so short that the
    /// coefficients overflow (`end_time_s`).
    pub fn cubic(
        start_time_s: T,
        end_time_s: T,
        start_position: SVector<T, D>,
        start_velocity: SVector<T, D>,
        end_position: SVector<T, D>,
        end_velocity: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        let duration = validate::time_interval(start_time_s, end_time_s)?;
        validate::finite_axes("start_position", &start_position)?;
        validate::finite_axes("start_velocity", &start_velocity)?;
        validate::finite_axes("end_position", &end_position)?;
        validate::finite_axes("end_velocity", &end_velocity)?;
        let (two, three) = (constant::<T>(2.0), constant::<T>(3.0));
        let h = end_position - start_position;
        let t2 = duration * duration;
        let coefficients = [
            start_position,
            start_velocity,
            (h * three - (start_velocity * two + end_velocity) * duration) / t2,
            ((start_velocity + end_velocity) * duration - h * two) / (t2 * duration),
            SVector::zeros(),
            SVector::zeros(),
        ];
        Self::checked(start_time_s, end_time_s, coefficients, end_position)
    }

    /// Rest-to-rest cubic from `start_position` to `end_position` (zero end velocities).
    ///
    /// # Errors
    /// As [`Polynomial::cubic`].
    pub fn cubic_rest_to_rest(
        start_time_s: T,
        end_time_s: T,
        start_position: SVector<T, D>,
        end_position: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        let zero = SVector::zeros();
        Self::cubic(
            start_time_s,
            end_time_s,
            start_position,
            zero,
            end_position,
            zero,
        )
    }

    /// The quintic meeting position, velocity and acceleration at both ends (seed 002 eq. 23).
    ///
    /// With `s = t − t₀`, `T = t_f − t₀`, `h = y_f − y₀` (seed 002 eq. 24, corrected):
    ///
    /// ```text
    /// a₅ = [12 h −  6 T (y'_f + y'₀)        + T² (y''_f − y''₀)] / (2T⁵)
    /// a₄ = [−30 h + 2 T (7 y'_f + 8 y'₀)    + T² (3 y''₀ − 2 y''_f)] / (2T⁴)
    /// a₃ = [20 h −  4 T (2 y'_f + 3 y'₀)    + T² (y''_f − 3 y''₀)] / (2T³)
    /// a₂ = y''₀ / 2,   a₁ = y'₀,   a₀ = y₀
    /// ```
    ///
    /// The paper prints `a₂ = y''₀` and `−T³(3y''_f − 2y''₀)` in the `a₄` row; both misprints
    /// vanish for the rest-to-rest motion it simulates (eq. 42), so its figures are unaffected.
    /// Rest to rest the peak velocity is `15/8 · h/T` and the peak acceleration `10/√3 · h/T²`.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field (`start_position`, `end_acceleration`, …, `index` =
    /// axis) as for [`Polynomial::cubic`].
    pub fn quintic(
        start_time_s: T,
        end_time_s: T,
        start: &Endpoint<T, D>,
        end: &Endpoint<T, D>,
    ) -> Result<Self, ParamError> {
        let duration = validate::time_interval(start_time_s, end_time_s)?;
        validate::finite_axes("start_position", &start.position)?;
        validate::finite_axes("start_velocity", &start.velocity)?;
        validate::finite_axes("start_acceleration", &start.acceleration)?;
        validate::finite_axes("end_position", &end.position)?;
        validate::finite_axes("end_velocity", &end.velocity)?;
        validate::finite_axes("end_acceleration", &end.acceleration)?;
        let c = constant::<T>;
        let (v0, vf, a0, af) = (
            start.velocity,
            end.velocity,
            start.acceleration,
            end.acceleration,
        );
        let h = end.position - start.position;
        let t1 = duration;
        let t2 = t1 * t1;
        let t3 = t2 * t1;
        let coefficients = [
            start.position,
            v0,
            a0 * c(0.5),
            (h * c(20.0) - (vf * c(8.0) + v0 * c(12.0)) * t1 + (af - a0 * c(3.0)) * t2)
                / (c(2.0) * t3),
            (h * c(-30.0) + (vf * c(14.0) + v0 * c(16.0)) * t1 + (a0 * c(3.0) - af * c(2.0)) * t2)
                / (c(2.0) * t3 * t1),
            (h * c(12.0) - (vf + v0) * (c(6.0) * t1) + (af - a0) * t2) / (c(2.0) * t3 * t2),
        ];
        Self::checked(start_time_s, end_time_s, coefficients, end.position)
    }

    /// Rest-to-rest quintic from `start_position` to `end_position` (seed 002 eq. 42:
    /// 0 → 90° in 1 s). `a₃ = 10h/T³`, `a₄ = −15h/T⁴`, `a₅ = 6h/T⁵`.
    ///
    /// # Errors
    /// As [`Polynomial::quintic`].
    pub fn quintic_rest_to_rest(
        start_time_s: T,
        end_time_s: T,
        start_position: SVector<T, D>,
        end_position: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        Self::quintic(
            start_time_s,
            end_time_s,
            &Endpoint::at_rest(start_position),
            &Endpoint::at_rest(end_position),
        )
    }

    fn checked(
        start_time_s: T,
        end_time_s: T,
        coefficients: [SVector<T, D>; 6],
        end_position: SVector<T, D>,
    ) -> Result<Self, ParamError> {
        // A tiny duration makes 1/T⁵ overflow: report it against the time that caused it.
        if coefficients
            .iter()
            .any(|a| a.iter().any(|x| !x.is_finite()))
        {
            return Err(validate::error(
                "end_time_s",
                None,
                "must exceed start_time_s enough for finite coefficients",
                end_time_s,
            ));
        }
        Ok(Self {
            start_time_s,
            end_time_s,
            coefficients,
            end_position,
        })
    }

    /// Start of the motion `t₀` (s).
    pub fn start_time_s(&self) -> T {
        self.start_time_s
    }
    /// End of the motion `t_f` (s).
    pub fn end_time_s(&self) -> T {
        self.end_time_s
    }
    /// Duration `t_f − t₀` (s).
    pub fn duration_s(&self) -> T {
        self.end_time_s - self.start_time_s
    }
    /// Coefficients `a₀ … a₅` of `y(t) = Σₖ aₖ (t − t₀)ᵏ` (seed 002 eq. 22 with `t → t − t₀`);
    /// a cubic has `a₄ = a₅ = 0`.
    pub fn coefficients(&self) -> &[SVector<T, D>; 6] {
        &self.coefficients
    }
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for Polynomial<T, D> {
    /// Branch-free: the polynomial is evaluated at every `t` and the resting values are chosen
    /// outside the interval by an index computed from the comparisons, so a call costs the
    /// same before, during and after the motion — a
    /// [`ShapedTrajectory`](crate::shaping::ShapedTrajectory) samples its delayed copies in
    /// different segments at once. Every result is bit for bit what evaluating only the chosen
    /// piece gives (the pieces are selected, never blended).
    fn sample(&self, t_s: T) -> Sample<T, D> {
        let s = t_s - self.start_time_s;
        let a = &self.coefficients;
        let on_interval: [SVector<T, D>; MAX_DERIVATIVE_ORDER + 1] = core::array::from_fn(|k| {
            // Horner on the k-th derivative: Σ_{j≥k} j!/(j−k)! a_j s^{j−k}.
            let mut acc = a[MAX_DERIVATIVE_ORDER] * constant::<T>(FALLING_FACTORIAL[k][5]);
            for j in (k..MAX_DERIVATIVE_ORDER).rev() {
                acc = acc * s + a[j] * constant::<T>(FALLING_FACTORIAL[k][j]);
            }
            acc
        });
        // The piece by index — 0 on the interval, 1 before it, 2 after it (3, both, cannot
        // happen: t₀ < t_f) — and the values read from arrays at that index: a load, not a
        // jump. (Selects between floating-point values are lowered to jumps on x86-64, with
        // the polynomial moved inside them.) A NaN time compares false both ways and keeps
        // the (NaN) polynomial, as the trait asks.
        let before = usize::from(t_s < self.start_time_s);
        let after = usize::from(t_s > self.end_time_s);
        let positions = [on_interval[0], a[0], self.end_position, a[0]];
        let resting = before | after;
        let derivatives = core::array::from_fn(|k| {
            if k == 0 {
                positions[before | after << 1]
            } else {
                [on_interval[k], SVector::zeros()][resting]
            }
        });
        Sample { derivatives }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// The piecewise evaluation the branch-free `sample` replaced: rest before, polynomial on
    /// the interval, rest after.
    fn piecewise<T: RealField + Copy, const D: usize>(p: &Polynomial<T, D>, t: T) -> Sample<T, D> {
        if t < p.start_time_s {
            return Sample::at_rest(p.coefficients[0]);
        }
        if t > p.end_time_s {
            return Sample::at_rest(p.end_position);
        }
        let s = t - p.start_time_s;
        Sample {
            derivatives: core::array::from_fn(|k| {
                let mut acc = p.coefficients[5] * constant::<T>(FALLING_FACTORIAL[k][5]);
                for j in (k..5).rev() {
                    acc = acc * s + p.coefficients[j] * constant::<T>(FALLING_FACTORIAL[k][j]);
                }
                acc
            }),
        }
    }

    fn bits_equal<const D: usize>(a: &Sample<f64, D>, b: &Sample<f64, D>) -> bool {
        a.derivatives
            .iter()
            .zip(b.derivatives.iter())
            .all(|(x, y)| {
                x.iter()
                    .zip(y.iter())
                    .all(|(u, v)| u.to_bits() == v.to_bits())
            })
    }

    #[test]
    fn branch_free_sample_is_bitwise_the_piecewise_one() {
        let start = Endpoint {
            position: Vector2::new(-0.3, 1.0),
            velocity: Vector2::new(0.2, -0.5),
            acceleration: Vector2::new(1.5, 0.0),
        };
        let end = Endpoint {
            position: Vector2::new(0.7, -2.0),
            velocity: Vector2::new(-0.1, 0.4),
            acceleration: Vector2::new(0.0, -3.0),
        };
        let polys = [
            Polynomial::<f64, 2>::quintic(0.25, 1.1, &start, &end).unwrap(),
            Polynomial::quintic_rest_to_rest(
                0.0,
                0.5,
                Vector2::new(0.0, -0.0),
                Vector2::new(0.2, 1.0),
            )
            .unwrap(),
            Polynomial::cubic(
                -1.0,
                2.0,
                start.position,
                start.velocity,
                end.position,
                end.velocity,
            )
            .unwrap(),
        ];
        for p in &polys {
            let (t0, t1) = (p.start_time_s(), p.end_time_s());
            let edges = [
                t0,
                t1,
                t0.next_down(),
                t1.next_up(),
                -1e300,
                1e300,
                f64::NEG_INFINITY,
                f64::INFINITY,
            ];
            let grid = (0..=400).map(|k| t0 - 1.0 + (t1 - t0 + 2.0) * f64::from(k) / 400.0);
            let times = edges.into_iter().chain(grid);
            for t in times {
                assert!(bits_equal(&p.sample(t), &piecewise(p, t)), "t = {t}");
            }
            // Outside the interval: at rest at the ends, every higher derivative +0.
            assert!(bits_equal(
                &p.sample(1e300),
                &Sample::at_rest(p.end_position)
            ));
            assert!(bits_equal(
                &p.sample(-1e300),
                &Sample::at_rest(p.coefficients[0])
            ));
            // A NaN time gives NaN entries (the trait's contract), not a resting value.
            assert!(p.sample(f64::NAN).position().iter().all(|x| x.is_nan()));
        }
    }

    #[test]
    fn f32_branch_free_sample_is_bitwise_the_piecewise_one() {
        let p = Polynomial::<f32, 1>::quintic_rest_to_rest(
            0.1,
            0.6,
            nalgebra::Vector1::new(0.0),
            nalgebra::Vector1::new(0.2),
        )
        .unwrap();
        for k in 0..=300 {
            let t = -0.2 + 0.004 * k as f32;
            let (a, b) = (p.sample(t), piecewise(&p, t));
            for (x, y) in a.derivatives.iter().zip(b.derivatives.iter()) {
                assert_eq!(x[0].to_bits(), y[0].to_bits(), "t = {t}");
            }
        }
    }
}
