//! N-link elastic-joint robot: Spong's reduced model (Taghirad–Khosravi, seed 004, eq. 1–4).
//!
//! Generalized coordinates `q = (q₁ | q₂)` (seed 004 eq. 2): the `n` link angles `q₁` first,
//! then the `n` motor angles `q₂`, each motor angle scaled by its gear ratio so that a rigid
//! joint means `q₁ᵢ = q₂ᵢ`. The inputs are the `n` motor torques (on the gear-output side).
//! The equations of motion (seed 004 eq. 3, with `N = C q̇₁ + g + B_l q̇₁`, eq. 4, friction and
//! unmodelled terms dropped) are
//!
//! ```text
//! D(q₁) q̈₁ + C(q₁, q̇₁) q̇₁ + g(q₁) + B_l q̇₁ + K (q₁ − q₂) = 0
//! J q̈₂                          + B_m q̇₂ + K (q₂ − q₁) = u
//! ```
//!
//! from the Lagrangian `L = ½ q̇₁ᵀ D(q₁) q̇₁ + ½ q̇₂ᵀ J q̇₂ − U_g(q₁) − ½ (q₁ − q₂)ᵀ K (q₁ − q₂)`.
//! Spong's reduced model neglects the kinetic energy the rotors get from the motion of the links
//! that carry them, which makes the motor inertia `J` constant and diagonal.
//!
//! The rigid-link part (`D`, `C q̇`, `g`, `U_g`) comes from a [`RigidLinks`] implementation;
//! [`ElasticJointRobot`] adds the springs, motors and damping and implements [`Plant`].
//! Instances: [`single_link`] (seed 004 §6.1, eq. 60, Table 1) and [`two_link`] (seed 004 §6.2,
//! eq. 69–71). Derivation and the paper's typos: `docs/models/elastic_joints.md`.

pub mod single_link;
pub mod two_link;

pub use single_link::{PendulumLink, SingleLinkElasticJoint};
pub use two_link::{PlanarLinkParams, PlanarTwoLink, TwoLinkElasticJoint};

use crate::plant::solve_spd;
use crate::validate::{non_negative, positive, Field};
use crate::{DynamicsError, ParamError, Plant};
use nalgebra::{RealField, SMatrix, SVector};

/// Standard gravity used by the paper's examples (seed 004 Table 1 and §6.2), m/s².
pub const PAPER_GRAVITY_M_S2: f64 = 9.8;

/// The rigid-link part of an elastic-joint robot: the rigid manipulator `D(q₁) q̈₁ + C q̇₁ +
/// g(q₁)` of seed 004 eq. 3–4 (`M(q₁)`, `V_m q̇₁`, `G(q₁)` there), in `LINKS` link coordinates.
///
/// Implementations derive every term from one Lagrangian, so that `D` is symmetric positive
/// definite, `link_velocity_forces = C q̇` for the Christoffel `C` of `D`, and
/// `link_gravity_forces = ∂U_g/∂q₁` for `U_g = link_gravity_energy`. Every method is on the step
/// path: no allocation, no panic.
pub trait RigidLinks<T: RealField + Copy, const LINKS: usize> {
    /// Link inertia matrix `D(q₁)` (seed 004 eq. 3, `M(q₁)` there).
    fn link_mass_matrix(&self, q: &SVector<T, LINKS>) -> SMatrix<T, LINKS, LINKS>;

    /// Coriolis and centrifugal forces `C(q₁, q̇₁) q̇₁` (seed 004 eq. 4, `V_m q̇₁` there).
    fn link_velocity_forces(
        &self,
        q: &SVector<T, LINKS>,
        qd: &SVector<T, LINKS>,
    ) -> SVector<T, LINKS>;

    /// Gravity forces `g(q₁) = ∂U_g/∂q₁` (seed 004 eq. 4, `G(q₁)` there).
    fn link_gravity_forces(&self, q: &SVector<T, LINKS>) -> SVector<T, LINKS>;

