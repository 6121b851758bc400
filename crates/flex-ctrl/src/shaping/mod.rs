//! Input shaping: commands convolved with a short train of impulses so that a lightly damped
//! mode is left at rest after a move (Singer–Seering 1990; Singhose's insensitive shapers).
//!
//! A shaper is impulses `(Aᵢ, tᵢ)`, `Σ Aᵢ = 1` (so the shaped command ends where the unshaped
//! one does), `0 ≤ t₁ < … < tₙ` (`t₁ = 0` in every design here). Driving a mode `ẍ + 2ζω ẋ + ω² x = ω² u` with the shaped
//! command instead of the command leaves, after `tₙ`, the vibration the command alone would
//! leave times the **percentage residual vibration**
//!
//! ```text
//! V(ω, ζ) = e^{−ζω tₙ} · sqrt( (Σ Aᵢ e^{ζω tᵢ} cos(ω_d tᵢ))² + (Σ Aᵢ e^{ζω tᵢ} sin(ω_d tᵢ))² ),
//! ω_d = ω sqrt(1 − ζ²)
//! ```
//!
//! ([`Shaper::residual_vibration`], returned as a fraction: 0.309 is 30.9 %). It is exact for
//! any command that is at rest before `t = 0` and has settled by the time it is read. The
//! factor `e^{−ζω tₙ}` compares the two responses the same time after each command ends (the
//! unshaped command delayed by `tₙ`); read at the same absolute time, a damped mode's ratio is
//! `V · e^{ζω tₙ}`.
//!
//! ## Designs (from a [`Mode`]: ω, ζ)
//!
//! Every design here but the Singhose fit puts its impulses at multiples of half the damped
//! period `T_d = 2π/ω_d` and is an undamped design `aᵢ` weighted by `Kⁱ`, `K = e^{−ζπ/sqrt(1−ζ²)}` (the decay over
//! half a period), `Aᵢ = aᵢ Kⁱ / Σ aⱼ Kʲ`: the weighting makes the damped mode see at its design
//! frequency ω_m the undamped design's vector sum, so a zero of V at ω_m stays exactly a zero.
//!
//! | design | impulses | duration | at the design frequency | source |
//! | --- | --- | --- | --- | --- |
//! | [`Shaper::zv`] | `[1, K]/(1+K)` | `T_d/2` | V = 0 | Singer–Seering 1990 (Smith's posicast, 1957) |
//! | [`Shaper::zvd`] | `[1, 2K, K²]/(1+K)²` | `T_d` | V = ∂V/∂ω = 0 | Singer–Seering 1990 |
//! | [`Shaper::zvdd`] | `[1, 3K, 3K², K³]/(1+K)³` | `3T_d/2` | V, V′, V″ = 0 | the next derivative constraint (binomial pattern) |
//! | [`Shaper::ei`] | `[(1+V′)/4, (1−V′)/2, (1+V′)/4]·Kⁱ` | `T_d` | V = V_tol exactly | Singhose–Seering–Singer 1994 closed form (undamped), K-weighted |
//! | [`Shaper::ei_singhose_fit`] | Singhose's curve fit | `T_d` | V ≈ V_tol | Singhose–Derezinski–Singer 1996 (damped approximation) |
//! | [`Shaper::two_hump_ei`] | `[a₁, ½−a₁, ½−a₁, a₁]·Kⁱ` | `3T_d/2` | V = 0, humps ≤ V_tol | Singhose–Seering–Singer 1997 closed form (undamped), K-weighted |
//!
//! Multi-mode shapers are convolutions of single-mode ones ([`Shaper::convolve`],
//! [`Shaper::design`] over several modes): V of a convolution is the product of the factors'
//! V, so each factor suppresses its mode whatever the others do.
//!
//! **EI with damping.** An EI shaper holds the vibration at the design frequency to `V_tol`
//! (not zero) and has zero vibration at two frequencies either side, widening the band in which
//! V ≤ V_tol (at 5 %: ω/ω_m ∈ [0.80, 1.20] against ZVD's [0.86, 1.14]). Singhose's closed
//! form `[(1+V)/4, (1−V)/2, (1+V)/4]` at `0, T/2, T` is exact for ζ = 0 only. [`Shaper::ei`]
//! K-weights it and replaces V by `V′ = V_tol (1+K)² / (4K² − V_tol (1−K)²)`, the value for
//! which the weighted shaper has V(ω_m) = V_tol exactly (at ζ = 0, K = 1 and V′ = V_tol: the
//! closed form itself). Its hump moves slightly below ω_m with damping (peak at 0.996 ω_m,
//! 5.003 % for ζ = 0.1, V_tol = 5 %). [`Shaper::ei_singhose_fit`] is the published damped
//! approximation (quadratic/cubic fits in ζ and V_tol of the numerically optimised shaper,
//! valid for ζ ≤ 0.3): its V(ω_m) is within 0.2 percentage points of V_tol = 5 % but 0.84
//! points below at ζ = 0, V_tol = 15 % (the fit does not reduce to the closed form).
//!
//! **Two-hump EI with damping.** The K-weighting keeps the zero at ω_m exactly; the two humps
//! then fall below V_tol as ζ grows (at V_tol = 5 %: 4.1 % and 3.8 % for ζ = 0.05, 3.3 % and 2.8 % for ζ = 0.1), so the band
//! with V ≤ V_tol is at least the undamped one (ω/ω_m ∈ [0.64, 1.36]).
//!
//! ## Two ways to apply a shaper
//!
//! - **A shaped reference** ([`ShapedTrajectory`], [`Shaper::shape`]): around any
//!   [`Trajectory`](crate::trajectory::Trajectory), `Σ Aᵢ r(t − tᵢ)` with every derivative
//!   shaped the same way, so laws that feed forward velocity and acceleration get the shaped
//!   ones. The reference is a known function of time: no delay line, impulse times exact.
//! - **A delay line on a sampled signal** ([`DiscreteShaper`], [`DelayLine`]): a torque
//!   command, a measured or streamed reference, scalar or `SVector`, `y_k = Σ w_j x_{k−n_j}`
//!   over a fixed number of taps. The history is a `[X; HISTORY]` array (a const generic: no
//!   heap); a shaper whose longest delay does not fit is rejected at construction
//!   (`delay_samples`).
//!
//! ## Impulse times on the sample grid: fractional delay by linear interpolation
//!
//! [`Shaper::discretize`] splits an impulse at `t = (n + f)·Δt`, `0 ≤ f < 1`, into
//! `(1 − f)·A` at delay `n` and `f·A` at `n + 1` (a first-order Lagrange fractional delay).
//! Why this and not rounding each `tᵢ` to the nearest sample (with or without re-solving the
//! amplitudes, Murphy–Watanabe 1992):
//! - the error is second order: at the mode the split impulse differs from the exact one by
//!   `f(1−f)(ωΔt)²/2 ≤ (ωΔt)²/8`, against rounding's phase error up to `ωΔt/2`. At 1 kHz, for
//!   every design here at modes of 2.0–2.1 Hz (all fractional offsets), the taps leave at most
//!   2.4·10⁻⁵ more (or less) V than the design over ω/ω_m ∈ [0.5, 1.5] (0.0024 percentage
//!   points), nearest-sample rounding up to 4.1·10⁻³ (0.41 points) — `tests/shaping.rs`,
//!   both read at the design's `tₙ`;
//! - Σ w = Σ A = 1 and the mean delay Σ w n Δt = Σ A t are kept exactly, and the taps vary
//!   continuously with the design: an f32 and an f64 design whose `tᵢ/Δt` round to different
//!   sides of an integer still give the same output to rounding (rounding to the grid would
//!   jump a whole sample), and a re-designed shaper (a mode estimate that moves) never jumps;
//! - no per-design amplitude correction: re-solving the constraints on the rounded grid cannot
//!   make a 2-impulse ZV exact off the half-period anyway.
//!
//! The price is up to twice the taps (`TAPS ≥ 2·impulses` always suffices).
//!
//! ## Constant work
//!
//! [`DiscreteShaper::apply`] does the same operations every sample: one store, `TAPS`
//! multiplications and `TAPS − 1` additions over all taps (unused taps carry weight 0), index
//! arithmetic modulo the constant `HISTORY`; no branch depends on the signal or on the taps'
//! values (checked in `tests/shaping.rs` with a signal type that counts its operations).
//! A [`ShapedTrajectory`]'s `sample` evaluates the inner trajectory once per impulse; the
//! crate's trajectories evaluate branch-free (a [`Polynomial`](crate::trajectory::Polynomial)
//! computes every piece and reads the one its time falls in by index), so the delayed copies
//! cost the same before, during and after the move (instruction count per law update constant
//! across states: `scripts/law_instructions.sh --spread`, `docs/performance.md`). Design
//! functions run once, at set-up.
//!
//! ```
//! use flex_ctrl::shaping::{Mode, Shaper};
//! // A 2 Hz mode with 2 % damping, a ZVD shaper, and its insensitivity: at 0.8 ω the undamped
//! // ZVD leaves 9.5 % of the unshaped vibration.
//! let mode = Mode::from_hz(2.0, 0.02).unwrap();
//! let zvd = Shaper::<f64, 3>::zvd(&mode).unwrap();
//! assert!(zvd.residual_vibration_of(&mode) < 1e-12);
//! let undamped = Shaper::<f64, 3>::zvd(&Mode::new(1.0, 0.0).unwrap()).unwrap();
//! assert!((undamped.residual_vibration(0.8, 0.0) - 0.0955).abs() < 1e-4);
//!
//! // On a 1 kHz sample grid, with room for 6 taps (2 per impulse) and 600 samples of history.
//! let grid = zvd.discretize::<6, 600>(1e-3).unwrap();
//! assert_eq!(grid.taps(), 5); // the impulse at 0 is on the grid
//! let mut line = grid.initial_state(0.0);
//! let y: Vec<f64> = (0..1000).map(|_| grid.apply(&mut line, 1.0)).collect();
//! assert!((y[999] - 1.0).abs() < 1e-12); // the shaped step ends at the step
//! assert!(y[0] < 0.3); // and starts with the first impulse's share
//! ```

