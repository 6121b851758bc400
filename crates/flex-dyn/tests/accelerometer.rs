//! The tip accelerometer (`flex_dyn::sensors`, `Quantity::TipAcceleration`): its kinematics
//! `p̈ = J q̈ + J̇ q̇` is the derivative of the simulated tip velocity, a link at rest and
//! without gravity reads exactly zero, a rigid link spinning reads `α L` and `−ω² L`, and
//! gravity enters as the specific force `p̈ − g`.
// A test fails by panicking: the core crates' no-panic lints are for the library.
#![allow(clippy::unwrap_used)]

use flex_dyn::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::sensors::{AccelerometerAxis, Channel, SensorArray};
use flex_dyn::shape::LinkShapes;
use flex_dyn::{integrate, Method, Plant, State};

const AXES: [AccelerometerAxis; 2] = [AccelerometerAxis::Tangential, AccelerometerAxis::Normal];

fn two_link(gravity_m_s2: f64) -> TwoLinkFlexibleArm<f64> {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    p.gravity_m_s2 = gravity_m_s2;
    TwoLinkFlexibleArm::new(p).unwrap()
}

/// The tip velocity of a simulated swing, differenced centrally, is the accelerometer's
/// `p̈` (and the frame's angle, differenced, its rate). The central difference's error is
/// `h²/6 · d²p̈/dt²` to leading order, i.e. one sixth of p̈'s own second difference over the
/// same samples: the bound is twice that, plus the velocity's round-off over 2h.
#[test]
fn reading_is_the_derivative_of_the_simulated_tip_velocity() {
    let arm = two_link(9.81);
    let h = 1e-4;
    let u = SVector::<f64, 2>::new(3.0, -0.8);
    let mut x = State::new(
        SVector::from_column_slice(&[0.3, -0.5, 2e-3, -4e-4, 1e-3, 3e-4]),
        SVector::from_column_slice(&[0.5, -1.0, 0.05, 0.0, -0.02, 0.01]),
    );
    let channels = AXES.map(|a| Channel::tip_accelerometer(&arm, a).unwrap());
    let sensors = SensorArray::new(channels).unwrap();
    assert!(sensors.reads_acceleration());
    let g = Vector2::new(0.0, -9.81);
    let mut samples = Vec::new();
    for _ in 0..3000 {
        let qdd = arm.forward_dynamics(&x.q, &x.qd, &u).unwrap();
        let m = arm.tip_motion(&x.q, &x.qd, &qdd).unwrap();
        samples.push((m, sensors.ideal_at(&arm, &x, &qdd)));
        x = integrate(&arm, Method::Rk4, &x, &u, h, 1).unwrap();
    }
    let (mut worst_ratio, mut largest) = (0.0f64, 0.0f64);
    for k in 1..samples.len() - 1 {
        let (prev, (now, reading), next) = (samples[k - 1].0, samples[k], samples[k + 1].0);
        let fd = (next.velocity - prev.velocity) / (2.0 * h);
        let second = next.acceleration - 2.0 * now.acceleration + prev.acceleration;
        let bound = 2.0 * second.norm() / 6.0 + 4.0 * f64::EPSILON * now.velocity.norm() / h;
        let err = (fd - now.acceleration).norm();
        assert!(err <= bound, "sample {k}: |fd − p̈| = {err:e} > {bound:e}");
        worst_ratio = worst_ratio.max(err / bound);
        largest = largest.max(now.acceleration.norm());
        // The readings are that acceleration, less gravity, on the tip's axes.
        let f = fd - g;
        let (s, c) = now.angle.sin_cos();
        let fd_reading = [-s * f.x + c * f.y, c * f.x + s * f.y];
        for i in 0..2 {
            assert!(
                (reading[i] - fd_reading[i]).abs() <= bound,
                "sample {k} axis {i}"
            );
        }
        let fd_rate = (next.angle - prev.angle) / (2.0 * h);
        let rate_bound =
            2.0 * (next.angular_rate - 2.0 * now.angular_rate + prev.angular_rate).abs() / 6.0
                + 4.0 * f64::EPSILON * now.angle.abs() / h;
        assert!(
            (fd_rate - now.angular_rate).abs() <= rate_bound,
            "sample {k}: ψ̇"
        );
    }
    println!("largest |p̈| {largest:.3} m/s², worst |fd − p̈| / bound {worst_ratio:.3}");
    // The swing is one that exercises the terms: accelerations of metres per second squared.
    assert!(largest > 1.0);
}

