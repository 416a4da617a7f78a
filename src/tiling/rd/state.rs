//! A rate-distortion tiling in progress: the unit-edge colours of the padded grid and the
//! combined pieces of every block, with the block step applied to it.

use rayon::prelude::*;

use super::block::{BlockProblem, BlockSolution, MAX_COLORS, solve};
use super::cells::{CellTable, Padded};
use super::pieces::PieceTable;
use crate::tiling::EdgeGrid;

/// A combined piece: a tile of `set.combined` in one rotation, top-left cell (x, y).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Piece {
    pub x: usize,
    pub y: usize,
    pub k: usize,
    pub tile: usize,
    pub rotation: u8,
}

/// The tables a block step reads: cell errors and the piece tables of sizes 2 and 4.
pub struct Tables<'a> {
    pub pad: &'a Padded,
    pub cells: &'a CellTable,
    pub two: Option<&'a PieceTable>,
    pub four: Option<&'a PieceTable>,
    pub colors: usize,
}

/// The tiling (see the module docs).
#[derive(Clone)]
pub struct State {
    pub edges: EdgeGrid,
    /// The combined pieces of each block, blocks row-major.
    pub pieces: Vec<Vec<Piece>>,
    /// Whether each padded cell lies under a combined piece.
    pub large: Vec<bool>,
}

impl State {
    /// Every cell elementary, with the edges of `start` (padded grid size).
    pub fn elementary(start: EdgeGrid, blocks: usize) -> Self {
        let cells = start.cols * start.rows;
        State { edges: start, pieces: vec![Vec::new(); blocks], large: vec![false; cells] }
    }

    /// Pieces in the plan (combined pieces and real elementary cells).
    pub fn pieces_count(&self, pad: &Padded) -> usize {
        let combined: usize = self.pieces.iter().map(Vec::len).sum();
        let cells = (0..pad.real_rows)
            .map(|r| (0..pad.real_cols).filter(|&c| !self.large[r * pad.cols + c]).count())
            .sum::<usize>();
        combined + cells
    }

    /// Total cell error of the real cells (elementary cells at their nearest allowed variant).
    pub fn error(&self, t: &Tables, densities: &dyn Fn(&Piece) -> Vec<f32>) -> f64 {
        let pad = t.pad;
        let n = t.colors;
        let cells: f64 = (0..pad.real_rows)
            .into_par_iter()
            .map(|r| {
                (0..pad.real_cols)
                    .filter(|&c| !self.large[r * pad.cols + c])
                    .map(|c| t.cells.cost(pad.target[r * pad.cols + c], tuple_index(n, self.edges.tuple(c, r))) as f64)
                    .sum::<f64>()
            })
            .sum();
        let pieces: f64 = self
            .pieces
            .iter()
            .flatten()
            .map(|p| {
                let d = densities(p);
                let mut e = 0.0;
                for i in 0..p.k {
                    for j in 0..p.k {
                        e += (pad.target[(p.y + i) * pad.cols + p.x + j] - d[i * p.k + j]).abs() as f64;
                    }
                }
                e
            })
            .sum();
        cells + pieces
    }

    /// One phase of block steps: every block in `blocks` is solved against the current state (they
    /// must be two blocks apart, so that none reads what another writes) and the results applied.
    /// Returns the blocks whose edges or pieces changed.
    pub fn block_phase(&mut self, t: &Tables, lambda: f32, blocks: &[usize]) -> Vec<usize> {
        let solutions: Vec<(usize, BlockSolution, BlockSolution)> = blocks
            .par_iter()
            .map(|&b| {
                let (h, v) = self.local_edges(t.pad, b);
                let problem = self.problem(t, lambda, b);
                let before = BlockSolution { cost: 0.0, pieces: Vec::new(), h: h.clone(), v: v.clone() };
                (b, before, solve(&problem.as_problem(t, lambda), &h, &v))
            })
            .collect();
        let mut changed = Vec::new();
        for (b, before, after) in solutions {
            let pieces = self.place(t, b, &after);
            if after.h != before.h || after.v != before.v || pieces != self.pieces[b] {
                changed.push(b);
            }
            self.apply(t.pad, b, &after, pieces);
        }
        changed
    }

