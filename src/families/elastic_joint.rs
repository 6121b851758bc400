//! `single_link_elastic_joint` and `two_link_elastic_joint`: Spong's reduced model of rigid
//! links on elastic joints (seed 004), under the Taghirad–Khosravi laws — the rigid-model law
//! alone, Spong's composite law and the robust composite law. Output: the link angles.

use super::{Experiment, Visit};
use crate::reference;
use crate::scenario::merge::Merge;
use crate::scenario::*;
use crate::setup::{
    c, err, limits, model_of_another_kind, param, start, vector, wrong_plant, Setup,
};
use crate::ScenarioError;
use flex_ctrl::laws::elastic_joint_composite::{
    CompositeParts, ControllerModel, ElasticJointComposite, FastGains, JointSensors, RigidLaw,
    PERIOD_FIELD,
};
use flex_dyn::models::elastic_joint::{
    ElasticJointRobot, JointParams, PendulumLink, PlanarLinkParams, PlanarTwoLink, RigidLinks,
    SingleLinkElasticJoint, TwoLinkElasticJoint,
};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{ParamError, State};
use serde::{Deserialize, Serialize};

// ------------------------------------------------------------------ scenario spec

/// `single_link_elastic_joint`: a preset and/or explicit fields (explicit fields override the
/// preset). Coordinates `(link, motor)`, rad, from the downward vertical.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleLinkElasticJointSpec {
    /// `nominal` (Table 1) or `worst_case` (Table 1's variation zones at their top).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Link mass M (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Joint-to-centre-of-mass distance L (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_distance_m: Option<f64>,
    /// Link inertia I about the joint axis (kg m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kg_m2: Option<f64>,
    /// Gravity g (m/s²); 0 for a vertical joint axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
    /// Joint stiffness k (N m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_nm_per_rad: Option<f64>,
    /// Reflected motor inertia J (kg m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_inertia_kg_m2: Option<f64>,
    /// Motor viscous damping (N m s/rad), default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_damping_nms_per_rad: Option<f64>,
    /// Link-side viscous friction (N m s/rad), default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_damping_nms_per_rad: Option<f64>,
}

/// `two_link_elastic_joint`: a preset and/or explicit fields (explicit fields override the
/// preset). Coordinates `(link1, link2, motor1, motor2)`, absolute link angles (rad).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoLinkElasticJointSpec {
    /// `paper` (seed 004 §6.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The two links from the base outwards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<PlanarLinkSpec>>,
    /// The two joints from the base outwards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<ElasticJointSpec>>,
    /// Gravity g (m/s²); 0 for a horizontal plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
}

/// One rigid planar link (fields of `flex_dyn::models::elastic_joint::PlanarLinkParams`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarLinkSpec {
    /// Mass m (kg).
    pub mass_kg: f64,
    /// Joint-to-joint length l (m).
    pub length_m: f64,
    /// Joint-to-centre-of-mass distance l_c (m).
    pub com_distance_m: f64,
    /// Inertia about the centre of mass (kg m²).
    pub inertia_kg_m2: f64,
}

/// One elastic joint (fields of `flex_dyn::models::elastic_joint::JointParams`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticJointSpec {
    /// Stiffness k (N m/rad).
    pub stiffness_nm_per_rad: f64,
    /// Reflected motor inertia N² J_m (kg m²).
    pub motor_inertia_kg_m2: f64,
    /// Motor viscous damping (N m s/rad).
    #[serde(default)]
    pub motor_damping_nms_per_rad: f64,
    /// Link-side viscous friction (N m s/rad).
    #[serde(default)]
    pub link_damping_nms_per_rad: f64,
}

/// The slow law u₀ of the rigid-model law alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlowLawSpec {
    /// Computed torque on the rigid model (Spong's u₀, eq. 63–64): gains `kp` (1/s²), `kv` (1/s).
    ComputedTorque,
    /// Model-free PID (eq. 43): gains `kp` (N m/rad), `kv` (N m s/rad), `ki` (N m/(rad s)).
    Pid,
}

