//! Reference trajectories (flex-ctrl `trajectory`): boundary conditions, the seed 002 eq. 24
//! closed form, derivative consistency, peak values, holding outside the interval, f32 vs f64,
//! the seed 004 references, and parameter validation.

mod common;

use common::{assert_close, Sampler};
use core::f64::consts::{FRAC_PI_2, PI};
use flex_ctrl::trajectory::{
    Endpoint, ExponentialReference, PlanarLine, Polynomial, Sample, Sinusoid, StraightLine,
    Trajectory, MAX_DERIVATIVE_ORDER,
};
use flex_dyn::nalgebra::{RealField, SVector, Vector1, Vector2, Vector3};

// ---------------------------------------------------------------- builders, generic in T

fn c<T: RealField + Copy>(x: f64) -> T {
    flex_dyn::nalgebra::convert::<f64, T>(x)
}
fn v3<T: RealField + Copy>(x: [f64; 3]) -> SVector<T, 3> {
    Vector3::new(c(x[0]), c(x[1]), c(x[2]))
}

/// A cubic with non-zero boundary velocities on three axes, over [0.25, 1.75] (times exact in f32 and f64) s.
fn cubic<T: RealField + Copy>() -> Result<Polynomial<T, 3>, flex_dyn::ParamError> {
    Polynomial::cubic(
        c(0.25),
        c(1.75),
        v3([0.0, 1.0, -0.5]),
        v3([0.2, -1.0, 0.0]),
        v3([FRAC_PI_2, -0.3, 2.0]),
        v3([0.0, 0.5, -2.0]),
    )
}

fn quintic_ends<T: RealField + Copy>() -> (Endpoint<T, 3>, Endpoint<T, 3>) {
    (
        Endpoint {
            position: v3([0.0, 1.0, -0.5]),
            velocity: v3([0.2, -1.0, 0.0]),
            acceleration: v3([1.5, 0.0, -3.0]),
        },
        Endpoint {
            position: v3([FRAC_PI_2, -0.3, 2.0]),
            velocity: v3([0.0, 0.5, -2.0]),
            acceleration: v3([-2.0, 4.0, 0.5]),
        },
    )
}

/// A quintic with non-zero boundary velocities and accelerations, over [0.25, 1.75] s.
fn quintic<T: RealField + Copy>() -> Result<Polynomial<T, 3>, flex_dyn::ParamError> {
    let (start, end) = quintic_ends::<T>();
    Polynomial::quintic(c(0.25), c(1.75), &start, &end)
}

fn sinusoid<T: RealField + Copy>() -> Result<Sinusoid<T, 3>, flex_dyn::ParamError> {
    // Seed 004 §6.1: 2 sin 8t, a 20 rad/s test signal, and one with offset and phase.
    Sinusoid::new(
        v3([0.0, 0.0, 0.4]),
        v3([2.0, 0.3, -1.0]),
        v3([8.0, 20.0, 3.0]),
        v3([0.0, 0.0, 0.7]),
    )
}

fn exponential<T: RealField + Copy>() -> Result<ExponentialReference<T, 2>, flex_dyn::ParamError> {
    ExponentialReference::rest_to_rest(
        c(0.5),
        Vector2::new(c(0.0), c(-1.0)),
        Vector2::new(c(FRAC_PI_2), c(0.5)),
        c(1.0),
        c(1.2),
    )
}

fn line<T: RealField + Copy>() -> Result<PlanarLine<T>, flex_dyn::ParamError> {
    StraightLine::new(
        c(0.25),
        c(1.25),
        Vector2::new(c(0.6), c(-0.1)),
        Vector2::new(c(0.1), c(0.5)),
    )
}

/// What every test returns: a rejected valid parameter set fails the test through `?`.
type TestResult = Result<(), Box<dyn std::error::Error>>;

/// Largest |entry| of each derivative order over 401 samples on [lo, hi]: the scale the
/// tolerances are relative to.
fn scales<R: Trajectory<f64, D>, const D: usize>(r: &R, lo: f64, hi: f64) -> [f64; 6] {
    let mut out = [0.0; 6];
    for i in 0..=400 {
        let s = r.sample(lo + (hi - lo) * i as f64 / 400.0);
        for (k, o) in out.iter_mut().enumerate() {
            *o = o.max(s.derivatives[k].abs().max());
        }
    }
    out
}

// ---------------------------------------------------------------- boundary conditions

#[test]
fn cubic_meets_position_and_velocity_at_both_ends() -> TestResult {
    let p = cubic::<f64>()?;
    let (a, b) = (p.sample(0.25), p.sample(1.75));
    let want = [
        (a.position(), [0.0, 1.0, -0.5]),
        (a.velocity(), [0.2, -1.0, 0.0]),
        (b.position(), [FRAC_PI_2, -0.3, 2.0]),
        (b.velocity(), [0.0, 0.5, -2.0]),
    ];
    for (got, want) in want {
        for i in 0..3 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12,
                "cubic boundary: {} vs {}",
                got[i],
                want[i]
            );
        }
    }
    // A cubic has no 4th or 5th derivative.
    assert_eq!(p.coefficients()[4], Vector3::zeros());
    assert_eq!(p.coefficients()[5], Vector3::zeros());
    Ok(())
}

