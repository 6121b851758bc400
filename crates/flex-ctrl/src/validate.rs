//! Parameter checks for flex-ctrl constructors, reported as [`flex_dyn::ParamError`].
//!
//! flex-dyn keeps its own checks crate-private, so the few rules the trajectories and laws need
//! are restated here with the same wording (`"must be finite"`, `"must be > 0"`, …), so that
//! messages read alike whichever crate rejected the value.

use flex_dyn::ParamError;
use nalgebra::{RealField, SVector};

fn as_f64<T: RealField + Copy>(value: T) -> f64 {
    value.to_subset().unwrap_or(f64::NAN)
}

/// The error for top-level field `field` (or axis `index` of it) breaking `requirement`.
pub(crate) fn error<T: RealField + Copy>(
    field: &'static str,
    index: Option<usize>,
    requirement: &'static str,
    value: T,
) -> ParamError {
    ParamError {
        field,
        index,
        group: "",
        requirement,
        value: as_f64(value),
    }
}

/// Rejects NaN and ±∞.
pub(crate) fn finite<T: RealField + Copy>(field: &'static str, value: T) -> Result<T, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(error(field, None, "must be finite", value))
    }
}

/// Rejects values that are not finite or not strictly positive (time constants).
pub(crate) fn positive<T: RealField + Copy>(
    field: &'static str,
    value: T,
) -> Result<T, ParamError> {
    let value = finite(field, value)?;
    if value > T::zero() {
        Ok(value)
    } else {
        Err(error(field, None, "must be > 0", value))
    }
}

/// Rejects a vector with any entry NaN or ±∞; the error's `index` is the first bad axis.
pub(crate) fn finite_axes<T: RealField + Copy, const D: usize>(
    field: &'static str,
    value: &SVector<T, D>,
) -> Result<(), ParamError> {
    match value.iter().position(|v| !v.is_finite()) {
        Some(axis) => Err(error(field, Some(axis), "must be finite", value[axis])),
        None => Ok(()),
    }
}

/// Rejects a vector with any entry not finite or negative; `index` is the first bad axis.
pub(crate) fn non_negative_axes<T: RealField + Copy, const D: usize>(
    field: &'static str,
    value: &SVector<T, D>,
) -> Result<(), ParamError> {
    finite_axes(field, value)?;
    match value.iter().position(|v| *v < T::zero()) {
        Some(axis) => Err(error(field, Some(axis), "must be >= 0", value[axis])),
        None => Ok(()),
    }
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
