//! Pixels of a rectangle of cells for each view, with the tone a viewer owes a halftone: every
//! pixel shows the mean of what it covers, in linear light, as the eye (and the error metric)
//! averages. A halftone pixel is the black fraction of the tile area under it: counted on
//! supersamples by a [`Coverage`] (the `rasterize.wgsl` kernel on the viewer's device, or its CPU
//! twin) when a cell spans a few pixels, the tile's exact density at one pixel per cell, and the
//! mean density of a block of cells when the view is zoomed out further ([`Scale`]). The maps
//! (target, placement, error) are averaged the same way, so the side-by-side views agree in tone.

use std::collections::HashMap;

use egui::ecolor::{gamma_u8_from_linear_f32, linear_f32_from_gamma_u8};
use egui::{Color32, ColorImage};
use rayon::prelude::*;

use super::pipeline::Scene;
use super::views::View;
use crate::Error;
use crate::export::{heat, size_colour};
use crate::tile::{Coverage, MAX_SUBCELLS, Outline, TileGeometry, rotate_square, sub_cell_counts};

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

/// How cells map onto texture pixels: `px x px` pixels per cell (`bin` 1), or one pixel per
/// `bin x bin` cells (`px` 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scale {
    pub px: usize,
    pub bin: usize,
}

impl Scale {
    /// The scale for `z` screen pixels per cell: never more texture pixels than screen pixels, so
    /// the texture is only magnified on screen and no texel is skipped (a skipped texel is the
    /// aliasing that turned a grey sky white).
    pub fn for_zoom(z: f32, max_px: usize) -> Scale {
        // Within rounding of a whole level (the camera's zoom levels), that level.
        if z >= 1.0 - 1e-3 {
            Scale { px: ((z + 1e-3).floor() as usize).clamp(1, max_px), bin: 1 }
        } else {
            Scale { px: 1, bin: ((1.0 / z.max(1e-6) - 1e-3).ceil() as usize).max(1) }
        }
    }

    /// Texture pixels along `cells` cells.
    pub fn pixels(&self, cells: usize) -> usize {
        if self.bin > 1 { cells.div_ceil(self.bin) } else { cells * self.px }
    }

    /// Cells along `pixels` texture pixels (a partly filled last block counts whole).
    pub fn cells(&self, pixels: usize) -> usize {
        if self.bin > 1 { pixels * self.bin } else { pixels / self.px }
    }
}

/// Supersamples per pixel side of a halftone tile at `px` pixels per cell: about 64 per tile
/// side, and at least 2 per pixel.
fn supersamples(px: usize) -> usize {
    (64 / px).max(2)
}

/// Halftone pixels of the geometries at one `px` (2 or more): per geometry its four rotations,
/// row-major. Kept by geometry, not by a scene's numbering of its geometries, so that a new scene
/// (a psi change) supersamples only the geometries no scene before it showed.
pub struct Rasters {
    px: usize,
    /// The pixels made, per geometry its four rotations.
    made: Vec<[Vec<Color32>; 4]>,
    /// Where each geometry's pixels are in `made`.
    by_geometry: HashMap<GeometryKey, usize>,
    /// The geometries of the scene last prepared, and where their pixels are in `made`.
    scene: Vec<TileGeometry>,
    slots: Vec<Option<usize>>,
}

/// A geometry's exact value as a hashable key (the bits of its parameters).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct GeometryKey([u64; 7]);

impl GeometryKey {
    fn of(g: &TileGeometry) -> Self {
        let [n, e, s, w] = g.widths.map(f64::to_bits);
        let rule = g.shape.rule as u64;
        GeometryKey([n, e, s, w, rule, g.shape.exponent.to_bits(), g.shape.hole_radius.to_bits()])
    }
}

/// Pixels kept at most, in bytes, before the rasters start again (many tile sets in a session).
const MAX_RASTER_BYTES: usize = 64 << 20;

impl Rasters {
    pub fn new(px: usize) -> Self {
        Rasters { px, made: Vec::new(), by_geometry: HashMap::new(), scene: Vec::new(), slots: Vec::new() }
    }

    pub fn px(&self) -> usize {
        self.px
    }

