//! Step-time distribution of a closed-loop experiment:
//! `cargo run --release --example jitter -- <experiment|none> [steps]` runs `steps` (default 10⁶)
//! closed-loop steps of the shipped scenario `<experiment>` (`flexarm::experiment::by_name`, any
//! name of `flexarm::shipped::names()`; default `deluca_siciliano_eq8`) after 10⁴ warm-up steps,
//! times each with `std::time::Instant`, and prints JSON: p50, p99, p99.9 and max step time
//! (ns), the steps over 1 µs and 10 µs, over the 1 kHz (1 ms) and 10 kHz (100 µs) budgets,
//! and the total time timed. `none` times empty steps: the machine's own interruptions. The experiment
//! restarts from its start every 3000 steps (outside the timed window), so the steps timed are
//! those of its first 3 s, motion and settling; a step whose state stopped being finite also
//! restarts it (counted in `restarts`).
//!
//! This measures a desktop process on a shared machine, not a real-time target: preemption and
//! other tenants show up in the tail. Run it pinned and at real-time priority to keep the
//! machine's other processes out of the way (`chrt -f 90 taskset -c 1
//! target/release/examples/jitter <experiment>`, as root); what is left is the kernel's timer
//! tick and the hypervisor. `docs/performance.md` says under which load it ran.

use flexarm::experiment::{by_name, Steppable};
use std::time::Instant;

/// Control periods between restarts of the experiment (its first 3 s).
const RUN_STEPS: usize = 3000;

/// Step times below this many nanoseconds go into 1 ns buckets; longer ones into a list.
const BUCKETS: usize = 16_384;

/// The step-time distribution, recorded without disturbing the steps it times: 1 ns buckets
/// (64 KiB of counters, resident in cache after the first touch) instead of one slot per step
/// (8 MB for 10⁶ steps, where every 512th write crosses into a new page and costs a TLB miss —
/// a page walk under nested paging — inside the next timed step). Times of 16 µs and more,
/// rare, go to a list reserved before timing starts.
struct StepTimes {
    buckets: Vec<u32>,
    long: Vec<u64>,
    count: u64,
    sum: u128,
}

impl StepTimes {
    fn new(long_capacity: usize) -> Self {
        // Written through (not zero-allocated, which maps lazily) so every page is mapped
        // before timing.
        let mut buckets = vec![1u32; BUCKETS];
        buckets.iter_mut().for_each(|b| *b = 0);
        // Filled with a non-zero value (a zeroed allocation is mapped lazily), then emptied:
        // the capacity stays, its pages mapped.
        let mut long = vec![u64::MAX; long_capacity];
        long.clear();
        Self {
            buckets,
            long,
            count: 0,
            sum: 0,
        }
    }

    #[inline]
    fn record(&mut self, ns: u64) {
        self.count += 1;
        self.sum += u128::from(ns);
        match self.buckets.get_mut(ns as usize) {
            Some(b) => *b += 1,
            None => self.long.push(ns),
        }
    }

    /// The step time at rank `p` (0–1) of the sorted times.
    fn percentile(&self, p: f64) -> u64 {
        let rank = ((self.count as f64 - 1.0) * p).round() as u64;
        let mut seen = 0u64;
        for (ns, &n) in self.buckets.iter().enumerate() {
            seen += u64::from(n);
            if seen > rank {
                return ns as u64;
            }
        }
        let mut long = self.long.clone();
        long.sort_unstable();
        let k = (rank - seen) as usize;
        long[k.min(long.len() - 1)]
    }

    fn max(&self) -> u64 {
        self.long
            .iter()
            .copied()
            .max()
            .unwrap_or_else(|| self.buckets.iter().rposition(|&n| n > 0).unwrap_or(0) as u64)
    }

    /// Steps that took longer than `budget_ns`.
    fn over(&self, budget_ns: u64) -> u64 {
        let from = (budget_ns as usize).saturating_add(1).min(BUCKETS);
        let short: u64 = self.buckets[from..].iter().map(|&n| u64::from(n)).sum();
        short + self.long.iter().filter(|&&t| t > budget_ns).count() as u64
    }
}

/// What one timed step runs: an experiment's closed-loop step, or nothing (`none`: the timer
/// and the machine alone, whose tail shows how often the machine takes the CPU away — the
/// floor under every experiment's tail).
enum Work {
    Experiment(Box<dyn Steppable>),
    Nothing,
}

impl Work {
    #[inline]
    fn step(&mut self) -> bool {
        match self {
            Work::Experiment(exp) => exp.step(),
            Work::Nothing => std::hint::black_box(true),
        }
    }

    fn reset(&mut self) {
        if let Work::Experiment(exp) = self {
            exp.reset();
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args
        .next()
        .unwrap_or_else(|| "deluca_siciliano_eq8".to_string());
    let steps: usize = args
        .next()
        .map(|s| s.parse().expect("steps: a positive integer"))
        .unwrap_or(1_000_000);
    let mut exp = if name == "none" {
        Work::Nothing
    } else {
        match by_name(&name) {
            Ok(exp) => Work::Experiment(exp),
            Err(e) => {
                // The error names every shipped scenario.
                eprintln!("{e}; or none");
                std::process::exit(2);
            }
        }
    };
    let mut restarts = 0usize;
    for _ in 0..10_000 {
        if !exp.step() {
            exp.reset();
        }
    }
    let mut times = StepTimes::new(steps.min(1 << 20));
    for i in 0..steps {
        if i % RUN_STEPS == 0 {
            // Back to the start, outside the timed window: every timed step is in the
            // experiment's first 3 s (motion and settling), not in the rest after it.
            exp.reset();
        }
        let t0 = Instant::now();
        let ok = exp.step();
        times.record(t0.elapsed().as_nanos() as u64);
        if !ok {
            restarts += 1;
            exp.reset();
        }
    }
    let (p50, p99, p999) = (
        times.percentile(0.5),
        times.percentile(0.99),
        times.percentile(0.999),
    );
    let mean = times.sum as f64 / times.count as f64;
    let (over_1khz, over_10khz, max) = (times.over(1_000_000), times.over(100_000), times.max());
    let out = serde_json::json!({
        "experiment": name,
        "steps": steps,
        "mean_ns": mean.round(),
        "p50_ns": p50,
        "p99_ns": p99,
        "p99_9_ns": p999,
        "max_ns": max,
        "p99_9_over_p50": (p999 as f64 / p50 as f64 * 1000.0).round() / 1000.0,
        "over_1us": times.over(1_000),
        "over_10us": times.over(10_000),
        "timed_s": times.sum as f64 * 1e-9,
        "over_1khz_budget": over_1khz,
        "over_10khz_budget": over_10khz,
        "restarts": restarts,
    });
    println!("{out}");
}
