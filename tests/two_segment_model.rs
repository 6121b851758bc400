//! The two-segment flexible arm of De Luca–Lanari–Ulivi (seed 002 §3.1, eq. 19–20): structural
//! properties of the model, agreement with the paper's closed form, energy balance, f32/f64
//! agreement and parameter validation.

mod common;

use common::{
    assert_close, check_coriolis, check_energy_conserved, check_energy_dissipated, check_mass_spd,
    check_potential_gradients, Sampler,
};
use flex_dyn::models::two_segment::{TwoSegmentArm, TwoSegmentParams};
use flex_dyn::nalgebra::{SVector, Vector1, Vector2};
use flex_dyn::{integrate, Method, Plant, State};

const STATE_SCALE: [f64; 2] = [3.0, 1.2];
const RATE_SCALE: [f64; 2] = [4.0, 6.0];

fn vertical_arm() -> TwoSegmentArm<f64> {
    TwoSegmentArm::new(TwoSegmentParams {
        gravity_m_s2: 9.81,
        ..TwoSegmentParams::paper()
    })
    .expect("valid parameters")
}

#[test]
fn structure_at_random_states() {
    let arms = [TwoSegmentArm::<f64>::paper(), vertical_arm()];
    let mut rng = Sampler::new(0x2_5E6);
    for arm in &arms {
        for _ in 0..25 {
            let q = rng.vector(&STATE_SCALE);
            let qd = rng.vector(&RATE_SCALE);
            check_mass_spd(arm, &q);
            check_coriolis(arm, &q, &qd);
            check_potential_gradients(arm, &q);
        }
    }
}

#[test]
fn matches_paper_eq19_by_hand() {
    // m = 0.2 kg, ℓ = 1 m: a = 5mℓ²/24, b = mℓ²/24, c = mℓ²/16 (seed 002 after eq. 19).
    let arm = TwoSegmentArm::<f64>::paper();
    let (a, b, c) = (5.0 * 0.2 / 24.0, 0.2 / 24.0, 0.2 / 16.0);
    let (ca, cb, cc) = arm.inertia_coefficients();
    assert_close("a", ca, a, 1e-15, 0.0);
    assert_close("b", cb, b, 1e-15, 0.0);
    assert_close("c", cc, c, 1e-15, 0.0);

    let (th, de, th_d, de_d) = (0.7, -0.4, 1.3, -2.1);
    let q = Vector2::new(th, de);
    let qd = Vector2::new(th_d, de_d);
    let m = arm.mass_matrix(&q);
    let cos_d = (-0.4f64).cos();
    let sin_d = (-0.4f64).sin();
    assert_close("b11", m[(0, 0)], a + 2.0 * c * cos_d, 1e-14, 0.0);
    assert_close("b12", m[(0, 1)], b + c * cos_d, 1e-14, 0.0);
    assert_close("b21", m[(1, 0)], b + c * cos_d, 1e-14, 0.0);
    assert_close("b22", m[(1, 1)], b, 1e-14, 0.0);
    // Numerical values at this state (hand-computed with cos(−0.4) = 0.921061, sin(−0.4) =
    // −0.389418): b11 = 0.0646932, b12 = 0.0198466.
    assert_close("b11 value", m[(0, 0)], 0.064693, 1e-5, 0.0);
    assert_close("b12 value", m[(0, 1)], 0.019847, 1e-4, 0.0);

    let n = arm.velocity_forces(&q, &qd);
    let n1 = -c * (de_d * de_d + 2.0 * th_d * de_d) * sin_d;
    let n2 = c * th_d * th_d * sin_d;
    assert_close("n1", n[0], n1, 1e-14, 0.0);
    assert_close("n2", n[1], n2, 1e-14, 0.0);
    // n1 = −0.0125·(4.41 − 5.46)·(−0.389418) = −0.00511111, n2 = 0.0125·1.69·(−0.389418).
    assert_close("n1 value", n[0], -0.005111, 1e-3, 0.0);
    assert_close("n2 value", n[1], -0.008226, 1e-3, 0.0);

    // The full left-hand side of eq. 19 with d₁ = d₂ = 0.01, k = 5, and B = (1, 0)ᵀ.
    let (mass, bias) = arm.mass_and_bias(&q, &qd);
    assert_eq!(mass, m);
    assert_close("row 1 bias", bias[0], n1 + 0.01 * th_d, 1e-14, 0.0);
    assert_close(
        "row 2 bias",
        bias[1],
        n2 + 5.0 * de + 0.01 * de_d,
        1e-14,
        0.0,
    );
    let input = arm.input_map(&q);
    assert_eq!((input[(0, 0)], input[(1, 0)]), (1.0, 0.0));
    assert_eq!(arm.gravity_forces(&q), Vector2::zeros());
}

