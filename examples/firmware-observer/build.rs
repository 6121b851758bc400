//! The design half of the firmware's design/runtime split, on the host at build time:
//!
//! 1. Reads the experiment from the shipped scenario `deluca_siciliano_eq8`
//!    (`python/flexarm/scenarios/deluca_siciliano_eq8.toml`) and designs eq. 8 on the f64 model
//!    (δ_des, the gravity feedforward), as examples/firmware does
//!    (`flexarm_firmware_support::design`; a field this firmware cannot run fails the build
//!    naming it).
//! 2. Designs the observer as `tests/observer.rs` does, with `flexarm` (std, f64): the plant
//!    linearized at the set point with the sensors' outputs (two joint encoders, strain gauges at
//!    5 cm and 25 cm of each link), held at the control period; each gauge's noise σ = 1 % of
//!    the largest strain it reads in the full-state run (`flexarm::simulate`); the steady-state
//!    Kalman gain for that measurement noise and an unknown acceleration of σ_a = 1 on every
//!    coordinate (`flexarm::linear::observer::kalman`); the rest estimator that starts the
//!    estimate from the first reading.
//! 3. Writes every number as a Rust constant to `$OUT_DIR/design.rs` (each f32 as the f64
//!    followed by `_f64 as f32`: the std side's rounding), which src/main.rs `include!`s.
//!
//! The microcontroller then runs no modal analysis, linearization, Riccati equation or root
//! finding for the law or the observer: it multiplies plain matrices. (The simulated arm beside
//! them builds its own model on the device: it stands in for the real arm.) memory.x reaches
//! the linker from the support crate.
use flexarm::dyn_core::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flexarm::dyn_core::nalgebra::{DMatrix, SVector};
use flexarm::dyn_core::sensors::Channel;
use flexarm::dyn_core::State;
use flexarm::linear::observer::kalman;
use flexarm::linear::{self, At};
use flexarm_firmware_support::design::{fail, Constants, Experiment, SCENARIO};

const FIRMWARE: &str = "firmware-observer";
/// Encoder resolution (counts per revolution), as issue 14 asks.
const ENCODER_COUNTS: u32 = 1 << 16;
/// Strain gauges (link, distance from the joint in m): two per link.
const GAUGES: [(usize, f64); 4] = [(0, 0.05), (0, 0.25), (1, 0.05), (1, 0.25)];
/// Gauge half-thickness c (m): ε = c κ.
const HALF_THICKNESS_M: f64 = 1e-3;
/// The gauges' noise: this fraction of the largest strain each reads in the full-state run.
const NOISE_FRACTION: f64 = 0.01;
/// Seed of the sensor noise.
const SEED: u64 = 14;
/// Process noise of the Kalman design: an unknown acceleration on every coordinate (rad/s²,
/// m/s²), tests/observer.rs' choice for the linear observer.
const ACCEL_STD: f64 = 1.0;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let experiment = Experiment::read(FIRMWARE);
    let eq8 = experiment.eq8().unwrap_or_else(|e| fail(FIRMWARE, &e));
    let design = Design::new(&experiment).unwrap_or_else(|e| fail(FIRMWARE, &e));
    let mut constants = Constants::new("examples/firmware-observer/build.rs");
    constants.experiment(&experiment, &eq8);
    design.write(&mut constants);
    constants.write("design.rs");
}

/// The sensors' noise and the observer, in f64.
struct Design {
    strain_std: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    l: DMatrix<f64>,
    x_op: DMatrix<f64>,
    u_op: DMatrix<f64>,
    y_op: DMatrix<f64>,
    rest: DMatrix<f64>,
    spectral_radius: f64,
}

impl Design {
    fn new(experiment: &Experiment) -> Result<Self, String> {
        if experiment.substeps != 1 || experiment.torque_limit_nm.is_some() {
            return Err(
                "`substeps` must be 1 and `actuator` absent: the observer is designed for one \
                 unsaturated step per period"
                    .into(),
            );
        }
        let period_s = experiment.period_s();

        // The full-state run (the shipped one) for the gauges' largest strains.
        let scenario = flexarm::shipped::scenario(SCENARIO).map_err(|e| e.to_string())?;
        let run = flexarm::simulate(&scenario).map_err(|e| e.to_string())?;
        let arm = TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano())
            .map_err(|e| e.to_string())?;
        let strain_std = GAUGES
            .iter()
            .map(|&(link, x)| {
                let gauge = Channel::<f64, 6>::strain_gauge(&arm, link, x, HALF_THICKNESS_M)
                    .map_err(|e| e.to_string())?;
                let largest = (0..run.t.len())
                    .map(|i| {
                        let st = State::new(
                            SVector::<f64, 6>::from_column_slice(run.q.row(i)),
                            SVector::<f64, 6>::from_column_slice(run.qd.row(i)),
                        );
                        gauge.ideal(&arm, &st).abs()
                    })
                    .fold(0.0, f64::max);
                Ok(NOISE_FRACTION * largest)
            })
            .collect::<Result<Vec<_>, String>>()?;

