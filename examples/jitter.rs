//! Step-time distribution of a closed-loop experiment:
//! `cargo run --release --example jitter -- <experiment> [steps]` runs `steps` (default 10⁶)
//! closed-loop steps of `flexarm::experiments::by_name(<experiment>)` after 10⁴ warm-up steps,
//! times each with `std::time::Instant`, and prints JSON: p50, p99, p99.9 and max step time
//! (ns), and the steps over the 1 kHz (1 ms) and 10 kHz (100 µs) budgets. The experiment
//! restarts from its start every 3000 steps (outside the timed window), so the steps timed are
//! those of its first 3 s, motion and settling; a step whose state stopped being finite also
//! restarts it (counted in `restarts`).
//!
//! This measures a desktop process on a shared machine, not a real-time target: preemption and
//! other tenants show up in the tail. Run it pinned and at real-time priority to keep the
//! machine's other processes out of the way (`chrt -f 90 taskset -c 1
//! target/release/examples/jitter <experiment>`, as root); what is left is the kernel's timer
//! tick and the hypervisor. `docs/performance.md` says under which load it ran.

use flexarm::experiments::{by_name, NAMES};
use std::time::Instant;

/// Control periods between restarts of the experiment (its first 3 s).
const RUN_STEPS: usize = 3000;

fn percentile(sorted: &[u64], p: f64) -> u64 {
    let k = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args
        .next()
        .unwrap_or_else(|| "deluca_siciliano_pd".to_string());
    let steps: usize = args
        .next()
        .map(|s| s.parse().expect("steps: a positive integer"))
        .unwrap_or(1_000_000);
    let Some(mut exp) = by_name(&name) else {
        eprintln!("unknown experiment {name:?}; one of {NAMES:?}");
        std::process::exit(2);
    };
    let mut restarts = 0usize;
    for _ in 0..10_000 {
        if !exp.step() {
            exp.reset();
        }
    }
    // Filled with a non-zero value so every page of the buffer is written (mapped) here, not
    // by a page fault between two timed steps (a zeroed allocation is mapped lazily).
    let mut ns = vec![u64::MAX; steps];
    for (i, slot) in ns.iter_mut().enumerate() {
        if i % RUN_STEPS == 0 {
            // Back to the start, outside the timed window: every timed step is in the
            // experiment's first 3 s (motion and settling), not in the rest after it.
            exp.reset();
        }
        let t0 = Instant::now();
        let ok = exp.step();
        *slot = t0.elapsed().as_nanos() as u64;
        if !ok {
            restarts += 1;
            exp.reset();
        }
    }
    let over_1khz = ns.iter().filter(|&&t| t > 1_000_000).count();
    let over_10khz = ns.iter().filter(|&&t| t > 100_000).count();
    let mean = ns.iter().sum::<u64>() as f64 / steps as f64;
    ns.sort_unstable();
    let (p50, p99, p999) = (
        percentile(&ns, 0.5),
        percentile(&ns, 0.99),
        percentile(&ns, 0.999),
    );
    let max = ns[steps - 1];
    let out = serde_json::json!({
        "experiment": name,
        "steps": steps,
        "mean_ns": mean.round(),
        "p50_ns": p50,
        "p99_ns": p99,
        "p99_9_ns": p999,
        "max_ns": max,
        "p99_9_over_p50": (p999 as f64 / p50 as f64 * 1000.0).round() / 1000.0,
        "over_1khz_budget": over_1khz,
        "over_10khz_budget": over_10khz,
        "restarts": restarts,
    });
    println!("{out}");
}
