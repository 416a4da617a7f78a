//! The zoomable canvas: a camera (centre in cells, points per cell), wheel / pinch zoom about the
//! pointer and drag to pan, and one texture per view holding the visible cells (plus a margin, so
//! that panning re-renders only now and then) at screen resolution or just below it ([`Scale`]),
//! its pixels coverage-correct (`raster.rs`) and made on the viewer's device.

use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use egui::{Color32, Pos2, Rect, Response, TextureHandle, TextureOptions, Ui, Vec2, pos2};

use super::pipeline::Scene;
use super::raster::{Rasters, Region, Scale, render};
use super::views::View;
use crate::tile::{Coverage, CpuCoverage};

/// The window's own threads for its pixels. The tiling fills rayon's global pool with its
/// searches' tasks, and a frame whose rendering queued behind them waited for them: the first
/// preview's tiles at 1000^2 cells took 90-120 ms to supersample there, against about 15 ms here,
/// where the system shares the cores between the two pools.
fn window_pool() -> &'static rayon::ThreadPool {
    static POOL: OnceLock<rayon::ThreadPool> = OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(rayon::current_num_threads())
            .thread_name(|i| format!("wangfab-viewer-render-{i}"))
            .build()
            .expect("the render threads start")
    })
}

/// Largest side of a view texture, in pixels.
pub const MAX_TEXTURE: usize = 4096;
/// Largest pixels per cell rendered (a single tile filling a large screen).
pub const MAX_PX: usize = 1024;
/// Most points per cell the camera zooms to.
const MAX_ZOOM: f32 = 2048.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The cell coordinates at the centre of the canvas.
    pub center: Pos2,
    /// Points per cell.
    pub zoom: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { center: pos2(0.0, 0.0), zoom: 1.0 }
    }
}

/// The zoom levels at which cells fall on whole screen pixels: `n` physical pixels per cell, or
/// one pixel per `n` cells (`n` whole), `ppp` physical pixels per point. Only at these is every
/// texel shown exactly once: egui filters textures in gamma space, so a texture scaled by any
/// other factor darkens wherever black and white texels mix, and the tone on screen is wrong.
pub fn snap(zoom: f32, ppp: f32, down: bool) -> f32 {
    let z = (zoom * ppp).max(1.0 / 65536.0);
    let level = if z >= 1.0 - 1e-4 {
        (if down { (z + 1e-4).floor() } else { z.round() }).max(1.0)
    } else {
        let n = 1.0 / z;
        1.0 / (if down { (n - 1e-4).ceil() } else { n.round() }).max(1.0)
    };
    level / ppp
}

/// The level next to `level` (see [`snap`]) upwards or downwards.
fn next_level(level: f32, ppp: f32, up: bool) -> f32 {
    let z = level * ppp;
    let next = if z >= 1.0 - 1e-4 {
        if up {
            z.round() + 1.0
        } else if z.round() > 1.0 {
            z.round() - 1.0
        } else {
            0.5
        }
    } else {
        let n = (1.0 / z).round();
        if up { 1.0 / (n - 1.0).max(1.0) } else { 1.0 / (n + 1.0) }
    };
    next / ppp
}

impl Camera {
    /// The whole grid in `size` at the largest zoom level that fits.
    pub fn fit(cols: usize, rows: usize, size: Vec2, ppp: f32) -> Camera {
        let zoom = (size.x / cols as f32).min(size.y / rows as f32).max(1e-3);
        Camera { center: pos2(cols as f32 / 2.0, rows as f32 / 2.0), zoom: snap(zoom, ppp, true) }
    }

    pub fn to_screen(&self, rect: Rect, cell: Pos2) -> Pos2 {
        rect.center() + (cell - self.center) * self.zoom
    }

    pub fn to_cell(&self, rect: Rect, screen: Pos2) -> Pos2 {
        self.center + (screen - rect.center()) / self.zoom
    }