    /// Gravity potential energy `U_g(q₁)`, zero at the implementation's documented reference.
    fn link_gravity_energy(&self, q: &SVector<T, LINKS>) -> T;

    /// `D(q₁)` and `C q̇₁ + g(q₁)` together; implementations whose terms share trigonometry
    /// override this to evaluate it once.
    fn link_mass_and_bias(
        &self,
        q: &SVector<T, LINKS>,
        qd: &SVector<T, LINKS>,
    ) -> (SMatrix<T, LINKS, LINKS>, SVector<T, LINKS>) {
        (
            self.link_mass_matrix(q),
            self.link_velocity_forces(q, qd) + self.link_gravity_forces(q),
        )
    }

    /// Solves `D(q₁) x = rhs` for the `mass` that [`link_mass_and_bias`](Self::link_mass_and_bias)
    /// returned at the same `q₁`. The default is [`solve_spd`] (closed form up to 2 links);
    /// links with a constant `D` override it with a product by `D⁻¹` computed at construction.
    ///
    /// # Errors
    /// [`DynamicsError::MassMatrixNotPositiveDefinite`] when a pivot of `mass` is not > 0.
    #[inline]
    fn solve_link_mass(
        &self,
        mass: &SMatrix<T, LINKS, LINKS>,
        rhs: &SVector<T, LINKS>,
    ) -> Result<SVector<T, LINKS>, DynamicsError> {
        solve_spd(mass, rhs)
    }
}

/// Parameters of one elastic joint and its motor (seed 004 eq. 1, 3, 7), SI units.
///
/// Plain data (e.g. filled from a scenario file); [`ElasticJointRobot::new`] validates it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointParams<T> {
    /// Joint stiffness `kᵢ` (seed 004 eq. 1), N·m/rad; must be > 0.
    pub stiffness_nm_per_rad: T,
    /// Motor (rotor) inertia `Jᵢ` reflected to the gear output, i.e. `Nᵢ² J_mᵢ` (seed 004
    /// eq. 3, eq. 69), kg·m²; must be > 0.
    pub motor_inertia_kg_m2: T,
    /// Motor viscous damping `Dᵢ` (seed 004 eq. 3), N·m·s/rad; must be ≥ 0.
    pub motor_damping_nms_per_rad: T,
    /// Link-side viscous friction `F_dᵢ` (seed 004 eq. 4), N·m·s/rad; must be ≥ 0.
    pub link_damping_nms_per_rad: T,
}

impl<T: RealField + Copy> JointParams<T> {
    /// An undamped joint with stiffness `k` (N·m/rad) and reflected motor inertia `J` (kg·m²).
    /// Not validated until passed to [`ElasticJointRobot::new`].
    pub fn undamped(stiffness_nm_per_rad: T, motor_inertia_kg_m2: T) -> Self {
        Self {
            stiffness_nm_per_rad,
            motor_inertia_kg_m2,
            motor_damping_nms_per_rad: T::zero(),
            link_damping_nms_per_rad: T::zero(),
        }
    }

    fn validated(self, index: usize) -> Result<Self, ParamError> {
        Ok(Self {
            stiffness_nm_per_rad: positive(
                Field::at("joints", index, "stiffness_nm_per_rad"),
                self.stiffness_nm_per_rad,
            )?,
            motor_inertia_kg_m2: positive(
                Field::at("joints", index, "motor_inertia_kg_m2"),
                self.motor_inertia_kg_m2,
            )?,
            motor_damping_nms_per_rad: non_negative(
                Field::at("joints", index, "motor_damping_nms_per_rad"),
                self.motor_damping_nms_per_rad,
            )?,
            link_damping_nms_per_rad: non_negative(
                Field::at("joints", index, "link_damping_nms_per_rad"),
                self.link_damping_nms_per_rad,
            )?,
        })
    }
}

