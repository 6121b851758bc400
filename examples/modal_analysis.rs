//! Modal analysis of the De Luca–Siciliano two-link flexible arm (seed 001 §V), printed as one
//! JSON object: natural frequencies, modal stiffness, mode-shape coefficients, and the static
//! deflection δ_eq = −K⁻¹ g_δ(θ) at θ = (−45°, 0).
//!
//! `cargo run --release --example modal_analysis`

use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::nalgebra::SVector;
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano())?;
    let per_link = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
        (0..2).map(|i| (0..2).map(|j| f(i, j)).collect()).collect()
    };
    let modes = arm.modes();
    let theta =
        SVector::<f64, 6>::from_column_slice(&[-45f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0]);
    let q_eq = arm.static_configuration(&theta);
    let out = json!({
        "model": "two-link flexible arm, De Luca–Siciliano 1993 §V, 2 clamped-mass modes per link",
        "frequencies_hz": per_link(&|i, j| modes[i].omega_rad_s[j] / (2.0 * std::f64::consts::PI)),
        "stiffness": per_link(&|i, j| modes[i].stiffness[j]),
        "phi_tip": per_link(&|i, j| modes[i].phi_tip[j]),
        "dphi_tip": per_link(&|i, j| modes[i].dphi_tip[j]),
        "v": per_link(&|i, j| modes[i].v[j]),
        "theta_deg": [-45.0, 0.0],
        "delta_eq": q_eq.iter().skip(2).copied().collect::<Vec<f64>>(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
