//! The arm itself at every recorded sample: the planar centerline of each link, from the same
//! kinematics the model uses ([`flex_dyn::shape::LinkShapes`]) — the deflected beams of the
//! flexible-link arm (assumed modes, each link mounted on the deflected tip of the one before),
//! the two segments of the two-segment arm, the rigid links of the elastic-joint robots and
//! their motor angles.
//!
//! The scenario names the plant; [`shapes`] builds it through [`crate::families::build`] (the
//! one construction every front end uses) and reads it back by its concrete type: the
//! [`Visit`] bound is `P: Plant + 'static`, so the plant is recovered with [`Any`] downcasting.
//! A plant type missing from the list is a [`SimulationError`] naming it (every shipped
//! scenario is covered: `tests/shapes.rs`).

use crate::api::guarded;
use crate::families::{build, Experiment, Visit};
use crate::sensors::SensorChannels;
use crate::setup::Setup;
use crate::{FlexarmError, Scenario, ScenarioError, SimulationError, Table};
use flex_ctrl::ControlLaw;
use flex_dyn::friction::WithFriction;
use flex_dyn::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use flex_dyn::models::flexible_link::FlexibleLinkArm;
use flex_dyn::models::two_segment::TwoSegmentArm;
use flex_dyn::nalgebra::SVector;
use flex_dyn::prescribed::PrescribedJoints;
use flex_dyn::shape::LinkShapes;
use flex_dyn::Plant;
use std::any::Any;

/// The default number of points drawn along each link (`flexarm.shapes` in Python).
pub const DEFAULT_POINTS_PER_LINK: usize = 21;

/// The link centerlines of a run: `samples × links × points × 2` coordinates (m, base frame),
/// row-major — sample, then link from the base outwards, then point from the joint (abscissa
/// 0) to the tip (abscissa ℓ, evenly spaced), then (x, y).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Shapes {
    /// Samples (rows of the `q` given).
    pub samples: usize,
    /// Links drawn.
    pub links: usize,
    /// Points per link.
    pub points: usize,
    /// The coordinates, `samples · links · points · 2` of them.
    pub xy: Vec<f64>,
    /// Where each joint's motor points (rad from the x axis, counter-clockwise), `samples ×
    /// links`, for plants with motor coordinates of their own (elastic joints); `None` otherwise.
    pub motor_direction: Option<Table>,
}

impl Shapes {
    /// The point `point` of link `link` at sample `sample`, as (x, y).
    pub fn point(&self, sample: usize, link: usize, point: usize) -> [f64; 2] {
        let k = ((sample * self.links + link) * self.points + point) * 2;
        [self.xy[k], self.xy[k + 1]]
    }

    /// The last point of the last link at `sample`: the real tip.
    pub fn tip(&self, sample: usize) -> [f64; 2] {
        self.point(sample, self.links - 1, self.points - 1)
    }
}

/// The shapes of the plant of `scenario` at every row of `q` (the recorded coordinates,
/// `SimResult::q`, or any configurations of that plant), `points_per_link` (≥ 2) points per
/// link. Errors: an invalid scenario (as [`crate::simulate`] would report it), `q` with another
/// column count than the plant's coordinates or `points_per_link < 2` (a [`ScenarioError`]
/// with an empty path), a plant without shapes (a [`SimulationError`]).
pub fn shapes(
    scenario: &Scenario,
    q: &Table,
    points_per_link: usize,
) -> Result<Shapes, FlexarmError> {
    guarded(|| {
        if points_per_link < 2 {
            return Err(usage(format!(
                "points_per_link must be >= 2 (the joint and the tip), got {points_per_link}"
            ))
            .into());
        }
        let setup = Setup::new(scenario)?;
        build::<f64, _>(
            scenario,
            &setup,
            Draw {
                q,
                points: points_per_link,
            },
        )?
    })
}

/// [`shapes`] of a scenario written as JSON text.
pub fn shapes_json(text: &str, q: &Table, points_per_link: usize) -> Result<Shapes, FlexarmError> {
    shapes(&Scenario::from_json_str(text)?, q, points_per_link)
}

