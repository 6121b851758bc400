//! The paper experiments as closed loops that advance one control period at a time — the
//! unit the real-time evidence (benches, jitter, zero allocation, instruction counts) measures.
//!
//! Each constructor reproduces the setup of its integration test (plant, law, gains, control
//! period, integrator and sub-steps, start state), generic over the scalar where the law is:
//!
//! | name | test | plant | law | period, integrator |
//! | --- | --- | --- | --- | --- |
//! | `deluca_siciliano_pd` | `tests/deluca_siciliano_regulation.rs` | two-link flexible arm (2 × 2 modes), gravity | eq. 8, constant gravity feedforward | 1 ms, 1 × RK4 |
//! | `deluca_siciliano_eq30` | same | same | eq. 30, configuration gravity | 1 ms, 1 × RK4 |
//! | `cheong_chung_youm` | `tests/cheong_chung_youm.rs` | same arm, horizontal | eq. 5, ε = 0.5 | 1 ms, 1 × RK4 |
//! | `dlu_linear`, `dlu_direct`, `dlu_indirect`, `dlu_mixed` | `tests/deluca_lanari_ulivi_tracking.rs` | two-segment arm (seed 002 eq. 41) | eq. 8, 33, 34 + 39, 40, quintic | 1 ms, 1 × RK4 |
//! | `feliu_nested`, `feliu_joint_pd` | `tests/feliu_friction.rs` | one-link flexible arm (2 modes) + tanh Coulomb friction | nested loops, equal-bandwidth joint PD | 1 ms, 8 × RK4 |
//! | `spong_nominal`, `spong_worst` | `tests/taghirad_khosravi_composite.rs` | single-link elastic joint (seed 004 Table 1, nominal / worst case) | Spong composite (eq. 63–68), `q_d = 2 sin 8t` | 1 ms, 1 × RK4 |
//! | `robust_nominal`, `robust_worst` | same | same | robust composite (PID eq. 43, eq. 41, fast 5, 5), `q_d = 2 sin 8t` | 1 ms, 1 × RK4 |
//! | `tk_two_link` | same | two-link elastic joint (seed 004 §6.2) | robust composite (eq. 85, 86), eq. 88 reference, ±100 N m | 1 ms, 1 × RK4 |
//!
//! Sub-steps per period are the constants below ([`FLEXIBLE_ARM_SUBSTEPS`] …): the fewest that keep
//! each loop within 1e-6 (rad, m) of a converged run over 3 s (`examples/substep_convergence.rs`,
//! checked by `tests/substep_convergence.rs`).
//!
//! The elastic-joint laws take the fast rate gain on `dη/dt` ([`FastGains::real_time`], the
//! test's default reading); [`taghirad_khosravi_single`] and [`taghirad_khosravi_two_link`] also
//! build the `dη/dτ` reading (`stretched = true`), whose step does the same work.
//!
//! The inversion law of seed 002 (eq. 37) is left out: its closed loop runs away by design
//! (the test shows it), so its steady step cost is not a meaningful figure; its `update` is
//! benched on its own.
//!
//! A closed-loop step is what [`closed_loop::run`](crate::closed_loop::run) does per period
//! minus the recording: read the sensors, update the law, integrate the plant over the period
//! with the torque held. It allocates nothing (`tests/zero_allocation.rs`).

use flex_ctrl::laws::cheong_chung_youm::{
    CartesianGains, CartesianReference, CheongChungYoum, TipSensors,
};
use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, GravityCompensation, JointSensors};
use flex_ctrl::laws::elastic_joint_composite::{
    CompositeParts, ControllerModel, ElasticJointComposite, FastGains,
    JointSensors as CompositeSensors, RigidLaw,
};
use flex_ctrl::laws::feliu_nested_loops::{
    ArmSensors as FeliuSensors, Bandwidth, FeliuNestedLoops, JointPd, NestedLoopDesign,
};
use flex_ctrl::laws::output_regulation::{
    ArmSensors as RegulatorSensors, DirectRegulator, IndirectRegulator, LinearRegulator,
    MixedRegulator, Poles,
};
use flex_ctrl::trajectory::{ExponentialReference, Polynomial, Sinusoid};
use flex_ctrl::{ControlLaw, TorqueLimits};
use flex_dyn::friction::{Friction, JointFriction, WithFriction};
use flex_dyn::models::elastic_joint::{
    PendulumLink, PlanarTwoLink, SingleLinkElasticJoint, TwoLinkElasticJoint,
};
use flex_dyn::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm, TwoLinkFlexibleArm};
use flex_dyn::models::two_segment::TwoSegmentArm;
use flex_dyn::nalgebra::{RealField, SVector, Vector1, Vector2};
use flex_dyn::{integrate, Method, Plant, State};

