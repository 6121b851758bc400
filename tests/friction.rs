//! Joint friction (viscous + tanh-regularized Coulomb) attached to the joint of the
//! two-segment arm (seed 002 §3.1): it only dissipates, holds below breakaway up to the
//! documented creep, slides above it, is deterministic, leaves the wrapped plant's other terms
//! alone, and rejects bad parameters naming the field.

mod common;

use common::{assert_close, check_energy_dissipated, Sampler};
use flex_dyn::friction::{Friction, JointFriction, WithFriction};
use flex_dyn::models::two_segment::{TwoSegmentArm, TwoSegmentParams};
use flex_dyn::nalgebra::{Vector1, Vector2};
use flex_dyn::{integrate, Method, Plant, State};

const DT: f64 = 1e-3;

fn joint(viscous: f64, coulomb: f64, scale: f64) -> JointFriction<f64> {
    JointFriction {
        viscous_nms_per_rad: viscous,
        coulomb_nm: coulomb,
        velocity_scale_rad_s: scale,
    }
}

/// Paper arm (eq. 41, with its own d₁ = d₂ = 0.01) plus Coulomb friction `F_c = 0.1 N·m`,
/// `v_s = 1e-3 rad/s` at the joint θ; none on the elastic coordinate δ. Peak slope
/// `F_c/v_s = 100 N·m·s/rad`, `max (M⁻¹)₁₁ ≈ 69 kg⁻¹m⁻²` → `h·slope·λ ≈ 6.9` would be unstable
/// at 1 ms, so these runs use 10 RK4 sub-steps per 1 ms step (h·slope·λ ≈ 0.69).
fn arm_with_joint_friction(coulomb: f64) -> WithFriction<f64, TwoSegmentArm<f64>, 2> {
    let friction = Friction::on(0, joint(0.0, coulomb, 1e-3)).expect("valid friction");
    WithFriction::new(TwoSegmentArm::paper(), friction)
}

fn run_constant_torque(
    plant: &WithFriction<f64, TwoSegmentArm<f64>, 2>,
    torque: f64,
    steps: usize,
) -> Vec<State<f64, 2>> {
    let u = Vector1::new(torque);
    let mut s = State::at_rest(Vector2::zeros());
    let mut out = vec![s];
    for _ in 0..steps {
        s = integrate(plant, Method::Rk4, &s, &u, DT, 10).expect("regular");
        out.push(s);
    }
    out
}

#[test]
fn friction_power_is_non_negative() {
    let mut rng = Sampler::new(7);
    let arm = TwoSegmentArm::<f64>::paper();
    for _ in 0..200 {
        let j0 = joint(
            rng.uniform(0.0, 0.1),
            rng.uniform(0.0, 0.5),
            rng.uniform(1e-4, 1e-1),
        );
        let j1 = joint(
            rng.uniform(0.0, 0.1),
            rng.uniform(0.0, 0.5),
            rng.uniform(1e-4, 1e-1),
        );
        let friction = Friction::new([j0, j1]).expect("valid");
        let plant = WithFriction::new(arm, friction);
        // Velocities from 1e-6 to 10 rad/s in magnitude, both signs.
        let qd = Vector2::new(
            rng.uniform(-1.0, 1.0) * 10f64.powf(rng.uniform(-6.0, 1.0)),
            rng.uniform(-1.0, 1.0) * 10f64.powf(rng.uniform(-6.0, 1.0)),
        );
        let f = friction.forces(&qd);
        for i in 0..2 {
            assert!(
                qd[i] * f[i] >= 0.0,
                "coordinate {i}: q̇ = {}, F = {}",
                qd[i],
                f[i]
            );
        }
        assert!(friction.power(&qd) > 0.0, "no dissipation at q̇ = {qd}");
        let q = rng.vector(&[3.0, 1.0]);
        assert!(qd.dot(&plant.dissipative_forces(&q, &qd)) > 0.0);
    }
    // Odd in q̇: the same magnitude either way.
    let j = joint(0.02, 0.3, 1e-2);
    assert_eq!(j.force(-0.7), -j.force(0.7));
    assert_close("sliding force", j.force(1.0), 0.02 + 0.3, 1e-12, 0.0);
}

