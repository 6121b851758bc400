//! Feliu–Rattan–Brown nested loops (seed 001, last pages; our design, see
//! `crates/flex-ctrl/src/laws/feliu_nested_loops.rs`) against a single-loop joint PD of equal
//! closed-loop bandwidth, on a lightweight one-link flexible arm in the horizontal plane with
//! tanh-regularized Coulomb friction in the joint. Control at 1 kHz, the plant integrated in
//! fixed RK4 sub-steps chosen from the friction's stiffness.
//!
//! Every figure is printed (`cargo test --release --test feliu_friction -- --nocapture`) and
//! asserted.

mod common;

use flex_ctrl::laws::feliu_nested_loops::{
    ArmSensors, Bandwidth, FeliuNestedLoops, JointPd, NestedLoopDesign,
};
use flex_ctrl::ControlLaw;
use flex_dyn::friction::{Friction, JointFriction, WithFriction};
use flex_dyn::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm};
use flex_dyn::nalgebra::SVector;
use flex_dyn::{Method, Plant, State};
use flexarm::closed_loop::{run, LoopTiming, Trace};

type Arm = FlexibleLinkArm<f64, 1, 2, 3>;
type Plant3 = WithFriction<f64, Arm, 3>;

/// Control period: 1 kHz.
const H: f64 = 1e-3;
/// Run length (s) and the final window the steady error is measured over (s).
const RUN_S: f64 = 5.0;
const WINDOW_S: f64 = 0.5;
/// Tip set-point step (rad).
const STEP_RAD: f64 = 0.2;
/// Actuator limit; the "peak torque of the maneuver" the friction level is a fraction of.
const TORQUE_LIMIT_NM: f64 = 2.0;
/// Coulomb level: 20 % of the peak torque.
const COULOMB_NM: f64 = 0.2 * TORQUE_LIMIT_NM;
/// tanh velocity scale of the Coulomb term (rad/s): "holds" to within mrad/s.
const STRIBECK_SCALE_RAD_S: f64 = 1e-3;
/// RK4 sub-steps per control period (checked against the friction stiffness below).
const SUBSTEPS: usize = 8;

/// A lightweight arm: 1 m aluminium-strip-like link of 0.1 kg, EI = 6.5 N m², 0.1 kg payload
/// at the tip, rotor inertia 0.1 kg m², 1 % modal damping, horizontal plane (no gravity).
/// First clamped mode 12.56 rad/s (2.0 Hz), second 131 rad/s.
fn arm() -> Arm {
    Arm::new(FlexibleArmParams::feliu_light_arm()).expect("valid arm")
}

fn plant(coulomb_nm: f64) -> Plant3 {
    let joint = JointFriction {
        viscous_nms_per_rad: 0.0,
        coulomb_nm,
        velocity_scale_rad_s: STRIBECK_SCALE_RAD_S,
    };
    WithFriction::new(arm(), Friction::on(0, joint).expect("valid friction"))
}

fn rigid_inertia(a: &Arm) -> f64 {
    a.mass_matrix(&SVector::zeros())[(0, 0)]
}

/// Set-point filter of the nested loop: twice the outer bandwidth.
const SETPOINT_FILTER_RAD_S: f64 = 20.0;

/// The shared closed-loop pole pair both laws are designed to.
const BANDWIDTH: Bandwidth<f64> = Bandwidth {
    natural_freq_rad_s: 10.0,
    damping_ratio: 0.7,
};

fn nested(a: &Arm) -> FeliuNestedLoops<f64> {
    nested_with(a, TORQUE_LIMIT_NM, SETPOINT_FILTER_RAD_S)
}

/// The nested loop with `lim` as torque limit and `wr` as set-point filter frequency.
fn nested_with(a: &Arm, lim: f64, wr: f64) -> FeliuNestedLoops<f64> {
    FeliuNestedLoops::new(NestedLoopDesign {
        sample_period_s: H,
        motor_inertia_kg_m2: a.params().links[0].hub_inertia_kg_m2,
        inner_bandwidth_rad_s: 80.0,
        first_mode_rad_s: a.modes()[0].omega_rad_s[0],
        outer: BANDWIDTH,
        tip_rate_filter_s: 0.005,
        torque_limit_nm: lim,
        tip_setpoint_rad: STEP_RAD,
        setpoint_filter_rad_s: wr,
    })
    .expect("valid nested-loop design")
}

