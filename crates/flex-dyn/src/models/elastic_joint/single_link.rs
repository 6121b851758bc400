//! Single-link elastic-joint arm: Spong's example as used by Taghirad–Khosravi (seed 004 §6.1,
//! eq. 60, Table 1).
//!
//! Coordinates `q = (q₁, q₂)`: link angle, then motor angle (gear-output side), both in rad,
//! measured from the downward vertical (`q₁ = 0`: link hanging, the stable equilibrium). One
//! input, the motor torque `u` (N·m). Equations of motion (eq. 60 with its typo corrected: the
//! motor row divides by the motor inertia `J`, not by the link inertia `I`; eq. 62 has it right):
//!
//! ```text
//! I q̈₁ + M g L sin q₁ + k (q₁ − q₂) = 0
//! J q̈₂             − k (q₁ − q₂) = u
//! ```
//!
//! `L` is the distance from the joint to the link's centre of mass, the length the gravity term
//! `M g L sin q₁` needs; Table 1's row "Length (2L)" then says the link is `2L` long with its
//! centre of mass at mid-length. `I` is the link inertia about the joint axis.

use super::{ElasticJointRobot, JointParams, RigidLinks, PAPER_GRAVITY_M_S2};
use crate::fixed_cost;
use crate::validate::{non_negative, positive, Field};
use crate::{DynamicsError, ParamError};
use nalgebra::{Matrix1, RealField, SVector, Vector1};

/// One rigid link swinging about a horizontal axis: a compound pendulum (seed 004 eq. 60).
///
/// Gravity energy `U_g = M g L (1 − cos q₁)`, zero with the link hanging down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumLink<T> {
    mass_kg: T,
    com_distance_m: T,
    inertia_kg_m2: T,
    gravity_m_s2: T,
    /// `M g L`, the gravity torque amplitude (computed once, in the order the step path used).
    gravity_torque_nm: T,
    /// `1 / I`: the link row's solve is a product.
    inv_inertia: T,
}

impl<T: RealField + Copy> PendulumLink<T> {
    /// A link of mass `M` (kg) with its centre of mass `L` (m) from the joint, inertia `I` about
    /// the joint axis (kg·m²) and gravity `g` (m/s², 0 for a vertical joint axis).
    ///
    /// Errors name the field: `mass_kg`, `com_distance_m` and `inertia_kg_m2` must be finite
    /// and positive, `gravity_m_s2` finite and ≥ 0. The inertia is not required to exceed `M L²` (the
    /// parallel-axis bound for a rigid body): the paper's own Table 1 values break it, and the
    /// model is well posed without it.
    pub fn new(
        mass_kg: T,
        com_distance_m: T,
        inertia_kg_m2: T,
        gravity_m_s2: T,
    ) -> Result<Self, ParamError> {
        Ok(Self::from_valid(
            positive(Field::top("mass_kg"), mass_kg)?,
            positive(Field::top("com_distance_m"), com_distance_m)?,
            positive(Field::top("inertia_kg_m2"), inertia_kg_m2)?,
            non_negative(Field::top("gravity_m_s2"), gravity_m_s2)?,
        ))
    }

    fn from_valid(mass_kg: T, com_distance_m: T, inertia_kg_m2: T, gravity_m_s2: T) -> Self {
        Self {
            mass_kg,
            com_distance_m,
            inertia_kg_m2,
            gravity_m_s2,
            gravity_torque_nm: mass_kg * gravity_m_s2 * com_distance_m,
            inv_inertia: T::one() / inertia_kg_m2,
        }
    }

    /// The same link with gravity switched off (joint axis vertical).
    pub fn without_gravity(self) -> Self {
        Self::from_valid(
            self.mass_kg,
            self.com_distance_m,
            self.inertia_kg_m2,
            T::zero(),
        )
    }