/// RK4 sub-steps per 1 ms control period of the two-link flexible-arm loops. One suffices:
/// over 3 s the trajectory stays within 4.5e-7 (rad, m) of a 256-sub-step run
/// (`examples/substep_convergence.rs`, checked by `tests/substep_convergence.rs`); the 32 Hz
/// second mode gives ωh = 0.20, well inside RK4's accurate range.
pub const FLEXIBLE_ARM_SUBSTEPS: usize = 1;
/// RK4 sub-steps per period of the two-segment (seed 002) loops: within 1.2e-9 with one.
pub const TWO_SEGMENT_SUBSTEPS: usize = 1;
/// RK4 sub-steps per period of the one-link arm with tanh Coulomb friction (Feliu loops): 8
/// keep both laws' runs within 5.2e-8 of the converged run (4 leave the joint PD's at 1.6e-6,
/// 1 at 3.2e-5). What needs them is resolving the friction's sign change, not its stiffness:
/// from rest the joint crosses the tanh band (a few v_s = 1 mrad/s) in ≈ 60 µs, a fraction of
/// the period, and no fixed 1 ms step of any order gets that impulse right. The L-stable
/// implicit-friction step ([`Method::ImexFriction`]), stable at any F_c/v_s, is as far off at
/// 1 sub-step (2.5e-5) and needs 8 as well (`tests/substep_convergence.rs`).
pub const FRICTION_ARM_SUBSTEPS: usize = 8;
/// RK4 sub-steps per period of the seed 004 elastic-joint loops: within 1.5e-8 with one.
pub const ELASTIC_JOINT_SUBSTEPS: usize = 1;

fn c<T: RealField + Copy>(x: f64) -> T {
    flex_dyn::nalgebra::convert::<f64, T>(x)
}

/// What the law's sensors read, from the plant and its state (the plant gives the sensor
/// models that need kinematics, e.g. the tip position).
pub type Sense<T, P, S, const N: usize> = fn(&P, &State<T, N>) -> S;

/// A plant, a law and its state, stepped one control period at a time.
pub struct ClosedLoop<T, P, L, const N: usize, const U: usize>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    /// The simulated plant.
    pub plant: P,
    /// The control law (configuration).
    pub law: L,
    /// The law's mutable state.
    pub ctrl: L::State,
    /// The plant state now.
    pub state: State<T, N>,
    /// The experiment's start state (what [`reset`](ClosedLoop::reset) returns to).
    pub start: State<T, N>,
    /// Control period (s).
    pub period_s: T,
    /// Plant sub-steps per period.
    pub substeps: usize,
    /// Integration method.
    pub method: Method,
    sense: Sense<T, P, L::Sensors, N>,
    k: u64,
}

