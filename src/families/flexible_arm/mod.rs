//! `flexible_arm`: the planar arm of 1 or 2 Euler–Bernoulli links with two assumed modes each
//! (seed 001 §V), optionally with joint friction, under the De Luca–Siciliano PD+ laws, the
//! Cheong–Chung–Youm Cartesian law and the Feliu–Rattan–Brown loops (`laws.rs`).

mod estimated;
mod laws;
mod prescribed;

use super::Visit;
use crate::scenario::merge::Merge;
use crate::scenario::*;
use crate::setup::{c, err, model_of_another_kind, param, wrong_plant, Setup};
use crate::ScenarioError;
use flex_dyn::friction::{Friction, JointFriction, WithFriction};
use flex_dyn::integrate::imex::{stage_stiffness, STAGE_STIFFNESS_RATING};
use flex_dyn::models::flexible_link::{
    FlexibleArmParams, FlexibleLinkArm, LinkParams, ModalDamping, Stiffening, DAMPING_GROUP,
};
use flex_dyn::nalgebra::RealField;
use flex_dyn::Method;
use serde::{Deserialize, Serialize};

// ------------------------------------------------------------------ scenario spec

/// `flexible_arm`: a preset and/or explicit fields (explicit fields override the preset).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexibleArmSpec {
    /// `de_luca_siciliano` (seed 001 §V, 2 links) or `feliu_light_arm` (1 link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The links from the base outwards (1 or 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<LinkSpec>>,
    /// Payload mass at the tip (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_mass_kg: Option<f64>,
    /// Payload rotary inertia (kg m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_inertia_kg_m2: Option<f64>,
    /// Gravity along −y of the plane of motion (m/s²); 0 for a horizontal plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
    /// Modal damping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingSpec>,
    /// Viscous + Coulomb friction per joint (one entry per link); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_friction: Option<Vec<FrictionSpec>>,
    /// Clamped-mass assumed modes per link, 1 ..= 6; default 2 (the papers'). Counts other
    /// than 2 are built for the one-link arm in open loop ([`MODES_PER_LINK`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes_per_link: Option<usize>,
    /// Geometric stiffening; default `"none"` (the papers' model, `docs/models.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffening: Option<StiffeningSpec>,
}

/// Geometric stiffening of the links: `"none"` (bending only, as in the papers) or
/// `"centrifugal"` (the foreshortening's second-order kinetic energy; `docs/models.md`,
/// "Geometric stiffening").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffeningSpec {
    /// No stiffening.
    None,
    /// Centrifugal (geometric) stiffening.
    Centrifugal,
}

/// The mode counts `plant.modes_per_link` accepts. Every count is one more monomorphization
/// of the whole open loop for each scalar (f64, f32, dual numbers) and front end, so the counts
/// other than 2 are built where the convergence study, the spin-up beam and the peer
/// comparison need them — the one-link arm, `controller.kind = "open_loop"` or
/// `"prescribed"` — and the laws keep the papers' 2 modes (`docs/models/modes_per_link.md`).
pub const MODES_PER_LINK: core::ops::RangeInclusive<usize> = 1..=6;

/// One flexible link and its hub (fields of `flex_dyn::models::flexible_link::LinkParams`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Length ℓ (m).
    pub length_m: f64,
    /// Linear density ρ (kg/m).
    pub density_kg_m: f64,
    /// Mass m (kg).
    pub mass_kg: f64,
    /// Centre of mass distance from the joint (m).
    pub com_m: f64,
    /// Inertia about the joint (kg m²).
    pub inertia_kg_m2: f64,
    /// Flexural rigidity EI (N m²).
    pub flexural_rigidity_nm2: f64,
    /// Hub mass at this link's joint (kg).
    pub hub_mass_kg: f64,
    /// Hub rotor inertia (kg m²).
    pub hub_inertia_kg_m2: f64,
}

/// Modal damping: `"none"`, `{ sqrt_stiffness = 0.1 }` (d = f √k) or `{ ratio = 0.01 }` (ζ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingSpec {
    /// D = 0.
    None,
    /// d_ij = factor · √k_ij.
    SqrtStiffness(f64),
    /// d_ij = 2 ζ ω_ij m_i.
    Ratio(f64),
}

