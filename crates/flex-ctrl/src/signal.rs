//! Torque signals that are known functions of time — the inputs of open-loop runs (free and
//! forced responses, identification) and the disturbances added on top of a law. The
//! integrator evaluates them at its own stage times ([`flex_dyn::TimeInput`]); nothing here
//! is held over a control period.
//!
//! Every waveform is validated at construction and evaluated with bounded, constant work
//! (one sine, and for the logarithmic chirp one exponential, per component).
//!
//! ```
//! use flex_ctrl::signal::{Signals, Waveform};
//! use flex_dyn::TimeInput;
//! let u = Signals::new([Waveform::sinusoid(2.0, 3.0, 0.0, 0.0).unwrap()]);
//! assert!((u.at(0.5)[0] - 2.0 * (1.5f64).sin()).abs() < 1e-12);
//! ```

use crate::validate::error;
use flex_dyn::{fixed_cost, ParamError, TimeInput};
use nalgebra::{RealField, SVector};

/// Components a [`Waveform::multisine`] holds at most.
pub const MULTISINE_CAPACITY: usize = 16;

fn c<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

fn finite<T: RealField + Copy>(field: &'static str, x: T) -> Result<T, ParamError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(error(field, None, "must be finite", x))
    }
}

fn positive<T: RealField + Copy>(field: &'static str, x: T) -> Result<T, ParamError> {
    if x.is_finite() && x > T::zero() {
        Ok(x)
    } else {
        Err(error(field, None, "must be finite and > 0", x))
    }
}

/// One scalar signal of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Waveform<T> {
    /// `value` at all times.
    Constant {
        /// The value (N m).
        value: T,
    },
    /// `before` until `time_s`, `after` from then on.
    Step {
        /// Switching time (s).
        time_s: T,
        /// Value before (N m).
        before: T,
        /// Value from `time_s` on (N m).
        after: T,
    },
    /// `offset + amplitude · sin(ω t + phase)`.
    Sinusoid {
        /// Amplitude (N m).
        amplitude: T,
        /// ω (rad/s).
        angular_frequency_rad_s: T,
        /// Phase (rad).
        phase_rad: T,
        /// Offset (N m).
        offset: T,
    },
    /// A frequency sweep from f₀ to f₁ over `duration_s` starting at `start_time_s`:
    /// `offset + amplitude · sin φ(τ)`, τ = t − start, with φ(τ) = 2π (f₀ τ + (f₁ − f₀) τ²/(2T))
    /// (linear) or φ(τ) = 2π f₀ T (k^{τ/T} − 1)/ln k, k = f₁/f₀ (logarithmic: the frequency
    /// f₀ k^{τ/T} rises by equal ratios); `offset` outside the sweep.
    Chirp {
        /// Amplitude (N m).
        amplitude: T,
        /// f₀ (Hz).
        start_frequency_hz: T,
        /// f₁ (Hz).
        end_frequency_hz: T,
        /// Start of the sweep (s).
        start_time_s: T,
        /// T (s).
        duration_s: T,
        /// Offset (N m).
        offset: T,
        /// `ln(f₁/f₀)` for the logarithmic sweep, `None` for the linear one.
        log_ratio: Option<T>,
    },
    /// `offset + Σ aᵢ sin(2π fᵢ t + φᵢ)` over up to [`MULTISINE_CAPACITY`] components.
    Multisine {
        /// (aᵢ N m, fᵢ Hz, φᵢ rad); the first `count` are used.
        components: [(T, T, T); MULTISINE_CAPACITY],
        /// Components in use.
        count: usize,
        /// Offset (N m).
        offset: T,
    },
}

impl<T: RealField + Copy> Waveform<T> {
    /// A constant.
    pub fn constant(value: T) -> Result<Self, ParamError> {
        Ok(Self::Constant {
            value: finite("value", value)?,
        })
    }

    /// A step at `time_s` from `before` to `after`.
    pub fn step(time_s: T, before: T, after: T) -> Result<Self, ParamError> {
        Ok(Self::Step {
            time_s: finite("time_s", time_s)?,
            before: finite("before", before)?,
            after: finite("after", after)?,
        })
    }

    /// `offset + amplitude · sin(ω t + phase)`; ω ≥ 0.
    pub fn sinusoid(
        amplitude: T,
        angular_frequency_rad_s: T,
        phase_rad: T,
        offset: T,
    ) -> Result<Self, ParamError> {
        let w = finite("angular_frequency_rad_s", angular_frequency_rad_s)?;
        if w < T::zero() {
            return Err(error("angular_frequency_rad_s", None, "must be >= 0", w));
        }
        Ok(Self::Sinusoid {
            amplitude: finite("amplitude", amplitude)?,
            angular_frequency_rad_s: w,
            phase_rad: finite("phase_rad", phase_rad)?,
            offset: finite("offset", offset)?,
        })
    }

