//! The De Luca–Siciliano arm (seed 001, eq. 8) on what it would measure (issue 14's must-show):
//! two joint encoders of 2¹⁶ counts per revolution and strain gauges (two per link, as the
//! issue asks, and one per link), read through `flex_dyn::sensors`; a steady-state Kalman gain
//! designed on the plant linearized at the eq. 8 set point, held at 1 ms
//! (`flexarm::linear::observer`), run by `flex_ctrl::observer`.
//!
//! 1. The law on the true state (the shipped run, bit for bit), the observer beside it on the
//!    sensor readings: the model-based predictor's estimate of the modal deflections δ is within
//!    1e-3 m from 0.5 s on. The purely linear observer (its prediction the linear model's) is
//!    measured too: the 45° swing from the start pose is far from the set point it was
//!    linearized at, and its estimate is within 1e-3 m only from about 1 s on.
//! 2. The loop closed on the estimate (`Estimated<DeLucaSiciliano, _>`: the law reads its
//!    `JointSensors` from the observer, unchanged): eq. 8's acceptance holds — from 2 s
//!    |θ − θ_des| < 0.5°, from 4 s |δ − δ_des| < 1e-3 m — and the run is deterministic.
//!
//! Strain noise: σ = 1 % of the largest |strain| each gauge reads in the full-state run, seeded.
//! The observer starts at the state at rest that explains the first reading
//! (`ObserverDesign::rest_estimator`), as an arm switched on at rest would.

#[path = "common/shipped.rs"]
mod shipped;

use flex_ctrl::closed_loop::ClosedLoop;
use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, JointSensors};
use flex_ctrl::observer::{Estimated, LinearObserver, ModelPredictor, Observer, ObserverState};
use flex_dyn::friction::WithFriction;
use flex_dyn::models::flexible_link::TwoLinkFlexibleArm;
use flex_dyn::nalgebra::{DMatrix, SVector};
use flex_dyn::sensors::{Channel, SensorArray};
use flex_dyn::{Method, State};
use flexarm::linear::observer::{check_observable, kalman, ObserverDesign, ObserverError};
use flexarm::linear::{self, At, LinearModel};
use std::f64::consts::PI;

const EQ8: &str = "deluca_siciliano_eq8";

type Law = DeLucaSiciliano<f64, 2, 2, 6>;
/// The plant a `flexible_arm` scenario simulates: the arm behind its joint friction (none here).
type Plant6 = WithFriction<f64, TwoLinkFlexibleArm<f64>, 6>;

/// Encoder resolution (counts per revolution).
const COUNTS: u32 = 1 << 16;
/// Strain-gauge half-thickness (m): the distance of the gauge from the neutral axis. Any value
/// gives the same estimate (the noise is relative to the strain the gauge sees).
const HALF_THICKNESS_M: f64 = 1e-3;
/// Seed of the sensor noise.
const SEED: u64 = 14;

/// A sensor set: the two encoders, then strain gauges at (link, x_m).
struct Suite {
    gauges: &'static [(usize, f64)],
}

const ONE_PER_LINK: Suite = Suite {
    gauges: &[(0, 0.05), (1, 0.05)],
};
const TWO_PER_LINK: Suite = Suite {
    gauges: &[(0, 0.05), (0, 0.25), (1, 0.05), (1, 0.25)],
};

impl Suite {
    fn output_names(&self) -> Vec<String> {
        let mut v = vec!["theta1".to_string(), "theta2".to_string()];
        v.extend(
            self.gauges
                .iter()
                .map(|(link, x)| format!("curvature{}@{x}", link + 1)),
        );
        v
    }

    /// The plant at the eq. 8 set point, its outputs in the sensors' units (rad, strain),
    /// held at 1 ms.
    fn model(&self) -> LinearModel {
        let s = shipped::scenario(EQ8);
        let names = self.output_names();
        let mut m = linear::linearize(&s, &At::Pose(vec![-PI / 4.0, 0.0]), Some(&names), false)
            .unwrap()
            .discretize(1e-3)
            .unwrap();
        // A gauge reads c times the curvature.
        for r in 2..m.c.nrows() {
            let mut row = m.c.row_mut(r);
            row *= HALF_THICKNESS_M;
        }
        m
    }