/// Joint friction `b q̇ + F_c tanh(q̇ / v_s)`, or with `model = "stick_slip"` viscous plus
/// exact set-valued Coulomb friction (`flex_dyn::stick_slip`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Which Coulomb law: `"tanh"` (default) or `"stick_slip"`.
    #[serde(default, skip_serializing_if = "FrictionModelSpec::is_tanh")]
    pub model: FrictionModelSpec,
    /// Viscous coefficient b (N m s/rad), ≥ 0.
    #[serde(default)]
    pub viscous_nms_per_rad: f64,
    /// Coulomb level F_c (N m), ≥ 0.
    #[serde(default)]
    pub coulomb_nm: f64,
    /// tanh velocity scale v_s (rad/s), > 0; required by `tanh`, not read by `stick_slip`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_scale_rad_s: Option<f64>,
    /// `stick_slip` only: the breakaway torque F_s ≥ F_c a stuck joint holds (N m); default
    /// F_c.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub breakaway_nm: Option<f64>,
}

/// The Coulomb law of a [`FrictionSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModelSpec {
    /// `F_c tanh(q̇ / v_s)` (`flex_dyn::friction`).
    #[default]
    Tanh,
    /// Exact stick–slip, resolved per sub-step by impulse (`flex_dyn::stick_slip`).
    StickSlip,
}

impl FrictionModelSpec {
    fn is_tanh(&self) -> bool {
        *self == Self::Tanh
    }
}

/// Which gravity term completes the De Luca–Siciliano PD.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GravityCompensationSpec {
    /// Constant g_θ(θ_des, δ_des), eq. 8–9.
    #[default]
    Constant,
    /// g_θ at the measured configuration, eq. 30.
    Configuration,
}

/// `deluca_siciliano`: diagonal gains; the set point θ_des is the `set_point` reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeLucaSicilianoSpec {
    /// K_P diagonal (N m/rad), one per joint.
    pub kp: Vec<f64>,
    /// K_D diagonal (N m s/rad).
    pub kd: Vec<f64>,
    /// Gravity term.
    #[serde(default)]
    pub gravity_compensation: GravityCompensationSpec,
}

/// `cheong_chung_youm`: diagonal Cartesian gains and the saturation factor ε.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheongChungYoumSpec {
    /// K_p diagonal (N/m).
    pub kp_n_m: Vec<f64>,
    /// K_v diagonal (N s/m).
    pub kv_n_s_m: Vec<f64>,
    /// ε in [0, 1).
    pub epsilon: f64,
}

/// Closed-loop pole pair (ω, ζ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BandwidthSpec {
    /// ω (rad/s).
    pub natural_freq_rad_s: f64,
    /// ζ.
    pub damping_ratio: f64,
}

/// Feliu nested loops (and the equal-bandwidth joint PD): the design inputs that are not
/// taken from elsewhere (sample period = 1 / control_rate_hz, motor inertia and first mode
/// from the controller's model, torque limit from `actuator`, set point from `reference`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeliuSpec {
    /// Inner motor-loop bandwidth (rad/s).
    pub inner_bandwidth_rad_s: f64,
    /// Outer tip-loop pole pair (also the joint PD's).
    pub outer: BandwidthSpec,
    /// Time constant of the tip-rate filter (s).
    pub tip_rate_filter_s: f64,
    /// Set-point filter frequency (rad/s).
    pub setpoint_filter_rad_s: f64,
}

/// The resolved (preset + overrides) data of a `flexible_arm`, in the scenario's f64, before
/// construction in the loop's scalar.
#[derive(Debug, Clone)]
pub(crate) struct ArmData {
    path: &'static str,
    links: Vec<LinkParams<f64>>,
    payload_mass_kg: f64,
    payload_inertia_kg_m2: f64,
    gravity_m_s2: f64,
    damping: ModalDamping<f64>,
    friction: Vec<FrictionSpec>,
    modes_per_link: usize,
    stiffening: Stiffening,
}

fn from_params<const L: usize>(p: FlexibleArmParams<f64, L>) -> ArmData {
    ArmData {
        path: "",
        links: p.links.to_vec(),
        payload_mass_kg: p.payload_mass_kg,
        payload_inertia_kg_m2: p.payload_inertia_kg_m2,
        gravity_m_s2: p.gravity_m_s2,
        damping: p.damping,
        friction: Vec::new(),
        modes_per_link: 2,
        stiffening: Stiffening::None,
    }
}

fn de_luca_siciliano() -> ArmData {
    from_params(FlexibleArmParams::de_luca_siciliano())
}

fn feliu_light_arm() -> ArmData {
    from_params(FlexibleArmParams::feliu_light_arm())
}

