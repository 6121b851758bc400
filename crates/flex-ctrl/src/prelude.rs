//! What a firmware needs to run a law, in one `use flex_ctrl::prelude::*;`.
//!
//! The vector types come from the same `nalgebra` the laws are written in, the plant types from
//! the same `flex_dyn`, so a firmware crate depends on `flex-ctrl` alone. The aliases spell the
//! two-link arm's sizes once (2 links, 2 modes per link, N = L(1 + M) = 6 coordinates, a state
//! of 2N = 12): a user names `TwoLinkDeLucaSiciliano<f32>`, not `DeLucaSiciliano<f32, 2, 2, 6>`.
//! Where a constructor takes the arm, the sizes are inferred from it and need no alias at all.
//!
//! ```
//! use flex_ctrl::prelude::*;
//!
//! let arm = TwoLinkFlexibleArm::<f32>::new(FlexibleArmParams::de_luca_siciliano()).unwrap();
//! let law: TwoLinkDeLucaSiciliano<f32> = DeLucaSiciliano::new(
//!     arm,
//!     Vector2::new(18.0, 18.0),
//!     Vector2::new(10.0, 2.0),
//!     Vector2::new(-0.785, 0.0),
//!     GravityCompensation::Constant,
//!     TorqueLimits::unlimited(),
//! )
//! .unwrap();
//! let sensors = TwoLinkJointSensors::<f32>::from_coordinates(
//!     &SVector::<f32, 6>::zeros(),
//!     &SVector::<f32, 6>::zeros(),
//! );
//! let out = law.update(&mut (), Instant::new(0, 1e-3), &sensors);
//! assert!(out.torque.iter().all(|u| u.is_finite()));
//! ```

pub use crate::closed_loop::ClosedLoop;
pub use crate::law::{ControlLaw, Output, TorqueLimits};
pub use crate::laws::deluca_siciliano::{
    DeLucaSiciliano, DeLucaSicilianoRuntime, DeLucaSicilianoTracking, GravityCompensation,
    JointSensors,
};
pub use crate::laws::state_feedback::{FullState, StateFeedback};
pub use crate::observer::{
    Estimated, FromEstimate, LinearObserver, Observer, ObserverGains, ObserverState,
};
pub use crate::time::Instant;
pub use crate::trajectory::{Sample, Sinusoid, TickExactSinusoid, Trajectory};
pub use flex_dyn::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm, TwoLinkFlexibleArm};
pub use flex_dyn::sensors::{Channel, SensorArray};
pub use flex_dyn::{Method, ParamError, State};
pub use nalgebra::{SMatrix, SVector, Vector1, Vector2, Vector3};

/// De Luca–Siciliano's PD+ (eq. 8) on the two-link arm with two modes per link.
pub type TwoLinkDeLucaSiciliano<T> = DeLucaSiciliano<T, 2, 2, 6>;
/// Eq. 8's runtime half (constants, no model) on the two-link arm with two modes per link.
pub type TwoLinkDeLucaSicilianoRuntime<T> = DeLucaSicilianoRuntime<T, 2, 2>;
/// The two-link arm's joint sensors (θ, θ̇ per joint; δ per mode).
pub type TwoLinkJointSensors<T> = JointSensors<T, 2, 2>;
/// The steady-state observer of the two-link arm's 12 states from `Y` readings.
pub type TwoLinkObserver<T, const Y: usize> = LinearObserver<T, 12, 2, Y>;