#[test]
fn quintic_meets_position_velocity_acceleration_at_both_ends() -> TestResult {
    let p = quintic::<f64>()?;
    let (start, end) = quintic_ends::<f64>();
    for (t, e) in [(0.25, start), (1.75, end)] {
        let s = p.sample(t);
        for (k, want) in [e.position, e.velocity, e.acceleration].iter().enumerate() {
            let err = (s.derivatives[k] - want).abs().max();
            assert!(err <= 1e-12, "quintic order {k} at t = {t}: error {err}");
        }
    }
    Ok(())
}

/// Seed 002 eq. 24 with its two misprints corrected (a₂ = y''₀/2; a₄'s acceleration term
/// +T³(3y''₀ − 2y''_f)), for t₀ = 0.
fn eq24_corrected(y0: f64, v0: f64, a0: f64, yf: f64, vf: f64, af: f64, tf: f64) -> [f64; 6] {
    let h = yf - y0;
    let d = 2.0 * tf.powi(5);
    [
        y0,
        v0,
        a0 / 2.0,
        (20.0 * tf.powi(2) * h - 4.0 * tf.powi(3) * (2.0 * vf + 3.0 * v0)
            + tf.powi(4) * (af - 3.0 * a0))
            / d,
        (-30.0 * tf * h
            + 2.0 * tf.powi(2) * (7.0 * vf + 8.0 * v0)
            + tf.powi(3) * (3.0 * a0 - 2.0 * af))
            / d,
        (12.0 * h - 6.0 * tf * (vf + v0) + tf.powi(2) * (af - a0)) / d,
    ]
}

/// Seed 002 eq. 24 exactly as printed.
fn eq24_as_printed(y0: f64, v0: f64, a0: f64, yf: f64, vf: f64, af: f64, tf: f64) -> [f64; 6] {
    let h = yf - y0;
    let d = 2.0 * tf.powi(5);
    [
        y0,
        v0,
        a0,
        (20.0 * tf.powi(2) * h - 4.0 * tf.powi(3) * (2.0 * vf + 3.0 * v0)
            + tf.powi(4) * (af - 3.0 * a0))
            / d,
        (-30.0 * tf * h + 2.0 * tf.powi(2) * (7.0 * vf + 8.0 * v0)
            - tf.powi(3) * (3.0 * af - 2.0 * a0))
            / d,
        (12.0 * h - 6.0 * tf * (vf + v0) + tf.powi(2) * (af - a0)) / d,
    ]
}

fn horner(a: &[f64; 6], t: f64) -> f64 {
    a.iter().rev().fold(0.0, |acc, &ak| acc * t + ak)
}

#[test]
fn quintic_equals_seed002_eq24_closed_form() -> TestResult {
    // Seed 002 eq. 42 (0 → 90° in 1 s, rest to rest) and a case with every condition non-zero.
    let cases = [
        (0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 1.0),
        (0.2, -0.7, 1.5, 1.9, 0.4, -2.5, 1.3),
    ];
    let mut rng = Sampler::new(24);
    for (y0, v0, a0, yf, vf, af, tf) in cases {
        let p = (Polynomial::quintic(
            0.0,
            tf,
            &Endpoint {
                position: Vector1::new(y0),
                velocity: Vector1::new(v0),
                acceleration: Vector1::new(a0),
            },
            &Endpoint {
                position: Vector1::new(yf),
                velocity: Vector1::new(vf),
                acceleration: Vector1::new(af),
            },
        ))?;
        let want = eq24_corrected(y0, v0, a0, yf, vf, af, tf);
        for (k, (got, want)) in p.coefficients().iter().zip(want).enumerate() {
            assert_close(&format!("a{k}"), got[0], want, 1e-13, 1e-12);
        }
        for _ in 0..200 {
            let t = rng.uniform(0.0, tf);
            assert_close(
                "y_d(t) vs eq. 24",
                p.sample(t).position()[0],
                horner(&want, t),
                1e-13,
                1e-12,
            );
        }
    }
    // Eq. 42 in closed form: y = 90° (10u³ − 15u⁴ + 6u⁵).
    let p =
        (Polynomial::quintic_rest_to_rest(0.0, 1.0, Vector1::new(0.0), Vector1::new(FRAC_PI_2)))?;
    for i in 0..=100 {
        let u = i as f64 / 100.0;
        let want = FRAC_PI_2 * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5));
        assert_close(
            "eq. 42 quintic",
            p.sample(u).position()[0],
            want,
            1e-14,
            1e-14,
        );
    }
    Ok(())
}

