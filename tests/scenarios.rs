//! The scenario runner end to end: every shipped scenario in `scenarios/` parses, runs and
//! reproduces the figures asserted by the closed-loop tests in `tests/`; every validation
//! rule rejects its bad input naming the field; runs are deterministic, seeded noise is
//! reproducible; JSON and TOML of one scenario give the same result; no input panics.
//!
//! `cargo test --release --test scenarios -- --nocapture` prints every figure.

use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::nalgebra::SVector;
use flexarm::dyn_core::Plant;
use flexarm::{
    simulate, simulate_json, simulate_toml, simulate_value, FlexarmError, Scenario, SimResult,
    Table,
};
use serde_json::{json, Value};
use std::path::Path;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Every shipped scenario.
const SHIPPED: &[&str] = &[
    "deluca_siciliano_eq8",
    "deluca_siciliano_eq30",
    "cheong_chung_youm_regulation_eps0",
    "cheong_chung_youm_regulation_eps05",
    "cheong_chung_youm_tracking",
    "deluca_lanari_ulivi_indirect_quintic",
    "deluca_lanari_ulivi_indirect_cubic",
    "deluca_lanari_ulivi_direct",
    "deluca_lanari_ulivi_mixed",
    "deluca_lanari_ulivi_mixed_9deg",
    "deluca_lanari_ulivi_linear",
    "deluca_lanari_ulivi_inversion",
    "feliu_nested_loops",
    "feliu_joint_pd",
];

