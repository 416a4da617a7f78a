//! The viewer under egui_kittest with its wgpu renderer (lavapipe in CI): snapshots of the main
//! views on a small sample, and interactions (psi slider, typed columns, view toggles, hover,
//! brick mode, bad files). Tilings run on the viewer's job thread and are waited for, so every
//! test is deterministic.

#[path = "gpu_common.rs"]
mod gpu_common;

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use wangfab::brick::{Board, Cell, Tile};
use wangfab::viewer::params::Params;
use wangfab::viewer::source::Source;
use wangfab::viewer::views::{Layout, View};
use wangfab::viewer::{Mode, Viewer, ViewerOptions};

const SAMPLE: &str = "tests/data/coins.png";

fn viewer(cols: usize) -> Viewer {
    let params = Params { cols, ..Params::default() };
    let mut v = Viewer::new(ViewerOptions { path: Some(SAMPLE.into()), params, ..Default::default() });
    v.wait_for_tiling();
    v.wait_for_sweep();
    v
}

/// A harness over `viewer`, or None without a GPU adapter outside CI (a failure in CI).
fn harness(viewer: Viewer) -> Option<Harness<'static, Viewer>> {
    gpu_common::gpu()?;
    let mut h =
        Harness::builder().with_size([1100.0, 720.0]).wgpu().build_ui_state(|ui, v: &mut Viewer| v.ui(ui), viewer);
    h.run();
    Some(h)
}

/// Lets the window take the tiling that a change posted.
fn settle(h: &mut Harness<'static, Viewer>) {
    h.run();
    h.state_mut().wait_for_tiling();
    h.state_mut().wait_for_sweep();
    h.run();
}

/// Snapshot with the per-run timings masked.
fn snapshot(h: &mut Harness<'static, Viewer>, name: &str) {
    let rects: Vec<egui::Rect> = h.query_all_by_label_contains(" ms").map(|n| n.rect()).collect();
    for r in rects {
        h.mask(r);
    }
    h.snapshot_options(name, &SnapshotOptions::new().threshold(1.0).max_failed_pixels(200));
}

fn canvas_centre(h: &Harness<'static, Viewer>) -> egui::Pos2 {
    // Right of the controls panel, below the view buttons.
    let halftone = h.get_by_label("Halftone").rect();
    egui::pos2(halftone.min.x + 300.0, halftone.max.y + 250.0)
}

#[test]
fn snapshots_of_the_views() {
    let Some(mut h) = harness(viewer(24)) else { return };
    snapshot(&mut h, "viewer_halftone");
    for (label, name) in [("Target", "viewer_target"), ("Placement", "viewer_placement"), ("Error", "viewer_error")] {
        h.get_by_label(label).click();
        h.run();
        snapshot(&mut h, name);
    }
    h.get_by_label("Side by side").click();
    h.run();
    assert_eq!(h.state().layout, Layout::SideBySide);
    snapshot(&mut h, "viewer_side_by_side");
    h.get_by_label("Split").click();
    h.run();
    assert!(matches!(h.state().layout, Layout::Split(_)));
    snapshot(&mut h, "viewer_split");
}

#[test]
fn moving_psi_changes_the_statistics_and_the_image() {
    let Some(mut h) = harness(viewer(32)) else { return };
    let before = h.state().scene.as_ref().map(|s| s.plan.stats.clone()).unwrap();
    let image_before = h.render().unwrap();
    h.get_by_role_and_label(Role::Slider, "psi").set_value_accesskit(0.3);
    settle(&mut h);
    assert_eq!(h.state().params.psi, 0.3);
    let after = h.state().scene.as_ref().map(|s| s.plan.stats.clone()).unwrap();
    assert!(after.pieces["total"] < before.pieces["total"], "{:?} -> {:?}", before.pieces, after.pieces);
    assert_ne!(after.mean_error, before.mean_error);
    assert_ne!(h.render().unwrap(), image_before);
    let pieces = after.pieces["total"].to_string();
    assert!(h.query_by_label(&pieces).is_some(), "the statistics panel shows {pieces} pieces");
}

