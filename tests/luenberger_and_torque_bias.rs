//! The Luenberger observer and the torque-bias state of `estimator` (issue 14 item 2):
//!
//! - `luenberger`: on the De Luca–Siciliano arm linearized at the eq. 8 set point (two
//!   encoders, four strain gauges, 1 ms), the error dynamics `A − LC` of the designed gain have
//!   the eigenvalues asked for to 1e-9, with and without a torque bias per joint; the eq. 8
//!   loop closed on a Luenberger estimate (poles listed, and `{ speedup = 3 }` of the
//!   full-state closed loop) meets eq. 8's acceptance.
//! - `torque_bias` on the Feliu joint PD against its joint's tanh Coulomb friction, read by the
//!   joint encoder alone: the augmented pair is observable (PBH), and the estimated bias
//!   follows the friction torque the plant applies, `−F_c tanh(θ̇ / v_s)`.
//! - Bad `poles` / `torque_bias` fields are scenario errors naming the field.

#[path = "common/shipped.rs"]
mod shipped;

use flex_dyn::nalgebra::Complex;
use flexarm::estimator::poles::{self, PoleSpec};
use flexarm::linear::observer::{check_observable, luenberger, with_torque_bias};
use flexarm::linear::{self, At, LinearModel};
use flexarm::{Scenario, SimResult};
use serde_json::{json, Value};
use std::f64::consts::PI;

const EQ8: &str = "deluca_siciliano_eq8";
const EQ8_ESTIMATED: &str = "deluca_siciliano_eq8_estimated";
const FELIU_PD: &str = "feliu_joint_pd";
const FELIU_PD_ESTIMATED: &str = "feliu_joint_pd_estimated";

/// `name` with `edit` applied to its JSON form.
fn edited(name: &str, edit: impl FnOnce(&mut Value)) -> Scenario {
    let mut v = serde_json::to_value(shipped::scenario(name)).unwrap();
    edit(&mut v);
    serde_json::from_value(v).unwrap()
}

fn simulate(s: &Scenario) -> Result<SimResult, String> {
    flexarm::simulate(s).map_err(|e| e.to_string())
}

/// The eq. 8 arm at its set point, held at 1 ms, read by two encoders and four gauges (the
/// shipped estimated scenario's, as curvature rows times the half-thickness).
fn eq8_model() -> LinearModel {
    let names: Vec<String> = ["theta1", "theta2"]
        .iter()
        .map(|s| s.to_string())
        .chain(
            [(1, 0.05), (1, 0.25), (2, 0.05), (2, 0.25)]
                .iter()
                .map(|(l, x)| format!("curvature{l}@{x}")),
        )
        .collect();
    let mut m = linear::linearize(
        &shipped::scenario(EQ8),
        &At::Pose(vec![-PI / 4.0, 0.0]),
        Some(&names),
        false,
    )
    .unwrap()
    .discretize(1e-3)
    .unwrap();
    for r in 2..m.c.nrows() {
        let mut row = m.c.row_mut(r);
        row *= 1e-3;
    }
    m
}

fn listed(v: Value) -> Vec<Complex<f64>> {
    match poles::parse(&v, 1e-3).unwrap() {
        PoleSpec::Listed(z) => z,
        other => panic!("{other:?}"),
    }
}

/// max over `wanted` of the distance to the nearest of `got`, and each `got` matched once.
fn miss(wanted: &[Complex<f64>], got: &[Complex<f64>]) -> f64 {
    assert_eq!(wanted.len(), got.len());
    let mut free: Vec<Complex<f64>> = got.to_vec();
    let mut worst: f64 = 0.0;
    for w in wanted {
        let (k, d) = free
            .iter()
            .enumerate()
            .map(|(k, g)| (k, (g - w).norm()))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        free.remove(k);
        worst = worst.max(d);
    }
    worst
}