#[test]
fn seed002_eq24_as_printed_misses_the_acceleration_conditions() -> TestResult {
    // With non-zero boundary accelerations the printed eq. 24 does not meet eq. 23 …
    let (y0, v0, a0, yf, vf, af, tf) = (0.2, -0.7, 1.5, 1.9, 0.4, -2.5, 1.3);
    let printed = eq24_as_printed(y0, v0, a0, yf, vf, af, tf);
    let acc = |a: &[f64; 6], t: f64| {
        2.0 * a[2] + 6.0 * a[3] * t + 12.0 * a[4] * t * t + 20.0 * a[5] * t.powi(3)
    };
    assert_close(
        "printed ÿ(0) = 2·y''₀",
        acc(&printed, 0.0),
        2.0 * a0,
        1e-12,
        1e-12,
    );
    assert!(
        (acc(&printed, tf) - af).abs() > 1.0,
        "printed ÿ(t_f) = {} should miss {af}",
        acc(&printed, tf)
    );
    assert!(
        (horner(&printed, tf) - yf).abs() > 0.1,
        "printed y(t_f) should miss y_f"
    );
    // … the corrected form does, and the two coincide rest to rest (eq. 42), so the paper's
    // figures are unaffected.
    let fixed = eq24_corrected(y0, v0, a0, yf, vf, af, tf);
    assert_close("corrected ÿ(t_f)", acc(&fixed, tf), af, 1e-12, 1e-12);
    assert_close("corrected y(t_f)", horner(&fixed, tf), yf, 1e-12, 1e-12);
    let rest_printed = eq24_as_printed(0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 1.0);
    let rest_fixed = eq24_corrected(0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 1.0);
    assert_eq!(rest_printed, rest_fixed);
    Ok(())
}

#[test]
fn rest_to_rest_cubic_equals_closed_form() -> TestResult {
    let (t0, tf, y0, yf) = (0.5, 2.5, -0.4, 1.1);
    let p = (Polynomial::cubic_rest_to_rest(t0, tf, Vector1::new(y0), Vector1::new(yf)))?;
    for i in 0..=100 {
        let u = i as f64 / 100.0;
        let want = y0 + (yf - y0) * (3.0 * u * u - 2.0 * u.powi(3));
        assert_close(
            "cubic y",
            p.sample(t0 + u * (tf - t0)).position()[0],
            want,
            1e-14,
            1e-14,
        );
    }
    Ok(())
}

// ---------------------------------------------------------------- peak values

#[test]
fn rest_to_rest_peaks_match_closed_form() -> TestResult {
    let (t0, tf, h) = (0.25, 1.25, FRAC_PI_2);
    let big_t = tf - t0;
    let q = (Polynomial::quintic_rest_to_rest(t0, tf, Vector1::new(0.0), Vector1::new(h)))?;
    let cu = (Polynomial::cubic_rest_to_rest(t0, tf, Vector1::new(0.0), Vector1::new(h)))?;
    let mid = 0.5 * (t0 + tf);

    // Quintic: peak velocity 15/8·h/T at mid-time; peak |acceleration| 10/√3·h/T² at
    // u = 1/2 ± √3/6; jerk 60 h/T³ at the ends; constant 5th derivative 720 h/T⁵.
    assert_close(
        "quintic peak velocity",
        q.sample(mid).velocity()[0],
        15.0 / 8.0 * h / big_t,
        1e-14,
        0.0,
    );
    let u_acc = 0.5 - 3f64.sqrt() / 6.0;
    let a_peak = 10.0 / 3f64.sqrt() * h / big_t.powi(2);
    assert_close(
        "quintic peak acceleration",
        q.sample(t0 + u_acc * big_t).acceleration()[0],
        a_peak,
        1e-13,
        0.0,
    );
    assert_close(
        "quintic jerk at t0",
        q.sample(t0).jerk()[0],
        60.0 * h / big_t.powi(3),
        1e-13,
        0.0,
    );
    assert_close(
        "quintic 5th derivative",
        q.sample(0.9).crackle()[0],
        720.0 * h / big_t.powi(5),
        1e-13,
        0.0,
    );
    // Seed 002 §5: "a peak velocity reaching more than 160°/sec": 15/8 · 90° = 168.75°/s.
    assert_close(
        "eq. 42 peak velocity (deg/s)",
        q.sample(mid).velocity()[0].to_degrees(),
        168.75,
        1e-13,
        0.0,
    );
    // … and the closed forms really are the maxima over a dense grid.
    let s = scales(&q, t0, tf);
    assert_close("grid max velocity", s[1], 15.0 / 8.0 * h / big_t, 1e-4, 0.0);
    assert_close("grid max acceleration", s[2], a_peak, 1e-4, 0.0);
    assert!(s[1] <= 15.0 / 8.0 * h / big_t * (1.0 + 1e-14) && s[2] <= a_peak * (1.0 + 1e-14));

    // Cubic: peak velocity 3/2·h/T at mid-time, peak |acceleration| 6h/T² at the ends.
    assert_close(
        "cubic peak velocity",
        cu.sample(mid).velocity()[0],
        1.5 * h / big_t,
        1e-14,
        0.0,
    );
    assert_close(
        "cubic peak acceleration",
        cu.sample(t0).acceleration()[0],
        6.0 * h / big_t.powi(2),
        1e-14,
        0.0,
    );
    let s = scales(&cu, t0, tf);
    assert_close("cubic grid max velocity", s[1], 1.5 * h / big_t, 1e-4, 0.0);
    assert!(s[1] <= 1.5 * h / big_t * (1.0 + 1e-14));
    Ok(())
}

