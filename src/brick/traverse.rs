//! Traversals of the free cells, with explicit stacks and queues so that no recursion grows with
//! the board (16 million cells must not overflow a stack).
//!
//! - [`Dfs`]: the depth-first traversal of section 4, step 1, reporting back edges as it enters
//!   cells. Back edges are looked for when a cell is entered, before any of its children, so the
//!   first one found closes a cycle without chords (see [`Dfs::first_cycle`]).
//! - [`Dfs::forest`]: a spanning forest grown from given roots (the cycle of Lemma 9's reduction).

use super::grid::{FREE, Grid, opposite};

/// Per-cell marks: the side towards the parent in the current spanning tree, and flags.
pub(crate) const PARENT: u8 = 0b111;
pub(crate) const ROOT: u8 = 4;
pub(crate) const SEEN_DFS: u8 = 8;
pub(crate) const SEEN_TREE: u8 = 16;
pub(crate) const ON_CYCLE: u8 = 32;

#[inline]
pub(crate) fn parent_side(mark: &[u8], i: usize) -> usize {
    (mark[i] & PARENT) as usize
}

/// The solver's working memory, O(cells): marks, the current component's cells in traversal
/// order, the Lemma 15 conditions, and the traversal stack.
#[derive(Default)]
pub(crate) struct Work {
    pub(crate) mark: Vec<u8>,
    pub(crate) order: Vec<u32>,
    /// Condition on each cell's parent leg (allocated at the first tree).
    pub(crate) cond: Vec<u16>,
    pub(crate) dfs: Dfs,
}

impl Work {
    pub(crate) fn new(cells: usize) -> Work {
        Work { mark: vec![0; cells], ..Work::default() }
    }

    /// The condition array, allocated on first use.
    pub(crate) fn conditions(&mut self) {
        if self.cond.is_empty() {
            self.cond = vec![0; self.mark.len()];
        }
    }
}

/// Iterative depth-first search; the stack is the path from the root to the current cell.
#[derive(Default)]
pub(crate) struct Dfs {
    /// (cell, next side to try)
    stack: Vec<(u32, u8)>,
}

impl Dfs {
    /// Starts a traversal at `root`, appending entered cells to `order` (a pre-order).
    pub(crate) fn start(&mut self, grid: &Grid, mark: &mut [u8], order: &mut Vec<u32>, root: usize) {
        self.stack.clear();
        order.clear();
        self.enter(grid, mark, order, root, ROOT);
    }

    /// Enters `v` and returns the mask of sides along which it has back edges: visited
    /// neighbours other than its parent, which are all ancestors since `v` has no descendants yet.
    fn enter(&mut self, grid: &Grid, mark: &mut [u8], order: &mut Vec<u32>, v: usize, parent: u8) -> u8 {
        mark[v] = SEEN_DFS | parent;
        order.push(v as u32);
        self.stack.push((v as u32, 0));
        let mut back = 0;
        for side in 0..4 {
            let w = grid.step(v, side);
            if side as u8 != parent && grid.kind[w] == FREE && mark[w] & SEEN_DFS != 0 {
                back |= 1 << side;
            }
        }
        back
    }

    /// Runs on to the next cell entered with back edges: `(cell, mask of back-edge sides)`;
    /// `None` once the component is exhausted.
    pub(crate) fn next_back_edges(
        &mut self,
        grid: &Grid,
        mark: &mut [u8],
        order: &mut Vec<u32>,
    ) -> Option<(usize, u8)> {
        while let Some(top) = self.stack.last_mut() {
            if top.1 == 4 {
                self.stack.pop();
                continue;
            }
            let (u, side) = (top.0 as usize, top.1 as usize);
            top.1 += 1;
            let v = grid.step(u, side);
            if grid.kind[v] != FREE || mark[v] & SEEN_DFS != 0 {
                continue;
            }
            let back = self.enter(grid, mark, order, v, opposite(side) as u8);
            if back != 0 {
                return Some((v, back));
            }
        }
        None
    }

    /// The cycle closed by the back edge from the current top cell `u` to its ancestor `a`: the
    /// stack from `a` up to `u`.
    pub(crate) fn fundamental_cycle(&self, a: usize) -> Vec<usize> {
        let pos = self.stack.iter().rposition(|f| f.0 as usize == a).expect("a back edge leads to an ancestor");
        self.stack[pos..].iter().map(|f| f.0 as usize).collect()
    }

    /// For the first cell entered with back edges (`back` as returned), the cycle through its
    /// deepest back-edge ancestor. It has no chord: a chord would be a back edge of a cell entered
    /// earlier, or of `u` to a deeper ancestor.
    pub(crate) fn first_cycle(&self, grid: &Grid, u: usize, back: u8) -> Vec<usize> {
        let ends: Vec<usize> = (0..4).filter(|s| back >> s & 1 != 0).map(|s| grid.step(u, s)).collect();
        let pos =
            self.stack.iter().rposition(|f| ends.contains(&(f.0 as usize))).expect("back edges lead to ancestors");
        self.stack[pos..].iter().map(|f| f.0 as usize).collect()
    }
}

/// Sides in the order a spanning forest tries them: east, south, west, north, so that in open
/// areas it snakes along the rows and stays in cache.
const SNAKE: [usize; 4] = [0, 3, 2, 1];

impl Dfs {
    /// Grows a depth-first spanning forest of the free cells reachable from `roots` (already
    /// marked [`SEEN_TREE`]): every cell reached gets the side towards the cell it was reached
    /// from, and is appended to `order`, so parents come before children.
    pub(crate) fn forest(&mut self, grid: &Grid, mark: &mut [u8], roots: &[usize], order: &mut Vec<u32>) {
        order.clear();
        for &root in roots {
            self.stack.clear();
            self.stack.push((root as u32, 0));
            while let Some(top) = self.stack.last_mut() {
                if top.1 == 4 {
                    self.stack.pop();
                    continue;
                }
                let (u, side) = (top.0 as usize, SNAKE[top.1 as usize]);
                top.1 += 1;
                let v = grid.step(u, side);
                if grid.kind[v] == FREE && mark[v] & SEEN_TREE == 0 {
                    mark[v] = (mark[v] & SEEN_DFS) | SEEN_TREE | opposite(side) as u8;
                    order.push(v as u32);
                    self.stack.push((v as u32, 0));
                }
            }
        }
    }
}