/// An `LINKS`-link robot with elastic joints, Spong's reduced model (seed 004 eq. 3), as a
/// [`Plant`] with `N = 2·LINKS` coordinates `q = (q_link | q_motor)` and `LINKS` motor-torque
/// inputs.
///
/// `N` is a separate const parameter only because stable Rust cannot write `2 * LINKS` in a
/// type; `N == 2 * LINKS` is checked at compile time when a robot is constructed:
///
/// ```
/// use flex_dyn::models::elastic_joint::{ElasticJointRobot, JointParams, PendulumLink};
/// use flex_dyn::{nalgebra::Vector2, Plant};
///
/// let link = PendulumLink::new(2.0, 1.0, 1.5, 9.8)?;
/// let arm: ElasticJointRobot<f64, _, 1, 2> =
///     ElasticJointRobot::new(link, [JointParams::undamped(100.0, 1.5)])?;
/// // q = (link angle, motor angle): a 0.1 rad deflection stores ½·100·0.1² J.
/// assert!((arm.elastic_energy(&Vector2::new(0.1, 0.0)) - 0.5).abs() < 1e-12);
/// # Ok::<(), flex_dyn::ParamError>(())
/// ```
///
/// The same with `N = 3` does not compile:
///
/// ```compile_fail
/// use flex_dyn::models::elastic_joint::{ElasticJointRobot, JointParams, PendulumLink};
///
/// let link = PendulumLink::new(2.0, 1.0, 1.5, 9.8)?;
/// let arm: ElasticJointRobot<f64, _, 1, 3> =
///     ElasticJointRobot::new(link, [JointParams::undamped(100.0, 1.5)])?;
/// # Ok::<(), flex_dyn::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticJointRobot<T: RealField + Copy, R, const LINKS: usize, const N: usize> {
    links: R,
    joints: [JointParams<T>; LINKS],
    /// The joint parameters as per-joint vectors (computed once at construction), so that the
    /// step path is plain vector arithmetic.
    coeffs: JointCoefficients<T, LINKS>,
}

/// [`JointParams`] rearranged for the step path: one vector per parameter, and the reciprocal
/// motor inertias (a product instead of a division on the motor rows).
#[derive(Debug, Clone, Copy, PartialEq)]
struct JointCoefficients<T: RealField + Copy, const LINKS: usize> {
    stiffness: SVector<T, LINKS>,
    link_damping: SVector<T, LINKS>,
    motor_damping: SVector<T, LINKS>,
    motor_inertia: SVector<T, LINKS>,
    inv_motor_inertia: SVector<T, LINKS>,
}

impl<T: RealField + Copy, const LINKS: usize> JointCoefficients<T, LINKS> {
    fn new(joints: &[JointParams<T>; LINKS]) -> Self {
        let per_joint = |f: fn(&JointParams<T>) -> T| {
            SVector::from_fn(|i, _| joints.get(i).map(f).unwrap_or_else(T::zero))
        };
        let motor_inertia = per_joint(|j| j.motor_inertia_kg_m2);
        Self {
            stiffness: per_joint(|j| j.stiffness_nm_per_rad),
            link_damping: per_joint(|j| j.link_damping_nms_per_rad),
            motor_damping: per_joint(|j| j.motor_damping_nms_per_rad),
            motor_inertia,
            inv_motor_inertia: motor_inertia.map(|j| T::one() / j),
        }
    }
}

