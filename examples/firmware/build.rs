//! Two jobs at build time:
//!
//! 1. Puts memory.x where cortex-m-rt's link.x finds it (and relinks when it changes).
//! 2. Reads the experiment's numbers from the shipped scenario,
//!    `python/flexarm/scenarios/deluca_siciliano_eq8.toml` (the one definition `simulate`, the
//!    Python wheel and the tests use), and writes them to `$OUT_DIR/scenario.rs` as Rust
//!    constants, which src/main.rs `include!`s. Each f32 constant is written as the TOML's f64
//!    followed by `_f64 as f32`: the same rounding as the std side's f64 → f32 conversion.
//!
//! The firmware runs exactly one shape of experiment — the De Luca–Siciliano law on the
//! `de_luca_siciliano` two-link arm preset, RK4 — so anything in the scenario it cannot honour
//! (another plant, a preset override, another integrator, sensor noise, a law model, an
//! unknown field) fails the build with the field's path, rather than being dropped.
use std::fmt::Write as _;
use std::{env, fs, path::PathBuf};

/// The shipped scenario the firmware runs, relative to this crate.
const SCENARIO: &str = "../../python/flexarm/scenarios/deluca_siciliano_eq8.toml";
/// Joints (actuators) and generalized coordinates of the two-link arm with two modes per link.
const JOINTS: usize = 2;
const COORDINATES: usize = 6;

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={SCENARIO}");

    let text = fs::read_to_string(SCENARIO)
        .unwrap_or_else(|e| fail(&format!("cannot read the shipped scenario {SCENARIO}: {e}")));
    let table: toml::Table = text
        .parse()
        .unwrap_or_else(|e| fail(&format!("{SCENARIO} is not valid TOML: {e}")));
    let experiment = Experiment::from_scenario(&table).unwrap_or_else(|e| fail(&e));
    fs::write(out.join("scenario.rs"), experiment.rust()).expect("write scenario.rs");
}

/// Stops the build with `message` (cargo shows a build script's panic message).
fn fail(message: &str) -> ! {
    panic!("\n\nexamples/firmware: {SCENARIO}: {message}\n\n");
}

/// The numbers of the experiment, as the scenario gives them (f64).
struct Experiment {
    name: String,
    control_rate_hz: f64,
    periods: u64,
    substeps: u64,
    kp: Vec<f64>,
    kd: Vec<f64>,
    gravity_compensation: &'static str,
    set_point: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    torque_limit_nm: Option<Vec<f64>>,
}

type Fields<'a> = &'a toml::Table;

/// Rejects every key of `table` (at `path`) not in `known`.
fn only(table: Fields, path: &str, known: &[&str], why: &str) -> Result<(), String> {
    match table.keys().find(|k| !known.contains(&k.as_str())) {
        None => Ok(()),
        Some(k) => Err(format!(
            "`{}` is not supported by the firmware ({why}); it reads only {}",
            join(path, k),
            known
                .iter()
                .map(|k| format!("`{}`", join(path, k)))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

fn table<'a>(t: Fields<'a>, path: &str, key: &str) -> Result<Option<Fields<'a>>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(toml::Value::Table(x)) => Ok(Some(x)),
        Some(v) => Err(format!("`{}` must be a table, got {v}", join(path, key))),
    }
}

fn required<'a>(t: Fields<'a>, path: &str, key: &str) -> Result<Fields<'a>, String> {
    table(t, path, key)?.ok_or_else(|| format!("`{}` is missing", join(path, key)))
}

fn string<'a>(t: Fields<'a>, path: &str, key: &str) -> Result<Option<&'a str>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s)),
        Some(v) => Err(format!("`{}` must be a string, got {v}", join(path, key))),
    }
}

/// A finite number (TOML float or integer).
fn number(path: &str, v: &toml::Value) -> Result<f64, String> {
    let x = match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        _ => return Err(format!("`{path}` must be a number, got {v}")),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("`{path}` must be finite, got {x}"))
    }
}

fn required_number(t: Fields, path: &str, key: &str) -> Result<f64, String> {
    let v = t
        .get(key)
        .ok_or_else(|| format!("`{}` is missing", join(path, key)))?;
    number(&join(path, key), v)
}

/// A list of exactly `len` finite numbers, if present.
fn vector(t: Fields, path: &str, key: &str, len: usize) -> Result<Option<Vec<f64>>, String> {
    let p = join(path, key);
    match t.get(key) {
        None => Ok(None),
        Some(toml::Value::Array(a)) => {
            if a.len() != len {
                return Err(format!("`{p}` must hold {len} values, got {}", a.len()));
            }
            a.iter()
                .enumerate()
                .map(|(i, v)| number(&format!("{p}[{i}]"), v))
                .collect::<Result<Vec<_>, _>>()
                .map(Some)
        }
        Some(v) => Err(format!("`{p}` must be a list of {len} numbers, got {v}")),
    }
}