/// Presets of `flexible_arm` (their friction comes from the scenario).
pub(crate) const PRESETS: Presets<ArmData> = &[
    ("de_luca_siciliano", de_luca_siciliano),
    ("feliu_light_arm", feliu_light_arm),
];

fn link_from(l: &LinkSpec) -> LinkParams<f64> {
    LinkParams {
        length_m: l.length_m,
        density_kg_m: l.density_kg_m,
        mass_kg: l.mass_kg,
        com_m: l.com_m,
        inertia_kg_m2: l.inertia_kg_m2,
        flexural_rigidity_nm2: l.flexural_rigidity_nm2,
        hub_mass_kg: l.hub_mass_kg,
        hub_inertia_kg_m2: l.hub_inertia_kg_m2,
    }
}

/// The arm at `path`: given over preset over default (no modal damping, no friction).
fn resolve(spec: &FlexibleArmSpec, path: &'static str) -> Result<ArmData, ScenarioError> {
    let m = Merge::new(path, "flexible_arm", spec.preset.as_deref(), PRESETS)?;
    let d = ArmData {
        path,
        links: m.pick(
            "links",
            spec.links
                .as_ref()
                .map(|l| l.iter().map(link_from).collect()),
            |p| p.links.clone(),
            None,
        )?,
        payload_mass_kg: m.pick(
            "payload_mass_kg",
            spec.payload_mass_kg,
            |p| p.payload_mass_kg,
            None,
        )?,
        payload_inertia_kg_m2: m.pick(
            "payload_inertia_kg_m2",
            spec.payload_inertia_kg_m2,
            |p| p.payload_inertia_kg_m2,
            None,
        )?,
        gravity_m_s2: m.pick("gravity_m_s2", spec.gravity_m_s2, |p| p.gravity_m_s2, None)?,
        damping: m.pick(
            "damping",
            spec.damping.map(|x| match x {
                DampingSpec::None => ModalDamping::None,
                DampingSpec::SqrtStiffness(f) => ModalDamping::SqrtStiffness(f),
                DampingSpec::Ratio(z) => ModalDamping::Ratio(z),
            }),
            |p| p.damping,
            Some(ModalDamping::None),
        )?,
        friction: m.pick(
            "joint_friction",
            spec.joint_friction.clone(),
            |p| p.friction.clone(),
            Some(Vec::new()),
        )?,
        modes_per_link: m.pick(
            "modes_per_link",
            spec.modes_per_link,
            |p| p.modes_per_link,
            Some(2),
        )?,
        stiffening: m.pick(
            "stiffening",
            spec.stiffening.map(|x| match x {
                StiffeningSpec::None => Stiffening::None,
                StiffeningSpec::Centrifugal => Stiffening::Centrifugal,
            }),
            |p| p.stiffening,
            Some(Stiffening::None),
        )?,
    };
    if !(1..=2).contains(&d.links.len()) {
        return Err(err(
            format!("{path}.links"),
            format!("must hold 1 or 2 links, got {}", d.links.len()),
        ));
    }
    if spec.joint_friction.is_some() && d.friction.len() != d.links.len() {
        return Err(err(
            format!("{path}.joint_friction"),
            format!(
                "expected one entry per joint ({}), got {}",
                d.links.len(),
                d.friction.len()
            ),
        ));
    }
    Ok(d)
}

type Arm<T, const L: usize, const N: usize> = FlexibleLinkArm<T, L, 2, N>;
type ArmPlant<T, const L: usize, const N: usize> = WithFriction<T, Arm<T, L, N>, N>;
/// The arm with M modes per link (`plant.modes_per_link`).
type ArmOf<T, const L: usize, const M: usize, const N: usize> = FlexibleLinkArm<T, L, M, N>;
type ArmPlantOf<T, const L: usize, const M: usize, const N: usize> =
    WithFriction<T, ArmOf<T, L, M, N>, N>;

/// The arm of `d` in the scalar `T`, with the papers' 2 modes per link.
fn arm<T: RealField + Copy, const L: usize, const N: usize>(
    d: &ArmData,
) -> Result<Arm<T, L, N>, ScenarioError> {
    arm_of::<T, L, 2, N>(d)
}

