//! Per-model cost on the step path: one dynamics evaluation (M, bias, Cholesky solve), one RK4
//! step, one semi-implicit Euler step and one implicit-friction IMEX step, in f64 and f32.
//! Seeded states; timing only here, never in tests. `cargo bench --bench models`.

use criterion::{criterion_group, criterion_main, Criterion};
use flexarm::ctrl::ControlLaw;
use flexarm::dyn_core::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::{RealField, SVector};
use flexarm::dyn_core::{integrate, Method, Plant, State};
use flexarm::experiment::visit_shipped;
use flexarm::families::{Experiment, Visit};
use flexarm::sensors::SensorChannels;
use std::hint::black_box;

/// A fixed, non-trivial state: every coordinate and rate non-zero, so no branch is skipped.
fn state<T: RealField + Copy, const N: usize>() -> State<T, N> {
    let q = SVector::from_fn(|i, _| nalgebra_c::<T>(0.3 - 0.07 * i as f64));
    let qd = SVector::from_fn(|i, _| nalgebra_c::<T>(0.2 + 0.05 * i as f64));
    State::new(q, qd)
}

fn nalgebra_c<T: RealField + Copy>(x: f64) -> T {
    flexarm::dyn_core::nalgebra::convert::<f64, T>(x)
}

fn bench_plant<T, P, const N: usize, const U: usize>(c: &mut Criterion, name: &str, plant: &P)
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
{
    let s = state::<T, N>();
    let u = SVector::<T, U>::from_element(nalgebra_c(0.5));
    let dt = nalgebra_c::<T>(1e-3);
    let mut g = c.benchmark_group(name);
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            black_box(plant).forward_dynamics(black_box(&s.q), black_box(&s.qd), black_box(&u))
        })
    });
    g.bench_function("rk4_step", |b| {
        b.iter(|| {
            integrate(
                black_box(plant),
                Method::Rk4,
                black_box(&s),
                black_box(&u),
                dt,
                1,
            )
        })
    });
    g.bench_function("semi_implicit_euler_step", |b| {
        b.iter(|| {
            integrate(
                black_box(plant),
                Method::SemiImplicitEuler,
                black_box(&s),
                black_box(&u),
                dt,
                1,
            )
        })
    });
    g.bench_function("imex_friction_step", |b| {
        b.iter(|| {
            integrate(
                black_box(plant),
                Method::ImexFriction,
                black_box(&s),
                black_box(&u),
                dt,
                1,
            )
        })
    });
    g.finish();
}

fn models(c: &mut Criterion) {
    bench_plant(c, "two_segment/f64", &TwoSegmentArm::<f64>::paper());
    bench_plant(c, "two_segment/f32", &TwoSegmentArm::<f32>::paper());
    bench_plant(
        c,
        "elastic_joint_1link/f64",
        &SingleLinkElasticJoint::<f64>::nominal(),
    );
    bench_plant(
        c,
        "elastic_joint_1link/f32",
        &SingleLinkElasticJoint::<f32>::nominal(),
    );
    bench_plant(
        c,
        "elastic_joint_2link/f64",
        &TwoLinkElasticJoint::<f64>::paper(),
    );
    bench_plant(
        c,
        "elastic_joint_2link/f32",
        &TwoLinkElasticJoint::<f32>::paper(),
    );
    let arm64 = FlexibleLinkArm::<f64, 2, 2, 6>::new(FlexibleArmParams::de_luca_siciliano());
    let arm32 = FlexibleLinkArm::<f32, 2, 2, 6>::new(FlexibleArmParams::de_luca_siciliano());
    if let (Ok(a64), Ok(a32)) = (arm64, arm32) {
        bench_plant(c, "flexible_link_2x2/f64", &a64);
        bench_plant(c, "flexible_link_2x2/f32", &a32);
    }
    // The Feliu one-link arm with tanh Coulomb friction on the joint: the plant the IMEX
    // step is for (friction implicit; the other plants have none, so there it is its
    // explicit six-stage part). The plant of the shipped `feliu_nested_loops` scenario
    // (`feliu_light_arm` + 0.4 N m Coulomb friction, tanh scale 1 mrad/s).
    for_plant::<f64>(c, FELIU, "feliu_friction_arm/f64");
    for_plant::<f32>(c, FELIU, "feliu_friction_arm/f32");
}

/// The shipped scenario whose plant `feliu_friction_arm` benches.
const FELIU: &str = "feliu_nested_loops";

/// Benches the plant of the experiment it is handed.
struct BenchPlant<'a> {
    c: &'a mut Criterion,
    name: &'a str,
}

impl<T: RealField + Copy> Visit<T> for BenchPlant<'_> {
    type Output = ();
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<T, P, L, N, U, Y>,
    ) where
        P: Plant<T, N, U> + 'static,
        L: ControlLaw<T, U> + 'static,
        L::Sensors: SensorChannels<T>,
    {
        bench_plant(self.c, self.name, &e.closed_loop.plant);
    }
}

fn for_plant<T: RealField + Copy>(c: &mut Criterion, scenario: &str, name: &str) {
    if let Err(e) = visit_shipped::<T, _>(scenario, BenchPlant { c, name }) {
        panic!("shipped scenario {scenario}: {e}");
    }
}

criterion_group!(benches, models);
criterion_main!(benches);
