//! Periodic boards (Remark 3) bring cycles that Lemma 12 does not cover: a whole row or column
//! running straight round the torus, with no corner. On such a cycle every cell only passes its
//! colour on (`in = out`) or flips it (`in ≠ out`), so with #C ≥ 3 it can be coloured unless
//! exactly one cell flips. Theorem 13 fails there: such a component is not always solvable.
//!
//! This module solves exactly a component whose only cycle is such a straight one, the rest being
//! trees hanging off it: the trees' conditions are propagated onto the cycle (Lemma 15), which
//! says for each cycle cell whether it may pass, flip, or both.

use rand::Rng;

use super::condition::{Condition, can_differ, can_equal, pick};
use super::cycle::cycle_sides;
use super::grid::Grid;
use super::traverse::{ON_CYCLE, ROOT, SEEN_DFS, SEEN_TREE, Work};
use super::tree::{descend, leg_conditions, propagate, tile_cell};

/// Tiles a component made of the straight cycle `ring` and trees hanging off it, or names the cell
/// that would have to be the cycle's only flip.
pub(crate) fn tile_straight_ring<R: Rng>(
    grid: &mut Grid,
    work: &mut Work,
    ring: &[usize],
    colors: usize,
    rng: &mut R,
) -> Result<(), usize> {
    work.conditions();
    let Work { mark, order, cond, dfs } = work;
    for &z in ring {
        mark[z] = (mark[z] & SEEN_DFS) | SEEN_TREE | ON_CYCLE | ROOT;
    }
    dfs.forest(grid, mark, ring, order);
    propagate(grid, mark, order, cond);
    let sides = cycle_sides(grid, ring);
    // (may flip, may pass) for each cell, from the conditions on its two legs off the cycle.
    let options: Vec<(bool, bool)> = ring
        .iter()
        .zip(&sides)
        .map(|(&z, &(i, _))| {
            let conds = leg_conditions(grid, mark, cond, z);
            let (p, q) = (conds[(i + 1) & 3], conds[(i + 3) & 3]);
            (can_equal(p, q), can_differ(p, q))
        })
        .collect();
    let forced: Vec<usize> = (0..ring.len()).filter(|&k| options[k] == (true, false)).collect();
    let flexible = (0..ring.len()).find(|&k| options[k] == (true, true));
    let mut flips: Vec<bool> = options.iter().map(|&o| o == (true, false)).collect();
    match (forced.len(), flexible) {
        (1, None) => return Err(ring[forced[0]]),
        (1, Some(k)) => flips[k] = true,
        _ => {}
    }
    color_ring(grid, ring, &sides, &flips, colors, rng);
    for &z in ring {
        tile_cell(grid, mark, cond, z, colors, rng).expect("the cycle's flips were chosen to fit");
    }
    descend(grid, mark, order, cond, colors, rng);
    Ok(())
}

/// Colours the cycle's edges: equal across passing cells, different across flipping ones (never
/// exactly one flip here).
fn color_ring<R: Rng>(
    grid: &mut Grid,
    ring: &[usize],
    sides: &[(usize, usize)],
    flips: &[bool],
    colors: usize,
    rng: &mut R,
) {
    let l = ring.len();
    let any = |avoid: &[u8], rng: &mut R| pick(Condition::Any, avoid, colors, rng).expect("#C >= 3");
    let out_edges: Vec<usize> = (0..l).map(|k| grid.edge_index(ring[k], sides[k].1)).collect();
    let first = (0..l).find(|&k| flips[k]).unwrap_or(0);
    let last = (0..l).rev().map(|s| (first + s) % l).find(|&k| flips[k]).unwrap_or(first);
    let start = any(&[], rng);
    let mut color = start;
    grid.edge[out_edges[first]] = start;
    for s in 1..l {
        let k = (first + s) % l;
        if flips[k] {
            color = if k == last { any(&[color, start], rng) } else { any(&[color], rng) };
        }
        grid.edge[out_edges[k]] = color;
    }
}
