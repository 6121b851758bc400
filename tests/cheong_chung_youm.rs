//! Cheong–Chung–Youm (seed 000): Cartesian nonlinear PD on the two-link flexible arm of seed
//! 001 §V moved to the horizontal plane (g₀ = 0, as the paper assumes; it has no numeric case
//! study of its own). Control at 1 kHz, one RK4 plant step per period.
//!
//! Regulation (Theorem 1, eq. 5): convergence of the real tip, the effect of ε on the residual
//! vibration, and the Lyapunov function of the proof along the closed loop. Tracking
//! (Theorem 2, eq. 6): a straight line with a quintic time law, against a rigid-joint PD.

mod common;

use flex_ctrl::laws::cheong_chung_youm::{
    vector_saturation, CartesianGains, CartesianPath, CartesianReference, CheongChungYoum, PathFn,
    TipSensors,
};
use flex_ctrl::{ControlLaw, Output, TorqueLimits};
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use flex_dyn::{Method, Plant, State};
use flexarm::closed_loop::{run, LoopTiming, Trace};

fn horizontal_arm() -> TwoLinkFlexibleArm<f64> {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    p.gravity_m_s2 = 0.0;
    TwoLinkFlexibleArm::new(p).expect("valid parameters")
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

// K_v is bounded by the 1 kHz sampling, not by the law: J_θᵀ K_v J_θ puts ≈ K_v/4 N m s/rad on
// joint 2, which through link 1's tip slope sees a very small inertia; K_v = 9 N s/m already
// diverges after ≈ 4.5 s, 20 N s/m within 15 ms (De Luca–Siciliano use K_D2 = 2 N m s/rad for
// the same arm). K_p is then chosen for a well-damped rigid motion.
const KP: f64 = 15.0; // N/m
const KV: f64 = 8.0; // N s/m
/// Stiffer position gain, same damping: the rigid motion now excites the 1.4 Hz mode strongly.
const KP_STIFF: f64 = 100.0;
const PERIOD_S: f64 = 1e-3;

fn gains(epsilon: f64) -> CartesianGains<f64> {
    gains_with(KP, epsilon)
}

fn gains_with(kp: f64, epsilon: f64) -> CartesianGains<f64> {
    CartesianGains {
        kp_n_m: Vector2::new(kp, kp),
        kv_n_s_m: Vector2::new(KV, KV),
        epsilon,
    }
}

/// Start at rest, undeformed, elbow bent (J_θ regular).
fn start() -> State<f64, 6> {
    State::at_rest(SVector::<f64, 6>::from_column_slice(&[
        deg(0.0),
        deg(90.0),
        0.0,
        0.0,
        0.0,
        0.0,
    ]))
}

fn sensors(arm: &TwoLinkFlexibleArm<f64>, s: &State<f64, 6>) -> TipSensors<f64> {
    TipSensors {
        theta_rad: s.q.fixed_rows::<2>(0).into_owned(),
        theta_rate_rad_s: s.qd.fixed_rows::<2>(0).into_owned(),
        tip_position_m: arm.tip_position(&s.q),
    }
}

fn simulate<L: ControlLaw<f64, 2, Sensors = TipSensors<f64>>>(
    law: &L,
    seconds: f64,
) -> Trace<f64, 6, 2, L::Terms> {
    let arm = horizontal_arm();
    let trace = run(
        &arm,
        law,
        |_t, s: &State<f64, 6>| sensors(&arm, s),
        start(),
        LoopTiming {
            control_period_s: PERIOD_S,
            substeps: 1,
            method: Method::Rk4,
            steps: (seconds / PERIOD_S).round() as usize,
        },
    );
    assert!(
        trace.diverged_at.is_none(),
        "diverged at {:?}",
        trace.diverged_at
    );
    trace
}

const SET_POINT: [f64; 2] = [0.3, 0.7];

fn regulator(epsilon: f64) -> CheongChungYoum<f64, 2, 6, CartesianReference<f64>> {
    regulator_with(KP, epsilon)
}

fn regulator_with(kp: f64, epsilon: f64) -> CheongChungYoum<f64, 2, 6, CartesianReference<f64>> {
    CheongChungYoum::new(
        horizontal_arm(),
        gains_with(kp, epsilon),
        CartesianReference::set_point(Vector2::new(SET_POINT[0], SET_POINT[1])),
        TorqueLimits::unlimited(),
    )
    .expect("valid gains")
}

/// Elastic + modal kinetic energy: ½ vᵀ K v + ½ v̇ᵀ M_ff v̇ (J).
fn vibration_energy(arm: &TwoLinkFlexibleArm<f64>, s: &State<f64, 6>) -> f64 {
    let m = arm.mass_matrix(&s.q);
    let m_ff = m.fixed_view::<4, 4>(2, 2);
    let vd = s.qd.fixed_rows::<4>(2);
    arm.elastic_energy(&s.q) + 0.5 * vd.dot(&(m_ff * vd))
}

fn state_at<Terms>(trace: &Trace<f64, 6, 2, Terms>, t: f64) -> State<f64, 6> {
    trace.state[(t / PERIOD_S).round() as usize]
}

#[test]
fn saturation_is_the_papers_vector_saturation() {
    let e0 = Vector2::new(0.2, -0.1);
    // |ẽ_i| > ε|e0_i|: sgn(ẽ_i) ε |e0_i|; otherwise ẽ_i — independent of the sign of e0_i.
    let s = vector_saturation(&Vector2::new(-0.5, 0.01), 0.5, &e0);
    assert_eq!(s, Vector2::new(-0.1, 0.01));
    let s = vector_saturation(&Vector2::new(0.05, -0.3), 0.5, &e0);
    assert_eq!(s, Vector2::new(0.05, -0.05));
    assert_eq!(
        vector_saturation(&Vector2::new(0.3, -0.3), 0.0, &e0),
        Vector2::zeros()
    );
}

#[test]
fn regulation_brings_the_real_tip_to_the_set_point() {
    let arm = horizontal_arm();
    let x_d = Vector2::new(SET_POINT[0], SET_POINT[1]);
    for epsilon in [0.0, 0.5, 0.9] {
        let trace = simulate(&regulator(epsilon), 5.0);
        let worst_after = |from: f64| {
            trace
                .t
                .iter()
                .zip(&trace.state)
                .filter(|(t, _)| **t >= from)
                .map(|(_, s)| (arm.tip_position(&s.q) - x_d).norm())
                .fold(0.0, f64::max)
        };
        let (e3, e4) = (worst_after(3.0), worst_after(4.0));
        println!("ε = {epsilon}: max real-tip error from 3 s {e3:.3e} m, from 4 s {e4:.3e} m");
        assert!(e3 < 1e-3, "ε = {epsilon}: tip error from 3 s = {e3}");
    }
}

#[test]
fn saturated_deflection_feedback_lowers_the_residual_vibration() {
    let arm = horizontal_arm();
    for kp in [KP, KP_STIFF] {
        let mut energies = Vec::new();
        for epsilon in [0.0, 0.3, 0.5, 0.9] {
            let trace = simulate(&regulator_with(kp, epsilon), 2.0 + PERIOD_S);
            let e = vibration_energy(&arm, &state_at(&trace, 2.0));
            println!("K_p = {kp}, ε = {epsilon}: vibration energy at 2 s {e:.4e} J");
            energies.push(e);
        }
        // ε = 0.5 against ε = 0 at equal gains. (Not monotonic in ε: see docs/paper-notes.md.)
        assert!(
            energies[2] < energies[0],
            "K_p = {kp}: ε = 0.5 gives {} J vs ε = 0 {} J",
            energies[2],
            energies[0]
        );
    }
}

#[test]
fn theorem_1_lyapunov_function_never_increases() {
    let arm = horizontal_arm();
    let epsilon = 0.5;
    let law = regulator(epsilon);
    let trace = simulate(&law, 3.0);
    let kp = Vector2::new(KP, KP);
    let x_d = Vector2::new(SET_POINT[0], SET_POINT[1]);
    // V = ½ q̇ᵀ M q̇ + ½ vᵀ K v + ½ e₀ᵀ K_p e₀ + ∫ ė₀ᵀ K_p S̄(ẽ, ε e₀) dt, all from the plant
    // state; the integral by the trapezoid rule over the 1 kHz samples.
    let pieces = |s: &State<f64, 6>| {
        let kin = arm.rigid_tip_kinematics(&s.q, &s.qd);
        let e0 = x_d - kin.position;
        let e0_dot = -(kin.jacobian.fixed_columns::<2>(0) * s.qd.fixed_rows::<2>(0));
        let sat = vector_saturation(&(arm.tip_position(&s.q) - kin.position), epsilon, &e0);
        let stored = arm.kinetic_energy(&s.q, &s.qd)
            + arm.elastic_energy(&s.q)
            + 0.5 * e0.dot(&kp.component_mul(&e0));
        (stored, e0_dot.dot(&kp.component_mul(&sat)))
    };
    let mut integral = 0.0;
    let (v0, mut rate_prev) = pieces(&trace.state[0]);
    let mut v_prev = v0;
    let mut worst_rise: f64 = 0.0;
    let mut v_series = vec![v0];
    for s in &trace.state[1..] {
        let (stored, rate) = pieces(s);
        integral += 0.5 * (rate + rate_prev) * PERIOD_S;
        rate_prev = rate;
        let v = stored + integral;
        worst_rise = worst_rise.max(v - v_prev);
        v_prev = v;
        v_series.push(v);
    }
    let v_end = v_series[v_series.len() - 1];
    println!(
        "V(0) = {v0:.6} J, V(3 s) = {v_end:.3e} J, largest one-sample rise {worst_rise:.3e} J ({:.2e} of V(0))",
        worst_rise / v0
    );
    assert!(
        worst_rise <= 1e-6 * v0,
        "V rose by {worst_rise} J in one sample"
    );
    // Measured V(3 s)/V(0) = 1.3e-2.
    assert!(v_end < 2e-2 * v0, "V did not decay: {v_end}");
}

/// Straight line from `a` to `b` in `duration_s`, quintic time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵
/// (zero velocity and acceleration at both ends); held at `b` afterwards.
fn quintic_line(
    a: Vector2<f64>,
    b: Vector2<f64>,
    duration_s: f64,
) -> impl Fn(f64) -> CartesianReference<f64> {
    move |t: f64| {
        let tau = (t / duration_s).clamp(0.0, 1.0);
        let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let sd = 30.0 * tau * tau * (1.0 - tau).powi(2) / duration_s;
        let sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration_s * duration_s);
        let d = b - a;
        CartesianReference {
            position_m: a + d * s,
            velocity_m_s: d * sd,
            acceleration_m_s2: d * sdd,
        }
    }
}

