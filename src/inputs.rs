//! Torque signals of time from the scenario: `controller.kind = "open_loop"` (`signals`, one
//! per actuator) and the top-level `disturbance` (`signals`, added on top of any law). The
//! integrator evaluates them at its stage times (`flex_dyn::TimeInput`); the law's command
//! stays under zero-order hold.

use crate::reference::Reference;
use crate::setup::{c, err, param};
use crate::ScenarioError;
use flex_ctrl::signal::Waveform;
use flex_ctrl::trajectory::Trajectory;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::TimeInput;
use serde::{Deserialize, Serialize};

/// One actuator's signal, as a scenario writes it (`kind` selects the waveform).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalSpec {
    /// `value` (N m) at all times.
    Constant {
        /// N m.
        value: f64,
    },
    /// `before` until `time_s`, then `after` (N m).
    Step {
        /// Switching time (s).
        time_s: f64,
        /// N m, default 0.
        #[serde(default)]
        before: f64,
        /// N m.
        after: f64,
    },
    /// `offset + amplitude sin(ω t + phase)`.
    Sinusoid {
        /// N m.
        amplitude: f64,
        /// ω (rad/s).
        angular_frequency_rad_s: f64,
        /// rad, default 0.
        #[serde(default)]
        phase_rad: f64,
        /// N m, default 0.
        #[serde(default)]
        offset: f64,
    },
    /// A sweep from `start_frequency_hz` to `end_frequency_hz` over `duration_s` from
    /// `start_time_s`; `spacing` linear (default) or logarithmic; `offset` outside it.
    Chirp {
        /// N m.
        amplitude: f64,
        /// f₀ (Hz).
        start_frequency_hz: f64,
        /// f₁ (Hz).
        end_frequency_hz: f64,
        /// s, default 0.
        #[serde(default)]
        start_time_s: f64,
        /// s.
        duration_s: f64,
        /// N m, default 0.
        #[serde(default)]
        offset: f64,
        /// `linear` or `logarithmic`.
        #[serde(default)]
        spacing: ChirpSpacing,
    },
    /// `offset + Σ aᵢ sin(2π fᵢ t + φᵢ)`, up to 16 components.
    Multisine {
        /// aᵢ (N m).
        amplitudes: Vec<f64>,
        /// fᵢ (Hz).
        frequencies_hz: Vec<f64>,
        /// φᵢ (rad), default 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        phases_rad: Option<Vec<f64>>,
        /// N m, default 0.
        #[serde(default)]
        offset: f64,
    },
    /// Linear interpolation in a table of (time, value), held at its ends: `times_s` and
    /// `values` given, or a CSV `file` of two columns (time s, value N m; a header line is
    /// skipped), relative to the working directory.
    Table {
        /// Increasing sample times (s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        times_s: Option<Vec<f64>>,
        /// Values (N m).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        values: Option<Vec<f64>>,
        /// A CSV file instead.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
    },
}

/// Frequency spacing of a chirp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChirpSpacing {
    /// The frequency rises linearly in time.
    #[default]
    Linear,
    /// The frequency rises by equal ratios (f₀ (f₁/f₀)^{τ/T}).
    Logarithmic,
}

/// `controller.kind = "open_loop"`: no feedback, the torque is the signals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenLoopSpec {
    /// One signal per actuator.
    pub signals: Vec<SignalSpec>,
}

/// The top-level `disturbance`: a torque added on top of the law's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// One signal per actuator.
    pub signals: Vec<SignalSpec>,
}

/// One actuator's signal, built.
#[derive(Debug, Clone, PartialEq)]
enum Channel<T> {
    Wave(Waveform<T>),
    /// (time, value) pairs, times increasing.
    Table(Vec<(T, T)>),
}

