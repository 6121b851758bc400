//! De Luca–Lanari–Ulivi (seed 002) §4: end-effector tracking of the quintic (eq. 42) and cubic
//! 0 → 90° in 1 s motions by the regulators of `flex_ctrl::laws::output_regulation`, closed
//! loop at 1 kHz with one RK4 plant step per period, arm of eq. 41, from rest.
//!
//! The closed-loop experiments are the shipped scenarios `deluca_lanari_ulivi_*`; the 10 kHz
//! runs, the first-order δ_d, the −9° start and the regulators from the inversion's start are
//! those scenarios with the field changed. The configuration-time maths are checked on the
//! model and the laws directly.
//!
//! Run with `--nocapture` to see every figure next to the paper's.

mod common;
#[path = "common/shipped.rs"]
mod shipped;

use common::assert_close;
use flex_ctrl::laws::output_regulation::{
    place_poles, ArmSensors, LinearRegulator, Poles, ReferenceDeformation, RegulatorModel,
};
use flex_ctrl::trajectory::{Polynomial, Trajectory};
use flex_ctrl::TorqueLimits;
use flex_dyn::models::two_segment::TwoSegmentArm;
use flex_dyn::nalgebra::{SMatrix, SVector, Vector1, Vector2};
use flex_dyn::State;
use flexarm::scenario::{ControllerSpec, DeformationOrder, InitialState, RegulatorSpec};
use flexarm::{Scenario, SimResult};
use std::f64::consts::FRAC_PI_2;

const DEG: f64 = 180.0 / std::f64::consts::PI;

const LINEAR: &str = "deluca_lanari_ulivi_linear";
const DIRECT: &str = "deluca_lanari_ulivi_direct";
const INDIRECT_QUINTIC: &str = "deluca_lanari_ulivi_indirect_quintic";
const INDIRECT_CUBIC: &str = "deluca_lanari_ulivi_indirect_cubic";
const MIXED: &str = "deluca_lanari_ulivi_mixed";
const MIXED_9DEG: &str = "deluca_lanari_ulivi_mixed_9deg";
const INVERSION: &str = "deluca_lanari_ulivi_inversion";

fn arm() -> TwoSegmentArm<f64> {
    TwoSegmentArm::paper()
}

fn quintic() -> Polynomial<f64, 1> {
    Polynomial::quintic_rest_to_rest(0.0, 1.0, Vector1::new(0.0), Vector1::new(FRAC_PI_2))
        .expect("valid quintic")
}

fn cubic() -> Polynomial<f64, 1> {
    Polynomial::cubic_rest_to_rest(0.0, 1.0, Vector1::new(0.0), Vector1::new(FRAC_PI_2))
        .expect("valid cubic")
}

/// Largest |y − y_d| (deg) over the samples with t in [t0, t1] (the recorded output is
/// y = θ + δ/2, the error y_d − y).
fn max_output_error_deg(r: &SimResult, t0: f64, t1: f64) -> f64 {
    shipped::window(r, t0, t1)
        .map(|i| r.error.row(i)[0].abs() * DEG)
        .fold(0.0, f64::max)
}

/// Largest |δ| (deg) over the samples with t in [t0, t1].
fn max_deflection_deg(r: &SimResult, t0: f64, t1: f64) -> f64 {
    let delta: Vec<f64> = shipped::coordinate(r, "delta").collect();
    shipped::window(r, t0, t1)
        .map(|i| delta[i].abs() * DEG)
        .fold(0.0, f64::max)
}

fn regulator_spec_mut(s: &mut Scenario) -> &mut RegulatorSpec {
    match &mut s.controller.law {
        ControllerSpec::LinearRegulator(r)
        | ControllerSpec::DirectRegulator(r)
        | ControllerSpec::IndirectRegulator(r)
        | ControllerSpec::MixedRegulator(r) => r,
        other => panic!("not a regulator: {}", other.kind()),
    }
}

fn model() -> RegulatorModel<f64> {
    RegulatorModel::from_arm(&arm()).expect("horizontal arm")
}

