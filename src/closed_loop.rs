//! A recorded closed-loop run for tests and studies that build their own plant and law:
//! [`run`] steps the one loop of the project, [`flex_ctrl::ClosedLoop`], and keeps every
//! sample in a [`Trace`]. Scenario runs go through `simulate`, which steps the same loop.

use flex_ctrl::{ClosedLoop, ControlLaw};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{Method, Plant, State};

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

/// Runs `law` on `plant` from `start`. `measure` turns the plant state into what the law's
/// sensors read at time t. Stops early, keeping everything computed so far, if the torque or
/// the state stops being finite; `diverged_at` is then the time of the last sample recorded
/// (the start time when even the first torque is not finite).
pub fn run<T, P, L, const N: usize, const U: usize>(
    plant: &P,
    law: &L,
    mut measure: impl FnMut(T, &State<T, N>) -> L::Sensors,
    start: State<T, N>,
    timing: LoopTiming<T>,
) -> Trace<T, N, U, L::Terms>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + Clone,
    L: ControlLaw<T, U> + Clone,
{
    let mut lp = ClosedLoop::<T, P, L, N, U, ()>::new(
        plant.clone(),
        law.clone(),
        (),
        start,
        timing.control_period_s,
        timing.substeps,
        timing.method,
    );
    let mut trace = Trace {
        t: Vec::with_capacity(timing.steps),
        state: Vec::with_capacity(timing.steps),
        torque: Vec::with_capacity(timing.steps),
        terms: Vec::with_capacity(timing.steps),
        final_state: start,
        diverged_at: None,
    };
    for _ in 0..timing.steps {
        let t = lp.time_s();
        let out = lp.control(&measure(t, &lp.state));
        if !out.torque.iter().all(|u| u.is_finite()) {
            trace.diverged_at = Some(trace.t.last().copied().unwrap_or(t));
            break;
        }
        trace.t.push(t);
        trace.state.push(lp.state);
        trace.torque.push(out.torque);
        trace.terms.push(out.terms);
        if lp.advance(&out.torque).is_err() {
            trace.diverged_at = Some(t);
            break;
        }
    }
    trace.final_state = lp.state;
    trace
}