    /// The cells (partly) inside `rect`, within the grid; None when none is.
    pub fn visible(&self, rect: Rect, cols: usize, rows: usize) -> Option<Region> {
        let a = self.to_cell(rect, rect.min);
        let b = self.to_cell(rect, rect.max);
        let c0 = a.x.floor().max(0.0) as usize;
        let r0 = a.y.floor().max(0.0) as usize;
        let c1 = (b.x.ceil().max(0.0) as usize).min(cols);
        let r1 = (b.y.ceil().max(0.0) as usize).min(rows);
        (c1 > c0 && r1 > r0).then_some(Region { col: c0, row: r0, cols: c1 - c0, rows: r1 - r0 })
    }

    /// Zooms by `factor` keeping the cell under `anchor` in place, to the nearest zoom level
    /// ([`snap`]); a small step that rounding would undo moves one level.
    pub fn zoom_about(&mut self, rect: Rect, anchor: Pos2, factor: f32, pixels_per_point: f32) {
        let before = self.to_cell(rect, anchor);
        let current = snap(self.zoom, pixels_per_point, false);
        let mut zoom = snap((self.zoom * factor).clamp(1e-3, MAX_ZOOM), pixels_per_point, false);
        if zoom == current && factor != 1.0 {
            zoom = next_level(current, pixels_per_point, factor > 1.0);
        }
        self.zoom = zoom.clamp(1e-3, MAX_ZOOM);
        let after = self.to_cell(rect, anchor);
        self.center += before - after;
    }

    /// Wheel and pinch zoom about the pointer; a drag pans when `pan` says it is one.
    pub fn handle(&mut self, ui: &Ui, response: &Response, rect: Rect, pan: bool) -> bool {
        let before = *self;
        if pan {
            self.center -= response.drag_delta() / self.zoom;
        }
        if response.hovered() {
            let (scroll, pinch, pointer) =
                ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta(), i.pointer.hover_pos()));
            let factor = (scroll * 0.004).exp() * pinch;
            if factor != 1.0 {
                let anchor = pointer.unwrap_or(rect.center());
                self.zoom_about(rect, anchor, factor, ui.pixels_per_point());
            }
        }
        *self != before
    }
}

/// A rendered region of one view.
struct Layer {
    scene: u64,
    region: Region,
    scale: Scale,
    texture: TextureHandle,
}

/// Textures of the views of the current scene.
pub struct Canvas {
    pub camera: Camera,
    /// The grid the camera was last set for.
    pub fitted: Option<(usize, usize)>,
    /// The user zoomed or panned since the last fit; until then every new grid and every new
    /// canvas size is fitted.
    pub moved: bool,
    fit_size: Vec2,
    layers: HashMap<View, Layer>,
    rasters: Option<Rasters>,
    /// Where halftone tiles are supersampled: the window's GPU or the CPU.
    coverage: Box<dyn Coverage>,
    /// Why the last render fell back to the CPU, for the status line.
    pub fallback: Option<String>,
    /// Time of the last re-render, for the timing log.
    pub last_render: Option<Duration>,
}

impl Default for Canvas {
    fn default() -> Self {
        Canvas::new(Box::new(CpuCoverage))
    }
}

/// The scale and the region to render for `visible` at `zoom` points per cell: the visible cells
/// and a margin of half their size on each side (panning re-renders only when it leaves it),
/// aligned to whole blocks when zoomed out; within [`MAX_TEXTURE`] pixels a side by dropping the
/// margin first, then resolution.
pub fn plan_region(visible: Region, cols: usize, rows: usize, zoom: f32, ppp: f32) -> (Region, Scale) {
    let mut scale = Scale::for_zoom(zoom * ppp, MAX_PX);
    let margin = |v: Region| {
        let (mc, mr) = (v.cols.div_ceil(2), v.rows.div_ceil(2));
        let (c0, r0) = (v.col.saturating_sub(mc), v.row.saturating_sub(mr));
        Region {
            col: c0,
            row: r0,
            cols: (v.col + v.cols + mc).min(cols) - c0,
            rows: (v.row + v.rows + mr).min(rows) - r0,
        }
    };
    let mut region = margin(visible);
    if scale.pixels(region.cols.max(region.rows)) > MAX_TEXTURE {
        region = visible;
        while scale.pixels(region.cols.max(region.rows)) > MAX_TEXTURE {
            scale = if scale.px > 1 { Scale { px: scale.px - 1, bin: 1 } } else { Scale { px: 1, bin: scale.bin + 1 } };
        }
    }
    if scale.bin > 1 {
        // Blocks on a fixed lattice, so that panning does not shift what a pixel averages.
        let (c0, r0) = (region.col / scale.bin * scale.bin, region.row / scale.bin * scale.bin);
        region = Region { col: c0, row: r0, cols: region.col + region.cols - c0, rows: region.row + region.rows - r0 };
    }
    (region, scale)
}

