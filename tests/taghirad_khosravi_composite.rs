//! Closed-loop experiments of Taghirad–Khosravi (seed 004 §6): the rigid-model law alone,
//! Spong's composite law and the robust composite law on the single-link arm (Table 1,
//! `q_d = 2 sin 8t` and 20 rad/s) and on the two-link arm (eq. 85–88, torque saturation,
//! ±50 % parameter variation).
//!
//! Every run: control at 1 kHz (zero-order hold), the plant integrated with RK4 in 8 fixed
//! sub-steps per control period, from the zero state (all angles and rates 0, springs relaxed).
//! The controllers always carry the **nominal** parameters; only the plant changes.
//!
//! Error norms, on the link-angle tracking error `e_k = q_d(t_k) − q_link(t_k)` sampled at the
//! control instants `t_k = k · 1 ms`, `k = 0 … N−1` over the whole run (10 s unless stated):
//! - `inf`: `max_k |e_k|` (rad);
//! - `two_sampled`: `sqrt(Σ_k e_k²)` over the 1 kHz samples (rad; grows like √(sample rate));
//! - `two_time`: `sqrt(Σ_k e_k² · 1 ms)`, the L² norm over time (rad·√s).
//!
//! For the two-link arm the error at a sample is the Euclidean norm over both joints.

mod common;

use flexarm::closed_loop::{run, LoopTiming, Trace};
use flexarm::ctrl::laws::elastic_joint_composite::{
    CompositeParts, CompositeTerms, ControllerModel, ElasticJointComposite, FastGains, JointSensors,
    RigidLaw,
};
use flexarm::ctrl::trajectory::{ExponentialReference, Sinusoid, Trajectory};
use flexarm::ctrl::{ControlLaw, TorqueLimits};
use flexarm::dyn_core::models::elastic_joint::{
    ElasticJointRobot, JointParams, PendulumLink, PlanarLinkParams, PlanarTwoLink,
    SingleLinkElasticJoint, TwoLinkElasticJoint,
};
use flexarm::dyn_core::nalgebra::{SVector, Vector1, Vector2};
use flexarm::dyn_core::{Method, Plant, State};

const PERIOD_S: f64 = 1e-3;
const SUBSTEPS: usize = 8;

fn timing(duration_s: f64) -> LoopTiming<f64> {
    LoopTiming {
        control_period_s: PERIOD_S,
        substeps: SUBSTEPS,
        method: Method::Rk4,
        steps: (duration_s / PERIOD_S).round() as usize,
    }
}

/// Tracking-error norms of a run (see the file header for the definitions).
#[derive(Debug, Clone, Copy)]
struct Norms {
    inf: f64,
    two_sampled: f64,
    two_time: f64,
    /// max_k |e_k| over t_k ≥ `after_s`.
    inf_after: f64,
    /// max |u| applied.
    torque_inf: f64,
    /// fraction of samples with a clipped command.
    samples: usize,
}

