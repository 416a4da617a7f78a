//! Lemma 15: the condition propagation on a tree-shaped board, from the leaves to a root (Fig. 11
//! at every cell), a check at the root, then colours back down (Fig. 12).
//!
//! The same two passes serve any spanning forest whose cells have no edges to each other besides
//! the forest's own: conditions flow towards the roots, and colours flow back once the roots' legs
//! are chosen.

use rand::Rng;

use super::condition::{Condition, infer, pick_tile};
use super::grid::{FREE, Grid, NONE, opposite};
use super::traverse::parent_side;

/// The conditions on the legs of cell `u`: `(c)` on a leg with a colour, the child's propagated
/// condition on a leg to a child, `(*)` on an unconstrained leg off the board (and on the leg to
/// the parent, which is not looked at).
pub(crate) fn leg_conditions(grid: &Grid, mark: &[u8], cond: &[u16], u: usize) -> [Condition; 4] {
    [0, 1, 2, 3].map(|side| {
        let color = grid.edge[grid.edge_index(u, side)];
        if color != NONE {
            return Condition::Is(color);
        }
        let v = grid.step(u, side);
        if grid.kind[v] == FREE && parent_side(mark, v) == opposite(side) {
            Condition::unpack(cond[v])
        } else {
            Condition::Any
        }
    })
}

/// From the leaves up: the condition on each cell's parent leg, inferred from its other legs.
/// `order` lists parents before children.
pub(crate) fn propagate(grid: &Grid, mark: &[u8], order: &[u32], cond: &mut [u16]) {
    for &u in order.iter().rev() {
        let u = u as usize;
        let conds = leg_conditions(grid, mark, cond, u);
        cond[u] = infer(conds, parent_side(mark, u)).pack();
    }
}

/// Tiles cell `u` to meet its leg conditions, or returns them if no brick tile does.
pub(crate) fn tile_cell<R: Rng>(
    grid: &mut Grid,
    mark: &[u8],
    cond: &[u16],
    u: usize,
    colors: usize,
    rng: &mut R,
) -> Result<(), [Condition; 4]> {
    let conds = leg_conditions(grid, mark, cond, u);
    let tile = pick_tile(conds, colors, rng).ok_or(conds)?;
    for (e, color) in grid.edge_indices(u).into_iter().zip(tile) {
        grid.edge[e] = color;
    }
    Ok(())
}

/// From the roots down: every cell of `order`, whose parent leg is coloured by now, gets a tile
/// meeting its children's conditions; by construction of [`infer`] one always exists.
pub(crate) fn descend<R: Rng>(grid: &mut Grid, mark: &[u8], order: &[u32], cond: &[u16], colors: usize, rng: &mut R) {
    for &u in order {
        tile_cell(grid, mark, cond, u as usize, colors, rng).expect("Lemma 15: inferred conditions always extend");
    }
}