#[test]
fn energy_never_increases_on_a_conservative_plant() {
    // Undamped arm: only the joint friction dissipates.
    let arm = TwoSegmentArm::new(TwoSegmentParams::paper().undamped()).expect("valid");
    // Peak slope 0.005 + 0.02/5e-3 = 4 N·m·s/rad: h·slope·(M⁻¹)₁₁ ≈ 0.3 at 1 ms.
    let friction = Friction::on(0, joint(0.005, 0.02, 5e-3)).expect("valid");
    let plant = WithFriction::new(arm, friction);
    let mut rng = Sampler::new(11);
    for _ in 0..4 {
        let start = State::new(rng.vector(&[3.0, 0.8]), rng.vector(&[4.0, 6.0]));
        check_energy_dissipated(&plant, start, DT, 10_000, 1e-12);
    }
}

/// Below breakaway (`u = F_c/2`) the regularized model creeps instead of sticking. The
/// documented bound `v_s·atanh(|τ|/F_c)` is for the net torque `τ` on the joint; on the arm
/// that is `u` plus the reaction of the elastic segment, `(b₁₂/b₂₂)(n₂ + kδ + d₂δ̇) − n₁`
/// (eliminate δ̈ from eq. 19). The torque step rings the pinned flexible mode, so the joint
/// rate ripples about 1.5 % above `v_s·atanh(u/F_c)` at first (checked against the bound for
/// the net torque) and settles below it once the ringing has decayed (d₂ = 0.01: ≈ 0.8 /s).
#[test]
fn below_breakaway_the_joint_creeps_within_the_bound() {
    let coulomb = 0.1;
    let torque = 0.5 * coulomb;
    let plant = arm_with_joint_friction(coulomb);
    let friction = plant.friction().joints()[0];
    let bound = friction
        .creep_velocity_bound(torque)
        .expect("below breakaway");
    assert_close("v_s·atanh(0.5)", bound, 1e-3 * 0.5f64.atanh(), 1e-12, 0.0);
    let run = run_constant_torque(&plant, torque, 10_000);

    // Net joint torque along the run, and the creep bound it implies.
    let (_, b, c) = plant.plant().inertia_coefficients();
    let net = |s: &State<f64, 2>| {
        let (th_d, de, de_d) = (s.qd[0], s.q[1], s.qd[1]);
        let n1 = -c * (de_d * de_d + 2.0 * th_d * de_d) * de.sin();
        let n2 = c * th_d * th_d * de.sin();
        let b12 = b + c * de.cos();
        torque - n1 + b12 / b * (n2 + 5.0 * de + 0.01 * de_d)
    };
    let net_max = run.iter().map(|s| net(s).abs()).fold(0.0, f64::max);
    let net_bound = friction
        .creep_velocity_bound(net_max)
        .expect("still below breakaway");
    let peak = run.iter().map(|s| s.qd[0].abs()).fold(0.0, f64::max);
    assert!(
        peak <= net_bound,
        "joint rate {peak} exceeds the net-torque creep bound {net_bound}"
    );
    assert!(
        peak > bound,
        "no ringing: the flexible mode was not excited ({peak} vs {bound})"
    );

    // After 9 s the ringing is gone and the bound for u itself holds.
    let settled = run[9000..]
        .iter()
        .map(|s| s.qd[0].abs())
        .fold(0.0, f64::max);
    assert!(
        settled <= bound,
        "settled joint rate {settled} exceeds the creep bound {bound}"
    );
    // It does creep, at the documented speed: with d₁ = 0.01 the steady speed solves
    // 0.01 v + 0.1 tanh(v/1e-3) = 0.05, v = 0.99987 · bound.
    let last = run[run.len() - 1];
    assert_close("steady creep speed", last.qd[0], bound, 1e-3, 0.0);
    assert!(
        last.q[0] > 0.0 && last.q[0] <= 10.0 * bound,
        "θ(10 s) = {}",
        last.q[0]
    );
}

