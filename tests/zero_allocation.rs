//! The step path allocates nothing: a counting global allocator sees zero allocations over 10⁵
//! integration steps of every model (RK4, semi-implicit Euler, the IMEX step) and over 10⁵
//! closed-loop steps (sensors, law update, plant sub-steps; no recording) of every shipped
//! scenario (`flexarm::shipped`, the one definition of every paper experiment), its typed loop
//! built by `flexarm::families::build` and handed to this file's [`Visit`], in f64 and f32,
//! with its own integrator and with the IMEX step, after setup — and sees the one allocation
//! made on purpose.

mod common;

use flexarm::ctrl::{ClosedLoop, ControlLaw};
use flexarm::dyn_core::friction::{Friction, JointFriction, WithFriction};
use flexarm::dyn_core::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::models::two_segment::TwoSegmentArm;
use flexarm::dyn_core::nalgebra::{RealField, SVector};
use flexarm::dyn_core::{integrate, Method, Plant, State, TimeInput};
use flexarm::experiment::visit_shipped;
use flexarm::families::{Experiment, Visit};
use flexarm::sensors::SensorChannels;
use flexarm::shipped;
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

/// Allocations and failed periods over [`STEPS`] closed-loop steps of `lp` after setup (a
/// failed period restarts the loop from its start, and the restart is counted too).
fn closed_loop_allocates<T, P, L, S, D, const N: usize, const U: usize>(
    mut lp: ClosedLoop<T, P, L, N, U, S, D>,
) -> (usize, usize)
where
    T: RealField + Copy,
    P: Plant<T, N, U>,
    L: ControlLaw<T, U>,
    S: Fn(&P, &State<T, N>) -> L::Sensors,
    D: TimeInput<T, U>,
{
    let mut failed = 0usize;
    let n = allocations_during(|| {
        for _ in 0..STEPS {
            if lp.step().is_err() {
                failed += 1;
                lp.reset();
            }
        }
        black_box(&lp.state);
    });
    (n, failed)
}

/// Allocations and failed periods of a shipped experiment's loop over [`STEPS`] steps, with
/// its own integrator or with `method` instead.
struct Allocations {
    method: Option<Method>,
}

impl<T: RealField + Copy> Visit<T> for Allocations {
    type Output = (usize, usize);
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<T, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<T, N, U> + 'static,
        L: ControlLaw<T, U> + 'static,
        L::Sensors: SensorChannels<T>,
    {
        let mut lp = e.closed_loop;
        if let Some(m) = self.method {
            lp.method = m;
        }
        closed_loop_allocates(lp)
    }
}

fn allocations<T: RealField + Copy>(name: &str, method: Option<Method>) -> (usize, usize) {
    visit_shipped::<T, _>(name, Allocations { method })
        .unwrap_or_else(|e| panic!("shipped scenario {name}: {e}"))
}

#[test]
fn every_shipped_closed_loop_allocates_nothing() {
    let mut checked = 0;
    for name in shipped::names() {
        for (scalar, (n, failed)) in [
            ("f64", allocations::<f64>(name, None)),
            ("f32", allocations::<f32>(name, None)),
        ] {
            println!("{name} {scalar}: {n} allocations, {failed} failed periods");
            assert_eq!(
                n, 0,
                "{name} {scalar}: {n} allocations over {STEPS} closed-loop steps"
            );
            // A run-away loop's failed periods restart it: that path allocates nothing too.
            // So do the f32 runs of more than 3 modes per link (the spin-up beam's 5), whose
            // high mode shapes f32 cannot evaluate (docs/models/modes_per_link.md: mode counts
            // above 3 are for f64).
            let f32_beyond_its_modes = scalar == "f32" && modes_per_link(name) > 3;
            if !common::RUN_AWAY.contains(&name) && !f32_beyond_its_modes {
                assert_eq!(failed, 0, "{name} {scalar}: the closed loop diverged");
            }
            checked += 1;
        }
    }
    // Every shipped scenario, in both scalars.
    assert_eq!(checked, 2 * shipped::names().count());
    assert!(checked >= 2 * 27, "{checked}");
}

