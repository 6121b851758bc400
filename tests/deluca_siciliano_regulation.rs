//! De Luca–Siciliano 1993 (seed 001) §V: the two-link flexible arm under gravity regulated by
//! the joint PD + constant gravity feedforward (eq. 8–9) from θ = (−90°, 0) to
//! θ_des = (−45°, 0); the nonlinear variant (eq. 30); the tip set point of eq. 31.
//! Control at 1 kHz, plant integrated with one RK4 step per period (the 32 Hz mode gives
//! ωh = 0.20; `tests/substep_convergence.rs` checks the run against a converged one).

mod common;

use flex_ctrl::laws::deluca_siciliano::{
    tip_set_point, DeLucaSiciliano, GravityCompensation, JointSensors, SetPointError,
};
use flex_ctrl::TorqueLimits;
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::{Method, State};
use flexarm::closed_loop::{run, LoopTiming, Trace};

type Law = DeLucaSiciliano<f64, 2, 2, 6>;

fn paper_arm() -> TwoLinkFlexibleArm<f64> {
    TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano()).expect("paper parameters")
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn law(theta_des: Vector2<f64>, compensation: GravityCompensation) -> Law {
    DeLucaSiciliano::new(
        paper_arm(),
        Vector2::new(18.0, 18.0),
        Vector2::new(10.0, 2.0),
        theta_des,
        compensation,
        TorqueLimits::unlimited(),
    )
    .expect("paper gains")
}

fn start() -> State<f64, 6> {
    State::at_rest(SVector::<f64, 6>::from_column_slice(&[
        deg(-90.0),
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ]))
}

fn simulate(
    law: &Law,
    seconds: f64,
) -> Trace<f64, 6, 2, <Law as flex_ctrl::ControlLaw<f64, 2>>::Terms> {
    let trace = run(
        &paper_arm(),
        law,
        |_t, s: &State<f64, 6>| JointSensors::<f64, 2, 2>::from_coordinates(&s.q, &s.qd),
        start(),
        LoopTiming {
            control_period_s: 1e-3,
            substeps: 1,
            method: Method::Rk4,
            steps: (seconds * 1000.0).round() as usize,
        },
    );
    assert!(
        trace.diverged_at.is_none(),
        "diverged at {:?}",
        trace.diverged_at
    );
    trace
}

/// Largest joint error (rad) and largest modal error (m) against q_des from time `from_s` on.
fn errors_from(
    trace: &Trace<f64, 6, 2, impl Copy>,
    q_des: &SVector<f64, 6>,
    from_s: f64,
) -> (f64, f64) {
    let mut joint: f64 = 0.0;
    let mut modal: f64 = 0.0;
    for (t, s) in trace.t.iter().zip(&trace.state) {
        if *t + 1e-9 < from_s {
            continue;
        }
        for k in 0..2 {
            joint = joint.max((s.q[k] - q_des[k]).abs());
        }
        for k in 2..6 {
            modal = modal.max((s.q[k] - q_des[k]).abs());
        }
    }
    (joint, modal)
}

fn peak_torque(trace: &Trace<f64, 6, 2, impl Copy>) -> f64 {
    trace
        .torque
        .iter()
        .map(|u| u.abs().max())
        .fold(0.0, f64::max)
}

#[test]
fn desired_deflection_is_the_static_deflection_of_eq_9() {
    let l = law(Vector2::new(deg(-45.0), 0.0), GravityCompensation::Constant);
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
    let arm = paper_arm();
    let g = flex_dyn::Plant::gravity_forces(&arm, q_des);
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
    let l = law(Vector2::new(deg(-45.0), 0.0), GravityCompensation::Constant);
    let trace = simulate(&l, 6.0);
    let q_des = *l.q_des();
    let (j2, m2) = errors_from(&trace, &q_des, 2.0);
    let (_, m4) = errors_from(&trace, &q_des, 4.0);
    let fin = trace.final_state.q - q_des;
    println!(
        "eq. 8: from 2 s max |θ − θ_des| = {:.4}°, max |δ − δ_des| = {m2:.3e} m; from 4 s {m4:.3e} m; final {:.2e}; peak |u| = {:.2} N m",
        j2.to_degrees(),
        fin.abs().max(),
        peak_torque(&trace)
    );
    assert!(j2 < deg(0.5), "joint error from 2 s: {}°", j2.to_degrees());
    assert!(m2 < 1e-2, "modal error from 2 s: {m2}");
    assert!(m4 < 1e-3, "modal error from 4 s: {m4}");
    // Steady state: the constant torques balance gravity at q_des.
    let u_end = trace.torque[trace.torque.len() - 1];
    assert!(
        (u_end - l.feedforward()).abs().max() < 1e-3,
        "u_end = {u_end}"
    );
}

#[test]
fn eq_30_regulates_too_with_a_lower_initial_torque_peak() {
    let theta_des = Vector2::new(deg(-45.0), 0.0);
    let constant = law(theta_des, GravityCompensation::Constant);
    let nonlinear = law(theta_des, GravityCompensation::Configuration);
    let a = simulate(&constant, 4.0);
    let b = simulate(&nonlinear, 4.0);
    let q_des = *constant.q_des();
    let (j2, m2) = errors_from(&b, &q_des, 2.0);
    let (j3, m3) = errors_from(&b, &q_des, 3.0);
    let (peak_a, peak_b) = (peak_torque(&a), peak_torque(&b));
    let (u0a, u0b) = (a.torque[0], b.torque[0]);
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
    let arm = paper_arm();
    // A point the statically deflected arm reaches with the elbow bent: start the guess on
    // the elbow-up branch (θ₂ > 0).
    let p_des = Vector2::new(0.55, -0.45);
    let guess = Vector2::new(deg(-80.0), deg(60.0));
    let sp = tip_set_point(&arm, p_des, guess, 1e-10).expect("converges");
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
    let other = tip_set_point(&arm, p_des, Vector2::new(deg(0.0), deg(-60.0)), 1e-10)
        .expect("other branch converges");
    assert!(other.theta_rad[1] < 0.0);
    assert!((arm.tip_position(&other.q) - p_des).norm() < 1e-6);

    // Out of reach: an error, never a bogus θ.
    match tip_set_point(&arm, Vector2::new(1.5, 0.0), guess, 1e-10) {
        Err(SetPointError::NotConverged { residual_m }) => assert!(residual_m > 0.1),
        Err(SetPointError::SingularJacobian { .. }) => {}
        other => panic!("out-of-reach target accepted: {other:?}"),
    }

    let l = law(sp.theta_rad, GravityCompensation::Constant);
    let trace = simulate(&l, 6.0);
    let tip_end = arm.tip_position(&trace.final_state.q);
    println!(
        "closed loop to eq. 31 set point: final tip error {:.2e} m",
        (tip_end - p_des).norm()
    );
    assert!((tip_end - p_des).norm() < 1e-4, "tip ended {tip_end}");
}

#[test]
fn bad_gains_are_rejected_with_the_field_named() {
    let e = DeLucaSiciliano::new(
        paper_arm(),
        Vector2::new(18.0, -1.0),
        Vector2::new(10.0, 2.0),
        Vector2::zeros(),
        GravityCompensation::Constant,
        TorqueLimits::unlimited(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "kp[1]: must be finite and > 0, got -1");
}
