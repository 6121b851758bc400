//! Discrete LQR on the linearized De Luca–Siciliano arm (issue 13): the Riccati solution, the
//! design's poles against the linear analysis of the simulated state-feedback loop, and a
//! comparison with PD+ eq. 8 from the same start.

use flexarm::dyn_core::nalgebra::{Complex, DMatrix};
use flexarm::linear::{self, design, At};
use flexarm::scenario::{ControllerSpec, StateFeedbackSpec};
use flexarm::{shipped, SimResult};
use std::f64::consts::FRAC_PI_4;

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    v
}

/// Settling (the last sample at which any |θ − θ*| > 0.5° or |δ − δ*| > 1e-3 m), peak |δ|
/// and peak |u| of a run.
fn figures(r: &SimResult, q_star: &[f64]) -> (f64, f64, f64) {
    let mut settle = 0.0;
    let mut peak_deflection: f64 = 0.0;
    for k in 0..r.q.rows() {
        let q = r.q.row(k);
        let off = (0..2).any(|i| (q[i] - q_star[i]).abs() > 0.5f64.to_radians())
            || (2..6).any(|i| (q[i] - q_star[i]).abs() > 1e-3);
        if off {
            settle = r.t[k];
        }
        for d in &q[2..6] {
            peak_deflection = peak_deflection.max(d.abs());
        }
    }
    let peak_torque = r.u.data.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    (settle, peak_deflection, peak_torque)
}

#[test]
fn lqr_on_the_linearized_deluca_siciliano_arm() {
    let eq8 = shipped::scenario("deluca_siciliano_eq8").unwrap();
    // The plant about eq. 8's set point θ* = (−45°, 0) with its sagged δ*, held at 1 kHz.
    let plant = linear::linearize(&eq8, &At::Pose(vec![-FRAC_PI_4, 0.0]), None, false)
        .unwrap()
        .discretize(1.0 / eq8.control_rate_hz)
        .unwrap();
    // Weights: joint angles 1e3 /rad², deflections 1e4 /m², rates 1, torque 1 /(N m)².
    let mut q = DMatrix::<f64>::identity(12, 12);
    for i in 0..2 {
        q[(i, i)] = 1e3;
    }
    for i in 2..6 {
        q[(i, i)] = 1e4;
    }
    let r = DMatrix::<f64>::identity(2, 2);
    let lqr = design::lqr(&plant, &q, &r).unwrap();
    assert!(
        lqr.relative_residual < 1e-9,
        "Riccati residual {:e}",
        lqr.relative_residual
    );
    let designed = sorted(
        (&plant.a - &plant.b * &lqr.gain)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect(),
    );
    assert!(designed.iter().all(|z| z.norm() < 1.0));
    let slowest = designed.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    println!(
        "slowest designed pole |z| = {slowest:.6} ({:.3} s time constant)",
        -1e-3 / slowest.ln()
    );

    // The gain as a scenario: u = u* + K (x* − x).
    let op = &plant.operating_point;
    let mut s = eq8.clone();
    s.name = Some("deluca_siciliano_lqr".into());
    s.controller.law = ControllerSpec::StateFeedback(StateFeedbackSpec {
        gain: (0..2)
            .map(|i| lqr.gain.row(i).iter().copied().collect())
            .collect(),
        state: op.q.iter().chain(&op.qd).copied().collect(),
        torque: op.u.clone(),
        integral: None,
    });
    // The linear analysis of the simulated loop finds the design's poles.
    let closed = linear::linearize(&s, &At::Final, Some(&[]), true).unwrap();
    let found = sorted(closed.poles().iter().map(|p| p.value).collect());
    assert_eq!(found.len(), designed.len());
    for (a, b) in found.iter().zip(&designed) {
        assert!((a - b).norm() < 1e-9, "{a} vs {b}");
    }

    // Against PD+ eq. 8 from the same start (θ = (−90°, 0), at rest, the scenario's limits).
    let pd = flexarm::simulate(&eq8).unwrap();
    let st = flexarm::simulate(&s).unwrap();
    assert!(!st.diverged);
    let (pd_settle, pd_defl, pd_torque) = figures(&pd, &op.q);
    let (lq_settle, lq_defl, lq_torque) = figures(&st, &op.q);
    println!("| law | settling (s) | peak |δ| (m) | peak |u| (N m) |");
    println!("| PD+ eq. 8 | {pd_settle:.3} | {pd_defl:.4} | {pd_torque:.2} |");
    println!("| LQR | {lq_settle:.3} | {lq_defl:.4} | {lq_torque:.2} |");
    // Both settle inside the run; the final state is the set point for both.
    let last = st.q.row(st.q.rows() - 1);
    for i in 0..6 {
        assert!(
            (last[i] - op.q[i]).abs() < 1e-4,
            "LQR final q[{i}] {} vs {}",
            last[i],
            op.q[i]
        );
    }
    assert!(lq_settle < st.t[st.t.len() - 1] && pd_settle < pd.t[pd.t.len() - 1]);
}