impl<T, P, L, const N: usize, const U: usize> ClosedLoop<T, P, L, N, U>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    /// A loop at `start`, law state reset.
    pub fn new(
        plant: P,
        law: L,
        sense: Sense<T, P, L::Sensors, N>,
        start: State<T, N>,
        period_s: T,
        substeps: usize,
        method: Method,
    ) -> Self {
        let ctrl = law.initial_state();
        Self {
            plant,
            law,
            ctrl,
            state: start,
            start,
            period_s,
            substeps,
            method,
            sense,
            k: 0,
        }
    }

    /// What the law's sensors read now.
    pub fn sensors(&self) -> L::Sensors {
        (self.sense)(&self.plant, &self.state)
    }

    /// Time (s) of the next control sample.
    pub fn time_s(&self) -> T {
        self.period_s * c::<T>(self.k as f64)
    }

    /// One control period: sensors, law update, plant integration with the torque held.
    /// Returns the torque applied, or `None` (state left unchanged) if the plant state or the
    /// torque stopped being finite.
    pub fn step(&mut self) -> Option<SVector<T, U>> {
        let t = self.time_s();
        let sensors = self.sensors();
        let out = self.law.update(&mut self.ctrl, t, &sensors);
        let next = integrate(
            &self.plant,
            self.method,
            &self.state,
            &out.torque,
            self.period_s,
            self.substeps,
        )
        .ok()?;
        if !(next.is_finite() && out.torque.iter().all(|u| u.is_finite())) {
            return None;
        }
        self.state = next;
        self.k += 1;
        Some(out.torque)
    }

    /// Back to the start state at t = 0 with the law state reset.
    pub fn reset(&mut self) {
        self.set_state(self.start);
    }

    /// Restarts from `state` at t = 0 with the law state reset.
    pub fn set_state(&mut self, state: State<T, N>) {
        self.state = state;
        self.law.reset(&mut self.ctrl);
        self.k = 0;
    }

    /// A reproducible random state around the start: every coordinate moved by up to
    /// ±0.05 (rad or m), every rate by up to ±0.1 (rad/s or m/s), from SplitMix64 seeded with
    /// `index`.
    pub fn random_state(&self, index: u64) -> State<T, N> {
        let mut rng = SplitMix64(index.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x5EED);
        let mut s = self.start;
        for k in 0..N {
            s.q[k] += c::<T>(0.05 * rng.symmetric());
            s.qd[k] += c::<T>(0.1 * rng.symmetric());
        }
        s
    }
}

