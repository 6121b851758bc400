//! The planar flexible-link arm (seed 001 §V): modal analysis against the paper's printed
//! numbers, the gravity vector against the paper's coefficients, the Lagrangian structure
//! (M SPD, c = C q̇ with Ṁ − 2C skew, forces = energy gradients), energy balance, f32/f64
//! agreement, kinematics, and parameter validation.

mod common;

use common::{assert_close, Sampler};
use flex_dyn::models::flexible_link::{
    FlexibleArmParams, FlexibleLinkArm, ModalDamping, TwoLinkFlexibleArm,
};
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::{integrate, Method, Plant, State};
use std::f64::consts::PI;

fn paper_arm() -> TwoLinkFlexibleArm<f64> {
    TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano())
        .expect("paper parameters are valid")
}

fn undamped(gravity: f64) -> TwoLinkFlexibleArm<f64> {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    p.damping = ModalDamping::None;
    p.gravity_m_s2 = gravity;
    TwoLinkFlexibleArm::new(p).expect("valid")
}

/// Coordinates scaled to the arm's working range: joints over a full turn, modal amplitudes
/// decreasing with modal stiffness (a few cm of tip deflection), rates to match.
const Q_SCALE: [f64; 6] = [PI, PI, 0.1, 0.01, 0.01, 0.001];
const QD_SCALE: [f64; 6] = [2.0, 2.0, 0.5, 0.3, 0.3, 0.1];

fn random_state(s: &mut Sampler) -> State<f64, 6> {
    State::new(s.vector(&Q_SCALE), s.vector(&QD_SCALE))
}

#[test]
fn natural_frequencies_and_stiffness_match_the_paper_within_half_a_percent() {
    let arm = paper_arm();
    let paper_hz = [[1.40, 5.10], [5.21, 32.46]];
    let paper_k = [[38.79, 513.37], [536.09, 20792.09]];
    for i in 0..2 {
        for j in 0..2 {
            let m = &arm.modes()[i];
            let f = m.omega_rad_s[j] / (2.0 * std::f64::consts::PI);
            assert_close(
                &format!("f_{}{}", i + 1, j + 1),
                f,
                paper_hz[i][j],
                5e-3,
                0.0,
            );
            assert_close(
                &format!("k_{}{}", i + 1, j + 1),
                m.stiffness[j],
                paper_k[i][j],
                5e-3,
                0.0,
            );
        }
    }
}

/// Agreement to the paper's printed two significant digits: within one unit of the second
/// digit. The paper sometimes rounds (φ_11,e = 0.3898 → 0.39) and sometimes truncates
/// (v_11 = 0.0696 → 0.069, φ_22,e = −0.7567 → −0.75), so a stricter "same rounding" test would
/// reject its own numbers.
fn assert_printed(what: &str, ours: f64, printed: f64) {
    let unit = 10f64.powf(printed.abs().log10().floor() - 1.0);
    assert!(
        (ours - printed).abs() < unit,
        "{what}: ours {ours}, paper {printed} (± {unit})"
    );
    assert_eq!(ours.signum(), printed.signum(), "{what}: sign");
}

#[test]
fn mode_shape_coefficients_match_the_paper_to_two_significant_digits() {
    let arm = paper_arm();
    // Seed 001 §V, with the sign convention v_ij > 0 (which the printed values all satisfy).
    let phi_e = [[0.39, 0.36], [1.49, -0.75]];
    let dphi_e = [[1.34, -1.38], [4.30, -15.49]];
    let v = [[0.069, 0.12], [0.28, 0.30]];
    for i in 0..2 {
        for j in 0..2 {
            let m = &arm.modes()[i];
            let tag = format!("{}{}", i + 1, j + 1);
            assert_printed(&format!("φ_{tag},e"), m.phi_tip[j], phi_e[i][j]);
            assert_printed(&format!("φ'_{tag},e"), m.dphi_tip[j], dphi_e[i][j]);
            assert_printed(&format!("v_{tag}"), m.v[j], v[i][j]);
        }
    }
}

