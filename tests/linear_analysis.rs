//! Linear analysis (src/linear): equilibria, exact linearization against closed forms and
//! central differences, the discrete closed loop against the nonlinear simulation, closed-loop
//! poles of the shipped experiments, modes.

use flexarm::ctrl::{ControlLaw, StateVector};
use flexarm::dyn_core::models::elastic_joint::SingleLinkElasticJoint;
use flexarm::dyn_core::models::two_segment::TwoSegmentParams;
use flexarm::dyn_core::nalgebra::{DMatrix, DVector, SVector};
use flexarm::dyn_core::shape::LinkShapes;
use flexarm::dyn_core::{Plant, State};
use flexarm::families::{Experiment, Visit};
use flexarm::linear::{self, At, Joints, LinearModel};
use flexarm::sensors::SensorChannels;
use flexarm::{experiment, shipped, Scenario};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_6};

fn scenario(name: &str) -> Scenario {
    shipped::scenario(name).unwrap()
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn two_segment_linearization_equals_seed_002_linear_model_entry_by_entry() {
    // Seed 002 eq. 19 linearized at x = 0: B(0) = [[a + 2c, b + c], [b + c, b]],
    // a = 5mℓ²/24, b = mℓ²/24, c = mℓ²/16; K = diag(0, k), D = diag(d₁, d₂); u on θ.
    let p = TwoSegmentParams::<f64>::paper();
    let ml2 = p.mass_kg * p.length_m * p.length_m;
    let (a, b, c) = (5.0 * ml2 / 24.0, ml2 / 24.0, ml2 / 16.0);
    let m0 = DMatrix::from_row_slice(2, 2, &[a + 2.0 * c, b + c, b + c, b]);
    let minv = m0.clone().try_inverse().unwrap();
    let k = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, p.stiffness_nm_per_rad]);
    let d = DMatrix::from_row_slice(
        2,
        2,
        &[
            p.joint_damping_nms_per_rad,
            0.0,
            0.0,
            p.spring_damping_nms_per_rad,
        ],
    );
    let mut a_paper = DMatrix::zeros(4, 4);
    a_paper
        .view_mut((0, 2), (2, 2))
        .copy_from(&DMatrix::identity(2, 2));
    a_paper.view_mut((2, 0), (2, 2)).copy_from(&(-&minv * k));
    a_paper.view_mut((2, 2), (2, 2)).copy_from(&(-&minv * d));
    let mut b_paper = DMatrix::zeros(4, 1);
    b_paper.view_mut((2, 0), (2, 1)).copy_from(&minv.column(0));

    let m = linear::linearize(
        &scenario("deluca_lanari_ulivi_linear"),
        &At::Pose(vec![0.0]),
        None,
        false,
    )
    .unwrap();
    assert_eq!(
        m.state_names,
        ["theta", "delta", "theta_rate", "delta_rate"]
    );
    for i in 0..4 {
        for j in 0..4 {
            let (ours, paper) = (m.a[(i, j)], a_paper[(i, j)]);
            assert!(
                (ours - paper).abs() <= 1e-12 * paper.abs().max(1.0),
                "A[{i},{j}] {ours} vs {paper}"
            );
        }
        assert!(
            (m.b[(i, 0)] - b_paper[(i, 0)]).abs() <= 1e-12 * b_paper.amax(),
            "B[{i}]"
        );
    }
    // And the controller's own closed form (output_regulation::RegulatorModel::linearized).
    let model = flexarm::ctrl::laws::output_regulation::RegulatorModel::from_arm(
        &flexarm::dyn_core::models::two_segment::TwoSegmentArm::paper(),
    )
    .unwrap();
    let (ar, br) = model.linearized();
    let ar = DMatrix::from_fn(4, 4, |i, j| ar[(i, j)]);
    assert!(rel(&m.a, &ar) < 1e-12, "{}", rel(&m.a, &ar));
    assert!((m.b[(3, 0)] - br[3]).abs() < 1e-12 * br[3].abs());
    // The output y = θ + δ/2 (seed 002 eq. 20) is the tip angle's linearization.
    let y = linear::linearize(
        &scenario("deluca_lanari_ulivi_linear"),
        &At::Pose(vec![0.0]),
        Some(&["tip_angle".to_string()]),
        false,
    )
    .unwrap();
    assert!(
        (y.c[(0, 0)] - 1.0).abs() < 1e-12 && (y.c[(0, 1)] - 0.5).abs() < 1e-12,
        "{}",
        y.c
    );
}

