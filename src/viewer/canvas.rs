//! The zoomable canvas: a camera (centre in cells, points per cell), wheel / pinch zoom about the
//! pointer and drag to pan, and one texture per view holding the visible cells (plus a margin, so
//! that panning re-renders only now and then) at screen resolution.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use egui::{Color32, Pos2, Rect, Response, TextureHandle, TextureOptions, Ui, Vec2, pos2};

use super::pipeline::Scene;
use super::raster::{Rasters, Region, render};
use super::views::View;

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

impl Camera {
    /// The whole grid in `size`.
    pub fn fit(cols: usize, rows: usize, size: Vec2) -> Camera {
        let zoom = (size.x / cols as f32).min(size.y / rows as f32).max(1e-3);
        Camera { center: pos2(cols as f32 / 2.0, rows as f32 / 2.0), zoom }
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

    /// Zooms by `factor` keeping the cell under `anchor` in place; at one or more physical pixels
    /// per cell the zoom is snapped to whole pixels, so that cells map onto the pixel grid.
    pub fn zoom_about(&mut self, rect: Rect, anchor: Pos2, factor: f32, pixels_per_point: f32) {
        let before = self.to_cell(rect, anchor);
        let mut zoom = (self.zoom * factor).clamp(1e-3, MAX_ZOOM);
        if zoom * pixels_per_point >= 1.0 {
            let snapped = (zoom * pixels_per_point).round() / pixels_per_point;
            // Keep a small step moving: one pixel further when rounding undoes it.
            let step = if factor > 1.0 { 1.0 } else { -1.0 };
            zoom = if snapped == self.zoom && factor != 1.0 {
                (self.zoom * pixels_per_point + step).max(1.0) / pixels_per_point
            } else {
                snapped
            };
        }
        self.zoom = zoom.max(1e-3);
        let after = self.to_cell(rect, anchor);
        self.center += before - after;
    }

    /// Wheel and pinch zoom, drag to pan.
    pub fn handle(&mut self, ui: &Ui, response: &Response, rect: Rect) -> bool {
        let before = *self;
        if response.dragged() {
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
    px: usize,
    texture: TextureHandle,
}

/// Textures of the views of the current scene.
#[derive(Default)]
pub struct Canvas {
    pub camera: Camera,
    /// Whether the camera was set for the current grid (fit on the first scene).
    pub fitted: Option<(usize, usize)>,
    layers: HashMap<View, Layer>,
    rasters: Option<Rasters>,
    /// Time of the last re-render, for the timing log.
    pub last_render: Option<Duration>,
}

/// Pixels per cell and the region to render for `visible` at `zoom` points per cell.
pub fn plan_region(visible: Region, cols: usize, rows: usize, zoom: f32, ppp: f32) -> (Region, usize) {
    let mut px = ((zoom * ppp).ceil() as usize).clamp(1, MAX_PX);
    // A margin of half the visible size on each side: panning re-renders only when it leaves it.
    let (mc, mr) = (visible.cols.div_ceil(2), visible.rows.div_ceil(2));
    let c0 = visible.col.saturating_sub(mc);
    let r0 = visible.row.saturating_sub(mr);
    let mut region = Region {
        col: c0,
        row: r0,
        cols: (visible.col + visible.cols + mc).min(cols) - c0,
        rows: (visible.row + visible.rows + mr).min(rows) - r0,
    };
    let side = region.cols.max(region.rows);
    if side * px > MAX_TEXTURE {
        // Drop the margin first, then the resolution.
        region = visible;
        px = px.min((MAX_TEXTURE / visible.cols.max(visible.rows)).max(1));
        if region.cols > MAX_TEXTURE {
            region.cols = MAX_TEXTURE;
        }
        if region.rows > MAX_TEXTURE {
            region.rows = MAX_TEXTURE;
        }
    }
    (region, px)
}

impl Canvas {
    /// Forgets the rendered textures and rasters (a new scene numbers its geometries anew).
    pub fn clear(&mut self) {
        self.layers.clear();
        self.rasters = None;
    }

    /// Makes sure `view`'s texture covers what `rect` shows of `scene`, re-rendering if needed.
    pub fn prepare(&mut self, ui: &Ui, scene: &Scene, scene_id: u64, view: View, rect: Rect) {
        let Some(visible) = self.camera.visible(rect, scene.cols(), scene.rows()) else { return };
        let ppp = ui.pixels_per_point();
        let want_px = ((self.camera.zoom * ppp).ceil() as usize).clamp(1, MAX_PX);
        if let Some(l) = self.layers.get(&view) {
            let px_ok = l.px == want_px || (l.px < want_px && l.region.cols.max(l.region.rows) * want_px > MAX_TEXTURE);
            if l.scene == scene_id && px_ok && l.region.contains(&visible) {
                return;
            }
        }
        let (region, px) = plan_region(visible, scene.cols(), scene.rows(), self.camera.zoom, ppp);
        let start = Instant::now();
        if self.rasters.as_ref().is_none_or(|r| r.px() != px) {
            self.rasters = Some(Rasters::new(px));
        }
        let image = render(scene, view, region, self.rasters.as_mut().expect("made above"));
        let options =
            if (px as f32) > self.camera.zoom * ppp * 1.01 { TextureOptions::LINEAR } else { TextureOptions::NEAREST };
        match self.layers.get_mut(&view) {
            Some(l) => {
                l.texture.set(image, options);
                (l.scene, l.region, l.px) = (scene_id, region, px);
            }
            None => {
                let texture = ui.ctx().load_texture(format!("wangfab-{}", view.name()), image, options);
                self.layers.insert(view, Layer { scene: scene_id, region, px, texture });
            }
        }
        self.last_render = Some(start.elapsed());
    }

    /// Paints `view`'s texture where its cells lie in `rect` (clipped to `clip`).
    pub fn paint(&self, ui: &Ui, view: View, rect: Rect, clip: Rect) {
        let Some(l) = self.layers.get(&view) else { return };
        let r = l.region;
        let min = self.camera.to_screen(rect, pos2(r.col as f32, r.row as f32));
        let max = self.camera.to_screen(rect, pos2((r.col + r.cols) as f32, (r.row + r.rows) as f32));
        let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
        ui.painter().with_clip_rect(clip).image(l.texture.id(), Rect::from_min_max(min, max), uv, Color32::WHITE);
    }

    /// The cell under `pos`, if inside the grid.
    pub fn cell_at(&self, rect: Rect, pos: Pos2, cols: usize, rows: usize) -> Option<(usize, usize)> {
        let c = self.camera.to_cell(rect, pos);
        (c.x >= 0.0 && c.y >= 0.0 && (c.x as usize) < cols && (c.y as usize) < rows)
            .then_some((c.x as usize, c.y as usize))
    }

    /// Fits the camera to the first grid; on a grid of another size (other columns, a preview)
    /// keeps showing the same part of the wall.
    pub fn follow_grid(&mut self, cols: usize, rows: usize, size: Vec2) {
        match self.fitted {
            Some((c, r)) if (c, r) == (cols, rows) => return,
            Some((c, _)) => {
                let s = cols as f32 / c as f32;
                self.camera.center = pos2(self.camera.center.x * s, self.camera.center.y * s);
                self.camera.zoom /= s;
            }
            None => self.camera = Camera::fit(cols, rows, size),
        }
        self.fitted = Some((cols, rows));
    }
}
