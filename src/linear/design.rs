//! Model-based design on a [`LinearModel`]: the discrete LQR.
//!
//! The discrete algebraic Riccati equation `P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q` is solved
//! by the structured doubling algorithm (Chu, Fan, Lin, Wang 2004: `A₀ = A`, `G₀ = BR⁻¹Bᵀ`,
//! `H₀ = Q`; `W = I + G H`, `A⁺ = A W⁻¹ A`, `G⁺ = G + A W⁻¹ G Aᵀ`, `H⁺ = H + Aᵀ H W⁻¹ A`;
//! `H → P` quadratically). Written here because no maintained Rust crate solves Riccati
//! equations on nalgebra matrices; it is checked against its own equation (residual) and, in
//! the Python tests, against `scipy.linalg.solve_discrete_are`. Setup work, not on a step path.

use super::model::LinearModel;
use flex_dyn::nalgebra::DMatrix;

/// A discrete LQR design.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// The gain: `u = −K x` minimizes `Σ xᵀQx + uᵀRu`.
    pub gain: DMatrix<f64>,
    /// The Riccati solution P.
    pub riccati: DMatrix<f64>,
    /// `‖AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q − P‖∞ / ‖P‖∞`.
    pub relative_residual: f64,
    /// Doubling iterations taken.
    pub iterations: usize,
}

/// The discrete LQR of `x⁺ = A x + B u` with weights `q` (n × n, symmetric ≥ 0) and `r`
/// (m × m, symmetric > 0).
///
/// # Errors
/// Mismatched sizes, an `r` that is not positive definite, or no convergence in 100 doublings
/// ((A, B) not stabilizable or (Q, A) not detectable).
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Lqr, String> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(format!(
            "sizes: A {:?}, B {:?}, Q {:?}, R {:?} (want n × n, n × m, n × n, m × m)",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        ));
    }
    let r_inv = r
        .clone()
        .cholesky()
        .ok_or("R must be symmetric positive definite")?
        .inverse();
    let mut ak = a.clone();
    let mut gk = b * &r_inv * b.transpose();
    let mut hk = q.clone();
    let eye = DMatrix::<f64>::identity(n, n);
    let mut iterations = 0;
    for k in 1..=100 {
        iterations = k;
        let w_inv = (&eye + &gk * &hk)
            .try_inverse()
            .ok_or("I + G H became singular: (A, B) not stabilizable?")?;
        let a_next = &ak * &w_inv * &ak;
        let g_next = &gk + &ak * &w_inv * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w_inv * &ak;
        let change = (&h_next - &hk).amax();
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if !change.is_finite() {
            return Err(
                "the doubling diverged: (A, B) not stabilizable or (Q, A) not detectable".into(),
            );
        }
        if change <= 1e-15 * hk.amax() {
            break;
        }
    }
    let p = (&hk + hk.transpose()) * 0.5;
    let btp = b.transpose() * &p;
    let gain = (r + &btp * b).try_inverse().ok_or("R + BᵀPB is singular")? * &btp * a;
    let residual = a.transpose() * &p * a - a.transpose() * &p * b * &gain + q - &p;
    let relative_residual = residual.amax() / p.amax().max(f64::MIN_POSITIVE);
    if relative_residual.is_nan() || relative_residual >= 1e-6 {
        return Err(format!(
            "no convergence in {iterations} doublings (relative residual {relative_residual:.3e}): \
             (A, B) not stabilizable or (Q, A) not detectable"
        ));
    }
    Ok(Lqr {
        gain,
        riccati: p,
        relative_residual,
        iterations,
    })
}

/// The discrete LQR of a discrete plant model (errors for a continuous one: discretize first).
pub fn lqr(model: &LinearModel, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Lqr, String> {
    if model.dt.is_none() {
        return Err("the model is continuous: discretize it at the control period first".into());
    }
    dlqr(&model.a, &model.b, q, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_riccati_has_its_closed_form() {
        // x⁺ = a x + b u: p = q + a²p − a²b²p²/(r + b²p), the positive root of
        // b² p² + (r(1 − a²) − q b²) p − q r = 0.
        let (a, b, q, r) = (1.2, 0.5, 2.0, 0.3);
        let l = dlqr(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap();
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let p = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!(
            (l.riccati[(0, 0)] - p).abs() < 1e-12 * p,
            "{} vs {p}",
            l.riccati[(0, 0)]
        );
        assert!((l.gain[(0, 0)] - b * p * a / (r + b * b * p)).abs() < 1e-12);
        assert!(l.relative_residual < 1e-12);
        // Unstabilizable: an unstable mode the input cannot reach.
        let e = dlqr(
            &DMatrix::from_row_slice(2, 2, &[1.1, 0.0, 0.0, 0.5]),
            &DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &DMatrix::identity(1, 1),
        );
        assert!(e.is_err(), "{e:?}");
    }
}
