//! The plant abstraction every model implements.

use crate::friction::JointFriction;
use crate::DynamicsError;
use nalgebra::{RealField, SMatrix, SVector};

/// Position and velocity of the generalized coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State<T: RealField + Copy, const N: usize> {
    /// Generalized coordinates q.
    pub q: SVector<T, N>,
    /// Generalized velocities q̇.
    pub qd: SVector<T, N>,
}

impl<T: RealField + Copy, const N: usize> State<T, N> {
    /// A state from positions and velocities.
    pub fn new(q: SVector<T, N>, qd: SVector<T, N>) -> Self {
        Self { q, qd }
    }

    /// The state at rest at `q`.
    pub fn at_rest(q: SVector<T, N>) -> Self {
        Self {
            q,
            qd: SVector::zeros(),
        }
    }

    /// True when every coordinate and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(self.qd.iter()).all(|x| x.is_finite())
    }
}

/// A mechanical system `M(q) q̈ + c(q, q̇) + d(q, q̇) + k(q) + g(q) = B(q) u`.
///
/// `N` generalized coordinates, `U` inputs. Implementations derive every term from one
/// Lagrangian, so that
/// - `M(q)` is symmetric positive definite,
/// - `c(q, q̇) = C(q, q̇) q̇` with `Ṁ − 2C` skew-symmetric for the Christoffel `C`,
/// - `k(q) = ∂U_e/∂q` and `g(q) = ∂U_g/∂q` for the energies returned by
///   [`elastic_energy`](Plant::elastic_energy) and [`gravity_energy`](Plant::gravity_energy),
/// - `q̇ᵀ d(q, q̇) ≥ 0` (damping and friction only dissipate).
///
/// Every method is on the step path: no allocation, no panic, constant work.
pub trait Plant<T: RealField + Copy, const N: usize, const U: usize> {
    /// Inertia matrix M(q).
    fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N>;

