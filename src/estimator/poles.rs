//! `estimator.poles` of a `kind = "luenberger"` estimator: where the observer's error
//! dynamics `A − LC` are placed (z-plane, at the control period T), in one of two forms.
//!
//! - **A list of continuous factors**, `poles = [[freq_hz, zeta], ..., freq_hz, ...]`: an
//!   entry `[f, ζ]` is the pair of roots of `s² + 2ζω s + ω²` (ω = 2πf; complex for ζ < 1, a
//!   double real root for ζ = 1, two real roots for ζ > 1), a bare number `f` the real pole
//!   `s = −2πf`; each maps to `z = e^{sT}`. The count of poles must be the observer's state
//!   count (2N, plus one per joint with `torque_bias`). The natural reading for an engineer
//!   who thinks in frequencies and damping, and exact about which pole goes where.
//! - **`poles = { speedup = k }`**: the textbook rule "the observer k times faster than the
//!   loop it feeds" (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, §8.2:
//!   2–6 times): each pole z of the **full-state closed loop** (the scenario's law on the
//!   true state, linearized at `estimator.at`) becomes `z^k` — its continuous equivalent
//!   `s = ln z / T` times k, so the same damping at k times the frequency. Why the closed
//!   loop's poles and not the plant's: a plant's rigid-body poles sit at s = 0 and k·0 = 0 (an
//!   error that never decays), and its lightly damped flexible modes would keep their 1 %
//!   damping in the observer; the closed loop is stable by the law's design, so k times its
//!   poles is a stable observer that settles k times faster than the loop. The closed loop's
//!   pole count (2N plus the law's own states) must equal the observer's; when it does not
//!   (a PID's integrator, a torque bias) the error says so and the list form is the way. A
//!   closed-loop pole on the negative real axis (an oscillation at the Nyquist frequency, which
//!   a 1 kHz loop closed on a fast mode can have) keeps its place there with its decay rate
//!   k times faster: `−|z|^k`.

use crate::setup::err;
use crate::ScenarioError;
use flex_dyn::nalgebra::Complex;
use serde_json::Value;

/// The parsed `estimator.poles`.
#[derive(Debug, Clone, PartialEq)]
pub enum PoleSpec {
    /// The z-plane poles of a list of continuous factors (module docs).
    Listed(Vec<Complex<f64>>),
    /// `{ speedup = k }`: the full-state closed loop's poles raised to the k-th power.
    Speedup(f64),
}

const PATH: &str = "estimator.poles";

fn number(v: &Value, path: &str) -> Result<f64, ScenarioError> {
    v.as_f64()
        .ok_or_else(|| err(path, format!("must be a number, got {v}")))
}

/// The continuous poles of one factor `[f, ζ]` (ω = 2πf).
fn factor(f_hz: f64, zeta: f64) -> [Complex<f64>; 2] {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    if zeta < 1.0 {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        [Complex::new(-zeta * w, wd), Complex::new(-zeta * w, -wd)]
    } else {
        let r = (zeta * zeta - 1.0).sqrt();
        [
            Complex::new(-w * (zeta - r), 0.0),
            Complex::new(-w * (zeta + r), 0.0),
        ]
    }
}