// ---------------------------------------------------------------- derivative consistency

/// Derivative k+1 equals the central difference of derivative k, k = 0 … 4, at `n` seeded
/// times in [lo, hi], relative to the trajectory's scale for order k+1.
fn check_derivatives<R: Trajectory<f64, D>, const D: usize>(
    name: &str,
    r: &R,
    lo: f64,
    hi: f64,
    seed: u64,
) {
    let scale = scales(r, lo, hi);
    let h = 1e-5 * (hi - lo);
    let mut rng = Sampler::new(seed);
    for _ in 0..100 {
        let t = rng.uniform(lo + 2.0 * h, hi - 2.0 * h);
        let (minus, here, plus) = (r.sample(t - h), r.sample(t), r.sample(t + h));
        for k in 0..MAX_DERIVATIVE_ORDER {
            let fd = (plus.derivatives[k] - minus.derivatives[k]) / (2.0 * h);
            for i in 0..D {
                assert_close(
                    &format!("{name}: order {} axis {i} at t = {t}", k + 1),
                    here.derivatives[k + 1][i],
                    fd[i],
                    1e-6,
                    scale[k + 1].max(1e-9),
                );
            }
        }
    }
}

#[test]
fn every_derivative_is_the_finite_difference_of_the_one_below() -> TestResult {
    check_derivatives("cubic", &cubic::<f64>()?, 0.25, 1.75, 1);
    check_derivatives("quintic", &quintic::<f64>()?, 0.25, 1.75, 2);
    check_derivatives("sinusoid", &sinusoid::<f64>()?, -1.0, 3.0, 3);
    check_derivatives("exponential", &exponential::<f64>()?, 0.5, 8.0, 4);
    check_derivatives(
        "eq. 88 as printed",
        &ExponentialReference::<f64, 2>::taghirad_khosravi_two_link(),
        0.0,
        8.0,
        5,
    );
    check_derivatives("line", &line::<f64>()?, 0.25, 1.25, 6);
    // The 5th derivative of a quintic is constant: its own difference vanishes.
    let q = quintic::<f64>()?;
    let d = q.sample(1.2).crackle() - q.sample(0.4).crackle();
    assert!(
        d.abs().max() <= 1e-9 * q.sample(1.0).crackle().abs().max(),
        "quintic 5th derivative not constant: {d}"
    );
    Ok(())
}

// ---------------------------------------------------------------- outside the interval

fn assert_rests_at<const D: usize>(what: &str, s: &Sample<f64, D>, position: &SVector<f64, D>) {
    assert_eq!(s.position(), *position, "{what}: position");
    for k in 1..=MAX_DERIVATIVE_ORDER {
        assert_eq!(
            s.derivatives[k],
            SVector::<f64, D>::zeros(),
            "{what}: derivative {k}"
        );
    }
}

#[test]
fn polynomials_hold_end_values_with_zero_derivatives_outside_interval() -> TestResult {
    let (start, end) = quintic_ends::<f64>();
    for (name, p) in [("cubic", cubic::<f64>()?), ("quintic", quintic::<f64>()?)] {
        for t in [-10.0, 0.0, 0.25 - 1e-9] {
            assert_rests_at(
                &format!("{name} before t0 (t = {t})"),
                &p.sample(t),
                &start.position,
            );
        }
        for t in [1.75 + 1e-9, 2.0, 1e6] {
            assert_rests_at(
                &format!("{name} after tf (t = {t})"),
                &p.sample(t),
                &end.position,
            );
        }
        // Inside, the boundary velocities are not zero: the hold really is a switch.
        assert!(p.sample(1.75).velocity().abs().max() > 0.4);
    }
    let l = line::<f64>()?;
    assert_rests_at("line before", &l.sample(0.0), &Vector2::new(0.6, -0.1));
    assert_rests_at("line after", &l.sample(5.0), &l.end_point_m());
    let e = exponential::<f64>()?;
    assert_rests_at(
        "exponential before t0",
        &e.sample(0.0),
        &Vector2::new(0.0, -1.0),
    );
    Ok(())
}

// ---------------------------------------------------------------- f32 vs f64