#[test]
fn single_elastic_joint_hanging_frequencies_are_the_closed_form_roots() {
    // I q̈ + MgL sin q + k(q − θ) = 0, J θ̈ + k(θ − q) = u: about q = θ = 0 with u = 0,
    // I J ω⁴ − (k(I + J) + J MgL) ω² + k MgL = 0.
    let arm = SingleLinkElasticJoint::<f64>::nominal();
    let l = arm.links();
    let (i, mgl) = (
        l.inertia_kg_m2(),
        l.mass_kg() * l.gravity_m_s2() * l.com_distance_m(),
    );
    let (j, k) = (
        arm.joints()[0].motor_inertia_kg_m2,
        arm.joints()[0].stiffness_nm_per_rad,
    );
    let (qa, qb, qc) = (i * j, -(k * (i + j) + j * mgl), k * mgl);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let w2 = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)];
    let tau = 2.0 * std::f64::consts::PI;
    let md = linear::modes(
        &scenario("taghirad_khosravi_spong_nominal"),
        &At::Pose(vec![0.0]),
        Joints::Free,
    )
    .unwrap();
    assert_eq!(md.frequency_hz.len(), 2);
    for (ours, w2) in md.frequency_hz.iter().zip(w2) {
        let expect = w2.sqrt() / tau;
        assert!((ours - expect).abs() <= 1e-9 * expect, "{ours} vs {expect}");
    }
    // Clamped motor: the link alone on the spring and gravity, ω² = (k + MgL)/I.
    let clamped = linear::modes(
        &scenario("taghirad_khosravi_spong_nominal"),
        &At::Pose(vec![0.0]),
        Joints::Clamped,
    )
    .unwrap();
    let expect = ((k + mgl) / i).sqrt() / tau;
    assert!((clamped.frequency_hz[0] - expect).abs() <= 1e-9 * expect);
    // The equilibrium at a 30° pose: the motor winds the spring by MgL sin q / k, and holds
    // u = MgL sin q.
    let m = linear::linearize(
        &scenario("taghirad_khosravi_spong_nominal"),
        &At::Pose(vec![FRAC_PI_6]),
        None,
        false,
    )
    .unwrap();
    let op = &m.operating_point;
    assert!(
        (op.q[1] - (FRAC_PI_6 + mgl * FRAC_PI_6.sin() / k)).abs() < 1e-12,
        "{:?}",
        op.q
    );
    assert!((op.u[0] - mgl * FRAC_PI_6.sin()).abs() < 1e-12);
}

/// Central differences of the f64 plant's forward dynamics at the operating point.
struct CentralDifferences<'a>(&'a LinearModel);

impl Visit<f64> for CentralDifferences<'_> {
    type Output = (DMatrix<f64>, DMatrix<f64>);
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<f64, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<f64, N, U> + LinkShapes<f64, N> + Send + 'static,
        L: ControlLaw<f64, U> + Send + 'static,
        L::Sensors: SensorChannels<f64> + Send,
        L::State: StateVector<f64> + Send,
    {
        let op = &self.0.operating_point;
        let x0: Vec<f64> = op.q.iter().chain(&op.qd).chain(&op.u).copied().collect();
        let f = |x: &[f64]| -> DVector<f64> {
            let q = SVector::<f64, N>::from_column_slice(&x[..N]);
            let qd = SVector::<f64, N>::from_column_slice(&x[N..2 * N]);
            let u = SVector::<f64, U>::from_column_slice(&x[2 * N..]);
            let acc = e.closed_loop.plant.forward_dynamics(&q, &qd, &u).unwrap();
            DVector::from_iterator(2 * N, qd.iter().chain(acc.iter()).copied())
        };
        let mut jac = DMatrix::zeros(2 * N, 2 * N + U);
        for k in 0..x0.len() {
            // Rates get a smaller step: the tanh friction turns over within v_s of 0.
            let h = if (N..2 * N).contains(&k) { 1e-8 } else { 1e-6 } * (1.0 + x0[k].abs());
            let (mut xp, mut xm) = (x0.clone(), x0.clone());
            xp[k] += h;
            xm[k] -= h;
            jac.set_column(k, &((f(&xp) - f(&xm)) / (2.0 * h)));
        }
        (
            jac.view((0, 0), (2 * N, 2 * N)).into_owned(),
            jac.view((0, 2 * N), (2 * N, U)).into_owned(),
        )
    }
}

