//! De Luca–Siciliano 1993 (seed 001) §V on a Cortex-M4F: the joint PD + constant gravity
//! feedforward of eq. 8 regulating the on-board two-link flexible arm model
//! (`FlexibleLinkArm<f32, 2, 2, 6>`, `FlexibleArmParams::de_luca_siciliano()`) from
//! θ = (−90°, 0) to θ_des = (−45°, 0), K_P = diag(18, 18), K_D = diag(10, 2): 1 kHz control,
//! one RK4 step per period, 3 simulated seconds — the loop of
//! `tests/deluca_siciliano_regulation.rs`, in f32.
//!
//! The modal analysis runs here, at start-up, in f32 (the same constructor the host calls): the
//! firmware carries no precomputed tables, and `tests/firmware_qemu.rs` checks that the device
//! and the host agree on the result.
//!
//! Output over semihosting, one `key value` per line: the final state as f32 bit patterns (for
//! an exact comparison) and decimals, then the ticks of the board's 25 MHz CMSDK timer 0 spent
//! in set-up and in the loop. Under QEMU `-icount shift=0` one tick is 40 instructions; a
//! calibration loop of known length is timed too, so the output proves that ratio.
//!
//! The same file also builds for the host (`cargo run --release --target <host triple>`), with
//! the same no_std cores and their `libm` maths, printing the same lines with the timer
//! figures left out: the test compares the two bit for bit.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use core::fmt::Write;
use flex_ctrl::laws::deluca_siciliano::{DeLucaSiciliano, GravityCompensation, JointSensors};
use flex_ctrl::{ControlLaw, TorqueLimits};
use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::nalgebra::{SVector, Vector2};
use flex_dyn::{integrate, Method, State};

/// Control periods: 3 s at 1 kHz.
const STEPS: u32 = 3000;
const CONTROL_PERIOD_S: f32 = 1e-3;
const SUBSTEPS: usize = 1;
/// Iterations of the two-instruction calibration loop.
const CALIBRATION_ITERATIONS: u32 = 1_000_000;

/// CMSDK APB timer 0 of the MPS2 board (AN386 §3.7), clocked by the 25 MHz SYSCLK: a 32-bit
/// down-counter, so 171 s of (virtual) time before it wraps — far more than this run needs.
#[cfg(target_os = "none")]
mod timer {
    use core::ptr::{read_volatile, write_volatile};

    const BASE: usize = 0x4000_0000;
    const CTRL: *mut u32 = BASE as *mut u32;
    const VALUE: *mut u32 = (BASE + 0x4) as *mut u32;
    const RELOAD: *mut u32 = (BASE + 0x8) as *mut u32;

    /// Ticks per second of the timer clock.
    pub const HZ: u32 = 25_000_000;

    /// Starts the counter from its top value.
    pub fn start() {
        // SAFETY: the timer's registers on the MPS2 AN385/AN386 memory map; nothing else in
        // this program touches them.
        unsafe {
            write_volatile(RELOAD, u32::MAX);
            write_volatile(VALUE, u32::MAX);
            write_volatile(CTRL, 1);
        }
    }

    /// Ticks since [`start`].
    pub fn now() -> u32 {
        // SAFETY: as in `start`; reading VALUE has no side effect.
        u32::MAX - unsafe { read_volatile(VALUE) }
    }
}

/// On the host there is no board timer: every reading is 0 and the timer lines are not printed.
#[cfg(not(target_os = "none"))]
mod timer {
    pub const HZ: u32 = 0;
    pub fn start() {}
    pub fn now() -> u32 {
        0
    }
}

/// Exactly `2 n` instructions (`subs`, `bne`) plus a handful around them.
#[cfg(target_os = "none")]
fn calibration_loop(n: u32) {
    // SAFETY: register-only loop, no memory or stack access.
    unsafe {
        core::arch::asm!(
            "1:",
            "subs {0}, {0}, #1",
            "bne 1b",
            inout(reg) n => _,
            options(nomem, nostack),
        );
    }
}

#[cfg(not(target_os = "none"))]
fn calibration_loop(_n: u32) {}

type Arm = TwoLinkFlexibleArm<f32>;
type Law = DeLucaSiciliano<f32, 2, 2, 6>;