/// The step-size rule of `docs/models/friction.md`: `h·(F_c/v_s)·(M⁻¹)₁₁ ≈ 6.9` in one RK4
/// sub-step of 1 ms is past RK4's stability limit (2.78): the linearized friction diverges, the
/// `tanh` saturation bounds it, and the "held" joint chatters at about 4× the creep speed
/// (measured 2.2e-3 vs 5.5e-4 rad/s); 10 sub-steps (0.69) hold it (previous test).
#[test]
fn too_large_a_step_breaks_the_hold() {
    let plant = arm_with_joint_friction(0.1);
    let bound = plant.friction().joints()[0]
        .creep_velocity_bound(0.05)
        .expect("below breakaway");
    let u = Vector1::new(0.05);
    let mut s = State::at_rest(Vector2::zeros());
    let mut peak = 0.0f64;
    for _ in 0..2000 {
        match integrate(&plant, Method::Rk4, &s, &u, DT, 1) {
            Ok(next) if next.is_finite() => s = next,
            _ => {
                peak = f64::INFINITY;
                break;
            }
        }
        peak = peak.max(s.qd[0].abs());
    }
    assert!(
        peak > 2.0 * bound,
        "one sub-step held the joint: peak {peak} vs creep bound {bound}"
    );
}

/// The same 1 ms step as above with the friction implicit ([`Method::ImexFriction`]): the
/// stage stiffness is γ·6.9 ≈ 1.7 (inside the Newton rating), the L-stable implicit part
/// damps the stick mode instead of amplifying it, and one step per millisecond holds the
/// joint like ten RK4 sub-steps do: within the net-torque creep bound throughout, and at the
/// documented steady creep speed after 10 s.
#[test]
fn implicit_friction_holds_the_joint_in_one_step() {
    use flex_dyn::integrate::imex::stage_stiffness;
    let coulomb = 0.1;
    let torque = 0.5 * coulomb;
    let plant = arm_with_joint_friction(coulomb);
    let kappa = stage_stiffness(&plant, &Vector2::zeros(), DT)
        .expect("regular")
        .expect("implicit friction on θ");
    assert!(kappa > 1.0 && kappa < 30.0, "κ = {kappa}");
    let bound = plant.friction().joints()[0]
        .creep_velocity_bound(torque)
        .expect("below breakaway");
    let u = Vector1::new(torque);
    let mut s = State::at_rest(Vector2::zeros());
    let mut peak = 0.0f64;
    for _ in 0..10_000 {
        s = integrate(&plant, Method::ImexFriction, &s, &u, DT, 1).expect("regular");
        peak = peak.max(s.qd[0].abs());
    }
    // The ringing margin of the ten-sub-step run (≈ 1.5 % above v_s·atanh(u/F_c)).
    assert!(peak <= 1.03 * bound, "peak {peak} vs creep bound {bound}");
    assert_close("steady creep speed", s.qd[0], bound, 1e-3, 0.0);
}

/// Away from stick (v_s = 1 rad/s: smooth friction) the IMEX step is fourth order: halving
/// the step divides the error after 0.5 s of sliding by ≈ 2⁴.
#[test]
fn implicit_friction_step_is_fourth_order() {
    let friction = Friction::on(0, joint(0.02, 0.1, 1.0)).expect("valid friction");
    let plant = WithFriction::new(TwoSegmentArm::paper(), friction);
    let u = Vector1::new(0.3);
    let start = State::new(Vector2::new(0.1, 0.02), Vector2::new(0.5, -0.3));
    let run = |method: Method, h: f64| {
        let mut s = start;
        for _ in 0..(0.5 / h).round() as usize {
            s = integrate(&plant, method, &s, &u, h, 1).expect("regular");
        }
        s
    };
    let reference = run(Method::Rk4, 1e-5);
    let error = |h: f64| {
        let s = run(Method::ImexFriction, h);
        (s.q - reference.q).norm() + (s.qd - reference.qd).norm()
    };
    let (coarse, fine) = (error(1e-2), error(5e-3));
    let ratio = coarse / fine;
    println!("IMEX errors {coarse:.3e} (h = 10 ms), {fine:.3e} (5 ms), ratio {ratio:.1}");
    assert!((12.0..24.0).contains(&ratio), "ratio {ratio}");
}

