//! `controller.kind = "prescribed"` on a `flexible_arm`: the joints move along the scenario's
//! `reference` (one component per joint), every modal coordinate integrates freely, and the
//! recorded input `u` is the joint torque that realises the motion
//! (`flex_dyn::prescribed::PrescribedJoints`, issue 15 item 4). The output is each link's tip
//! deflection w(ℓᵢ) in that link's own, rotating frame; its reference is the undeformed arm
//! (zero), so `error` is −w and `max_error` the peak |w(ℓ)|.

use super::{
    coordinate_names_of, plant_of, ArmData, ArmPlantOf, FrictionModelSpec, MODES_PER_LINK,
};
use crate::families::{Experiment, Visit};
use crate::inputs::InputSignal;
use crate::reference::{self, Reference};
use crate::scenario::*;
use crate::setup::{c, err, start, Setup};
use crate::ScenarioError;
use flex_ctrl::laws::open_loop::OpenLoop;
use flex_ctrl::trajectory::Trajectory;
use flex_ctrl::ClosedLoop;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::prescribed::PrescribedJoints;
use flex_dyn::shape::LinkShapes;
use flex_dyn::State;

/// The simulated plant of a prescribed run: the arm (with its joint friction, which the
/// recorded torque then overcomes) driven by joint accelerations.
type Driven<T, const L: usize, const M: usize, const N: usize> =
    PrescribedJoints<ArmPlantOf<T, L, M, N>>;

/// The tip deflection of every link in its own frame (m).
fn tip_deflection<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    p: &Driven<T, L, M, N>,
    s: &State<T, N>,
) -> SVector<T, L> {
    let arm = p.plant().plant();
    SVector::from_fn(|i, _| arm.link_deflection(&s.q, i, arm.link_length(i)))
}

fn no_sensors<T: RealField + Copy, P, const N: usize>(_plant: &P, _s: &State<T, N>) {}

/// The sections a prescribed motion has no use for are errors rather than silently ignored:
/// no law reads sensors or an estimate, a torque added on a driven joint is absorbed by the
/// constraint, and the realising torque is not limited.
fn reject_unused(s: &Scenario, plant: &ArmData) -> Result<(), ScenarioError> {
    let why = [
        (
            s.controller.model.is_some(),
            "controller.model",
            "no law, so no model of its own",
        ),
        (
            s.estimator.is_some(),
            "estimator",
            "no law to run on an estimate",
        ),
        (s.sensors.is_some(), "sensors", "no law reads sensors"),
        (
            s.disturbance.is_some(),
            "disturbance",
            "a torque on a driven joint changes only the torque that realises the motion",
        ),
        (
            s.actuator.is_some(),
            "actuator",
            "the torque is whatever the motion needs; it is recorded, not limited",
        ),
    ];
    for (given, path, reason) in why {
        if given {
            return Err(err(
                path,
                format!("not read by controller.kind = \"prescribed\": {reason}"),
            ));
        }
    }
    if let Some(i) = plant
        .friction
        .iter()
        .position(|f| f.model == FrictionModelSpec::StickSlip)
    {
        return Err(err(
            format!("plant.joint_friction[{i}].model"),
            "\"stick_slip\" acts by impulses on a joint's rate, which a prescribed joint does \
             not have free; use the tanh model (its torque is added to the recorded one)",
        ));
    }
    Ok(())
}

/// The start state: the joints on the reference at t = 0 (position and rate), the modal
/// coordinates from `initial_state`. A joint value given there that differs is an error.
fn start_on_reference<T: RealField + Copy, const L: usize, const N: usize>(
    s: &Scenario,
    r: &Reference<T, L>,
) -> Result<State<T, N>, ScenarioError> {
    let mut x0 = start::<T, N>(s)?;
    let r0 = r.sample(c(0.0));
    for (name, given, on, values) in [
        ("q", s.initial_state.q.as_ref(), r0.position(), &mut x0.q),
        ("qd", s.initial_state.qd.as_ref(), r0.velocity(), &mut x0.qd),
    ] {
        for i in 0..L {
            let want: f64 = on[i].to_subset().unwrap_or(f64::NAN);
            if let Some(v) = given {
                if v[i] != want {
                    return Err(err(
                        format!("initial_state.{name}[{i}]"),
                        format!(
                            "a prescribed joint starts on its reference ({want} at t = 0), got {}",
                            v[i]
                        ),
                    ));
                }
            }
            values[i] = on[i];
        }
    }
    Ok(x0)
}

/// The prescribed run of the arm with L links and M modes per link (N = L (1 + M)).
fn run<T, V, const L: usize, const M: usize, const N: usize>(
    s: &Scenario,
    setup: &Setup,
    d: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    V: Visit<T>,
{
    let spec = crate::reference::required(s)?;
    if matches!(spec, ReferenceSpec::Line(_)) {
        return Err(err(
            "reference.kind",
            "a `line` is a Cartesian path; \"prescribed\" drives the joints: give a joint \
             trajectory (`spin_up`, `quintic`, `cubic`, `sinusoid`, `exponential`, …)",
        ));
    }
    let joints: Reference<T, L> = reference::build(spec, SVector::zeros())?;
    let x0 = start_on_reference::<T, L, N>(s, &joints)?;
    let plant = PrescribedJoints::new(plant_of::<T, L, M, N>(d, setup)?)
        .map_err(|e| err("controller.kind", e.requirement))?;
    let sense: fn(&Driven<T, L, M, N>, &State<T, N>) = no_sensors::<T, Driven<T, L, M, N>, N>;
    Ok(v.visit(Experiment {
        closed_loop: ClosedLoop::new(
            plant,
            OpenLoop::<L>,
            sense,
            x0,
            c(setup.period_s),
            setup.substeps,
            setup.method,
        )
        .with_input(InputSignal::prescribed(joints)),
        output: tip_deflection::<T, L, M, N>,
        reference: Reference::SetPoint(SVector::zeros()),
        coordinate_names: coordinate_names_of::<L, M>(),
        law_kind: "prescribed",
    }))
}

/// `controller.kind = "prescribed"`: the one-link arm at any of [`MODES_PER_LINK`] modes, the
/// two-link arm at the papers' 2.
pub(super) fn build<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    plant: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError> {
    reject_unused(s, plant)?;
    let modes = plant.modes_per_link;
    let field = "plant.modes_per_link";
    if !MODES_PER_LINK.contains(&modes) {
        return Err(err(
            field,
            format!(
                "must be {} to {}, got {modes}",
                MODES_PER_LINK.start(),
                MODES_PER_LINK.end()
            ),
        ));
    }
    if plant.links.len() == 2 {
        return match modes {
            2 => run::<T, V, 2, 2, 6>(s, setup, plant, v),
            _ => Err(err(
                field,
                format!(
                    "{modes} modes per link are built for the one-link arm only, got 2 links \
                     (the two-link arm has 2)"
                ),
            )),
        };
    }
    match modes {
        1 => run::<T, V, 1, 1, 2>(s, setup, plant, v),
        3 => run::<T, V, 1, 3, 4>(s, setup, plant, v),
        4 => run::<T, V, 1, 4, 5>(s, setup, plant, v),
        5 => run::<T, V, 1, 5, 6>(s, setup, plant, v),
        6 => run::<T, V, 1, 6, 7>(s, setup, plant, v),
        _ => run::<T, V, 1, 2, 3>(s, setup, plant, v),
    }
}
