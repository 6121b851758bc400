//! The design half of the firmwares' design/runtime split, for their build scripts (host, std;
//! feature `build`):
//!
//! 1. [`Experiment::read`]: the shipped scenario `deluca_siciliano_eq8`
//!    (`python/flexarm/scenarios/deluca_siciliano_eq8.toml`, the one definition `simulate`, the
//!    Python wheel and the tests use), read field by field. The firmwares run exactly one shape
//!    of experiment — eq. 8 on the `de_luca_siciliano` two-link arm preset, RK4 — so anything
//!    in the scenario they cannot honour (another plant, a preset override, another
//!    integrator, sensor noise, eq. 30, an unknown field) fails the build with the field's
//!    path, rather than being dropped.
//! 2. [`Experiment::eq8`]: the law's design on the `f64` model (`DeLucaSiciliano::new`): eq. 9's
//!    δ_des and the feedforward g_θ(θ_des, δ_des). The device gets only the numbers
//!    (`DeLucaSicilianoRuntime::from_parts`): it runs no modal analysis and no static solve
//!    for the law.
//! 3. [`Constants`]: the Rust source of the constants a firmware `include!`s. Each f32 is
//!    written as the f64 followed by `_f64 as f32`: the same rounding as the std side's
//!    f64 → f32 conversion.
use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, GravityCompensation};
use flex_ctrl::TorqueLimits;
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use std::fmt::Write as _;
use std::path::Path;

/// The shipped scenario the firmwares run (its `name`).
pub const SCENARIO: &str = "deluca_siciliano_eq8";
/// Its file, relative to a firmware crate (both sit in `examples/`).
pub const SCENARIO_FILE: &str = "../../python/flexarm/scenarios/deluca_siciliano_eq8.toml";
/// Joints (actuators) and generalized coordinates of the two-link arm with two modes per link.
pub const JOINTS: usize = 2;
/// Generalized coordinates (θ₁, θ₂, δ₁₁, δ₁₂, δ₂₁, δ₂₂).
pub const COORDINATES: usize = 6;

/// Stops the build of `firmware` with `message` (cargo shows a build script's panic message).
pub fn fail(firmware: &str, message: &str) -> ! {
    panic!("\n\nexamples/{firmware}: {SCENARIO_FILE}: {message}\n\n");
}

/// The numbers of the experiment, as the scenario gives them (f64).
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The scenario's `name`.
    pub name: String,
    /// `control_rate_hz`.
    pub control_rate_hz: f64,
    /// round(duration_s · control_rate_hz).
    pub periods: u32,
    /// Plant RK4 sub-steps per control period.
    pub substeps: u64,
    /// K_P diagonal (N m/rad).
    pub kp: Vec<f64>,
    /// K_D diagonal (N m s/rad).
    pub kd: Vec<f64>,
    /// θ_des (rad).
    pub set_point: Vec<f64>,
    /// Start q (zeros where not given).
    pub q: Vec<f64>,
    /// Start q̇ (zeros where not given).
    pub qd: Vec<f64>,
    /// Symmetric actuator limits (N m), if any.
    pub torque_limit_nm: Option<Vec<f64>>,
}

/// Eq. 8's design on the f64 model.
#[derive(Debug, Clone, Copy)]
pub struct Eq8Design {
    /// g_θ(θ_des, δ_des) (N m): the law's whole model-based term.
    pub feedforward_nm: [f64; JOINTS],
    /// q_des = (θ_des, δ_des), δ_des = −K⁻¹ g_δ(θ_des) (eq. 9): what the acceptance figures
    /// measure against (the law itself does not read it).
    pub q_des: [f64; COORDINATES],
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
    /// Reads [`SCENARIO_FILE`] for the build script of `firmware` (and tells cargo to rerun
    /// it when the file changes); a field the firmwares cannot run fails the build naming it.
    pub fn read(firmware: &str) -> Self {
        println!("cargo:rerun-if-changed={SCENARIO_FILE}");
        let text = std::fs::read_to_string(SCENARIO_FILE)
            .unwrap_or_else(|e| fail(firmware, &format!("cannot read the shipped scenario: {e}")));
        let table: toml::Table = text
            .parse()
            .unwrap_or_else(|e| fail(firmware, &format!("not valid TOML: {e}")));
        Self::from_scenario(&table).unwrap_or_else(|e| fail(firmware, &e))
    }

    /// The control period (s): 1 / `control_rate_hz`.
    pub fn period_s(&self) -> f64 {
        1.0 / self.control_rate_hz
    }

