//! The shaped reference: a shaper applied to a trajectory known as a function of time.

use super::Shaper;
use crate::trajectory::{Sample, Trajectory, MAX_DERIVATIVE_ORDER};
use nalgebra::{RealField, SVector};

/// `r_s(t) = Σ Aᵢ r(t − tᵢ)` around a reference `r`, with every derivative shaped alike
/// (`r_s⁽ᵏ⁾ = Σ Aᵢ r⁽ᵏ⁾(t − tᵢ)`, shaping being linear and time-invariant): a law that feeds
/// forward the reference's velocity and acceleration gets those of the shaped move, so the
/// feedforward and the tracked position agree.
///
/// The reference must be defined before its start (the crate's polynomials rest at their
/// start value there); the shaped move then starts with the original and ends `tₙ` later.
/// The impulse times are exact — no sample grid — so this form adds no error to
/// [`Shaper::residual_vibration`]. Each call samples `r` once per impulse.
///
/// ```
/// use flex_ctrl::shaping::{Mode, Shaper};
/// use flex_ctrl::trajectory::{Polynomial, Trajectory};
/// use nalgebra::Vector1;
/// let move_ = Polynomial::<f64, 1>::quintic_rest_to_rest(0.0, 0.5, Vector1::new(0.0), Vector1::new(1.0)).unwrap();
/// let zv = Shaper::<f64, 2>::zv(&Mode::from_hz(2.0, 0.0).unwrap()).unwrap();
/// let shaped = zv.shape(move_);
/// // Half the move, and half of it delayed by T/2 = 0.25 s: done at 0.75 s.
/// assert!((shaped.sample(0.75).position()[0] - 1.0).abs() < 1e-12);
/// let s = shaped.sample(0.3);
/// let (a, b) = (move_.sample(0.3), move_.sample(0.05));
/// assert!((s.velocity()[0] - 0.5 * (a.velocity()[0] + b.velocity()[0])).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapedTrajectory<R, T: RealField + Copy, const N: usize> {
    reference: R,
    shaper: Shaper<T, N>,
}

impl<R, T: RealField + Copy, const N: usize> ShapedTrajectory<R, T, N> {
    /// `reference` shaped by `shaper`.
    pub fn new(reference: R, shaper: Shaper<T, N>) -> Self {
        Self { reference, shaper }
    }
    /// The unshaped reference.
    pub fn reference(&self) -> &R {
        &self.reference
    }
    /// The shaper.
    pub fn shaper(&self) -> &Shaper<T, N> {
        &self.shaper
    }
}

/// `acc += a · s`, every order.
fn accumulate<T: RealField + Copy, const D: usize>(acc: &mut Sample<T, D>, a: T, s: &Sample<T, D>) {
    for (d, x) in acc.derivatives.iter_mut().zip(s.derivatives.iter()) {
        *d += x * a;
    }
}

fn zero<T: RealField + Copy, const D: usize>() -> Sample<T, D> {
    Sample {
        derivatives: [SVector::zeros(); MAX_DERIVATIVE_ORDER + 1],
    }
}

impl<R, T, const N: usize, const D: usize> Trajectory<T, D> for ShapedTrajectory<R, T, N>
where
    R: Trajectory<T, D>,
    T: RealField + Copy,
{
    fn sample(&self, t_s: T) -> Sample<T, D> {
        let mut out = zero();
        for (&a, &ti) in self.shaper.amplitudes().iter().zip(self.shaper.times_s()) {
            accumulate(&mut out, a, &self.reference.sample(t_s - ti));
        }
        out
    }

    /// The inner reference's own stencil per impulse (a [`Sinusoid`](crate::trajectory::Sinusoid)
    /// keeps its shared `sin_cos`).
    fn sample_stencil(&self, t_s: T, h_s: T) -> [Sample<T, D>; 3] {
        let mut out = [zero(); 3];
        for (&a, &ti) in self.shaper.amplitudes().iter().zip(self.shaper.times_s()) {
            let inner = self.reference.sample_stencil(t_s - ti, h_s);
            for (o, s) in out.iter_mut().zip(inner.iter()) {
                accumulate(o, a, s);
            }
        }
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::super::Mode;
    use super::*;
    use crate::trajectory::{Polynomial, Sinusoid};
    use nalgebra::Vector2;

    #[test]
    fn derivatives_are_those_of_the_shaped_position() {
        let r = Polynomial::<f64, 2>::quintic_rest_to_rest(
            0.0,
            0.4,
            Vector2::new(0.0, 1.0),
            Vector2::new(1.0, -1.0),
        )
        .unwrap();
        let shaper = Shaper::<f64, 3>::zvd(&Mode::from_hz(3.0, 0.1).unwrap()).unwrap();
        let s = shaper.shape(r);
        let h = 1e-5;
        for k in 0..40 {
            let t = -0.1 + 0.02 * f64::from(k);
            let [m, c, p] = [s.sample(t - h), s.sample(t), s.sample(t + h)];
            for order in 0..MAX_DERIVATIVE_ORDER {
                let fd = (p.derivatives[order] - m.derivatives[order]) / (2.0 * h);
                let scale = 1.0 + c.derivatives[order + 1].norm();
                // The quintic's 5th derivative jumps at its ends; skip the stencils across them.
                let near_edge = shaper.times_s().iter().any(|ti| {
                    let u = t - ti;
                    u.abs() < 2.0 * h || (u - 0.4).abs() < 2.0 * h
                });
                if !near_edge {
                    let err = (fd - c.derivatives[order + 1]).norm() / scale;
                    assert!(err < 1e-4, "t={t} order {order}: {err}");
                }
            }
        }
        // At rest at the start before 0 and at the end after the move plus tₙ.
        assert_eq!(s.sample(-1.0).position(), Vector2::new(0.0, 1.0));
        let end = s.sample(0.4 + shaper.duration_s() + 1e-9);
        assert!((end.position() - Vector2::new(1.0, -1.0)).norm() < 1e-12);
        assert!(end.velocity().norm() < 1e-12);
    }

    #[test]
    fn stencil_matches_three_samples() {
        let r = Sinusoid::<f64, 1>::zero_phase(2.0, 8.0).unwrap();
        let s = Shaper::<f64, 3>::ei(&Mode::new(8.0, 0.05).unwrap(), 0.05)
            .unwrap()
            .shape(r);
        let st = s.sample_stencil(1.3, 1e-3);
        let three = [s.sample(1.3 - 1e-3), s.sample(1.3), s.sample(1.3 + 1e-3)];
        for (a, b) in st.iter().zip(three.iter()) {
            for k in 0..=MAX_DERIVATIVE_ORDER {
                let scale = 2.0 * 8f64.powi(k as i32);
                assert!((a.derivatives[k] - b.derivatives[k]).norm() <= 1e-13 * scale);
            }
        }
    }
}