/// The physical pixels that `r` covers whole (a partly covered pixel at its edge blends with what
/// lies under it, so a background must lie there too).
pub fn whole_pixels(r: Rect, ppp: f32) -> Rect {
    Rect::from_min_max((r.min * ppp).ceil() / ppp, (r.max * ppp).floor() / ppp)
}

/// The parts of `outer` that no rectangle of `covered` overlaps, as disjoint rectangles.
///
/// Each screen pixel is shaded once per layer drawn over it, and lavapipe shades on the CPU; so
/// backgrounds are painted only where the textures on top leave gaps.
pub fn uncovered(outer: Rect, covered: &[Rect]) -> Vec<Rect> {
    let mut left = vec![outer];
    for c in covered {
        left = left
            .into_iter()
            .flat_map(|a| {
                let i = a.intersect(*c);
                if !i.is_positive() {
                    return vec![a];
                }
                [
                    Rect::from_min_max(a.min, pos2(a.max.x, i.min.y)),
                    Rect::from_min_max(pos2(a.min.x, i.max.y), a.max),
                    Rect::from_min_max(pos2(a.min.x, i.min.y), pos2(i.min.x, i.max.y)),
                    Rect::from_min_max(pos2(i.max.x, i.min.y), pos2(a.max.x, i.max.y)),
                ]
                .into_iter()
                .filter(|r| r.is_positive())
                .collect()
            })
            .collect();
    }
    left
}

/// `fill` over the parts of `outer` that `covered` leaves (see [`uncovered`]).
pub fn fill_around(outer: Rect, covered: &[Rect], fill: Color32) -> egui::Shape {
    egui::Shape::Vec(uncovered(outer, covered).into_iter().map(|r| egui::Shape::rect_filled(r, 0.0, fill)).collect())
}

impl Canvas {
    /// A canvas whose halftone tiles are supersampled on `coverage`.
    pub fn new(coverage: Box<dyn Coverage>) -> Canvas {
        Canvas {
            camera: Camera::default(),
            fitted: None,
            moved: false,
            fit_size: Vec2::ZERO,
            layers: HashMap::new(),
            rasters: None,
            coverage,
            fallback: None,
            last_render: None,
        }
    }

    /// Where halftone tiles are supersampled.
    pub fn coverage_name(&self) -> String {
        self.coverage.name()
    }

    /// Supersamples halftone tiles on `coverage` from now on.
    pub fn set_coverage(&mut self, coverage: Box<dyn Coverage>) {
        self.coverage = coverage;
        self.clear();
        self.rasters = None;
    }

    /// Where the grid of `cols x rows` cells lies on screen when the camera maps into `rect`.
    pub fn grid_rect(&self, rect: Rect, cols: usize, rows: usize) -> Rect {
        Rect::from_min_max(
            self.camera.to_screen(rect, pos2(0.0, 0.0)),
            self.camera.to_screen(rect, pos2(cols as f32, rows as f32)),
        )
    }

    /// Forgets the rendered textures (a new scene); the rasters are kept by geometry, so the new
    /// scene supersamples only the geometries it adds.
    pub fn clear(&mut self) {
        self.layers.clear();
    }