fn required_vector(t: Fields, path: &str, key: &str, len: usize) -> Result<Vec<f64>, String> {
    vector(t, path, key, len)?.ok_or_else(|| format!("`{}` is missing", join(path, key)))
}

/// `key` must be `want` (`default` when absent).
fn expect(
    t: Fields,
    path: &str,
    key: &str,
    want: &str,
    default: Option<&str>,
    why: &str,
) -> Result<(), String> {
    match string(t, path, key)?.or(default) {
        Some(got) if got == want => Ok(()),
        Some(got) => Err(format!(
            "`{}` must be \"{want}\" for the firmware ({why}), got \"{got}\"",
            join(path, key)
        )),
        None => Err(format!(
            "`{}` is missing (the firmware needs \"{want}\")",
            join(path, key)
        )),
    }
}

impl Experiment {
    fn from_scenario(s: Fields) -> Result<Self, String> {
        only(
            s,
            "",
            &[
                "name",
                "description",
                "duration_s",
                "control_rate_hz",
                "substeps",
                "integrator",
                "plant",
                "controller",
                "reference",
                "initial_state",
                "actuator",
                "metrics",
                "validation",
            ],
            "sensor noise and any other option would change the experiment",
        )?;
        let name = string(s, "", "name")?
            .unwrap_or("deluca_siciliano_eq8")
            .to_owned();

        // Timing, as `flexarm::setup::Setup` computes it.
        let control_rate_hz = required_number(s, "", "control_rate_hz")?;
        if control_rate_hz <= 0.0 {
            return Err(format!(
                "`control_rate_hz` must be > 0, got {control_rate_hz}"
            ));
        }
        let duration_s = required_number(s, "", "duration_s")?;
        let periods = (duration_s * control_rate_hz).round();
        if !(1.0..=u32::MAX as f64).contains(&periods) {
            return Err(format!(
                "`duration_s` × `control_rate_hz` = {duration_s} × {control_rate_hz} must round to \
                 1 ..= {} control periods, got {periods}",
                u32::MAX
            ));
        }
        let substeps = match s.get("substeps") {
            None => 1,
            Some(toml::Value::Integer(n)) if *n >= 1 => *n as u64,
            Some(v) => return Err(format!("`substeps` must be an integer ≥ 1, got {v}")),
        };
        expect(
            s,
            "",
            "integrator",
            "rk4",
            Some("rk4"),
            "it runs flex_dyn::Method::Rk4 only",
        )?;

        // The plant: the preset exactly, since the firmware builds the arm from
        // `FlexibleArmParams::de_luca_siciliano()`.
        let plant = required(s, "", "plant")?;
        let preset_only =
            "it builds the arm from FlexibleArmParams::de_luca_siciliano(), without overrides";
        expect(plant, "plant", "kind", "flexible_arm", None, preset_only)?;
        expect(
            plant,
            "plant",
            "preset",
            "de_luca_siciliano",
            None,
            preset_only,
        )?;
        only(plant, "plant", &["kind", "preset"], preset_only)?;

        // The law.
        let controller = required(s, "", "controller")?;
        let law = "it runs the De Luca–Siciliano law on the plant's own model";
        expect(
            controller,
            "controller",
            "kind",
            "deluca_siciliano",
            None,
            law,
        )?;
        only(
            controller,
            "controller",
            &["kind", "kp", "kd", "gravity_compensation"],
            law,
        )?;
        let kp = required_vector(controller, "controller", "kp", JOINTS)?;
        let kd = required_vector(controller, "controller", "kd", JOINTS)?;
        let gravity_compensation =
            match string(controller, "controller", "gravity_compensation")?.unwrap_or("constant") {
                "constant" => "Constant",
                "configuration" => "Configuration",
                other => {
                    return Err(format!(
                        "`controller.gravity_compensation` must be \"constant\" or \
                         \"configuration\", got \"{other}\""
                    ))
                }
            };

        // The set point.
        let reference = required(s, "", "reference")?;
        let set_point = "the law regulates to a constant θ_des";
        expect(reference, "reference", "kind", "set_point", None, set_point)?;
        only(reference, "reference", &["kind", "position"], set_point)?;
        let set_point = required_vector(reference, "reference", "position", JOINTS)?;

        // The start state (zeros where not given).
        let (q, qd) = match table(s, "", "initial_state")? {
            None => (None, None),
            Some(i) => {
                only(i, "initial_state", &["q", "qd"], "a state is q and qd")?;
                (
                    vector(i, "initial_state", "q", COORDINATES)?,
                    vector(i, "initial_state", "qd", COORDINATES)?,
                )
            }
        };

        // Actuator limits, if any.
        let torque_limit_nm = match table(s, "", "actuator")? {
            None => None,
            Some(a) => {
                only(
                    a,
                    "actuator",
                    &["torque_limit_nm"],
                    "the limits are symmetric bounds",
                )?;
                let l = required_vector(a, "actuator", "torque_limit_nm", JOINTS)?;
                if let Some((i, x)) = l.iter().enumerate().find(|(_, x)| **x <= 0.0) {
                    return Err(format!(
                        "`actuator.torque_limit_nm[{i}]` must be > 0, got {x}"
                    ));
                }
                Some(l)
            }
        };

        Ok(Self {
            name,
            control_rate_hz,
            periods: periods as u64,
            substeps,
            kp,
            kd,
            gravity_compensation,
            set_point,
            q: q.unwrap_or_else(|| vec![0.0; COORDINATES]),
            qd: qd.unwrap_or_else(|| vec![0.0; COORDINATES]),
            torque_limit_nm,
        })
    }