mod delay_line;
mod designs;
mod reference;

pub use delay_line::{DelayLine, DiscreteShaper};
pub use reference::ShapedTrajectory;

use crate::validate::{self, error};
use flex_dyn::ParamError;
use nalgebra::RealField;

/// `x` in the scalar type.
fn c<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// Impulses a single-mode design needs at most (ZVDD, two-hump EI).
pub const SINGLE_MODE_IMPULSES: usize = 4;

/// One vibration mode: natural frequency ω (rad/s) and damping ratio ζ ∈ [0, 1), the pole pair
/// `−ζω ± iω sqrt(1 − ζ²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode<T: RealField + Copy> {
    natural_frequency_rad_s: T,
    damping_ratio: T,
}

impl<T: RealField + Copy> Mode<T> {
    /// A mode of natural frequency `natural_frequency_rad_s` and damping ratio `damping_ratio`.
    ///
    /// # Errors
    /// `natural_frequency_rad_s` not finite or ≤ 0; `damping_ratio` not in `[0, 1)` (input
    /// shaping cancels oscillation: an overdamped mode has none).
    pub fn new(natural_frequency_rad_s: T, damping_ratio: T) -> Result<Self, ParamError> {
        let w = validate::positive("natural_frequency_rad_s", natural_frequency_rad_s)?;
        let z = validate::finite("damping_ratio", damping_ratio)?;
        if !(z >= T::zero() && z < T::one()) {
            return Err(error("damping_ratio", None, "must be in [0, 1)", z));
        }
        Ok(Self {
            natural_frequency_rad_s: w,
            damping_ratio: z,
        })
    }