#[test]
fn exact_derivatives_agree_with_central_differences_on_every_model() {
    // One scenario per model: two-link flexible arm under gravity, one-link flexible arm with
    // joint friction, two-segment arm, single and two-link elastic joints; at a pose away from
    // the straight configuration so that every coupling is non-zero.
    for (name, pose) in [
        ("deluca_siciliano_eq8", vec![-1.2, 0.7]),
        ("feliu_joint_pd", vec![0.3]),
        ("deluca_lanari_ulivi_linear", vec![0.4]),
        ("taghirad_khosravi_spong_nominal", vec![0.6]),
        ("taghirad_khosravi_two_link_composite", vec![0.5, 1.1]),
    ] {
        let s = scenario(name);
        let m = linear::linearize(&s, &At::Pose(pose), None, false).unwrap();
        let (a_fd, b_fd) = flexarm::families::build::<f64, _>(
            &s,
            &flexarm::setup::Setup::new(&s).unwrap(),
            CentralDifferences(&m),
        )
        .unwrap();
        // Relative to each column's scale (a column of A mixes rad/s² per rad and per m).
        for j in 0..m.a.ncols() {
            let scale = m.a.column(j).amax().max(1e-12);
            let err = (m.a.column(j) - a_fd.column(j)).amax() / scale;
            assert!(
                err < 1e-7,
                "{name}: A column {j} ({}) differs by {err:e}",
                m.state_names[j]
            );
        }
        let err = rel(&b_fd, &m.b);
        assert!(err < 1e-7, "{name}: B differs by {err:e}");
    }
}

/// Steps the f64 closed loop from `start` and records q.
struct RunFrom(Vec<f64>, usize);

impl Visit<f64> for RunFrom {
    type Output = Vec<Vec<f64>>;
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        mut e: Experiment<f64, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<f64, N, U> + LinkShapes<f64, N> + Send + 'static,
        L: ControlLaw<f64, U> + Send + 'static,
        L::Sensors: SensorChannels<f64> + Send,
        L::State: StateVector<f64> + Send,
    {
        let lp = &mut e.closed_loop;
        lp.set_state(State::new(
            SVector::from_column_slice(&self.0[..N]),
            SVector::from_column_slice(&self.0[N..2 * N]),
        ));
        (0..self.1)
            .map(|_| {
                lp.step().unwrap();
                lp.state
                    .q
                    .iter()
                    .chain(lp.state.qd.iter())
                    .copied()
                    .collect()
            })
            .collect()
    }
}

#[test]
fn linear_closed_loop_predicts_a_small_perturbation_of_the_nonlinear_one() {
    // De Luca–Siciliano eq. 8 at its set point: θ₁ moved by 1e-4 rad, 2 s at 1 kHz, by the
    // nonlinear loop and by the discrete linear closed loop.
    let s = scenario("deluca_siciliano_eq8");
    let m = linear::linearize(&s, &At::Final, None, true).unwrap();
    assert_eq!(m.a.nrows(), 12, "no law state");
    let op = &m.operating_point;
    let mut x0: Vec<f64> = op.q.iter().chain(&op.qd).copied().collect();
    x0[0] += 1e-4;
    let nonlinear =
        experiment::visit_shipped::<f64, _>("deluca_siciliano_eq8", RunFrom(x0, 2000)).unwrap();
    let mut z = DVector::zeros(12);
    z[0] = 1e-4;
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for row in &nonlinear {
        z = &m.a * z;
        for i in 0..12 {
            let base = if i < 6 { op.q[i] } else { op.qd[i - 6] };
            worst = worst.max((row[i] - base - z[i]).abs());
            peak = peak.max(z[i].abs());
        }
    }
    assert!(worst < 1e-3 * peak, "worst {worst:e} vs peak {peak:e}");
    // And the zero-order-hold model against the Jacobian of one simulated period: with the
    // scenario's one RK4 step they differ by RK4's truncation error ((ωh)⁵/120 ≈ 1e-5 for
    // the 42 Hz mode); with 16 sub-steps by 16⁻⁴ of it.
    let sim = linear::simulated_period_jacobian(&s, &At::Final).unwrap();
    let coarse = rel(&sim, &m.a);
    let mut fine = s.clone();
    fine.substeps = 16;
    let sim = linear::simulated_period_jacobian(&fine, &At::Final).unwrap();
    let err = rel(&sim, &m.a);
    assert!(
        err < 1e-9 && err < coarse / 1e3,
        "ZOH vs simulated period: {err:e} (1 sub-step: {coarse:e})"
    );
}

