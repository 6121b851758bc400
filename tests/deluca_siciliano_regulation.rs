//! De Luca–Siciliano 1993 (seed 001) §V: the two-link flexible arm under gravity regulated by
//! the joint PD + constant gravity feedforward (eq. 8–9) from θ = (−90°, 0) to
//! θ_des = (−45°, 0); the nonlinear variant (eq. 30); the tip set point of eq. 31.
//! Control at 1 kHz, plant integrated with one RK4 step per period (the 32 Hz mode gives
//! ωh = 0.20; `tests/substep_convergence.rs` checks the run against a converged one).
//!
//! The experiments are the shipped scenarios `deluca_siciliano_eq8` and
//! `deluca_siciliano_eq30`; the eq. 31 run is eq. 8's with its set point moved.

#[path = "common/shipped.rs"]
mod shipped;

use flex_ctrl::laws::deluca_siciliano::{
    tip_set_point, DeLucaSiciliano, GravityCompensation, SetPointError,
};
use flex_ctrl::TorqueLimits;
use flex_dyn::friction::WithFriction;
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use flexarm::scenario::ReferenceSpec;
use flexarm::SimResult;
use shipped::Parts;

const EQ8: &str = "deluca_siciliano_eq8";
const EQ30: &str = "deluca_siciliano_eq30";

type Law = DeLucaSiciliano<f64, 2, 2, 6>;
/// The plant a `flexible_arm` scenario simulates: the arm behind its joint friction (none here).
type Plant6 = WithFriction<f64, TwoLinkFlexibleArm<f64>, 6>;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// The arm a scenario simulates.
fn arm(p: &Parts) -> &TwoLinkFlexibleArm<f64> {
    p.plant::<Plant6>().plant()
}

/// Largest joint error (rad) and largest modal error (m) against q_des from time `from_s` on.
fn errors_from(r: &SimResult, q_des: &SVector<f64, 6>, from_s: f64) -> (f64, f64) {
    let mut joint: f64 = 0.0;
    let mut modal: f64 = 0.0;
    for i in shipped::window(r, from_s, f64::INFINITY) {
        let q = r.q.row(i);
        for k in 0..2 {
            joint = joint.max((q[k] - q_des[k]).abs());
        }
        for k in 2..6 {
            modal = modal.max((q[k] - q_des[k]).abs());
        }
    }
    (joint, modal)
}

#[test]
fn desired_deflection_is_the_static_deflection_of_eq_9() {
    let parts = shipped::parts(&shipped::scenario(EQ8));
    let l = parts.law::<Law>();
    let q_des = l.q_des();
    // Paper §V: δ_des = (−0.15, −0.0045, −0.0056, −0.000076) m (two printed digits).
    let printed = [-0.15, -0.0045, -0.0056, -0.000076];
    for k in 0..4 {
        let rel = (q_des[k + 2] - printed[k]).abs() / printed[k].abs();
        println!(
            "δ_des[{k}] = {:.6e} (paper {:e}, rel {rel:.3})",
            q_des[k + 2],
            printed[k]
        );
    }
    // The feedforward is the model's gravity at q_des, and it balances the elastic forces
    // on the modal rows there (eq. 9): K δ_des + g_δ(θ_des) = 0.
    let arm = arm(&parts);
    let g = flex_dyn::Plant::gravity_forces(arm, q_des);
    for k in 2..6 {
        let balance = arm.stiffness_diagonal()[k] * q_des[k] + g[k];
        assert!(balance.abs() < 1e-12, "K δ + g_δ = {balance} on row {k}");
    }
    assert_eq!(l.feedforward()[0], g[0]);
    assert_eq!(l.feedforward()[1], g[1]);
    // Link 2 agrees with the two printed digits; link 1 is 11 % / 35 % off because the paper's
    // printed values leave out link 1's own weight (v_11, v_12) — see the model's test
    // `static_deflection_at_minus_45_degrees` and docs/paper-notes.md.
    for k in 2..4 {
        let rel = (q_des[k + 2] - printed[k]).abs() / printed[k].abs();
        assert!(
            rel < 0.01,
            "δ_des[{k}] = {} vs printed {}",
            q_des[k + 2],
            printed[k]
        );
    }
    assert!((q_des[2] - -0.16590).abs() < 1e-4 && (q_des[3] - -0.0060799).abs() < 1e-6);
}

#[test]
fn eq_8_reaches_the_desired_state_well_within_2_s() {
    let s = shipped::scenario(EQ8);
    let parts = shipped::parts(&s);
    let l = parts.law::<Law>();
    let r = shipped::run_finite(&s);
    let q_des = *l.q_des();
    let (j2, m2) = errors_from(&r, &q_des, 2.0);
    let (_, m4) = errors_from(&r, &q_des, 4.0);
    let end = shipped::last(&r);
    let fin = shipped::row::<6>(&r.q, end) - q_des;
    println!(
        "eq. 8: from 2 s max |θ − θ_des| = {:.4}°, max |δ − δ_des| = {m2:.3e} m; from 4 s {m4:.3e} m; final {:.2e}; peak |u| = {:.2} N m",
        j2.to_degrees(),
        fin.abs().max(),
        r.metrics.peak_torque
    );
    assert!(j2 < deg(0.5), "joint error from 2 s: {}°", j2.to_degrees());
    assert!(m2 < 1e-2, "modal error from 2 s: {m2}");
    assert!(m4 < 1e-3, "modal error from 4 s: {m4}");
    // Steady state: the constant torques balance gravity at q_des.
    let u_end = shipped::row::<2>(&r.u, end);
    assert!(
        (u_end - l.feedforward()).abs().max() < 1e-3,
        "u_end = {u_end}"
    );
}