impl<T, R, const LINKS: usize, const N: usize> ElasticJointRobot<T, R, LINKS, N>
where
    T: RealField + Copy,
    R: RigidLinks<T, LINKS>,
{
    /// Post-monomorphization check that the coordinate count is twice the link count;
    /// referenced by every constructor, so a wrong `N` is a compile error.
    const COORDINATES_ARE_LINKS_PLUS_MOTORS: () = assert!(
        N == 2 * LINKS,
        "ElasticJointRobot needs N == 2 * LINKS coordinates (links, then motors)"
    );

    /// A robot from its rigid links and one [`JointParams`] per joint.
    ///
    /// Errors name the joint: `joints[1].stiffness_nm_per_rad: must be > 0, got 0`.
    pub fn new(links: R, joints: [JointParams<T>; LINKS]) -> Result<Self, ParamError> {
        #[allow(clippy::let_unit_value)] // forces evaluation of the compile-time shape check
        let () = Self::COORDINATES_ARE_LINKS_PLUS_MOTORS;
        let mut checked = joints;
        for (index, joint) in checked.iter_mut().enumerate() {
            *joint = joint.validated(index)?;
        }
        Ok(Self::from_valid(links, checked))
    }

    /// Construction from values known to be valid (the paper's presets).
    pub(crate) fn from_valid(links: R, joints: [JointParams<T>; LINKS]) -> Self {
        #[allow(clippy::let_unit_value)] // forces evaluation of the compile-time shape check
        let () = Self::COORDINATES_ARE_LINKS_PLUS_MOTORS;
        Self {
            links,
            joints,
            coeffs: JointCoefficients::new(&joints),
        }
    }

    /// The rigid-link part.
    pub fn links(&self) -> &R {
        &self.links
    }

    /// The same joints with other rigid links (already validated by their own constructor),
    /// e.g. `robot.with_links(robot.links().without_gravity())`.
    pub fn with_links(self, links: R) -> Self {
        Self { links, ..self }
    }

    /// The validated joint parameters.
    pub fn joints(&self) -> &[JointParams<T>; LINKS] {
        &self.joints
    }

    /// Splits `q = (q_link | q_motor)` into its link and motor halves.
    pub fn split(q: &SVector<T, N>) -> (SVector<T, LINKS>, SVector<T, LINKS>) {
        // `get` instead of indexing: total, and N == 2·LINKS makes every index valid anyway.
        let link = SVector::from_fn(|i, _| q.get(i).copied().unwrap_or_else(T::zero));
        let motor = SVector::from_fn(|i, _| q.get(i + LINKS).copied().unwrap_or_else(T::zero));
        (link, motor)
    }

    /// Joins link and motor halves into `q = (q_link | q_motor)`.
    pub fn join(link: &SVector<T, LINKS>, motor: &SVector<T, LINKS>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let entry = if i < LINKS {
                link.get(i)
            } else {
                motor.get(i - LINKS)
            };
            entry.copied().unwrap_or_else(T::zero)
        })
    }

    /// Elastic joint torques `z = K (q_link − q_motor)` (seed 004 eq. 1), N·m.
    pub fn spring_torques(&self, q: &SVector<T, N>) -> SVector<T, LINKS> {
        let (link, motor) = Self::split(q);
        self.coeffs.stiffness.component_mul(&(link - motor))
    }

    /// `D(q₁)`, the link-row forces `C q̇₁ + g + B_l q̇₁ + z` and the motor-row forces
    /// `B_m q̇₂ − z`, with `z = K (q₁ − q₂)`.
    fn link_and_motor_forces(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (
        SMatrix<T, LINKS, LINKS>,
        SVector<T, LINKS>,
        SVector<T, LINKS>,
    ) {
        let (link, motor) = Self::split(q);
        let (link_rate, motor_rate) = Self::split(qd);
        let (link_mass, link_bias) = self.links.link_mass_and_bias(&link, &link_rate);
        let k = &self.coeffs;
        let z = k.stiffness.component_mul(&(link - motor));
        let link_force = link_bias + z + k.link_damping.component_mul(&link_rate);
        let motor_force = k.motor_damping.component_mul(&motor_rate) - z;
        (link_mass, link_force, motor_force)
    }

    fn block_diagonal(
        link: &SMatrix<T, LINKS, LINKS>,
        motor: &SVector<T, LINKS>,
    ) -> SMatrix<T, N, N> {
        SMatrix::from_fn(|r, c| {
            let entry = if r < LINKS && c < LINKS {
                link.get((r, c)).copied()
            } else if r >= LINKS && r == c {
                motor.get(r - LINKS).copied()
            } else {
                None
            };
            entry.unwrap_or_else(T::zero)
        })
    }
}