/// Closed-loop eigenvalues' characteristic polynomial of a 4×4 matrix, by Faddeev–LeVerrier:
/// `[c₀, c₁, c₂, c₃]` of `s⁴ + c₃s³ + c₂s² + c₁s + c₀`.
fn charpoly(m: &SMatrix<f64, 4, 4>) -> [f64; 4] {
    let id = SMatrix::<f64, 4, 4>::identity();
    let mut mk = SMatrix::<f64, 4, 4>::zeros();
    let mut c = [0.0; 5];
    c[4] = 1.0;
    for k in 1..=4 {
        mk = m * mk + id * c[5 - k];
        c[4 - k] = -(m * mk).trace() / k as f64;
    }
    [c[0], c[1], c[2], c[3]]
}

fn assert_poly(what: &str, got: [f64; 4], want: [f64; 4]) {
    for i in 0..4 {
        assert_close(&format!("{what} c{i}"), got[i], want[i], 1e-8, 1e-6);
    }
}

// ---------------------------------------------------------------- configuration-time maths

#[test]
fn reference_deformation_solves_eq27_and_eq28_p4_has_a_sign_slip() {
    let m = model();
    let (a, b, c) = m.inertia_coefficients();
    let _ = a;
    let (k, d2) = (5.0, 0.01);
    let p = ReferenceDeformation::first_order(&m).coefficients();
    let closed = [
        0.0,
        0.0,
        -(b + c) / k,
        d2 * (b + c) / (k * k),
        (b + c) * ((b - c) * k - 2.0 * d2 * d2) / (2.0 * k.powi(3)),
        d2 * (b + c) * ((c - b) * k + d2 * d2) / k.powi(4),
    ];
    for i in 0..6 {
        assert_close(&format!("p{i}"), p[i], closed[i], 1e-12, 1e-15);
    }
    // The paper's printed p₄ is the negative of the solution.
    let printed_p4 = (b + c) * ((c - b) * k + 2.0 * d2 * d2) / (2.0 * k.powi(3));
    assert_close("printed p4 = −p4", printed_p4, -p[4], 1e-12, 1e-15);
    // The coefficients make the linearized regulator equation eq. 27 vanish identically
    // along the quintic (y⁽⁶⁾ ≡ 0): check at several instants.
    let dref = ReferenceDeformation::first_order(&m);
    let q = quintic();
    for i in 0..=10 {
        let t = i as f64 * 0.1;
        let r = dref.reference(&q.sample(t));
        let eq27 = (b + c) * r.output_accel_rad_s2
            + 0.5 * (b - c) * r.deflection_accel_rad_s2
            + k * r.deflection_rad
            + d2 * r.deflection_rate_rad_s;
        assert!(eq27.abs() < 1e-14, "eq. 27 residual {eq27} at t = {t}");
    }
    println!("p = {p:?} (paper's printed p4 = {printed_p4:e})");
}

#[test]
fn linear_regulator_pi_delta_row_equals_eq28() {
    let law = LinearRegulator::new(
        &arm(),
        quintic(),
        &Poles::de_luca_lanari_ulivi(),
        TorqueLimits::unlimited(),
    )
    .expect("valid");
    let p = law.deformation().coefficients();
    let pi = law.pi();
    for j in 0..6 {
        assert_close(&format!("Π[δ, {j}]"), pi[(1, j)], p[j], 1e-9, 1e-8);
        // θ_d = y_d − δ_d/2 row.
        let want = if j == 0 { 1.0 } else { 0.0 } - 0.5 * p[j];
        assert_close(&format!("Π[θ, {j}]"), pi[(0, j)], want, 1e-9, 1e-8);
    }
    // Eq. 7a residual: ΠS − AΠ − BΓ = 0.
    let (a, b) = model().linearized();
    let mut s = SMatrix::<f64, 6, 6>::zeros();
    for i in 0..5 {
        s[(i, i + 1)] = 1.0;
    }
    let res = pi * s - a * pi - b * law.gamma();
    assert!(res.abs().max() < 1e-9, "eq. 7a residual {res}");
}

