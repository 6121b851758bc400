//! The flexible arm's laws on a state estimate (`estimator`, `crate::estimator`): the same
//! law, wrapped in the measurement chain and the observer, in the same experiment.

use super::{arm, coordinate_names, plant, ArmData, ArmPlant};
use crate::estimator::law::{TipFromKinematics, TrueState};
use crate::estimator::{wrap, EstimatorSpec, Parts};
use crate::families::{Experiment, Visit};
use crate::reference::Reference;
use crate::scenario::Scenario;
use crate::setup::Setup;
use crate::ScenarioError;
use flex_ctrl::laws::cheong_chung_youm::TipSensors;
use flex_ctrl::laws::deluca_siciliano::JointSensors;
use flex_ctrl::laws::feliu_nested_loops::ArmSensors as FeliuSensors;
use flex_ctrl::observer::FromEstimate;
use flex_ctrl::time::Instant;
use flex_ctrl::{ControlLaw, Output, StateVector};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::State;

fn true_state<T: RealField + Copy, const L: usize, const N: usize>(
    _p: &ArmPlant<T, L, N>,
    s: &State<T, N>,
) -> TrueState<T, N> {
    TrueState(*s)
}

/// What the experiment around an estimated law keeps of the full-state one.
pub(super) struct Around<T: RealField + Copy, const L: usize, const N: usize, const Y: usize> {
    pub start: State<T, N>,
    pub output: fn(&ArmPlant<T, L, N>, &State<T, N>) -> SVector<T, Y>,
    pub reference: Reference<T, Y>,
    pub law_kind: &'static str,
}

/// `law` on the estimate of `spec`, visited as the scenario's experiment.
#[allow(clippy::too_many_arguments)] // the family's parts, passed through once
pub(super) fn visit<T, V, Law, const L: usize, const N: usize, const X: usize, const Y: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &EstimatorSpec,
    plant_data: &ArmData,
    model_data: &ArmData,
    law: Law,
    around: Around<T, L, N, Y>,
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    V: Visit<T>,
    Law: ControlLaw<T, L> + Send + 'static,
    Law::Sensors: FromEstimate<T, X>,
    Law::State: StateVector<T> + Send,
{
    let parts = Parts {
        arm_f64: arm::<f64, L, N>(plant_data)?,
        plant_dual: plant::<crate::linear::dual::D, L, N>(plant_data, setup)?,
        arm: plant::<T, L, N>(plant_data, setup)?,
        model: arm::<T, L, N>(model_data)?,
        joints: L,
        start: around.start,
    };
    let measured = wrap::<T, _, _, _, _, Law, N, X, L>(s, setup, spec, parts, law)?;
    Ok(v.visit(Experiment {
        closed_loop: crate::families::closed_loop(
            s,
            setup,
            plant::<T, L, N>(plant_data, setup)?,
            measured,
            true_state::<T, L, N>,
            around.start,
        )?,
        output: around.output,
        reference: around.reference,
        coordinate_names: coordinate_names::<L>(),
        law_kind: around.law_kind,
    }))
}

/// A Cartesian law reading the tip on the estimate: the tip from the controller's model's
/// kinematics at the estimated θ, δ (no tip sensor).
pub(super) fn tip_from_kinematics<T, Law>(
    law: Law,
    model_data: &ArmData,
) -> Result<TipFromKinematics<Law, super::Arm<T, 2, 6>>, ScenarioError>
where
    T: RealField + Copy,
    Law: ControlLaw<T, 2, Sensors = TipSensors<T>>,
{
    Ok(TipFromKinematics {
        law,
        arm: arm::<T, 2, 6>(model_data)?,
    })
}

/// A Feliu law (its sensors: motor angle, motor rate, tip angle) run on the estimate of the
/// one-link arm: θ and θ̇ as estimated, the tip angle `atan2(y_tip, x_tip)` from the
/// controller's model's kinematics at the estimated θ, δ — the same quantity the full-state
/// loop hands the law from the simulated tip, here with no tip sensor.
#[derive(Debug, Clone)]
pub(super) struct FeliuOnJoints<Law, A> {
    pub law: Law,
    pub arm: A,
}

impl<T, Law> ControlLaw<T, 1> for FeliuOnJoints<Law, super::Arm<T, 1, 3>>
where
    T: RealField + Copy,
    Law: ControlLaw<T, 1, Sensors = FeliuSensors<T>>,
{
    type Sensors = JointSensors<T, 1, 2>;
    type State = Law::State;
    type Terms = Law::Terms;

    fn initial_state(&self) -> Law::State {
        self.law.initial_state()
    }

    fn update(
        &self,
        state: &mut Law::State,
        now: Instant<T>,
        s: &JointSensors<T, 1, 2>,
    ) -> Output<T, 1, Law::Terms> {
        // q = (θ, δ₁, δ₂): deflection_m[(j, 0)] is δ_(j+1).
        let q = SVector::<T, 3>::new(
            s.theta_rad[0],
            s.deflection_m[(0, 0)],
            s.deflection_m[(1, 0)],
        );
        let tip = self.arm.tip_position(&q);
        let sensors = FeliuSensors {
            motor_angle_rad: s.theta_rad[0],
            motor_rate_rad_s: s.theta_rate_rad_s[0],
            tip_angle_rad: tip.y.atan2(tip.x),
        };
        self.law.update(state, now, &sensors)
    }

    fn reset(&self, state: &mut Law::State) {
        self.law.reset(state);
    }
}