impl<T: RealField + Copy> Channel<T> {
    fn at(&self, t: T) -> T {
        match self {
            Self::Wave(w) => w.at(t),
            Self::Table(points) => {
                // Binary search: log₂(len) comparisons, bounded by the table's size.
                let i = points.partition_point(|(ti, _)| *ti <= t);
                match (i.checked_sub(1).and_then(|k| points.get(k)), points.get(i)) {
                    (Some(&(t0, v0)), Some(&(t1, v1))) => v0 + (v1 - v0) * ((t - t0) / (t1 - t0)),
                    (Some(&(_, v)), None) | (None, Some(&(_, v))) => v,
                    (None, None) => T::zero(),
                }
            }
        }
    }
}

/// The scenario's time input: the sum of its signal sets (the open-loop signals, the
/// disturbance), one channel per actuator; inactive (zero, skipped) when there is none. On a
/// prescribed-motion run (`controller.kind = "prescribed"`) it is instead the reference's
/// acceleration, the input of `flex_dyn::prescribed::PrescribedJoints`.
#[derive(Debug, Clone)]
pub struct InputSignal<T: RealField + Copy, const U: usize> {
    sets: Vec<[Channel<T>; U]>,
    prescribed: Option<Reference<T, U>>,
}

impl<T: RealField + Copy, const U: usize> InputSignal<T, U> {
    /// No input.
    pub fn none() -> Self {
        Self {
            sets: Vec::new(),
            prescribed: None,
        }
    }

    /// The joint accelerations of `reference` (rad/s²), evaluated at the integrator's stage
    /// times, so the driven joints follow it to the integrator's accuracy.
    pub(crate) fn prescribed(reference: Reference<T, U>) -> Self {
        Self {
            sets: Vec::new(),
            prescribed: Some(reference),
        }
    }
}

impl<T: RealField + Copy, const U: usize> TimeInput<T, U> for InputSignal<T, U> {
    fn active(&self) -> bool {
        !self.sets.is_empty() || self.prescribed.is_some()
    }
    fn at(&self, t: T) -> SVector<T, U> {
        let mut u = match &self.prescribed {
            Some(r) => r.sample(t).acceleration(),
            None => SVector::zeros(),
        };
        for set in &self.sets {
            for (i, ch) in set.iter().enumerate() {
                u[i] += ch.at(t);
            }
        }
        u
    }
}

fn table<T: RealField + Copy>(
    path: &str,
    times: &[f64],
    values: &[f64],
) -> Result<Vec<(T, T)>, ScenarioError> {
    if times.len() != values.len() || times.is_empty() {
        return Err(err(
            format!("{path}.values"),
            format!(
                "expected one value per time ({} times), got {}",
                times.len(),
                values.len()
            ),
        ));
    }
    for (i, (t, v)) in times.iter().zip(values).enumerate() {
        if !t.is_finite() {
            return Err(err(
                format!("{path}.times_s[{i}]"),
                format!("must be finite, got {t}"),
            ));
        }
        if !v.is_finite() {
            return Err(err(
                format!("{path}.values[{i}]"),
                format!("must be finite, got {v}"),
            ));
        }
        if i > 0 && *t <= times[i - 1] {
            return Err(err(
                format!("{path}.times_s[{i}]"),
                format!("must increase, got {t} after {}", times[i - 1]),
            ));
        }
    }
    Ok(times
        .iter()
        .zip(values)
        .map(|(t, v)| (c(*t), c(*v)))
        .collect())
}

fn read_csv(path: &str, file: &str) -> Result<(Vec<f64>, Vec<f64>), ScenarioError> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| err(format!("{path}.file"), format!("cannot read `{file}`: {e}")))?;
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split([',', ';', '\t']).map(str::trim).collect();
        let parsed = match cells.as_slice() {
            [a, b] => a.parse::<f64>().ok().zip(b.parse::<f64>().ok()),
            _ => None,
        };
        match parsed {
            Some((t, v)) => {
                times.push(t);
                values.push(v);
            }
            // A first line that is not two numbers is a header.
            None if times.is_empty() && n == 0 => {}
            None => {
                return Err(err(
                    format!("{path}.file"),
                    format!(
                        "`{file}` line {}: expected `time, value`, got {line:?}",
                        n + 1
                    ),
                ))
            }
        }
    }
    Ok((times, values))
}

