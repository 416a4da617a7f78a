//! `wangfab bench` (issue 17) on the tiny workload set (the harness, not the figures): it runs on
//! the CPU and, with `--device all`, on the GPU too (lavapipe in CI), checks and compares the
//! results, prints its header and table, and writes a JSON report that a third-party validator
//! (Python's jsonschema, installed by `.ci/test`) accepts against `tests/bench_support`'s schema.
//! Where Python or jsonschema is missing the schema check says so and passes, unless
//! `WANGFAB_REQUIRE_JSONSCHEMA` is set.

use std::process::Command;

fn bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wangfab")).arg("bench").args(args).output().expect("wangfab runs")
}

fn validate(json: &std::path::Path) {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bench_support/validate.py");
    let required = std::env::var_os("WANGFAB_REQUIRE_JSONSCHEMA").is_some();
    let out = match Command::new("python3").arg(script).arg(json).output() {
        Ok(out) => out,
        Err(e) if !required => return eprintln!("schema check skipped: no python3 ({e})"),
        Err(e) => panic!("python3: {e}"),
    };
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) && !required {
        return eprintln!("schema check skipped: {text}");
    }
    assert!(out.status.success(), "the report breaks the schema: {text}");
}

#[test]
fn the_tiny_set_runs_everywhere_checked_and_its_report_meets_the_schema() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("runs/bench.json");
    let out = bench(&["--tiny", "--device", "all", "--json", json.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("wangfab-workloads/1") && stdout.contains("CPU: ") && stdout.contains("GPU: "), "{stdout}");
    validate(&json);
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let results = report["results"].as_array().unwrap();
    let on = |device: &str| results.iter().filter(|r| r["device"] == device).count();
    assert_eq!(on("cpu"), 6, "every workload runs on the CPU");
    let gpu = &report["machine"]["gpu"];
    if gpu.is_null() {
        assert!(std::env::var_os("CI").is_none(), "no GPU adapter in CI: {}", report["machine"]["gpu_unavailable"]);
        assert!(report["machine"]["gpu_unavailable"].is_string(), "why there is no GPU");
        assert_eq!(on("gpu"), 0);
    } else {
        // The matching kernel, the halftone and multi-scale tiling have GPU paths; each result
        // is the CPU's, byte for byte.
        assert_eq!(on("gpu"), 3);
        for r in results.iter().filter(|r| r["device"] == "gpu") {
            let cpu = results.iter().find(|c| c["device"] == "cpu" && c["workload"] == r["workload"]).unwrap();
            assert_eq!(r["digest"], cpu["digest"], "{}", r["workload"]);
        }
    }
    for r in results {
        assert!(r["timing"]["median_s"].as_f64().unwrap() > 0.0, "{r}");
        let line = stdout.lines().find(|l| l.starts_with(r["workload"].as_str().unwrap()));
        assert!(line.is_some(), "the table lists {}", r["workload"]);
    }
}

#[test]
fn a_report_that_cannot_be_written_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let out = bench(&["--tiny", "--device", "cpu", "--json", file.join("bench.json").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).is_empty(), "nothing ran");
}