fn usage(message: String) -> ScenarioError {
    ScenarioError {
        path: String::new(),
        message,
    }
}

/// The [`Visit`] that draws `q` on the experiment's plant.
struct Draw<'a> {
    q: &'a Table,
    points: usize,
}

impl Visit<f64> for Draw<'_> {
    type Output = Result<Shapes, FlexarmError>;

    fn visit<P, L, const N: usize, const U: usize, const Y: usize>(
        self,
        e: Experiment<f64, P, L, N, U, Y>,
    ) -> Self::Output
    where
        P: Plant<f64, N, U> + 'static,
        L: ControlLaw<f64, U> + 'static,
        L::Sensors: SensorChannels<f64>,
    {
        if self.q.columns != N {
            return Err(usage(format!(
                "q has {} columns, the plant has {N} coordinates ({})",
                self.q.columns,
                e.coordinate_names.join(", ")
            ))
            .into());
        }
        let plant: &dyn Any = &e.closed_loop.plant;
        macro_rules! try_plant {
            ($($ty:ty),* $(,)?) => {
                $(if let Some(p) = plant.downcast_ref::<$ty>() {
                    return Ok(draw(p, self.q, self.points));
                })*
            };
        }
        try_plant!(
            WithFriction<f64, FlexibleLinkArm<f64, 1, 2, 3>, 3>,
            WithFriction<f64, FlexibleLinkArm<f64, 2, 2, 6>, 6>,
            // `plant.modes_per_link` ≠ 2 (one link, open loop).
            WithFriction<f64, FlexibleLinkArm<f64, 1, 1, 2>, 2>,
            WithFriction<f64, FlexibleLinkArm<f64, 1, 3, 4>, 4>,
            WithFriction<f64, FlexibleLinkArm<f64, 1, 4, 5>, 5>,
            WithFriction<f64, FlexibleLinkArm<f64, 1, 5, 6>, 6>,
            WithFriction<f64, FlexibleLinkArm<f64, 1, 6, 7>, 7>,
            // `controller.kind = "prescribed"` (the joints driven; the same geometry).
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 1, 2>, 2>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 2, 3>, 3>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 3, 4>, 4>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 4, 5>, 5>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 5, 6>, 6>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 1, 6, 7>, 7>>,
            PrescribedJoints<WithFriction<f64, FlexibleLinkArm<f64, 2, 2, 6>, 6>>,
            FlexibleLinkArm<f64, 1, 2, 3>,
            FlexibleLinkArm<f64, 2, 2, 6>,
            TwoSegmentArm<f64>,
            SingleLinkElasticJoint<f64>,
            TwoLinkElasticJoint<f64>,
        );
        Err(SimulationError {
            message: format!(
                "no link shapes for the plant type {} (add it to flexarm::shapes)",
                std::any::type_name::<P>()
            ),
        }
        .into())
    }
}

/// Every row of `q` drawn on `plant`, `points` evenly spaced points per link.
fn draw<S: LinkShapes<f64, N>, const N: usize>(plant: &S, q: &Table, points: usize) -> Shapes {
    let samples = q.rows();
    let links = S::LINKS;
    let mut xy = Vec::with_capacity(samples * links * points * 2);
    let mut motor = (0..links)
        .all(|i| plant.motor_direction(&SVector::zeros(), i).is_some())
        .then(|| Table::with_capacity(links, samples));
    let last = (points - 1) as f64;
    for r in 0..samples {
        let row = SVector::<f64, N>::from_column_slice(q.row(r));
        for i in 0..links {
            let len = plant.link_length(i);
            for k in 0..points {
                // k / (points − 1) is exactly 1 at the tip, so the last abscissa is ℓ itself.
                let x = len * (k as f64 / last);
                let p = plant.link_point(&row, i, x);
                xy.push(p.x);
                xy.push(p.y);
            }
        }
        if let Some(m) = motor.as_mut() {
            for i in 0..links {
                m.data
                    .push(plant.motor_direction(&row, i).unwrap_or(f64::NAN));
            }
        }
    }
    Shapes {
        samples,
        links,
        points,
        xy,
        motor_direction: motor,
    }
}