#[test]
fn typing_the_columns_retiles_at_that_size() {
    let Some(mut h) = harness(viewer(24)) else { return };
    let cols = h.get_by_label("columns");
    cols.focus();
    h.run();
    // Focus puts the value into text editing, all selected: typing replaces it.
    h.get_by_label("columns").type_text("40");
    h.key_press(egui::Key::Enter);
    settle(&mut h);
    assert_eq!(h.state().params.cols, 40);
    let scene = h.state().scene.clone().unwrap();
    assert_eq!((scene.cols(), scene.rows()), (40, 32));
    assert!(h.query_by_label("40 x 32 cells").is_some());
}

#[test]
fn view_buttons_toggle_the_view() {
    let Some(mut h) = harness(viewer(16)) else { return };
    for v in [View::Target, View::Placement, View::Error, View::Halftone] {
        h.get_by_label(v.name()).click();
        h.run();
        assert_eq!(h.state().view, v);
        assert_eq!(h.state().layout, Layout::Single);
    }
}

#[test]
fn hovering_a_tile_shows_its_type_size_rotation_and_error() {
    let Some(mut h) = harness(viewer(16)) else { return };
    let at = canvas_centre(&h);
    h.hover_at(at);
    h.run();
    let info = h.state().hover.clone().expect("the pointer is over a cell");
    assert!(info.contains("type ") && info.contains("rotation") && info.contains("error"), "{info}");
    assert!(h.query_by_label(&info).is_some(), "the status line shows {info}");
}

/// A free cell between four hand-placed tiles whose facing legs are all 0: e = w and n = s, which
/// no brick tile has.
fn unsolvable_board() -> Board {
    let t = |legs| Cell::Placed(Tile(legs));
    let cells = [
        Cell::Off,
        t([1, 2, 1, 0]),
        Cell::Off,
        t([0, 1, 2, 1]),
        Cell::Free,
        t([1, 2, 0, 2]),
        Cell::Off,
        t([1, 0, 1, 2]),
        Cell::Off,
    ];
    Board::new(3, 3, 3, false, &cells, Vec::new()).unwrap()
}

#[test]
fn brick_mode_reports_an_unsolvable_board_and_its_cell() {
    let mut v = Viewer::new(ViewerOptions::default());
    v.open_source(Source::Board(unsolvable_board()));
    assert_eq!(v.mode, Mode::Brick);
    let Some(mut h) = harness(v) else { return };
    assert!(h.query_by_label_contains("no tiling exists").is_some(), "the panel says so");
    assert!(h.state().brick.status().contains("cell (1, 1)"), "{}", h.state().brick.status());
    snapshot(&mut h, "viewer_brick_unsolvable");
}

#[test]
fn painting_a_hole_makes_the_board_solvable() {
    let mut v = Viewer::new(ViewerOptions::default());
    v.open_source(Source::Board(unsolvable_board()));
    let Some(mut h) = harness(v) else { return };
    h.get_by_label("hole").click();
    h.run();
    // A click on the middle cell of the 3 x 3 board.
    let board = h.state().brick.board_rect.expect("the board is drawn");
    h.hover_at(board.center());
    h.run();
    h.event(egui::Event::PointerButton {
        pos: board.center(),
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.run();
    h.event(egui::Event::PointerButton {
        pos: board.center(),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run();
    assert_eq!(h.state().brick.cells[4], Cell::Off);
    assert!(h.state().brick.status().starts_with("tiled"), "{}", h.state().brick.status());
}

#[test]
fn a_bad_file_is_a_status_line_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.png");
    std::fs::write(&bad, b"not an image").unwrap();
    let mut v = Viewer::new(ViewerOptions::default());
    v.open_path(&bad);
    assert!(v.status.contains("broken.png"), "{}", v.status);
    assert!(v.scene.is_none());
    let Some(mut h) = harness(v) else { return };
    h.run();
    assert!(h.query_by_label_contains("broken.png").is_some());
}
