//! The viewer under egui_kittest with its wgpu renderer (lavapipe in CI): snapshots of the main
//! views on a small sample, and interactions (psi slider, typed columns, view toggles, hover,
//! brick mode, bad files). Tilings run on the viewer's job thread and are waited for, so every
//! test is deterministic.

#[path = "gpu_common.rs"]
mod gpu_common;

use std::process::ExitCode;
use std::sync::Arc;

use eframe::egui_wgpu::{RenderState, RendererOptions};
use egui::Color32;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::wgpu::{WgpuTestRenderer, create_render_state, default_wgpu_setup};
use egui_kittest::{Harness, SnapshotOptions};
use wangfab::brick::{Board, Cell, Tile};
use wangfab::gpu::{DeviceChoice, GpuContext};
use wangfab::viewer::params::Params;
use wangfab::viewer::source::Source;
use wangfab::viewer::views::{Layout, View};
use wangfab::viewer::{Mode, Viewer, ViewerOptions};

const SAMPLE: &str = "tests/data/coins.png";

fn main() -> ExitCode {
    gpu_common::run(vec![
        ("snapshots_of_the_views", snapshots_of_the_views),
        ("moving_psi_changes_the_statistics_and_the_image", moving_psi_changes_the_statistics_and_the_image),
        ("typing_the_columns_retiles_at_that_size", typing_the_columns_retiles_at_that_size),
        ("view_buttons_toggle_the_view", view_buttons_toggle_the_view),
        (
            "hovering_a_tile_shows_its_type_size_rotation_and_error",
            hovering_a_tile_shows_its_type_size_rotation_and_error,
        ),
        ("brick_mode_reports_an_unsolvable_board_and_its_cell", brick_mode_reports_an_unsolvable_board_and_its_cell),
        ("painting_a_hole_makes_the_board_solvable", painting_a_hole_makes_the_board_solvable),
        ("a_bad_file_is_a_status_line_not_a_panic", a_bad_file_is_a_status_line_not_a_panic),
        ("the_open_dialog_lists_enters_and_opens", the_open_dialog_lists_enters_and_opens),
        (
            "the_gpu_choice_tiles_on_the_window_device_as_the_cpu_does",
            the_gpu_choice_tiles_on_the_window_device_as_the_cpu_does,
        ),
        (
            "the_window_renderer_draws_what_the_snapshot_renderer_draws",
            the_window_renderer_draws_what_the_snapshot_renderer_draws,
        ),
        (
            "a_window_cleared_to_the_panel_colour_shows_the_same_frame",
            a_window_cleared_to_the_panel_colour_shows_the_same_frame,
        ),
        ("every_view_shows_the_true_tone_at_every_zoom", every_view_shows_the_true_tone_at_every_zoom),
        ("the_view_fits_until_the_user_zooms_and_keys_zoom", the_view_fits_until_the_user_zooms_and_keys_zoom),
        ("dragging_the_split_divider_moves_it_not_the_view", dragging_the_split_divider_moves_it_not_the_view),
        ("legends_and_status_lines_say_what_is_shown", legends_and_status_lines_say_what_is_shown),
        ("cancel_stops_a_tiling_and_keeps_the_plan_shown", cancel_stops_a_tiling_and_keeps_the_plan_shown),
        ("a_narrow_window_keeps_room_for_the_wall", a_narrow_window_keeps_room_for_the_wall),
        (
            "brick_mode_zooms_pans_and_describes_the_cell_under_the_pointer",
            brick_mode_zooms_pans_and_describes_the_cell_under_the_pointer,
        ),
        (
            "a_fast_stroke_paints_every_cell_it_crosses_and_undo_redo_restore_the_board",
            a_fast_stroke_paints_every_cell_it_crosses_and_undo_redo_restore_the_board,
        ),
        (
            "a_click_paints_a_bad_brush_does_not_and_a_new_board_asks_first",
            a_click_paints_a_bad_brush_does_not_and_a_new_board_asks_first,
        ),
    ])
}

