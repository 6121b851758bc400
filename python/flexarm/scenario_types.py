"""The scenario as typed dicts, so that a type checker (mypy, pyright) checks a scenario
written in Python before it runs.

:class:`ScenarioDict` is the top level; ``plant``, ``controller``, ``reference`` and each
``signals`` entry are unions of one TypedDict per ``kind``. They mirror the Rust schema
(``src/scenario/schema.rs`` and the families' spec types; ``docs/scenarios.md`` documents each
field): a field the schema has a default for is optional (``total=False``), the others are
required. At run time these are plain dicts — the Rust side validates every value and names the
field of any error — so a dict built dynamically (``Dict[str, Any]``) still runs; annotate or
``cast`` it to ``ScenarioDict`` to have it checked.

>>> from flexarm import ScenarioDict
>>> s: ScenarioDict = {
...     "plant": {"kind": "two_segment", "preset": "de_luca_lanari_ulivi"},
...     "controller": {"kind": "linear_regulator"},
...     "reference": {"kind": "set_point", "position": [0.5]},
...     "control_rate_hz": 1000.0,
...     "duration_s": 1.0,
... }
"""

from __future__ import annotations

from typing import Any, Dict, List, Literal, Sequence, TypedDict, Union

#: A vector of numbers: a list or tuple of floats (a numpy array runs too, but is not a
#: ``Sequence[float]`` to a type checker: pass ``array.tolist()`` to have it checked).
Vector = Sequence[float]

__all__ = [
    "ActuatorDict",
    "CheongChungYoumController",
    "ConstantSignal",
    "ControllerDict",
    "CubicReference",
    "DelucaSicilianoController",
    "DisturbanceDict",
    "ElasticJointDict",
    "ElasticJointRigidController",
    "ExponentialReference",
    "ExponentialRestToRestReference",
    "FeliuController",
    "FlexibleArmFields",
    "FlexibleArmPlant",
    "FlexibleLinkDict",
    "FrictionDict",
    "InitialStateDict",
    "InversionController",
    "JointPdController",
    "LineReference",
    "MetricsDict",
    "ChirpSignal",
    "MultisineSignal",
    "OpenLoopController",
    "StateFeedbackController",
    "StateFeedbackIntegral",
    "LqrWeights",
    "GainDesignDict",
    "PlanarLinkDict",
    "PlantDict",
    "PlantModelDict",
    "QuinticReference",
    "ReferenceDict",
    "RegulatorController",
    "RobustCompositeController",
    "ScenarioDict",
    "SensorsDict",
    "SetPointReference",
    "ShaperDict",
    "SignalDict",
    "SingleLinkElasticJointFields",
    "SingleLinkElasticJointPlant",
    "SinusoidReference",
    "SinusoidSignal",
    "SpongCompositeController",
    "StepSignal",
    "TableSignal",
    "TwoLinkElasticJointFields",
    "TwoLinkElasticJointPlant",
    "TwoSegmentFields",
    "TwoSegmentPlant",
    "Vector",
]

# ------------------------------------------------------------------------------------ plant
# Every plant field is optional (a `preset` supplies the rest). `<Kind>Fields` are the fields
# without `kind` — what `controller.model` may give, its kind defaulting to the plant's.


class FlexibleLinkDict(TypedDict):
    """One link of a ``flexible_arm`` and its hub."""

    length_m: float
    density_kg_m: float
    mass_kg: float
    com_m: float
    inertia_kg_m2: float
    flexural_rigidity_nm2: float
    hub_mass_kg: float
    hub_inertia_kg_m2: float


class _SqrtStiffnessDamping(TypedDict):
    sqrt_stiffness: float


class _RatioDamping(TypedDict):
    ratio: float


class FrictionDict(TypedDict, total=False):
    """Joint friction ``b q̇ + F_c tanh(q̇ / v_s)`` (``velocity_scale_rad_s`` is required), or
    with ``model = "stick_slip"`` exact sticking within ``breakaway_nm`` (no velocity scale)."""

    model: Literal["tanh", "stick_slip"]
    viscous_nms_per_rad: float
    coulomb_nm: float
    velocity_scale_rad_s: float
    breakaway_nm: float


