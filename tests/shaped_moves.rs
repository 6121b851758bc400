//! Input-shaped rest-to-rest moves on the nonlinear arms (issue 13, items 4–5): the shipped
//! `shaping_*` experiments — the Feliu one-link arm under its joint PD, the two-segment arm of
//! seed 002 under a joint PD, the De Luca–Siciliano two-link arm under PD+ eq. 8 — each
//! unshaped, ZV, ZVD and EI on the dominant vibration mode of its closed loop at the target
//! pose (`reference.shaper.modes = "model"`), and ZVD mistuned by ±20 %.
//!
//! The residual is max ‖p_tip − p_tip(end of run)‖ over [1, 3] s after the (shaped) reference
//! comes to rest, the tip from the plant's own kinematics (`flexarm::shapes`); the same measure
//! as the `residual_vibration` rows of the scenarios' `[validation]` tables.
//!
//! `cargo test --release --test shaped_moves -- --nocapture` prints the table of
//! `docs/vibration.md`.

use flexarm::linear::{linearize, At};
use flexarm::scenario::ReferenceSpec;
use flexarm::shaper::{dominant_modes, ShaperModes, TIP_OUTPUTS};
use flexarm::shapes::shapes;
use flexarm::{shipped, simulate, Scenario, SimResult};

/// The window of the residual, after the reference comes to rest (s).
const AFTER_S: f64 = 1.0;
const WINDOW_S: f64 = 2.0;

/// The first recorded time from which the reference stays at its final value.
fn move_end(r: &SimResult) -> f64 {
    let n = r.t.len();
    let last = r.reference.row(n - 1).to_vec();
    let mut first_at_rest = 0;
    for k in 0..n {
        let moved = r
            .reference
            .row(k)
            .iter()
            .zip(&last)
            .any(|(a, b)| (a - b).abs() > 1e-12 * (1.0 + b.abs()));
        if moved {
            first_at_rest = k + 1;
        }
    }
    r.t[first_at_rest.min(n - 1)]
}

struct Measured {
    residual_m: f64,
    move_end_s: f64,
    peak_torque_nm: f64,
    /// First time from which ‖p_tip − p_tip(end)‖ stays ≤ 1 % of ‖p_tip(end) − p_tip(0)‖
    /// (the `tip_settling_time` measure of the validation rows).
    settling_s: f64,
}

fn measure(s: &Scenario, r: &SimResult) -> Measured {
    assert!(!r.diverged, "{:?}", s.name);
    let tips = shapes(s, &r.q, 2).unwrap();
    let n = r.t.len();
    let end = tips.tip(n - 1);
    let t0 = move_end(r) + AFTER_S;
    let mut residual_m: f64 = 0.0;
    for k in 0..n {
        if r.t[k] >= t0 - 1e-9 && r.t[k] <= t0 + WINDOW_S + 1e-9 {
            let p = tips.tip(k);
            residual_m = residual_m.max((p[0] - end[0]).hypot(p[1] - end[1]));
        }
    }
    let start = tips.tip(0);
    let band = 0.01 * (end[0] - start[0]).hypot(end[1] - start[1]);
    let mut settled_from = 0;
    for k in 0..n {
        let p = tips.tip(k);
        if (p[0] - end[0]).hypot(p[1] - end[1]) > band {
            settled_from = (k + 1).min(n - 1);
        }
    }
    Measured {
        residual_m,
        settling_s: r.t[settled_from],
        move_end_s: move_end(r),
        peak_torque_nm: r.u.data.iter().fold(0.0, |a: f64, b| a.max(b.abs())),
    }
}

