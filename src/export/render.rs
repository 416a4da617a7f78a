//! The halftone: black structures on white, every cell drawn from the same polygons its density
//! was computed from, streamed row of cells by row of cells into a 1-bit PNG so that memory stays
//! bounded by one strip whatever the wall's size.

use std::io::Write;
use std::path::Path;

use super::Staged;
use super::staged::io_error;
use crate::Error;
use crate::Invalid;
use crate::plan::Plan;
use crate::tile::{Raster, TileGeometry, rasterize};

/// What each cell of a plan shows: an elementary geometry and its rotation.
pub struct CellTiles {
    pub cols: usize,
    pub rows: usize,
    /// Distinct elementary geometries of the plan.
    pub geometries: Vec<TileGeometry>,
    /// Per cell, row-major: (index into `geometries`, clockwise quarter turns).
    pub cells: Vec<(u32, u8)>,
}

/// Resolves every cell of a (validated) plan to its elementary tile geometry: an elementary
/// placement shows its type turned by its rotation; a combined one shows each part, whose
/// geometry follows from its edges as laid, turned with the whole tile.
pub fn render_cells(plan: &Plan) -> Result<CellTiles, Invalid> {
    let (cols, rows) = (plan.grid.cols, plan.grid.rows);
    let width = |id: &str, c: u8| {
        plan.edge_widths.get(c as usize).copied().ok_or_else(|| format!("tile type {id}: colour {c} has no width"))
    };
    let mut geometries = Vec::new();
    // Per type: the index of its first geometry (its parts follow in row-major order).
    let mut first = Vec::with_capacity(plan.tile_types.len());
    for t in &plan.tile_types {
        first.push(geometries.len() as u32);
        match (&t.parts, t.shape) {
            (Some(parts), _) => {
                for p in parts {
                    let w = [
                        width(&t.id, p.edges[0])?,
                        width(&t.id, p.edges[1])?,
                        width(&t.id, p.edges[2])?,
                        width(&t.id, p.edges[3])?,
                    ];
                    geometries.push(TileGeometry::new(w, p.shape));
                }
            }
            (None, Some(shape)) => {
                let e = &t.edges;
                let w = [
                    width(&t.id, e.north[0])?,
                    width(&t.id, e.east[0])?,
                    width(&t.id, e.south[0])?,
                    width(&t.id, e.west[0])?,
                ];
                geometries.push(TileGeometry::new(w, shape));
            }
            (None, None) => return Err(format!("tile type {} has neither a shape nor parts to render", t.id).into()),
        }
    }
    let index = plan.type_index();
    let mut cells = vec![(u32::MAX, 0u8); cols * rows];
    for p in &plan.placements {
        let t = index[p.type_id.as_str()];
        let k = plan.tile_types[t].size;
        let r = p.rotation % 4;
        for a in 0..k {
            for b in 0..k {
                // Canonical cell (a, b) lands, after r clockwise turns, at (b, k-1-a) per turn.
                let (mut i, mut j) = (a, b);
                for _ in 0..r {
                    (i, j) = (j, k - 1 - i);
                }
                cells[(p.row + i) * cols + p.col + j] = (first[t] + (a * k + b) as u32, r);
            }
        }
    }
    Ok(CellTiles { cols, rows, geometries, cells })
}

/// Pixels per cell of a halftone drawn without a size asked for: 32, fewer when the wall would be
/// more than [`AUTO_MAX_SIDE`] pixels a side.
pub const DEFAULT_PX: usize = 32;
pub const AUTO_MAX_SIDE: usize = 16384;

/// The halftone's pixels per cell for a `cols x rows` wall when none is asked for.
pub fn default_px(cols: usize, rows: usize) -> usize {
    (AUTO_MAX_SIDE / cols.max(rows).max(1)).clamp(1, DEFAULT_PX)
}

/// Bytes of one packed 1-bit line of the halftone (black = 0, white = 1, most significant bit
/// first, as PNG stores it).
pub fn line_bytes(tiles: &CellTiles, px: usize) -> usize {
    (tiles.cols * px).div_ceil(8)
}

/// The CPU renderer: every geometry rasterised once in its four rotations, then blitted per cell.
pub struct CpuHalftone {
    px: usize,
    rasters: Vec<[Raster; 4]>,
}

