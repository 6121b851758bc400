//! Joint PD + gravity feedforward for flexible-link arms under gravity (De Luca–Siciliano,
//! "Regulation of flexible arms under gravity", IEEE T-RA 9(4), 1993; seed 001).
//!
//! - [`GravityCompensation::Constant`], eq. 8–9:
//!   `u = K_P (θ_des − θ) − K_D θ̇ + g_θ(θ_des, δ_des)`, `δ_des = −K⁻¹ g_δ(θ_des)`. The
//!   feedforward is a constant computed once from the model at configuration time. On hardware
//!   the law reads only the joint encoders and the joint rates (tachometers or differentiated
//!   encoders): no feedback from the link deflections.
//! - [`GravityCompensation::Configuration`], eq. 30:
//!   `u = K_P (θ_des − θ) − K_D θ̇ + g_θ(θ, δ)`: gravity compensated at the measured
//!   configuration, which needs the modal deflections δ too — on hardware from strain gauges
//!   at the link bases turned into modal coordinates.
//! - [`tip_set_point`], eq. 31: the θ_des that puts the statically deflected tip,
//!   `kin(θ, −K⁻¹ g_δ(θ))`, on a desired point, by Newton's method with a fixed iteration count.
//!
//! The paper's stability conditions (12)–(15) — λ_min(K_P) and λ_min(K) above the gravity
//! gradient bound α — are sufficient only and not checked here; gains are only required to be
//! positive (K_P > 0, K_D > 0).

use crate::time::Instant;
use crate::{ControlLaw, Output, TorqueLimits};
use core::fmt;
use flex_dyn::models::flexible_link::FlexibleLinkArm;
use flex_dyn::{ParamError, Plant};
use nalgebra::{Matrix2, RealField, SMatrix, SVector, Vector2};

mod runtime;
pub use runtime::{DeLucaSicilianoRuntime, FEEDFORWARD_FIELD};

fn cst<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// Which gravity term the PD is completed with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GravityCompensation {
    /// Constant feedforward `g_θ(θ_des, δ_des)` (seed 001 eq. 8–9): joint sensors only.
    Constant,
    /// Gravity at the measured configuration `g_θ(θ, δ)` (seed 001 eq. 30): needs δ.
    Configuration,
}

/// What the law reads: joint angles and rates, and the modal link deflections (used only by
/// [`GravityCompensation::Configuration`]; ignored, and may be left zero, otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSensors<T: RealField + Copy, const L: usize, const M: usize> {
    /// Joint angles θ (rad), from the joint encoders.
    pub theta_rad: SVector<T, L>,
    /// Joint rates θ̇ (rad/s).
    pub theta_rate_rad_s: SVector<T, L>,
    /// Modal deflections δ (m): column i holds δ_i1 … δ_iM of link i, as strain gauges at the
    /// link bases reconstruct them.
    pub deflection_m: SMatrix<T, M, L>,
}

impl<T: RealField + Copy, const L: usize, const M: usize> JointSensors<T, L, M> {
    /// Ideal sensors read from generalized coordinates `q = (θ, δ₁₁ … δ_LM)` and rates laid out
    /// as in [`FlexibleLinkArm`] (a simulation helper: entries beyond `q`'s length read 0).
    pub fn from_coordinates<const N: usize>(q: &SVector<T, N>, qd: &SVector<T, N>) -> Self {
        let at = |v: &SVector<T, N>, k: usize| v.get(k).copied().unwrap_or_else(T::zero);
        Self {
            theta_rad: SVector::from_fn(|i, _| at(q, i)),
            theta_rate_rad_s: SVector::from_fn(|i, _| at(qd, i)),
            deflection_m: SMatrix::from_fn(|j, i| at(q, L + i * M + j)),
        }
    }
}

/// The terms of one update, each in N m per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLucaSicilianoTerms<T: RealField + Copy, const L: usize> {
    /// K_P (θ_des − θ).
    pub proportional: SVector<T, L>,
    /// −K_D θ̇.
    pub derivative: SVector<T, L>,
    /// g_θ(θ_des, δ_des) (eq. 8) or g_θ(θ, δ) (eq. 30).
    pub gravity: SVector<T, L>,
}