class FlexibleArmFields(TypedDict, total=False):
    """The fields of a ``flexible_arm`` plant."""

    preset: str
    links: List[FlexibleLinkDict]
    payload_mass_kg: float
    payload_inertia_kg_m2: float
    gravity_m_s2: float
    damping: Union[Literal["none"], _SqrtStiffnessDamping, _RatioDamping]
    joint_friction: List[FrictionDict]
    #: 1 ..= 6 clamped-mass modes per link (default 2); other than 2: one link, open loop or
    #: prescribed motion.
    modes_per_link: int
    #: geometric (centrifugal) stiffening, default "none" (the papers' model).
    stiffening: Literal["none", "centrifugal"]


class _FlexibleArmKind(TypedDict):
    kind: Literal["flexible_arm"]


class FlexibleArmPlant(_FlexibleArmKind, FlexibleArmFields):
    """``plant.kind = "flexible_arm"``."""


class TwoSegmentFields(TypedDict, total=False):
    """The fields of a ``two_segment`` plant."""

    preset: str
    mass_kg: float
    length_m: float
    stiffness_nm_per_rad: float
    joint_damping_nms_per_rad: float
    spring_damping_nms_per_rad: float
    gravity_m_s2: float


class _TwoSegmentKind(TypedDict):
    kind: Literal["two_segment"]


class TwoSegmentPlant(_TwoSegmentKind, TwoSegmentFields):
    """``plant.kind = "two_segment"``."""


class SingleLinkElasticJointFields(TypedDict, total=False):
    """The fields of a ``single_link_elastic_joint`` plant."""

    preset: str
    mass_kg: float
    com_distance_m: float
    inertia_kg_m2: float
    gravity_m_s2: float
    stiffness_nm_per_rad: float
    motor_inertia_kg_m2: float
    motor_damping_nms_per_rad: float
    link_damping_nms_per_rad: float


class _SingleLinkElasticJointKind(TypedDict):
    kind: Literal["single_link_elastic_joint"]


class SingleLinkElasticJointPlant(_SingleLinkElasticJointKind, SingleLinkElasticJointFields):
    """``plant.kind = "single_link_elastic_joint"``."""


class PlanarLinkDict(TypedDict):
    """One rigid link of a ``two_link_elastic_joint`` arm."""

    mass_kg: float
    length_m: float
    com_distance_m: float
    inertia_kg_m2: float


class _ElasticJointRequired(TypedDict):
    stiffness_nm_per_rad: float
    motor_inertia_kg_m2: float


class ElasticJointDict(_ElasticJointRequired, total=False):
    """One elastic joint of a ``two_link_elastic_joint`` arm."""

    motor_damping_nms_per_rad: float
    link_damping_nms_per_rad: float


class TwoLinkElasticJointFields(TypedDict, total=False):
    """The fields of a ``two_link_elastic_joint`` plant."""

    preset: str
    links: List[PlanarLinkDict]
    joints: List[ElasticJointDict]
    gravity_m_s2: float


class _TwoLinkElasticJointKind(TypedDict):
    kind: Literal["two_link_elastic_joint"]


class TwoLinkElasticJointPlant(_TwoLinkElasticJointKind, TwoLinkElasticJointFields):
    """``plant.kind = "two_link_elastic_joint"``."""


#: ``plant``: one TypedDict per kind.
PlantDict = Union[FlexibleArmPlant, TwoSegmentPlant, SingleLinkElasticJointPlant,
                  TwoLinkElasticJointPlant]

#: ``controller.model``: a plant of the plant's kind, ``kind`` optional.
PlantModelDict = Union[PlantDict, FlexibleArmFields, TwoSegmentFields,
                       SingleLinkElasticJointFields, TwoLinkElasticJointFields]

# ------------------------------------------------------------------------------- signals


class ConstantSignal(TypedDict):
    """``kind = "constant"``: ``value`` (N m)."""

    kind: Literal["constant"]
    value: float


class _StepRequired(TypedDict):
    kind: Literal["step"]
    time_s: float
    after: float


class StepSignal(_StepRequired, total=False):
    """``kind = "step"``: ``before`` (default 0) until ``time_s``, then ``after``."""

    before: float


class _SinusoidSignalRequired(TypedDict):
    kind: Literal["sinusoid"]
    amplitude: float
    angular_frequency_rad_s: float


class SinusoidSignal(_SinusoidSignalRequired, total=False):
    """``kind = "sinusoid"``: ``offset + amplitude sin(ω t + phase)``."""

    phase_rad: float
    offset: float


class _ChirpRequired(TypedDict):
    kind: Literal["chirp"]
    amplitude: float
    start_frequency_hz: float
    end_frequency_hz: float
    duration_s: float


