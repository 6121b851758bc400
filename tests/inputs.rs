//! Open-loop signals and disturbances: the waveforms against their formulas, evaluated at the
//! integrator's stage times (fourth order under RK4 and the IMEX step, where holding them over
//! the period is first order), the disturbance on top of a law, and their scenario errors.

use flexarm::ctrl::signal::Waveform;
use flexarm::{simulate_value, FlexarmError, SimResult};
use serde_json::{json, Value};
use std::f64::consts::PI;

fn run(v: Value) -> SimResult {
    simulate_value(v.clone()).unwrap_or_else(|e| panic!("{e}: {v}"))
}

fn error_path(v: Value) -> String {
    match simulate_value(v) {
        Err(FlexarmError::Scenario(e)) => e.path,
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

fn open_loop(signal: Value, rate: f64, substeps: usize, integrator: &str) -> Value {
    json!({
        "plant": {"kind": "single_link_elastic_joint", "preset": "nominal"},
        "controller": {"kind": "open_loop", "signals": [signal]},
        "control_rate_hz": rate, "substeps": substeps, "integrator": integrator,
        "duration_s": 2.0,
    })
}

#[test]
fn waveforms_follow_their_formulas() {
    let step = Waveform::step(0.5, -1.0, 2.0).unwrap();
    assert_eq!(
        (step.at(0.4999), step.at(0.5), step.at(3.0)),
        (-1.0, 2.0, 2.0)
    );
    // Linear chirp 1 -> 5 Hz over 2 s: phase 2π (f0 τ + (f1 − f0) τ²/(2T)).
    let lin = Waveform::chirp(1.5, 1.0, 5.0, 0.25, 2.0, 0.1, false).unwrap();
    for tau in [0.0, 0.3, 1.1, 1.9] {
        let phase = 2.0 * PI * (tau + 4.0 * tau * tau / 4.0);
        let want = 0.1 + 1.5 * phase.sin();
        assert!(
            (lin.at(0.25 + tau) - want).abs() < 1e-12,
            "linear chirp at τ = {tau}"
        );
    }
    assert_eq!(lin.at(0.2), 0.1);
    assert_eq!(lin.at(2.3), 0.1);
    // Logarithmic chirp: the instantaneous frequency dφ/dt/2π is f0 (f1/f0)^(τ/T).
    let log = Waveform::chirp(1.0, 2.0, 32.0, 0.0, 4.0, 0.0, true).unwrap();
    let phase =
        |tau: f64| 2.0 * PI * 2.0 * 4.0 * ((16f64.ln() * tau / 4.0).exp() - 1.0) / 16f64.ln();
    for tau in [0.5, 2.0, 3.5] {
        let h = 1e-6;
        let f = (phase(tau + h) - phase(tau - h)) / (2.0 * h) / (2.0 * PI);
        assert!(
            (f / (2.0 * 16f64.powf(tau / 4.0)) - 1.0).abs() < 1e-6,
            "log chirp f at {tau}"
        );
        assert!((log.at(tau) - phase(tau).sin()).abs() < 1e-12);
    }
    let multi = Waveform::multisine(&[(1.0, 1.0, 0.0), (0.5, 3.0, 0.25)], -0.2).unwrap();
    let t = 0.37;
    let want = -0.2 + (2.0 * PI * t).sin() + 0.5 * (6.0 * PI * t + 0.25).sin();
    assert!((multi.at(t) - want).abs() < 1e-12);
}

#[test]
fn invalid_waveforms_are_rejected_naming_the_field() {
    assert_eq!(
        Waveform::<f64>::chirp(1.0, 0.0, 5.0, 0.0, 1.0, 0.0, false)
            .unwrap_err()
            .field,
        "start_frequency_hz"
    );
    assert_eq!(
        Waveform::<f64>::chirp(1.0, 2.0, 2.0, 0.0, 1.0, 0.0, true)
            .unwrap_err()
            .field,
        "end_frequency_hz"
    );
    assert_eq!(
        Waveform::<f64>::sinusoid(1.0, -1.0, 0.0, 0.0)
            .unwrap_err()
            .field,
        "angular_frequency_rad_s"
    );
    let e = Waveform::<f64>::multisine(&[(1.0, 1.0, 0.0), (1.0, f64::NAN, 0.0)], 0.0).unwrap_err();
    assert_eq!((e.field, e.index), ("frequencies_hz", Some(1)));
}

/// Max |q| difference between two runs over their common samples.
fn gap(a: &SimResult, b: &SimResult) -> f64 {
    a.q.data
        .iter()
        .zip(&b.q.data)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_signal_is_evaluated_at_the_stage_times_fourth_order() {
    let chirp = json!({"kind": "chirp", "amplitude": 3.0, "start_frequency_hz": 0.5,
                       "end_frequency_hz": 4.0, "duration_s": 2.0});
    let reference = run(open_loop(chirp.clone(), 1000.0, 64, "rk4"));
    let at = |rate: f64| gap(&run(open_loop(chirp.clone(), rate, 1, "rk4")), &reference);
    // The same sample times: 1 kHz with 64 sub-steps is the reference; 250 Hz vs 125 Hz at one
    // sub-step compare on their own sample grids (every 8th / 4th of the reference's).
    let coarse = |rate: f64| {
        let r = run(open_loop(chirp.clone(), rate, 1, "rk4"));
        let stride = (1000.0 / rate) as usize;
        r.q.data
            .chunks(2)
            .zip(reference.q.data.chunks(2).step_by(stride))
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .fold(0.0, f64::max)
    };
    let (e250, e125) = (coarse(250.0), coarse(125.0));
    let ratio = e125 / e250;
    println!(
        "chirp open loop: 1 kHz {:.3e}, 250 Hz {e250:.3e}, 125 Hz {e125:.3e}, ratio {ratio:.1}",
        at(1000.0)
    );
    assert!((12.0..24.0).contains(&ratio), "not fourth order: {ratio}");
}

#[test]
fn the_imex_step_evaluates_the_signal_at_its_nodes() {
    // The Feliu arm with its joint friction, driven open loop: the IMEX step (friction
    // implicit) against a converged RK4 run; wrong stage times would make it first order.
    let scenario = |substeps: usize, integrator: &str| {
        json!({
            "plant": {"kind": "flexible_arm", "preset": "feliu_light_arm",
                      "joint_friction": [{"coulomb_nm": 0.05, "velocity_scale_rad_s": 0.05}]},
            "controller": {"kind": "open_loop", "signals": [
                {"kind": "sinusoid", "amplitude": 0.3, "angular_frequency_rad_s": 9.0}]},
            "control_rate_hz": 1000.0, "substeps": substeps, "integrator": integrator,
            "duration_s": 1.0,
        })
    };
    let reference = run(scenario(256, "rk4"));
    let e2 = gap(&run(scenario(2, "imex_friction")), &reference);
    let e4 = gap(&run(scenario(4, "imex_friction")), &reference);
    println!(
        "IMEX open loop: 2 sub-steps {e2:.3e}, 4 sub-steps {e4:.3e}, ratio {:.1}",
        e2 / e4
    );
    assert!(
        e2 / e4 > 10.0,
        "IMEX with a signal not fourth order: {e2:.3e} / {e4:.3e}"
    );
}

#[test]
fn a_disturbance_adds_to_the_law_and_zero_changes_nothing() {
    let base: Value = flexarm::shipped::scenario("taghirad_khosravi_spong_nominal")
        .unwrap()
        .to_value();
    let plain = run(base.clone());
    let mut zero = base.clone();
    zero["disturbance"] = json!({"signals": [{"kind": "constant", "value": 0.0}]});
    let zero = run(zero);
    assert_eq!(
        plain.q.data, zero.q.data,
        "a zero disturbance moved the run"
    );
    let mut pushed = base;
    pushed["disturbance"] = json!({"signals": [{"kind": "step", "time_s": 5.0, "after": 20.0}]});
    let pushed = run(pushed);
    let k5 = pushed.t.iter().position(|t| *t >= 5.0).unwrap();
    // Identical before the step; the recorded torque is the law's plus the 20 N m after it.
    assert_eq!(plain.q.data[..2 * k5], pushed.q.data[..2 * k5]);
    assert!(gap(&plain, &pushed) > 1e-3);
    let input = &pushed.terms["time_input"];
    assert_eq!(input.row(k5 - 1), &[0.0]);
    assert_eq!(input.row(k5), &[20.0]);
    let law = &pushed.terms["unsaturated"];
    assert_eq!(pushed.u.row(k5)[0], law.row(k5)[0] + 20.0);
}

#[test]
fn a_table_interpolates_and_a_csv_file_gives_the_same_run() {
    let table = json!({"kind": "table", "times_s": [0.0, 1.0, 2.0], "values": [0.0, 2.0, -1.0]});
    let r = run(open_loop(table, 1000.0, 1, "rk4"));
    let at = |t: f64| {
        r.u.row(r.t.iter().position(|x| (x - t).abs() < 1e-9).unwrap())[0]
    };
    assert!((at(0.25) - 0.5).abs() < 1e-12 && (at(1.5) - 0.5).abs() < 1e-12);
    assert_eq!(at(2.0), -1.0);
    let dir = std::env::temp_dir().join(format!("flexarm-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("torque.csv");
    std::fs::write(&file, "time_s,torque_nm\n0,0\n1,2\n2,-1\n").unwrap();
    let csv = run(open_loop(
        json!({"kind": "table", "file": file.to_str().unwrap()}),
        1000.0,
        1,
        "rk4",
    ));
    assert_eq!(csv.q.data, r.q.data);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_plant_runs_open_loop() {
    for (plant, n) in [
        (
            json!({"kind": "flexible_arm", "preset": "de_luca_siciliano"}),
            2,
        ),
        (
            json!({"kind": "flexible_arm", "preset": "feliu_light_arm"}),
            1,
        ),
        (
            json!({"kind": "two_segment", "preset": "de_luca_lanari_ulivi"}),
            1,
        ),
        (
            json!({"kind": "single_link_elastic_joint", "preset": "nominal"}),
            1,
        ),
        (
            json!({"kind": "two_link_elastic_joint", "preset": "paper"}),
            2,
        ),
    ] {
        let signals: Vec<Value> = (0..n)
            .map(|_| json!({"kind": "constant", "value": 0.0}))
            .collect();
        let free = run(json!({
            "plant": plant, "controller": {"kind": "open_loop", "signals": signals},
            "control_rate_hz": 1000.0, "duration_s": 0.5,
        }));
        assert!(!free.diverged, "{plant}");
        assert_eq!(free.t.len(), 501);
        // Free response from rest at the plant's zero state: under gravity the arm falls or
        // hangs still; either way the energy does not grow (no input, no numerical gain).
        let e0 = free.energy[0];
        let e_max = free.energy.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            e_max <= e0 + 1e-9 * e0.abs().max(1.0),
            "{plant}: {e0} -> {e_max}"
        );
    }
}

#[test]
fn signal_errors_name_their_path() {
    let one = |s: Value| open_loop(s, 1000.0, 1, "rk4");
    let mut two = one(json!({"kind": "constant", "value": 1.0}));
    two["controller"]["signals"] =
        json!([{"kind": "constant", "value": 1.0}, {"kind": "constant", "value": 1.0}]);
    assert_eq!(error_path(two), "controller.signals");
    assert_eq!(
        error_path(one(
            json!({"kind": "chirp", "amplitude": 1.0, "start_frequency_hz": -1.0,
                              "end_frequency_hz": 2.0, "duration_s": 1.0})
        )),
        "controller.signals[0].start_frequency_hz"
    );
    assert_eq!(
        error_path(one(
            json!({"kind": "table", "times_s": [0.0, 2.0, 1.0], "values": [0.0, 1.0, 2.0]})
        )),
        "controller.signals[0].times_s[2]"
    );
    assert_eq!(
        error_path(one(
            json!({"kind": "table", "file": "/nonexistent/flexarm.csv"})
        )),
        "controller.signals[0].file"
    );
    let mut d = flexarm::shipped::scenario("deluca_siciliano_eq8")
        .unwrap()
        .to_value();
    d["disturbance"] = json!({"signals": [{"kind": "constant", "value": 1.0}]});
    assert_eq!(error_path(d), "disturbance.signals");
}
