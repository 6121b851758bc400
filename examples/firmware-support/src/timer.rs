//! CMSDK APB timer 0 of the MPS2 board (AN386 §3.7), clocked by the 25 MHz SYSCLK: a 32-bit
//! down-counter, so 171 s of (virtual) time before it wraps — far more than a run needs. Under
//! QEMU `-icount shift=0` the virtual clock advances 1 ns per instruction: one tick is 40
//! instructions, which [`calibrate`] lets the output prove.
//!
//! On the host there is no board timer: every reading is 0 (and the firmwares print no timer
//! lines there).

/// Iterations of the two-instruction calibration loop.
pub const CALIBRATION_ITERATIONS: u32 = 1_000_000;

#[cfg(target_os = "none")]
mod board {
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
        // the firmwares touches them.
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

    /// Exactly `2 n` instructions (`subs`, `bne`) plus a handful around them.
    pub fn calibration_loop(n: u32) {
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
}

#[cfg(not(target_os = "none"))]
mod board {
    pub const HZ: u32 = 0;
    pub fn start() {}
    pub fn now() -> u32 {
        0
    }
    pub fn calibration_loop(_n: u32) {}
}

pub use board::{now, start, HZ};

/// Ticks from `earlier` to now (the counter wraps; a run never spans a whole wrap).
pub fn since(earlier: u32) -> u32 {
    now().wrapping_sub(earlier)
}

/// Ticks of [`CALIBRATION_ITERATIONS`] turns of the two-instruction loop.
pub fn calibrate() -> u32 {
    let t0 = now();
    board::calibration_loop(CALIBRATION_ITERATIONS);
    since(t0)
}
