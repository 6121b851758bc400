//! The firmware of `examples/firmware` — the shipped scenario `deluca_siciliano_eq8` (De
//! Luca–Siciliano eq. 8 on the two-link flexible arm, 1 kHz, one RK4 step per period, 6 s),
//! whose numbers its build.rs reads from the scenario file, in f32 — built for
//! `thumbv7em-none-eabihf` and run on an emulated Cortex-M4F (QEMU `mps2-an386`), names that
//! scenario, steps its number of control periods and ends in the same state as the host's runs
//! of the same loop (`flex_ctrl::ClosedLoop`):
//!
//! - bit for bit as the same firmware source built for the host (`cargo run --target <host>` in
//!   `examples/firmware`): the same no_std cores, the same `libm` maths, IEEE f32 on both sides;
//! - within 1e-6 (absolute, every coordinate and rate) of the std build's f32 loop of the
//!   shipped scenario (`flexarm::experiment::by_name_f32`, the loop `simulate` records, built
//!   by the `flexible_arm` family). Not bit for bit, for two reasons. The firmware's law runs
//!   on the feedforward g_θ(θ_des, δ_des) its build.rs designed on the f64 model and rounded
//!   to f32 (`DeLucaSicilianoRuntime`: no model work on the device), where the std f32 loop
//!   computes it on its f32 model. And the std build's `sin`/`cos`/`sinh`/`cosh` come from the
//!   host C library instead of the `libm` crate: both are within an ulp of the true value but
//!   round differently now and then; those 1-ulp seeds in the gravity, kinematics and modal
//!   terms are carried through 6000 steps by the dynamics. Measured: at most 8.4e-8 (a modal
//!   rate); θ₁ 1 ulp, θ₂ ≈ 1.8e-5 by 2078 ulp (3.8e-9); the rates near rest, ~1e-7 … 1e-4, by
//!   up to 1.5·10⁶ ulp;
//! - within 1e-5 of `flexarm::simulate` (f64) at its last sample, t = duration: the f32
//!   round-off of the whole run. Measured: at most 5.4e-7 (a joint rate).
//!
//! Needs `qemu-system-arm` (Debian package `qemu-system-arm`; `scripts/test.sh` installs it):
//! without it the test fails, it never skips.

use flexarm::experiment::by_name_f32;
use flexarm::setup::Setup;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Emulating the run (~5·10⁷ instructions) takes about a second here; a hung guest is killed
/// after this.
const QEMU_TIMEOUT: Duration = Duration::from_secs(300);

/// The first firmware (full state) and the second (on the Kalman estimate).
const FULL_STATE: &str = "firmware";
const OBSERVER: &str = "firmware-observer";

/// `examples/<which>`.
fn firmware_dir(which: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(which)
}

fn host_triple() -> String {
    let out = Command::new("rustc")
        .arg("-vV")
        .output()
        .expect("run rustc -vV");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("rustc -vV names the host")
        .to_owned()
}

/// A cargo command in the firmware's folder (its .cargo/config.toml sets the default target,
/// thumbv7em-none-eabihf, and the target dir, `target/<which>`).
fn firmware_cargo(which: &str, args: &[&str]) -> Command {
    let target_dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join(which);
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(args)
        .arg("--target-dir")
        .arg(&target_dir)
        .current_dir(firmware_dir(which))
        // The host build's settings must not leak into the embedded one.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    cmd
}

/// `cargo build --release` for the device; returns the ELF (`flexarm-<which>`).
fn build_firmware(which: &str) -> PathBuf {
    let status = firmware_cargo(which, &["build", "--release"])
        .status()
        .expect("run cargo");
    assert!(status.success(), "firmware build failed: {status}");
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join(which)
        .join("thumbv7em-none-eabihf/release")
        .join(format!("flexarm-{which}"))
}