    /// A mode of natural frequency `frequency_hz` (Hz).
    ///
    /// # Errors
    /// As [`Mode::new`], the frequency named `frequency_hz`.
    pub fn from_hz(frequency_hz: T, damping_ratio: T) -> Result<Self, ParamError> {
        let f = validate::positive("frequency_hz", frequency_hz)?;
        Self::new(T::two_pi() * f, damping_ratio)
    }

    /// The mode of the continuous-time pole `re + i·im` (and its conjugate): ω = |p|,
    /// ζ = −re/|p| — how a closed-loop pole of the linear analysis becomes a design input.
    ///
    /// # Errors
    /// `pole_re` not finite or > 0 (unstable), `pole_im` not finite or zero (no oscillation).
    pub fn from_pole(pole_re: T, pole_im: T) -> Result<Self, ParamError> {
        let re = validate::finite("pole_re", pole_re)?;
        let im = validate::finite("pole_im", pole_im)?;
        if re > T::zero() {
            return Err(error("pole_re", None, "must be <= 0 (a stable pole)", re));
        }
        if im == T::zero() {
            return Err(error(
                "pole_im",
                None,
                "must be != 0 (an oscillating pole)",
                im,
            ));
        }
        let w = re.hypot(im);
        Self::new(w, -re / w)
    }

