//! One-link flexible arm of two equal rigid segments joined by a torsional spring
//! (De Luca–Lanari–Ulivi, seed 002 §3.1, eq. 19–20).
//!
//! Coordinates `q = (θ, δ)`: `θ` is the joint angle of the first segment, `δ` the angle of the
//! second segment relative to the first (the spring deflection). One input `u`, the joint
//! torque, acting on `θ` only. Each segment is a uniform rod of mass `m/2` and length `ℓ/2`
//! (no hub, no payload); this is the mass distribution that reproduces the paper's
//! `a = 5mℓ²/24`, `b = mℓ²/24`, `c = mℓ²/16` exactly (derivation in
//! `docs/models/two_segment_arm.md`).
//!
//! ```text
//! ⎡a + 2c cos δ   b + c cos δ⎤ ⎡θ̈⎤   ⎡−c (δ̇² + 2θ̇δ̇) sin δ + d₁θ̇⎤   ⎡1⎤
//! ⎣b + c cos δ    b          ⎦ ⎣δ̈⎦ + ⎣ c θ̇² sin δ + kδ + d₂δ̇   ⎦ = ⎣0⎦ u      (eq. 19)
//! ```
//!
//! The paper's arm moves in the horizontal plane. Setting
//! [`gravity_m_s2`](TwoSegmentParams::gravity_m_s2) > 0 puts it in a vertical plane instead,
//! with `θ` measured from the horizontal and gravity along −y; the gravity potential is then
//! `U_g = (m g ℓ / 8)(3 sin θ + sin(θ + δ))`, zero with the arm horizontal.

use crate::fixed_cost;
use crate::plant::solve_spd2;
use crate::validate::{non_negative, positive, Field};
use crate::{DynamicsError, ParamError, Plant};
use nalgebra::{RealField, SMatrix, SVector};

/// Physical parameters of the two-segment arm, SI units (seed 002 §3.1 and eq. 41).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TwoSegmentParams<T> {
    /// Total link mass `m` (both segments together), kg. Must be > 0.
    pub mass_kg: T,
    /// Total link length `ℓ` (both segments together), m. Must be > 0.
    pub length_m: T,
    /// Torsional spring stiffness `k` between the segments, N·m/rad. Must be > 0.
    pub stiffness_nm_per_rad: T,
    /// Joint viscous damping `d₁`, N·m·s/rad, on `θ̇`. Must be ≥ 0.
    pub joint_damping_nms_per_rad: T,
    /// Spring viscous damping `d₂`, N·m·s/rad, on `δ̇`. Must be ≥ 0.
    pub spring_damping_nms_per_rad: T,
    /// Gravity acceleration, m/s², along −y of a vertical plane of motion; 0 (the paper's
    /// horizontal plane) switches gravity off. Must be ≥ 0.
    pub gravity_m_s2: T,
}

impl<T: RealField + Copy> TwoSegmentParams<T> {
    /// The simulation data of seed 002, eq. 41: `ℓ = 1 m`, `m = 0.2 kg`, `k = 5 N·m/rad`,
    /// `d₁ = d₂ = 0.01 N·m·s/rad`, horizontal plane.
    pub fn paper() -> Self {
        let c = nalgebra::convert::<f64, T>;
        Self {
            mass_kg: c(0.2),
            length_m: c(1.0),
            stiffness_nm_per_rad: c(5.0),
            joint_damping_nms_per_rad: c(0.01),
            spring_damping_nms_per_rad: c(0.01),
            gravity_m_s2: T::zero(),
        }
    }

    /// The same arm with both dampings set to zero (a conservative plant).
    pub fn undamped(self) -> Self {
        Self {
            joint_damping_nms_per_rad: T::zero(),
            spring_damping_nms_per_rad: T::zero(),
            ..self
        }
    }
}

/// The two-segment flexible arm of seed 002 §3.1: a [`Plant`] with `q = (θ, δ)` and one joint
/// torque input.
///
/// Built once from validated [`TwoSegmentParams`]; the inertia coefficients `a`, `b`, `c` are
/// computed at construction and the step path only reads them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoSegmentArm<T> {
    params: TwoSegmentParams<T>,
    a: T,
    b: T,
    c: T,
    /// `m g ℓ / 8`, the gravity potential coefficient.
    g_coeff: T,
    /// `b (a − b)` and `c²`: `det B(δ) = b (a − b) − c² cos² δ`, the determinant with its
    /// cancelling `2bc cos δ` terms removed analytically (fewer operations, no cancellation).
    det_const: T,
    c_squared: T,
}