    /// Makes sure `view`'s texture covers what `rect` shows of `scene` at the scale the zoom asks
    /// for, re-rendering if not.
    pub fn prepare(&mut self, ui: &Ui, scene: &Scene, scene_id: u64, view: View, rect: Rect) {
        let ppp = ui.pixels_per_point();
        self.camera.zoom = snap(self.camera.zoom, ppp, false);
        let Some(visible) = self.camera.visible(rect, scene.cols(), scene.rows()) else { return };
        let (region, scale) = plan_region(visible, scene.cols(), scene.rows(), self.camera.zoom, ppp);
        if let Some(l) = self.layers.get(&view)
            && l.scene == scene_id
            && l.scale == scale
            && l.region.contains(&visible)
        {
            return;
        }
        let start = Instant::now();
        if self.rasters.as_ref().is_none_or(|r| r.px() != scale.px) {
            self.rasters = Some(Rasters::new(scale.px));
        }
        let rasters = self.rasters.as_mut().expect("made above");
        let rendered = window_pool().install(|| render(scene, view, region, scale, rasters, self.coverage.as_ref()));
        let image = match rendered {
            Ok(image) => image,
            Err(e) => {
                // The device failed: say so, and supersample on the CPU from now on.
                self.fallback = Some(format!("{} failed ({e}); rendering on the CPU", self.coverage.name()));
                self.coverage = Box::new(CpuCoverage);
                window_pool()
                    .install(|| render(scene, view, region, scale, rasters, &CpuCoverage))
                    .expect("the CPU path does not fail")
            }
        };
        // Shown 1:1 at every zoom level; scaled (and filtered) only where the texture limit cut
        // the resolution.
        let texel = if scale.bin > 1 { scale.bin as f32 } else { 1.0 / scale.px as f32 } * self.camera.zoom;
        let exact = (texel * ppp - 1.0).abs() < 0.01;
        let options = if exact { TextureOptions::NEAREST } else { TextureOptions::LINEAR };
        match self.layers.get_mut(&view) {
            Some(l) => {
                l.texture.set(image, options);
                (l.scene, l.region, l.scale) = (scene_id, region, scale);
            }
            None => {
                let texture = ui.ctx().load_texture(format!("wangfab-{}", view.name()), image, options);
                self.layers.insert(view, Layer { scene: scene_id, region, scale, texture });
            }
        }
        self.last_render = Some(start.elapsed());
    }

    /// Paints `view`'s texture where its cells lie in `rect` (clipped to `clip` and to the grid:
    /// a last block of cells that the grid cuts short is drawn cut short). Returns the screen
    /// rectangle it covered, if any.
    pub fn paint(&self, ui: &Ui, view: View, rect: Rect, clip: Rect, grid: (usize, usize)) -> Option<Rect> {
        let l = self.layers.get(&view)?;
        let r = l.region;
        let size = l.texture.size();
        let (cols, rows) = (l.scale.cells(size[0]), l.scale.cells(size[1]));
        let min = self.camera.to_screen(rect, pos2(r.col as f32, r.row as f32));
        let max = self.camera.to_screen(rect, pos2((r.col + cols) as f32, (r.row + rows) as f32));
        let clip = clip.intersect(self.grid_rect(rect, grid.0, grid.1));
        let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
        ui.painter().with_clip_rect(clip).image(l.texture.id(), Rect::from_min_max(min, max), uv, Color32::WHITE);
        Some(whole_pixels(Rect::from_min_max(min, max).intersect(clip), ui.pixels_per_point()))
            .filter(|r| r.is_positive())
    }

    /// The cell under `pos`, if inside the grid.
    pub fn cell_at(&self, rect: Rect, pos: Pos2, cols: usize, rows: usize) -> Option<(usize, usize)> {
        let c = self.camera.to_cell(rect, pos);
        (c.x >= 0.0 && c.y >= 0.0 && (c.x as usize) < cols && (c.y as usize) < rows)
            .then_some((c.x as usize, c.y as usize))
    }

    /// Fits the whole wall again (and again on every new grid or size, until the user moves).
    pub fn refit(&mut self) {
        self.fitted = None;
        self.moved = false;
    }

    /// Until the user zooms or pans, fits every grid (a file opened, other columns, a preview and
    /// its full tiling) to the canvas, and again when the canvas changes size; after that, a grid
    /// of another size keeps showing the same part of the wall.
    pub fn follow_grid(&mut self, cols: usize, rows: usize, size: Vec2, ppp: f32) {
        let new_grid = self.fitted != Some((cols, rows));
        if !self.moved {
            if new_grid || self.fit_size != size {
                self.camera = Camera::fit(cols, rows, size, ppp);
                self.fit_size = size;
            }
        } else if let Some((c, _)) = self.fitted.filter(|_| new_grid) {
            let s = cols as f32 / c as f32;
            self.camera.center = pos2(self.camera.center.x * s, self.camera.center.y * s);
            self.camera.zoom /= s;
        }
        self.fitted = Some((cols, rows));
    }