#[test]
fn above_breakaway_the_joint_accelerates() {
    let coulomb = 0.1;
    let torque = 1.5 * coulomb;
    let plant = arm_with_joint_friction(coulomb);
    assert_eq!(
        plant.friction().joints()[0].creep_velocity_bound(torque),
        None
    );
    let run = run_constant_torque(&plant, torque, 1000);
    let rates: Vec<f64> = [100, 250, 500, 1000]
        .iter()
        .map(|&i| run[i].qd[0])
        .collect();
    assert!(
        rates.windows(2).all(|w| w[1] > w[0]),
        "joint not accelerating: {rates:?}"
    );
    // Sliding rigid-body estimate: J θ̈ = (τ − F_c) − d₁ θ̇ with J = mℓ²/3, so
    // θ̇(1 s) = ((τ − F_c)/d₁)(1 − exp(−d₁/J)) ≈ 0.696 rad/s, far above any creep speed.
    let j = 0.2 / 3.0;
    let rigid = (torque - coulomb) / 0.01 * (1.0 - (-0.01f64 / j).exp());
    assert_close("θ̇(1 s)", run[1000].qd[0], rigid, 0.1, 0.0);
}

#[test]
fn same_run_twice_is_bit_identical() {
    let plant = arm_with_joint_friction(0.1);
    let a = run_constant_torque(&plant, 0.12, 1500);
    let b = run_constant_torque(&plant, 0.12, 1500);
    assert_eq!(a.len(), b.len());
    for (sa, sb) in a.iter().zip(&b) {
        for (x, y) in
            sa.q.iter()
                .chain(sa.qd.iter())
                .zip(sb.q.iter().chain(sb.qd.iter()))
        {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    assert!(
        a[1500].qd[0] > 0.01,
        "the run must move for the comparison to mean something"
    );
}

#[test]
fn wrapper_leaves_the_plant_unchanged() {
    let arm = TwoSegmentArm::new(TwoSegmentParams {
        gravity_m_s2: 9.81,
        ..TwoSegmentParams::paper()
    })
    .expect("valid");
    let friction = Friction::on(0, joint(0.03, 0.2, 1e-2)).expect("valid");
    let plant = WithFriction::new(arm, friction);
    let mut rng = Sampler::new(99);
    for _ in 0..25 {
        let q = rng.vector(&[3.0, 1.2]);
        let qd = rng.vector(&[4.0, 6.0]);
        assert_eq!(plant.mass_matrix(&q), arm.mass_matrix(&q));
        assert_eq!(plant.velocity_forces(&q, &qd), arm.velocity_forces(&q, &qd));
        assert_eq!(plant.gravity_forces(&q), arm.gravity_forces(&q));
        assert_eq!(plant.elastic_forces(&q), arm.elastic_forces(&q));
        assert_eq!(plant.input_map(&q), arm.input_map(&q));
        assert_eq!(plant.gravity_energy(&q), arm.gravity_energy(&q));
        assert_eq!(plant.elastic_energy(&q), arm.elastic_energy(&q));
        let added = plant.dissipative_forces(&q, &qd) - arm.dissipative_forces(&q, &qd);
        assert_close(
            "joint friction",
            added[0],
            friction.joints()[0].force(qd[0]),
            1e-12,
            1e-12,
        );
        assert_eq!(added[1], 0.0, "friction leaked onto the elastic coordinate");
        let (m, bias) = plant.mass_and_bias(&q, &qd);
        let (m0, bias0) = arm.mass_and_bias(&q, &qd);
        assert_eq!(m, m0);
        assert_close("bias θ", bias[0] - bias0[0], added[0], 1e-12, 1e-12);
        assert_eq!(bias[1], bias0[1]);
    }
}

#[test]
fn works_in_f32() {
    let friction = Friction::<f32, 2>::on(
        0,
        JointFriction {
            viscous_nms_per_rad: 0.0,
            coulomb_nm: 0.1,
            velocity_scale_rad_s: 1e-2,
        },
    )
    .expect("valid");
    let plant = WithFriction::new(TwoSegmentArm::<f32>::paper(), friction);
    let mut s = State::new(Vector2::new(0.0f32, 0.1), Vector2::new(1.0f32, 0.0));
    for _ in 0..1000 {
        s = integrate(&plant, Method::Rk4, &s, &Vector1::new(0.0f32), 1e-3, 1).expect("regular");
    }
    // Friction 0.1 N·m against J ≈ 0.067 kg·m² stops a 1 rad/s spin within about 0.7 s.
    assert!(s.is_finite());
    assert!(s.qd[0].abs() < 0.05, "joint still at {} rad/s", s.qd[0]);
}

fn rejected(joints: [JointFriction<f64>; 2], field: &str, index: usize, message: &str) {
    match Friction::new(joints) {
        Ok(_) => panic!("{field}: accepted {joints:?}"),
        Err(err) => {
            assert_eq!(err.field, field);
            assert_eq!(err.index, Some(index));
            assert_eq!(err.group, "joints");
            assert_eq!(err.to_string(), message);
        }
    }
}

#[test]
fn rejects_negative_viscous() {
    rejected(
        [joint(-0.1, 0.1, 1e-3), JointFriction::none()],
        "viscous_nms_per_rad",
        0,
        "joints[0].viscous_nms_per_rad: must be >= 0, got -0.1",
    );
}

#[test]
fn rejects_negative_coulomb() {
    rejected(
        [JointFriction::none(), joint(0.0, -0.25, 1e-3)],
        "coulomb_nm",
        1,
        "joints[1].coulomb_nm: must be >= 0, got -0.25",
    );
}

#[test]
fn rejects_non_positive_velocity_scale() {
    rejected(
        [joint(0.0, 0.1, 0.0), JointFriction::none()],
        "velocity_scale_rad_s",
        0,
        "joints[0].velocity_scale_rad_s: must be > 0, got 0",
    );
    rejected(
        [JointFriction::none(), joint(0.0, 0.1, -1e-3)],
        "velocity_scale_rad_s",
        1,
        "joints[1].velocity_scale_rad_s: must be > 0, got -0.001",
    );
}

#[test]
fn rejects_non_finite() {
    rejected(
        [joint(f64::NAN, 0.1, 1e-3), JointFriction::none()],
        "viscous_nms_per_rad",
        0,
        "joints[0].viscous_nms_per_rad: must be finite, got NaN",
    );
    rejected(
        [JointFriction::none(), joint(0.0, f64::INFINITY, 1e-3)],
        "coulomb_nm",
        1,
        "joints[1].coulomb_nm: must be finite, got inf",
    );
    rejected(
        [JointFriction::none(), joint(0.0, 0.1, f64::INFINITY)],
        "velocity_scale_rad_s",
        1,
        "joints[1].velocity_scale_rad_s: must be finite, got inf",
    );
}

#[test]
fn rejects_out_of_range_coordinate() {
    match Friction::<f64, 2>::on(2, joint(0.0, 0.1, 1e-3)) {
        Ok(_) => panic!("accepted coordinate 2 of a 2-coordinate plant"),
        Err(err) => {
            assert_eq!(err.field, "index");
            assert_eq!(
                err.to_string(),
                "index: must be a coordinate index < N, got 2"
            );
        }
    }
    let err = Friction::<f64, 2>::on(1, joint(0.0, -1.0, 1e-3))
        .err()
        .map(|e| e.to_string());
    assert_eq!(
        err.as_deref(),
        Some("joints[1].coulomb_nm: must be >= 0, got -1")
    );
}
