//! The scenario runner end to end: every shipped scenario in `scenarios/` parses, runs and
//! reproduces the figures asserted by the closed-loop tests in `tests/`; every validation
//! rule rejects its bad input naming the field; runs are deterministic, seeded noise is
//! reproducible; JSON and TOML of one scenario give the same result; no input panics.
//!
//! `cargo test --release --test scenarios -- --nocapture` prints every figure.

use flexarm::ctrl::trajectory::{ExponentialReference, Trajectory};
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
    "taghirad_khosravi_rigid_computed_torque",
    "taghirad_khosravi_rigid_pid",
    "taghirad_khosravi_spong_nominal",
    "taghirad_khosravi_spong_worst_case_real_time",
    "taghirad_khosravi_spong_worst_case_stretched_time",
    "taghirad_khosravi_robust_worst_case_real_time",
    "taghirad_khosravi_robust_worst_case_stretched_time",
    "taghirad_khosravi_spong_worst_case_20_rad_s_real_time",
    "taghirad_khosravi_spong_worst_case_20_rad_s_stretched_time",
    "taghirad_khosravi_robust_worst_case_20_rad_s_real_time",
    "taghirad_khosravi_robust_worst_case_20_rad_s_stretched_time",
    "taghirad_khosravi_two_link_composite",
    "taghirad_khosravi_two_link_rigid",
    // Input shaping (issue 13; tests/shaped_moves.rs).
    "shaping_feliu_unshaped",
    "shaping_feliu_zv",
    "shaping_feliu_zvd",
    "shaping_feliu_ei",
    "shaping_feliu_zvd_low",
    "shaping_feliu_zvd_high",
    "shaping_two_segment_unshaped",
    "shaping_two_segment_zv",
    "shaping_two_segment_zvd",
    "shaping_two_segment_ei",
    "shaping_two_segment_ei_tight",
    "shaping_two_segment_zvd_low",
    "shaping_two_segment_zvd_high",
    "shaping_deluca_siciliano_unshaped",
    "shaping_deluca_siciliano_zv",
    "shaping_deluca_siciliano_zvd",
    "shaping_deluca_siciliano_ei",
    "shaping_deluca_siciliano_zvd_low",
    "shaping_deluca_siciliano_zvd_high",
    "shaping_deluca_siciliano_ei_two_mode",
    // LQR rest-to-rest moves (issue 13; tests/shaped_moves.rs, tests/lqr.rs).
    "shaping_feliu_lqr",
    "shaping_two_segment_lqr",
    "shaping_deluca_siciliano_lqr",
    // Laws on estimates (issue 14; tests/estimator.rs).
    "deluca_siciliano_eq8_estimated",
    "cheong_chung_youm_regulation_estimated",
    // The Feliu joint PD on the estimate of the joint encoder, friction as a torque bias
    // (tests/luenberger_and_torque_bias.rs).
    "feliu_joint_pd_estimated",
    // Stick-slip friction and the joint PID baseline (issue 15; tests/feliu_stick_slip.rs).
    "feliu_nested_loops_stick_slip",
    "feliu_joint_pd_stick_slip",
    "feliu_joint_pid",
    "feliu_joint_pid_stick_slip",
    // The spin-up beam under prescribed hub motion (issue 15; tests/prescribed_motion.rs).
    "spin_up_stiffened_4",
    "spin_up_stiffened_6",
    "spin_up_stiffened_10",
    "spin_up_unstiffened_2",
    "spin_up_unstiffened_4",
    "spin_up_unstiffened_6",
    "spin_up_unstiffened_10",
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

/// `integrator = "imex_friction"` (the joint friction implicit) at the shipped 8 sub-steps
/// gives the RK4 run to within the sub-step convergence tolerance (both are converged; see
/// tests/substep_convergence.rs for why 1 sub-step is not enough for either).
#[test]
fn feliu_with_the_implicit_friction_integrator_matches_rk4() {
    let rk4 = run("feliu_joint_pd");
    let imex = simulate_value(with(
        value("feliu_joint_pd"),
        "/integrator",
        json!("imex_friction"),
    ))
    .expect("runs");
    let largest = rk4
        .q
        .data
        .iter()
        .zip(&imex.q.data)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("feliu_joint_pd: RK4 vs IMEX, 8 sub-steps: max |Δq| = {largest:.3e}");
    assert!(largest > 0.0 && largest < 1e-6, "{largest:e}");
}

