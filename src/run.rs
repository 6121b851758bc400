//! One control period of a scenario's experiment — sensors (with the scenario's noise), law,
//! the checks that end a run, plant — shared by the recorder behind `simulate` and by the
//! steppable [`crate::simulator`], so stepping one period at a time gives the numbers a whole
//! run records, bit for bit.

use crate::families::{Experiment, ScenarioLoop};
use crate::reference::Reference;
use crate::sensors::{Noise, SensorChannels};
use crate::setup::Setup;
use crate::ScenarioError;
use flex_ctrl::trajectory::Trajectory;
use flex_ctrl::{ControlLaw, Output};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{Plant, State};

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The torque was not finite.
    TorqueNotFinite,
    /// The output, reference, error or energy was not finite.
    RecordNotFinite,
    /// A coordinate or rate left `metrics.divergence_bound`.
    Bound {
        /// `q` or `qd`.
        what: &'static str,
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
        /// The bound.
        bound: f64,
    },
    /// The integration failed (mass matrix not positive definite, state not finite).
    Integration,
}

impl Stop {
    /// What happened, for `SimResult::diverged_reason`.
    pub fn describe(&self) -> String {
        match self {
            Self::TorqueNotFinite => "the torque is not finite".into(),
            Self::RecordNotFinite => "the output, reference, error or energy is not finite".into(),
            Self::Bound {
                what,
                index,
                value,
                bound,
            } => format!(
                "|{what}[{index}]| = {:.3e} beyond metrics.divergence_bound = {bound:e}",
                value.abs()
            ),
            Self::Integration => {
                "the integration failed (state not finite or mass matrix not positive definite)"
                    .into()
            }
        }
    }
}

/// One recorded sample: the state at t (in the loop), what the law did, the output.
pub(crate) struct Sampled<T: RealField + Copy, const U: usize, const Y: usize, Terms> {
    pub t: T,
    /// The law's output (`None` when the torque came from outside).
    pub law: Option<Output<T, U, Terms>>,
    /// The law's command, held over the period.
    pub held: SVector<T, U>,
    /// The torque applied at t: the command plus the time input there (for a plant driven by
    /// another input, the torque that realises it: `Plant::input_torque`).
    pub applied: SVector<T, U>,
    /// The plant's input at t: the command plus the time input there (the torque itself on
    /// every torque-driven plant; the joint accelerations of a prescribed-motion run).
    pub input: SVector<T, U>,
    pub y: SVector<T, Y>,
    pub yr: SVector<T, Y>,
    pub e: SVector<T, Y>,
    pub energy: f64,
}

pub(crate) fn f64_of<T: RealField + Copy>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}

/// A scenario's loop with its noise, output and reference.
pub(crate) struct Run<T, P, L, const N: usize, const U: usize, const Y: usize>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    pub lp: ScenarioLoop<T, P, L, N, U>,
    pub output: fn(&P, &State<T, N>) -> SVector<T, Y>,
    pub reference: Reference<T, Y>,
    noise: Option<Noise>,
    /// The noise generator at the start (what a reset returns to).
    noise_start: Option<Noise>,
    /// The current sample's reading, once taken (so that looking at it and stepping the law
    /// use one draw of the noise).
    pending: Option<L::Sensors>,
    bound: f64,
}

impl<T, P, L, const N: usize, const U: usize, const Y: usize> Run<T, P, L, N, U, Y>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
    L::Sensors: SensorChannels<T>,
{
    pub fn new(e: Experiment<T, P, L, N, U, Y>, setup: &Setup) -> Result<Self, ScenarioError> {
        let noise = match &setup.sensors {
            Some(spec) => Some(Noise::new(spec, L::Sensors::CHANNELS, e.law_kind)?),
            None => None,
        };
        Ok(Self {
            lp: e.closed_loop,
            output: e.output,
            reference: e.reference,
            noise_start: noise.clone(),
            noise,
            pending: None,
            bound: setup.divergence_bound,
        })
    }

    /// Back to the start state at t = 0, law and noise generator reset.
    pub fn reset(&mut self) {
        self.lp.reset();
        self.noise = self.noise_start.clone();
        self.pending = None;
    }

    /// What the law's sensors read at the current sample (with the scenario's noise).
    pub fn sensors(&mut self) -> &L::Sensors {
        let x = self.take_sensors();
        self.pending.insert(x)
    }

    /// The current sample's reading, once: the one [`sensors`](Self::sensors) showed, or a
    /// fresh draw.
    fn take_sensors(&mut self) -> L::Sensors {
        match self.pending.take() {
            Some(x) => x,
            None => self.read(),
        }
    }

    fn read(&mut self) -> L::Sensors {
        let mut x = self.lp.sensors();
        if let Some(n) = self.noise.as_mut() {
            n.apply(&mut x);
        }
        x
    }

    fn within_bound(&self) -> Result<(), Stop> {
        for (what, v) in [("q", &self.lp.state.q), ("qd", &self.lp.state.qd)] {
            for (index, x) in v.iter().enumerate() {
                let value = f64_of(*x);
                // NaN passes here and is caught as not finite by the record check.
                if value.abs() > self.bound {
                    return Err(Stop::Bound {
                        what,
                        index,
                        value,
                        bound: self.bound,
                    });
                }
            }
        }
        Ok(())
    }

    /// The control half of the current period with the law (`held = None`) or with a torque
    /// from outside, and the checks that end a run.
    pub fn sample(
        &mut self,
        held: Option<SVector<T, U>>,
    ) -> Result<Sampled<T, U, Y, L::Terms>, Stop> {
        self.within_bound()?;
        let t = self.lp.time_s();
        let (law, held) = match held {
            None => {
                let sensors = self.take_sensors();
                let out = self.lp.control(&sensors);
                let torque = out.torque;
                (Some(out), torque)
            }
            Some(u) => {
                // A controller outside drives the plant: the law's sample is skipped.
                self.pending = None;
                (None, u)
            }
        };
        if !held.iter().all(|u| u.is_finite()) {
            return Err(Stop::TorqueNotFinite);
        }
        let input = self.lp.applied(&held);
        // An evaluation that fails (M not positive definite) records NaN, which ends the run
        // below as not finite.
        let applied = self
            .lp
            .plant
            .input_torque(&self.lp.state.q, &self.lp.state.qd, &input)
            .unwrap_or_else(|_| SVector::repeat(crate::setup::c(f64::NAN)));
        let y = (self.output)(&self.lp.plant, &self.lp.state);
        let yr = self.reference.sample(t).position();
        let e = yr - y;
        let energy = f64_of(self.lp.plant.total_energy(&self.lp.state));
        let ok = applied.iter().all(|u| u.is_finite())
            && energy.is_finite()
            && y.iter()
                .chain(yr.iter())
                .chain(e.iter())
                .all(|x| x.is_finite());
        if !ok {
            return Err(Stop::RecordNotFinite);
        }
        Ok(Sampled {
            t,
            law,
            held,
            applied,
            input,
            y,
            yr,
            e,
            energy,
        })
    }

    /// The plant half: one period with `held` (plus the time input at the stage times).
    pub fn advance(&mut self, held: &SVector<T, U>) -> Result<(), Stop> {
        self.pending = None;
        self.lp.advance(held).map_err(|_| Stop::Integration)
    }
}
