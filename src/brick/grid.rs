//! The square grid board of Def. 11 as the solver stores it: one kind byte per cell and one colour
//! byte per edge (an edge is a leg shared by the two cells it joins, Def. 1).
//!
//! Cells live on a grid padded by one ring of border cells, so a neighbour is one add away. On a
//! plain board the border is off the board (it is part of the constrainer); on a periodic board
//! (Remark 3, a torus) a step onto the border wraps round to the opposite side.

/// Colour of an edge that has none yet: a free leg, or a leg off the board left unconstrained.
pub(crate) const NONE: u8 = u8::MAX;

/// Cell kinds.
pub(crate) const OFF: u8 = 0;
pub(crate) const FREE: u8 = 1;
pub(crate) const PLACED: u8 = 2;
/// Border cell of a periodic grid: stepping onto it wraps round.
const WRAP: u8 = 3;

/// Sides, in the order of the legs of a cell (section 2, Example 4): east, north, west, south.
pub(crate) const EAST: usize = 0;
pub(crate) const NORTH: usize = 1;
pub(crate) const WEST: usize = 2;
pub(crate) const SOUTH: usize = 3;

#[inline]
pub(crate) fn opposite(side: usize) -> usize {
    (side + 2) & 3
}

#[derive(Clone, Debug)]
pub(crate) struct Grid {
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    pub(crate) periodic: bool,
    stride: usize,
    /// Kind of every padded cell.
    pub(crate) kind: Vec<u8>,
    /// `edge[2 i]` is the east edge of padded cell `i`, `edge[2 i + 1]` its south edge.
    pub(crate) edge: Vec<u8>,
}

impl Grid {
    /// A grid with every cell off the board and every edge without colour.
    pub(crate) fn new(cols: usize, rows: usize, periodic: bool) -> Grid {
        let stride = cols + 2;
        let len = stride * (rows + 2);
        let mut kind = vec![OFF; len];
        if periodic {
            for y in 0..rows + 2 {
                for x in 0..stride {
                    if x == 0 || y == 0 || x == cols + 1 || y == rows + 1 {
                        kind[y * stride + x] = WRAP;
                    }
                }
            }
        }
        Grid { cols, rows, periodic, stride, kind, edge: vec![NONE; 2 * len] }
    }

    /// Number of padded cells: the size of per-cell working arrays.
    pub(crate) fn len(&self) -> usize {
        self.kind.len()
    }

    pub(crate) fn index(&self, x: usize, y: usize) -> usize {
        (y + 1) * self.stride + x + 1
    }

    pub(crate) fn coords(&self, i: usize) -> (usize, usize) {
        (i % self.stride - 1, i / self.stride - 1)
    }

    /// Padded indices of the cells of the grid, row by row.
    pub(crate) fn cells(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.rows).flat_map(move |y| (0..self.cols).map(move |x| self.index(x, y)))
    }

    /// The cell across `side` of cell `i`: a border cell off a plain board, wrapped on a torus.
    #[inline]
    pub(crate) fn step(&self, i: usize, side: usize) -> usize {
        let j = match side {
            EAST => i + 1,
            NORTH => i - self.stride,
            WEST => i - 1,
            _ => i + self.stride,
        };
        if self.kind[j] == WRAP { self.wrap(j) } else { j }
    }

    #[cold]
    fn wrap(&self, j: usize) -> usize {
        let (px, py) = (j % self.stride, j / self.stride);
        let px = if px == 0 {
            self.cols
        } else if px == self.cols + 1 {
            1
        } else {
            px
        };
        let py = if py == 0 {
            self.rows
        } else if py == self.rows + 1 {
            1
        } else {
            py
        };
        py * self.stride + px
    }

    /// Index into `edge` of the leg on `side` of cell `i`.
    #[inline]
    pub(crate) fn edge_index(&self, i: usize, side: usize) -> usize {
        match side {
            EAST => 2 * i,
            SOUTH => 2 * i + 1,
            WEST => 2 * self.step(i, WEST),
            _ => 2 * self.step(i, NORTH) + 1,
        }
    }

    #[inline]
    pub(crate) fn edge_indices(&self, i: usize) -> [usize; 4] {
        [EAST, NORTH, WEST, SOUTH].map(|side| self.edge_index(i, side))
    }

    /// Colours of the legs of cell `i` (east, north, west, south), [`NONE`] where not yet set.
    #[inline]
    pub(crate) fn legs(&self, i: usize) -> [u8; 4] {
        self.edge_indices(i).map(|e| self.edge[e])
    }

    /// The side of cell `i` that leads to its neighbour `j`.
    pub(crate) fn side_towards(&self, i: usize, j: usize) -> Option<usize> {
        (0..4).find(|&side| self.step(i, side) == j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torus_legs_alias_across_the_wrap() {
        let g = Grid::new(3, 4, true);
        let (a, b) = (g.index(0, 0), g.index(2, 0));
        assert_eq!(g.edge_index(a, WEST), g.edge_index(b, EAST));
        let (c, d) = (g.index(1, 0), g.index(1, 3));
        assert_eq!(g.edge_index(c, NORTH), g.edge_index(d, SOUTH));
        assert_eq!(g.step(a, WEST), b);
        assert_eq!(g.step(c, NORTH), d);
    }

    #[test]
    fn plain_legs_off_the_board_are_distinct() {
        let g = Grid::new(3, 1, false);
        let all: Vec<usize> = g.cells().flat_map(|i| g.edge_indices(i)).collect();
        let mut distinct = all.clone();
        distinct.sort();
        distinct.dedup();
        // 3 cells: 4 horizontal edges and 6 vertical ones.
        assert_eq!(distinct.len(), 10);
        assert_eq!(g.coords(g.index(2, 0)), (2, 0));
    }
}