#[test]
fn rule_imex_friction_needs_one_frictional_joint_and_a_rated_stiffness() {
    let ds_imex = with(ds(), "/integrator", json!("imex_friction"));
    let two_joints = with(
        ds_imex.clone(),
        "/plant/joint_friction",
        json!([
            {"viscous_nms_per_rad": 0.0, "coulomb_nm": 0.1, "velocity_scale_rad_s": 0.01},
            {"viscous_nms_per_rad": 0.0, "coulomb_nm": 0.1, "velocity_scale_rad_s": 0.01}
        ]),
    );
    let (p, m) = rejects(two_joints);
    assert_eq!(p, "integrator");
    assert!(
        m.contains("2 joints") && m.contains("plant.joint_friction"),
        "{m}"
    );
    // One sub-step with v_s = 1e-5: κ = γ h (M⁻¹)₁₁ F_c / v_s ≈ 100, past the rating of 30.
    let feliu = with(
        value("feliu_joint_pd"),
        "/integrator",
        json!("imex_friction"),
    );
    let stiff = with(
        with(feliu.clone(), "/substeps", json!(1)),
        "/plant/joint_friction/0/velocity_scale_rad_s",
        json!(1e-5),
    );
    let (p, m) = rejects(stiff);
    assert_eq!(p, "integrator");
    assert!(
        m.contains("≤ 30") && m.contains("velocity_scale_rad_s"),
        "{m}"
    );
    // The shipped v_s at one sub-step is inside the rating (κ ≈ 1) and runs.
    assert!(simulate_value(with(
        with(feliu, "/substeps", json!(1)),
        "/duration_s",
        json!(0.1)
    ))
    .is_ok());
}

// ------------------------------------------- Taghirad–Khosravi (seed 004) elastic joints

/// The norms of tests/taghirad_khosravi_composite.rs, on the samples that test records
/// (t_k = k · 1 ms, t_k < 10 s: the runner adds the final sample at 10 s, left out here). The
/// error at a sample is the Euclidean norm over the joints.
#[derive(Debug, Clone, Copy)]
struct Seed004Norms {
    inf: f64,
    two_sampled: f64,
    two_time: f64,
    /// max |e_k| for t_k ≥ 3 s.
    inf_after: f64,
    /// max |u| applied.
    torque_inf: f64,
}

fn seed004_norms(r: &SimResult) -> Seed004Norms {
    let mut n = Seed004Norms {
        inf: 0.0,
        two_sampled: 0.0,
        two_time: 0.0,
        inf_after: 0.0,
        torque_inf: 0.0,
    };
    let mut sum = 0.0;
    for (k, t) in
        r.t.iter()
            .enumerate()
            .take_while(|(_, t)| **t < 10.0 - 1e-9)
    {
        let e = r.error.row(k).iter().map(|x| x * x).sum::<f64>().sqrt();
        sum += e * e;
        n.inf = n.inf.max(e);
        if *t >= 3.0 - 1e-12 {
            n.inf_after = n.inf_after.max(e);
        }
        n.torque_inf = r.u.row(k).iter().fold(n.torque_inf, |m, u| m.max(u.abs()));
    }
    n.two_sampled = sum.sqrt();
    n.two_time = (sum * 1e-3).sqrt();
    n
}

/// The scenario `name` with the other fast-gain reading.
fn other_reading(name: &str) -> Value {
    let v = value(name);
    let flipped = match v.pointer("/controller/fast_gain_reading") {
        Some(Value::String(r)) if r == "real_time" => "stretched_time",
        Some(Value::String(r)) if r == "stretched_time" => "real_time",
        other => panic!("{name}: fast_gain_reading {other:?}"),
    };
    with(v, "/controller/fast_gain_reading", json!(flipped))
}

/// |a − b| ≤ tol · |b|: a figure of docs/paper-notes.md (rounded there) reproduced.
fn reproduces(what: &str, got: f64, noted: f64, tol: f64) {
    assert!(
        (got - noted).abs() <= tol * noted.abs(),
        "{what}: {got} vs {noted} in docs/paper-notes.md"
    );
}