/// The arm of `d` in the scalar `T` with M modes per link. The model's rejected fields keep
/// their own names (`plant.links[1].length_m`); a damping parameter is placed under the
/// `damping` table (`plant.damping.ratio`), as the scenario writes it.
fn arm_of<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    d: &ArmData,
) -> Result<ArmOf<T, L, M, N>, ScenarioError> {
    let link = |l: &LinkParams<f64>| LinkParams {
        length_m: c(l.length_m),
        density_kg_m: c(l.density_kg_m),
        mass_kg: c(l.mass_kg),
        com_m: c(l.com_m),
        inertia_kg_m2: c(l.inertia_kg_m2),
        flexural_rigidity_nm2: c(l.flexural_rigidity_nm2),
        hub_mass_kg: c(l.hub_mass_kg),
        hub_inertia_kg_m2: c(l.hub_inertia_kg_m2),
    };
    let params = FlexibleArmParams::<T, L> {
        links: core::array::from_fn(|i| link(d.links.get(i).unwrap_or(&d.links[0]))),
        payload_mass_kg: c(d.payload_mass_kg),
        payload_inertia_kg_m2: c(d.payload_inertia_kg_m2),
        gravity_m_s2: c(d.gravity_m_s2),
        damping: match d.damping {
            ModalDamping::None => ModalDamping::None,
            ModalDamping::SqrtStiffness(f) => ModalDamping::SqrtStiffness(c(f)),
            ModalDamping::Ratio(z) => ModalDamping::Ratio(c(z)),
        },
    };
    ArmOf::<T, L, M, N>::with_stiffening(params, d.stiffening).map_err(|e| match e.group {
        DAMPING_GROUP => crate::setup::at(format!("{}.damping.{}", d.path, e.field), e),
        _ => param(d.path, e),
    })
}

/// The arm of `d` with its joint friction: the simulated plant (2 modes per link).
fn plant<T: RealField + Copy, const L: usize, const N: usize>(
    d: &ArmData,
    setup: &Setup,
) -> Result<ArmPlant<T, L, N>, ScenarioError> {
    plant_of::<T, L, 2, N>(d, setup)
}

/// [`plant`] with M modes per link.
fn plant_of<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    d: &ArmData,
    setup: &Setup,
) -> Result<ArmPlantOf<T, L, M, N>, ScenarioError> {
    let arm = arm_of::<T, L, M, N>(d)?;
    let mut joints = [JointFriction::none(); N];
    let stick_slip = d
        .friction
        .iter()
        .any(|f| f.model == FrictionModelSpec::StickSlip);
    let mut breakaway = None;
    for (i, f) in d.friction.iter().enumerate().take(L) {
        let field = |name: &str| format!("{}.joint_friction[{i}].{name}", d.path);
        if stick_slip && f.model != FrictionModelSpec::StickSlip {
            return Err(err(
                field("model"),
                "must be \"stick_slip\" like the other joints' (one friction model per arm)",
            ));
        }
        let scale = match (f.model, f.velocity_scale_rad_s, f.breakaway_nm) {
            (FrictionModelSpec::Tanh, Some(v), None) => v,
            (FrictionModelSpec::Tanh, None, _) => {
                return Err(err(
                    field("velocity_scale_rad_s"),
                    "missing: the tanh model needs it",
                ))
            }
            (FrictionModelSpec::Tanh, _, Some(_)) => {
                return Err(err(
                    field("breakaway_nm"),
                    "only the \"stick_slip\" model has a breakaway torque",
                ))
            }
            (FrictionModelSpec::StickSlip, Some(_), _) => {
                return Err(err(
                    field("velocity_scale_rad_s"),
                    "the \"stick_slip\" model has no velocity scale",
                ))
            }
            (FrictionModelSpec::StickSlip, None, fs) => {
                if fs.is_some() {
                    breakaway = fs.map(c::<T>);
                }
                1.0
            }
        };
        joints[i] = JointFriction {
            viscous_nms_per_rad: c(f.viscous_nms_per_rad),
            coulomb_nm: c(f.coulomb_nm),
            velocity_scale_rad_s: c(scale),
        };
    }
    let placed = |e: flex_dyn::ParamError| {
        crate::setup::at(
            format!(
                "{}.joint_friction[{}].{}",
                d.path,
                e.index.unwrap_or(0),
                e.field
            ),
            e,
        )
    };
    let friction = Friction::new(joints).map_err(placed)?;
    let plant = if stick_slip {
        WithFriction::stick_slip(arm, friction, breakaway).map_err(placed)?
    } else {
        WithFriction::new(arm, friction)
    };
    if setup.method == Method::ImexFriction {
        check_implicit_friction(&plant, d, setup)?;
    }
    Ok(plant)
}

