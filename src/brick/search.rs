//! Exact search for the torus components that neither Theorem 13 nor the straight-ring rule of
//! [`torus`](super::torus) decides: several cycles, all running straight round the torus (rings
//! joined by paths and trees). Such components are small in practice; they are decided by
//! backtracking over the legs, cell by cell in the traversal's order, with the brick condition
//! checked on every cell whose four legs are set.
//!
//! Colours only meet in equalities and inequalities, so colours that no leg uses yet are
//! interchangeable: an unset leg tries the colours in use and one unused colour, which keeps the
//! search exact and small whatever #C is. The search is bounded by [`MAX_STEPS`] leg assignments
//! and [`MAX_CELLS`] cells; beyond them the component is left undecided.

use super::grid::{FREE, Grid, NONE};
use super::tiles::is_brick;

/// The most leg assignments one search makes (well under a second).
const MAX_STEPS: u64 = 20_000_000;
/// The largest component searched (the search recurses once per leg).
const MAX_CELLS: usize = 1024;

/// What the search found.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Searched {
    /// Every leg of the component is coloured: a tiling.
    Solved,
    /// No colouring of the legs makes every cell a brick tile (the grid is as it was).
    NoTiling,
    /// Over the bounds: the component is too large or the search too long (the grid is as it was).
    GaveUp(String),
}

/// Decides the component of `cells` (its free cells, each once, in an order where every cell but
/// the first has an earlier neighbour) and tiles it when it can be tiled.
pub(crate) fn search(grid: &mut Grid, cells: &[usize], colors: usize) -> Searched {
    if cells.len() > MAX_CELLS {
        return Searched::GaveUp(format!("the exact search takes components of up to {MAX_CELLS} cells"));
    }
    let mut used = vec![0u32; colors];
    for &c in cells {
        for leg in grid.legs(c).into_iter().filter(|&l| l != NONE) {
            used[leg as usize] += 1;
        }
    }
    let mut s = Search { grid, cells, used, steps: 0 };
    match s.cell(0) {
        Ok(true) => Searched::Solved,
        Ok(false) => Searched::NoTiling,
        Err(TooLong) => Searched::GaveUp(format!("the exact search stopped after {MAX_STEPS} steps")),
    }
}

struct TooLong;

struct Search<'a> {
    grid: &'a mut Grid,
    cells: &'a [usize],
    /// Legs set to each colour (each shared edge counted once per cell of the component).
    used: Vec<u32>,
    steps: u64,
}

impl Search<'_> {
    /// Tiles cells `d..` given the legs set so far; on success the legs stay set.
    fn cell(&mut self, d: usize) -> Result<bool, TooLong> {
        if d == self.cells.len() {
            return Ok(true);
        }
        let edges = self.grid.edge_indices(self.cells[d]);
        self.leg(d, edges, 0)
    }

    /// Chooses leg `k..` of cell `d` (whose edges are `edges`), then goes on with the next cell.
    fn leg(&mut self, d: usize, edges: [usize; 4], k: usize) -> Result<bool, TooLong> {
        if k == 4 {
            return if self.fits(self.cells[d]) { self.cell(d + 1) } else { Ok(false) };
        }
        let e = edges[k];
        if self.grid.edge[e] != NONE {
            return self.leg(d, edges, k + 1);
        }
        let fresh = self.used.iter().position(|&n| n == 0);
        let candidates: Vec<usize> = (0..self.used.len()).filter(|&c| self.used[c] > 0).chain(fresh).collect();
        for c in candidates {
            self.steps += 1;
            if self.steps > MAX_STEPS {
                self.grid.edge[e] = NONE;
                return Err(TooLong);
            }
            self.grid.edge[e] = c as u8;
            self.used[c] += 1;
            match self.leg(d, edges, k + 1) {
                Ok(true) => return Ok(true),
                Ok(false) => {}
                Err(TooLong) => {
                    self.grid.edge[e] = NONE;
                    return Err(TooLong);
                }
            }
            self.used[c] -= 1;
        }
        self.grid.edge[e] = NONE;
        Ok(false)
    }

    /// Whether `cell` and its free neighbours whose legs are all set are brick tiles.
    fn fits(&self, cell: usize) -> bool {
        let ok = |i: usize| {
            let legs = self.grid.legs(i);
            legs.contains(&NONE) || is_brick(legs)
        };
        ok(cell) && (0..4).map(|side| self.grid.step(cell, side)).all(|j| self.grid.kind[j] != FREE || ok(j))
    }
}
