//! Multi-input pole placement (host side): the gain K that gives `A − B K` the eigenvalues
//! asked for, by the Sylvester-equation method of Bhattacharyya and de Souza ("Pole assignment
//! via Sylvester's equation", Systems & Control Letters 1, 1982).
//!
//! Pick a real matrix Λ with the wanted eigenvalues (block diagonal: a real pole `[λ]`, a
//! conjugate pair σ ± iω `[[σ, ω], [−ω, σ]]`, a repeated pole chained to the one before by a
//! Jordan coupling) and any G (m × n). When X solves `A X − X Λ = B G` and is invertible,
//! `K = G X⁻¹` places the poles exactly: `A X − B G = X Λ` ⇒ `A − B K = X Λ X⁻¹`. The equation
//! has one solution when no wanted pole is an eigenvalue of A, and X is invertible for almost
//! every G when (A, B) is controllable and (Λ, G) observable. The freedom left in G (all of
//! it for m > 1) is spent on robustness, the aim of Kautsky–Nichols–Van Dooren: among a fixed,
//! seeded set of trial Gs the one whose X (the closed loop's eigenvector basis) has the
//! smallest condition number — the eigenvalues of `A − B K` then move least under round-off
//! and model error. Why not Ackermann: it needs one input (a combination of several is a
//! choice it cannot make well) and the controllability matrix's powers of A, ill-conditioned
//! at the dozen states of a flexible arm sampled at 1 kHz (every eigenvalue near 1). Why not a
//! port of scipy's KNV0/YT: several hundred lines for the same exact placement; the Python
//! side has `flexarm.design.place` (scipy) for that.
//!
//! Setup work (a `n² × n²` LU once, then one solve per trial G), never on a step path. The
//! result is checked: the eigenvalues of `A − B K` against the wanted ones.

use flex_dyn::nalgebra::{Complex, DMatrix, DVector};

/// Trial Gs (seeded, the same every call).
const TRIALS: usize = 24;

/// A placement: the gain and how well it placed.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// K (m × n): `A − B K` has the wanted eigenvalues.
    pub gain: DMatrix<f64>,
    /// The eigenvalues of `A − B K`, computed back.
    pub placed: Vec<Complex<f64>>,
    /// max over the wanted poles of the distance to the nearest placed one.
    pub miss: f64,
    /// The condition number of the eigenvector basis X (robustness: smaller is better).
    pub condition: f64,
}

fn close(a: Complex<f64>, b: Complex<f64>) -> bool {
    (a - b).norm() <= 1e-12 * a.norm().max(1.0)
}

/// Λ (n × n, real) with the eigenvalues `poles` (module docs).
///
/// # Errors
/// A complex pole without its conjugate in the list.
pub fn real_form(poles: &[Complex<f64>]) -> Result<DMatrix<f64>, String> {
    let n = poles.len();
    let mut lambda = DMatrix::zeros(n, n);
    let mut remaining: Vec<Complex<f64>> = poles.to_vec();
    let mut i = 0;
    let mut previous: Option<(Complex<f64>, usize, usize)> = None;
    while let Some(p) = remaining.first().copied() {
        remaining.remove(0);
        let size = if p.im.abs() <= 1e-12 * p.norm().max(1.0) {
            lambda[(i, i)] = p.re;
            1
        } else {
            let Some(k) = remaining.iter().position(|q| close(*q, p.conj())) else {
                return Err(format!(
                    "the pole {:.6}{:+.6}i has no conjugate in the list",
                    p.re, p.im
                ));
            };
            remaining.remove(k);
            let (s, w) = (p.re, p.im.abs());
            lambda[(i, i)] = s;
            lambda[(i + 1, i + 1)] = s;
            lambda[(i, i + 1)] = w;
            lambda[(i + 1, i)] = -w;
            2
        };
        // A repeat of the block before: a Jordan coupling, so that even one input places it.
        if let Some((q, at, q_size)) = previous {
            if q_size == size && close(q, p) {
                for d in 0..size {
                    lambda[(at + d, i + d)] = 1.0;
                }
            }
        }
        previous = Some((p, i, size));
        i += size;
    }
    Ok(lambda)
}