#[test]
fn closed_loop_poles_predict_which_shipped_experiments_converge() {
    let mut table = Vec::new();
    use flexarm::scenario::{ReferenceSpec, SetPointSpec};
    for name in shipped::names() {
        let mut s = scenario(name);
        // A loop on an estimate reads quantized, seeded-noise sensors: not a differentiable map
        // of the state, so its linearization is not this table's (its observer's error dynamics
        // are checked by tests/observer.rs; its runs by tests/estimator.rs).
        if s.estimator.is_some() {
            continue;
        }
        // A loop tracking a sinusoid has no equilibrium (the analysis says so, below); its
        // feedback is judged holding the sinusoid's offset instead.
        // Likewise the exponential references still moving at the end (seed 004's eq. 88 at
        // 10 s: e^{−10/1.2} of 9.4 rad), held at their final value.
        let held = match &s.reference {
            Some(ReferenceSpec::Sinusoid(r)) => Some(
                r.offset
                    .clone()
                    .unwrap_or_else(|| vec![0.0; r.amplitude.len()]),
            ),
            Some(ReferenceSpec::Exponential(r)) => Some(r.final_value.clone()),
            _ => None,
        };
        if let Some(position) = held {
            let moving = linear::linearize(&s, &At::Final, Some(&[]), true).unwrap_err();
            assert!(
                moving.message.contains("no closed-loop equilibrium"),
                "{name}: {moving}"
            );
            s.reference = Some(ReferenceSpec::SetPoint(SetPointSpec { position }));
        }
        // The inversion law and the rigid laws diverge in simulation; the nested loops hunt
        // about their set point (feliu_nested_loops_hunts_as_its_linearization_predicts).
        let unstable =
            name.contains("inversion") || name.contains("_rigid") || name == "feliu_nested_loops";
        // Prescribed motion (the spin-up beam) has no feedback and no equilibrium while the
        // hub spins: the fixed point the analysis finds is the beam at rest with the hub's
        // acceleration input zero, where the undamped beam's modes sit on the unit circle,
        // stiffened or not (the spin-up's divergence is an effect of the rate, which a
        // linearization at rest does not see; tests/prescribed_motion.rs checks the runs).
        let prescribed = matches!(
            s.controller.law,
            flexarm::scenario::ControllerSpec::Prescribed(_)
        );
        match linear::linearize(&s, &At::Final, Some(&[]), true) {
            Ok(m) if prescribed => {
                let radius = m.spectral_abscissa();
                table.push(format!("{name}: max |z| = {radius:.6}"));
                assert!(
                    (radius - 1.0).abs() < 1e-9,
                    "{name}: max |z| {radius} should be 1"
                );
            }
            Ok(m) => {
                let radius = m.spectral_abscissa();
                table.push(format!("{name}: max |z| = {radius:.6}"));
                if unstable {
                    assert!(radius > 1.0, "{name}: max |z| {radius} should exceed 1");
                } else {
                    assert!(radius < 1.0, "{name}: max |z| {radius} should be < 1");
                }
            }
            Err(e) => {
                // Tracking experiments whose reference still moves at the end have no
                // equilibrium to linearize about; the error says so.
                table.push(format!("{name}: {e}"));
                assert!(
                    e.path == "linearize.at" && e.message.contains("no closed-loop equilibrium"),
                    "{name}: {e}"
                );
                assert!(
                    !unstable,
                    "{name}: an unstable loop must be linearized, got {e}"
                );
            }
        }
    }
    println!("{}", table.join("\n"));
}

