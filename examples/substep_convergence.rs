//! How many RK4 sub-steps per control period each experiment needs: runs the closed loop of
//! each shipped scenario named (`flexarm::shipped`; default: the measured experiments of
//! `benches/common/mod.rs`; `--all`: every shipped scenario) in f64 for `steps` control periods
//! (default 3000 = 3 s, whatever the scenario's `duration_s`) with 1, 2, 4, … sub-steps and
//! compares each run, sample by sample, with a reference run at `reference` sub-steps (default
//! 256). One JSON line per experiment and sub-step count: the largest |q − q_ref| and
//! |q̇ − q̇_ref| over the whole run, and whether the run stayed finite. `shipped_substeps` is the
//! scenario's `substeps`.
//!
//! `cargo run --release --example substep_convergence [steps] [reference] [experiment ... | --all]
//! [--method rk4|semi_implicit_euler|imex_friction]`

#[path = "../benches/common/mod.rs"]
mod common;

use flex_dyn::Method;
use flexarm::experiment::{by_name, Steppable};
use flexarm::shipped;

/// The samples of one run: the state after every control period (q then q̇), or fewer if
/// the run stopped being finite.
fn run(exp: &mut dyn Steppable, substeps: usize, steps: usize) -> Vec<Vec<f64>> {
    exp.reset();
    exp.set_substeps(substeps);
    let mut samples = Vec::with_capacity(steps);
    for _ in 0..steps {
        if !exp.step() {
            break;
        }
        samples.push(exp.state_f64());
    }
    samples
}

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().map_or(3000, |s| s.parse().expect("steps"));
    let reference: usize = args.next().map_or(256, |s| s.parse().expect("reference"));
    // `--method imex_friction` runs the sub-step sweep with the implicit-friction step instead
    // of each experiment's own method (the reference run keeps the experiment's method).
    let mut method = None;
    let mut chosen: Vec<String> = Vec::new();
    while let Some(a) = args.next() {
        if a == "--all" {
            chosen.extend(shipped::names().map(String::from));
        } else if a == "--method" {
            method = match args.next().as_deref() {
                Some("rk4") => Some(Method::Rk4),
                Some("semi_implicit_euler") => Some(Method::SemiImplicitEuler),
                Some("imex_friction") => Some(Method::ImexFriction),
                other => {
                    eprintln!(
                        "--method: one of rk4, semi_implicit_euler, imex_friction, got {other:?}"
                    );
                    std::process::exit(2);
                }
            };
        } else {
            chosen.push(a);
        }
    }
    let names: Vec<&str> = if chosen.is_empty() {
        common::EXPERIMENTS.to_vec()
    } else {
        chosen.iter().map(String::as_str).collect()
    };
    for name in names {
        let mut exp = match by_name(name) {
            Ok(exp) => exp,
            Err(e) => {
                // The error names every shipped scenario.
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let shipped = exp.substeps();
        let reference_run = run(exp.as_mut(), reference, steps);
        if let Some(m) = method {
            exp.set_method(m);
        }
        let n = reference_run.first().map_or(0, |s| s.len() / 2);
        let mut substeps = 1;
        while substeps < reference {
            let samples = run(exp.as_mut(), substeps, steps);
            let (mut dq, mut dqd) = (0.0f64, 0.0f64);
            for (a, b) in samples.iter().zip(&reference_run) {
                for k in 0..n {
                    dq = dq.max((a[k] - b[k]).abs());
                    dqd = dqd.max((a[n + k] - b[n + k]).abs());
                }
            }
            let finite = samples.len() == reference_run.len();
            println!(
                "{{\"experiment\":\"{name}\",\"shipped_substeps\":{shipped},\"substeps\":{substeps},\"reference_substeps\":{reference},\"steps\":{steps},\"completed\":{},\"finite\":{finite},\"max_position_error\":{dq:.3e},\"max_rate_error\":{dqd:.3e}}}",
                samples.len()
            );
            substeps *= 2;
        }
    }
}