fn assert_f32_matches_f64<R32, R64, const D: usize>(
    name: &str,
    r32: &R32,
    r64: &R64,
    lo: f64,
    hi: f64,
) where
    R32: Trajectory<f32, D>,
    R64: Trajectory<f64, D>,
{
    let scale = scales(r64, lo, hi);
    for i in 0..=200 {
        let t = lo + (hi - lo) * i as f64 / 200.0;
        // Evaluate both at the same (f32-representable) time.
        let t32 = t as f32;
        let (a, b) = (r32.sample(t32), r64.sample(t32 as f64));
        for (k, scale) in scale.iter().enumerate() {
            for j in 0..D {
                assert_close(
                    &format!("{name} f32 vs f64: order {k} axis {j} at t = {t}"),
                    a.derivatives[k][j] as f64,
                    b.derivatives[k][j],
                    1e-5,
                    scale.max(1e-6),
                );
            }
        }
    }
}

#[test]
fn f32_evaluation_agrees_with_f64() -> TestResult {
    assert_f32_matches_f64("cubic", &cubic::<f32>()?, &cubic::<f64>()?, 0.0, 2.0);
    assert_f32_matches_f64("quintic", &quintic::<f32>()?, &quintic::<f64>()?, 0.0, 2.0);
    assert_f32_matches_f64(
        "sinusoid",
        &sinusoid::<f32>()?,
        &sinusoid::<f64>()?,
        0.0,
        2.0,
    );
    assert_f32_matches_f64(
        "exponential",
        &exponential::<f32>()?,
        &exponential::<f64>()?,
        0.0,
        8.0,
    );
    assert_f32_matches_f64(
        "eq. 88",
        &ExponentialReference::<f32, 2>::taghirad_khosravi_two_link(),
        &ExponentialReference::<f64, 2>::taghirad_khosravi_two_link(),
        0.0,
        8.0,
    );
    assert_f32_matches_f64("line", &line::<f32>()?, &line::<f64>()?, 0.0, 1.5);
    Ok(())
}

// ---------------------------------------------------------------- seed 004 references

#[test]
fn seed004_single_link_sinusoid_is_2_sin_8t() -> TestResult {
    let s = (Sinusoid::<f64, 1>::zero_phase(2.0, 8.0))?;
    assert_close(
        "q_d(π/16)",
        s.sample(PI / 16.0).position()[0],
        2.0,
        1e-15,
        0.0,
    );
    assert_close("q̇_d(0)", s.sample(0.0).velocity()[0], 16.0, 1e-15, 0.0);
    assert_close(
        "q̈_d(π/16)",
        s.sample(PI / 16.0).acceleration()[0],
        -128.0,
        1e-14,
        0.0,
    );
    assert_close(
        "q_d⁽⁵⁾(0)",
        s.sample(0.0).crackle()[0],
        2.0 * 8f64.powi(5),
        1e-15,
        0.0,
    );
    let mut rng = Sampler::new(8);
    for _ in 0..100 {
        let t = rng.uniform(0.0, 10.0);
        assert_close(
            "2 sin 8t",
            s.sample(t).position()[0],
            2.0 * (8.0 * t).sin(),
            1e-15,
            1e-15,
        );
    }
    // The 20 rad/s test of Fig. 8: acceleration amplitude A ω² = 800 rad/s² for A = 2.
    let fast = (Sinusoid::<f64, 1>::zero_phase(2.0, 20.0))?;
    assert_close(
        "20 rad/s peak acceleration",
        fast.sample(PI / 40.0).acceleration()[0],
        -800.0,
        1e-13,
        0.0,
    );
    Ok(())
}