/// What the fast rate gain K_vf multiplies: dη/dt, or dη/dτ with τ = t/√ε, ε = 1/k (eq. 79).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FastGainReadingSpec {
    /// u_f = K_pf η + K_vf dη/dt (`FastGains::real_time`).
    RealTime,
    /// u_f = K_pf η + K_vf dη/dτ, i.e. K_vf/√k̂ on dη/dt (`FastGains::stretched_time`, with the
    /// controller model's stiffness k̂).
    StretchedTime,
}

/// `elastic_joint_rigid`: u = u₀ only, one gain per joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticJointRigidSpec {
    /// Which u₀.
    pub slow_law: SlowLawSpec,
    /// Position gains (1/s² for `computed_torque`, N m/rad for `pid`).
    pub kp: Vec<f64>,
    /// Rate gains (1/s for `computed_torque`, N m s/rad for `pid`).
    pub kv: Vec<f64>,
    /// Integral gains (N m/(rad s)); `pid` only, where it is required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ki: Option<Vec<f64>>,
}

/// `spong_composite`: computed-torque u₀ (eq. 63–64), ε u₁ (eq. 41), fast PD (eq. 67).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpongCompositeSpec {
    /// Position gains a₁ (1/s²), one per joint.
    pub kp: Vec<f64>,
    /// Rate gains a₂ (1/s).
    pub kv: Vec<f64>,
    /// Fast gains K_pf (torque per torque), one per joint.
    pub fast_kp: Vec<f64>,
    /// Fast rate gains K_vf (s on dη/dt; on dη/dτ for `stretched_time`).
    pub fast_kv: Vec<f64>,
    /// What `fast_kv` multiplies (required: the paper does not say, the results depend on it).
    pub fast_gain_reading: FastGainReadingSpec,
}

/// `robust_composite`: PID u₀ (eq. 43), ε u₁ (eq. 41), fast PD (eq. 26, 86).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustCompositeSpec {
    /// K_P (N m/rad), one per joint.
    pub kp: Vec<f64>,
    /// K_V (N m s/rad).
    pub kv: Vec<f64>,
    /// K_I (N m/(rad s)).
    pub ki: Vec<f64>,
    /// Fast gains K_pf.
    pub fast_kp: Vec<f64>,
    /// Fast rate gains K_vf.
    pub fast_kv: Vec<f64>,
    /// What `fast_kv` multiplies.
    pub fast_gain_reading: FastGainReadingSpec,
}

/// Presets of `single_link_elastic_joint` (seed 004 Table 1: nominal values, and every
/// variation zone at its top).
pub const SINGLE_LINK_PRESETS: Presets<SingleLinkElasticJoint<f64>> = &[
    ("nominal", SingleLinkElasticJoint::nominal),
    ("worst_case", SingleLinkElasticJoint::worst_case),
];
/// Presets of `two_link_elastic_joint` (seed 004 §6.2).
pub const TWO_LINK_PRESETS: Presets<TwoLinkElasticJoint<f64>> =
    &[("paper", TwoLinkElasticJoint::paper)];

fn joint<T: RealField + Copy>(j: &JointParams<f64>) -> JointParams<T> {
    JointParams {
        stiffness_nm_per_rad: c(j.stiffness_nm_per_rad),
        motor_inertia_kg_m2: c(j.motor_inertia_kg_m2),
        motor_damping_nms_per_rad: c(j.motor_damping_nms_per_rad),
        link_damping_nms_per_rad: c(j.link_damping_nms_per_rad),
    }
}

