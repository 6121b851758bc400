//! A fixed-rate closed loop: every control period the law reads the sensors and sets the
//! torque, held (zero-order hold) while the plant integrates a fixed number of sub-steps.

use flex_ctrl::{ControlLaw, Output};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{integrate, Method, Plant, State};

/// Timing of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopTiming<T> {
    /// Control period (s): 1e-3 for a 1 kHz loop.
    pub control_period_s: T,
    /// Plant integration sub-steps per control period.
    pub substeps: usize,
    /// Integration method.
    pub method: Method,
    /// Number of control periods to run.
    pub steps: usize,
}

/// The record of a closed-loop run: one entry per control sample (the state read and the
/// torque applied over the following period), then the final state.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace<T: RealField + Copy, const N: usize, const U: usize, Terms> {
    /// Sample times (s).
    pub t: Vec<T>,
    /// Plant state at each sample time.
    pub state: Vec<State<T, N>>,
    /// Torque applied from each sample time on.
    pub torque: Vec<SVector<T, U>>,
    /// The law's terms at each sample.
    pub terms: Vec<Terms>,
    /// State at the end of the run (or at divergence).
    pub final_state: State<T, N>,
    /// Time at which the state stopped being finite (or the mass matrix singular), if it did.
    pub diverged_at: Option<T>,
}

/// How a run of [`run_with`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopEnd<T: RealField + Copy, const N: usize> {
    /// State at the end of the run (or the last finite state).
    pub final_state: State<T, N>,
    /// True when the run stopped early: the state, the torque or a recorded row stopped being
    /// finite (or the mass matrix singular).
    pub diverged: bool,
    /// Time of the last sample handed to `record` and accepted, when the run diverged.
    pub diverged_at: Option<T>,
}

/// Runs `law` on `plant` from `start`. `measure` turns the plant state into what the law's
/// sensors read at time t. Stops early, keeping everything computed so far, if the state stops
/// being finite.
///
/// A sample whose torque is not finite is not recorded; `diverged_at` is then the previous
/// sample's time (or the first sample's time when the very first torque is not finite).
pub fn run<T, P, L, const N: usize, const U: usize>(
    plant: &P,
    law: &L,
    measure: impl FnMut(T, &State<T, N>) -> L::Sensors,
    start: State<T, N>,
    timing: LoopTiming<T>,
) -> Trace<T, N, U, L::Terms>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    let mut trace = Trace {
        t: Vec::with_capacity(timing.steps),
        state: Vec::with_capacity(timing.steps),
        torque: Vec::with_capacity(timing.steps),
        terms: Vec::with_capacity(timing.steps),
        final_state: start,
        diverged_at: None,
    };
    let end = run_with(plant, law, measure, start, timing, |t, s, out| {
        trace.t.push(t);
        trace.state.push(*s);
        trace.torque.push(out.torque);
        trace.terms.push(out.terms);
        true
    });
    trace.final_state = end.final_state;
    trace.diverged_at = match (end.diverged, end.diverged_at) {
        (true, None) => Some(T::zero()),
        (_, at) => at,
    };
    trace
}

/// The loop of [`run`] with the recording left to the caller: `record(t, state, output)` is
/// called once per control sample, before the plant integrates over the period, and returns
/// whether the sample is accepted (`false` ends the run as diverged — e.g. a recorded row that
/// is no longer finite). `measure` may keep state (seeded sensor noise).
///
/// The run ends early, with `diverged` set and `diverged_at` the time of the last accepted
/// sample, when the torque is not finite, the recorder rejects a sample, or the integration
/// fails or leaves the finite range.
pub fn run_with<T, P, L, const N: usize, const U: usize>(
    plant: &P,
    law: &L,
    mut measure: impl FnMut(T, &State<T, N>) -> L::Sensors,
    start: State<T, N>,
    timing: LoopTiming<T>,
    mut record: impl FnMut(T, &State<T, N>, &Output<T, U, L::Terms>) -> bool,
) -> LoopEnd<T, N>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    let mut ctrl = law.initial_state();
    let mut s = start;
    let mut last: Option<T> = None;
    for k in 0..timing.steps {
        let t = timing.control_period_s * flex_dyn::nalgebra::convert::<f64, T>(k as f64);
        let out = law.update(&mut ctrl, t, &measure(t, &s));
        if !out.torque.iter().all(|u| u.is_finite()) || !record(t, &s, &out) {
            // The time of the last recorded sample; a run that fails at its very first sample
            // (a finite but absurd initial state) reports its start time, so a diverged run
            // always says when.
            return LoopEnd {
                final_state: s,
                diverged: true,
                diverged_at: Some(last.unwrap_or(t)),
            };
        }
        last = Some(t);
        match integrate(
            plant,
            timing.method,
            &s,
            &out.torque,
            timing.control_period_s,
            timing.substeps,
        ) {
            Ok(next) if next.is_finite() => s = next,
            _ => {
                return LoopEnd {
                    final_state: s,
                    diverged: true,
                    diverged_at: Some(t),
                };
            }
        }
    }
    LoopEnd {
        final_state: s,
        diverged: false,
        diverged_at: None,
    }
}
