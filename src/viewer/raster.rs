//! Pixels of a rectangle of cells at `px` pixels per cell, for each view: the halftone from
//! per-geometry rasters (made once per zoom level, for the geometries a region shows), and the
//! per-cell maps (target, placement, error) with piece outlines. Only the visible cells are drawn,
//! at screen resolution, so the picture stays crisp at every zoom.

use std::collections::HashMap;

use egui::{Color32, ColorImage};
use rayon::prelude::*;

use super::pipeline::Scene;
use super::views::View;
use crate::tile::rasterize;

/// A rectangle of cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub col: usize,
    pub row: usize,
    pub cols: usize,
    pub rows: usize,
}

impl Region {
    pub fn contains(&self, other: &Region) -> bool {
        other.col >= self.col
            && other.row >= self.row
            && other.col + other.cols <= self.col + self.cols
            && other.row + other.rows <= self.row + self.rows
    }
}

/// Halftone pixels of the geometries at one `px`: per geometry its four rotations, row-major.
pub struct Rasters {
    px: usize,
    tiles: HashMap<u32, [Vec<Color32>; 4]>,
}

impl Rasters {
    pub fn new(px: usize) -> Self {
        Rasters { px, tiles: HashMap::new() }
    }

    pub fn px(&self) -> usize {
        self.px
    }

    /// Rasterises the geometries of `region` not yet made.
    fn prepare(&mut self, scene: &Scene, region: Region) {
        let mut missing: Vec<u32> = Vec::new();
        let cols = scene.cols();
        for r in region.row..region.row + region.rows {
            for &(g, _) in &scene.tiles.cells[r * cols + region.col..][..region.cols] {
                if !self.tiles.contains_key(&g) && !missing.contains(&g) {
                    missing.push(g);
                }
            }
        }
        let px = self.px;
        let made: Vec<(u32, [Vec<Color32>; 4])> = missing
            .into_par_iter()
            .map(|g| {
                let r = rasterize(&scene.tiles.geometries[g as usize].outline(), px);
                let pix = |rot: u8| {
                    r.rotated(rot).black.iter().map(|&b| if b { Color32::BLACK } else { Color32::WHITE }).collect()
                };
                (g, [pix(0), pix(1), pix(2), pix(3)])
            })
            .collect();
        self.tiles.extend(made);
    }
}

/// The placement map's colours: orange for 4x4 pieces, green 2x2, blue 1x1 (as `placement.png`).
pub fn size_colour(size: u8) -> Color32 {
    match size {
        1 => Color32::from_rgb(66, 118, 214),
        2 => Color32::from_rgb(76, 175, 80),
        4 => Color32::from_rgb(245, 145, 32),
        _ => Color32::from_rgb(150, 90, 180),
    }
}

/// Errors at or above this are drawn in the hottest colour (as `error.png`).
pub const ERROR_SCALE: f64 = 0.25;

/// Black (no error) through red to yellow-white (error >= 0.25).
pub fn heat(e: f64) -> Color32 {
    let t = (e / ERROR_SCALE).clamp(0.0, 1.0);
    let ch = |a: f64| (a.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgb(ch(3.0 * t), ch(3.0 * t - 1.0), ch(3.0 * t - 2.0))
}

/// A density as grey: 0 white, 1 black.
pub fn grey(d: f64) -> Color32 {
    let v = ((1.0 - d).clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_gray(v)
}

/// The pixels of `region` in `view`, `rasters.px()` pixels per cell.
pub fn render(scene: &Scene, view: View, region: Region, rasters: &mut Rasters) -> ColorImage {
    let px = rasters.px;
    let (w, h) = (region.cols * px, region.rows * px);
    let mut pixels = vec![Color32::WHITE; w * h];
    let cols = scene.cols();
    if view == View::Halftone {
        rasters.prepare(scene, region);
    }
    let rasters = &*rasters;
    pixels.par_chunks_mut(w * px).enumerate().for_each(|(i, strip)| {
        let r = region.row + i;
        for j in 0..region.cols {
            let c = region.col + j;
            let cell = r * cols + c;
            let x0 = j * px;
            match view {
                View::Halftone => {
                    let (g, rot) = scene.tiles.cells[cell];
                    let tile = &rasters.tiles[&g][rot as usize % 4];
                    for y in 0..px {
                        strip[y * w + x0..][..px].copy_from_slice(&tile[y * px..][..px]);
                    }
                }
                View::Target | View::Placement | View::Error => {
                    let fill = match view {
                        View::Target => grey(scene.plan.target.density[cell]),
                        View::Placement => size_colour(scene.size[cell]),
                        _ => heat((scene.plan.target.density[cell] - scene.densities[cell]).abs()),
                    };
                    for y in 0..px {
                        strip[y * w + x0..][..px].fill(fill);
                    }
                    if view == View::Placement && px >= 3 {
                        outline(scene, r, c, px, &mut strip[x0..], w, fill);
                    }
                }
            }
        }
    });
    ColorImage::new([w, h], pixels)
}

/// Darkens the pixels of cell (r, c) that lie on the border of its piece.
fn outline(scene: &Scene, r: usize, c: usize, px: usize, at: &mut [Color32], stride: usize, fill: Color32) {
    let cols = scene.cols();
    let me = scene.owner[r * cols + c];
    let other = |rr: isize, cc: isize| {
        rr < 0
            || cc < 0
            || rr as usize >= scene.rows()
            || cc as usize >= cols
            || scene.owner[rr as usize * cols + cc as usize] != me
    };
    let (ri, ci) = (r as isize, c as isize);
    let edge = Color32::from_rgb(fill.r() / 2, fill.g() / 2, fill.b() / 2);
    let (n, s, w, e) = (other(ri - 1, ci), other(ri + 1, ci), other(ri, ci - 1), other(ri, ci + 1));
    for y in 0..px {
        for x in 0..px {
            if (n && y == 0) || (s && y == px - 1) || (w && x == 0) || (e && x == px - 1) {
                at[y * stride + x] = edge;
            }
        }
    }
}