/// SplitMix64, enough for reproducible test states.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    fn symmetric(&mut self) -> f64 {
        2.0 * ((self.next() >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// An experiment behind a trait object, for the tools that choose one by name.
pub trait Experiment {
    /// One control period; false if the state stopped being finite (then nothing changed).
    fn step(&mut self) -> bool;
    /// Back to the start state.
    fn reset(&mut self);
    /// Restart from the reproducible random state number `index`
    /// ([`ClosedLoop::random_state`]).
    fn randomize(&mut self, index: u64);
    /// The plant state now, as f64 (q then q̇).
    fn state_f64(&self) -> Vec<f64>;
    /// Plant integration sub-steps per control period.
    fn substeps(&self) -> usize;
    /// Changes the plant integration sub-steps per control period (for convergence studies).
    fn set_substeps(&mut self, substeps: usize);
    /// The plant integration method.
    fn method(&self) -> Method;
    /// Changes the plant integration method (for convergence studies).
    fn set_method(&mut self, method: Method);
}

impl<T, P, L, const N: usize, const U: usize> Experiment for ClosedLoop<T, P, L, N, U>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    fn step(&mut self) -> bool {
        ClosedLoop::step(self).is_some()
    }
    fn reset(&mut self) {
        ClosedLoop::reset(self);
    }
    fn randomize(&mut self, index: u64) {
        let s = self.random_state(index);
        self.set_state(s);
    }
    fn state_f64(&self) -> Vec<f64> {
        self.state
            .q
            .iter()
            .chain(self.state.qd.iter())
            .map(|x| x.to_subset().unwrap_or(f64::NAN))
            .collect()
    }
    fn substeps(&self) -> usize {
        self.substeps
    }
    fn set_substeps(&mut self, substeps: usize) {
        self.substeps = substeps;
    }
    fn method(&self) -> Method {
        self.method
    }
    fn set_method(&mut self, method: Method) {
        self.method = method;
    }
}

/// Every experiment name [`by_name`] knows.
pub const NAMES: &[&str] = &[
    "deluca_siciliano_pd",
    "deluca_siciliano_eq30",
    "cheong_chung_youm",
    "dlu_linear",
    "dlu_direct",
    "dlu_indirect",
    "dlu_mixed",
    "feliu_nested",
    "feliu_joint_pd",
    "spong_nominal",
    "spong_worst",
    "robust_nominal",
    "robust_worst",
    "tk_two_link",
];

/// The f64 experiment called `name` (see [`NAMES`]).
pub fn by_name(name: &str) -> Option<Box<dyn Experiment>> {
    Some(match name {
        "deluca_siciliano_pd" => Box::new(deluca_siciliano::<f64>(GravityCompensation::Constant)),
        "deluca_siciliano_eq30" => {
            Box::new(deluca_siciliano::<f64>(GravityCompensation::Configuration))
        }
        "cheong_chung_youm" => Box::new(cheong_chung_youm::<f64>()),
        "dlu_linear" => Box::new(dlu_linear::<f64>()),
        "dlu_direct" => Box::new(dlu_direct::<f64>()),
        "dlu_indirect" => Box::new(dlu_indirect::<f64>()),
        "dlu_mixed" => Box::new(dlu_mixed::<f64>()),
        "feliu_nested" => Box::new(feliu_nested::<f64>()),
        "feliu_joint_pd" => Box::new(feliu_joint_pd::<f64>()),
        "spong_nominal" => Box::new(taghirad_khosravi_single::<f64>(
            SingleLinkLaw::Spong,
            SingleLinkPlant::Nominal,
            false,
        )),
        "spong_worst" => Box::new(taghirad_khosravi_single::<f64>(
            SingleLinkLaw::Spong,
            SingleLinkPlant::WorstCase,
            false,
        )),
        "robust_nominal" => Box::new(taghirad_khosravi_single::<f64>(
            SingleLinkLaw::Robust,
            SingleLinkPlant::Nominal,
            false,
        )),
        "robust_worst" => Box::new(taghirad_khosravi_single::<f64>(
            SingleLinkLaw::Robust,
            SingleLinkPlant::WorstCase,
            false,
        )),
        "tk_two_link" => Box::new(taghirad_khosravi_two_link::<f64>(false)),
        _ => return None,
    })
}

// ------------------------------------------------------------------ De Luca–Siciliano 1993

/// The De Luca–Siciliano closed loop.
pub type DeLucaSicilianoLoop<T> =
    ClosedLoop<T, TwoLinkFlexibleArm<T>, DeLucaSiciliano<T, 2, 2, 6>, 6, 2>;

fn deluca_siciliano_sense<T: RealField + Copy>(
    _arm: &TwoLinkFlexibleArm<T>,
    s: &State<T, 6>,
) -> JointSensors<T, 2, 2> {
    JointSensors::from_coordinates(&s.q, &s.qd)
}

#[allow(clippy::expect_used)] // the paper's parameters: failure is a bug, not an input error
fn deluca_siciliano_arm<T: RealField + Copy>() -> TwoLinkFlexibleArm<T> {
    TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano()).expect("paper parameters")
}

/// Seed 001 §V: regulation from θ = (−90°, 0) to θ_des = (−45°, 0), K_P = (18, 18),
/// K_D = (10, 2), 1 kHz, one RK4 step per period; `compensation` picks eq. 8 or eq. 30.
#[allow(clippy::expect_used)] // the paper's gains
pub fn deluca_siciliano<T: RealField + Copy>(
    compensation: GravityCompensation,
) -> DeLucaSicilianoLoop<T> {
    let law = DeLucaSiciliano::new(
        deluca_siciliano_arm(),
        Vector2::new(c(18.0), c(18.0)),
        Vector2::new(c(10.0), c(2.0)),
        Vector2::new(c((-45.0f64).to_radians()), T::zero()),
        compensation,
        TorqueLimits::unlimited(),
    )
    .expect("paper gains");
    let mut q = SVector::<T, 6>::zeros();
    q[0] = c((-90.0f64).to_radians());
    ClosedLoop::new(
        deluca_siciliano_arm(),
        law,
        deluca_siciliano_sense,
        State::at_rest(q),
        c(1e-3),
        FLEXIBLE_ARM_SUBSTEPS,
        Method::Rk4,
    )
}

