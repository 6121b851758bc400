//! Error types: parameter validation at construction, and failures on the step path.

use core::fmt;

/// A model or controller parameter that is not physical.
///
/// Displayed as `links[1].length_m: must be > 0, got -0.5`, naming the field (and the index
/// for per-link or per-joint parameters) and the offending value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamError {
    /// Field name as written in the parameter struct, e.g. `"length_m"`.
    pub field: &'static str,
    /// Index of the link/joint/mode the field belongs to, if the parameter is per-element.
    pub index: Option<usize>,
    /// Name of the per-element collection, e.g. `"links"`; empty for top-level fields.
    pub group: &'static str,
    /// The rule that was broken, e.g. `"must be > 0"`.
    pub requirement: &'static str,
    /// The rejected value (converted to f64 for reporting).
    pub value: f64,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.group.is_empty(), self.index) {
            (false, Some(i)) => write!(f, "{}[{}].{}", self.group, i, self.field)?,
            (false, None) => write!(f, "{}.{}", self.group, self.field)?,
            (true, Some(i)) => write!(f, "{}[{}]", self.field, i)?,
            (true, None) => write!(f, "{}", self.field)?,
        }
        write!(f, ": {}, got {}", self.requirement, self.value)
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ParamError {}

/// A failure while evaluating the dynamics on the step path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DynamicsError {
    /// The mass matrix was not positive definite at the current state (typically because the
    /// state is no longer finite): a pivot of its factorization was not positive.
    MassMatrixNotPositiveDefinite,
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MassMatrixNotPositiveDefinite => {
                write!(f, "mass matrix not positive definite (state not finite?)")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DynamicsError {}
