//! The black coverage of tiles per k x k sub-cell, counted on `samples x samples` point samples
//! (section 4.1: a tile's density is its black area): what the viewer shows per screen pixel and
//! the searches evaluate per candidate. [`CpuCoverage`] is built on [`rasterize`]; the GPU
//! implementation is `gpu::GpuRasterizer` (`shaders/rasterize.wgsl`).

use rayon::prelude::*;

use super::{Outline, Raster, rasterize};
use crate::Error;

/// Most samples per side (`32 MAX_WORDS` in `rasterize.wgsl`) and most sub-cells per side
/// (`MAX_CELLS` = 8 x 8).
pub const MAX_SAMPLES: usize = 1024;
pub const MAX_SUBCELLS: usize = 8;

/// Computes, for each outline, its black samples per sub-cell: `samples x samples` point samples
/// of the unit tile, counted in each of its `k x k` sub-cells (row-major, `k * k` counts per
/// outline); a sub-cell's density is its count over `(samples / k)^2`.
pub trait Coverage: Sync {
    /// One line naming the device.
    fn name(&self) -> String;
    fn coverage(&self, outlines: &[Outline], samples: usize, k: usize) -> Result<Vec<u32>, Error>;
}

/// Checks that `k x k` sub-cells of `samples` per side are within the kernels' limits.
pub fn check_coverage(samples: usize, k: usize) -> Result<(), Error> {
    if !(1..=MAX_SUBCELLS).contains(&k) || samples == 0 || samples > MAX_SAMPLES || !samples.is_multiple_of(k) {
        return Err(Error::Param(format!(
            "coverage of {samples} samples in {k} x {k} sub-cells: need k in 1..={MAX_SUBCELLS} dividing samples <= {MAX_SAMPLES}"
        )));
    }
    Ok(())
}

/// The black samples of each k x k sub-cell of a raster.
pub fn cell_counts(raster: &Raster, k: usize) -> Vec<u32> {
    let c = raster.size / k;
    let mut out = vec![0u32; k * k];
    for (y, line) in raster.black.chunks_exact(raster.size).enumerate() {
        for (x, _) in line.iter().enumerate().filter(|(_, b)| **b) {
            out[(y / c) * k + x / c] += 1;
        }
    }
    out
}

/// The CPU twin: [`rasterize`] then [`cell_counts`], in parallel over outlines.
pub struct CpuCoverage;

impl Coverage for CpuCoverage {
    fn name(&self) -> String {
        format!("CPU (rayon, {} threads)", rayon::current_num_threads())
    }

    fn coverage(&self, outlines: &[Outline], samples: usize, k: usize) -> Result<Vec<u32>, Error> {
        check_coverage(samples, k)?;
        Ok(outlines.par_iter().flat_map_iter(|o| cell_counts(&rasterize(o, samples), k)).collect())
    }
}
