//! The scenario runner: validates a [`Scenario`], builds plant, controller and reference once,
//! runs the fixed-rate loop of [`crate::closed_loop::run_with`] with zero-order hold, and
//! records every sample into buffers sized before the loop.
//!
//! What the controlled output (`SimResult::tip`) is depends on the controller kind:
//! joint angles θ for `deluca_siciliano`, the real tip position (m) for `cheong_chung_youm`,
//! y = θ + δ/2 (rad) for the seed 002 regulators and the inversion law, the tip angle
//! atan2(y_tip, x_tip) (rad) for the Feliu laws, the link angles (rad) for the seed 004
//! elastic-joint laws. See `docs/scenarios.md`.

use crate::closed_loop::{run_with, LoopTiming};
use crate::scenario::*;
use crate::{metrics, FlexarmError, ScenarioError, SimResult, SimulationError, Table};
use flex_ctrl::laws::cheong_chung_youm::{
    CartesianGains, CartesianPath, CartesianReference, CheongChungYoum, TipSensors,
};
use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, GravityCompensation, JointSensors};
use flex_ctrl::laws::elastic_joint_composite::{
    CompositeParts, ControllerModel, ElasticJointComposite, FastGains,
    JointSensors as ElasticJointSensors, RigidLaw,
};
use flex_ctrl::laws::feliu_nested_loops::{
    ArmSensors as FeliuSensors, Bandwidth, FeliuNestedLoops, JointPd, NestedLoopDesign,
};
use flex_ctrl::laws::output_regulation::{
    ArmSensors as RegSensors, DirectRegulator, IndirectRegulator, InversionLaw, LinearRegulator,
    MixedRegulator, Poles, ReferenceDeformation,
};
use flex_ctrl::trajectory::{
    ExponentialReference, Polynomial, Sample, Sinusoid, StraightLine, Trajectory,
};
use flex_ctrl::{ControlLaw, TorqueLimits};
use flex_dyn::friction::{Friction, JointFriction, WithFriction};
use flex_dyn::integrate::imex::{
    stage_stiffness, STAGE_STIFFNESS_RATING as IMEX_STAGE_STIFFNESS_RATING,
};
use flex_dyn::models::elastic_joint::{
    ElasticJointRobot, JointParams, PendulumLink, PlanarLinkParams, PlanarTwoLink, RigidLinks,
    SingleLinkElasticJoint, TwoLinkElasticJoint,
};
use flex_dyn::models::flexible_link::{
    FlexibleArmParams, FlexibleLinkArm, LinkParams, ModalDamping,
};
use flex_dyn::models::two_segment::{TwoSegmentArm, TwoSegmentParams};
use flex_dyn::nalgebra::SVector;
use flex_dyn::{Method, ParamError, Plant, State};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs a scenario. Invalid scenarios give [`FlexarmError::Scenario`] naming the field; a
/// run that goes unstable is a result with `diverged = true`, not an error. No panic escapes:
/// one would be a bug, reported as [`FlexarmError::Simulation`].
pub fn simulate(scenario: &Scenario) -> Result<SimResult, FlexarmError> {
    match catch_unwind(AssertUnwindSafe(|| build_and_run(scenario))) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(SimulationError {
                message: format!("internal error (please report): {what}"),
            }
            .into())
        }
    }
}

/// Parses JSON text and runs it.
pub fn simulate_json(text: &str) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_json_str(text)?)
}

/// Parses TOML text and runs it.
pub fn simulate_toml(text: &str) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_toml_str(text)?)
}

/// Runs a scenario given as a JSON value (a Python dict).
pub fn simulate_value(value: serde_json::Value) -> Result<SimResult, FlexarmError> {
    simulate(&Scenario::from_value(value)?)
}

/// Checks a scenario without running it (everything [`simulate`] would reject up front,
/// including the constructors' parameter checks).
pub fn validate(scenario: &Scenario) -> Result<(), ScenarioError> {
    let mut dry = scenario.clone();
    // Validation is the same code path on a one-period run.
    let setup = Setup::new(scenario)?;
    dry.duration_s = setup.period_s;
    match build_and_run(&dry) {
        Ok(_) => Ok(()),
        Err(FlexarmError::Scenario(e)) => Err(e),
        Err(FlexarmError::Simulation(_)) => Ok(()),
    }
}

// ---------------------------------------------------------------------------- helpers

fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        path: path.into(),
        message: message.into(),
    }
}

/// A constructor's [`ParamError`] with its field placed under the scenario path `prefix`.
fn param(prefix: &str, e: ParamError) -> ScenarioError {
    let field = match (e.group.is_empty(), e.index) {
        (false, Some(i)) => format!("{}[{}].{}", e.group, i, e.field),
        (false, None) => format!("{}.{}", e.group, e.field),
        (true, Some(i)) => format!("{}[{}]", e.field, i),
        (true, None) => e.field.to_string(),
    };
    err(
        format!("{prefix}.{field}"),
        format!("{}, got {}", e.requirement, e.value),
    )
}

fn finite(path: &str, x: f64) -> Result<f64, ScenarioError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(path, format!("must be finite, got {x}")))
    }
}