// ------------------------------------------------------------------ Cheong–Chung–Youm

/// The Cheong–Chung–Youm regulation loop.
pub type CheongChungYoumLoop<T> =
    ClosedLoop<T, TwoLinkFlexibleArm<T>, CheongChungYoum<T, 2, 6, CartesianReference<T>>, 6, 2>;

fn tip_sense<T: RealField + Copy>(arm: &TwoLinkFlexibleArm<T>, s: &State<T, 6>) -> TipSensors<T> {
    TipSensors {
        theta_rad: s.q.fixed_rows::<2>(0).into_owned(),
        theta_rate_rad_s: s.qd.fixed_rows::<2>(0).into_owned(),
        tip_position_m: arm.tip_position(&s.q),
    }
}

#[allow(clippy::expect_used)] // the paper's parameters
fn horizontal_arm<T: RealField + Copy>() -> TwoLinkFlexibleArm<T> {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    p.gravity_m_s2 = T::zero();
    TwoLinkFlexibleArm::new(p).expect("valid parameters")
}

/// Seed 000 eq. 5 on the seed 001 arm in the horizontal plane: set point (0.3, 0.7) m from
/// θ = (0, 90°), K_p = 15 N/m, K_v = 8 N s/m, ε = 0.5, 1 kHz, one RK4 step per period.
#[allow(clippy::expect_used)] // the test's gains
pub fn cheong_chung_youm<T: RealField + Copy>() -> CheongChungYoumLoop<T> {
    let law = CheongChungYoum::new(
        horizontal_arm(),
        CartesianGains {
            kp_n_m: Vector2::new(c(15.0), c(15.0)),
            kv_n_s_m: Vector2::new(c(8.0), c(8.0)),
            epsilon: c(0.5),
        },
        CartesianReference::set_point(Vector2::new(c(0.3), c(0.7))),
        TorqueLimits::unlimited(),
    )
    .expect("valid gains");
    let mut q = SVector::<T, 6>::zeros();
    q[1] = c(90.0f64.to_radians());
    ClosedLoop::new(
        horizontal_arm(),
        law,
        tip_sense,
        State::at_rest(q),
        c(1e-3),
        FLEXIBLE_ARM_SUBSTEPS,
        Method::Rk4,
    )
}

// ------------------------------------------------------------------ De Luca–Lanari–Ulivi

/// A De Luca–Lanari–Ulivi tracking loop with regulator `L`.
pub type DluLoop<T, L> = ClosedLoop<T, TwoSegmentArm<T>, L, 2, 1>;

fn regulator_sense<T: RealField + Copy>(
    _arm: &TwoSegmentArm<T>,
    s: &State<T, 2>,
) -> RegulatorSensors<T> {
    RegulatorSensors::from_state(s)
}

/// The quintic 0 → 90° rest-to-rest motion in 1 s (seed 002 eq. 42).
#[allow(clippy::expect_used)] // fixed, valid data
pub fn quintic<T: RealField + Copy>() -> Polynomial<T, 1> {
    Polynomial::quintic_rest_to_rest(
        T::zero(),
        T::one(),
        Vector1::new(T::zero()),
        Vector1::new(T::frac_pi_2()),
    )
    .expect("valid quintic")
}

fn dlu<T: RealField + Copy, L>(law: L) -> DluLoop<T, L>
where
    L: ControlLaw<T, 1, Sensors = RegulatorSensors<T>>,
{
    ClosedLoop::new(
        TwoSegmentArm::paper(),
        law,
        regulator_sense,
        State::new(Vector2::zeros(), Vector2::zeros()),
        c(1e-3),
        TWO_SEGMENT_SUBSTEPS,
        Method::Rk4,
    )
}

