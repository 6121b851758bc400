//! The readings of `estimator.sensors` that are not linear in the state: the tip accelerometer
//! (`kind = "accelerometer"`) and the tip camera (`kind = "camera"`), issue 14 item 1.
//!
//! - Encoders and a tip accelerometer, no strain gauge, estimate the deflections of the
//!   De Luca–Siciliano eq. 8 run within the bound the gauge run meets (δ error < 1e-3 m from
//!   0.5 s) and the law meets the full-state acceptance on that estimate.
//! - The accelerometer's reading at sample k is the plant's specific force under the torque
//!   sent at sample k (docs/estimation.md: the readings are taken after the command goes out).
//! - A sensor set that leaves the second joint's angle unobservable (named) becomes
//!   observable with a camera; an accelerometer does not observe it (on the horizontal arm it
//!   reads no joint angle to first order).
//! - Bad axes, an unknown kind, an accelerometer beside a disturbance: errors naming the field.

#[path = "common/shipped.rs"]
mod shipped;

use flex_ctrl::laws::deluca_siciliano::DeLucaSiciliano;
use flex_dyn::friction::WithFriction;
use flex_dyn::models::flexible_link::TwoLinkFlexibleArm;
use flex_dyn::nalgebra::SVector;
use flex_dyn::sensors::{AccelerometerAxis, Channel};
use flex_dyn::Plant;
use flexarm::{Scenario, SimResult};
use serde_json::{json, Value};

const EQ8: &str = "deluca_siciliano_eq8_estimated";
const CCY: &str = "cheong_chung_youm_regulation_estimated";

/// σ of the accelerometer's noise (m/s²): a MEMS accelerometer of the ADXL355 class, noise
/// density 25 µg/√Hz, read at 1 kHz (Nyquist band 500 Hz): 25e-6 · 9.81 · √500 ≈ 5.5e-3;
/// rounded up to 0.01 m/s² (1 mg).
const ACCEL_STD: f64 = 0.01;

fn encoders() -> Vec<Value> {
    (0..2)
        .map(|j| json!({ "kind": "encoder", "joint": j, "counts_per_rev": 65536 }))
        .collect()
}

fn accelerometers(std: f64) -> Vec<Value> {
    ["tangential", "normal"]
        .iter()
        .map(|a| json!({ "kind": "accelerometer", "axis": a, "noise_std": std }))
        .collect()
}

/// The shipped scenario `name` with `sensors` and the edit `more`, parsed.
fn scenario(
    name: &str,
    sensors: Vec<Value>,
    more: impl Fn(&mut Value),
) -> Result<Scenario, String> {
    let mut v = shipped::scenario(name).to_value();
    v["estimator"]["sensors"] = Value::Array(sensors);
    more(&mut v);
    Scenario::from_value(v).map_err(|e| e.to_string())
}

fn simulate(s: &Scenario) -> Result<SimResult, String> {
    flexarm::simulate(s).map_err(|e| e.to_string())
}

/// max over the samples from `t0` and the modal coordinates of |estimate − true|.
fn delta_error_from(r: &SimResult, t0: f64) -> f64 {
    shipped::window(r, t0, f64::INFINITY)
        .flat_map(|i| (2..6).map(move |j| r.estimate_error_q.row(i)[j].abs()))
        .fold(0.0, f64::max)
}

