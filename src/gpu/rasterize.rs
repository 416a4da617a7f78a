//! Dispatch of `shaders/rasterize.wgsl`: the black coverage of a batch of tiles by supersampling
//! their flattened outlines (section 4.1), per k x k sub-cell, a [`Coverage`] whose CPU twin is
//! [`CpuCoverage`]; the GPU computes the same inside test in `f32`, so a sample lying within
//! rounding of an edge may differ (a few per tile).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};

use super::context::{GpuContext, words};
use super::kernels::Kernel;
#[cfg(test)]
use super::kernels::layout;
use crate::Error;
use crate::tile::{Coverage, Outline, check_coverage};
#[cfg(test)]
use crate::tile::{MAX_SAMPLES, MAX_SUBCELLS};

/// `shaders/rasterize.wgsl`.
pub(super) const KERNEL: Kernel = Kernel {
    file: "rasterize.wgsl",
    source: include_str!("../../shaders/rasterize.wgsl"),
    #[cfg(test)]
    params: layout!("Params", RasterParams { n_tiles, size, k, words }),
    #[cfg(test)]
    constants: &[("MAX_WORDS", MAX_SAMPLES as u32 / 32), ("MAX_CELLS", (MAX_SUBCELLS * MAX_SUBCELLS) as u32)],
};

/// The shader's `Params`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct RasterParams {
    n_tiles: u32,
    size: u32,
    k: u32,
    words: u32,
}

/// The rasterisation kernel on the shared device.
pub struct GpuRasterizer {
    gpu: Arc<GpuContext>,
}

/// The segments of every ring of `outline`, closed, as (a.x, a.y, b.x, b.y).
fn segments(outline: &Outline) -> impl Iterator<Item = [f32; 4]> + '_ {
    outline.rings().flat_map(|ring| {
        (0..ring.len()).map(move |i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            [a.x as f32, a.y as f32, b.x as f32, b.y as f32]
        })
    })
}

impl GpuRasterizer {
    /// The rasteriser on `gpu`.
    pub fn new(gpu: Arc<GpuContext>) -> Self {
        GpuRasterizer { gpu }
    }
}

impl Coverage for GpuRasterizer {
    fn name(&self) -> String {
        self.gpu.describe()
    }

    fn coverage(&self, outlines: &[Outline], samples: usize, k: usize) -> Result<Vec<u32>, Error> {
        check_coverage(samples, k)?;
        let gpu = &self.gpu;
        let limit = gpu.max_binding(u64::MAX);
        // Chunks of consecutive outlines whose segments, tiles and counts each fit one binding.
        let mut chunks: Vec<(usize, usize)> = Vec::new();
        let (mut start, mut bytes) = (0, 0u64);
        for (i, o) in outlines.iter().enumerate() {
            let b = o.rings().map(|r| r.len() as u64 * 16).sum::<u64>() + (k * k * 4 + 8) as u64;
            if b > limit {
                return Err(gpu.too_large("one outline's segments and counts".into()).into());
            }
            if bytes + b > limit {
                chunks.push((start, i));
                (start, bytes) = (i, 0);
            }
            bytes += b;
        }
        if start < outlines.len() {
            chunks.push((start, outlines.len()));
        }
        let mut out = Vec::with_capacity(outlines.len() * k * k);
        gpu.job(|gpu| {
            let pipeline = KERNEL.pipeline(gpu, "coverage", &[])?;
            for &(from, to) in &chunks {
                let batch = &outlines[from..to];
                let mut segs: Vec<[f32; 4]> = Vec::new();
                let mut tiles: Vec<[u32; 2]> = Vec::with_capacity(batch.len());
                for o in batch {
                    let first = segs.len() as u32;
                    segs.extend(segments(o));
                    tiles.push([first, segs.len() as u32 - first]);
                }
                let params = RasterParams {
                    n_tiles: batch.len() as u32,
                    size: samples as u32,
                    k: k as u32,
                    words: samples.div_ceil(32) as u32,
                };
                let uniform = gpu.uniform("raster params", &params);
                let segs_buf = gpu.storage("segments", bytemuck::cast_slice(&segs));
                let tiles_buf = gpu.storage("tiles", bytemuck::cast_slice(&tiles));
                let bytes = (batch.len() * k * k * 4) as u64;
                let counts = gpu.buffer("counts", bytes, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
                let readback =
                    gpu.buffer("readback", bytes, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
                let bind = gpu.bind(&pipeline, &[&uniform, &segs_buf, &tiles_buf, &counts]);
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                let groups = batch.len().min(gpu.max_groups() as usize) as u32;
                gpu.dispatch(&mut encoder, &pipeline, &bind, (groups, 1));
                gpu.finish_and_read(encoder, &counts, &readback, bytes, |b| out.extend(words(b)))?;
            }
            Ok(())
        })?;
        Ok(out)
    }
}
