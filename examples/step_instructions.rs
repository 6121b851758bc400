//! Instruction-count determinism of a closed-loop step, under callgrind:
//!
//! ```sh
//! cargo build --release --example step_instructions
//! valgrind --tool=callgrind --callgrind-out-file=cg.%p --toggle-collect='*measured_steps*' \
//!     --dump-after='step_instructions::measured_steps' target/release/examples/step_instructions <experiment> 100 10
//! ```
//!
//! `<experiment>` is a shipped scenario name (`flexarm::shipped`; default
//! `deluca_siciliano_eq8`), its closed loop built by `flexarm::experiment::by_name`. For each
//! of `states` (default 100) reproducible random states (`flexarm::experiment::random_state`),
//! restarts the experiment there and runs `steps` (default 10) closed-loop steps inside
//! `measured_steps`; callgrind collects only inside that function and writes one profile part
//! per call, so each part's total is the instruction count of `steps` steps from one state.
//! `scripts/step_instructions.sh` runs it and reports the spread; `step_instructions --list`
//! prints the measured experiments (`benches/common/mod.rs`), `--list-all` every shipped one.

#[path = "../benches/common/mod.rs"]
mod common;

use flexarm::experiment::{by_name, Steppable};
use flexarm::shipped;
use std::hint::black_box;

/// The measured region: `steps` closed-loop steps; never inlined so callgrind can toggle on it.
#[inline(never)]
fn measured_steps(exp: &mut dyn Steppable, steps: usize) -> usize {
    let mut failed = 0;
    for _ in 0..steps {
        if !exp.step() {
            failed += 1;
        }
    }
    black_box(failed)
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    match args.peek().map(String::as_str) {
        Some("--list") => {
            common::EXPERIMENTS.iter().for_each(|n| println!("{n}"));
            return;
        }
        Some("--list-all") => {
            shipped::names().for_each(|n| println!("{n}"));
            return;
        }
        _ => {}
    }
    let name = args
        .next()
        .unwrap_or_else(|| "deluca_siciliano_eq8".to_string());
    let states: u64 = args.next().map_or(100, |s| s.parse().expect("states"));
    let steps: usize = args.next().map_or(10, |s| s.parse().expect("steps"));
    let mut exp = match by_name(&name) {
        Ok(exp) => exp,
        Err(e) => {
            // The error names every shipped scenario.
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut failed = 0;
    for index in 0..states {
        exp.randomize(index);
        failed += measured_steps(exp.as_mut(), steps);
    }
    eprintln!("{name}: {states} states × {steps} steps, {failed} failed steps");
}