    /// The block's edges in the local layout of [`BlockProblem`].
    fn local_edges(&self, pad: &Padded, b: usize) -> (Vec<u8>, Vec<u8>) {
        let bs = pad.block;
        let (x0, y0) = block_origin(pad, b);
        let g = &self.edges;
        let h = (0..=bs).flat_map(|y| (0..bs).map(move |x| g.h[(y0 + y) * g.cols + x0 + x])).collect();
        let v = (0..bs).flat_map(|y| (0..=bs).map(move |x| g.v[(y0 + y) * (g.cols + 1) + x0 + x])).collect();
        (h, v)
    }

    /// The pieces of a solution, with their tiles looked up.
    fn place(&self, t: &Tables, b: usize, s: &BlockSolution) -> Vec<Piece> {
        let (x0, y0) = block_origin(t.pad, b);
        s.pieces
            .iter()
            .map(|&(x, y, k, tuple)| {
                let table = if k == 4 { t.four } else { t.two }.expect("a piece comes from a table");
                let (gx, gy) = (x0 + x, y0 + y);
                let c = table.candidate(t.pad, gx / k, gy / k, tuple);
                Piece { x: gx, y: gy, k, tile: c.tile, rotation: c.rotation }
            })
            .collect()
    }

    fn apply(&mut self, pad: &Padded, b: usize, s: &BlockSolution, pieces: Vec<Piece>) {
        let bs = pad.block;
        let (x0, y0) = block_origin(pad, b);
        let cols = self.edges.cols;
        for y in 0..=bs {
            for x in 0..bs {
                self.edges.h[(y0 + y) * cols + x0 + x] = s.h[y * bs + x];
            }
        }
        for y in 0..bs {
            for x in 0..=bs {
                self.edges.v[(y0 + y) * (cols + 1) + x0 + x] = s.v[y * (bs + 1) + x];
            }
        }
        for y in y0..y0 + bs {
            self.large[y * cols + x0..][..bs].fill(false);
        }
        for p in &pieces {
            for y in p.y..p.y + p.k {
                self.large[y * cols + p.x..][..p.k].fill(true);
            }
        }
        self.pieces[b] = pieces;
    }

    /// Gathers block `b`'s subproblem: cell errors (+ lambda on real cells) and the unary costs
    /// of its border edges from the cells beyond.
    fn problem(&self, t: &Tables, lambda: f32, b: usize) -> OwnedProblem {
        let pad = t.pad;
        let (bs, n) = (pad.block, t.colors);
        let nt = n.pow(4);
        let (x0, y0) = block_origin(pad, b);
        let mut cell = vec![0f32; bs * bs * nt];
        for y in 0..bs {
            for x in 0..bs {
                let (gx, gy) = (x0 + x, y0 + y);
                if pad.is_real(gx, gy) {
                    let target = pad.target[gy * pad.cols + gx];
                    for (tuple, c) in cell[(y * bs + x) * nt..][..nt].iter_mut().enumerate() {
                        *c = t.cells.cost(target, tuple) + lambda;
                    }
                }
            }
        }
        let mut unary = vec![0f32; 4 * bs * MAX_COLORS];
        for side in 0..4 {
            for pos in 0..bs {
                let slot = &mut unary[(side * bs + pos) * MAX_COLORS..][..MAX_COLORS];
                self.border_unary(t, x0, y0, side, pos, slot);
            }
        }
        OwnedProblem { cell, unary, x0, y0 }
    }

