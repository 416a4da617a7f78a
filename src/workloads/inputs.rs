//! The synthetic inputs of the workloads, each drawn from a seed: value noise for density maps
//! (smooth regions and detail, as photographs have), random candidates and tile walls for the
//! kernels, and a wall with windows for the brick solver.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::brick::{Board, BoundaryLeg, Cell, Side};
use crate::density::DensityMap;
use crate::export::CellTiles;
use crate::matching::error::LEVELS;
use crate::matching::{Candidates, QuantisedMap};
use crate::tile::{Shape, TileGeometry};

/// Three octaves of bilinear value noise on `cols x rows` cells, in [0, 1], row by row, made in
/// parallel and converted by `to`.
fn noise<T: Send>(cols: usize, rows: usize, seed: u64, to: impl Fn(f64) -> T + Sync + Send) -> Vec<T> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let octaves: Vec<(usize, f64, Vec<f64>)> = [(4usize, 0.55), (16, 0.3), (64, 0.15)]
        .iter()
        .map(|&(g, weight)| (g, weight, (0..(g + 1) * (g + 1)).map(|_| rng.random::<f64>()).collect()))
        .collect();
    let side = cols.max(rows).max(1) as f64;
    (0..cols * rows)
        .into_par_iter()
        .map(|i| {
            let (x, y) = ((i % cols) as f64 / side, (i / cols) as f64 / side);
            octaves
                .iter()
                .map(|(g, weight, lattice)| {
                    let (fx, fy) = (x * *g as f64, y * *g as f64);
                    let (ix, iy) = ((fx as usize).min(g - 1), (fy as usize).min(g - 1));
                    let (tx, ty) = (fx - ix as f64, fy - iy as f64);
                    let at = |dx: usize, dy: usize| lattice[(iy + dy) * (g + 1) + ix + dx];
                    let top = at(0, 0) * (1.0 - tx) + at(1, 0) * tx;
                    let bottom = at(0, 1) * (1.0 - tx) + at(1, 1) * tx;
                    weight * (top * (1.0 - ty) + bottom * ty)
                })
                .sum::<f64>()
        })
        .map(to)
        .collect()
}

/// A `cols x rows` density map of value noise over `range`.
pub fn density_map(cols: usize, rows: usize, (lo, hi): (f64, f64), seed: u64) -> DensityMap {
    DensityMap::new(cols, rows, noise(cols, rows, seed, |v| (lo + (hi - lo) * v) as f32))
}

/// A `cells x cells` quantised map of value noise over the whole density range (made directly,
/// without the `f32` map, so that a 16384^2 map needs its 512 MiB only).
pub fn quantised_map(cells: usize, seed: u64) -> QuantisedMap {
    let q = noise(cells, cells, seed, |v| (v * LEVELS as f64).round().min(LEVELS as f64) as u16);
    QuantisedMap { cols: cells, rows: cells, q }
}

/// `n` random `k x k` candidates.
pub fn candidates(k: usize, n: usize, seed: u64) -> Candidates {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Candidates { k, density: (0..n * k * k).map(|_| rng.random_range(0..=LEVELS as u16)).collect() }
}

/// A `cols x rows` wall of 48 random tile geometries (crosses and rings) in random rotations.
pub fn cell_tiles(cols: usize, rows: usize, seed: u64) -> CellTiles {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let geometries: Vec<TileGeometry> = (0..48)
        .map(|t| {
            let w = [(); 4].map(|_| 0.05 + 0.55 * rng.random::<f64>());
            let p = 1.5 + 4.0 * rng.random::<f64>();
            let shape = if t % 2 == 1 { Shape::ring(p, 0.02 + 0.1 * rng.random::<f64>()) } else { Shape::cross(p) };
            TileGeometry::new(w, shape)
        })
        .collect();
    let cells = (0..cols * rows).map(|_| (rng.random_range(0..48u32), rng.random_range(0..4u8))).collect();
    CellTiles { cols, rows, geometries, cells }
}

/// A `side x side` wall with windows (rectangular holes, one in most 16 x 16 blocks, about a
/// sixth of the area) and random colours (of 3) on every leg that leads off the board.
pub fn brick_board(side: usize, seed: u64) -> Board {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cells = vec![Cell::Free; side * side];
    for by in (0..side.saturating_sub(15)).step_by(16) {
        for bx in (0..side.saturating_sub(15)).step_by(16) {
            if rng.random_bool(0.2) {
                continue;
            }
            let (w, h) = (rng.random_range(3..12), rng.random_range(3..12));
            let (x0, y0) = (bx + rng.random_range(1..15 - w), by + rng.random_range(1..15 - h));
            for y in y0..y0 + h {
                cells[y * side + x0..y * side + x0 + w].fill(Cell::Off);
            }
        }
    }
    let mut boundary = Vec::new();
    for y in 0..side {
        for x in 0..side {
            if cells[y * side + x] == Cell::Off {
                continue;
            }
            for s in Side::ALL {
                let (dx, dy) = s.offset();
                let (nx, ny) = (x as isize + dx, y as isize + dy);
                let inside = nx >= 0 && ny >= 0 && (nx as usize) < side && (ny as usize) < side;
                if !inside || cells[ny as usize * side + nx as usize] == Cell::Off {
                    boundary.push(BoundaryLeg { col: x, row: y, side: s, color: rng.random_range(0..3) });
                }
            }
        }
    }
    Board::new(side, side, 3, false, &cells, boundary).expect("a wall with windows is a valid board")
}