    /// ω (rad/s).
    pub fn natural_frequency_rad_s(&self) -> T {
        self.natural_frequency_rad_s
    }
    /// ζ.
    pub fn damping_ratio(&self) -> T {
        self.damping_ratio
    }
    /// ω_d = ω sqrt(1 − ζ²) (rad/s).
    pub fn damped_frequency_rad_s(&self) -> T {
        let z = self.damping_ratio;
        self.natural_frequency_rad_s * (T::one() - z * z).sqrt()
    }
    /// T_d = 2π/ω_d (s).
    pub fn damped_period_s(&self) -> T {
        T::two_pi() / self.damped_frequency_rad_s()
    }
    /// K = e^{−ζπ/sqrt(1−ζ²)}: the ratio of successive half-period peaks of the free response.
    pub fn half_period_decay(&self) -> T {
        let z = self.damping_ratio;
        (-z * T::pi() / (T::one() - z * z).sqrt()).exp()
    }
}

/// Which design [`Shaper::design`] builds for each mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShaperKind<T> {
    /// [`Shaper::zv`].
    Zv,
    /// [`Shaper::zvd`].
    Zvd,
    /// [`Shaper::zvdd`].
    Zvdd,
    /// [`Shaper::ei`] with tolerable vibration `v_tol` (fraction).
    Ei {
        /// V_tol (0.05 is 5 %).
        v_tol: T,
    },
    /// [`Shaper::ei_singhose_fit`] with tolerable vibration `v_tol` (fraction).
    EiSinghoseFit {
        /// V_tol (0.05 is 5 %).
        v_tol: T,
    },
    /// [`Shaper::two_hump_ei`] with tolerable vibration `v_tol` (fraction).
    TwoHumpEi {
        /// V_tol (0.05 is 5 %).
        v_tol: T,
    },
}

/// An input shaper: up to `N` impulses `(Aᵢ, tᵢ)` with `Σ Aᵢ = 1`, times strictly increasing
/// from `t₁ ≥ 0` (module docs). `N` is a capacity: the impulses in use are the first
/// [`impulse_count`](Shaper::impulse_count).
///
/// The design object: apply it to a reference with [`Shaper::shape`] or to a sampled signal
/// through [`Shaper::discretize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaper<T: RealField + Copy, const N: usize> {
    amplitudes: [T; N],
    times_s: [T; N],
    len: usize,
}

/// The capacity error: `needed` impulses do not fit `N`.
fn capacity_error(needed: usize) -> ParamError {
    error(
        "impulses",
        None,
        "must not exceed the shaper's capacity N (a const generic)",
        needed as f64,
    )
}

impl<T: RealField + Copy, const N: usize> Shaper<T, N> {
    /// A shaper from its impulses, `amplitudes[i]` at `times_s[i]`.
    ///
    /// # Errors
    /// `impulses` (count 0 or above `N`; `times_s` of another length than `amplitudes`), an
    /// amplitude or time not finite, times negative or not strictly increasing (`index` = the
    /// impulse), `amplitudes` not summing to 1 (within sqrt(ε)).
    pub fn from_impulses(amplitudes: &[T], times_s: &[T]) -> Result<Self, ParamError> {
        let n = amplitudes.len();
        if times_s.len() != n {
            return Err(error(
                "times_s",
                None,
                "must hold as many times as amplitudes",
                times_s.len() as f64,
            ));
        }
        if n == 0 {
            return Err(error("impulses", None, "must hold at least one", 0.0));
        }
        if n > N {
            return Err(capacity_error(n));
        }
        let mut out = Self::empty();
        let mut sum = T::zero();
        for (i, (&a, &t)) in amplitudes.iter().zip(times_s).enumerate() {
            if !a.is_finite() {
                return Err(error("amplitudes", Some(i), "must be finite", a));
            }
            if !(t.is_finite() && t >= T::zero()) {
                return Err(error("times_s", Some(i), "must be finite and >= 0", t));
            }
            if i > 0 && t <= out.times_s[i - 1] {
                return Err(error("times_s", Some(i), "must be strictly increasing", t));
            }
            out.amplitudes[i] = a;
            out.times_s[i] = t;
            sum += a;
        }
        out.len = n;
        if (sum - T::one()).abs() > T::default_epsilon().sqrt() {
            return Err(error("amplitudes", None, "must sum to 1", sum));
        }
        Ok(out)
    }