#[test]
fn output_is_eq20_and_exact_tip_angle() {
    let arm = TwoSegmentArm::<f64>::paper();
    let mut rng = Sampler::new(20);
    for _ in 0..20 {
        let q = rng.vector(&[3.0, 2.5]);
        let qd = rng.vector(&RATE_SCALE);
        assert_close("y", arm.output(&q), q[0] + 0.5 * q[1], 1e-15, 1e-15);
        assert_close("ẏ", arm.output_rate(&qd), qd[0] + 0.5 * qd[1], 1e-15, 1e-15);
        // Two equal segments: the tip angle from the base is θ + δ/2 exactly, radius ℓ cos(δ/2).
        let tip = arm.tip_position(&q);
        let (dx, dy) = ((q[0] + 0.5 * q[1]).cos(), (q[0] + 0.5 * q[1]).sin());
        let radius = (0.5 * q[1]).cos();
        assert_close("tip x", tip[0], radius * dx, 1e-12, 1e-12);
        assert_close("tip y", tip[1], radius * dy, 1e-12, 1e-12);
    }
}

/// RK4, 10 s, no damping and no input: energy conserved to 1e-6 relative.
///
/// RK4 itself dissipates a fraction `(hω)⁶/72` of an oscillation's energy per step. For the
/// paper's 8.3 Hz flexible mode (ω = 52.4 rad/s) at h = 1 ms that is 2.8e-10 per step, 2.8e-6
/// over 10 000 steps when all the energy is in that mode, so 1e-6 at 1 kHz is out of reach for
/// the paper arm whatever the model (measured 1.0e-6 to 7.1e-6 at random states; see
/// `rk4_dissipation_of_the_flexible_mode`). The 1 kHz / 1e-6 check therefore runs on the same
/// arm with a softer spring (k = 1 N·m/rad, ω = 23.4 rad/s); the paper arm is checked at 1 kHz
/// to 1e-5 and at 2 kHz (h = 0.5 ms, 20 000 steps, still 10 s) to 1e-6.
#[test]
fn energy_conserved_without_damping() {
    let undamped = TwoSegmentParams::paper().undamped();
    let soft = TwoSegmentArm::new(TwoSegmentParams {
        stiffness_nm_per_rad: 1.0,
        ..undamped
    })
    .expect("valid parameters");
    let soft_vertical = TwoSegmentArm::new(TwoSegmentParams {
        stiffness_nm_per_rad: 1.0,
        gravity_m_s2: 9.81,
        ..undamped
    })
    .expect("valid parameters");
    let paper = TwoSegmentArm::new(undamped).expect("valid");
    let vertical = TwoSegmentArm::new(TwoSegmentParams {
        gravity_m_s2: 9.81,
        ..undamped
    })
    .expect("valid");
    let mut rng = Sampler::new(41);
    for _ in 0..3 {
        let start = State::new(rng.vector(&STATE_SCALE), rng.vector(&RATE_SCALE));
        check_energy_conserved(&soft, start, 1e-3, 10_000, 1e-6);
        check_energy_conserved(&soft_vertical, start, 1e-3, 10_000, 1e-6);
        check_energy_conserved(&paper, start, 1e-3, 10_000, 1e-5);
        check_energy_conserved(&paper, start, 5e-4, 20_000, 1e-6);
        check_energy_conserved(&vertical, start, 5e-4, 20_000, 1e-6);
    }
}

/// At the paper's parameters the measured 10 s energy loss of a purely flexible oscillation
/// equals RK4's own numerical damping `(hω)⁶/72` per step (to 15 %), showing that what drift
/// remains is the integrator, not the model.
#[test]
fn rk4_dissipation_of_the_flexible_mode() {
    let arm = TwoSegmentArm::new(TwoSegmentParams::paper().undamped()).expect("valid");
    let (a, b, c) = arm.inertia_coefficients();
    let (b11, b12, b22): (f64, f64, f64) = (a + 2.0 * c, b + c, b);
    let omega: f64 = (5.0 * b11 / (b11 * b22 - b12 * b12)).sqrt();
    assert_close("ω of the flexible mode", omega, 52.37, 1e-3, 0.0);
    // Small deflection, zero momentum: θ̇ = −(b12/b11) δ̇ keeps the rigid-body motion at rest.
    let de_d = 0.05;
    let start = State::new(
        Vector2::new(0.0, 0.0),
        Vector2::new(-b12 / b11 * de_d, de_d),
    );
    let e = common::energy_history(&arm, start, 1e-3, 10_000, 1);
    let loss = (e[0] - e[10_000]) / e[0];
    let predicted = 1.0 - (1.0 - (1e-3 * omega).powi(6) / 72.0).powi(10_000);
    assert_close("RK4 energy loss over 10 s", loss, predicted, 0.15, 0.0);
}

#[test]
fn energy_dissipated_with_damping() {
    let arms = [TwoSegmentArm::<f64>::paper(), vertical_arm()];
    let mut rng = Sampler::new(42);
    for arm in &arms {
        for _ in 0..3 {
            let start = State::new(rng.vector(&STATE_SCALE), rng.vector(&RATE_SCALE));
            check_energy_dissipated(arm, start, 1e-3, 10_000, 1e-12);
        }
    }
}

