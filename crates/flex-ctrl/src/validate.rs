//! Parameter checks for flex-ctrl constructors, reported as [`flex_dyn::ParamError`].
//!
//! The rules themselves live in `flex_dyn::validate`, so messages read alike whichever crate
//! rejected the value; this module adds the trajectory-specific time-interval check.

use flex_dyn::validate::Field;
use flex_dyn::ParamError;
use nalgebra::RealField;

/// The error for top-level field `field` (or axis `index` of it) breaking `requirement`.
pub(crate) fn error<T: RealField + Copy>(
    field: &'static str,
    index: Option<usize>,
    requirement: &'static str,
    value: T,
) -> ParamError {
    Field {
        group: "",
        index,
        name: field,
    }
    .error(requirement, value)
}

pub(crate) use flex_dyn::validate::{finite_axes, non_negative_axes};

/// Rejects NaN and ±∞ in the top-level field `field`.
pub(crate) fn finite<T: RealField + Copy>(field: &'static str, value: T) -> Result<T, ParamError> {
    flex_dyn::validate::finite(Field::top(field), value)
}

/// Rejects values that are not finite or not strictly positive (time constants).
pub(crate) fn positive<T: RealField + Copy>(
    field: &'static str,
    value: T,
) -> Result<T, ParamError> {
    flex_dyn::validate::positive(Field::top(field), value)
}

/// Checks `start_time_s` and `end_time_s` are finite with `end_time_s > start_time_s` and a
/// finite difference; returns the duration `end_time_s − start_time_s`.
pub(crate) fn time_interval<T: RealField + Copy>(
    start_time_s: T,
    end_time_s: T,
) -> Result<T, ParamError> {
    finite("start_time_s", start_time_s)?;
    finite("end_time_s", end_time_s)?;
    // Both ends are finite, so the difference is never NaN.
    let duration = end_time_s - start_time_s;
    if duration <= T::zero() {
        return Err(error(
            "end_time_s",
            None,
            "must be > start_time_s",
            end_time_s,
        ));
    }
    if !duration.is_finite() {
        return Err(error(
            "end_time_s",
            None,
            "must be within a finite duration of start_time_s",
            end_time_s,
        ));
    }
    Ok(duration)
}