#[test]
fn seed004_eq88_is_the_rounded_rest_to_rest_exponential() -> TestResult {
    let exact = (ExponentialReference::<f64, 2>::rest_to_rest(
        0.0,
        Vector2::zeros(),
        Vector2::repeat(FRAC_PI_2),
        1.0,
        1.2,
    ))?;
    let printed = ExponentialReference::<f64, 2>::taghirad_khosravi_two_link();
    // Exact weights: π/2 · 5 and −π/2 · 6; the paper prints 7.8539 and −9.428.
    assert_close("weight 1", exact.weights()[0][0], 2.5 * PI, 1e-15, 0.0);
    assert_close("weight 2", exact.weights()[1][0], -3.0 * PI, 1e-15, 0.0);
    assert!((7.8539 - 2.5 * PI).abs() < 1e-4);
    assert!(
        (9.428 - 3.0 * PI).abs() > 3e-3,
        "9.428 is not 3π rounded (3π = 9.42478)"
    );
    // The exact curve starts at rest at 0 and tends to π/2 …
    let s0 = exact.sample(0.0);
    assert!(s0.position().abs().max() <= 1e-15 && s0.velocity().abs().max() <= 1e-15);
    assert_close(
        "exact ÿ(0) = (π/2)/(τ₁τ₂)",
        s0.acceleration()[0],
        FRAC_PI_2 / 1.2,
        1e-14,
        0.0,
    );
    assert_close(
        "exact θ(30 s)",
        exact.sample(30.0).position()[0],
        FRAC_PI_2,
        1e-9,
        0.0,
    );
    // … the printed one starts 4.1 mrad below zero, moving at +2.8 mrad/s, and ends at 1.57.
    let p0 = printed.sample(0.0);
    assert_close(
        "printed θ(0)",
        p0.position()[0],
        1.57 + 7.8539 - 9.428,
        1e-12,
        0.0,
    );
    assert_close(
        "printed θ(0) ≈ −4.1 mrad",
        p0.position()[0],
        -4.1e-3,
        1e-9,
        0.0,
    );
    assert_close(
        "printed θ̇(0)",
        p0.velocity()[0],
        -7.8539 + 9.428 / 1.2,
        1e-12,
        0.0,
    );
    assert_close(
        "printed θ(30 s)",
        printed.sample(30.0).position()[0],
        1.57,
        1e-9,
        0.0,
    );
    // The two never differ by more than 4.2 mrad.
    let worst = (0..=1000)
        .map(|i| i as f64 * 0.01)
        .map(|t| {
            (exact.sample(t).position() - printed.sample(t).position())
                .abs()
                .max()
        })
        .fold(0.0, f64::max);
    assert!(
        worst < 4.2e-3 && worst > 4.0e-3,
        "max |exact − printed| = {worst}"
    );
    // A single joint value: the first hand-computed point of eq. 88 at t = 1 s.
    let want = 1.57 + 7.8539 * (-1.0f64).exp() - 9.428 * (-1.0f64 / 1.2).exp();
    assert_close(
        "printed θ(1)",
        printed.sample(1.0).position()[1],
        want,
        1e-14,
        0.0,
    );
    Ok(())
}

// ---------------------------------------------------------------- Cartesian line

#[test]
fn planar_line_stays_on_segment_with_quintic_speed() -> TestResult {
    let l = line::<f64>()?;
    let (p0, p1) = (Vector2::new(0.6, -0.1), Vector2::new(0.1, 0.5));
    let dir = (p1 - p0).normalize();
    assert_close("length", l.length_m(), (p1 - p0).norm(), 1e-15, 0.0);
    let mut rng = Sampler::new(42);
    for _ in 0..200 {
        let t = rng.uniform(0.25, 1.25);
        let s = l.sample(t);
        for k in 0..=MAX_DERIVATIVE_ORDER {
            let v = if k == 0 {
                s.derivatives[0] - p0
            } else {
                s.derivatives[k]
            };
            let cross = v[0] * dir[1] - v[1] * dir[0];
            assert!(
                cross.abs() <= 1e-12 * (1.0 + v.norm()),
                "order {k} leaves the line: cross = {cross}"
            );
        }
        let sigma = l.path_parameter(t).position()[0];
        assert!((0.0..=1.0).contains(&sigma));
        assert_close(
            "σ consistent with position",
            (s.position() - p0).norm(),
            sigma * l.length_m(),
            1e-12,
            1.0,
        );
    }
    assert_close(
        "peak speed 15/8 · L/T",
        l.sample(0.75).velocity().norm(),
        15.0 / 8.0 * l.length_m() / 1.0,
        1e-14,
        0.0,
    );
    for (t, p) in [(0.25, p0), (1.25, p1)] {
        let s = l.sample(t);
        assert!(
            (s.position() - p).norm() <= 1e-15
                && s.velocity().norm() <= 1e-15
                && s.acceleration().norm() <= 1e-14
        );
    }
    Ok(())
}

#[test]
fn trajectories_work_behind_references_and_trait_objects() -> TestResult {
    let q = (Polynomial::quintic_rest_to_rest(0.0, 1.0, Vector1::new(0.0), Vector1::new(1.0)))?;
    let s = (Sinusoid::<f64, 1>::zero_phase(2.0, 8.0))?;
    let refs: [&dyn Trajectory<f64, 1>; 2] = [&q, &s];
    let via_ref = |r: &dyn Trajectory<f64, 1>| (&r).sample(0.5).position()[0];
    assert_close("quintic behind &dyn", via_ref(refs[0]), 0.5, 1e-15, 0.0);
    assert_close(
        "sinusoid behind &dyn",
        via_ref(refs[1]),
        2.0 * 4f64.sin(),
        1e-15,
        0.0,
    );
    Ok(())
}

// ---------------------------------------------------------------- validation, one rule each

/// The error of a constructor that must reject its parameters; accepting them fails the test.
fn err<R: core::fmt::Debug>(
    r: Result<R, flex_dyn::ParamError>,
) -> Result<flex_dyn::ParamError, String> {
    match r {
        Ok(v) => Err(format!("invalid parameters accepted: {v:?}")),
        Err(e) => Ok(e),
    }
}

