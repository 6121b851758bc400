//! Instructions per control-law `update`, under callgrind — the same call `law_update/<name>`
//! of `benches/closed_loop.rs` times (f64, the loop warmed 300 periods so trajectory laws are
//! mid-motion, the law state cloned and updated at one fixed sensor reading):
//!
//! ```sh
//! cargo build --release --example law_instructions
//! valgrind --tool=callgrind --callgrind-out-file=cg.out --toggle-collect='*measured_updates*' \
//!     target/release/examples/law_instructions <experiment> 1000
//! ```
//!
//! The instructions per update are callgrind's total over the `updates` calls divided by
//! `updates`; `scripts/law_instructions.sh` does that for every law. Experiment names are those
//! of `flexarm::experiments::NAMES` plus `dlu_inversion` (seed 002 eq. 37, `update` only).
//! `law_instructions --list` prints them.

use flexarm::ctrl::laws::deluca_siciliano::GravityCompensation;
use flexarm::ctrl::laws::output_regulation::InversionLaw;
use flexarm::ctrl::{ControlLaw, TorqueLimits};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::Plant;
use flexarm::experiments::{self as ex, ClosedLoop, SingleLinkLaw, SingleLinkPlant, NAMES};
use std::hint::black_box;

/// Control periods run before measuring, as in `benches/closed_loop.rs`.
const WARM_STEPS: usize = 300;

/// The measured region: `updates` law updates; never inlined so callgrind can toggle on it.
#[inline(never)]
fn measured_updates<L: ControlLaw<f64, U>, const U: usize>(
    law: &L,
    state: &L::State,
    t: f64,
    sensors: &L::Sensors,
    updates: usize,
) {
    let mut state = state.clone();
    for _ in 0..updates {
        black_box(law.update(black_box(&mut state), black_box(t), black_box(sensors)));
    }
}

fn run<P, L, const N: usize, const U: usize>(mut lp: ClosedLoop<f64, P, L, N, U>, updates: usize)
where
    P: Plant<f64, N, U>,
    L: ControlLaw<f64, U>,
{
    for _ in 0..WARM_STEPS {
        if lp.step().is_none() {
            lp.reset();
        }
    }
    let sensors = lp.sensors();
    measured_updates(&lp.law, &lp.ctrl, lp.time_s(), &sensors, updates);
}

#[allow(clippy::expect_used)] // a measurement tool: bad arguments end it
fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "dlu_direct".to_string());
    if name == "--list" {
        for n in NAMES.iter().chain(["dlu_inversion"].iter()) {
            println!("{n}");
        }
        return;
    }
    let updates: usize = args.next().map_or(1000, |s| s.parse().expect("updates"));
    use SingleLinkLaw as Law;
    use SingleLinkPlant as Pl;
    let single = |law, plant| ex::taghirad_khosravi_single::<f64>(law, plant, false);
    match name.as_str() {
        "deluca_siciliano_pd" => run(
            ex::deluca_siciliano::<f64>(GravityCompensation::Constant),
            updates,
        ),
        "deluca_siciliano_eq30" => run(
            ex::deluca_siciliano::<f64>(GravityCompensation::Configuration),
            updates,
        ),
        "cheong_chung_youm" => run(ex::cheong_chung_youm::<f64>(), updates),
        "dlu_linear" => run(ex::dlu_linear::<f64>(), updates),
        "dlu_direct" => run(ex::dlu_direct::<f64>(), updates),
        "dlu_indirect" => run(ex::dlu_indirect::<f64>(), updates),
        "dlu_mixed" => run(ex::dlu_mixed::<f64>(), updates),
        "feliu_nested" => run(ex::feliu_nested::<f64>(), updates),
        "feliu_joint_pd" => run(ex::feliu_joint_pd::<f64>(), updates),
        "spong_nominal" => run(single(Law::Spong, Pl::Nominal), updates),
        "spong_worst" => run(single(Law::Spong, Pl::WorstCase), updates),
        "robust_nominal" => run(single(Law::Robust, Pl::Nominal), updates),
        "robust_worst" => run(single(Law::Robust, Pl::WorstCase), updates),
        "tk_two_link" => run(ex::taghirad_khosravi_two_link::<f64>(false), updates),
        "dlu_inversion" => {
            // As the bench: mid-motion on the linear-regulator loop's state.
            let mut lp = ex::dlu_linear::<f64>();
            for _ in 0..WARM_STEPS {
                if lp.step().is_none() {
                    lp.reset();
                }
            }
            let law = InversionLaw::new(
                &TwoSegmentArm::paper(),
                ex::quintic::<f64>(),
                -1300.0,
                -40.0,
                TorqueLimits::unlimited(),
            )
            .expect("valid gains");
            measured_updates(&law, &(), lp.time_s(), &lp.sensors(), updates);
        }
        _ => {
            eprintln!("unknown experiment {name:?}; one of {NAMES:?} or dlu_inversion");
            std::process::exit(2);
        }
    }
}
