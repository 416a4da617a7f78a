//! k x k tile generation (section 4.3.4): the internal edge colouring of a combined tile whose
//! four sides are fixed (all k unit edges of a side carry the side's colour), chosen so that its
//! cells' elementary densities match a density patch under the matching error (Eq. 1).
//!
//! Two generators: [`Generator::Exact`] (default) minimises alpha E_avg + beta E_max exactly by
//! dynamic programming, then refines the full Eq. 1 (gradient term included) by local search;
//! [`Generator::Paper`] is the paper's randomised replacement search with 50 restarts.

mod exact;
mod paper;

use serde::{Deserialize, Serialize};

use crate::matching::error::{MAX_K, Weights, error_scale, gradients, gradients_to, patch_error, quantise};
use crate::tileset::TileSet;

/// Which k x k generator builds combined tiles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Generator {
    /// Exact for E_avg and E_max, then local refinement of Eq. 1.
    Exact,
    /// The paper's replacement search (density-first fill, rising threshold, 50 restarts).
    Paper,
}

/// What to generate: a k x k tile with side colours `sides` (north, east, south, west) for the
/// density `patch` (k x k, row-major) under weight set `weights`.
pub struct Request<'a> {
    pub k: usize,
    pub sides: [u8; 4],
    pub patch: &'a [f64],
    pub weights: Weights,
}

/// A generated internal colouring: the edge tuple (north, east, south, west) of every cell,
/// row-major, the interior variant of every cell, and its Eq. 1 error against the request's patch.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated {
    pub cells: Vec<[u8; 4]>,
    pub variants: Vec<u8>,
    pub error: f64,
}

/// Per-request lookups shared by the generators.
pub(crate) struct Problem {
    pub k: usize,
    pub n: usize,
    pub sides: [u8; 4],
    pub weights: Weights,
    pub target: Vec<u16>,
    pub target_grad: Vec<u32>,
    /// Interior variants per class.
    pub variants: usize,
    /// Quantised density of each variant of each edge tuple index, at `tuple * variants + v`.
    pub variant_q: Vec<u16>,
}

impl Problem {
    fn new(set: &TileSet, req: &Request) -> Self {
        assert!((2..=MAX_K).contains(&req.k), "generated tiles have sides 2 to {MAX_K}, not {}", req.k);
        let target: Vec<u16> = req.patch.iter().map(|&d| quantise(d as f32)).collect();
        let target_grad = gradients(&target, req.k);
        let n = set.colors();
        let variant_q =
            (0..n.pow(4)).flat_map(|i| set.tuple_densities(i).iter().map(|&d| quantise(d as f32))).collect();
        let variants = set.variants();
        Problem { k: req.k, n, sides: req.sides, weights: req.weights, target, target_grad, variants, variant_q }
    }

    /// The variant of tuple index `tuple` nearest the target of `cell` (lowest on ties) and its
    /// quantised density.
    pub fn nearest(&self, cell: usize, tuple: usize) -> (u8, u16) {
        let t = self.target[cell] as i32;
        let qs = &self.variant_q[tuple * self.variants..][..self.variants];
        let v = (0..qs.len()).min_by_key(|&v| (t - qs[v] as i32).unsigned_abs()).unwrap_or(0);
        (v as u8, qs[v])
    }

    /// |target - nearest variant| of `cell` with edge tuple index `tuple`, in quantised levels.
    pub fn cell_error(&self, cell: usize, tuple: usize) -> u32 {
        (self.target[cell] as i32 - self.nearest(cell, tuple).1 as i32).unsigned_abs()
    }

    /// [`Self::cell_error`] of every cell and tuple index, `[cell][tuple]`: the path searches'
    /// cell costs, which do not depend on the sides.
    pub fn cell_errors(&self) -> Vec<Vec<u32>> {
        let tuples = self.n.pow(4);
        (0..self.k * self.k).map(|c| (0..tuples).map(|t| self.cell_error(c, t)).collect()).collect()
    }

    pub fn index(&self, t: [u8; 4]) -> usize {
        t.iter().fold(0, |acc, &c| acc * self.n + c as usize)
    }

    /// The integer Eq. 1 error of a complete colouring, each cell taking its nearest variant.
    pub fn error(&self, cells: &[[u8; 4]]) -> u32 {
        self.tile_error(&self.densities(cells))
    }

    /// The quantised densities of a complete colouring, each cell at its nearest variant.
    pub fn densities(&self, cells: &[[u8; 4]]) -> Vec<u16> {
        let mut out = vec![0; cells.len()];
        self.densities_into(cells, &mut out);
        out
    }

    /// [`Self::densities`] into `out` (one per cell).
    pub fn densities_into(&self, cells: &[[u8; 4]], out: &mut [u16]) {
        for (c, (&t, d)) in cells.iter().zip(out).enumerate() {
            *d = self.nearest(c, self.index(t)).1;
        }
    }

    /// The integer Eq. 1 error of quantised tile densities (the tile's gradients on the stack:
    /// this runs for every trial of the searches).
    fn tile_error(&self, tile: &[u16]) -> u32 {
        let mut room = [0u32; (MAX_K - 1) * (MAX_K - 1)];
        let grad = &mut room[..(self.k - 1).pow(2)];
        gradients_to(tile, self.k, grad);
        patch_error(&self.target, &self.target_grad, tile, grad, self.k, self.weights)
    }