/// The field [`DeLucaSiciliano::new`] names when the set point θ_des is not finite (the
/// identifier its [`ParamError::field`] carries, for callers that place the error).
pub const SET_POINT_FIELD: &str = "theta_des_rad";

/// The joint PD+ regulator of seed 001 (eq. 8 or eq. 30) for an L-link flexible arm with M
/// modes per link. Holds a copy of the arm model for the gravity terms.
#[derive(Debug, Clone, PartialEq)]
pub struct DeLucaSiciliano<T: RealField + Copy, const L: usize, const M: usize, const N: usize> {
    arm: FlexibleLinkArm<T, L, M, N>,
    kp: SVector<T, L>,
    kd: SVector<T, L>,
    theta_des: SVector<T, L>,
    q_des: SVector<T, N>,
    feedforward: SVector<T, L>,
    compensation: GravityCompensation,
    limits: TorqueLimits<T, L>,
}

fn check_positive<T: RealField + Copy, const L: usize>(
    field: &'static str,
    v: &SVector<T, L>,
) -> Result<(), ParamError> {
    for (i, x) in v.iter().enumerate() {
        if !(x.is_finite() && *x > T::zero()) {
            return Err(ParamError {
                field,
                index: Some(i),
                group: "",
                requirement: "must be finite and > 0",
                value: x.to_subset().unwrap_or(f64::NAN),
            });
        }
    }
    Ok(())
}

fn check_finite<T: RealField + Copy, const L: usize>(
    field: &'static str,
    v: &SVector<T, L>,
) -> Result<(), ParamError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(ParamError {
            field,
            index: Some(i),
            group: "",
            requirement: "must be finite",
            value: v[i].to_subset().unwrap_or(f64::NAN),
        }),
    }
}

impl<T: RealField + Copy, const L: usize, const M: usize, const N: usize>
    DeLucaSiciliano<T, L, M, N>
{
    /// Configures the law: diagonal gains `kp` (N m/rad) and `kd` (N m s/rad), both > 0, the
    /// joint set point `theta_des_rad`, and computes δ_des = −K⁻¹ g_δ(θ_des) (eq. 9) and the
    /// constant feedforward g_θ(θ_des, δ_des) from the model once.
    pub fn new(
        arm: FlexibleLinkArm<T, L, M, N>,
        kp: SVector<T, L>,
        kd: SVector<T, L>,
        theta_des_rad: SVector<T, L>,
        compensation: GravityCompensation,
        limits: TorqueLimits<T, L>,
    ) -> Result<Self, ParamError> {
        check_positive("kp", &kp)?;
        check_positive("kd", &kd)?;
        check_finite(SET_POINT_FIELD, &theta_des_rad)?;
        let q_des = arm.static_configuration(&embed(&theta_des_rad));
        let feedforward = arm.gravity_forces(&q_des).fixed_rows::<L>(0).into_owned();
        Ok(Self {
            arm,
            kp,
            kd,
            theta_des: theta_des_rad,
            q_des,
            feedforward,
            compensation,
            limits,
        })
    }

    /// The joint set point θ_des (rad).
    pub fn theta_des(&self) -> &SVector<T, L> {
        &self.theta_des
    }

    /// The desired configuration q_des = (θ_des, δ_des) with δ_des from eq. 9.
    pub fn q_des(&self) -> &SVector<T, N> {
        &self.q_des
    }

    /// The constant feedforward g_θ(θ_des, δ_des) of eq. 8 (N m).
    pub fn feedforward(&self) -> &SVector<T, L> {
        &self.feedforward
    }

    /// The model copy the law uses.
    pub fn arm(&self) -> &FlexibleLinkArm<T, L, M, N> {
        &self.arm
    }

    /// The runtime half of eq. 8: the gains, set point, feedforward and limits as plain
    /// numbers, for a firmware to compile in ([`DeLucaSicilianoRuntime`]). `None` for
    /// [`GravityCompensation::Configuration`], whose gravity term needs the model at every
    /// update.
    pub fn runtime(&self) -> Option<DeLucaSicilianoRuntime<T, L, M>> {
        match self.compensation {
            GravityCompensation::Constant => Some(DeLucaSicilianoRuntime {
                kp: self.kp,
                kd: self.kd,
                theta_des: self.theta_des,
                feedforward: self.feedforward,
                limits: self.limits,
            }),
            GravityCompensation::Configuration => None,
        }
    }
}

