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
//! f32: truncation below 2e-17 resp. 2e-8 relative) as `r + r² h(r)` with `h` by Estrin's
//! scheme (the friction loops wait on each tanh: a short chain beats Horner's fewer
//! instructions there), `2ᵏ` built from its exponent bits, the sign copied by bits. No branch depends on the argument (the clamp is a `min`); NaN stays NaN.
//! Accuracy: within 3 ulp of the C library's `tanh` (itself < 1 ulp) over the whole range
//! (checked in the tests).
//!
//! ## Sine and cosine
//!
//! Why: glibc's `sin`/`sincos` dominated the small plants' steps: an out-of-line call that
//! saves and restores the floating-point environment, ≈ 43 instructions per `sin` and ≈ 94 per
//! `sincos` at joint-angle magnitudes, with separate paths by magnitude (|x| < 2⁻²⁶, < 0.855469,
//! < 2.426265, < 105414350, …).
//!
//! [`sin_cos`] here: `k = round(x · 2/π)` by the 1.5·2⁵² shift, `r = x − k π/2` by Cody–Waite
//! with π/2 in parts whose products with `k` are exact, subtracted largest first (each
//! cancellation exact, so a tiny `r` next to a multiple of π/2 keeps its relative accuracy),
//! `|r| ≤ π/4`. Then one kernel per output, `u − u r² q(r²)` with `u = A r + B`: the quadrant
//! `k mod 4` picks `(A, B)` and the coefficients of `q` (those of `sin r`, `cos r`, `−sin r`,
//! `−cos r`) by an indexed load, so the swap and the signs cost nothing and [`sin`] or [`cos`]
//! alone evaluate a single polynomial. No branch depends on the argument. Cost, whatever the
//! argument: with the `f64` kernel in Horner's form 47 instructions for [`sin`], 70 for
//! [`sin_cos`] on x86-64 (as standalone functions, constants loaded; fewer inlined in a loop;
//! Estrin's form, now used, adds a few), 42 and 72 in `f32` on the
//! Cortex-M4F. Latency is the price: the reduction and the kernel's chain (Estrin's
//! scheme, four levels after `r²`) take longer than glibc's `sin` at |x| < 0.855, which skips
//! the reduction there; a loop whose steps wait on each sine (an open-loop RK4 pendulum) runs
//! slower, one with other work to overlap does not.
//! - `f64`: π/2 in fdlibm's 33 + 33 + 53 bits (`e_rem_pio2.c`), fdlibm's `k_sin.c`/`k_cos.c`
//!   polynomials (degree 13 and 14), Estrin's scheme. **Within 1 ulp of the C library
//!   (glibc's, itself < 1 ulp) for |x| ≤ 1000, within 2 ulp for |x| ≤ 2²⁰ π/2 ≈ 1.6·10⁶**
//!   (≈ 10⁶ arguments per range in the tests, tiny results next to the multiples of π/2
//!   included; not exhaustive). For 2²⁰ π/2 < |x| ≤ 2³², `k · π/2`'s first part is no longer
//!   exact: the error stays within ½ ulp(x) in absolute terms, as if the argument were off by
//!   its own rounding.
//! - `f32` (no `f64` operation, for the Cortex-M4F): π/2 in 8 + 11 + 11 + 11 + 24 bits (65
//!   bits; the first two are Cephes `sinf.c`'s `DP1`, `DP2`, doubled), Cephes `sinf.c`'s
//!   polynomials (degree 7 and 8). **Within 2 ulp of the C library for |x| ≤ 2¹³ π/2 ≈ 12868
//!   (checked exhaustively: 96.5 % of the arguments exact, 3.5 % 1 ulp, 1.4·10⁻⁵ 2 ulp, the
//!   first at 2.358)**; up to |x| ≤ 2¹⁶ within ½ ulp(x).
//! - Beyond 2³² (`f64`) or 2¹⁶ (`f32`) the reduced argument is set to 0 (a factor 0, no
//!   branch): the result is one of (0, ±1), (±1, 0) — bounded, no longer the sine. Joint
//!   angles are far below.
//! - Everywhere: |sin|, |cos| ≤ 1, `sin² + cos²` within 4 ε of 1, `sin_cos(0) = (0, 1)`
//!   exactly, NaN and ±∞ give NaN. `sin(−0)` is +0, not IEEE's −0 (keeping the sign would
//!   cost operations on every call).

