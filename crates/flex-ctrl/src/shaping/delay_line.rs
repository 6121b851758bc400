//! The sampled form of a shaper: sparse taps over a fixed-length history (module docs, "Impulse
//! times on the sample grid").

use super::{c, Shaper};
use crate::validate::{self, error};
use core::ops::{Add, Mul};
use flex_dyn::ParamError;
use nalgebra::RealField;

/// A shaper on a sample grid of period `Δt`: `y_k = Σ_j w_j x_{k − n_j}` over `TAPS` taps,
/// delays `n_j < HISTORY` samples. Configuration only (`&self`); the samples live in a
/// [`DelayLine`] from [`initial_state`](DiscreteShaper::initial_state), so one design can
/// shape several signals.
///
/// Built by [`Shaper::discretize`]; unused taps have weight 0 and delay 0, and are processed
/// like the others (constant work).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteShaper<T: RealField + Copy, const TAPS: usize, const HISTORY: usize> {
    delays: [usize; TAPS],
    weights: [T; TAPS],
    taps: usize,
    period_s: T,
}

/// The last `HISTORY` samples of one signal, `X` a scalar or an `SVector`: the state of a
/// [`DiscreteShaper`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayLine<X, const HISTORY: usize> {
    history: [X; HISTORY],
    /// Where the latest sample is.
    head: usize,
}

impl<T: RealField + Copy, const N: usize> Shaper<T, N> {
    /// This shaper on the grid of period `period_s`, each impulse at `t = (n + f)Δt` split
    /// into `(1 − f)A` at delay `n` and `fA` at `n + 1` (linear interpolation; the module
    /// docs say why), taps of equal delay merged, a tap of weight exactly 0 (an impulse on the
    /// grid) dropped.
    ///
    /// # Errors
    /// `period_s` not finite or ≤ 0; `delay_samples` when the longest delay `⌈tₙ/Δt⌉` is not
    /// below `HISTORY` (the value: that delay); `taps` when more than `TAPS` taps are needed
    /// (the value: how many; `2 · impulses` always suffices).
    pub fn discretize<const TAPS: usize, const HISTORY: usize>(
        &self,
        period_s: T,
    ) -> Result<DiscreteShaper<T, TAPS, HISTORY>, ParamError> {
        let dt = validate::positive("period_s", period_s)?;
        let longest = (self.duration_s() / dt).ceil();
        if !(longest.is_finite() && longest < c(HISTORY as f64)) {
            return Err(error(
                "delay_samples",
                None,
                "must be < HISTORY, the delay line's length in samples",
                longest,
            ));
        }
        let mut out = DiscreteShaper {
            delays: [0; TAPS],
            weights: [T::zero(); TAPS],
            taps: 0,
            period_s: dt,
        };
        // Delays arrive non-decreasing (impulse times increase): a tap at the last delay merges
        // into it. Taps past the capacity are only counted, for the error's value.
        let mut needed = 0;
        let mut last = None;
        let mut add = |n: usize, w: T| {
            if last != Some(n) {
                needed += 1;
                last = Some(n);
                if needed <= TAPS {
                    out.delays[needed - 1] = n;
                    out.weights[needed - 1] = T::zero();
                }
            }
            if needed <= TAPS {
                out.weights[needed - 1] += w;
            }
        };
        for (&a, &t) in self.amplitudes().iter().zip(self.times_s()) {
            let samples = t / dt;
            let whole = samples.floor();
            let f = samples - whole;
            // Below HISTORY (checked above), so the conversion is exact.
            let n = whole.to_subset().unwrap_or(0.0) as usize;
            add(n, (T::one() - f) * a);
            if f > T::zero() {
                add(n + 1, f * a);
            }
        }
        out.taps = needed.min(TAPS);
        if needed > TAPS {
            return Err(error(
                "taps",
                None,
                "must not exceed TAPS, the discrete shaper's tap capacity",
                needed as f64,
            ));
        }
        Ok(out)
    }
}

