//! Per-law `update` and per-experiment closed-loop step (sensors, law update, plant sub-steps
//! over one control period), in f64 and f32. The experiments are built once, in
//! `flexarm::experiments`, exactly as their tests set them up; timing only here, never in
//! tests. `cargo bench --bench closed_loop`.

use criterion::{criterion_group, criterion_main, Criterion};
use flexarm::ctrl::laws::deluca_siciliano::GravityCompensation;
use flexarm::ctrl::laws::output_regulation::InversionLaw;
use flexarm::ctrl::{ControlLaw, TorqueLimits};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::RealField;
use flexarm::dyn_core::Plant;
use flexarm::experiments::{self as ex, ClosedLoop};
use std::hint::black_box;

/// Control periods run before measuring, so that the trajectory laws are mid-motion (0.3 s
/// into the 1 s motion) and every loop is away from its rest start.
const WARM_STEPS: usize = 300;

/// Control periods after which the closed-loop bench restarts its experiment (the reset is
/// amortized over them): every timed step lies in the experiment's first 3 s — motion and
/// settling, the span `tests/substep_convergence.rs` checks — and none in the endless rest
/// after it, where f32 states decay into the subnormal range and x86 arithmetic takes
/// microcode assists (the first session's `feliu_joint_pd` f32 figure grew with criterion's
/// iteration count for that reason, `docs/performance.md`).
const RUN_STEPS: usize = 3000;

fn warmed<T, P, L, const N: usize, const U: usize>(
    mut lp: ClosedLoop<T, P, L, N, U>,
) -> ClosedLoop<T, P, L, N, U>
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    for _ in 0..WARM_STEPS {
        if lp.step().is_none() {
            lp.reset();
        }
    }
    lp
}

/// One `update` of the loop's law at the loop's current sensor reading, and one closed-loop
/// step.
fn bench_experiment<T, P, L, const N: usize, const U: usize>(
    c: &mut Criterion,
    name: &str,
    lp: ClosedLoop<T, P, L, N, U>,
) where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    let mut lp = warmed(lp);
    let sensors = lp.sensors();
    let t = lp.time_s();
    let mut state = lp.ctrl.clone();
    c.bench_function(&format!("law_update/{name}"), |b| {
        b.iter(|| {
            lp.law
                .update(black_box(&mut state), black_box(t), black_box(&sensors))
        })
    });
    let mut k = WARM_STEPS;
    c.bench_function(&format!("closed_loop_step/{name}"), |b| {
        b.iter(|| {
            k += 1;
            if black_box(&mut lp).step().is_none() || k >= RUN_STEPS {
                lp.reset();
                k = 0;
            }
        })
    });
}

fn both<F64, F32>(c: &mut Criterion, name: &str, f64_loop: F64, f32_loop: F32)
where
    F64: FnOnce(&mut Criterion, &str),
    F32: FnOnce(&mut Criterion, &str),
{
    f64_loop(c, &format!("{name}/f64"));
    f32_loop(c, &format!("{name}/f32"));
}

fn experiments(c: &mut Criterion) {
    both(
        c,
        "deluca_siciliano_pd",
        |c, n| {
            bench_experiment(
                c,
                n,
                ex::deluca_siciliano::<f64>(GravityCompensation::Constant),
            )
        },
        |c, n| {
            bench_experiment(
                c,
                n,
                ex::deluca_siciliano::<f32>(GravityCompensation::Constant),
            )
        },
    );
    both(
        c,
        "deluca_siciliano_eq30",
        |c, n| {
            bench_experiment(
                c,
                n,
                ex::deluca_siciliano::<f64>(GravityCompensation::Configuration),
            )
        },
        |c, n| {
            bench_experiment(
                c,
                n,
                ex::deluca_siciliano::<f32>(GravityCompensation::Configuration),
            )
        },
    );
    both(
        c,
        "cheong_chung_youm",
        |c, n| bench_experiment(c, n, ex::cheong_chung_youm::<f64>()),
        |c, n| bench_experiment(c, n, ex::cheong_chung_youm::<f32>()),
    );
    both(
        c,
        "dlu_linear",
        |c, n| bench_experiment(c, n, ex::dlu_linear::<f64>()),
        |c, n| bench_experiment(c, n, ex::dlu_linear::<f32>()),
    );
    both(
        c,
        "dlu_direct",
        |c, n| bench_experiment(c, n, ex::dlu_direct::<f64>()),
        |c, n| bench_experiment(c, n, ex::dlu_direct::<f32>()),
    );
    both(
        c,
        "dlu_indirect",
        |c, n| bench_experiment(c, n, ex::dlu_indirect::<f64>()),
        |c, n| bench_experiment(c, n, ex::dlu_indirect::<f32>()),
    );
    both(
        c,
        "dlu_mixed",
        |c, n| bench_experiment(c, n, ex::dlu_mixed::<f64>()),
        |c, n| bench_experiment(c, n, ex::dlu_mixed::<f32>()),
    );
    both(
        c,
        "feliu_nested",
        |c, n| bench_experiment(c, n, ex::feliu_nested::<f64>()),
        |c, n| bench_experiment(c, n, ex::feliu_nested::<f32>()),
    );
    both(
        c,
        "feliu_joint_pd",
        |c, n| bench_experiment(c, n, ex::feliu_joint_pd::<f64>()),
        |c, n| bench_experiment(c, n, ex::feliu_joint_pd::<f32>()),
    );
    use ex::{SingleLinkLaw as Law, SingleLinkPlant as Plant};
    for (name, law, plant) in [
        ("spong_nominal", Law::Spong, Plant::Nominal),
        ("spong_worst", Law::Spong, Plant::WorstCase),
        ("robust_nominal", Law::Robust, Plant::Nominal),
        ("robust_worst", Law::Robust, Plant::WorstCase),
    ] {
        both(
            c,
            name,
            |c, n| bench_experiment(c, n, ex::taghirad_khosravi_single::<f64>(law, plant, false)),
            |c, n| bench_experiment(c, n, ex::taghirad_khosravi_single::<f32>(law, plant, false)),
        );
    }
    both(
        c,
        "tk_two_link",
        |c, n| bench_experiment(c, n, ex::taghirad_khosravi_two_link::<f64>(false)),
        |c, n| bench_experiment(c, n, ex::taghirad_khosravi_two_link::<f32>(false)),
    );
}

/// The seed 002 inversion law (eq. 37) has no steady closed loop (it runs away by design),
/// so only its `update` is timed, mid-motion on the linear-regulator loop's state.
fn inversion<T: RealField + Copy>(c: &mut Criterion, name: &str) {
    let lp = warmed(ex::dlu_linear::<T>());
    let k = |x: f64| flexarm::dyn_core::nalgebra::convert::<f64, T>(x);
    let law = InversionLaw::new(
        &TwoSegmentArm::<T>::paper(),
        ex::quintic::<T>(),
        k(-1300.0),
        k(-40.0),
        TorqueLimits::unlimited(),
    );
    let Ok(law) = law else {
        return;
    };
    let sensors = lp.sensors();
    let t = lp.time_s();
    c.bench_function(&format!("law_update/{name}"), |b| {
        b.iter(|| law.update(black_box(&mut ()), black_box(t), black_box(&sensors)))
    });
}

fn laws_only(c: &mut Criterion) {
    inversion::<f64>(c, "dlu_inversion/f64");
    inversion::<f32>(c, "dlu_inversion/f32");
}

criterion_group!(benches, experiments, laws_only);
criterion_main!(benches);