fn joint_pd(a: &Arm) -> JointPd<f64> {
    JointPd::with_bandwidth_of(&nested(a), rigid_inertia(a)).expect("valid PD design")
}

/// Encoder (motor angle and rate) and tip sensor (angle of the hub-to-tip chord).
fn measure(a: &Arm) -> impl Fn(f64, &State<f64, 3>) -> ArmSensors<f64> + '_ {
    move |_t, s| {
        let tip = a.tip_position(&s.q);
        ArmSensors {
            motor_angle_rad: s.q[0],
            motor_rate_rad_s: s.qd[0],
            tip_angle_rad: tip.y.atan2(tip.x),
        }
    }
}

fn timing() -> LoopTiming<f64> {
    LoopTiming {
        control_period_s: H,
        substeps: SUBSTEPS,
        method: Method::Rk4,
        steps: (RUN_S / H).round() as usize,
    }
}

fn simulate<L: ControlLaw<f64, 1, Sensors = ArmSensors<f64>> + Clone>(
    p: &Plant3,
    law: &L,
) -> Trace<f64, 3, 1, L::Terms> {
    let tr = run(
        p,
        law,
        measure(p.plant()),
        State::at_rest(SVector::zeros()),
        timing(),
    );
    assert!(tr.diverged_at.is_none(), "diverged at {:?}", tr.diverged_at);
    tr
}

fn tip_angles<Tm>(a: &Arm, tr: &Trace<f64, 3, 1, Tm>) -> Vec<f64> {
    tr.state
        .iter()
        .map(|s| {
            let p = a.tip_position(&s.q);
            p.y.atan2(p.x)
        })
        .collect()
}

fn window_start() -> usize {
    ((RUN_S - WINDOW_S) / H).round() as usize
}

/// max |θ_r − θ_t| over the final window.
fn steady_tip_error<Tm>(a: &Arm, tr: &Trace<f64, 3, 1, Tm>) -> f64 {
    tip_angles(a, tr)[window_start()..]
        .iter()
        .map(|y| (STEP_RAD - y).abs())
        .fold(0.0, f64::max)
}

fn peak_torque<Tm>(tr: &Trace<f64, 3, 1, Tm>) -> f64 {
    tr.torque.iter().map(|u| u[0].abs()).fold(0.0, f64::max)
}

/// First time the tip reaches 90 % of the step.
fn rise_time<Tm>(a: &Arm, tr: &Trace<f64, 3, 1, Tm>) -> f64 {
    let k = tip_angles(a, tr)
        .iter()
        .position(|y| *y >= 0.9 * STEP_RAD)
        .expect("tip reaches 90 % of the step");
    k as f64 * H
}

#[test]
fn substeps_resolve_the_friction_stiffness() {
    // Explicit RK4 is stable while h · (F_c / v_s) · (M⁻¹)₁₁ ≲ 2.78 (friction.rs); keep it
    // below 1 with (M⁻¹)₁₁ at the undeformed configuration (the only δ-dependence of M here
    // is through δ², a few percent at the deflections of these runs).
    let p = plant(COULOMB_NM);
    let minv = p
        .mass_matrix(&SVector::zeros())
        .try_inverse()
        .expect("M invertible");
    let slope = p.friction().joints()[0].peak_slope();
    let product = H / SUBSTEPS as f64 * slope * minv[(0, 0)];
    println!(
        "friction stiffness: F_c/v_s = {slope} N m s/rad, (M⁻¹)₁₁ = {:.3}, h_sub·slope·(M⁻¹)₁₁ = {product:.3}",
        minv[(0, 0)]
    );
    assert!(product <= 1.0, "too few sub-steps: {product}");
    // The second mode is resolved too: h_sub ω₂ well inside RK4's stability interval.
    let w2 = p.plant().modes()[0].omega_rad_s[1];
    assert!(H / SUBSTEPS as f64 * w2 < 0.1);
}

