//! The typed scenario: what a TOML/JSON file or a Python dict describes, after parsing.
//!
//! Every struct denies unknown fields. Sections with a `kind` (plant, controller, reference)
//! are parsed by [`super::parse`], which dispatches on the kind itself so that error paths
//! reach into the variant (`plant.links[1].length_m`); the derives here serialize the same
//! shape back (`kind` as a tag).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One simulation: plant, controller, reference, timing, sensors. See `docs/scenarios.md`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    /// Free-form name (reported, not used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free-form description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The simulated plant.
    pub plant: PlantSpec,
    /// The control law (and the model it was designed on).
    pub controller: ControllerSection,
    /// The reference for the controlled output; `None` only where the law needs none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSpec>,
    /// Initial generalized coordinates and rates (default: at rest at q = 0).
    #[serde(default)]
    pub initial_state: InitialState,
    /// Control rate (Hz), 1 Hz ..= 100 kHz.
    pub control_rate_hz: f64,
    /// Plant integration sub-steps per control period, 1 ..= [`super::MAX_SUBSTEPS`].
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// Integration method of each sub-step.
    #[serde(default)]
    pub integrator: Integrator,
    /// Simulated time (s), > 0.
    pub duration_s: f64,
    /// Actuator limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorSpec>,
    /// Seeded sensor noise and quantization.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<SensorSpec>,
    /// Metric options.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// The paper checks of this experiment (quantity, the paper's value, tolerance), read by
    /// `python -m flexarm validate`; the runner does not look inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<serde_json::Value>,
}

pub(crate) fn default_substeps() -> usize {
    1
}

/// Fields of the top level other than the tagged sections.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TopLevel {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    #[serde(default)]
    pub initial_state: InitialState,
    pub control_rate_hz: f64,
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    #[serde(default)]
    pub integrator: Integrator,
    pub duration_s: f64,
    #[serde(default)]
    pub actuator: Option<ActuatorSpec>,
    #[serde(default)]
    pub sensors: Option<SensorSpec>,
    #[serde(default)]
    pub metrics: MetricsSpec,
    #[serde(default)]
    pub validation: Option<serde_json::Value>,
}

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classical Runge–Kutta 4.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Implicit–explicit ARK4(3)6L[2]SA: the joint friction implicitly (stable at any
    /// friction slope), the rest explicitly (`flex_dyn::Method::ImexFriction`).
    ImexFriction,
}

/// Initial state; missing vectors are zero.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// Generalized coordinates (one per coordinate of the plant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// Generalized velocities.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<Vec<f64>>,
}

/// Symmetric actuator limits |u_i| ≤ torque_limit_nm[i].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// One bound per actuator (N m), finite and > 0.
    pub torque_limit_nm: Vec<f64>,
}

/// Seeded Gaussian noise and quantization of the law's sensor channels (named after the
/// fields of the law's `Sensors`, e.g. `theta_rad`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Seed of the noise generator (SplitMix64).
    #[serde(default)]
    pub seed: u64,
    /// Standard deviation per channel (channel units), ≥ 0.
    #[serde(default)]
    pub noise_std: BTreeMap<String, f64>,
    /// Quantization step per channel (channel units), > 0.
    #[serde(default)]
    pub quantization: BTreeMap<String, f64>,
}

/// Options of the metrics.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// Settling band on |e| (output units); default 2 % of the largest |e| of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_band: Option<f64>,
}

// ------------------------------------------------------------------------------------ plant

/// The plant, by kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlantSpec {
    /// Planar arm of 1 or 2 Euler–Bernoulli links, 2 clamped-mass modes each (seed 001 §V).
    FlexibleArm(FlexibleArmSpec),
    /// One-link arm of two rigid segments and a torsional spring (seed 002 eq. 19).
    TwoSegment(TwoSegmentSpec),
    /// Single-link elastic-joint arm, Spong's model (seed 004 §6.1, eq. 60, Table 1).
    SingleLinkElasticJoint(SingleLinkElasticJointSpec),
    /// Planar two-link elastic-joint arm (seed 004 §6.2, eq. 69–72).
    TwoLinkElasticJoint(TwoLinkElasticJointSpec),
}

impl PlantSpec {
    /// The `kind` string.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::FlexibleArm(_) => "flexible_arm",
            Self::TwoSegment(_) => "two_segment",
            Self::SingleLinkElasticJoint(_) => "single_link_elastic_joint",
            Self::TwoLinkElasticJoint(_) => "two_link_elastic_joint",
        }
    }
}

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
}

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

/// Joint friction `b q̇ + F_c tanh(q̇ / v_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous coefficient b (N m s/rad), ≥ 0.
    #[serde(default)]
    pub viscous_nms_per_rad: f64,
    /// Coulomb level F_c (N m), ≥ 0.
    #[serde(default)]
    pub coulomb_nm: f64,
    /// tanh velocity scale v_s (rad/s), > 0.
    pub velocity_scale_rad_s: f64,
}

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

// ------------------------------------------------------------------------------- controller

/// The controller section: the law and, for robustness runs, the model it was designed on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSection {
    /// The law and its gains.
    #[serde(flatten)]
    pub law: ControllerSpec,
    /// The law's own model when it differs from the plant (same plant kind); default: the
    /// plant's parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PlantSpec>,
}