use nalgebra::RealField;

/// `tanh x` on a fixed instruction path (module docs). `f64` and `f32` take their own path;
/// any other scalar falls back to its own `tanh`.
#[inline]
pub fn tanh<T: RealField + Copy>(x: T) -> T {
    match x.to_subset() {
        Some(v) if core::mem::size_of::<T>() == 8 => T::from_subset(&tanh_f64(v)),
        Some(v) if core::mem::size_of::<T>() == 4 => T::from_subset(&f64::from(tanh_f32(v as f32))),
        // Clamped as the f64 path is (1 − tanh 20 < ½ ulp(1)): a scalar whose own tanh is
        // sinh/cosh (dual numbers) would give ∞/∞ = NaN far out.
        _ => {
            let bound = nalgebra::convert::<f64, T>(20.0);
            x.clamp(-bound, bound).tanh()
        }
    }
}

/// `1/(i+2)!` for `i = 0..13`: the Taylor coefficients of `(eʳ − 1 − r)/r²`, shared by the
/// `f64` (all 13) and `f32` (the first 7, rounded) `tanh`.
const EXPM1_TAYLOR: [f64; 13] = [
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
    1.0 / 87_178_291_200.0,
];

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
    // eʳ − 1 = r + r² h(r), h the rest of the Taylor series to r¹⁴ (coefficients 1/(i+2)!),
    // by Estrin's scheme: the friction steps wait on this tanh in every RK4 stage, so the
    // depth of the chain (4 multiply–add levels after r⁸, against Horner's 13) is what they
    // pay. The one rounding near the result's magnitude is the final `r + r² h`, as in Horner.
    const C: [f64; 13] = EXPM1_TAYLOR;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let b0 = (C[0] + C[1] * r) + (C[2] + C[3] * r) * r2;
    let b1 = (C[4] + C[5] * r) + (C[6] + C[7] * r) * r2;
    let b2 = (C[8] + C[9] * r) + (C[10] + C[11] * r) * r2;
    let h = (b0 + b1 * r4) + (b2 + C[12] * r4) * r8;
    let p = r + r2 * h;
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
    // eʳ − 1 = r + r² h(r), h of degree 6 (to r⁸), by Estrin's scheme (as f64).
    const C: [f32; 7] = {
        let mut c = [0.0f32; 7];
        let mut i = 0;
        while i < 7 {
            c[i] = EXPM1_TAYLOR[i] as f32;
            i += 1;
        }
        c
    };
    let r2 = r * r;
    let r4 = r2 * r2;
    let h = ((C[0] + C[1] * r) + (C[2] + C[3] * r) * r2) + ((C[4] + C[5] * r) + C[6] * r2) * r4;
    let p = r + r2 * h;
    let scale = f32::from_bits((k + 127) << 23);
    let e = scale * p + (scale - 1.0);
    let t = e / (e + 2.0);
    f32::from_bits(t.to_bits() | (bits & SIGN_32))
}

/// `(sin x, cos x)` on a fixed instruction path (module docs, "sine and cosine"). `f64` and
/// `f32` take their own path; any other scalar falls back to its own `sin_cos`.
#[inline(always)]
pub fn sin_cos<T: RealField + Copy>(x: T) -> (T, T) {
    match x.to_subset() {
        Some(v) if core::mem::size_of::<T>() == 8 => {
            let (s, c) = sin_cos_f64(v);
            (T::from_subset(&s), T::from_subset(&c))
        }
        Some(v) if core::mem::size_of::<T>() == 4 => {
            // `f32 → f64 → f32` round trips are exact and folded away: no double-precision
            // operation is left on the step path.
            let (s, c) = sin_cos_f32(v as f32);
            (T::from_subset(&f64::from(s)), T::from_subset(&f64::from(c)))
        }
        _ => x.sin_cos(),
    }
}

