//! In-place LDLᵀ solve of the small symmetric positive definite system of the forward dynamics
//! (the flexible-link arm's fast path, and [`solve_spd`](crate::plant::solve_spd) above two
//! coordinates).
//!
//! `nalgebra::Cholesky` takes its matrix by value and returns the factor and the solution by
//! value: three 6 × 6 copies per evaluation for the flexible-link arm, plus a full symmetric
//! matrix where the inertia terms only build the upper triangle. This factors that triangle
//! where it is, with no square root (A = Uᵀ D U) and the forward substitution fused into the
//! factorization. All loop bounds are fixed by N: constant work.

use crate::DynamicsError;
use nalgebra::{RealField, SMatrix, SVector};

/// Solves `A x = b` for a symmetric positive definite `A` given by its upper triangle (the
/// strict lower triangle is neither read nor written), overwriting that triangle with the
/// factors `A = Uᵀ D U` (U unit upper triangular off the diagonal, D on it) and `b` with `x`.
///
/// Fails with [`DynamicsError::MassMatrixNotPositiveDefinite`] when a pivot `D_jj` is not
/// positive and finite (a NaN anywhere in the triangle reaches a later pivot); `b` is then
/// partly overwritten.
#[inline(always)]
pub(crate) fn solve_upper_in_place<T: RealField + Copy, const N: usize>(
    a: &mut SMatrix<T, N, N>,
    b: &mut SVector<T, N>,
) -> Result<(), DynamicsError> {
    solve_upper_reporting_pivot(a, b).map_err(|_| DynamicsError::MassMatrixNotPositiveDefinite)
}

/// Index of the first pivot of the symmetric `a` (upper triangle read) that is not positive
/// and finite, or `None` when `a` is positive definite: [`solve_upper_in_place`]'s own
/// factorization, for construction-time checks that name what failed.
pub(crate) fn first_non_positive_pivot<T: RealField + Copy, const N: usize>(
    a: &SMatrix<T, N, N>,
) -> Option<usize> {
    solve_upper_reporting_pivot(&mut a.clone_owned(), &mut SVector::zeros()).err()
}

/// [`solve_upper_in_place`], failing with the index of the pivot that is not positive and
/// finite.
#[inline(always)]
fn solve_upper_reporting_pivot<T: RealField + Copy, const N: usize>(
    a: &mut SMatrix<T, N, N>,
    b: &mut SVector<T, N>,
) -> Result<(), usize> {
    let mut inv_d = [T::zero(); N];
    for j in 0..N {
        // v_k = D_kk U_kj, from A_kj = Σ_{p<k} U_pk v_p + v_k (column k of U is final).
        for k in 0..j {
            let mut v = a[(k, j)];
            for p in 0..k {
                v -= a[(p, k)] * a[(p, j)];
            }
            a[(k, j)] = v;
        }
        // D_jj = A_jj − Σ_k v_k U_kj with U_kj = v_k / D_kk; with it the forward substitution
        // Uᵀ y = b for row j (b_k already holds y_k for k < j).
        let mut d = a[(j, j)];
        let mut y = b[j];
        for k in 0..j {
            let u = a[(k, j)] * inv_d[k];
            d -= u * a[(k, j)];
            y -= u * b[k];
            a[(k, j)] = u;
        }
        let pivot_ok = d > T::zero() && d.is_finite();
        if !pivot_ok {
            return Err(j);
        }
        a[(j, j)] = d;
        inv_d[j] = T::one() / d;
        b[j] = y;
    }
    // D z = y, then U x = z from the last row up (b_c already holds x_c for c > j).
    for j in (0..N).rev() {
        let mut x = b[j] * inv_d[j];
        for c in j + 1..N {
            x -= a[(j, c)] * b[c];
        }
        b[j] = x;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        let r = Matrix4::new(
            2.0, 0.3, -0.1, 0.4, 0.0, 1.5, 0.2, -0.3, 0.0, 0.0, 1.2, 0.5, 0.0, 0.0, 0.0, 0.9,
        );
        let a = r.transpose() * r;
        let b = Vector4::new(1.0, -2.0, 0.5, 3.0);
        let mut factor = a;
        // Garbage below the diagonal must not be read.
        for c in 0..4 {
            for row in c + 1..4 {
                factor[(row, c)] = f64::NAN;
            }
        }
        let mut x = b;
        assert_eq!(solve_upper_in_place(&mut factor, &mut x), Ok(()));
        assert!((a * x - b).norm() < 1e-13);
    }

    #[test]
    fn rejects_indefinite_and_non_finite_matrices() {
        let mut indefinite = Matrix4::<f64>::identity();
        indefinite[(2, 2)] = -1.0;
        let mut b = Vector4::zeros();
        assert_eq!(
            solve_upper_in_place(&mut indefinite, &mut b),
            Err(DynamicsError::MassMatrixNotPositiveDefinite)
        );
        let mut nan = Matrix4::<f64>::identity();
        nan[(0, 3)] = f64::NAN;
        assert_eq!(
            solve_upper_in_place(&mut nan, &mut b),
            Err(DynamicsError::MassMatrixNotPositiveDefinite)
        );
        let mut inf = Matrix4::<f64>::identity();
        inf[(1, 1)] = f64::INFINITY;
        assert_eq!(
            solve_upper_in_place(&mut inf, &mut b),
            Err(DynamicsError::MassMatrixNotPositiveDefinite)
        );
    }
}