#[test]
fn pole_placement_gives_the_requested_characteristic_polynomial() {
    let m = model();
    let poles = Poles::de_luca_lanari_ulivi();
    let want = poles.characteristic_polynomial();
    // 1300 · 1525, 40 · 1525 + 60 · 1300, 1300 + 1525 + 40 · 60, 100.
    assert_eq!(want, [1_982_500.0, 139_000.0, 5225.0, 100.0]);
    let (a, b) = m.linearized();
    let f = place_poles(&a, &b, &poles).expect("controllable");
    assert_poly("A + BF", charpoly(&(a + b * f)), want);
    let (at, bt) = m.linearized_inverted();
    let ft = place_poles(&at, &bt, &poles).expect("controllable");
    assert_poly("Ã + B̃F̃", charpoly(&(at + bt * ft)), want);
    // Consistency of the two designs: the indirect law linearized at x = 0 is
    // u = α_lin x + β(0) F̃ T x, and it must equal the direct F (single-input gains are unique).
    let (ca, cb, cc) = m.inertia_coefficients();
    let alpha_lin = SMatrix::<f64, 1, 4>::new(
        0.0,
        (ca - 2.0 * cb) * 5.0 / (cb - cc),
        0.01,
        (ca - 2.0 * cb) * 0.01 / (cb - cc),
    );
    let t = RegulatorModel::<f64>::output_coordinate_map();
    let f_from_indirect = alpha_lin + ft * t * m.beta(0.0);
    for i in 0..4 {
        assert_close(&format!("F[{i}]"), f_from_indirect[i], f[i], 1e-7, 1e-9);
    }
    // The open-loop inverted system is unstable (eq. 35): positive δ stiffness term.
    assert!(at[(3, 2)] > 0.0);
    println!("F (direct, on x) = {f}F̃ (indirect, on x̃) = {ft}");
}

#[test]
fn indirect_law_inverts_the_model_exactly() {
    // With v = ÿ_d + F̃(...), the plant's own ÿ under u = α + βv equals v (eq. 35, first row).
    let a = arm();
    let m = model();
    use flex_dyn::Plant;
    let q = Vector2::new(0.3, 0.1);
    let qd = Vector2::new(1.5, -2.0);
    let s = ArmSensors::from_state(&State::new(q, qd));
    let v = 3.7;
    let u = m.alpha(&s) + m.beta(q.y) * v;
    let (mass, bias) = a.mass_and_bias(&q, &qd);
    let qdd = mass.try_inverse().expect("SPD") * (SVector::<f64, 2>::new(u, 0.0) - bias);
    assert_close("ÿ = v", qdd.x + 0.5 * qdd.y, v, 1e-12, 1e-12);
}

// ---------------------------------------------------------------- closed-loop figures

#[test]
fn indirect_regulator_quintic_and_cubic() {
    let tq = shipped::run(&shipped::scenario(INDIRECT_QUINTIC));
    let tc = shipped::run(&shipped::scenario(INDIRECT_CUBIC));
    assert!(!tq.diverged && !tc.diverged);
    let eq = max_output_error_deg(&tq, 0.0, 1.0);
    let ec = max_output_error_deg(&tc, 0.0, 1.0);
    let dq = max_deflection_deg(&tq, 0.0, 1.5);
    let dc = max_deflection_deg(&tc, 0.0, 1.5);
    let late = max_output_error_deg(&tq, 0.2, 1.0);
    println!("indirect quintic: max |e| = {eq:.4}° (paper ≈ 0.15°), after 0.2 s {late:.5}°, max |δ| = {dq:.3}° (paper ≈ 2.5°)");
    println!("indirect cubic:   max |e| = {ec:.4}° = {:.2}× quintic (paper ≈ 6×), max |δ| = {dc:.3}° ({:.2}× quintic, paper ≈ 2×)", ec / eq, dc / dq);
    assert!((0.05..=0.3).contains(&eq), "quintic error {eq}°");
    assert!(ec >= 3.0 * eq, "cubic {ec}° vs quintic {eq}°");
    assert!((1.5..=3.0).contains(&dq), "quintic max deflection {dq}°");
}