#[test]
fn rejects_end_time_not_after_start_time() -> TestResult {
    let z = Vector1::new(0.0);
    for tf in [1.0, 0.5] {
        let e = err(Polynomial::<f64, 1>::cubic_rest_to_rest(1.0, tf, z, z))?;
        assert_eq!(
            (e.field, e.requirement, e.value),
            ("end_time_s", "must be > start_time_s", tf)
        );
        let e = err(Polynomial::<f64, 1>::quintic_rest_to_rest(1.0, tf, z, z))?;
        assert_eq!(e.field, "end_time_s");
        let e = err(PlanarLine::<f64>::new(
            1.0,
            tf,
            Vector2::zeros(),
            Vector2::zeros(),
        ))?;
        assert_eq!(e.field, "end_time_s");
    }
    Ok(())
}

#[test]
fn rejects_non_finite_times() -> TestResult {
    let z = Vector1::new(0.0);
    let e = err(Polynomial::<f64, 1>::quintic_rest_to_rest(
        f64::NAN,
        1.0,
        z,
        z,
    ))?;
    assert_eq!((e.field, e.requirement), ("start_time_s", "must be finite"));
    let e = err(Polynomial::<f64, 1>::cubic_rest_to_rest(
        0.0,
        f64::INFINITY,
        z,
        z,
    ))?;
    assert_eq!((e.field, e.requirement), ("end_time_s", "must be finite"));
    let e = err(ExponentialReference::<f64, 1>::rest_to_rest(
        f64::NAN,
        z,
        z,
        1.0,
        2.0,
    ))?;
    assert_eq!(e.field, "start_time_s");
    // Finite ends whose difference overflows.
    let e = err(Polynomial::<f64, 1>::cubic_rest_to_rest(
        -1e308, 1e308, z, z,
    ))?;
    assert_eq!(e.field, "end_time_s");
    Ok(())
}

#[test]
fn rejects_interval_too_short_for_finite_coefficients() -> TestResult {
    let e = err(Polynomial::<f64, 1>::quintic_rest_to_rest(
        0.0,
        1e-70,
        Vector1::new(0.0),
        Vector1::new(1.0),
    ))?;
    assert_eq!((e.field, e.value), ("end_time_s", 1e-70));
    Ok(())
}

#[test]
fn rejects_non_finite_boundary_conditions_naming_field_and_axis() -> TestResult {
    let ok3 = v3::<f64>([0.0, 0.0, 0.0]);
    let bad = Vector3::new(0.0, f64::NAN, 0.0);
    let (start, end) = quintic_ends::<f64>();
    let cases: [(&str, Endpoint<f64, 3>, Endpoint<f64, 3>); 6] = [
        (
            "start_position",
            Endpoint {
                position: bad,
                ..start
            },
            end,
        ),
        (
            "start_velocity",
            Endpoint {
                velocity: bad,
                ..start
            },
            end,
        ),
        (
            "start_acceleration",
            Endpoint {
                acceleration: bad,
                ..start
            },
            end,
        ),
        (
            "end_position",
            start,
            Endpoint {
                position: bad,
                ..end
            },
        ),
        (
            "end_velocity",
            start,
            Endpoint {
                velocity: bad,
                ..end
            },
        ),
        (
            "end_acceleration",
            start,
            Endpoint {
                acceleration: bad,
                ..end
            },
        ),
    ];
    for (field, s, e) in cases {
        let got = err(Polynomial::quintic(0.0, 1.0, &s, &e))?;
        assert_eq!(
            (got.field, got.index, got.requirement),
            (field, Some(1), "must be finite")
        );
    }
    let got = err(Polynomial::cubic(0.0, 1.0, ok3, ok3, ok3, bad))?;
    assert_eq!((got.field, got.index), ("end_velocity", Some(1)));
    assert_eq!(got.to_string(), "end_velocity[1]: must be finite, got NaN");
    Ok(())
}

#[test]
fn rejects_bad_sinusoid_parameters() -> TestResult {
    let z = Vector2::zeros();
    let one = Vector2::repeat(1.0);
    let bad = Vector2::new(1.0, f64::INFINITY);
    let e = err(Sinusoid::new(bad, one, one, z))?;
    assert_eq!((e.field, e.index), ("offset", Some(1)));
    let e = err(Sinusoid::new(z, bad, one, z))?;
    assert_eq!((e.field, e.index), ("amplitude", Some(1)));
    let e = err(Sinusoid::new(z, one, bad, z))?;
    assert_eq!((e.field, e.index), ("angular_frequency_rad_s", Some(1)));
    let e = err(Sinusoid::new(z, one, one, bad))?;
    assert_eq!((e.field, e.index), ("phase_rad", Some(1)));
    Ok(())
}