    /// The sensors: encoders quantized, gauges with noise of σ = `strain_std[k]`.
    fn sensors<const Y: usize>(
        &self,
        plant: &Plant6,
        strain_std: &[f64],
    ) -> SensorArray<f64, 6, Y> {
        let mut channels = vec![
            Channel::encoder(0, COUNTS).unwrap(),
            Channel::encoder(1, COUNTS).unwrap(),
        ];
        for (k, &(link, x)) in self.gauges.iter().enumerate() {
            channels.push(
                Channel::strain_gauge(plant, link, x, HALF_THICKNESS_M)
                    .unwrap()
                    .with_noise_std(strain_std.get(k).copied().unwrap_or(0.0)),
            );
        }
        SensorArray::new(channels.try_into().unwrap()).unwrap()
    }
}

/// The Kalman design: measurement noise the sensors' (encoder quantization q²/12, the
/// gauges' σ²); process noise an unknown generalized acceleration of standard deviation
/// `accel_std` on every coordinate (rad/s², m/s²), held over the period: the linear model's
/// gravity is the set point's, and far from it the model is wrong by a force on every
/// coordinate — on the deflections too, which a torque uncertainty through B would not cover.
fn design(m: &LinearModel, strain_std: &[f64], accel_std: f64) -> ObserverDesign {
    let q = 2.0 * PI / f64::from(COUNTS);
    let mut v = vec![q * q / 12.0; 2];
    v.extend(strain_std.iter().map(|s| s * s));
    let v = DMatrix::from_diagonal(&v.into());
    let n = m.a.nrows();
    let h = m.dt.unwrap();
    // Over one period an acceleration a moves q by a h²/2 and q̇ by a h.
    let mut g = DMatrix::zeros(n, n / 2);
    for k in 0..n / 2 {
        g[(k, k)] = h * h / 2.0;
        g[(n / 2 + k, k)] = h;
    }
    let w = &g * g.transpose() * (accel_std * accel_std) + DMatrix::identity(n, n) * 1e-14;
    kalman(m, &w, &v).unwrap()
}

/// The shipped scenario's plant, law and start state.
fn parts() -> (Plant6, Law, State<f64, 6>, shipped::Parts) {
    let p = shipped::parts(&shipped::scenario(EQ8));
    let plant = p.plant::<Plant6>().clone();
    let law = p.law::<Law>().clone();
    let start = p.start::<6>();
    (plant, law, start, p)
}

fn sense(_: &Plant6, s: &State<f64, 6>) -> JointSensors<f64, 2, 2> {
    JointSensors::from_coordinates(&s.q, &s.qd)
}

/// The full-state run: the states and torques of every sample (the shipped run, checked bit for
/// bit against `flexarm::simulate`).
fn full_state_run() -> (Vec<State<f64, 6>>, Vec<SVector<f64, 2>>) {
    let (plant, law, start, p) = parts();
    let t = p.timing;
    let mut lp = ClosedLoop::new(
        plant,
        law,
        sense as fn(&Plant6, &State<f64, 6>) -> JointSensors<f64, 2, 2>,
        start,
        t.control_period_s,
        t.substeps,
        t.method,
    );
    let (mut states, mut torques) = (Vec::new(), Vec::new());
    for _ in 0..t.steps {
        states.push(lp.state);
        let out = lp.step().unwrap();
        torques.push(out.torque);
    }
    let r = shipped::run_finite(&shipped::scenario(EQ8));
    assert_eq!(r.t.len(), states.len());
    for (i, s) in states.iter().enumerate() {
        assert_eq!(
            shipped::row::<6>(&r.q, i),
            s.q,
            "sample {i}: not the shipped run"
        );
    }
    (states, torques)
}

/// σ of each gauge's noise: 1 % of the largest |strain| it reads in the full-state run.
fn strain_noise(suite: &Suite, plant: &Plant6, states: &[State<f64, 6>]) -> Vec<f64> {
    suite
        .gauges
        .iter()
        .map(|&(link, x)| {
            let gauge = Channel::<f64, 6>::strain_gauge(plant, link, x, HALF_THICKNESS_M).unwrap();
            let largest = states
                .iter()
                .map(|s| gauge.ideal(plant, s).abs())
                .fold(0.0, f64::max);
            0.01 * largest
        })
        .collect()
}

/// The estimate at rest explaining the first reading `y0` ([`ObserverDesign::rest_estimator`]).
fn start_estimate<const Y: usize>(d: &ObserverDesign, y0: &SVector<f64, Y>) -> SVector<f64, 12> {
    let r = d.rest_estimator().unwrap();
    let dy = DMatrix::from_column_slice(Y, 1, y0.as_slice()) - &d.y_op;
    let x0 = &d.x_op + r * dy;
    SVector::from_column_slice(x0.as_slice())
}