/// The single-link robot at `path`: flat fields, given over preset; the dampings default
/// to 0. Errors name the flat field (`plant.mass_kg`, `plant.stiffness_nm_per_rad`).
fn single_link<T: RealField + Copy>(
    spec: &SingleLinkElasticJointSpec,
    path: &str,
) -> Result<ElasticJointRobot<T, PendulumLink<T>, 1, 2>, ScenarioError> {
    let m = Merge::new(
        path,
        "single_link_elastic_joint",
        spec.preset.as_deref(),
        SINGLE_LINK_PRESETS,
    )?;
    let links = PendulumLink::new(
        c(m.pick("mass_kg", spec.mass_kg, |p| p.links().mass_kg(), None)?),
        c(m.pick(
            "com_distance_m",
            spec.com_distance_m,
            |p| p.links().com_distance_m(),
            None,
        )?),
        c(m.pick(
            "inertia_kg_m2",
            spec.inertia_kg_m2,
            |p| p.links().inertia_kg_m2(),
            None,
        )?),
        c(m.pick(
            "gravity_m_s2",
            spec.gravity_m_s2,
            |p| p.links().gravity_m_s2(),
            None,
        )?),
    )
    .map_err(|e| param(path, e))?;
    let j = JointParams {
        stiffness_nm_per_rad: m.pick(
            "stiffness_nm_per_rad",
            spec.stiffness_nm_per_rad,
            |p| p.joints()[0].stiffness_nm_per_rad,
            None,
        )?,
        motor_inertia_kg_m2: m.pick(
            "motor_inertia_kg_m2",
            spec.motor_inertia_kg_m2,
            |p| p.joints()[0].motor_inertia_kg_m2,
            None,
        )?,
        motor_damping_nms_per_rad: m.pick(
            "motor_damping_nms_per_rad",
            spec.motor_damping_nms_per_rad,
            |p| p.joints()[0].motor_damping_nms_per_rad,
            Some(0.0),
        )?,
        link_damping_nms_per_rad: m.pick(
            "link_damping_nms_per_rad",
            spec.link_damping_nms_per_rad,
            |p| p.joints()[0].link_damping_nms_per_rad,
            Some(0.0),
        )?,
    };
    // One joint: its fields are the section's own, so the error drops the `joints[0]`.
    ElasticJointRobot::new(links, [joint(&j)]).map_err(|e| {
        param(
            path,
            ParamError {
                group: "",
                index: None,
                ..e
            },
        )
    })
}

/// The two-link robot at `path`: whole-array overrides of `links` and `joints` and of
/// `gravity_m_s2` over the preset. Errors name the element (`plant.links[1].mass_kg`).
fn two_link<T: RealField + Copy>(
    spec: &TwoLinkElasticJointSpec,
    path: &str,
) -> Result<ElasticJointRobot<T, PlanarTwoLink<T>, 2, 4>, ScenarioError> {
    let m = Merge::new(
        path,
        "two_link_elastic_joint",
        spec.preset.as_deref(),
        TWO_LINK_PRESETS,
    )?;
    let two = |name: &str, n: usize| {
        err(
            format!("{path}.{name}"),
            format!("expected 2 entries, one per joint from the base outwards, got {n}"),
        )
    };
    let links: [PlanarLinkParams<f64>; 2] = match &spec.links {
        Some(v) => match v.as_slice() {
            [a, b] => [a, b].map(|l| PlanarLinkParams {
                mass_kg: l.mass_kg,
                length_m: l.length_m,
                com_distance_m: l.com_distance_m,
                inertia_kg_m2: l.inertia_kg_m2,
            }),
            _ => return Err(two("links", v.len())),
        },
        None => m.pick("links", None, |p| *p.links().link_params(), None)?,
    };
    let joints: [JointParams<f64>; 2] = match &spec.joints {
        Some(v) => match v.as_slice() {
            [a, b] => [a, b].map(|j| JointParams {
                stiffness_nm_per_rad: j.stiffness_nm_per_rad,
                motor_inertia_kg_m2: j.motor_inertia_kg_m2,
                motor_damping_nms_per_rad: j.motor_damping_nms_per_rad,
                link_damping_nms_per_rad: j.link_damping_nms_per_rad,
            }),
            _ => return Err(two("joints", v.len())),
        },
        None => m.pick("joints", None, |p| *p.joints(), None)?,
    };
    let gravity = m.pick(
        "gravity_m_s2",
        spec.gravity_m_s2,
        |p| p.links().gravity_m_s2(),
        None,
    )?;
    let links = links.map(|l| PlanarLinkParams {
        mass_kg: c(l.mass_kg),
        length_m: c(l.length_m),
        com_distance_m: c(l.com_distance_m),
        inertia_kg_m2: c(l.inertia_kg_m2),
    });
    let rigid = PlanarTwoLink::new(links, c(gravity)).map_err(|e| param(path, e))?;
    ElasticJointRobot::new(rigid, joints.map(|j| joint(&j))).map_err(|e| param(path, e))
}