#[test]
fn encoders_and_a_tip_accelerometer_estimate_the_deflections_of_eq_8() {
    let mut with = encoders();
    with.extend(accelerometers(ACCEL_STD));
    let s = scenario(EQ8, with, |_| {}).unwrap();
    let r = simulate(&s).unwrap();
    assert!(!r.diverged);
    // The same sensors less the accelerometer: the modes only through the joints' coupling.
    let without = simulate(&scenario(EQ8, encoders(), |_| {}).unwrap()).unwrap();
    let p = shipped::parts(&shipped::scenario("deluca_siciliano_eq8"));
    let q_des = *p.law::<DeLucaSiciliano<f64, 2, 2, 6>>().q_des();
    let joint = shipped::window(&r, 2.0, f64::INFINITY)
        .map(|i| {
            (0..2)
                .map(|j| (r.q.row(i)[j] - q_des[j]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    let modal = shipped::window(&r, 4.0, f64::INFINITY)
        .flat_map(|i| {
            (2..6)
                .map(|j| (r.q.row(i)[j] - q_des[j]).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    let (err, err_without) = (delta_error_from(&r, 0.5), delta_error_from(&without, 0.5));
    let (late, late_without) = (delta_error_from(&r, 2.0), delta_error_from(&without, 2.0));
    println!(
        "eq. 8, 2 encoders + tip accelerometer (σ = {ACCEL_STD} m/s²): δ estimation error from \
         0.5 s {err:.3e} m, from 2 s {late:.3e} m; encoders alone {err_without:.3e} m, \
         {late_without:.3e} m; from 2 s max |θ − θ_des| = {:.4}°, from 4 s max |δ − δ_eq| = \
         {modal:.3e} m",
        joint.to_degrees()
    );
    // The bound the gauge run meets (issue 14 must-show 1), and its acceptance.
    assert!(err < 1e-3);
    assert!(joint < 0.5f64.to_radians());
    assert!(modal < 1e-3);
    // Encoders alone observe the modes too (through the inertial coupling), but less well:
    // once the swing is over, the error with the accelerometer is the smaller.
    assert!(late < late_without, "{late} vs {late_without}");
    // Four readings recorded, the innovation of each.
    assert_eq!(r.terms["readings"].columns, 4);
    assert_eq!(r.terms["innovation"].columns, 4);
}

/// The reading of sample k is the specific force of the plant at x_k under u_k, the torque
/// the law sent at k (within the noise's 5 σ at every sample), not under u_{k−1}.
#[test]
fn the_accelerometer_reads_the_torque_sent_at_the_same_sample() {
    let std = ACCEL_STD;
    let mut sensors = encoders();
    sensors.extend(accelerometers(std));
    let s = scenario(EQ8, sensors, |_| {}).unwrap();
    let r = simulate(&s).unwrap();
    assert!(!r.diverged);
    let parts = shipped::parts(&s);
    type ArmPlant = WithFriction<f64, TwoLinkFlexibleArm<f64>, 6>;
    let plant = parts.plant::<ArmPlant>();
    let axes = [AccelerometerAxis::Tangential, AccelerometerAxis::Normal];
    let channels = axes.map(|a| Channel::tip_accelerometer(plant, a).unwrap());
    let read = |i: usize, u: &SVector<f64, 2>| -> [f64; 2] {
        let x = shipped::state::<6>(&r, i);
        let qdd = plant.forward_dynamics(&x.q, &x.qd, u).unwrap();
        channels.map(|c| c.ideal_at(plant, &x, &qdd))
    };
    let readings = &r.terms["readings"];
    let (mut worst, mut apart) = (0.0f64, 0.0f64);
    for i in 1..r.t.len() {
        let now = read(i, &shipped::row::<2>(&r.u, i));
        let before = read(i, &shipped::row::<2>(&r.u, i - 1));
        for a in 0..2 {
            worst = worst.max((readings.row(i)[2 + a] - now[a]).abs());
            apart = apart.max((now[a] - before[a]).abs());
        }
    }
    println!(
        "max |reading − specific force under u_k| = {worst:.3e} m/s² (σ = {std}); the same \
         under u_k−1 differs by up to {apart:.3e} m/s²"
    );
    assert!(worst < 5.0 * std);
    // The test tells the two apart: the previous torque's reading is many σ away somewhere.
    assert!(apart > 20.0 * std);
}

/// On the horizontal arm (g₀ = 0) the accelerometer reads no joint angle to first order: at a
/// static equilibrium q̈* = 0 and q̇* = 0, so its row is `J M⁻¹ (−K, −D)` (the elastic and
/// damping forces: the modal coordinates and rates) plus its D term, and nothing of where the
/// joints are. The set that leaves θ₂ unobservable (an encoder on joint 1 and the gauges)
/// stays so with both accelerometer axes added: the error still names θ₂. (Under gravity
/// every set tried — even one tachometer — is observable without it: the gravity torque
/// changes with every joint angle.)
#[test]
fn an_accelerometer_does_not_observe_the_joint_angles_of_the_horizontal_arm() {
    let mut sensors = vec![json!({ "kind": "encoder", "joint": 0, "counts_per_rev": 65536 })];
    sensors.extend(gauges_of(CCY));
    sensors.extend(accelerometers(ACCEL_STD));
    let short = |v: &mut Value| v["duration_s"] = json!(0.01);
    let e = simulate(&scenario(CCY, sensors, short).unwrap()).unwrap_err();
    println!("{e}");
    assert!(e.starts_with("estimator.sensors: mode"), "{e}");
    assert!(e.contains("mostly theta2"), "{e}");
    assert!(e.contains("tip_accel_normal"), "{e}");
}

fn gauges_of(name: &str) -> Vec<Value> {
    shipped::scenario(name).to_value()["estimator"]["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["kind"] == "strain_gauge")
        .cloned()
        .collect()
}

/// The horizontal arm: nothing but a position reading sees where the second joint is; the
/// camera's tip does. Then the law on encoder 1, the camera and the gauges regulates the tip.
#[test]
fn a_camera_makes_theta_2_observable_and_regulates_the_tip() {
    let gauges = gauges_of(CCY);
    let partial = || {
        let mut v = vec![json!({ "kind": "encoder", "joint": 0, "counts_per_rev": 65536 })];
        v.extend(gauges.iter().cloned());
        v
    };
    let short = |v: &mut Value| v["duration_s"] = json!(0.01);
    let e = simulate(&scenario(CCY, partial(), short).unwrap()).unwrap_err();
    println!("{e}");
    assert!(e.contains("mostly theta2"), "{e}");
    // A camera of 0.1 mm σ.
    let mut with = partial();
    with.push(json!({ "kind": "camera", "axis": "x", "noise_std": 1e-4 }));
    with.push(json!({ "kind": "camera", "axis": "y", "noise_std": 1e-4 }));
    let r = simulate(&scenario(CCY, with, |_| {}).unwrap()).unwrap();
    let w: Vec<usize> = shipped::window(&r, 3.0, f64::INFINITY).collect();
    let rms = (w
        .iter()
        .map(|&i| r.error.row(i).iter().map(|e| e * e).sum::<f64>())
        .sum::<f64>()
        / w.len() as f64)
        .sqrt();
    println!(
        "Cheong–Chung–Youm on encoder 1 + camera + gauges: RMS tip error from 3 s {rms:.3e} m"
    );
    assert!(rms < 1e-3);
}

#[test]
fn bad_readings_are_errors_naming_the_field() {
    let short = |v: &mut Value| v["duration_s"] = json!(0.01);
    let with_reading = |r: Value| {
        let mut v = encoders();
        v.push(r);
        v
    };
    let cases = [
        (
            with_reading(json!({ "kind": "accelerometer", "axis": "up", "noise_std": 0.01 })),
            "estimator.sensors[2].axis: must be \"tangential\" or \"normal\", got \"up\"",
        ),
        (
            with_reading(json!({ "kind": "camera", "axis": "z", "noise_std": 1e-4 })),
            "estimator.sensors[2].axis: must be \"x\" or \"y\", got \"z\"",
        ),
        (
            with_reading(json!({ "kind": "accelerometer", "axis": "normal" })),
            "estimator.sensors[2].noise_std: must be > 0",
        ),
        (
            with_reading(json!({ "kind": "gyroscope", "noise_std": 0.01 })),
            "estimator.sensors[2]",
        ),
    ];
    for (sensors, want) in cases {
        let e = scenario(EQ8, sensors, short)
            .and_then(|s| simulate(&s))
            .unwrap_err();
        println!("{e}");
        assert!(e.starts_with(want), "got `{e}`, want `{want}…`");
    }
    // An unknown kind names the accepted ones.
    let e = scenario(
        EQ8,
        with_reading(json!({ "kind": "gyroscope", "noise_std": 0.01 })),
        short,
    )
    .unwrap_err();
    assert!(e.contains("accelerometer") && e.contains("camera"), "{e}");
    // The disturbance torque is not seen by the measurement chain: refused.
    let e = scenario(
        EQ8,
        with_reading(json!({ "kind": "accelerometer", "axis": "normal", "noise_std": 0.01 })),
        |v| {
            short(v);
            v["disturbance"] = json!({ "signals": [
                { "kind": "constant", "value": 0.1 },
                { "kind": "constant", "value": 0.0 },
            ] });
        },
    )
    .and_then(|s| simulate(&s))
    .unwrap_err();
    println!("{e}");
    assert!(
        e.starts_with("estimator.sensors[2].kind: an accelerometer"),
        "{e}"
    );
}

/// A far more precise accelerometer (σ = 1e-4 m/s²) makes the steady-state gain lean on it
/// hard, and that gain is designed at the set point: in the swing from −90° the gravity the
/// accelerometer sees turns on axes 45° away from the design pose's, the local sensitivity
/// C(x) differs from the design's C, and `A − L C(x)` of the fixed gain is no longer stable —
/// the estimated loop diverges within 0.05 s (measured 0.033 s). At σ = 0.01 m/s² it does not
/// (the test above). A limit of a fixed gain on a nonlinear reading, not of the sensor model.
#[test]
fn a_far_more_precise_accelerometer_destabilizes_the_fixed_gain_in_the_swing() {
    let mut sensors = encoders();
    sensors.extend(accelerometers(1e-4));
    let r = simulate(&scenario(EQ8, sensors, |_| {}).unwrap()).unwrap();
    println!("σ = 1e-4 m/s²: diverged at {:?} s", r.diverged_at);
    assert!(r.diverged);
    assert!(r.diverged_at.is_some_and(|t| t < 0.05));
}
