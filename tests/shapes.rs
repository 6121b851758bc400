//! The arm's shape (`flexarm::shapes`, `flex_dyn::shape::LinkShapes`): the last point of every
//! link chain is the real tip the model computes (and the recorded tip where the output is the
//! tip), undeformed links are straight, and a flexible link's shape is the assumed-modes sum
//! w(x) = Σ φ_j(x) δ_j with the mode shapes evaluated here, independently of the model's code.

use flex_ctrl::ControlLaw;
use flex_dyn::friction::WithFriction;
use flex_dyn::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flex_dyn::models::flexible_link::{FlexibleArmParams, FlexibleLinkArm, TwoLinkFlexibleArm};
use flex_dyn::models::two_segment::TwoSegmentArm;
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::shape::LinkShapes;
use flex_dyn::Plant;
use flexarm::families::{build, Experiment, Visit};
use flexarm::sensors::SensorChannels;
use flexarm::setup::Setup;
use flexarm::shapes::{shapes, Shapes};
use flexarm::{shipped, FlexarmError, Scenario, Table};
use std::any::Any;

/// The bound on |shape tip − real tip|, m.
const TIP_TOLERANCE_M: f64 = 1e-12;

/// The shipped scenario `name`, cut to at most 0.5 s (the shapes of every sample are checked).
fn short(name: &str) -> Scenario {
    let mut s = shipped::scenario(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    s.duration_s = s.duration_s.min(0.5);
    s
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The real tip of the scenario's plant at each row of `q`, from the model's own tip function
/// (the flexible-link arm's `tip_kinematics`, the two-segment arm's `tip_position`) or, for
/// the elastic-joint robots (no tip function), the rigid links' geometry written out here.
struct ModelTip<'a> {
    q: &'a Table,
}

fn each_row<const N: usize>(q: &Table, f: impl Fn(&SVector<f64, N>) -> [f64; 2]) -> Vec<[f64; 2]> {
    (0..q.rows())
        .map(|i| f(&SVector::from_column_slice(q.row(i))))
        .collect()
}

impl Visit<f64> for ModelTip<'_> {
    type Output = (usize, Vec<[f64; 2]>);
    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<f64, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<f64, N, U> + 'static,
        L: ControlLaw<f64, U> + 'static,
        L::Sensors: SensorChannels<f64>,
    {
        let plant: &dyn Any = &e.closed_loop.plant;
        let q = self.q;
        if let Some(p) = plant.downcast_ref::<WithFriction<f64, FlexibleLinkArm<f64, 2, 2, 6>, 6>>()
        {
            return (2, each_row(q, |q| p.plant().tip_position(q).into()));
        }
        if let Some(p) = plant.downcast_ref::<WithFriction<f64, FlexibleLinkArm<f64, 1, 2, 3>, 3>>()
        {
            return (1, each_row(q, |q| p.plant().tip_position(q).into()));
        }
        // The shipped spin-up beam: the prescribed-motion wrapper of the 5-mode arm.
        if let Some(p) = plant.downcast_ref::<flexarm::dyn_core::prescribed::PrescribedJoints<
            WithFriction<f64, FlexibleLinkArm<f64, 1, 5, 6>, 6>,
        >>() {
            return (1, each_row(q, |q| p.plant().plant().tip_position(q).into()));
        }
        if let Some(p) = plant.downcast_ref::<TwoSegmentArm<f64>>() {
            return (2, each_row(q, |q| p.tip_position(q).into()));
        }
        if let Some(p) = plant.downcast_ref::<SingleLinkElasticJoint<f64>>() {
            // Table 1: the link is 2L long, hanging along −y at q₁ = 0.
            let len = 2.0 * p.links().com_distance_m();
            return (
                1,
                each_row(q, |q: &SVector<f64, 2>| {
                    [len * q[0].sin(), -len * q[0].cos()]
                }),
            );
        }
        if let Some(p) = plant.downcast_ref::<TwoLinkElasticJoint<f64>>() {
            let [l1, l2] = p.links().link_params().map(|l| l.length_m);
            return (
                2,
                each_row(q, |q: &SVector<f64, 4>| {
                    [
                        l1 * q[0].cos() + l2 * q[1].cos(),
                        l1 * q[0].sin() + l2 * q[1].sin(),
                    ]
                }),
            );
        }
        panic!(
            "a plant this test does not know: {}",
            std::any::type_name::<P>()
        );
    }
}