/// `estimator.poles` from the scenario's value, for a loop sampled every `period_s`.
///
/// # Errors
/// The path of the bad part: `estimator.poles` (not a list or `{ speedup }`),
/// `estimator.poles[k]` (an entry of the wrong shape), `estimator.poles[k][0]` (a frequency
/// not finite and > 0, or whose damped frequency is past the Nyquist frequency),
/// `estimator.poles[k][1]` (a damping ratio not finite and > 0),
/// `estimator.poles.speedup` (not finite and > 0).
pub fn parse(value: &Value, period_s: f64) -> Result<PoleSpec, ScenarioError> {
    let nyquist_hz = 0.5 / period_s;
    match value {
        Value::Object(map) => {
            if let Some(k) = map.keys().find(|k| k.as_str() != "speedup") {
                return Err(err(
                    format!("{PATH}.{k}"),
                    "unknown field: `poles` is a list of [freq_hz, zeta] or freq_hz entries, \
                     or { speedup = k }",
                ));
            }
            let path = format!("{PATH}.speedup");
            let k = number(
                map.get("speedup")
                    .ok_or_else(|| err(&path, "missing: `{ speedup = k }` needs k"))?,
                &path,
            )?;
            if !(k.is_finite() && k > 0.0) {
                return Err(err(path, format!("must be finite and > 0, got {k}")));
            }
            Ok(PoleSpec::Speedup(k))
        }
        Value::Array(entries) => {
            let mut z = Vec::new();
            for (i, e) in entries.iter().enumerate() {
                let at = format!("{PATH}[{i}]");
                let (f_path, f, zeta) = match e {
                    Value::Array(pair) if pair.len() == 2 => {
                        let zeta = number(&pair[1], &format!("{at}[1]"))?;
                        if !(zeta.is_finite() && zeta > 0.0) {
                            return Err(err(
                                format!("{at}[1]"),
                                format!(
                                    "the damping ratio must be finite and > 0 (an undamped \
                                     error never decays), got {zeta}"
                                ),
                            ));
                        }
                        (
                            format!("{at}[0]"),
                            number(&pair[0], &format!("{at}[0]"))?,
                            Some(zeta),
                        )
                    }
                    Value::Number(_) => (at.clone(), number(e, &at)?, None),
                    other => {
                        return Err(err(
                            at,
                            format!(
                                "must be [freq_hz, zeta] (a pair of poles) or freq_hz (a real \
                                 pole), got {other}"
                            ),
                        ))
                    }
                };
                if !(f.is_finite() && f > 0.0) {
                    return Err(err(f_path, format!("must be finite and > 0 (Hz), got {f}")));
                }
                let s: Vec<Complex<f64>> = match zeta {
                    Some(zeta) => factor(f, zeta).to_vec(),
                    None => vec![Complex::new(-2.0 * std::f64::consts::PI * f, 0.0)],
                };
                if let Some(p) = s
                    .iter()
                    .find(|p| p.im.abs() >= std::f64::consts::PI / period_s)
                {
                    return Err(err(
                        f_path,
                        format!(
                            "its damped frequency {:.3} Hz is past the Nyquist frequency \
                             {nyquist_hz} Hz of the control rate: e^(sT) would alias it",
                            p.im.abs() / (2.0 * std::f64::consts::PI)
                        ),
                    ));
                }
                z.extend(s.iter().map(|s| (s * period_s).exp()));
            }
            Ok(PoleSpec::Listed(z))
        }
        other => Err(err(
            PATH,
            format!(
                "must be a list of [freq_hz, zeta] or freq_hz entries, or {{ speedup = k }}, \
                 got {other}"
            ),
        )),
    }
}