/// `sin x` on a fixed instruction path: the reduction and one kernel, about half of
/// [`sin_cos`].
#[inline(always)]
pub fn sin<T: RealField + Copy>(x: T) -> T {
    match x.to_subset() {
        Some(v) if core::mem::size_of::<T>() == 8 => T::from_subset(&sin_f64(v)),
        Some(v) if core::mem::size_of::<T>() == 4 => T::from_subset(&f64::from(sin_f32(v as f32))),
        _ => x.sin(),
    }
}

/// `cos x` on a fixed instruction path: the reduction and one kernel.
#[inline(always)]
pub fn cos<T: RealField + Copy>(x: T) -> T {
    match x.to_subset() {
        Some(v) if core::mem::size_of::<T>() == 8 => T::from_subset(&cos_f64(v)),
        Some(v) if core::mem::size_of::<T>() == 4 => T::from_subset(&f64::from(cos_f32(v as f32))),
        _ => x.cos(),
    }
}

/// The kernels of `sin(r + n π/2)` for the four quadrants `n`: `u − u z q(z)` with
/// `u = A r + B`, `z = r²`, `q = a₀ + a₁z + … + a₆z⁶`, `(A, B)` = (1, 0), (0, 1), (−1, 0),
/// (0, −1) and `q` of `sin`, `cos`, `sin`, `cos`. `cos` of quadrant `n` is `sin` of quadrant
/// `n + 1`. Selecting the coefficients is a load indexed by `k mod 4`: no branch, and [`sin`]
/// or [`cos`] alone evaluate one polynomial, [`sin_cos`] two.
/// - even rows, `±sin r = ±(r − r³ q(r²))`: `q = −S1 − S2 z − … − S6 z⁵` from fdlibm k_sin.c
///   (Sun Microsystems 1993, as in FreeBSD msun and musl; a Remez fit,
///   |sin r / r − (1 + S1 r² + …)| ≤ 2⁻⁵⁸ on |r| ≤ π/4), `a₆ = 0`;
/// - odd rows, `±cos r = ±(1 − r² q(r²))`: `q = ½ − C1 z − … − C6 z⁶` from fdlibm k_cos.c
///   (Bruce D. Evans' revision; |cos r − (1 − r²/2 + C1 r⁴ + …)| ≤ 2⁻⁵⁸ on |r| ≤ π/4).
const SIN_COEFFS_64: [f64; 7] = [
    f64::from_bits(0x3fc5_5555_5555_5549), // −S1 = 1.666667e-01, S1 = 0xbfc5_5555_5555_5549
    f64::from_bits(0xbf81_1111_1110_f8a6), // −S2 = -8.333333e-03, S2 = 0x3f81_1111_1110_f8a6
    f64::from_bits(0x3f2a_01a0_19c1_61d5), // −S3 = 1.984127e-04, S3 = 0xbf2a_01a0_19c1_61d5
    f64::from_bits(0xbec7_1de3_57b1_fe7d), // −S4 = -2.755731e-06, S4 = 0x3ec7_1de3_57b1_fe7d
    f64::from_bits(0x3e5a_e5e6_8a2b_9ceb), // −S5 = 2.505076e-08, S5 = 0xbe5a_e5e6_8a2b_9ceb
    f64::from_bits(0xbde5_d93a_5acf_d57c), // −S6 = -1.589691e-10, S6 = 0x3de5_d93a_5acf_d57c
    0.0,
];
const COS_COEFFS_64: [f64; 7] = [
    0.5,
    f64::from_bits(0xbfa5_5555_5555_554c), // −C1 = -4.166667e-02, C1 = 0x3fa5_5555_5555_554c
    f64::from_bits(0x3f56_c16c_16c1_5177), // −C2 = 1.388889e-03, C2 = 0xbf56_c16c_16c1_5177
    f64::from_bits(0xbefa_01a0_19cb_1590), // −C3 = -2.480159e-05, C3 = 0x3efa_01a0_19cb_1590
    f64::from_bits(0x3e92_7e4f_809c_52ad), // −C4 = 2.755731e-07, C4 = 0xbe92_7e4f_809c_52ad
    f64::from_bits(0xbe21_ee9e_bdb4_b1c4), // −C5 = -2.087572e-09, C5 = 0x3e21_ee9e_bdb4_b1c4
    f64::from_bits(0x3da8_fae9_be88_38d4), // −C6 = 1.135965e-11, C6 = 0xbda8_fae9_be88_38d4
];

