//! Exact Jacobians by forward-mode dual numbers: the models' and laws' own code runs on
//! [`Dual64`] (num-dual implements nalgebra's `RealField` for it), one seeded direction per
//! column, so a derivative is the code's derivative to round-off — no step size to choose.

use flex_dyn::nalgebra::{DMatrix, SVector};
pub use num_dual::Dual64;

/// The dual scalar every analysis runs in.
pub type D = Dual64;

/// A constant (zero derivative).
pub fn constant(x: f64) -> D {
    D::from_re(x)
}

/// The real parts of a vector.
pub fn real<const N: usize>(v: &SVector<D, N>) -> SVector<f64, N> {
    v.map(|x| x.re)
}

/// A vector of constants.
pub fn constants<const N: usize>(v: &SVector<f64, N>) -> SVector<D, N> {
    v.map(constant)
}

/// The value and the Jacobian (`m × n`) of `f` at `x`: `f` gets `x` as duals with the
/// derivative part of coordinate `k` set to 1, for each `k` in turn, and returns `m` duals whose
/// derivative parts are column `k`. The value is that of the first evaluation (with `n = 0`, of
/// one evaluation with no direction seeded).
pub fn jacobian(
    x: &[f64],
    m: usize,
    mut f: impl FnMut(&[D]) -> Vec<D>,
) -> (Vec<f64>, DMatrix<f64>) {
    let mut jac = DMatrix::zeros(m, x.len());
    let mut value: Option<Vec<f64>> = None;
    let mut seeded: Vec<D> = x.iter().map(|v| constant(*v)).collect();
    for k in 0..x.len() {
        seeded[k].eps = 1.0;
        let y = f(&seeded);
        seeded[k].eps = 0.0;
        for (r, v) in y.iter().enumerate().take(m) {
            jac[(r, k)] = v.eps;
        }
        value.get_or_insert_with(|| y.iter().map(|v| v.re).collect());
    }
    let value = value.unwrap_or_else(|| f(&seeded).iter().map(|v| v.re).collect());
    (value, jac)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualNum;

    #[test]
    fn jacobian_of_a_known_map() {
        // f(x, y) = (x² y, sin x + y³) at (1.5, −0.5).
        let (v, j) = jacobian(&[1.5, -0.5], 2, |z| {
            vec![z[0] * z[0] * z[1], z[0].sin() + z[1].powi(3)]
        });
        assert_eq!(v, vec![1.5 * 1.5 * -0.5, 1.5f64.sin() - 0.125]);
        assert_eq!(j[(0, 0)], 2.0 * 1.5 * -0.5);
        assert_eq!(j[(0, 1)], 1.5 * 1.5);
        assert_eq!(j[(1, 0)], 1.5f64.cos());
        assert_eq!(j[(1, 1)], 3.0 * 0.25);
    }
}