#[test]
fn rejects_negative_sinusoid_frequency() -> TestResult {
    let e = err(Sinusoid::<f64, 1>::zero_phase(2.0, -8.0))?;
    assert_eq!(
        (e.field, e.index, e.requirement, e.value),
        ("angular_frequency_rad_s", Some(0), "must be >= 0", -8.0)
    );
    Ok(())
}

#[test]
fn rejects_non_positive_time_constants() -> TestResult {
    let z = Vector1::new(0.0);
    for tau in [0.0, -1.0, f64::NAN] {
        let e = err(ExponentialReference::<f64, 1>::new(0.0, z, z, tau, z, 1.0))?;
        assert_eq!(e.field, "time_constant_1_s");
        let e = err(ExponentialReference::<f64, 1>::rest_to_rest(
            0.0, z, z, 1.0, tau,
        ))?;
        assert_eq!(e.field, "time_constant_2_s");
    }
    let e = err(ExponentialReference::<f64, 1>::new(0.0, z, z, 0.0, z, 1.0))?;
    assert_eq!(e.requirement, "must be > 0");
    Ok(())
}

#[test]
fn rejects_equal_time_constants_for_rest_to_rest() -> TestResult {
    let e = err(ExponentialReference::<f64, 1>::rest_to_rest(
        0.0,
        Vector1::new(0.0),
        Vector1::new(1.0),
        1.2,
        1.2,
    ))?;
    assert_eq!(
        (e.field, e.requirement, e.value),
        (
            "time_constant_2_s",
            "must differ from time_constant_1_s",
            1.2
        )
    );
    Ok(())
}

#[test]
fn rejects_non_finite_exponential_weights() -> TestResult {
    let z = Vector1::new(0.0);
    let bad = Vector1::new(f64::NAN);
    let e = err(ExponentialReference::<f64, 1>::new(
        0.0, bad, z, 1.0, z, 1.2,
    ))?;
    assert_eq!((e.field, e.index), ("final_value", Some(0)));
    let e = err(ExponentialReference::<f64, 1>::new(
        0.0, z, bad, 1.0, z, 1.2,
    ))?;
    assert_eq!(e.field, "weight_1");
    let e = err(ExponentialReference::<f64, 1>::new(
        0.0, z, z, 1.0, bad, 1.2,
    ))?;
    assert_eq!(e.field, "weight_2");
    let e = err(ExponentialReference::<f64, 1>::rest_to_rest(
        0.0, bad, z, 1.0, 1.2,
    ))?;
    assert_eq!(e.field, "start_position");
    Ok(())
}

#[test]
fn rejects_bad_line_end_points() -> TestResult {
    let z = Vector2::zeros();
    let e = err(PlanarLine::<f64>::new(
        0.0,
        1.0,
        Vector2::new(f64::NAN, 0.0),
        z,
    ))?;
    assert_eq!((e.field, e.index), ("start_point_m", Some(0)));
    let e = err(PlanarLine::<f64>::new(
        0.0,
        1.0,
        z,
        Vector2::new(0.0, f64::NEG_INFINITY),
    ))?;
    assert_eq!((e.field, e.index), ("end_point_m", Some(1)));
    // Finite points whose displacement overflows.
    let e = err(PlanarLine::<f64>::new(
        0.0,
        1.0,
        Vector2::new(-1e308, 0.0),
        Vector2::new(1e308, 0.0),
    ))?;
    assert_eq!((e.field, e.index), ("end_point_m", Some(0)));
    Ok(())
}

#[test]
fn sinusoid_stencil_equals_three_samples() -> TestResult {
    // The shared-sine stencil (angle addition) against three independent samples, every
    // derivative, over times up to 100 s (phases up to 2e3 rad) and steps 1e-6 … 1e-2 s. Both
    // round the phase ω t + φ to its own ulp, so they may differ by a few ulp of the phase
    // times the derivative's amplitude A ωᵏ — and by no more.
    let s = sinusoid::<f64>()?;
    let (amplitude, w, phase) = ([2.0, 0.3, -1.0], [8.0, 20.0, 3.0], [0.0, 0.0, 0.7]);
    let mut rng = Sampler::new(7);
    for _ in 0..2000 {
        let t = rng.uniform(0.0, 100.0);
        let h = 10f64.powf(rng.uniform(-6.0, -2.0));
        let stencil = s.sample_stencil(t, h);
        for (got, at) in stencil.iter().zip([t - h, t, t + h]) {
            let want = s.sample(at);
            for k in 0..6 {
                for i in 0..3 {
                    let phase_ulp = f64::EPSILON * (w[i] * (t + h) + phase[i] + 1.0);
                    let tol = 8.0 * phase_ulp * f64::abs(amplitude[i]) * w[i].powi(k as i32);
                    let (g, x) = (got.derivatives[k][i], want.derivatives[k][i]);
                    assert!(
                        (g - x).abs() <= tol,
                        "t {t}, h {h}, order {k}, axis {i}: {g} vs {x} (tolerance {tol:e})"
                    );
                }
            }
        }
    }
    Ok(())
}
