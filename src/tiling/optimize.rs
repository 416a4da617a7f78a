//! Global single-scale optimiser: block-coordinate descent with exact chains.
//!
//! The objective, the sum over cells of |target - density(class of its 4 edges)|, is a Markov
//! random field whose variables are the unit edges. With all vertical edges fixed, the horizontal
//! edges of one column form a chain (cell r depends on the edges above and below it only), which
//! dynamic programming minimises exactly; likewise the vertical edges of a row once the horizontal
//! ones are fixed. Alternating the two passes never increases the error; all columns (rows) are
//! independent and run in parallel. Seeded perturbation rounds then escape local minima.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::EdgeGrid;
use crate::density::DensityMap;
use crate::tileset::TileSet;

#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// Row + column passes at most per descent.
    pub max_sweeps: usize,
    /// Perturb-and-descend rounds after the first descent (iterated local search).
    pub perturb_rounds: usize,
    /// Fraction of edges recoloured at random in a perturbation.
    pub perturb_fraction: f64,
    pub seed: u64,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        OptimizeOptions { max_sweeps: 40, perturb_rounds: 3, perturb_fraction: 0.03, seed: 0 }
    }
}

/// Exact minimisation of a chain of `len` cells over `len + 1` variables with `n` states:
/// `cost(i, a, b)` is the error of cell i given variable i = a and variable i + 1 = b. Ties go to
/// the lowest state, so the result is deterministic.
fn solve_chain(len: usize, n: usize, cost: impl Fn(usize, usize, usize) -> f32, back: &mut Vec<u8>, out: &mut [u8]) {
    back.clear();
    back.resize(len * n, 0);
    let mut dp = [0f32; 8];
    for i in 0..len {
        let mut next = [f32::INFINITY; 8];
        for b in 0..n {
            for a in 0..n {
                let v = dp[a] + cost(i, a, b);
                if v < next[b] {
                    next[b] = v;
                    back[i * n + b] = a as u8;
                }
            }
        }
        dp = next;
    }
    let mut s = (0..n).fold(0, |best, s| if dp[s] < dp[best] { s } else { best });
    out[len] = s as u8;
    for i in (0..len).rev() {
        s = back[i * n + s] as usize;
        out[i] = s as u8;
    }
}

/// One column pass (horizontal edges) and one row pass (vertical edges).
fn sweep(dens: &[f32], n: usize, map: &DensityMap, g: &mut EdgeGrid, ht: &mut [u8]) {
    let (cols, rows) = (g.cols, g.rows);
    let idx = |no: usize, e: usize, s: usize, w: usize| ((no * n + e) * n + s) * n + w;
    for r in 0..=rows {
        for c in 0..cols {
            ht[c * (rows + 1) + r] = g.h[r * cols + c];
        }
    }
    let v = &g.v;
    ht.par_chunks_mut(rows + 1).enumerate().for_each_init(Vec::new, |back, (c, col)| {
        let cost = |r: usize, a: usize, b: usize| {
            let vr = r * (cols + 1) + c;
            (map.density[r * cols + c] - dens[idx(a, v[vr + 1] as usize, b, v[vr] as usize)]).abs()
        };
        solve_chain(rows, n, cost, back, col);
    });
    for r in 0..=rows {
        for c in 0..cols {
            g.h[r * cols + c] = ht[c * (rows + 1) + r];
        }
    }
    let h = &g.h;
    g.v.par_chunks_mut(cols + 1).enumerate().for_each_init(Vec::new, |back, (r, row)| {
        let cost = |c: usize, a: usize, b: usize| {
            let no = h[r * cols + c] as usize;
            let so = h[(r + 1) * cols + c] as usize;
            (map.density[r * cols + c] - dens[idx(no, b, so, a)]).abs()
        };
        solve_chain(cols, n, cost, back, row);
    });
}

/// Descends from `g` until a sweep no longer lowers the total error.
fn descend(set: &TileSet, dens: &[f32], map: &DensityMap, g: &mut EdgeGrid, max_sweeps: usize) -> f64 {
    let mut ht = vec![0u8; (g.rows + 1) * g.cols];
    let mut err = g.total_error(set, map);
    for _ in 0..max_sweeps {
        sweep(dens, set.colors(), map, g, &mut ht);
        let next = g.total_error(set, map);
        let improved = next < err - 1e-9 * (1.0 + err);
        err = next;
        if !improved {
            break;
        }
    }
    err
}

/// Minimises the total cell error starting from `start` (e.g. the scanline tiling).
pub fn optimize(set: &TileSet, map: &DensityMap, start: EdgeGrid, opts: &OptimizeOptions) -> EdgeGrid {
    let n = set.colors();
    let dens: Vec<f32> = (0..n.pow(4)).map(|i| set.tuple_density(i) as f32).collect();
    let mut best = start;
    let mut best_err = descend(set, &dens, map, &mut best, opts.max_sweeps);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    for _ in 0..opts.perturb_rounds {
        let mut g = best.clone();
        for e in g.h.iter_mut().chain(g.v.iter_mut()) {
            if rng.random_bool(opts.perturb_fraction) {
                *e = rng.random_range(0..n as u8);
            }
        }
        let err = descend(set, &dens, map, &mut g, opts.max_sweeps);
        if err < best_err {
            (best, best_err) = (g, err);
        }
    }
    best
}