/// The single-link loops.
pub(super) fn build_single_link<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &SingleLinkElasticJointSpec,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let plant = single_link::<T>(spec, "plant")?;
    if let ControllerSpec::OpenLoop(o) = &s.controller.law {
        type P<T> = ElasticJointRobot<T, PendulumLink<T>, 1, 2>;
        return super::open_loop::<T, P<T>, V, 2, 1, 1>(
            s,
            setup,
            o,
            plant,
            link_angles::<T, P<T>, 1, 2>,
            names(&["link1", "motor1"]),
            v,
        );
    }
    let model = match &s.controller.model {
        None => plant,
        Some(PlantSpec::SingleLinkElasticJoint(m)) => single_link::<T>(m, "controller.model")?,
        Some(other) => return Err(model_of_another_kind(s, other)),
    };
    laws(s, setup, plant, &model, &["link1", "motor1"], v)
}

/// The two-link loops.
pub(super) fn build_two_link<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &TwoLinkElasticJointSpec,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let plant = two_link::<T>(spec, "plant")?;
    if let ControllerSpec::OpenLoop(o) = &s.controller.law {
        type P<T> = ElasticJointRobot<T, PlanarTwoLink<T>, 2, 4>;
        return super::open_loop::<T, P<T>, V, 4, 2, 2>(
            s,
            setup,
            o,
            plant,
            link_angles::<T, P<T>, 2, 4>,
            names(&["link1", "link2", "motor1", "motor2"]),
            v,
        );
    }
    let model = match &s.controller.model {
        None => plant,
        Some(PlantSpec::TwoLinkElasticJoint(m)) => two_link::<T>(m, "controller.model")?,
        Some(other) => return Err(model_of_another_kind(s, other)),
    };
    laws(
        s,
        setup,
        plant,
        &model,
        &["link1", "link2", "motor1", "motor2"],
        v,
    )
}

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|x| x.to_string()).collect()
}

fn sense<T: RealField + Copy, P, const L: usize, const N: usize>(
    _plant: &P,
    s: &State<T, N>,
) -> JointSensors<T, L> {
    JointSensors::from_state(&s.q, &s.qd)
}

fn link_angles<T: RealField + Copy, P, const L: usize, const N: usize>(
    _plant: &P,
    s: &State<T, N>,
) -> SVector<T, L> {
    SVector::from_fn(|i, _| s.q[i])
}

/// Where the composite law's rejected fields sit: the control period is the scenario's rate,
/// the rest are the controller's own.
fn law_error(e: ParamError) -> ScenarioError {
    match e.field {
        PERIOD_FIELD => err(
            "control_rate_hz",
            format!("{}, got period {} s", e.requirement, e.value),
        ),
        _ => param("controller", e),
    }
}

