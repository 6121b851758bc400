//! One module per plant family. Each owns its scenario spec types, its presets, the table that
//! places its constructors' rejected fields at scenario paths, and the construction of its laws;
//! [`build`] hands the typed closed loop a scenario describes to a [`Visit`] — the recorder of
//! `simulate`, a benchmark, the allocation test or the instruction counter — so every front end
//! runs the same loop, monomorphized for its plant and law.

pub mod elastic_joint;
pub mod flexible_arm;
pub mod two_segment;

use crate::reference::Reference;
use crate::scenario::{PlantSpec, Scenario};
use crate::sensors::SensorChannels;
use crate::setup::Setup;
use crate::ScenarioError;
use flex_ctrl::{ClosedLoop, ControlLaw};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{Plant, State};

/// A scenario's experiment, typed: the closed loop, what it controls and what it tracks.
pub struct Experiment<T, P, L, const N: usize, const U: usize, const Y: usize>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    /// The closed loop at its start state.
    pub closed_loop: ClosedLoop<T, P, L, N, U>,
    /// The controlled output (`SimResult::tip`) from the plant and its state.
    pub output: fn(&P, &State<T, N>) -> SVector<T, Y>,
    /// What the output tracks.
    pub reference: Reference<T, Y>,
    /// Names of the coordinates of q (`theta1`, `delta11`, …).
    pub coordinate_names: Vec<String>,
    /// The controller kind (`deluca_siciliano`, …).
    pub law_kind: &'static str,
}

/// What to do with a scenario's typed experiment (one generic call per plant and law).
pub trait Visit<T: RealField + Copy> {
    /// What the visit returns.
    type Output;
    /// Takes the experiment.
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        experiment: Experiment<T, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<T, N, U> + 'static,
        L: ControlLaw<T, U> + 'static,
        L::Sensors: SensorChannels<T>;
}

/// Builds the experiment of `s` (timing `setup`, from [`Setup::new`]) in the scalar `T` and
/// hands it to `visitor`. Every scenario error the constructors can raise is returned here,
/// before anything runs.
pub fn build<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    visitor: V,
) -> Result<V::Output, ScenarioError> {
    match &s.plant {
        PlantSpec::FlexibleArm(p) => flexible_arm::build(s, setup, p, visitor),
        PlantSpec::TwoSegment(p) => two_segment::build(s, setup, p, visitor),
        PlantSpec::SingleLinkElasticJoint(p) => {
            elastic_joint::build_single_link(s, setup, p, visitor)
        }
        PlantSpec::TwoLinkElasticJoint(p) => elastic_joint::build_two_link(s, setup, p, visitor),
    }
}
