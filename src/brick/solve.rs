//! Deciding and solving (section 4), component by component, in time linear in the cells:
//!
//! 1. A depth-first traversal looks for a cycle (`Dfs`). Without one the component is a tree,
//!    solved or refuted by the condition propagation of Lemma 15 (`tree`).
//! 2. With a chordless cycle U, everything else is tiled from the leaves of a spanning forest
//!    rooted at U (Lemma 9, `sequential`), then U by Lemma 12
//!    (`cycle`). By Theorem 13 such a component is always solvable.
//!
//! On a torus a cycle may run straight round it without a corner; then a cycle with a corner is
//! looked for among the traversal's other cycles, and failing that `torus` decides
//! a component with one such cycle, and an exact `search` one with several.

use std::fmt;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use super::board::Board;
use super::condition::Condition;
use super::cycle::{chordless_with_corner, cycle_sides, has_corner, tile_cycle};
use super::grid::{FREE, Grid};
use super::search::{Searched, search};
use super::sequential::tile_towards_roots;
use super::tiles::BrickTiles;
use super::tileset::Permissive;
use super::torus::tile_straight_ring;
use super::traverse::{ON_CYCLE, ROOT, SEEN_DFS, SEEN_TREE, Work};
use super::tree::{descend, propagate, tile_cell};

/// The shape of a connected component of the cells to be tiled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Contains a cycle with a corner: always solvable (Theorem 13).
    Cycle,
    /// A tree: solvable for some boundaries only (Theorem 13), decided by Lemma 15.
    Tree,
    /// Periodic boards only: its cycles all run straight round the torus; not always solvable.
    StraightCycles,
}

impl Shape {
    pub fn always_solvable(self) -> bool {
        self == Shape::Cycle
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    Solved,
    /// No tiling exists; `cell` is where the conditions conflict.
    NoTiling {
        cell: (usize, usize),
        reason: String,
    },
    /// A torus component with several straight cycles and no cycle with a corner, too large for
    /// the exact search.
    Unsupported(String),
}

/// What the solver found out about one connected component.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ComponentReport {
    /// Components are numbered from 0 in the order of their first cell, row by row.
    pub index: usize,
    pub first_cell: (usize, usize),
    pub cells: usize,
    pub shape: Shape,
    pub outcome: Outcome,
}

impl ComponentReport {
    fn describe(&self) -> String {
        let (x, y) = self.first_cell;
        let plural = if self.cells == 1 { "" } else { "s" };
        let shape = match self.shape {
            Shape::Cycle => "contains a cycle, always solvable (Theorem 13)",
            Shape::Tree => "a tree, solvable for some boundaries only (Theorem 13)",
            Shape::StraightCycles => "its cycles all run straight round the torus, not always solvable",
        };
        format!("component {} (from cell ({x}, {y}), {} cell{plural}): {shape}", self.index, self.cells)
    }
}

impl fmt::Display for ComponentReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())?;
        match &self.outcome {
            Outcome::Solved => write!(f, "; tiled"),
            Outcome::NoTiling { cell: (cx, cy), reason } => {
                write!(f, "; no tiling exists: at cell ({cx}, {cy}) {reason}")
            }
            Outcome::Unsupported(why) => write!(f, "; not decided: {why}"),
        }
    }
}

/// A board that was not tiled: the first component that could not be, and how many more.
#[derive(Clone, Debug, Error)]
pub struct Unsolved {
    pub component: ComponentReport,
    pub others: usize,
}

impl fmt::Display for Unsolved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let component = self.component.describe();
        match &self.component.outcome {
            Outcome::NoTiling { cell: (cx, cy), reason } => {
                write!(f, "no tiling exists: in {component}, at cell ({cx}, {cy}) {reason}")?
            }
            Outcome::Unsupported(why) => write!(f, "{component}: not decided: {why}")?,
            Outcome::Solved => write!(f, "{component}: tiled")?,
        }
        match self.others {
            0 => Ok(()),
            n => write!(f, " (and {n} more component{} cannot be tiled)", if n == 1 { "" } else { "s" }),
        }
    }
}

impl Unsolved {
    /// Whether it is proved that no tiling exists (rather than left undecided).
    pub fn proved(&self) -> bool {
        matches!(self.component.outcome, Outcome::NoTiling { .. })
    }
}

/// Solves `board`: every free cell tiled, choices drawn from a generator seeded with `seed`.
pub fn solve(board: &Board, seed: u64) -> Result<Board, Unsolved> {
    let (grid, reports) = analyse(board, seed);
    let mut failed = reports.into_iter().filter(|r| r.outcome != Outcome::Solved);
    match failed.next() {
        None => Ok(board.with_tiling(grid)),
        Some(component) => Err(Unsolved { component, others: failed.count() }),
    }
}

/// One report per component, as for `wangfab brick --check`.
pub fn check(board: &Board) -> Vec<ComponentReport> {
    analyse(board, 0).1
}