class ChirpSignal(_ChirpRequired, total=False):
    """``kind = "chirp"``: a linear or logarithmic frequency sweep."""

    start_time_s: float
    offset: float
    spacing: Literal["linear", "logarithmic"]


class _MultisineRequired(TypedDict):
    kind: Literal["multisine"]
    amplitudes: Vector
    frequencies_hz: Vector


class MultisineSignal(_MultisineRequired, total=False):
    """``kind = "multisine"``: ``offset + Σ aᵢ sin(2π fᵢ t + φᵢ)``."""

    phases_rad: Vector
    offset: float


class _TableKind(TypedDict):
    kind: Literal["table"]


class TableSignal(_TableKind, total=False):
    """``kind = "table"``: ``times_s`` and ``values``, or a CSV ``file``."""

    times_s: Vector
    values: Vector
    file: str


#: One actuator's torque signal (``controller.signals``, ``disturbance.signals``).
SignalDict = Union[ConstantSignal, StepSignal, SinusoidSignal, ChirpSignal, MultisineSignal,
                   TableSignal]

# ---------------------------------------------------------------------------- controller
# Every controller may carry `model`: the plant the law was designed on.


class _ModelField(TypedDict, total=False):
    model: PlantModelDict


class _DelucaSicilianoRequired(TypedDict):
    kind: Literal["deluca_siciliano"]
    kp: Vector
    kd: Vector


class DelucaSicilianoController(_DelucaSicilianoRequired, _ModelField, total=False):
    """``controller.kind = "deluca_siciliano"``."""

    gravity_compensation: Literal["constant", "configuration"]


class _CheongChungYoumRequired(TypedDict):
    kind: Literal["cheong_chung_youm"]
    kp_n_m: Vector
    kv_n_s_m: Vector
    epsilon: float


class CheongChungYoumController(_CheongChungYoumRequired, _ModelField):
    """``controller.kind = "cheong_chung_youm"``."""


class _RegulatorKind(TypedDict):
    kind: Literal["linear_regulator", "direct_regulator", "indirect_regulator",
                  "mixed_regulator"]


class RegulatorController(_RegulatorKind, _ModelField, total=False):
    """The seed 002 regulators: ``poles`` as ``[[re, im], [re, im]]``."""

    poles: Sequence[Vector]
    deformation: Literal["third_order", "first_order"]


class _InversionRequired(TypedDict):
    kind: Literal["inversion"]
    position_gain: float
    rate_gain: float


class InversionController(_InversionRequired, _ModelField):
    """``controller.kind = "inversion"``."""


class _Bandwidth(TypedDict):
    natural_freq_rad_s: float
    damping_ratio: float


class _FeliuRequired(TypedDict):
    kind: Literal["feliu_nested_loops", "feliu_joint_pd", "feliu_joint_pid"]
    inner_bandwidth_rad_s: float
    outer: _Bandwidth
    tip_rate_filter_s: float
    setpoint_filter_rad_s: float


class FeliuController(_FeliuRequired, _ModelField):
    """``controller.kind = "feliu_nested_loops"``, ``"feliu_joint_pd"`` or ``"feliu_joint_pid"``."""


class _ElasticJointRigidRequired(TypedDict):
    kind: Literal["elastic_joint_rigid"]
    slow_law: Literal["computed_torque", "pid"]
    kp: Vector
    kv: Vector


class ElasticJointRigidController(_ElasticJointRigidRequired, _ModelField, total=False):
    """``controller.kind = "elastic_joint_rigid"`` (``ki`` only with ``slow_law = "pid"``)."""

    ki: Vector


class _SpongCompositeRequired(TypedDict):
    kind: Literal["spong_composite"]
    kp: Vector
    kv: Vector
    fast_kp: Vector
    fast_kv: Vector
    fast_gain_reading: Literal["real_time", "stretched_time"]


class SpongCompositeController(_SpongCompositeRequired, _ModelField):
    """``controller.kind = "spong_composite"``."""


class _RobustCompositeRequired(TypedDict):
    kind: Literal["robust_composite"]
    kp: Vector
    kv: Vector
    ki: Vector
    fast_kp: Vector
    fast_kv: Vector
    fast_gain_reading: Literal["real_time", "stretched_time"]


class RobustCompositeController(_RobustCompositeRequired, _ModelField):
    """``controller.kind = "robust_composite"``."""