    /// No impulses (not a valid shaper; the start of the builders).
    fn empty() -> Self {
        Self {
            amplitudes: [T::zero(); N],
            times_s: [T::zero(); N],
            len: 0,
        }
    }

    /// Inserts `(a, t)` in time order, adding `a` to an impulse within `tolerance` of `t`.
    fn insert(&mut self, a: T, t: T, tolerance: T, needed: usize) -> Result<(), ParamError> {
        let mut at = self.len;
        for i in 0..self.len {
            if (self.times_s[i] - t).abs() <= tolerance {
                self.amplitudes[i] += a;
                return Ok(());
            }
            if self.times_s[i] > t {
                at = i;
                break;
            }
        }
        if self.len == N {
            return Err(capacity_error(needed));
        }
        for i in (at..self.len).rev() {
            self.amplitudes[i + 1] = self.amplitudes[i];
            self.times_s[i + 1] = self.times_s[i];
        }
        self.amplitudes[at] = a;
        self.times_s[at] = t;
        self.len += 1;
        Ok(())
    }

    /// The same impulses in a shaper of capacity `M`.
    ///
    /// # Errors
    /// `impulses` if they do not fit `M`.
    pub fn resize<const M: usize>(&self) -> Result<Shaper<T, M>, ParamError> {
        if self.len > M {
            return Err(capacity_error(self.len));
        }
        let mut out = Shaper::<T, M>::empty();
        out.amplitudes[..self.len].copy_from_slice(self.amplitudes());
        out.times_s[..self.len].copy_from_slice(self.times_s());
        out.len = self.len;
        Ok(out)
    }

    /// The shaper applying `self` then `other` (both orders are the same): impulses
    /// `Aᵢ Bⱼ` at `tᵢ + sⱼ`, coinciding times (within 64 ε of the total duration) merged.
    /// `V_{self∗other}(ω, ζ) = V_self(ω, ζ) · V_other(ω, ζ)`: a two-mode shaper is the
    /// convolution of one shaper per mode.
    ///
    /// # Errors
    /// `impulses` if the result does not fit `M` (the value: the product of the counts).
    pub fn convolve<const K: usize, const M: usize>(
        &self,
        other: &Shaper<T, K>,
    ) -> Result<Shaper<T, M>, ParamError> {
        let needed = self.len * other.len;
        let tolerance =
            c::<T>(64.0) * T::default_epsilon() * (self.duration_s() + other.duration_s());
        let mut out = Shaper::<T, M>::empty();
        for (&a, &t) in self.amplitudes().iter().zip(self.times_s()) {
            for (&b, &s) in other.amplitudes().iter().zip(other.times_s()) {
                out.insert(a * b, t + s, tolerance, needed)?;
            }
        }
        Ok(out)
    }

    /// The convolution of one `kind` shaper per mode, in the order given.
    ///
    /// # Errors
    /// `modes` if empty; the design's own errors with `group = "modes"` and the mode's
    /// `index`; `impulses` if the convolution does not fit `N`.
    pub fn design(kind: ShaperKind<T>, modes: &[Mode<T>]) -> Result<Self, ParamError> {
        let mut out = Self::empty();
        for (i, mode) in modes.iter().enumerate() {
            let single = Shaper::<T, SINGLE_MODE_IMPULSES>::single(kind, mode).map_err(|e| {
                if e.field == "impulses" {
                    e
                } else {
                    ParamError {
                        group: "modes",
                        index: Some(i),
                        ..e
                    }
                }
            })?;
            out = if i == 0 {
                single.resize()?
            } else {
                out.convolve(&single)?
            };
        }
        if out.len == 0 {
            return Err(error("modes", None, "must hold at least one mode", 0.0));
        }
        Ok(out)
    }