        // The plant at the set point, outputs in the sensors' units, held at the period.
        let set_point = experiment.set_point.clone();
        let mut names = vec!["theta1".to_string(), "theta2".to_string()];
        names.extend(
            GAUGES
                .iter()
                .map(|(l, x)| format!("curvature{}@{x}", l + 1)),
        );
        let mut m = linear::linearize(&scenario, &At::Pose(set_point.clone()), Some(&names), false)
            .map_err(|e| e.to_string())?
            .discretize(period_s)?;
        for r in 2..m.c.nrows() {
            let mut row = m.c.row_mut(r);
            row *= HALF_THICKNESS_M;
        }
        let q = 2.0 * std::f64::consts::PI / f64::from(ENCODER_COUNTS);
        let mut v = vec![q * q / 12.0; 2];
        v.extend(strain_std.iter().map(|s| s * s));
        let v = DMatrix::from_diagonal(&v.into());
        let n = m.a.nrows();
        let mut g = DMatrix::zeros(n, n / 2);
        for k in 0..n / 2 {
            g[(k, k)] = period_s * period_s / 2.0;
            g[(n / 2 + k, k)] = period_s;
        }
        let w = &g * g.transpose() * (ACCEL_STD * ACCEL_STD) + DMatrix::identity(n, n) * 1e-14;
        let k = kalman(&m, &w, &v).map_err(|e| e.to_string())?;
        let rest = k.rest_estimator().map_err(|e| e.to_string())?;
        let column = |v: &flexarm::dyn_core::nalgebra::DVector<f64>| {
            DMatrix::from_column_slice(v.len(), 1, v.as_slice())
        };
        Ok(Self {
            strain_std,
            a: k.a.clone(),
            b: k.b.clone(),
            c: k.c.clone(),
            d: k.d.clone(),
            l: k.gain.clone(),
            x_op: column(&k.x_op),
            u_op: column(&k.u_op),
            y_op: column(&k.y_op),
            rest,
            spectral_radius: k.spectral_radius,
        })
    }

    fn write(&self, c: &mut Constants) {
        c.item(
            "Encoder counts per revolution.",
            &format!("ENCODER_COUNTS: u32 = {ENCODER_COUNTS}"),
        );
        c.item(
            "Strain gauges: (link, distance from the joint in m).",
            &format!(
                "GAUGES: [(usize, f32); 4] = [{}]",
                GAUGES
                    .iter()
                    .map(|(l, x)| format!("({l}, {x:?}_f64 as f32)"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        );
        c.f32(
            "Gauge half-thickness (m).",
            "HALF_THICKNESS_M",
            HALF_THICKNESS_M,
        );
        c.f32s(
            "Each gauge's noise σ (strain): 1 % of its largest strain in the full-state run.",
            "STRAIN_NOISE_STD",
            &self.strain_std,
        );
        c.item("Seed of the sensor noise.", &format!("SEED: u64 = {SEED}"));
        for (doc, name, m) in [
            ("Observer Φ, column-major (12 × 12).", "OBSERVER_A", &self.a),
            ("Observer Γ, column-major (12 × 2).", "OBSERVER_B", &self.b),
            ("Observer C, column-major (6 × 12).", "OBSERVER_C", &self.c),
            ("Observer D, column-major (6 × 2).", "OBSERVER_D", &self.d),
            (
                "Kalman gain L, column-major (12 × 6).",
                "OBSERVER_L",
                &self.l,
            ),
            ("Operating point x*.", "X_OP", &self.x_op),
            ("Operating point u*.", "U_OP", &self.u_op),
            ("Operating point y*.", "Y_OP", &self.y_op),
            (
                "Rest estimator R (12 × 6, column-major): x̂₀ = x* + R (y₀ − y*).",
                "REST_ESTIMATOR",
                &self.rest,
            ),
        ] {
            c.f32s(doc, name, m.as_slice());
        }
        c.item(
            "ρ(Φ − L C) of the design (f64).",
            &format!("ERROR_SPECTRAL_RADIUS: f64 = {:?}", self.spectral_radius),
        );
    }
}
