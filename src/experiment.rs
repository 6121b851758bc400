//! A shipped experiment as a closed loop stepped one control period at a time, chosen by name
//! at run time: what the tools that sweep every experiment use (jitter, instruction counts,
//! sub-step convergence, final states). Benchmarks and the allocation test take the typed loop
//! instead, through [`crate::families::build`] and a [`Visit`] of their own.

use crate::families::{build, Experiment, Visit};
use crate::sensors::SensorChannels;
use crate::setup::{c, Setup};
use crate::{shipped, ScenarioError};
use flex_ctrl::{ClosedLoop, ControlLaw};
use flex_dyn::nalgebra::RealField;
use flex_dyn::random::SplitMix64;
use flex_dyn::{Method, Plant, State};

/// A closed loop behind a trait object.
pub trait Steppable {
    /// One control period; false if the torque or the state stopped being finite (then
    /// nothing changed).
    fn step(&mut self) -> bool;
    /// Back to the start state.
    fn reset(&mut self);
    /// Restart from the reproducible random state number `index` ([`random_state`]).
    fn randomize(&mut self, index: u64);
    /// The plant state now, as f64 (q then q̇).
    fn state_f64(&self) -> Vec<f64>;
    /// Plant integration sub-steps per control period.
    fn substeps(&self) -> usize;
    /// Changes the plant integration sub-steps per control period (for convergence studies).
    fn set_substeps(&mut self, substeps: usize);
    /// The plant integration method.
    fn method(&self) -> Method;
    /// Changes the plant integration method (for convergence studies).
    fn set_method(&mut self, method: Method);
}

/// A reproducible random state around `start`: every coordinate moved by up to ±0.05 (rad or
/// m), every rate by up to ±0.1 (rad/s or m/s), from the project's generator seeded by `index`.
pub fn random_state<T: RealField + Copy, const N: usize>(
    start: &State<T, N>,
    index: u64,
) -> State<T, N> {
    let mut rng = SplitMix64::new(index.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x5EED);
    let mut s = *start;
    for k in 0..N {
        s.q[k] += c::<T>(0.05 * rng.symmetric());
        s.qd[k] += c::<T>(0.1 * rng.symmetric());
    }
    s
}

impl<T, P, L, S, D, const N: usize, const U: usize> Steppable for ClosedLoop<T, P, L, N, U, S, D>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
    S: Fn(&P, &State<T, N>) -> L::Sensors,
    D: flex_dyn::TimeInput<T, U>,
{
    fn step(&mut self) -> bool {
        ClosedLoop::step(self).is_ok()
    }
    fn reset(&mut self) {
        ClosedLoop::reset(self);
    }
    fn randomize(&mut self, index: u64) {
        let s = random_state(&self.start, index);
        self.set_state(s);
    }
    fn state_f64(&self) -> Vec<f64> {
        self.state
            .q
            .iter()
            .chain(self.state.qd.iter())
            .map(|x| x.to_subset().unwrap_or(f64::NAN))
            .collect()
    }
    fn substeps(&self) -> usize {
        self.substeps
    }
    fn set_substeps(&mut self, substeps: usize) {
        self.substeps = substeps;
    }
    fn method(&self) -> Method {
        self.method
    }
    fn set_method(&mut self, method: Method) {
        self.method = method;
    }
}

struct Boxed;

impl<T: RealField + Copy> Visit<T> for Boxed {
    type Output = Box<dyn Steppable>;
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<T, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<T, N, U> + 'static,
        L: ControlLaw<T, U> + 'static,
        L::Sensors: SensorChannels<T>,
    {
        Box::new(e.closed_loop)
    }
}

/// The closed loop of the shipped scenario `name` in f64, at its start state.
pub fn by_name(name: &str) -> Result<Box<dyn Steppable>, ScenarioError> {
    let s = shipped::scenario(name)?;
    let setup = Setup::new(&s)?;
    build::<f64, _>(&s, &setup, Boxed)
}

/// The closed loop of the shipped scenario `name` in f32 (as a firmware build would run it).
pub fn by_name_f32(name: &str) -> Result<Box<dyn Steppable>, ScenarioError> {
    let s = shipped::scenario(name)?;
    let setup = Setup::new(&s)?;
    build::<f32, _>(&s, &setup, Boxed)
}

/// Builds the shipped scenario `name` in `T` and hands its typed experiment to `visitor`.
pub fn visit_shipped<T: RealField + Copy, V: Visit<T>>(
    name: &str,
    visitor: V,
) -> Result<V::Output, ScenarioError> {
    let s = shipped::scenario(name)?;
    let setup = Setup::new(&s)?;
    build::<T, _>(&s, &setup, visitor)
}
