//! Diagnostic maps: `placement.png` (one colour per tile size, piece outlines) and `error.png`
//! (per-cell |target - density| as a heat map), a few pixels per cell. The colour scales are the
//! viewer's too.

use std::io::Cursor;
use std::path::Path;

use image::{ImageFormat, Rgb, RgbImage};

use super::Staged;
use crate::Error;
use crate::plan::{Plan, cell_densities};

/// Pixels per cell of the maps: up to 8, fewer for large grids (at most 4096 pixels a side).
fn scale(plan: &Plan) -> u32 {
    (4096 / plan.grid.cols.max(plan.grid.rows)).clamp(1, 8) as u32
}

/// Heat map range: errors at or above this are drawn in the hottest colour.
pub const ERROR_SCALE: f64 = 0.25;

/// The paper's placement colours (sRGB): orange for 4x4 pieces, green for 2x2, blue for
/// elementary ones.
pub fn size_colour(size: usize) -> [u8; 3] {
    match size {
        1 => [66, 118, 214],
        2 => [76, 175, 80],
        4 => [245, 145, 32],
        _ => [150, 90, 180],
    }
}

/// The heat scale (sRGB): black (no error) through red to yellow-white (error >= [`ERROR_SCALE`]).
pub fn heat(e: f64) -> [u8; 3] {
    let t = (e / ERROR_SCALE).clamp(0.0, 1.0);
    let ch = |a: f64| (a.clamp(0.0, 1.0) * 255.0).round() as u8;
    [ch(3.0 * t), ch(3.0 * t - 1.0), ch(3.0 * t - 2.0)]
}

fn save(img: &RgbImage, dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), ImageFormat::Png)
        .map_err(|e| Error::Output { path: dest.to_path_buf(), why: e.to_string() })?;
    staged.write(dest, &bytes)
}

/// Each piece filled with its size's colour, outlined one pixel darker.
pub fn write_placement_map(plan: &Plan, dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    let s = scale(plan);
    let mut img = RgbImage::new(plan.grid.cols as u32 * s, plan.grid.rows as u32 * s);
    let index = plan.type_index();
    for p in &plan.placements {
        let k = plan.tile_types[index[p.type_id.as_str()]].size as u32;
        let base = Rgb(size_colour(k as usize));
        let edge = Rgb(base.0.map(|v| v / 2));
        let (x0, y0, side) = (p.col as u32 * s, p.row as u32 * s, k * s);
        for y in 0..side {
            for x in 0..side {
                let border = s > 1 && (x == 0 || y == 0 || x + 1 == side || y + 1 == side);
                img.put_pixel(x0 + x, y0 + y, if border { edge } else { base });
            }
        }
    }
    save(&img, dest, staged)
}

pub fn write_error_map(plan: &Plan, dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    let s = scale(plan);
    let cols = plan.grid.cols;
    let d = cell_densities(plan);
    let img = RgbImage::from_fn(cols as u32 * s, plan.grid.rows as u32 * s, |x, y| {
        let cell = (y / s) as usize * cols + (x / s) as usize;
        Rgb(heat((plan.target.density[cell] - d[cell]).abs()))
    });
    save(&img, dest, staged)
}
