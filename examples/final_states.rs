//! Final states of every experiment of `flexarm::experiments` after `steps` (default 3000)
//! closed-loop steps from its start, f64, one JSON line per experiment with every coordinate
//! and rate to 17 significant digits: `cargo run --release --example final_states [steps]`.
//! Run before and after a change to the step path and compare with
//! `scripts/compare_final_states.py before.jsonl after.jsonl` (largest relative difference).

use flexarm::experiments::{by_name, NAMES};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .map_or(3000, |s| s.parse().expect("steps"));
    for name in NAMES {
        let Some(mut exp) = by_name(name) else {
            continue;
        };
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
