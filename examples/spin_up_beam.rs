//! The Kane–Ryan–Banerjee spin-up beam (issue 15 item 5): tip deflection in the rotating frame
//! over 0–30 s for Ω_s = 4, 6, 10 rad/s, with and without geometric stiffening, and the peak
//! table of `docs/models.md` (mode counts 2–5). Writes `docs/spin_up_beam.svg`.
//!
//! `cargo run --release --example spin_up_beam`
//!
//! `cargo run --release --example spin_up_beam -- --csv <path> [--repeats N]` instead writes
//! the stiffened runs' tip deflection every 10 ms for Ω_s = 4, 6, 10 rad/s at 1 … 6 modes
//! (RK4 at 1 ms, and 6 modes at 0.5 ms as a step-size check) to `<path>` and prints each
//! run's time per simulated second (best of N, the integration loop alone): the flexarm side
//! of `benches/peers_flexible.py`. It writes nothing else.

#[path = "../tests/support/spin_up.rs"]
mod spin_up;

use flex_ctrl::trajectory::SpinUp;
use flex_dyn::models::flexible_link::Stiffening;
use flex_dyn::nalgebra::SVector;
use flex_dyn::prescribed::PrescribedJoints;
use flex_dyn::{integrate_driven, Method, State};
use std::fmt::Write as _;
use std::time::Instant;

const END_S: f64 = 30.0;
const DT: f64 = 1e-3;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--csv") {
        let path = args.get(i + 1).expect("--csv needs a path");
        let repeats = match args.iter().position(|a| a == "--repeats") {
            Some(j) => args
                .get(j + 1)
                .and_then(|v| v.parse::<usize>().ok())
                .filter(|n| *n > 0)
                .expect("--repeats needs a positive integer"),
            None => 3,
        };
        write_csv(path, repeats);
        return;
    }
    println!("| Ω_s (rad/s) | stiffening | peak |w(ℓ)| (m), 2 modes | 3 | 4 | 5 | 4 → 5 |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut curves = Vec::new();
    for rate in [2.0, 3.0, 4.0, 6.0, 10.0] {
        for st in [Stiffening::Centrifugal, Stiffening::None] {
            let peaks = [
                spin_up::run::<2, 3>(st, rate, DT, END_S).peak(0.0, END_S),
                spin_up::run::<3, 4>(st, rate, DT, END_S).peak(0.0, END_S),
                spin_up::run::<4, 5>(st, rate, DT, END_S).peak(0.0, END_S),
                spin_up::run::<5, 6>(st, rate, DT, END_S).peak(0.0, END_S),
            ];
            println!(
                "| {rate} | {st:?} | {:.4e} | {:.4e} | {:.4e} | {:.4e} | {:.2e} |",
                peaks[0],
                peaks[1],
                peaks[2],
                peaks[3],
                (peaks[3] - peaks[2]).abs() / peaks[3]
            );
            if [4.0, 6.0, 10.0].contains(&rate) {
                let r = spin_up::run::<4, 5>(st, rate, DT, END_S);
                curves.push((rate, st, r));
            }
        }
    }
    std::fs::write("docs/spin_up_beam.svg", svg(&curves)).expect("docs/ is writable");
    println!("wrote docs/spin_up_beam.svg");
}

/// Samples of the CSV: every 10 ms.
const SAMPLE_S: f64 = 0.01;

/// One stiffened spin-up to `rate` at `dt`: w(ℓ) every [`SAMPLE_S`] and the best wall time
/// per simulated second over `repeats` runs of the integration loop (the samples included,
/// the torque not computed).
fn timed<const M: usize, const N: usize>(rate: f64, dt: f64, repeats: usize) -> (Vec<f64>, f64) {
    let profile = SpinUp::<f64, 1>::new(SVector::repeat(rate), SVector::repeat(spin_up::RAMP_S))
        .expect("valid");
    let input = spin_up::HubAcceleration(profile);
    let plant = PrescribedJoints::new(spin_up::beam::<M, N>(Stiffening::Centrifugal, 1.0))
        .expect("joint torque input");
    let steps = (END_S / dt).round() as usize;
    let every = (SAMPLE_S / dt).round() as usize;
    let zero = SVector::<f64, 1>::zeros();
    let mut best = f64::INFINITY;
    let mut samples = Vec::new();
    for _ in 0..repeats {
        let start = Instant::now();
        let mut w = Vec::with_capacity(steps / every + 1);
        let mut s = State::<f64, N>::at_rest(SVector::zeros());
        for k in 0..=steps {
            if k % every == 0 {
                w.push(plant.plant().link_deflection(&s.q, 0, spin_up::LENGTH_M));
            }
            if k < steps {
                s = integrate_driven(&plant, Method::Rk4, &s, &zero, &input, dt * k as f64, dt, 1)
                    .expect("regular");
            }
        }
        best = best.min(start.elapsed().as_secs_f64() / END_S);
        samples = w;
    }
    (samples, best)
}

