//! Discrete LQR on the linearized De Luca–Siciliano arm (issue 13): the Riccati solution, the
//! design's poles against the linear analysis of the simulated state-feedback loop, and a
//! comparison with PD+ eq. 8 from the same start.

use flexarm::dyn_core::nalgebra::{Complex, DMatrix};
use flexarm::linear::{self, design, At};
use flexarm::scenario::{ControllerSpec, GainSpec, StateFeedbackSpec};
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
        gain: GainSpec::Matrix(
            (0..2)
                .map(|i| lqr.gain.row(i).iter().copied().collect())
                .collect(),
        ),
        state: Some(op.q.iter().chain(&op.qd).copied().collect()),
        torque: Some(op.u.clone()),
        pose: None,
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
    // docs/vibration.md's table, to its printed digits, and what it says of it: the LQR
    // settles 0.5 s sooner at 43 % more peak torque and a larger peak deflection.
    let table = [
        (pd_settle, 3.72, 0.005),
        (pd_defl, 0.199, 0.0005),
        (pd_torque, 20.7, 0.05),
        (lq_settle, 3.21, 0.005),
        (lq_defl, 0.248, 0.0005),
        (lq_torque, 29.6, 0.05),
    ];
    for (measured, printed, half_digit) in table {
        assert!(
            (measured - printed).abs() <= half_digit,
            "{measured} is not the table's {printed}"
        );
    }
    assert!(pd_settle - lq_settle > 0.45 && pd_settle - lq_settle < 0.55);
    assert!((lq_torque / pd_torque - 1.43).abs() < 0.005 && lq_defl > pd_defl);
}

/// `controller.gain = { lqr = ... }` (the `shaping_*_lqr` moves): the design at setup solves its
/// Riccati equation, its closed-loop poles are those the linear analysis finds in the simulated
/// loop, and the run is the one the written-out gain gives, bit for bit.
#[test]
fn lqr_designed_at_setup() {
    use flexarm::families::state_feedback::{design_lqr, resolve_design};
    for (arm, states) in [("feliu", 6), ("two_segment", 4), ("deluca_siciliano", 12)] {
        let s = shipped::scenario(&format!("shaping_{arm}_lqr")).unwrap();
        let (lqr, plant) = design_lqr(&s).unwrap().unwrap();
        assert_eq!(plant.a.nrows(), states);
        assert_eq!(plant.dt, Some(1.0 / s.control_rate_hz));
        assert!(
            lqr.relative_residual < 1e-9,
            "{arm}: Riccati residual {:e}",
            lqr.relative_residual
        );
        // The operating point is a static equilibrium at the pose.
        assert!(plant.operating_point.residual < 1e-9, "{arm}");
        let designed = sorted(
            (&plant.a - &plant.b * &lqr.gain)
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect(),
        );
        assert!(designed.iter().all(|z| z.norm() < 1.0), "{arm}");
        let closed = linear::linearize(&s, &At::Final, Some(&[]), true).unwrap();
        let found = sorted(closed.poles().iter().map(|p| p.value).collect());
        assert_eq!(found.len(), designed.len(), "{arm}");
        for (a, b) in found.iter().zip(&designed) {
            assert!((a - b).norm() < 1e-9, "{arm}: {a} vs {b}");
        }
        let written = resolve_design(&s).unwrap().unwrap();
        let ControllerSpec::StateFeedback(spec) = &written.controller.law else {
            panic!("{arm}: not state feedback");
        };
        assert!(matches!(spec.gain, GainSpec::Matrix(_)) && spec.pose.is_none());
        let a = flexarm::simulate(&s).unwrap();
        let b = flexarm::simulate(&written).unwrap();
        assert!(!a.diverged, "{arm}");
        assert_eq!(a.q.data, b.q.data, "{arm}");
        assert_eq!(a.u.data, b.u.data, "{arm}");
        // The run ends at x*.
        let op = &plant.operating_point;
        let last = a.q.row(a.q.rows() - 1);
        for (i, want) in op.q.iter().enumerate() {
            assert!(
                (last[i] - want).abs() < 1e-4,
                "{arm} q[{i}] {} vs {want}",
                last[i]
            );
        }
    }
}