fn norms<const N: usize, const L: usize, Tm>(
    trace: &Trace<f64, N, L, Tm>,
    reference: &impl Trajectory<f64, L>,
    after_s: f64,
) -> Norms {
    let mut out = Norms {
        inf: 0.0,
        two_sampled: 0.0,
        two_time: 0.0,
        inf_after: 0.0,
        torque_inf: 0.0,
        samples: trace.t.len(),
    };
    let mut sum = 0.0;
    for ((t, s), u) in trace.t.iter().zip(&trace.state).zip(&trace.torque) {
        let qd = reference.sample(*t).position();
        let e: f64 = (0..L)
            .map(|i| (qd[i] - s.q[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        sum += e * e;
        out.inf = out.inf.max(e);
        if *t >= after_s - 1e-12 {
            out.inf_after = out.inf_after.max(e);
        }
        out.torque_inf = out.torque_inf.max(u.abs().max());
    }
    out.two_sampled = sum.sqrt();
    out.two_time = (sum * PERIOD_S).sqrt();
    out
}

fn zero_state<const N: usize>() -> State<f64, N> {
    State::new(SVector::zeros(), SVector::zeros())
}

fn measure<const N: usize, const L: usize>(_t: f64, s: &State<f64, N>) -> JointSensors<f64, L> {
    JointSensors::from_state(&s.q, &s.qd)
}

// ---------------------------------------------------------------- single link (§6.1)

type SingleLaw = ElasticJointComposite<f64, PendulumLink<f64>, Sinusoid<f64, 1>, 1>;

fn nominal_single_model() -> ControllerModel<f64, PendulumLink<f64>, 1> {
    ControllerModel::from_robot(&SingleLinkElasticJoint::<f64>::nominal())
}

/// Spong's `u₀` (eq. 63–64). The paper does not print `a₁`, `a₂`; we use the robust PID's
/// proportional and rate gains per unit rigid inertia, `a₁ = 500/(I+J)`, `a₂ = 200/(I+J)` with
/// the nominal `I + J = 3`, so both slow laws have the same linear feedback.
fn spong_rigid() -> RigidLaw<f64, 1> {
    RigidLaw::ComputedTorque {
        kp: Vector1::new(500.0 / 3.0),
        kv: Vector1::new(200.0 / 3.0),
    }
}

/// The robust PID of §6.1: `u₀ = 200 ė + 500 e + 100 ∫e`.
fn robust_rigid() -> RigidLaw<f64, 1> {
    RigidLaw::Pid {
        kp: Vector1::new(500.0),
        kv: Vector1::new(200.0),
        ki: Vector1::new(100.0),
    }
}

fn single_law(
    rigid: RigidLaw<f64, 1>,
    parts: CompositeParts<f64, 1>,
    omega_rad_s: f64,
) -> SingleLaw {
    ElasticJointComposite::new(
        nominal_single_model(),
        rigid,
        parts,
        Sinusoid::zero_phase(2.0, omega_rad_s).unwrap(),
        TorqueLimits::unlimited(),
        PERIOD_S,
    )
    .unwrap()
}

/// Fast PD gains `(K_pf, K_vf)` on `dη/dt` or, `stretched`, on `dη/dτ` (τ = t/√ε, eq. 79).
fn fast<const L: usize>(kp: f64, kv: f64, stretched: bool) -> FastGains<f64, L> {
    if stretched {
        FastGains::stretched_time(kp, kv, &SVector::repeat(100.0))
    } else {
        FastGains::real_time(kp, kv)
    }
}

/// Spong's composite law, eq. 63–68 (fast gains 1, 1 of eq. 67).
fn spong(omega: f64, stretched: bool) -> SingleLaw {
    single_law(spong_rigid(), CompositeParts::composite(fast(1.0, 1.0, stretched)), omega)
}

/// The robust composite law of §6.1 (PID, eq. 37, 41, fast gains 5, 5).
fn robust(omega: f64, stretched: bool) -> SingleLaw {
    single_law(robust_rigid(), CompositeParts::composite(fast(5.0, 5.0, stretched)), omega)
}

fn run_single(
    plant: &SingleLinkElasticJoint<f64>,
    law: &SingleLaw,
    duration_s: f64,
) -> Trace<f64, 2, 1, CompositeTerms<f64, 1>> {
    run(plant, law, measure::<2, 1>, zero_state(), timing(duration_s))
}

fn single_norms(trace: &Trace<f64, 2, 1, CompositeTerms<f64, 1>>, omega: f64) -> Norms {
    norms(trace, &Sinusoid::<f64, 1>::zero_phase(2.0, omega).unwrap(), 3.0)
}

/// The rigid-model law alone: does it diverge (non-finite state), or does the error grow?
/// Returns (diverged_at, max error in each successive second).
fn rigid_alone_outcome(
    plant: &SingleLinkElasticJoint<f64>,
    rigid: RigidLaw<f64, 1>,
) -> (Option<f64>, Vec<f64>) {
    let law = single_law(rigid, CompositeParts::rigid_only(), 8.0);
    let trace = run_single(plant, &law, 10.0);
    let reference = Sinusoid::<f64, 1>::zero_phase(2.0, 8.0).unwrap();
    let mut per_second = vec![0.0f64; 10];
    for (t, s) in trace.t.iter().zip(&trace.state) {
        let e = (reference.sample(*t).position()[0] - s.q[0]).abs();
        let k = (*t as usize).min(9);
        per_second[k] = per_second[k].max(e);
    }
    (trace.diverged_at, per_second)
}

/// Max |e| in each second of a 10 s run of `u₀` alone; growth by ≥ 100× per second is taken as
/// "grows without bound" (the state is still finite at 10 s, so it does not "diverge" in the
/// sense of [`Trace::diverged_at`]).
fn assert_error_grows_without_bound(what: &str, outcome: (Option<f64>, Vec<f64>)) {
    let (diverged_at, per_second) = outcome;
    eprintln!("{what}: diverged_at = {diverged_at:?}, max |e| per second = {per_second:?}");
    assert_eq!(diverged_at, None, "{what}: state went non-finite within 10 s");
    for w in per_second.windows(2) {
        assert!(w[1] > 100.0 * w[0], "{what}: error not growing: {per_second:?}");
    }
    assert!(per_second[9] > 1e30, "{what}: {per_second:?}");
}

#[test]
fn single_link_rigid_law_alone_error_grows_without_bound() {
    // Seed 004 Fig. 2 (Spong's u₀, eq. 63) and Fig. 5 (robust PID u₀, eq. 43), nominal plant.
    let plant = SingleLinkElasticJoint::nominal();
    assert_error_grows_without_bound("Spong u0 alone", rigid_alone_outcome(&plant, spong_rigid()));
    assert_error_grows_without_bound("PID u0 alone", rigid_alone_outcome(&plant, robust_rigid()));
}

/// (Spong, robust) norms on `plant` at `omega` with the fast-rate reading `stretched`.
fn compare(plant: &SingleLinkElasticJoint<f64>, omega: f64, stretched: bool) -> (Norms, Norms) {
    let s = run_single(plant, &spong(omega, stretched), 10.0);
    let r = run_single(plant, &robust(omega, stretched), 10.0);
    assert_eq!(s.diverged_at, None);
    assert_eq!(r.diverged_at, None);
    (single_norms(&s, omega), single_norms(&r, omega))
}

#[test]
fn single_link_spong_composite_tracks_the_nominal_plant() {
    // Seed 004 Fig. 3: after the start-up transient (the arm starts at rest, q̇_d(0) = 16 rad/s).
    for stretched in [false, true] {
        let (spong, _) = compare(&SingleLinkElasticJoint::nominal(), 8.0, stretched);
        eprintln!("Spong nominal, stretched = {stretched}: {spong:?}");
        assert!(spong.inf_after < 0.02, "{spong:?}");
    }
}

#[test]
fn single_link_perturbed_real_time_fast_rate_robust_law_is_worse_than_spong() {
    // K_vf on dη/dt: the robust law has the LARGER error on the worst-case plant, contrary to
    // the paper's 2.93 / 0.447 vs 20.73 / 1.123.
    let (spong, robust) = compare(&SingleLinkElasticJoint::worst_case(), 8.0, false);
    eprintln!("worst case, real-time K_vf: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.two_time > spong.two_time, "{robust:?} vs {spong:?}");
    assert!(robust.inf > spong.inf, "{robust:?} vs {spong:?}");
    assert!(robust.inf_after > spong.inf_after, "{robust:?} vs {spong:?}");
}

#[test]
fn single_link_perturbed_stretched_time_fast_rate_robust_law_beats_spong_at_8_rad_s() {
    // K_vf on dη/dτ (eq. 79): the paper's ranking holds in every norm.
    let (spong, robust) = compare(&SingleLinkElasticJoint::worst_case(), 8.0, true);
    eprintln!("worst case, stretched K_vf: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.two_time < spong.two_time, "{robust:?} vs {spong:?}");
    assert!(robust.two_sampled < spong.two_sampled, "{robust:?} vs {spong:?}");
    assert!(robust.inf < spong.inf, "{robust:?} vs {spong:?}");
    assert!(robust.inf_after < spong.inf_after, "{robust:?} vs {spong:?}");
}

#[test]
fn single_link_perturbed_at_20_rad_s() {
    // Seed 004 Fig. 8 calls the robust law's tracking at 20 rad/s on the perturbed plant "quite
    // desirable". With K_vf on dη/dt neither law tracks: the steady error exceeds the 2 rad
    // amplitude itself. With K_vf on dη/dτ both stay bounded, but the robust law's steady error
    // exceeds a quarter of the amplitude and Spong's law does better in every norm.
    let plant = SingleLinkElasticJoint::worst_case();
    let (spong, robust) = compare(&plant, 20.0, false);
    eprintln!("20 rad/s worst case, dη/dt: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.inf_after > 2.0 && spong.inf_after > 2.0, "{robust:?} / {spong:?}");
    let (spong, robust) = compare(&plant, 20.0, true);
    eprintln!("20 rad/s worst case, dη/dτ: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.inf_after > 0.5 && robust.inf_after < 1.0, "{robust:?}");
    assert!(robust.two_time > spong.two_time, "{robust:?} vs {spong:?}");
    assert!(robust.inf_after > spong.inf_after, "{robust:?} vs {spong:?}");
}

#[test]
fn single_link_figures_table() {
    // Every figure of the report in one place (printed with --nocapture).
    for omega in [8.0, 20.0] {
        for stretched in [false, true] {
            for (name, plant) in [
                ("nominal", SingleLinkElasticJoint::<f64>::nominal()),
                ("worst", SingleLinkElasticJoint::<f64>::worst_case()),
            ] {
                for (law_name, law) in [
                    ("spong", spong(omega, stretched)),
                    ("robust", robust(omega, stretched)),
                ] {
                    let trace = run_single(&plant, &law, 10.0);
                    let n = single_norms(&trace, omega);
                    eprintln!(
                        "| {omega} | {} | {name} | {law_name} | {:.4} | {:.4} | {:.2} | {:.4} | {:.0} |",
                        if stretched { "dη/dτ" } else { "dη/dt" },
                        n.inf, n.two_time, n.two_sampled, n.inf_after, n.torque_inf
                    );
                    assert_eq!(trace.diverged_at, None);
                }
            }
        }
    }
}

// ---------------------------------------------------------------- two link (§6.2)

type TwoLaw = ElasticJointComposite<f64, PlanarTwoLink<f64>, ExponentialReference<f64, 2>, 2>;

const TWO_LINK_TORQUE_LIMIT_NM: f64 = 100.0;

fn two_law(parts: CompositeParts<f64, 2>) -> TwoLaw {
    ElasticJointComposite::new(
        ControllerModel::from_robot(&TwoLinkElasticJoint::<f64>::paper()),
        // eq. 85
        RigidLaw::Pid {
            kp: Vector2::new(500.0, 200.0),
            kv: Vector2::new(50.0, 50.0),
            ki: Vector2::new(50.0, 50.0),
        },
        parts,
        ExponentialReference::seed004_eq88(),
        TorqueLimits::symmetric(Vector2::repeat(TWO_LINK_TORQUE_LIMIT_NM)).unwrap(),
        PERIOD_S,
    )
    .unwrap()
}

fn run_two<P: Plant<f64, 4, 2>>(
    plant: &P,
    law: &TwoLaw,
    duration_s: f64,
) -> Trace<f64, 4, 2, CompositeTerms<f64, 2>> {
    run(plant, law, measure::<4, 2>, zero_state(), timing(duration_s))
}

#[test]
fn two_link_figures() {
    let plant = TwoLinkElasticJoint::<f64>::paper();
    let reference = ExponentialReference::<f64, 2>::seed004_eq88();
    for (name, parts) in [
        ("composite", CompositeParts::composite(fast(1.0, 1.0, false))),
        ("composite-stretched", CompositeParts::composite(fast(1.0, 1.0, true))),
        ("rigid", CompositeParts::rigid_only()),
    ] {
        let trace = run_two(&plant, &two_law(parts), 10.0);
        let n = norms(&trace, &reference, 3.0);
        let sat = trace
            .terms
            .iter()
            .zip(&trace.torque)
            .filter(|(tm, u)| {
                let un = tm.rigid + tm.corrective + tm.fast;
                (un - **u).abs().max() > 0.0
            })
            .count();
        eprintln!(
            "two-link {name}: div={:?} inf={:.4} inf_after3={:.5} two_t={:.4} |u|max={:.1} saturated samples={sat}",
            trace.diverged_at, n.inf, n.inf_after, n.two_time, n.torque_inf
        );
    }
}

fn perturbed_two_link(s: &mut common::Sampler) -> TwoLinkElasticJoint<f64> {
    let mut f = || s.uniform(0.5, 1.5);
    let links = [
        PlanarLinkParams {
            mass_kg: f(),
            length_m: f(),
            com_distance_m: 0.5 * f(),
            inertia_kg_m2: f(),
        },
        PlanarLinkParams {
            mass_kg: f(),
            length_m: f(),
            com_distance_m: 0.5 * f(),
            inertia_kg_m2: f(),
        },
    ];
    let joints = [JointParams::undamped(100.0, f()), JointParams::undamped(100.0, f())];
    ElasticJointRobot::new(PlanarTwoLink::new(links, 9.8).unwrap(), joints).unwrap()
}

#[test]
fn two_link_random_variation() {
    let mut s = common::Sampler::new(4);
    let law = two_law(CompositeParts::composite(fast(1.0, 1.0, false)));
    let reference = ExponentialReference::<f64, 2>::seed004_eq88();
    let mut worst = (0.0f64, 0.0f64);
    let mut diverged = 0;
    for _ in 0..100 {
        let plant = perturbed_two_link(&mut s);
        let trace = run_two(&plant, &law, 10.0);
        if trace.diverged_at.is_some() {
            diverged += 1;
            continue;
        }
        let n = norms(&trace, &reference, 3.0);
        worst.0 = worst.0.max(n.inf);
        worst.1 = worst.1.max(n.inf_after);
    }
    eprintln!("two-link ±50 %: diverged {diverged}/100, worst inf {:.4}, worst after 3 s {:.5}", worst.0, worst.1);
}

#[allow(dead_code)]
fn unused<L: ControlLaw<f64, 1>>(_l: L) {}
