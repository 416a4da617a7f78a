//! Dispatch of `shaders/render.wgsl`: the halftone of a plan, strip by strip, byte for byte what
//! [`CpuHalftone::strip`](crate::export::CpuHalftone::strip) produces (its GPU twin), for [`write_halftone_with`] to stream into a
//! PNG so that host memory stays bounded by a batch of strips whatever the wall's size.
//!
//! Both renderers start from the same [`rasterize`] raster of each geometry and rotation; the host
//! turns it into black runs per pixel row, the kernel expands the runs of every cell into packed
//! lines. Work is cut into batches of whole lines that fit a storage binding and the dispatch grid.

use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use super::Place;
use super::context::GpuContext;
use super::kernels::Kernel;
#[cfg(test)]
use super::kernels::layout;
use crate::Error;
use crate::export::{CellTiles, Staged, StripSource, line_bytes, write_halftone_with};
use crate::tile::{Raster, rasterize};

/// `shaders/render.wgsl`.
pub(super) const KERNEL: Kernel = Kernel {
    file: "render.wgsl",
    source: include_str!("../../shaders/render.wgsl"),
    #[cfg(test)]
    params: layout!("Params", RenderParams { cols, px, stride, width, line0, lines, row0, groups_x }),
    #[cfg(test)]
    constants: &[("NONE", NONE)],
};

/// A cell with no tile (`NONE` in the shader; `u32::MAX` in [`CellTiles`]): white.
const NONE: u32 = u32::MAX;
/// Bytes of lines rendered per batch (one cell row at least).
pub const BATCH_BYTES: usize = 32 << 20;
/// Largest cell size in pixels: runs store pixel positions in 16 bits.
pub const MAX_PX: usize = 65535;

/// The shader's `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct RenderParams {
    cols: u32,
    px: u32,
    stride: u32,
    width: u32,
    line0: u32,
    lines: u32,
    row0: u32,
    groups_x: u32,
}

/// The black runs `first | end << 16` of each pixel row of `raster`, appended to `runs`, with
/// each row's first run index appended to `starts`.
fn row_runs(raster: &Raster, runs: &mut Vec<u32>, starts: &mut Vec<u32>) {
    for line in raster.black.chunks_exact(raster.size) {
        starts.push(runs.len() as u32);
        let mut x = 0;
        while x < line.len() {
            if line[x] {
                let from = x;
                while x < line.len() && line[x] {
                    x += 1;
                }
                runs.push(from as u32 | (x as u32) << 16);
            } else {
                x += 1;
            }
        }
    }
}

/// The GPU renderer of one plan at `px` pixels per cell.
pub struct GpuHalftone<'a> {
    gpu: Arc<GpuContext>,
    tiles: &'a CellTiles,
    px: usize,
    stride: usize,
    /// Cell rows per batch, and lines per dispatch (a binding's worth at most).
    rows_per_batch: usize,
    lines_per_dispatch: usize,
    pipeline: wgpu::ComputePipeline,
    uniform: wgpu::Buffer,
    cells: wgpu::Buffer,
    out: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind: wgpu::BindGroup,
    /// The rendered lines of cell rows `rows`.
    batch: Vec<u8>,
    rows: Range<usize>,
}

impl<'a> GpuHalftone<'a> {
    /// Rasterises every geometry in its four rotations (as [`CpuHalftone::new`](crate::export::CpuHalftone::new) does) and uploads
    /// their runs to `gpu`; `Err` when a size does not fit the device.
    pub fn new(gpu: Arc<GpuContext>, tiles: &'a CellTiles, px: usize) -> Result<Self, Error> {
        Self::with_limit(gpu, tiles, px, u64::MAX)
    }