/// The kernels' coefficients as one array per coefficient, indexed by the quadrant (rows
/// `sin r`, `cos r`, `−sin r`, `−cos r`), not one row per quadrant: adjacent coefficients of a
/// row would invite the SLP vectorizer to pair operations with shuffles that cost more than
/// they save; separate arrays leave plain scalar code whose loads fold into the arithmetic.
const fn column_64<const I: usize>() -> [f64; 4] {
    [
        SIN_COEFFS_64[I],
        COS_COEFFS_64[I],
        SIN_COEFFS_64[I],
        COS_COEFFS_64[I],
    ]
}
const QUADRANT_NEG_A_64: [f64; 4] = [-1.0, 0.0, 1.0, 0.0];
const QUADRANT_B_64: [f64; 4] = [0.0, 1.0, 0.0, -1.0];
const QUADRANT_Q_64: [[f64; 4]; 7] = [
    column_64::<0>(),
    column_64::<1>(),
    column_64::<2>(),
    column_64::<3>(),
    column_64::<4>(),
    column_64::<5>(),
    column_64::<6>(),
];

/// `k mod 4` and `r = x − k π/2`, `k = round(x · 2/π)`; `r = 0` for |x| > 2³², NaN for
/// inf/NaN.
#[inline(always)]
fn reduce_f64(x: f64) -> (usize, f64) {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
                                                // π/2 in three parts (fdlibm e_rem_pio2.c `pio2_1`, `pio2_2`, `pio2_2t`): 33 + 33 + 53
                                                // bits, so `k · PIO2_1` and `k · PIO2_2` are exact for |k| < 2²⁰ and `x − k · PIO2_1` too;
                                                // a small remainder keeps its relative accuracy (each cancellation is exact).
    const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
    const PIO2_2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
    const PIO2_2T: f64 = f64::from_bits(0x3ba3_198a_2e03_7073);
    // Past this `r` would drift from [−π/4, π/4] (module docs).
    const LIMIT: f64 = 4_294_967_296.0; // 2³²
    let kd = x * core::f64::consts::FRAC_2_PI + SHIFT;
    let n = kd.to_bits() as usize & 3; // k mod 4 (the shift's offset 2⁵¹ is ≡ 0 mod 4)
    let kd = kd - SHIFT;
    let r = ((x - kd * PIO2_1) - kd * PIO2_2) - kd * PIO2_2T;
    // A factor 0 (beyond LIMIT) or 1 rather than a select of `r`: it stays branch-free, and
    // NaN · 0 keeps inf/NaN arguments NaN.
    let in_range = if x.abs() <= LIMIT { 1.0 } else { 0.0 };
    (n, r * in_range)
}

/// The kernel of quadrant `n` (see [`SIN_COEFFS_64`]) at `r`, given `z = r²`.
///
/// `q` as `a₀ + z h(z)` with `h` by Estrin's scheme: after `z` the chain is 4 multiply–add
/// levels instead of Horner's 6, and the one rounding at `q`'s own magnitude is the final
/// `a₀ + z h`, as in Horner (a plain Estrin split of `q` rounds three times there and lost the
/// 1-ulp bound). Loops that wait on each sine (an RK4 stage of a pendulum) pay the chain's
/// latency, not its instruction count: against Horner `spong_nominal` takes 1388 instead of
/// 1202 instructions per step (+15 %) and 133 instead of 140 ns, the open-loop peer pendulum 62 instead
/// of 69 µs per simulated second (`docs/performance.md`). `u` is written as `B − r·(−A)` so
/// that its subtraction does not pair with the polynomial's additions.
#[inline(always)]
fn kernel_f64(n: usize, r: f64, z: f64) -> f64 {
    let q = &QUADRANT_Q_64;
    let u = QUADRANT_B_64[n] - r * QUADRANT_NEG_A_64[n];
    let z2 = z * z;
    let z4 = z2 * z2;
    let h = ((q[1][n] + q[2][n] * z) + (q[3][n] + q[4][n] * z) * z2) + (q[5][n] + q[6][n] * z) * z4;
    let p = q[0][n] + z * h;
    u - (u * z) * p
}