/// Which observer.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// `LinearObserver`: the linear model predicts.
    Linear,
    /// `ModelPredictor`: the nonlinear model (`model`) predicts, the same gain corrects.
    Model,
}

/// Everything one observed run needs: the design, the sensors (with their noise) and the
/// observer of `kind`, started from the first reading at `start`.
struct Rig<const Y: usize> {
    sensors: SensorArray<f64, 6, Y>,
    linear: LinearObserver<f64, 12, 2, Y>,
    model: ModelPredictor<TwoLinkFlexibleArm<f64>, f64, 6, 12, 2, Y>,
}

impl<const Y: usize> Rig<Y> {
    /// `model`: the arm the model-based predictor integrates (the law's copy: the true arm).
    fn new(
        suite: &Suite,
        accel_std: f64,
        states: &[State<f64, 6>],
        model: TwoLinkFlexibleArm<f64>,
    ) -> Self {
        let (plant, _, start, _) = parts();
        let strain_std = strain_noise(suite, &plant, states);
        let design = design(&suite.model(), &strain_std, accel_std);
        let sensors = suite.sensors::<Y>(&plant, &strain_std);
        // The sensors' state is cloned so the run still starts with this same reading.
        let y0 = sensors.read(&mut sensors.initial_state(SEED), &plant, &start);
        let linear: LinearObserver<f64, 12, 2, Y> = design
            .observer()
            .unwrap()
            .with_initial_estimate(start_estimate(&design, &y0))
            .unwrap();
        let model = ModelPredictor::new(model, linear.clone(), 1e-3, 1, Method::Rk4).unwrap();
        Self {
            sensors,
            linear,
            model,
        }
    }

    fn observer(&self, kind: Kind) -> &dyn Observer<f64, 12, 2, Y, State = ObserverState<f64, 12>> {
        match kind {
            Kind::Linear => &self.linear,
            Kind::Model => &self.model,
        }
    }
}

/// max over the samples from `from_s` on of max_j |δ̂_j − δ_j| (m).
#[derive(Debug, Default, Clone, Copy)]
struct Worst {
    from_half_s: f64,
    from_1_s: f64,
    from_2_s: f64,
}

impl Worst {
    fn add(&mut self, t: f64, x_hat: &SVector<f64, 12>, x: &State<f64, 6>) {
        let err = (2..6)
            .map(|j| (x_hat[j] - x.q[j]).abs())
            .fold(0.0, f64::max);
        for (from, w) in [
            (0.5, &mut self.from_half_s),
            (1.0, &mut self.from_1_s),
            (2.0, &mut self.from_2_s),
        ] {
            if t >= from - 1e-9 {
                *w = w.max(err);
            }
        }
    }
}

/// The observer of `kind` beside the full-state run (`states`, `torques`).
fn beside<const Y: usize>(
    rig: &Rig<Y>,
    kind: Kind,
    states: &[State<f64, 6>],
    torques: &[SVector<f64, 2>],
) -> Worst {
    let (plant, ..) = parts();
    let obs = rig.observer(kind);
    let mut ss = rig.sensors.initial_state(SEED);
    let mut os = obs.initial_state();
    let mut worst = Worst::default();
    for (k, (s, u)) in states.iter().zip(torques).enumerate() {
        worst.add(k as f64 * 1e-3, &obs.estimate(&os), s);
        let y = rig.sensors.read(&mut ss, &plant, s);
        obs.update(&mut os, u, &y);
    }
    worst
}

/// What a closed-loop run on the estimate shows.
struct ClosedRun {
    /// max |θ − θ_des| (rad) from 2 s.
    joint_from_2_s: f64,
    /// max |δ − δ_des| (m) from 4 s.
    modal_from_4_s: f64,
    /// The estimation error.
    estimate: Worst,
    /// The final state.
    end: State<f64, 6>,
}

