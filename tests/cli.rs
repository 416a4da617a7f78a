//! The command line: outputs of a good run, and one clear line with exit code 2 and no output for
//! every kind of bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{crc32, data};

fn wangfab(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wangfab")).args(args).current_dir(cwd).output().expect("wangfab runs")
}

/// A PNG that is only a signature and an IHDR chunk claiming `w x h` 8-bit gray pixels.
fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let mut chunk = b"IHDR".to_vec();
    chunk.extend(w.to_be_bytes());
    chunk.extend(h.to_be_bytes());
    chunk.extend([8, 0, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    out.extend(13u32.to_be_bytes());
    out.extend(&chunk);
    out.extend(crc32(&chunk).to_be_bytes());
    out
}

/// Runs a command that must fail on bad input: exit 2, one stderr line containing `expect`, no
/// panic, and nothing written into the output folder.
fn assert_refused(args: &[&str], expect: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut full: Vec<&str> = args.to_vec();
    let out_s = out.to_str().unwrap().to_string();
    if args[0] == "tile" || args[0] == "sweep" {
        full.extend(["--out", &out_s]);
    }
    let o = wangfab(&full, dir.path());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: one line, got {stderr:?}");
    assert!(stderr.contains(expect), "{args:?}: {stderr:?} should mention {expect:?}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let leftovers: Vec<PathBuf> = match std::fs::read_dir(&out) {
        Ok(rd) => rd.map(|e| e.unwrap().path()).collect(),
        Err(_) => Vec::new(),
    };
    assert!(leftovers.is_empty(), "{args:?} left {leftovers:?}");
}

#[test]
fn bad_inputs_are_refused_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    std::fs::write(p("notes.png"), "not an image at all").unwrap();
    let coins = std::fs::read(data("coins.png")).unwrap();
    std::fs::write(p("truncated.png"), &coins[..coins.len() / 2]).unwrap();
    std::fs::write(p("zero.png"), png_header_only(0, 0)).unwrap();
    std::fs::write(p("huge.png"), png_header_only(1_000_000, 1_000_000)).unwrap();
    std::fs::write(p("bad.npy"), b"\x93NUMPY garbage").unwrap();
    let img = data("coins.png");
    let img = img.to_str().unwrap();

    assert_refused(&["tile", &p("missing.png")], "missing.png");
    assert_refused(&["tile", &p("notes.png")], "notes.png");
    assert_refused(&["tile", &p("truncated.png")], "truncated.png");
    assert_refused(&["tile", &p("zero.png")], "zero.png");
    assert_refused(&["tile", &p("huge.png")], "huge.png");
    assert_refused(&["tile", &p("bad.npy")], "bad.npy");
    assert_refused(&["tile", img, "--cols", "0"], "--cols");
    assert_refused(&["tile", img, "--cols", "NaN"], "--cols");
    assert_refused(&["tile", img, "--cols=-3"], "--cols");
    assert_refused(&["tile", img, "--cols", "100000000"], "cells");
    assert_refused(&["tile", img, "--px", "0"], "--px");
    assert_refused(&["tile", img, "--min-feature", "NaN"], "--min-feature");
    assert_refused(&["tile", img, "--colors", "9"], "colors");
    assert_refused(&["tile", img, "--tileset", &p("notes.png")], "notes.png");
    assert_refused(&["render", &p("notes.png")], "notes.png");
}

#[test]
fn an_unwritable_output_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    let out = blocker.join("out");
    let o = wangfab(
        &["tile", data("horse.png").to_str().unwrap(), "--cols", "10", "--out", out.to_str().unwrap()],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1);
    assert!(stderr.contains("file/out"), "{stderr}");
}

#[test]
fn a_density_field_in_npy_is_tiled() {
    let dir = tempfile::tempdir().unwrap();
    // A 2 x 3 little-endian f4 array, as numpy.save writes it.
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
    let mut h = header.to_string();
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((h.len() as u16).to_le_bytes());
    bytes.extend(h.as_bytes());
    for v in [0.0f32, 0.5, 1.0, 0.25, 0.75, 1.0] {
        bytes.extend(v.to_le_bytes());
    }
    let npy = dir.path().join("field.npy");
    std::fs::write(&npy, bytes).unwrap();
    let o = wangfab(&["tile", npy.to_str().unwrap(), "--cols", "3", "--out", "o"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/plan.json")).unwrap()).unwrap();
    let target: Vec<f64> = plan["target"]["density"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    // Density 0.5 maps to the middle of [0.1, 0.9]; values are densities, not luminance.
    assert!((target[1] - 0.5).abs() < 1e-6 && (target[0] - 0.1).abs() < 1e-6, "{target:?}");
}

#[test]
fn tile_tileset_and_render_work_together() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = wangfab(&["tileset", "--out", "set/tiles.json"], d);
    assert!(o.status.success());
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("res-23") && table.contains("paper"), "{table}");
    let img = data("moon.png");
    let o = wangfab(&["tile", img.to_str().unwrap(), "--cols", "24", "--tileset", "set/tiles.json", "--out", "a"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("mean error"));
    for f in ["plan.json", "halftone.png", "placement.png", "error.png"] {
        assert!(d.join("a").join(f).is_file(), "{f}");
    }
    let o = wangfab(&["render", "a/plan.json", "--out", "b", "--px", "8"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(d.join("b/halftone.png")).unwrap();
    assert_eq!(img.width(), 24 * 8);
    // A plan edited into an invalid one is refused.
    let text =
        std::fs::read_to_string(d.join("a/plan.json")).unwrap().replacen("\"rotation\": 0", "\"rotation\": 7", 1);
    std::fs::write(d.join("bad.json"), text).unwrap();
    let o = wangfab(&["render", "bad.json", "--out", "c"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.json"));
    assert!(!d.join("c").join("halftone.png").exists());
}

#[test]
fn bare_wangfab_tiles_the_sample() {
    let dir = tempfile::tempdir().unwrap();
    let o = wangfab(&[], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("out/plan.json").is_file());
    assert!(dir.path().join("out/halftone.png").is_file());
}

#[test]
fn sweep_writes_the_trade_off_and_tile_meets_a_piece_budget() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let img = data("text.png");
    let o = wangfab(&["sweep", img.to_str().unwrap(), "--cols", "40", "--psi", "0.02:0.2:3", "--out", "s"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(d.join("s/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv.starts_with("psi,pieces,"));
    let plot = image::open(d.join("s/sweep.png")).unwrap();
    assert!(plot.width() > 100);
    assert_refused(&["sweep", img.to_str().unwrap(), "--psi", "0.3:0.1:4"], "--psi");
    let o = wangfab(&["tile", img.to_str().unwrap(), "--cols", "40", "--target-pieces", "300", "--out", "t"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("t/plan.json")).unwrap()).unwrap();
    assert!(plan["stats"]["pieces"]["total"].as_u64().unwrap() <= 300);
    assert!(plan["tile_types"].as_array().unwrap().iter().any(|t| t["size"] == 4));
}