impl CpuHalftone {
    pub fn new(tiles: &CellTiles, px: usize) -> Self {
        let rasters = tiles
            .geometries
            .iter()
            .map(|g| {
                let r = rasterize(&g.outline(), px);
                [r.clone(), r.rotated(1), r.rotated(2), r.rotated(3)]
            })
            .collect();
        CpuHalftone { px, rasters }
    }

    /// Writes the `px` packed lines of cell row `r` into `out` (`px * line_bytes` bytes).
    pub fn strip(&self, tiles: &CellTiles, r: usize, out: &mut [u8]) {
        let px = self.px;
        let stride = line_bytes(tiles, px);
        out.iter_mut().for_each(|b| *b = 0xff);
        let row_cells = &tiles.cells[r * tiles.cols..(r + 1) * tiles.cols];
        for (c, &(t, rot)) in row_cells.iter().enumerate() {
            let raster = &self.rasters[t as usize][rot as usize].black;
            for y in 0..px {
                let line = &mut out[y * stride..][..stride];
                for (x, _) in raster[y * px..(y + 1) * px].iter().enumerate().filter(|(_, b)| **b) {
                    let at = c * px + x;
                    line[at / 8] &= !(0x80 >> (at % 8));
                }
            }
        }
    }
}

/// Something that fills the packed lines of cell row `r` (`px * line_bytes` bytes), as
/// [`write_halftone_with`] asks for them.
pub trait StripSource {
    /// One line naming the device.
    fn name(&self) -> String;
    fn strip(&mut self, r: usize, out: &mut [u8]) -> Result<(), Error>;
}

/// The CPU renderer as a [`StripSource`]; the GPU one is `gpu::GpuHalftone` (`shaders/render.wgsl`).
pub struct CpuStrips<'a> {
    tiles: &'a CellTiles,
    cpu: CpuHalftone,
}

impl<'a> CpuStrips<'a> {
    pub fn new(tiles: &'a CellTiles, px: usize) -> Self {
        CpuStrips { tiles, cpu: CpuHalftone::new(tiles, px) }
    }
}

impl StripSource for CpuStrips<'_> {
    fn name(&self) -> String {
        "CPU".into()
    }

    fn strip(&mut self, r: usize, out: &mut [u8]) -> Result<(), Error> {
        self.cpu.strip(self.tiles, r, out);
        Ok(())
    }
}

/// Writes the halftone of `tiles` at `px` pixels per cell as a 1-bit grayscale PNG, asking
/// `strip(r, out)` for the packed lines of each cell row in turn, so that memory stays bounded by
/// one strip.
pub fn write_halftone_with(
    tiles: &CellTiles,
    px: usize,
    dest: &Path,
    staged: &mut Staged,
    mut strip: impl FnMut(usize, &mut [u8]) -> Result<(), Error>,
) -> Result<(), Error> {
    let (w, h) = (tiles.cols * px, tiles.rows * px);
    if w > u32::MAX as usize || h > u32::MAX as usize {
        return Err(Error::Param(format!("halftone of {w} x {h} pixels is too large; use fewer pixels per cell")));
    }
    let out = staged.create(dest)?;
    let mut enc = png::Encoder::new(out, w as u32, h as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::One);
    let err = |e: png::EncodingError| Error::Output { path: dest.to_path_buf(), why: e.to_string() };
    let mut writer = enc.write_header().map_err(err)?;
    let mut stream = writer.stream_writer().map_err(err)?;
    let mut lines = vec![0u8; px * line_bytes(tiles, px)];
    for r in 0..tiles.rows {
        strip(r, &mut lines)?;
        stream.write_all(&lines).map_err(io_error(dest))?;
    }
    stream.finish().map_err(err)?;
    Ok(())
}

/// [`write_halftone_with`] the CPU renderer.
pub fn write_halftone(tiles: &CellTiles, px: usize, dest: &Path, staged: &mut Staged) -> Result<(), Error> {
    let cpu = CpuHalftone::new(tiles, px);
    write_halftone_with(tiles, px, dest, staged, |r, out| {
        cpu.strip(tiles, r, out);
        Ok(())
    })
}
