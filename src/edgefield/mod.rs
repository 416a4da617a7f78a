//! The edge field: the colour of every unit edge of a grid, and the solvers that choose them for a
//! per-cell cost of the four edge colours around each cell. The single-scale optimiser of
//! section 5.1 ([`optimize_edges`]: exact strip moves) and the paper's greedy ([`scanline_edges`])
//! both live here, for the tilers ([`crate::tiling`]) and for tile-set training
//! ([`crate::tileset`] variants) alike; this module depends on nothing else in the crate.

mod grid;
mod optimize;
mod scanline;

pub use grid::EdgeGrid;
pub use optimize::{CellCost, Constraints, FREE, OptimizeOptions, StripMemo, optimize_edges, optimize_edges_with};
pub use scanline::scanline_edges;