    /// Black supersamples per pixel of each outline: on `coverage` up to its sub-cell limit,
    /// point-sampled on the CPU beyond it.
    fn counts(&self, outlines: &[Outline], coverage: &dyn Coverage) -> Result<Vec<Vec<u32>>, Error> {
        let (px, f) = (self.px, supersamples(self.px));
        if px <= MAX_SUBCELLS {
            let all = coverage.coverage(outlines, px * f, px)?;
            return Ok(all.chunks_exact(px * px).map(<[u32]>::to_vec).collect());
        }
        Ok(outlines.par_iter().map(|o| sub_cell_counts(o, px * f, px)).collect())
    }

    /// Makes the pixels of the geometries of `region` not yet made.
    fn prepare(&mut self, scene: &Scene, region: Region, coverage: &dyn Coverage) -> Result<(), Error> {
        let geometries = &scene.tiles.geometries;
        let bytes = (self.made.len() + geometries.len()) * 4 * self.px * self.px * size_of::<Color32>();
        if bytes > MAX_RASTER_BYTES {
            *self = Rasters::new(self.px);
        }
        if self.scene != *geometries {
            self.scene = geometries.clone();
            self.slots = geometries.iter().map(|g| self.by_geometry.get(&GeometryKey::of(g)).copied()).collect();
        }
        let mut missing: Vec<u32> = Vec::new();
        let cols = scene.cols();
        for r in region.row..region.row + region.rows {
            for &(g, _) in &scene.tiles.cells[r * cols + region.col..][..region.cols] {
                if self.slots[g as usize].is_none() && !missing.contains(&g) {
                    missing.push(g);
                }
            }
        }
        let outlines: Vec<Outline> = missing.par_iter().map(|&g| geometries[g as usize].outline()).collect();
        let counts = self.counts(&outlines, coverage)?;
        let (px, f) = (self.px, supersamples(self.px));
        let per_pixel = (f * f) as f32;
        for (g, counts) in missing.into_iter().zip(counts) {
            let pix = |rot: u8| {
                rotate_square(&counts, px, rot).iter().map(|&n| white(n as f32 / per_pixel)).collect::<Vec<_>>()
            };
            self.slots[g as usize] = Some(self.made.len());
            self.by_geometry.insert(GeometryKey::of(&geometries[g as usize]), self.made.len());
            self.made.push([pix(0), pix(1), pix(2), pix(3)]);
        }
        Ok(())
    }

    /// The pixels of the prepared scene's geometry `g` turned `rot` quarter turns.
    fn tile(&self, g: u32, rot: u8) -> &[Color32] {
        let slot = self.slots[g as usize].expect("the region's geometries are prepared");
        &self.made[slot][rot as usize % 4]
    }
}

/// Linear light of an sRGB colour.
fn linear(c: [u8; 3]) -> [f32; 3] {
    c.map(linear_f32_from_gamma_u8)
}

/// The sRGB colour of linear light `c`.
fn encode(c: [f32; 3]) -> Color32 {
    let [r, g, b] = c.map(gamma_u8_from_linear_f32);
    Color32::from_rgb(r, g, b)
}

/// The grey of a black fraction `d`: `1 - d` of the light in linear terms, as paper with `d` of
/// its area black reflects.
pub fn white(d: f32) -> Color32 {
    encode([1.0 - d.clamp(0.0, 1.0); 3])
}

/// A cell's colour in `view`, in linear light (the halftone's is its tile's black fraction).
fn cell_light(scene: &Scene, view: View, cell: usize) -> [f32; 3] {
    let target = scene.plan.target.density[cell];
    match view {
        View::Halftone => [1.0 - scene.densities[cell] as f32; 3],
        View::Target => [1.0 - target as f32; 3],
        View::Placement => linear(size_colour(scene.size[cell] as usize)),
        View::Error => linear(heat((target - scene.densities[cell]).abs())),
    }
}