fn vector<const D: usize>(path: &str, v: &[f64]) -> Result<SVector<f64, D>, ScenarioError> {
    if v.len() != D {
        return Err(err(
            path,
            format!("expected {D} values, got {} ({v:?})", v.len()),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        finite(&format!("{path}[{i}]"), *x)?;
    }
    Ok(SVector::from_column_slice(v))
}

/// Timing and options shared by every kind, validated.
#[derive(Debug, Clone)]
struct Setup {
    period_s: f64,
    /// Control periods; the run records `periods + 1` samples, t = 0 … duration.
    periods: usize,
    substeps: usize,
    method: Method,
    band: Option<f64>,
    sensors: Option<SensorSpec>,
}

impl Setup {
    fn new(s: &Scenario) -> Result<Self, ScenarioError> {
        let rate = s.control_rate_hz;
        if !(rate.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate)) {
            return Err(err(
                "control_rate_hz",
                format!("must be in [{MIN_RATE_HZ}, {MAX_RATE_HZ}] Hz, got {rate}"),
            ));
        }
        let d = s.duration_s;
        if !(d.is_finite() && d > 0.0) {
            return Err(err(
                "duration_s",
                format!("must be finite and > 0, got {d}"),
            ));
        }
        let periods_f = (d * rate).round();
        if periods_f < 1.0 {
            return Err(err(
                "duration_s",
                format!("must be at least one control period (1/{rate} s), got {d}"),
            ));
        }
        if periods_f + 1.0 > MAX_SAMPLES as f64 {
            return Err(err(
                "duration_s",
                format!(
                    "{d} s at {rate} Hz gives {periods_f} samples, more than the cap of {MAX_SAMPLES}"
                ),
            ));
        }
        if !(1..=MAX_SUBSTEPS).contains(&s.substeps) {
            return Err(err(
                "substeps",
                format!("must be in [1, {MAX_SUBSTEPS}], got {}", s.substeps),
            ));
        }
        if let Some(b) = s.metrics.settling_band {
            if !(b.is_finite() && b > 0.0) {
                return Err(err(
                    "metrics.settling_band",
                    format!("must be finite and > 0, got {b}"),
                ));
            }
        }
        Ok(Self {
            period_s: 1.0 / rate,
            periods: periods_f as usize,
            substeps: s.substeps,
            method: match s.integrator {
                Integrator::Rk4 => Method::Rk4,
                Integrator::SemiImplicitEuler => Method::SemiImplicitEuler,
                Integrator::ImexFriction => Method::ImexFriction,
            },
            band: s.metrics.settling_band,
            sensors: s.sensors.clone(),
        })
    }

    fn timing(&self) -> LoopTiming<f64> {
        LoopTiming {
            control_period_s: self.period_s,
            substeps: self.substeps,
            method: self.method,
            steps: self.periods + 1,
        }
    }
}

fn start<const N: usize>(s: &Scenario) -> Result<State<f64, N>, ScenarioError> {
    let q = match &s.initial_state.q {
        Some(v) => vector::<N>("initial_state.q", v)?,
        None => SVector::zeros(),
    };
    let qd = match &s.initial_state.qd {
        Some(v) => vector::<N>("initial_state.qd", v)?,
        None => SVector::zeros(),
    };
    Ok(State::new(q, qd))
}

fn limits<const U: usize>(s: &Scenario) -> Result<TorqueLimits<f64, U>, ScenarioError> {
    match &s.actuator {
        None => Ok(TorqueLimits::unlimited()),
        Some(a) => {
            let v = vector::<U>("actuator.torque_limit_nm", &a.torque_limit_nm)?;
            TorqueLimits::symmetric(v).map_err(|e| {
                err(
                    format!("actuator.torque_limit_nm[{}]", e.index.unwrap_or(0)),
                    format!("{}, got {}", e.requirement, e.value),
                )
            })
        }
    }
}

// ------------------------------------------------------------------------------ sensors

/// A law's sensor readings as named channels, for noise and quantization.
pub(crate) trait SensorChannels {
    /// Channel names, in the order noise is drawn.
    const CHANNELS: &'static [&'static str];
    /// The values of channel `i` (empty for an unknown index).
    fn channel_mut(&mut self, i: usize) -> &mut [f64];
}