#[test]
fn the_error_dynamics_have_the_poles_asked_for() {
    let m = eq8_model();
    // Six pairs, from below the first mode to above the fastest modelled one.
    let wanted = listed(json!([
        [4.0, 0.7],
        [6.0, 0.7],
        [15.0, 0.6],
        [25.0, 0.6],
        [60.0, 0.5],
        [90.0, 0.5]
    ]));
    let d = luenberger(&m, &wanted).unwrap();
    let placed: Vec<Complex<f64>> = d
        .error_dynamics()
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    let off = miss(&wanted, &placed);
    println!("eq. 8 arm, 12 states: largest pole miss {off:.3e}");
    assert!(off < 1e-9, "{off}");
    assert!(d.spectral_radius < 1.0);
    // With a torque bias per joint: 14 states, the same check.
    let mb = with_torque_bias(&m).unwrap();
    assert_eq!(mb.a.nrows(), 14);
    check_observable(&mb).unwrap();
    let mut wanted_b = wanted.clone();
    wanted_b.extend(listed(json!([2.0, 3.0])));
    let db = luenberger(&mb, &wanted_b).unwrap();
    let placed: Vec<Complex<f64>> = db
        .error_dynamics()
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    let off = miss(&wanted_b, &placed);
    println!("with torque biases, 14 states: largest pole miss {off:.3e}");
    assert!(off < 1e-9, "{off}");
    // The wrong count, and a pole outside the unit circle, are refused.
    assert!(luenberger(&m, &wanted_b).is_err());
    let mut bad = wanted.clone();
    bad[0] = Complex::new(1.2, 0.0);
    bad[1] = Complex::new(0.5, 0.0);
    assert!(luenberger(&m, &bad)
        .unwrap_err()
        .to_string()
        .contains("unit circle"));
}

/// Eq. 8's acceptance on an estimated run: from 2 s |θ − θ_des| < 0.5°, from 4 s
/// |δ − δ_eq| < 1e-3 m (δ_eq the full-state run's final deflections); returns the largest and
/// the RMS |δ̂ − δ| from 1 s.
fn eq8_acceptance(r: &SimResult, full: &SimResult) -> (f64, f64) {
    assert!(!r.diverged, "{:?}", r.diverged_reason);
    let last = full.q.row(full.t.len() - 1).to_vec();
    let theta_des = [-PI / 4.0, 0.0];
    let (mut worst, mut sum, mut count): (f64, f64, usize) = (0.0, 0.0, 0);
    for i in 0..r.t.len() {
        let q = r.q.row(i);
        if r.t[i] >= 2.0 {
            for j in 0..2 {
                assert!(
                    (q[j] - theta_des[j]).abs() < 0.5f64.to_radians(),
                    "t {}",
                    r.t[i]
                );
            }
        }
        if r.t[i] >= 4.0 {
            for j in 2..6 {
                assert!((q[j] - last[j]).abs() < 1e-3, "t {} δ {j}", r.t[i]);
            }
        }
        if r.t[i] >= 1.0 {
            for j in 2..6 {
                let e = r.estimate_error_q.row(i)[j];
                worst = worst.max(e.abs());
                sum += e * e;
                count += 1;
            }
        }
    }
    (worst, (sum / count as f64).sqrt())
}

#[test]
fn eq8_on_a_luenberger_estimate_meets_its_acceptance() {
    let full = shipped::run_finite(&shipped::scenario(EQ8));
    let luenberger_listed = edited(EQ8_ESTIMATED, |v| {
        let e = &mut v["estimator"];
        e["kind"] = json!("luenberger");
        e.as_object_mut().unwrap().remove("process_accel_std");
        e["poles"] = json!([
            [4.0, 0.7],
            [6.0, 0.7],
            [15.0, 0.6],
            [25.0, 0.6],
            [60.0, 0.5],
            [90.0, 0.5]
        ]);
    });
    let r = simulate(&luenberger_listed).unwrap();
    let (worst, rms) = eq8_acceptance(&r, &full);
    println!("luenberger, poles listed: |δ̂ − δ| from 1 s: max {worst:.3e} m, RMS {rms:.3e} m");
    assert!(rms < 5e-4, "{rms}");
    // k = 3 times the full-state closed loop's poles.
    let speedup = edited(EQ8_ESTIMATED, |v| {
        let e = &mut v["estimator"];
        e["kind"] = json!("luenberger");
        e.as_object_mut().unwrap().remove("process_accel_std");
        e["poles"] = json!({ "speedup": 3.0 });
    });
    let r = simulate(&speedup).unwrap();
    let (worst, rms) = eq8_acceptance(&r, &full);
    println!("luenberger, speedup 3: |δ̂ − δ| from 1 s: max {worst:.3e} m, RMS {rms:.3e} m");
    assert!(rms < 5e-4, "{rms}");
}

