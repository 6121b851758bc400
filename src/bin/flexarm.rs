//! `flexarm run <scenario.toml|.json> [--out result.json]`: runs a scenario and writes the
//! `SimResult` as JSON (serde_json writes every f64 in shortest round-trip form, so another
//! front end can compare bit for bit). Without `--out`, prints the metrics.
//!
//! The output is strict JSON: a non-finite number (a metric that overflowed f64, `inf`) is
//! written `null` — serde_json's documented mapping of NaN and ±∞ — never `Infinity` or
//! `NaN`, which JSON does not have (`tests/cli_json.rs`). The arrays are always finite (a run
//! stops at its last finite sample).

use std::process::ExitCode;

fn usage() -> ExitCode {
    eprintln!("usage: flexarm run <scenario.toml|scenario.json> [--out result.json]");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(cmd), Some(path)) = (args.first(), args.get(1)) else {
        return usage();
    };
    if cmd != "run" {
        return usage();
    }
    let out = match args.get(2).map(String::as_str) {
        None => None,
        Some("--out") => match args.get(3) {
            Some(p) if args.len() == 4 => Some(p.clone()),
            _ => return usage(),
        },
        Some(_) => return usage(),
    };
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("flexarm: cannot read {path}: {e}");
            return ExitCode::from(1);
        }
    };
    let result = if path.ends_with(".json") {
        flexarm::simulate_json(&text)
    } else {
        flexarm::simulate_toml(&text)
    };
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("flexarm: {path}: {e}");
            return ExitCode::from(1);
        }
    };
    let m = &result.metrics;
    eprintln!(
        "{path}: {} samples, diverged = {}{}; max |e| = {:e}, rms = {:e}, 2-norm = {:e}, settling = {:?} s, peak |u| = {:e}, final energy = {:e}",
        result.t.len(),
        result.diverged,
        result.diverged_at.map(|t| format!(" at {t} s")).unwrap_or_default(),
        m.max_error,
        m.rms_error,
        m.error_2norm,
        m.settling_time,
        m.peak_torque,
        m.final_energy
    );
    if let Some(out) = out {
        let json = match serde_json::to_string(&result) {
            Ok(j) => j,
            Err(e) => {
                eprintln!("flexarm: cannot serialize the result: {e}");
                return ExitCode::from(1);
            }
        };
        if let Err(e) = std::fs::write(&out, json) {
            eprintln!("flexarm: cannot write {out}: {e}");
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}