/// The experiment, built exactly as the host test builds it.
fn setup() -> Result<(Arm, Law, State<f32, 6>), flex_dyn::ParamError> {
    let arm = Arm::new(FlexibleArmParams::de_luca_siciliano())?;
    let law = DeLucaSiciliano::new(
        arm.clone(),
        Vector2::new(18.0, 18.0),
        Vector2::new(10.0, 2.0),
        Vector2::new((-45.0f32).to_radians(), 0.0),
        GravityCompensation::Constant,
        TorqueLimits::unlimited(),
    )?;
    let start = State::at_rest(SVector::<f32, 6>::from_column_slice(&[
        (-90.0f32).to_radians(),
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ]));
    Ok((arm, law, start))
}

#[cfg(target_os = "none")]
mod device {
    use core::fmt::Write;
    use core::panic::PanicInfo;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};

    fn exit(ok: bool) -> ! {
        debug::exit(if ok {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        // Only reached without a debugger / semihosting host: park the core.
        loop {
            cortex_m::asm::wfi();
        }
    }

    #[entry]
    fn main() -> ! {
        let Ok(mut out) = hio::hstdout() else {
            exit(false)
        };
        let ok = super::run(&mut out, true).is_ok();
        exit(ok)
    }

    #[panic_handler]
    fn panic(info: &PanicInfo) -> ! {
        if let Ok(mut out) = hio::hstdout() {
            let _ = writeln!(out, "status panic {info}");
        }
        exit(false)
    }
}

/// Host build: the same run, printed to stdout; exit status 1 if it failed.
#[cfg(not(target_os = "none"))]
fn main() {
    let mut out = String::new();
    let ok = run(&mut out, false).is_ok();
    print!("{out}");
    if !ok {
        std::process::exit(1);
    }
}

/// The experiment; `timed` adds the board timer's figures.
fn run(out: &mut impl Write, timed: bool) -> Result<(), core::fmt::Error> {
    writeln!(
        out,
        "flexarm-firmware De Luca-Siciliano eq. 8, f32, {STEPS} steps of 1 ms, {SUBSTEPS} RK4 sub-steps"
    )?;
    timer::start();

    let t0 = timer::now();
    calibration_loop(CALIBRATION_ITERATIONS);
    let t1 = timer::now();
    let (arm, law, mut s) = match setup() {
        Ok(x) => x,
        Err(e) => {
            writeln!(out, "status bad-parameters {e}")?;
            return Err(core::fmt::Error);
        }
    };
    let t2 = timer::now();
    // This law is stateless (State = ()); the variable keeps the loop the shape every law's has.
    #[allow(clippy::let_unit_value)]
    let mut ctrl = law.initial_state();
    let mut failed_at = None;
    for k in 0..STEPS {
        let t = CONTROL_PERIOD_S * k as f32;
        let u = law
            .update(
                &mut ctrl,
                t,
                &JointSensors::<f32, 2, 2>::from_coordinates(&s.q, &s.qd),
            )
            .torque;
        match integrate(&arm, Method::Rk4, &s, &u, CONTROL_PERIOD_S, SUBSTEPS) {
            Ok(next) if next.is_finite() && u.iter().all(|x| x.is_finite()) => s = next,
            _ => {
                failed_at = Some(k);
                break;
            }
        }
    }
    let t3 = timer::now();

    match failed_at {
        None => writeln!(out, "status ok")?,
        Some(k) => writeln!(out, "status diverged-at-step {k}")?,
    }
    for (name, v) in [("q", &s.q), ("qd", &s.qd)] {
        for (i, x) in v.iter().enumerate() {
            writeln!(out, "{name}{i} 0x{:08x} {x:e}", x.to_bits())?;
        }
    }
    if timed {
        writeln!(out, "timer_hz {}", timer::HZ)?;
        writeln!(
            out,
            "calibration_instructions {}",
            2 * CALIBRATION_ITERATIONS
        )?;
        writeln!(out, "calibration_ticks {}", t1.wrapping_sub(t0))?;
        writeln!(out, "setup_ticks {}", t2.wrapping_sub(t1))?;
        writeln!(out, "loop_ticks {}", t3.wrapping_sub(t2))?;
        writeln!(out, "loop_steps {STEPS}")?;
    }
    if failed_at.is_some() {
        return Err(core::fmt::Error);
    }
    Ok(())
}