/// θ in the first L entries of an N-vector, zeros below.
fn embed<T: RealField + Copy, const L: usize, const N: usize>(
    theta: &SVector<T, L>,
) -> SVector<T, N> {
    SVector::from_fn(|k, _| if k < L { theta[k] } else { T::zero() })
}

impl<T: RealField + Copy, const L: usize, const M: usize, const N: usize> ControlLaw<T, L>
    for DeLucaSiciliano<T, L, M, N>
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
        let gravity = match self.compensation {
            GravityCompensation::Constant => self.feedforward,
            GravityCompensation::Configuration => measured_gravity(&self.arm, s),
        };
        pd_plus(
            &self.kp,
            &self.kd,
            &self.theta_des,
            gravity,
            &self.limits,
            s,
        )
    }
}

/// `K_P (θ_des − θ) − K_D θ̇ + gravity`, limited: eq. 8 / eq. 30 once the gravity term is
/// known, shared by [`DeLucaSiciliano`] and [`DeLucaSicilianoRuntime`] so that the two give
/// the same torque bit for bit.
fn pd_plus<T: RealField + Copy, const L: usize, const M: usize>(
    kp: &SVector<T, L>,
    kd: &SVector<T, L>,
    theta_des: &SVector<T, L>,
    gravity: SVector<T, L>,
    limits: &TorqueLimits<T, L>,
    s: &JointSensors<T, L, M>,
) -> Output<T, L, DeLucaSicilianoTerms<T, L>> {
    let proportional = kp.component_mul(&(theta_des - s.theta_rad));
    let derivative = -kd.component_mul(&s.theta_rate_rad_s);
    limits.output(
        proportional + derivative + gravity,
        DeLucaSicilianoTerms {
            proportional,
            derivative,
            gravity,
        },
    )
}

/// The PD+ of eq. 8 / eq. 30 with a moving set point: `θ_des(t)`, `θ̇_des(t)` from a reference
/// trajectory `R` (a rest-to-rest move, shaped or not), so that the arm is commanded through a
/// move instead of stepped to its goal.
///
/// ```text
/// u = K_P (θ_d(t) − θ) + K_D (θ̇_d(t) − θ̇) + g_θ(θ_d(t), δ_d(θ_d(t))),  δ_d(θ) = −K⁻¹ g_δ(θ)
/// ```
///
/// ([`GravityCompensation::Constant`]; [`GravityCompensation::Configuration`] keeps eq. 30's
/// `g_θ(θ, δ)` at the measured configuration). Derivation: eq. 8 holds the arm at rest at
/// `q_d = (θ_d, δ_d)`, where `K δ_d + g_δ(θ_d) = 0` (eq. 9) and `g_θ(q_d)` is the joint torque
/// that balances gravity there. Along a path the same feedforward evaluated at the current
/// reference is the quasi-static torque: the torque that would hold the arm, statically
/// deflected, at each reference pose; the inertial torque of the move is left to the PD (no
/// `M(q) q̈_d` term: the deflections' reference accelerations would need the non-causal
/// inverse of the flexible dynamics). The derivative acts on the velocity error
/// `θ̇_d − θ̇` — with `−K_D θ̇`, the D term would brake the move and the joints would trail a
/// constant-speed reference by `K_P⁻¹ K_D θ̇_d`. Once the reference is at rest, `θ_d` constant and
/// `θ̇_d = 0`, the law *is* eq. 8 (or eq. 30) at that set point, and seed 001's regulation
/// argument (its conditions (12)–(15) on `K_P` and `K`) applies from then on: a transient
/// left by the move decays as it would from any initial state.
///
/// Work per update: one trajectory sample and, for the constant compensation, one
/// `static_configuration` and one gravity evaluation of the model (fixed work; the model's
/// gravity is evaluated once, at `δ = 0`, for `g_δ`, and once at `q_d`).
#[derive(Debug, Clone, PartialEq)]
pub struct DeLucaSicilianoTracking<T, const L: usize, const M: usize, const N: usize, R>
where
    T: RealField + Copy,
{
    arm: FlexibleLinkArm<T, L, M, N>,
    kp: SVector<T, L>,
    kd: SVector<T, L>,
    reference: R,
    compensation: GravityCompensation,
    limits: TorqueLimits<T, L>,
}

