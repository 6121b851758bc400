//! A fixed-rate closed loop: every control period the law reads the sensors and sets the
//! torque, held (zero-order hold) while the plant integrates a fixed number of sub-steps.

use flex_ctrl::ControlLaw;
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

/// Runs `law` on `plant` from `start`. `measure` turns the plant state into what the law's
/// sensors read at time t. Stops early, keeping everything computed so far, if the state stops
/// being finite.
pub fn run<T, P, L, const N: usize, const U: usize>(
    plant: &P,
    law: &L,
    measure: impl Fn(T, &State<T, N>) -> L::Sensors,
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
    let mut ctrl = law.initial_state();
    let mut s = start;
    for k in 0..timing.steps {
        let t = timing.control_period_s * flex_dyn::nalgebra::convert::<f64, T>(k as f64);
        let out = law.update(&mut ctrl, t, &measure(t, &s));
        trace.t.push(t);
        trace.state.push(s);
        trace.torque.push(out.torque);
        trace.terms.push(out.terms);
        match integrate(
            plant,
            timing.method,
            &s,
            &out.torque,
            timing.control_period_s,
            timing.substeps,
        ) {
            Ok(next) if next.is_finite() && out.torque.iter().all(|u| u.is_finite()) => s = next,
            _ => {
                trace.diverged_at = Some(t);
                break;
            }
        }
    }
    trace.final_state = s;
    trace
}