/// [`sin_cos`] for `f64`.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    let (n, r) = reduce_f64(x);
    let z = r * r;
    (kernel_f64(n, r, z), kernel_f64((n + 1) & 3, r, z))
}

/// [`sin`] for `f64`.
#[inline(always)]
pub fn sin_f64(x: f64) -> f64 {
    let (n, r) = reduce_f64(x);
    kernel_f64(n, r, r * r)
}

/// [`cos`] for `f64`.
#[inline(always)]
pub fn cos_f64(x: f64) -> f64 {
    let (n, r) = reduce_f64(x);
    kernel_f64((n + 1) & 3, r, r * r)
}

/// [`SIN_COEFFS_64`] for `f32` (`q` of degree 3): Cephes sinf.c's polynomials
/// (S. L. Moshier, Cephes Math Library 2.2, 1992), `sin r = r + r³ (s₁ + s₂r² + s₃r⁴)`,
/// `cos r = 1 − r²/2 + r⁴ (c₁ + c₂r² + c₃r⁴)`, as `u − u z q(z)`.
const SIN_COEFFS_32: [f32; 4] = [
    0.16666655,    // −s₁, Cephes sincof s₁ = −1.6666654611e-1
    -0.008332161,  // −s₂, s₂ = 8.3321608736e-3
    1.9515296e-04, // −s₃, s₃ = −1.9515295891e-4
    0.0,
];
const COS_COEFFS_32: [f32; 4] = [
    0.5,
    -0.041666646,   // −c₁, Cephes coscof c₁ = 4.166664568298827e-2
    0.0013887316,   // −c₂, c₂ = −1.388731625493765e-3
    -2.4433157e-05, // −c₃, c₃ = 2.443315711809948e-5
];

const fn column_32<const I: usize>() -> [f32; 4] {
    [
        SIN_COEFFS_32[I],
        COS_COEFFS_32[I],
        SIN_COEFFS_32[I],
        COS_COEFFS_32[I],
    ]
}
const QUADRANT_A_32: [f32; 4] = [1.0, 0.0, -1.0, 0.0];
const QUADRANT_B_32: [f32; 4] = [0.0, 1.0, 0.0, -1.0];
const QUADRANT_Q_32: [[f32; 4]; 4] = [
    column_32::<0>(),
    column_32::<1>(),
    column_32::<2>(),
    column_32::<3>(),
];

/// `k mod 4` and `r = x − k π/2` in `f32` only (the Cortex-M4F has no double-precision unit);
/// `r = 0` for |x| > 2¹⁶, NaN for inf/NaN.
#[inline(always)]
fn reduce_f32(x: f32) -> (usize, f32) {
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2²³
                                     // π/2 in five parts: 8 + 11 + 11 + 11 bits (the first two are Cephes sinf.c's `DP1`,
                                     // `DP2` for π/4, doubled) and a 24-bit tail, 65 bits in all; `k · PIO2_1..4` are exact for
                                     // |k| < 2¹³. Each subtraction is exact when the remainder is small (the cancellation is
                                     // then exact, Sterbenz), so a tiny `x − k π/2` keeps its relative accuracy.
    const PIO2_1: f32 = 1.570_312_5; // 0x3fc9_0000
    const PIO2_2: f32 = f32::from_bits(0x39fd_a000); // 4.837_513e-4
    const PIO2_3: f32 = f32::from_bits(0x33a2_2000); // 7.549_534e-8
    const PIO2_4: f32 = f32::from_bits(0x2c34_6000); // 2.563_283e-12
    const PIO2_4T: f32 = f32::from_bits(0x248d_3132); // 6.123_234e-17
    const LIMIT: f32 = 65_536.0; // 2¹⁶
    let kd = x * core::f32::consts::FRAC_2_PI + SHIFT;
    let n = kd.to_bits() as usize & 3; // offset 2²² ≡ 0 mod 4
    let kd = kd - SHIFT;
    let r = (((x - kd * PIO2_1) - kd * PIO2_2) - kd * PIO2_3) - kd * PIO2_4;
    let r = r - kd * PIO2_4T;
    let in_range = if x.abs() <= LIMIT { 1.0 } else { 0.0 };
    (n, r * in_range)
}