impl<T: RealField + Copy, const L: usize, const M: usize, const N: usize, R>
    DeLucaSicilianoTracking<T, L, M, N, R>
{
    /// Configures the law: diagonal gains `kp` (N m/rad) and `kd` (N m s/rad), both > 0, the
    /// reference `reference` of the joint angles.
    ///
    /// # Errors
    /// `kp` / `kd` (with the joint's index) not finite and > 0.
    pub fn new(
        arm: FlexibleLinkArm<T, L, M, N>,
        kp: SVector<T, L>,
        kd: SVector<T, L>,
        reference: R,
        compensation: GravityCompensation,
        limits: TorqueLimits<T, L>,
    ) -> Result<Self, ParamError> {
        check_positive("kp", &kp)?;
        check_positive("kd", &kd)?;
        Ok(Self {
            arm,
            kp,
            kd,
            reference,
            compensation,
            limits,
        })
    }

    /// The reference tracked.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// The model copy the law uses.
    pub fn arm(&self) -> &FlexibleLinkArm<T, L, M, N> {
        &self.arm
    }
}

/// g_θ at the measured configuration (eq. 30).
fn measured_gravity<T: RealField + Copy, const L: usize, const M: usize, const N: usize>(
    arm: &FlexibleLinkArm<T, L, M, N>,
    s: &JointSensors<T, L, M>,
) -> SVector<T, L> {
    let mut q = embed::<T, L, N>(&s.theta_rad);
    for i in 0..L {
        for j in 0..M {
            q[L + i * M + j] = s.deflection_m[(j, i)];
        }
    }
    arm.gravity_forces(&q).fixed_rows::<L>(0).into_owned()
}

impl<T, const L: usize, const M: usize, const N: usize, R> ControlLaw<T, L>
    for DeLucaSicilianoTracking<T, L, M, N, R>
where
    T: RealField + Copy,
    R: crate::trajectory::Trajectory<T, L> + Clone,
{
    type Sensors = JointSensors<T, L, M>;
    type State = ();
    type Terms = DeLucaSicilianoTerms<T, L>;

    fn initial_state(&self) {}

    fn update(
        &self,
        _state: &mut (),
        now: Instant<T>,
        s: &Self::Sensors,
    ) -> Output<T, L, Self::Terms> {
        let r = self.reference.sample_at(now);
        let theta_des = r.position();
        let proportional = self.kp.component_mul(&(theta_des - s.theta_rad));
        let derivative = self.kd.component_mul(&(r.velocity() - s.theta_rate_rad_s));
        let gravity = match self.compensation {
            GravityCompensation::Constant => {
                let q_des = self.arm.static_configuration(&embed(&theta_des));
                self.arm
                    .gravity_forces(&q_des)
                    .fixed_rows::<L>(0)
                    .into_owned()
            }
            GravityCompensation::Configuration => measured_gravity(&self.arm, s),
        };
        self.limits.output(
            proportional + derivative + gravity,
            DeLucaSicilianoTerms {
                proportional,
                derivative,
                gravity,
            },
        )
    }
}

/// Newton iterations of [`tip_set_point`]: fixed, so configuration time is bounded too.
/// Quadratic convergence makes 30 far more than the arm's workspace needs from any guess on
/// the right elbow branch; the residual is checked at the end.
pub const TIP_SET_POINT_ITERATIONS: usize = 30;

/// Largest Newton step (rad, Euclidean norm): keeps the iterate on the elbow branch of the
/// initial guess instead of jumping across the workspace when the Jacobian is nearly singular.
const MAX_STEP_RAD: f64 = 0.5;

/// The solution of seed 001 eq. 31.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipSetPoint<T: RealField + Copy, const N: usize> {
    /// θ_des (rad).
    pub theta_rad: Vector2<T>,
    /// The static configuration (θ_des, −K⁻¹ g_δ(θ_des)).
    pub q: SVector<T, N>,
    /// |kin(θ_des, δ_des) − p_des| (m) after the last iteration.
    pub residual_m: T,
}

