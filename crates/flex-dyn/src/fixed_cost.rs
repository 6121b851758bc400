//! Transcendental functions with a fixed instruction path: the same instructions run whatever
//! the argument, so a control step that calls them costs the same in every state.
//!
//! Why: the platform `tanh` (glibc's, and musl's in the `libm` crate) returns ±1 without any
//! work for `|x| ≥ 22` and otherwise calls `expm1`, whose own cost grows with the argument
//! (range reduction only above `½ ln 2`). Under callgrind the friction experiments' steps varied
//! by 12–13 % across states for that reason alone (`docs/performance.md`).
//!
//! [`tanh`] here: `tanh x = sign(x) · e/(e + 2)`, `e = expm1(2 min(|x|, X))`, with `X` where
//! `tanh` already rounds to 1 (20 in f64, 10 in f32); `expm1(y) = 2ᵏ (p(r) + 1) − 1` with
//! `k = round(y / ln 2)` (by the 1.5·2⁵² shift, no `floor` call), `r = y − k ln 2` in two parts
//! (Cody–Waite), `|r| ≤ ½ ln 2`, `p` the Taylor polynomial of `eʳ − 1` (degree 14 in f64, 8 in
//! f32: truncation below 2e-17 resp. 2e-8 relative), `2ᵏ` built from its exponent bits, the sign
//! copied by bits. No branch depends on the argument (the clamp is a `min`); NaN stays NaN.
//! Accuracy: within 3 ulp of the C library's `tanh` (itself < 1 ulp) over the whole range
//! (checked in the tests).

use nalgebra::RealField;

/// `tanh x` on a fixed instruction path (module docs). `f64` and `f32` take their own path;
/// any other scalar falls back to its own `tanh`.
#[inline]
pub fn tanh<T: RealField + Copy>(x: T) -> T {
    match x.to_subset() {
        Some(v) if core::mem::size_of::<T>() == 8 => T::from_subset(&tanh_f64(v)),
        Some(v) if core::mem::size_of::<T>() == 4 => T::from_subset(&f64::from(tanh_f32(v as f32))),
        _ => x.tanh(),
    }
}

const SIGN_64: u64 = 1 << 63;

/// [`tanh`] for `f64`.
#[inline]
pub fn tanh_f64(x: f64) -> f64 {
    const CLAMP: f64 = 20.0; // 1 − tanh 20 ≈ 8.5e-18 < ½ ulp(1)
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    const INV_LN2: f64 = core::f64::consts::LOG2_E;
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // ln 2, 21 trailing zero bits
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // ln 2 − LN2_HI
    let bits = x.to_bits();
    let a = f64::from_bits(bits & !SIGN_64);
    // `a > CLAMP` is false for NaN, so NaN passes through (a plain `min` would return CLAMP).
    let a = if a > CLAMP { CLAMP } else { a };
    let y = a + a;
    let kd = y * INV_LN2 + SHIFT;
    let k = kd.to_bits() & 0xff; // k ∈ [0, 58]
    let kd = kd - SHIFT;
    let r = (y - kd * LN2_HI) - kd * LN2_LO;
    // eʳ − 1, Taylor to r¹⁴, Horner.
    let mut p = 1.0 / 87_178_291_200.0; // 1/14!
    p = p * r + 1.0 / 6_227_020_800.0;
    p = p * r + 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p *= r;
    let scale = f64::from_bits((k + 1023) << 52); // 2ᵏ
    let e = scale * p + (scale - 1.0);
    let t = e / (e + 2.0);
    f64::from_bits(t.to_bits() | (bits & SIGN_64))
}

const SIGN_32: u32 = 1 << 31;

/// [`tanh`] for `f32` (all in `f32`: the Cortex-M4F has no double-precision unit).
#[inline]
pub fn tanh_f32(x: f32) -> f32 {
    const CLAMP: f32 = 10.0; // 1 − tanh 10 ≈ 4e-9 < ½ ulp(1)
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2²³
    const INV_LN2: f32 = core::f32::consts::LOG2_E;
    const LN2_HI: f32 = 6.931_457_5e-1; // ln 2, 12 trailing zero bits
    const LN2_LO: f32 = 1.428_606_8e-6;
    let bits = x.to_bits();
    let a = f32::from_bits(bits & !SIGN_32);
    let a = if a > CLAMP { CLAMP } else { a };
    let y = a + a;
    let kd = y * INV_LN2 + SHIFT;
    let k = kd.to_bits() & 0xff; // k ∈ [0, 29]
    let kd = kd - SHIFT;
    let r = (y - kd * LN2_HI) - kd * LN2_LO;
    let mut p = 1.0 / 40_320.0; // 1/8!
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p *= r;
    let scale = f32::from_bits((k + 127) << 23);
    let e = scale * p + (scale - 1.0);
    let t = e / (e + 2.0);
    f32::from_bits(t.to_bits() | (bits & SIGN_32))
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite f64 of the same sign.
    fn ulps64(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }
    fn ulps32(a: f32, b: f32) -> u32 {
        (a.to_bits() as i32 - b.to_bits() as i32).unsigned_abs()
    }

    fn samples() -> impl Iterator<Item = f64> {
        // Log-spaced magnitudes from 1e-300 to 1e3, both signs, plus the exact breakpoints.
        let logs = (0..200_000).map(|i| 10f64.powf(-300.0 + 303.0 * i as f64 / 200_000.0));
        let linear = (0..200_000).map(|i| 30.0 * i as f64 / 200_000.0);
        let special = [
            0.0,
            0.5 * core::f64::consts::LN_2,
            20.0,
            22.0,
            1e-3,
            f64::MAX,
        ];
        logs.chain(linear).chain(special).flat_map(|a| [a, -a])
    }

    #[test]
    fn f64_within_3_ulp_of_the_c_library() {
        let mut worst = (0u64, 0.0);
        for x in samples() {
            let (got, want) = (tanh_f64(x), x.tanh());
            let d = ulps64(got, want);
            if d > worst.0 {
                worst = (d, x);
            }
        }
        assert!(worst.0 <= 3, "{worst:?}");
    }

    #[test]
    fn f32_within_3_ulp_of_the_c_library() {
        let mut worst = (0u32, 0.0);
        for x in samples() {
            let x = x as f32;
            let (got, want) = (tanh_f32(x), x.tanh());
            let d = ulps32(got, want);
            if d > worst.0 {
                worst = (d, x);
            }
        }
        assert!(worst.0 <= 3, "{worst:?}");
    }

    #[test]
    fn special_values() {
        assert!(tanh_f64(f64::NAN).is_nan());
        assert!(tanh_f32(f32::NAN).is_nan());
        assert_eq!(tanh_f64(f64::INFINITY), 1.0);
        assert_eq!(tanh_f64(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh_f32(f32::NEG_INFINITY), -1.0);
        assert_eq!(tanh_f64(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh_f64(0.0), 0.0);
        assert_eq!(tanh::<f64>(0.3), tanh_f64(0.3));
        assert_eq!(tanh::<f32>(0.3), tanh_f32(0.3));
    }
}