impl<T: RealField + Copy, const TAPS: usize, const HISTORY: usize>
    DiscreteShaper<T, TAPS, HISTORY>
{
    /// A delay line holding `rest` as every past sample: the signal has been at `rest`
    /// forever, so the output starts at `rest` (zero history under a non-zero start would
    /// make the shaped signal jump).
    pub fn initial_state<X: Copy>(&self, rest: X) -> DelayLine<X, HISTORY> {
        DelayLine {
            history: [rest; HISTORY],
            head: 0,
        }
    }

    /// Back to [`initial_state`](DiscreteShaper::initial_state)`(rest)`.
    pub fn reset<X: Copy>(&self, line: &mut DelayLine<X, HISTORY>, rest: X) {
        *line = self.initial_state(rest);
    }

    /// Takes the sample `x_k` and returns the shaped `y_k = Σ_j w_j x_{k − n_j}`.
    ///
    /// The same work every call, whatever `x` and the taps hold: one store, `TAPS`
    /// multiplications, `TAPS − 1` additions, indices modulo the constant `HISTORY`; no
    /// branch on data. `X` is any signal with `X + X` and `X · T`: a scalar or an `SVector`.
    pub fn apply<X>(&self, line: &mut DelayLine<X, HISTORY>, x: X) -> X
    where
        X: Copy + Add<Output = X> + Mul<T, Output = X>,
    {
        // HISTORY ≥ 1 and every delay < HISTORY (the constructor's checks), so these indices
        // are in range; the latest sample goes in first so delay 0 reads it.
        let head = (line.head + 1) % HISTORY;
        line.head = head;
        line.history[head] = x;
        let tap = |n: usize, w: T| line.history[(head + HISTORY - n) % HISTORY] * w;
        let mut y = tap(self.delays[0], self.weights[0]);
        for j in 1..TAPS {
            y = y + tap(self.delays[j], self.weights[j]);
        }
        y
    }

    /// Taps in use.
    pub fn taps(&self) -> usize {
        self.taps
    }
    /// Delays of the taps in use (samples), strictly increasing.
    pub fn delays(&self) -> &[usize] {
        self.delays.get(..self.taps).unwrap_or(&[])
    }
    /// Weights of the taps in use (sum 1).
    pub fn weights(&self) -> &[T] {
        self.weights.get(..self.taps).unwrap_or(&[])
    }
    /// Δt (s).
    pub fn period_s(&self) -> T {
        self.period_s
    }

    /// The taps as a shaper (weights at `n_j Δt`): what a mode sees when the shaped samples
    /// are held over each period — a held step shaped by the taps is the sum of steps at the
    /// grid times — so its [`residual_vibration`](Shaper::residual_vibration) is the design's
    /// plus the grid's error.
    pub fn grid_shaper(&self) -> Shaper<T, TAPS> {
        let mut out = Shaper::<T, TAPS>::empty();
        for j in 0..self.taps {
            out.amplitudes[j] = self.weights[j];
            out.times_s[j] = self.period_s * c::<T>(self.delays[j] as f64);
        }
        out.len = self.taps;
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::super::Mode;
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn impulses_split_between_neighbouring_samples() {
        // 0.4 at 0 and 0.6 at 2.25 samples → 0.4 @ 0, 0.45 @ 2, 0.15 @ 3.
        let s = Shaper::<f64, 2>::from_impulses(&[0.4, 0.6], &[0.0, 2.25e-3]).unwrap();
        let d = s.discretize::<4, 8>(1e-3).unwrap();
        assert_eq!(d.delays(), &[0, 2, 3]);
        for (w, e) in d.weights().iter().zip([0.4, 0.45, 0.15]) {
            assert!((w - e).abs() < 1e-12);
        }
        let mut line = d.initial_state(0.0);
        let y: [f64; 5] = core::array::from_fn(|_| d.apply(&mut line, 1.0));
        let expected = [0.4, 0.4, 0.85, 1.0, 1.0];
        for (a, b) in y.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{y:?}");
        }
        // The first moment (mean delay) is kept.
        let mean: f64 = d
            .grid_shaper()
            .amplitudes()
            .iter()
            .zip(d.grid_shaper().times_s())
            .map(|(a, t)| a * t)
            .sum();
        assert!((mean - 0.6 * 2.25e-3).abs() < 1e-15);
    }

    #[test]
    fn capacities_are_construction_errors() {
        let zvd = Shaper::<f64, 3>::zvd(&Mode::from_hz(2.0, 0.05).unwrap()).unwrap();
        // T_d = 0.50063 s: 500.63 samples, so 501 is the longest delay.
        let e = zvd.discretize::<6, 501>(1e-3).unwrap_err();
        assert_eq!((e.field, e.value), ("delay_samples", 501.0));
        assert!(zvd.discretize::<6, 502>(1e-3).is_ok());
        let e = zvd.discretize::<4, 600>(1e-3).unwrap_err();
        assert_eq!((e.field, e.value), ("taps", 5.0));
        let e = zvd.discretize::<0, 600>(1e-3).unwrap_err();
        assert_eq!(e.field, "taps");
        let e = zvd.discretize::<6, 0>(1e-3).unwrap_err();
        assert_eq!(e.field, "delay_samples");
        assert_eq!(zvd.discretize::<6, 600>(0.0).unwrap_err().field, "period_s");
        assert_eq!(
            zvd.discretize::<6, 600>(f64::NAN).unwrap_err().field,
            "period_s"
        );
    }

    #[test]
    fn vector_signals_shape_per_axis() {
        // 64 Hz on a 1024 Hz grid: T/2 = 8 samples exactly, so two taps.
        let zv = Shaper::<f64, 2>::zv(&Mode::from_hz(64.0, 0.0).unwrap()).unwrap();
        let d = zv.discretize::<4, 16>(1.0 / 1024.0).unwrap();
        assert_eq!(d.delays(), &[0, 8]);
        let mut line = d.initial_state(Vector2::new(1.0, -2.0));
        let mut last = Vector2::zeros();
        for k in 0..10 {
            last = d.apply(&mut line, Vector2::new(3.0, 0.0));
            if k < 8 {
                assert!(
                    (last - Vector2::new(2.0, -1.0)).norm() < 1e-12,
                    "{k}: {last}"
                );
            }
        }
        assert!((last - Vector2::new(3.0, 0.0)).norm() < 1e-12);
        d.reset(&mut line, Vector2::new(1.0, -2.0));
        assert_eq!(line, d.initial_state(Vector2::new(1.0, -2.0)));
    }
}