#[test]
fn modes_are_orthonormal_in_the_clamped_mass_inner_product() {
    // ∫ρ φ_j φ_k + M_L φ_j(ℓ) φ_k(ℓ) + J_L φ'_j(ℓ) φ'_k(ℓ) = m δ_jk: holds only if the roots of
    // the frequency equation and the tip boundary conditions are right.
    let arm = paper_arm();
    for i in 0..2 {
        let m = &arm.modes()[i];
        let (tip_mass, tip_inertia) = arm.tip_loads()[i];
        for j in 0..2 {
            for k in 0..2 {
                let inner = m.gram[(j, k)]
                    + tip_mass * m.phi_tip[j] * m.phi_tip[k]
                    + tip_inertia * m.dphi_tip[j] * m.dphi_tip[k];
                let expected = if j == k { 0.5 } else { 0.0 };
                assert!(
                    (inner - expected).abs() < 1e-9,
                    "link {i}: <φ{j}, φ{k}> = {inner}"
                );
            }
        }
    }
}

#[test]
fn tip_loads_are_everything_beyond_each_link() {
    let arm = paper_arm();
    // Link 1 carries hub 2 + link 2 + payload; J_L1 = J_h2 + J_o2 + J_p + m_p ℓ₂².
    assert_close("M_L1", arm.tip_loads()[0].0, 1.6, 1e-12, 0.0);
    assert_close(
        "J_L1",
        arm.tip_loads()[0].1,
        0.1 + 0.0083 + 0.0005 + 0.1 * 0.25,
        1e-12,
        0.0,
    );
    assert_close("M_L2", arm.tip_loads()[1].0, 0.1, 1e-12, 0.0);
    assert_close("J_L2", arm.tip_loads()[1].1, 0.0005, 1e-12, 0.0);
}

/// The paper's gravity vector (seed 001 §V) with its coefficients g_hk, after correcting the
/// typos documented in docs/paper-notes.md (g_21 has no φ'_11,e; g_22 is missing; g_25 uses
/// mode 22).
fn paper_gravity(arm: &TwoLinkFlexibleArm<f64>, q: &SVector<f64, 6>) -> SVector<f64, 6> {
    let g0 = 9.81;
    let (m2, mh2, mp, d2, l1, l2, m1, d1) = (0.5, 1.0, 0.1, 0.25, 0.5, 0.5, 0.5, 0.25);
    let md = arm.modes();
    let (p11, p12, p21, p22) = (
        md[0].phi_tip[0],
        md[0].phi_tip[1],
        md[1].phi_tip[0],
        md[1].phi_tip[1],
    );
    let (dp11, dp12) = (md[0].dphi_tip[0], md[0].dphi_tip[1]);
    let (v11, v12, v21, v22) = (md[0].v[0], md[0].v[1], md[1].v[0], md[1].v[1]);
    let mb = m2 + mh2 + mp;
    let r2 = m2 * d2 + mp * l2;
    let g11 = g0 * (m1 * d1 + mb * l1);
    let g12 = -g0 * (mb * p11 + v11);
    let g13 = -g0 * (mb * p12 + v12);
    let g14 = g0 * r2;
    let g15 = -g0 * r2 * dp11;
    let g16 = -g0 * r2 * dp12;
    let g17 = -g0 * (mp * p21 + v21);
    let g18 = -g0 * (mp * p22 + v22);
    let (g21, g22, g23, g24, g25) = (g14, g15, g16, g17, g18);
    let (g31, g32) = (-g12, -g15);
    let (g41, g42) = (-g13, -g16);
    let g51 = -g17;
    let g61 = -g18;
    let (c1, s1) = (q[0].cos(), q[0].sin());
    let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
    let d = [q[2], q[3], q[4], q[5]];
    SVector::from_column_slice(&[
        g11 * c1
            + (g12 * d[0] + g13 * d[1]) * s1
            + g14 * c12
            + (g15 * d[0] + g16 * d[1] + g17 * d[2] + g18 * d[3]) * s12,
        g21 * c12 + (g22 * d[0] + g23 * d[1] + g24 * d[2] + g25 * d[3]) * s12,
        g31 * c1 + g32 * c12,
        g41 * c1 + g42 * c12,
        g51 * c12,
        g61 * c12,
    ])
}

