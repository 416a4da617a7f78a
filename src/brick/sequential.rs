//! Lemma 9: with a K-sequentially permissive tile set, a cell with a free leg can always be tiled,
//! so a board reduces to any restriction G|_U that is always solvable. In practice (section 4,
//! steps 2-3) the cells outside U are tiled from the leaves of a spanning forest towards U.

use rand::{Rng, RngExt};

use super::grid::{Grid, NONE};
use super::tileset::{Permissive, Prototiles};
use super::traverse::parent_side;

/// Tiles `cells` in the given order. When a cell's turn comes its parent (the cell across its
/// parent side in `mark`) must still be untiled, so that leg is free: every other leg still free
/// gets a random colour and the parent leg is completed by Def. 7.
pub(crate) fn tile_towards_roots<T, R>(
    grid: &mut Grid,
    cells: impl Iterator<Item = usize>,
    mark: &[u8],
    tiles: &Permissive<T>,
    rng: &mut R,
) where
    T: Prototiles<4>,
    R: Rng,
{
    let colors = tiles.tiles().colors();
    for i in cells {
        let toward = parent_side(mark, i);
        let edges = grid.edge_indices(i);
        let mut legs = edges.map(|e| grid.edge[e]);
        for side in 0..4 {
            if side != toward && legs[side] == NONE {
                legs[side] = rng.random_range(0..colors) as u8;
                grid.edge[edges[side]] = legs[side];
            }
        }
        grid.edge[edges[toward]] = tiles.complete(legs, toward, rng);
    }
}
