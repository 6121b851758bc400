//! `controller.kind = "prescribed"` (issue 15 item 4) and the shipped spin-up scenarios
//! (item 5): the scenario run is the spin-up harness of `tests/spin_up_beam.rs` (the model
//! driven directly) sample for sample, the joints follow the reference, the recorded `u` is
//! the torque that realises the motion (it drives the free arm along it), the unstiffened runs
//! above the first cantilever frequency diverge at the closed-form rate and are flagged, and
//! every rejected input names its field.

#[path = "support/spin_up.rs"]
mod spin_up;

use flex_dyn::models::flexible_link::Stiffening;
use flexarm::ctrl::trajectory::{SpinUp, Trajectory};
use flexarm::dyn_core::nalgebra::SVector;
use flexarm::{shipped, simulate, simulate_value, FlexarmError, SimResult};
use serde_json::{json, Value};

/// ω₁ = 1.8751² √(EI/ρAℓ⁴) of the spin-up beam (rad/s).
fn first_cantilever_frequency() -> f64 {
    1.875104068711961_f64.powi(2)
        * (spin_up::RIGIDITY_NM2 / (spin_up::DENSITY_KG_M * spin_up::LENGTH_M.powi(4))).sqrt()
}

fn run(name: &str) -> SimResult {
    simulate(&shipped::scenario(name).expect("shipped")).expect("runs")
}

fn value(name: &str) -> Value {
    serde_json::to_value(shipped::scenario(name).expect("shipped")).expect("serializes")
}

fn peak(r: &SimResult, t0: f64, t1: f64) -> f64 {
    r.t.iter()
        .zip(&r.tip.data)
        .filter(|(t, _)| **t >= t0 - 1e-9 && **t <= t1 + 1e-9)
        .map(|(_, w)| w.abs())
        .fold(0.0, f64::max)
}

fn period_of(name: &str) -> f64 {
    1.0 / shipped::scenario(name).expect("shipped").control_rate_hz
}

/// The shipped stiffened run is the harness's run of the model (same plant, same stage-time
/// acceleration input, same torque evaluation): equal to round-off, sample for sample.
#[test]
fn the_scenario_is_the_direct_run_of_the_model() {
    for (name, rate) in [("spin_up_stiffened_6", 6.0), ("spin_up_unstiffened_2", 2.0)] {
        let r = run(name);
        let st = if name.contains("unstiffened") {
            Stiffening::None
        } else {
            Stiffening::Centrifugal
        };
        let direct = spin_up::run::<5, 6>(st, rate, period_of(name), 30.0);
        assert_eq!(r.t.len(), direct.time_s.len(), "{name}");
        assert_eq!(r.coordinate_names[0], "theta1");
        assert_eq!(r.coordinate_names.len(), 6, "{name}: 5 modes per link");
        let (mut dw, mut du, mut dq) = (0.0_f64, 0.0_f64, 0.0_f64);
        for k in 0..r.t.len() {
            dw = dw.max((r.tip.row(k)[0] - direct.tip_deflection_m[k]).abs());
            du = du.max((r.u.row(k)[0] - direct.torque_nm[k]).abs());
            dq = dq.max((r.q.row(k)[0] - direct.hub_rad[k]).abs());
            // The output's reference is the undeformed beam.
            assert_eq!(r.reference.row(k)[0], 0.0);
        }
        assert!(dw <= 1e-12, "{name}: tip deflection differs by {dw:e} m");
        assert!(du <= 1e-9, "{name}: torque differs by {du:e} N m");
        assert!(dq <= 1e-12, "{name}: hub angle differs by {dq:e} rad");
        assert!(!r.diverged, "{name}");
        assert_eq!(r.metrics.max_error, peak(&r, 0.0, 30.0));
    }
}

#[test]
fn the_hub_follows_the_spin_up_and_the_accelerations_are_recorded() {
    let r = run("spin_up_stiffened_10");
    let profile = SpinUp::<f64, 1>::new(SVector::repeat(10.0), SVector::repeat(15.0)).unwrap();
    let accel = &r.terms["time_input"];
    let mut worst = 0.0_f64;
    for k in 0..r.t.len() {
        let s = profile.sample(r.t[k]);
        worst = worst.max((r.q.row(k)[0] - s.position()[0]).abs());
        worst = worst.max((r.qd.row(k)[0] - s.velocity()[0]).abs());
        assert_eq!(accel.row(k)[0], s.acceleration()[0]);
    }
    assert!(worst < 1e-9, "hub off its profile by {worst:e}");
    // Constant spin after T: θ = Ωs (t − T/2).
    let end =
        *r.q.data
            .chunks(r.q.columns)
            .last()
            .unwrap()
            .first()
            .unwrap();
    assert!((end - 10.0 * (30.0 - 7.5)).abs() < 1e-9);
}