fn model_tip(s: &Scenario, q: &Table) -> (usize, Vec<[f64; 2]>) {
    let setup = Setup::new(s).unwrap_or_else(|e| panic!("{e}"));
    build::<f64, _>(s, &setup, ModelTip { q }).unwrap_or_else(|e| panic!("{e}"))
}

fn shapes_of(s: &Scenario, q: &Table, points: usize) -> Shapes {
    shapes(s, q, points).unwrap_or_else(|e| panic!("{:?}: {e}", s.name))
}

#[test]
fn every_shipped_scenario_ends_its_shape_at_the_real_tip() {
    let names: Vec<&str> = shipped::names().collect();
    assert!(names.len() >= 27, "shipped: {names:?}");
    for name in names {
        let s = short(name);
        let r = flexarm::simulate(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!r.t.is_empty(), "{name}: no samples");
        let sh = shapes_of(&s, &r.q, 7);
        let (links, tips) = model_tip(&s, &r.q);
        assert_eq!(
            (sh.samples, sh.links, sh.points),
            (r.t.len(), links, 7),
            "{name}"
        );
        assert_eq!(sh.xy.len(), sh.samples * links * 7 * 2, "{name}");
        assert!(
            sh.xy.iter().all(|v| v.is_finite()),
            "{name}: non-finite point"
        );
        for (i, tip) in tips.iter().enumerate() {
            let d = distance(sh.tip(i), *tip);
            assert!(
                d <= TIP_TOLERANCE_M,
                "{name}: sample {i}: shape tip {:?} vs model tip {tip:?} ({d:e} m)",
                sh.tip(i)
            );
            // Each link starts where the one before ends, and the first at the base.
            assert_eq!(sh.point(i, 0, 0), [0.0, 0.0], "{name}: sample {i}");
            for l in 1..links {
                assert!(
                    distance(sh.point(i, l, 0), sh.point(i, l - 1, 6)) <= 1e-15,
                    "{name}: sample {i}: link {l} is not mounted on the tip of link {}",
                    l - 1
                );
            }
        }
        // Where the recorded output is the tip itself (the Cartesian law, open-loop arms) or
        // the tip angle (the Feliu loops), the shape's tip is the recorded one.
        let law = s.controller.law.kind();
        let flexible = s.plant.kind() == "flexible_arm";
        for i in 0..r.t.len() {
            let recorded = r.tip.row(i);
            let tip = sh.tip(i);
            if law == "cheong_chung_youm" || (flexible && law == "open_loop") {
                let d = distance(tip, [recorded[0], recorded[1]]);
                assert!(
                    d <= TIP_TOLERANCE_M,
                    "{name}: sample {i}: {d:e} m off the record"
                );
            } else if law.starts_with("feliu") {
                let angle = tip[1].atan2(tip[0]);
                assert!((angle - recorded[0]).abs() <= 1e-12, "{name}: sample {i}");
            }
        }
        // Elastic joints carry their motor directions; the others have none.
        let elastic = s.plant.kind().contains("elastic_joint");
        assert_eq!(sh.motor_direction.is_some(), elastic, "{name}");
        if let Some(m) = &sh.motor_direction {
            assert_eq!((m.rows(), m.columns), (sh.samples, links), "{name}");
        }
    }
}

fn two_link_arm() -> TwoLinkFlexibleArm<f64> {
    FlexibleLinkArm::new(FlexibleArmParams::de_luca_siciliano()).expect("the paper's arm")
}