fn analyse(board: &Board, seed: u64) -> (Grid, Vec<ComponentReport>) {
    let grid = board.grid.clone();
    let work = Work::new(grid.len());
    let mut solver = Solver {
        grid,
        colors: board.colors(),
        tiles: BrickTiles::permissive(board.colors()),
        rng: ChaCha8Rng::seed_from_u64(seed),
        work,
    };
    let mut reports = Vec::new();
    for y in 0..board.rows() {
        for x in 0..board.cols() {
            let i = solver.grid.index(x, y);
            if solver.grid.kind[i] == FREE && solver.work.mark[i] & (SEEN_DFS | SEEN_TREE) == 0 {
                let (shape, cells, outcome) = solver.component(i);
                reports.push(ComponentReport { index: reports.len(), first_cell: (x, y), cells, shape, outcome });
            }
        }
    }
    (solver.grid, reports)
}

struct Solver {
    grid: Grid,
    colors: usize,
    tiles: Permissive<BrickTiles>,
    rng: ChaCha8Rng,
    work: Work,
}

impl Solver {
    fn component(&mut self, start: usize) -> (Shape, usize, Outcome) {
        let Work { mark, order, dfs, .. } = &mut self.work;
        dfs.start(&self.grid, mark, order, start);
        let Some((u, back)) = dfs.next_back_edges(&self.grid, mark, order) else {
            return self.tree();
        };
        let cycle = dfs.first_cycle(&self.grid, u, back);
        if has_corner(&cycle_sides(&self.grid, &cycle)) {
            (Shape::Cycle, self.cycle(&cycle), Outcome::Solved)
        } else {
            self.torus(u, back)
        }
    }

    /// Lemma 15 on a tree component, rooted at the traversal's first cell.
    fn tree(&mut self) -> (Shape, usize, Outcome) {
        self.work.conditions();
        let (grid, Work { mark, order, cond, .. }) = (&mut self.grid, &mut self.work);
        let root = order[0] as usize;
        propagate(grid, mark, &order[1..], cond);
        let outcome = match tile_cell(grid, mark, cond, root, self.colors, &mut self.rng) {
            Ok(()) => {
                descend(grid, mark, &order[1..], cond, self.colors, &mut self.rng);
                Outcome::Solved
            }
            Err(conds) => Outcome::NoTiling { cell: grid.coords(root), reason: describe(conds) },
        };
        (Shape::Tree, order.len(), outcome)
    }

    /// Lemma 9 towards the chordless cycle, then Lemma 12 on it; returns the component's size.
    fn cycle(&mut self, cycle: &[usize]) -> usize {
        let Work { mark, order, dfs, .. } = &mut self.work;
        for &z in cycle {
            mark[z] = (mark[z] & SEEN_DFS) | SEEN_TREE | ON_CYCLE | ROOT;
        }
        dfs.forest(&self.grid, mark, cycle, order);
        let leaves_first = order.iter().rev().map(|&i| i as usize);
        tile_towards_roots(&mut self.grid, leaves_first, mark, &self.tiles, &mut self.rng);
        tile_cycle(&mut self.grid, cycle, &self.tiles, self.colors, &mut self.rng);
        cycle.len() + order.len()
    }

    /// The first cycle of a torus component runs straight round it: go through the traversal's
    /// back edges for a cycle with a corner.
    fn torus(&mut self, mut u: usize, mut back: u8) -> (Shape, usize, Outcome) {
        let mut straight = Vec::new();
        let mut count = 0;
        loop {
            for side in (0..4).filter(|s| back >> s & 1 != 0) {
                let cycle = self.work.dfs.fundamental_cycle(self.grid.step(u, side));
                if has_corner(&cycle_sides(&self.grid, &cycle)) {
                    let cycle = chordless_with_corner(&self.grid, cycle);
                    return (Shape::Cycle, self.cycle(&cycle), Outcome::Solved);
                }
                count += 1;
                if straight.is_empty() {
                    straight = cycle;
                }
            }
            let Work { mark, order, dfs, .. } = &mut self.work;
            match dfs.next_back_edges(&self.grid, mark, order) {
                Some(next) => (u, back) = next,
                None => break,
            }
        }
        let cells = self.work.order.len();
        if count > 1 {
            let order: Vec<usize> = self.work.order.iter().map(|&i| i as usize).collect();
            let outcome = match search(&mut self.grid, &order, self.colors) {
                Searched::Solved => Outcome::Solved,
                Searched::NoTiling => Outcome::NoTiling {
                    cell: self.grid.coords(order[0]),
                    reason: format!(
                        "({count} cycles all run straight round the torus) an exhaustive search finds no tiling"
                    ),
                },
                Searched::GaveUp(why) => {
                    Outcome::Unsupported(format!("{count} cycles all run straight round the torus and {why}"))
                }
            };
            return (Shape::StraightCycles, cells, outcome);
        }
        let outcome = match tile_straight_ring(&mut self.grid, &mut self.work, &straight, self.colors, &mut self.rng) {
            Ok(()) => Outcome::Solved,
            Err(cell) => Outcome::NoTiling {
                cell: self.grid.coords(cell),
                reason: "the cycle running straight round the torus would have to change colour here and nowhere else"
                    .into(),
            },
        };
        (Shape::StraightCycles, cells, outcome)
    }
}

fn describe(conds: [Condition; 4]) -> String {
    let [e, n, w, s] = conds;
    format!("the conditions on its legs (east {e}, north {n}, west {w}, south {s}) admit no brick tile")
}