fn max_abs(xs: impl Iterator<Item = f64>) -> f64 {
    xs.map(f64::abs).fold(0.0, f64::max)
}

#[test]
fn peak_torque_of_the_maneuver_is_the_torque_limit() {
    // Friction is set at 20 % of "the peak torque of the maneuver", taken as the torque limit;
    // both laws reach it in the frictionless run, so the two definitions coincide here.
    let a = arm();
    let p = plant(0.0);
    let pk_n = peak_torque(&simulate(&p, &nested(&a)));
    let pk_pd = peak_torque(&simulate(&p, &joint_pd(&a)));
    println!("frictionless peak torque: nested {pk_n:.4} N m, joint PD {pk_pd:.4} N m, limit {TORQUE_LIMIT_NM} N m, F_c = {COULOMB_NM} N m");
    assert_eq!(pk_n, TORQUE_LIMIT_NM);
    assert_eq!(pk_pd, TORQUE_LIMIT_NM);
}

#[test]
fn with_friction_the_nested_loop_steady_tip_error_is_under_a_tenth_of_the_joint_pd() {
    let a = arm();
    let p = plant(COULOMB_NM);
    let tn = simulate(&p, &nested(&a));
    let tp = simulate(&p, &joint_pd(&a));
    let en = steady_tip_error(&a, &tn);
    let ep = steady_tip_error(&a, &tp);
    // The PD stalls where its torque no longer breaks the friction away: |e| ≲ F_c / K_p.
    let deadband = COULOMB_NM / joint_pd(&a).gains().0;
    println!(
        "F_c = {COULOMB_NM} N m, step {STEP_RAD} rad: steady tip error over the last {WINDOW_S} s: nested {en:.3e} rad, joint PD {ep:.3e} rad (F_c/K_p = {deadband:.3e}), ratio {:.3e}",
        en / ep
    );
    assert!(en < 0.1 * ep, "nested {en} vs PD {ep}");
    assert!(
        ep <= deadband * 1.05,
        "PD error {ep} beyond its friction dead band {deadband}"
    );
    // Absolute figures, so a regression in either law shows.
    assert!(en < 1e-4, "nested steady tip error {en}");
    assert!(ep > 1e-3, "PD steady tip error {ep}");
}

#[test]
fn inner_loop_makes_the_motor_follow_its_command_despite_friction() {
    let a = arm();
    let tn = simulate(&plant(COULOMB_NM), &nested(&a));
    let window = max_abs(tn.terms[window_start()..].iter().map(|t| t.motor_error_rad));
    let after_1s = max_abs(tn.terms[1000..].iter().map(|t| t.motor_error_rad));
    let whole = max_abs(tn.terms.iter().map(|t| t.motor_error_rad));
    let tf = tn.terms.last().expect("non-empty trace");
    let free = simulate(&plant(0.0), &nested(&a));
    let whole_free = max_abs(free.terms.iter().map(|t| t.motor_error_rad));
    println!(
        "inner loop |θ_c − θ_m| with friction: max {whole:.3e} rad (whole run), {after_1s:.3e} rad (t ≥ 1 s), {window:.3e} rad (last {WINDOW_S} s); without friction max {whole_free:.3e} rad; final integral {:.4} N m vs F_c {COULOMB_NM} N m",
        tf.integral_nm
    );
    // During the saturated slew no servo follows exactly: the error stays under 10 % of the
    // step, and friction makes it 1.29× the frictionless one (measured), not more than 1.5×.
    assert!(
        whole < 0.1 * STEP_RAD,
        "motor error {whole} during the maneuver"
    );
    assert!(
        whole < 1.5 * whole_free,
        "motor error {whole} vs {whole_free} without friction"
    );
    assert!(after_1s < 1e-3, "motor error {after_1s} after 1 s");
    assert!(window < 2e-4, "motor error {window} at the end");
}

