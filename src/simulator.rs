//! A scenario stepped by the caller, one control period at a time (the MuJoCo
//! `mj_step` habit): run the scenario's law (`step`), or drive the plant with a torque from
//! outside (`step_with`: a Python controller, an RL agent, hardware in the loop), read the state
//! and the law's sensors between periods. Stepping the law one period at a time gives the
//! numbers `simulate` records, bit for bit: both step the same [`crate::run`] code.

use crate::families::{build, Experiment, Visit};
use crate::run::{f64_of, Run};
use crate::sensors::SensorChannels;
use crate::setup::Setup;
use crate::{FlexarmError, Scenario, ScenarioError};
use flex_ctrl::ControlLaw;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::Plant;

/// A steppable scenario, behind a trait object (its plant and law are the scenario's).
pub trait Stepper: Send {
    /// Back to the start state at t = 0 (law, noise generator and divergence flag reset).
    fn reset(&mut self);
    /// Up to `n` periods of the scenario's law; returns the periods done (fewer once the run
    /// diverges; then [`divergence`](Stepper::divergence) says when and why).
    fn step(&mut self, n: usize) -> usize;
    /// One period with the torque `u` (N m, one per actuator) held instead of the law's (plus
    /// the scenario's disturbance at the stage times). Err: `u` of the wrong length.
    fn step_with(&mut self, u: &[f64]) -> Result<bool, String>;
    /// Time of the current sample (s).
    fn time_s(&self) -> f64;
    /// Coordinates now.
    fn q(&self) -> Vec<f64>;
    /// Rates now.
    fn qd(&self) -> Vec<f64>;
    /// The controlled output now (the scenario's `tip`).
    fn output(&self) -> Vec<f64>;
    /// What the law's sensors read at the current sample, by channel (with the scenario's
    /// noise; the law stepped next reads the same values).
    fn sensors(&mut self) -> Vec<(&'static str, Vec<f64>)>;
    /// Actuators.
    fn actuators(&self) -> usize;
    /// Coordinate names.
    fn coordinate_names(&self) -> Vec<String>;
    /// `(time of the last good sample, reason)` once the run diverged.
    fn divergence(&self) -> Option<(f64, String)>;
}

struct Stepped<T, P, L, const N: usize, const U: usize, const Y: usize>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    run: Run<T, P, L, N, U, Y>,
    names: Vec<String>,
    stopped: Option<(f64, String)>,
}

impl<T, P, L, const N: usize, const U: usize, const Y: usize> Stepped<T, P, L, N, U, Y>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
    L::Sensors: SensorChannels<T>,
{
    fn period(&mut self, held: Option<SVector<T, U>>) -> bool {
        if self.stopped.is_some() {
            return false;
        }
        let t = f64_of(self.run.lp.time_s());
        let result = self
            .run
            .sample(held)
            .and_then(|smp| self.run.advance(&smp.held));
        match result {
            Ok(()) => true,
            Err(stop) => {
                self.stopped = Some((t, stop.describe()));
                false
            }
        }
    }
}

fn to_vec<T: RealField + Copy>(v: &[T]) -> Vec<f64> {
    v.iter().map(|x| f64_of(*x)).collect()
}

impl<T, P, L, const N: usize, const U: usize, const Y: usize> Stepper for Stepped<T, P, L, N, U, Y>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + Send,
    L: ControlLaw<T, U> + Send,
    L::Sensors: SensorChannels<T> + Send,
    L::State: Send,
{
    fn reset(&mut self) {
        self.run.reset();
        self.stopped = None;
    }
    fn step(&mut self, n: usize) -> usize {
        let mut done = 0;
        while done < n && self.period(None) {
            done += 1;
        }
        done
    }
    fn step_with(&mut self, u: &[f64]) -> Result<bool, String> {
        if u.len() != U {
            return Err(format!(
                "u: expected {U} torques (one per actuator), got {}",
                u.len()
            ));
        }
        let held = SVector::<T, U>::from_fn(|i, _| crate::setup::c(u[i]));
        Ok(self.period(Some(held)))
    }
    fn time_s(&self) -> f64 {
        f64_of(self.run.lp.time_s())
    }
    fn q(&self) -> Vec<f64> {
        to_vec(self.run.lp.state.q.as_slice())
    }
    fn qd(&self) -> Vec<f64> {
        to_vec(self.run.lp.state.qd.as_slice())
    }
    fn output(&self) -> Vec<f64> {
        let y = (self.run.output)(&self.run.lp.plant, &self.run.lp.state);
        to_vec(y.as_slice())
    }
    fn sensors(&mut self) -> Vec<(&'static str, Vec<f64>)> {
        let mut x = self.run.sensors().clone();
        L::Sensors::CHANNELS
            .iter()
            .enumerate()
            .map(|(i, name)| (*name, to_vec(x.channel_mut(i))))
            .collect()
    }
    fn actuators(&self) -> usize {
        U
    }
    fn coordinate_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn divergence(&self) -> Option<(f64, String)> {
        self.stopped.clone()
    }
}

struct Boxed<'a> {
    setup: &'a Setup,
}

impl<T: RealField + Copy> Visit<T> for Boxed<'_> {
    type Output = Result<Box<dyn Stepper>, ScenarioError>;
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<T, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<T, N, U> + Send + 'static,
        L: ControlLaw<T, U> + Send + 'static,
        L::Sensors: SensorChannels<T> + Send,
        L::State: Send,
    {
        let names = e.coordinate_names.clone();
        Ok(Box::new(Stepped {
            run: Run::new(e, self.setup)?,
            names,
            stopped: None,
        }))
    }
}

/// The scenario `s` as a [`Stepper`] at its start (f64). `duration_s` bounds nothing here:
/// the caller steps as long as it likes.
pub fn stepper(s: &Scenario) -> Result<Box<dyn Stepper>, FlexarmError> {
    crate::api::guarded(|| {
        let setup = Setup::new(s)?;
        Ok(build::<f64, _>(s, &setup, Boxed { setup: &setup })??)
    })
}
