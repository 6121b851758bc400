//! Parameter checks shared by every constructor of the workspace (models here, laws and
//! trajectories in flex-ctrl), so every rejection reads alike: `group[index].field: rule, got v`.

use crate::ParamError;
use nalgebra::RealField;

/// `value` as f64 for error reports (NaN if it has none).
pub(crate) fn as_f64<T: RealField + Copy>(value: T) -> f64 {
    value.to_subset().unwrap_or(f64::NAN)
}

/// Where a parameter lives, for the error message: `group[index].field`.
#[derive(Clone, Copy)]
pub struct Field {
    /// Collection the field belongs to (`"links"`), or empty for a top-level field.
    pub group: &'static str,
    /// Element index within the group, or the axis of a vector field.
    pub index: Option<usize>,
    /// Field name.
    pub name: &'static str,
}

impl Field {
    /// A top-level field.
    pub const fn top(name: &'static str) -> Self {
        Self {
            group: "",
            index: None,
            name,
        }
    }
    /// Field `name` of element `index` of `group`.
    pub const fn at(group: &'static str, index: usize, name: &'static str) -> Self {
        Self {
            group,
            index: Some(index),
            name,
        }
    }
    /// The error for this field breaking `requirement` with `value`.
    pub fn error<T: RealField + Copy>(self, requirement: &'static str, value: T) -> ParamError {
        ParamError {
            field: self.name,
            index: self.index,
            group: self.group,
            requirement,
            value: as_f64(value),
        }
    }
}

/// Rejects NaN and ±∞.
pub fn finite<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(field.error("must be finite", value))
    }
}

/// Rejects values that are not finite or not strictly positive (masses, lengths, stiffness).
pub fn positive<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    let value = finite(field, value)?;
    if value > T::zero() {
        Ok(value)
    } else {
        Err(field.error("must be > 0", value))
    }
}

/// Rejects values that are not finite or negative (damping, friction, optional inertias).
pub fn non_negative<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    let value = finite(field, value)?;
    if value >= T::zero() {
        Ok(value)
    } else {
        Err(field.error("must be >= 0", value))
    }
}

/// Applies the scalar `rule` to every axis of `value`, naming the first bad axis as `index`.
fn each_axis<T: RealField + Copy, const D: usize>(
    name: &'static str,
    value: &nalgebra::SVector<T, D>,
    rule: fn(Field, T) -> Result<T, ParamError>,
) -> Result<(), ParamError> {
    for (axis, v) in value.iter().enumerate() {
        rule(
            Field {
                group: "",
                index: Some(axis),
                name,
            },
            *v,
        )?;
    }
    Ok(())
}

/// Rejects a vector with any entry NaN or ±∞; the error's `index` is the first bad axis.
pub fn finite_axes<T: RealField + Copy, const D: usize>(
    name: &'static str,
    value: &nalgebra::SVector<T, D>,
) -> Result<(), ParamError> {
    each_axis(name, value, finite)
}

/// Rejects a vector with any entry not finite or negative; `index` is the first bad axis
/// (non-finite entries are reported before negative ones, as a caller scanning for NaN expects).
pub fn non_negative_axes<T: RealField + Copy, const D: usize>(
    name: &'static str,
    value: &nalgebra::SVector<T, D>,
) -> Result<(), ParamError> {
    finite_axes(name, value)?;
    each_axis(name, value, non_negative)
}

/// Rejects a vector with any entry not finite or not strictly positive (gains, limits).
pub fn positive_axes<T: RealField + Copy, const D: usize>(
    name: &'static str,
    value: &nalgebra::SVector<T, D>,
) -> Result<(), ParamError> {
    finite_axes(name, value)?;
    each_axis(name, value, positive)
}
