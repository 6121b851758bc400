//! The typed scenario: what a TOML/JSON file or a Python dict describes, after parsing.
//!
//! Every struct denies unknown fields. Sections with a `kind` (plant, controller, reference)
//! are parsed by [`super::parse`], which dispatches on the kind itself so that error paths
//! reach into the variant (`plant.links[1].length_m`); the derives here serialize the same
//! shape back (`kind` as a tag).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

// The spec types of each plant family live with the family (`crate::families`), which builds
// them; the scenario schema names them here.
pub use crate::families::elastic_joint::{
    ElasticJointRigidSpec, ElasticJointSpec, FastGainReadingSpec, PlanarLinkSpec,
    RobustCompositeSpec, SingleLinkElasticJointSpec, SlowLawSpec, SpongCompositeSpec,
    TwoLinkElasticJointSpec,
};
pub use crate::families::flexible_arm::{
    BandwidthSpec, CheongChungYoumSpec, DampingSpec, DeLucaSicilianoSpec, FeliuSpec,
    FlexibleArmSpec, FrictionModelSpec, FrictionSpec, GravityCompensationSpec, LinkSpec,
};
pub use crate::families::state_feedback::{
    GainDesign, GainSpec, IntegralSpec, LqrSpec, StateFeedbackSpec,
};
pub use crate::families::two_segment::{
    DeformationOrder, InversionSpec, RegulatorSpec, TwoSegmentSpec,
};
pub use crate::inputs::{ChirpSpacing, DisturbanceSpec, OpenLoopSpec, SignalSpec};

/// The default of `metrics.divergence_bound`.
pub const DEFAULT_DIVERGENCE_BOUND: f64 = 1e6;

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
    /// The law runs on a state estimate from simulated sensors (`crate::estimator`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<crate::estimator::EstimatorSpec>,
    /// Metric options.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// A torque added on top of the law's, as known functions of time (robustness runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<DisturbanceSpec>,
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
    pub estimator: Option<crate::estimator::EstimatorSpec>,
    #[serde(default)]
    pub metrics: MetricsSpec,
    #[serde(default)]
    pub disturbance: Option<DisturbanceSpec>,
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
    /// A run whose state leaves |qᵢ|, |q̇ᵢ| ≤ this bound (rad, m, rad/s, m/s) is flagged as
    /// diverged there (default [`DEFAULT_DIVERGENCE_BOUND`]): no arm turns a million radians or
    /// moves a tip at a thousand km/s, and a run past it is numerically blown up, not finished.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_bound: Option<f64>,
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
    /// The joint PID of equal bandwidth to the nested loops' outer loop (issue 15 item 7).
    FeliuJointPid(FeliuSpec),
    /// The rigid-model law u₀ alone on an elastic-joint arm (seed 004 Fig. 2, 5, 9).
    ElasticJointRigid(ElasticJointRigidSpec),
    /// Spong's composite law: computed-torque u₀ + ε u₁ + u_f (seed 004 eq. 63–68).
    SpongComposite(SpongCompositeSpec),
    /// The robust composite law: PID u₀ + ε u₁ + u_f (seed 004 eq. 25, 37, 41–43).
    RobustComposite(RobustCompositeSpec),
    /// No feedback: the torque is the `signals`, one per actuator.
    OpenLoop(OpenLoopSpec),
    /// `u = u* + K (x* − x)` (+ integral action): an LQR or a pole placement's gain.
    StateFeedback(StateFeedbackSpec),
    /// `u = K_p (θ_d − θ) + K_d (θ̇_d − θ̇)`: a joint PD tracking the reference (two-segment
    /// and flexible arms, no gravity term).
    JointPd(JointPdSpec),
    /// No law: the joints move along the reference (its acceleration drives them), the other
    /// coordinates integrate freely, and `u` records the joint torque that realises the motion.
    Prescribed(PrescribedSpec),
}

/// `prescribed`: the joints follow the scenario's `reference` (one component per joint) exactly;
/// no fields of its own.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedSpec {}

/// `joint_pd`: diagonal gains; θ_d(t) and θ̇_d(t) are the reference's (a set point or a
/// trajectory of the joint angles).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointPdSpec {
    /// K_p diagonal (N m/rad), one per joint, > 0.
    pub kp: Vec<f64>,
    /// K_d diagonal (N m s/rad), one per joint, ≥ 0.
    pub kd: Vec<f64>,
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
            Self::FeliuJointPid(_) => "feliu_joint_pid",
            Self::ElasticJointRigid(_) => "elastic_joint_rigid",
            Self::SpongComposite(_) => "spong_composite",
            Self::RobustComposite(_) => "robust_composite",
            Self::OpenLoop(_) => "open_loop",
            Self::StateFeedback(_) => "state_feedback",
            Self::JointPd(_) => "joint_pd",
            Self::Prescribed(_) => "prescribed",
        }
    }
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
    /// The smooth spin-up of Kane, Ryan and Banerjee (1987) to a constant rate.
    SpinUp(SpinUpSpec),
}

impl ReferenceSpec {
    /// The shaper on this reference (never on a set point).
    pub fn shaper(&self) -> Option<&crate::shaper::ShaperSpec> {
        match self {
            Self::SetPoint(_) => None,
            Self::Quintic(s) | Self::Cubic(s) => s.shaper.as_ref(),
            Self::Sinusoid(s) => s.shaper.as_ref(),
            Self::Line(s) => s.shaper.as_ref(),
            Self::Exponential(s) => s.shaper.as_ref(),
            Self::ExponentialRestToRest(s) => s.shaper.as_ref(),
            Self::SpinUp(s) => s.shaper.as_ref(),
        }
    }

    /// Sets (or, `None`, removes) the shaper; on a set point only `None` is a no-op, a shaper
    /// is refused (`false`).
    pub fn set_shaper(&mut self, shaper: Option<crate::shaper::ShaperSpec>) -> bool {
        let slot = match self {
            Self::SetPoint(_) => return shaper.is_none(),
            Self::Quintic(s) | Self::Cubic(s) => &mut s.shaper,
            Self::Sinusoid(s) => &mut s.shaper,
            Self::Line(s) => &mut s.shaper,
            Self::Exponential(s) => &mut s.shaper,
            Self::ExponentialRestToRest(s) => &mut s.shaper,
            Self::SpinUp(s) => &mut s.shaper,
        };
        *slot = shaper;
        true
    }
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
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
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
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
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
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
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
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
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
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
}

/// `spin_up`: from rest at 0, `θ̇ = (Ω/T)(t − (T/2π) sin(2πt/T))` for t < T, then Ω
/// (Kane, Ryan & Banerjee 1987; `flex_ctrl::trajectory::SpinUp`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpinUpSpec {
    /// Ω, the final rate (rad/s), one per component.
    pub omega_rad_s: Vec<f64>,
    /// T, the spin-up time (s), > 0.
    pub ramp_s: f64,
    /// An input shaper on this trajectory (`reference.shaper`, `crate::shaper`); parsed by
    /// [`super::parse`], which takes it out of the table first.
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub shaper: Option<crate::shaper::ShaperSpec>,
}