class _OpenLoopRequired(TypedDict):
    kind: Literal["open_loop"]
    signals: List[SignalDict]


class OpenLoopController(_OpenLoopRequired, _ModelField):
    """``controller.kind = "open_loop"``: the torque is ``signals``, one per actuator."""


class StateFeedbackIntegral(TypedDict):
    """``controller.integral`` of ``state_feedback``: K_i ∫(q* − q) on named coordinates."""

    coordinates: List[str]
    gain: List[Vector]


class LqrWeights(TypedDict):
    """``controller.gain.lqr`` of ``state_feedback``: diag Q (2N values ≥ 0, q then q̇) and
    diag R (one value > 0 per actuator)."""

    q: Vector
    r: Vector


class GainDesignDict(TypedDict):
    """``controller.gain = {lqr = {...}}``: the discrete LQR designed at setup on the plant
    linearized at ``controller.pose``."""

    lqr: LqrWeights


class _StateFeedbackRequired(TypedDict):
    kind: Literal["state_feedback"]
    gain: Union[List[Vector], GainDesignDict]


class StateFeedbackController(_StateFeedbackRequired, total=False):
    """``controller.kind = "state_feedback"``: u = u* + K (x* − x) (flexarm.design). With a
    gain matrix, ``state`` (x*) and ``torque`` (u*) are required; with ``gain = {lqr = ...}``,
    ``pose`` is, and x*, u* are the static equilibrium there."""

    state: Vector
    torque: Vector
    pose: Vector
    integral: StateFeedbackIntegral


class JointPdController(TypedDict):
    """``controller.kind = "joint_pd"``: u = K_p (θ_d − θ) + K_d (θ̇_d − θ̇) (two-segment and
    flexible arms)."""

    kind: Literal["joint_pd"]
    kp: Vector
    kd: Vector


class PrescribedController(TypedDict):
    """``controller.kind = "prescribed"``: the joints move along the ``reference`` (no law);
    ``u`` records the torque that realises the motion (flexible arms)."""

    kind: Literal["prescribed"]


#: ``controller``: one TypedDict per law.
ControllerDict = Union[DelucaSicilianoController, CheongChungYoumController,
                       RegulatorController, InversionController, FeliuController,
                       ElasticJointRigidController, SpongCompositeController,
                       RobustCompositeController, OpenLoopController,
                       StateFeedbackController, JointPdController, PrescribedController]

# ----------------------------------------------------------------------------- reference


class _ShaperRequired(TypedDict):
    kind: Literal["zv", "zvd", "zvdd", "ei", "two_hump_ei"]
    #: ``[[frequency_hz, damping_ratio], ...]`` or ``"model"`` (the closed loop's dominant modes).
    modes: Union[List[Vector], Literal["model"]]


class ShaperDict(_ShaperRequired, total=False):
    """``reference.shaper``: an input shaper on a trajectory reference (docs/scenarios.md)."""

    v_tol: float
    model_modes: int
    frequency_scale: float


class SetPointReference(TypedDict):
    """``reference.kind = "set_point"``."""

    kind: Literal["set_point"]
    position: Vector


class _QuinticReferenceRequired(TypedDict):
    kind: Literal["quintic"]
    start_time_s: float
    end_time_s: float
    start_position: Vector
    end_position: Vector


class QuinticReference(_QuinticReferenceRequired, total=False):
    """``reference.kind = "quintic"`` (rest to rest)."""

    shaper: ShaperDict


class _CubicReferenceRequired(TypedDict):
    kind: Literal["cubic"]
    start_time_s: float
    end_time_s: float
    start_position: Vector
    end_position: Vector


class CubicReference(_CubicReferenceRequired, total=False):
    """``reference.kind = "cubic"`` (rest to rest)."""

    shaper: ShaperDict


class _SinusoidReferenceRequired(TypedDict):
    kind: Literal["sinusoid"]
    amplitude: Vector
    angular_frequency_rad_s: Vector


class SinusoidReference(_SinusoidReferenceRequired, total=False):
    """``reference.kind = "sinusoid"``."""

    offset: Vector
    phase_rad: Vector
    shaper: ShaperDict


class _LineRequired(TypedDict):
    kind: Literal["line"]
    start_time_s: float
    end_time_s: float
    end_point_m: Vector


class LineReference(_LineRequired, total=False):
    """``reference.kind = "line"`` (Cartesian)."""

    start_point_m: Vector
    shaper: ShaperDict