/// The control law, by kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerSpec {
    /// Joint PD + gravity compensation (seed 001 eq. 8 / eq. 30).
    DelucaSiciliano(DeLucaSicilianoSpec),
    /// Cartesian nonlinear PD with vector saturation (seed 000 eq. 5 / 6).
    CheongChungYoum(CheongChungYoumSpec),
    /// Linear output regulator (seed 002 eq. 8).
    LinearRegulator(RegulatorSpec),
    /// Direct nonlinear regulator (seed 002 eq. 33).
    DirectRegulator(RegulatorSpec),
    /// Indirect nonlinear regulator (seed 002 eq. 34, 39).
    IndirectRegulator(RegulatorSpec),
    /// Mixed regulator (seed 002 eq. 40).
    MixedRegulator(RegulatorSpec),
    /// Pure inversion (seed 002 eq. 37), the counter-example.
    Inversion(InversionSpec),
    /// Feliu–Rattan–Brown nested loops.
    FeliuNestedLoops(FeliuSpec),
    /// The joint PD of equal bandwidth to the nested loops' design.
    FeliuJointPd(FeliuSpec),
    /// The rigid-model law u₀ alone on an elastic-joint arm (seed 004 Fig. 2, 5, 9).
    ElasticJointRigid(ElasticJointRigidSpec),
    /// Spong's composite law: computed-torque u₀ + ε u₁ + u_f (seed 004 eq. 63–68).
    SpongComposite(SpongCompositeSpec),
    /// The robust composite law: PID u₀ + ε u₁ + u_f (seed 004 eq. 25, 37, 41–43).
    RobustComposite(RobustCompositeSpec),
}

impl ControllerSpec {
    /// The `kind` string.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::DelucaSiciliano(_) => "deluca_siciliano",
            Self::CheongChungYoum(_) => "cheong_chung_youm",
            Self::LinearRegulator(_) => "linear_regulator",
            Self::DirectRegulator(_) => "direct_regulator",
            Self::IndirectRegulator(_) => "indirect_regulator",
            Self::MixedRegulator(_) => "mixed_regulator",
            Self::Inversion(_) => "inversion",
            Self::FeliuNestedLoops(_) => "feliu_nested_loops",
            Self::FeliuJointPd(_) => "feliu_joint_pd",
            Self::ElasticJointRigid(_) => "elastic_joint_rigid",
            Self::SpongComposite(_) => "spong_composite",
            Self::RobustComposite(_) => "robust_composite",
        }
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

// -------------------------------------------------------------------------------- reference

/// The reference of the controlled output, by kind (units of that output).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ReferenceSpec {
    /// A constant.
    SetPoint(SetPointSpec),
    /// Rest-to-rest quintic (seed 002 eq. 24/42).
    Quintic(PolynomialSpec),
    /// Rest-to-rest cubic.
    Cubic(PolynomialSpec),
    /// offset + amplitude sin(ω t + φ) per axis.
    Sinusoid(SinusoidSpec),
    /// Straight line with a quintic time law (Cartesian).
    Line(LineSpec),
    /// c₀ + c₁ e^{−(t−t₀)/τ₁} + c₂ e^{−(t−t₀)/τ₂} per axis (seed 004 eq. 88 as printed).
    Exponential(ExponentialSpec),
    /// The two-exponential rest-to-rest curve (the exact form behind seed 004 eq. 88).
    ExponentialRestToRest(ExponentialRestToRestSpec),
}

/// `set_point`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetPointSpec {
    /// The value, one per output component.
    pub position: Vec<f64>,
}

/// `quintic` / `cubic` rest to rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialSpec {
    /// Start time (s).
    pub start_time_s: f64,
    /// End time (s).
    pub end_time_s: f64,
    /// Start value.
    pub start_position: Vec<f64>,
    /// End value.
    pub end_position: Vec<f64>,
}

/// `sinusoid`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidSpec {
    /// Offset (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Vec<f64>>,
    /// Amplitude.
    pub amplitude: Vec<f64>,
    /// ω ≥ 0 (rad/s).
    pub angular_frequency_rad_s: Vec<f64>,
    /// Phase φ (rad, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_rad: Option<Vec<f64>>,
}

/// `line`: from `start_point_m` (default: the output at the initial state) to `end_point_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Start time (s).
    pub start_time_s: f64,
    /// End time (s).
    pub end_time_s: f64,
    /// Start point (m); default the plant's output at the initial state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_point_m: Option<Vec<f64>>,
    /// End point (m).
    pub end_point_m: Vec<f64>,
}

/// `exponential`: `final_value + weight_1 e^{−(t−t₀)/τ₁} + weight_2 e^{−(t−t₀)/τ₂}` for t ≥ t₀,
/// at rest at its t₀ value before.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExponentialSpec {
    /// t₀ (s), default 0.
    #[serde(default)]
    pub start_time_s: f64,
    /// c₀, one per output component.
    pub final_value: Vec<f64>,
    /// c₁.
    pub weight_1: Vec<f64>,
    /// τ₁ (s), > 0.
    pub time_constant_1_s: f64,
    /// c₂.
    pub weight_2: Vec<f64>,
    /// τ₂ (s), > 0.
    pub time_constant_2_s: f64,
}

/// `exponential_rest_to_rest`: from rest at `start_position` at t₀ towards `end_position`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExponentialRestToRestSpec {
    /// t₀ (s), default 0.
    #[serde(default)]
    pub start_time_s: f64,
    /// Value at t₀ (zero velocity there).
    pub start_position: Vec<f64>,
    /// Limit as t → ∞.
    pub end_position: Vec<f64>,
    /// τ₁ (s), > 0.
    pub time_constant_1_s: f64,
    /// τ₂ (s), > 0 and ≠ τ₁.
    pub time_constant_2_s: f64,
}