/// What `integrator = "imex_friction"` needs: friction on one joint at most (it treats that
/// one implicitly) and a stage stiffness inside the rating of its fixed Newton count.
fn check_implicit_friction<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    plant: &ArmPlantOf<T, L, M, N>,
    d: &ArmData,
    setup: &Setup,
) -> Result<(), ScenarioError> {
    let active = plant.friction().active_coordinates().count();
    if active > 1 {
        return Err(err(
            "integrator",
            format!(
                "\"imex_friction\" treats the friction of one joint implicitly, \
                 but {}.joint_friction has friction on {active} joints; use \"rk4\" with sub-steps",
                d.path
            ),
        ));
    }
    let h: T = c(setup.period_s / setup.substeps as f64);
    // The largest κ over the undeformed configurations (the one-link arm's (M⁻¹)ᵢᵢ = 1/σ(δ)
    // is largest there, σ growing with δᵀΦδ), over the elbow angle for two links: the sweep
    // the model's own positive-mass check uses.
    let mut kappa: Option<f64> = None;
    for q in ArmOf::<T, L, M, N>::undeformed_configurations() {
        let here = stage_stiffness(plant, &q, h)
            .map_err(|e| err("integrator", format!("{e}")))?
            .map(|k| k.to_subset().unwrap_or(f64::INFINITY));
        kappa = match (kappa, here) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
    if let Some(kappa) = kappa {
        if kappa > STAGE_STIFFNESS_RATING {
            return Err(err(
                "integrator",
                format!(
                    "\"imex_friction\" is rated for a stage stiffness γ h (M⁻¹)ᵢᵢ (b + F_c/v_s) \
                     ≤ {STAGE_STIFFNESS_RATING}, got {kappa:.3} for {}.joint_friction; \
                     raise substeps or velocity_scale_rad_s",
                    d.path
                ),
            ));
        }
    }
    Ok(())
}

/// The real tip position (x, y) in m: the output of an open-loop run.
fn tip_position<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    p: &ArmPlantOf<T, L, M, N>,
    s: &flex_dyn::State<T, N>,
) -> flex_dyn::nalgebra::SVector<T, 2> {
    p.plant().tip_position(&s.q)
}

fn coordinate_names<const L: usize>() -> Vec<String> {
    coordinate_names_of::<L, 2>()
}

/// `theta1 … thetaL`, then `delta11 … delta1M`, … (mode index j = 1 … M).
fn coordinate_names_of<const L: usize, const M: usize>() -> Vec<String> {
    let mut v: Vec<String> = (1..=L).map(|i| format!("theta{i}")).collect();
    for i in 1..=L {
        for j in 1..=M {
            v.push(format!("delta{i}{j}"));
        }
    }
    v
}