class _ExponentialRequired(TypedDict):
    kind: Literal["exponential"]
    final_value: Vector
    weight_1: Vector
    time_constant_1_s: float
    weight_2: Vector
    time_constant_2_s: float


class ExponentialReference(_ExponentialRequired, total=False):
    """``reference.kind = "exponential"``."""

    start_time_s: float
    shaper: ShaperDict


class _ExponentialRestToRestRequired(TypedDict):
    kind: Literal["exponential_rest_to_rest"]
    start_position: Vector
    end_position: Vector
    time_constant_1_s: float
    time_constant_2_s: float


class ExponentialRestToRestReference(_ExponentialRestToRestRequired, total=False):
    """``reference.kind = "exponential_rest_to_rest"``."""

    start_time_s: float
    shaper: ShaperDict


class _SpinUpRequired(TypedDict):
    kind: Literal["spin_up"]
    omega_rad_s: Vector
    ramp_s: float


class SpinUpReference(_SpinUpRequired, total=False):
    """``reference.kind = "spin_up"``: from rest to the rate ``omega_rad_s`` over ``ramp_s``
    (Kane, Ryan & Banerjee 1987)."""

    shaper: ShaperDict


#: ``reference``: one TypedDict per kind.
ReferenceDict = Union[SetPointReference, QuinticReference, CubicReference, SinusoidReference,
                      LineReference, ExponentialReference, ExponentialRestToRestReference,
                      SpinUpReference]

# ----------------------------------------------------------------------------- top level


class InitialStateDict(TypedDict, total=False):
    """``initial_state``: generalized coordinates and rates (default zero)."""

    q: Vector
    qd: Vector


class ActuatorDict(TypedDict):
    """``actuator``: one torque bound per actuator (N m)."""

    torque_limit_nm: Vector


class SensorsDict(TypedDict, total=False):
    """``sensors``: seeded noise and quantization per channel."""

    seed: int
    noise_std: Dict[str, float]
    quantization: Dict[str, float]


class _ReadingRequired(TypedDict):
    kind: Literal["encoder", "tachometer", "strain_gauge", "accelerometer", "camera"]


class ReadingDict(_ReadingRequired, total=False):
    """One reading of ``estimator.sensors`` (joints and links 0-based; ``axis``: an
    accelerometer's ``"tangential"`` or ``"normal"``, a camera's ``"x"`` or ``"y"``)."""

    axis: str
    joint: int
    counts_per_rev: int
    link: int
    x_m: float
    half_thickness_m: float
    noise_std: float
    bias: float
    delayed: bool


class _EstimatorRequired(TypedDict):
    kind: Literal["kalman", "model_predictor", "luenberger"]
    sensors: List[ReadingDict]


class EstimatorDict(_EstimatorRequired, total=False):
    """``estimator``: the law on a state estimate from simulated sensors.
    ``process_accel_std`` for ``kalman`` / ``model_predictor``; ``poles`` (a list of
    ``[freq_hz, zeta]`` or ``freq_hz`` entries, or ``{"speedup": k}``) for ``luenberger``;
    ``torque_bias`` adds a torque bias per joint (``torque_bias_drift_nm_s`` with a Kalman
    design)."""

    process_accel_std: float
    poles: Union[List[Union[float, List[float]]], Dict[str, float]]
    torque_bias: bool
    torque_bias_drift_nm_s: float
    seed: int
    at: Union[Literal["initial", "final"], Dict[str, List[float]]]


class MetricsDict(TypedDict, total=False):
    """``metrics``: settling band and divergence bound."""

    settling_band: float
    divergence_bound: float


class DisturbanceDict(TypedDict):
    """``disturbance``: a torque per actuator added on top of the law's."""

    signals: List[SignalDict]


class _ScenarioRequired(TypedDict):
    plant: PlantDict
    controller: ControllerDict
    control_rate_hz: float
    duration_s: float


class ScenarioDict(_ScenarioRequired, total=False):
    """A scenario as a dict (``flexarm.load_scenario``, ``from_toml`` and ``from_json``
    return one; ``flexarm.simulate`` takes one)."""

    name: str
    description: str
    reference: ReferenceDict
    initial_state: InitialStateDict
    substeps: int
    integrator: Literal["rk4", "semi_implicit_euler", "imex_friction"]
    actuator: ActuatorDict
    sensors: SensorsDict
    estimator: EstimatorDict
    metrics: MetricsDict
    disturbance: DisturbanceDict
    validation: Dict[str, Any]