/// The same firmware source built and run on the host; returns its output.
fn run_firmware_on_host(which: &str) -> String {
    let triple = host_triple();
    let out = firmware_cargo(which, &["run", "--release", "--quiet", "--target", &triple])
        .stderr(Stdio::inherit())
        .output()
        .expect("run cargo");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "host build of the firmware failed: {}\n{stdout}",
        out.status
    );
    stdout
}

/// `key rest-of-line` pairs of the firmware's output.
fn fields(stdout: &str) -> HashMap<&str, &str> {
    stdout.lines().filter_map(|l| l.split_once(' ')).collect()
}

/// The final state printed as f32 bit patterns: q0…q5, then qd0…qd5.
fn printed_state(stdout: &str) -> [f32; 12] {
    let f = fields(stdout);
    assert_eq!(f.get("status"), Some(&"ok"), "output:\n{stdout}");
    core::array::from_fn(|k| {
        let key = if k < 6 {
            format!("q{k}")
        } else {
            format!("qd{}", k - 6)
        };
        let field = f
            .get(key.as_str())
            .unwrap_or_else(|| panic!("no {key} in output:\n{stdout}"));
        let hex = field.split_whitespace().next().expect("bit pattern");
        f32::from_bits(u32::from_str_radix(hex.trim_start_matches("0x"), 16).expect("hex bits"))
    })
}

