//! Final states of every shipped scenario's closed loop (`flexarm::shipped`, the one
//! definition of every paper experiment) after `steps` (default 3000) closed-loop steps from
//! its start, f64, one JSON line per scenario with every coordinate and rate to 17 significant
//! digits: `cargo run --release --example final_states [steps]`. Run before and after a change
//! to the step path and compare with `scripts/compare_final_states.py before.jsonl after.jsonl`
//! (largest relative difference). `steps` counts control periods, whatever the scenario's own
//! `duration_s`; a step whose torque or state stopped being finite is counted in `failed` and
//! leaves the state as it was (the seed 002 inversion loop runs away by design).

use flexarm::experiment::by_name;
use flexarm::shipped;

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .map_or(3000, |s| s.parse().expect("steps"));
    for name in shipped::names() {
        let mut exp = by_name(name).unwrap_or_else(|e| panic!("shipped scenario {name}: {e}"));
        let mut failed = 0usize;
        for _ in 0..steps {
            if !exp.step() {
                failed += 1;
            }
        }
        let state: Vec<String> = exp
            .state_f64()
            .iter()
            .map(|x| format!("{x:.16e}"))
            .collect();
        println!(
            "{{\"experiment\":\"{name}\",\"steps\":{steps},\"failed\":{failed},\"state\":[{}]}}",
            state.join(",")
        );
    }
}