    /// The `kind` shaper for one mode.
    fn single(kind: ShaperKind<T>, mode: &Mode<T>) -> Result<Self, ParamError> {
        match kind {
            ShaperKind::Zv => Self::zv(mode),
            ShaperKind::Zvd => Self::zvd(mode),
            ShaperKind::Zvdd => Self::zvdd(mode),
            ShaperKind::Ei { v_tol } => Self::ei(mode, v_tol),
            ShaperKind::EiSinghoseFit { v_tol } => Self::ei_singhose_fit(mode, v_tol),
            ShaperKind::TwoHumpEi { v_tol } => Self::two_hump_ei(mode, v_tol),
        }
    }

    /// Impulses in use.
    pub fn impulse_count(&self) -> usize {
        self.len
    }
    /// `A₁ … Aₙ`.
    pub fn amplitudes(&self) -> &[T] {
        self.amplitudes.get(..self.len).unwrap_or(&[])
    }
    /// `t₁ … tₙ` (s).
    pub fn times_s(&self) -> &[T] {
        self.times_s.get(..self.len).unwrap_or(&[])
    }
    /// `tₙ` (s): the delay the shaper adds to a move.
    pub fn duration_s(&self) -> T {
        self.times_s().last().copied().unwrap_or_else(T::zero)
    }

    /// The percentage residual vibration V(ω, ζ) (module docs) left in a mode of natural
    /// frequency `natural_frequency_rad_s` and damping ratio `damping_ratio`, as a fraction of
    /// an unshaped impulse's (Singer–Seering 1990). Computed with
    /// `e^{−ζω(tₙ − tᵢ)}` inside the sums, which cannot overflow. NaN for ζ ≥ 1.
    pub fn residual_vibration(&self, natural_frequency_rad_s: T, damping_ratio: T) -> T {
        let w = natural_frequency_rad_s;
        let z = damping_ratio;
        let wd = w * (T::one() - z * z).sqrt();
        let tn = self.duration_s();
        let (mut cos_sum, mut sin_sum) = (T::zero(), T::zero());
        for (&a, &t) in self.amplitudes().iter().zip(self.times_s()) {
            let weight = a * (-z * w * (tn - t)).exp();
            let (s, co) = (wd * t).sin_cos();
            cos_sum += weight * co;
            sin_sum += weight * s;
        }
        cos_sum.hypot(sin_sum)
    }

    /// [`residual_vibration`](Shaper::residual_vibration) at `mode`.
    pub fn residual_vibration_of(&self, mode: &Mode<T>) -> T {
        self.residual_vibration(mode.natural_frequency_rad_s, mode.damping_ratio)
    }

