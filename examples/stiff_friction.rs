//! Where the implicit-friction step pays: the two-segment arm (seed 002) with tanh Coulomb
//! friction on its joint, F_c = 0.1 N m, held at half the breakaway torque from rest for 1 s at
//! a 1 ms control period, for a range of velocity scales v_s (smaller v_s: a joint that "holds"
//! better, a stiffer friction slope F_c/v_s). For each v_s and each method (RK4,
//! `Method::ImexFriction`) it finds the fewest sub-steps per period (1, 2, 4, …) whose run stays
//! within 1e-6 rad (and 1e-3 rad/s) of a converged reference (RK4 at 4096 sub-steps), and
//! prints one JSON line per v_s: those counts, the IMEX stage stiffness κ at one sub-step (the
//! IMEX count is raised to what keeps κ within the Newton rating), and the explicit plant
//! evaluations per period (4 per RK4 sub-step, 6 per IMEX sub-step, which also solves six
//! inverse-mass columns and runs 30 Newton iterations). Deterministic: no timing here
//! (per-step costs are in `cargo bench --bench models`: on this arm an IMEX step costs
//! ≈ 1.8 RK4 steps).
//!
//! `cargo run --release --example stiff_friction`

use flexarm::dyn_core::friction::{Friction, JointFriction, WithFriction};
use flexarm::dyn_core::integrate::imex::{stage_stiffness, STAGE_STIFFNESS_RATING};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::{Vector1, Vector2};
use flexarm::dyn_core::{integrate, Method, State};

const PERIOD_S: f64 = 1e-3;
const PERIODS: usize = 1000;
const COULOMB_NM: f64 = 0.1;
const REFERENCE_SUBSTEPS: usize = 4096;

type Arm = WithFriction<f64, TwoSegmentArm<f64>, 2>;

fn arm(velocity_scale: f64) -> Arm {
    let joint = JointFriction {
        viscous_nms_per_rad: 0.0,
        coulomb_nm: COULOMB_NM,
        velocity_scale_rad_s: velocity_scale,
    };
    WithFriction::new(
        TwoSegmentArm::paper(),
        Friction::on(0, joint).expect("valid friction"),
    )
}

/// The state after every period, or `None` if the run stopped being regular or finite.
fn run(plant: &Arm, method: Method, substeps: usize) -> Option<Vec<State<f64, 2>>> {
    let u = Vector1::new(0.5 * COULOMB_NM);
    let mut s = State::at_rest(Vector2::zeros());
    let mut out = Vec::with_capacity(PERIODS);
    for _ in 0..PERIODS {
        s = integrate(plant, method, &s, &u, PERIOD_S, substeps).ok()?;
        if !s.is_finite() {
            return None;
        }
        out.push(s);
    }
    Some(out)
}

fn close(a: &[State<f64, 2>], b: &[State<f64, 2>]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x.q - y.q).amax() <= 1e-6 && (x.qd - y.qd).amax() <= 1e-3)
}

/// Fewest sub-steps (a power of two up to 1024) that match the reference, if any.
fn fewest(plant: &Arm, method: Method, reference: &[State<f64, 2>]) -> Option<usize> {
    (0..=10)
        .map(|k| 1usize << k)
        .find(|&n| run(plant, method, n).is_some_and(|r| close(&r, reference)))
}

fn main() {
    for velocity_scale in [1e-2, 1e-3, 1e-4, 1e-5] {
        let plant = arm(velocity_scale);
        let reference = run(&plant, Method::Rk4, REFERENCE_SUBSTEPS).expect("reference regular");
        let rk4 = fewest(&plant, Method::Rk4, &reference);
        // The IMEX step is only rated for κ ≤ 30: start from the fewest sub-steps that satisfy it.
        let kappa = stage_stiffness(&plant, &Vector2::zeros(), PERIOD_S)
            .expect("regular")
            .expect("implicit friction on the joint");
        let rated = (0..=10)
            .map(|k| 1usize << k)
            .find(|&n| kappa / n as f64 <= STAGE_STIFFNESS_RATING)
            .unwrap_or(1024);
        let imex = fewest(&plant, Method::ImexFriction, &reference).map(|n| n.max(rated));
        let evals = |n: Option<usize>, per: usize| n.map(|n| n * per);
        println!(
            "{}",
            serde_json::json!({
                "velocity_scale_rad_s": velocity_scale,
                "friction_slope_nms_per_rad": COULOMB_NM / velocity_scale,
                "imex_stage_stiffness_at_1_substep": (kappa * 1e3).round() / 1e3,
                "imex_substeps_for_the_newton_rating": rated,
                "rk4_substeps": rk4,
                "imex_substeps": imex,
                "rk4_evaluations_per_period": evals(rk4, 4),
                "imex_evaluations_per_period": evals(imex, 6),
            })
        );
    }
}
