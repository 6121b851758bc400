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
    let norms: Vec<f64> = (0..rows)
        .map(|k| error.row(k).iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect();
    let max_error = error.data.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let sum_sq: f64 = norms.iter().map(|n| n * n).sum();
    let rms_error = if rows == 0 {
        0.0
    } else {
        (sum_sq / rows as f64).sqrt()
    };
    let error_2norm = (sum_sq * period_s).sqrt();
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
