//! Prescribed joint motion: the joints follow given accelerations, every other coordinate
//! moves freely, and the joint torques that realise the motion follow from the same equations.
//!
//! For a plant `M q̈ + h(q, q̇) = B u` whose inputs are the torques of its first `U` coordinates
//! (`B = (I_U 0)ᵀ`, the joints), split `q = (q_d, q_f)` into driven and free coordinates. With
//! `q̈_d = a` given, the free rows give the free accelerations and the driven rows the torques:
//!
//! ```text
//! M_ff q̈_f = −h_f − M_fd a,        u = M_dd a + M_df q̈_f + h_d.
//! ```
//!
//! Both come from one solve of the SPD system `[[I, 0], [0, M_ff]] x = (a, −h_f − M_fd a)` of
//! fixed size N (constant work, no heap): the wrapped plant's M with the driven rows and
//! columns replaced by the identity. [`PrescribedJoints`] is a [`Plant`] whose *input* is the
//! joint acceleration `a`: the integrators then advance the constrained system, and a
//! [`TimeInput`](crate::TimeInput) evaluates a trajectory's acceleration at their stage times,
//! so the joints follow the trajectory to the integrator's own accuracy.

use crate::{DynamicsError, ParamError, Plant};
use nalgebra::{RealField, SMatrix, SVector};

/// A plant whose first `U` coordinates are driven along prescribed accelerations (the input).
///
/// The energy and structure methods ([`mass_matrix`](Plant::mass_matrix), the forces and
/// energies, [`input_map`](Plant::input_map)) are those of the wrapped, physical plant, so
/// energy balances and sensors read the physical system; only the forward dynamics is the
/// constrained one, with `u` read as the joint accelerations (rad/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct PrescribedJoints<P> {
    plant: P,
}

/// The accelerations and the joint torques of one constrained evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constrained<T: RealField + Copy, const N: usize, const U: usize> {
    /// q̈: the prescribed joint accelerations, then the free coordinates'.
    pub acceleration: SVector<T, N>,
    /// The joint torques (N m) that realise the motion: `(M q̈ + h)_d`.
    pub torque: SVector<T, U>,
}

impl<P> PrescribedJoints<P> {
    /// Wraps `plant`, whose inputs must be the torques of its first `U` coordinates
    /// (`B(0) = (I_U 0)ᵀ`, checked here at q = 0).
    ///
    /// # Errors
    /// A [`ParamError`] on `input_map` when B(0) is not `(I_U 0)ᵀ`.
    pub fn new<T: RealField + Copy, const N: usize, const U: usize>(
        plant: P,
    ) -> Result<Self, ParamError>
    where
        P: Plant<T, N, U>,
    {
        let b = plant.input_map(&SVector::zeros());
        let mut identity = SMatrix::<T, N, U>::zeros();
        for k in 0..U.min(N) {
            identity[(k, k)] = T::one();
        }
        if U > N || b != identity {
            return Err(ParamError {
                field: "input_map",
                index: None,
                group: "",
                requirement: "must be (I 0)^T: each input the torque of one of the first \
                              coordinates, for those coordinates to be driven",
                value: f64::NAN,
            });
        }
        Ok(Self { plant })
    }

    /// The wrapped plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The free accelerations and the joint torques at `(q, q̇)` for the joint accelerations
    /// `a`, with an extra generalized force `extra` on the bias side (as in
    /// [`Plant::forward_dynamics_with_extra`]).
    ///
    /// # Errors
    /// [`DynamicsError::MassMatrixNotPositiveDefinite`] when M_ff is not positive definite.
    pub fn constrained<T: RealField + Copy, const N: usize, const U: usize>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        a: &SVector<T, U>,
        extra: &SVector<T, N>,
    ) -> Result<Constrained<T, N, U>, DynamicsError>
    where
        P: Plant<T, N, U>,
    {
        let (mass, bias) = self.plant.mass_and_bias(q, qd);
        let bias = bias + extra;
        let mut reduced = mass;
        let mut rhs = SVector::<T, N>::zeros();
        for r in 0..N {
            if r < U {
                rhs[r] = a[r];
            } else {
                let mut v = -bias[r];
                for d in 0..U {
                    v -= mass[(r, d)] * a[d];
                }
                rhs[r] = v;
            }
        }
        for d in 0..U {
            for k in 0..N {
                reduced[(d, k)] = T::zero();
                reduced[(k, d)] = T::zero();
            }
            reduced[(d, d)] = T::one();
        }
        crate::ldlt::solve_upper_in_place(&mut reduced, &mut rhs)?;
        let mut torque = SVector::<T, U>::zeros();
        for d in 0..U {
            let mut v = bias[d];
            for k in 0..N {
                v += mass[(d, k)] * rhs[k];
            }
            torque[d] = v;
        }
        Ok(Constrained {
            acceleration: rhs,
            torque,
        })
    }
}

impl<T: RealField + Copy, P: Plant<T, N, U>, const N: usize, const U: usize> Plant<T, N, U>
    for PrescribedJoints<P>
{
    fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        self.plant.mass_matrix(q)
    }
    fn velocity_forces(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        self.plant.velocity_forces(q, qd)
    }
    fn gravity_forces(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.plant.gravity_forces(q)
    }
    fn elastic_forces(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.plant.elastic_forces(q)
    }
    fn dissipative_forces(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        self.plant.dissipative_forces(q, qd)
    }
    fn input_map(&self, q: &SVector<T, N>) -> SMatrix<T, N, U> {
        self.plant.input_map(q)
    }
    fn gravity_energy(&self, q: &SVector<T, N>) -> T {
        self.plant.gravity_energy(q)
    }
    fn elastic_energy(&self, q: &SVector<T, N>) -> T {
        self.plant.elastic_energy(q)
    }
    fn mass_and_bias(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (SMatrix<T, N, N>, SVector<T, N>) {
        self.plant.mass_and_bias(q, qd)
    }

    /// The constrained accelerations: `u` is the joint acceleration `a` (rad/s²).
    fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        Ok(self.constrained(q, qd, u, &SVector::zeros())?.acceleration)
    }

    /// The joint torques that realise the joint accelerations `u`.
    fn input_torque(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
    ) -> Result<SVector<T, U>, DynamicsError> {
        Ok(self.constrained(q, qd, u, &SVector::zeros())?.torque)
    }

    fn forward_dynamics_with_extra(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        u: &SVector<T, U>,
        extra: &SVector<T, N>,
    ) -> Result<SVector<T, N>, DynamicsError> {
        Ok(self.constrained(q, qd, u, extra)?.acceleration)
    }
}
