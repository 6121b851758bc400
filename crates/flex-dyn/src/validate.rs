//! Parameter checks shared by every model constructor.

use crate::ParamError;
use nalgebra::RealField;

fn as_f64<T: RealField + Copy>(value: T) -> f64 {
    value.to_subset().unwrap_or(f64::NAN)
}

/// Where a parameter lives, for the error message: `group[index].field`.
#[derive(Clone, Copy)]
pub(crate) struct Field {
    pub group: &'static str,
    pub index: Option<usize>,
    pub name: &'static str,
}

impl Field {
    pub const fn top(name: &'static str) -> Self {
        Self {
            group: "",
            index: None,
            name,
        }
    }
    pub const fn at(group: &'static str, index: usize, name: &'static str) -> Self {
        Self {
            group,
            index: Some(index),
            name,
        }
    }
    fn error<T: RealField + Copy>(self, requirement: &'static str, value: T) -> ParamError {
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
pub(crate) fn finite<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(field.error("must be finite", value))
    }
}

/// Rejects values that are not finite or not strictly positive (masses, lengths, stiffness).
pub(crate) fn positive<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    let value = finite(field, value)?;
    if value > T::zero() {
        Ok(value)
    } else {
        Err(field.error("must be > 0", value))
    }
}

/// Rejects values that are not finite or negative (damping, friction, optional inertias).
pub(crate) fn non_negative<T: RealField + Copy>(field: Field, value: T) -> Result<T, ParamError> {
    let value = finite(field, value)?;
    if value >= T::zero() {
        Ok(value)
    } else {
        Err(field.error("must be >= 0", value))
    }
}