#[test]
fn eq_30_regulates_too_with_a_lower_initial_torque_peak() {
    let constant = shipped::scenario(EQ8);
    let nonlinear = shipped::scenario(EQ30);
    let a = shipped::run_finite(&constant);
    let b = shipped::run_finite(&nonlinear);
    let q_des = *shipped::parts(&constant).law::<Law>().q_des();
    let (j2, m2) = errors_from(&b, &q_des, 2.0);
    let (j3, m3) = errors_from(&b, &q_des, 3.0);
    let (peak_a, peak_b) = (a.metrics.peak_torque, b.metrics.peak_torque);
    let (u0a, u0b) = (shipped::row::<2>(&a.u, 0), shipped::row::<2>(&b.u, 0));
    println!(
        "peak |u|: eq. 8 {peak_a:.3} N m, eq. 30 {peak_b:.3} N m; u(0): eq. 8 {}, eq. 30 {}; eq. 30 from 2 s: {:.4}°, {m2:.3e} m; from 3 s: {:.4}°, {m3:.3e} m",
        u0a.transpose(),
        u0b.transpose(),
        j2.to_degrees(),
        j3.to_degrees()
    );
    // Same equilibrium, a little slower than eq. 8 (the lower initial push): at 2 s the joint
    // error is still 0.67°, so the 0.5° band is met from 3 s on (see docs/paper-notes.md).
    assert!(
        j2 > deg(0.5),
        "eq. 30 now meets the 2 s band: update the notes ({j2})"
    );
    assert!(
        j3 < deg(0.5) && m3 < 1e-2,
        "eq. 30 did not regulate by 3 s: {j3}, {m3}"
    );
    assert!(
        peak_b < peak_a,
        "eq. 30 peak {peak_b} not below eq. 8's {peak_a}"
    );
    // At the vertical start g_θ(q(0)) = 0, so eq. 30 starts with the bare P term.
    assert!((u0b - Vector2::new(18.0 * deg(45.0), 0.0)).abs().max() < 1e-12);
}

#[test]
fn eq_31_tip_set_point_is_reached_in_closed_loop() {
    let mut s = shipped::scenario(EQ8);
    let parts = shipped::parts(&s);
    let arm = arm(&parts);
    // A point the statically deflected arm reaches with the elbow bent: start the guess on
    // the elbow-up branch (θ₂ > 0).
    let p_des = Vector2::new(0.55, -0.45);
    let guess = Vector2::new(deg(-80.0), deg(60.0));
    let sp = tip_set_point(arm, p_des, guess, 1e-10).expect("converges");
    let tip = arm.tip_position(&sp.q);
    println!(
        "eq. 31: θ_des = ({:.4}°, {:.4}°), δ_des = {}, residual {:.2e} m",
        sp.theta_rad[0].to_degrees(),
        sp.theta_rad[1].to_degrees(),
        sp.q.fixed_rows::<4>(2).transpose(),
        sp.residual_m
    );
    assert!((tip - p_des).norm() < 1e-6);
    assert!(sp.theta_rad[1] > 0.0, "stayed on the branch of the guess");
    // The rigid kinematics at θ_des would miss: gravity sag matters.
    let rigid = arm.rigid_tip_kinematics(&sp.q, &SVector::zeros()).position;
    assert!(
        (rigid - p_des).norm() > 1e-3,
        "sag {}",
        (rigid - p_des).norm()
    );

    // Other branch from an elbow-down guess.
    let other = tip_set_point(arm, p_des, Vector2::new(deg(0.0), deg(-60.0)), 1e-10)
        .expect("other branch converges");
    assert!(other.theta_rad[1] < 0.0);
    assert!((arm.tip_position(&other.q) - p_des).norm() < 1e-6);

    // Out of reach: an error, never a bogus θ.
    match tip_set_point(arm, Vector2::new(1.5, 0.0), guess, 1e-10) {
        Err(SetPointError::NotConverged { residual_m }) => assert!(residual_m > 0.1),
        Err(SetPointError::SingularJacobian { .. }) => {}
        other => panic!("out-of-reach target accepted: {other:?}"),
    }

    // Eq. 8's experiment with θ_des of eq. 31.
    match &mut s.reference {
        Some(ReferenceSpec::SetPoint(p)) => p.position = sp.theta_rad.iter().copied().collect(),
        other => panic!("{EQ8}: not a set point: {other:?}"),
    }
    let r = shipped::run_finite(&s);
    let tip_end = arm.tip_position(&shipped::row(&r.q, shipped::last(&r)));
    println!(
        "closed loop to eq. 31 set point: final tip error {:.2e} m",
        (tip_end - p_des).norm()
    );
    assert!((tip_end - p_des).norm() < 1e-4, "tip ended {tip_end}");
}

#[test]
fn bad_gains_are_rejected_with_the_field_named() {
    let paper_arm =
        TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano()).expect("paper parameters");
    let e = DeLucaSiciliano::new(
        paper_arm,
        Vector2::new(18.0, -1.0),
        Vector2::new(10.0, 2.0),
        Vector2::zeros(),
        GravityCompensation::Constant,
        TorqueLimits::unlimited(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "kp[1]: must be finite and > 0, got -1");
}