/// The pixels of `region` in `view` at `scale`; halftone tiles of two or more pixels come from
/// `rasters` (at `scale.px`), made on `coverage`.
pub fn render(
    scene: &Scene,
    view: View,
    region: Region,
    scale: Scale,
    rasters: &mut Rasters,
    coverage: &dyn Coverage,
) -> Result<ColorImage, Error> {
    if scale.bin > 1 {
        return Ok(render_binned(scene, view, region, scale.bin));
    }
    let px = scale.px;
    let (w, h) = (region.cols * px, region.rows * px);
    let mut pixels = vec![Color32::WHITE; w * h];
    let cols = scene.cols();
    let tiles = view == View::Halftone && px > 1;
    if tiles {
        rasters.prepare(scene, region, coverage)?;
    }
    let rasters = &*rasters;
    pixels.par_chunks_mut(w * px).enumerate().for_each(|(i, strip)| {
        let r = region.row + i;
        for j in 0..region.cols {
            let c = region.col + j;
            let cell = r * cols + c;
            let x0 = j * px;
            if tiles {
                let (g, rot) = scene.tiles.cells[cell];
                let tile = rasters.tile(g, rot);
                for y in 0..px {
                    strip[y * w + x0..][..px].copy_from_slice(&tile[y * px..][..px]);
                }
                continue;
            }
            let fill = encode(cell_light(scene, view, cell));
            for y in 0..px {
                strip[y * w + x0..][..px].fill(fill);
            }
            if view == View::Placement && px >= 3 {
                outline(scene, r, c, px, &mut strip[x0..], w, fill);
            }
        }
    });
    Ok(ColorImage::new([w, h], pixels))
}

/// One pixel per `bin x bin` cells of `region`: the mean light of the cells it covers.
fn render_binned(scene: &Scene, view: View, region: Region, bin: usize) -> ColorImage {
    let (w, h) = (region.cols.div_ceil(bin), region.rows.div_ceil(bin));
    let cols = scene.cols();
    let mut pixels = vec![Color32::WHITE; w * h];
    pixels.par_chunks_mut(w).enumerate().for_each(|(y, line)| {
        let rows = region.row + y * bin..(region.row + (y + 1) * bin).min(region.row + region.rows);
        for (x, p) in line.iter_mut().enumerate() {
            let cs = region.col + x * bin..(region.col + (x + 1) * bin).min(region.col + region.cols);
            let mut sum = [0.0f32; 3];
            for r in rows.clone() {
                for c in cs.clone() {
                    let l = cell_light(scene, view, r * cols + c);
                    (0..3).for_each(|i| sum[i] += l[i]);
                }
            }
            let n = (rows.len() * cs.len()) as f32;
            *p = encode(sum.map(|s| s / n));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_texture_is_never_finer_than_the_screen() {
        for z in [0.01f32, 0.3, 0.5, 0.51, 0.99, 1.0, 1.5, 2.0, 7.9, 300.0] {
            let s = Scale::for_zoom(z, 1024);
            // Screen pixels per texture pixel.
            let texel = if s.bin > 1 { s.bin as f32 * z } else { z / s.px as f32 };
            assert!((1.0 - 1e-6..2.0).contains(&texel), "z = {z}: {s:?}, {texel} screen pixels per texel");
        }
    }

    /// Rasters kept across scenes draw each scene as fresh ones do: a tile's pixels are found by
    /// its geometry, not by the number the scene gave it.
    #[test]
    fn rasters_kept_across_scenes_draw_what_fresh_ones_draw() {
        use crate::density::{DensityMap, Mapping, RangeMode};
        use crate::tile::CpuCoverage;
        use crate::viewer::params::Params;
        use crate::viewer::pipeline::{Input, Tiler};
        let (cols, rows) = (24, 20);
        let density = (0..cols * rows).map(|i| (i % cols) as f32 / cols as f32 * 0.8 + 0.1).collect();
        let mapping = Mapping { mode: RangeMode::Linear, range: (0.1, 0.9) };
        let input = Input::Map(DensityMap::new(cols, rows, density), mapping);
        let mut tiler = Tiler::default();
        let mut scene = |psi: f64| tiler.tile(&input, &Params { cols, psi, ..Params::default() }, cols).unwrap().0;
        let (fine, coarse) = (scene(0.0), scene(0.3));
        assert_ne!(fine.tiles.geometries, coarse.tiles.geometries, "the scenes number their geometries apart");
        let region = Region { col: 0, row: 0, cols, rows };
        let scale = Scale { px: 4, bin: 1 };
        let mut kept = Rasters::new(4);
        for s in [&fine, &coarse, &fine] {
            let image = render(s, View::Halftone, region, scale, &mut kept, &CpuCoverage).unwrap();
            let fresh = render(s, View::Halftone, region, scale, &mut Rasters::new(4), &CpuCoverage).unwrap();
            assert!(image.pixels == fresh.pixels);
        }
    }

    #[test]
    fn grey_is_linear_light() {
        assert_eq!(white(0.0), Color32::WHITE);
        assert_eq!(white(1.0), Color32::BLACK);
        // Half the area black reflects half the light: sRGB 188, not 128.
        assert_eq!(white(0.5).r(), 188);
    }
}