/// A seed 002 regulator built by `new` on the eq. 41 arm, tracking the eq. 42 quintic, with the
/// §4 poles and no torque limit.
#[allow(clippy::expect_used)] // the paper's poles are placeable: a failure is a bug
fn regulator_loop<T: RealField + Copy, L>(
    new: impl FnOnce(
        &TwoSegmentArm<T>,
        Polynomial<T, 1>,
        &Poles<T>,
        TorqueLimits<T, 1>,
    ) -> Result<L, flex_dyn::ParamError>,
) -> DluLoop<T, L>
where
    L: ControlLaw<T, 1, Sensors = RegulatorSensors<T>>,
{
    let arm = TwoSegmentArm::paper();
    dlu(new(
        &arm,
        quintic(),
        &Poles::seed002(),
        TorqueLimits::unlimited(),
    )
    .expect("the paper's poles"))
}

/// Seed 002 eq. 8 (linear regulator), quintic, seed 002 poles.
pub fn dlu_linear<T: RealField + Copy>() -> DluLoop<T, LinearRegulator<T, Polynomial<T, 1>>> {
    regulator_loop(LinearRegulator::new)
}

/// Seed 002 eq. 33 (direct regulator), quintic, seed 002 poles.
pub fn dlu_direct<T: RealField + Copy>() -> DluLoop<T, DirectRegulator<T, Polynomial<T, 1>>> {
    regulator_loop(DirectRegulator::new)
}

/// Seed 002 eq. 34 + 39 (indirect regulator), quintic, seed 002 poles.
pub fn dlu_indirect<T: RealField + Copy>() -> DluLoop<T, IndirectRegulator<T, Polynomial<T, 1>>> {
    regulator_loop(IndirectRegulator::new)
}

/// Seed 002 eq. 40 (mixed regulator), quintic, seed 002 poles.
pub fn dlu_mixed<T: RealField + Copy>() -> DluLoop<T, MixedRegulator<T, Polynomial<T, 1>>> {
    regulator_loop(MixedRegulator::new)
}

// ------------------------------------------------------------------ Feliu–Rattan–Brown

/// The one-link flexible arm of the friction experiment.
pub type FeliuArm<T> = FlexibleLinkArm<T, 1, 2, 3>;
/// That arm with tanh-regularized Coulomb friction on the joint.
pub type FeliuPlant<T> = WithFriction<T, FeliuArm<T>, 3>;
/// A Feliu friction-experiment loop with law `L`.
pub type FeliuLoop<T, L> = ClosedLoop<T, FeliuPlant<T>, L, 3, 1>;

/// `tests/feliu_friction.rs`: 1 m, 0.1 kg link, EI = 6.5 N m², 0.1 kg payload, 0.1 kg m²
/// rotor, 1 % modal damping, horizontal.
#[allow(clippy::expect_used)] // fixed, valid data
pub fn feliu_arm<T: RealField + Copy>() -> FeliuArm<T> {
    FeliuArm::new(FlexibleArmParams::feliu_light_arm()).expect("valid arm")
}

/// The arm with Coulomb friction 0.4 N m (20 % of the 2 N m limit), tanh scale 1 mrad/s.
#[allow(clippy::expect_used)] // fixed, valid data
pub fn feliu_plant<T: RealField + Copy>() -> FeliuPlant<T> {
    let joint = JointFriction {
        viscous_nms_per_rad: T::zero(),
        coulomb_nm: c(0.4),
        velocity_scale_rad_s: c(1e-3),
    };
    WithFriction::new(feliu_arm(), Friction::on(0, joint).expect("valid friction"))
}

fn feliu_sense<T: RealField + Copy>(p: &FeliuPlant<T>, s: &State<T, 3>) -> FeliuSensors<T> {
    let tip = p.plant().tip_position(&s.q);
    FeliuSensors {
        motor_angle_rad: s.q[0],
        motor_rate_rad_s: s.qd[0],
        tip_angle_rad: tip.y.atan2(tip.x),
    }
}