fn run(name: &str) -> (Scenario, Measured) {
    let s = shipped::scenario(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let r = simulate(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
    let m = measure(&s, &r);
    (s, m)
}

/// The dominant closed-loop modes of the unshaped experiment of `arm`, at its final state.
fn model_modes(arm: &str, count: usize) -> Vec<[f64; 2]> {
    let s = shipped::scenario(&format!("shaping_{arm}_unshaped")).unwrap();
    let outputs: Vec<String> = TIP_OUTPUTS.iter().map(|o| o.to_string()).collect();
    let m = linearize(&s, &At::Final, Some(&outputs), true).unwrap();
    dominant_modes(&m, count)
}

/// T_d = 1/(f sqrt(1 − ζ²)) of a mode `[f, ζ]`.
fn damped_period(mode: [f64; 2]) -> f64 {
    1.0 / (mode[0] * (1.0 - mode[1] * mode[1]).sqrt())
}

fn ratio_of(m: &Measured, base: &Measured) -> f64 {
    m.residual_m / base.residual_m
}

/// The one-mode theory: V(ω, ζ) of the scenario's shaper (as designed, mistuning included) at
/// the dominant closed-loop mode `modes[0]`.
fn theory(s: &Scenario, modes: &[[f64; 2]]) -> f64 {
    use flexarm::ctrl::shaping::{Mode, Shaper, ShaperKind};
    use flexarm::shaper::ShaperKindSpec;
    let spec = s.reference.as_ref().unwrap().shaper().unwrap();
    let v_tol = spec.v_tol.unwrap_or(0.05);
    let kind = match spec.kind {
        ShaperKindSpec::Zv => ShaperKind::Zv,
        ShaperKindSpec::Zvd => ShaperKind::Zvd,
        ShaperKindSpec::Zvdd => ShaperKind::Zvdd,
        ShaperKindSpec::Ei => ShaperKind::Ei { v_tol },
        ShaperKindSpec::TwoHumpEi => ShaperKind::TwoHumpEi { v_tol },
    };
    let scale = spec.frequency_scale.unwrap_or(1.0);
    let n = spec.model_modes.unwrap_or(1);
    let designed: Vec<Mode<f64>> = modes[..n]
        .iter()
        .map(|[f, z]| Mode::from_hz(f * scale, *z).unwrap())
        .collect();
    let shaper = Shaper::<f64, 32>::design(kind, &designed).unwrap();
    let true_mode = Mode::from_hz(modes[0][0], modes[0][1]).unwrap();
    shaper.residual_vibration_of(&true_mode)
}

const ARMS: [(&str, [f64; 2]); 3] = [
    ("feliu", [1.724, 0.307]),
    ("two_segment", [3.620, 0.098]),
    ("deluca_siciliano", [0.998, 0.231]),
];

#[test]
fn the_dominant_modes_are_those_of_docs_vibration_md() {
    for (arm, [f, z]) in ARMS {
        let [mf, mz] = model_modes(arm, 1)[0];
        println!("{arm}: dominant closed-loop mode {mf:.4} Hz, ζ = {mz:.4}");
        assert!(
            (mf - f).abs() < 5e-4 && (mz - z).abs() < 5e-4,
            "{arm}: {mf} {mz}"
        );
    }
    // The De Luca–Siciliano arm's second mode, which its two-mode EI adds.
    let second = model_modes("deluca_siciliano", 2)[1];
    assert!((second[0] - 5.010).abs() < 5e-3, "{second:?}");
}

/// `modes = "model"` is the analysis' mode list, given by hand: the same run bit for bit.
#[test]
fn model_modes_resolve_to_the_analysis_modes() {
    let (name, arm) = ("shaping_feliu_zvd", "feliu");
    let s = shipped::scenario(name).unwrap();
    let mut given = s.clone();
    let r = given.reference.as_mut().unwrap();
    let mut spec = r.shaper().unwrap().clone();
    spec.modes = ShaperModes::Given(model_modes(arm, 1));
    r.set_shaper(Some(spec));
    let (a, b) = (simulate(&s).unwrap(), simulate(&given).unwrap());
    assert_eq!(a.q.data, b.q.data);
    assert_eq!(a.reference.data, b.reference.data);
}

#[test]
fn shaped_moves_meet_issue_13s_bounds() {
    println!(
        "| arm | shaper | move time (s) | residual (m) | residual ÷ unshaped | V at the mode | peak torque (N m) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut failures = Vec::new();
    for (arm, _) in ARMS {
        let modes = model_modes(arm, 2);
        let (_, base) = run(&format!("shaping_{arm}_unshaped"));
        assert!(base.residual_m >= 1e-3, "{arm}: {} m", base.residual_m);
        let row = |variant: &str, m: &Measured, theory: Option<f64>| {
            println!(
                "| {arm} | {variant} | {:.3} | {:.3e} | {:.2} % | {} | {:.3} |",
                m.move_end_s,
                m.residual_m,
                100.0 * m.residual_m / base.residual_m,
                theory.map_or("—".to_string(), |v| format!("{:.2} %", 100.0 * v)),
                m.peak_torque_nm
            );
        };
        row("none", &base, None);
        let td = damped_period(modes[0]);
        let mut variants = vec![
            ("zv", 0.5 * td, 0.05),
            ("zvd", td, 0.05),
            ("ei", td, 0.05),
            ("zvd_low", td / 0.8, 0.15),
            ("zvd_high", td / 1.2, 0.15),
        ];
        if arm == "deluca_siciliano" {
            variants.push(("ei_two_mode", td + damped_period(modes[1]), 0.05));
        }
        if arm == "two_segment" {
            // EI designed with V_tol = 4 %: one point kept for the floor the model adds.
            variants.push(("ei_tight", td, 0.05));
        }
        for (variant, duration, bound) in variants {
            let (s, m) = run(&format!("shaping_{arm}_{variant}"));
            let v = theory(&s, &modes);
            row(variant, &m, Some(v));
            if variant == "ei_tight" {
                // Its V_tol at the mode, plus the floor the nominal ZVD leaves (0.08 %):
                // measured 4.07 % (docs/paper-notes.md#ei-at-its-tolerance).
                assert!((v - 0.04).abs() < 1e-9, "{arm} {variant}: V = {v}");
                let excess = ratio_of(&m, &base) - v;
                assert!((0.0..0.002).contains(&excess), "{arm} {variant}: {excess}");
            }
            if variant.starts_with("zvd_") {
                // Mistuned by 20 %, the residual is the shaper's own V at the true mode, to
                // within the floor the nominal designs leave (≤ 2 points here).
                assert!(
                    (ratio_of(&m, &base) - v).abs() < 0.02,
                    "{arm} {variant}: {v}"
                );
            }
            // The shaper adds its duration to the move, to the sample.
            let want = base.move_end_s + duration;
            assert!(
                (m.move_end_s - want).abs() <= 1.0e-3 + 1e-9,
                "{arm} {variant}: move ends at {} s, expected {want} s",
                m.move_end_s
            );
            assert!(m.peak_torque_nm < base.peak_torque_nm, "{arm} {variant}");
            let ratio = ratio_of(&m, &base);
            if ratio > bound {
                failures.push((arm, variant, ratio));
            }
        }
    }
    // EI is designed to leave V_tol = 5 % at the mode it is designed on, so its nominal
    // residual sits on the 5 % bound: the model's other effects tip it either side
    // (docs/paper-notes.md#ei-at-its-tolerance). On the De Luca–Siciliano arm the 5 Hz mode
    // adds to it; the two-mode EI, which suppresses that mode too, is below the bound.
    let documented = [("two_segment", "ei"), ("deluca_siciliano", "ei")];
    for (arm, variant, ratio) in &failures {
        assert!(
            documented.contains(&(*arm, *variant)),
            "{arm} {variant}: residual {:.2} % of the unshaped move's",
            100.0 * ratio
        );
        assert!(*ratio < 0.065, "{arm} {variant}: {ratio}");
    }
    assert_eq!(failures.len(), documented.len(), "{failures:?}");
}

fn parse_err(text: &str) -> (String, String) {
    let e = Scenario::from_toml_str(text).unwrap_err();
    (e.path, e.message)
}

const BASE: &str = r#"
duration_s = 1.0
control_rate_hz = 1000.0
[plant]
kind = "two_segment"
preset = "de_luca_lanari_ulivi"
[controller]
kind = "joint_pd"
kp = [100.0]
kd = [5.0]
[reference]
kind = "quintic"
start_time_s = 0.0
end_time_s = 0.3
start_position = [0.0]
end_position = [0.5]
"#;

#[test]
fn shaper_errors_name_the_field() {
    let with = |shaper: &str| format!("{BASE}shaper = {shaper}\n");
    for (shaper, path, says) in [
        (
            r#"{ kind = "zvd", modes = [[2.0, 0.1], [-1.0, 0.1]] }"#,
            "reference.shaper.modes[1][0]",
            "> 0",
        ),
        (
            r#"{ kind = "zvd", modes = [[2.0, 1.5]] }"#,
            "reference.shaper.modes[0][1]",
            "[0, 1)",
        ),
        (
            r#"{ kind = "zvd", modes = [[2.0]] }"#,
            "reference.shaper.modes[0]",
            "[frequency_hz, damping_ratio]",
        ),
        (
            r#"{ kind = "zvd", modes = [[2.0, "a"]] }"#,
            "reference.shaper.modes[0][1]",
            "number",
        ),
        (
            r#"{ kind = "zvd", modes = [] }"#,
            "reference.shaper.modes",
            "at least one",
        ),
        (
            r#"{ kind = "zvd", modes = "modal" }"#,
            "reference.shaper.modes",
            "\"model\"",
        ),
        (
            r#"{ kind = "zx", modes = [[2.0, 0.1]] }"#,
            "reference.shaper.kind",
            "`zvd`",
        ),
        (
            r#"{ modes = [[2.0, 0.1]] }"#,
            "reference.shaper.kind",
            "missing",
        ),
        (r#"{ kind = "zv" }"#, "reference.shaper.modes", "missing"),
        (
            r#"{ kind = "zv", modes = [[2.0, 0.1]], v_tol = 0.05 }"#,
            "reference.shaper.v_tol",
            "`ei`",
        ),
        (
            r#"{ kind = "ei", modes = [[2.0, 0.1]], v_tol = 0.9 }"#,
            "reference.shaper.v_tol",
            "2K²/(1+K²)",
        ),
        (
            r#"{ kind = "zv", modes = [[2.0, 0.1]], model_modes = 2 }"#,
            "reference.shaper.model_modes",
            "\"model\"",
        ),
        (
            r#"{ kind = "zv", modes = "model", model_modes = 0 }"#,
            "reference.shaper.model_modes",
            ">= 1",
        ),
        (
            r#"{ kind = "zv", modes = [[2.0, 0.1]], frequency_scale = 0.0 }"#,
            "reference.shaper.frequency_scale",
            "> 0",
        ),
        (
            r#"{ kind = "zv", modes = [[2.0, 0.1]], width = 1 }"#,
            "reference.shaper.width",
            "unknown field",
        ),
        (
            // 4 × 4 × 4 impulses: more than the 32 a scenario's shaper holds.
            r#"{ kind = "zvdd", modes = [[2.0, 0.1], [5.0, 0.1], [9.0, 0.1]] }"#,
            "reference.shaper.modes",
            "64 impulses",
        ),
        (r#""zvd""#, "reference.shaper", "must be a table"),
    ] {
        let (p, m) = parse_err(&with(shaper));
        assert_eq!(p, path, "{shaper}: {m}");
        assert!(m.contains(says), "{shaper}: {m}");
    }
    let set_point = BASE
        .replace(
            "kind = \"quintic\"",
            "kind = \"set_point\"\nposition = [0.5]",
        )
        .lines()
        .filter(|l| !l.contains("_time_s") && !l.contains("_position"))
        .collect::<Vec<_>>()
        .join("\n");
    let (p, m) = parse_err(&format!(
        "{set_point}\nshaper = {{ kind = \"zv\", modes = [[2.0, 0.1]] }}\n"
    ));
    assert_eq!(p, "reference.shaper", "{m}");
    assert!(m.contains("set point"), "{m}");
}

#[test]
fn the_recorded_reference_is_the_shaped_quintic_and_the_shaper_round_trips() {
    use flexarm::ctrl::shaping::{Mode, Shaper};
    use flexarm::ctrl::trajectory::{Polynomial, Trajectory};
    use flexarm::dyn_core::nalgebra::Vector1;
    let text = format!(
        "{BASE}shaper = {{ kind = \"zvd\", modes = [[3.0, 0.05], [7.0, 0.02]], frequency_scale = 1.1 }}\n"
    );
    let s = Scenario::from_toml_str(&text).unwrap();
    let back = Scenario::from_value(s.to_value()).unwrap();
    assert_eq!(back, s);
    assert!(matches!(&s.reference, Some(ReferenceSpec::Quintic(p)) if p.shaper.is_some()));
    let r = simulate(&s).unwrap();
    let quintic =
        Polynomial::<f64, 1>::quintic_rest_to_rest(0.0, 0.3, Vector1::new(0.0), Vector1::new(0.5))
            .unwrap();
    let modes = [
        Mode::from_hz(3.0 * 1.1, 0.05).unwrap(),
        Mode::from_hz(7.0 * 1.1, 0.02).unwrap(),
    ];
    let shaper = Shaper::<f64, 9>::design(flexarm::ctrl::shaping::ShaperKind::Zvd, &modes)
        .unwrap()
        .shape(quintic);
    for (k, t) in r.t.iter().enumerate() {
        assert_eq!(
            r.reference.row(k)[0],
            shaper.sample(*t).position()[0],
            "t = {t}"
        );
    }
}

/// The two-segment arm's joint PD at a set point is the plain `K_p (θ_d − θ) − K_d θ̇`.
#[test]
fn joint_pd_regulates_the_two_segment_arm_to_a_set_point() {
    let text = BASE
        .replace(
            "kind = \"quintic\"",
            "kind = \"set_point\"\nposition = [0.5]",
        )
        .lines()
        .filter(|l| !l.contains("_time_s") && !l.contains("_position"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("duration_s = 1.0", "duration_s = 6.0");
    let r = flexarm::simulate_toml(&text).unwrap();
    let n = r.t.len();
    // Still ringing at the 3.6 Hz, ζ = 0.1 mode after 6 s, by about 1e-6 rad.
    assert!(
        (r.q.row(n - 1)[0] - 0.5).abs() < 1e-5,
        "{:?}",
        r.q.row(n - 1)
    );
    assert!(r.q.row(n - 1)[1].abs() < 1e-5, "{:?}", r.q.row(n - 1));
    let u0 = r.u.row(0)[0];
    assert!((u0 - 100.0 * 0.5).abs() < 1e-12, "{u0}");
}

/// The trade-off the shaper's delay buys: the unshaped quintic slowed to end when the ZVD move
/// ends leaves more vibration than the ZVD-shaped one on every arm.
#[test]
fn a_slower_unshaped_move_of_the_zvd_moves_length_leaves_more() {
    for (arm, _) in ARMS {
        let (_, base) = run(&format!("shaping_{arm}_unshaped"));
        let (_, zvd) = run(&format!("shaping_{arm}_zvd"));
        let mut slow = shipped::scenario(&format!("shaping_{arm}_unshaped")).unwrap();
        match slow.reference.as_mut() {
            Some(ReferenceSpec::Quintic(p)) => p.end_time_s = zvd.move_end_s,
            other => panic!("{other:?}"),
        }
        let r = simulate(&slow).unwrap();
        let m = measure(&slow, &r);
        println!(
            "{arm}: unshaped quintic over {:.3} s: residual {:.3e} m = {:.2} % of the fast move's \
             (ZVD: {:.2} %), peak torque {:.3} N m (ZVD {:.3})",
            zvd.move_end_s,
            m.residual_m,
            100.0 * m.residual_m / base.residual_m,
            100.0 * zvd.residual_m / base.residual_m,
            m.peak_torque_nm,
            zvd.peak_torque_nm
        );
        assert!(m.residual_m > zvd.residual_m, "{arm}");
    }
}

/// LQR beside the shapers (issue 13 item 5): the `shaping_<arm>_lqr` moves, a discrete LQR
/// designed at setup on the plant linearized at the target pose, Q = 1 on the coordinates and
/// R = ρ I chosen so the peak torque equals the unshaped move's. The law regulates to x*, so
/// its move is a step of the operating point at t = 0; residual over [1, 3] s after it.
#[test]
fn lqr_moves_beside_the_shaped_moves() {
    println!(
        "| arm | law | settling (s) | residual (m) | residual ÷ unshaped | peak torque (N m) |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for (arm, _) in ARMS {
        let (_, base) = run(&format!("shaping_{arm}_unshaped"));
        let mut rows = vec![("none".to_string(), base)];
        for variant in ["zv", "zvd", "ei", "lqr"] {
            rows.push((
                variant.to_string(),
                run(&format!("shaping_{arm}_{variant}")).1,
            ));
        }
        for (variant, m) in &rows {
            println!(
                "| {arm} | {variant} | {:.3} | {:.3e} | {:.2} % | {:.3} |",
                m.settling_s,
                m.residual_m,
                100.0 * m.residual_m / rows[0].1.residual_m,
                m.peak_torque_nm
            );
        }
        let base = &rows[0].1;
        let lqr = &rows[4].1;
        // The weights' criterion: the unshaped move's peak torque, to 1 %.
        assert!(
            (lqr.peak_torque_nm / base.peak_torque_nm - 1.0).abs() < 0.01,
            "{arm}: {} vs {}",
            lqr.peak_torque_nm,
            base.peak_torque_nm
        );
        // The step is at t = 0: the reference is at rest from the first sample.
        assert_eq!(lqr.move_end_s, 0.0, "{arm}");
        // What the comparison shows (docs/vibration.md), as measured: residual ÷ unshaped and
        // settling time of the LQR move, and where it falls among the shaped moves.
        let (ratio, settling) = match arm {
            "feliu" => (1.986, 1.129),
            "two_segment" => (0.01163, 0.589),
            _ => (6.111, 4.601),
        };
        let measured = ratio_of(lqr, base);
        assert!(
            (measured / ratio - 1.0).abs() < 0.05,
            "{arm}: residual ratio {measured}"
        );
        assert!(
            (lqr.settling_s / settling - 1.0).abs() < 0.02,
            "{arm}: {}",
            lqr.settling_s
        );
        let zvd = &rows[2].1;
        assert!(lqr.residual_m > zvd.residual_m, "{arm}: ZVD leaves less");
        assert!(lqr.settling_s > zvd.settling_s, "{arm}: ZVD settles sooner");
        if arm == "deluca_siciliano" {
            assert!(lqr.settling_s > base.settling_s, "{arm}");
        } else {
            assert!(lqr.settling_s < base.settling_s, "{arm}");
        }
    }
}
