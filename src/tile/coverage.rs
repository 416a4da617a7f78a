//! The black coverage of tiles per k x k sub-cell, counted on `samples x samples` point samples
//! (section 4.1: a tile's density is its black area): what the viewer shows per screen pixel and
//! the searches evaluate per candidate. [`CpuCoverage`] counts [`super::rasterize`]'s samples; the GPU
//! implementation is `gpu::GpuRasterizer` (`shaders/rasterize.wgsl`).

use rayon::prelude::*;

use super::raster::{crossings, spans};
use super::{Outline, Raster};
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

/// [`cell_counts`] of [`super::rasterize`] without the raster: each row's black spans summed into the
/// sub-cells they cross.
pub fn sub_cell_counts(outline: &Outline, samples: usize, k: usize) -> Vec<u32> {
    let c = samples / k;
    let mut out = vec![0u32; k * k];
    for (y, xs) in crossings(outline, samples).iter().enumerate() {
        let row = &mut out[(y / c) * k..][..k];
        for (from, to) in spans(xs, samples) {
            let mut x = from;
            while x < to {
                let end = to.min((x / c + 1) * c);
                row[x / c] += (end - x) as u32;
                x = end;
            }
        }
    }
    out
}

/// The CPU twin: [`sub_cell_counts`] (the counts of [`super::rasterize`]), in parallel over
/// outlines.
pub struct CpuCoverage;

impl Coverage for CpuCoverage {
    fn name(&self) -> String {
        format!("CPU (rayon, {} threads)", rayon::current_num_threads())
    }

    fn coverage(&self, outlines: &[Outline], samples: usize, k: usize) -> Result<Vec<u32>, Error> {
        check_coverage(samples, k)?;
        Ok(outlines.par_iter().flat_map_iter(|o| sub_cell_counts(o, samples, k)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tile::raster::tests::random_outline;
    use crate::tile::rasterize;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Summing the spans into the sub-cells counts what the raster holds: random crosses and
    /// rings at every sub-cell count up to the limit.
    #[test]
    fn the_spans_count_what_the_raster_holds() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        for case in 0..100 {
            let outline = random_outline(&mut rng, case % 2 == 1);
            for k in 1..=MAX_SUBCELLS {
                for samples in [k, 3 * k, 64 / k * k] {
                    let raster = rasterize(&outline, samples);
                    assert_eq!(
                        sub_cell_counts(&outline, samples, k),
                        cell_counts(&raster, k),
                        "case {case}, {samples} / {k}"
                    );
                }
            }
        }
    }
}
