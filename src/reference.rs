//! The scenario's `reference` section as a trajectory of the loop's scalar type: what the law
//! tracks and what the recorder writes beside the controlled output.

use crate::scenario::*;
use crate::setup::{err, param, vector};
use crate::shaper::SHAPER_IMPULSES;
use crate::ScenarioError;
use flex_ctrl::laws::cheong_chung_youm::{CartesianPath, CartesianReference};
use flex_ctrl::shaping::ShapedTrajectory;
use flex_ctrl::trajectory::{
    ExponentialReference, Polynomial, Sample, Sinusoid, SpinUp, StraightLine, Trajectory,
};
use flex_dyn::nalgebra::{RealField, SVector};

/// A reference of D components built from the scenario.
#[derive(Debug, Clone, Copy)]
pub enum Reference<T: RealField + Copy, const D: usize> {
    /// A constant set point (at rest).
    SetPoint(SVector<T, D>),
    /// A rest-to-rest polynomial (cubic or quintic).
    Polynomial(Polynomial<T, D>),
    /// A sinusoid per axis.
    Sinusoid(Sinusoid<T, D>),
    /// A straight line (Cartesian paths).
    Line(StraightLine<T, D>),
    /// The two-exponential reference (seed 004).
    Exponential(ExponentialReference<T, D>),
    /// The Kane–Ryan–Banerjee spin-up to a constant rate.
    SpinUp(SpinUp<T, D>),
    /// One of the trajectories above through an input shaper (`reference.shaper`).
    Shaped(ShapedTrajectory<Unshaped<T, D>, T, SHAPER_IMPULSES>),
}

