//! The parametric elementary tile ("Fabricable Multi-Scale Wang Tiles", section 4.1).
//!
//! A unit square, `x` to the right and `y` downwards. Each edge carries one black segment centred on
//! the edge midpoint (`v = 0.5`) whose width is the edge's colour. The interior joins the four
//! segments into one black piece: the white parts are four *corner bites*, each bounded by a
//! superellipse quadrant that leaves one edge segment's endpoint perpendicular to the edge and
//! reaches the next edge segment's endpoint perpendicular to that edge, so that bands run smoothly
//! from one edge width to the other (the paper's elliptic arcs are the exponent-2 case).
//!
//! Two connection rules shape the interior (see [`Rule`]): `cross`, straight bands between opposite
//! edges, and `ring`, four arcs between adjacent edges around a central white hole. The density of a
//! tile is the exact area of the polygon obtained by flattening its outline ([`Outline::area`]); the
//! renderer rasterises that same polygon, so what is cut is what was counted.

mod coverage;
mod geometry;
mod raster;

pub use coverage::{Coverage, CpuCoverage, MAX_SAMPLES, MAX_SUBCELLS, cell_counts, check_coverage, sub_cell_counts};
pub use geometry::{Outline, Rule, Shape, TileGeometry};
pub use raster::{Raster, rasterize};

/// Edge order used everywhere in wangfab: north, east, south, west (clockwise from the top).
pub const NORTH: usize = 0;
pub const EAST: usize = 1;
pub const SOUTH: usize = 2;
pub const WEST: usize = 3;

/// A `k x k` row-major square turned by `r` clockwise quarter turns: per turn,
/// `new[i][j] = old[k-1-j][i]` (the plan's rotation convention for densities, pixels and parts).
pub fn rotate_square<T: Copy>(v: &[T], k: usize, r: u8) -> Vec<T> {
    let mut out = v.to_vec();
    for _ in 0..r % 4 {
        let prev = out.clone();
        for i in 0..k {
            for j in 0..k {
                out[i * k + j] = prev[(k - 1 - j) * k + i];
            }
        }
    }
    out
}