/// The `--csv` mode: see the module doc.
fn write_csv(path: &str, repeats: usize) {
    let mut columns: Vec<(String, Vec<f64>)> = Vec::new();
    println!("rate_rad_s,modes,dt_s,time_per_simulated_s");
    for rate in [4.0, 6.0, 10.0] {
        let runs = [
            (1, DT, timed::<1, 2>(rate, DT, repeats)),
            (2, DT, timed::<2, 3>(rate, DT, repeats)),
            (3, DT, timed::<3, 4>(rate, DT, repeats)),
            (4, DT, timed::<4, 5>(rate, DT, repeats)),
            (5, DT, timed::<5, 6>(rate, DT, repeats)),
            (6, DT, timed::<6, 7>(rate, DT, repeats)),
            (6, DT / 2.0, timed::<6, 7>(rate, DT / 2.0, repeats)),
        ];
        for (modes, dt, (w, per_s)) in runs {
            println!("{rate},{modes},{dt},{per_s:.6e}");
            columns.push((format!("w_{rate}_{modes}_{dt}"), w));
        }
    }
    let mut out = String::from("t_s");
    for (name, _) in &columns {
        let _ = write!(out, ",{name}");
    }
    out.push('\n');
    for k in 0..columns[0].1.len() {
        let _ = write!(out, "{:.2}", SAMPLE_S * k as f64);
        for (_, w) in &columns {
            let _ = write!(out, ",{:.12e}", w[k]);
        }
        out.push('\n');
    }
    std::fs::write(path, out).expect("the CSV path is writable");
}

/// Two panels: stiffened (left), unstiffened clipped to ±1 m (right).
fn svg(curves: &[(f64, Stiffening, spin_up::Run)]) -> String {
    let (w, h, pad) = (420.0, 300.0, 50.0);
    let colors = ["#1f77b4", "#ff7f0e", "#2ca02c"];
    let mut out = String::new();
    let _ = write!(
        out,
        "<svg xmlns='http://www.w3.org/2000/svg' width='{}' height='{}' font-family='sans-serif' font-size='12'>",
        2.0 * w + pad,
        h + 2.0 * pad
    );
    for (panel, st) in [Stiffening::Centrifugal, Stiffening::None]
        .iter()
        .enumerate()
    {
        let x0 = pad + panel as f64 * w;
        let selected: Vec<_> = curves.iter().filter(|c| c.1 == *st).collect();
        let span = match st {
            Stiffening::None => 1.0,
            Stiffening::Centrifugal => {
                selected
                    .iter()
                    .map(|c| c.2.peak(0.0, END_S))
                    .fold(0.0, f64::max)
                    * 1.1
            }
        };
        let px = |t: f64| x0 + t / END_S * (w - pad);
        let py = |v: f64| pad + (1.0 - (v.clamp(-span, span) + span) / (2.0 * span)) * h;
        let _ = write!(
            out,
            "<rect x='{x0}' y='{pad}' width='{}' height='{h}' fill='none' stroke='black'/>",
            w - pad
        );
        let title = match st {
            Stiffening::Centrifugal => "stiffening = \"centrifugal\"",
            Stiffening::None => "stiffening = \"none\" (clipped at ±1 m)",
        };
        let _ = write!(
            out,
            "<text x='{}' y='{}'>{title}</text>",
            x0 + 5.0,
            pad - 20.0
        );
        let _ = write!(
            out,
            "<text x='{}' y='{}'>{span:+.3} m</text><text x='{}' y='{}'>{:+.3} m</text>",
            x0 + 3.0,
            pad + 12.0,
            x0 + 3.0,
            pad + h - 3.0,
            -span
        );
        let _ = write!(
            out,
            "<text x='{}' y='{}'>t (s), 0 … {END_S}; tip deflection w(ℓ) in the hub frame</text>",
            x0 + 5.0,
            pad + h + 18.0
        );
        let _ = write!(
            out,
            "<line x1='{x0}' y1='{}' x2='{}' y2='{}' stroke='#aaa'/>",
            py(0.0),
            x0 + w - pad,
            py(0.0)
        );
        for (k, (rate, _, run)) in selected.iter().enumerate() {
            let mut pts = String::new();
            for (t, v) in run.time_s.iter().zip(&run.tip_deflection_m).step_by(20) {
                let _ = write!(pts, "{:.1},{:.1} ", px(*t), py(*v));
            }
            let _ = write!(
                out,
                "<polyline fill='none' stroke='{}' points='{pts}'/><text x='{}' y='{}' fill='{}'>Ωs = {rate} rad/s</text>",
                colors[k % 3],
                x0 + w - pad - 110.0,
                pad + h - 10.0 - 15.0 * k as f64,
                colors[k % 3]
            );
        }
    }
    out.push_str("</svg>\n");
    out
}
