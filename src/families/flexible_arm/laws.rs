//! The laws of the flexible arm: De Luca–Siciliano (seed 001), Cheong–Chung–Youm (seed 000)
//! and Feliu–Rattan–Brown (seed 003), each with the table that places its constructor's
//! rejected fields at scenario paths.

use super::{arm, coordinate_names, estimated, plant, ArmData, ArmPlant};
use crate::families::{Experiment, Visit};
use crate::reference::{self, Reference};
use crate::scenario::*;
use crate::setup::{at, c, err, limits, param, start, vector, Setup};
use crate::ScenarioError;
use flex_ctrl::laws::cheong_chung_youm::{CartesianGains, CheongChungYoum, TipSensors};
use flex_ctrl::laws::deluca_siciliano::{
    DeLucaSiciliano, DeLucaSicilianoTracking, GravityCompensation, JointSensors, SET_POINT_FIELD,
};
use flex_ctrl::laws::feliu_joint_pid::JointPid;
use flex_ctrl::laws::feliu_nested_loops::{
    field as feliu_field, ArmSensors as FeliuSensors, Bandwidth, FeliuNestedLoops, JointPd,
    NestedLoopDesign,
};
use flex_ctrl::laws::joint_pd::TrackingJointPd;
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{ParamError, Plant, State};

fn joint_sensors<T: RealField + Copy, const L: usize, const N: usize>(
    _p: &ArmPlant<T, L, N>,
    s: &State<T, N>,
) -> JointSensors<T, L, 2> {
    JointSensors::from_coordinates(&s.q, &s.qd)
}

fn joint_angles<T: RealField + Copy, const L: usize, const N: usize>(
    _p: &ArmPlant<T, L, N>,
    s: &State<T, N>,
) -> SVector<T, L> {
    SVector::from_fn(|i, _| s.q[i])
}

/// Seed 001: the joint PD + gravity feedforward (eq. 8 constant, eq. 30 configuration).
/// Output: the joint angles θ.
pub(super) fn deluca_siciliano<T, V, const L: usize, const N: usize, const X: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &DeLucaSicilianoSpec,
    plant_data: &ArmData,
    model_data: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    V: Visit<T>,
{
    let p = plant::<T, L, N>(plant_data, setup)?;
    let m = arm::<T, L, N>(model_data)?;
    let kp = vector::<T, L>("controller.kp", &spec.kp)?;
    let kd = vector::<T, L>("controller.kd", &spec.kd)?;
    let compensation = match spec.gravity_compensation {
        GravityCompensationSpec::Constant => GravityCompensation::Constant,
        GravityCompensationSpec::Configuration => GravityCompensation::Configuration,
    };
    if !matches!(reference::required(s)?, ReferenceSpec::SetPoint(_)) {
        // A trajectory of the joint angles: the tracking form (θ_d(t), θ̇_d(t)).
        let x0 = start::<T, N>(s)?;
        let r: Reference<T, L> =
            reference::build(reference::required(s)?, joint_angles::<T, L, N>(&p, &x0))?;
        let law =
            DeLucaSicilianoTracking::<T, L, 2, N, _>::new(m, kp, kd, r, compensation, limits(s)?)
                .map_err(|e| param("controller", e))?;
        if let Some(e) = &s.estimator {
            let around = estimated::Around {
                start: x0,
                output: joint_angles::<T, L, N>,
                reference: r,
                law_kind: "deluca_siciliano",
            };
            return estimated::visit::<T, V, _, L, N, X, L>(
                s, setup, e, plant_data, model_data, law, around, v,
            );
        }
        return Ok(v.visit(Experiment {
            closed_loop: crate::families::closed_loop(
                s,
                setup,
                p,
                law,
                joint_sensors::<T, L, N>,
                x0,
            )?,
            output: joint_angles::<T, L, N>,
            reference: r,
            coordinate_names: coordinate_names::<L>(),
            law_kind: "deluca_siciliano",
        }));
    }
    let theta_des = reference::set_point::<T, L>(s)?;
    let law = DeLucaSiciliano::<T, L, 2, N>::new(m, kp, kd, theta_des, compensation, limits(s)?)
        .map_err(|e| match e.field {
            SET_POINT_FIELD => param(
                "reference",
                ParamError {
                    field: "position",
                    ..e
                },
            ),
            _ => param("controller", e),
        })?;
    if let Some(e) = &s.estimator {
        let around = estimated::Around {
            start: start::<T, N>(s)?,
            output: joint_angles::<T, L, N>,
            reference: Reference::SetPoint(theta_des),
            law_kind: "deluca_siciliano",
        };
        return estimated::visit::<T, V, _, L, N, X, L>(
            s, setup, e, plant_data, model_data, law, around, v,
        );
    }
    Ok(v.visit(Experiment {
        closed_loop: crate::families::closed_loop(
            s,
            setup,
            p,
            law,
            joint_sensors::<T, L, N>,
            start::<T, N>(s)?,
        )?,
        output: joint_angles::<T, L, N>,
        reference: Reference::SetPoint(theta_des),
        coordinate_names: coordinate_names::<L>(),
        law_kind: "deluca_siciliano",
    }))
}