/// The Feliu joint PD tracking a sinusoid of the tip angle (0.2 rad, period 4 s: the joint
/// slides at up to 0.3 rad/s and reverses every 2 s) on the estimate of `estimator`.
fn feliu_tracking(estimator: Value) -> Scenario {
    edited(FELIU_PD, |v| {
        v["reference"] = json!({
            "kind": "sinusoid",
            "amplitude": [0.2],
            "angular_frequency_rad_s": [PI / 2.0],
        });
        v["estimator"] = estimator;
    })
}

fn encoder_only() -> Value {
    json!([{ "kind": "encoder", "joint": 0, "counts_per_rev": 65536 }])
}

/// `|d̂ − τ_f|` while the joint slides: τ_f = −F_c tanh(θ̇ / v_s) − b θ̇ the friction's
/// torque on the joint (from the scenario's own friction numbers), over the samples where
/// |θ̇| > 20 v_s (tanh within 1e-17 of ±1: the Coulomb torque is constant) and the joint has
/// slid in the same direction for at least `settle_s`. Returns (max, mean, samples).
fn sliding_bias_error(s: &Scenario, r: &SimResult, settle_s: f64) -> (f64, f64, usize) {
    let flexarm::scenario::PlantSpec::FlexibleArm(p) = &s.plant else {
        panic!()
    };
    let f = &p.joint_friction.as_ref().unwrap()[0];
    let vs = f.velocity_scale_rad_s.unwrap();
    assert_eq!(r.estimate_torque_bias.rows(), r.t.len());
    assert_eq!(r.estimate_torque_bias.columns, 1);
    let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
    let mut sliding_since: Option<(f64, f64)> = None;
    for i in 0..r.t.len() {
        let rate = r.qd.row(i)[0];
        let sign = rate.signum();
        if rate.abs() <= 20.0 * vs {
            sliding_since = None;
            continue;
        }
        let since = match sliding_since {
            Some((t, s)) if s == sign => t,
            _ => {
                sliding_since = Some((r.t[i], sign));
                r.t[i]
            }
        };
        if r.t[i] - since < settle_s {
            continue;
        }
        let friction = -f.coulomb_nm * (rate / vs).tanh() - f.viscous_nms_per_rad * rate;
        let e = (r.estimate_torque_bias.row(i)[0] - friction).abs();
        worst = worst.max(e);
        sum += e;
        count += 1;
    }
    (worst, sum / count.max(1) as f64, count)
}