/// The stiffened peaks: bounded by the quasi-static deflection of the non-rotating cantilever
/// under the spin-up's peak inertial load ρA x θ̈_max, θ̈_max = 2Ωs/T (w = 11 q₀ ℓ⁴ / 120 EI
/// for the linearly growing load of tip value q₀ = ρA ℓ θ̈_max); stiffening only adds
/// stiffness, and the ramp is slow against the first period (15 s vs 1.65 s), so the dynamic
/// overshoot is small. And bounded after the ramp: the last 5 s peak no higher than the first
/// 5 s of constant spin.
#[test]
fn stiffened_peaks_stay_below_the_quasi_static_deflection_and_do_not_grow() {
    for (name, rate) in [
        ("spin_up_stiffened_4", 4.0),
        ("spin_up_stiffened_6", 6.0),
        ("spin_up_stiffened_10", 10.0),
    ] {
        let r = run(name);
        assert!(!r.diverged, "{name}");
        let quasi_static = 11.0
            * spin_up::DENSITY_KG_M
            * spin_up::LENGTH_M.powi(5)
            * (2.0 * rate / spin_up::RAMP_S)
            / (120.0 * spin_up::RIGIDITY_NM2);
        let p = peak(&r, 0.0, 30.0);
        println!("{name}: peak {p:.5} m, quasi-static {quasi_static:.5} m");
        assert!(p < quasi_static, "{name}: {p} m vs {quasi_static} m");
        assert!(
            peak(&r, 25.0, 30.0) <= 1.01 * peak(&r, 15.0, 20.0),
            "{name}"
        );
    }
}

/// Without stiffening, above ω₁ the first mode's rotating-frame stiffness K − Ω² M is
/// negative: after the ramp the deflection grows as e^{λt}, λ = √(Ωs² − ω₁²) (the clamped
/// modes are the cantilever's, M_ff diagonal), until the run leaves the divergence bound and
/// is flagged, keeping what it computed. Below ω₁ (Ωs = 2) it stays bounded.
#[test]
fn unstiffened_runs_diverge_at_the_closed_form_rate_above_the_first_frequency() {
    let w1 = first_cantilever_frequency();
    for (name, rate) in [
        ("spin_up_unstiffened_4", 4.0),
        ("spin_up_unstiffened_6", 6.0),
        ("spin_up_unstiffened_10", 10.0),
    ] {
        let r = run(name);
        assert!(r.diverged, "{name}: not flagged");
        let at = r.diverged_at.expect("diverged_at");
        assert_eq!(Some(at), r.t.last().copied());
        assert!(r
            .diverged_reason
            .as_deref()
            .unwrap()
            .contains("divergence_bound"));
        assert!(r.tip.data.iter().all(|x| x.is_finite()));
        // The growth over the last recorded second against the closed form.
        let lambda = (rate * rate - w1 * w1).sqrt();
        let growth = (peak(&r, at - 1.0, at) / peak(&r, at - 2.0, at - 1.0)).ln();
        println!("{name}: diverged at {at} s, growth {growth:.4} vs λ = {lambda:.4} 1/s");
        if at - 2.0 > spin_up::RAMP_S {
            assert!(
                (growth - lambda).abs() < 0.02 * lambda,
                "{name}: growth {growth} 1/s vs λ = {lambda} 1/s"
            );
        } else {
            // Stopped during the ramp while θ̇ still rises: quasi-steadily the growth rate is
            // λ(t) = √(θ̇(t)² − ω₁²), so over the last second it lies between λ at its start
            // and at its end.
            let lambda_at = |t: f64| {
                let w = profile_rate(rate, t);
                (w * w - w1 * w1).max(0.0).sqrt()
            };
            let (low, high) = (lambda_at(at - 1.0), lambda_at(at));
            assert!(
                low < growth && growth < high,
                "{name}: growth {growth} 1/s outside [{low}, {high}]"
            );
        }
    }
    let r = run("spin_up_unstiffened_2");
    assert!(!r.diverged);
    assert!(peak(&r, 25.0, 30.0) <= 1.01 * peak(&r, 15.0, 20.0));
}

fn profile_rate(rate: f64, t: f64) -> f64 {
    let p = SpinUp::<f64, 1>::new(SVector::repeat(rate), SVector::repeat(spin_up::RAMP_S)).unwrap();
    p.sample(t).velocity()[0]
}

/// Above ω₁ stiffening is the whole story: the unstiffened peak before the run is stopped is
/// more than a thousand times the stiffened one (the validation row of the same name).
#[test]
fn stiffening_bounds_what_the_unstiffened_model_lets_grow() {
    for rate in [4, 6, 10] {
        let stiff = run(&format!("spin_up_stiffened_{rate}"));
        let none = run(&format!("spin_up_unstiffened_{rate}"));
        let ratio = none.metrics.max_error / stiff.metrics.max_error;
        assert!(ratio > 1e3, "Ωs = {rate}: ratio {ratio}");
    }
}