    /// The zoom as a line: pixels per cell, or cells per pixel.
    pub fn zoom_readout(&self, ppp: f32) -> String {
        let z = self.camera.zoom * ppp;
        if z >= 1.0 - 1e-3 { format!("{:.0} px per cell", z) } else { format!("{:.0} cells per px", 1.0 / z) }
    }

    /// `px` physical pixels per cell: the halftone as a PNG of that resolution shows it ("100%").
    pub fn show_actual(&mut self, px: usize, ppp: f32) {
        self.camera.zoom = px as f32 / ppp;
        self.moved = true;
    }

    /// One zoom level in (`up`) or out about the centre of `rect`.
    pub fn step_zoom(&mut self, rect: Rect, up: bool, ppp: f32) {
        self.camera.zoom_about(rect, rect.center(), if up { 1.0001 } else { 0.9999 }, ppp);
        self.moved = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of `outer` lies in exactly one uncovered rectangle, or in a covered one.
    #[test]
    fn uncovered_rectangles_tile_what_is_left() {
        let mut seed = 7u64;
        let mut next = |m: f32| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32 * m
        };
        for _ in 0..200 {
            let outer = Rect::from_min_size(pos2(next(50.0), next(50.0)), egui::vec2(next(100.0), next(100.0)));
            let covered: Vec<Rect> = (0..(next(3.0) as usize + 1))
                .map(|_| Rect::from_min_size(pos2(next(150.0), next(150.0)), egui::vec2(next(80.0), next(80.0))))
                .collect();
            let left = uncovered(outer, &covered);
            for _ in 0..200 {
                let p = pos2(outer.min.x + next(outer.width()), outer.min.y + next(outer.height()));
                let strictly = |r: &Rect| p.x > r.min.x && p.x < r.max.x && p.y > r.min.y && p.y < r.max.y;
                let on_edge = |r: &Rect| r.contains(p) && !strictly(r);
                if left.iter().chain(&covered).any(on_edge) {
                    continue;
                }
                let is_covered = covered.iter().any(strictly);
                let hits = left.iter().filter(|r| strictly(r)).count();
                assert_eq!(hits, usize::from(!is_covered), "{p:?} in {outer:?}, covered {covered:?}: {left:?}");
            }
        }
    }

    /// Every level is whole pixels per cell or whole cells per pixel; fitting never overflows;
    /// a wheel step always moves, and back again.
    #[test]
    fn zoom_levels_map_cells_onto_whole_pixels() {
        for ppp in [1.0f32, 1.5, 2.0] {
            for zoom in [0.013f32, 0.3, 0.34, 0.5, 0.55, 0.99, 1.0, 1.2, 4.04, 17.6, 300.0] {
                for down in [false, true] {
                    let z = snap(zoom, ppp, down) * ppp;
                    let whole = |x: f32| (x - x.round()).abs() < 1e-3;
                    assert!(whole(z) || whole(1.0 / z), "ppp {ppp}, zoom {zoom}: {z} pixels per cell");
                    if down {
                        assert!(z <= zoom * ppp * (1.0 + 1e-4), "fit {zoom} x {ppp} overflows at {z}");
                    }
                }
            }
            let rect = Rect::from_min_size(pos2(0.0, 0.0), Vec2::splat(500.0));
            let mut camera = Camera { center: pos2(10.0, 10.0), zoom: 1.0 / ppp };
            for factor in [1.01f32, 1.01, 1.01, 0.99, 0.99, 0.99, 0.99] {
                let before = camera.zoom;
                camera.zoom_about(rect, rect.center(), factor, ppp);
                assert!((camera.zoom > before) == (factor > 1.0), "{before} x {factor} -> {}", camera.zoom);
            }
        }
    }
}
