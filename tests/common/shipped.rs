//! The shipped scenarios in the paper-experiment tests. Every experiment is defined once, in
//! its scenario file (`python/flexarm/scenarios/`, embedded by `flexarm::shipped`): a test
//! loads it by name, makes a variant by editing the loaded scenario, runs it with
//! `flexarm::simulate` and reads the record back here. [`parts`] gives the typed plant, law,
//! reference, start state and timing a scenario builds, for the model facts a test computes
//! along a run and for a law of the test's own run on the scenario's plant.
//!
//! Included by the tests that use it with `#[path = "common/shipped.rs"] mod shipped;`.
#![allow(dead_code)] // each test binary uses a different subset of the helpers

use flex_ctrl::ControlLaw;
use flex_dyn::nalgebra::SVector;
use flex_dyn::{Plant, State};
use flexarm::closed_loop::LoopTiming;
use flexarm::families::{build, Experiment, Visit};
use flexarm::sensors::SensorChannels;
use flexarm::setup::Setup;
use flexarm::{Scenario, SimResult, Table};
use std::any::{type_name, Any};

/// The shipped scenario `name`, parsed.
pub fn scenario(name: &str) -> Scenario {
    flexarm::shipped::scenario(name).unwrap_or_else(|e| panic!("shipped scenario `{name}`: {e}"))
}

fn label(s: &Scenario) -> &str {
    s.name.as_deref().unwrap_or("scenario")
}

/// Runs `s`, which must be valid; a divergence is part of the result.
pub fn run(s: &Scenario) -> SimResult {
    flexarm::simulate(s).unwrap_or_else(|e| panic!("{}: {e}", label(s)))
}

/// Runs `s` and asserts it did not diverge.
pub fn run_finite(s: &Scenario) -> SimResult {
    let r = run(s);
    assert!(!r.diverged, "{} diverged at {:?}", label(s), r.diverged_at);
    r
}

/// Row `i` of `table` as a vector of its `D` columns.
pub fn row<const D: usize>(table: &Table, i: usize) -> SVector<f64, D> {
    assert_eq!(table.columns, D, "table of {} columns", table.columns);
    SVector::from_column_slice(table.row(i))
}

/// Every row of `table` as a vector.
pub fn rows<const D: usize>(table: &Table) -> impl Iterator<Item = SVector<f64, D>> + '_ {
    (0..table.rows()).map(move |i| row(table, i))
}

/// The plant state at sample `i`.
pub fn state<const N: usize>(r: &SimResult, i: usize) -> State<f64, N> {
    State::new(row(&r.q, i), row(&r.qd, i))
}

/// The plant state at every sample.
pub fn states<const N: usize>(r: &SimResult) -> impl Iterator<Item = State<f64, N>> + '_ {
    (0..r.t.len()).map(move |i| state(r, i))
}

/// Index of the last sample (t = duration unless the run diverged).
pub fn last(r: &SimResult) -> usize {
    assert!(!r.t.is_empty(), "no samples");
    r.t.len() - 1
}

/// Indices of the samples with t in [t0, t1], 1 ns of slack at both ends.
pub fn window(r: &SimResult, t0: f64, t1: f64) -> impl Iterator<Item = usize> + '_ {
    (0..r.t.len()).filter(move |&i| r.t[i] >= t0 - 1e-9 && r.t[i] <= t1 + 1e-9)
}

/// The column of q of the coordinate `name` (`theta1`, `delta`, …).
pub fn coordinate<'a>(r: &'a SimResult, name: &str) -> impl Iterator<Item = f64> + 'a {
    let j = r
        .coordinate_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no coordinate `{name}` in {:?}", r.coordinate_names));
    (0..r.q.rows()).map(move |i| r.q.row(i)[j])
}

/// The recorded law term `name` (`unsaturated` or one of the law's `NamedTerms`).
pub fn term<'a>(r: &'a SimResult, name: &str) -> &'a Table {
    r.terms.get(name).unwrap_or_else(|| {
        panic!(
            "no term `{name}`; recorded: {:?}",
            r.terms.keys().collect::<Vec<_>>()
        )
    })
}

/// What a scenario builds, typed on request: [`Parts::plant`], [`Parts::law`],
/// [`Parts::reference`] and [`Parts::start`] name the type they expect and panic naming it
/// if the scenario built another.
pub struct Parts {
    plant: Box<dyn Any>,
    law: Box<dyn Any>,
    reference: Box<dyn Any>,
    start: Box<dyn Any>,
    /// The scenario's timing, with `steps` its sample count (t = 0 … duration, the samples
    /// `simulate` records), for a run of the test's own law with `flexarm::closed_loop::run`.
    pub timing: LoopTiming<f64>,
}

fn typed<'a, X: 'static>(b: &'a dyn Any, what: &str) -> &'a X {
    b.downcast_ref::<X>()
        .unwrap_or_else(|| panic!("the scenario's {what} is not a {}", type_name::<X>()))
}

impl Parts {
    /// The simulated plant.
    pub fn plant<P: 'static>(&self) -> &P {
        typed(self.plant.as_ref(), "plant")
    }
    /// The control law, as configured (on the controller's model).
    pub fn law<L: 'static>(&self) -> &L {
        typed(self.law.as_ref(), "law")
    }
    /// The reference of the controlled output (`flexarm::reference::Reference<f64, Y>`).
    pub fn reference<R: 'static>(&self) -> &R {
        typed(self.reference.as_ref(), "reference")
    }
    /// The start state.
    pub fn start<const N: usize>(&self) -> State<f64, N> {
        *typed::<State<f64, N>>(self.start.as_ref(), "start state")
    }
}

struct Take {
    samples: usize,
}

impl Visit<f64> for Take {
    type Output = Parts;
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<f64, P, L, N, U, Y>,
    ) -> Parts
    where
        P: Plant<f64, N, U> + 'static,
        L: ControlLaw<f64, U> + 'static,
        L::Sensors: SensorChannels<f64>,
    {
        let lp = e.closed_loop;
        Parts {
            timing: LoopTiming {
                control_period_s: lp.period_s,
                substeps: lp.substeps,
                method: lp.method,
                steps: self.samples,
            },
            plant: Box::new(lp.plant),
            law: Box::new(lp.law),
            reference: Box::new(e.reference),
            start: Box::new(lp.start),
        }
    }
}

/// The typed plant, law, reference, start state and timing `s` builds (what `simulate` runs).
pub fn parts(s: &Scenario) -> Parts {
    let setup = Setup::new(s).unwrap_or_else(|e| panic!("{}: {e}", label(s)));
    build::<f64, _>(
        s,
        &setup,
        Take {
            samples: setup.samples(),
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", label(s)))
}