/// A quintic on the one-link Feliu arm (2 modes) and on the two-link arm: the joints follow
/// it; the recorded torque, replayed as an open-loop table on the free arm, moves it along
/// the same path (to the replay's interpolation error).
#[test]
fn other_references_drive_the_joints() {
    let feliu = json!({
        "duration_s": 2.0, "control_rate_hz": 1000.0,
        "plant": { "kind": "flexible_arm", "preset": "feliu_light_arm" },
        "controller": { "kind": "prescribed" },
        "reference": { "kind": "quintic", "start_time_s": 0.0, "end_time_s": 1.0,
                       "start_position": [0.0], "end_position": [0.5] },
    });
    let r = simulate_value(feliu.clone()).expect("runs");
    let last = r.t.len() - 1;
    assert!((r.q.row(last)[0] - 0.5).abs() < 1e-12);
    assert_eq!(r.coordinate_names, ["theta1", "delta11", "delta12"]);
    assert!(r.metrics.max_error > 1e-3, "the move bends the link");
    // Replay the torque on the free arm.
    let times: Vec<f64> = r.t.clone();
    let torque: Vec<f64> = r.u.data.clone();
    let mut open = feliu.clone();
    open["controller"] = json!({ "kind": "open_loop",
        "signals": [{ "kind": "table", "times_s": times, "values": torque }] });
    open.as_object_mut().unwrap().remove("reference");
    let free = simulate_value(open).expect("runs");
    let dq = (0..r.t.len())
        .map(|k| (free.q.row(k)[0] - r.q.row(k)[0]).abs())
        .fold(0.0, f64::max);
    assert!(dq < 1e-4, "replayed hub off by {dq:e} rad");

    let two = json!({
        "duration_s": 1.0, "control_rate_hz": 1000.0,
        "plant": { "kind": "flexible_arm", "preset": "de_luca_siciliano", "gravity_m_s2": 0.0 },
        "controller": { "kind": "prescribed" },
        "reference": { "kind": "sinusoid", "amplitude": [0.2, -0.1],
                       "angular_frequency_rad_s": [3.0, 5.0], "offset": [0.0, 0.0] },
    });
    let r = simulate_value(two).expect("runs");
    assert_eq!(r.tip.columns, 2);
    assert_eq!(r.u.columns, 2);
    for k in (0..r.t.len()).step_by(97) {
        let t = r.t[k];
        assert!((r.q.row(k)[0] - 0.2 * (3.0 * t).sin()).abs() < 1e-9);
        assert!((r.q.row(k)[1] + 0.1 * (5.0 * t).sin()).abs() < 1e-9);
    }
}

fn error_of(s: Value) -> (String, String) {
    match simulate_value(s) {
        Err(FlexarmError::Scenario(e)) => (e.path, e.message),
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

#[test]
fn bad_inputs_name_their_field() {
    let base = value("spin_up_stiffened_4");
    let with = |edit: &dyn Fn(&mut Value)| {
        let mut s = base.clone();
        edit(&mut s);
        s
    };
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "initial_state.q[0]",
            Box::new(|s| s["initial_state"] = json!({ "q": [0.1, 0.0, 0.0, 0.0, 0.0, 0.0] })),
        ),
        (
            "initial_state.qd[0]",
            Box::new(|s| s["initial_state"] = json!({ "qd": [1.0, 0.0, 0.0, 0.0, 0.0, 0.0] })),
        ),
        (
            "reference.omega_rad_s[0]",
            Box::new(|s| s["reference"]["omega_rad_s"] = json!([f64::INFINITY])),
        ),
        (
            "reference.ramp_s",
            Box::new(|s| s["reference"]["ramp_s"] = json!(-1.0)),
        ),
        (
            "reference.omega_rad_s",
            Box::new(|s| s["reference"]["omega_rad_s"] = json!([1.0, 2.0])),
        ),
        (
            "actuator",
            Box::new(|s| s["actuator"] = json!({ "torque_limit_nm": [1.0] })),
        ),
        (
            "disturbance",
            Box::new(|s| {
                s["disturbance"] = json!({ "signals": [{ "kind": "constant", "value": 1.0 }] })
            }),
        ),
        (
            "plant.joint_friction[0].model",
            Box::new(|s| {
                s["plant"]["joint_friction"] = json!([{ "model": "stick_slip", "coulomb_nm": 0.1 }])
            }),
        ),
        (
            "plant.modes_per_link",
            Box::new(|s| s["plant"]["modes_per_link"] = json!(7)),
        ),
        (
            "reference.kind",
            Box::new(|s| {
                s["reference"] = json!({ "kind": "line", "start_time_s": 0.0, "end_time_s": 1.0,
                                         "end_point_m": [1.0] })
            }),
        ),
        (
            "reference",
            Box::new(|s| {
                s.as_object_mut().unwrap().remove("reference");
            }),
        ),
        (
            "controller.gain",
            Box::new(|s| s["controller"]["gain"] = json!(1.0)),
        ),
    ];
    for (path, edit) in cases {
        let (got, message) = error_of(with(&*edit));
        assert_eq!(got, path, "{message}");
    }
    // On another plant family, "prescribed" is not offered.
    let mut s = value("deluca_lanari_ulivi_direct");
    s["controller"] = json!({ "kind": "prescribed" });
    assert_eq!(error_of(s).0, "controller.kind");
}
