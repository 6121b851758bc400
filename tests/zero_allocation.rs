//! The step path allocates nothing: a counting global allocator sees zero allocations over 10⁵
//! integration steps of every model and over 10⁵ closed-loop steps (sensors, law update, plant
//! sub-steps; no `Trace` recording) of every paper experiment in `flexarm::experiments`, in f64
//! and f32, after setup — and sees the one allocation made on purpose.

use flexarm::ctrl::laws::deluca_siciliano::GravityCompensation;
use flexarm::ctrl::ControlLaw;
use flexarm::dyn_core::friction::{Friction, JointFriction, WithFriction};
use flexarm::dyn_core::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::{RealField, SVector};
use flexarm::dyn_core::{integrate, Method, Plant, State};
use flexarm::experiments::{self as ex, ClosedLoop};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

/// Counts allocations made by the current thread while armed; the test harness's own threads
/// and output buffers are not counted.
struct CountingAllocator;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

#[allow(unsafe_code)] // implementing GlobalAlloc requires it; we only forward to System
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Allocations made by `f` on this thread.
fn allocations_during(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.with(Cell::get)
}

const STEPS: usize = 100_000;

fn steps_allocate<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    method: Method,
) -> usize {
    let u = SVector::<f64, U>::from_element(0.1);
    let mut s = State::<f64, N>::new(SVector::from_element(0.05), SVector::zeros());
    allocations_during(|| {
        for _ in 0..STEPS {
            if let Ok(next) = integrate(plant, method, &s, &u, 1e-4, 1) {
                s = next;
            }
        }
        black_box(&s);
    })
}

#[test]
fn the_counter_sees_an_allocation_made_on_purpose() {
    let n = allocations_during(|| {
        black_box(vec![1u8; 16]);
    });
    assert_eq!(n, 1);
}

#[test]
fn integrating_every_model_allocates_nothing() {
    let arm = TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano()).expect("valid");
    let joint = JointFriction {
        viscous_nms_per_rad: 0.01,
        coulomb_nm: 0.1,
        velocity_scale_rad_s: 0.01,
    };
    let rubbing = WithFriction::new(
        TwoSegmentArm::paper(),
        Friction::<f64, 2>::on(0, joint).expect("valid"),
    );
    for method in [Method::Rk4, Method::SemiImplicitEuler, Method::ImexFriction] {
        assert_eq!(
            steps_allocate(&arm, method),
            0,
            "flexible-link arm, {method:?}"
        );
        assert_eq!(
            steps_allocate(&TwoSegmentArm::paper(), method),
            0,
            "two-segment arm, {method:?}"
        );
        assert_eq!(
            steps_allocate(&rubbing, method),
            0,
            "two-segment arm with friction, {method:?}"
        );
        assert_eq!(
            steps_allocate(&SingleLinkElasticJoint::nominal(), method),
            0,
            "single elastic joint, {method:?}"
        );
        assert_eq!(
            steps_allocate(&TwoLinkElasticJoint::paper(), method),
            0,
            "two-link elastic joint, {method:?}"
        );
    }
}

/// Allocations over [`STEPS`] closed-loop steps of `lp` after setup (a diverged state would
/// restart the loop; none of these experiments diverges, which the step count checks).
fn closed_loop_allocates<T, P, L, const N: usize, const U: usize>(
    mut lp: ClosedLoop<T, P, L, N, U>,
) -> usize
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
{
    let mut ok = 0usize;
    let n = allocations_during(|| {
        for _ in 0..STEPS {
            if lp.step().is_some() {
                ok += 1;
            } else {
                lp.reset();
            }
        }
        black_box(&lp.state);
    });
    assert_eq!(ok, STEPS, "a closed loop diverged");
    n
}

#[test]
fn every_closed_loop_experiment_allocates_nothing() {
    use GravityCompensation::{Configuration, Constant};
    let counts = [
        (
            "deluca_siciliano_pd f64",
            closed_loop_allocates(ex::deluca_siciliano::<f64>(Constant)),
        ),
        (
            "deluca_siciliano_pd f32",
            closed_loop_allocates(ex::deluca_siciliano::<f32>(Constant)),
        ),
        (
            "deluca_siciliano_eq30 f64",
            closed_loop_allocates(ex::deluca_siciliano::<f64>(Configuration)),
        ),
        (
            "deluca_siciliano_eq30 f32",
            closed_loop_allocates(ex::deluca_siciliano::<f32>(Configuration)),
        ),
        (
            "cheong_chung_youm f64",
            closed_loop_allocates(ex::cheong_chung_youm::<f64>()),
        ),
        (
            "cheong_chung_youm f32",
            closed_loop_allocates(ex::cheong_chung_youm::<f32>()),
        ),
        (
            "dlu_linear f64",
            closed_loop_allocates(ex::dlu_linear::<f64>()),
        ),
        (
            "dlu_linear f32",
            closed_loop_allocates(ex::dlu_linear::<f32>()),
        ),
        (
            "dlu_direct f64",
            closed_loop_allocates(ex::dlu_direct::<f64>()),
        ),
        (
            "dlu_direct f32",
            closed_loop_allocates(ex::dlu_direct::<f32>()),
        ),
        (
            "dlu_indirect f64",
            closed_loop_allocates(ex::dlu_indirect::<f64>()),
        ),
        (
            "dlu_indirect f32",
            closed_loop_allocates(ex::dlu_indirect::<f32>()),
        ),
        (
            "dlu_mixed f64",
            closed_loop_allocates(ex::dlu_mixed::<f64>()),
        ),
        (
            "dlu_mixed f32",
            closed_loop_allocates(ex::dlu_mixed::<f32>()),
        ),
        (
            "feliu_nested f64",
            closed_loop_allocates(ex::feliu_nested::<f64>()),
        ),
        (
            "feliu_nested f32",
            closed_loop_allocates(ex::feliu_nested::<f32>()),
        ),
        (
            "feliu_joint_pd f64",
            closed_loop_allocates(ex::feliu_joint_pd::<f64>()),
        ),
        (
            "feliu_joint_pd f32",
            closed_loop_allocates(ex::feliu_joint_pd::<f32>()),
        ),
    ];
    use ex::{SingleLinkLaw as Law, SingleLinkPlant as Plant};
    let mut elastic = Vec::new();
    for (name, law, plant) in [
        ("spong_nominal", Law::Spong, Plant::Nominal),
        ("spong_worst", Law::Spong, Plant::WorstCase),
        ("robust_nominal", Law::Robust, Plant::Nominal),
        ("robust_worst", Law::Robust, Plant::WorstCase),
    ] {
        elastic.push((
            format!("{name} f64"),
            closed_loop_allocates(ex::taghirad_khosravi_single::<f64>(law, plant, false)),
        ));
        elastic.push((
            format!("{name} f32"),
            closed_loop_allocates(ex::taghirad_khosravi_single::<f32>(law, plant, false)),
        ));
    }
    elastic.push((
        "tk_two_link f64".to_string(),
        closed_loop_allocates(ex::taghirad_khosravi_two_link::<f64>(false)),
    ));
    elastic.push((
        "tk_two_link f32".to_string(),
        closed_loop_allocates(ex::taghirad_khosravi_two_link::<f32>(false)),
    ));
    let total = counts.len() + elastic.len();
    for (name, n) in counts
        .into_iter()
        .map(|(name, n)| (name.to_string(), n))
        .chain(elastic)
    {
        assert_eq!(
            n, 0,
            "{name}: {n} allocations over {STEPS} closed-loop steps"
        );
    }
    // Every experiment by name is in the list above.
    assert_eq!(total, 2 * ex::NAMES.len());
}