impl<T, R, const LINKS: usize, const N: usize> Plant<T, N, LINKS>
    for ElasticJointRobot<T, R, LINKS, N>
where
    T: RealField + Copy,
    R: RigidLinks<T, LINKS>,
{
    /// `diag(D(q₁), J)` (seed 004 eq. 3).
    fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        let (link, _) = Self::split(q);
        Self::block_diagonal(
            &self.links.link_mass_matrix(&link),
            &self.coeffs.motor_inertia,
        )
    }

    /// `(C(q₁, q̇₁) q̇₁ | 0)`: the motors' kinetic energy is constant-inertia (Spong's assumption).
    fn velocity_forces(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        let (link, _) = Self::split(q);
        let (link_rate, _) = Self::split(qd);
        Self::join(
            &self.links.link_velocity_forces(&link, &link_rate),
            &SVector::zeros(),
        )
    }

    /// `(g(q₁) | 0)`.
    fn gravity_forces(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let (link, _) = Self::split(q);
        Self::join(&self.links.link_gravity_forces(&link), &SVector::zeros())
    }

    /// `(K (q₁ − q₂) | K (q₂ − q₁))` (seed 004 eq. 3).
    fn elastic_forces(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let z = self.spring_torques(q);
        Self::join(&z, &(-z))
    }

    /// `(B_l q̇₁ | B_m q̇₂)`: link viscous friction `F_d` (eq. 4) and motor damping `D` (eq. 3).
    fn dissipative_forces(&self, _q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        let (link_rate, motor_rate) = Self::split(qd);
        let link = self.coeffs.link_damping.component_mul(&link_rate);
        let motor = self.coeffs.motor_damping.component_mul(&motor_rate);
        Self::join(&link, &motor)
    }

    /// `(0 | I)`: each motor torque acts on its own motor coordinate.
    fn input_map(&self, _q: &SVector<T, N>) -> SMatrix<T, N, LINKS> {
        SMatrix::from_fn(|r, c| if r == c + LINKS { T::one() } else { T::zero() })
    }

    /// `U_g(q₁)` of the rigid links.
    fn gravity_energy(&self, q: &SVector<T, N>) -> T {
        let (link, _) = Self::split(q);
        self.links.link_gravity_energy(&link)
    }

    /// `½ Σᵢ kᵢ (q₁ᵢ − q₂ᵢ)²`, zero with the springs relaxed.
    fn elastic_energy(&self, q: &SVector<T, N>) -> T {
        let (link, motor) = Self::split(q);
        let deflection = link - motor;
        let half = nalgebra::convert::<f64, T>(0.5);
        self.coeffs
            .stiffness
            .component_mul(&deflection)
            .dot(&deflection)
            * half
    }

    /// One pass: the rigid links' `D` and `C q̇₁ + g` together (shared trigonometry), plus the
    /// joint terms.
    fn mass_and_bias(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (SMatrix<T, N, N>, SVector<T, N>) {
        let (link_mass, link_force, motor_force) = self.link_and_motor_forces(q, qd);
        (
            Self::block_diagonal(&link_mass, &self.coeffs.motor_inertia),
            Self::join(&link_force, &motor_force),
        )
    }

    /// Block solve: `M = diag(D(q₁), J)` with `J` diagonal, so only the `LINKS × LINKS` link
    /// block needs solving ([`RigidLinks::solve_link_mass`]: closed form up to two links, a
    /// product by `I⁻¹` for the pendulum); the motor rows are `q̈₂ = J⁻¹ (u − B_m q̇₂ + z)`,
    /// with `J⁻¹` computed at construction.
    #[inline]
    fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, LINKS>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        let (link_mass, link_force, motor_force) = self.link_and_motor_forces(q, qd);
        let link_accel = self.links.solve_link_mass(&link_mass, &(-link_force))?;
        let motor_accel = (u - motor_force).component_mul(&self.coeffs.inv_motor_inertia);
        Ok(Self::join(&link_accel, &motor_accel))
    }
}
