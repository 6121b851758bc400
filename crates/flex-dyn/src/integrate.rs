//! Fixed-step integrators: the same operations every step, whatever the state.

use crate::{DynamicsError, Plant, State};
use nalgebra::{RealField, SVector};

/// Integration method for one sub-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Classical fourth-order Runge–Kutta: four dynamics evaluations per sub-step.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: `q̇ ← q̇ + h q̈(q, q̇)`, then `q ← q + h q̇`; one
    /// evaluation per sub-step, bounded energy error for conservative plants.
    SemiImplicitEuler,
}

fn rk4_substep<T, P, const N: usize, const U: usize>(
    plant: &P,
    s: &State<T, N>,
    u: &SVector<T, U>,
    h: T,
) -> Result<State<T, N>, DynamicsError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + ?Sized,
{
    let half = h * nalgebra::convert::<f64, T>(0.5);
    let sixth = h / nalgebra::convert::<f64, T>(6.0);
    let two = nalgebra::convert::<f64, T>(2.0);

    let a1 = plant.forward_dynamics(&s.q, &s.qd, u)?;
    let v1 = s.qd;
    let q2 = s.q + v1 * half;
    let v2 = s.qd + a1 * half;
    let a2 = plant.forward_dynamics(&q2, &v2, u)?;
    let q3 = s.q + v2 * half;
    let v3 = s.qd + a2 * half;
    let a3 = plant.forward_dynamics(&q3, &v3, u)?;
    let q4 = s.q + v3 * h;
    let v4 = s.qd + a3 * h;
    let a4 = plant.forward_dynamics(&q4, &v4, u)?;

    Ok(State {
        q: s.q + (v1 + v2 * two + v3 * two + v4) * sixth,
        qd: s.qd + (a1 + a2 * two + a3 * two + a4) * sixth,
    })
}

fn euler_substep<T, P, const N: usize, const U: usize>(
    plant: &P,
    s: &State<T, N>,
    u: &SVector<T, U>,
    h: T,
) -> Result<State<T, N>, DynamicsError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + ?Sized,
{
    let qdd = plant.forward_dynamics(&s.q, &s.qd, u)?;
    let qd = s.qd + qdd * h;
    Ok(State {
        q: s.q + qd * h,
        qd,
    })
}

/// Advances `state` by `dt` with the input `u` held constant (zero-order hold), in `substeps`
/// equal sub-steps of `method`.
///
/// The work is fixed by `method` and `substeps`: no step-size control, no data-dependent loop.
/// `substeps == 0` is treated as 1. On failure (a mass matrix that is no longer positive
/// definite, i.e. a state that left the finite range) the error is returned and `state` is
/// left to the caller, who keeps what was computed before.
pub fn integrate<T, P, const N: usize, const U: usize>(
    plant: &P,
    method: Method,
    state: &State<T, N>,
    u: &SVector<T, U>,
    dt: T,
    substeps: usize,
) -> Result<State<T, N>, DynamicsError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + ?Sized,
{
    let n = substeps.max(1);
    let h = dt / nalgebra::convert::<f64, T>(n as f64);
    let mut s = *state;
    for _ in 0..n {
        s = match method {
            Method::Rk4 => rk4_substep(plant, &s, u, h)?,
            Method::SemiImplicitEuler => euler_substep(plant, &s, u, h)?,
        };
    }
    Ok(s)
}