impl<const L: usize, const M: usize> SensorChannels for JointSensors<f64, L, M> {
    const CHANNELS: &'static [&'static str] = &["theta_rad", "theta_rate_rad_s", "deflection_m"];
    fn channel_mut(&mut self, i: usize) -> &mut [f64] {
        match i {
            0 => self.theta_rad.as_mut_slice(),
            1 => self.theta_rate_rad_s.as_mut_slice(),
            2 => self.deflection_m.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl SensorChannels for TipSensors<f64> {
    const CHANNELS: &'static [&'static str] = &["theta_rad", "theta_rate_rad_s", "tip_position_m"];
    fn channel_mut(&mut self, i: usize) -> &mut [f64] {
        match i {
            0 => self.theta_rad.as_mut_slice(),
            1 => self.theta_rate_rad_s.as_mut_slice(),
            2 => self.tip_position_m.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl SensorChannels for RegSensors<f64> {
    const CHANNELS: &'static [&'static str] = &[
        "joint_angle_rad",
        "joint_rate_rad_per_s",
        "deflection_rad",
        "deflection_rate_rad_per_s",
    ];
    fn channel_mut(&mut self, i: usize) -> &mut [f64] {
        match i {
            0 => std::slice::from_mut(&mut self.joint_angle_rad),
            1 => std::slice::from_mut(&mut self.joint_rate_rad_per_s),
            2 => std::slice::from_mut(&mut self.deflection_rad),
            3 => std::slice::from_mut(&mut self.deflection_rate_rad_per_s),
            _ => &mut [],
        }
    }
}

impl<const L: usize> SensorChannels for ElasticJointSensors<f64, L> {
    const CHANNELS: &'static [&'static str] = &[
        "link_angle_rad",
        "link_rate_rad_s",
        "motor_angle_rad",
        "motor_rate_rad_s",
    ];
    fn channel_mut(&mut self, i: usize) -> &mut [f64] {
        match i {
            0 => self.link_angle_rad.as_mut_slice(),
            1 => self.link_rate_rad_s.as_mut_slice(),
            2 => self.motor_angle_rad.as_mut_slice(),
            3 => self.motor_rate_rad_s.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl SensorChannels for FeliuSensors<f64> {
    const CHANNELS: &'static [&'static str] =
        &["motor_angle_rad", "motor_rate_rad_s", "tip_angle_rad"];
    fn channel_mut(&mut self, i: usize) -> &mut [f64] {
        match i {
            0 => std::slice::from_mut(&mut self.motor_angle_rad),
            1 => std::slice::from_mut(&mut self.motor_rate_rad_s),
            2 => std::slice::from_mut(&mut self.tip_angle_rad),
            _ => &mut [],
        }
    }
}

/// Seeded Gaussian noise (SplitMix64 + Box–Muller) and quantization, applied to the law's
/// sensors at every sample, channel by channel in the order of `CHANNELS`, component by
/// component: x ← x + σ n, then x ← step · round(x / step).
#[derive(Debug, Clone)]
struct Noise {
    state: u64,
    spare: Option<f64>,
    /// (channel index, σ, quantization step or 0).
    channels: Vec<(usize, f64, f64)>,
}

impl Noise {
    fn new(spec: &SensorSpec, names: &[&str], law: &str) -> Result<Self, ScenarioError> {
        let lookup = |section: &str, key: &str| {
            names.iter().position(|n| n == &key).ok_or_else(|| {
                err(
                    format!("sensors.{section}.{key}"),
                    format!(
                        "unknown sensor channel of `{law}`, expected one of {}",
                        names.join(", ")
                    ),
                )
            })
        };
        let mut channels: Vec<(usize, f64, f64)> = Vec::new();
        for (key, std) in &spec.noise_std {
            let i = lookup("noise_std", key)?;
            if !(std.is_finite() && *std >= 0.0) {
                return Err(err(
                    format!("sensors.noise_std.{key}"),
                    format!("must be finite and >= 0, got {std}"),
                ));
            }
            channels.push((i, *std, 0.0));
        }
        for (key, step) in &spec.quantization {
            let i = lookup("quantization", key)?;
            if !(step.is_finite() && *step > 0.0) {
                return Err(err(
                    format!("sensors.quantization.{key}"),
                    format!("must be finite and > 0, got {step}"),
                ));
            }
            match channels.iter_mut().find(|c| c.0 == i) {
                Some(c) => c.2 = *step,
                None => channels.push((i, 0.0, *step)),
            }
        }
        channels.sort_by_key(|c| c.0);
        Ok(Self {
            state: spec.seed,
            spare: None,
            channels,
        })
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn normal(&mut self) -> f64 {
        if let Some(x) = self.spare.take() {
            return x;
        }
        // u1 in (0, 1], u2 in [0, 1).
        let u1 = ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
        let u2 = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }

    fn apply<S: SensorChannels>(&mut self, sensors: &mut S) {
        for c in 0..self.channels.len() {
            let (i, std, step) = self.channels[c];
            let n = sensors.channel_mut(i).len();
            for k in 0..n {
                let noise = if std > 0.0 { std * self.normal() } else { 0.0 };
                if let Some(x) = sensors.channel_mut(i).get_mut(k) {
                    *x += noise;
                    if step > 0.0 {
                        *x = step * (*x / step).round();
                    }
                }
            }
        }
    }
}

// ------------------------------------------------------------------------------- execute

/// The loop and the recorder shared by every kind.
#[allow(clippy::too_many_arguments)] // one call site per kind; a struct would only rename them
fn execute<P, L, const N: usize, const U: usize, const Y: usize>(
    plant: &P,
    law: &L,
    setup: &Setup,
    law_kind: &str,
    start: State<f64, N>,
    sense: impl Fn(&State<f64, N>) -> L::Sensors,
    output: impl Fn(&State<f64, N>) -> SVector<f64, Y>,
    reference: impl Fn(f64) -> SVector<f64, Y>,
    coordinate_names: Vec<String>,
) -> Result<SimResult, ScenarioError>
where
    P: Plant<f64, N, U>,
    L: ControlLaw<f64, U>,
    L::Sensors: SensorChannels,
{
    let mut noise = match &setup.sensors {
        Some(spec) => Some(Noise::new(spec, L::Sensors::CHANNELS, law_kind)?),
        None => None,
    };
    let timing = setup.timing();
    let rows = timing.steps;
    let mut r = SimResult {
        t: Vec::with_capacity(rows),
        q: Table::with_capacity(N, rows),
        qd: Table::with_capacity(N, rows),
        u: Table::with_capacity(U, rows),
        tip: Table::with_capacity(Y, rows),
        reference: Table::with_capacity(Y, rows),
        error: Table::with_capacity(Y, rows),
        energy: Vec::with_capacity(rows),
        coordinate_names,
        ..SimResult::default()
    };
    let measure = |_t: f64, s: &State<f64, N>| {
        let mut x = sense(s);
        if let Some(n) = noise.as_mut() {
            n.apply(&mut x);
        }
        x
    };
    let end = run_with(plant, law, measure, start, timing, |t, s, out| {
        let y = output(s);
        let yr = reference(t);
        let e = yr - y;
        let energy = plant.total_energy(s);
        let ok = energy.is_finite()
            && y.iter()
                .chain(yr.iter())
                .chain(e.iter())
                .all(|x| x.is_finite());
        if ok {
            r.t.push(t);
            r.q.push_row(s.q.as_slice());
            r.qd.push_row(s.qd.as_slice());
            r.u.push_row(out.torque.as_slice());
            r.tip.push_row(y.as_slice());
            r.reference.push_row(yr.as_slice());
            r.error.push_row(e.as_slice());
            r.energy.push(energy);
        }
        ok
    });
    r.diverged = end.diverged;
    r.diverged_at = if end.diverged {
        r.t.last().copied().or(end.diverged_at)
    } else {
        None
    };
    r.metrics = metrics::compute(
        &r.t,
        &r.error,
        &r.u,
        &r.energy,
        setup.period_s,
        setup.band,
        r.diverged,
    );
    Ok(r)
}

// ---------------------------------------------------------------------------- references

/// A reference of D components built from the scenario.
#[derive(Debug, Clone, Copy)]
enum Reference<const D: usize> {
    SetPoint(SVector<f64, D>),
    Polynomial(Polynomial<f64, D>),
    Sinusoid(Sinusoid<f64, D>),
    Line(StraightLine<f64, D>),
    Exponential(ExponentialReference<f64, D>),
}

impl<const D: usize> Trajectory<f64, D> for Reference<D> {
    fn sample(&self, t: f64) -> Sample<f64, D> {
        match self {
            Self::SetPoint(p) => Sample::at_rest(*p),
            Self::Polynomial(p) => p.sample(t),
            Self::Sinusoid(s) => s.sample(t),
            Self::Line(l) => l.sample(t),
            Self::Exponential(x) => x.sample(t),
        }
    }
    fn sample_stencil(&self, t: f64, h: f64) -> [Sample<f64, D>; 3] {
        match self {
            Self::SetPoint(p) => [Sample::at_rest(*p); 3],
            Self::Polynomial(p) => p.sample_stencil(t, h),
            Self::Sinusoid(s) => s.sample_stencil(t, h),
            Self::Line(l) => l.sample_stencil(t, h),
            Self::Exponential(x) => x.sample_stencil(t, h),
        }
    }
}

impl CartesianPath<f64> for Reference<2> {
    fn sample(&self, t: f64) -> CartesianReference<f64> {
        let s = Trajectory::sample(self, t);
        CartesianReference {
            position_m: s.position(),
            velocity_m_s: s.velocity(),
            acceleration_m_s2: s.acceleration(),
        }
    }
}

const REF: &str = "reference";

fn required_reference(s: &Scenario) -> Result<&ReferenceSpec, ScenarioError> {
    s.reference.as_ref().ok_or_else(|| {
        err(
            REF,
            format!("missing: `{}` needs a reference", s.controller.law.kind()),
        )
    })
}

fn build_reference<const D: usize>(
    spec: &ReferenceSpec,
    line_start: SVector<f64, D>,
) -> Result<Reference<D>, ScenarioError> {
    let p = |e| param(REF, e);
    Ok(match spec {
        ReferenceSpec::SetPoint(s) => {
            Reference::SetPoint(vector("reference.position", &s.position)?)
        }
        ReferenceSpec::Quintic(s) | ReferenceSpec::Cubic(s) => {
            let a = vector::<D>("reference.start_position", &s.start_position)?;
            let b = vector::<D>("reference.end_position", &s.end_position)?;
            let poly = if matches!(spec, ReferenceSpec::Quintic(_)) {
                Polynomial::quintic_rest_to_rest(s.start_time_s, s.end_time_s, a, b)
            } else {
                Polynomial::cubic_rest_to_rest(s.start_time_s, s.end_time_s, a, b)
            };
            Reference::Polynomial(poly.map_err(p)?)
        }
        ReferenceSpec::Sinusoid(s) => {
            let zeros = vec![0.0; D];
            let off = vector::<D>("reference.offset", s.offset.as_deref().unwrap_or(&zeros))?;
            let amp = vector::<D>("reference.amplitude", &s.amplitude)?;
            let w = vector::<D>(
                "reference.angular_frequency_rad_s",
                &s.angular_frequency_rad_s,
            )?;
            let ph = vector::<D>(
                "reference.phase_rad",
                s.phase_rad.as_deref().unwrap_or(&zeros),
            )?;
            Reference::Sinusoid(Sinusoid::new(off, amp, w, ph).map_err(p)?)
        }
        ReferenceSpec::Line(s) => {
            let a = match &s.start_point_m {
                Some(v) => vector::<D>("reference.start_point_m", v)?,
                None => line_start,
            };
            let b = vector::<D>("reference.end_point_m", &s.end_point_m)?;
            Reference::Line(StraightLine::new(s.start_time_s, s.end_time_s, a, b).map_err(p)?)
        }
        ReferenceSpec::Exponential(s) => Reference::Exponential(
            ExponentialReference::new(
                s.start_time_s,
                vector::<D>("reference.final_value", &s.final_value)?,
                vector::<D>("reference.weight_1", &s.weight_1)?,
                s.time_constant_1_s,
                vector::<D>("reference.weight_2", &s.weight_2)?,
                s.time_constant_2_s,
            )
            .map_err(p)?,
        ),
        ReferenceSpec::ExponentialRestToRest(s) => Reference::Exponential(
            ExponentialReference::rest_to_rest(
                s.start_time_s,
                vector::<D>("reference.start_position", &s.start_position)?,
                vector::<D>("reference.end_position", &s.end_position)?,
                s.time_constant_1_s,
                s.time_constant_2_s,
            )
            .map_err(p)?,
        ),
    })
}

fn set_point<const D: usize>(s: &Scenario) -> Result<SVector<f64, D>, ScenarioError> {
    match required_reference(s)? {
        ReferenceSpec::SetPoint(p) => vector("reference.position", &p.position),
        _ => Err(err(
            "reference.kind",
            format!(
                "`{}` regulates to a set point: the reference must be `set_point`",
                s.controller.law.kind()
            ),
        )),
    }
}

// ------------------------------------------------------------------------------- dispatch

fn wrong_plant(s: &Scenario) -> ScenarioError {
    err(
        "controller.kind",
        format!(
            "`{}` does not run on a `{}` plant",
            s.controller.law.kind(),
            s.plant.kind()
        ),
    )
}

fn build_and_run(s: &Scenario) -> Result<SimResult, FlexarmError> {
    let setup = Setup::new(s)?;
    match &s.plant {
        PlantSpec::FlexibleArm(p) => {
            let plant = resolve_arm(p, "plant")?;
            let model = match &s.controller.model {
                None => None,
                Some(PlantSpec::FlexibleArm(m)) => {
                    let m = resolve_arm(m, "controller.model")?;
                    if m.links.len() != plant.links.len() {
                        return Err(err(
                            "controller.model.links",
                            format!(
                                "must have the plant's {} links, got {}",
                                plant.links.len(),
                                m.links.len()
                            ),
                        )
                        .into());
                    }
                    Some(m)
                }
                Some(other) => {
                    return Err(err(
                        "controller.model.kind",
                        format!(
                            "must be the plant's kind `flexible_arm`, got `{}`",
                            other.kind()
                        ),
                    )
                    .into())
                }
            };
            let model = model.as_ref();
            let links = plant.links.len();
            Ok(match (&s.controller.law, links) {
                (ControllerSpec::DelucaSiciliano(c), 1) => {
                    deluca_siciliano::<1, 3>(s, &setup, c, &plant, model)?
                }
                (ControllerSpec::DelucaSiciliano(c), 2) => {
                    deluca_siciliano::<2, 6>(s, &setup, c, &plant, model)?
                }
                (ControllerSpec::CheongChungYoum(c), 2) => {
                    cheong_chung_youm(s, &setup, c, &plant, model)?
                }
                (ControllerSpec::FeliuNestedLoops(c), 1) => {
                    feliu(s, &setup, c, &plant, model, true)?
                }
                (ControllerSpec::FeliuJointPd(c), 1) => feliu(s, &setup, c, &plant, model, false)?,
                (
                    ControllerSpec::DelucaSiciliano(_)
                    | ControllerSpec::CheongChungYoum(_)
                    | ControllerSpec::FeliuNestedLoops(_)
                    | ControllerSpec::FeliuJointPd(_),
                    n,
                ) => {
                    let want = match &s.controller.law {
                        ControllerSpec::CheongChungYoum(_) => "2",
                        ControllerSpec::DelucaSiciliano(_) => "1 or 2",
                        _ => "1",
                    };
                    return Err(err(
                        "plant.links",
                        format!("`{}` needs {want} links, got {n}", s.controller.law.kind()),
                    )
                    .into());
                }
                _ => return Err(wrong_plant(s).into()),
            })
        }
        PlantSpec::TwoSegment(p) => {
            let plant = two_segment(p, "plant")?;
            let model = match &s.controller.model {
                None => plant,
                Some(PlantSpec::TwoSegment(m)) => two_segment(m, "controller.model")?,
                Some(other) => {
                    return Err(err(
                        "controller.model.kind",
                        format!(
                            "must be the plant's kind `two_segment`, got `{}`",
                            other.kind()
                        ),
                    )
                    .into())
                }
            };
            Ok(regulator(s, &setup, &plant, &model)?)
        }
        PlantSpec::SingleLinkElasticJoint(p) => {
            let plant = single_link_elastic_joint(p, "plant")?;
            let model = match &s.controller.model {
                None => plant,
                Some(PlantSpec::SingleLinkElasticJoint(m)) => {
                    single_link_elastic_joint(m, "controller.model")?
                }
                Some(other) => return Err(model_of_another_kind(s, other).into()),
            };
            Ok(elastic_joint(
                s,
                &setup,
                &plant,
                &model,
                &["link1", "motor1"],
            )?)
        }
        PlantSpec::TwoLinkElasticJoint(p) => {
            let plant = two_link_elastic_joint(p, "plant")?;
            let model = match &s.controller.model {
                None => plant,
                Some(PlantSpec::TwoLinkElasticJoint(m)) => {
                    two_link_elastic_joint(m, "controller.model")?
                }
                Some(other) => return Err(model_of_another_kind(s, other).into()),
            };
            Ok(elastic_joint(
                s,
                &setup,
                &plant,
                &model,
                &["link1", "link2", "motor1", "motor2"],
            )?)
        }
    }
}

fn model_of_another_kind(s: &Scenario, model: &PlantSpec) -> ScenarioError {
    err(
        "controller.model.kind",
        format!(
            "must be the plant's kind `{}`, got `{}`",
            s.plant.kind(),
            model.kind()
        ),
    )
}

// ---------------------------------------------------------------------- flexible arm

/// The resolved (preset + overrides) data of a `flexible_arm`, before construction.
#[derive(Debug, Clone)]
struct ArmData {
    path: &'static str,
    links: Vec<LinkParams<f64>>,
    payload_mass_kg: f64,
    payload_inertia_kgm2: f64,
    gravity_m_s2: f64,
    damping: ModalDamping<f64>,
    friction: Vec<FrictionSpec>,
}

/// Preset names of `flexible_arm`.
pub const FLEXIBLE_ARM_PRESETS: &[&str] = &["de_luca_siciliano", "feliu_light_arm"];

fn link_from(l: &LinkSpec) -> LinkParams<f64> {
    LinkParams {
        length_m: l.length_m,
        density_kg_m: l.density_kg_m,
        mass_kg: l.mass_kg,
        com_m: l.com_m,
        inertia_kgm2: l.inertia_kgm2,
        flexural_rigidity_nm2: l.flexural_rigidity_nm2,
        hub_mass_kg: l.hub_mass_kg,
        hub_inertia_kgm2: l.hub_inertia_kgm2,
    }
}

/// A preset's parameters as scenario arm data at `path` (friction comes from the scenario).
fn preset_arm<const L: usize>(p: FlexibleArmParams<f64, L>, path: &'static str) -> ArmData {
    ArmData {
        path,
        links: p.links.to_vec(),
        payload_mass_kg: p.payload_mass_kg,
        payload_inertia_kgm2: p.payload_inertia_kgm2,
        gravity_m_s2: p.gravity_m_s2,
        damping: p.damping,
        friction: Vec::new(),
    }
}

fn resolve_arm(spec: &FlexibleArmSpec, path: &'static str) -> Result<ArmData, ScenarioError> {
    let mut d = match spec.preset.as_deref() {
        Some("de_luca_siciliano") => preset_arm(FlexibleArmParams::de_luca_siciliano(), path),
        Some("feliu_light_arm") => preset_arm(FlexibleArmParams::feliu_light_arm(), path),
        Some(other) => {
            return Err(err(
                format!("{path}.preset"),
                format!(
                    "unknown preset `{other}` of `flexible_arm`, expected one of {}",
                    FLEXIBLE_ARM_PRESETS.join(", ")
                ),
            ))
        }
        None => {
            let need = |name: &str| {
                err(
                    format!("{path}.{name}"),
                    "missing field (required when no preset is given)",
                )
            };
            ArmData {
                path,
                links: spec
                    .links
                    .as_ref()
                    .ok_or_else(|| need("links"))?
                    .iter()
                    .map(link_from)
                    .collect(),
                payload_mass_kg: spec
                    .payload_mass_kg
                    .ok_or_else(|| need("payload_mass_kg"))?,
                payload_inertia_kgm2: spec
                    .payload_inertia_kgm2
                    .ok_or_else(|| need("payload_inertia_kgm2"))?,
                gravity_m_s2: spec.gravity_m_s2.ok_or_else(|| need("gravity_m_s2"))?,
                damping: ModalDamping::None,
                friction: Vec::new(),
            }
        }
    };
    d.path = path;
    if let Some(l) = &spec.links {
        d.links = l.iter().map(link_from).collect();
    }
    if let Some(x) = spec.payload_mass_kg {
        d.payload_mass_kg = x;
    }
    if let Some(x) = spec.payload_inertia_kgm2 {
        d.payload_inertia_kgm2 = x;
    }
    if let Some(x) = spec.gravity_m_s2 {
        d.gravity_m_s2 = x;
    }
    if let Some(x) = spec.damping {
        d.damping = match x {
            DampingSpec::None => ModalDamping::None,
            DampingSpec::SqrtStiffness(f) => ModalDamping::SqrtStiffness(f),
            DampingSpec::Ratio(z) => ModalDamping::Ratio(z),
        };
    }
    if let Some(f) = &spec.joint_friction {
        d.friction = f.clone();
    }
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

type Arm<const L: usize, const N: usize> = FlexibleLinkArm<f64, L, 2, N>;
type ArmPlant<const L: usize, const N: usize> = WithFriction<f64, Arm<L, N>, N>;

fn build_arm<const L: usize, const N: usize>(d: &ArmData) -> Result<Arm<L, N>, ScenarioError> {
    let params = FlexibleArmParams::<f64, L> {
        links: core::array::from_fn(|i| d.links.get(i).copied().unwrap_or(d.links[0])),
        payload_mass_kg: d.payload_mass_kg,
        payload_inertia_kgm2: d.payload_inertia_kgm2,
        gravity_m_s2: d.gravity_m_s2,
        damping: d.damping,
    };
    // The damping parameter is reported under `damping`.
    Arm::<L, N>::new(params).map_err(|e| {
        let mut se = param(d.path, e);
        if se.path.ends_with(".damping") || e.field.contains("damping") {
            se.path = format!("{}.damping", d.path);
        }
        se
    })
}

fn build_arm_plant<const L: usize, const N: usize>(
    d: &ArmData,
    setup: &Setup,
) -> Result<ArmPlant<L, N>, ScenarioError> {
    let arm = build_arm::<L, N>(d)?;
    let mut joints = [JointFriction::none(); N];
    for (i, f) in d.friction.iter().enumerate().take(L) {
        joints[i] = JointFriction {
            viscous_nms_per_rad: f.viscous_nms_per_rad,
            coulomb_nm: f.coulomb_nm,
            velocity_scale_rad_s: f.velocity_scale_rad_s,
        };
    }
    let friction = Friction::new(joints).map_err(|e| {
        err(
            format!(
                "{}.joint_friction[{}].{}",
                d.path,
                e.index.unwrap_or(0),
                e.field
            ),
            format!("{}, got {}", e.requirement, e.value),
        )
    })?;
    let plant = WithFriction::new(arm, friction);
    if setup.method == Method::ImexFriction {
        check_implicit_friction(&plant, d, setup)?;
    }
    Ok(plant)
}

/// What `integrator = "imex_friction"` needs: friction on one joint at most (it treats that
/// one implicitly) and a stage stiffness inside the rating of its fixed Newton count.
fn check_implicit_friction<const L: usize, const N: usize>(
    plant: &ArmPlant<L, N>,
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
    let h = setup.period_s / setup.substeps as f64;
    // The largest κ over the undeformed configurations (the one-link arm's (M⁻¹)ᵢᵢ = 1/σ(δ)
    // is largest there, σ growing with δᵀΦδ), over the elbow angle for two links: the sweep
    // the model's own positive-mass check uses.
    let mut kappa: Option<f64> = None;
    for q in Arm::<L, N>::undeformed_configurations() {
        let at = stage_stiffness(plant, &q, h).map_err(|e| err("integrator", format!("{e}")))?;
        kappa = match (kappa, at) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
    if let Some(kappa) = kappa {
        if kappa > IMEX_STAGE_STIFFNESS_RATING {
            return Err(err(
                "integrator",
                format!(
                    "\"imex_friction\" is rated for a stage stiffness γ h (M⁻¹)ᵢᵢ (b + F_c/v_s) \
                     ≤ {IMEX_STAGE_STIFFNESS_RATING}, got {kappa:.3} for {}.joint_friction; \
                     raise substeps or velocity_scale_rad_s",
                    d.path
                ),
            ));
        }
    }
    Ok(())
}

fn arm_names<const L: usize>() -> Vec<String> {
    let mut v: Vec<String> = (1..=L).map(|i| format!("theta{i}")).collect();
    for i in 1..=L {
        for j in 1..=2 {
            v.push(format!("delta{i}{j}"));
        }
    }
    v
}

fn deluca_siciliano<const L: usize, const N: usize>(
    s: &Scenario,
    setup: &Setup,
    c: &DeLucaSicilianoSpec,
    plant: &ArmData,
    model: Option<&ArmData>,
) -> Result<SimResult, ScenarioError> {
    let p = build_arm_plant::<L, N>(plant, setup)?;
    let m = build_arm::<L, N>(model.unwrap_or(plant))?;
    let kp = vector::<L>("controller.kp", &c.kp)?;
    let kd = vector::<L>("controller.kd", &c.kd)?;
    let theta_des = set_point::<L>(s)?;
    let compensation = match c.gravity_compensation {
        GravityCompensationSpec::Constant => GravityCompensation::Constant,
        GravityCompensationSpec::Configuration => GravityCompensation::Configuration,
    };
    let law = DeLucaSiciliano::<f64, L, 2, N>::new(m, kp, kd, theta_des, compensation, limits(s)?)
        .map_err(|e| {
            if e.field == "theta_des_rad" {
                param(
                    REF,
                    ParamError {
                        field: "position",
                        ..e
                    },
                )
            } else {
                param("controller", e)
            }
        })?;
    execute::<_, _, N, L, L>(
        &p,
        &law,
        setup,
        "deluca_siciliano",
        start::<N>(s)?,
        |st| JointSensors::<f64, L, 2>::from_coordinates(&st.q, &st.qd),
        |st| SVector::<f64, L>::from_fn(|i, _| st.q[i]),
        |_| theta_des,
        arm_names::<L>(),
    )
}

fn cheong_chung_youm(
    s: &Scenario,
    setup: &Setup,
    c: &CheongChungYoumSpec,
    plant: &ArmData,
    model: Option<&ArmData>,
) -> Result<SimResult, ScenarioError> {
    let p = build_arm_plant::<2, 6>(plant, setup)?;
    let m = build_arm::<2, 6>(model.unwrap_or(plant))?;
    let gains = CartesianGains {
        kp_n_m: vector::<2>("controller.kp_n_m", &c.kp_n_m)?,
        kv_n_s_m: vector::<2>("controller.kv_n_s_m", &c.kv_n_s_m)?,
        epsilon: c.epsilon,
    };
    let x0 = start::<6>(s)?;
    let reference = build_reference::<2>(required_reference(s)?, p.plant().tip_position(&x0.q))?;
    let law = CheongChungYoum::new(m, gains, reference, limits(s)?)
        .map_err(|e| param("controller", ParamError { group: "", ..e }))?;
    let arm = p.plant();
    execute::<_, _, 6, 2, 2>(
        &p,
        &law,
        setup,
        "cheong_chung_youm",
        x0,
        |st| TipSensors {
            theta_rad: st.q.fixed_rows::<2>(0).into_owned(),
            theta_rate_rad_s: st.qd.fixed_rows::<2>(0).into_owned(),
            tip_position_m: arm.tip_position(&st.q),
        },
        |st| arm.tip_position(&st.q),
        |t| Trajectory::sample(&reference, t).position(),
        arm_names::<2>(),
    )
}

fn feliu(
    s: &Scenario,
    setup: &Setup,
    c: &FeliuSpec,
    plant: &ArmData,
    model: Option<&ArmData>,
    nested: bool,
) -> Result<SimResult, ScenarioError> {
    let p = build_arm_plant::<1, 3>(plant, setup)?;
    let model_data = model.unwrap_or(plant);
    let m = build_arm::<1, 3>(model_data)?;
    let limit = match &s.actuator {
        Some(_) => limits::<1>(s)?.max.map(|v| v[0]).unwrap_or(f64::INFINITY),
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
    let setpoint = set_point::<1>(s)?[0];
    let design = NestedLoopDesign {
        sample_period_s: setup.period_s,
        motor_inertia_kgm2: m.params().links[0].hub_inertia_kgm2,
        inner_bandwidth_rad_s: c.inner_bandwidth_rad_s,
        first_mode_rad_s: m.modes()[0].omega_rad_s[0],
        outer: Bandwidth {
            natural_freq_rad_s: c.outer.natural_freq_rad_s,
            damping_ratio: c.outer.damping_ratio,
        },
        tip_rate_filter_s: c.tip_rate_filter_s,
        torque_limit_nm: limit,
        tip_setpoint_rad: setpoint,
        setpoint_filter_rad_s: c.setpoint_filter_rad_s,
    };
    let model_path = model_data.path;
    let map = move |e: ParamError| match e.field {
        "sample_period_s" => err(
            "control_rate_hz",
            format!("{}, got period {} s", e.requirement, e.value),
        ),
        "motor_inertia_kgm2" => err(
            format!("{model_path}.links[0].hub_inertia_kgm2"),
            format!("{}, got {}", e.requirement, e.value),
        ),
        "first_mode_rad_s" => err(
            format!("{model_path}.links[0]"),
            format!("first mode {}, got {}", e.requirement, e.value),
        ),
        "natural_freq_rad_s" | "damping_ratio" => {
            param("controller.outer", ParamError { group: "", ..e })
        }
        "torque_limit_nm" => err(
            "actuator.torque_limit_nm[0]",
            format!("{}, got {}", e.requirement, e.value),
        ),
        "tip_setpoint_rad" | "setpoint_rad" => err(
            "reference.position[0]",
            format!("{}, got {}", e.requirement, e.value),
        ),
        _ => param("controller", e),
    };
    let nested_law = FeliuNestedLoops::new(design).map_err(map)?;
    let arm = p.plant();
    let sense = |st: &State<f64, 3>| {
        let tip = arm.tip_position(&st.q);
        FeliuSensors {
            motor_angle_rad: st.q[0],
            motor_rate_rad_s: st.qd[0],
            tip_angle_rad: tip.y.atan2(tip.x),
        }
    };
    let output = |st: &State<f64, 3>| {
        let tip = arm.tip_position(&st.q);
        SVector::<f64, 1>::new(tip.y.atan2(tip.x))
    };
    let reference = |_t: f64| SVector::<f64, 1>::new(setpoint);
    let x0 = start::<3>(s)?;
    let names = arm_names::<1>();
    if nested {
        execute::<_, _, 3, 1, 1>(
            &p,
            &nested_law,
            setup,
            "feliu_nested_loops",
            x0,
            sense,
            output,
            reference,
            names,
        )
    } else {
        let rigid_inertia = m.mass_matrix(&SVector::zeros())[(0, 0)];
        let pd = JointPd::with_bandwidth_of(&nested_law, rigid_inertia).map_err(map)?;
        execute::<_, _, 3, 1, 1>(
            &p,
            &pd,
            setup,
            "feliu_joint_pd",
            x0,
            sense,
            output,
            reference,
            names,
        )
    }
}

// ---------------------------------------------------------------------- two-segment arm

/// Preset names of `two_segment`.
pub const TWO_SEGMENT_PRESETS: &[&str] = &["de_luca_lanari_ulivi"];

fn two_segment(spec: &TwoSegmentSpec, path: &str) -> Result<TwoSegmentArm<f64>, ScenarioError> {
    let base = match spec.preset.as_deref() {
        Some("de_luca_lanari_ulivi") => Some(TwoSegmentParams::<f64>::paper()),
        Some(other) => {
            return Err(err(
                format!("{path}.preset"),
                format!(
                    "unknown preset `{other}` of `two_segment`, expected one of {}",
                    TWO_SEGMENT_PRESETS.join(", ")
                ),
            ))
        }
        None => None,
    };
    let pick = |name: &str, given: Option<f64>, preset: Option<f64>| {
        given.or(preset).ok_or_else(|| {
            err(
                format!("{path}.{name}"),
                "missing field (required when no preset is given)",
            )
        })
    };
    let params = TwoSegmentParams {
        mass_kg: pick("mass_kg", spec.mass_kg, base.map(|b| b.mass_kg))?,
        length_m: pick("length_m", spec.length_m, base.map(|b| b.length_m))?,
        stiffness_nm_per_rad: pick(
            "stiffness_nm_per_rad",
            spec.stiffness_nm_per_rad,
            base.map(|b| b.stiffness_nm_per_rad),
        )?,
        joint_damping_nms_per_rad: pick(
            "joint_damping_nms_per_rad",
            spec.joint_damping_nms_per_rad,
            base.map(|b| b.joint_damping_nms_per_rad).or(Some(0.0)),
        )?,
        spring_damping_nms_per_rad: pick(
            "spring_damping_nms_per_rad",
            spec.spring_damping_nms_per_rad,
            base.map(|b| b.spring_damping_nms_per_rad).or(Some(0.0)),
        )?,
        gravity_mps2: pick(
            "gravity_mps2",
            spec.gravity_mps2,
            base.map(|b| b.gravity_mps2).or(Some(0.0)),
        )?,
    };
    TwoSegmentArm::new(params).map_err(|e| param(path, e))
}

fn regulator(
    s: &Scenario,
    setup: &Setup,
    plant: &TwoSegmentArm<f64>,
    model: &TwoSegmentArm<f64>,
) -> Result<SimResult, ScenarioError> {
    let reference = build_reference::<1>(
        required_reference(s)?,
        SVector::<f64, 1>::new(plant.output(&start::<2>(s)?.q)),
    )?;
    let lim = limits::<1>(s)?;
    let ctrl = |e: ParamError| {
        if e.group.is_empty() && e.field.ends_with("mps2") {
            param("controller.model", e)
        } else {
            param("controller", e)
        }
    };
    let poles = |spec: &RegulatorSpec| -> Result<Poles<f64>, ScenarioError> {
        match &spec.poles {
            None => Ok(Poles::seed002()),
            Some(v) if v.len() == 2 => {
                Poles::conjugate_pairs([(v[0][0], v[0][1]), (v[1][0], v[1][1])])
                    .map_err(|e| param("controller", e))
            }
            Some(v) => Err(err(
                "controller.poles",
                format!("expected 2 conjugate pairs [re, im], got {}", v.len()),
            )),
        }
    };
    let deformation = |spec: &RegulatorSpec| match spec.deformation {
        DeformationOrder::ThirdOrder => None,
        DeformationOrder::FirstOrder => {
            flex_ctrl::laws::output_regulation::RegulatorModel::from_arm(model)
                .ok()
                .map(|m| ReferenceDeformation::first_order(&m))
        }
    };
    let x0 = start::<2>(s)?;
    let names = vec!["theta".to_string(), "delta".to_string()];
    let sense = |st: &State<f64, 2>| RegSensors::from_state(st);
    let output = |st: &State<f64, 2>| SVector::<f64, 1>::new(plant.output(&st.q));
    let yref = |t: f64| reference.sample(t).position();
    let kind = s.controller.law.kind();
    macro_rules! go {
        ($law:expr, $spec:expr) => {{
            let mut law = $law.map_err(ctrl)?;
            if let Some(d) = deformation($spec) {
                law = law.with_deformation(d);
            }
            execute::<_, _, 2, 1, 1>(plant, &law, setup, kind, x0, sense, output, yref, names)
        }};
    }
    match &s.controller.law {
        ControllerSpec::LinearRegulator(c) => {
            if c.deformation != DeformationOrder::ThirdOrder {
                return Err(err(
                    "controller.deformation",
                    "the linear regulator's reference comes from Π of eq. 7; only the default `third_order` is accepted",
                ));
            }
            let law = LinearRegulator::new(model, reference, &poles(c)?, lim).map_err(ctrl)?;
            execute::<_, _, 2, 1, 1>(plant, &law, setup, kind, x0, sense, output, yref, names)
        }
        ControllerSpec::DirectRegulator(c) => {
            go!(DirectRegulator::new(model, reference, &poles(c)?, lim), c)
        }
        ControllerSpec::IndirectRegulator(c) => {
            go!(IndirectRegulator::new(model, reference, &poles(c)?, lim), c)
        }
        ControllerSpec::MixedRegulator(c) => {
            go!(MixedRegulator::new(model, reference, &poles(c)?, lim), c)
        }
        ControllerSpec::Inversion(c) => {
            let law = InversionLaw::new(model, reference, c.position_gain, c.rate_gain, lim)
                .map_err(ctrl)?;
            execute::<_, _, 2, 1, 1>(plant, &law, setup, kind, x0, sense, output, yref, names)
        }
        _ => Err(wrong_plant(s)),
    }
}

// ------------------------------------------------------------------ elastic-joint arms

/// Preset names of `single_link_elastic_joint`.
pub const SINGLE_LINK_ELASTIC_JOINT_PRESETS: &[&str] = &["nominal", "worst_case"];
/// Preset names of `two_link_elastic_joint`.
pub const TWO_LINK_ELASTIC_JOINT_PRESETS: &[&str] = &["paper"];

fn unknown_preset(path: &str, kind: &str, preset: &str, expected: &[&str]) -> ScenarioError {
    err(
        format!("{path}.preset"),
        format!(
            "unknown preset `{preset}` of `{kind}`, expected one of {}",
            expected.join(", ")
        ),
    )
}

fn missing_without_preset(path: &str, name: &str) -> ScenarioError {
    err(
        format!("{path}.{name}"),
        "missing field (required when no preset is given)",
    )
}

/// `single_link_elastic_joint`: preset (`nominal`, `worst_case` = Table 1's zone tops) with
/// field overrides. The link's errors name the flat field (`plant.mass_kg`), the joint's too
/// (`plant.stiffness_nm_per_rad`).
fn single_link_elastic_joint(
    spec: &SingleLinkElasticJointSpec,
    path: &str,
) -> Result<SingleLinkElasticJoint<f64>, ScenarioError> {
    let base = match spec.preset.as_deref() {
        Some("nominal") => Some(SingleLinkElasticJoint::<f64>::nominal()),
        Some("worst_case") => Some(SingleLinkElasticJoint::<f64>::worst_case()),
        Some(other) => {
            return Err(unknown_preset(
                path,
                "single_link_elastic_joint",
                other,
                SINGLE_LINK_ELASTIC_JOINT_PRESETS,
            ))
        }
        None => None,
    };
    let link = base.map(|b| *b.links());
    let joint = base.map(|b| b.joints()[0]);
    let pick = |name: &str, given: Option<f64>, preset: Option<f64>| {
        given
            .or(preset)
            .ok_or_else(|| missing_without_preset(path, name))
    };
    let links = PendulumLink::new(
        pick("mass_kg", spec.mass_kg, link.map(|l| l.mass_kg()))?,
        pick(
            "com_distance_m",
            spec.com_distance_m,
            link.map(|l| l.com_distance_m()),
        )?,
        pick(
            "inertia_kg_m2",
            spec.inertia_kg_m2,
            link.map(|l| l.inertia_kg_m2()),
        )?,
        pick(
            "gravity_m_s2",
            spec.gravity_m_s2,
            link.map(|l| l.gravity_m_s2()),
        )?,
    )
    .map_err(|e| param(path, e))?;
    let joints = [JointParams {
        stiffness_nm_per_rad: pick(
            "stiffness_nm_per_rad",
            spec.stiffness_nm_per_rad,
            joint.map(|j| j.stiffness_nm_per_rad),
        )?,
        motor_inertia_kg_m2: pick(
            "motor_inertia_kg_m2",
            spec.motor_inertia_kg_m2,
            joint.map(|j| j.motor_inertia_kg_m2),
        )?,
        motor_damping_nms_per_rad: spec
            .motor_damping_nms_per_rad
            .or(joint.map(|j| j.motor_damping_nms_per_rad))
            .unwrap_or(0.0),
        link_damping_nms_per_rad: spec
            .link_damping_nms_per_rad
            .or(joint.map(|j| j.link_damping_nms_per_rad))
            .unwrap_or(0.0),
    }];
    ElasticJointRobot::new(links, joints).map_err(|e| {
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

/// `two_link_elastic_joint`: preset `paper` with whole-array overrides of `links` and
/// `joints` and of `gravity_m_s2`. Errors name the element (`plant.links[1].mass_kg`,
/// `plant.joints[0].stiffness_nm_per_rad`).
fn two_link_elastic_joint(
    spec: &TwoLinkElasticJointSpec,
    path: &str,
) -> Result<TwoLinkElasticJoint<f64>, ScenarioError> {
    let base = match spec.preset.as_deref() {
        Some("paper") => Some(TwoLinkElasticJoint::<f64>::paper()),
        Some(other) => {
            return Err(unknown_preset(
                path,
                "two_link_elastic_joint",
                other,
                TWO_LINK_ELASTIC_JOINT_PRESETS,
            ))
        }
        None => None,
    };
    let two = |name: &str, n: usize| {
        err(
            format!("{path}.{name}"),
            format!("expected 2 entries, one per joint from the base outwards, got {n}"),
        )
    };
    let links: [PlanarLinkParams<f64>; 2] = match (&spec.links, base) {
        (Some(v), _) => match v.as_slice() {
            [a, b] => [a, b].map(|l| PlanarLinkParams {
                mass_kg: l.mass_kg,
                length_m: l.length_m,
                com_distance_m: l.com_distance_m,
                inertia_kg_m2: l.inertia_kg_m2,
            }),
            _ => return Err(two("links", v.len())),
        },
        (None, Some(b)) => *b.links().link_params(),
        (None, None) => return Err(missing_without_preset(path, "links")),
    };
    let joints: [JointParams<f64>; 2] = match (&spec.joints, base) {
        (Some(v), _) => match v.as_slice() {
            [a, b] => [a, b].map(|j| JointParams {
                stiffness_nm_per_rad: j.stiffness_nm_per_rad,
                motor_inertia_kg_m2: j.motor_inertia_kg_m2,
                motor_damping_nms_per_rad: j.motor_damping_nms_per_rad,
                link_damping_nms_per_rad: j.link_damping_nms_per_rad,
            }),
            _ => return Err(two("joints", v.len())),
        },
        (None, Some(b)) => *b.joints(),
        (None, None) => return Err(missing_without_preset(path, "joints")),
    };
    let gravity = spec
        .gravity_m_s2
        .or(base.map(|b| b.links().gravity_m_s2()))
        .ok_or_else(|| missing_without_preset(path, "gravity_m_s2"))?;
    let rigid = PlanarTwoLink::new(links, gravity).map_err(|e| param(path, e))?;
    ElasticJointRobot::new(rigid, joints).map_err(|e| param(path, e))
}

/// The seed 004 laws on an elastic-joint arm of `L` links (`N = 2L` coordinates): one
/// [`ElasticJointComposite`] whose parts the controller kind picks. The law carries
/// `model`'s parameters (the plant's unless `controller.model` is given); output = the link
/// angles, error = reference − link angles.
fn elastic_joint<R, const L: usize, const N: usize>(
    s: &Scenario,
    setup: &Setup,
    plant: &ElasticJointRobot<f64, R, L, N>,
    model: &ElasticJointRobot<f64, R, L, N>,
    names: &[&str],
) -> Result<SimResult, ScenarioError>
where
    R: RigidLinks<f64, L> + Clone,
{
    let model = ControllerModel::from_robot(model);
    let x0 = start::<N>(s)?;
    let link_angles = |st: &State<f64, N>| SVector::<f64, L>::from_fn(|i, _| st.q[i]);
    let reference = build_reference::<L>(required_reference(s)?, link_angles(&x0))?;
    let gains = |name: &str, v: &[f64]| vector::<L>(&format!("controller.{name}"), v);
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
                kv.component_div(&model.stiffness_nm_per_rad().map(f64::sqrt))
            }
        };
        Ok::<_, ScenarioError>(CompositeParts::composite(FastGains { kp, kv }))
    };
    let (rigid, parts) = match &s.controller.law {
        ControllerSpec::ElasticJointRigid(c) => {
            let (kp, kv) = (gains("kp", &c.kp)?, gains("kv", &c.kv)?);
            let rigid =
                match (c.slow_law, &c.ki) {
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
        ControllerSpec::SpongComposite(c) => (
            RigidLaw::ComputedTorque {
                kp: gains("kp", &c.kp)?,
                kv: gains("kv", &c.kv)?,
            },
            fast(&c.fast_kp, &c.fast_kv, c.fast_gain_reading)?,
        ),
        ControllerSpec::RobustComposite(c) => (
            RigidLaw::Pid {
                kp: gains("kp", &c.kp)?,
                kv: gains("kv", &c.kv)?,
                ki: gains("ki", &c.ki)?,
            },
            fast(&c.fast_kp, &c.fast_kv, c.fast_gain_reading)?,
        ),
        _ => return Err(wrong_plant(s)),
    };
    let law = ElasticJointComposite::new(
        model,
        rigid,
        parts,
        reference,
        limits::<L>(s)?,
        setup.period_s,
    )
    .map_err(|e| match e.field {
        "period_s" => err(
            "control_rate_hz",
            format!("{}, got period {} s", e.requirement, e.value),
        ),
        _ => param("controller", e),
    })?;
    execute::<_, _, N, L, L>(
        plant,
        &law,
        setup,
        s.controller.law.kind(),
        x0,
        |st| ElasticJointSensors::<f64, L>::from_state(&st.q, &st.qd),
        link_angles,
        |t| reference.sample(t).position(),
        names.iter().map(|n| n.to_string()).collect(),
    )
}
