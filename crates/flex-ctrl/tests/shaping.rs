//! Input shapers against their theory on a linear one-mode plant `ẍ + 2ζωẋ + ω²x = ω²u`:
//! the residual vibration measured in the plant's response equals the closed-form V(ω/ω_m, ζ)
//! of every design over ω/ω_m ∈ [0.5, 1.5]; EI's V_tol and insensitivity band; a two-mode
//! convolution; the sample grid's extra vibration; the delay line and the shaped reference
//! driving the plant; f32 against f64; constant work per sample.
//!
//! Run with `cargo test -p flex-ctrl --release --test shaping -- --nocapture` to see the
//! measured numbers.

// The no-unwrap rule binds the no_std library; here a failed unwrap is the failure report.
#![allow(clippy::unwrap_used)]

use flex_ctrl::shaping::{DiscreteShaper, Mode, Shaper, ShaperKind};
use flex_ctrl::trajectory::{Polynomial, Sample, Trajectory};
use nalgebra::{RealField, SVector, Vector1};
use std::cell::Cell;
use std::f64::consts::PI;
use std::ops::{Add, Mul};

/// The design frequency of the sweeps: 1 Hz (V depends on ω/ω_m and ζ only).
const W_M: f64 = 2.0 * PI;

fn impulses<T: RealField + Copy, const N: usize>(s: &Shaper<T, N>) -> Vec<(f64, f64)> {
    let f = |x: T| x.to_subset().unwrap_or(f64::NAN);
    s.amplitudes()
        .iter()
        .zip(s.times_s())
        .map(|(&a, &t)| (f(a), f(t)))
        .collect()
}

/// The plant's unit step response `x(t)`, zero before 0 (the exact solution).
fn step_response(w: f64, z: f64, t: f64) -> f64 {
    if t < 0.0 {
        return 0.0;
    }
    let r = (1.0 - z * z).sqrt();
    let wd = w * r;
    1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / r * (wd * t).sin())
}

/// The residual vibration measured in the plant's response to the shaped unit step: the
/// largest `|x(t) − 1| e^{ζωt}` (the free vibration with its decay taken out) over one damped
/// period after the last impulse, 3989 points, relative to the unshaped step's — the step at
/// `tₙ`, so that both are read the same time after they end (V's normalisation).
fn measured_v(shaper: &[(f64, f64)], w: f64, z: f64) -> f64 {
    let td = 2.0 * PI / (w * (1.0 - z * z).sqrt());
    let tn = shaper.last().map_or(0.0, |i| i.1);
    let start = tn + 0.1 * td;
    let amplitude = |imp: &[(f64, f64)]| {
        (0..3989)
            .map(|k| {
                let t = start + td * f64::from(k) / 3989.0;
                let x: f64 = imp
                    .iter()
                    .map(|&(a, ti)| a * step_response(w, z, t - ti))
                    .sum();
                (x - 1.0).abs() * (z * w * t).exp()
            })
            .fold(0.0, f64::max)
    };
    amplitude(shaper) / amplitude(&[(1.0, tn)])
}