/// The nested-loop design of the friction test: inner 80 rad/s, outer ω = 10 rad/s, ζ = 0.7,
/// set-point filter 20 rad/s, 2 N m limit, 0.2 rad tip step.
#[allow(clippy::expect_used)] // fixed, valid design
pub fn feliu_law<T: RealField + Copy>(arm: &FeliuArm<T>) -> FeliuNestedLoops<T> {
    FeliuNestedLoops::new(NestedLoopDesign {
        sample_period_s: c(1e-3),
        motor_inertia_kgm2: arm.params().links[0].hub_inertia_kgm2,
        inner_bandwidth_rad_s: c(80.0),
        first_mode_rad_s: arm.modes()[0].omega_rad_s[0],
        outer: Bandwidth {
            natural_freq_rad_s: c(10.0),
            damping_ratio: c(0.7),
        },
        tip_rate_filter_s: c(0.005),
        torque_limit_nm: c(2.0),
        tip_setpoint_rad: c(0.2),
        setpoint_filter_rad_s: c(20.0),
    })
    .expect("valid nested-loop design")
}

/// The single-loop joint PD of equal bandwidth.
#[allow(clippy::expect_used)] // fixed, valid design
pub fn feliu_joint_pd_law<T: RealField + Copy>(arm: &FeliuArm<T>) -> JointPd<T> {
    let rigid_inertia = arm.mass_matrix(&SVector::zeros())[(0, 0)];
    JointPd::with_bandwidth_of(&feliu_law(arm), rigid_inertia).expect("valid PD design")
}

fn feliu<T: RealField + Copy, L>(law: L) -> FeliuLoop<T, L>
where
    L: ControlLaw<T, 1, Sensors = FeliuSensors<T>>,
{
    ClosedLoop::new(
        feliu_plant(),
        law,
        feliu_sense,
        State::at_rest(SVector::zeros()),
        c(1e-3),
        FRICTION_ARM_SUBSTEPS,
        Method::Rk4,
    )
}

/// Feliu–Rattan–Brown nested loops against joint friction, 1 kHz, 8 RK4 sub-steps.
pub fn feliu_nested<T: RealField + Copy>() -> FeliuLoop<T, FeliuNestedLoops<T>> {
    feliu(feliu_law(&feliu_arm()))
}

/// The equal-bandwidth joint PD against the same friction.
pub fn feliu_joint_pd<T: RealField + Copy>() -> FeliuLoop<T, JointPd<T>> {
    feliu(feliu_joint_pd_law(&feliu_arm()))
}

// ------------------------------------------------------------------ Taghirad–Khosravi (seed 004)

/// The single-link composite law of seed 004 §6.1 (nominal controller model, sinusoid).
pub type SingleLinkComposite<T> = ElasticJointComposite<T, PendulumLink<T>, Sinusoid<T, 1>, 1>;
/// A single-link elastic-joint loop.
pub type SingleLinkLoop<T> = ClosedLoop<T, SingleLinkElasticJoint<T>, SingleLinkComposite<T>, 2, 1>;
/// The two-link composite law of seed 004 §6.2.
pub type TwoLinkComposite<T> =
    ElasticJointComposite<T, PlanarTwoLink<T>, ExponentialReference<T, 2>, 2>;
/// The two-link elastic-joint loop.
pub type TwoLinkLoop<T> = ClosedLoop<T, TwoLinkElasticJoint<T>, TwoLinkComposite<T>, 4, 2>;

/// Which single-link law of seed 004 §6.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingleLinkLaw {
    /// Spong's composite law: computed-torque `u₀` with `a₁ = 500/3`, `a₂ = 200/3`, fast 1, 1.
    Spong,
    /// The robust composite law: PID `u₀ = 200 ė + 500 e + 100 ∫e`, fast 5, 5.
    Robust,
}

/// Which single-link plant of Table 1 (the controller is always nominal).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingleLinkPlant {
    /// Table 1 nominal values.
    Nominal,
    /// Table 1 variation zones at their top.
    WorstCase,
}

fn composite_sense<T: RealField + Copy, P, const N: usize, const L: usize>(
    _plant: &P,
    s: &State<T, N>,
) -> CompositeSensors<T, L> {
    CompositeSensors::from_state(&s.q, &s.qd)
}