fn channel<T: RealField + Copy>(
    spec: &SignalSpec,
    path: &str,
) -> Result<Channel<T>, ScenarioError> {
    let p = |e| param(path, e);
    let wave = match spec {
        SignalSpec::Constant { value } => Waveform::constant(c(*value)).map_err(p)?,
        SignalSpec::Step {
            time_s,
            before,
            after,
        } => Waveform::step(c(*time_s), c(*before), c(*after)).map_err(p)?,
        SignalSpec::Sinusoid {
            amplitude,
            angular_frequency_rad_s,
            phase_rad,
            offset,
        } => Waveform::sinusoid(
            c(*amplitude),
            c(*angular_frequency_rad_s),
            c(*phase_rad),
            c(*offset),
        )
        .map_err(p)?,
        SignalSpec::Chirp {
            amplitude,
            start_frequency_hz,
            end_frequency_hz,
            start_time_s,
            duration_s,
            offset,
            spacing,
        } => Waveform::chirp(
            c(*amplitude),
            c(*start_frequency_hz),
            c(*end_frequency_hz),
            c(*start_time_s),
            c(*duration_s),
            c(*offset),
            *spacing == ChirpSpacing::Logarithmic,
        )
        .map_err(p)?,
        SignalSpec::Multisine {
            amplitudes,
            frequencies_hz,
            phases_rad,
            offset,
        } => {
            let n = amplitudes.len();
            let phases = phases_rad.clone().unwrap_or_else(|| vec![0.0; n]);
            if frequencies_hz.len() != n || phases.len() != n {
                return Err(err(
                    format!("{path}.frequencies_hz"),
                    format!(
                        "expected one frequency and phase per amplitude ({n}), got {} and {}",
                        frequencies_hz.len(),
                        phases.len()
                    ),
                ));
            }
            let comps: Vec<(T, T, T)> = (0..n)
                .map(|i| (c(amplitudes[i]), c(frequencies_hz[i]), c(phases[i])))
                .collect();
            Waveform::multisine(&comps, c(*offset)).map_err(p)?
        }
        SignalSpec::Table {
            times_s,
            values,
            file,
        } => {
            return Ok(Channel::Table(match (times_s, values, file) {
                (Some(t), Some(v), None) => table(path, t, v)?,
                (None, None, Some(f)) => {
                    let (t, v) = read_csv(path, f)?;
                    table(path, &t, &v)?
                }
                _ => {
                    return Err(err(
                        path,
                        "a table needs `times_s` and `values`, or a CSV `file` (not both)",
                    ))
                }
            }))
        }
    };
    Ok(Channel::Wave(wave))
}

fn set<T: RealField + Copy, const U: usize>(
    signals: &[SignalSpec],
    path: &str,
) -> Result<[Channel<T>; U], ScenarioError> {
    if signals.len() != U {
        return Err(err(
            path,
            format!(
                "expected {U} signals, one per actuator, got {}",
                signals.len()
            ),
        ));
    }
    let mut out: Vec<Channel<T>> = Vec::with_capacity(U);
    for (i, s) in signals.iter().enumerate() {
        out.push(channel(s, &format!("{path}[{i}]"))?);
    }
    out.try_into()
        .map_err(|_| err(path, "internal: signal count changed"))
}

/// The time input of a scenario for `U` actuators: its open-loop signals (if the controller
/// is `open_loop`) and its disturbance (if any), summed.
pub(crate) fn build<T: RealField + Copy, const U: usize>(
    open_loop: Option<&OpenLoopSpec>,
    disturbance: Option<&DisturbanceSpec>,
) -> Result<InputSignal<T, U>, ScenarioError> {
    let mut sets = Vec::new();
    if let Some(o) = open_loop {
        sets.push(set::<T, U>(&o.signals, "controller.signals")?);
    }
    if let Some(d) = disturbance {
        sets.push(set::<T, U>(&d.signals, "disturbance.signals")?);
    }
    Ok(InputSignal {
        sets,
        prescribed: None,
    })
}