/// The flexible-arm loops: the plant and the controller's model resolved, then the law the
/// controller kind names, for the link count it needs.
pub(super) fn build<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    spec: &FlexibleArmSpec,
    v: V,
) -> Result<V::Output, ScenarioError> {
    let plant = resolve(spec, "plant")?;
    let model = match &s.controller.model {
        None => None,
        Some(PlantSpec::FlexibleArm(m)) => {
            let m = resolve(m, "controller.model")?;
            if m.links.len() != plant.links.len() {
                return Err(err(
                    "controller.model.links",
                    format!(
                        "must have the plant's {} links, got {}",
                        plant.links.len(),
                        m.links.len()
                    ),
                ));
            }
            Some(m)
        }
        Some(other) => return Err(model_of_another_kind(s, other)),
    };
    if let ControllerSpec::Prescribed(_) = &s.controller.law {
        return prescribed::build(s, setup, &plant, v);
    }
    let model = model.as_ref().unwrap_or(&plant);
    if plant.modes_per_link != 2 || model.modes_per_link != 2 {
        return other_mode_count(s, setup, &plant, model, v);
    }
    match (&s.controller.law, plant.links.len()) {
        (ControllerSpec::OpenLoop(o), 1) => super::open_loop::<T, _, V, 3, 1, 2>(
            s,
            setup,
            o,
            self::plant::<T, 1, 3>(&plant, setup)?,
            tip_position::<T, 1, 2, 3>,
            coordinate_names::<1>(),
            v,
        ),
        (ControllerSpec::OpenLoop(o), _) => super::open_loop::<T, _, V, 6, 2, 2>(
            s,
            setup,
            o,
            self::plant::<T, 2, 6>(&plant, setup)?,
            tip_position::<T, 2, 2, 6>,
            coordinate_names::<2>(),
            v,
        ),
        (ControllerSpec::StateFeedback(f), 1) => {
            super::state_feedback::build::<T, _, V, 3, 1, 6, 2>(
                s,
                setup,
                f,
                self::plant::<T, 1, 3>(&plant, setup)?,
                tip_position::<T, 1, 2, 3>,
                coordinate_names::<1>(),
                v,
            )
        }
        (ControllerSpec::StateFeedback(f), _) => {
            super::state_feedback::build::<T, _, V, 6, 2, 12, 2>(
                s,
                setup,
                f,
                self::plant::<T, 2, 6>(&plant, setup)?,
                tip_position::<T, 2, 2, 6>,
                coordinate_names::<2>(),
                v,
            )
        }
        (ControllerSpec::DelucaSiciliano(c), 1) => {
            laws::deluca_siciliano::<T, V, 1, 3, 6>(s, setup, c, &plant, model, v)
        }
        (ControllerSpec::DelucaSiciliano(c), 2) => {
            laws::deluca_siciliano::<T, V, 2, 6, 12>(s, setup, c, &plant, model, v)
        }
        (ControllerSpec::CheongChungYoum(c), 2) => {
            laws::cheong_chung_youm(s, setup, c, &plant, model, v)
        }
        (ControllerSpec::FeliuNestedLoops(c), 1) => {
            laws::feliu(s, setup, c, &plant, model, laws::FeliuLaw::NestedLoops, v)
        }
        (ControllerSpec::FeliuJointPd(c), 1) => {
            laws::feliu(s, setup, c, &plant, model, laws::FeliuLaw::JointPd, v)
        }
        (ControllerSpec::FeliuJointPid(c), 1) => {
            laws::feliu(s, setup, c, &plant, model, laws::FeliuLaw::JointPid, v)
        }
        (ControllerSpec::JointPd(c), 1) => laws::joint_pd::<T, V, 1, 3>(s, setup, c, &plant, v),
        (ControllerSpec::JointPd(c), _) => laws::joint_pd::<T, V, 2, 6>(s, setup, c, &plant, v),
        (
            ControllerSpec::DelucaSiciliano(_)
            | ControllerSpec::CheongChungYoum(_)
            | ControllerSpec::FeliuNestedLoops(_)
            | ControllerSpec::FeliuJointPd(_)
            | ControllerSpec::FeliuJointPid(_),
            n,
        ) => {
            let want = match &s.controller.law {
                ControllerSpec::CheongChungYoum(_) => "2",
                ControllerSpec::DelucaSiciliano(_) => "1 or 2",
                _ => "1",
            };
            Err(err(
                "plant.links",
                format!("`{}` needs {want} links, got {n}", s.controller.law.kind()),
            ))
        }
        _ => Err(wrong_plant(s)),
    }
}

/// `plant.modes_per_link` other than 2: the one-link arm in open loop (the counts
/// [`MODES_PER_LINK`] documents); anything else is an error naming the field.
fn other_mode_count<T: RealField + Copy, V: Visit<T>>(
    s: &Scenario,
    setup: &Setup,
    plant: &ArmData,
    model: &ArmData,
    v: V,
) -> Result<V::Output, ScenarioError> {
    if model.modes_per_link != 2 && s.controller.model.is_some() {
        return Err(err(
            "controller.model.modes_per_link",
            format!(
                "a controller's model has the laws' 2 modes per link, got {}",
                model.modes_per_link
            ),
        ));
    }
    let field = "plant.modes_per_link";
    let modes = plant.modes_per_link;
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
    if plant.links.len() != 1 {
        return Err(err(
            field,
            format!(
                "{modes} modes per link are built for the one-link arm only, got {} links \
                 (the two-link arm has 2)",
                plant.links.len()
            ),
        ));
    }
    let ControllerSpec::OpenLoop(o) = &s.controller.law else {
        return Err(err(
            field,
            format!(
                "controller.kind = \"{}\" runs the arm with 2 modes per link; {modes} modes \
                 take controller.kind = \"open_loop\"",
                s.controller.law.kind()
            ),
        ));
    };
    macro_rules! one_link {
        ($m:literal, $n:literal) => {
            super::open_loop::<T, _, V, $n, 1, 2>(
                s,
                setup,
                o,
                plant_of::<T, 1, $m, $n>(plant, setup)?,
                tip_position::<T, 1, $m, $n>,
                coordinate_names_of::<1, $m>(),
                v,
            )
        };
    }
    match modes {
        1 => one_link!(1, 2),
        3 => one_link!(3, 4),
        4 => one_link!(4, 5),
        5 => one_link!(5, 6),
        6 => one_link!(6, 7),
        _ => one_link!(2, 3),
    }
}
