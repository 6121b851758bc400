//! The one preset mechanism of every plant family: each parameter is the scenario's value if
//! given, else the named preset's, else the family's default; a parameter with none of the
//! three is a "missing field" error at its path.

use crate::setup::err;
use crate::ScenarioError;

/// A family's presets: (name, constructor of the preset's parameters).
pub type Presets<P> = &'static [(&'static str, fn() -> P)];

/// A plant section being resolved at `path` against an optional preset `P`.
pub(crate) struct Merge<'a, P> {
    path: &'a str,
    preset: Option<P>,
}

impl<'a, P: Clone> Merge<'a, P> {
    /// Looks `name` up in the family's `presets` (name, constructor); `None` is "no preset".
    pub(crate) fn new(
        path: &'a str,
        kind: &str,
        name: Option<&str>,
        presets: Presets<P>,
    ) -> Result<Self, ScenarioError> {
        let preset = match name {
            None => None,
            Some(n) => match presets.iter().find(|(k, _)| *k == n) {
                Some((_, make)) => Some(make()),
                None => {
                    let names: Vec<&str> = presets.iter().map(|(k, _)| *k).collect();
                    return Err(err(
                        format!("{path}.preset"),
                        format!(
                            "unknown preset `{n}` of `{kind}`, expected one of {}",
                            names.join(", ")
                        ),
                    ));
                }
            },
        };
        Ok(Self { path, preset })
    }

    /// `given`, else the preset's value (`from_preset`), else `default`; missing otherwise.
    pub(crate) fn pick<V>(
        &self,
        name: &str,
        given: Option<V>,
        from_preset: impl FnOnce(&P) -> V,
        default: Option<V>,
    ) -> Result<V, ScenarioError> {
        given
            .or_else(|| self.preset.as_ref().map(from_preset))
            .or(default)
            .ok_or_else(|| {
                err(
                    format!("{}.{name}", self.path),
                    "missing field (required when no preset is given)",
                )
            })
    }
}