#[test]
fn taghirad_khosravi_rigid_law_alone_error_grows_without_bound() {
    // Seed 004 Fig. 2 / Fig. 5: u₀ alone on the nominal plant, both u₀. The error grows by
    // more than 100× every second until the state passes `metrics.divergence_bound` (1e6 rad
    // by default), where the run stops, flagged diverged with the reason.
    for name in [
        "taghirad_khosravi_rigid_computed_torque",
        "taghirad_khosravi_rigid_pid",
    ] {
        let r = run(name);
        let at = r.diverged_at.unwrap_or(f64::NAN);
        let reason = r.diverged_reason.clone().unwrap_or_default();
        // max |e| over each tenth of a second up to the divergence.
        let tenths = (at * 10.0).floor() as usize;
        let mut per_tenth = vec![0.0f64; tenths];
        for (k, t) in r.t.iter().enumerate() {
            if let Some(slot) = per_tenth.get_mut((*t * 10.0) as usize) {
                *slot = slot.max(r.error.row(k)[0].abs());
            }
        }
        println!("{name}: diverged at {at} s ({reason}), max |e| per 0.1 s {per_tenth:.2?}");
        assert!(r.diverged, "{name}: not flagged");
        assert!(
            reason.contains("divergence_bound"),
            "{name}: diverged for another reason: {reason}"
        );
        assert!((0.5..10.0).contains(&at), "{name}: diverged at {at} s");
        // Unstable, not a slow drift: the error grows over every tenth of a second after the
        // first, by orders of magnitude over the run.
        for w in per_tenth[1..].windows(2) {
            assert!(w[1] > w[0], "{name}: not growing: {per_tenth:.2?}");
        }
        assert!(
            per_tenth[tenths - 1] > 1e2 * per_tenth[1],
            "{name}: {per_tenth:.2?}"
        );
        // The last recorded state is within the bound, the next one is not.
        let last = r.q.row(r.t.len() - 1);
        assert!(last.iter().all(|x| x.abs() <= 1e6), "{name}: {last:?}");
        assert!(r.metrics.settling_time.is_none());
    }
}

#[test]
fn taghirad_khosravi_spong_composite_tracks_the_nominal_plant() {
    // Seed 004 Fig. 3, in the file's reading (real time) and the other one.
    let a = seed004_norms(&run("taghirad_khosravi_spong_nominal"));
    let b =
        seed004_norms(&simulate_value(other_reading("taghirad_khosravi_spong_nominal")).unwrap());
    println!("Spong nominal: dη/dt {a:?}\n  dη/dτ {b:?}");
    assert!(a.inf_after < 0.02 && b.inf_after < 0.02, "{a:?} / {b:?}");
    reproduces("Spong nominal dη/dt, ≥3 s", a.inf_after, 0.0114, 0.01);
    reproduces("Spong nominal dη/dτ, ≥3 s", b.inf_after, 0.0008, 0.07);
}