/// The kernel of quadrant `n` (see [`SIN_COEFFS_32`]) at `r`, given `z = r²`.
#[inline(always)]
fn kernel_f32(n: usize, r: f32, z: f32) -> f32 {
    let q = &QUADRANT_Q_32;
    let u = r * QUADRANT_A_32[n] + QUADRANT_B_32[n];
    let q = (q[0][n] + z * q[1][n]) + (z * z) * (q[2][n] + z * q[3][n]);
    u - (u * z) * q
}

/// [`sin_cos`] for `f32`.
#[inline(always)]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    let (n, r) = reduce_f32(x);
    let z = r * r;
    (kernel_f32(n, r, z), kernel_f32((n + 1) & 3, r, z))
}

/// [`sin`] for `f32`.
#[inline(always)]
pub fn sin_f32(x: f32) -> f32 {
    let (n, r) = reduce_f32(x);
    kernel_f32(n, r, r * r)
}

/// [`cos`] for `f32`.
#[inline(always)]
pub fn cos_f32(x: f32) -> f32 {
    let (n, r) = reduce_f32(x);
    kernel_f32((n + 1) & 3, r, r * r)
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

    /// Ulps between two finite f64 on the ordered line (works across zero).
    fn ulps_signed64(a: f64, b: f64) -> u64 {
        let ord = |v: f64| {
            let i = v.to_bits() as i64;
            if i < 0 {
                i64::MIN - i
            } else {
                i
            }
        };
        (i128::from(ord(a)) - i128::from(ord(b))).unsigned_abs() as u64
    }
    fn ulps_signed32(a: f32, b: f32) -> u32 {
        let ord = |v: f32| {
            let i = v.to_bits() as i32;
            if i < 0 {
                i32::MIN - i
            } else {
                i
            }
        };
        (i64::from(ord(a)) - i64::from(ord(b))).unsigned_abs() as u32
    }

    /// Deterministic uniform numbers in [0, 1) (SplitMix64).
    fn uniform(seed: u64) -> impl Iterator<Item = f64> {
        let mut rng = crate::random::SplitMix64::new(seed);
        core::iter::repeat_with(move || rng.next_u64() as f64 / 18_446_744_073_709_551_616.0)
    }

    /// ≈ 10⁶ arguments with |x| ≤ `bound`: uniform on nested ranges, log-spaced magnitudes
    /// from 1e-300, and the floats within 64 ulp of the multiples k π/2 up to `bound`.
    fn trig_samples(bound: f64, steps_to_zero: impl Fn(f64) -> Vec<f64>) -> Vec<f64> {
        let mut out = Vec::new();
        for (i, range) in [core::f64::consts::FRAC_PI_4, 7.0, 100.0, bound]
            .into_iter()
            .enumerate()
        {
            out.extend(
                uniform(i as u64)
                    .take(200_000)
                    .map(|u| (2.0 * u - 1.0) * range),
            );
        }
        let top = bound.log10();
        out.extend((0..100_000).map(|i| 10f64.powf(-300.0 + (top + 300.0) * i as f64 / 1e5)));
        let kmax = (bound / core::f64::consts::FRAC_PI_2) as u64;
        let ks = (0..=64u64).chain(uniform(9).take(800).map(|u| (u * kmax as f64) as u64));
        for k in ks {
            out.extend(steps_to_zero(k as f64 * core::f64::consts::FRAC_PI_2));
        }
        out.extend([
            0.0,
            core::f64::consts::FRAC_PI_4,
            core::f64::consts::FRAC_PI_2,
            bound,
        ]);
        let negated: Vec<f64> = out.iter().map(|x| -x).collect();
        out.extend(negated);
        out
    }

    /// Floats within 64 ulp of `c`, in f64 (`next_up`/`next_down`: across zero too).
    fn near64(c: f64) -> Vec<f64> {
        let (mut up, mut down) = (c, c);
        let mut out = vec![c];
        for _ in 0..64 {
            (up, down) = (up.next_up(), down.next_down());
            out.extend([up, down]);
        }
        out
    }
    fn near32(c: f64) -> Vec<f64> {
        let c = c as f32;
        let (mut up, mut down) = (c, c);
        let mut out = vec![f64::from(c)];
        for _ in 0..64 {
            (up, down) = (up.next_up(), down.next_down());
            out.extend([f64::from(up), f64::from(down)]);
        }
        out
    }

    /// Worst ulp distance of (sin, cos) from the C library, and where.
    fn worst64(xs: &[f64]) -> (u64, f64) {
        let mut worst = (0, 0.0);
        for &x in xs {
            let (s, c) = sin_cos_f64(x);
            let (ws, wc) = x.sin_cos();
            let d = ulps_signed64(s, ws).max(ulps_signed64(c, wc));
            if d > worst.0 {
                worst = (d, x);
            }
        }
        worst
    }
    fn worst32(xs: &[f64]) -> (u32, f32) {
        let mut worst = (0, 0.0);
        for &x in xs {
            let x = x as f32;
            let (s, c) = sin_cos_f32(x);
            let (ws, wc) = x.sin_cos();
            let d = ulps_signed32(s, ws).max(ulps_signed32(c, wc));
            if d > worst.0 {
                worst = (d, x);
            }
        }
        worst
    }

    const F64_RANGE: f64 = 1_048_576.0 * core::f64::consts::FRAC_PI_2; // 2²⁰ π/2
    const F32_RANGE: f64 = 8_192.0 * core::f64::consts::FRAC_PI_2; // 2¹³ π/2

    #[test]
    fn sin_cos_f64_within_1_ulp_of_the_c_library_to_1000_and_2_ulp_to_2e20() {
        for bound in [1.0, 10.0, 1e3] {
            let worst = worst64(&trig_samples(bound, near64));
            assert!(worst.0 <= 1, "|x| ≤ {bound}: {worst:?}");
        }
        let worst = worst64(&trig_samples(F64_RANGE, near64));
        assert!(worst.0 <= 2, "{worst:?}");
    }

    #[test]
    fn sin_cos_f32_within_2_ulp_of_the_c_library() {
        // Exhaustively ≤ 2 ulp over the whole range too (`sin_cos_f32_exhaustive`).
        let worst = worst32(&trig_samples(F32_RANGE, near32));
        assert!(worst.0 <= 2, "{worst:?}");
    }

    #[test]
    fn sin_cos_beyond_the_exact_range_up_to_the_limit() {
        // As if `x` were off by at most ½ ulp(x): the error of the argument itself.
        for u in uniform(3).take(200_000) {
            let x = F64_RANGE + (4_294_967_296.0 - F64_RANGE) * u;
            let (s, c) = sin_cos_f64(x);
            let (ws, wc) = x.sin_cos();
            let ulp_x = x.next_up() - x;
            assert!((s - ws).abs().max((c - wc).abs()) <= 0.5 * ulp_x, "{x}");
        }
        for u in uniform(4).take(200_000) {
            let x = (F32_RANGE + (65_536.0 - F32_RANGE) * u) as f32;
            let (s, c) = sin_cos_f32(x);
            let (ws, wc) = x.sin_cos();
            let ulp_x = x.next_up() - x;
            assert!((s - ws).abs().max((c - wc).abs()) <= 0.5 * ulp_x, "{x}");
        }
    }

    #[test]
    fn sin_cos_bounded_and_on_the_unit_circle() {
        let mut xs = trig_samples(F64_RANGE, near64);
        // Beyond the limits as well: bounded there, only not accurate.
        xs.extend(uniform(5).take(100_000).map(|u| 10f64.powf(300.0 * u)));
        xs.extend([
            4_294_967_296.0f64.next_up(),
            65_536.0f64.next_up(),
            f64::MAX,
        ]);
        for x in xs {
            let (s, c) = sin_cos_f64(x);
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}");
            assert!((s * s + c * c - 1.0).abs() <= 4.0 * f64::EPSILON, "{x}");
            let x = (x as f32).min(f32::MAX); // not inf (NaN is tested elsewhere)
            let (s, c) = sin_cos_f32(x);
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}");
            assert!((s * s + c * c - 1.0).abs() <= 4.0 * f32::EPSILON, "{x}");
        }
    }

    #[test]
    fn sin_cos_special_values() {
        use core::f64::consts::{FRAC_PI_2, PI};
        assert_eq!(sin_cos_f64(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_f32(0.0), (0.0, 1.0));
        // −0 gives +0 (not IEEE's −0: keeping the sign would cost two operations per kernel).
        assert_eq!(sin_cos_f64(-0.0), (0.0, 1.0));
        assert_eq!(sin_cos_f32(-0.0), (0.0, 1.0));
        // Around ±π/2 and π: the same doubles as the C library (exactly 1, and the tiny
        // residues cos(π/2) ≈ 6.1e-17, sin(π) ≈ 1.2e-16 to the last bit).
        for x in [FRAC_PI_2, -FRAC_PI_2, PI, -PI, 3.0 * FRAC_PI_2] {
            assert_eq!(sin_cos_f64(x), x.sin_cos(), "{x}");
            let x = x as f32;
            assert_eq!(sin_cos_f32(x), x.sin_cos(), "{x}");
        }
        for x in near64(FRAC_PI_2).into_iter().chain(near64(-FRAC_PI_2)) {
            let (s, c) = sin_cos_f64(x);
            assert_eq!(s.abs(), 1.0, "{x}");
            assert!(ulps_signed64(c, x.cos()) <= 1, "{x}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos_f64(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
            let (s, c) = sin_cos_f32(x as f32);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        assert_eq!(sin_cos::<f64>(0.3), sin_cos_f64(0.3));
        assert_eq!(sin_cos::<f32>(0.3), sin_cos_f32(0.3));
        assert_eq!((sin::<f64>(0.3), cos::<f64>(0.3)), sin_cos_f64(0.3));
        assert_eq!((sin::<f32>(0.3), cos::<f32>(0.3)), sin_cos_f32(0.3));
    }

    /// Every f32 in |x| ≤ 2¹³ π/2 against the C library (≈ 2.4·10⁹ arguments, ≈ 2 min):
    /// worst 2 ulp (first at 2.3579543), 1.4·10⁻⁵ of the arguments 2 ulp, 3.5 % 1 ulp, the rest
    /// exact.
    /// `cargo test -p flex-dyn --release --features std -- --ignored sin_cos_f32_exhaustive`
    #[test]
    #[ignore]
    fn sin_cos_f32_exhaustive() {
        let mut worst = (0u32, 0.0f32);
        let mut hist = [0u64; 4];
        let top = (8192.0 * core::f32::consts::FRAC_PI_2).to_bits();
        for bits in 0..=top {
            for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
                let (s, c) = sin_cos_f32(x);
                let (ws, wc) = x.sin_cos();
                let d = ulps_signed32(s, ws).max(ulps_signed32(c, wc));
                hist[(d as usize).min(3)] += 1;
                if d > worst.0 {
                    worst = (d, x);
                }
            }
        }
        println!("f32 exhaustive: worst {worst:?}, histogram 0/1/2/3+ ulp {hist:?}");
        assert!(worst.0 <= 2, "{worst:?}");
    }
}