fn scenario_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run(name: &str) -> SimResult {
    simulate_toml(&scenario_text(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn value(name: &str) -> Value {
    Scenario::from_toml_str(&scenario_text(name))
        .expect("parses")
        .to_value()
}

fn window(r: &SimResult, t0: f64, t1: f64) -> impl Iterator<Item = usize> + '_ {
    r.t.iter()
        .enumerate()
        .filter(move |(_, t)| **t >= t0 - 1e-9 && **t <= t1 + 1e-9)
        .map(|(k, _)| k)
}

/// Largest |column `col` of `table`| over the samples with t in [t0, t1].
fn max_abs_col(r: &SimResult, table: &Table, col: usize, t0: f64, t1: f64) -> f64 {
    window(r, t0, t1)
        .map(|k| table.row(k)[col].abs())
        .fold(0.0, f64::max)
}

/// Largest Euclidean norm of the error over [t0, t1].
fn max_error_norm(r: &SimResult, t0: f64, t1: f64) -> f64 {
    window(r, t0, t1)
        .map(|k| r.error.row(k).iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max)
}

// ------------------------------------------------------------------- shipped scenarios

#[test]
fn every_shipped_scenario_parses_runs_and_fills_every_field() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenarios/")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .map(|n| n.trim_end_matches(".toml").to_string())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = SHIPPED.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "every file in scenarios/ is tested here");
    for name in SHIPPED {
        let r = run(name);
        let rows = r.t.len();
        assert!(rows > 1, "{name}");
        for (what, t) in [
            ("q", &r.q),
            ("qd", &r.qd),
            ("u", &r.u),
            ("tip", &r.tip),
            ("reference", &r.reference),
            ("error", &r.error),
        ] {
            assert_eq!(t.rows(), rows, "{name}: {what}");
            assert!(t.data.iter().all(|x| x.is_finite()), "{name}: {what}");
        }
        assert_eq!(r.energy.len(), rows);
        assert_eq!(r.coordinate_names.len(), r.q.columns);
        for k in 0..rows {
            for i in 0..r.error.columns {
                assert_eq!(r.error.row(k)[i], r.reference.row(k)[i] - r.tip.row(k)[i]);
            }
        }
        assert_eq!(r.metrics.final_energy, r.energy[rows - 1]);
        println!(
            "{name}: {rows} samples, diverged {} {:?}, max |e| {:.3e}, rms {:.3e}, 2-norm {:.3e}, settling {:?}, peak |u| {:.3}",
            r.diverged, r.diverged_at, r.metrics.max_error, r.metrics.rms_error, r.metrics.error_2norm, r.metrics.settling_time, r.metrics.peak_torque
        );
    }
}

#[test]
fn deluca_siciliano_eq8_regulates_within_half_a_degree_from_2_s() {
    let r = run("deluca_siciliano_eq8");
    assert!(!r.diverged);
    assert_eq!(r.t.len(), 6001);
    assert_eq!(r.t[6000], 6.0);
    let j = max_abs_col(&r, &r.error, 0, 2.0, 6.0).max(max_abs_col(&r, &r.error, 1, 2.0, 6.0));
    // The deflections settle on δ_des: from 4 s on within 1e-3 m of their final value.
    let last = r.q.row(r.t.len() - 1).to_vec();
    let modal = window(&r, 4.0, 6.0)
        .flat_map(|k| (2..6).map(move |i| (k, i)))
        .map(|(k, i)| (r.q.row(k)[i] - last[i]).abs())
        .fold(0.0, f64::max);
    println!(
        "eq. 8: max joint error from 2 s {:.4}°, deflections from 4 s within {modal:.2e} m of final, δ₁₁ final {:.5} m",
        j * DEG,
        last[2]
    );
    assert!(j < 0.5 / DEG, "joint error from 2 s: {}°", j * DEG);
    assert!(modal < 1e-3);
    // δ_des of eq. 9 (tests/deluca_siciliano_regulation.rs): δ₁₁ = −0.16590 m.
    assert!((last[2] - -0.16590).abs() < 1e-3, "δ₁₁ = {}", last[2]);
}

#[test]
fn deluca_siciliano_eq30_is_slower_with_a_lower_torque_peak() {
    let a = run("deluca_siciliano_eq8");
    let b = run("deluca_siciliano_eq30");
    let joint = |r: &SimResult, t0: f64| {
        max_abs_col(r, &r.error, 0, t0, 4.0).max(max_abs_col(r, &r.error, 1, t0, 4.0))
    };
    let (j2, j3) = (joint(&b, 2.0), joint(&b, 3.0));
    println!(
        "eq. 30: joint error from 2 s {:.3}°, from 3 s {:.4}°; peak |u| {:.3} vs eq. 8 {:.3} N m",
        j2 * DEG,
        j3 * DEG,
        b.metrics.peak_torque,
        a.metrics.peak_torque
    );
    assert!(j2 > 0.5 / DEG && j3 < 0.5 / DEG);
    assert!(b.metrics.peak_torque < a.metrics.peak_torque);
    assert!((b.u.row(0)[0] - 18.0 * 45.0 / DEG).abs() < 1e-12 && b.u.row(0)[1].abs() < 1e-12);
}

fn horizontal_arm() -> TwoLinkFlexibleArm<f64> {
    let mut p = FlexibleArmParams::de_luca_siciliano();
    p.gravity_m_s2 = 0.0;
    TwoLinkFlexibleArm::new(p).expect("valid")
}

/// Elastic + modal kinetic energy at sample k (as tests/cheong_chung_youm.rs).
fn vibration_energy(arm: &TwoLinkFlexibleArm<f64>, r: &SimResult, k: usize) -> f64 {
    let q = SVector::<f64, 6>::from_column_slice(r.q.row(k));
    let qd = SVector::<f64, 6>::from_column_slice(r.qd.row(k));
    let m = arm.mass_matrix(&q);
    let vd = qd.fixed_rows::<4>(2);
    arm.elastic_energy(&q) + 0.5 * vd.dot(&(m.fixed_view::<4, 4>(2, 2) * vd))
}

#[test]
fn cheong_chung_youm_regulation_converges_and_epsilon_lowers_the_vibration() {
    let arm = horizontal_arm();
    let mut energies = Vec::new();
    for name in [
        "cheong_chung_youm_regulation_eps0",
        "cheong_chung_youm_regulation_eps05",
    ] {
        let r = run(name);
        assert!(!r.diverged);
        let e3 = max_error_norm(&r, 3.0, 5.0);
        let v2 = vibration_energy(&arm, &r, 2000);
        assert_eq!(r.t[2000], 2.0);
        println!("{name}: tip error from 3 s {e3:.3e} m, vibration energy at 2 s {v2:.4e} J");
        assert!(e3 < 1e-3, "{name}: {e3}");
        energies.push(v2);
    }
    assert!(energies[1] < energies[0], "{energies:?}");
}

#[test]
fn cheong_chung_youm_tracking_stays_bounded() {
    let r = run("cheong_chung_youm_tracking");
    let max_e = max_error_norm(&r, 0.0, 3.0);
    let fin = max_error_norm(&r, 3.0, 3.0);
    println!("tracking: max tip error {max_e:.3e} m, final {fin:.2e} m");
    assert!(max_e < 0.02 && fin < 1e-3);
    // The line starts at the initial tip (0.5, 0.5) m and ends on the set point.
    assert!(
        (r.reference.row(0)[0] - 0.5).abs() < 1e-9 && (r.reference.row(0)[1] - 0.5).abs() < 1e-9
    );
    assert_eq!(r.reference.row(r.t.len() - 1), &[0.3, 0.7]);
}

#[test]
fn deluca_lanari_ulivi_indirect_quintic_and_cubic() {
    let q = run("deluca_lanari_ulivi_indirect_quintic");
    let c = run("deluca_lanari_ulivi_indirect_cubic");
    let eq = max_abs_col(&q, &q.error, 0, 0.0, 1.0) * DEG;
    let ec = max_abs_col(&c, &c.error, 0, 0.0, 1.0) * DEG;
    let dq = max_abs_col(&q, &q.q, 1, 0.0, 1.5) * DEG;
    println!(
        "indirect: quintic max |e| {eq:.4}°, max |δ| {dq:.3}°; cubic {ec:.4}° = {:.2}×",
        ec / eq
    );
    assert!((0.05..=0.3).contains(&eq), "{eq}°");
    assert!((1.5..=3.0).contains(&dq), "{dq}°");
    assert!(ec >= 3.0 * eq);
}

#[test]
fn deluca_lanari_ulivi_direct_mixed_linear_track_the_quintic() {
    for name in [
        "deluca_lanari_ulivi_direct",
        "deluca_lanari_ulivi_mixed",
        "deluca_lanari_ulivi_linear",
    ] {
        let r = run(name);
        let e = max_abs_col(&r, &r.error, 0, 0.0, 1.0) * DEG;
        let late = max_abs_col(&r, &r.error, 0, 0.2, 1.0) * DEG;
        let d = max_abs_col(&r, &r.q, 1, 0.0, 1.5) * DEG;
        println!("{name}: max |e| {e:.4}°, on [0.2, 1] s {late:.5}°, max |δ| {d:.3}°");
        assert!(
            !r.diverged && e <= 0.3 && late <= 0.05 && (1.5..=3.0).contains(&d),
            "{name}"
        );
    }
}

#[test]
fn deluca_lanari_ulivi_mixed_recovers_a_9_degree_initial_error() {
    let r = run("deluca_lanari_ulivi_mixed_9deg");
    let e0 = r.error.row(0)[0].abs() * DEG;
    let late = max_abs_col(&r, &r.error, 0, 0.3, 1.0) * DEG;
    println!("mixed from 9°: |e(0)| {e0:.3}°, max |e| on [0.3, 1] s {late:.4}°");
    assert!((e0 - 9.0).abs() < 1e-9);
    assert!(late < 0.1);
}

#[test]
fn deluca_lanari_ulivi_inversion_diverges_with_finite_data_up_to_the_time() {
    let r = run("deluca_lanari_ulivi_inversion");
    let peak = max_abs_col(&r, &r.q, 1, 0.0, 2.0) * DEG;
    println!(
        "inversion: diverged {} at {:?}, {} samples, max |δ| {peak:.3e}°",
        r.diverged,
        r.diverged_at,
        r.t.len()
    );
    assert!(r.diverged);
    let at = r.diverged_at.expect("a divergence time");
    assert_eq!(Some(&at), r.t.last());
    assert!(at < 2.0);
    assert!(r
        .q
        .data
        .iter()
        .chain(&r.qd.data)
        .chain(&r.u.data)
        .chain(&r.energy)
        .all(|x| x.is_finite()));
    assert!(peak > 45.0);
    assert_eq!(r.metrics.settling_time, None);
}

#[test]
fn feliu_nested_loop_beats_the_joint_pd_tenfold_against_friction() {
    let steady = |r: &SimResult| max_abs_col(r, &r.error, 0, 4.5, 5.0);
    let n = run("feliu_nested_loops");
    let p = run("feliu_joint_pd");
    let (en, ep) = (steady(&n), steady(&p));
    println!(
        "Feliu: steady tip error nested {en:.3e} rad, joint PD {ep:.3e} rad, ratio {:.3e}",
        en / ep
    );
    assert!(en < 0.1 * ep && en < 1e-4 && ep > 1e-3);
    assert_eq!(n.metrics.peak_torque, 2.0);
}

// -------------------------------------------------------------- determinism, JSON = TOML

#[test]
fn every_scenario_twice_is_identical_and_json_equals_toml() {
    for name in SHIPPED {
        let text = scenario_text(name);
        let a = simulate_toml(&text).expect("runs");
        let b = simulate_toml(&text).expect("runs");
        assert!(a == b, "{name}: two runs differ");
        let json = serde_json::to_string_pretty(&value(name)).expect("serializes");
        let c = simulate_json(&json).expect("runs from JSON");
        assert!(a == c, "{name}: JSON and TOML differ");
        assert!(
            simulate_value(value(name)).expect("runs") == a,
            "{name}: value"
        );
    }
}

fn with(mut v: Value, pointer: &str, x: Value) -> Value {
    let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
    let target = if parent.is_empty() {
        &mut v
    } else {
        v.pointer_mut(parent).expect("parent")
    };
    match target {
        Value::Object(m) => {
            m.insert(key.to_string(), x);
        }
        Value::Array(a) => {
            let i: usize = key.parse().expect("index");
            a[i] = x;
        }
        _ => panic!("not a container at {parent}"),
    }
    v
}

fn without(mut v: Value, pointer: &str) -> Value {
    let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
    let target = if parent.is_empty() {
        &mut v
    } else {
        v.pointer_mut(parent).expect("parent")
    };
    if let Value::Object(m) = target {
        m.remove(key);
    }
    v
}

#[test]
fn seeded_noise_is_reproducible_and_the_seed_matters() {
    let base = with(value("deluca_siciliano_eq8"), "/duration_s", json!(1.0));
    let noisy = |seed: u64| {
        with(
            base.clone(),
            "/sensors",
            json!({"seed": seed, "noise_std": {"theta_rad": 1e-4, "theta_rate_rad_s": 1e-3}, "quantization": {"theta_rad": 1e-5}}),
        )
    };
    let clean = simulate_value(base.clone()).expect("runs");
    let a = simulate_value(noisy(1)).expect("runs");
    let b = simulate_value(noisy(1)).expect("runs");
    let c = simulate_value(noisy(2)).expect("runs");
    assert!(a == b, "same seed, different results");
    assert!(a != c && a.u != c.u, "different seeds, same torques");
    assert!(a.u != clean.u);
    // The noise is small: the response stays close to the clean one.
    let dq =
        a.q.data
            .iter()
            .zip(&clean.q.data)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    println!("noise σ_θ = 1e-4 rad: max |q − q_clean| = {dq:.2e}");
    assert!(dq < 1e-2);
    // Quantization alone: the first torque sees θ quantized to 1 mrad.
    let quant = with(
        base.clone(),
        "/sensors",
        json!({"quantization": {"theta_rad": 1e-3}}),
    );
    let r = simulate_value(quant).expect("runs");
    let theta0 = (-90.0f64 / DEG / 1e-3).round() * 1e-3;
    let expect = 18.0 * (-45.0 / DEG - theta0);
    println!(
        "u(0) quantized {} vs clean {}",
        r.u.row(0)[0],
        clean.u.row(0)[0]
    );
    assert!((r.u.row(0)[0] - (expect + clean.u.row(0)[0] - 18.0 * 45.0 / DEG)).abs() < 1e-9);
}

#[test]
fn the_controller_model_may_differ_from_the_plant() {
    // Robustness: the law keeps the nominal arm while the plant's payload doubles.
    let base = with(value("deluca_siciliano_eq8"), "/duration_s", json!(4.0));
    let nominal = simulate_value(base.clone()).expect("runs");
    let perturbed = with(base.clone(), "/plant/payload_mass_kg", json!(0.2));
    let perturbed = with(
        perturbed,
        "/controller/model",
        json!({"preset": "de_luca_siciliano"}),
    );
    let r = simulate_value(perturbed.clone()).expect("runs");
    // Same model ⇒ same feedforward at t = 0 (the law's terms), different plant ⇒ different run.
    assert_eq!(r.u.row(0), nominal.u.row(0));
    assert!(r.q != nominal.q);
    // The constant feedforward is computed on the nominal model: a steady joint error remains.
    let n = r.t.len() - 1;
    println!(
        "payload ×2, nominal model: final joint error {:.3}°",
        r.error.row(n)[0].abs() * DEG
    );
    assert!(r.error.row(n)[0].abs() > 1e-4);
    // The same model given explicitly as the plant's parameters reproduces the nominal run.
    let same = with(
        base,
        "/controller/model",
        json!({"kind": "flexible_arm", "preset": "de_luca_siciliano"}),
    );
    assert!(simulate_value(same).expect("runs") == nominal);
}

// ------------------------------------------------------------------------- validation

fn rejects(v: Value) -> (String, String) {
    match simulate_value(v) {
        Err(FlexarmError::Scenario(e)) => (e.path, e.message),
        other => panic!(
            "expected a scenario error, got {:?}",
            other.map(|r| r.metrics)
        ),
    }
}

fn ds() -> Value {
    with(value("deluca_siciliano_eq8"), "/duration_s", json!(0.01))
}

#[test]
fn rule_unknown_kind() {
    let (p, m) = rejects(with(ds(), "/plant/kind", json!("rigid_arm")));
    assert_eq!(p, "plant.kind");
    assert!(m.contains("rigid_arm") && m.contains("flexible_arm"), "{m}");
    let (p, m) = rejects(with(ds(), "/controller/kind", json!("lqr")));
    assert_eq!(p, "controller.kind");
    assert!(m.contains("`lqr`"), "{m}");
    let (p, _) = rejects(with(ds(), "/reference/kind", json!("spline")));
    assert_eq!(p, "reference.kind");
    let (p, m) = rejects(with(ds(), "/plant/preset", json!("nominal")));
    assert_eq!(p, "plant.preset");
    assert!(m.contains("`nominal`"), "{m}");
    // A known kind on the wrong plant.
    let (p, m) = rejects(with(
        ds(),
        "/controller",
        json!({"kind": "inversion", "position_gain": -1.0, "rate_gain": -1.0}),
    ));
    assert_eq!(p, "controller.kind");
    assert!(m.contains("flexible_arm"), "{m}");
}

#[test]
fn rule_missing_field() {
    let (p, m) = rejects(without(ds(), "/control_rate_hz"));
    assert_eq!(p, "control_rate_hz");
    assert!(m.contains("missing field"), "{m}");
    let (p, _) = rejects(without(ds(), "/controller/kp"));
    assert_eq!(p, "controller.kp");
    let (p, _) = rejects(without(ds(), "/plant"));
    assert_eq!(p, "plant");
    let (p, _) = rejects(without(ds(), "/reference"));
    assert_eq!(p, "reference");
    // Without a preset every parameter is required.
    let (p, _) = rejects(without(ds(), "/plant/preset"));
    assert_eq!(p, "plant.links");
}

#[test]
fn rule_extra_field() {
    let (p, m) = rejects(with(ds(), "/controll_rate_hz", json!(1000.0)));
    assert_eq!(p, "controll_rate_hz");
    assert!(m.contains("unknown field"), "{m}");
    let (p, _) = rejects(with(ds(), "/controller/ki", json!([1.0, 1.0])));
    assert_eq!(p, "controller.ki");
    let (p, _) = rejects(with(ds(), "/initial_state/qdd", json!([0.0])));
    assert_eq!(p, "initial_state.qdd");
}

#[test]
fn rule_wrong_type() {
    let (p, m) = rejects(with(ds(), "/controller/kp/1", json!("eighteen")));
    assert_eq!(p, "controller.kp[1]");
    assert!(m.contains("eighteen"), "{m}");
    let (p, _) = rejects(with(ds(), "/substeps", json!(2.5)));
    assert_eq!(p, "substeps");
}

#[test]
fn rule_non_physical_value_reuses_the_constructors_errors() {
    let text = scenario_text("deluca_siciliano_eq8").replace(
        "preset = \"de_luca_siciliano\"",
        "preset = \"de_luca_siciliano\"\nlinks = [\n{ length_m = 0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kgm2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kgm2 = 0.1 },\n{ length_m = -0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kgm2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kgm2 = 0.1 }]",
    );
    match simulate_toml(&text) {
        Err(e) => assert_eq!(
            e.to_string(),
            "plant.links[1].length_m: must be > 0, got -0.5"
        ),
        Ok(_) => panic!("accepted a negative length"),
    }
    let (p, m) = rejects(with(ds(), "/controller/kp/1", json!(-1.0)));
    assert_eq!(
        format!("{p}: {m}"),
        "controller.kp[1]: must be finite and > 0, got -1"
    );
    let (p, _) = rejects(with(
        value("cheong_chung_youm_tracking"),
        "/controller/epsilon",
        json!(1.5),
    ));
    assert_eq!(p, "controller.epsilon");
    let (p, _) = rejects(with(
        ds(),
        "/actuator",
        json!({"torque_limit_nm": [1.0, 0.0]}),
    ));
    assert_eq!(p, "actuator.torque_limit_nm[1]");
    let (p, _) = rejects(with(
        value("feliu_joint_pd"),
        "/plant/joint_friction/0/velocity_scale_rad_s",
        json!(0.0),
    ));
    assert_eq!(p, "plant.joint_friction[0].velocity_scale_rad_s");
    let (p, _) = rejects(with(
        value("feliu_nested_loops"),
        "/controller/outer/damping_ratio",
        json!(-0.7),
    ));
    assert_eq!(p, "controller.outer.damping_ratio");
    let (p, _) = rejects(with(
        value("deluca_lanari_ulivi_direct"),
        "/reference/end_time_s",
        json!(-1.0),
    ));
    assert!(p.starts_with("reference."), "{p}");
    let (p, _) = rejects(with(
        value("deluca_lanari_ulivi_direct"),
        "/controller/poles/0/0",
        json!(20.0),
    ));
    assert_eq!(p, "controller.poles[0]");
}

#[test]
fn rule_non_finite_value() {
    let text =
        scenario_text("deluca_siciliano_eq8").replace("kp = [18.0, 18.0]", "kp = [nan, 18.0]");
    match simulate_toml(&text) {
        Err(FlexarmError::Scenario(e)) => {
            assert_eq!(e.to_string(), "controller.kp[0]: must be finite, got NaN")
        }
        other => panic!("{other:?}"),
    }
    let text =
        scenario_text("deluca_siciliano_eq8").replace("duration_s = 6.0", "duration_s = inf");
    match simulate_toml(&text) {
        Err(FlexarmError::Scenario(e)) => assert_eq!(e.path, "duration_s"),
        other => panic!("{other:?}"),
    }
    // What a Python NaN or None becomes in a serde_json::Value.
    let (p, m) = rejects(with(ds(), "/plant/gravity_m_s2", Value::Null));
    assert_eq!(p, "plant.gravity_m_s2");
    assert!(m.contains("null"), "{m}");
    // A Rust-built scenario with a NaN.
    let mut s = Scenario::from_value(ds()).expect("parses");
    s.initial_state.qd = Some(vec![0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]);
    match simulate(&s) {
        Err(FlexarmError::Scenario(e)) => assert_eq!(e.path, "initial_state.qd[1]"),
        other => panic!("{other:?}"),
    }
    // JSON numbers out of range.
    assert!(matches!(
        simulate_json("{\"duration_s\": 1e999}"),
        Err(FlexarmError::Scenario(_))
    ));
}

#[test]
fn rule_rate_between_1_hz_and_100_khz() {
    for bad in [0.5, 0.0, -1000.0, 100_001.0, 1e9] {
        let (p, m) = rejects(with(ds(), "/control_rate_hz", json!(bad)));
        assert_eq!(p, "control_rate_hz");
        assert!(m.contains(&format!("{bad}")), "{m}");
    }
    assert!(simulate_value(with(
        with(ds(), "/control_rate_hz", json!(100_000.0)),
        "/substeps",
        json!(1)
    ))
    .is_ok());
    assert!(simulate_value(with(
        with(ds(), "/control_rate_hz", json!(1.0)),
        "/duration_s",
        json!(2.0)
    ))
    .is_ok());
}

#[test]
fn rule_duration_positive() {
    for bad in [0.0, -1.0] {
        let (p, _) = rejects(with(ds(), "/duration_s", json!(bad)));
        assert_eq!(p, "duration_s");
    }
    // Shorter than one period.
    let (p, m) = rejects(with(ds(), "/duration_s", json!(1e-5)));
    assert_eq!(p, "duration_s");
    assert!(m.contains("one control period"), "{m}");
}

#[test]
fn rule_vector_lengths_match() {
    let (p, m) = rejects(with(
        ds(),
        "/initial_state/q",
        json!([0.0, 0.0, 0.0, 0.0, 0.0]),
    ));
    assert_eq!(
        format!("{p}: {m}"),
        "initial_state.q: expected 6 values, got 5 ([0.0, 0.0, 0.0, 0.0, 0.0])"
    );
    let (p, _) = rejects(with(ds(), "/controller/kd", json!([1.0, 2.0, 3.0])));
    assert_eq!(p, "controller.kd");
    let (p, _) = rejects(with(ds(), "/reference/position", json!([0.0])));
    assert_eq!(p, "reference.position");
    let (p, _) = rejects(with(ds(), "/actuator", json!({"torque_limit_nm": [1.0]})));
    assert_eq!(p, "actuator.torque_limit_nm");
    let (p, _) = rejects(with(
        value("feliu_nested_loops"),
        "/plant/joint_friction",
        json!([]),
    ));
    assert_eq!(p, "plant.joint_friction");
    let (p, _) = rejects(with(
        value("cheong_chung_youm_tracking"),
        "/plant/links",
        json!([]),
    ));
    assert_eq!(p, "plant.links");
}

#[test]
fn rule_sample_cap() {
    let (p, m) = rejects(with(ds(), "/duration_s", json!(1e6)));
    assert_eq!(p, "duration_s");
    assert!(
        m.contains(&flexarm::scenario::MAX_SAMPLES.to_string()),
        "{m}"
    );
    let (p, _) = rejects(with(ds(), "/substeps", json!(0)));
    assert_eq!(p, "substeps");
    let (p, _) = rejects(with(ds(), "/substeps", json!(1_000_000)));
    assert_eq!(p, "substeps");
}

#[test]
fn rule_sensor_channels_and_levels() {
    let (p, m) = rejects(with(
        ds(),
        "/sensors",
        json!({"noise_std": {"tip_position_m": 1e-3}}),
    ));
    assert_eq!(p, "sensors.noise_std.tip_position_m");
    assert!(m.contains("theta_rad"), "{m}");
    let (p, _) = rejects(with(
        ds(),
        "/sensors",
        json!({"noise_std": {"theta_rad": -1e-3}}),
    ));
    assert_eq!(p, "sensors.noise_std.theta_rad");
    let (p, _) = rejects(with(
        ds(),
        "/sensors",
        json!({"quantization": {"theta_rad": 0.0}}),
    ));
    assert_eq!(p, "sensors.quantization.theta_rad");
    let (p, _) = rejects(with(ds(), "/metrics", json!({"settling_band": -1.0})));
    assert_eq!(p, "metrics.settling_band");
}

#[test]
fn rule_controller_model_matches_the_plant() {
    let (p, _) = rejects(with(
        ds(),
        "/controller/model",
        json!({"kind": "two_segment", "preset": "de_luca_lanari_ulivi"}),
    ));
    assert_eq!(p, "controller.model.kind");
    let (p, _) = rejects(with(
        ds(),
        "/controller/model",
        json!({"preset": "feliu_light_arm"}),
    ));
    assert_eq!(p, "controller.model.links");
    let (p, _) = rejects(with(
        ds(),
        "/controller/model",
        json!({"preset": "de_luca_siciliano", "payload_mass_kg": -1.0}),
    ));
    assert_eq!(p, "controller.model.payload_mass_kg");
}

#[test]
fn malformed_leaves_never_panic() {
    // Replace every leaf of two scenarios, in turn, with hostile values: each run either
    // succeeds or returns a scenario error — never an internal error (a caught panic).
    let hostile = [
        json!("x"),
        json!(-1e300),
        json!(1e300),
        json!(0),
        json!(-1),
        json!([]),
        json!({}),
        json!(true),
    ];
    for base in [
        ds(),
        with(
            value("deluca_lanari_ulivi_mixed"),
            "/duration_s",
            json!(0.01),
        ),
    ] {
        let mut leaves = Vec::new();
        fn walk(v: &Value, at: String, out: &mut Vec<String>) {
            match v {
                Value::Object(m) => m
                    .iter()
                    .for_each(|(k, x)| walk(x, format!("{at}/{k}"), out)),
                Value::Array(a) => a
                    .iter()
                    .enumerate()
                    .for_each(|(i, x)| walk(x, format!("{at}/{i}"), out)),
                _ => out.push(at),
            }
        }
        walk(&base, String::new(), &mut leaves);
        let mut n = 0;
        for leaf in &leaves {
            if leaf.starts_with("/duration_s") || leaf.starts_with("/control_rate_hz") {
                continue;
            }
            for h in &hostile {
                match simulate_value(with(base.clone(), leaf, h.clone())) {
                    Ok(_) | Err(FlexarmError::Scenario(_)) => n += 1,
                    Err(FlexarmError::Simulation(e)) => panic!("{leaf} = {h}: {e}"),
                }
            }
        }
        println!("{n} malformed variants handled");
    }
}
