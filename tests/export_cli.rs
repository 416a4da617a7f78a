//! `wangfab export` and `wangfab tile --export` on the command line: the files of a good run, exit
//! code 1 under `--strict` when the check finds problems, and one clear line with exit code 2 and
//! nothing written for bad plans and impossible sizes.

mod common;
mod export_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::data;
use export_support::PLAN;
use wangfab::plan::{Plan, validate};

fn wangfab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wangfab")).args(args).output().expect("wangfab runs")
}

fn write_plan(dir: &Path, name: &str, plan: &Plan) -> String {
    let p = dir.join(name);
    std::fs::write(&p, plan.to_json()).unwrap();
    p.to_str().unwrap().to_string()
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() { out.extend(files_under(&p)) } else { out.push(p) }
        }
    }
    out
}

/// Exit 2, one stderr line mentioning `expect`, no panic, no file under `out`.
fn assert_refused(args: &[&str], out: &Path, expect: &str) {
    let o = wangfab(args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: one line, got {stderr:?}");
    assert!(stderr.contains(expect), "{args:?}: {stderr:?} should mention {expect:?}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(files_under(out), Vec::<PathBuf>::new(), "{args:?} wrote files");
}

#[test]
fn export_writes_every_file_and_strict_fails_on_problems() {
    let dir = tempfile::tempdir().unwrap();
    let plan = write_plan(dir.path(), "plan.json", &PLAN);
    let out = dir.path().join("fab");
    let out_s = out.to_str().unwrap();
    let o = wangfab(&["export", &plan, "--out", out_s, "--stl", "--page", "a3"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("sheets") && stdout.contains("check      ok"), "{stdout}");
    for f in [
        "bom.csv",
        "check.csv",
        "guide/overview.svg",
        "guide/page-001.svg",
        "sheets/sheet-001.svg",
        "sheets/sheet-001.dxf",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let id = &PLAN.tile_types[0].id;
    for ext in ["svg", "dxf", "stl"] {
        assert!(out.join(format!("types/{id}.{ext}")).is_file(), "{id}.{ext}");
    }
    // Parts thinner than 1 mm (the hooks of the thin edges): reported; exit 1 only under --strict.
    let strict = dir.path().join("strict");
    let strict_s = strict.to_str().unwrap();
    let o = wangfab(&["export", &plan, "--out", strict_s, "--min-feature-mm", "1", "--strict"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("thin-black"));
    let check = std::fs::read_to_string(strict.join("check.csv")).unwrap();
    assert!(check.lines().count() > 1 && check.contains("thin-black"), "{check}");
    assert!(strict.join("bom.csv").is_file(), "the files are written under --strict too");
    let o = wangfab(&["export", &plan, "--out", strict_s, "--min-feature-mm", "1"]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn bad_plans_and_impossible_sizes_are_refused_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap().to_string();
    let good = write_plan(dir.path(), "good.json", &PLAN);

    let mut format = PLAN.clone();
    format.format = "wangfab-plan/0".into();
    let mut unknown = PLAN.clone();
    unknown.placements[0].type_id = "no-such-type".into();
    // A turn of a tile whose edges then no longer match its neighbours'.
    let mismatched = (0..PLAN.placements.len())
        .map(|i| {
            let mut p = PLAN.clone();
            p.placements[i].rotation = (p.placements[i].rotation + 1) % 4;
            p
        })
        .find(|p| validate(p).is_err_and(|e| e.0.contains("edge") || e.0.contains("match")))
        .expect("a turn that breaks the matching");
    let bad = [
        write_plan(dir.path(), "format.json", &format),
        write_plan(dir.path(), "unknown.json", &unknown),
        write_plan(dir.path(), "mismatched.json", &mismatched),
    ];
    for p in &bad {
        let name = Path::new(p).file_name().unwrap().to_str().unwrap();
        assert_refused(&["export", p, "--out", &out_s], &out, name);
    }
    std::fs::write(dir.path().join("garbage.json"), "{ not json").unwrap();
    let garbage = dir.path().join("garbage.json");
    assert_refused(&["export", garbage.to_str().unwrap(), "--out", &out_s], &out, "garbage.json");
    let missing = dir.path().join("missing.json");
    assert_refused(&["export", missing.to_str().unwrap(), "--out", &out_s], &out, "missing.json");

    for (args, expect) in [
        (vec!["--joint-mm", "7"], "--joint-mm"),
        (vec!["--joint-mm", "0"], "--joint-mm"),
        (vec!["--kerf-mm", "0.5", "--min-feature-mm", "0.1"], "--kerf-mm"),
        (vec!["--clearance-mm", "1"], "--clearance-mm"),
        (vec!["--sheet-mm", "100x100"], "does not fit"),
        (vec!["--sheet-mm", "wide"], "--sheet-mm"),
        (vec!["--tile-mm=-30"], "--tile-mm"),
        (vec!["--page", "a5"], "a5"),
    ] {
        let mut full = vec!["export", good.as_str(), "--out", out_s.as_str()];
        full.extend(args);
        assert_refused(&full, &out, expect);
    }
}

#[test]
fn tile_export_writes_the_fabrication_files_beside_the_plan() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    let img = data("coins.png");
    let img = img.to_str().unwrap();
    // Sizes are checked before any tiling or output.
    assert_refused(&["tile", img, "--cols", "6", "--out", out_s, "--export", "--kerf-mm", "1"], &out, "--kerf-mm");
    let o = wangfab(&["tile", img, "--cols", "6", "--out", out_s, "--export"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("plan.json").is_file() && out.join("export/bom.csv").is_file());
    assert!(out.join("export/guide/overview.svg").is_file());
}