    /// Coriolis and centrifugal forces c(q, q̇) (quadratic in q̇).
    fn velocity_forces(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N>;

    /// Gravity forces g(q) = ∂U_g/∂q (zero for a plant in the horizontal plane).
    fn gravity_forces(&self, q: &SVector<T, N>) -> SVector<T, N>;

    /// Elastic forces ∂U_e/∂q.
    fn elastic_forces(&self, q: &SVector<T, N>) -> SVector<T, N>;

    /// Dissipative forces: viscous/modal damping and friction. `q̇ᵀ d ≥ 0`.
    fn dissipative_forces(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N>;

    /// Input map B(q): generalized forces produced by the inputs.
    fn input_map(&self, q: &SVector<T, N>) -> SMatrix<T, N, U>;

    /// Gravity potential energy U_g(q), zero at the model's documented reference.
    fn gravity_energy(&self, q: &SVector<T, N>) -> T;

    /// Elastic potential energy U_e(q).
    fn elastic_energy(&self, q: &SVector<T, N>) -> T;

    /// M(q) and the input-free force vector `c + d + k + g`, which the equations of motion
    /// need together. Models whose terms share kinematics override this to compute them once.
    fn mass_and_bias(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (SMatrix<T, N, N>, SVector<T, N>) {
        let bias = self.velocity_forces(q, qd)
            + self.dissipative_forces(q, qd)
            + self.elastic_forces(q)
            + self.gravity_forces(q);
        (self.mass_matrix(q), bias)
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇.
    fn kinetic_energy(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> T {
        qd.dot(&(self.mass_matrix(q) * qd)) * nalgebra::convert::<f64, T>(0.5)
    }

    /// Total mechanical energy: kinetic + elastic + gravity.
    fn total_energy(&self, state: &State<T, N>) -> T {
        self.kinetic_energy(&state.q, &state.qd)
            + self.elastic_energy(&state.q)
            + self.gravity_energy(&state.q)
    }

    /// Forward dynamics q̈ = M⁻¹ (B u − c − d − k − g), by [`solve_spd`] (closed form for
    /// `N ≤ 2`, a fixed-size in-place LDLᵀ solve otherwise).
    fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        let (mass, bias) = self.mass_and_bias(q, qd);
        let rhs = self.input_map(q) * u - bias;
        solve_spd(&mass, &rhs)
    }

    /// Forward dynamics with an extra generalized force `extra` on the bias side:
    /// q̈ = M⁻¹ (B u − c − d − k − g − extra). Wrappers that add forces to a plant (joint
    /// friction, [`WithFriction`](crate::friction::WithFriction)) call it on the wrapped plant,
    /// so a model with its own fast forward dynamics keeps it; such models override both.
    fn forward_dynamics_with_extra(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
        extra: &SVector<T, N>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        let (mass, bias) = self.mass_and_bias(q, qd);
        let rhs = self.input_map(q) * u - bias - extra;
        solve_spd(&mass, &rhs)
    }

    /// The friction force an implicit–explicit integrator ([`Method::ImexFriction`]) treats
    /// implicitly: `Some((i, f))` when the dissipative forces contain `f(q̇ᵢ)` (viscous plus
    /// regularized Coulomb, monotone in `q̇ᵢ`) on coordinate `i` and on no other coordinate.
    /// Default `None`: nothing stiff, and the IMEX method is then its explicit part alone.
    ///
    /// [`Method::ImexFriction`]: crate::Method::ImexFriction
    fn implicit_friction(&self) -> Option<(usize, JointFriction<T>)> {
        None
    }

    /// Set-valued (stick–slip) Coulomb friction on one coordinate, which no force law can
    /// express: the integrators resolve it after each sub-step by a friction impulse
    /// ([`stick_slip`](crate::stick_slip)). The plant's forces then leave that Coulomb part
    /// out. Default `None`: every force is a function of the state.
    fn set_valued_friction(&self) -> Option<crate::stick_slip::StickSlip<T>> {
        None
    }

    /// Forward dynamics without the [`implicit_friction`](Plant::implicit_friction) force
    /// (all of it when there is none): the explicit part of an IMEX step.
    fn explicit_forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        self.forward_dynamics(q, qd, u)
    }

    /// The joint torques the actuators exert for the input `u` at `(q, q̇)`: `u` itself for a
    /// plant whose inputs are torques (the default). A plant whose input is something else
    /// returns the torque that realises it — [`PrescribedJoints`](crate::prescribed::PrescribedJoints),
    /// driven by joint accelerations, the torque `(M q̈ + h)` on its driven rows — so a recorder
    /// reports the actuator's effort whatever the input means.
    ///
    /// # Errors
    /// What the plant's own evaluation raises ([`DynamicsError`]).
    fn input_torque(
        &self,
        _q: &SVector<T, N>,
        _qd: &SVector<T, N>,
        u: &SVector<T, U>,
    ) -> Result<SVector<T, U>, DynamicsError> {
        Ok(*u)
    }

    /// Column `index` of the inverse mass matrix, `M(q)⁻¹ eᵢ`: how a generalized force on
    /// coordinate `index` accelerates every coordinate (an IMEX step needs it for the
    /// friction it treats implicitly). An `index ≥ N` gives the zero vector.
    ///
    /// # Errors
    /// [`DynamicsError::MassMatrixNotPositiveDefinite`] as [`solve_spd`].
    fn inverse_mass_column(
        &self,
        q: &SVector<T, N>,
        index: usize,
    ) -> Result<SVector<T, N>, DynamicsError> {
        solve_spd(&self.mass_matrix(q), &unit_vector(index))
    }
}

/// The unit vector `eᵢ` (the zero vector for `index ≥ N`).
pub(crate) fn unit_vector<T: RealField + Copy, const N: usize>(index: usize) -> SVector<T, N> {
    let mut unit = SVector::<T, N>::zeros();
    if let Some(e) = unit.get_mut(index) {
        *e = T::one();
    }
    unit
}

/// Solves `M x = b` for a symmetric positive definite `M`, with the same work for every `M`.
///
/// `N = 1` and `N = 2` are solved in closed form (`x = b / m`; Cramer's rule with one division
/// by `det M`): Cholesky's square roots, pivot divisions and two triangular sweeps cost several
/// times the dynamics of the small plants. Larger `N` use the crate's fixed-size in-place LDLᵀ
/// (no square roots; the one the flexible-link arm's fast path uses).
/// `N` is a constant, so the choice costs nothing at run time.
///
/// # Errors
/// [`DynamicsError::MassMatrixNotPositiveDefinite`] when a pivot is not > 0 (NaN included),
/// the same condition as the Cholesky factorization's: for `N = 2` the pivots are `m₁₁` and
/// `det M / m₁₁`, so the test is `m₁₁ > 0` and `det M > 0`.
#[inline]
pub fn solve_spd<T: RealField + Copy, const N: usize>(
    mass: &SMatrix<T, N, N>,
    rhs: &SVector<T, N>,
) -> Result<SVector<T, N>, DynamicsError> {
    // `get` instead of indexing keeps the step path free of panicking code; with `N` known
    // the branches and bounds checks fold away.
    let m = |r: usize, c: usize| mass.get((r, c)).copied().unwrap_or_else(T::zero);
    let b = |i: usize| rhs.get(i).copied().unwrap_or_else(T::zero);
    if N == 1 {
        let m11 = m(0, 0);
        if m11 > T::zero() {
            Ok(SVector::from_element(b(0) / m11))
        } else {
            Err(DynamicsError::MassMatrixNotPositiveDefinite)
        }
    } else if N == 2 {
        let (m11, m12, m22) = (m(0, 0), m(1, 0), m(1, 1));
        let x = solve_spd2(m11, m12, m22, m11 * m22 - m12 * m12, b(0), b(1))?;
        Ok(SVector::from_fn(|i, _| {
            x.get(i).copied().unwrap_or_else(T::zero)
        }))
    } else {
        let (mut factor, mut x) = (*mass, *rhs);
        crate::ldlt::solve_upper_in_place(&mut factor, &mut x)?;
        Ok(x)
    }
}

/// Solves the symmetric 2×2 system `[m₁₁ m₁₂; m₁₂ m₂₂] x = (b₁, b₂)` by Cramer's rule, given
/// its determinant `det = m₁₁ m₂₂ − m₁₂²` (a model may know a better-conditioned closed form
/// of it, e.g. with the cancelling terms removed analytically).
///
/// # Errors
/// [`DynamicsError::MassMatrixNotPositiveDefinite`] unless `m₁₁ > 0` and `det > 0` (both
/// Cholesky pivots positive; NaN fails).
#[inline]
pub fn solve_spd2<T: RealField + Copy>(
    m11: T,
    m12: T,
    m22: T,
    det: T,
    b1: T,
    b2: T,
) -> Result<[T; 2], DynamicsError> {
    if m11 > T::zero() && det > T::zero() {
        let inv_det = T::one() / det;
        Ok([
            (m22 * b1 - m12 * b2) * inv_det,
            (m11 * b2 - m12 * b1) * inv_det,
        ])
    } else {
        Err(DynamicsError::MassMatrixNotPositiveDefinite)
    }
}