fn tip_sensors<T: RealField + Copy>(p: &ArmPlant<T, 2, 6>, s: &State<T, 6>) -> TipSensors<T> {
    TipSensors {
        theta_rad: s.q.fixed_rows::<2>(0).into_owned(),
        theta_rate_rad_s: s.qd.fixed_rows::<2>(0).into_owned(),
        tip_position_m: p.plant().tip_position(&s.q),
    }
}

fn tip_position<T: RealField + Copy>(p: &ArmPlant<T, 2, 6>, s: &State<T, 6>) -> SVector<T, 2> {
    p.plant().tip_position(&s.q)
}

/// Seed 000 eq. 5: the Cartesian nonlinear PD on the two-link arm. Output: the real tip
/// position (m).
pub(super) fn cheong_chung_youm<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &CheongChungYoumSpec,
    plant_data: &ArmData,
    model_data: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let p = plant::<T, 2, 6>(plant_data, setup)?;
    let m = arm::<T, 2, 6>(model_data)?;
    let gains = CartesianGains {
        kp_n_m: vector::<T, 2>("controller.kp_n_m", &spec.kp_n_m)?,
        kv_n_s_m: vector::<T, 2>("controller.kv_n_s_m", &spec.kv_n_s_m)?,
        epsilon: c(spec.epsilon),
    };
    let x0 = start::<T, 6>(s)?;
    let reference: Reference<T, 2> =
        reference::build(reference::required(s)?, p.plant().tip_position(&x0.q))?;
    // The gains are the controller's own fields: the law's per-axis errors drop their group.
    let law = CheongChungYoum::new(m, gains, reference, limits(s)?)
        .map_err(|e| param("controller", ParamError { group: "", ..e }))?;
    if let Some(e) = &s.estimator {
        let around = estimated::Around {
            start: x0,
            output: tip_position::<T>,
            reference,
            law_kind: "cheong_chung_youm",
        };
        let law = estimated::tip_from_kinematics(law, model_data)?;
        return estimated::visit::<T, V, _, 2, 6, 12, 2>(
            s, setup, e, plant_data, model_data, law, around, v,
        );
    }
    Ok(v.visit(Experiment {
        closed_loop: crate::families::closed_loop(s, setup, p, law, tip_sensors::<T>, x0)?,
        output: tip_position::<T>,
        reference,
        coordinate_names: coordinate_names::<2>(),
        law_kind: "cheong_chung_youm",
    }))
}

fn tip_angle<T: RealField + Copy>(p: &ArmPlant<T, 1, 3>, s: &State<T, 3>) -> T {
    let tip = p.plant().tip_position(&s.q);
    tip.y.atan2(tip.x)
}

fn feliu_sensors<T: RealField + Copy>(p: &ArmPlant<T, 1, 3>, s: &State<T, 3>) -> FeliuSensors<T> {
    FeliuSensors {
        motor_angle_rad: s.q[0],
        motor_rate_rad_s: s.qd[0],
        tip_angle_rad: tip_angle(p, s),
    }
}