/// The eq. 8 loop closed on the observer of `kind`: the law reads its `JointSensors` from the
/// estimate; only the sensor readings leave the plant.
fn closed_on_estimate<const Y: usize>(rig: &Rig<Y>, kind: Kind) -> ClosedRun {
    let (plant, law, start, p) = parts();
    let q_des = *law.q_des();
    let t = p.timing;
    let est = Estimated::<_, _, 12, Y>::new(law, rig.observer(kind));
    let mut lp = ClosedLoop::new(
        plant,
        est,
        (),
        start,
        t.control_period_s,
        t.substeps,
        t.method,
    );
    let mut ss = rig.sensors.initial_state(SEED);
    let (mut joint, mut modal, mut estimate) = (0.0f64, 0.0f64, Worst::default());
    for k in 0..t.steps {
        let time = k as f64 * t.control_period_s;
        let x = lp.state;
        estimate.add(time, &lp.law.observer().estimate(&lp.ctrl.observer), &x);
        if time >= 2.0 - 1e-9 {
            joint = joint.max((x.q[0] - q_des[0]).abs().max((x.q[1] - q_des[1]).abs()));
        }
        if time >= 4.0 - 1e-9 {
            modal = (2..6)
                .map(|j| (x.q[j] - q_des[j]).abs())
                .fold(modal, f64::max);
        }
        let y = rig.sensors.read(&mut ss, &lp.plant, &lp.state);
        let out = lp.control(&y);
        lp.advance(&out.torque).unwrap();
    }
    ClosedRun {
        joint_from_2_s: joint,
        modal_from_4_s: modal,
        estimate,
        end: lp.state,
    }
}

/// Process noise of the designs (rad/s², m/s² on every coordinate): the model-based predictor's
/// model is the arm's, so little; the linear observer's model is wrong by the swing's
/// nonlinearity, so more (a compromise: more follows the swing faster, and the noise more).
const ACCEL_STD_MODEL: f64 = 0.3;
const ACCEL_STD_LINEAR: f64 = 1.0;

#[test]
fn encoders_and_strain_gauges_observe_every_mode_at_the_set_point() {
    for suite in [ONE_PER_LINK, TWO_PER_LINK] {
        check_observable(&suite.model()).unwrap();
    }
    // A tachometer alone does not see where the joint is: the one-link arm in the horizontal
    // plane has a rigid-body mode (z = 1) that a rate cannot observe.
    let s = shipped::scenario("feliu_joint_pd");
    let m = linear::linearize(
        &s,
        &At::Pose(vec![0.0]),
        Some(&["theta1_rate".into()]),
        false,
    )
    .unwrap()
    .discretize(1e-3)
    .unwrap();
    let e = check_observable(&m).unwrap_err();
    println!("{e}");
    let ObserverError::Unobservable(u) = &e else {
        panic!("{e}")
    };
    assert_eq!((u.mode, u.dominant_state.as_str()), (1, "theta1"), "{e}");
    assert!(u.frequency_hz < 1e-6, "{e}");
    assert!(e.to_string().starts_with("mode 1 (0.000 Hz"), "{e}");
    // The Kalman design refuses it with the same message.
    let e2 = kalman(&m, &DMatrix::identity(6, 6), &DMatrix::identity(1, 1)).unwrap_err();
    assert_eq!(e2, e);
}

#[test]
fn kalman_gain_solves_the_filter_riccati_equation_and_the_error_dynamics_are_stable() {
    let (states, _) = full_state_run();
    let (plant, ..) = parts();
    for suite in [ONE_PER_LINK, TWO_PER_LINK] {
        let strain_std = strain_noise(&suite, &plant, &states);
        for accel in [ACCEL_STD_MODEL, ACCEL_STD_LINEAR] {
            let d = design(&suite.model(), &strain_std, accel);
            let slowest = d.error_poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
            println!(
                "{} outputs, σ_a = {accel}: ρ(A − LC) = {slowest:.6} (time constant {:.1} ms), \
                 Riccati residual {:.1e}",
                suite.output_names().len(),
                -1.0 / slowest.ln(),
                d.relative_residual
            );
            assert!(slowest < 1.0 && slowest == d.spectral_radius);
            assert!((d.error_dynamics() - (&d.a - &d.gain * &d.c)).amax() == 0.0);
            // L = A P Cᵀ (C P Cᵀ + V)⁻¹, P the filter Riccati equation's solution.
            let q = 2.0 * PI / f64::from(COUNTS);
            let mut v = vec![q * q / 12.0; 2];
            v.extend(strain_std.iter().map(|s| s * s));
            let v = DMatrix::from_diagonal(&v.into());
            let p = &d.covariance;
            let s = &d.c * p * d.c.transpose() + &v;
            let l = &d.a * p * d.c.transpose() * s.try_inverse().unwrap();
            assert!((&l - &d.gain).amax() < 1e-6 * d.gain.amax());
            assert!(d.relative_residual < 1e-9);
            // y* = C x*: the set point's encoder angles and sagged gauges.
            assert!((d.y_op[0] + PI / 4.0).abs() < 1e-15 && d.y_op[1].abs() < 1e-15);
        }
    }
}