    /// [`Self::new`] with each buffer capped at `bytes` too: small values force many dispatches
    /// per strip, for tests.
    pub fn with_limit(gpu: Arc<GpuContext>, tiles: &'a CellTiles, px: usize, bytes: u64) -> Result<Self, Error> {
        if px == 0 || px > MAX_PX {
            return Err(Error::Param(format!("{px} pixels per cell outside 1..={MAX_PX} for the GPU renderer")));
        }
        let width = tiles.cols * px;
        if width > u32::MAX as usize || tiles.rows * px > u32::MAX as usize {
            return Err(Error::Param(format!("halftone of {width} x {} pixels is too large", tiles.rows * px)));
        }
        let stride = line_bytes(tiles, px);
        let limit = gpu.max_binding(bytes) as usize;
        let per_geometry: Vec<(Vec<u32>, Vec<u32>)> = tiles
            .geometries
            .par_iter()
            .map(|g| {
                let r = rasterize(&g.outline(), px);
                let (mut runs, mut starts) = (Vec::new(), Vec::new());
                for rot in [r.clone(), r.rotated(1), r.rotated(2), r.rotated(3)] {
                    row_runs(&rot, &mut runs, &mut starts);
                }
                (runs, starts)
            })
            .collect();
        let (mut runs, mut starts) = (Vec::new(), Vec::new());
        for (r, s) in per_geometry {
            let base = runs.len() as u32;
            starts.extend(s.iter().map(|i| i + base));
            runs.extend(r);
        }
        starts.push(runs.len() as u32);
        let lines_per_dispatch = (limit / stride.max(1)).min(px * tiles.rows.max(1));
        let rows_per_batch = (BATCH_BYTES / (px * stride).max(1)).clamp(1, tiles.rows.max(1));
        let lines_per_dispatch = lines_per_dispatch.min(rows_per_batch * px);
        // A dispatch's lines touch at most this many cell rows.
        let cell_rows = (lines_per_dispatch.div_ceil(px) + 1).min(tiles.rows.max(1));
        let cell_bytes = cell_rows * tiles.cols * 4;
        if lines_per_dispatch == 0 || cell_bytes > limit || (runs.len() * 4).max(starts.len() * 4) > limit {
            return Err(gpu.too_large("a line, a cell row or the runs in one storage binding".into()).into());
        }
        gpu.clone().job(|_| {
            let pipeline = KERNEL.pipeline(&gpu, "strip", &[])?;
            let uniform = gpu.uniform("render params", &RenderParams::zeroed());
            let cells =
                gpu.buffer("cells", cell_bytes as u64, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST);
            let starts_buf = gpu.storage("row starts", bytemuck::cast_slice(&starts));
            let runs_buf = gpu.storage("runs", bytemuck::cast_slice(&runs));
            let bytes = (lines_per_dispatch * stride) as u64;
            let out = gpu.buffer("lines", bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
            let readback = gpu.buffer("readback", bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
            let bind = gpu.bind(&pipeline, &[&uniform, &cells, &starts_buf, &runs_buf, &out]);
            Ok(GpuHalftone {
                gpu,
                tiles,
                px,
                stride,
                rows_per_batch,
                lines_per_dispatch,
                pipeline,
                uniform,
                cells,
                out,
                readback,
                bind,
                batch: Vec::new(),
                rows: 0..0,
            })
        })
    }

    /// Renders cell rows `rows` into `self.batch`.
    fn render(&mut self, rows: Range<usize>) -> Result<(), Error> {
        let (px, stride, cols) = (self.px, self.stride, self.tiles.cols);
        let mut batch = std::mem::take(&mut self.batch);
        batch.resize(rows.len() * px * stride, 0);
        let first_line = rows.start * px;
        let end_line = rows.end * px;
        let me = &*self;
        let done = me.gpu.job(|gpu| {
            for line0 in (first_line..end_line).step_by(me.lines_per_dispatch) {
                let lines = me.lines_per_dispatch.min(end_line - line0);
                let row0 = line0 / px;
                let row1 = (line0 + lines).div_ceil(px);
                let cells: Vec<u32> = me.tiles.cells[row0 * cols..row1 * cols]
                    .iter()
                    .map(|&(t, rot)| if t == NONE { NONE } else { t * 4 + rot as u32 % 4 })
                    .collect();
                gpu.queue.write_buffer(&me.cells, 0, bytemuck::cast_slice(&cells));
                let groups = (lines * stride).div_ceil(4).div_ceil(64);
                let groups_x = groups.min(gpu.max_groups() as usize);
                let groups_y = groups.div_ceil(groups_x.max(1));
                if groups_y > gpu.max_groups() as usize {
                    return Err(gpu.too_large("the workgroups of one batch".into()).into());
                }
                let p = RenderParams {
                    cols: cols as u32,
                    px: px as u32,
                    stride: stride as u32,
                    width: (cols * px) as u32,
                    line0: line0 as u32,
                    lines: lines as u32,
                    row0: row0 as u32,
                    groups_x: groups_x as u32,
                };
                gpu.queue.write_buffer(&me.uniform, 0, bytemuck::bytes_of(&p));
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                gpu.dispatch(&mut encoder, &me.pipeline, &me.bind, (groups_x as u32, groups_y as u32));
                let at = (line0 - first_line) * stride;
                let dest = &mut batch[at..at + lines * stride];
                gpu.finish_and_read(encoder, &me.out, &me.readback, (lines * stride) as u64, |b| {
                    dest.copy_from_slice(&b[..dest.len()])
                })?;
            }
            Ok(())
        });
        self.batch = batch;
        done?;
        self.rows = rows;
        Ok(())
    }
}

impl StripSource for GpuHalftone<'_> {
    fn name(&self) -> String {
        self.gpu.describe()
    }

    fn strip(&mut self, r: usize, out: &mut [u8]) -> Result<(), Error> {
        if !self.rows.contains(&r) {
            self.render(r..(r + self.rows_per_batch).min(self.tiles.rows))?;
        }
        let n = self.px * self.stride;
        out.copy_from_slice(&self.batch[(r - self.rows.start) * n..][..n]);
        Ok(())
    }
}

/// Writes the halftone of `tiles` at `px` pixels per cell as a 1-bit PNG, rendered at `place`.
pub fn write_halftone_on(
    place: &Place,
    tiles: &CellTiles,
    px: usize,
    dest: &Path,
    staged: &mut Staged,
) -> Result<(), Error> {
    let mut source = place.halftone(tiles, px)?;
    write_halftone_with(tiles, px, dest, staged, |r, out| source.strip(r, out))
}
