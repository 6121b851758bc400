//! The firmwares' output, one `key value` line each, as `tests/firmware_qemu.rs` reads it.
use core::fmt::{Result, Write};

/// `status ok`, or the control period the run stopped in.
pub fn status(out: &mut dyn Write, failed_at: Option<u64>) -> Result {
    match failed_at {
        None => writeln!(out, "status ok"),
        Some(k) => writeln!(out, "status diverged-at-step {k}"),
    }
}

/// `key 0x<bits> <decimal>`: the bit pattern first, for a bit-for-bit comparison.
pub fn f32_line(out: &mut dyn Write, key: &str, x: f32) -> Result {
    writeln!(out, "{key} 0x{:08x} {x:e}", x.to_bits())
}

/// The state, `q0 …` then `qd0 …`, each as [`f32_line`].
pub fn state(out: &mut dyn Write, q: &[f32], qd: &[f32]) -> Result {
    for (name, v) in [("q", q), ("qd", qd)] {
        for (i, x) in v.iter().enumerate() {
            writeln!(out, "{name}{i} 0x{:08x} {x:e}", x.to_bits())?;
        }
    }
    Ok(())
}

/// The timer's rate and the calibration: `timer_hz`, `calibration_instructions`,
/// `calibration_ticks`.
pub fn calibration(out: &mut dyn Write, calibration_ticks: u32) -> Result {
    writeln!(out, "timer_hz {}", crate::timer::HZ)?;
    writeln!(
        out,
        "calibration_instructions {}",
        2 * crate::timer::CALIBRATION_ITERATIONS
    )?;
    writeln!(out, "calibration_ticks {calibration_ticks}")
}