#[test]
fn links_without_deflection_are_straight() {
    let arm = two_link_arm();
    let len = arm.params().links.map(|l| l.length_m);
    for &(t1, t2) in &[(0.0, 0.0), (-1.2, 0.7), (2.5, -3.0)] {
        let q = SVector::<f64, 6>::from_column_slice(&[t1, t2, 0.0, 0.0, 0.0, 0.0]);
        let elbow = Vector2::new(len[0] * t1.cos(), len[0] * t1.sin());
        for k in 0..=20 {
            let f = k as f64 / 20.0;
            let p1 = arm.link_centerline(&q, 0, f * len[0]);
            let p2 = arm.link_centerline(&q, 1, f * len[1]);
            let want1 = Vector2::new(t1.cos(), t1.sin()) * (f * len[0]);
            let want2 = elbow + Vector2::new((t1 + t2).cos(), (t1 + t2).sin()) * (f * len[1]);
            assert!(
                (p1 - want1).norm() <= 1e-15,
                "link 1 at {f}: {p1:?} vs {want1:?}"
            );
            assert!(
                (p2 - want2).norm() <= 1e-15,
                "link 2 at {f}: {p2:?} vs {want2:?}"
            );
            assert_eq!(arm.link_deflection(&q, 0, f * len[0]), 0.0);
        }
    }
    // The two-segment arm with δ = 0 is one straight link of ℓ.
    let two = TwoSegmentArm::<f64>::paper();
    let q = SVector::<f64, 2>::new(0.4, 0.0);
    let half = two.link_length(0);
    for k in 0..=10 {
        let x = half * k as f64 / 10.0;
        let p = two.link_point(&q, 1, x);
        let want = Vector2::new(0.4f64.cos(), 0.4f64.sin()) * (half + x);
        assert!((p - want).norm() <= 1e-15, "segment 2 at {x}");
    }
}

/// φ_j(x) and φ'_j(x) from the mode's β, A, B, written out here.
fn mode(beta: f64, a: f64, b: f64, x: f64) -> (f64, f64) {
    let z = beta * x;
    (
        a * (z.sin() - z.sinh()) + b * (z.cos() - z.cosh()),
        beta * (a * (z.cos() - z.cosh()) - b * (z.sin() + z.sinh())),
    )
}

#[test]
fn a_deflected_link_is_the_assumed_modes_sum() {
    let arm = two_link_arm();
    let len = arm.params().links.map(|l| l.length_m);
    let modes = arm.modes();
    let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.5, 0.02, -0.004, 0.01, 0.003]);
    let delta = |i: usize, j: usize| q[2 + 2 * i + j];
    // w_i(x) and w_i'(x), mode shapes evaluated here.
    let w = |i: usize, x: f64| {
        let m = &modes[i];
        (0..2).fold((0.0, 0.0), |(w, dw), j| {
            let (p, d) = mode(m.beta[j], m.coeff_sin[j], m.coeff_cos[j], x);
            (w + p * delta(i, j), dw + d * delta(i, j))
        })
    };
    // The shapes evaluated here are the model's: φ(ℓ), φ'(ℓ) as stored.
    for i in 0..2 {
        for j in 0..2 {
            let m = &modes[i];
            let (p, d) = mode(m.beta[j], m.coeff_sin[j], m.coeff_cos[j], len[i]);
            assert!((p - m.phi_tip[j]).abs() <= 1e-12 * m.phi_tip[j].abs().max(1.0));
            assert!((d - m.dphi_tip[j]).abs() <= 1e-12 * m.dphi_tip[j].abs().max(1.0));
        }
    }
    let frame = |angle: f64| {
        (
            Vector2::new(angle.cos(), angle.sin()),
            Vector2::new(-angle.sin(), angle.cos()),
        )
    };
    let (e1, n1) = frame(q[0]);
    let (w1_tip, slope1_tip) = w(0, len[0]);
    let elbow = e1 * len[0] + n1 * w1_tip;
    // Link 2 is clamped to the deflected tip of link 1: turned by θ₂ and by link 1's tip slope.
    let (e2, n2) = frame(q[0] + q[1] + slope1_tip);

    // The same configuration through flexarm::shapes, on the De Luca–Siciliano scenario's plant.
    let s = short("deluca_siciliano_eq8");
    let table = Table {
        columns: 6,
        data: q.as_slice().to_vec(),
    };
    let points = 21;
    let sh = shapes_of(&s, &table, points);
    for k in 0..points {
        let f = k as f64 / (points - 1) as f64;
        let x1 = f * len[0];
        let x2 = f * len[1];
        let want1 = e1 * x1 + n1 * w(0, x1).0;
        let want2 = elbow + e2 * x2 + n2 * w(1, x2).0;
        let got1 = arm.link_centerline(&q, 0, x1);
        let got2 = arm.link_centerline(&q, 1, x2);
        assert!(
            (got1 - want1).norm() <= 1e-12,
            "link 1, x = {x1}: {got1:?} vs {want1:?}"
        );
        assert!(
            (got2 - want2).norm() <= 1e-12,
            "link 2, x = {x2}: {got2:?} vs {want2:?}"
        );
        assert!((arm.link_deflection(&q, 1, x2) - w(1, x2).0).abs() <= 1e-12);
        for (link, want) in [(0, want1), (1, want2)] {
            let p = sh.point(0, link, k);
            assert!(
                distance(p, [want.x, want.y]) <= 1e-12,
                "flexarm::shapes, link {}, point {k}: {p:?} vs {want:?}",
                link + 1
            );
        }
    }
    // The deflection is visible: the mid-point of link 1 is off its chord by w₁(ℓ/2).
    assert!(w(0, len[0] / 2.0).0.abs() > 1e-3);
    // The tip: the model's, bit for bit.
    assert_eq!(sh.tip(0), <[f64; 2]>::from(arm.tip_position(&q)));
}

