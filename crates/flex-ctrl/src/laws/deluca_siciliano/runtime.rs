//! Eq. 8's runtime half: [`DeLucaSicilianoRuntime`], the law from plain numbers (the
//! firmware side of the design/runtime split; [`DeLucaSiciliano`](super::DeLucaSiciliano) is
//! the design side).

use super::{
    check_finite, check_positive, pd_plus, DeLucaSicilianoTerms, JointSensors, SET_POINT_FIELD,
};
use crate::time::Instant;
use crate::{ControlLaw, Output, TorqueLimits};
use flex_dyn::ParamError;
use nalgebra::{RealField, SVector};

/// The runtime half of eq. 8 (the design/runtime split of `docs/embedded.md`): the joint PD
/// with its constant gravity feedforward as plain numbers, and no model.
///
/// [`DeLucaSiciliano::new`] with [`GravityCompensation::Constant`] is the design half: it
/// solves eq. 9 for δ_des and evaluates g_θ(θ_des, δ_des) on the arm model, which needs the
/// arm's modal analysis first. A firmware does that on the host (in `build.rs`, in `f64`),
/// writes [`DeLucaSiciliano::runtime`]'s gains, set point and feedforward as constants, and
/// rebuilds the law on the device with [`from_parts`](Self::from_parts): the microcontroller
/// then runs no modal analysis and no static solve, and keeps no copy of the model. Its
/// [`update`](ControlLaw::update) is `DeLucaSiciliano`'s, term for term (same arithmetic, the
/// same torque bit for bit for the same numbers).
///
/// Eq. 30 ([`GravityCompensation::Configuration`]) has no runtime half of this kind: it
/// evaluates the model's gravity at every update.
///
/// [`DeLucaSiciliano::new`]: super::DeLucaSiciliano::new
/// [`DeLucaSiciliano::runtime`]: super::DeLucaSiciliano::runtime
/// [`GravityCompensation::Constant`]: super::GravityCompensation::Constant
/// [`GravityCompensation::Configuration`]: super::GravityCompensation::Configuration
///
/// ```
/// use flex_ctrl::prelude::*;
///
/// // Design (host, f64).
/// let arm = TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano()).unwrap();
/// let (kp, kd) = (Vector2::new(18.0, 18.0), Vector2::new(10.0, 2.0));
/// let design = DeLucaSiciliano::new(
///     arm,
///     kp,
///     kd,
///     Vector2::new(-0.785, 0.0),
///     GravityCompensation::Constant,
///     TorqueLimits::unlimited(),
/// )
/// .unwrap();
/// let parts = design.runtime().unwrap();
/// let feedforward: [f64; 2] = (*parts.feedforward()).into(); // → a build-time constant
///
/// // Runtime (device): the same law from the numbers alone.
/// let law: TwoLinkDeLucaSicilianoRuntime<f64> = DeLucaSicilianoRuntime::from_parts(
///     kp,
///     kd,
///     Vector2::new(-0.785, 0.0),
///     Vector2::from(feedforward),
///     TorqueLimits::unlimited(),
/// )
/// .unwrap();
/// let s = TwoLinkJointSensors::from_coordinates(&SVector::<f64, 6>::zeros(), &SVector::zeros());
/// let now = Instant::new(0, 1e-3);
/// assert_eq!(law.update(&mut (), now, &s), design.update(&mut (), now, &s));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLucaSicilianoRuntime<T: RealField + Copy, const L: usize, const M: usize> {
    pub(super) kp: SVector<T, L>,
    pub(super) kd: SVector<T, L>,
    pub(super) theta_des: SVector<T, L>,
    pub(super) feedforward: SVector<T, L>,
    pub(super) limits: TorqueLimits<T, L>,
}

/// The field [`DeLucaSicilianoRuntime::from_parts`] names when the feedforward is not finite.
pub const FEEDFORWARD_FIELD: &str = "feedforward_nm";

impl<T: RealField + Copy, const L: usize, const M: usize> DeLucaSicilianoRuntime<T, L, M> {
    /// Eq. 8 from its numbers: diagonal gains `kp` (N m/rad) and `kd` (N m s/rad), both > 0,
    /// the set point `theta_des_rad`, and the feedforward g_θ(θ_des, δ_des) (N m) that
    /// [`DeLucaSiciliano::feedforward`](super::DeLucaSiciliano::feedforward) computed for that
    /// set point.
    ///
    /// # Errors
    /// A [`ParamError`] naming `kp` / `kd` (not finite and > 0), [`SET_POINT_FIELD`] or
    /// [`FEEDFORWARD_FIELD`] (not finite), with the joint's index.
    pub fn from_parts(
        kp: SVector<T, L>,
        kd: SVector<T, L>,
        theta_des_rad: SVector<T, L>,
        feedforward_nm: SVector<T, L>,
        limits: TorqueLimits<T, L>,
    ) -> Result<Self, ParamError> {
        check_positive("kp", &kp)?;
        check_positive("kd", &kd)?;
        check_finite(SET_POINT_FIELD, &theta_des_rad)?;
        check_finite(FEEDFORWARD_FIELD, &feedforward_nm)?;
        Ok(Self {
            kp,
            kd,
            theta_des: theta_des_rad,
            feedforward: feedforward_nm,
            limits,
        })
    }

