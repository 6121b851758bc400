//! The named outputs a linear model can have (rows of C), parsed once and evaluated on the
//! plant's own kinematics ([`LinkShapes`]), so their linearization is exact like the plant's.
//!
//! | name | value |
//! |---|---|
//! | a coordinate name (`theta1`, `delta12`, `theta`, `link1`, `motor2`, …) | that coordinate (rad or m) |
//! | `<coordinate>_rate` | its rate |
//! | `tip_x`, `tip_y` | the tip position in the base frame (m) |
//! | `tip_angle` | the tip's angle seen from the base, `atan2(tip_y, tip_x)` (rad) |
//! | `curvature<i>@<x>` | curvature `Σ_j φ''_ij(x) δ_ij` of link `i` (1-based) at `x` m from its joint (1/m); a strain gauge at half-thickness `c` reads `c` times it |
//! | `moment<i>@<x>` | bending moment `EI · curvature` (N m), flexible links only |

use crate::ScenarioError;
use flex_dyn::nalgebra::RealField;
use flex_dyn::shape::LinkShapes;
use flex_dyn::State;

/// One output, resolved to what it reads.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// Coordinate `q[i]`.
    Coordinate(usize),
    /// Rate `q̇[i]`.
    Rate(usize),
    /// Tip x (m).
    TipX,
    /// Tip y (m).
    TipY,
    /// `atan2(tip_y, tip_x)` (rad).
    TipAngle,
    /// Curvature of link `link` (0-based) at `x_m` (1/m).
    Curvature {
        /// Link, from 0.
        link: usize,
        /// Abscissa (m from its joint).
        x_m: f64,
    },
    /// Bending moment of link `link` (0-based) at `x_m` (N m).
    Moment {
        /// Link, from 0.
        link: usize,
        /// Abscissa (m from its joint).
        x_m: f64,
    },
}

/// The outputs when none are asked for: every coordinate, then the tip position.
pub fn default_names(coordinates: &[String]) -> Vec<String> {
    let mut v: Vec<String> = coordinates.to_vec();
    v.push("tip_x".into());
    v.push("tip_y".into());
    v
}

/// Parses `names` against the plant's coordinates and links; the error names the entry
/// (`linearize.outputs[k]`) and says what is accepted.
pub fn parse<T: RealField + Copy, P: LinkShapes<T, N>, const N: usize>(
    plant: &P,
    coordinates: &[String],
    names: &[String],
) -> Result<Vec<Output>, ScenarioError> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            parse_one(plant, coordinates, name).map_err(|why| {
                crate::setup::err(
                    format!("linearize.outputs[{k}]"),
                    format!(
                        "{why}, got {name:?} (accepted: a coordinate {coordinates:?}, \
                         <coordinate>_rate, tip_x, tip_y, tip_angle, curvature<i>@<x_m>, \
                         moment<i>@<x_m>)"
                    ),
                )
            })
        })
        .collect()
}

fn parse_one<T: RealField + Copy, P: LinkShapes<T, N>, const N: usize>(
    plant: &P,
    coordinates: &[String],
    name: &str,
) -> Result<Output, String> {
    if let Some(i) = coordinates.iter().position(|c| c == name) {
        return Ok(Output::Coordinate(i));
    }
    if let Some(base) = name.strip_suffix("_rate") {
        if let Some(i) = coordinates.iter().position(|c| c == base) {
            return Ok(Output::Rate(i));
        }
    }
    match name {
        "tip_x" => return Ok(Output::TipX),
        "tip_y" => return Ok(Output::TipY),
        "tip_angle" => return Ok(Output::TipAngle),
        _ => {}
    }
    for (prefix, moment) in [("curvature", false), ("moment", true)] {
        let Some(rest) = name.strip_prefix(prefix) else {
            continue;
        };
        let (link, x) = rest
            .split_once('@')
            .ok_or_else(|| format!("{prefix} needs a link and a point: {prefix}<i>@<x_m>"))?;
        let link: usize = link
            .parse()
            .ok()
            .filter(|i| (1..=P::LINKS).contains(i))
            .ok_or_else(|| format!("the link must be 1 ..= {}", P::LINKS))?;
        let x_m: f64 = x
            .parse()
            .map_err(|_| format!("the point {x:?} is not a number of metres"))?;
        let length = plant.link_length(link - 1).to_subset().unwrap_or(f64::NAN);
        if !(0.0..=length).contains(&x_m) {
            return Err(format!("the point must lie on the link, 0 ..= {length} m"));
        }
        if moment && plant.flexural_rigidity(link - 1).is_none() {
            return Err(format!("link {link} is rigid: it has no bending moment"));
        }
        let link = link - 1;
        return Ok(if moment {
            Output::Moment { link, x_m }
        } else {
            Output::Curvature { link, x_m }
        });
    }
    Err("not an output".into())
}

/// The value of `output` at `state`.
pub fn evaluate<T: RealField + Copy, P: LinkShapes<T, N>, const N: usize>(
    plant: &P,
    output: &Output,
    state: &State<T, N>,
) -> T {
    let tip = || {
        let last = P::LINKS - 1;
        plant.link_point(&state.q, last, plant.link_length(last))
    };
    let c = |x: f64| flex_dyn::nalgebra::convert::<f64, T>(x);
    match output {
        Output::Coordinate(i) => state.q[*i],
        Output::Rate(i) => state.qd[*i],
        Output::TipX => tip().x,
        Output::TipY => tip().y,
        Output::TipAngle => {
            let p = tip();
            p.y.atan2(p.x)
        }
        Output::Curvature { link, x_m } => plant.link_curvature(&state.q, *link, c(*x_m)),
        Output::Moment { link, x_m } => {
            plant.flexural_rigidity(*link).unwrap_or_else(T::zero)
                * plant.link_curvature(&state.q, *link, c(*x_m))
        }
    }
}
