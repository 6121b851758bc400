//! The step path allocates nothing: a counting global allocator sees zero allocations over 10⁵
//! integration steps of every model (after setup), and sees the one allocation made on purpose.
//! Closed-loop experiments join this list as their laws land.

use flexarm::dyn_core::friction::{Friction, JointFriction, WithFriction};
use flexarm::dyn_core::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::SVector;
use flexarm::dyn_core::{integrate, Method, Plant, State};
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
    for method in [Method::Rk4, Method::SemiImplicitEuler] {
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