/// Rigid inverse kinematics of the two-link arm (link lengths 0.5 m), elbow-up branch (θ₂ > 0).
fn rigid_ik(x: &Vector2<f64>) -> Vector2<f64> {
    let (l1, l2) = (0.5, 0.5);
    let c2 = ((x.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = c2.acos();
    let t1 = x.y.atan2(x.x) - (l2 * t2.sin()).atan2(l1 + l2 * c2);
    Vector2::new(t1, t2)
}

/// The baseline: a joint-space PD on the rigid inverse kinematics of the same path,
/// u = K_P (θ_d − θ) + K_D (θ̇_d − θ̇), θ_d = IK₀(x_d), θ̇_d = J_θ⁻¹(θ_d) ẋ_d, with the gains the
/// Cartesian law presents at the start, K_P = J_θᵀ K_p J_θ, K_D = J_θᵀ K_v J_θ (equal gains).
struct RigidJointPd<P> {
    arm: TwoLinkFlexibleArm<f64>,
    kp: Matrix2<f64>,
    kd: Matrix2<f64>,
    path: P,
}

impl<P: CartesianPath<f64>> ControlLaw<f64, 2> for RigidJointPd<P> {
    type Sensors = TipSensors<f64>;
    type State = ();
    type Terms = ();
    fn initial_state(&self) {}
    fn update(&self, _: &mut (), t: f64, s: &TipSensors<f64>) -> Output<f64, 2, ()> {
        let r = self.path.sample(t);
        let theta_d = rigid_ik(&r.position_m);
        let q_d =
            SVector::<f64, 6>::from_column_slice(&[theta_d[0], theta_d[1], 0.0, 0.0, 0.0, 0.0]);
        let jac: Matrix2<f64> = self
            .arm
            .rigid_tip_kinematics(&q_d, &SVector::zeros())
            .jacobian
            .fixed_columns::<2>(0)
            .into_owned();
        let rate_d = jac.try_inverse().expect("regular along the path") * r.velocity_m_s;
        let u = self.kp * (theta_d - s.theta_rad) + self.kd * (rate_d - s.theta_rate_rad_s);
        TorqueLimits::unlimited().output(u, ())
    }
}

fn start_jacobian(arm: &TwoLinkFlexibleArm<f64>) -> SMatrix<f64, 2, 2> {
    arm.rigid_tip_kinematics(&start().q, &SVector::zeros())
        .jacobian
        .fixed_columns::<2>(0)
        .into_owned()
}

fn max_tip_error<Terms>(
    arm: &TwoLinkFlexibleArm<f64>,
    trace: &Trace<f64, 6, 2, Terms>,
    path: &impl Fn(f64) -> CartesianReference<f64>,
) -> (f64, f64) {
    let errs: Vec<f64> = trace
        .t
        .iter()
        .zip(&trace.state)
        .map(|(t, s)| (arm.tip_position(&s.q) - path(*t).position_m).norm())
        .collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    (errs.iter().copied().fold(0.0, f64::max), rms)
}

#[test]
fn tracking_a_quintic_line_beats_the_rigid_joint_pd() {
    let arm = horizontal_arm();
    let a = arm.tip_position(&start().q);
    let b = Vector2::new(SET_POINT[0], SET_POINT[1]);
    let duration = 1.5;
    let path = quintic_line(a, b, duration);
    let seconds = 3.0;

    let mut cartesian = Vec::new();
    for epsilon in [0.0, 0.5] {
        let law = CheongChungYoum::new(
            horizontal_arm(),
            gains(epsilon),
            PathFn(quintic_line(a, b, duration)),
            TorqueLimits::unlimited(),
        )
        .expect("valid gains");
        let trace = simulate(&law, seconds);
        assert!(trace.terms.iter().all(|t| t.feedforward_available));
        let (max_e, rms) = max_tip_error(&arm, &trace, &path);
        let fin = (arm.tip_position(&trace.final_state.q) - b).norm();
        println!(
            "eq. 6, ε = {epsilon}: max tip error {max_e:.3e} m, rms {rms:.3e} m, final {fin:.2e} m"
        );
        cartesian.push((max_e, rms, fin));
    }

    let jac = start_jacobian(&arm);
    let kp = Matrix2::from_diagonal(&Vector2::new(KP, KP));
    let kv = Matrix2::from_diagonal(&Vector2::new(KV, KV));
    let baseline = RigidJointPd {
        arm: horizontal_arm(),
        kp: jac.transpose() * kp * jac,
        kd: jac.transpose() * kv * jac,
        path: PathFn(quintic_line(a, b, duration)),
    };
    let trace = simulate(&baseline, seconds);
    let (max_b, rms_b) = max_tip_error(&arm, &trace, &path);
    println!("rigid-joint PD: max tip error {max_b:.3e} m, rms {rms_b:.3e} m");

    for (max_e, _, fin) in &cartesian {
        // Bounded (Theorem 2): measured 1.45 cm during the 28 cm move, and back on the end
        // point once the path stops.
        assert!(*max_e < 0.02, "tracking error {max_e}");
        assert!(*fin < 1e-3, "final error {fin}");
        assert!(
            *max_e < max_b,
            "Cartesian {max_e} not below rigid-joint PD {max_b}"
        );
    }
}
