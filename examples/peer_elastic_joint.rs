//! The flexarm side of `benches/peers.py`: the single-link elastic-joint arm of seed 004
//! (eq. 60, Table 1 nominal: M = 2 kg, L = 1 m, I = J = 1.5 kg m², k = 100 N m/rad,
//! g = 9.8 m/s²) open loop (u = 0) from q = (q1, q2), q̇ = 0, RK4 at 1 kHz (one sub-step per
//! period), printed as one JSON object: the best and median wall time of `repeats` runs (the
//! loop alone, no process start-up) and the final state.
//!
//! `cargo run --release --example peer_elastic_joint -- [q1_rad q2_rad seconds repeats]`
//! (defaults 0.3 0 10 20).

use flexarm::dyn_core::models::elastic_joint::SingleLinkElasticJoint;
use flexarm::dyn_core::nalgebra::{SVector, Vector1, Vector2};
use flexarm::dyn_core::{integrate, Method, State};
use serde_json::json;
use std::hint::black_box;
use std::time::Instant;

const DT_S: f64 = 1e-3;

fn simulate(
    plant: &SingleLinkElasticJoint<f64>,
    start: State<f64, 2>,
    steps: usize,
) -> State<f64, 2> {
    let u = Vector1::zeros();
    let mut s = start;
    for _ in 0..steps {
        s = match integrate(plant, Method::Rk4, &s, &u, DT_S, 1) {
            Ok(next) => next,
            Err(e) => {
                eprintln!("integration failed: {e}");
                std::process::exit(1);
            }
        };
    }
    s
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: f64| -> Result<f64, Box<dyn std::error::Error>> {
        Ok(match args.get(i) {
            Some(a) => a.parse()?,
            None => default,
        })
    };
    let (q1, q2, seconds, repeats) = (arg(0, 0.3)?, arg(1, 0.0)?, arg(2, 10.0)?, arg(3, 20.0)?);
    let steps = (seconds / DT_S).round() as usize;
    let plant = SingleLinkElasticJoint::<f64>::nominal();
    let start = State::new(Vector2::new(q1, q2), SVector::zeros());

    let mut times = Vec::new();
    let mut last = start;
    for _ in 0..(repeats as usize).max(1) {
        let t0 = Instant::now();
        last = simulate(black_box(&plant), black_box(start), black_box(steps));
        times.push(t0.elapsed().as_secs_f64());
        black_box(&last);
    }
    times.sort_by(f64::total_cmp);
    let out = json!({
        "plant": "single-link elastic joint, seed 004 eq. 60, Table 1 nominal",
        "method": "RK4, 1 sub-step per 1 ms period, f64",
        "steps": steps,
        "simulated_s": steps as f64 * DT_S,
        "repeats": times.len(),
        "wall_s_best": times[0],
        "wall_s_median": times[times.len() / 2],
        "final_q": [last.q[0], last.q[1]],
        "final_qd": [last.qd[0], last.qd[1]],
    });
    println!("{out}");
    Ok(())
}
