//! Scenario schema and parsing: TOML text, JSON text or a `serde_json::Value` (what a Python
//! dict becomes) → [`Scenario`], with every error naming the field path and the bad value.
//!
//! Sections with a `kind` are dispatched here rather than by serde's internally tagged enums,
//! which buffer their content and so lose the path below the section; each variant is then
//! deserialized with `serde_path_to_error`, and unknown fields are denied at every level.

pub(crate) mod merge;
mod schema;

pub use merge::Presets;
pub use schema::*;

use crate::ScenarioError;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

/// Largest number of recorded samples (rows) of one run: with up to 6 coordinates a row holds
/// about 25 f64, so the cap bounds a result near 200 MB however long `duration_s` is.
pub const MAX_SAMPLES: usize = 1_000_000;
/// Largest number of plant sub-steps per control period.
pub const MAX_SUBSTEPS: usize = 10_000;
/// Slowest accepted control rate (Hz).
pub const MIN_RATE_HZ: f64 = 1.0;
/// Fastest accepted control rate (Hz).
pub const MAX_RATE_HZ: f64 = 100_000.0;

fn err(path: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        path: path.into(),
        message: message.into(),
    }
}

fn join(prefix: &str, path: &str) -> String {
    match (prefix.is_empty(), path.is_empty()) {
        (true, _) => path.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) if path.starts_with('[') => format!("{prefix}{path}"),
        (false, false) => format!("{prefix}.{path}"),
    }
}

impl Scenario {
    /// Parses JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        let value: Value =
            serde_json::from_str(text).map_err(|e| err("", format!("invalid JSON: {e}")))?;
        Self::from_value(value)
    }

    /// Parses TOML text. NaN and infinite values are rejected with their path.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| {
            err("", format!("invalid TOML: {}", e.message().trim())).with_span(text, e.span())
        })?;
        non_finite_toml("", &toml::Value::Table(table.clone()))?;
        let value =
            serde_json::to_value(&table).map_err(|e| err("", format!("invalid TOML: {e}")))?;
        Self::from_value(value)
    }

    /// Builds a scenario from a JSON-like value (the Python binding's dicts).
    pub fn from_value(value: Value) -> Result<Self, ScenarioError> {
        nulls("", &value)?;
        let Value::Object(mut top) = value else {
            return Err(err(
                "",
                format!(
                    "a scenario must be a table/object, got {}",
                    describe(&value)
                ),
            ));
        };
        let plant = top
            .remove("plant")
            .ok_or_else(|| err("plant", "missing field"))?;
        let controller = top
            .remove("controller")
            .ok_or_else(|| err("controller", "missing field"))?;
        let reference = top.remove("reference");
        let rest: TopLevel = typed(Value::Object(top), "")?;
        let plant = parse_plant(plant, "plant", None)?;
        let controller = parse_controller(controller, plant.kind())?;
        let reference = reference
            .map(|r| parse_reference(r, "reference"))
            .transpose()?;
        Ok(Self {
            name: rest.name,
            description: rest.description,
            plant,
            controller,
            reference,
            initial_state: rest.initial_state,
            control_rate_hz: rest.control_rate_hz,
            substeps: rest.substeps,
            integrator: rest.integrator,
            duration_s: rest.duration_s,
            actuator: rest.actuator,
            sensors: rest.sensors,
            estimator: rest.estimator,
            metrics: rest.metrics,
            disturbance: rest.disturbance,
            validation: rest.validation,
        })
    }

    /// The scenario as a JSON value (the inverse of [`Scenario::from_value`]).
    pub fn to_value(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }
}

impl<'de> serde::Deserialize<'de> for Scenario {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Self::from_value(v).map_err(serde::de::Error::custom)
    }
}

trait WithSpan {
    fn with_span(self, text: &str, span: Option<std::ops::Range<usize>>) -> Self;
}

impl WithSpan for ScenarioError {
    fn with_span(mut self, text: &str, span: Option<std::ops::Range<usize>>) -> Self {
        if let Some(r) = span {
            let start = r.start.min(text.len());
            let line = text.as_bytes()[..start]
                .iter()
                .filter(|b| **b == b'\n')
                .count()
                + 1;
            self.message = format!("{} (line {line})", self.message);
        }
        self
    }
}

fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("boolean {b}"),
        Value::Number(n) => format!("number {n}"),
        Value::String(s) => format!("string {s:?}"),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "a table".into(),
    }
}

/// serde_json::Value has no NaN: TOML `nan`/`inf` would become null, so find them first.
fn non_finite_toml(path: &str, v: &toml::Value) -> Result<(), ScenarioError> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => {
            Err(err(path, format!("must be finite, got {x}")))
        }
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| non_finite_toml(&format!("{path}[{i}]"), x)),
        toml::Value::Table(t) => t
            .iter()
            .try_for_each(|(k, x)| non_finite_toml(&join(path, k), x)),
        _ => Ok(()),
    }
}

/// Nulls are never valid (a Python NaN or None, a JSON null): reject them with their path
/// rather than let an optional field silently take its default.
fn nulls(path: &str, v: &Value) -> Result<(), ScenarioError> {
    match v {
        Value::Null => Err(err(
            path,
            "must be a finite number or a value, got null (NaN, infinity or None?)",
        )),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| nulls(&format!("{path}[{i}]"), x)),
        Value::Object(m) => m.iter().try_for_each(|(k, x)| nulls(&join(path, k), x)),
        _ => Ok(()),
    }
}

/// Deserializes `value` into `T`, reporting the path below `prefix`.
pub(crate) fn typed<T: DeserializeOwned>(value: Value, prefix: &str) -> Result<T, ScenarioError> {
    serde_path_to_error::deserialize::<_, T>(value).map_err(|e| {
        let inner = e.path().to_string();
        let inner = if inner == "." { String::new() } else { inner };
        let message = e.into_inner().to_string();
        let mut path = join(prefix, &inner);
        // serde reports a missing or unknown field at the enclosing table: name the field.
        for marker in ["missing field `", "unknown field `"] {
            if let Some(rest) = message.strip_prefix(marker) {
                if let Some(field) = rest.split('`').next() {
                    if !path.ends_with(field) {
                        path = join(&path, field);
                    }
                }
            }
        }
        err(path, message)
    })
}

/// Splits `kind` off a tagged section.
fn split_kind(
    value: Value,
    path: &str,
    default_kind: Option<&str>,
) -> Result<(String, Map<String, Value>), ScenarioError> {
    let Value::Object(mut map) = value else {
        return Err(err(
            path,
            format!("must be a table, got {}", describe(&value)),
        ));
    };
    let kind = match map.remove("kind") {
        Some(Value::String(s)) => s,
        Some(other) => {
            return Err(err(
                join(path, "kind"),
                format!("must be a string, got {}", describe(&other)),
            ))
        }
        None => match default_kind {
            Some(k) => k.to_string(),
            None => return Err(err(join(path, "kind"), "missing field `kind`")),
        },
    };
    Ok((kind, map))
}