#[test]
fn gravity_vector_equals_the_papers_coefficients_at_random_states() {
    let arm = paper_arm();
    let mut s = Sampler::new(1);
    for _ in 0..50 {
        let q = s.vector(&Q_SCALE);
        let ours = arm.gravity_forces(&q);
        let theirs = paper_gravity(&arm, &q);
        assert!(
            (ours - theirs).abs().max() < 1e-10,
            "q = {q}: ours {ours}, paper {theirs}"
        );
    }
}

#[test]
fn static_deflection_at_minus_45_degrees() {
    let arm = paper_arm();
    let theta =
        SVector::<f64, 6>::from_column_slice(&[-45f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0]);
    let q_eq = arm.static_configuration(&theta);
    // The model's value (docs/paper-notes.md): K δ + g_δ(θ) = 0 with the full g_δ.
    let ours = [-0.16590, -0.0060799, -0.0056170, -7.5850e-5];
    for k in 0..4 {
        assert_close(&format!("δ_eq[{k}]"), q_eq[k + 2], ours[k], 1e-4, 0.0);
    }
    // Equilibrium: with the joints held by u = g_θ(q_eq), the arm does not move.
    let u = arm.gravity_forces(&q_eq).fixed_rows::<2>(0).into_owned();
    let qdd = arm
        .forward_dynamics(&q_eq, &SVector::zeros(), &u)
        .expect("regular");
    assert!(
        qdd.abs().max() < 1e-10,
        "q̈ at the static configuration: {qdd}"
    );
    // The paper prints (−0.15, −0.0045, −0.0056, −0.000076): its link-1 values are what g_δ
    // gives without link 1's own weight (v_11, v_12), see docs/paper-notes.md.
    let md = arm.modes();
    let c1 = (-45f64).to_radians().cos();
    let g0 = 9.81;
    let without_v = |j: usize| {
        -(g0 * (1.6 * md[0].phi_tip[j] + 0.175 * md[0].dphi_tip[j]) * c1) / md[0].stiffness[j]
    };
    assert_eq!((without_v(0) * 100.0).round() / 100.0, -0.15);
    assert_eq!((without_v(1) * 10000.0).round() / 10000.0, -0.0045);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_at_random_states() {
    let arm = paper_arm();
    let mut s = Sampler::new(2);
    for _ in 0..100 {
        common::check_mass_spd(&arm, &random_state(&mut s).q);
    }
}

#[test]
fn coriolis_forces_are_the_christoffel_terms_of_the_mass_matrix() {
    let arm = paper_arm();
    let mut s = Sampler::new(3);
    for _ in 0..50 {
        let st = random_state(&mut s);
        common::check_coriolis(&arm, &st.q, &st.qd);
    }
}

#[test]
fn gravity_and_elastic_forces_are_gradients_of_their_energies() {
    let arm = paper_arm();
    let mut s = Sampler::new(4);
    for _ in 0..50 {
        common::check_potential_gradients(&arm, &random_state(&mut s).q);
    }
}

fn max_drift(arm: &TwoLinkFlexibleArm<f64>, start: State<f64, 6>, substeps: usize) -> f64 {
    let e = common::energy_history(arm, start, 1e-3, 10_000, substeps);
    let scale = e[0]
        .abs()
        .max(arm.kinetic_energy(&start.q, &start.qd) + arm.elastic_energy(&start.q));
    e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale
}

/// 10 s at a 1 kHz step, RK4. The 32.5 Hz mode has ω h = 0.2 at h = 1 ms, where RK4's own
/// numerical dissipation removes ~1e-3 of the energy in 10 s; with 8 sub-steps per
/// millisecond (ω h = 0.025) the drift is below 1e-6. That the drift is the integrator's and
/// not the model's shows in its order: it falls by 2⁵ each time the sub-step halves (a model
/// that created or lost energy would leave a floor).
#[test]
fn undamped_energy_is_conserved_over_10_s_at_1_khz_rk4() {
    let mut s = Sampler::new(5);
    for gravity in [9.81, 0.0] {
        let arm = undamped(gravity);
        for _ in 0..3 {
            let start = random_state(&mut s);
            common::check_energy_conserved_substeps(&arm, start, (1e-3, 8), 10_000, 1e-6);
            let ratio = max_drift(&arm, start, 2) / max_drift(&arm, start, 4);
            assert!(
                ratio > 20.0 && ratio < 50.0,
                "drift ratio for halved sub-step {ratio} (expected ≈ 32)"
            );
        }
    }
}

#[test]
fn damped_energy_never_increases() {
    let arm = paper_arm();
    let mut s = Sampler::new(6);
    for _ in 0..3 {
        common::check_energy_dissipated(&arm, random_state(&mut s), 1e-3, 5_000, 1e-12);
    }
}

#[test]
fn f32_and_f64_agree_over_one_second() {
    let a64 = paper_arm();
    let a32 = FlexibleLinkArm::<f32, 2, 2, 6>::new(FlexibleArmParams::de_luca_siciliano())
        .expect("valid");
    let mut s = Sampler::new(7);
    let start = random_state(&mut s);
    let mut x64 = start;
    let mut x32 = State::<f32, 6>::new(start.q.cast(), start.qd.cast());
    let u64 = SVector::<f64, 2>::new(1.0, -0.5);
    let u32 = u64.cast::<f32>();
    for _ in 0..1000 {
        x64 = integrate(&a64, Method::Rk4, &x64, &u64, 1e-3, 1).expect("regular");
        x32 = integrate(&a32, Method::Rk4, &x32, &u32, 1e-3, 1).expect("regular");
    }
    for k in 0..6 {
        let scale = x64.q.abs().max();
        assert_close(&format!("q[{k}]"), x32.q[k] as f64, x64.q[k], 1e-4, scale);
    }
}

#[test]
fn tip_jacobian_and_velocity_product_match_finite_differences() {
    let arm = paper_arm();
    let mut s = Sampler::new(8);
    for _ in 0..20 {
        let st = random_state(&mut s);
        let kin = arm.tip_kinematics(&st.q, &st.qd);
        let h = 1e-6;
        for i in 0..6 {
            let mut e = SVector::<f64, 6>::zeros();
            e[i] = h;
            let fd = (arm.tip_position(&(st.q + e)) - arm.tip_position(&(st.q - e))) / (2.0 * h);
            let col = kin.jacobian.column(i).into_owned();
            assert!((col - fd).norm() < 1e-7, "∂x/∂q[{i}]: {col} vs {fd}");
        }
        // J̇ q̇ = d/dt (J q̇) at fixed q̇, along q̇.
        let j_plus = arm.tip_kinematics(&(st.q + st.qd * h), &st.qd).jacobian;
        let j_minus = arm.tip_kinematics(&(st.q - st.qd * h), &st.qd).jacobian;
        let fd = (j_plus - j_minus) * st.qd / (2.0 * h);
        assert!(
            (kin.velocity_product - fd).norm() < 1e-6,
            "J̇q̇: {} vs {fd}",
            kin.velocity_product
        );
    }
}

#[test]
fn rigid_tip_is_the_undeformed_forward_kinematics() {
    let arm = paper_arm();
    let mut s = Sampler::new(9);
    for _ in 0..20 {
        let q = s.vector(&Q_SCALE);
        let x0 = arm.rigid_tip_kinematics(&q, &SVector::zeros()).position;
        let expected = Vector2::new(
            0.5 * q[0].cos() + 0.5 * (q[0] + q[1]).cos(),
            0.5 * q[0].sin() + 0.5 * (q[0] + q[1]).sin(),
        );
        assert!((x0 - expected).norm() < 1e-14, "{x0} vs {expected}");
        // The real tip differs from it by the deflection: about φ_e δ per link.
        let x = arm.tip_position(&q);
        assert!((x - x0).norm() > 1e-6 || q.fixed_rows::<4>(2).norm() < 1e-6);
    }
}

fn rejected(mut edit: impl FnMut(&mut FlexibleArmParams<f64, 2>)) -> flex_dyn::ParamError {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    edit(&mut p);
    TwoLinkFlexibleArm::new(p).expect_err("must be rejected")
}

#[test]
fn non_physical_link_parameters_are_rejected_with_the_field_named() {
    type Edit = fn(&mut FlexibleArmParams<f64, 2>, f64);
    let fields: [(&str, Edit); 6] = [
        ("length_m", |p, v| p.links[1].length_m = v),
        ("density_kg_m", |p, v| p.links[1].density_kg_m = v),
        ("mass_kg", |p, v| p.links[1].mass_kg = v),
        ("com_m", |p, v| p.links[1].com_m = v),
        ("inertia_kg_m2", |p, v| p.links[1].inertia_kg_m2 = v),
        ("flexural_rigidity_nm2", |p, v| {
            p.links[1].flexural_rigidity_nm2 = v
        }),
    ];
    for (name, edit) in fields {
        for (bad, rule) in [
            (0.0, "must be > 0"),
            (-0.5, "must be > 0"),
            (f64::NAN, "must be finite"),
            (f64::INFINITY, "must be finite"),
        ] {
            let e = rejected(|p| edit(p, bad));
            assert_eq!(
                (e.field, e.index, e.requirement),
                (name, Some(1), rule),
                "{name} = {bad}"
            );
            assert!(
                e.to_string()
                    .starts_with(&format!("links[1].{name}: {rule}, got")),
                "{e}"
            );
        }
    }
}

#[test]
fn negative_or_non_finite_loads_and_damping_are_rejected() {
    let e = rejected(|p| p.links[0].hub_mass_kg = -1.0);
    assert_eq!(e.to_string(), "links[0].hub_mass_kg: must be >= 0, got -1");
    let e = rejected(|p| p.links[0].hub_inertia_kg_m2 = f64::NAN);
    assert_eq!(
        (e.field, e.requirement),
        ("hub_inertia_kg_m2", "must be finite")
    );
    let e = rejected(|p| p.payload_mass_kg = -0.1);
    assert_eq!(e.to_string(), "payload_mass_kg: must be >= 0, got -0.1");
    let e = rejected(|p| p.payload_inertia_kg_m2 = f64::INFINITY);
    assert_eq!(
        (e.field, e.requirement),
        ("payload_inertia_kg_m2", "must be finite")
    );
    let e = rejected(|p| p.gravity_m_s2 = -9.81);
    assert_eq!(e.field, "gravity_m_s2");
    let e = rejected(|p| p.damping = ModalDamping::SqrtStiffness(-0.1));
    assert_eq!(
        e.to_string(),
        "damping[0].sqrt_stiffness: must be >= 0, got -0.1"
    );
    let e = rejected(|p| p.damping = ModalDamping::Ratio(f64::NAN));
    assert_eq!((e.field, e.requirement), ("ratio", "must be finite"));
    let e = rejected(|p| p.links[0].com_m = 0.6);
    assert_eq!(
        e.to_string(),
        "links[0].com_m: must be <= length_m, got 0.6"
    );
}

/// A one-link arm with every term of the one-link fast path switched on: the Feliu arm with
/// gravity `g0` (9.81: a vertical plane), a hub mass, a payload inertia and M modes.
fn one_link_arm<T: flex_dyn::nalgebra::RealField + Copy, const M: usize, const N: usize>(
    g0: f64,
) -> FlexibleLinkArm<T, 1, M, N> {
    let c = |x: f64| flex_dyn::nalgebra::convert::<f64, T>(x);
    let mut p = FlexibleArmParams::<T, 1>::feliu_light_arm();
    p.gravity_m_s2 = c(g0);
    p.payload_inertia_kg_m2 = c(0.004);
    p.links[0].hub_mass_kg = c(0.3);
    FlexibleLinkArm::new(p).expect("valid")
}

/// Forward dynamics by the trait's default path, term by term: M from `mass_matrix`, the
/// bias from the separate force methods (the generic link pass, not the one-link one), and
/// `solve_spd` on the full M.
fn reference_forward<T, P, const N: usize>(
    arm: &P,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    u: &SVector<T, 1>,
    extra: &SVector<T, N>,
) -> SVector<T, N>
where
    T: flex_dyn::nalgebra::RealField + Copy,
    P: Plant<T, N, 1>,
{
    let bias = arm.velocity_forces(q, qd)
        + arm.dissipative_forces(q, qd)
        + arm.elastic_forces(q)
        + arm.gravity_forces(q);
    let rhs = arm.input_map(q) * u - bias - extra;
    flex_dyn::plant::solve_spd(&arm.mass_matrix(q), &rhs).expect("SPD")
}

/// A random one-link state at the arm's working range and beyond (θ over several turns,
/// tip deflections of several cm, fast rates: the Coriolis terms matter), a torque and an
/// extra force.
fn one_link_sample<const N: usize>(
    s: &mut Sampler,
) -> (
    SVector<f64, N>,
    SVector<f64, N>,
    SVector<f64, 1>,
    SVector<f64, N>,
) {
    let q = SVector::<f64, N>::from_fn(|i, _| {
        let scale = if i == 0 { 10.0 } else { 0.1 / (i * i) as f64 };
        s.uniform(-scale, scale)
    });
    let qd = SVector::<f64, N>::from_fn(|i, _| {
        let scale = if i == 0 { 5.0 } else { 2.0 / i as f64 };
        s.uniform(-scale, scale)
    });
    let u = SVector::<f64, 1>::new(s.uniform(-2.0, 2.0));
    let extra = s.vector(&[0.5; N]);
    (q, qd, u, extra)
}

/// Largest |x − y| over the vector, relative to ‖y‖.
fn rel_diff<const N: usize>(x: &SVector<f64, N>, y: &SVector<f64, N>) -> f64 {
    (x - y).amax() / y.norm()
}

fn check_one_link_fast_path<const M: usize, const N: usize>(seed: u64, g0: f64) {
    let a64 = one_link_arm::<f64, M, N>(g0);
    let a32 = one_link_arm::<f32, M, N>(g0);
    let mut s = Sampler::new(seed);
    let (mut worst64, mut worst32, mut worst_col64, mut worst_col32) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..500 {
        let (q, qd, u, extra) = one_link_sample::<N>(&mut s);
        let fast = a64
            .forward_dynamics_with_extra(&q, &qd, &u, &extra)
            .expect("SPD");
        worst64 = f64::max(
            worst64,
            rel_diff(&fast, &reference_forward(&a64, &q, &qd, &u, &extra)),
        );
        let (q32, qd32, u32, e32) = (
            q.cast::<f32>(),
            qd.cast::<f32>(),
            u.cast::<f32>(),
            extra.cast::<f32>(),
        );
        let fast32 = a32
            .forward_dynamics_with_extra(&q32, &qd32, &u32, &e32)
            .expect("SPD");
        let ref32 = reference_forward(&a32, &q32, &qd32, &u32, &e32);
        worst32 = f64::max(
            worst32,
            rel_diff(&fast32.cast::<f64>(), &ref32.cast::<f64>()),
        );
        for i in 0..N {
            let mut unit = SVector::<f64, N>::zeros();
            unit[i] = 1.0;
            let col = a64.inverse_mass_column(&q, i).expect("SPD");
            let expected = flex_dyn::plant::solve_spd(&a64.mass_matrix(&q), &unit).expect("SPD");
            worst_col64 = worst_col64.max(rel_diff(&col, &expected));
            let col32 = a32.inverse_mass_column(&q32, i).expect("SPD");
            let expected32 =
                flex_dyn::plant::solve_spd(&a32.mass_matrix(&q32), &unit.cast()).expect("SPD");
            worst_col32 = worst_col32.max(rel_diff(&col32.cast(), &expected32.cast()));
        }
        assert_eq!(a64.inverse_mass_column(&q, N), Ok(SVector::zeros()));
    }
    println!("M = {M}: q̈ {worst64:.2e} (f64) {worst32:.2e} (f32); M⁻¹eᵢ {worst_col64:.2e} {worst_col32:.2e}");
    assert!(worst64 < 1e-12, "f64 q̈: {worst64:e}");
    assert!(worst_col64 < 1e-12, "f64 M⁻¹eᵢ: {worst_col64:e}");
    assert!(worst32 < 1e-5, "f32 q̈: {worst32:e}");
    assert!(worst_col32 < 1e-5, "f32 M⁻¹eᵢ: {worst_col32:e}");
}

#[test]
fn one_link_fast_path_equals_the_generic_forward_dynamics_and_inverse_mass() {
    // Vertical (every term) and horizontal (the gravity terms skipped), two and three modes.
    check_one_link_fast_path::<2, 3>(20, 9.81);
    check_one_link_fast_path::<3, 4>(21, 9.81);
    check_one_link_fast_path::<2, 3>(22, 0.0);
}

#[test]
fn one_link_fast_path_keeps_the_generic_paths_failures() {
    for g0 in [9.81, 0.0] {
        let arm = one_link_arm::<f64, 2, 3>(g0);
        let (q, qd, u) = (
            SVector::<f64, 3>::new(0.3, 0.01, -0.002),
            SVector::<f64, 3>::new(1.0, 0.2, 0.1),
            SVector::<f64, 1>::new(0.5),
        );
        // A NaN deflection makes M itself NaN: both paths report a non-positive-definite M.
        let mut bad = q;
        bad[1] = f64::NAN;
        let err = Err(flex_dyn::DynamicsError::MassMatrixNotPositiveDefinite);
        assert_eq!(arm.forward_dynamics(&bad, &qd, &u), err);
        assert_eq!(arm.inverse_mass_column(&bad, 0), err);
        assert!(flex_dyn::plant::solve_spd(&arm.mass_matrix(&bad), &SVector::zeros()).is_err());
        // A non-finite angle: M does not depend on θ but the generic M is NaN then (sin_cos(θ)
        // enters with zero weights); the fast path reports the same, with or without gravity.
        for theta in [f64::NAN, f64::INFINITY] {
            let mut bad = q;
            bad[0] = theta;
            assert_eq!(arm.forward_dynamics(&bad, &qd, &u), err);
            assert_eq!(arm.inverse_mass_column(&bad, 1), err);
            assert!(flex_dyn::plant::solve_spd(&arm.mass_matrix(&bad), &SVector::zeros()).is_err());
        }
        // A NaN rate leaves M regular: a NaN q̈ on both paths.
        let mut bad = qd;
        bad[2] = f64::NAN;
        let fast = arm.forward_dynamics(&q, &bad, &u).expect("M is regular");
        let generic = reference_forward(&arm, &q, &bad, &u, &SVector::zeros());
        assert!(
            fast.iter().chain(generic.iter()).all(|x| x.is_nan()),
            "{fast} {generic}"
        );
    }
}

#[test]
fn inverse_mass_column_of_the_two_link_arm_equals_the_full_solve() {
    let arm = paper_arm();
    let mut s = Sampler::new(23);
    for _ in 0..100 {
        let q = random_state(&mut s).q;
        let mass = arm.mass_matrix(&q);
        for i in 0..6 {
            let mut unit = SVector::<f64, 6>::zeros();
            unit[i] = 1.0;
            let expected = flex_dyn::plant::solve_spd(&mass, &unit).expect("SPD");
            let col = arm.inverse_mass_column(&q, i).expect("SPD");
            assert!(rel_diff(&col, &expected) < 1e-13, "{col} vs {expected}");
        }
        assert_eq!(arm.inverse_mass_column(&q, 6), Ok(SVector::zeros()));
    }
}

/// The rotary inertias are parameters of their own (the paper's J_o = 0.0083 kg m² is not the
/// 0.0417 of its uniform 1 kg/m density about the joint), so a hub inertia too small to cover
/// that gap leaves M indefinite; construction refuses it, naming a link's `inertia_kg_m2`, where
/// before the first integration step failed. The paper's 0.1 kg m² hubs pass, with margin.
#[test]
fn construction_rejects_an_indefinite_mass_matrix() {
    let mut params = FlexibleArmParams::<f64, 2>::de_luca_siciliano();
    params.links[0].hub_inertia_kg_m2 = 0.01;
    params.links[1].hub_inertia_kg_m2 = 0.01;
    let e = TwoLinkFlexibleArm::new(params).expect_err("indefinite M at zero deflection");
    let text = e.to_string();
    println!("{text}");
    assert_eq!((e.group, e.field), ("links", "inertia_kg_m2"));
    assert!(e.index.is_some_and(|i| i < 2), "{e:?}");
    assert!(
        text.contains("positive definite") && text.contains("0.0083"),
        "{text}"
    );
    // The same data with the rotary inertia of the uniform link about its joint is accepted.
    for link in &mut params.links {
        link.inertia_kg_m2 = link.mass_kg * link.length_m * link.length_m / 3.0;
    }
    assert!(TwoLinkFlexibleArm::new(params).is_ok());
    assert!(TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano()).is_ok());
}