#[test]
fn without_friction_both_laws_reach_the_set_point_at_equal_bandwidth() {
    let a = arm();
    let p = plant(0.0);
    let tn = simulate(&p, &nested(&a));
    let tp = simulate(&p, &joint_pd(&a));
    let (en, ep) = (steady_tip_error(&a, &tn), steady_tip_error(&a, &tp));
    println!(
        "no friction: steady tip error nested {en:.3e} rad, joint PD {ep:.3e} rad; 90 % rise nested {:.3} s, PD {:.3} s",
        rise_time(&a, &tn),
        rise_time(&a, &tp)
    );
    assert!(en < 1e-6 && ep < 1e-6, "nested {en}, PD {ep}");

    // Equal bandwidth checked on the linear loops: no torque limit, the nested loop's
    // set-point filter at its fastest (0.2 / h), so both see the raw step.
    let unlimited = nested_with(&a, 1e6, 0.2 / H);
    let pd = JointPd::with_bandwidth_of(&unlimited, rigid_inertia(&a)).expect("valid PD");
    let (rn, rp) = (
        rise_time(&a, &simulate(&p, &unlimited)),
        rise_time(&a, &simulate(&p, &pd)),
    );
    println!("linear loops: 90 % rise nested {rn:.3} s, joint PD {rp:.3} s");
    common::assert_close("90 % rise time", rn, rp, 0.1, 0.0);
}

#[test]
fn the_same_run_twice_is_bit_identical() {
    let a = arm();
    let p = plant(COULOMB_NM);
    let (n, pd) = (nested(&a), joint_pd(&a));
    assert!(simulate(&p, &n) == simulate(&p, &n));
    assert!(simulate(&p, &pd) == simulate(&p, &pd));
}

#[test]
fn bad_designs_are_rejected_naming_the_field() {
    let a = arm();
    let good = *nested(&a).design();
    let mut d = good;
    d.inner_bandwidth_rad_s = 20.0; // below 3 ω₀
    let e = FeliuNestedLoops::new(d).expect_err("slow inner loop");
    assert_eq!(e.field, "inner_bandwidth_rad_s");
    let mut d = good;
    d.inner_bandwidth_rad_s = 500.0; // ω_i h > 0.2
    assert_eq!(
        FeliuNestedLoops::new(d).expect_err("too fast").field,
        "inner_bandwidth_rad_s"
    );
    let mut d = good;
    d.torque_limit_nm = -1.0;
    assert_eq!(
        FeliuNestedLoops::new(d).expect_err("limit").field,
        "torque_limit_nm"
    );
    let mut d = good;
    d.outer.damping_ratio = f64::NAN;
    assert_eq!(
        FeliuNestedLoops::new(d).expect_err("ratio").field,
        "damping_ratio"
    );
}

#[test]
fn without_the_setpoint_filter_the_saturated_nested_loop_does_not_settle() {
    // Why the law filters its set point: with the filter at its fastest (0.2 / h) the raw step
    // saturates the high-gain inner loop and the tip ends in a large limit cycle.
    let a = arm();
    let tr = simulate(&plant(0.0), &nested_with(&a, TORQUE_LIMIT_NM, 0.2 / H));
    let e = steady_tip_error(&a, &tr);
    println!("no set-point filter, |τ| ≤ {TORQUE_LIMIT_NM} N m, no friction: tip error over the last {WINDOW_S} s {e:.3} rad");
    assert!(e > 0.5 * STEP_RAD, "settled to {e}");
}

#[test]
fn tip_rate_filter_settles_to_exact_zero_at_rest_not_a_subnormal() {
    // With the tip held still the rate filter decays geometrically; without the flush it got
    // stuck on a subnormal (2.5e-321 in f64), which slows every later update on x86. After a
    // step and 10⁵ samples at rest it must be exactly zero.
    let a = arm();
    let law = nested(&a);
    let mut state = law.initial_state();
    let moved = ArmSensors {
        motor_angle_rad: 0.0,
        motor_rate_rad_s: 0.0,
        tip_angle_rad: 0.0,
    };
    let at_rest = ArmSensors {
        tip_angle_rad: 1e-3,
        ..moved
    };
    law.update(&mut state, 0.0, &moved);
    for k in 1..100_000 {
        law.update(&mut state, k as f64 * H, &at_rest);
    }
    assert_eq!(state.tip_rate_rad_s, 0.0, "{:e}", state.tip_rate_rad_s);
}
