//! Spong's reduced elastic-joint model (seed 004 eq. 3): structural properties (M SPD, Ṁ − 2C
//! skew, forces are energy gradients), energy conservation and dissipation, f32/f64 agreement,
//! agreement with the paper's eq. 60 (single link) and eq. 69–72 (two link), and parameter
//! validation, for both instances.
mod common;

use common::{
    assert_close, check_coriolis, check_energy_conserved, check_energy_dissipated, check_mass_spd,
    check_potential_gradients, Sampler,
};
use flex_dyn::models::elastic_joint::{
    ElasticJointRobot, JointParams, PendulumLink, PlanarLinkParams, PlanarTwoLink, RigidLinks,
    SingleLinkElasticJoint, TwoLinkElasticJoint,
};
use flex_dyn::nalgebra::{SVector, Vector1, Vector2, Vector4};
use flex_dyn::{integrate, Method, ParamError, Plant, State};

const G: f64 = 9.8;
const DT: f64 = 1e-3;

/// A random state: link angles in ±π, joint deflections (link − motor) in ±0.2 rad, all rates in
/// ±2 rad/s.
fn random_state<const L: usize, const N: usize>(rng: &mut Sampler) -> State<f64, N> {
    let link: SVector<f64, L> = rng.vector(&[core::f64::consts::PI; L]);
    let deflection: SVector<f64, L> = rng.vector(&[0.2; L]);
    let motor = link - deflection;
    let q = SVector::<f64, N>::from_fn(|i, _| if i < L { link[i] } else { motor[i - L] });
    State::new(q, rng.vector(&[2.0; N]))
}

fn single_link(
    mass: f64,
    com: f64,
    inertia: f64,
    joint: JointParams<f64>,
) -> SingleLinkElasticJoint<f64> {
    ElasticJointRobot::new(
        PendulumLink::new(mass, com, inertia, G).expect("valid link"),
        [joint],
    )
    .expect("valid joint")
}

fn damped_joint(stiffness: f64, motor_inertia: f64) -> JointParams<f64> {
    JointParams {
        stiffness_nm_per_rad: stiffness,
        motor_inertia_kg_m2: motor_inertia,
        motor_damping_nms_per_rad: 0.3,
        link_damping_nms_per_rad: 0.2,
    }
}

fn paper_link() -> PlanarLinkParams<f64> {
    PlanarLinkParams {
        mass_kg: 1.0,
        length_m: 1.0,
        com_distance_m: 0.5,
        inertia_kg_m2: 1.0,
    }
}

/// A two-link arm with unequal links (so that no symmetry hides an index mix-up) and damping.
fn uneven_two_link() -> TwoLinkElasticJoint<f64> {
    let first = PlanarLinkParams {
        mass_kg: 1.7,
        length_m: 0.8,
        com_distance_m: 0.35,
        inertia_kg_m2: 0.09,
    };
    let second = PlanarLinkParams {
        mass_kg: 0.9,
        length_m: 0.6,
        com_distance_m: 0.25,
        inertia_kg_m2: 0.03,
    };
    ElasticJointRobot::new(
        PlanarTwoLink::new([first, second], G).expect("valid links"),
        [damped_joint(150.0, 0.4), damped_joint(80.0, 0.2)],
    )
    .expect("valid joints")
}

fn check_structure<P: Plant<f64, N, U>, const L: usize, const N: usize, const U: usize>(
    plant: &P,
    seed: u64,
) {
    let mut rng = Sampler::new(seed);
    for _ in 0..24 {
        let s = random_state::<L, N>(&mut rng);
        check_mass_spd(plant, &s.q);
        check_coriolis(plant, &s.q, &s.qd);
        check_potential_gradients(plant, &s.q);
    }
}

// ---------------------------------------------------------------- structure

#[test]
fn single_link_mass_spd_coriolis_and_potential_gradients_at_random_states() {
    check_structure::<_, 1, 2, 1>(&SingleLinkElasticJoint::nominal(), 1);
    check_structure::<_, 1, 2, 1>(&SingleLinkElasticJoint::worst_case(), 2);
    check_structure::<_, 1, 2, 1>(&single_link(3.0, 0.7, 1.2, damped_joint(60.0, 0.8)), 3);
}

#[test]
fn two_link_mass_spd_coriolis_and_potential_gradients_at_random_states() {
    check_structure::<_, 2, 4, 2>(&TwoLinkElasticJoint::paper(), 4);
    check_structure::<_, 2, 4, 2>(&uneven_two_link(), 5);
}