/// Runs the ELF under QEMU (instruction-counting mode) and returns its semihosting output.
fn run_in_qemu(elf: &Path) -> String {
    let mut child = Command::new("qemu-system-arm")
        .args([
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-nographic",
            "-monitor",
            "none",
            "-serial",
            "none",
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0",
            "-kernel",
        ])
        .arg(elf)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| {
            panic!(
                "cannot start qemu-system-arm ({e}): install it (Debian: apt-get install -y \
                 qemu-system-arm; `bash scripts/test.sh` does this)"
            )
        });
    let start = Instant::now();
    loop {
        match child.try_wait().expect("wait for qemu") {
            Some(_) => break,
            None if start.elapsed() > QEMU_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                panic!("QEMU still running after {QEMU_TIMEOUT:?}: killed");
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    let out = child.wait_with_output().expect("qemu output");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "firmware exited with {} (semihosting exit status)\nstdout:\n{stdout}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The shipped scenario the firmware's build.rs reads its numbers from.
const SCENARIO: &str = "deluca_siciliano_eq8";

/// The shipped scenario, parsed, and its control periods (what the firmware steps).
fn shipped() -> (flexarm::Scenario, usize) {
    let s = flexarm::shipped::scenario(SCENARIO).expect("the shipped scenario parses");
    let periods = Setup::new(&s)
        .expect("the shipped scenario's timing")
        .periods;
    (s, periods)
}

/// The std side in f32: the shipped scenario's closed loop as `flexarm` builds it
/// (`experiment::by_name_f32`), stepped `periods` control periods.
fn std_f32_final_state(periods: usize) -> [f32; 12] {
    let mut closed_loop = by_name_f32(SCENARIO).expect("the shipped scenario builds in f32");
    for k in 0..periods {
        assert!(closed_loop.step(), "std f32 run diverged in period {k}");
    }
    // f32 → f64 → f32 is exact.
    let v = closed_loop.state_f64();
    core::array::from_fn(|k| v[k] as f32)
}

/// The std side in f64: `simulate` of the shipped scenario, its last sample (t = duration,
/// the state after `periods` periods).
fn simulate_final_state(scenario: &flexarm::Scenario, periods: usize) -> [f64; 12] {
    let r = flexarm::simulate(scenario).expect("simulate the shipped scenario");
    assert!(!r.diverged, "simulate diverged at {:?}", r.diverged_at);
    assert_eq!(r.q.rows(), periods + 1, "samples t = 0 … duration");
    assert!(
        (r.t[periods] - scenario.duration_s).abs() < 1e-9,
        "last sample at t = {}, duration {}",
        r.t[periods],
        scenario.duration_s
    );
    let (q, qd) = (r.q.row(periods), r.qd.row(periods));
    core::array::from_fn(|k| if k < 6 { q[k] } else { qd[k - 6] })
}

/// Distance in units in the last place between two finite f32 (0 when bit-identical).
fn ulps(a: f32, b: f32) -> u32 {
    // Map the sign-magnitude bit patterns onto a monotone integer line.
    let key = |x: f32| {
        let i = x.to_bits() as i32;
        if i < 0 {
            i32::MIN - i
        } else {
            i
        }
    };
    key(a).abs_diff(key(b))
}

const NAMES: [&str; 12] = [
    "q0", "q1", "q2", "q3", "q4", "q5", "qd0", "qd1", "qd2", "qd3", "qd4", "qd5",
];

/// Agreement with the std f32 run (see the module docs for why not exact).
const STD_F32_TOLERANCE: f32 = 1e-6;
/// Agreement with `simulate`'s f64 run (f32 round-off carried through the run).
const SIMULATE_F64_TOLERANCE: f64 = 1e-5;

#[test]
fn firmware_on_emulated_cortex_m4_matches_the_host_f32_run() {
    let (scenario, periods) = shipped();
    let elf = build_firmware(FULL_STATE);
    let stdout = run_in_qemu(&elf);
    println!("{stdout}");
    let device = printed_state(&stdout);
    let f = fields(&stdout);
    assert_eq!(
        f.get("scenario"),
        Some(&SCENARIO),
        "the firmware names the shipped scenario it was built from"
    );
    let number = |k: &str| -> u64 {
        f.get(k)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {k} in output"))
    };
    assert_eq!(
        number("loop_steps"),
        periods as u64,
        "the firmware steps the shipped scenario's control periods"
    );

    // Same source, same libm, same IEEE f32: bit-identical.
    let same_source = printed_state(&run_firmware_on_host(FULL_STATE));
    // The shipped scenario through the std build's own loop, f32 and f64.
    let std_f32 = std_f32_final_state(periods);
    let std_f64 = simulate_final_state(&scenario, periods);

    let mut worst_f32: f32 = 0.0;
    let mut worst_f64: f64 = 0.0;
    for k in 0..12 {
        let d64 = (f64::from(device[k]) - std_f64[k]).abs();
        println!(
            "{}: device {:e}, host same source {} ulp, std f32 {:e} ({} ulp, {:.1e} abs), \
             simulate f64 {:e} ({:.1e} abs)",
            NAMES[k],
            device[k],
            ulps(device[k], same_source[k]),
            std_f32[k],
            ulps(device[k], std_f32[k]),
            (device[k] - std_f32[k]).abs(),
            std_f64[k],
            d64,
        );
        worst_f32 = worst_f32.max((device[k] - std_f32[k]).abs());
        worst_f64 = worst_f64.max(d64);
    }
    println!("worst: std f32 {worst_f32:.2e}, simulate f64 {worst_f64:.2e}");
    for k in 0..12 {
        assert_eq!(
            device[k].to_bits(),
            same_source[k].to_bits(),
            "{}: device {:e} vs host build of the same source {:e}",
            NAMES[k],
            device[k],
            same_source[k]
        );
    }
    assert!(
        worst_f32 <= STD_F32_TOLERANCE,
        "device and std f32 run differ by {worst_f32:e} (allowed {STD_F32_TOLERANCE:e})"
    );
    assert!(
        worst_f64 <= SIMULATE_F64_TOLERANCE,
        "device and simulate (f64) differ by {worst_f64:e} (allowed {SIMULATE_F64_TOLERANCE:e})"
    );

    // Under -icount shift=0 every instruction is 1 ns of virtual time: 40 per 25 MHz tick. The
    // calibration loop of known length shows the ratio holds (to its few set-up instructions).
    let per_tick = 1e9 / number("timer_hz") as f64;
    let calibration = number("calibration_ticks") as f64 * per_tick;
    let expected = number("calibration_instructions") as f64;
    assert!(
        (calibration - expected).abs() < 100.0,
        "calibration: {calibration} instructions measured for {expected}"
    );
    println!(
        "instructions: set-up {:.0} (the simulated arm's modal analysis, f32, {:.0}; the law \
         from its constants {:.0}), per closed-loop step {:.0}",
        number("setup_ticks") as f64 * per_tick,
        number("plant_setup_ticks") as f64 * per_tick,
        number("law_setup_ticks") as f64 * per_tick,
        number("loop_ticks") as f64 * per_tick / number("loop_steps") as f64
    );
    assert_law_set_up_runs_no_model_work(number("law_setup_ticks") as f64 * per_tick);
}

/// The law's set-up on the device is validation of its build-time numbers only: no modal
/// analysis (millions of instructions), no eq. 9 solve and gravity evaluation (≈ 1 500, what
/// `DeLucaSiciliano::new` cost on the device before the design moved to build.rs).
fn assert_law_set_up_runs_no_model_work(instructions: f64) {
    assert!(
        instructions <= 400.0,
        "the law's set-up took {instructions} instructions on the device"
    );
}

/// The printed f32 figures of the observer firmware (bit pattern first).
const OBSERVER_FIGURES: [&str; 4] = [
    "joint_error_from_2s_rad",
    "deflection_error_from_4s_m",
    "estimate_error_from_0.5s_m",
    "estimate_error_from_1s_m",
];

/// A printed `0x…` f32 field.
fn printed_f32(stdout: &str, key: &str) -> f32 {
    let f = fields(stdout);
    let field = f
        .get(key)
        .unwrap_or_else(|| panic!("no {key} in output:\n{stdout}"));
    let hex = field.split_whitespace().next().expect("bit pattern");
    f32::from_bits(u32::from_str_radix(hex.trim_start_matches("0x"), 16).expect("hex bits"))
}

/// Size of the ELF32 section `name` (little-endian, as the Cortex-M ELF is).
fn elf32_section_size(elf: &[u8], name: &str) -> Option<u32> {
    let u16_at = |o: usize| u16::from_le_bytes([elf[o], elf[o + 1]]) as usize;
    let u32_at = |o: usize| u32::from_le_bytes([elf[o], elf[o + 1], elf[o + 2], elf[o + 3]]);
    let (shoff, shentsize, shnum, shstrndx) = (
        u32_at(0x20) as usize,
        u16_at(0x2e),
        u16_at(0x30),
        u16_at(0x32),
    );
    let header = |i: usize| shoff + i * shentsize;
    let strtab = u32_at(header(shstrndx) + 0x10) as usize;
    (0..shnum).find_map(|i| {
        let h = header(i);
        let start = strtab + u32_at(h) as usize;
        let end = start + elf[start..].iter().position(|&b| b == 0)?;
        (&elf[start..end] == name.as_bytes()).then(|| u32_at(h + 0x14))
    })
}

/// The second firmware (`examples/firmware-observer`): De Luca–Siciliano eq. 8 on a steady-state
/// Kalman estimate from two encoders and four strain gauges, the arm simulated beside it, f32.
/// In QEMU it ends bit for bit where the same source built for the host ends (state and every
/// figure), meets eq. 8's acceptance on the estimate, and its observer and law cost what the
/// board timer measures per control period.
#[test]
fn observer_firmware_on_emulated_cortex_m4_matches_the_host_f32_run() {
    let (_, periods) = shipped();
    let elf = build_firmware(OBSERVER);
    let stdout = run_in_qemu(&elf);
    println!("{stdout}");
    let device = printed_state(&stdout);
    let host_stdout = run_firmware_on_host(OBSERVER);
    let host = printed_state(&host_stdout);
    for k in 0..12 {
        assert_eq!(
            device[k].to_bits(),
            host[k].to_bits(),
            "{}: device {:e} vs host build of the same source {:e}",
            NAMES[k],
            device[k],
            host[k]
        );
    }
    for key in OBSERVER_FIGURES {
        let (d, h) = (printed_f32(&stdout, key), printed_f32(&host_stdout, key));
        assert_eq!(
            d.to_bits(),
            h.to_bits(),
            "{key}: device {d:e} vs host {h:e}"
        );
    }
    let f = fields(&stdout);
    assert_eq!(f.get("scenario"), Some(&SCENARIO));
    let number = |k: &str| -> u64 {
        f.get(k)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {k} in output"))
    };
    assert_eq!(number("loop_steps"), periods as u64);

    // Eq. 8's acceptance, on the estimate (the f64 host run of tests/observer.rs, linear
    // observer: 0.295° and 4.9e-4 m).
    let joint = printed_f32(&stdout, "joint_error_from_2s_rad");
    let modal = printed_f32(&stdout, "deflection_error_from_4s_m");
    assert!(
        joint < 0.5f32.to_radians(),
        "from 2 s max |θ − θ_des| = {joint:e} rad"
    );
    assert!(modal < 1e-3, "from 4 s max |δ − δ_des| = {modal:e} m");
    // The linear observer's δ estimate: within 1e-3 m from 1 s on; not yet at 0.5 s. Inherent
    // to the linear predictor form, not to f32 or the start estimate (docs/performance.md,
    // "Firmware with an observer"): the swing starts 45° from the set point the model was
    // linearized at, where its gravity is wrong; the f64 host run's linear observer misses
    // 0.5 s by the same 3.7e-3 m, and only the model-based predictor (≈ 7 600 instructions a
    // period here, over the 3 000 target, and the model on the device) meets it.
    let from_1_s = printed_f32(&stdout, "estimate_error_from_1s_m");
    let from_half_s = printed_f32(&stdout, "estimate_error_from_0.5s_m");
    assert!(
        from_1_s < 1e-3,
        "δ estimate error from 1 s = {from_1_s:e} m"
    );
    assert!(
        from_half_s > 1e-3,
        "δ estimate error from 0.5 s = {from_half_s:e} m"
    );

    let per_tick = 1e9 / number("timer_hz") as f64;
    let calibration = number("calibration_ticks") as f64 * per_tick;
    assert!(
        (calibration - number("calibration_instructions") as f64).abs() < 100.0,
        "calibration: {calibration} instructions measured"
    );
    let per_period = |k: &str| number(k) as f64 * per_tick / periods as f64;
    let (observer, law, plant) = (
        per_period("observer_ticks"),
        per_period("law_ticks"),
        per_period("plant_ticks"),
    );
    let elf_bytes = std::fs::read(&elf).expect("read the ELF");
    let text = elf32_section_size(&elf_bytes, ".text").expect("a .text section");
    let setup = |k: &str| number(k) as f64 * per_tick;
    println!(
        "instructions per control period: observer {observer:.0}, law {law:.0} (together \
         {:.0}), simulated plant (one RK4 step) {plant:.0}, whole period {:.0}; set-up {:.0} \
         (simulated arm and sensors {:.0}, law {:.0}, first reading {:.0}, observer {:.0}); \
         .text {text} B",
        observer + law,
        per_period("loop_ticks"),
        setup("setup_ticks"),
        setup("plant_setup_ticks"),
        setup("law_setup_ticks"),
        setup("first_reading_ticks"),
        setup("observer_setup_ticks"),
    );
    assert_law_set_up_runs_no_model_work(setup("law_setup_ticks"));
    // Issue 14's target for the two-link arm in f32.
    assert!(
        observer + law <= 3000.0,
        "observer + law: {:.0} instructions",
        observer + law
    );
    // No heap: nothing in the image refers to an allocator (none is linked; a use of `alloc`
    // would not link).
    for symbol in [&b"__rust_alloc"[..], b"__rg_alloc", b"__rust_no_alloc_shim"] {
        assert!(
            !elf_bytes.windows(symbol.len()).any(|w| w == symbol),
            "the image names {}",
            String::from_utf8_lossy(symbol)
        );
    }
}