/// The trajectory inside a [`Reference::Shaped`].
#[derive(Debug, Clone, Copy)]
pub enum Unshaped<T: RealField + Copy, const D: usize> {
    /// A rest-to-rest polynomial.
    Polynomial(Polynomial<T, D>),
    /// A sinusoid per axis.
    Sinusoid(Sinusoid<T, D>),
    /// A straight line.
    Line(StraightLine<T, D>),
    /// The two-exponential reference.
    Exponential(ExponentialReference<T, D>),
    /// The spin-up.
    SpinUp(SpinUp<T, D>),
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for Unshaped<T, D> {
    fn sample(&self, t: T) -> Sample<T, D> {
        match self {
            Self::Polynomial(p) => p.sample(t),
            Self::Sinusoid(s) => s.sample(t),
            Self::Line(l) => l.sample(t),
            Self::Exponential(x) => x.sample(t),
            Self::SpinUp(x) => x.sample(t),
        }
    }
    fn sample_stencil(&self, t: T, h: T) -> [Sample<T, D>; 3] {
        match self {
            Self::Polynomial(p) => p.sample_stencil(t, h),
            Self::Sinusoid(s) => s.sample_stencil(t, h),
            Self::Line(l) => l.sample_stencil(t, h),
            Self::Exponential(x) => x.sample_stencil(t, h),
            Self::SpinUp(x) => x.sample_stencil(t, h),
        }
    }
}

impl<T: RealField + Copy, const D: usize> Trajectory<T, D> for Reference<T, D> {
    fn sample(&self, t: T) -> Sample<T, D> {
        match self {
            Self::SetPoint(p) => Sample::at_rest(*p),
            Self::Polynomial(p) => p.sample(t),
            Self::Sinusoid(s) => s.sample(t),
            Self::Line(l) => l.sample(t),
            Self::Exponential(x) => x.sample(t),
            Self::SpinUp(x) => x.sample(t),
            Self::Shaped(x) => x.sample(t),
        }
    }
    fn sample_stencil(&self, t: T, h: T) -> [Sample<T, D>; 3] {
        match self {
            Self::SetPoint(p) => [Sample::at_rest(*p); 3],
            Self::Polynomial(p) => p.sample_stencil(t, h),
            Self::Sinusoid(s) => s.sample_stencil(t, h),
            Self::Line(l) => l.sample_stencil(t, h),
            Self::Exponential(x) => x.sample_stencil(t, h),
            Self::SpinUp(x) => x.sample_stencil(t, h),
            Self::Shaped(x) => x.sample_stencil(t, h),
        }
    }
}

impl<T: RealField + Copy> CartesianPath<T> for Reference<T, 2> {
    fn sample(&self, t: T) -> CartesianReference<T> {
        let s = Trajectory::sample(self, t);
        CartesianReference {
            position_m: s.position(),
            velocity_m_s: s.velocity(),
            acceleration_m_s2: s.acceleration(),
        }
    }
}

const REF: &str = "reference";

/// The scenario's reference, which the controller kind requires.
pub(crate) fn required(s: &Scenario) -> Result<&ReferenceSpec, ScenarioError> {
    s.reference.as_ref().ok_or_else(|| {
        err(
            REF,
            format!("missing: `{}` needs a reference", s.controller.law.kind()),
        )
    })
}

/// The reference of `spec`, through its shaper when it has one; a line without a start point
/// starts at `line_start` (the output at the initial state).
pub(crate) fn build<T: RealField + Copy, const D: usize>(
    spec: &ReferenceSpec,
    line_start: SVector<T, D>,
) -> Result<Reference<T, D>, ScenarioError> {
    let unshaped = build_unshaped(spec, line_start)?;
    let Some(shaper) = spec.shaper() else {
        return Ok(unshaped);
    };
    let modes = match &shaper.modes {
        crate::shaper::ShaperModes::Given(m) => m,
        // `families::build` resolves "model" before anything is built.
        crate::shaper::ShaperModes::Model => {
            return Err(err(
                "reference.shaper.modes",
                "\"model\" must be resolved from the linear analysis first \
                 (shaper::resolve_model_modes)",
            ))
        }
    };
    let inner = match unshaped {
        Reference::Polynomial(p) => Unshaped::Polynomial(p),
        Reference::Sinusoid(s) => Unshaped::Sinusoid(s),
        Reference::Line(l) => Unshaped::Line(l),
        Reference::Exponential(x) => Unshaped::Exponential(x),
        Reference::SpinUp(x) => Unshaped::SpinUp(x),
        Reference::SetPoint(_) | Reference::Shaped(_) => {
            return Err(err("reference.shaper", "a set point has no move to shape"))
        }
    };
    let shaper = crate::shaper::design::<T>(shaper, modes)?;
    Ok(Reference::Shaped(shaper.shape(inner)))
}

fn build_unshaped<T: RealField + Copy, const D: usize>(
    spec: &ReferenceSpec,
    line_start: SVector<T, D>,
) -> Result<Reference<T, D>, ScenarioError> {
    let p = |e| param(REF, e);
    Ok(match spec {
        ReferenceSpec::SetPoint(s) => {
            Reference::SetPoint(vector("reference.position", &s.position)?)
        }
        ReferenceSpec::Quintic(s) | ReferenceSpec::Cubic(s) => {
            let a = vector::<T, D>("reference.start_position", &s.start_position)?;
            let b = vector::<T, D>("reference.end_position", &s.end_position)?;
            let (t0, t1) = (
                crate::setup::c(s.start_time_s),
                crate::setup::c(s.end_time_s),
            );
            let poly = if matches!(spec, ReferenceSpec::Quintic(_)) {
                Polynomial::quintic_rest_to_rest(t0, t1, a, b)
            } else {
                Polynomial::cubic_rest_to_rest(t0, t1, a, b)
            };
            Reference::Polynomial(poly.map_err(p)?)
        }
        ReferenceSpec::Sinusoid(s) => {
            let zeros = vec![0.0; D];
            let off = vector::<T, D>("reference.offset", s.offset.as_deref().unwrap_or(&zeros))?;
            let amp = vector::<T, D>("reference.amplitude", &s.amplitude)?;
            let w = vector::<T, D>(
                "reference.angular_frequency_rad_s",
                &s.angular_frequency_rad_s,
            )?;
            let ph = vector::<T, D>(
                "reference.phase_rad",
                s.phase_rad.as_deref().unwrap_or(&zeros),
            )?;
            Reference::Sinusoid(Sinusoid::new(off, amp, w, ph).map_err(p)?)
        }
        ReferenceSpec::Line(s) => {
            let a = match &s.start_point_m {
                Some(v) => vector::<T, D>("reference.start_point_m", v)?,
                None => line_start,
            };
            let b = vector::<T, D>("reference.end_point_m", &s.end_point_m)?;
            let (t0, t1) = (
                crate::setup::c(s.start_time_s),
                crate::setup::c(s.end_time_s),
            );
            Reference::Line(StraightLine::new(t0, t1, a, b).map_err(p)?)
        }
        ReferenceSpec::Exponential(s) => Reference::Exponential(
            ExponentialReference::new(
                crate::setup::c(s.start_time_s),
                vector::<T, D>("reference.final_value", &s.final_value)?,
                vector::<T, D>("reference.weight_1", &s.weight_1)?,
                crate::setup::c(s.time_constant_1_s),
                vector::<T, D>("reference.weight_2", &s.weight_2)?,
                crate::setup::c(s.time_constant_2_s),
            )
            .map_err(p)?,
        ),
        ReferenceSpec::ExponentialRestToRest(s) => Reference::Exponential(
            ExponentialReference::rest_to_rest(
                crate::setup::c(s.start_time_s),
                vector::<T, D>("reference.start_position", &s.start_position)?,
                vector::<T, D>("reference.end_position", &s.end_position)?,
                crate::setup::c(s.time_constant_1_s),
                crate::setup::c(s.time_constant_2_s),
            )
            .map_err(p)?,
        ),
        ReferenceSpec::SpinUp(s) => Reference::SpinUp(
            SpinUp::new(
                vector::<T, D>("reference.omega_rad_s", &s.omega_rad_s)?,
                SVector::repeat(crate::setup::c(s.ramp_s)),
            )
            // The core names the fields `final_rate_rad_s[i]` and `ramp_s[i]`; the scenario
            // writes `omega_rad_s[i]` and one `ramp_s`.
            .map_err(|e| match e.field {
                "ramp_s" => crate::setup::at("reference.ramp_s".to_string(), e),
                _ => crate::setup::at(
                    format!("reference.omega_rad_s[{}]", e.index.unwrap_or(0)),
                    e,
                ),
            })?,
        ),
    })
}

/// The set point of a regulator, which must be given as `reference.kind = "set_point"`.
pub(crate) fn set_point<T: RealField + Copy, const D: usize>(
    s: &Scenario,
) -> Result<SVector<T, D>, ScenarioError> {
    match required(s)? {
        ReferenceSpec::SetPoint(p) => vector("reference.position", &p.position),
        _ => Err(err(
            "reference.kind",
            format!(
                "`{}` regulates to a set point: the reference must be `set_point`",
                s.controller.law.kind()
            ),
        )),
    }
}