/// Fast gains `(K_pf, K_vf)` on `dη/dt` or, `stretched`, on `dη/dτ` (k̂ = 100 on every joint).
fn fast_gains<T: RealField + Copy, const L: usize>(
    kp: f64,
    kv: f64,
    stretched: bool,
) -> FastGains<T, L> {
    if stretched {
        FastGains::stretched_time(c(kp), c(kv), &SVector::repeat(c(100.0)))
    } else {
        FastGains::real_time(c(kp), c(kv))
    }
}

/// Seed 004 §6.1 as `tests/taghirad_khosravi_composite.rs` runs it: `q_d = 2 sin 8t`, the law
/// on the nominal model, the plant `plant`, from the zero state, 1 kHz, one RK4 step per period.
#[allow(clippy::expect_used)] // the paper's gains
pub fn taghirad_khosravi_single<T: RealField + Copy>(
    law: SingleLinkLaw,
    plant: SingleLinkPlant,
    stretched: bool,
) -> SingleLinkLoop<T> {
    let (rigid, fast) = match law {
        SingleLinkLaw::Spong => (
            RigidLaw::ComputedTorque {
                kp: Vector1::new(c(500.0 / 3.0)),
                kv: Vector1::new(c(200.0 / 3.0)),
            },
            fast_gains(1.0, 1.0, stretched),
        ),
        SingleLinkLaw::Robust => (
            RigidLaw::Pid {
                kp: Vector1::new(c(500.0)),
                kv: Vector1::new(c(200.0)),
                ki: Vector1::new(c(100.0)),
            },
            fast_gains(5.0, 5.0, stretched),
        ),
    };
    let law = ElasticJointComposite::new(
        ControllerModel::from_robot(&SingleLinkElasticJoint::<T>::nominal()),
        rigid,
        CompositeParts::composite(fast),
        Sinusoid::zero_phase(c(2.0), c(8.0)).expect("valid sinusoid"),
        TorqueLimits::unlimited(),
        c(1e-3),
    )
    .expect("paper gains");
    let plant = match plant {
        SingleLinkPlant::Nominal => SingleLinkElasticJoint::nominal(),
        SingleLinkPlant::WorstCase => SingleLinkElasticJoint::worst_case(),
    };
    ClosedLoop::new(
        plant,
        law,
        composite_sense::<T, SingleLinkElasticJoint<T>, 2, 1>,
        State::at_rest(SVector::zeros()),
        c(1e-3),
        ELASTIC_JOINT_SUBSTEPS,
        Method::Rk4,
    )
}

/// Seed 004 §6.2: eq. 85 PID (K_P = (500, 200), K_V = K_I = (50, 50)), eq. 86 fast PD (1, 1),
/// the eq. 88 reference as printed, torque clipped at ±100 N m, nominal plant and model, from
/// the zero state, 1 kHz, one RK4 step per period.
#[allow(clippy::expect_used)] // the paper's gains
pub fn taghirad_khosravi_two_link<T: RealField + Copy>(stretched: bool) -> TwoLinkLoop<T> {
    let law = ElasticJointComposite::new(
        ControllerModel::from_robot(&TwoLinkElasticJoint::<T>::paper()),
        RigidLaw::Pid {
            kp: Vector2::new(c(500.0), c(200.0)),
            kv: Vector2::new(c(50.0), c(50.0)),
            ki: Vector2::new(c(50.0), c(50.0)),
        },
        CompositeParts::composite(fast_gains(1.0, 1.0, stretched)),
        ExponentialReference::seed004_eq88(),
        TorqueLimits::symmetric(Vector2::repeat(c(100.0))).expect("valid limit"),
        c(1e-3),
    )
    .expect("paper gains");
    ClosedLoop::new(
        TwoLinkElasticJoint::paper(),
        law,
        composite_sense::<T, TwoLinkElasticJoint<T>, 4, 2>,
        State::at_rest(SVector::zeros()),
        c(1e-3),
        ELASTIC_JOINT_SUBSTEPS,
        Method::Rk4,
    )
}
