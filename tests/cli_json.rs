//! The `flexarm` binary writes strict JSON: a metric that overflows f64 is `null`, never
//! `Infinity` (which is not JSON); the finite metrics of a huge-but-finite error stay finite.

use std::path::PathBuf;
use std::process::Command;

/// A shipped scenario's TOML with its set point replaced by `position` and `duration_s` set.
fn scenario_with_set_point(position: &str, duration_s: f64) -> String {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("python/flexarm/scenarios/feliu_joint_pd.toml"),
    )
    .expect("shipped feliu_joint_pd.toml");
    let mut in_reference = false;
    text.lines()
        .map(|line| {
            let trimmed = line.trim_start();
            if trimmed.starts_with('[') {
                in_reference = trimmed.starts_with("[reference]");
            }
            if in_reference && trimmed.starts_with("position") {
                format!("position = [{position}]")
            } else if trimmed.starts_with("duration_s") && !in_reference {
                format!("duration_s = {duration_s:?}")
            } else {
                line.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn run(name: &str, toml: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("flexarm-cli-json-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (input, output) = (dir.join("s.toml"), dir.join("out.json"));
    std::fs::write(&input, toml).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .arg("run")
        .arg(&input)
        .arg("--out")
        .arg(&output)
        .stderr(std::process::Stdio::null())
        .status()
        .expect("run the flexarm binary");
    assert!(status.success(), "flexarm run failed: {status}");
    let text = std::fs::read_to_string(&output).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        !text.contains("Infinity") && !text.contains("NaN"),
        "not JSON: {}",
        text.chars().take(200).collect::<String>()
    );
    serde_json::from_str(&text).expect("strict JSON")
}

#[test]
fn an_overflowing_metric_is_null_and_a_huge_finite_one_a_number() {
    // e ≈ 1.7e308 for 3 s: rms ≈ 1.7e308 is finite, the 2-norm 1.7e308·√3 is not.
    let v = run("overflow", &scenario_with_set_point("1.7e308", 3.0));
    let metrics = &v["metrics"];
    assert_eq!(v["diverged"], serde_json::Value::Bool(false), "{metrics}");
    assert!(metrics["error_2norm"].is_null(), "{metrics}");
    let rms = metrics["rms_error"]
        .as_f64()
        .expect("rms_error is a number");
    assert!(rms.is_finite() && rms > 1e308, "{metrics}");
    let max = metrics["max_error"]
        .as_f64()
        .expect("max_error is a number");
    assert!(max.is_finite() && max >= rms, "{metrics}");
}

#[test]
fn an_ordinary_run_writes_every_metric_as_a_number() {
    let v = run("ordinary", &scenario_with_set_point("0.2", 0.2));
    for (key, value) in v["metrics"].as_object().expect("metrics object") {
        assert!(
            value.is_f64() || (key == "settling_time" && value.is_null()),
            "{key}: {value}"
        );
    }
}