fn run<T: flex_dyn::nalgebra::RealField + Copy>(
    arm: &TwoSegmentArm<T>,
    start: State<T, 2>,
    u: T,
) -> Vec<State<T, 2>> {
    let mut s = start;
    let mut out = vec![s];
    for _ in 0..1000 {
        s = integrate(
            arm,
            Method::Rk4,
            &s,
            &Vector1::new(u),
            flex_dyn::nalgebra::convert(1e-3),
            1,
        )
        .expect("regular");
        out.push(s);
    }
    out
}

#[test]
fn f32_and_f64_agree_over_one_second() {
    let arm64 = TwoSegmentArm::<f64>::paper();
    let arm32 = TwoSegmentArm::<f32>::paper();
    let q0 = Vector2::new(0.2, -0.3);
    let qd0 = Vector2::new(1.0, 2.0);
    let r64 = run(&arm64, State::new(q0, qd0), 0.05);
    let r32 = run(
        &arm32,
        State::new(q0.cast::<f32>(), qd0.cast::<f32>()),
        0.05f32,
    );
    let mut worst = 0.0f64;
    for (s64, s32) in r64.iter().zip(&r32) {
        for i in 0..2 {
            let scale_q = r64.iter().map(|s| s.q[i].abs()).fold(0.0, f64::max);
            let scale_v = r64.iter().map(|s| s.qd[i].abs()).fold(0.0, f64::max);
            assert_close("q f32 vs f64", s32.q[i] as f64, s64.q[i], 1e-4, scale_q);
            assert_close("q̇ f32 vs f64", s32.qd[i] as f64, s64.qd[i], 1e-4, scale_v);
            worst = worst.max((s32.q[i] as f64 - s64.q[i]).abs() / scale_q);
        }
    }
    assert!(
        worst > 0.0,
        "f32 run identical to f64: the comparison tested nothing"
    );
    let y32 = arm32.output(&r32[1000].q) as f64;
    assert_close("y(1 s)", y32, arm64.output(&r64[1000].q), 1e-4, 1e-3);
}

fn with(f: impl FnOnce(&mut TwoSegmentParams<f64>)) -> TwoSegmentParams<f64> {
    let mut p = TwoSegmentParams::paper();
    f(&mut p);
    p
}

fn rejected(p: TwoSegmentParams<f64>, field: &str, message: &str) {
    match TwoSegmentArm::new(p) {
        Ok(_) => panic!("{field}: accepted {p:?}"),
        Err(err) => {
            assert_eq!(err.field, field);
            assert_eq!(err.index, None);
            assert_eq!(err.to_string(), message);
        }
    }
}

#[test]
fn rejects_zero_mass() {
    rejected(
        with(|p| p.mass_kg = 0.0),
        "mass_kg",
        "mass_kg: must be > 0, got 0",
    );
}

#[test]
fn rejects_negative_length() {
    rejected(
        with(|p| p.length_m = -0.5),
        "length_m",
        "length_m: must be > 0, got -0.5",
    );
}

#[test]
fn rejects_zero_stiffness() {
    rejected(
        with(|p| p.stiffness_nm_per_rad = 0.0),
        "stiffness_nm_per_rad",
        "stiffness_nm_per_rad: must be > 0, got 0",
    );
}

#[test]
fn rejects_negative_joint_damping() {
    rejected(
        with(|p| p.joint_damping_nms_per_rad = -0.01),
        "joint_damping_nms_per_rad",
        "joint_damping_nms_per_rad: must be >= 0, got -0.01",
    );
}

#[test]
fn rejects_negative_spring_damping() {
    rejected(
        with(|p| p.spring_damping_nms_per_rad = -1.0),
        "spring_damping_nms_per_rad",
        "spring_damping_nms_per_rad: must be >= 0, got -1",
    );
}

#[test]
fn rejects_negative_gravity() {
    rejected(
        with(|p| p.gravity_m_s2 = -9.81),
        "gravity_m_s2",
        "gravity_m_s2: must be >= 0, got -9.81",
    );
}

#[test]
fn rejects_nan_and_infinity() {
    rejected(
        with(|p| p.mass_kg = f64::NAN),
        "mass_kg",
        "mass_kg: must be finite, got NaN",
    );
    rejected(
        with(|p| p.length_m = f64::INFINITY),
        "length_m",
        "length_m: must be finite, got inf",
    );
    rejected(
        with(|p| p.spring_damping_nms_per_rad = f64::NEG_INFINITY),
        "spring_damping_nms_per_rad",
        "spring_damping_nms_per_rad: must be finite, got -inf",
    );
}

#[test]
fn accepts_zero_damping_and_paper_is_valid() {
    let arm = TwoSegmentArm::new(TwoSegmentParams::paper()).expect("eq. 41 values are valid");
    assert_eq!(arm, TwoSegmentArm::paper());
    let undamped =
        TwoSegmentArm::new(TwoSegmentParams::paper().undamped()).expect("zero damping is valid");
    let qd = SVector::<f64, 2>::new(1.0, -1.0);
    assert_eq!(
        undamped.dissipative_forces(&Vector2::zeros(), &qd),
        Vector2::zeros()
    );
    assert_eq!(
        arm.dissipative_forces(&Vector2::zeros(), &qd),
        Vector2::new(0.01, -0.01)
    );
}
