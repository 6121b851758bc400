//! The summary figures of a run, as documented on [`Metrics`] and in `docs/scenarios.md`.
//!
//! With e_k the error vector (reference − output) at sample k, |e_k| its Euclidean norm, N the
//! number of samples and Δt the control period:
//! - `max_error` = max over k and components of |e_k,i| (the ∞-norm of the signal);
//! - `rms_error` = sqrt((1/N) Σ_k |e_k|²);
//! - `error_2norm` = sqrt(Σ_k |e_k|² Δt) (the L2 norm of the sampled signal, rectangle rule);
//! - `settling_time` = t_k of the first sample from which |e_j| ≤ band for every j ≥ k;
//!   `None` when the last sample is outside the band or the run diverged. The band is the
//!   scenario's `metrics.settling_band`, by default 2 % of max_k |e_k|;
//! - `peak_torque` = max over k and actuators of |u_k,i|;
//! - `final_energy` = total mechanical energy at the last sample (0 for an empty run).

use crate::{Metrics, Table};

/// The default settling band as a fraction of the largest |e| of the run.
pub const DEFAULT_SETTLING_FRACTION: f64 = 0.02;

/// Computes the metrics of a run from its recorded arrays.
pub fn compute(
    t: &[f64],
    error: &Table,
    u: &Table,
    energy: &[f64],
    period_s: f64,
    settling_band: Option<f64>,
    diverged: bool,
) -> Metrics {
    let rows = error.rows().min(t.len());
    let norms: Vec<f64> = (0..rows).map(|k| norm(error.row(k))).collect();
    let max_error = error.data.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let (scale, sum_sq) = scaled_sum_sq(&norms);
    let rms_error = if rows == 0 {
        0.0
    } else {
        scale * (sum_sq / rows as f64).sqrt()
    };
    let error_2norm = scale * (sum_sq * period_s).sqrt();
    let largest = norms.iter().fold(0.0_f64, |m, x| m.max(*x));
    let band = settling_band.unwrap_or(DEFAULT_SETTLING_FRACTION * largest);
    let settling_time = if diverged || rows == 0 {
        None
    } else {
        // Walk back from the end while inside the band.
        let mut first_inside = None;
        for k in (0..rows).rev() {
            if norms[k] <= band {
                first_inside = Some(k);
            } else {
                break;
            }
        }
        first_inside.map(|k| t[k])
    };
    Metrics {
        max_error,
        rms_error,
        error_2norm,
        settling_time,
        peak_torque: u.data.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
        final_energy: energy.last().copied().unwrap_or(0.0),
    }
}

/// (s, Σ (xᵢ/s)²) with s = 1 — the plain sum of squares, as in every run whose squares fit
/// in an f64 — or, when that sum overflows, s = max |xᵢ|, so that √ of the sum times s is the
/// norm without overflow (an error of 1e300 has a finite rms; only a true norm beyond f64::MAX
/// is `inf`, which the JSON writers emit as `null`).
fn scaled_sum_sq(xs: &[f64]) -> (f64, f64) {
    let plain: f64 = xs.iter().map(|x| x * x).sum();
    if plain.is_finite() || !xs.iter().all(|x| x.is_finite()) {
        return (1.0, plain);
    }
    let scale = xs.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    (scale, xs.iter().map(|x| (x / scale) * (x / scale)).sum())
}

/// The Euclidean norm of `xs`, without overflow (see [`scaled_sum_sq`]).
fn norm(xs: &[f64]) -> f64 {
    let (scale, sum_sq) = scaled_sum_sq(xs);
    scale * sum_sq.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_of_huge_but_finite_errors_are_finite() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        assert_eq!(norm(&[3e300, 4e300]), 5e300);
        let (s, sum) = scaled_sum_sq(&[1e308, 1e308]);
        assert_eq!(s * (sum / 2.0).sqrt(), 1e308);
        assert_eq!(norm(&[f64::MAX, f64::MAX]), f64::INFINITY);
        assert!(norm(&[f64::NAN, 1.0]).is_nan());
    }
}