impl<T: RealField + Copy> TwoSegmentArm<T> {
    /// Validates `params` and builds the arm.
    ///
    /// # Errors
    /// A [`ParamError`] naming the first offending field: `mass_kg`, `length_m` and
    /// `stiffness_nm_per_rad` must be finite and > 0; `joint_damping_nms_per_rad`,
    /// `spring_damping_nms_per_rad` and `gravity_m_s2` finite and ≥ 0.
    pub fn new(params: TwoSegmentParams<T>) -> Result<Self, ParamError> {
        positive(Field::top("mass_kg"), params.mass_kg)?;
        positive(Field::top("length_m"), params.length_m)?;
        positive(
            Field::top("stiffness_nm_per_rad"),
            params.stiffness_nm_per_rad,
        )?;
        non_negative(
            Field::top("joint_damping_nms_per_rad"),
            params.joint_damping_nms_per_rad,
        )?;
        non_negative(
            Field::top("spring_damping_nms_per_rad"),
            params.spring_damping_nms_per_rad,
        )?;
        non_negative(Field::top("gravity_m_s2"), params.gravity_m_s2)?;
        Ok(Self::build(params))
    }

    /// The arm of seed 002 eq. 41 (see [`TwoSegmentParams::paper`]).
    pub fn paper() -> Self {
        // The eq. 41 constants satisfy every rule checked by `new`.
        Self::build(TwoSegmentParams::paper())
    }

    fn build(params: TwoSegmentParams<T>) -> Self {
        let ml2 = params.mass_kg * params.length_m * params.length_m;
        let k = nalgebra::convert::<f64, T>;
        let (a, b, c) = (
            ml2 * k(5.0 / 24.0),
            ml2 * k(1.0 / 24.0),
            ml2 * k(1.0 / 16.0),
        );
        Self {
            params,
            a,
            b,
            c,
            g_coeff: params.mass_kg * params.gravity_m_s2 * params.length_m * k(0.125),
            det_const: b * (a - b),
            c_squared: c * c,
        }
    }

    /// The validated parameters.
    pub fn params(&self) -> &TwoSegmentParams<T> {
        &self.params
    }

    /// The inertia coefficients `(a, b, c) = (5mℓ²/24, mℓ²/24, mℓ²/16)` of eq. 19, kg·m².
    pub fn inertia_coefficients(&self) -> (T, T, T) {
        (self.a, self.b, self.c)
    }

    /// Controlled output `y = θ + δ/2`, rad (seed 002 eq. 20): the tip angle seen from the
    /// joint. With two equal segments this is exact for `|δ| < π`, not only a linearization
    /// (the tip is at `ℓ cos(δ/2)` along the direction `θ + δ/2`).
    pub fn output(&self, q: &SVector<T, 2>) -> T {
        q.x + q.y * nalgebra::convert::<f64, T>(0.5)
    }

    /// Output rate `ẏ = θ̇ + δ̇/2`, rad/s (time derivative of eq. 20).
    pub fn output_rate(&self, qd: &SVector<T, 2>) -> T {
        qd.x + qd.y * nalgebra::convert::<f64, T>(0.5)
    }

    /// Tip position `(x, y)` in the plane of motion, m, joint at the origin, `θ = 0` along x:
    /// `(ℓ/2)(cos θ + cos(θ + δ), sin θ + sin(θ + δ))`.
    pub fn tip_position(&self, q: &SVector<T, 2>) -> SVector<T, 2> {
        let half = self.params.length_m * nalgebra::convert::<f64, T>(0.5);
        let (sin_th, cos_th) = fixed_cost::sin_cos(q.x);
        let (sin_phi, cos_phi) = fixed_cost::sin_cos(q.x + q.y);
        SVector::<T, 2>::new(half * (cos_th + cos_phi), half * (sin_th + sin_phi))
    }

    fn mass_from(&self, cos_d: T) -> SMatrix<T, 2, 2> {
        let two = nalgebra::convert::<f64, T>(2.0);
        let b12 = self.b + self.c * cos_d;
        SMatrix::<T, 2, 2>::new(self.a + two * self.c * cos_d, b12, b12, self.b)
    }

    fn velocity_from(&self, sin_d: T, qd: &SVector<T, 2>) -> SVector<T, 2> {
        let two = nalgebra::convert::<f64, T>(2.0);
        let (th_d, de_d) = (qd.x, qd.y);
        SVector::<T, 2>::new(
            -self.c * (de_d * de_d + two * th_d * de_d) * sin_d,
            self.c * th_d * th_d * sin_d,
        )
    }

    /// `n + d + k + g` given `sin δ`.
    fn bias_from(&self, sin_d: T, q: &SVector<T, 2>, qd: &SVector<T, 2>) -> SVector<T, 2> {
        self.velocity_from(sin_d, qd) + self.damping(qd) + self.elastic(q) + self.gravity(q)
    }

    fn damping(&self, qd: &SVector<T, 2>) -> SVector<T, 2> {
        SVector::<T, 2>::new(
            self.params.joint_damping_nms_per_rad * qd.x,
            self.params.spring_damping_nms_per_rad * qd.y,
        )
    }

