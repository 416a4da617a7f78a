//! The density error of a cell as an edge-field cost: |target - density of the elementary tile its
//! four edge colours select| (section 4.2), the cost the tilers and the variant training minimise.

use crate::density::DensityMap;
use crate::edgefield::CellCost;
use crate::tileset::TileSet;

/// |target - density of the elementary tile the edges select|: with interior variants, of the
/// variant nearest the target (tiles of one class are interchangeable, issue 8).
pub struct DensityCost<'a> {
    pub map: &'a DensityMap,
    variants: usize,
    /// Density of each variant per tuple index, at `tuple * variants + v`.
    dens: Vec<f32>,
}

impl<'a> DensityCost<'a> {
    pub fn new(set: &TileSet, map: &'a DensityMap) -> Self {
        let dens = (0..set.colors().pow(4)).flat_map(|i| set.tuple_densities(i).iter().map(|&d| d as f32)).collect();
        DensityCost { map, variants: set.variants(), dens }
    }
}

impl CellCost for DensityCost<'_> {
    #[inline]
    fn cost(&self, c: usize, r: usize, tuple: usize) -> f32 {
        let t = self.map.density[r * self.map.cols + c];
        match self.variants {
            1 => (t - self.dens[tuple]).abs(),
            v => self.dens[tuple * v..][..v].iter().fold(f32::INFINITY, |best, &d| best.min((t - d).abs())),
        }
    }

    fn costs(&self, c: usize, r: usize, out: &mut [f32]) {
        let t = self.map.density[r * self.map.cols + c];
        let v = self.variants;
        for (o, d) in out.iter_mut().zip(self.dens.chunks_exact(v)) {
            *o = d.iter().fold(f32::INFINITY, |best, &d| best.min((t - d).abs()));
        }
    }
}