#[test]
fn two_link_coriolis_is_not_trivially_zero() {
    // Guards the Christoffel check above against passing on a model with c ≡ 0.
    let plant = TwoLinkElasticJoint::paper();
    let q = Vector4::new(0.2, 1.0, 0.1, 0.9);
    let qd = Vector4::new(1.5, -2.0, 0.0, 0.0);
    let c = plant.velocity_forces(&q, &qd);
    assert!(c.norm() > 0.5, "c = {c}");
}

#[test]
fn mass_and_bias_matches_the_separate_terms() {
    fn check<P: Plant<f64, N, U>, const L: usize, const N: usize, const U: usize>(
        plant: &P,
        seed: u64,
    ) {
        let mut rng = Sampler::new(seed);
        for _ in 0..20 {
            let s = random_state::<L, N>(&mut rng);
            let (m, bias) = plant.mass_and_bias(&s.q, &s.qd);
            let separate = plant.velocity_forces(&s.q, &s.qd)
                + plant.dissipative_forces(&s.q, &s.qd)
                + plant.elastic_forces(&s.q)
                + plant.gravity_forces(&s.q);
            assert!(
                (m - plant.mass_matrix(&s.q)).abs().max() <= 1e-12,
                "M differs"
            );
            assert!(
                (bias - separate).abs().max() <= 1e-12 * (1.0 + separate.norm()),
                "bias differs"
            );
        }
    }
    check::<_, 1, 2, 1>(&single_link(3.0, 0.7, 1.2, damped_joint(60.0, 0.8)), 6);
    check::<_, 2, 4, 2>(&uneven_two_link(), 7);
}

#[test]
fn block_forward_dynamics_matches_full_cholesky_solve() {
    // The robot solves only the link block; the generic path factors the whole M.
    fn check<P: Plant<f64, N, U>, const L: usize, const N: usize, const U: usize>(
        plant: &P,
        seed: u64,
    ) {
        let mut rng = Sampler::new(seed);
        for _ in 0..20 {
            let s = random_state::<L, N>(&mut rng);
            let u: SVector<f64, U> = rng.vector(&[5.0; U]);
            let (m, bias) = plant.mass_and_bias(&s.q, &s.qd);
            let full = flex_dyn::nalgebra::Cholesky::new(m)
                .expect("M SPD")
                .solve(&(plant.input_map(&s.q) * u - bias));
            let block = plant.forward_dynamics(&s.q, &s.qd, &u).expect("regular");
            for i in 0..N {
                assert_close(&format!("q̈[{i}]"), block[i], full[i], 1e-12, 1.0);
            }
        }
    }
    check::<_, 1, 2, 1>(&single_link(3.0, 0.7, 1.2, damped_joint(60.0, 0.8)), 9);
    check::<_, 2, 4, 2>(&uneven_two_link(), 10);
}

#[test]
fn damping_only_dissipates() {
    let plant = uneven_two_link();
    let mut rng = Sampler::new(8);
    for _ in 0..20 {
        let s = random_state::<2, 4>(&mut rng);
        let power = s.qd.dot(&plant.dissipative_forces(&s.q, &s.qd));
        assert!(power > 0.0, "q̇ᵀd = {power} at {s:?}");
    }
}

// ---------------------------------------------------------------- energy

#[test]
fn single_link_energy_conserved_without_damping_and_input() {
    let mut rng = Sampler::new(11);
    for plant in [
        SingleLinkElasticJoint::nominal(),
        SingleLinkElasticJoint::worst_case(),
    ] {
        for _ in 0..3 {
            check_energy_conserved(&plant, random_state::<1, 2>(&mut rng), DT, 10_000, 1e-6);
        }
    }
}

#[test]
fn two_link_energy_conserved_without_damping_and_input() {
    let mut rng = Sampler::new(12);
    let plant = TwoLinkElasticJoint::paper();
    for _ in 0..3 {
        check_energy_conserved(&plant, random_state::<2, 4>(&mut rng), DT, 10_000, 1e-6);
    }
    let undamped_uneven = uneven_two_link();
    let joints = undamped_uneven
        .joints()
        .map(|j| JointParams::undamped(j.stiffness_nm_per_rad, j.motor_inertia_kg_m2));
    let undamped_uneven = ElasticJointRobot::new(*undamped_uneven.links(), joints).expect("valid");
    check_energy_conserved(
        &undamped_uneven,
        random_state::<2, 4>(&mut rng),
        DT,
        10_000,
        1e-6,
    );
}