fn feliu_output<T: RealField + Copy>(p: &ArmPlant<T, 1, 3>, s: &State<T, 3>) -> SVector<T, 1> {
    SVector::<T, 1>::new(tip_angle(p, s))
}

/// Where a Feliu design's rejected field sits in the scenario: the sample period is the rate,
/// the motor inertia and the first mode come from the controller's arm model, the limit from
/// the actuator, the set point from the reference; the rest are the controller's own.
fn feliu_error(model_path: &'static str) -> impl Fn(ParamError) -> ScenarioError {
    move |e: ParamError| match e.field {
        feliu_field::SAMPLE_PERIOD => err(
            "control_rate_hz",
            format!("{}, got period {} s", e.requirement, e.value),
        ),
        feliu_field::MOTOR_INERTIA => at(format!("{model_path}.links[0].hub_inertia_kg_m2"), e),
        feliu_field::FIRST_MODE => err(
            format!("{model_path}.links[0]"),
            format!("first mode {}, got {}", e.requirement, e.value),
        ),
        feliu_field::NATURAL_FREQ | feliu_field::DAMPING_RATIO => {
            param("controller.outer", ParamError { group: "", ..e })
        }
        feliu_field::TORQUE_LIMIT => at("actuator.torque_limit_nm[0]", e),
        feliu_field::TIP_SETPOINT | feliu_field::SETPOINT => at("reference.position[0]", e),
        _ => param("controller", e),
    }
}

/// Which Feliu law [`feliu`] builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum FeliuLaw {
    /// `feliu_nested_loops`.
    NestedLoops,
    /// `feliu_joint_pd`, the equal-bandwidth joint PD.
    JointPd,
    /// `feliu_joint_pid`, the equal-bandwidth joint PID (issue 15 item 7).
    JointPid,
}