#[test]
fn the_feliu_joint_friction_is_estimated_as_a_torque_bias() {
    // Observable: the bias with the joint encoder alone (the hub angle sees every mode of the
    // one-link arm, and torque → hub angle has no zero at z = 1).
    let plain = edited(FELIU_PD, |v| {
        v["plant"].as_object_mut().unwrap().remove("joint_friction");
    });
    let m = linear::linearize(&plain, &At::Final, Some(&["theta1".to_string()]), false)
        .unwrap()
        .discretize(1e-3)
        .unwrap();
    check_observable(&m).unwrap();
    let mb = with_torque_bias(&m).unwrap();
    check_observable(&mb).unwrap();

    // Bounds: 1.5 times the measured figure (Luenberger 0.0066 N m, Kalman 0.054 N m; module
    // docs, docs/estimation.md).
    for (label, bound_nm, estimator) in [
        (
            "luenberger",
            0.01,
            json!({
                "kind": "luenberger",
                "sensors": encoder_only(),
                "torque_bias": true,
                "poles": [[4.0, 0.7], [8.0, 0.7], [30.0, 0.7], 3.0],
            }),
        ),
        (
            "kalman",
            0.08,
            json!({
                "kind": "kalman",
                "sensors": encoder_only(),
                "process_accel_std": 0.3,
                "torque_bias": true,
                "torque_bias_drift_nm_s": 2.0,
            }),
        ),
    ] {
        let s = feliu_tracking(estimator);
        let r = simulate(&s).unwrap();
        assert!(!r.diverged, "{:?}", r.diverged_reason);
        let (worst, mean, n) = sliding_bias_error(&s, &r, 0.5);
        println!(
            "{label}: sliding ≥ 0.5 s ({n} samples): |d̂ − τ_f| max {worst:.4} N m, mean \
             {mean:.4} N m"
        );
        assert!(n > 2000, "{n}");
        assert!(worst < bound_nm, "{label}: {worst} N m");
        // Right after a reversal the bias lags the friction's jump of 2 F_c (measured: by
        // 0.40 N m once |θ̇| > 20 v_s): the check has teeth — the estimate is not the friction
        // by construction, it converges to it.
        let (fresh, _, _) = sliding_bias_error(&s, &r, 0.0);
        assert!(fresh > 0.2, "{label}: {fresh} N m");
    }

    // What it does not do: on the shipped set-point run the joint is stuck from about 0.5 s
    // (the hub rocks by about one encoder count as the link rings at 2 Hz) and the friction
    // is the stuck hub's reaction at the link's frequency; the estimate stays near 0.
    let s = edited(FELIU_PD, |v| {
        v["estimator"] = json!({
            "kind": "luenberger",
            "sensors": encoder_only(),
            "torque_bias": true,
            "poles": [[4.0, 0.7], [8.0, 0.7], [30.0, 0.7], 3.0],
        })
    });
    let r = simulate(&s).unwrap();
    let (mut friction, mut estimate, mut n) = (0.0, 0.0, 0);
    for i in shipped::window(&r, 2.0, f64::INFINITY) {
        friction += (0.4 * (r.qd.row(i)[0] / 1e-3).tanh()).abs();
        estimate += r.estimate_torque_bias.row(i)[0].abs();
        n += 1;
    }
    let (friction, estimate) = (friction / n as f64, estimate / n as f64);
    println!(
        "stuck (set point, from 2 s): mean |τ_f| {friction:.4} N m, mean |d̂| {estimate:.4} N m"
    );
    assert!(friction > 0.1 && estimate < 0.02, "{friction} {estimate}");
}