#[test]
fn energy_never_increases_with_damping() {
    let mut rng = Sampler::new(13);
    let single = single_link(2.0, 1.0, 1.5, damped_joint(100.0, 1.5));
    let two = uneven_two_link();
    for _ in 0..3 {
        check_energy_dissipated(&single, random_state::<1, 2>(&mut rng), DT, 5_000, 1e-10);
        check_energy_dissipated(&two, random_state::<2, 4>(&mut rng), DT, 5_000, 1e-10);
    }
}

// ---------------------------------------------------------------- f32 vs f64

fn check_f32_matches_f64<P32, P64, const N: usize, const U: usize>(
    p32: &P32,
    p64: &P64,
    start: State<f64, N>,
) where
    P32: Plant<f32, N, U>,
    P64: Plant<f64, N, U>,
{
    let mut s64 = start;
    let mut s32 = State::new(start.q.cast::<f32>(), start.qd.cast::<f32>());
    let u64 = SVector::<f64, U>::from_element(0.5);
    let u32 = u64.cast::<f32>();
    for _ in 0..1000 {
        s64 = integrate(p64, Method::Rk4, &s64, &u64, DT, 1).expect("f64 regular");
        s32 = integrate(p32, Method::Rk4, &s32, &u32, 1e-3_f32, 1).expect("f32 regular");
    }
    let q_scale = s64.q.abs().max();
    let qd_scale = s64.qd.abs().max();
    for i in 0..N {
        assert_close(
            &format!("q[{i}] after 1 s"),
            f64::from(s32.q[i]),
            s64.q[i],
            1e-4,
            q_scale,
        );
        assert_close(
            &format!("q̇[{i}] after 1 s"),
            f64::from(s32.qd[i]),
            s64.qd[i],
            1e-4,
            qd_scale,
        );
    }
    // The comparison is not vacuous: the arm moved.
    assert!((s64.q - start.q).norm() > 0.1, "arm did not move");
}

#[test]
fn f32_and_f64_agree_over_one_second() {
    let mut rng = Sampler::new(21);
    for _ in 0..2 {
        check_f32_matches_f64::<_, _, 2, 1>(
            &SingleLinkElasticJoint::<f32>::worst_case(),
            &SingleLinkElasticJoint::<f64>::worst_case(),
            random_state::<1, 2>(&mut rng),
        );
        check_f32_matches_f64::<_, _, 4, 2>(
            &TwoLinkElasticJoint::<f32>::paper(),
            &TwoLinkElasticJoint::<f64>::paper(),
            random_state::<2, 4>(&mut rng),
        );
    }
}

#[test]
fn same_scenario_twice_is_bit_identical() {
    let plant = TwoLinkElasticJoint::paper();
    let start = random_state::<2, 4>(&mut Sampler::new(22));
    let run = || {
        let mut s = start;
        for _ in 0..500 {
            s = integrate(&plant, Method::Rk4, &s, &Vector2::new(0.3, -0.2), DT, 2)
                .expect("regular");
        }
        s
    };
    let (a, b) = (run(), run());
    assert_eq!(a.q.map(f64::to_bits), b.q.map(f64::to_bits));
    assert_eq!(a.qd.map(f64::to_bits), b.qd.map(f64::to_bits));
}

// ---------------------------------------------------------------- the paper's equations

/// Seed 004 eq. 60, motor row corrected to divide by J: ẋ₂ = −MgL/I sin x₁ − k/I (x₁ − x₃),
/// ẋ₄ = k/J (x₁ − x₃) + u/J.
fn eq60((m, l, i, j, k): (f64, f64, f64, f64, f64), x1: f64, x3: f64, u: f64) -> (f64, f64) {
    (
        -m * G * l / i * x1.sin() - k / i * (x1 - x3),
        k / j * (x1 - x3) + u / j,
    )
}