    /// The constants, as Rust source.
    fn rust(&self) -> String {
        let mut r = String::new();
        let mut line = |s: String| {
            r.push_str(&s);
            r.push('\n');
        };
        line(format!(
            "// Generated by examples/firmware/build.rs from {}; do not edit.\n",
            SCENARIO.trim_start_matches("../../")
        ));
        line(format!(
            "/// The shipped scenario these numbers come from.\npub const SCENARIO_NAME: &str = {:?};",
            self.name
        ));
        line(format!(
            "/// What the run is, for the first line of the output.\npub const DESCRIPTION: &str = {:?};",
            format!(
                "{}: {} control periods at {} Hz, {} RK4 sub-steps",
                self.name,
                self.periods,
                self.control_rate_hz,
                self.substeps
            )
        ));
        line(format!(
            "/// Control period (s): 1 / control_rate_hz = 1 / {:?}.\npub const CONTROL_PERIOD_S: f32 = {};",
            self.control_rate_hz,
            f32_literal(1.0 / self.control_rate_hz)
        ));
        line(format!(
            "/// Control periods: round(duration_s · control_rate_hz).\npub const PERIODS: u32 = {};",
            self.periods
        ));
        line(format!(
            "/// Plant sub-steps per control period.\npub const SUBSTEPS: usize = {};",
            self.substeps
        ));
        line("/// The integrator (the build accepts only `rk4`).\npub const METHOD: flex_dyn::Method = flex_dyn::Method::Rk4;".into());
        line(format!(
            "/// K_P diagonal (N m/rad).\npub const KP: [f32; {JOINTS}] = {};",
            f32_array(&self.kp)
        ));
        line(format!(
            "/// K_D diagonal (N m s/rad).\npub const KD: [f32; {JOINTS}] = {};",
            f32_array(&self.kd)
        ));
        line(format!(
            "/// The gravity term of the law.\npub const GRAVITY_COMPENSATION: \
             flex_ctrl::laws::deluca_siciliano::GravityCompensation = \
             flex_ctrl::laws::deluca_siciliano::GravityCompensation::{};",
            self.gravity_compensation
        ));
        line(format!(
            "/// The set point θ_des (rad).\npub const SET_POINT: [f32; {JOINTS}] = {};",
            f32_array(&self.set_point)
        ));
        line(format!(
            "/// Initial generalized coordinates.\npub const Q0: [f32; {COORDINATES}] = {};",
            f32_array(&self.q)
        ));
        line(format!(
            "/// Initial generalized rates.\npub const QD0: [f32; {COORDINATES}] = {};",
            f32_array(&self.qd)
        ));
        line(format!(
            "/// Symmetric actuator limits (N m), if the scenario has any.\n\
             pub const TORQUE_LIMIT_NM: Option<[f32; {JOINTS}]> = {};",
            match &self.torque_limit_nm {
                None => "None".to_owned(),
                Some(l) => format!("Some({})", f32_array(l)),
            }
        ));
        r
    }
}

/// `x` rounded to f32 the way the std side converts it (`as f32`), as a Rust expression: the
/// f64 in its shortest round-trip form, then the cast.
fn f32_literal(x: f64) -> String {
    format!("{x:?}_f64 as f32")
}

fn f32_array(v: &[f64]) -> String {
    let mut s = String::from("[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        write!(s, "{}", f32_literal(*x)).expect("write to a String");
    }
    s.push(']');
    s
}