    /// The unary cost of each colour on one border edge of the block at (x0, y0): the change of
    /// error of the elementary cell beyond it; fixed when a combined piece lies beyond; free at
    /// the grid's border and beyond phantoms.
    fn border_unary(&self, t: &Tables, x0: usize, y0: usize, side: usize, pos: usize, out: &mut [f32]) {
        let pad = t.pad;
        let bs = pad.block;
        let n = t.colors;
        // The cell beyond, and which of its sides the edge is.
        let beyond = match side {
            0 => (y0 > 0).then(|| (x0 + pos, y0 - 1, 2)),
            1 => (x0 + bs < pad.cols).then(|| (x0 + bs, y0 + pos, 3)),
            2 => (y0 + bs < pad.rows).then(|| (x0 + pos, y0 + bs, 0)),
            _ => (x0 > 0).then(|| (x0 - 1, y0 + pos, 1)),
        };
        let Some((bx, by, their)) = beyond else { return };
        if self.large[by * pad.cols + bx] {
            let current = self.edges.tuple(bx, by)[their];
            for (c, u) in out.iter_mut().enumerate().take(n) {
                *u = if c as u8 == current { 0.0 } else { f32::INFINITY };
            }
            return;
        }
        if !pad.is_real(bx, by) {
            return;
        }
        let target = pad.target[by * pad.cols + bx];
        let mut tuple = self.edges.tuple(bx, by);
        for (c, u) in out.iter_mut().enumerate().take(n) {
            tuple[their] = c as u8;
            *u = t.cells.cost(target, tuple_index(n, tuple));
        }
    }
}

/// The owned buffers of a [`BlockProblem`].
struct OwnedProblem {
    cell: Vec<f32>,
    unary: Vec<f32>,
    x0: usize,
    y0: usize,
}

impl OwnedProblem {
    fn as_problem<'a>(&'a self, t: &'a Tables, lambda: f32) -> BlockProblem<'a> {
        let bs = t.pad.block;
        let mut quad = [None; 4];
        if let Some(two) = t.two {
            for (q, slot) in quad.iter_mut().enumerate().take((bs / 2) * (bs / 2)) {
                let (qx, qy) = (q % (bs / 2), q / (bs / 2));
                *slot = Some(two.best(self.x0 / 2 + qx, self.y0 / 2 + qy));
            }
        }
        let whole = if bs == 4 { t.four.map(|f| f.best(self.x0 / 4, self.y0 / 4)) } else { None };
        BlockProblem { n: t.colors, b: bs, lambda, cell: &self.cell, unary: &self.unary, quad, whole }
    }
}

/// Top-left cell of block `b`.
pub fn block_origin(pad: &Padded, b: usize) -> (usize, usize) {
    let across = pad.cols / pad.block;
    ((b % across) * pad.block, (b / across) * pad.block)
}

/// Index of an edge tuple for `n` colours (as [`crate::tileset::BoundaryClasses::index`]).
#[inline]
pub fn tuple_index(n: usize, t: [u8; 4]) -> usize {
    ((t[0] as usize * n + t[1] as usize) * n + t[2] as usize) * n + t[3] as usize
}

impl State {
    /// The optimum of block `b`'s subproblem against the current state, optionally without the
    /// combined tile `without` (the type budget's measure of what a tile is worth there).
    pub fn block_optimum(&self, t: &Tables, lambda: f32, b: usize, without: Option<usize>) -> f32 {
        let owned = self.problem(t, lambda, b);
        let mut problem = owned.as_problem(t, lambda);
        let (h, v) = self.local_edges(t.pad, b);
        let Some(tile) = without else { return solve(&problem, &h, &v).cost };
        let bs = t.pad.block;
        let quads: Vec<Vec<f32>> = match t.two {
            Some(two) => (0..(bs / 2) * (bs / 2))
                .map(|q| two.best_without(t.pad, owned.x0 / 2 + q % (bs / 2), owned.y0 / 2 + q / (bs / 2), tile))
                .collect(),
            None => Vec::new(),
        };
        let whole = match (bs, t.four) {
            (4, Some(four)) => Some(four.best_without(t.pad, owned.x0 / 4, owned.y0 / 4, tile)),
            _ => None,
        };
        for (slot, q) in problem.quad.iter_mut().zip(&quads) {
            *slot = Some(q);
        }
        problem.whole = whole.as_deref();
        solve(&problem, &h, &v).cost
    }
}