/// A seeded uniform number in [−1, 1) (SplitMix64): the trial Gs, the same every call.
fn trial_entry(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The gain K with `eig(A − B K) = poles` (module docs).
///
/// # Errors
/// Sizes; a complex pole without its conjugate; a wanted pole that is an eigenvalue of A (the
/// Sylvester equation is then singular: move it); no trial G giving an invertible X ((A, B)
/// not controllable); a placement the check finds off by more than 1e-8.
pub fn place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
) -> Result<Placement, String> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || m == 0 {
        return Err(format!(
            "sizes: A {:?}, B {:?} (want n × n, n × m, m ≥ 1)",
            a.shape(),
            b.shape()
        ));
    }
    if poles.len() != n {
        return Err(format!("{} poles for {n} states", poles.len()));
    }
    if let Some(p) = poles
        .iter()
        .find(|p| !(p.re.is_finite() && p.im.is_finite()))
    {
        return Err(format!("the pole {p} is not finite"));
    }
    let lambda = real_form(poles)?;
    // vec(A X − X Λ) = (I ⊗ A − Λᵀ ⊗ I) vec X.
    let eye = DMatrix::<f64>::identity(n, n);
    let sylvester = eye.kronecker(a) - lambda.transpose().kronecker(&eye);
    let lu = sylvester.lu();
    let scale = a.amax().max(1.0);
    if lu.u().diagonal().iter().any(|d| d.abs() <= 1e-13 * scale) {
        return Err(
            "a wanted pole is (numerically) an eigenvalue of the model: the Sylvester \
             equation is singular — move that pole"
                .into(),
        );
    }
    let mut seed = 0x005E_ED0F_0B5E_u64;
    let mut best: Option<(f64, DMatrix<f64>)> = None;
    for _ in 0..TRIALS {
        let g = DMatrix::from_fn(m, n, |_, _| trial_entry(&mut seed));
        let rhs = b * &g;
        let Some(x) = lu.solve(&DVector::from_column_slice(rhs.as_slice())) else {
            continue;
        };
        let x = DMatrix::from_column_slice(n, n, x.as_slice());
        let sv = x.clone().svd(false, false).singular_values;
        let condition = sv.max() / sv.min();
        if !condition.is_finite() || condition > 1e12 {
            continue;
        }
        let Some(x_inv) = x.try_inverse() else {
            continue;
        };
        if best.as_ref().is_none_or(|(c, _)| condition < *c) {
            best = Some((condition, g * x_inv));
        }
    }
    let Some((condition, gain)) = best else {
        return Err(
            "no invertible eigenvector basis: (A, B) is not controllable \
                    (for an observer: (A, C) not observable)"
                .into(),
        );
    };
    let placed: Vec<Complex<f64>> = (a - b * &gain)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    let miss = poles
        .iter()
        .map(|w| {
            placed
                .iter()
                .map(|p| (p - w).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    if miss.is_nan() || miss > 1e-8 {
        return Err(format!(
            "the placement is off by {miss:.3e} (eigenvector basis condition {condition:.3e}): \
             the poles asked for are too close together or to the model's"
        ));
    }
    Ok(Placement {
        gain,
        placed,
        miss,
        condition,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_double_integrator_gets_its_poles_from_one_input_and_from_two() {
        let h = 0.01;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0]);
        let wanted = [Complex::new(0.9, 0.05), Complex::new(0.9, -0.05)];
        let one = place(
            &a,
            &DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]),
            &wanted,
        )
        .unwrap();
        assert!(one.miss < 1e-12, "{one:?}");
        // One input: K is unique, det(zI − A + BK) = (z − 0.9)² + 0.05².
        let k = &one.gain;
        let closed = &a - DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]) * k;
        let (tr, det) = (closed.trace(), closed.determinant());
        assert!((tr - 1.8).abs() < 1e-12 && (det - (0.81 + 0.0025)).abs() < 1e-12);
        let two = place(&a, &DMatrix::identity(2, 2), &wanted).unwrap();
        assert!(two.miss < 1e-12, "{two:?}");
        // A repeated real pole through one input: the Jordan coupling.
        let rep = [Complex::new(0.5, 0.0), Complex::new(0.5, 0.0)];
        let r = place(&a, &DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]), &rep).unwrap();
        let closed = &a - DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]) * &r.gain;
        assert!(
            (closed.trace() - 1.0).abs() < 1e-10 && (closed.determinant() - 0.25).abs() < 1e-10
        );
        // Uncontrollable: the input reaches one of two decoupled states.
        let e = place(
            &DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.7]),
            &DMatrix::from_row_slice(2, 1, &[1.0, 0.0]),
            &[Complex::new(0.1, 0.0), Complex::new(0.2, 0.0)],
        )
        .unwrap_err();
        assert!(
            e.contains("not controllable") || e.contains("off by"),
            "{e}"
        );
        // A pole of the model itself, and a lone complex pole.
        assert!(place(
            &a,
            &DMatrix::identity(2, 2),
            &[Complex::new(1.0, 0.0), Complex::new(0.5, 0.0)]
        )
        .unwrap_err()
        .contains("eigenvalue of the model"));
        assert!(place(
            &a,
            &DMatrix::identity(2, 2),
            &[Complex::new(0.5, 0.1), Complex::new(0.5, 0.0)]
        )
        .unwrap_err()
        .contains("no conjugate"));
    }
}