#[test]
fn bad_poles_and_torque_bias_fields_are_named() {
    let luenberger = |v: &mut Value| {
        let e = &mut v["estimator"];
        e["kind"] = json!("luenberger");
        e.as_object_mut().unwrap().remove("process_accel_std");
    };
    let feliu = |estimator: Value| {
        let mut v = serde_json::to_value(shipped::scenario(FELIU_PD)).unwrap();
        v["estimator"] = estimator;
        v
    };
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(Value, Edit, &str)> = vec![
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| luenberger(v)),
            "estimator.poles: missing",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| {
                luenberger(v);
                v["estimator"]["poles"] = json!([[4.0, 0.7], 20.0]);
            }),
            "estimator.poles: must place 12 poles",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| {
                luenberger(v);
                v["estimator"]["poles"] = json!([[4.0, 0.7], [5.0, 0.0]]);
            }),
            "estimator.poles[1][1]",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| {
                luenberger(v);
                v["estimator"]["poles"] = json!([-3.0]);
            }),
            "estimator.poles[0]: must be finite and > 0",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| {
                luenberger(v);
                v["estimator"]["poles"] = json!({ "speedup": -1.0 });
            }),
            "estimator.poles.speedup",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(move |v| {
                luenberger(v);
                v["estimator"]["poles"] = json!({ "speedup": 2.0 });
                v["estimator"]["process_accel_std"] = json!(0.3);
            }),
            "estimator.process_accel_std: a `luenberger` estimator has no noise model",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(|v| v["estimator"]["poles"] = json!([1.0])),
            "estimator.poles: only a `luenberger` estimator",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(|v| {
                v["estimator"]
                    .as_object_mut()
                    .unwrap()
                    .remove("process_accel_std");
            }),
            "estimator.process_accel_std: missing",
        ),
        (
            json!(EQ8_ESTIMATED),
            Box::new(|v| v["estimator"]["torque_bias"] = json!(true)),
            "estimator.torque_bias: not offered for `deluca_siciliano`",
        ),
        (
            json!(null),
            Box::new(move |v| {
                *v = feliu(json!({
                    "kind": "kalman", "sensors": encoder_only(), "process_accel_std": 0.3,
                    "torque_bias": true,
                }))
            }),
            "estimator.torque_bias_drift_nm_s: missing",
        ),
        (
            json!(null),
            Box::new(move |v| {
                *v = feliu(json!({
                    "kind": "kalman", "sensors": encoder_only(), "process_accel_std": 0.3,
                    "torque_bias_drift_nm_s": 1.0,
                }))
            }),
            "estimator.torque_bias_drift_nm_s: only a Kalman design with torque_bias",
        ),
        // A tachometer alone does not see where the joint is (with or without the bias).
        (
            json!(null),
            Box::new(move |v| {
                *v = feliu(json!({
                    "kind": "luenberger", "torque_bias": true,
                    "sensors": [{ "kind": "tachometer", "joint": 0, "noise_std": 1e-3 }],
                    "poles": [[4.0, 0.7], [8.0, 0.7], [30.0, 0.7], 3.0],
                }))
            }),
            "estimator.sensors: mode 1 (0.000 Hz",
        ),
    ];
    for (name, edit, want) in &cases {
        let mut v = match name.as_str() {
            Some(n) => serde_json::to_value(shipped::scenario(n)).unwrap(),
            None => Value::Null,
        };
        edit(&mut v);
        let s: Scenario = serde_json::from_value(v).unwrap();
        let e = simulate(&s).unwrap_err();
        println!("{e}");
        assert!(e.starts_with(want), "got `{e}`, want `{want}…`");
    }
}

#[test]
fn the_shipped_feliu_joint_pd_on_its_encoder_keeps_the_full_state_dead_band() {
    let full = shipped::run_finite(&shipped::scenario(FELIU_PD));
    let s = shipped::scenario(FELIU_PD_ESTIMATED);
    let r = shipped::run_finite(&s);
    let steady = |r: &SimResult| {
        shipped::window(r, 4.5, f64::INFINITY)
            .map(|i| r.error.row(i)[0].abs())
            .fold(0.0, f64::max)
    };
    let theta_err = shipped::window(&r, 0.5, f64::INFINITY)
        .map(|i| r.estimate_error_q.row(i)[0].abs())
        .fold(0.0, f64::max);
    let count = 2.0 * PI / 65536.0;
    println!(
        "feliu_joint_pd_estimated: steady tip error {:.4e} rad (full state {:.4e}); |θ̂ − θ| \
         from 0.5 s {theta_err:.3e} rad = {:.2} counts",
        steady(&r),
        steady(&full),
        theta_err / count
    );
    // The full-state run's dead band F_c / K_p holds on the estimate.
    assert!(steady(&r) < 0.01714, "{}", steady(&r));
    // The joint angle the law runs on: within three encoder counts (the file's validation row).
    assert!(theta_err < 3.0 * count, "{theta_err}");
    assert_eq!(r.estimate_torque_bias.columns, 1);
}