#[test]
fn direct_mixed_and_linear_regulators_track_the_quintic() {
    let runs = [
        ("indirect", INDIRECT_QUINTIC),
        ("direct", DIRECT),
        ("mixed", MIXED),
        ("linear", LINEAR),
    ]
    .map(|(name, scenario)| (name, shipped::run(&shipped::scenario(scenario))));
    let mut figures = Vec::new();
    for (name, tr) in &runs {
        assert!(!tr.diverged, "{name} diverged");
        let e = max_output_error_deg(tr, 0.0, 1.0);
        let late = max_output_error_deg(tr, 0.2, 1.0);
        let after = max_output_error_deg(tr, 1.3, 1.5);
        let d = max_deflection_deg(tr, 0.0, 1.5);
        println!("{name:9} quintic: max |e| [0,1] = {e:.4}°, [0.2,1] = {late:.5}°, [1.3,1.5] = {after:.5}°, max |δ| = {d:.3}°");
        figures.push((e, late, d));
    }
    for ((name, _), (e, late, d)) in runs.iter().zip(&figures) {
        assert!(*e <= 0.3, "{name}: max error {e}°");
        assert!(
            *late <= 0.05,
            "{name}: error after the start transient {late}°"
        );
        assert!((1.5..=3.0).contains(d), "{name}: max deflection {d}°");
    }
}

#[test]
fn third_order_expansion_has_34_nonzero_cubic_terms_and_reduces_the_eq25_residual() {
    use flex_ctrl::laws::output_regulation::{CUBIC_MONOMIALS, CUBIC_TERMS};
    let m = model();
    let third = ReferenceDeformation::third_order(&m);
    let first = ReferenceDeformation::first_order(&m);
    assert_eq!(CUBIC_TERMS, 56);
    let coeffs = third.cubic_coefficients();
    let scale = coeffs.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let nonzero: Vec<_> = CUBIC_MONOMIALS
        .iter()
        .zip(coeffs.iter())
        .filter(|(_, c)| c.abs() > 1e-30 * scale.max(1e-300))
        .collect();
    // Paper (§3.2): "Out of the 56 cubic coefficients, only 34 are non zero", all p_0jk and
    // p_111 vanish.
    println!("nonzero cubic terms: {}", nonzero.len());
    for ((i, j, k), c) in &nonzero {
        assert!(*i != 0, "p_0{j}{k} = {c} should vanish");
        assert!(
            !(*i == 1 && *j == 1 && *k == 1),
            "p_111 = {c} should vanish"
        );
    }
    assert_eq!(nonzero.len(), 34);
    // The full nonlinear regulator equation eq. 25 along the quintic and the cubic.
    for (name, traj) in [("quintic", quintic()), ("cubic", cubic())] {
        let worst = |d: &ReferenceDeformation<f64>| {
            (0..=1000)
                .map(|i| {
                    let t = i as f64 * 1e-3;
                    m.regulator_residual(&d.reference(&traj.sample(t))).abs()
                })
                .fold(0.0, f64::max)
        };
        let (r1, r3) = (worst(&first), worst(&third));
        println!(
            "{name}: max |eq. 25 residual| first order {r1:.3e} N m, third order {r3:.3e} N m"
        );
        assert!(r3 < 0.1 * r1, "{name}: third order {r3} vs first {r1}");
    }
}

#[test]
fn during_the_motion_only_the_nonlinear_regulators_track_exactly() {
    // Seed 002 Fig. 12: equal peak transients, but between 0.2 and 1 s "perfect tracking only
    // for the nonlinear regulator". Window [0.4, 1] s, after the e^{-20 t} start transient.
    // At the scenarios' 1 kHz and at 10 kHz.
    let at_rate = |name: &str, rate_hz: f64| {
        let mut s = shipped::scenario(name);
        s.control_rate_hz = rate_hz;
        s
    };
    let mut at = Vec::new();
    for rate_hz in [1e3, 1e4] {
        let period = 1.0 / rate_hz;
        let w = |s: &Scenario| max_output_error_deg(&shipped::run(s), 0.4, 1.0);
        let e_dir = w(&at_rate(DIRECT, rate_hz));
        let e_ind = w(&at_rate(INDIRECT_QUINTIC, rate_hz));
        let e_mix = w(&at_rate(MIXED, rate_hz));
        let e_lin = w(&at_rate(LINEAR, rate_hz));
        let mut first = at_rate(DIRECT, rate_hz);
        regulator_spec_mut(&mut first).deformation = DeformationOrder::FirstOrder;
        let e_first = w(&first);
        println!("control period {period:e} s, max |e| on [0.4, 1] s: direct {e_dir:.2e}°, indirect {e_ind:.2e}°, mixed {e_mix:.2e}°, direct with first-order δ_d {e_first:.2e}°, linear {e_lin:.2e}°");
        at.push((e_dir, e_ind, e_mix, e_lin, e_first));
    }
    let (d1, i1, m1, l1, _) = at[0];
    let (d2, i2, m2, l2, f2) = at[1];
    for (name, e) in [("direct", d1), ("indirect", i1), ("mixed", m1)] {
        assert!(
            e < 0.005 && l1 > 2.0 * e,
            "{name} at 1 kHz: {e}° vs linear {l1}°"
        );
    }
    // At 10 kHz the nonlinear laws' residual (the 1 kHz sample-and-hold) shrinks; the linear
    // regulator's (its neglected nonlinearity) does not.
    for (name, e) in [("direct", d2), ("indirect", i2), ("mixed", m2)] {
        assert!(
            e < 0.001 && l2 > 10.0 * e,
            "{name} at 10 kHz: {e}° vs linear {l2}°"
        );
    }
    assert!(
        l2 > 0.5 * l1,
        "linear error is not a sampling effect: {l2}° vs {l1}°"
    );
    // The third-order terms matter: first-order δ_d leaves a larger residual.
    assert!(f2 > 2.0 * d2, "first order {f2}° vs third order {d2}°");
}