#[test]
fn every_shipped_closed_loop_allocates_nothing_with_the_imex_step() {
    // The implicit-friction step in the loop: on the friction plants (the Feliu loops) the
    // joint friction implicit, elsewhere its explicit part. Whether a loop stays finite with
    // it is not the point here (1 ms steps of a stiff plant may not); that it allocates
    // nothing, restarts included, is.
    for name in shipped::names() {
        for (scalar, (n, failed)) in [
            ("f64", allocations::<f64>(name, Some(Method::ImexFriction))),
            ("f32", allocations::<f32>(name, Some(Method::ImexFriction))),
        ] {
            println!("{name} {scalar}, IMEX: {n} allocations, {failed} failed periods");
            assert_eq!(
                n, 0,
                "{name} {scalar}, IMEX: {n} allocations over {STEPS} closed-loop steps"
            );
        }
    }
}

/// 10⁵ samples of a ZVD shaper's delay line (on a 2-vector) and of the state-feedback law,
/// in `T`: the counts of allocations.
fn shaper_and_state_feedback_allocations<T: RealField + Copy>() -> (usize, usize) {
    use flexarm::ctrl::laws::state_feedback::{FullState, StateFeedback};
    use flexarm::ctrl::shaping::{Mode, Shaper};
    use flexarm::ctrl::TorqueLimits;
    use flexarm::dyn_core::nalgebra::SMatrix;
    let c = |x: f64| flexarm::dyn_core::nalgebra::convert::<f64, T>(x);
    let mode = Mode::from_hz(c(2.0), c(0.05)).unwrap();
    let shaper = Shaper::<T, 3>::zvd(&mode).unwrap();
    let discrete = shaper.discretize::<6, 1024>(c(1e-3)).unwrap();
    let mut line = discrete.initial_state(SVector::<T, 2>::zeros());
    let shaping = allocations_during(|| {
        for k in 0..100_000 {
            let x = SVector::<T, 2>::new(c((k % 7) as f64), c(1.0));
            black_box(discrete.apply(&mut line, black_box(x)));
        }
    });
    let law = StateFeedback::<T, 12, 2, 2>::with_integral(
        SMatrix::from_fn(|i, j| c((i + j) as f64 * 0.1)),
        SVector::zeros(),
        SVector::zeros(),
        SMatrix::from_fn(|i, j| if i == j { T::one() } else { T::zero() }),
        SMatrix::from_fn(|i, j| if i == j { c(0.5) } else { T::zero() }),
        c(1e-3),
        TorqueLimits::symmetric(SVector::from_element(c(10.0))).unwrap(),
    )
    .unwrap();
    let mut s = law.initial_state();
    let feedback = allocations_during(|| {
        for k in 0..100_000 {
            let x = FullState(SVector::<T, 12>::from_element(c((k % 5) as f64 * 0.01)));
            black_box(law.update(
                &mut s,
                flex_ctrl::Instant::new(k as u64, T::one()),
                black_box(&x),
            ));
        }
    });
    (shaping, feedback)
}

#[test]
fn the_shaper_and_the_state_feedback_law_allocate_nothing() {
    assert_eq!(shaper_and_state_feedback_allocations::<f64>(), (0, 0));
    assert_eq!(shaper_and_state_feedback_allocations::<f32>(), (0, 0));
}

/// `plant.modes_per_link` of a shipped flexible-arm scenario (2, the papers', otherwise).
fn modes_per_link(name: &str) -> usize {
    match shipped::scenario(name).map(|s| s.plant) {
        Ok(flexarm::scenario::PlantSpec::FlexibleArm(arm)) => arm.modes_per_link.unwrap_or(2),
        _ => 2,
    }
}