/// An edit of a scenario's TOML table.
type Edit<'a> = Box<dyn Fn(&mut toml::Table) + 'a>;

fn lqr_error(edit: impl Fn(&mut toml::Table)) -> (String, String) {
    let text = shipped::text("shaping_feliu_lqr").unwrap();
    let mut table: toml::Table = text.parse().unwrap();
    edit(&mut table);
    let s = match flexarm::Scenario::from_toml_str(&toml::to_string(&table).unwrap()) {
        Ok(s) => s,
        Err(e) => return (e.path, e.message),
    };
    match flexarm::validate(&s) {
        Err(e) => (e.path, e.message),
        Ok(()) => panic!("accepted"),
    }
}

#[test]
fn lqr_design_errors_name_the_field() {
    let controller =
        |t: &mut toml::Table| -> toml::Table { t["controller"].as_table().unwrap().clone() };
    let set = |key: &'static str, value: toml::Value| {
        move |t: &mut toml::Table| {
            let mut c = controller(t);
            c.insert(key.into(), value.clone());
            t.insert("controller".into(), c.into());
        }
    };
    let lqr = |q: Vec<f64>, r: Vec<f64>| {
        let mut l = toml::Table::new();
        l.insert("q".into(), q.into());
        l.insert("r".into(), r.into());
        let mut g = toml::Table::new();
        g.insert("lqr".into(), l.into());
        toml::Value::from(g)
    };
    let cases: Vec<(&str, Edit<'_>, &str)> = vec![
        (
            "controller.pose",
            Box::new(|t: &mut toml::Table| {
                let mut c = controller(t);
                c.remove("pose");
                t.insert("controller".into(), c.into());
            }),
            "missing",
        ),
        (
            "controller.pose",
            Box::new(set("pose", vec![0.2, 0.0].into())),
            "one joint angle per actuator, got 2",
        ),
        (
            "controller.state",
            Box::new(set("state", vec![0.0; 6].into())),
            "set by the design",
        ),
        (
            "controller.torque",
            Box::new(set("torque", vec![0.0].into())),
            "set by the design",
        ),
        (
            "controller.gain.lqr.q",
            Box::new(set("gain", lqr(vec![1.0; 3], vec![1.0]))),
            "expected 6",
        ),
        (
            "controller.gain.lqr.q[1]",
            Box::new(set(
                "gain",
                lqr(vec![1.0, -1.0, 1.0, 0.0, 0.0, 0.0], vec![1.0]),
            )),
            "≥ 0",
        ),
        (
            "controller.gain.lqr.r[0]",
            Box::new(set("gain", lqr(vec![1.0; 6], vec![0.0]))),
            "> 0",
        ),
        (
            // The rigid mode is not seen by Q = 0: no stabilizing solution.
            "controller.gain.lqr",
            Box::new(set("gain", lqr(vec![0.0; 6], vec![1.0]))),
            "stabiliz",
        ),
        (
            "controller.gain.lqr.s",
            Box::new(set("gain", {
                let mut l = toml::Table::new();
                l.insert("s".into(), 1.0.into());
                let mut g = toml::Table::new();
                g.insert("lqr".into(), l.into());
                g.into()
            })),
            "unknown field",
        ),
        (
            "controller.pose",
            Box::new(set("gain", vec![vec![1.0; 6]].into())),
            "only with a designed gain",
        ),
    ];
    for (path, edit, words) in cases {
        let (p, m) = lqr_error(edit);
        println!("{p}: {m}");
        assert_eq!(p, path, "{m}");
        assert!(m.contains(words), "{path}: {m}");
    }
}