/// Seed 003: the nested loops or the equal-bandwidth joint PD or PID against joint friction
/// on the one-link arm. Output: the tip angle atan2(y_tip, x_tip) (rad).
pub(super) fn feliu<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &FeliuSpec,
    plant_data: &ArmData,
    model_data: &ArmData,
    law: FeliuLaw,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let nested = law == FeliuLaw::NestedLoops;
    let p = plant::<T, 1, 3>(plant_data, setup)?;
    let m = arm::<T, 1, 3>(model_data)?;
    let limit = match &s.actuator {
        Some(_) => limits::<T, 1>(s)?
            .max
            .map(|v| v[0])
            .unwrap_or(c(f64::INFINITY)),
        None => {
            return Err(err(
                "actuator.torque_limit_nm",
                format!(
                    "missing: `{}` needs the actuator limit",
                    s.controller.law.kind()
                ),
            ))
        }
    };
    if law == FeliuLaw::JointPid && !matches!(reference::required(s)?, ReferenceSpec::SetPoint(_)) {
        return Err(err(
            "reference.kind",
            "`feliu_joint_pid` regulates to a set point (it filters it like the nested loops)",
        ));
    }
    // The joint PD tracks a trajectory reference (`θ_r(t)`, `θ̇_r(t)`); the nested loops, with
    // their own set-point filter, regulate to a set point.
    let x0 = start::<T, 3>(s)?;
    let tracked = match reference::required(s)? {
        ReferenceSpec::SetPoint(_) => None,
        r if !nested => Some(reference::build::<T, 1>(r, feliu_output::<T>(&p, &x0))?),
        _ => None,
    };
    let setpoint = match &tracked {
        // The joint PD takes only its gains and limit from the design, whose set point is
        // then just checked finite: the reference's start value.
        Some(r) => flex_ctrl::trajectory::Trajectory::sample(r, T::zero()).position()[0],
        None => reference::set_point::<T, 1>(s)?[0],
    };
    let design = NestedLoopDesign {
        sample_period_s: c(setup.period_s),
        motor_inertia_kg_m2: m.params().links[0].hub_inertia_kg_m2,
        inner_bandwidth_rad_s: c(spec.inner_bandwidth_rad_s),
        first_mode_rad_s: m.modes()[0].omega_rad_s[0],
        outer: Bandwidth {
            natural_freq_rad_s: c(spec.outer.natural_freq_rad_s),
            damping_ratio: c(spec.outer.damping_ratio),
        },
        tip_rate_filter_s: c(spec.tip_rate_filter_s),
        torque_limit_nm: limit,
        tip_setpoint_rad: setpoint,
        setpoint_filter_rad_s: c(spec.setpoint_filter_rad_s),
    };
    let map = feliu_error(model_data.path);
    let nested_law = FeliuNestedLoops::new(design).map_err(&map)?;
    let reference = tracked.unwrap_or(Reference::SetPoint(SVector::<T, 1>::new(setpoint)));
    // On an estimate: the law behind the model's tip kinematics, the observer's state the
    // arm's 6 and a torque bias (which stays 0 unless `estimator.torque_bias`).
    macro_rules! run {
        (@full $law:expr, $kind:expr) => {
            Ok(v.visit(Experiment {
                closed_loop: crate::families::closed_loop(
                    s,
                    setup,
                    p,
                    $law,
                    feliu_sensors::<T>,
                    x0,
                )?,
                output: feliu_output::<T>,
                reference,
                coordinate_names: coordinate_names::<1>(),
                law_kind: $kind,
            }))
        };
        ($law:expr, $kind:expr) => {
            if let Some(e) = &s.estimator {
                let around = estimated::Around {
                    start: x0,
                    output: feliu_output::<T>,
                    reference,
                    law_kind: $kind,
                };
                let law = estimated::FeliuOnJoints {
                    law: $law,
                    arm: arm::<T, 1, 3>(model_data)?,
                };
                estimated::visit::<T, V, _, 1, 3, 7, 1>(
                    s, setup, e, plant_data, model_data, law, around, v,
                )
            } else {
                run!(@full $law, $kind)
            }
        };
    }
    if nested {
        run!(nested_law, "feliu_nested_loops")
    } else if law == FeliuLaw::JointPid {
        let rigid_inertia = m.mass_matrix(&SVector::zeros())[(0, 0)];
        let pid = JointPid::with_bandwidth_of(&nested_law, rigid_inertia).map_err(&map)?;
        run!(pid, "feliu_joint_pid")
    } else {
        let rigid_inertia = m.mass_matrix(&SVector::zeros())[(0, 0)];
        let pd = JointPd::with_bandwidth_of(&nested_law, rigid_inertia).map_err(&map)?;
        if tracked.is_some() {
            let law = TrackingJointPd::<T, 1, Reference<T, 1>, FeliuSensors<T>>::from_feliu(
                &pd, reference,
            )
            .map_err(&map)?;
            run!(law, "feliu_joint_pd")
        } else {
            run!(pd, "feliu_joint_pd")
        }
    }
}

/// `joint_pd` on the flexible arm: `K_p (θ_d − θ) + K_d (θ̇_d − θ̇)` on the joint encoders, no
/// gravity term (for a horizontal arm, or to see what gravity does to a plain PD). Output: the
/// joint angles θ.
pub(super) fn joint_pd<T, V, const L: usize, const N: usize>(
    s: &Scenario,
    setup: &Setup,
    spec: &JointPdSpec,
    plant_data: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    V: Visit<T>,
{
    let p = plant::<T, L, N>(plant_data, setup)?;
    let x0 = start::<T, N>(s)?;
    let r: Reference<T, L> =
        reference::build(reference::required(s)?, joint_angles::<T, L, N>(&p, &x0))?;
    let law = TrackingJointPd::<T, L, Reference<T, L>, JointSensors<T, L, 2>>::new(
        vector::<T, L>("controller.kp", &spec.kp)?,
        vector::<T, L>("controller.kd", &spec.kd)?,
        r,
        limits(s)?,
    )
    .map_err(|e| param("controller", e))?;
    Ok(v.visit(Experiment {
        closed_loop: crate::families::closed_loop(s, setup, p, law, joint_sensors::<T, L, N>, x0)?,
        output: joint_angles::<T, L, N>,
        reference: r,
        coordinate_names: coordinate_names::<L>(),
        law_kind: "joint_pd",
    }))
}
