//! `two_segment`: the one-link arm of two rigid segments and a torsional spring (seed 002
//! §3.1), under the output-regulation laws of De Luca–Lanari–Ulivi (linear, direct, indirect,
//! mixed regulators and the inversion law) and a joint PD tracking the reference (`joint_pd`).
//! Output y = θ + δ/2 (rad).

use super::{Experiment, Visit};
use crate::reference;
use crate::scenario::merge::Merge;
use crate::scenario::*;
use crate::setup::{
    at, c, err, limits, model_of_another_kind, param, start, vector, wrong_plant, Setup,
};
use crate::ScenarioError;
use flex_ctrl::laws::joint_pd::TrackingJointPd;
use flex_ctrl::laws::output_regulation::{
    ArmSensors, DirectRegulator, IndirectRegulator, InversionLaw, LinearRegulator, MixedRegulator,
    Poles, ReferenceDeformation, RegulatorModel, GRAVITY_FIELD,
};
use flex_dyn::models::two_segment::{TwoSegmentArm, TwoSegmentParams};
use flex_dyn::nalgebra::{RealField, SVector};
use flex_dyn::{ParamError, State};
use serde::{Deserialize, Serialize};

// ------------------------------------------------------------------ scenario spec

/// `two_segment`: a preset and/or explicit fields.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoSegmentSpec {
    /// `de_luca_lanari_ulivi` (seed 002 eq. 41).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Total mass (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Total length (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Spring stiffness k (N m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_nm_per_rad: Option<f64>,
    /// Joint damping d₁ (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_damping_nms_per_rad: Option<f64>,
    /// Spring damping d₂ (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_damping_nms_per_rad: Option<f64>,
    /// Gravity (m/s²); 0 is the paper's horizontal plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
}

/// Reference deformation order of the seed 002 regulators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeformationOrder {
    /// Third-order expansion (eq. 30–31), the laws' default.
    #[default]
    ThirdOrder,
    /// First order (eq. 28).
    FirstOrder,
}

/// Regulators of seed 002: closed-loop poles as two conjugate pairs `[re, im]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegulatorSpec {
    /// `[[σ₁, ω₁], [σ₂, ω₂]]` (rad/s) for σ ± iω; default −20 ± 30i, −30 ± 25i (§4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles: Option<Vec<[f64; 2]>>,
    /// Reference deformation δ_d.
    #[serde(default)]
    pub deformation: DeformationOrder,
}

/// `inversion`: output-error gains of eq. 37, both < 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InversionSpec {
    /// F̃₁ (1/s²).
    pub position_gain: f64,
    /// F̃₂ (1/s).
    pub rate_gain: f64,
}

/// Preset names of `two_segment`.
pub const PRESETS: Presets<TwoSegmentParams<f64>> =
    &[("de_luca_lanari_ulivi", TwoSegmentParams::paper)];

/// The arm's parameters at `path`: given over preset over default (dampings and gravity 0).
fn resolve(spec: &TwoSegmentSpec, path: &str) -> Result<TwoSegmentParams<f64>, ScenarioError> {
    let m = Merge::new(path, "two_segment", spec.preset.as_deref(), PRESETS)?;
    Ok(TwoSegmentParams {
        mass_kg: m.pick("mass_kg", spec.mass_kg, |p| p.mass_kg, None)?,
        length_m: m.pick("length_m", spec.length_m, |p| p.length_m, None)?,
        stiffness_nm_per_rad: m.pick(
            "stiffness_nm_per_rad",
            spec.stiffness_nm_per_rad,
            |p| p.stiffness_nm_per_rad,
            None,
        )?,
        joint_damping_nms_per_rad: m.pick(
            "joint_damping_nms_per_rad",
            spec.joint_damping_nms_per_rad,
            |p| p.joint_damping_nms_per_rad,
            Some(0.0),
        )?,
        spring_damping_nms_per_rad: m.pick(
            "spring_damping_nms_per_rad",
            spec.spring_damping_nms_per_rad,
            |p| p.spring_damping_nms_per_rad,
            Some(0.0),
        )?,
        gravity_m_s2: m.pick(
            "gravity_m_s2",
            spec.gravity_m_s2,
            |p| p.gravity_m_s2,
            Some(0.0),
        )?,
    })
}

fn arm<T: RealField + Copy>(
    spec: &TwoSegmentSpec,
    path: &str,
) -> Result<TwoSegmentArm<T>, ScenarioError> {
    let p = resolve(spec, path)?;
    TwoSegmentArm::new(TwoSegmentParams {
        mass_kg: c(p.mass_kg),
        length_m: c(p.length_m),
        stiffness_nm_per_rad: c(p.stiffness_nm_per_rad),
        joint_damping_nms_per_rad: c(p.joint_damping_nms_per_rad),
        spring_damping_nms_per_rad: c(p.spring_damping_nms_per_rad),
        gravity_m_s2: c(p.gravity_m_s2),
    })
    .map_err(|e| param(path, e))
}