/// Why [`tip_set_point`] failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SetPointError {
    /// The Jacobian of eq. 31 was singular (arm stretched or folded) at the given iteration.
    SingularJacobian {
        /// Newton iteration (0-based).
        iteration: usize,
    },
    /// The residual after [`TIP_SET_POINT_ITERATIONS`] iterations exceeded the tolerance
    /// (target out of reach, or the guess on a branch that does not reach it).
    NotConverged {
        /// Final residual (m).
        residual_m: f64,
    },
    /// The target, guess or tolerance was not finite, or the tolerance not > 0.
    BadInput,
}

impl fmt::Display for SetPointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SingularJacobian { iteration } => {
                write!(
                    f,
                    "tip set point: singular Jacobian at iteration {iteration}"
                )
            }
            Self::NotConverged { residual_m } => write!(
                f,
                "tip set point: residual {residual_m} m after {TIP_SET_POINT_ITERATIONS} iterations"
            ),
            Self::BadInput => write!(f, "tip set point: non-finite target/guess or bad tolerance"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SetPointError {}

/// Solves seed 001 eq. 31, `kin(θ, −K⁻¹ g_δ(θ)) = p_des`, for the joint set point of a planar
/// two-link flexible arm: the θ_des at which the arm, deflected by gravity at rest, has its
/// real tip at `p_des_m`. Newton's method on the model with [`TIP_SET_POINT_ITERATIONS`]
/// iterations (fixed work), from `theta_guess_rad`, whose elbow sign chooses the branch. The
/// Jacobian is J_θ + J_δ ∂δ_eq/∂θ, the last factor by central differences of the static
/// deflection. Fails unless the final residual is ≤ `tolerance_m`. Configuration-time only.
pub fn tip_set_point<T: RealField + Copy, const M: usize, const N: usize>(
    arm: &FlexibleLinkArm<T, 2, M, N>,
    p_des_m: Vector2<T>,
    theta_guess_rad: Vector2<T>,
    tolerance_m: T,
) -> Result<TipSetPoint<T, N>, SetPointError> {
    let finite = p_des_m
        .iter()
        .chain(theta_guess_rad.iter())
        .all(|x| x.is_finite());
    if !(finite && tolerance_m.is_finite() && tolerance_m > T::zero()) {
        return Err(SetPointError::BadInput);
    }
    let q_of = |theta: &Vector2<T>| arm.static_configuration(&embed(theta));
    let h = T::default_epsilon().sqrt() * cst::<T>(10.0);
    let max_step = cst::<T>(MAX_STEP_RAD);
    let mut theta = theta_guess_rad;
    for iteration in 0..TIP_SET_POINT_ITERATIONS {
        let q = q_of(&theta);
        let kin = arm.tip_kinematics(&q, &SVector::zeros());
        let residual = kin.position - p_des_m;
        let mut jac = Matrix2::<T>::zeros();
        for a in 0..2 {
            let mut tp = theta;
            let mut tm = theta;
            tp[a] += h;
            tm[a] -= h;
            // ∂q_eq/∂θ_a = (e_a, ∂δ_eq/∂θ_a): its joint rows are exact (unit vector), so the
            // product gives J_θ e_a + J_δ ∂δ_eq/∂θ_a in one go.
            let dq = (q_of(&tp) - q_of(&tm)) / (h + h);
            let col = kin.jacobian * dq;
            jac.set_column(a, &col);
        }
        let step = jac
            .try_inverse()
            .map(|inv| -(inv * residual))
            .ok_or(SetPointError::SingularJacobian { iteration })?;
        let norm = step.norm();
        theta += if norm > max_step {
            step * (max_step / norm)
        } else {
            step
        };
    }
    let q = q_of(&theta);
    let residual_m = (arm.tip_position(&q) - p_des_m).norm();
    if residual_m.is_finite() && residual_m <= tolerance_m {
        Ok(TipSetPoint {
            theta_rad: theta,
            q,
            residual_m,
        })
    } else {
        Err(SetPointError::NotConverged {
            residual_m: residual_m.to_subset().unwrap_or(f64::NAN),
        })
    }
}

impl<T: RealField + Copy, const L: usize> crate::NamedTerms<T> for DeLucaSicilianoTerms<T, L> {
    fn for_each_term(&self, f: &mut dyn FnMut(&'static str, &[T])) {
        f("proportional", self.proportional.as_slice());
        f("derivative", self.derivative.as_slice());
        f("gravity", self.gravity.as_slice());
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::*;
    use crate::trajectory::{Polynomial, Sample, Trajectory};
    use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
    use nalgebra::Vector6;

    #[derive(Debug, Clone, Copy)]
    struct Still(Vector2<f64>);
    impl Trajectory<f64, 2> for Still {
        fn sample(&self, _t: f64) -> Sample<f64, 2> {
            Sample::at_rest(self.0)
        }
    }

    fn arm() -> TwoLinkFlexibleArm<f64> {
        TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano()).unwrap()
    }

    fn reading(q: Vector6<f64>, qd: Vector6<f64>) -> JointSensors<f64, 2, 2> {
        JointSensors::from_coordinates(&q, &qd)
    }

    #[test]
    fn at_a_constant_reference_tracking_is_eq_8_and_eq_30_bit_for_bit() {
        let (kp, kd) = (Vector2::new(18.0, 18.0), Vector2::new(10.0, 2.0));
        let goal = Vector2::new(-core::f64::consts::FRAC_PI_4, 0.0);
        for comp in [
            GravityCompensation::Constant,
            GravityCompensation::Configuration,
        ] {
            let eq8 =
                DeLucaSiciliano::new(arm(), kp, kd, goal, comp, TorqueLimits::unlimited()).unwrap();
            let tracking = DeLucaSicilianoTracking::new(
                arm(),
                kp,
                kd,
                Still(goal),
                comp,
                TorqueLimits::unlimited(),
            )
            .unwrap();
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
                let a = eq8.update(&mut (), Instant::at_seconds(0.7), &s);
                let b = tracking.update(&mut (), Instant::at_seconds(0.7), &s);
                assert_eq!(a.torque, b.torque, "{comp:?}");
                assert_eq!(a.terms, b.terms, "{comp:?}");
            }
        }
    }

    #[test]
    fn along_a_move_the_feedforward_is_the_static_torque_at_the_reference() {
        let (kp, kd) = (Vector2::new(18.0, 18.0), Vector2::new(10.0, 2.0));
        let move_ = Polynomial::<f64, 2>::quintic_rest_to_rest(
            0.0,
            2.0,
            Vector2::new(-1.2, 0.0),
            Vector2::new(-0.785, 0.3),
        )
        .unwrap();
        let law = DeLucaSicilianoTracking::new(
            arm(),
            kp,
            kd,
            move_,
            GravityCompensation::Constant,
            TorqueLimits::unlimited(),
        )
        .unwrap();
        let t = 0.8;
        let r = move_.sample(t);
        // On the reference, statically deflected: the whole command is the gravity term, and
        // it is the one eq. 8 would hold at that pose.
        let q_d = law.arm().static_configuration(&Vector6::new(
            r.position()[0],
            r.position()[1],
            0.0,
            0.0,
            0.0,
            0.0,
        ));
        let mut qd = Vector6::zeros();
        qd[0] = r.velocity()[0];
        qd[1] = r.velocity()[1];
        let out = law.update(&mut (), Instant::at_seconds(t), &reading(q_d, qd));
        let there = DeLucaSiciliano::new(
            arm(),
            kp,
            kd,
            r.position(),
            GravityCompensation::Constant,
            TorqueLimits::unlimited(),
        )
        .unwrap();
        assert_eq!(out.terms.proportional, Vector2::zeros());
        assert_eq!(out.terms.derivative, Vector2::zeros());
        assert_eq!(out.terms.gravity, *there.feedforward());
        // Off the reference: the PD acts on both errors.
        let q = q_d + Vector6::new(0.01, -0.02, 0.0, 0.0, 0.0, 0.0);
        let out = law.update(
            &mut (),
            Instant::at_seconds(t),
            &reading(q, Vector6::zeros()),
        );
        let want_d = kd.component_mul(&r.velocity());
        assert!((out.terms.derivative - want_d).norm() < 1e-15);
        assert!((out.terms.proportional - Vector2::new(-0.18, 0.36)).norm() < 1e-12);
    }

    #[test]
    fn gains_must_be_positive() {
        let e = DeLucaSicilianoTracking::new(
            arm(),
            Vector2::new(1.0, 1.0),
            Vector2::new(1.0, 0.0),
            Still(Vector2::zeros()),
            GravityCompensation::Constant,
            TorqueLimits::unlimited(),
        )
        .unwrap_err();
        assert_eq!((e.field, e.index), ("kd", Some(1)));
    }
}