#[test]
fn single_link_reproduces_eq_60_hand_evaluated() {
    // Nominal (Table 1) at x₁ = π/2, deflection 0.1 rad, u = 1 N·m, by hand:
    // ẋ₂ = −2·9.8·1/1.5 − 100/1.5·0.1 = −19.7333…, ẋ₄ = 100/1.5·0.1 + 1/1.5 = 7.3333….
    let plant = SingleLinkElasticJoint::nominal();
    let x1 = core::f64::consts::FRAC_PI_2;
    let q = Vector2::new(x1, x1 - 0.1);
    let qdd = plant
        .forward_dynamics(&q, &Vector2::new(0.4, -0.3), &Vector1::new(1.0))
        .expect("regular");
    assert_close("nominal q̈₁", qdd[0], -19.733_333_333_333_33, 1e-12, 1.0);
    assert_close("nominal q̈₂", qdd[1], 7.333_333_333_333_333, 1e-12, 1.0);

    // I ≠ J, so that the typo (dividing the motor row by I) would show: Table 1 zone values
    // M = 4, L = 2.5, I = 1.2, J = 1.9, at random states and inputs.
    let (m, l, i, j, k) = (4.0, 2.5, 1.2, 1.9, 100.0);
    let plant = single_link(m, l, i, JointParams::undamped(k, j));
    let mut rng = Sampler::new(31);
    for _ in 0..20 {
        let s = random_state::<1, 2>(&mut rng);
        let u = rng.uniform(-5.0, 5.0);
        let qdd = plant
            .forward_dynamics(&s.q, &s.qd, &Vector1::new(u))
            .expect("regular");
        let (link, motor) = eq60((m, l, i, j, k), s.q[0], s.q[1], u);
        assert_close("q̈₁ vs eq. 60", qdd[0], link, 1e-12, 1.0);
        assert_close("q̈₂ vs eq. 60 (corrected)", qdd[1], motor, 1e-12, 1.0);
        // The literal eq. 60 (k/I, 1/I in the motor row) is a different model here.
        let literal = k / i * (s.q[0] - s.q[1]) + u / i;
        assert!(
            (qdd[1] - literal).abs() > 1e-3 * (1.0 + literal.abs()),
            "literal eq. 60 matched?"
        );
    }
}

#[test]
fn single_link_presets_are_table_1_and_pass_validation() {
    let nominal = single_link(2.0, 1.0, 1.5, JointParams::undamped(100.0, 1.5));
    assert_eq!(SingleLinkElasticJoint::nominal(), nominal);
    let worst = single_link(5.0, 3.0, 2.0, JointParams::undamped(100.0, 2.0));
    assert_eq!(SingleLinkElasticJoint::worst_case(), worst);
    // Gravity torque amplitude MgL: 19.6 N·m nominal, 147 N·m worst case.
    let g_nominal = SingleLinkElasticJoint::nominal()
        .gravity_forces(&Vector2::new(core::f64::consts::FRAC_PI_2, 0.0));
    let g_worst = SingleLinkElasticJoint::worst_case()
        .gravity_forces(&Vector2::new(core::f64::consts::FRAC_PI_2, 0.0));
    assert_close("MgL nominal", g_nominal[0], 19.6, 1e-12, 1.0);
    assert_close("MgL worst", g_worst[0], 147.0, 1e-12, 1.0);
}