/// Where a regulator constructor's rejected field sits: the model's own fields under the
/// model's section (the plant's, unless `controller.model` is given), the rest under
/// `controller`.
fn law_error(model_path: &'static str) -> impl Fn(ParamError) -> ScenarioError {
    move |e: ParamError| match e.field {
        GRAVITY_FIELD => at(format!("{model_path}.{GRAVITY_FIELD}"), e),
        _ => param("controller", e),
    }
}

type Arm<T> = TwoSegmentArm<T>;
type Ref<T> = reference::Reference<T, 1>;

fn sense<T: RealField + Copy>(_arm: &Arm<T>, s: &State<T, 2>) -> ArmSensors<T> {
    ArmSensors::from_state(s)
}

fn output<T: RealField + Copy>(arm: &Arm<T>, s: &State<T, 2>) -> SVector<T, 1> {
    SVector::<T, 1>::new(arm.output(&s.q))
}

/// The regulator and inversion loops on the two-segment arm.
pub(super) fn build<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &TwoSegmentSpec,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let plant = arm::<T>(spec, "plant")?;
    let names = vec!["theta".to_string(), "delta".to_string()];
    if let ControllerSpec::OpenLoop(o) = &s.controller.law {
        return super::open_loop::<T, _, V, 2, 1, 1>(s, setup, o, plant, output::<T>, names, v);
    }
    if let ControllerSpec::StateFeedback(f) = &s.controller.law {
        return super::state_feedback::build::<T, _, V, 2, 1, 4, 1>(
            s,
            setup,
            f,
            plant,
            output::<T>,
            names,
            v,
        );
    }
    let (model, model_path) = match &s.controller.model {
        None => (plant, "plant"),
        Some(PlantSpec::TwoSegment(m)) => (arm::<T>(m, "controller.model")?, "controller.model"),
        Some(other) => return Err(model_of_another_kind(s, other)),
    };
    let x0 = start::<T, 2>(s)?;
    let reference: Ref<T> = reference::build(
        reference::required(s)?,
        SVector::<T, 1>::new(plant.output(&x0.q)),
    )?;
    let lim = limits::<T, 1>(s)?;
    let ctrl = law_error(model_path);
    let poles = |spec: &RegulatorSpec| -> Result<Poles<T>, ScenarioError> {
        match &spec.poles {
            None => Ok(Poles::de_luca_lanari_ulivi()),
            Some(p) if p.len() == 2 => {
                Poles::conjugate_pairs([(c(p[0][0]), c(p[0][1])), (c(p[1][0]), c(p[1][1]))])
                    .map_err(|e| param("controller", e))
            }
            Some(p) => Err(err(
                "controller.poles",
                format!("expected 2 conjugate pairs [re, im], got {}", p.len()),
            )),
        }
    };
    let deformation = |spec: &RegulatorSpec| match spec.deformation {
        DeformationOrder::ThirdOrder => None,
        DeformationOrder::FirstOrder => RegulatorModel::from_arm(&model)
            .ok()
            .map(|m| ReferenceDeformation::first_order(&m)),
    };
    let kind = s.controller.law.kind();
    macro_rules! run {
        ($law:expr) => {
            Ok(v.visit(Experiment {
                closed_loop: super::closed_loop(s, setup, plant, $law, sense::<T>, x0)?,
                output: output::<T>,
                reference,
                coordinate_names: names,
                law_kind: kind,
            }))
        };
    }
    macro_rules! regulator {
        ($new:expr, $spec:expr) => {{
            let mut law = $new(&model, reference, &poles($spec)?, lim).map_err(&ctrl)?;
            if let Some(d) = deformation($spec) {
                law = law.with_deformation(d);
            }
            run!(law)
        }};
    }
    match &s.controller.law {
        ControllerSpec::LinearRegulator(r) => {
            if r.deformation != DeformationOrder::ThirdOrder {
                return Err(err(
                    "controller.deformation",
                    "the linear regulator's reference comes from Π of eq. 7; only the default `third_order` is accepted",
                ));
            }
            let law = LinearRegulator::new(&model, reference, &poles(r)?, lim).map_err(&ctrl)?;
            run!(law)
        }
        ControllerSpec::DirectRegulator(r) => regulator!(DirectRegulator::new, r),
        ControllerSpec::IndirectRegulator(r) => regulator!(IndirectRegulator::new, r),
        ControllerSpec::MixedRegulator(r) => regulator!(MixedRegulator::new, r),
        ControllerSpec::JointPd(pd) => {
            let law = TrackingJointPd::<T, 1, Ref<T>, ArmSensors<T>>::new(
                vector::<T, 1>("controller.kp", &pd.kp)?,
                vector::<T, 1>("controller.kd", &pd.kd)?,
                reference,
                lim,
            )
            .map_err(|e| param("controller", e))?;
            run!(law)
        }
        ControllerSpec::Inversion(r) => {
            let law = InversionLaw::new(&model, reference, c(r.position_gain), c(r.rate_gain), lim)
                .map_err(&ctrl)?;
            run!(law)
        }
        _ => Err(wrong_plant(s)),
    }
}
