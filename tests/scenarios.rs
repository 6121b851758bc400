//! The scenario runner end to end: every shipped scenario in `scenarios/` parses and runs and
//! reproduces the figures of the closed-loop tests in `tests/`; every validation rule rejects
//! its bad input naming the field; runs are deterministic; JSON and TOML agree.

use flexarm::{simulate, simulate_json, simulate_toml, FlexarmError, Scenario, SimResult};
use std::path::Path;

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn scenario_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run(name: &str) -> SimResult {
    simulate_toml(&scenario_text(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Largest |column `col` of `table`| over the samples with t in [t0, t1].
fn max_abs_col(r: &SimResult, table: &flexarm::Table, col: usize, t0: f64, t1: f64) -> f64 {
    r.t.iter()
        .enumerate()
        .filter(|(_, t)| **t >= t0 - 1e-9 && **t <= t1 + 1e-9)
        .map(|(k, _)| table.row(k)[col].abs())
        .fold(0.0, f64::max)
}

#[test]
fn deluca_siciliano_eq8_regulates_within_half_a_degree_from_2_s() {
    let r = run("deluca_siciliano_eq8");
    assert!(!r.diverged);
    assert_eq!(r.t.len(), 6001);
    let j = max_abs_col(&r, &r.error, 0, 2.0, 6.0).max(max_abs_col(&r, &r.error, 1, 2.0, 6.0));
    println!("eq. 8 scenario: max joint error from 2 s {:.4}°", j * DEG);
    assert!(j < 0.5 / DEG, "joint error from 2 s: {}°", j * DEG);
}

#[test]
fn deluca_lanari_ulivi_indirect_quintic_tracks_within_the_paper_band() {
    let r = run("deluca_lanari_ulivi_indirect_quintic");
    assert!(!r.diverged);
    let e = max_abs_col(&r, &r.error, 0, 0.0, 1.0) * DEG;
    let d = max_abs_col(&r, &r.q, 1, 0.0, 1.5) * DEG;
    println!("indirect quintic scenario: max |e| {e:.4}°, max |δ| {d:.3}°");
    assert!((0.05..=0.3).contains(&e), "{e}°");
    assert!((1.5..=3.0).contains(&d), "{d}°");
}

#[test]
fn same_scenario_twice_is_identical_and_json_equals_toml() {
    let text = scenario_text("deluca_lanari_ulivi_indirect_quintic");
    let a = simulate_toml(&text).expect("runs");
    let b = simulate_toml(&text).expect("runs");
    assert!(a == b);
    let s = Scenario::from_toml_str(&text).expect("parses");
    let json = serde_json::to_string(&s.to_value()).expect("serializes");
    let c = simulate_json(&json).expect("runs from JSON");
    assert!(a == c);
    assert!(simulate(&s).expect("runs") == a);
}

fn scenario_error(text: &str) -> (String, String) {
    match simulate_toml(text) {
        Err(FlexarmError::Scenario(e)) => (e.path, e.message),
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

#[test]
fn non_physical_link_length_names_the_link() {
    let text = scenario_text("deluca_siciliano_eq8").replace(
        "preset = \"de_luca_siciliano\"",
        "preset = \"de_luca_siciliano\"\nlinks = [\n{ length_m = 0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kgm2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kgm2 = 0.1 },\n{ length_m = -0.5, density_kg_m = 1.0, mass_kg = 0.5, com_m = 0.25, inertia_kgm2 = 0.0083, flexural_rigidity_nm2 = 10.0, hub_mass_kg = 1.0, hub_inertia_kgm2 = 0.1 }]",
    );
    let (path, msg) = scenario_error(&text);
    assert_eq!(
        format!("{path}: {msg}"),
        "plant.links[1].length_m: must be > 0, got -0.5"
    );
}