    /// Eq. 8 designed on the `de_luca_siciliano` arm in f64, as `flexarm`'s `flexible_arm`
    /// family builds it for `simulate`: the model's modal analysis, eq. 9 and the gravity
    /// feedforward, all here on the host.
    pub fn eq8(&self) -> Result<Eq8Design, String> {
        let arm = TwoLinkFlexibleArm::<f64>::new(FlexibleArmParams::de_luca_siciliano())
            .map_err(|e| e.to_string())?;
        let limits = match &self.torque_limit_nm {
            None => TorqueLimits::unlimited(),
            Some(l) => {
                TorqueLimits::symmetric(Vector2::from_column_slice(l)).map_err(|e| e.to_string())?
            }
        };
        let law = DeLucaSiciliano::new(
            arm,
            Vector2::from_column_slice(&self.kp),
            Vector2::from_column_slice(&self.kd),
            Vector2::from_column_slice(&self.set_point),
            GravityCompensation::Constant,
            limits,
        )
        .map_err(|e| e.to_string())?;
        let runtime = law
            .runtime()
            .ok_or("eq. 8 (constant feedforward) has a runtime half")?;
        let q_des: SVector<f64, COORDINATES> = *law.q_des();
        Ok(Eq8Design {
            feedforward_nm: (*runtime.feedforward()).into(),
            q_des: q_des.into(),
        })
    }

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
        let law = "it runs eq. 8 with the gains K_P, K_D only";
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
        // Eq. 8 only: its gravity term is a constant designed here; eq. 30's is the model's
        // gravity at every update, which would put the model on the device.
        expect(
            controller,
            "controller",
            "gravity_compensation",
            "constant",
            Some("constant"),
            "the device runs eq. 8 from build-time constants, without the arm model",
        )?;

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
            periods: periods as u32,
            substeps,
            kp,
            kd,
            set_point,
            q: q.unwrap_or_else(|| vec![0.0; COORDINATES]),
            qd: qd.unwrap_or_else(|| vec![0.0; COORDINATES]),
            torque_limit_nm,
        })
    }
}

/// The generated Rust source: one documented `pub const` per number.
#[derive(Debug, Clone)]
pub struct Constants(String);

impl Constants {
    /// An empty file, its first line naming the build script that writes it.
    pub fn new(generator: &str) -> Self {
        Self(format!("// Generated by {generator}; do not edit.\n"))
    }

    /// `/// doc` then `pub const decl;`.
    pub fn item(&mut self, doc: &str, decl: &str) {
        for line in doc.lines() {
            let _ = writeln!(self.0, "/// {line}");
        }
        let _ = writeln!(self.0, "pub const {decl};");
    }

    /// An `f32` constant.
    pub fn f32(&mut self, doc: &str, name: &str, x: f64) {
        self.item(doc, &format!("{name}: f32 = {}", f32_literal(x)));
    }

    /// An `[f32; N]` constant (a matrix column-major, as nalgebra's `from_column_slice`
    /// reads it).
    pub fn f32s(&mut self, doc: &str, name: &str, v: &[f64]) {
        self.item(
            doc,
            &format!("{name}: [f32; {}] = {}", v.len(), f32_array(v)),
        );
    }

    /// The experiment's numbers and eq. 8's design: `SCENARIO_NAME`, `DESCRIPTION`,
    /// `CONTROL_PERIOD_S`, `PERIODS`, `SUBSTEPS`, `KP`, `KD`, `SET_POINT`, `FEEDFORWARD_NM`,
    /// `Q_DES`, `Q0`, `QD0`, `TORQUE_LIMIT_NM`.
    pub fn experiment(&mut self, e: &Experiment, eq8: &Eq8Design) {
        self.item(
            "The shipped scenario these numbers come from.",
            &format!("SCENARIO_NAME: &str = {:?}", e.name),
        );
        self.item(
            "What the run is, for the first line of the output.",
            &format!(
                "DESCRIPTION: &str = {:?}",
                format!(
                    "{}: {} control periods at {} Hz, {} RK4 sub-steps",
                    e.name, e.periods, e.control_rate_hz, e.substeps
                )
            ),
        );
        self.f32(
            &format!(
                "Control period (s): 1 / control_rate_hz = 1 / {:?}.",
                e.control_rate_hz
            ),
            "CONTROL_PERIOD_S",
            e.period_s(),
        );
        self.item(
            "Control periods: round(duration_s · control_rate_hz).",
            &format!("PERIODS: u32 = {}", e.periods),
        );
        self.item(
            "Plant sub-steps per control period.",
            &format!("SUBSTEPS: usize = {}", e.substeps),
        );
        self.f32s("K_P diagonal (N m/rad).", "KP", &e.kp);
        self.f32s("K_D diagonal (N m s/rad).", "KD", &e.kd);
        self.f32s("The set point θ_des (rad).", "SET_POINT", &e.set_point);
        self.f32s(
            "Eq. 8's gravity feedforward g_θ(θ_des, δ_des) (N m), designed on the f64 model.",
            "FEEDFORWARD_NM",
            &eq8.feedforward_nm,
        );
        self.f32s(
            "q_des = (θ_des, δ_des), δ_des from eq. 9 on the f64 model: the acceptance\n\
             figures' reference (the law does not read it).",
            "Q_DES",
            &eq8.q_des,
        );
        self.f32s("Initial generalized coordinates.", "Q0", &e.q);
        self.f32s("Initial generalized rates.", "QD0", &e.qd);
        self.item(
            "Symmetric actuator limits (N m), if the scenario has any.",
            &format!(
                "TORQUE_LIMIT_NM: Option<[f32; {JOINTS}]> = {}",
                match &e.torque_limit_nm {
                    None => "None".to_owned(),
                    Some(l) => format!("Some({})", f32_array(l)),
                }
            ),
        );
    }

    /// Writes the source to `$OUT_DIR/<file>`.
    pub fn write(&self, file: &str) {
        let out = std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR");
        std::fs::write(Path::new(&out).join(file), &self.0).expect("write the constants");
    }
}

/// `x` rounded to f32 the way the std side converts it (`as f32`), as a Rust expression: the
/// f64 in its shortest round-trip form, then the cast.
pub fn f32_literal(x: f64) -> String {
    format!("{x:?}_f64 as f32")
}

/// `[a_f64 as f32, …]`.
pub fn f32_array(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| f32_literal(*x)).collect();
    format!("[{}]", items.join(", "))
}