/// A window's render state of its own (egui_kittest's renderer: lavapipe in CI), whose device the
/// viewer's compute kernels share, as `wangfab view` shares eframe's.
fn window() -> RenderState {
    create_render_state(default_wgpu_setup(), RendererOptions::PREDICTABLE)
}

/// Viewer options on the window's device.
fn on(window: &RenderState) -> ViewerOptions {
    let gpu = GpuContext::new(window.device.clone(), window.queue.clone(), window.adapter.get_info());
    ViewerOptions { gpu: Some(Arc::new(gpu)), ..Default::default() }
}

/// The viewer on the sample with `params`, its tiling done.
fn viewer_with(window: &RenderState, params: Params) -> Viewer {
    sample_viewer(ViewerOptions { params, ..on(window) })
}

/// The viewer with `options` on the sample, its tiling and psi sweep done.
fn sample_viewer(options: ViewerOptions) -> Viewer {
    let mut v = Viewer::new(ViewerOptions { path: Some(SAMPLE.into()), ..options });
    v.wait_for_tiling();
    v.wait_for_sweep();
    v
}

/// A harness over the viewer on the sample at `cols` columns.
fn sample(cols: usize) -> Harness<'static, Viewer> {
    let window = window();
    let v = viewer_with(&window, Params { cols, ..Params::default() });
    harness(window, v)
}

/// A harness drawing `viewer` with `window`'s renderer.
fn harness(window: RenderState, viewer: Viewer) -> Harness<'static, Viewer> {
    let mut h = Harness::builder()
        .with_size([1100.0, 720.0])
        .renderer(WgpuTestRenderer::from_render_state(window))
        .build_ui_state(|ui, v: &mut Viewer| v.ui(ui), viewer);
    h.run();
    h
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