    /// K_P (N m/rad).
    pub fn kp(&self) -> &SVector<T, L> {
        &self.kp
    }

    /// K_D (N m s/rad).
    pub fn kd(&self) -> &SVector<T, L> {
        &self.kd
    }

    /// The joint set point θ_des (rad).
    pub fn theta_des(&self) -> &SVector<T, L> {
        &self.theta_des
    }

    /// The constant feedforward g_θ(θ_des, δ_des) (N m).
    pub fn feedforward(&self) -> &SVector<T, L> {
        &self.feedforward
    }

    /// The actuator limits.
    pub fn limits(&self) -> &TorqueLimits<T, L> {
        &self.limits
    }
}

impl<T: RealField + Copy, const L: usize, const M: usize> ControlLaw<T, L>
    for DeLucaSicilianoRuntime<T, L, M>
{
    type Sensors = JointSensors<T, L, M>;
    type State = ();
    type Terms = DeLucaSicilianoTerms<T, L>;

    fn initial_state(&self) {}

    fn update(
        &self,
        _state: &mut (),
        _now: Instant<T>,
        s: &Self::Sensors,
    ) -> Output<T, L, Self::Terms> {
        pd_plus(
            &self.kp,
            &self.kd,
            &self.theta_des,
            self.feedforward,
            &self.limits,
            s,
        )
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::super::{DeLucaSiciliano, GravityCompensation};
    use super::*;
    use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
    use nalgebra::{Vector2, Vector6};

    fn arm() -> TwoLinkFlexibleArm<f64> {
        TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano()).unwrap()
    }

    fn reading(q: Vector6<f64>, qd: Vector6<f64>) -> JointSensors<f64, 2, 2> {
        JointSensors::from_coordinates(&q, &qd)
    }

    #[test]
    fn the_runtime_half_is_eq_8_bit_for_bit_without_the_model() {
        let (kp, kd) = (Vector2::new(18.0, 18.0), Vector2::new(10.0, 2.0));
        let goal = Vector2::new(-core::f64::consts::FRAC_PI_4, 0.0);
        let limits = TorqueLimits::symmetric(Vector2::new(3.0, 30.0)).unwrap();
        let law = DeLucaSiciliano::new(arm(), kp, kd, goal, GravityCompensation::Constant, limits)
            .unwrap();
        let parts = law.runtime().unwrap();
        let runtime = DeLucaSicilianoRuntime::<f64, 2, 2>::from_parts(
            *parts.kp(),
            *parts.kd(),
            *parts.theta_des(),
            *parts.feedforward(),
            *parts.limits(),
        )
        .unwrap();
        assert_eq!(runtime, parts);
        assert_eq!(runtime.feedforward(), law.feedforward());
        for (q, qd) in [
            (
                Vector6::new(-1.57, 0.0, 0.0, 0.0, 0.0, 0.0),
                Vector6::zeros(),
            ),
            (
                Vector6::new(-0.9, 0.3, -0.1, 0.01, -0.02, 0.003),
                Vector6::new(0.4, -1.2, 0.3, 0.0, 0.1, -0.2),
            ),
        ] {
            let s = reading(q, qd);
            let now = Instant::new(7, 1e-3);
            let (a, b) = (
                law.update(&mut (), now, &s),
                runtime.update(&mut (), now, &s),
            );
            assert_eq!(a, b);
        }
        // The first reading saturates joint 1 at its 3 N m: the limits carried over.
        let out = runtime.update(
            &mut (),
            Instant::new(0, 1e-3),
            &reading(
                Vector6::new(-1.57, 0.0, 0.0, 0.0, 0.0, 0.0),
                Vector6::zeros(),
            ),
        );
        assert_eq!(out.torque[0].abs(), 3.0);
        // Eq. 30 has no runtime half.
        let eq30 = DeLucaSiciliano::new(
            arm(),
            kp,
            kd,
            goal,
            GravityCompensation::Configuration,
            limits,
        )
        .unwrap();
        assert!(eq30.runtime().is_none());
    }

    #[test]
    fn runtime_parts_are_checked_naming_the_field() {
        let ok = Vector2::new(1.0, 1.0);
        let parts = |kp, kd, theta, ff| {
            DeLucaSicilianoRuntime::<f64, 2, 2>::from_parts(
                kp,
                kd,
                theta,
                ff,
                TorqueLimits::unlimited(),
            )
            .unwrap_err()
        };
        let bad = Vector2::new(1.0, f64::NAN);
        for (e, field) in [
            (parts(Vector2::new(0.0, 1.0), ok, ok, ok), "kp"),
            (parts(ok, Vector2::new(-1.0, 1.0), ok, ok), "kd"),
            (parts(ok, ok, bad, ok), SET_POINT_FIELD),
            (parts(ok, ok, ok, bad), FEEDFORWARD_FIELD),
        ] {
            assert_eq!(e.field, field);
        }
        assert_eq!(parts(ok, ok, ok, bad).index, Some(1));
    }
}