#[test]
fn motor_markers_point_along_rigid_joints() {
    let one = SingleLinkElasticJoint::<f64>::nominal();
    let q = SVector::<f64, 2>::new(0.7, 0.7);
    let tip = one.link_point(&q, 0, one.link_length(0));
    let direction = one.motor_direction(&q, 0).expect("a motor");
    assert!((tip.y.atan2(tip.x) - direction).abs() <= 1e-12);

    let two = TwoLinkElasticJoint::<f64>::paper();
    let q = SVector::<f64, 4>::new(0.3, 1.1, 0.3, 1.0);
    let elbow = two.link_point(&q, 0, two.link_length(0));
    let tip = two.link_point(&q, 1, two.link_length(1));
    assert!((elbow.y.atan2(elbow.x) - two.motor_direction(&q, 0).expect("motor 1")).abs() < 1e-12);
    let link2 = (tip - elbow).y.atan2((tip - elbow).x);
    assert!((link2 - 1.1).abs() < 1e-12);
    assert_eq!(two.motor_direction(&q, 1), Some(1.0));
    // The flexible arm has no motor coordinates of its own.
    assert_eq!(two_link_arm().motor_direction(&SVector::zeros(), 0), None);
}

#[test]
fn bad_requests_are_errors() {
    let s = short("deluca_siciliano_eq8");
    let five = Table {
        columns: 5,
        data: vec![0.0; 5],
    };
    match shapes(&s, &five, 21) {
        Err(FlexarmError::Scenario(e)) => {
            assert!(e.message.contains("5 columns"), "{e}");
            assert!(e.message.contains("6 coordinates"), "{e}");
        }
        other => panic!("expected a ScenarioError, got {other:?}"),
    }
    let six = Table {
        columns: 6,
        data: vec![0.0; 6],
    };
    match shapes(&s, &six, 1) {
        Err(FlexarmError::Scenario(e)) => assert!(e.message.contains("points_per_link"), "{e}"),
        other => panic!("expected a ScenarioError, got {other:?}"),
    }
    // No rows: no shapes, no error.
    let empty = Table {
        columns: 6,
        data: Vec::new(),
    };
    let sh = shapes(&s, &empty, 21).expect("empty is fine");
    assert_eq!((sh.samples, sh.xy.len()), (0, 0));
}