    /// The variants of a colouring: the nearest per cell, then single-cell changes while they
    /// lower the full Eq. 1 error (the gradient terms can prefer another variant). Returns the
    /// variants and their error.
    fn variants_of(&self, cells: &[[u8; 4]]) -> (Vec<u8>, u32) {
        let tuples: Vec<usize> = cells.iter().map(|&t| self.index(t)).collect();
        let mut variants: Vec<u8> = tuples.iter().enumerate().map(|(c, &t)| self.nearest(c, t).0).collect();
        let q = |t: usize, v: u8| self.variant_q[t * self.variants + v as usize];
        let mut tile: Vec<u16> = tuples.iter().zip(&variants).map(|(&t, &v)| q(t, v)).collect();
        let mut best = self.tile_error(&tile);
        let mut improved = self.variants > 1;
        while improved {
            improved = false;
            for c in 0..cells.len() {
                for v in 0..self.variants as u8 {
                    let old = tile[c];
                    tile[c] = q(tuples[c], v);
                    let e = self.tile_error(&tile);
                    if e < best {
                        (best, variants[c], improved) = (e, v, true);
                    } else {
                        tile[c] = old;
                    }
                }
            }
        }
        (variants, best)
    }

    /// Colour of the side a boundary edge of cell (i, j) lies on, per direction (north, east,
    /// south, west), or `None` for internal edges.
    pub fn boundary(&self, i: usize, j: usize) -> [Option<u8>; 4] {
        boundary(self.k, self.sides, i, j)
    }
}

/// [`Problem::boundary`] of a k x k tile with sides `sides`.
pub(crate) fn boundary(k: usize, sides: [u8; 4], i: usize, j: usize) -> [Option<u8>; 4] {
    [
        (i == 0).then_some(sides[0]),
        (j + 1 == k).then_some(sides[1]),
        (i + 1 == k).then_some(sides[2]),
        (j == 0).then_some(sides[3]),
    ]
}

/// Generates a k x k tile for `req` with `generator`; `seed` drives the paper's restarts.
pub fn generate(set: &TileSet, req: &Request, generator: Generator, seed: u64) -> Generated {
    let p = Problem::new(set, req);
    let cells = match generator {
        Generator::Exact => exact::generate(&p),
        Generator::Paper => paper::generate(&p, seed),
    };
    let (variants, error) = p.variants_of(&cells);
    Generated { cells, variants, error: error as f64 / error_scale(req.k) }
}

/// A patch's screen (see [`crate::tileset::ClassMatch::Screened`]): the Eq. 1 error of the
/// least-sum colouring of a tile for it with given sides, one path search of the exact generator
/// ([`exact::bounded_dp`], every threshold open) and no refinement. For the exact generator this
/// bounds what [`generate`] reaches from above: it starts from that colouring (k >= 4) or
/// enumerates every colouring (k <= 3), and only ever lowers the error.
pub struct Screen {
    problem: Problem,
    /// `cell_error(cell, tuple)` of the patch, whatever the sides.
    err: Vec<Vec<u32>>,
}

impl Screen {
    /// The screen of a k x k `patch` under weight set `weights` (the cells' errors, once for all
    /// sides).
    pub fn new(set: &TileSet, k: usize, patch: &[f64], weights: Weights) -> Self {
        let problem = Problem::new(set, &Request { k, sides: [0; 4], patch, weights });
        let err = problem.cell_errors();
        Screen { problem, err }
    }

    /// The Eq. 1 error (the scale of [`Generated::error`]) of the least-sum colouring with the
    /// sides of `frontier` (a tile of this screen's size).
    pub fn error(&self, frontier: &Frontier) -> f64 {
        let p = &self.problem;
        let steps = exact::Steps::on(&frontier.0, &self.err);
        let (_, cells) = exact::bounded_dp(&steps, u32::MAX).expect("every side tuple has a colouring");
        p.error(&cells) as f64 / error_scale(p.k)
    }
}

/// The moves of the exact generator's path search over a k x k tile with given sides, whatever
/// its cells cost: built once per side tuple for the screens of many patches ([`Screen::error`]).
pub struct Frontier(std::sync::Arc<exact::Frontier>);

impl Frontier {
    pub fn new(set: &TileSet, k: usize, sides: [u8; 4]) -> Self {
        Frontier(exact::Frontier::shared(k, set.colors(), sides))
    }
}

/// Whether every internal edge of a colouring matches and its boundary carries the sides.
pub fn is_consistent(cells: &[[u8; 4]], k: usize, sides: [u8; 4]) -> bool {
    (0..k).all(|i| {
        (0..k).all(|j| {
            let t = cells[i * k + j];
            (i > 0 || t[0] == sides[0])
                && (j + 1 < k || t[1] == sides[1])
                && (i + 1 < k || t[2] == sides[2])
                && (j > 0 || t[3] == sides[3])
                && (j + 1 == k || t[1] == cells[i * k + j + 1][3])
                && (i + 1 == k || t[2] == cells[(i + 1) * k + j][0])
        })
    })
}

/// The internal colouring of a k x k tile with `n` colours and sides `sides` (north, east, south,
/// west) that minimises a sum of per-cell costs, `cost[cell][tuple index]` (row-major cells,
/// tuple index as [`crate::tileset::BoundaryClasses::index`]): exact, by the exact generator's
/// dynamic programme over the cells. Any costs, e.g. a cell error summed over many patches.
pub fn least_cost_colouring(k: usize, n: usize, sides: [u8; 4], cost: &[Vec<u32>]) -> Vec<[u8; 4]> {
    exact::bounded_dp(&exact::Steps::new(k, n, sides, cost), u32::MAX).expect("every side tuple has a colouring").1
}