/// The kinds the sweeps cover, at V_tol = 5 %.
fn kinds() -> [(&'static str, ShaperKind<f64>); 6] {
    [
        ("ZV", ShaperKind::Zv),
        ("ZVD", ShaperKind::Zvd),
        ("ZVDD", ShaperKind::Zvdd),
        ("EI", ShaperKind::Ei { v_tol: 0.05 }),
        (
            "EI (Singhose fit)",
            ShaperKind::EiSinghoseFit { v_tol: 0.05 },
        ),
        ("2-hump EI", ShaperKind::TwoHumpEi { v_tol: 0.05 }),
    ]
}

fn single(kind: ShaperKind<f64>, w: f64, z: f64) -> Shaper<f64, 4> {
    Shaper::design(kind, &[Mode::new(w, z).unwrap()]).unwrap()
}

fn ratios(step: f64) -> impl Iterator<Item = f64> {
    let n = (1.0 / step).round() as i32;
    (0..=n).map(move |k| 0.5 + f64::from(k) / f64::from(n))
}

#[test]
fn measured_residual_vibration_equals_closed_form_over_half_to_one_and_a_half() {
    for z in [0.0, 0.05] {
        for (name, kind) in kinds() {
            let s = single(kind, W_M, z);
            let imp = impulses(&s);
            let mut worst: f64 = 0.0;
            for r in ratios(0.01) {
                let measured = measured_v(&imp, r * W_M, z);
                let theory = s.residual_vibration(r * W_M, z);
                worst = worst.max((measured - theory).abs());
            }
            println!(
                "ζ = {z}: {name:18} max |V_measured − V| = {:.1e} pp",
                worst * 100.0
            );
            assert!(worst < 0.01, "{name} ζ={z}: {worst}");
            // Far tighter than the required percentage point: the sampling of the peak.
            assert!(worst < 1e-5, "{name} ζ={z}: {worst}");
        }
    }
}

#[test]
fn undamped_zv_and_zvd_at_eight_tenths() {
    let zv = impulses(&single(ShaperKind::Zv, W_M, 0.0));
    let zvd = impulses(&single(ShaperKind::Zvd, W_M, 0.0));
    let v_zv = 100.0 * measured_v(&zv, 0.8 * W_M, 0.0);
    let v_zvd = 100.0 * measured_v(&zvd, 0.8 * W_M, 0.0);
    println!("undamped, ω = 0.8 ω_m: ZV {v_zv:.3} %, ZVD {v_zvd:.3} %");
    assert_eq!(format!("{v_zv:.1}"), "30.9");
    assert_eq!(format!("{v_zvd:.1}"), "9.5");
}

/// The interval of ω/ω_m around 1 on which V ≤ level (0.001 steps), from the closed form.
fn band(s: &Shaper<f64, 4>, z: f64, level: f64) -> (f64, f64) {
    let ok = |r: f64| s.residual_vibration(r * W_M, z) <= level;
    let (mut lo, mut hi) = (1.0, 1.0);
    while ok(lo - 0.001) && lo > 0.1 {
        lo -= 0.001;
    }
    while ok(hi + 0.001) && hi < 3.0 {
        hi += 0.001;
    }
    (lo, hi)
}

#[test]
fn ei_holds_v_tol_at_the_design_frequency_and_widens_the_band() {
    for z in [0.0, 0.05, 0.1, 0.2] {
        for v_tol in [0.02, 0.05, 0.1] {
            let ei = single(ShaperKind::Ei { v_tol }, W_M, z);
            let measured = measured_v(&impulses(&ei), W_M, z);
            assert!((ei.residual_vibration(W_M, z) - v_tol).abs() < 1e-12);
            assert!(
                (measured - v_tol).abs() < 1e-6,
                "ζ={z} V_tol={v_tol}: {measured}"
            );
            if z <= 0.3 && v_tol <= 0.15 {
                let fit = single(ShaperKind::EiSinghoseFit { v_tol }, W_M, z);
                let v = measured_v(&impulses(&fit), W_M, z);
                println!(
                    "ζ = {z}, V_tol = {v_tol}: Singhose fit V(ω_m) = {:.3} %",
                    v * 100.0
                );
                assert!((v - v_tol).abs() < 0.005, "fit ζ={z}: {v}");
            }
        }
    }
    // The K-weighted EI's hump stays within 1 % of V_tol just below ω_m.
    for z in [0.05, 0.1, 0.2] {
        let ei = single(ShaperKind::Ei { v_tol: 0.05 }, W_M, z);
        let (r, v) = (0..=2000)
            .map(|k| 0.9 + 1e-4 * f64::from(k))
            .map(|r| (r, ei.residual_vibration(r * W_M, z)))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        println!(
            "ζ = {z}: EI (V_tol 5 %) peak {:.3} % at {r:.4} ω_m",
            v * 100.0
        );
        assert!(
            v < 0.05 * 1.01 && (r - 1.0).abs() < 0.02,
            "ζ={z}: {v} at {r}"
        );
    }
    // The band with V ≤ 5 % (a 0.01-point margin for the EI hump that sits at V_tol).
    for z in [0.0, 0.05] {
        let level = 0.05 + 1e-4;
        let (zl, zh) = band(&single(ShaperKind::Zvd, W_M, z), z, level);
        let (el, eh) = band(&single(ShaperKind::Ei { v_tol: 0.05 }, W_M, z), z, level);
        let (hl, hh) = band(
            &single(ShaperKind::TwoHumpEi { v_tol: 0.05 }, W_M, z),
            z,
            level,
        );
        println!(
            "ζ = {z}: V ≤ 5 % on ZVD [{zl:.3}, {zh:.3}], EI [{el:.3}, {eh:.3}], 2-hump EI [{hl:.3}, {hh:.3}]"
        );
        assert!(eh - el > 1.3 * (zh - zl), "EI band not wider than ZVD's");
        assert!(
            hh - hl > 1.5 * (eh - el),
            "two-hump band not wider than EI's"
        );
        // The measured response agrees at the band's edges.
        let zvd = impulses(&single(ShaperKind::Zvd, W_M, z));
        assert!(measured_v(&zvd, zl * W_M, z) <= level + 1e-6);
        assert!(measured_v(&zvd, (zl - 0.01) * W_M, z) > 0.05);
    }
    // Undamped, the textbook values: EI [0.80, 1.20] and ZVD [0.856, 1.144] at 5 %.
    let (el, eh) = band(
        &single(ShaperKind::Ei { v_tol: 0.05 }, W_M, 0.0),
        0.0,
        0.05 + 1e-9,
    );
    assert!(
        (el - 0.80).abs() < 0.002 && (eh - 1.20).abs() < 0.002,
        "{el} {eh}"
    );
    // Two-hump EI: zero at ω_m, humps no higher than V_tol (equal to it undamped).
    for z in [0.0, 0.05, 0.1] {
        let th = single(ShaperKind::TwoHumpEi { v_tol: 0.05 }, W_M, z);
        let peak = ratios(0.001)
            .map(|r| th.residual_vibration(r * W_M, z))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let inner = ratios(0.001)
            .filter(|r| (0.7..1.3).contains(r))
            .map(|r| th.residual_vibration(r * W_M, z))
            .fold(0.0, f64::max);
        let humps: Vec<String> = (700..1300)
            .map(|k| f64::from(k) * 1e-3)
            .filter(|r| {
                let v = |r: f64| th.residual_vibration(r * W_M, z);
                v(*r) > v(r - 1e-3) && v(*r) >= v(r + 1e-3)
            })
            .map(|r| {
                format!(
                    "{:.3} % at {r:.3}",
                    100.0 * th.residual_vibration(r * W_M, z)
                )
            })
            .collect();
        println!("ζ = {z}: two-hump EI (V_tol 5 %) humps {humps:?}");
        assert!(th.residual_vibration(W_M, z) < 1e-12);
        assert!(inner <= 0.05 + 1e-6, "ζ={z}: {inner}");
        if z == 0.0 {
            assert!((inner - 0.05).abs() < 1e-5, "{inner}");
        }
        assert!(peak > 0.05);
    }
}

/// Two modes, unit DC gain each, weighted 0.7 / 0.3: the residual of each mode after the move,
/// relative to the unshaped step's.
#[test]
fn a_two_mode_convolution_suppresses_both_modes() {
    let m1 = Mode::from_hz(2.0, 0.02).unwrap();
    let m2 = Mode::from_hz(5.3, 0.05).unwrap();
    let both = Shaper::<f64, 9>::design(ShaperKind::Zvd, &[m1, m2]).unwrap();
    let only_first = Shaper::<f64, 9>::design(ShaperKind::Zvd, &[m1]).unwrap();
    assert_eq!(both.impulse_count(), 9);
    let modes = [(m1, 0.7), (m2, 0.3)];
    for (m, _) in modes {
        let (w, z) = (m.natural_frequency_rad_s(), m.damping_ratio());
        let v_both = measured_v(&impulses(&both), w, z);
        let v_first = measured_v(&impulses(&only_first), w, z);
        println!("mode {w:.2} rad/s: two-mode ZVD {v_both:.1e}, first-mode ZVD {v_first:.4}");
        assert!(v_both < 1e-6 && both.residual_vibration_of(&m) < 1e-12);
        assert!((v_first - only_first.residual_vibration_of(&m)).abs() < 1e-6);
    }
    assert!(only_first.residual_vibration_of(&m2) > 0.1);
    // The plant output (both modes) is at rest after the shaper.
    let x = |imp: &[(f64, f64)], t: f64| -> f64 {
        modes
            .iter()
            .map(|&(m, g)| {
                let (w, z) = (m.natural_frequency_rad_s(), m.damping_ratio());
                g * imp
                    .iter()
                    .map(|&(a, ti)| a * step_response(w, z, t - ti))
                    .sum::<f64>()
            })
            .sum()
    };
    let imp = impulses(&both);
    let t0 = both.duration_s();
    let worst = (0..2000)
        .map(|k| (x(&imp, t0 + 1e-3 * f64::from(k)) - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
    // An EI ∗ ZV mix: V of a convolution is the product of the factors' V, measured.
    let ei = Shaper::<f64, 3>::ei(&m1, 0.05).unwrap();
    let zv = Shaper::<f64, 2>::zv(&m2).unwrap();
    let mixed: Shaper<f64, 6> = ei.convolve(&zv).unwrap();
    for m in [m1, m2] {
        let (w, z) = (m.natural_frequency_rad_s(), m.damping_ratio());
        let product = ei.residual_vibration_of(&m) * zv.residual_vibration_of(&m);
        assert!((measured_v(&impulses(&mixed), w, z) - product).abs() < 1e-6);
    }
    assert!(measured_v(&impulses(&mixed), m2.natural_frequency_rad_s(), 0.05) < 1e-6);
}

/// Each impulse time rounded to the nearest sample, amplitudes kept: what the delay line would
/// do without the fractional delay.
fn nearest(s: &Shaper<f64, 4>, dt: f64) -> Vec<(f64, f64)> {
    impulses(s)
        .into_iter()
        .map(|(a, t)| (a, (t / dt).round() * dt))
        .collect()
}

fn v_of(imp: &[(f64, f64)], w: f64, z: f64) -> f64 {
    let a: Vec<f64> = imp.iter().map(|i| i.0).collect();
    let t: Vec<f64> = imp.iter().map(|i| i.1).collect();
    // Rounding can make two times coincide; merge them for from_impulses.
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (ai, ti) in a.into_iter().zip(t) {
        match merged.last_mut() {
            Some(last) if last.1 == ti => last.0 += ai,
            _ => merged.push((ai, ti)),
        }
    }
    let (a, t): (Vec<f64>, Vec<f64>) = merged.into_iter().unzip();
    Shaper::<f64, 8>::from_impulses(&a, &t)
        .unwrap()
        .residual_vibration(w, z)
}

#[test]
fn the_sample_grid_adds_little_vibration_with_the_fractional_delay() {
    let dt = 1e-3;
    let (mut worst_interp, mut worst_nearest): (f64, f64) = (0.0, 0.0);
    for z in [0.0, 0.05] {
        for (name, kind) in kinds() {
            let (mut wi, mut wn): (f64, f64) = (0.0, 0.0);
            // Mode frequencies 2.0 … 2.1 Hz: the impulse times sweep their fractional offsets.
            for k in 0..=50 {
                let w = 2.0 * PI * (2.0 + 0.002 * f64::from(k));
                let s = single(kind, w, z);
                let grid = s.discretize::<8, 1024>(dt).unwrap().grid_shaper();
                let near = nearest(&s, dt);
                for r in [0.5, 0.8, 1.0, 1.2, 1.5] {
                    let v = s.residual_vibration(r * w, z);
                    // Each read at the design's tₙ: the taps' own tₙ is up to a sample later,
                    // and V's normalisation e^{−ζωtₙ} alone would count that as vibration.
                    let at_tn = |v: f64, tn: f64| v * (z * r * w * (tn - s.duration_s())).exp();
                    let on_grid = at_tn(grid.residual_vibration(r * w, z), grid.duration_s());
                    let rounded = at_tn(v_of(&near, r * w, z), near.last().map_or(0.0, |i| i.1));
                    wi = wi.max((on_grid - v).abs());
                    wn = wn.max((rounded - v).abs());
                }
            }
            println!("ζ = {z}: {name:18} 1 kHz, 2–2.1 Hz: extra V interpolated {:.2e} pp, nearest sample {:.2e} pp", wi * 100.0, wn * 100.0);
            worst_interp = worst_interp.max(wi);
            worst_nearest = worst_nearest.max(wn);
        }
    }
    // The bound (ωΔt)²/8 at 1.5 · 2.1 Hz, 1 kHz: 4.9e-5.
    let bound = (1.5 * 2.0 * PI * 2.1 * dt).powi(2) / 8.0;
    assert!(worst_interp < bound, "{worst_interp} vs {bound}");
    assert!(worst_interp < 5e-5, "{worst_interp}");
    assert!(
        worst_nearest > 20.0 * worst_interp,
        "{worst_nearest} {worst_interp}"
    );
}

/// RK4 on the plant with the input held over each period of `dt` (10 sub-steps): the state
/// `(x, ẋ)` after the last sample.
fn simulate_held(w: f64, z: f64, u: &[f64], dt: f64) -> (f64, f64) {
    let f = |x: f64, v: f64, u: f64| (v, w * w * (u - x) - 2.0 * z * w * v);
    let h = dt / 10.0;
    let (mut x, mut v) = (0.0, 0.0);
    for &uk in u {
        for _ in 0..10 {
            let k1 = f(x, v, uk);
            let k2 = f(x + 0.5 * h * k1.0, v + 0.5 * h * k1.1, uk);
            let k3 = f(x + 0.5 * h * k2.0, v + 0.5 * h * k2.1, uk);
            let k4 = f(x + h * k3.0, v + h * k3.1, uk);
            x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
    }
    (x, v)
}

/// RK4 (step `h`) on the plant driven by the continuous `u(t)` up to `t_end`.
fn simulate(w: f64, z: f64, u: impl Fn(f64) -> f64, t_end: f64, h: f64) -> (f64, f64) {
    let f = |t: f64, x: f64, v: f64| (v, w * w * (u(t) - x) - 2.0 * z * w * v);
    let (mut x, mut v) = (0.0, 0.0);
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = h * k as f64;
        let k1 = f(t, x, v);
        let k2 = f(t + 0.5 * h, x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
        let k3 = f(t + 0.5 * h, x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
        let k4 = f(t + h, x + h * k3.0, v + h * k3.1);
        x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    (x, v)
}

/// The free vibration's amplitude (decay included) about the rest point `x_final`:
/// `sqrt(y² + ((ẏ + ζωy)/ω_d)²)`.
fn amplitude(w: f64, z: f64, (x, v): (f64, f64), x_final: f64) -> f64 {
    let y = x - x_final;
    y.hypot((v + z * w * y) / (w * (1.0 - z * z).sqrt()))
}

#[test]
fn the_delay_line_shapes_a_torque_step_on_the_plant() {
    let dt = 1e-3;
    let design = Mode::from_hz(2.05, 0.02).unwrap();
    for (name, kind) in kinds() {
        let s = Shaper::<f64, 4>::design(kind, &[design]).unwrap();
        let d: DiscreteShaper<f64, 8, 1024> = s.discretize(dt).unwrap();
        let mut line = d.initial_state(0.0);
        let samples = 3000;
        let shaped: Vec<f64> = (0..samples).map(|_| d.apply(&mut line, 1.0)).collect();
        // The unshaped step delayed by the grid shaper's tₙ (V's normalisation).
        let last = d.delays().last().copied().unwrap_or(0);
        let unshaped: Vec<f64> = (0..samples)
            .map(|k| if k < last { 0.0 } else { 1.0 })
            .collect();
        for r in [0.7, 1.0, 1.3] {
            let (w, z) = (r * design.natural_frequency_rad_s(), 0.02);
            let v = amplitude(w, z, simulate_held(w, z, &shaped, dt), 1.0)
                / amplitude(w, z, simulate_held(w, z, &unshaped, dt), 1.0);
            let grid = d.grid_shaper().residual_vibration(w, z);
            let theory = s.residual_vibration(w, z);
            assert!((v - grid).abs() < 1e-6, "{name} r={r}: {v} vs grid {grid}");
            assert!((v - theory).abs() < 5e-5, "{name} r={r}: {v} vs {theory}");
        }
    }
}

#[test]
fn the_shaped_reference_drives_the_plant_to_rest() {
    let design = Mode::from_hz(2.0, 0.05).unwrap();
    let move_ =
        Polynomial::<f64, 1>::quintic_rest_to_rest(0.0, 0.3, Vector1::new(0.0), Vector1::new(1.0))
            .unwrap();
    for (name, kind) in kinds() {
        let s = Shaper::<f64, 4>::design(kind, &[design]).unwrap();
        let shaped = s.shape(move_);
        let t_end = 0.3 + s.duration_s() + 0.1;
        for r in [0.6, 1.0, 1.4] {
            let (w, z) = (r * design.natural_frequency_rad_s(), 0.05);
            let h = 1e-4;
            let a_shaped = amplitude(
                w,
                z,
                simulate(w, z, |t| shaped.sample(t).position()[0], t_end, h),
                1.0,
            );
            let a_plain = amplitude(
                w,
                z,
                // The unshaped move delayed by tₙ (V's normalisation).
                simulate(
                    w,
                    z,
                    |t| move_.sample(t - s.duration_s()).position()[0],
                    t_end,
                    h,
                ),
                1.0,
            );
            let v = a_shaped / a_plain;
            let theory = s.residual_vibration(w, z);
            assert!((v - theory).abs() < 1e-6, "{name} r={r}: {v} vs {theory}");
        }
    }
}

#[test]
fn f32_matches_f64() {
    let dt = 1e-3;
    let m64 = [
        Mode::from_hz(2.05, 0.02).unwrap(),
        Mode::from_hz(5.3, 0.05).unwrap(),
    ];
    let m32 = [
        Mode::<f32>::from_hz(2.05, 0.02).unwrap(),
        Mode::<f32>::from_hz(5.3, 0.05).unwrap(),
    ];
    let kinds64 = kinds();
    let kinds32 = [
        ShaperKind::Zv,
        ShaperKind::Zvd,
        ShaperKind::Zvdd,
        ShaperKind::Ei { v_tol: 0.05f32 },
        ShaperKind::EiSinghoseFit { v_tol: 0.05 },
        ShaperKind::TwoHumpEi { v_tol: 0.05 },
    ];
    // A move plus a sine: a signal with both slow and oscillating content.
    let input = |k: usize| {
        let t = k as f64 * dt;
        let ramp = (t / 0.4).min(1.0);
        (ramp * ramp * (3.0 - 2.0 * ramp), 0.2 * (13.0 * t).sin())
    };
    for ((name, k64), k32) in kinds64.into_iter().zip(kinds32) {
        let s64 = Shaper::<f64, 16>::design(k64, &m64).unwrap();
        let s32 = Shaper::<f32, 16>::design(k32, &m32).unwrap();
        for ((a, t), (b, u)) in impulses(&s64).into_iter().zip(impulses(&s32)) {
            assert!(
                (a - b).abs() <= 1e-6 && (t - u).abs() <= 1e-6 * t.max(1.0),
                "{name}"
            );
        }
        let d64: DiscreteShaper<f64, 32, 2048> = s64.discretize(dt).unwrap();
        let d32: DiscreteShaper<f32, 32, 2048> = s32.discretize(dt as f32).unwrap();
        let mut l64 = d64.initial_state(SVector::<f64, 2>::zeros());
        let mut l32 = d32.initial_state(SVector::<f32, 2>::zeros());
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let (p, q) = input(k);
            let y64 = d64.apply(&mut l64, SVector::<f64, 2>::new(p, q));
            let y32 = d32.apply(&mut l32, SVector::<f32, 2>::new(p as f32, q as f32));
            for i in 0..2 {
                worst = worst.max((f64::from(y32[i]) - y64[i]).abs());
            }
        }
        // Relative to the signal's scale (1).
        println!("{name:18} two-mode, f32 vs f64 delay line: max |Δy| = {worst:.1e}");
        assert!(worst < 1e-5, "{name}: {worst}");
        // The shaped reference, all derivatives, relative to each order's scale.
        let move64 = Polynomial::<f64, 1>::quintic_rest_to_rest(
            0.0,
            0.4,
            Vector1::new(0.0),
            Vector1::new(1.0),
        )
        .unwrap();
        let move32 = Polynomial::<f32, 1>::quintic_rest_to_rest(
            0.0,
            0.4,
            Vector1::new(0.0),
            Vector1::new(1.0),
        )
        .unwrap();
        let (r64, r32) = (s64.shape(move64), s32.shape(move32));
        let scale: Vec<f64> = (0..6)
            .map(|o| {
                (0..700)
                    .map(|k| r64.sample(k as f64 * 1e-3).derivatives[o][0].abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        for k in 0..700 {
            let t = k as f64 * 1e-3;
            let (a, b) = (r64.sample(t), r32.sample(t as f32));
            for o in 0..6 {
                let e = (f64::from(b.derivatives[o][0]) - a.derivatives[o][0]).abs() / scale[o];
                assert!(e < 1e-5, "{name} t={t} order {o}: {e}");
            }
        }
    }
}

thread_local! {
    static OPS: Cell<u64> = const { Cell::new(0) };
}

/// A signal that counts the additions and multiplications made on it.
#[derive(Debug, Clone, Copy)]
struct Counted(f64);

fn count() {
    OPS.with(|c| c.set(c.get() + 1));
}

impl Add for Counted {
    type Output = Counted;
    fn add(self, o: Counted) -> Counted {
        count();
        Counted(self.0 + o.0)
    }
}

impl Mul<f64> for Counted {
    type Output = Counted;
    fn mul(self, w: f64) -> Counted {
        count();
        Counted(self.0 * w)
    }
}

/// A trajectory that counts its samples.
struct CountedReference(Cell<u64>);

impl Trajectory<f64, 1> for CountedReference {
    fn sample(&self, t_s: f64) -> Sample<f64, 1> {
        self.0.set(self.0.get() + 1);
        Sample::at_rest(Vector1::new(t_s.max(0.0)))
    }
}

#[test]
fn apply_does_the_same_work_every_sample() {
    let m = [
        Mode::from_hz(2.05, 0.02).unwrap(),
        Mode::from_hz(5.3, 0.05).unwrap(),
    ];
    let one = Shaper::<f64, 9>::design(ShaperKind::Zv, &m[..1]).unwrap();
    let two = Shaper::<f64, 9>::design(ShaperKind::Zvd, &m).unwrap();
    let d1: DiscreteShaper<f64, 24, 1024> = one.discretize(1e-3).unwrap();
    let d2: DiscreteShaper<f64, 24, 1024> = two.discretize(1e-3).unwrap();
    assert!(d1.taps() < d2.taps());
    let inputs = [0.0, 1.0, -1.0, f64::NAN, f64::INFINITY, 1e300, 1e-310, -0.0];
    for d in [d1, d2] {
        let mut line = d.initial_state(Counted(0.0));
        for k in 0..2500 {
            let x = Counted(inputs[k % inputs.len()]);
            let before = OPS.with(Cell::get);
            let _ = d.apply(&mut line, x);
            // TAPS multiplications and TAPS − 1 additions, whatever the taps in use and the data.
            assert_eq!(OPS.with(Cell::get) - before, 2 * 24 - 1, "sample {k}");
        }
    }
    // The shaped reference samples its inner reference once per impulse, at any time.
    let r = two.shape(CountedReference(Cell::new(0)));
    for t in [-1.0, 0.0, 0.3, 1.0, 100.0, f64::NAN] {
        let before = r.reference().0.get();
        let _ = r.sample(t);
        assert_eq!(r.reference().0.get() - before, 9);
    }
}

/// The two-exponential reference as it was evaluated before it was made branch-free: rest at
/// its start value before `t₀`, the curve after.
fn exponential_piecewise(
    r: &flex_ctrl::trajectory::ExponentialReference<f64, 2>,
    t: f64,
) -> Sample<f64, 2> {
    let s = if t < r.start_time_s() {
        0.0
    } else {
        t - r.start_time_s()
    };
    let mut d = [SVector::<f64, 2>::zeros(); 6];
    d[0] = *r.final_value();
    for (w, &tau) in r.weights().iter().zip(r.time_constants_s().iter()) {
        let rate = -1.0 / tau;
        // The exp the library uses (nalgebra's, libm in no_std), not std's.
        let mut term = *w * nalgebra::ComplexField::exp(rate * s);
        for x in d.iter_mut() {
            *x += term;
            term *= rate;
        }
    }
    if t < r.start_time_s() {
        return Sample::at_rest(d[0]);
    }
    Sample { derivatives: d }
}

/// The branch-free evaluations (selection by index, no jump: what makes a shaped reference's
/// work independent of where its delayed copies fall) give the piecewise definitions' results
/// bit for bit, at the pieces' boundaries and far outside them; the shipped hashes depend on it.
#[test]
fn branch_free_references_are_bitwise_the_piecewise_ones() {
    use flex_ctrl::trajectory::{ExponentialReference, StraightLine};
    let exp = [
        ExponentialReference::<f64, 2>::taghirad_khosravi_two_link(),
        ExponentialReference::rest_to_rest(
            0.4,
            nalgebra::Vector2::new(-0.0, 0.3),
            nalgebra::Vector2::new(1.0, -0.2),
            0.2,
            0.7,
        )
        .unwrap(),
    ];
    let bits = |s: &Sample<f64, 2>| -> Vec<u64> {
        s.derivatives
            .iter()
            .flat_map(|d| d.iter().map(|x| x.to_bits()))
            .collect()
    };
    for r in &exp {
        let t0 = r.start_time_s();
        let edges = [
            t0,
            t0.next_down(),
            t0.next_up(),
            -1e300,
            -f64::INFINITY,
            50.0,
        ];
        let grid = (0..=300).map(|k| t0 - 1.0 + 0.01 * f64::from(k));
        for t in edges.into_iter().chain(grid) {
            assert_eq!(
                bits(&r.sample(t)),
                bits(&exponential_piecewise(r, t)),
                "t = {t}"
            );
        }
        assert!(r.sample(f64::NAN).position().iter().all(|x| x.is_nan()));
    }
    // The line's time law is the branch-free quintic: at rest at both ends exactly.
    let line = StraightLine::<f64, 2>::new(
        0.5,
        1.5,
        nalgebra::Vector2::new(0.1, -0.2),
        nalgebra::Vector2::new(0.4, 0.6),
    )
    .unwrap();
    for (t, p) in [
        (0.5f64.next_down(), line.start_point_m()),
        (1.5f64.next_up(), &line.end_point_m()),
    ] {
        let s = line.sample(t);
        assert_eq!(s.position(), *p, "t = {t}");
        assert!(s.derivatives[1..]
            .iter()
            .all(|d| d.iter().all(|x| x.to_bits() == 0)));
    }
}