#[test]
fn clamped_one_link_modes_are_the_links_own_assumed_modes() {
    // With the joint clamped, the Feliu arm's coupled modes are the clamped-mass modes the
    // model's assumed modes are built from (ω_j of the link's frequency equation).
    let s = scenario("feliu_joint_pd");
    let md = linear::modes(&s, &At::Initial, Joints::Clamped).unwrap();
    let arm = flexarm::dyn_core::models::flexible_link::FlexibleLinkArm::<f64, 1, 2, 3>::new(
        flexarm::dyn_core::models::flexible_link::FlexibleArmParams::feliu_light_arm(),
    )
    .unwrap();
    let omega = arm.modes()[0].omega_rad_s;
    for (f, w) in md.frequency_hz.iter().zip(omega.iter()) {
        let expect = w / (2.0 * std::f64::consts::PI);
        assert!((f - expect).abs() < 1e-9 * expect, "{f} vs {expect}");
    }
    // Free joint: one rigid-body mode (no gravity, no spring on the hub) and higher
    // frequencies than clamped (the hub moves with the beam).
    let free = linear::modes(&s, &At::Initial, Joints::Free).unwrap();
    assert_eq!(free.rigid_body_modes, 1);
    assert!(free.frequency_hz[0] > md.frequency_hz[0]);
}

#[test]
fn assembled_two_link_modes_are_not_the_per_link_frequencies() {
    // Seed 001's per-link assumed-mode frequencies are 1.40 / 5.10 / 5.21 / 32.46 Hz; the
    // assembled arm clamped at θ₂ = 0 and 90° has others, and they move with the elbow.
    let s = scenario("deluca_siciliano_eq8");
    let at0 = linear::modes(&s, &At::Pose(vec![-FRAC_PI_2, 0.0]), Joints::Clamped).unwrap();
    let at90 = linear::modes(&s, &At::Pose(vec![-FRAC_PI_2, FRAC_PI_2]), Joints::Clamped).unwrap();
    assert_eq!(at0.frequency_hz.len(), 4);
    for (a, b) in at0.frequency_hz.iter().zip(&at90.frequency_hz) {
        assert!(*a > 0.0 && *b > 0.0);
    }
    assert!(
        (at0.frequency_hz[0] - 1.40).abs() > 0.05,
        "{:?}",
        at0.frequency_hz
    );
    assert!(
        (at0.frequency_hz[0] - at90.frequency_hz[0]).abs() > 0.01,
        "{:?} {:?}",
        at0.frequency_hz,
        at90.frequency_hz
    );
    println!(
        "clamped θ₂ = 0: {:?}\nclamped θ₂ = 90°: {:?}",
        at0.frequency_hz, at90.frequency_hz
    );
}

#[test]
fn strain_outputs_are_the_modes_curvature() {
    let s = scenario("deluca_siciliano_eq8");
    let names: Vec<String> = ["curvature1@0", "moment1@0", "curvature2@0.25", "tip_y"]
        .iter()
        .map(|n| n.to_string())
        .collect();
    let m = linear::linearize(&s, &At::Pose(vec![-FRAC_PI_2, 0.3]), Some(&names), false).unwrap();
    let arm = flexarm::dyn_core::models::flexible_link::TwoLinkFlexibleArm::<f64>::new(
        flexarm::dyn_core::models::flexible_link::FlexibleArmParams::de_luca_siciliano(),
    )
    .unwrap();
    let kappa = arm.modes()[0].curvatures_at(0.0);
    let ei = arm.params().links[0].flexural_rigidity_nm2;
    // q = (θ₁, θ₂, δ₁₁, δ₁₂, δ₂₁, δ₂₂): the root curvature reads δ₁ only.
    assert_eq!(m.c[(0, 2)], kappa[0]);
    assert_eq!(m.c[(0, 3)], kappa[1]);
    assert_eq!(m.c[(0, 0)], 0.0);
    assert!((m.c[(1, 2)] - ei * kappa[0]).abs() < 1e-12 * (ei * kappa[0]).abs());
    assert!(m.c[(2, 2)] == 0.0 && m.c[(2, 4)] != 0.0);
    // tip_y against a central difference of the tip position in θ₁.
    let q = SVector::<f64, 6>::from_column_slice(&m.operating_point.q);
    let h = 1e-6;
    let (mut qp, mut qm) = (q, q);
    qp[0] += h;
    qm[0] -= h;
    let fd = (arm.tip_position(&qp).y - arm.tip_position(&qm).y) / (2.0 * h);
    assert!((m.c[(3, 0)] - fd).abs() < 1e-8, "{} vs {fd}", m.c[(3, 0)]);
}

