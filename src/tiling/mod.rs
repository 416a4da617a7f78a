//! Tilings of a density map.
//!
//! Single scale (every cell an elementary tile): because the RES holds every boundary class, any
//! colouring of the grid's unit edges is a valid Wang tiling; each cell takes the RES tile of its
//! edge tuple's class, rotated to fit. The tilers therefore choose edge colours:
//! - [`scanline`]: the paper's greedy in raster order;
//! - [`optimize`]: a global optimiser of the same objective (the sum of cell errors is a Markov
//!   random field on the edges), exact dynamic programming along rows and columns in turn.

mod allocate;
mod assemble;
mod budget;
mod dynamic;
mod hierarchical;
mod perceived;
mod psi;
pub mod rd;
mod single_scale;
mod stop;

pub use crate::edgefield::{
    CellCost, Constraints, EdgeGrid, FREE, OptimizeOptions, StripMemo, optimize_edges, optimize_edges_with,
    scanline_edges,
};
pub use crate::tileset::DensityCost;
pub use allocate::{Allocated, MAX_ALLOCATED_VARIANTS, allocate};
pub use assemble::{combined_type, elementary_placements, elementary_type, finish_plan, nearest_variants};
pub use dynamic::kmeans;
pub use hierarchical::{LevelReport, MultiScaleOptions, Order, Strategy, tile_multiscale};
pub use perceived::{Objective, refine_perceived};
use psi::search_psi_steps;
pub use psi::{PSI_MAX, PsiTarget, Tiled, objective_error, search_psi, tile_at};
pub use single_scale::{optimize, scanline};
pub use stop::Stop;

use crate::density::{DensityMap, Mapping};
use crate::plan::{DEFAULT_SIGMA, Plan};
use crate::tileset::TileSet;

/// Tiles `map` with elementary tiles only.
pub fn tile_single_scale(set: &TileSet, map: &DensityMap, strategy: Strategy) -> EdgeGrid {
    let greedy = scanline(set, map);
    match strategy {
        Strategy::Paper => greedy,
        Strategy::Optimize => optimize(set, map, greedy, &OptimizeOptions::default()),
    }
}

/// The plan of a single-scale tiling: one elementary tile per cell, the variant nearest its target.
pub fn single_scale_plan(set: &TileSet, map: &DensityMap, mapping: Mapping, edges: &EdgeGrid) -> Plan {
    let placements = elementary_placements(set, edges, &nearest_variants(set, map, edges), None);
    let types = set.elementary.iter().map(elementary_type).collect();
    finish_plan(set, map, mapping, types, placements, DEFAULT_SIGMA)
}