/// The z-plane poles of `spec` for an observer of `states` states (`bias` of them torque
/// biases, for the message); `closed_loop` gives the full-state closed loop's poles (called
/// only for a speedup).
///
/// # Errors
/// `estimator.poles` when the count does not match; `estimator.poles.speedup` when the closed
/// loop's count differs, or it has a pole not inside the unit circle.
pub fn z_plane(
    spec: &PoleSpec,
    states: usize,
    bias: usize,
    closed_loop: impl FnOnce() -> Result<Vec<Complex<f64>>, ScenarioError>,
) -> Result<Vec<Complex<f64>>, ScenarioError> {
    let what = if bias > 0 {
        format!("{} of the arm's q, q̇ and {bias} torque bias", states - bias)
    } else {
        "the arm's q, q̇".to_string()
    };
    match spec {
        PoleSpec::Listed(z) => {
            if z.len() != states {
                return Err(err(
                    PATH,
                    format!(
                        "must place {states} poles (the observer's states: {what}), got {} \
                         ([f, zeta] counts 2, a bare f counts 1)",
                        z.len()
                    ),
                ));
            }
            Ok(z.clone())
        }
        PoleSpec::Speedup(k) => {
            let path = format!("{PATH}.speedup");
            let cl = closed_loop()?;
            if cl.len() != states {
                return Err(err(
                    path,
                    format!(
                        "the full-state closed loop has {} poles, the observer {states} states \
                         ({what}): give the poles as a list",
                        cl.len()
                    ),
                ));
            }
            let mut out = Vec::with_capacity(states);
            for z in cl {
                if z.norm().is_nan() || z.norm() >= 1.0 {
                    return Err(err(
                        path,
                        format!(
                            "the full-state closed loop's pole z = {:.6}{:+.6}i is not inside \
                             the unit circle: k times it is no stable observer pole; give the \
                             poles as a list",
                            z.re, z.im
                        ),
                    ));
                }
                out.push(if z.im != 0.0 {
                    z.powf(*k)
                } else if z.re >= 0.0 {
                    Complex::new(z.re.powf(*k), 0.0)
                } else {
                    // On the negative real axis (an oscillation at the Nyquist frequency, as
                    // fast as a sampled one gets): k times the decay rate, kept there.
                    Complex::new(-(-z.re).powf(*k), 0.0)
                });
            }
            Ok(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn factors_map_to_the_z_plane_and_bad_entries_are_named() {
        let t = 1e-3;
        let PoleSpec::Listed(z) = parse(&json!([[5.0, 0.5], 20.0, [3.0, 2.0]]), t).unwrap() else {
            panic!()
        };
        assert_eq!(z.len(), 5);
        let w = 2.0 * std::f64::consts::PI * 5.0;
        let s = z[0].ln() / t;
        assert!((s.norm() - w).abs() < 1e-9 && (-s.re / s.norm() - 0.5).abs() < 1e-12);
        assert!((z[2].re - (-2.0 * std::f64::consts::PI * 20.0 * t).exp()).abs() < 1e-15);
        // ζ = 2 at 3 Hz: real roots whose product is ω² and sum −2ζω.
        let (a, b) = (z[3].ln().re / t, z[4].ln().re / t);
        let w3 = 2.0 * std::f64::consts::PI * 3.0;
        assert!((a * b - w3 * w3).abs() < 1e-9 * w3 * w3 && (a + b + 4.0 * w3).abs() < 1e-9 * w3);
        let path = |v: Value| parse(&v, t).unwrap_err().path;
        assert_eq!(path(json!([[5.0, 0.0]])), "estimator.poles[0][1]");
        assert_eq!(path(json!([1.0, [-5.0, 0.5]])), "estimator.poles[1][0]");
        assert_eq!(path(json!([1.0, -2.0])), "estimator.poles[1]");
        assert_eq!(path(json!([[5.0, 0.5, 1.0]])), "estimator.poles[0]");
        assert_eq!(path(json!([[600.0, 0.1]])), "estimator.poles[0][0]");
        assert_eq!(path(json!({ "speedup": 0.0 })), "estimator.poles.speedup");
        assert_eq!(path(json!({ "fast": 2.0 })), "estimator.poles.fast");
        assert_eq!(path(json!("fast")), "estimator.poles");
        let e = z_plane(&PoleSpec::Listed(z), 6, 1, || Ok(vec![])).unwrap_err();
        assert_eq!(e.path, "estimator.poles");
        assert!(e.message.contains("must place 6 poles") && e.message.contains("1 torque bias"));
        // Speedup: z → z^k, the count checked.
        let cl = vec![
            Complex::new(0.9, 0.1),
            Complex::new(0.9, -0.1),
            Complex::new(0.5, 0.0),
            Complex::new(-0.5, 0.0),
        ];
        let z = z_plane(&PoleSpec::Speedup(3.0), 4, 0, || Ok(cl.clone())).unwrap();
        assert!((z[0] - cl[0].powf(3.0)).norm() < 1e-15 && (z[2].re - 0.125).abs() < 1e-15);
        assert!((z[1] - z[0].conj()).norm() < 1e-15);
        assert_eq!(z[3], Complex::new(-0.125, 0.0));
        let e = z_plane(&PoleSpec::Speedup(3.0), 1, 0, || {
            Ok(vec![Complex::new(1.0, 0.0)])
        });
        assert_eq!(e.unwrap_err().path, "estimator.poles.speedup");
        let e = z_plane(&PoleSpec::Speedup(3.0), 5, 0, || Ok(cl)).unwrap_err();
        assert_eq!(e.path, "estimator.poles.speedup");
    }
}