#[test]
fn bad_requests_name_the_field() {
    let s = scenario("deluca_siciliano_eq8");
    let e = linear::linearize(
        &s,
        &At::Initial,
        Some(&["theta1".into(), "tip_z".into()]),
        false,
    )
    .unwrap_err();
    assert_eq!(e.path, "linearize.outputs[1]");
    assert!(e.message.contains("tip_z"), "{e}");
    let e =
        linear::linearize(&s, &At::Initial, Some(&["curvature3@0.1".into()]), false).unwrap_err();
    assert!(
        e.path == "linearize.outputs[0]" && e.message.contains("1 ..= 2"),
        "{e}"
    );
    let e = linear::linearize(&s, &At::Initial, Some(&["curvature1@9".into()]), false).unwrap_err();
    assert!(e.message.contains("on the link"), "{e}");
    let e = linear::linearize(&s, &At::Pose(vec![0.1, 0.2, 0.3]), None, false).unwrap_err();
    assert_eq!(e.path, "linearize.at");
    let e = linear::linearize(
        &scenario("deluca_lanari_ulivi_linear"),
        &At::Initial,
        Some(&["moment1@0.1".into()]),
        false,
    )
    .unwrap_err();
    assert!(e.message.contains("rigid"), "{e}");
}

/// Steps the shipped f64 loop for `periods` and records θ₁.
struct FirstCoordinate(usize);

impl Visit<f64> for FirstCoordinate {
    type Output = Vec<f64>;
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        mut e: Experiment<f64, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<f64, N, U> + LinkShapes<f64, N> + Send + 'static,
        L: ControlLaw<f64, U> + Send + 'static,
        L::Sensors: SensorChannels<f64> + Send,
        L::State: StateVector<f64> + Send,
    {
        (0..self.0)
            .map(|_| {
                e.closed_loop.step().unwrap();
                e.closed_loop.state.q[0]
            })
            .collect()
    }
}

#[test]
fn feliu_nested_loops_hunts_as_its_linearization_predicts() {
    // The loop linearized at its set point (the tanh friction's slope F_c/v_s at rest makes the
    // hub all but locked) has a pair |z| = 1.0015 at 2.86 Hz: the PID's integral against the
    // stuck hub. The nonlinear run does not settle: after the move it keeps a ≈ 1e-4 rad
    // oscillation of the joint that neither grows nor decays — a friction limit cycle.
    let s = scenario("feliu_nested_loops");
    let m = linear::linearize(&s, &At::Final, Some(&[]), true).unwrap();
    let worst = m
        .poles()
        .into_iter()
        .max_by(|a, b| a.value.norm().total_cmp(&b.value.norm()))
        .unwrap();
    assert!(
        worst.value.norm() > 1.0 && (worst.frequency_hz - 2.86).abs() < 0.05,
        "{worst:?}"
    );
    let theta =
        experiment::visit_shipped::<f64, _>("feliu_nested_loops", FirstCoordinate(10_000)).unwrap();
    let set = m.operating_point.q[0];
    let amp = |a: usize, b: usize| {
        theta[a..b]
            .iter()
            .map(|t| (t - set).abs())
            .fold(0.0f64, f64::max)
    };
    let (late, later) = (amp(4000, 5000), amp(9000, 10_000));
    assert!(
        late > 1e-5 && later > 0.5 * late && later < 2.0 * late,
        "{late:e} {later:e}"
    );
}
