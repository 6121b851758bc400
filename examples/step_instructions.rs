//! Instruction-count determinism of a closed-loop step, under callgrind:
//!
//! ```sh
//! cargo build --release --example step_instructions
//! valgrind --tool=callgrind --callgrind-out-file=cg.%p --toggle-collect='*measured_steps*' \
//!     --dump-after='step_instructions::measured_steps' target/release/examples/step_instructions <experiment> 100 10
//! ```
//!
//! For each of `states` (default 100) reproducible random states
//! (`ClosedLoop::random_state`), restarts the experiment there and runs `steps` (default 10)
//! closed-loop steps inside `measured_steps`; callgrind collects only inside that function and
//! writes one profile part per call, so each part's total is the instruction count of
//! `steps` steps from one state. `scripts/step_instructions.sh` runs it and reports the spread;
//! `step_instructions --list` prints every experiment name.

use flexarm::experiments::{by_name, Experiment, NAMES};
use std::hint::black_box;

/// The measured region: `steps` closed-loop steps; never inlined so callgrind can toggle on it.
#[inline(never)]
fn measured_steps(exp: &mut dyn Experiment, steps: usize) -> usize {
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
    if args.peek().map(String::as_str) == Some("--list") {
        for name in NAMES {
            println!("{name}");
        }
        return;
    }
    let name = args
        .next()
        .unwrap_or_else(|| "deluca_siciliano_pd".to_string());
    let states: u64 = args.next().map_or(100, |s| s.parse().expect("states"));
    let steps: usize = args.next().map_or(10, |s| s.parse().expect("steps"));
    let Some(mut exp) = by_name(&name) else {
        eprintln!("unknown experiment {name:?}; one of {NAMES:?}");
        std::process::exit(2);
    };
    let mut failed = 0;
    for index in 0..states {
        exp.randomize(index);
        failed += measured_steps(exp.as_mut(), steps);
    }
    eprintln!("{name}: {states} states × {steps} steps, {failed} failed steps");
}