fn unknown_kind(path: &str, kind: &str, expected: &[&str]) -> ScenarioError {
    err(
        join(path, "kind"),
        format!(
            "unknown kind `{kind}`, expected one of {}",
            expected
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    )
}

/// Plant kinds.
pub const PLANT_KINDS: &[&str] = &[
    "flexible_arm",
    "two_segment",
    "single_link_elastic_joint",
    "two_link_elastic_joint",
];
/// Controller kinds.
pub const CONTROLLER_KINDS: &[&str] = &[
    "deluca_siciliano",
    "cheong_chung_youm",
    "linear_regulator",
    "direct_regulator",
    "indirect_regulator",
    "mixed_regulator",
    "inversion",
    "feliu_nested_loops",
    "feliu_joint_pd",
    "feliu_joint_pid",
    "elastic_joint_rigid",
    "spong_composite",
    "robust_composite",
    "open_loop",
    "state_feedback",
    "joint_pd",
    "prescribed",
];
/// Reference kinds.
pub const REFERENCE_KINDS: &[&str] = &[
    "set_point",
    "quintic",
    "cubic",
    "sinusoid",
    "line",
    "exponential",
    "exponential_rest_to_rest",
    "spin_up",
];

fn parse_plant(
    value: Value,
    path: &str,
    default_kind: Option<&str>,
) -> Result<PlantSpec, ScenarioError> {
    let (kind, map) = split_kind(value, path, default_kind)?;
    let v = Value::Object(map);
    Ok(match kind.as_str() {
        "flexible_arm" => PlantSpec::FlexibleArm(typed(v, path)?),
        "two_segment" => PlantSpec::TwoSegment(typed(v, path)?),
        "single_link_elastic_joint" => PlantSpec::SingleLinkElasticJoint(typed(v, path)?),
        "two_link_elastic_joint" => PlantSpec::TwoLinkElasticJoint(typed(v, path)?),
        other => return Err(unknown_kind(path, other, PLANT_KINDS)),
    })
}

fn parse_controller(value: Value, plant_kind: &str) -> Result<ControllerSection, ScenarioError> {
    let path = "controller";
    let (kind, mut map) = split_kind(value, path, None)?;
    let model = map
        .remove("model")
        .map(|m| parse_plant(m, "controller.model", Some(plant_kind)))
        .transpose()?;
    if let Some(m) = &model {
        if m.kind() != plant_kind {
            return Err(err(
                "controller.model.kind",
                format!(
                    "must be the plant's kind `{plant_kind}`, got `{}`",
                    m.kind()
                ),
            ));
        }
    }
    let v = Value::Object(map);
    let law = match kind.as_str() {
        "deluca_siciliano" => ControllerSpec::DelucaSiciliano(typed(v, path)?),
        "cheong_chung_youm" => ControllerSpec::CheongChungYoum(typed(v, path)?),
        "linear_regulator" => ControllerSpec::LinearRegulator(typed(v, path)?),
        "direct_regulator" => ControllerSpec::DirectRegulator(typed(v, path)?),
        "indirect_regulator" => ControllerSpec::IndirectRegulator(typed(v, path)?),
        "mixed_regulator" => ControllerSpec::MixedRegulator(typed(v, path)?),
        "inversion" => ControllerSpec::Inversion(typed(v, path)?),
        "feliu_nested_loops" => ControllerSpec::FeliuNestedLoops(typed(v, path)?),
        "feliu_joint_pd" => ControllerSpec::FeliuJointPd(typed(v, path)?),
        "feliu_joint_pid" => ControllerSpec::FeliuJointPid(typed(v, path)?),
        "elastic_joint_rigid" => ControllerSpec::ElasticJointRigid(typed(v, path)?),
        "spong_composite" => ControllerSpec::SpongComposite(typed(v, path)?),
        "robust_composite" => ControllerSpec::RobustComposite(typed(v, path)?),
        "open_loop" => ControllerSpec::OpenLoop(typed(v, path)?),
        "state_feedback" => ControllerSpec::StateFeedback(typed(v, path)?),
        "joint_pd" => ControllerSpec::JointPd(typed(v, path)?),
        "prescribed" => ControllerSpec::Prescribed(typed(v, path)?),
        other => return Err(unknown_kind(path, other, CONTROLLER_KINDS)),
    };
    Ok(ControllerSection { law, model })
}

fn parse_reference(value: Value, path: &str) -> Result<ReferenceSpec, ScenarioError> {
    let (kind, mut map) = split_kind(value, path, None)?;
    let shaper = map.remove("shaper");
    if shaper.is_some() && kind == "set_point" {
        return Err(err(
            join(path, "shaper"),
            "a set point has no move to shape: give the move as a trajectory (`quintic`, \
             `cubic`, …) and shape that",
        ));
    }
    let shaper = shaper.map(crate::shaper::parse).transpose()?;
    let v = Value::Object(map);
    let mut spec = match kind.as_str() {
        "set_point" => ReferenceSpec::SetPoint(typed(v, path)?),
        "quintic" => ReferenceSpec::Quintic(typed(v, path)?),
        "cubic" => ReferenceSpec::Cubic(typed(v, path)?),
        "sinusoid" => ReferenceSpec::Sinusoid(typed(v, path)?),
        "line" => ReferenceSpec::Line(typed(v, path)?),
        "exponential" => ReferenceSpec::Exponential(typed(v, path)?),
        "exponential_rest_to_rest" => ReferenceSpec::ExponentialRestToRest(typed(v, path)?),
        "spin_up" => ReferenceSpec::SpinUp(typed(v, path)?),
        other => return Err(unknown_kind(path, other, REFERENCE_KINDS)),
    };
    spec.set_shaper(shaper);
    Ok(spec)
}