/// The seed 004 laws on an elastic-joint arm of `L` links (`N = 2L` coordinates): one
/// [`ElasticJointComposite`] whose parts the controller kind picks, carrying `model`'s
/// parameters (the plant's unless `controller.model` is given).
fn laws<T, R, V, const L: usize, const N: usize>(
    s: &Scenario,
    setup: &Setup,
    plant: ElasticJointRobot<T, R, L, N>,
    model: &ElasticJointRobot<T, R, L, N>,
    names: &[&str],
    v: V,
) -> Result<V::Output, ScenarioError>
where
    T: RealField + Copy,
    R: RigidLinks<T, L> + Clone + Send + 'static,
    ElasticJointRobot<T, R, L, N>: flex_dyn::shape::LinkShapes<T, N>,
    V: Visit<T>,
{
    let model = ControllerModel::from_robot(model);
    let x0 = start::<T, N>(s)?;
    let reference: reference::Reference<T, L> = reference::build(
        reference::required(s)?,
        link_angles::<T, (), L, N>(&(), &x0),
    )?;
    let gains = |name: &str, g: &[f64]| vector::<T, L>(&format!("controller.{name}"), g);
    let fast = |kp: &[f64], kv: &[f64], reading: FastGainReadingSpec| {
        let kp = gains("fast_kp", kp)?;
        let kv = gains("fast_kv", kv)?;
        // Checked before the stretched-time division so that errors quote the given value.
        flex_dyn::validate::non_negative_axes("fast_kp", &kp)
            .and_then(|()| flex_dyn::validate::non_negative_axes("fast_kv", &kv))
            .map_err(|e| param("controller", e))?;
        let kv = match reading {
            FastGainReadingSpec::RealTime => kv,
            FastGainReadingSpec::StretchedTime => {
                kv.component_div(&model.stiffness_nm_per_rad().map(|k| k.sqrt()))
            }
        };
        Ok::<_, ScenarioError>(CompositeParts::composite(FastGains { kp, kv }))
    };
    let (rigid, parts) = match &s.controller.law {
        ControllerSpec::ElasticJointRigid(r) => {
            let (kp, kv) = (gains("kp", &r.kp)?, gains("kv", &r.kv)?);
            let rigid =
                match (r.slow_law, &r.ki) {
                    (SlowLawSpec::ComputedTorque, None) => RigidLaw::ComputedTorque { kp, kv },
                    (SlowLawSpec::Pid, Some(ki)) => RigidLaw::Pid {
                        kp,
                        kv,
                        ki: gains("ki", ki)?,
                    },
                    (SlowLawSpec::ComputedTorque, Some(_)) => return Err(err(
                        "controller.ki",
                        "not a gain of `slow_law = \"computed_torque\"` (only `pid` integrates)",
                    )),
                    (SlowLawSpec::Pid, None) => {
                        return Err(err(
                            "controller.ki",
                            "missing field (required with `slow_law = \"pid\"`)",
                        ))
                    }
                };
            (rigid, CompositeParts::rigid_only())
        }
        ControllerSpec::SpongComposite(r) => (
            RigidLaw::ComputedTorque {
                kp: gains("kp", &r.kp)?,
                kv: gains("kv", &r.kv)?,
            },
            fast(&r.fast_kp, &r.fast_kv, r.fast_gain_reading)?,
        ),
        ControllerSpec::RobustComposite(r) => (
            RigidLaw::Pid {
                kp: gains("kp", &r.kp)?,
                kv: gains("kv", &r.kv)?,
                ki: gains("ki", &r.ki)?,
            },
            fast(&r.fast_kp, &r.fast_kv, r.fast_gain_reading)?,
        ),
        _ => return Err(wrong_plant(s)),
    };
    let law = ElasticJointComposite::new(
        model,
        rigid,
        parts,
        reference,
        limits::<T, L>(s)?,
        c(setup.period_s),
    )
    .map_err(law_error)?;
    Ok(v.visit(Experiment {
        closed_loop: super::closed_loop(
            s,
            setup,
            plant,
            law,
            sense::<T, ElasticJointRobot<T, R, L, N>, L, N>,
            x0,
        )?,
        output: link_angles::<T, ElasticJointRobot<T, R, L, N>, L, N>,
        reference,
        coordinate_names: names.iter().map(|n| n.to_string()).collect(),
        law_kind: s.controller.law.kind(),
    }))
}