#[test]
fn mixed_regulator_recovers_a_9_degree_initial_output_error() {
    // The shipped start θ(0) = +9° and its mirror image.
    let plus = shipped::scenario(MIXED_9DEG);
    let mut minus = plus.clone();
    let q0 = minus.initial_state.q.as_mut().expect("a start state");
    q0[0] = -q0[0];
    for (sign, s) in [(1.0, &plus), (-1.0, &minus)] {
        let tr = shipped::run(s);
        assert!(!tr.diverged);
        let e0 = max_output_error_deg(&tr, 0.0, 0.0);
        let late = max_output_error_deg(&tr, 0.3, 1.0);
        let peak_u = tr.metrics.peak_torque;
        println!("mixed, y(0) − y_d(0) = {:+.1}°: max |e| on [0.3, 1] s = {late:.4}°, peak |u| = {peak_u:.2} N m", sign * e0);
        assert_close("initial error", e0, 9.0, 1e-9, 1.0);
        assert!(late < 0.1, "error after 0.3 s: {late}°");
    }
}

#[test]
fn inversion_law_lets_the_deflection_run_away_the_regulators_do_not() {
    // Eq. 37 (output error poles −20 ± 30i) from a mismatched initial deflection with the
    // output on the reference, y(0) = θ + δ/2 = 0, δ(0) = 0.5° (the shipped start), and from
    // rest.
    let inversion = shipped::scenario(INVERSION);
    let mut from_rest = inversion.clone();
    from_rest.initial_state = InitialState::default();
    for (name, s) in [("δ(0) = 0.5°", &inversion), ("rest", &from_rest)] {
        let tr = shipped::run(s);
        let peak = max_deflection_deg(&tr, 0.0, 2.0);
        let e = max_output_error_deg(&tr, 0.0, tr.t.last().copied().unwrap_or(0.0).min(0.05));
        println!("inversion (eq. 37) from {name}: diverged at {:?} s, max |δ| = {peak:.3e}°, max |e| over the first 50 ms = {e:.2e}°", tr.diverged_at);
        assert!(tr.diverged || peak > 45.0, "{name}: max |δ| {peak}°");
    }
    // The regulators' scenarios from the inversion's start, over its duration.
    let trs = [
        ("indirect", INDIRECT_QUINTIC),
        ("direct", DIRECT),
        ("mixed", MIXED),
        ("linear", LINEAR),
    ]
    .map(|(name, scenario)| {
        let mut s = shipped::scenario(scenario);
        s.initial_state = inversion.initial_state.clone();
        s.duration_s = inversion.duration_s;
        (name, shipped::run(&s))
    });
    for (name, tr) in &trs {
        let peak = max_deflection_deg(tr, 0.0, 2.0);
        let tail = max_deflection_deg(tr, 1.8, 2.0);
        println!("{name} from δ(0) = 0.5°: max |δ| = {peak:.3}°, on [1.8, 2] s {tail:.2e}°");
        assert!(
            !tr.diverged && peak < 3.0 && tail < 0.01,
            "{name}: {peak}° / {tail}°"
        );
    }
}