    fn elastic(&self, q: &SVector<T, 2>) -> SVector<T, 2> {
        SVector::<T, 2>::new(T::zero(), self.params.stiffness_nm_per_rad * q.y)
    }

    fn gravity(&self, q: &SVector<T, 2>) -> SVector<T, 2> {
        // The paper's horizontal plane: no cosines to evaluate for a zero force (a branch on a
        // parameter, taken the same way every step).
        if self.g_coeff == T::zero() {
            return SVector::zeros();
        }
        let three = nalgebra::convert::<f64, T>(3.0);
        let cos_phi = fixed_cost::cos(q.x + q.y);
        SVector::<T, 2>::new(
            self.g_coeff * (three * fixed_cost::cos(q.x) + cos_phi),
            self.g_coeff * cos_phi,
        )
    }
}

impl<T: RealField + Copy> Plant<T, 2, 1> for TwoSegmentArm<T> {
    /// `B(δ)` of seed 002 eq. 19: `b₁₁ = a + 2c cos δ`, `b₁₂ = b + c cos δ`, `b₂₂ = b`.
    fn mass_matrix(&self, q: &SVector<T, 2>) -> SMatrix<T, 2, 2> {
        self.mass_from(fixed_cost::cos(q.y))
    }

    /// `(n₁, n₂)` of seed 002 eq. 19: `n₁ = −c(δ̇² + 2θ̇δ̇) sin δ`, `n₂ = c θ̇² sin δ`.
    fn velocity_forces(&self, q: &SVector<T, 2>, qd: &SVector<T, 2>) -> SVector<T, 2> {
        self.velocity_from(fixed_cost::sin(q.y), qd)
    }

    /// `∂U_g/∂q = (m g ℓ / 8)(3 cos θ + cos(θ + δ), cos(θ + δ))`; zero in the paper's
    /// horizontal plane (`gravity_m_s2 = 0`).
    fn gravity_forces(&self, q: &SVector<T, 2>) -> SVector<T, 2> {
        self.gravity(q)
    }

    /// `(0, kδ)`, seed 002 eq. 19.
    fn elastic_forces(&self, q: &SVector<T, 2>) -> SVector<T, 2> {
        self.elastic(q)
    }

    /// `(d₁θ̇, d₂δ̇)`, seed 002 eq. 19.
    fn dissipative_forces(&self, _q: &SVector<T, 2>, qd: &SVector<T, 2>) -> SVector<T, 2> {
        self.damping(qd)
    }

    /// `(1, 0)ᵀ`: the torque acts on the joint only (seed 002 eq. 19).
    fn input_map(&self, _q: &SVector<T, 2>) -> SMatrix<T, 2, 1> {
        SMatrix::<T, 2, 1>::new(T::one(), T::zero())
    }

    /// `U_g = (m g ℓ / 8)(3 sin θ + sin(θ + δ))`, zero with the arm horizontal.
    fn gravity_energy(&self, q: &SVector<T, 2>) -> T {
        let three = nalgebra::convert::<f64, T>(3.0);
        self.g_coeff * (three * fixed_cost::sin(q.x) + fixed_cost::sin(q.x + q.y))
    }

    /// `U_e = ½ k δ²`.
    fn elastic_energy(&self, q: &SVector<T, 2>) -> T {
        nalgebra::convert::<f64, T>(0.5) * self.params.stiffness_nm_per_rad * q.y * q.y
    }

    fn mass_and_bias(
        &self,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> (SMatrix<T, 2, 2>, SVector<T, 2>) {
        let (sin_d, cos_d) = fixed_cost::sin_cos(q.y);
        (self.mass_from(cos_d), self.bias_from(sin_d, q, qd))
    }

    /// `B(δ)⁻¹ ((u, 0) − n − d − k − g)` by Cramer's rule with the closed-form determinant
    /// `b (a − b) − c² cos² δ` ([`solve_spd2`]), one [`fixed_cost::sin_cos`] of `δ` for `B` and
    /// `n`; the input map `(1, 0)ᵀ` is applied by placing `u` in the first row.
    #[inline]
    fn forward_dynamics(
        &self,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
        u: &SVector<T, 1>,
    ) -> Result<SVector<T, 2>, DynamicsError> {
        let (sin_d, cos_d) = fixed_cost::sin_cos(q.y);
        let mass = self.mass_from(cos_d);
        let bias = self.bias_from(sin_d, q, qd);
        let det = self.det_const - self.c_squared * cos_d * cos_d;
        let [x1, x2] = solve_spd2(mass.m11, mass.m21, mass.m22, det, u.x - bias.x, -bias.y)?;
        Ok(SVector::<T, 2>::new(x1, x2))
    }
}
