//! What the two firmwares of `examples/` share, so that each `main.rs` holds its experiment
//! only:
//!
//! - [`timer`]: the MPS2 board's 25 MHz timer and the calibration loop that proves, under QEMU
//!   `-icount shift=0`, that one tick is 40 instructions;
//! - [`report`]: the `key value` lines `tests/firmware_qemu.rs` reads (f32 as bit patterns,
//!   so the device and the host build of the same source are compared bit for bit);
//! - [`run_and_exit`]: the experiment's output over semihosting and the semihosting exit on
//!   the device, stdout and the exit status on the host; the device's panic handler;
//! - `design` (feature `build`, host only): the build scripts' half — the shipped scenario
//!   read field by field, eq. 8 designed on the `f64` model, the Rust constants written.
//!
//! `no_std` on the device, where nothing here allocates.
#![cfg_attr(target_os = "none", no_std)]

use core::fmt::{self, Write};

#[cfg(feature = "build")]
pub mod design;
pub mod report;
pub mod timer;

/// Runs the experiment `run` (its output, and whether the board timer's figures belong in it)
/// and ends the program: over semihosting with the semihosting exit status on the device.
#[cfg(target_os = "none")]
pub fn run_and_exit(run: impl FnOnce(&mut dyn Write, bool) -> fmt::Result) -> ! {
    let Ok(mut out) = cortex_m_semihosting::hio::hstdout() else {
        device::exit(false)
    };
    let ok = run(&mut out, true).is_ok();
    device::exit(ok)
}

/// Host build: the same run, printed to stdout without the timer lines (there is no board
/// timer); exit status 1 if it failed.
#[cfg(not(target_os = "none"))]
pub fn run_and_exit(run: impl FnOnce(&mut dyn Write, bool) -> fmt::Result) -> ! {
    let mut out = String::new();
    let ok = run(&mut out, false).is_ok();
    print!("{out}");
    std::process::exit(if ok { 0 } else { 1 })
}

#[cfg(target_os = "none")]
mod device {
    use core::fmt::Write;
    use core::panic::PanicInfo;
    use cortex_m_semihosting::{debug, hio};

    pub fn exit(ok: bool) -> ! {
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

    #[panic_handler]
    fn panic(info: &PanicInfo) -> ! {
        if let Ok(mut out) = hio::hstdout() {
            let _ = writeln!(out, "status panic {info}");
        }
        exit(false)
    }
}