    /// The shaped reference `Σ Aᵢ r(t − tᵢ)` around `reference`.
    pub fn shape<R>(self, reference: R) -> ShapedTrajectory<R, T, N> {
        ShapedTrajectory::new(reference, self)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::*;

    #[test]
    fn mode_rejects_what_has_no_oscillation() {
        assert_eq!(
            Mode::new(0.0, 0.1).unwrap_err().field,
            "natural_frequency_rad_s"
        );
        assert_eq!(Mode::new(1.0, 1.0).unwrap_err().field, "damping_ratio");
        assert_eq!(Mode::new(1.0, -0.1).unwrap_err().field, "damping_ratio");
        assert_eq!(Mode::new(1.0, f64::NAN).unwrap_err().field, "damping_ratio");
        assert_eq!(Mode::from_hz(-2.0, 0.1).unwrap_err().field, "frequency_hz");
        assert_eq!(Mode::from_pole(0.1, 3.0).unwrap_err().field, "pole_re");
        assert_eq!(Mode::from_pole(-0.1, 0.0).unwrap_err().field, "pole_im");
        let m = Mode::from_pole(-0.3, 4.0).unwrap();
        assert!((m.natural_frequency_rad_s() - 0.3f64.hypot(4.0)).abs() < 1e-15);
        assert!((m.damped_frequency_rad_s() - 4.0).abs() < 1e-14);
        assert!((m.damping_ratio() * m.natural_frequency_rad_s() - 0.3).abs() < 1e-15);
    }

    #[test]
    fn from_impulses_checks_every_rule() {
        let ok = Shaper::<f64, 3>::from_impulses(&[0.5, 0.5], &[0.0, 0.25]).unwrap();
        assert_eq!(ok.impulse_count(), 2);
        let e = Shaper::<f64, 1>::from_impulses(&[0.5, 0.5], &[0.0, 0.25]).unwrap_err();
        assert_eq!((e.field, e.value), ("impulses", 2.0));
        let e = Shaper::<f64, 3>::from_impulses(&[0.5, 0.4], &[0.0, 0.25]).unwrap_err();
        assert_eq!(e.field, "amplitudes");
        let e = Shaper::<f64, 3>::from_impulses(&[0.5, 0.5], &[0.25, 0.25]).unwrap_err();
        assert_eq!((e.field, e.index), ("times_s", Some(1)));
        let e = Shaper::<f64, 3>::from_impulses(&[0.5, 0.5], &[-1.0, 0.25]).unwrap_err();
        assert_eq!((e.field, e.index), ("times_s", Some(0)));
        let e = Shaper::<f64, 3>::from_impulses(&[1.0], &[0.0, 0.25]).unwrap_err();
        assert_eq!(e.field, "times_s");
        let e = Shaper::<f64, 3>::from_impulses(&[], &[]).unwrap_err();
        assert_eq!(e.field, "impulses");
        let e = Shaper::<f64, 3>::from_impulses(&[f64::NAN, 1.0], &[0.0, 1.0]).unwrap_err();
        assert_eq!((e.field, e.index), ("amplitudes", Some(0)));
    }

    #[test]
    fn convolution_merges_coincident_times_and_multiplies_v() {
        let m = Mode::new(3.0, 0.0).unwrap();
        let zv = Shaper::<f64, 2>::zv(&m).unwrap();
        // ZV ∗ ZV at one mode is ZVD: [¼, ½, ¼] at 0, T/2, T (the middle impulses merge).
        let twice: Shaper<f64, 3> = zv.convolve(&zv).unwrap();
        let zvd = Shaper::<f64, 3>::zvd(&m).unwrap();
        assert_eq!(twice.impulse_count(), 3);
        for i in 0..3 {
            assert!((twice.amplitudes()[i] - zvd.amplitudes()[i]).abs() < 1e-15);
            assert!((twice.times_s()[i] - zvd.times_s()[i]).abs() < 1e-15);
        }
        let other = Shaper::<f64, 3>::zvd(&Mode::new(7.0, 0.05).unwrap()).unwrap();
        let prod: Shaper<f64, 9> = twice.convolve(&other).unwrap();
        let sum: f64 = prod.amplitudes().iter().sum();
        assert!((sum - 1.0).abs() < 1e-15);
        for w in [1.0, 2.5, 3.0, 5.0, 7.0, 11.0] {
            let v = prod.residual_vibration(w, 0.05);
            let vv = twice.residual_vibration(w, 0.05) * other.residual_vibration(w, 0.05);
            assert!((v - vv).abs() < 1e-13, "{w}: {v} {vv}");
        }
        let e = twice.convolve::<3, 8>(&other).unwrap_err();
        assert_eq!((e.field, e.value), ("impulses", 9.0));
    }

    #[test]
    fn design_names_the_mode_and_the_capacity() {
        let modes = [Mode::new(2.0, 0.0).unwrap(), Mode::new(9.0, 0.5).unwrap()];
        let e = Shaper::<f64, 16>::design(ShaperKind::Ei { v_tol: 0.2 }, &modes).unwrap_err();
        assert_eq!((e.group, e.index, e.field), ("modes", Some(1), "v_tol"));
        let e = Shaper::<f64, 8>::design(ShaperKind::Zvd, &modes).unwrap_err();
        assert_eq!(e.field, "impulses");
        let e = Shaper::<f64, 8>::design(ShaperKind::Zvd, &[]).unwrap_err();
        assert_eq!(e.field, "modes");
        let s = Shaper::<f64, 9>::design(ShaperKind::Zvd, &modes).unwrap();
        assert_eq!(s.impulse_count(), 9);
        for m in &modes {
            assert!(s.residual_vibration_of(m) < 1e-12);
        }
    }
}
