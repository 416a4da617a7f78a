//! Tilings of a density map.
//!
//! Single scale (every cell an elementary tile): because the RES holds every boundary class, any
//! colouring of the grid's unit edges is a valid Wang tiling; each cell takes the RES tile of its
//! edge tuple's class, rotated to fit. The tilers therefore choose edge colours:
//! - [`scanline`]: the paper's greedy in raster order;
//! - [`optimize`]: a global optimiser of the same objective (the sum of cell errors is a Markov
//!   random field on the edges), exact dynamic programming along rows and columns in turn.

mod assemble;
mod dynamic;
mod edges;
mod hierarchical;
mod optimize;
mod psi;
mod scanline;

pub use assemble::{combined_type, elementary_placements, elementary_type, finish_plan};
pub use dynamic::kmeans;
pub use edges::EdgeGrid;
pub use hierarchical::{LevelReport, MultiScaleOptions, Order, Strategy, tile_multiscale};
pub use optimize::{CellCost, Constraints, DensityCost, FREE, OptimizeOptions, optimize, optimize_edges};
pub use psi::{PSI_MAX, PsiTarget, Tiled, search_psi, tile_at};
pub use scanline::{scanline, scanline_edges};

use crate::density::{DensityMap, Mapping};
use crate::plan::Plan;
use crate::tileset::TileSet;

/// Tiles `map` with elementary tiles only.
pub fn tile_single_scale(set: &TileSet, map: &DensityMap, strategy: Strategy) -> EdgeGrid {
    let greedy = scanline(set, map);
    match strategy {
        Strategy::Paper => greedy,
        Strategy::Optimize => optimize(set, map, greedy, &OptimizeOptions::default()),
    }
}

/// The plan of a single-scale tiling: one RES tile per cell.
pub fn single_scale_plan(set: &TileSet, map: &DensityMap, mapping: Mapping, edges: &EdgeGrid) -> Plan {
    let placements = elementary_placements(set, edges, None).into_iter().map(|(_, p)| p).collect();
    let types = set.elementary.iter().map(elementary_type).collect();
    finish_plan(set, map, mapping, types, placements)
}
