//! Single-scale tiling of a density map with a tile set: the edge-field solvers on its density cost.

use crate::density::DensityMap;
use crate::edgefield::{EdgeGrid, OptimizeOptions, optimize_edges, scanline_edges};
use crate::tileset::{DensityCost, TileSet};

/// The single-scale optimiser: [`optimize_edges`] of the density error, from `start`.
pub fn optimize(set: &TileSet, map: &DensityMap, start: EdgeGrid, opts: &OptimizeOptions) -> EdgeGrid {
    optimize_edges(&DensityCost::new(set, map), set.colors(), None, start, opts)
}

/// [`scanline_edges`] of the density error over a whole map.
pub fn scanline(set: &TileSet, map: &DensityMap) -> EdgeGrid {
    scanline_edges(&DensityCost::new(set, map), set.colors(), map.cols, map.rows, None)
}
