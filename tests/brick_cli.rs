//! `wangfab brick` end to end: exit codes 0 / 1 / 2, outputs only on success, bad inputs named.

#[path = "brick_common.rs"]
mod common;

use std::path::Path;
use std::process::{Command, Output};

use wangfab::brick::io::read_board;

fn wangfab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wangfab")).arg("brick").args(args).output().unwrap()
}

fn board_json(cols: usize, rows: usize, colors: usize, cells: &str, boundary: &str) -> String {
    format!(
        r#"{{"format": "wangfab-brick/1", "cols": {cols}, "rows": {rows}, "colors": {colors}, "periodic": false,
            "cells": {cells}, "boundary": {boundary}}}"#
    )
}

/// Runs on a board file written into a fresh directory; returns the output and the files of `out/`.
fn run_on(text: &str, extra: &[&str]) -> (Output, Vec<String>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("wall.json");
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("out");
    let mut args = vec![input.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let output = wangfab(&args);
    (output, listing(&out), dir)
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().file_name().into_string().unwrap()).collect())
        .unwrap_or_default();
    names.sort();
    names
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_board_file_is_solved_and_checked() {
    let cells = r#"[["free", "free", "free"], ["free", null, "free"], ["free", "free", [1, 0, 1, 2]]]"#;
    let boundary =
        r#"[{"col": 0, "row": 0, "side": "west", "color": 2}, {"col": 0, "row": 0, "side": "north", "color": 0}]"#;
    let text = board_json(3, 3, 3, cells, boundary);
    let (output, files, dir) = run_on(&text, &["--seed", "5"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert_eq!(files, ["wall.bricks.json", "wall.bricks.png", "wall.bricks.svg"]);
    let solved = std::fs::read_to_string(dir.path().join("out/wall.bricks.json")).unwrap();
    common::verify(&read_board(&text).unwrap(), &read_board(&solved).unwrap()).unwrap();
    let png = image::open(dir.path().join("out/wall.bricks.png")).unwrap();
    assert_eq!((png.width(), png.height()), (48, 48));
}

#[test]
fn no_tiling_exits_1_names_the_cell_and_writes_nothing() {
    // A single cell whose four legs are all constrained to 0: not a brick tile.
    let boundary: Vec<String> = ["east", "north", "west", "south"]
        .iter()
        .map(|s| format!(r#"{{"col": 1, "row": 0, "side": "{s}", "color": 0}}"#))
        .collect();
    let text = board_json(2, 1, 3, r#"[[null, "free"]]"#, &format!("[{}]", boundary.join(",")));
    let (output, files, _dir) = run_on(&text, &[]);
    assert_eq!(output.status.code(), Some(1));
    let err = stderr(&output);
    assert!(err.contains("no tiling exists") && err.contains("component 0") && err.contains("cell (1, 0)"), "{err}");
    assert!(files.is_empty(), "{files:?}");
    let (output, _, _dir) = run_on(&text, &["--check"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stdout).contains("a tree"));
}

#[test]
fn check_reports_theorem_13_per_component() {
    let cells = r#"[["free", "free", null, "free"], ["free", "free", null, "free"]]"#;
    let (output, files, _dir) = run_on(&board_json(4, 2, 3, cells, "[]"), &["--check"]);
    assert_eq!(output.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].starts_with("component 0 (from cell (0, 0), 4 cells): contains a cycle, always solvable"));
    assert!(lines[1].starts_with("component 1 (from cell (3, 0), 2 cells): a tree"));
    assert!(files.is_empty());
}

#[test]
fn bad_inputs_exit_2_with_one_line_and_no_output() {
    let free2 = r#"[["free", "free"]]"#;
    let cases = [
        (
            r#"{"format": "wangfab-brick/9", "cols": 1, "rows": 1, "colors": 3, "cells": [["free"]]}"#.to_string(),
            "unknown format",
        ),
        (board_json(2, 1, 3, r#"[["free"]]"#, "[]"), "row 0 of \"cells\" has 1 entries, expected cols = 2"),
        (board_json(2, 2, 3, free2, "[]"), "\"cells\" has 1 rows, expected rows = 2"),
        (board_json(2, 1, 3, r#"[["free", [0, 1, 0, 7]]]"#, "[]"), "colour 7 out of range 0..3"),
        (board_json(2, 1, 3, free2, r#"[{"col": 0, "row": 0, "side": "west", "color": 5}]"#), "colour 5 out of range"),
        (board_json(2, 1, 2, free2, "[]"), "at least 3 colours"),
        (board_json(2, 1, 3, r#"[[[1, 0, 1, 2], [2, 0, 2, 1]]]"#, "[]"), "disagree on their shared leg"),
        (
            board_json(2, 1, 3, r#"[[[1, 0, 1, 2], "free"]]"#, r#"[{"col": 0, "row": 0, "side": "west", "color": 0}]"#),
            "conflicts with the hand-placed tile",
        ),
        (board_json(2, 1, 3, r#"[[[1, 1, 1, 1], "free"]]"#, "[]"), "not a brick tile"),
        (board_json(2, 1, 3, r#"[[null, null]]"#, "[]"), "empty board"),
        (
            board_json(2, 1, 3, free2, r#"[{"col": 0, "row": 0, "side": "east", "color": 0}]"#),
            "leads to a cell on the board",
        ),
        ("not json at all".to_string(), "not a board file"),
    ];
    for (text, expected) in cases {
        let (output, files, _dir) = run_on(&text, &[]);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{expected}: {err}");
        assert!(err.contains(expected) && err.contains("wall.json"), "expected {expected:?}, got {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!err.contains("panicked"));
        assert!(files.is_empty(), "{expected}: {files:?}");
    }
}

#[test]
fn mask_inputs_with_hand_placed_areas() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/brick");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let mask = data.join("smiley-mask.png");
    let hand = data.join("smiley-hand.png");
    for border in ["random", "pattern", "none"] {
        let output = wangfab(&[
            mask.to_str().unwrap(),
            "--hand",
            hand.to_str().unwrap(),
            "--border",
            border,
            "--out",
            out,
            "--no-images",
        ]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    }
    let window = data.join("window-wall.png");
    let output = wangfab(&[window.to_str().unwrap(), "--periodic", "--colors", "4", "--seed", "3", "--out", out]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let solved = read_board(&std::fs::read_to_string(dir.path().join("window-wall.bricks.json")).unwrap()).unwrap();
    assert!(solved.periodic() && solved.colors() == 4 && solved.free_cells() == 0);
    // The mask options make no sense for a board file, and the hand image must match the mask.
    let output = wangfab(&[window.to_str().unwrap(), "--hand", mask.to_str().unwrap(), "--out", out]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("hand-placed image is (40, 40) pixels but the mask is (24, 16)"));
    let json = dir.path().join("window-wall.bricks.json");
    let output = wangfab(&[json.to_str().unwrap(), "--colors", "5", "--out", out]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("apply to mask PNG inputs only"));
}