    /// Link mass `M`, kg.
    pub fn mass_kg(&self) -> T {
        self.mass_kg
    }
    /// Joint-to-centre-of-mass distance `L`, m (Table 1: the link is `2L` long).
    pub fn com_distance_m(&self) -> T {
        self.com_distance_m
    }
    /// Link inertia `I` about the joint axis, kg·m².
    pub fn inertia_kg_m2(&self) -> T {
        self.inertia_kg_m2
    }
    /// Gravity `g`, m/s².
    pub fn gravity_m_s2(&self) -> T {
        self.gravity_m_s2
    }
}

impl<T: RealField + Copy> RigidLinks<T, 1> for PendulumLink<T> {
    /// `I` (eq. 60).
    fn link_mass_matrix(&self, _q: &SVector<T, 1>) -> Matrix1<T> {
        Matrix1::new(self.inertia_kg_m2)
    }

    /// Zero: constant inertia.
    fn link_velocity_forces(&self, _q: &SVector<T, 1>, _qd: &SVector<T, 1>) -> Vector1<T> {
        Vector1::zeros()
    }

    /// `M g L sin q₁` (eq. 60), the sine by [`fixed_cost::sin`] (inlined, the same cost in
    /// every state).
    fn link_gravity_forces(&self, q: &SVector<T, 1>) -> Vector1<T> {
        Vector1::new(self.gravity_torque_nm * fixed_cost::sin(q.x))
    }

    /// `M g L (1 − cos q₁)`.
    fn link_gravity_energy(&self, q: &SVector<T, 1>) -> T {
        self.gravity_torque_nm * (T::one() - fixed_cost::cos(q.x))
    }

    /// `(I, M g L sin q₁)`: no velocity term to add.
    #[inline]
    fn link_mass_and_bias(
        &self,
        q: &SVector<T, 1>,
        _qd: &SVector<T, 1>,
    ) -> (Matrix1<T>, Vector1<T>) {
        (
            Matrix1::new(self.inertia_kg_m2),
            self.link_gravity_forces(q),
        )
    }

    /// `rhs / I` as `rhs · I⁻¹` (`I⁻¹` from construction). `I > 0` is validated, so this never
    /// fails.
    #[inline]
    fn solve_link_mass(
        &self,
        _mass: &Matrix1<T>,
        rhs: &Vector1<T>,
    ) -> Result<Vector1<T>, DynamicsError> {
        Ok(rhs * self.inv_inertia)
    }
}

/// The single-link elastic-joint arm of seed 004 §6.1: `q = (link, motor)`, `u = motor torque`.
pub type SingleLinkElasticJoint<T> = ElasticJointRobot<T, PendulumLink<T>, 1, 2>;

impl<T: RealField + Copy> SingleLinkElasticJoint<T> {
    fn table1(
        mass_kg: f64,
        com_distance_m: f64,
        link_inertia_kg_m2: f64,
        motor_inertia_kg_m2: f64,
    ) -> Self {
        let c = nalgebra::convert::<f64, T>;
        Self::from_valid(
            PendulumLink::from_valid(
                c(mass_kg),
                c(com_distance_m),
                c(link_inertia_kg_m2),
                c(PAPER_GRAVITY_M_S2),
            ),
            [JointParams::undamped(c(100.0), c(motor_inertia_kg_m2))],
        )
    }

    /// Table 1 nominal values (seed 004 §6.1): `M = 2 kg`, `L = 1 m`, `I = 1.5 kg·m²`,
    /// `J = 1.5 kg·m²`, `k = 100 N·m/rad`, `g = 9.8 m/s²`, no damping.
    pub fn nominal() -> Self {
        Self::table1(2.0, 1.0, 1.5, 1.5)
    }

    /// Table 1 variation zones at their top (seed 004 §6.1, the perturbed plant): `M = 5 kg`,
    /// `L = 3 m`, `I = 2 kg·m²`, `J = 2 kg·m²`, `k = 100 N·m/rad`, `g = 9.8 m/s²`, no damping.
    pub fn worst_case() -> Self {
        Self::table1(5.0, 3.0, 2.0, 2.0)
    }
}