#[test]
fn deflection_estimate_is_within_1_mm_after_half_a_second() {
    let (states, torques) = full_state_run();
    let (_, law, ..) = parts();
    let true_arm = law.arm().clone();
    let w6 = beside(
        &Rig::<6>::new(&TWO_PER_LINK, ACCEL_STD_MODEL, &states, true_arm.clone()),
        Kind::Model,
        &states,
        &torques,
    );
    let w4 = beside(
        &Rig::<4>::new(&ONE_PER_LINK, ACCEL_STD_MODEL, &states, true_arm.clone()),
        Kind::Model,
        &states,
        &torques,
    );
    println!("model-based predictor, two gauges per link: {w6:?}");
    println!("model-based predictor, one gauge per link: {w4:?}");
    assert!(w6.from_half_s < 1e-3, "{w6:?}");
    assert!(w4.from_half_s < 1e-3, "{w4:?}");
    // The linear observer: within 1 mm only once the swing has reached the set point's
    // neighbourhood.
    for accel in [ACCEL_STD_MODEL, ACCEL_STD_LINEAR, 3.0, 10.0] {
        let rig = Rig::<6>::new(&TWO_PER_LINK, accel, &states, true_arm.clone());
        let w = beside(&rig, Kind::Linear, &states, &torques);
        println!("linear observer, two gauges per link, σ_a = {accel}: {w:?}");
        if accel == ACCEL_STD_LINEAR {
            assert!(w.from_1_s < 1e-3, "{w:?}");
            assert!(
                w.from_half_s > 1e-3,
                "{w:?}: the linear observer does better than documented"
            );
        }
    }
    // The predictor with a wrong model: the payload 10 % heavier than the arm's.
    let mut params = *true_arm.params();
    params.payload_mass_kg *= 1.1;
    let wrong = TwoLinkFlexibleArm::new(params).unwrap();
    for accel in [ACCEL_STD_MODEL, ACCEL_STD_LINEAR, 3.0] {
        let rig = Rig::<6>::new(&TWO_PER_LINK, accel, &states, wrong.clone());
        let w = beside(&rig, Kind::Model, &states, &torques);
        println!("model-based predictor, payload +10 %, σ_a = {accel}: {w:?}");
    }
}

#[test]
fn eq_8_on_the_estimate_meets_the_full_state_acceptance() {
    let (states, _) = full_state_run();
    let (_, law, ..) = parts();
    let q_des = *law.q_des();
    // The full-state run's own numbers, for comparison.
    let joint = states[2000..]
        .iter()
        .map(|s| (s.q[0] - q_des[0]).abs().max((s.q[1] - q_des[1]).abs()))
        .fold(0.0, f64::max);
    let modal = states[4000..]
        .iter()
        .flat_map(|s| (2..6).map(move |j| (s.q[j] - q_des[j]).abs()))
        .fold(0.0, f64::max);
    println!(
        "full state: from 2 s max |θ − θ_des| = {:.4}°, from 4 s max |δ − δ_des| = {modal:.3e} m",
        joint.to_degrees()
    );
    let arm = law.arm().clone();
    let two = Rig::<6>::new(&TWO_PER_LINK, ACCEL_STD_MODEL, &states, arm.clone());
    let one = Rig::<4>::new(&ONE_PER_LINK, ACCEL_STD_MODEL, &states, arm.clone());
    let two_linear = Rig::<6>::new(&TWO_PER_LINK, ACCEL_STD_LINEAR, &states, arm);
    let runs = [
        (
            "model-based, two gauges per link",
            closed_on_estimate(&two, Kind::Model),
        ),
        (
            "model-based, one gauge per link",
            closed_on_estimate(&one, Kind::Model),
        ),
        (
            "linear, two gauges per link",
            closed_on_estimate(&two_linear, Kind::Linear),
        ),
    ];
    for (name, r) in &runs {
        println!(
            "{name}: from 2 s max |θ − θ_des| = {:.4}°, from 4 s max |δ − δ_des| = {:.3e} m, \
             estimate {:?}",
            r.joint_from_2_s.to_degrees(),
            r.modal_from_4_s,
            r.estimate
        );
        assert!(r.joint_from_2_s < 0.5f64.to_radians(), "{name}");
        assert!(r.modal_from_4_s < 1e-3, "{name}");
    }
    assert!(runs[0].1.estimate.from_half_s < 1e-3);
    assert!(runs[1].1.estimate.from_half_s < 1e-3);
    // Deterministic: the same seed gives the same run, bit for bit.
    let again = closed_on_estimate(&two, Kind::Model);
    assert_eq!(again.end, runs[0].1.end);
}