#[test]
fn at_rest_without_gravity_the_reading_is_zero() {
    let arm = two_link(0.0);
    let q = SVector::<f64, 6>::from_column_slice(&[0.7, -1.2, 3e-3, -1e-3, 2e-3, 5e-4]);
    let x = State::at_rest(q);
    for a in AXES {
        let ch = Channel::tip_accelerometer(&arm, a).unwrap();
        assert_eq!(ch.ideal_at(&arm, &x, &SVector::zeros()), 0.0);
    }
}

#[test]
fn at_rest_under_gravity_it_reads_minus_g_on_its_axes() {
    let arm = two_link(9.81);
    let q = SVector::<f64, 6>::from_column_slice(&[0.7, -1.2, 3e-3, -1e-3, 2e-3, 5e-4]);
    let x = State::at_rest(q);
    let psi = arm
        .tip_motion(&q, &SVector::zeros(), &SVector::zeros())
        .unwrap()
        .angle;
    // The tip frame turns by the joint angles and the links' tip slopes.
    let slopes: f64 = (0..2)
        .map(|i| {
            (0..2)
                .map(|j| arm.modes()[i].dphi_tip[j] * q[2 + 2 * i + j])
                .sum::<f64>()
        })
        .sum();
    assert!((psi - (0.7 - 1.2 + slopes)).abs() < 1e-15);
    let read = |a| {
        Channel::tip_accelerometer(&arm, a)
            .unwrap()
            .ideal_at(&arm, &x, &SVector::zeros())
    };
    assert!((read(AccelerometerAxis::Tangential) - 9.81 * psi.cos()).abs() < 1e-14);
    assert!((read(AccelerometerAxis::Normal) - 9.81 * psi.sin()).abs() < 1e-14);
}

/// One link, undeformed (δ = δ̇ = δ̈ = 0: rigid at this instant), turning at ω and spinning
/// up at α: the tip of a rigid link of length L, tangential `α L`, normal `−ω² L`, whatever
/// the angle; in f64 and f32.
#[test]
fn a_rigid_link_spinning_reads_alpha_l_and_minus_omega_squared_l() {
    fn check<T: flex_dyn::nalgebra::RealField + Copy + Into<f64>>(tol: f64) {
        let c = |x: f64| flex_dyn::nalgebra::convert::<f64, T>(x);
        let arm = FlexibleLinkArm::<T, 1, 2, 3>::new(FlexibleArmParams::feliu_light_arm()).unwrap();
        let length = 1.0;
        for (theta, omega, alpha) in [(0.0, 2.0, 0.0), (2.3, -3.0, 5.0), (-1.0, 0.0, -4.0)] {
            let x = State::new(
                SVector::from_column_slice(&[c(theta), T::zero(), T::zero()]),
                SVector::from_column_slice(&[c(omega), T::zero(), T::zero()]),
            );
            let qdd = SVector::from_column_slice(&[c(alpha), T::zero(), T::zero()]);
            let read = |a| -> f64 {
                Channel::tip_accelerometer(&arm, a)
                    .unwrap()
                    .ideal_at(&arm, &x, &qdd)
                    .into()
            };
            let tangential = read(AccelerometerAxis::Tangential);
            let normal = read(AccelerometerAxis::Normal);
            assert!(
                (tangential - alpha * length).abs() <= tol * 30.0,
                "{tangential}"
            );
            assert!(
                (normal + omega * omega * length).abs() <= tol * 30.0,
                "{normal}"
            );
        }
    }
    check::<f64>(f64::EPSILON);
    check::<f32>(f64::from(f32::EPSILON));
}

#[test]
fn a_plant_without_tip_kinematics_has_no_accelerometer() {
    let seg = flex_dyn::models::two_segment::TwoSegmentArm::<f64>::paper();
    let e = Channel::<f64, 2>::tip_accelerometer(&seg, AccelerometerAxis::Normal).unwrap_err();
    assert_eq!(
        e.to_string().split(':').next(),
        Some("tip_accelerometer.plant")
    );
}