#[test]
fn taghirad_khosravi_worst_case_8_rad_s_the_ranking_depends_on_the_fast_gain_reading() {
    let n = |name: &str| {
        let r = run(name);
        assert!(!r.diverged, "{name}");
        (seed004_norms(&r), r.metrics)
    };
    // K_vf on dη/dt: the robust law has the LARGER error, contrary to the paper.
    let (spong, spong_m) = n("taghirad_khosravi_spong_worst_case_real_time");
    let (robust, robust_m) = n("taghirad_khosravi_robust_worst_case_real_time");
    println!("worst case, dη/dt: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.two_time > spong.two_time, "{robust:?} vs {spong:?}");
    assert!(robust.inf > spong.inf, "{robust:?} vs {spong:?}");
    assert!(
        robust.inf_after > spong.inf_after,
        "{robust:?} vs {spong:?}"
    );
    assert!(robust_m.error_2norm > spong_m.error_2norm);
    for (what, got, noted) in [
        ("spong ∞", spong.inf, 2.169),
        ("spong 2t", spong.two_time, 2.021),
        ("spong ≥3 s", spong.inf_after, 0.650),
        ("robust ∞", robust.inf, 6.150),
        ("robust 2t", robust.two_time, 6.352),
        ("robust ≥3 s", robust.inf_after, 2.922),
    ] {
        reproduces(what, got, noted, 2e-3);
    }
    // K_vf on dη/dτ: the paper's ranking holds in every norm.
    let (spong, spong_m) = n("taghirad_khosravi_spong_worst_case_stretched_time");
    let (robust, robust_m) = n("taghirad_khosravi_robust_worst_case_stretched_time");
    println!("worst case, dη/dτ: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.two_time < spong.two_time, "{robust:?} vs {spong:?}");
    assert!(
        robust.two_sampled < spong.two_sampled,
        "{robust:?} vs {spong:?}"
    );
    assert!(robust.inf < spong.inf, "{robust:?} vs {spong:?}");
    assert!(
        robust.inf_after < spong.inf_after,
        "{robust:?} vs {spong:?}"
    );
    assert!(robust_m.error_2norm < spong_m.error_2norm);
    assert!(robust_m.max_error < spong_m.max_error);
    for (what, got, noted) in [
        ("spong ∞", spong.inf, 1.479),
        ("spong 2t", spong.two_time, 1.627),
        ("spong ≥3 s", spong.inf_after, 0.676),
        ("robust ∞", robust.inf, 1.277),
        ("robust 2t", robust.two_time, 1.059),
        ("robust ≥3 s", robust.inf_after, 0.446),
    ] {
        reproduces(what, got, noted, 2e-3);
    }
}

#[test]
fn taghirad_khosravi_worst_case_20_rad_s() {
    let n = |name: &str| {
        let r = run(name);
        assert!(!r.diverged, "{name}");
        seed004_norms(&r)
    };
    // dη/dt: neither law tracks, the steady error exceeds the 2 rad amplitude.
    let spong = n("taghirad_khosravi_spong_worst_case_20_rad_s_real_time");
    let robust = n("taghirad_khosravi_robust_worst_case_20_rad_s_real_time");
    println!("20 rad/s worst case, dη/dt: spong {spong:?}\n  robust {robust:?}");
    assert!(robust.inf_after > 2.0 && spong.inf_after > 2.0);
    reproduces("spong ≥3 s", spong.inf_after, 5.59, 2e-3);
    reproduces("robust ≥3 s", robust.inf_after, 6.09, 2e-3);
    // dη/dτ: both bounded, the robust law's steady error in (0.5, 1) rad, Spong's better.
    let spong = n("taghirad_khosravi_spong_worst_case_20_rad_s_stretched_time");
    let robust = n("taghirad_khosravi_robust_worst_case_20_rad_s_stretched_time");
    println!("20 rad/s worst case, dη/dτ: spong {spong:?}\n  robust {robust:?}");
    assert!(
        robust.inf_after > 0.5 && robust.inf_after < 1.0,
        "{robust:?}"
    );
    assert!(robust.two_time > spong.two_time, "{robust:?} vs {spong:?}");
    assert!(
        robust.inf_after > spong.inf_after,
        "{robust:?} vs {spong:?}"
    );
    reproduces("spong ≥3 s", spong.inf_after, 0.518, 2e-3);
    reproduces("robust ≥3 s", robust.inf_after, 0.888, 2e-3);
}

/// Samples at which some motor torque sits on the ±`limit` bound.
fn on_the_limit(r: &SimResult, limit: f64) -> usize {
    (0..r.t.len())
        .filter(|k| r.u.row(*k).iter().any(|u| u.abs() == limit))
        .count()
}

#[test]
fn taghirad_khosravi_two_link_composite_tracks_eq88_under_saturation() {
    let file = run("taghirad_khosravi_two_link_composite");
    let stretched =
        simulate_value(other_reading("taghirad_khosravi_two_link_composite")).expect("runs");
    for (reading, r, noted) in [
        ("dη/dt", &file, (0.0651, 0.00788)),
        ("dη/dτ", &stretched, (0.0689, 0.00752)),
    ] {
        let n = seed004_norms(r);
        let sat = on_the_limit(r, 100.0);
        println!("two-link composite, {reading}: {n:?}, {sat} samples on the limit");
        assert!(!r.diverged);
        assert!(sat > 0, "the limit never acted");
        assert!(r.metrics.peak_torque <= 100.0);
        assert!(n.inf < 0.1 && n.inf_after < 0.01, "{n:?}");
        reproduces("max error", n.inf, noted.0, 5e-3);
        reproduces("max error after 3 s", n.inf_after, noted.1, 5e-3);
    }
    // Without the limit the law asks for more than 100 N m.
    let free = simulate_value(without(
        value("taghirad_khosravi_two_link_composite"),
        "/actuator",
    ))
    .expect("runs");
    println!(
        "two-link composite unlimited: peak |u| {:.1} N m",
        free.metrics.peak_torque
    );
    assert!(free.metrics.peak_torque > 100.0);
    // The reference is eq. 88 as printed, `ExponentialReference::taghirad_khosravi_two_link`, bit for bit.
    let eq88 = ExponentialReference::<f64, 2>::taghirad_khosravi_two_link();
    for (k, t) in file.t.iter().enumerate() {
        assert_eq!(file.reference.row(k), eq88.sample(*t).position().as_slice());
    }
}

#[test]
fn taghirad_khosravi_two_link_rigid_law_alone_fails() {
    // Unlimited: the state goes non-finite, the result stops at the last finite sample.
    let r = run("taghirad_khosravi_two_link_rigid");
    println!(
        "two-link u0 alone: diverged {} at {:?}, max |e| {:.3e} rad",
        r.diverged, r.diverged_at, r.metrics.max_error
    );
    assert!(r.diverged);
    let at = r.diverged_at.expect("a divergence time");
    assert_eq!(Some(&at), r.t.last());
    assert!((1.5..2.5).contains(&at), "{at}");
    assert!(r.q.data.iter().chain(&r.u.data).all(|x| x.is_finite()));
    assert_eq!(r.metrics.settling_time, None);
    // With the composite run's ±100 N m the state stays finite but the links spin away.
    let limited = simulate_value(with(
        value("taghirad_khosravi_two_link_rigid"),
        "/actuator",
        json!({"torque_limit_nm": [100.0, 100.0]}),
    ))
    .expect("runs");
    let n = seed004_norms(&limited);
    let sat = on_the_limit(&limited, 100.0);
    println!(
        "two-link u0 alone, ±100 N m: {n:?}, {sat} of {} samples on the limit",
        limited.t.len()
    );
    assert!(!limited.diverged);
    assert!(n.inf_after > 10.0, "{n:?}");
    assert!(sat > limited.t.len() / 2);
}

#[test]
fn taghirad_khosravi_rest_to_rest_reference_and_explicit_parameters() {
    // The exact curve behind eq. 88: from rest at 0 to π/2, τ = 1 s, 1.2 s.
    let base = with(
        value("taghirad_khosravi_two_link_composite"),
        "/duration_s",
        json!(3.0),
    );
    let exact = with(
        base.clone(),
        "/reference",
        json!({"kind": "exponential_rest_to_rest", "start_position": [0.0, 0.0],
               "end_position": [std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2],
               "time_constant_1_s": 1.0, "time_constant_2_s": 1.2}),
    );
    let r = simulate_value(exact).expect("runs");
    let curve = ExponentialReference::<f64, 2>::rest_to_rest(
        0.0,
        SVector::zeros(),
        SVector::repeat(std::f64::consts::FRAC_PI_2),
        1.0,
        1.2,
    )
    .unwrap();
    for (k, t) in r.t.iter().enumerate() {
        assert_eq!(r.reference.row(k), curve.sample(*t).position().as_slice());
    }
    assert!(r.error.row(0).iter().all(|e| e.abs() < 1e-15));
    println!(
        "two-link composite, exact rest-to-rest reference: max |e_i| {:.4} rad",
        r.metrics.max_error
    );
    assert!(!r.diverged && r.metrics.max_error < 0.1);
    // Explicit parameters equal to the presets reproduce the preset runs bit for bit.
    let preset = simulate_value(base.clone()).expect("runs");
    let link =
        json!({"mass_kg": 1.0, "length_m": 1.0, "com_distance_m": 0.5, "inertia_kg_m2": 1.0});
    let joint = json!({"stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.0});
    let explicit = with(
        base,
        "/plant",
        json!({"kind": "two_link_elastic_joint", "links": [link, link], "joints": [joint, joint], "gravity_m_s2": 9.8}),
    );
    assert!(simulate_value(explicit).expect("runs") == preset);
    let single = with(
        value("taghirad_khosravi_robust_worst_case_stretched_time"),
        "/duration_s",
        json!(1.0),
    );
    let explicit = with(
        with(
            single.clone(),
            "/plant",
            json!({"kind": "single_link_elastic_joint", "mass_kg": 5.0, "com_distance_m": 3.0,
                   "inertia_kg_m2": 2.0, "gravity_m_s2": 9.8, "stiffness_nm_per_rad": 100.0,
                   "motor_inertia_kg_m2": 2.0}),
        ),
        "/controller/model",
        json!({"mass_kg": 2.0, "com_distance_m": 1.0, "inertia_kg_m2": 1.5, "gravity_m_s2": 9.8,
               "stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.5}),
    );
    assert!(simulate_value(explicit).expect("runs") == simulate_value(single).expect("runs"));
}

#[test]
fn taghirad_khosravi_the_controller_model_is_the_nominal_arm() {
    // At t = 0 both arms are at rest at 0, so the sensors agree and the first torque is the
    // law's alone: with `controller.model = nominal` the worst-case run's u(0) is the nominal
    // run's; without it the law takes the worst-case plant's parameters (computed torque on
    // I + J = 4 instead of 3, another manifold) and u(0) differs.
    let short = |name: &str| with(value(name), "/duration_s", json!(1.0));
    let worst = short("taghirad_khosravi_spong_worst_case_real_time");
    let nominal_model = simulate_value(worst.clone()).expect("runs");
    let own_model = simulate_value(without(worst, "/controller/model")).expect("runs");
    let nominal_plant = simulate_value(short("taghirad_khosravi_spong_nominal")).expect("runs");
    println!(
        "Spong u(0): nominal plant {}, worst-case plant with nominal model {}, with its own model {}",
        nominal_plant.u.row(0)[0],
        nominal_model.u.row(0)[0],
        own_model.u.row(0)[0]
    );
    assert_eq!(nominal_model.u.row(0), nominal_plant.u.row(0));
    assert!(own_model.u.row(0)[0] > nominal_model.u.row(0)[0]);
    assert!(nominal_model.q != nominal_plant.q);
    // The plant's own parameters given explicitly as the model reproduce the default.
    let same = with(
        short("taghirad_khosravi_spong_nominal"),
        "/controller/model",
        json!({"kind": "single_link_elastic_joint", "preset": "nominal"}),
    );
    assert!(simulate_value(same).expect("runs") == nominal_plant);
}

#[test]
fn taghirad_khosravi_sensor_channels_take_noise() {
    let base = with(
        value("taghirad_khosravi_robust_worst_case_stretched_time"),
        "/duration_s",
        json!(1.0),
    );
    let noisy = with(
        base.clone(),
        "/sensors",
        json!({"seed": 3, "noise_std": {"link_angle_rad": 1e-4, "motor_rate_rad_s": 1e-3},
               "quantization": {"motor_angle_rad": 1e-5}}),
    );
    let a = simulate_value(noisy.clone()).expect("runs");
    assert!(a == simulate_value(noisy).expect("runs"));
    assert!(a.u != simulate_value(base).expect("runs").u);
}

fn tk() -> Value {
    with(
        value("taghirad_khosravi_robust_worst_case_stretched_time"),
        "/duration_s",
        json!(0.01),
    )
}

fn tk2() -> Value {
    with(
        value("taghirad_khosravi_two_link_composite"),
        "/duration_s",
        json!(0.01),
    )
}

#[test]
fn rule_elastic_joint_kinds_presets_and_plants() {
    let (p, m) = rejects(with(tk(), "/plant/preset", json!("paper")));
    assert_eq!(p, "plant.preset");
    assert!(
        m.contains("`paper`") && m.contains("nominal, worst_case"),
        "{m}"
    );
    let (p, _) = rejects(with(tk2(), "/plant/preset", json!("nominal")));
    assert_eq!(p, "plant.preset");
    let (p, _) = rejects(with(tk(), "/controller/model/preset", json!("best_case")));
    assert_eq!(p, "controller.model.preset");
    let (p, m) = rejects(with(tk(), "/controller/fast_gain_reading", json!("tau")));
    assert_eq!(p, "controller.fast_gain_reading");
    assert!(
        m.contains("real_time") && m.contains("stretched_time"),
        "{m}"
    );
    let (p, _) = rejects(with(
        value("taghirad_khosravi_rigid_pid"),
        "/controller/slow_law",
        json!("lqr"),
    ));
    assert_eq!(p, "controller.slow_law");
    // A seed 004 law on another plant, another law on an elastic-joint plant.
    let (p, m) = rejects(with(
        value("deluca_lanari_ulivi_mixed"),
        "/controller",
        value("taghirad_khosravi_spong_nominal")["controller"].clone(),
    ));
    assert_eq!(p, "controller.kind");
    assert!(
        m.contains("`spong_composite`") && m.contains("`two_segment`"),
        "{m}"
    );
    // With its nominal model the robust law's model is of the wrong kind on a flexible arm.
    let (p, m) = rejects(with(ds(), "/controller", tk()["controller"].clone()));
    assert_eq!(p, "controller.model.kind", "{m}");
    let (p, m) = rejects(with(
        without(ds(), "/controller/model"),
        "/controller",
        without(tk()["controller"].clone(), "/model"),
    ));
    assert_eq!(p, "controller.kind");
    assert!(
        m.contains("`robust_composite`") && m.contains("`flexible_arm`"),
        "{m}"
    );
    let (p, m) = rejects(with(tk(), "/controller", ds()["controller"].clone()));
    assert_eq!(p, "controller.kind");
    assert!(m.contains("single_link_elastic_joint"), "{m}");
    // The controller's model must be an arm of the plant's kind.
    let (p, _) = rejects(with(
        tk(),
        "/controller/model",
        json!({"kind": "two_link_elastic_joint", "preset": "paper"}),
    ));
    assert_eq!(p, "controller.model.kind");
}

#[test]
fn rule_elastic_joint_missing_and_extra_fields() {
    let (p, m) = rejects(without(tk(), "/controller/fast_gain_reading"));
    assert_eq!(p, "controller.fast_gain_reading");
    assert!(m.contains("missing field"), "{m}");
    let (p, _) = rejects(without(tk(), "/controller/ki"));
    assert_eq!(p, "controller.ki");
    let (p, _) = rejects(with(
        value("taghirad_khosravi_spong_nominal"),
        "/controller/ki",
        json!([1.0]),
    ));
    assert_eq!(p, "controller.ki");
    // The rigid law alone: `ki` belongs to the PID only.
    let (p, m) = rejects(with(
        value("taghirad_khosravi_rigid_computed_torque"),
        "/controller/ki",
        json!([1.0]),
    ));
    assert_eq!(p, "controller.ki");
    assert!(m.contains("computed_torque"), "{m}");
    let (p, m) = rejects(without(
        value("taghirad_khosravi_rigid_pid"),
        "/controller/ki",
    ));
    assert_eq!(p, "controller.ki");
    assert!(m.contains("missing"), "{m}");
    let (p, _) = rejects(without(
        value("taghirad_khosravi_rigid_pid"),
        "/controller/slow_law",
    ));
    assert_eq!(p, "controller.slow_law");
    // Without a preset every parameter (but the damping) is required.
    let (p, m) = rejects(with(
        tk(),
        "/plant",
        json!({"kind": "single_link_elastic_joint", "mass_kg": 5.0}),
    ));
    assert_eq!(p, "plant.com_distance_m");
    assert!(m.contains("no preset"), "{m}");
    let (p, _) = rejects(with(
        tk2(),
        "/plant",
        json!({"kind": "two_link_elastic_joint"}),
    ));
    assert_eq!(p, "plant.links");
    let (p, _) = rejects(with(tk(), "/plant/stiffness", json!(100.0)));
    assert_eq!(p, "plant.stiffness");
    let (p, _) = rejects(with(
        tk2(),
        "/plant/joints",
        json!([{"stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.0, "gear_ratio": 1.0},
               {"stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.0}]),
    ));
    assert_eq!(p, "plant.joints[0].gear_ratio");
}

#[test]
fn rule_elastic_joint_non_physical_values_and_lengths() {
    let (p, m) = rejects(with(tk(), "/plant/mass_kg", json!(-1.0)));
    assert_eq!(format!("{p}: {m}"), "plant.mass_kg: must be > 0, got -1");
    let (p, m) = rejects(with(tk(), "/plant/stiffness_nm_per_rad", json!(0.0)));
    assert_eq!(
        format!("{p}: {m}"),
        "plant.stiffness_nm_per_rad: must be > 0, got 0"
    );
    let (p, _) = rejects(with(
        tk(),
        "/controller/model/motor_inertia_kg_m2",
        json!(0.0),
    ));
    assert_eq!(p, "controller.model.motor_inertia_kg_m2");
    let (p, _) = rejects(with(tk(), "/plant/link_damping_nms_per_rad", json!(-0.1)));
    assert_eq!(p, "plant.link_damping_nms_per_rad");
    let bad_link =
        json!({"mass_kg": 1.0, "length_m": 1.0, "com_distance_m": -0.5, "inertia_kg_m2": 1.0});
    let link =
        json!({"mass_kg": 1.0, "length_m": 1.0, "com_distance_m": 0.5, "inertia_kg_m2": 1.0});
    let (p, m) = rejects(with(tk2(), "/plant/links", json!([link, bad_link])));
    assert_eq!(
        format!("{p}: {m}"),
        "plant.links[1].com_distance_m: must be > 0, got -0.5"
    );
    let (p, _) = rejects(with(tk2(), "/plant/links", json!([link])));
    assert_eq!(p, "plant.links");
    let (p, _) = rejects(with(
        tk2(),
        "/controller/model",
        json!({"preset": "paper", "joints": [{"stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.0},
                                             {"stiffness_nm_per_rad": 0.0, "motor_inertia_kg_m2": 1.0}]}),
    ));
    assert_eq!(p, "controller.model.joints[1].stiffness_nm_per_rad");
    let (p, _) = rejects(with(tk2(), "/plant/gravity_m_s2", json!(-9.8)));
    assert_eq!(p, "plant.gravity_m_s2");
    // Gains: the law's own checks, under `controller`, quoting the value given.
    let (p, m) = rejects(with(tk(), "/controller/kv/0", json!(-1.0)));
    assert_eq!(
        format!("{p}: {m}"),
        "controller.kv[0]: must be >= 0, got -1"
    );
    let (p, m) = rejects(with(tk(), "/controller/fast_kv/0", json!(-5.0)));
    assert_eq!(
        format!("{p}: {m}"),
        "controller.fast_kv[0]: must be >= 0, got -5"
    );
    let (p, _) = rejects(with(tk2(), "/controller/fast_kp/1", json!(-1.0)));
    assert_eq!(p, "controller.fast_kp[1]");
    // Vector lengths: one gain per joint, 2·L coordinates, one limit per motor.
    let (p, m) = rejects(with(tk(), "/controller/kp", json!([500.0, 200.0])));
    assert_eq!(
        format!("{p}: {m}"),
        "controller.kp: expected 1 values, got 2 ([500.0, 200.0])"
    );
    let (p, _) = rejects(with(tk2(), "/controller/fast_kv", json!([1.0])));
    assert_eq!(p, "controller.fast_kv");
    let (p, _) = rejects(with(tk2(), "/initial_state/q", json!([0.0, 0.0])));
    assert_eq!(p, "initial_state.q");
    let (p, _) = rejects(with(
        tk2(),
        "/actuator",
        json!({"torque_limit_nm": [100.0]}),
    ));
    assert_eq!(p, "actuator.torque_limit_nm");
    let (p, _) = rejects(with(
        tk2(),
        "/actuator",
        json!({"torque_limit_nm": [100.0, -1.0]}),
    ));
    assert_eq!(p, "actuator.torque_limit_nm[1]");
    let (p, _) = rejects(with(tk(), "/reference/amplitude", json!([2.0, 2.0])));
    assert_eq!(p, "reference.amplitude");
    // The exponential references.
    let (p, _) = rejects(with(tk2(), "/reference/time_constant_1_s", json!(0.0)));
    assert_eq!(p, "reference.time_constant_1_s");
    let (p, _) = rejects(with(tk2(), "/reference/weight_1", json!([7.8539])));
    assert_eq!(p, "reference.weight_1");
    let (p, m) = rejects(with(
        tk2(),
        "/reference",
        json!({"kind": "exponential_rest_to_rest", "start_position": [0.0, 0.0],
               "end_position": [1.0, 1.0], "time_constant_1_s": 1.0, "time_constant_2_s": 1.0}),
    ));
    assert_eq!(p, "reference.time_constant_2_s");
    assert!(m.contains("differ"), "{m}");
    // Sensor channels are the law's.
    let (p, m) = rejects(with(
        tk(),
        "/sensors",
        json!({"noise_std": {"theta_rad": 1e-3}}),
    ));
    assert_eq!(p, "sensors.noise_std.theta_rad");
    assert!(
        m.contains("link_angle_rad") && m.contains("motor_rate_rad_s"),
        "{m}"
    );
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
        "preset = \"de_luca_siciliano\"\nlinks = [\n{ length_m = 0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kg_m2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kg_m2 = 0.1 },\n{ length_m = -0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kg_m2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kg_m2 = 0.1 }]",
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
    // Replace every leaf of four scenarios, in turn, with hostile values: each run either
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
        tk(),
        tk2(),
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