fn snapshots_of_the_views(_: &Arc<GpuContext>) {
    let mut h = sample(24);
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

fn moving_psi_changes_the_statistics_and_the_image(_: &Arc<GpuContext>) {
    let mut h = sample(32);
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

fn typing_the_columns_retiles_at_that_size(_: &Arc<GpuContext>) {
    let mut h = sample(24);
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

fn view_buttons_toggle_the_view(_: &Arc<GpuContext>) {
    let mut h = sample(16);
    for v in [View::Target, View::Placement, View::Error, View::Halftone] {
        h.get_by_label(v.name()).click();
        h.run();
        assert_eq!(h.state().view, v);
        assert_eq!(h.state().layout, Layout::Single);
    }
}

fn hovering_a_tile_shows_its_type_size_rotation_and_error(_: &Arc<GpuContext>) {
    let mut h = sample(16);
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

fn brick_mode_reports_an_unsolvable_board_and_its_cell(_: &Arc<GpuContext>) {
    let window = window();
    let mut v = Viewer::new(on(&window));
    v.open_source(Source::Board(unsolvable_board()));
    assert_eq!(v.mode, Mode::Brick);
    let mut h = harness(window, v);
    assert!(h.query_all_by_label_contains("no tiling exists").next().is_some(), "the panel says so");
    assert!(h.state().brick.status().contains("cell (1, 1)"), "{}", h.state().brick.status());
    snapshot(&mut h, "viewer_brick_unsolvable");
}

fn painting_a_hole_makes_the_board_solvable(_: &Arc<GpuContext>) {
    let window = window();
    let mut v = Viewer::new(on(&window));
    v.open_source(Source::Board(unsolvable_board()));
    let mut h = harness(window, v);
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

fn a_bad_file_is_a_status_line_not_a_panic(_: &Arc<GpuContext>) {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.png");
    std::fs::write(&bad, b"not an image").unwrap();
    let window = window();
    let mut v = Viewer::new(on(&window));
    v.open_path(&bad);
    assert!(v.status.contains("broken.png"), "{}", v.status);
    assert!(v.scene.is_none());
    let mut h = harness(window, v);
    h.run();
    assert!(h.query_by_label_contains("broken.png").is_some());
}

/// Open lists a folder (folders, then the files the viewer opens; nothing else), enters a
/// folder and goes back up, and a click on a file opens it and closes the dialog.
fn the_open_dialog_lists_enters_and_opens(_: &Arc<GpuContext>) {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("walls");
    std::fs::create_dir(&sub).unwrap();
    std::fs::copy(SAMPLE, sub.join("coins.png")).unwrap();
    std::fs::write(sub.join("notes.txt"), "not for the viewer").unwrap();
    std::fs::write(dir.path().join("zebra.json"), "{}").unwrap();
    let window = window();
    let v = Viewer::new(on(&window));
    let mut h = harness(window, v);
    h.state_mut().browser.show_at(&dir.path().join("zebra.json"));
    h.run();
    assert!(h.query_by_label("walls/").is_some() && h.query_by_label("zebra.json").is_some());
    let (folder, file) = (h.get_by_label("walls/").rect(), h.get_by_label("zebra.json").rect());
    assert!(folder.min.y < file.min.y, "folders come first");
    h.get_by_label("walls/").click();
    h.run();
    assert!(h.query_by_label("coins.png").is_some());
    assert!(h.query_by_label("notes.txt").is_none(), "only files the viewer opens are listed");
    h.get_by_label("Up").click();
    h.run();
    assert!(h.query_by_label("walls/").is_some());
    h.get_by_label("walls/").click();
    h.run();
    h.get_by_label("coins.png").click();
    settle(&mut h);
    assert!(!h.state().browser.shown, "choosing a file closes the dialog");
    assert!(h.state().scene.is_some(), "the file chosen is tiled and shown: {}", h.state().status);
    assert!(h.query_by_label("Open a file").is_none());
    // The top bar's button shows it again, at the folder of the file shown.
    h.get_by_label("Open").click();
    h.run();
    assert!(h.state().browser.shown);
    assert_eq!(h.state().browser.dir(), std::fs::canonicalize(&sub).unwrap());
}

/// Matching on the GPU runs on the device the window draws with, and the plan is the CPU's.
fn the_gpu_choice_tiles_on_the_window_device_as_the_cpu_does(_: &Arc<GpuContext>) {
    let window = window();
    let name = window.adapter.get_info().name;
    let plan = |device| {
        let v = viewer_with(&window, Params { cols: 24, device, ..Params::default() });
        let line = v.device.clone();
        (v.scene.expect("a tiling").plan.to_json(), line)
    };
    let (on_gpu, line) = plan(DeviceChoice::Gpu);
    assert!(line.contains(&name), "{line} names {name}");
    let (on_cpu, line) = plan(DeviceChoice::Cpu);
    assert!(line.contains("CPU"), "{line}");
    assert!(on_gpu == on_cpu, "the plans differ");
    // The window still draws with its device after the kernels ran on it.
    let v = viewer_with(&window, Params { cols: 16, ..Params::default() });
    let mut h = harness(window, v);
    h.render().expect("a frame");
}

/// egui-wgpu as `wangfab view` runs it (its default options: hardware texture filtering,
/// dithering) draws the frame that the snapshots' renderer (manual filtering) draws. The shader's
/// choice between the two is a pipeline constant in vendor/egui-wgpu (PATCH.md says why).
fn the_window_renderer_draws_what_the_snapshot_renderer_draws(_: &Arc<GpuContext>) {
    let frame = |options| {
        let window = create_render_state(default_wgpu_setup(), options);
        let v = viewer_with(&window, Params { cols: 48, ..Params::default() });
        harness(window, v).render().expect("a frame")
    };
    let (window, snapshot) = (frame(RendererOptions::default()), frame(RendererOptions::PREDICTABLE));
    assert_eq!(window.dimensions(), snapshot.dimensions());
    let channel = |a: u8, b: u8| a.abs_diff(b);
    let far = window.pixels().zip(snapshot.pixels()).filter(|(a, b)| (0..3).any(|c| channel(a[c], b[c]) > 8)).count();
    let total = (window.width() * window.height()) as usize;
    // Text is filtered by the hardware in one and by hand in the other: a few edge pixels differ.
    assert!(far * 200 < total, "{far} of {total} pixels differ by more than 8 levels");
    // The frame is drawn: the halftone's black and white are both on screen.
    let greys: std::collections::HashSet<u8> = window.pixels().map(|p| p[0]).collect();
    assert!(greys.contains(&0) && greys.contains(&255), "{} grey levels", greys.len());
}

/// A viewer that leaves the panels' backgrounds to the window's clear colour (as `wangfab view`
/// does) shows, once its frame is laid over that colour, the frame of one that paints them.
/// egui blends premultiplied colours, so a frame drawn over a clear colour K is its pixel c drawn
/// over nothing plus (1 - its alpha) x K. The harness clears to nothing but lays a panel frame
/// under the viewer; it is made transparent here, the viewer's own panel colour kept, and both
/// frames are laid over K as the window lays them.
fn a_window_cleared_to_the_panel_colour_shows_the_same_frame(_: &Arc<GpuContext>) {
    let frame = |cleared: bool| {
        let window = window();
        let v =
            sample_viewer(ViewerOptions { params: Params { cols: 48, ..Params::default() }, cleared, ..on(&window) });
        let fill = std::rc::Rc::new(std::cell::Cell::new(Color32::TRANSPARENT));
        let inner = fill.clone();
        let mut h = Harness::builder()
            .with_size([1100.0, 720.0])
            .renderer(WgpuTestRenderer::from_render_state(window))
            .build_ui_state(
                move |ui, v: &mut Viewer| {
                    ui.visuals_mut().panel_fill = inner.get();
                    v.ui(ui)
                },
                v,
            );
        let visuals = h.ctx.global_style().visuals.clone();
        fill.set(visuals.panel_fill);
        h.ctx.all_styles_mut(|s| s.visuals.panel_fill = Color32::TRANSPARENT);
        h.run();
        let clear = eframe::App::clear_color(h.state(), &visuals);
        (h.render().expect("a frame"), clear.map(|c| c * 255.0))
    };
    let ((painted, _), (cleared, clear)) = (frame(false), frame(true));
    let over = |p: &image::Rgba<u8>| -> [u8; 3] {
        let a = p[3] as f32 / 255.0;
        [0, 1, 2].map(|c| (p[c] as f32 + (1.0 - a) * clear[c]).round().min(255.0) as u8)
    };
    let total = (painted.width() * painted.height()) as usize;
    // The cleared frame leaves the panels to the clear colour: a good part of the window.
    let bare = painted.pixels().zip(cleared.pixels()).filter(|(a, b)| a[3] == 255 && b[3] == 0).count();
    assert!(bare * 5 > total, "{bare} of {total} pixels left to the clear colour");
    // Both as the window shows them, over its clear colour.
    let far = painted
        .pixels()
        .zip(cleared.pixels())
        .filter(|(a, b)| (0..3).any(|c| over(a)[c].abs_diff(over(b)[c]) > 2))
        .count();
    // The two tilings' stage times are printed in the panel, and differ: about 100 pixels of text.
    assert!(far * 1000 < 3 * total, "{far} of {total} pixels differ by more than 2 levels");
}

/// The mean light of the screen pixels over the grid in `pane` against the light of the cells
/// under them (1 - the density of the tile, or of the target, in linear terms): the two means of
/// what the eye averages, from the frame as presented.
fn tone(h: &mut Harness<'static, Viewer>, pane: egui::Rect, target: bool) -> (f64, f64) {
    let image = h.render().expect("a frame");
    let v = h.state();
    let scene = v.scene.clone().expect("a tiling");
    let (cols, rows) = (scene.cols(), scene.rows());
    let crop = pane.intersect(v.canvas.grid_rect(pane, cols, rows)).shrink(2.0);
    let (mut seen, mut want, mut n) = (0.0, 0.0, 0.0);
    for y in crop.min.y.ceil() as u32..crop.max.y.floor() as u32 {
        for x in crop.min.x.ceil() as u32..crop.max.x.floor() as u32 {
            let at = v.canvas.camera.to_cell(pane, egui::pos2(x as f32 + 0.5, y as f32 + 0.5));
            let cell = (at.y as usize).min(rows - 1) * cols + (at.x as usize).min(cols - 1);
            let d = if target { scene.plan.target.density[cell] } else { scene.densities[cell] };
            want += 1.0 - d;
            seen += egui::ecolor::linear_f32_from_gamma_u8(image.get_pixel(x, y)[0]) as f64;
            n += 1.0;
        }
    }
    assert!(n > 1000.0, "{n} pixels of the grid in {crop:?}");
    (seen / n, want / n)
}

/// Fit, zoomed out to several cells a pixel and in to several pixels a cell: on the halftone and
/// the target, alone and side by side, the mean light on screen is the cells' within 1% (point
/// sampling a halftone, or a grey ramp in sRGB steps, misses by far more).
fn every_view_shows_the_true_tone_at_every_zoom(_: &Arc<GpuContext>) {
    let mut h = sample(180);
    let check = |h: &mut Harness<'static, Viewer>, what: &str| {
        let rect = h.state().canvas_rect.expect("the canvas was drawn");
        let mid = rect.center().x;
        let panes = match h.state().layout {
            Layout::SideBySide => vec![
                (egui::Rect::from_min_max(rect.min, egui::pos2(mid - 2.0, rect.max.y)), true),
                (egui::Rect::from_min_max(egui::pos2(mid + 2.0, rect.min.y), rect.max), false),
            ],
            _ => vec![(rect, h.state().view == View::Target)],
        };
        for (pane, target) in panes {
            let (seen, want) = tone(h, pane, target);
            let zoom = h.state().canvas.camera.zoom;
            assert!(
                (seen - want).abs() <= 0.01,
                "{what}, zoom {zoom}, target {target}: light {seen:.4} on screen, {want:.4} in the cells"
            );
        }
    };
    for view in ["Halftone", "Target"] {
        h.get_by_label(view).click();
        h.run();
        check(&mut h, view);
        for zoom in [0.3f32, 0.55, 1.0, 1.7, 2.0, 3.4, 6.0, 11.0] {
            h.state_mut().canvas.camera.zoom = zoom;
            h.run();
            check(&mut h, view);
        }
        h.state_mut().canvas.refit();
        h.run();
    }
    h.get_by_label("Side by side").click();
    h.run();
    check(&mut h, "side by side");
    h.state_mut().canvas.camera.zoom = 0.45;
    h.run();
    check(&mut h, "side by side");
    // The GPU choice supersamples on the window's device (rasterize.wgsl), to the same tone.
    h.state_mut().params.device = DeviceChoice::Gpu;
    h.get_by_label("Halftone").click();
    h.run();
    let adapter = h.state().canvas.coverage_name();
    assert!(!adapter.contains("CPU"), "the halftone view is supersampled on {adapter}");
    for zoom in [2.0f32, 3.0, 5.0, 8.0] {
        h.state_mut().canvas.camera.zoom = zoom;
        h.run();
        check(&mut h, "halftone on the GPU");
    }
}

/// The default 16 x 10 brick board in brick mode, with the hole tool, and the screen centre of a
/// cell.
fn brick_board_with_holes_tool() -> (Harness<'static, Viewer>, impl Fn(usize, usize) -> egui::Pos2) {
    let window = window();
    let mut v = Viewer::new(on(&window));
    v.mode = Mode::Brick;
    let mut h = harness(window, v);
    h.get_by_label("hole").click();
    h.run();
    let board = h.state().brick.board_rect.expect("the board is drawn");
    let unit = board.width() / h.state().brick.cols as f32;
    let at = move |c: usize, r: usize| board.min + egui::vec2((c as f32 + 0.5) * unit, (r as f32 + 0.5) * unit);
    (h, at)
}

fn button(h: &Harness<'static, Viewer>, pos: egui::Pos2, pressed: bool) {
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    });
}

/// The cells that are holes.
fn holes(h: &Harness<'static, Viewer>) -> Vec<(usize, usize)> {
    let b = &h.state().brick;
    (0..b.rows)
        .flat_map(|r| (0..b.cols).map(move |c| (c, r)))
        .filter(|&(c, r)| b.cells[r * b.cols + c] == Cell::Off)
        .collect()
}

/// A press, one pointer sample 11 cells away and a release: the holes form an 8-connected path
/// from the first cell to the last, one per column at least; Ctrl+Z brings the board back, and
/// Ctrl+Shift+Z the stroke.
fn a_fast_stroke_paints_every_cell_it_crosses_and_undo_redo_restore_the_board(_: &Arc<GpuContext>) {
    let (mut h, at) = brick_board_with_holes_tool();
    let before = h.state().brick.cells.clone();
    h.hover_at(at(1, 2));
    h.run();
    button(&h, at(1, 2), true);
    h.run();
    h.event(egui::Event::PointerMoved(at(12, 6)));
    h.run();
    button(&h, at(12, 6), false);
    h.run();
    let painted = holes(&h);
    assert!(painted.contains(&(1, 2)) && painted.contains(&(12, 6)), "{painted:?}");
    for c in 1..=12 {
        assert!(painted.iter().any(|p| p.0 == c), "column {c} crossed but not painted: {painted:?}");
    }
    // Connected: a flood over 8-neighbours from the first cell reaches every hole.
    let mut seen = vec![(1usize, 2usize)];
    let mut i = 0;
    while i < seen.len() {
        let (c, r) = seen[i];
        for &p in &painted {
            if p.0.abs_diff(c) <= 1 && p.1.abs_diff(r) <= 1 && !seen.contains(&p) {
                seen.push(p);
            }
        }
        i += 1;
    }
    assert_eq!(seen.len(), painted.len(), "the stroke is one connected path: {painted:?}");
    let after = h.state().brick.cells.clone();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert!(h.state().brick.cells == before, "undo restores the board");
    h.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    h.run();
    assert!(h.state().brick.cells == after, "redo paints the stroke again");
}

/// A press and release within one frame paints its cell; the tile brush with e = w and n = s
/// paints nothing; "New board" with edits asks, and keeps them on "Keep".
fn a_click_paints_a_bad_brush_does_not_and_a_new_board_asks_first(_: &Arc<GpuContext>) {
    let (mut h, at) = brick_board_with_holes_tool();
    h.hover_at(at(4, 4));
    button(&h, at(4, 4), true);
    button(&h, at(4, 4), false);
    h.run();
    assert_eq!(holes(&h), [(4, 4)], "a click paints one cell");
    h.get_by_label("tile").click();
    h.run();
    h.state_mut().brick.brush = [0, 0, 0, 0];
    h.run();
    let before = h.state().brick.cells.clone();
    h.hover_at(at(7, 7));
    button(&h, at(7, 7), true);
    button(&h, at(7, 7), false);
    h.run();
    assert!(h.state().brick.cells == before, "a brush that is no brick tile does not paint");
    assert!(h.query_by_label_contains("does not paint").is_some(), "the panel says why");
    h.get_by_label("New board").click();
    h.run();
    assert!(h.query_by_label("discard the edits?").is_some(), "asks before discarding");
    h.get_by_label("Keep").click();
    h.run();
    assert_eq!(holes(&h), [(4, 4)], "the edits are kept");
}

/// Whether the grid fits the canvas at the largest zoom level: inside it, and one level more
/// would not be.
fn fitted(h: &Harness<'static, Viewer>) -> bool {
    let v = h.state();
    let scene = v.scene.as_ref().expect("a tiling");
    let rect = v.canvas_rect.expect("the canvas was drawn");
    let grid = v.canvas.grid_rect(rect, scene.cols(), scene.rows());
    let inside = rect.expand(0.5).contains_rect(grid);
    let next = v.canvas.camera.zoom.round() + 1.0;
    let bigger = scene.cols() as f32 * next > rect.width() || scene.rows() as f32 * next > rect.height();
    inside && bigger
}

/// Opening fits the wall; so do a column change and a resize while the user has not zoomed; +
/// zooms a level and then a resize leaves the view alone; F fits again; the zoom is shown.
fn the_view_fits_until_the_user_zooms_and_keys_zoom(_: &Arc<GpuContext>) {
    let mut h = sample(24);
    assert!(fitted(&h), "fit on open");
    assert!(h.query_by_label_contains("px per cell").is_some(), "the zoom readout");
    h.set_size(egui::vec2(900.0, 640.0));
    h.run();
    h.run();
    assert!(fitted(&h), "fit on a resize");
    h.state_mut().params.cols = 40;
    h.state_mut().submit();
    settle(&mut h);
    assert!(fitted(&h), "fit on a column change");
    let zoom = h.state().canvas.camera.zoom;
    h.hover_at(canvas_centre(&h));
    h.key_press(egui::Key::Plus);
    h.run();
    assert!(h.state().canvas.camera.zoom > zoom, "+ zooms in");
    let zoomed = h.state().canvas.camera;
    h.set_size(egui::vec2(1000.0, 700.0));
    h.run();
    assert_eq!(h.state().canvas.camera, zoomed, "a resize after the user zoomed keeps the view");
    h.key_press(egui::Key::Minus);
    h.run();
    assert!(h.state().canvas.camera.zoom < zoomed.zoom, "- zooms out");
    h.key_press(egui::Key::F);
    h.run();
    h.run();
    assert!(fitted(&h), "F fits");
}

fn dragging_the_split_divider_moves_it_not_the_view(_: &Arc<GpuContext>) {
    let mut h = sample(24);
    h.get_by_label("Split").click();
    h.run();
    let rect = h.state().canvas_rect.expect("the canvas was drawn");
    let camera = h.state().canvas.camera;
    let on = egui::pos2(rect.center().x, rect.center().y);
    h.hover_at(on);
    h.run();
    button(&h, on, true);
    h.run();
    for dx in [20.0, 60.0, 100.0] {
        h.event(egui::Event::PointerMoved(on + egui::vec2(dx, 0.0)));
        h.run();
    }
    button(&h, on + egui::vec2(100.0, 0.0), false);
    h.run();
    let Layout::Split(f) = h.state().layout else { panic!("still split") };
    let want = (on.x + 100.0 - rect.min.x) / rect.width();
    assert!((f - want).abs() < 0.01, "the divider follows the pointer: {f} against {want}");
    assert_eq!(h.state().canvas.camera, camera, "the view did not pan");
}

/// Each view has its key; a file that fails to open leaves the field naming the file shown; brick
/// mode's status line is the solver's, not the halftone's statistics.
fn legends_and_status_lines_say_what_is_shown(_: &Arc<GpuContext>) {
    let mut h = sample(16);
    for (view, key) in
        [("Placement", "4x4 piece"), ("Error", "hottest"), ("Target", "target density"), ("Halftone", "structure")]
    {
        h.get_by_label(view).click();
        h.run();
        assert!(h.query_by_label_contains(key).is_some(), "the {view} view's key names {key:?}");
    }
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.png");
    h.state_mut().open_path(&missing);
    h.run();
    assert!(h.query_all_by_value(SAMPLE).next().is_some(), "the file field still names the sample shown");
    let typed = missing.to_str().unwrap();
    assert!(h.query_all_by_value(typed).next().is_none(), "the field does not name the file that failed");
    h.get_by_label("Brick mode").click();
    h.run();
    let brick = h.state().brick.status();
    assert!(h.query_all_by_label(&brick).count() >= 2, "the status line is the solver's: {brick}");
    assert!(h.query_by_label_contains("pieces, ").is_none(), "no halftone statistics in brick mode");
}

/// A tiling posted and cancelled: nothing runs, its reply never replaces the plan shown, and the
/// status says so; the next change tiles again.
fn cancel_stops_a_tiling_and_keeps_the_plan_shown(_: &Arc<GpuContext>) {
    let mut h = sample(16);
    let shown = h.state().scene.clone().unwrap().plan.to_json();
    h.state_mut().params.cols = 300;
    h.state_mut().submit();
    h.run();
    assert!(h.state().running());
    h.get_by_label("Cancel").click();
    h.run();
    assert!(!h.state().running(), "nothing runs");
    assert!(h.query_by_label_contains("cancelled").is_some(), "the status says so");
    // Whatever the worker still sends of the cancelled tiling is dropped.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    h.run();
    assert!(h.state().scene.as_ref().unwrap().plan.to_json() == shown, "the plan shown stays");
    h.state_mut().params.cols = 20;
    h.state_mut().submit();
    settle(&mut h);
    assert_eq!(h.state().scene.as_ref().unwrap().cols(), 20, "the next change tiles again");
}

/// At 560 points wide the side panel takes a third at most and the canvas the rest; the Panel
/// button hides it; at 900 points the top bar's buttons are laid out in the first frame.
fn a_narrow_window_keeps_room_for_the_wall(_: &Arc<GpuContext>) {
    let mut h = sample(16);
    h.set_size(egui::vec2(560.0, 600.0));
    h.run();
    h.run();
    let canvas = h.state().canvas_rect.expect("the canvas was drawn").width();
    assert!(canvas >= 0.6 * 560.0, "the canvas is {canvas} of 560 points");
    h.get_by_label("Panel").click();
    h.run();
    h.run();
    let wide = h.state().canvas_rect.unwrap().width();
    assert!(wide >= 0.9 * 560.0, "without the panel the canvas is {wide} of 560 points");
    let window = window();
    let v = viewer_with(&window, Params { cols: 16, ..Params::default() });
    let mut h = Harness::builder()
        .with_size([900.0, 640.0])
        .renderer(WgpuTestRenderer::from_render_state(window))
        .build_ui_state(|ui, v: &mut Viewer| v.ui(ui), v);
    h.run();
    for name in ["Export", "Cut files", "Screenshot"] {
        let r = h.get_by_label(name).rect();
        assert!(r.max.x <= 900.0 && r.width() > 10.0, "{name} at {r:?}");
    }
}

/// The wheel zooms the board about the pointer, a secondary-button drag pans it without painting,
/// the cell under the pointer is named in the status line, and a click after all that paints
/// the cell under the pointer.
fn brick_mode_zooms_pans_and_describes_the_cell_under_the_pointer(_: &Arc<GpuContext>) {
    let (mut h, at) = brick_board_with_holes_tool();
    h.hover_at(at(8, 5));
    h.run();
    let hover = h.state().brick.hover.clone().expect("the pointer is over a cell");
    assert!(hover.starts_with("cell (8, 5)"), "{hover}");
    assert!(h.query_by_label(&hover).is_some(), "the status line names it");
    let zoom = h.state().brick.camera.zoom;
    for _ in 0..5 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, 60.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
            modifiers: egui::Modifiers::NONE,
        });
        h.run();
    }
    assert!(h.state().brick.camera.zoom > zoom, "the wheel zooms in");
    let center = h.state().brick.camera.center;
    let from = at(8, 5);
    let secondary = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Secondary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(secondary(from, true));
    h.run();
    for dx in [10.0, 30.0, 60.0] {
        h.event(egui::Event::PointerMoved(from + egui::vec2(dx, 0.0)));
        h.run();
    }
    h.event(secondary(from + egui::vec2(60.0, 0.0), false));
    h.run();
    assert!(h.state().brick.camera.center.x < center.x, "the secondary button pans");
    assert!(holes(&h).is_empty(), "panning paints nothing");
    let board = h.state().brick.board_rect.unwrap();
    let unit = board.width() / h.state().brick.cols as f32;
    let cell = board.min + egui::vec2(6.5 * unit, 4.5 * unit);
    h.hover_at(cell);
    button(&h, cell, true);
    button(&h, cell, false);
    h.run();
    assert_eq!(holes(&h), [(6, 4)], "a click paints the cell under the pointer");
}