#[test]
fn two_link_matches_eq_70_to_72_hand_evaluated() {
    // Eq. 72 with the §6.2 numbers, coupling read as cos/sin(θ₂ − θ₁):
    // D = [2.25, 0.5 cos(θ₂−θ₁); ·, 1.25], G = (14.7 cos θ₁, 4.9 cos θ₂),
    // C q̇ = (−0.5 sin(θ₂−θ₁) θ̇₂², 0.5 sin(θ₂−θ₁) θ̇₁²), motor rows: φ̈ − k(θ − φ) = u.
    let plant = TwoLinkElasticJoint::paper();
    let mut rng = Sampler::new(41);
    for _ in 0..20 {
        let s = random_state::<2, 4>(&mut rng);
        let (t1, t2, p1, p2) = (s.q[0], s.q[1], s.q[2], s.q[3]);
        let rel = t2 - t1;
        let m = plant.mass_matrix(&s.q);
        let expected_m = [
            [2.25, 0.5 * rel.cos(), 0.0, 0.0],
            [0.5 * rel.cos(), 1.25, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (r, row) in expected_m.iter().enumerate() {
            for (c, &value) in row.iter().enumerate() {
                assert_close(&format!("M[{r},{c}]"), m[(r, c)], value, 1e-12, 1.0);
            }
        }
        let g = plant.gravity_forces(&s.q);
        assert_close("G₁", g[0], 14.7 * t1.cos(), 1e-12, 1.0);
        assert_close("G₂", g[1], 4.9 * t2.cos(), 1e-12, 1.0);
        assert_eq!((g[2], g[3]), (0.0, 0.0));
        let c = plant.velocity_forces(&s.q, &s.qd);
        assert_close(
            "C₂₁θ̇₂²",
            c[0],
            -0.5 * rel.sin() * s.qd[1] * s.qd[1],
            1e-12,
            1.0,
        );
        assert_close(
            "C₁₂θ̇₁²",
            c[1],
            0.5 * rel.sin() * s.qd[0] * s.qd[0],
            1e-12,
            1.0,
        );
        let k = plant.elastic_forces(&s.q);
        let expected_k = [
            100.0 * (t1 - p1),
            100.0 * (t2 - p2),
            -100.0 * (t1 - p1),
            -100.0 * (t2 - p2),
        ];
        for (i, &value) in expected_k.iter().enumerate() {
            assert_close(&format!("elastic[{i}]"), k[i], value, 1e-12, 1.0);
        }
        // Motor rows of eq. 69: N²J_m φ̈ − k(θ − φ) = u with N²J_m = 1.
        let u = Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        let qdd = plant.forward_dynamics(&s.q, &s.qd, &u).expect("regular");
        assert_close("φ̈₁", qdd[2], u[0] + 100.0 * (t1 - p1), 1e-12, 1.0);
        assert_close("φ̈₂", qdd[3], u[1] + 100.0 * (t2 - p2), 1e-12, 1.0);
    }
    // With the links aligned the rigid limit M + J is eq. 74's [3.25, 0.5; 0.5, 2.25].
    let aligned = Vector2::new(0.4, 0.4);
    let rigid = plant.links().link_mass_matrix(&aligned) + flex_dyn::nalgebra::Matrix2::identity();
    assert_close("rigid M₁₁", rigid[(0, 0)], 3.25, 1e-12, 1.0);
    assert_close("rigid M₁₂", rigid[(0, 1)], 0.5, 1e-12, 1.0);
    assert_close("rigid M₂₂", rigid[(1, 1)], 2.25, 1e-12, 1.0);
}

#[test]
fn two_link_energies_match_point_kinematics_in_absolute_angles() {
    // First principles, independent of the model code: centre-of-mass positions of links whose
    // angles are measured from the horizontal, velocities by central differences along q̇.
    let (m1, m2, l1, c1, c2, j1, j2) = (1.7, 0.9, 0.8, 0.35, 0.25, 0.09, 0.03);
    let (jm1, jm2) = (0.4, 0.2);
    let plant = uneven_two_link();
    let com = |t1: f64, t2: f64| {
        (
            Vector2::new(c1 * t1.cos(), c1 * t1.sin()),
            Vector2::new(l1 * t1.cos() + c2 * t2.cos(), l1 * t1.sin() + c2 * t2.sin()),
        )
    };
    let mut rng = Sampler::new(42);
    for _ in 0..20 {
        let s = random_state::<2, 4>(&mut rng);
        let h = 1e-6;
        let (a1, a2) = com(s.q[0] + h * s.qd[0], s.q[1] + h * s.qd[1]);
        let (b1, b2) = com(s.q[0] - h * s.qd[0], s.q[1] - h * s.qd[1]);
        let (v1, v2) = ((a1 - b1) / (2.0 * h), (a2 - b2) / (2.0 * h));
        let kinetic = 0.5 * (m1 * v1.norm_squared() + m2 * v2.norm_squared())
            + 0.5 * (j1 * s.qd[0].powi(2) + j2 * s.qd[1].powi(2))
            + 0.5 * (jm1 * s.qd[2].powi(2) + jm2 * s.qd[3].powi(2));
        assert_close(
            "kinetic energy",
            plant.kinetic_energy(&s.q, &s.qd),
            kinetic,
            1e-8,
            1e-6,
        );
        let (p1, p2) = com(s.q[0], s.q[1]);
        assert_close(
            "gravity energy",
            plant.gravity_energy(&s.q),
            G * (m1 * p1.y + m2 * p2.y),
            1e-12,
            1e-9,
        );
    }
}

#[test]
fn gravity_can_be_switched_off() {
    let single = SingleLinkElasticJoint::worst_case();
    let single = single.with_links(single.links().without_gravity());
    let two = TwoLinkElasticJoint::paper();
    let two = two.with_links(two.links().without_gravity());
    let q2 = Vector2::new(1.0, 0.9);
    let q4 = Vector4::new(0.3, 1.2, 0.3, 1.2);
    assert_eq!(single.gravity_forces(&q2).norm(), 0.0);
    assert_eq!(single.gravity_energy(&q2), 0.0);
    assert_eq!(two.gravity_forces(&q4).norm(), 0.0);
    assert_eq!(two.gravity_energy(&q4), 0.0);
    // Inertia untouched.
    assert_close("D₁₁", two.mass_matrix(&q4)[(0, 0)], 2.25, 1e-12, 1.0);
}

#[test]
fn spring_torques_split_and_join() {
    let plant = TwoLinkElasticJoint::paper();
    let q = Vector4::new(0.5, 1.0, 0.45, 1.1);
    let z = plant.spring_torques(&q);
    assert_close("z₁", z[0], 5.0, 1e-12, 1.0);
    assert_close("z₂", z[1], -10.0, 1e-12, 1.0);
    let (link, motor) = TwoLinkElasticJoint::<f64>::split(&q);
    assert_eq!(link, Vector2::new(0.5, 1.0));
    assert_eq!(motor, Vector2::new(0.45, 1.1));
    assert_eq!(TwoLinkElasticJoint::<f64>::join(&link, &motor), q);
}

// ---------------------------------------------------------------- bad parameters

fn assert_rejected<V: core::fmt::Debug>(result: Result<V, ParamError>, field: &str, display: &str) {
    let err = result.expect_err("bad parameter accepted");
    assert_eq!(err.field, field);
    assert_eq!(err.to_string(), display);
}

fn pendulum(mass: f64, com: f64, inertia: f64, g: f64) -> Result<PendulumLink<f64>, ParamError> {
    PendulumLink::new(mass, com, inertia, g)
}

fn joint_result(joint: JointParams<f64>) -> Result<SingleLinkElasticJoint<f64>, ParamError> {
    ElasticJointRobot::new(
        SingleLinkElasticJoint::nominal().links().to_owned(),
        [joint],
    )
}

fn second_joint(joint: JointParams<f64>) -> Result<TwoLinkElasticJoint<f64>, ParamError> {
    ElasticJointRobot::new(
        *TwoLinkElasticJoint::paper().links(),
        [JointParams::undamped(100.0, 1.0), joint],
    )
}

fn second_link(link: PlanarLinkParams<f64>) -> Result<PlanarTwoLink<f64>, ParamError> {
    PlanarTwoLink::new([paper_link(), link], G)
}

/// One `#[test]` per (parameter, rule): each builds the model with one bad value and asserts
/// the field name and the full message.
macro_rules! rejects {
    ($($name:ident: $build:expr => $field:literal, $display:literal;)*) => {$(
        #[test]
        fn $name() {
            assert_rejected($build, $field, $display);
        }
    )*};
}

const INF: f64 = f64::INFINITY;
const NAN: f64 = f64::NAN;

rejects! {
    // Single link: mass, centre-of-mass distance (the "length"), inertia, gravity.
    pendulum_rejects_zero_mass: pendulum(0.0, 1.0, 1.5, G) => "mass_kg", "mass_kg: must be > 0, got 0";
    pendulum_rejects_negative_mass: pendulum(-2.0, 1.0, 1.5, G) => "mass_kg", "mass_kg: must be > 0, got -2";
    pendulum_rejects_nan_mass: pendulum(NAN, 1.0, 1.5, G) => "mass_kg", "mass_kg: must be finite, got NaN";
    pendulum_rejects_infinite_mass: pendulum(INF, 1.0, 1.5, G) => "mass_kg", "mass_kg: must be finite, got inf";
    pendulum_rejects_zero_length: pendulum(2.0, 0.0, 1.5, G) => "com_distance_m", "com_distance_m: must be > 0, got 0";
    pendulum_rejects_negative_length: pendulum(2.0, -1.0, 1.5, G) => "com_distance_m", "com_distance_m: must be > 0, got -1";
    pendulum_rejects_nan_length: pendulum(2.0, NAN, 1.5, G) => "com_distance_m", "com_distance_m: must be finite, got NaN";
    pendulum_rejects_infinite_length: pendulum(2.0, -INF, 1.5, G) => "com_distance_m", "com_distance_m: must be finite, got -inf";
    pendulum_rejects_zero_inertia: pendulum(2.0, 1.0, 0.0, G) => "inertia_kg_m2", "inertia_kg_m2: must be > 0, got 0";
    pendulum_rejects_negative_inertia: pendulum(2.0, 1.0, -1.5, G) => "inertia_kg_m2", "inertia_kg_m2: must be > 0, got -1.5";
    pendulum_rejects_nan_inertia: pendulum(2.0, 1.0, NAN, G) => "inertia_kg_m2", "inertia_kg_m2: must be finite, got NaN";
    pendulum_rejects_infinite_inertia: pendulum(2.0, 1.0, INF, G) => "inertia_kg_m2", "inertia_kg_m2: must be finite, got inf";
    pendulum_rejects_negative_gravity: pendulum(2.0, 1.0, 1.5, -G) => "gravity_m_s2", "gravity_m_s2: must be >= 0, got -9.8";
    pendulum_rejects_nan_gravity: pendulum(2.0, 1.0, 1.5, NAN) => "gravity_m_s2", "gravity_m_s2: must be finite, got NaN";
    pendulum_rejects_infinite_gravity: pendulum(2.0, 1.0, 1.5, INF) => "gravity_m_s2", "gravity_m_s2: must be finite, got inf";

    // Joints: stiffness, motor inertia, motor and link damping (index 0 of one, index 1 of two).
    joint_rejects_zero_stiffness: joint_result(JointParams::undamped(0.0, 1.5)) => "stiffness_nm_per_rad", "joints[0].stiffness_nm_per_rad: must be > 0, got 0";
    joint_rejects_negative_stiffness: second_joint(JointParams::undamped(-100.0, 1.0)) => "stiffness_nm_per_rad", "joints[1].stiffness_nm_per_rad: must be > 0, got -100";
    joint_rejects_nan_stiffness: joint_result(JointParams::undamped(NAN, 1.5)) => "stiffness_nm_per_rad", "joints[0].stiffness_nm_per_rad: must be finite, got NaN";
    joint_rejects_infinite_stiffness: second_joint(JointParams::undamped(INF, 1.0)) => "stiffness_nm_per_rad", "joints[1].stiffness_nm_per_rad: must be finite, got inf";
    joint_rejects_zero_motor_inertia: joint_result(JointParams::undamped(100.0, 0.0)) => "motor_inertia_kg_m2", "joints[0].motor_inertia_kg_m2: must be > 0, got 0";
    joint_rejects_negative_motor_inertia: second_joint(JointParams::undamped(100.0, -1.0)) => "motor_inertia_kg_m2", "joints[1].motor_inertia_kg_m2: must be > 0, got -1";
    joint_rejects_nan_motor_inertia: joint_result(JointParams::undamped(100.0, NAN)) => "motor_inertia_kg_m2", "joints[0].motor_inertia_kg_m2: must be finite, got NaN";
    joint_rejects_infinite_motor_inertia: second_joint(JointParams::undamped(100.0, INF)) => "motor_inertia_kg_m2", "joints[1].motor_inertia_kg_m2: must be finite, got inf";
    joint_rejects_negative_motor_damping: joint_result(JointParams { motor_damping_nms_per_rad: -0.1, ..JointParams::undamped(100.0, 1.5) }) => "motor_damping_nms_per_rad", "joints[0].motor_damping_nms_per_rad: must be >= 0, got -0.1";
    joint_rejects_nan_motor_damping: second_joint(JointParams { motor_damping_nms_per_rad: NAN, ..JointParams::undamped(100.0, 1.0) }) => "motor_damping_nms_per_rad", "joints[1].motor_damping_nms_per_rad: must be finite, got NaN";
    joint_rejects_infinite_motor_damping: joint_result(JointParams { motor_damping_nms_per_rad: INF, ..JointParams::undamped(100.0, 1.5) }) => "motor_damping_nms_per_rad", "joints[0].motor_damping_nms_per_rad: must be finite, got inf";
    joint_rejects_negative_link_damping: second_joint(JointParams { link_damping_nms_per_rad: -0.2, ..JointParams::undamped(100.0, 1.0) }) => "link_damping_nms_per_rad", "joints[1].link_damping_nms_per_rad: must be >= 0, got -0.2";
    joint_rejects_nan_link_damping: joint_result(JointParams { link_damping_nms_per_rad: NAN, ..JointParams::undamped(100.0, 1.5) }) => "link_damping_nms_per_rad", "joints[0].link_damping_nms_per_rad: must be finite, got NaN";
    joint_rejects_infinite_link_damping: second_joint(JointParams { link_damping_nms_per_rad: INF, ..JointParams::undamped(100.0, 1.0) }) => "link_damping_nms_per_rad", "joints[1].link_damping_nms_per_rad: must be finite, got inf";

    // Two-link: per-link mass, length, centre-of-mass distance, inertia; gravity.
    planar_rejects_zero_mass: second_link(PlanarLinkParams { mass_kg: 0.0, ..paper_link() }) => "mass_kg", "links[1].mass_kg: must be > 0, got 0";
    planar_rejects_negative_mass: PlanarTwoLink::new([PlanarLinkParams { mass_kg: -1.0, ..paper_link() }, paper_link()], G) => "mass_kg", "links[0].mass_kg: must be > 0, got -1";
    planar_rejects_nan_mass: second_link(PlanarLinkParams { mass_kg: NAN, ..paper_link() }) => "mass_kg", "links[1].mass_kg: must be finite, got NaN";
    planar_rejects_infinite_mass: second_link(PlanarLinkParams { mass_kg: INF, ..paper_link() }) => "mass_kg", "links[1].mass_kg: must be finite, got inf";
    planar_rejects_zero_length: second_link(PlanarLinkParams { length_m: 0.0, ..paper_link() }) => "length_m", "links[1].length_m: must be > 0, got 0";
    planar_rejects_negative_length: PlanarTwoLink::new([PlanarLinkParams { length_m: -0.5, ..paper_link() }, paper_link()], G) => "length_m", "links[0].length_m: must be > 0, got -0.5";
    planar_rejects_nan_length: second_link(PlanarLinkParams { length_m: NAN, ..paper_link() }) => "length_m", "links[1].length_m: must be finite, got NaN";
    planar_rejects_infinite_length: second_link(PlanarLinkParams { length_m: INF, ..paper_link() }) => "length_m", "links[1].length_m: must be finite, got inf";
    planar_rejects_zero_com_distance: second_link(PlanarLinkParams { com_distance_m: 0.0, ..paper_link() }) => "com_distance_m", "links[1].com_distance_m: must be > 0, got 0";
    planar_rejects_negative_com_distance: second_link(PlanarLinkParams { com_distance_m: -0.5, ..paper_link() }) => "com_distance_m", "links[1].com_distance_m: must be > 0, got -0.5";
    planar_rejects_nan_com_distance: second_link(PlanarLinkParams { com_distance_m: NAN, ..paper_link() }) => "com_distance_m", "links[1].com_distance_m: must be finite, got NaN";
    planar_rejects_infinite_com_distance: second_link(PlanarLinkParams { com_distance_m: INF, ..paper_link() }) => "com_distance_m", "links[1].com_distance_m: must be finite, got inf";
    planar_rejects_zero_inertia: second_link(PlanarLinkParams { inertia_kg_m2: 0.0, ..paper_link() }) => "inertia_kg_m2", "links[1].inertia_kg_m2: must be > 0, got 0";
    planar_rejects_negative_inertia: second_link(PlanarLinkParams { inertia_kg_m2: -1.0, ..paper_link() }) => "inertia_kg_m2", "links[1].inertia_kg_m2: must be > 0, got -1";
    planar_rejects_nan_inertia: second_link(PlanarLinkParams { inertia_kg_m2: NAN, ..paper_link() }) => "inertia_kg_m2", "links[1].inertia_kg_m2: must be finite, got NaN";
    planar_rejects_infinite_inertia: second_link(PlanarLinkParams { inertia_kg_m2: INF, ..paper_link() }) => "inertia_kg_m2", "links[1].inertia_kg_m2: must be finite, got inf";
    planar_rejects_negative_gravity: PlanarTwoLink::new([paper_link(), paper_link()], -1.0) => "gravity_m_s2", "gravity_m_s2: must be >= 0, got -1";
    planar_rejects_nan_gravity: PlanarTwoLink::new([paper_link(), paper_link()], NAN) => "gravity_m_s2", "gravity_m_s2: must be finite, got NaN";
    planar_rejects_infinite_gravity: PlanarTwoLink::new([paper_link(), paper_link()], INF) => "gravity_m_s2", "gravity_m_s2: must be finite, got inf";
}

#[test]
fn zero_gravity_and_zero_damping_are_accepted() {
    let link = PendulumLink::new(2.0, 1.0, 1.5, 0.0).expect("g = 0 is a vertical joint axis");
    assert_eq!(link.gravity_m_s2(), 0.0);
    let two =
        PlanarTwoLink::new([paper_link(), paper_link()], 0.0).expect("g = 0 is a horizontal plane");
    assert_eq!(two.gravity_m_s2(), 0.0);
    let robot = joint_result(JointParams::undamped(100.0, 1.5)).expect("zero damping is valid");
    assert_eq!(robot.joints()[0].motor_damping_nms_per_rad, 0.0);
}

#[test]
fn two_link_preset_passes_validation() {
    let validated = ElasticJointRobot::new(
        PlanarTwoLink::new([paper_link(), paper_link()], G).expect("valid"),
        [JointParams::undamped(100.0, 1.0); 2],
    )
    .expect("valid");
    assert_eq!(TwoLinkElasticJoint::paper(), validated);
}
