//! The firmware of `examples/firmware` (De Luca–Siciliano eq. 8 on the two-link flexible arm,
//! f32, 1 kHz, one RK4 step per period, 3 s) built for `thumbv7em-none-eabihf`, run on an emulated
//! Cortex-M4F (QEMU `mps2-an386`), ends in the same state as the host's f32 runs of the same
//! loop:
//!
//! - bit for bit as the same firmware source built for the host (`cargo run --target <host>` in
//!   `examples/firmware`): the same no_std cores, the same `libm` maths, IEEE f32 on both sides;
//! - within 1e-6 (absolute, every coordinate and rate) of `flexarm::closed_loop::run` on the
//!   std build, whose `sin`/`cos`/`sinh`/`cosh` come from the host C library instead of the
//!   `libm` crate. Both are within an ulp of the true value but round differently now and then;
//!   those 1-ulp seeds in the gravity, kinematics and modal terms are carried through 3000
//!   steps by the dynamics. Measured: at most 1.2e-7 (a modal rate), 6 ulp on the joint
//!   angles. One control period more or less moves the final state by ~1e-5, so 1e-6 still
//!   catches any change of the loop itself.
//!
//! Needs `qemu-system-arm` (Debian package `qemu-system-arm`; `scripts/test.sh` installs it):
//! without it the test fails, it never skips.

use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, GravityCompensation, JointSensors};
use flex_ctrl::TorqueLimits;
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::{Method, State};
use flexarm::closed_loop::{run, LoopTiming};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Emulating ~1.3·10⁹ instructions takes about 8 s here; a hung guest is killed after this.
const QEMU_TIMEOUT: Duration = Duration::from_secs(300);

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/firmware")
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
/// thumbv7em-none-eabihf, and the target dir).
fn firmware_cargo(args: &[&str]) -> Command {
    let target_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/firmware");
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(args)
        .arg("--target-dir")
        .arg(&target_dir)
        .current_dir(firmware_dir())
        // The host build's settings must not leak into the embedded one.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    cmd
}

/// `cargo build --release` for the device; returns the ELF.
fn build_firmware() -> PathBuf {
    let status = firmware_cargo(&["build", "--release"])
        .status()
        .expect("run cargo");
    assert!(status.success(), "firmware build failed: {status}");
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/firmware/thumbv7em-none-eabihf/release/flexarm-firmware")
}

/// The same firmware source built and run on the host; returns its output.
fn run_firmware_on_host() -> String {
    let triple = host_triple();
    let out = firmware_cargo(&["run", "--release", "--quiet", "--target", &triple])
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

/// The host side: the same experiment through the project's closed-loop runner, in f32.
fn host_final_state() -> State<f32, 6> {
    let arm = TwoLinkFlexibleArm::<f32>::new(FlexibleArmParams::de_luca_siciliano())
        .expect("paper parameters");
    let law = DeLucaSiciliano::new(
        arm.clone(),
        Vector2::new(18.0, 18.0),
        Vector2::new(10.0, 2.0),
        Vector2::new((-45.0f32).to_radians(), 0.0),
        GravityCompensation::Constant,
        TorqueLimits::unlimited(),
    )
    .expect("paper gains");
    let start = State::at_rest(SVector::<f32, 6>::from_column_slice(&[
        (-90.0f32).to_radians(),
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ]));
    let trace = run(
        &arm,
        &law,
        |_t, s: &State<f32, 6>| JointSensors::<f32, 2, 2>::from_coordinates(&s.q, &s.qd),
        start,
        LoopTiming {
            control_period_s: 1e-3,
            substeps: 1,
            method: Method::Rk4,
            steps: 3000,
        },
    );
    assert!(trace.diverged_at.is_none(), "host run diverged");
    trace.final_state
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

/// Agreement with the std host run (see the module docs for why not exact).
const STD_HOST_TOLERANCE: f32 = 1e-6;

#[test]
fn firmware_on_emulated_cortex_m4_matches_the_host_f32_run() {
    let elf = build_firmware();
    let stdout = run_in_qemu(&elf);
    println!("{stdout}");
    let device = printed_state(&stdout);

    // Same source, same libm, same IEEE f32: bit-identical.
    let same_source = printed_state(&run_firmware_on_host());
    // The project's std closed-loop runner.
    let std_run = host_final_state();
    let std_state: Vec<f32> = std_run.q.iter().chain(std_run.qd.iter()).copied().collect();

    let mut worst_abs: f32 = 0.0;
    for k in 0..12 {
        println!(
            "{}: device {:e}, host same source {} ulp, host std {:e} ({} ulp, {:.1e} abs)",
            NAMES[k],
            device[k],
            ulps(device[k], same_source[k]),
            std_state[k],
            ulps(device[k], std_state[k]),
            (device[k] - std_state[k]).abs()
        );
        worst_abs = worst_abs.max((device[k] - std_state[k]).abs());
    }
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
        worst_abs <= STD_HOST_TOLERANCE,
        "device and std host run differ by {worst_abs:e} (allowed {STD_HOST_TOLERANCE:e})"
    );

    let f = fields(&stdout);
    let number = |k: &str| -> u64 {
        f.get(k)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {k} in output"))
    };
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
        "instructions: set-up (modal analysis, f32) {:.0}, per closed-loop step {:.0}",
        number("setup_ticks") as f64 * per_tick,
        number("loop_ticks") as f64 * per_tick / number("loop_steps") as f64
    );
}