    /// A sweep from `f0` to `f1` Hz over `duration_s` from `start_time_s`, linear or
    /// logarithmic. Frequencies > 0, duration > 0; the logarithmic sweep needs f₀ ≠ f₁.
    #[allow(clippy::too_many_arguments)] // the sweep's own parameters, named at the call
    pub fn chirp(
        amplitude: T,
        f0_hz: T,
        f1_hz: T,
        start_time_s: T,
        duration_s: T,
        offset: T,
        logarithmic: bool,
    ) -> Result<Self, ParamError> {
        let f0 = positive("start_frequency_hz", f0_hz)?;
        let f1 = positive("end_frequency_hz", f1_hz)?;
        let log_ratio = if logarithmic {
            if f0 == f1 {
                return Err(error(
                    "end_frequency_hz",
                    None,
                    "must differ from start_frequency_hz for a logarithmic sweep",
                    f1,
                ));
            }
            Some((f1 / f0).ln())
        } else {
            None
        };
        Ok(Self::Chirp {
            amplitude: finite("amplitude", amplitude)?,
            start_frequency_hz: f0,
            end_frequency_hz: f1,
            start_time_s: finite("start_time_s", start_time_s)?,
            duration_s: positive("duration_s", duration_s)?,
            offset: finite("offset", offset)?,
            log_ratio,
        })
    }

    /// A sum of sines (aᵢ, fᵢ Hz ≥ 0, φᵢ rad), at most [`MULTISINE_CAPACITY`].
    pub fn multisine(components: &[(T, T, T)], offset: T) -> Result<Self, ParamError> {
        if components.is_empty() || components.len() > MULTISINE_CAPACITY {
            return Err(error(
                "components",
                None,
                "must hold 1 to 16 components",
                c::<T>(components.len() as f64),
            ));
        }
        let mut out = [(T::zero(), T::zero(), T::zero()); MULTISINE_CAPACITY];
        for (i, &(a, f, p)) in components.iter().enumerate() {
            let bad = |field, v| error(field, Some(i), "must be finite (frequency >= 0)", v);
            if !a.is_finite() {
                return Err(bad("amplitudes", a));
            }
            if !(f.is_finite() && f >= T::zero()) {
                return Err(bad("frequencies_hz", f));
            }
            if !p.is_finite() {
                return Err(bad("phases_rad", p));
            }
            out[i] = (a, f, p);
        }
        Ok(Self::Multisine {
            components: out,
            count: components.len(),
            offset: finite("offset", offset)?,
        })
    }

    /// The value at `t` (s).
    pub fn at(&self, t: T) -> T {
        let two_pi = T::two_pi();
        match *self {
            Self::Constant { value } => value,
            Self::Step {
                time_s,
                before,
                after,
            } => {
                if t < time_s {
                    before
                } else {
                    after
                }
            }
            Self::Sinusoid {
                amplitude,
                angular_frequency_rad_s,
                phase_rad,
                offset,
            } => offset + amplitude * fixed_cost::sin(angular_frequency_rad_s * t + phase_rad),
            Self::Chirp {
                amplitude,
                start_frequency_hz: f0,
                end_frequency_hz: f1,
                start_time_s,
                duration_s,
                offset,
                log_ratio,
            } => {
                let tau = t - start_time_s;
                if tau < T::zero() || tau > duration_s {
                    return offset;
                }
                let phase = match log_ratio {
                    None => {
                        two_pi * (f0 * tau + (f1 - f0) * tau * tau / (c::<T>(2.0) * duration_s))
                    }
                    Some(l) => {
                        two_pi * f0 * duration_s * ((l * tau / duration_s).exp() - T::one()) / l
                    }
                };
                offset + amplitude * fixed_cost::sin(phase)
            }
            Self::Multisine {
                components,
                count,
                offset,
            } => {
                let mut sum = offset;
                // Fixed capacity: the unused components have zero amplitude and are skipped by
                // the count, so the work is bounded by MULTISINE_CAPACITY.
                for &(a, f, p) in components.iter().take(count) {
                    sum += a * fixed_cost::sin(two_pi * f * t + p);
                }
                sum
            }
        }
    }
}

/// One waveform per actuator, as the integrator's time input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signals<T, const U: usize> {
    /// The waveform of each actuator.
    pub waveforms: [Waveform<T>; U],
}

impl<T: RealField + Copy, const U: usize> Signals<T, U> {
    /// The input `waveforms[i]` on actuator `i`.
    pub fn new(waveforms: [Waveform<T>; U]) -> Self {
        Self { waveforms }
    }
}

impl<T: RealField + Copy, const U: usize> TimeInput<T, U> for Signals<T, U> {
    fn at(&self, t: T) -> SVector<T, U> {
        SVector::from_fn(|i, _| self.waveforms[i].at(t))
    }
}
