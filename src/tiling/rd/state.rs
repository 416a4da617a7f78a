//! A rate-distortion tiling in progress: the unit-edge colours of the padded grid and the
//! combined pieces of every block, with the block step applied to it.

use rayon::prelude::*;

use super::block::{BlockProblem, BlockSolution, MAX_COLORS};
use super::cells::{CellTable, Padded};
use super::memo::Versions;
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

impl Tables<'_> {
    /// The versions of the piece tables (see [`super::memo::Versions`]).
    pub fn versions(&self) -> Versions {
        [self.two.map_or(0, |t| t.version), self.four.map_or(0, |t| t.version)]
    }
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
    pub fn error<'d>(&self, t: &Tables, densities: &(dyn Fn(&Piece) -> &'d [f32] + Sync)) -> f64 {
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
        let piece_error = |p: &Piece| {
            let d = densities(p);
            let mut e = 0.0;
            for i in 0..p.k {
                for j in 0..p.k {
                    e += (pad.target[(p.y + i) * pad.cols + p.x + j] - d[i * p.k + j]).abs() as f64;
                }
            }
            e
        };
        // Each block's pieces in parallel, summed in one fixed order.
        let blocks: Vec<Vec<f64>> = self.pieces.par_iter().map(|ps| ps.iter().map(piece_error).collect()).collect();
        let pieces: f64 = blocks.iter().flatten().sum();
        cells + pieces
    }

    /// One phase of block steps: every block in `blocks` is solved against the current state (they
    /// must be two blocks apart, so that none reads what another writes) and the results applied.
    /// Returns the blocks whose edges or pieces changed (a freed piece retiled or given other
    /// sides changes its block).
    ///
    /// The side a combined piece beyond the border turns to the block is free in the step, priced
    /// by the change of that piece's best error with the new side (see [`Freed`]); a solution that
    /// gives the side's unit edges more than one colour is replaced by the step with those held.
    pub fn block_phase(&mut self, t: &Tables, lambda: f32, blocks: &[usize]) -> Vec<usize> {
        let bs = t.pad.block;
        let memo = &t.pad.memo;
        memo.prepare(t.cells);
        let steps: Vec<Step> = blocks
            .par_iter()
            .map(|&b| {
                let (h, v) = self.local_edges(t.pad, b);
                let (problem, mut freed) = self.problem(t, b, true);
                let mut after = memo.solve(b, &problem.as_problem(t, lambda), &h, &v, Some(t.versions()));
                if !freed.iter().all(|f| f.holds(&after, bs)) {
                    let (held, _) = self.problem(t, b, false);
                    after = memo.solve(b, &held.as_problem(t, lambda), &h, &v, Some(t.versions()));
                    freed.clear();
                }
                let pieces = self.place(t, b, &after);
                Step { block: b, before: (h, v), after, freed, pieces }
            })
            .collect();
        let mut changed = Vec::new();
        for Step { block: b, before: (h, v), after, freed, pieces } in steps {
            if after.h != h || after.v != v || pieces != self.pieces[b] {
                changed.push(b);
            }
            let was: Vec<Piece> = freed.iter().map(|f| self.pieces[f.block][f.index]).collect();
            self.apply(t.pad, b, &after, pieces);
            for (f, p) in freed.into_iter().zip(was) {
                self.retile(t, f.block, f.index);
                // The piece's block changed too: its neighbours read the piece's sides and tile
                // (a tile as laid has one side tuple, so other sides are another tile or rotation).
                if self.pieces[f.block][f.index] != p {
                    changed.push(f.block);
                }
            }
        }
        changed
    }

    /// Lays the best allowed tile for the sides the edges now give piece `index` of block `block`.
    fn retile(&mut self, t: &Tables, block: usize, index: usize) {
        let p = self.pieces[block][index];
        let sides = tuple_index(t.colors, piece_sides(&self.edges, &p));
        let table = if p.k == 4 { t.four } else { t.two }.expect("a piece comes from a table");
        let c = table.candidate(t.pad, p.x / p.k, p.y / p.k, sides);
        self.pieces[block][index] = Piece { tile: c.tile, rotation: c.rotation, ..p };
    }

    /// The combined piece that covers cell (x, y), as (block, index in its list).
    fn piece_at(&self, pad: &Padded, x: usize, y: usize) -> Option<(usize, usize)> {
        let block = (y / pad.block) * (pad.cols / pad.block) + x / pad.block;
        let index =
            self.pieces[block].iter().position(|p| (p.x..p.x + p.k).contains(&x) && (p.y..p.y + p.k).contains(&y))?;
        Some((block, index))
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

    /// Gathers block `b`'s subproblem: cell errors (and which cells are real) and the unary costs
    /// of its border edges from the cells beyond; with `free`, also the sides of the combined
    /// pieces beyond that [`Freed`] allows (returned), else every combined piece's side is held.
    pub(super) fn problem(&self, t: &Tables, b: usize, free: bool) -> (OwnedProblem, Vec<Freed>) {
        let pad = t.pad;
        let (bs, n) = (pad.block, t.colors);
        let nt = n.pow(4);
        let (x0, y0) = block_origin(pad, b);
        // Appended cell by cell rather than allocated zeroed as a whole and written over (a
        // problem is gathered for every step).
        let mut cell = Vec::with_capacity(bs * bs * nt);
        let mut counted = vec![false; bs * bs];
        for y in 0..bs {
            for x in 0..bs {
                let (gx, gy) = (x0 + x, y0 + y);
                if pad.is_real(gx, gy) {
                    t.cells.extend_costs(pad.target[gy * pad.cols + gx], &mut cell);
                    counted[y * bs + x] = true;
                } else {
                    cell.resize(cell.len() + nt, 0.0);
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
        let mut freed = Vec::new();
        for side in (0..4).filter(|_| free) {
            for pos in (0..bs).step_by(2) {
                let Some((bx, by, their)) = beyond(pad, x0, y0, side, pos) else { continue };
                let Some((block, index)) = self.piece_at(pad, bx, by) else { continue };
                let p = self.pieces[block][index];
                // A piece that fills its block is freed only across the north and west borders, so
                // that of the two blocks of a phase beside it only one frees it; once, from its
                // first edge. A quadrant's piece borders one block of a phase.
                let whole = p.k == pad.block;
                if whole && !((side == 0 || side == 3) && pos == 0) {
                    continue;
                }
                let table = if p.k == 4 { t.four } else { t.two };
                let Some(table) = table else { continue };
                let mut sides = piece_sides(&self.edges, &p);
                let best = table.best(p.x / p.k, p.y / p.k);
                let now = best[tuple_index(n, sides)];
                if !now.is_finite() {
                    continue;
                }
                for c in 0..n {
                    sides[their] = c as u8;
                    let share = (best[tuple_index(n, sides)] - now) / p.k as f32;
                    for at in pos..pos + p.k {
                        unary[(side * bs + at) * MAX_COLORS + c] = share;
                    }
                }
                freed.push(Freed { side, pos, len: p.k, block, index });
            }
        }
        (OwnedProblem { cell, counted, unary, x0, y0 }, freed)
    }

    /// The unary cost of each colour on one border edge of the block at (x0, y0): the change of
    /// error of the elementary cell beyond it; fixed when a combined piece lies beyond; free at
    /// the grid's border and beyond phantoms.
    fn border_unary(&self, t: &Tables, x0: usize, y0: usize, side: usize, pos: usize, out: &mut [f32]) {
        let pad = t.pad;
        let n = t.colors;
        let Some((bx, by, their)) = beyond(pad, x0, y0, side, pos) else { return };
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

/// The cell beyond border edge `pos` of side `side` (north, east, south, west) of the block at
/// (x0, y0), and which of its sides that edge is; `None` at the grid's border.
fn beyond(pad: &Padded, x0: usize, y0: usize, side: usize, pos: usize) -> Option<(usize, usize, usize)> {
    let bs = pad.block;
    match side {
        0 => (y0 > 0).then(|| (x0 + pos, y0 - 1, 2)),
        1 => (x0 + bs < pad.cols).then(|| (x0 + bs, y0 + pos, 3)),
        2 => (y0 + bs < pad.rows).then(|| (x0 + pos, y0 + bs, 0)),
        _ => (x0 > 0).then(|| (x0 - 1, y0 + pos, 1)),
    }
}

/// The side colours (north, east, south, west) the edges give a combined piece.
pub(super) fn piece_sides(edges: &EdgeGrid, p: &Piece) -> [u8; 4] {
    let cols = edges.cols;
    [
        edges.h[p.y * cols + p.x],
        edges.v[p.y * (cols + 1) + p.x + p.k],
        edges.h[(p.y + p.k) * cols + p.x],
        edges.v[p.y * (cols + 1) + p.x],
    ]
}

/// One block's step in a phase (see [`State::block_phase`]): computed in parallel, applied in
/// order. `before` holds the block's local edges (h, v) as they were; `pieces`, the solution's
/// pieces with their tiles looked up.
struct Step {
    block: usize,
    before: (Vec<u8>, Vec<u8>),
    after: BlockSolution,
    freed: Vec<Freed>,
    pieces: Vec<Piece>,
}

/// A combined piece beyond a block whose side towards the block is free in the block step: its
/// k unit edges there, border edges `pos..pos + len` of `side`, each carry 1/k of the change of
/// the piece's best error when that side takes a colour. Exact when they all take one colour (a
/// solution that splits them is not used). A 2x2 piece in a quadrant of a 4x4 block borders only
/// one of the blocks a phase solves (those lie two apart in both directions), and a piece that
/// fills its block is freed only from the block east or south of it, so the phase's steps stay
/// independent.
pub(super) struct Freed {
    pub side: usize,
    pub pos: usize,
    pub len: usize,
    /// The piece: block and index in its list.
    pub block: usize,
    pub index: usize,
}

impl Freed {
    /// Whether the solution gives the piece's unit edges one colour.
    fn holds(&self, s: &BlockSolution, bs: usize) -> bool {
        let edge = |pos: usize| match self.side {
            0 => s.h[pos],
            1 => s.v[pos * (bs + 1) + bs],
            2 => s.h[bs * bs + pos],
            _ => s.v[pos * (bs + 1)],
        };
        (self.pos..self.pos + self.len).all(|at| edge(at) == edge(self.pos))
    }
}

/// The owned buffers of a [`BlockProblem`].
pub(super) struct OwnedProblem {
    pub cell: Vec<f32>,
    pub counted: Vec<bool>,
    pub unary: Vec<f32>,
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
        BlockProblem {
            n: t.colors,
            b: bs,
            lambda,
            cell: &self.cell,
            counted: &self.counted,
            unary: &self.unary,
            quad,
            whole,
        }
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
        let (owned, _) = self.problem(t, b, false);
        let mut problem = owned.as_problem(t, lambda);
        let (h, v) = self.local_edges(t.pad, b);
        // The quadrants' cell tables do not depend on the pieces' tables: the memo has them
        // from the descent, whichever tile is left out.
        let memo = &t.pad.memo;
        memo.prepare(t.cells);
        let Some(tile) = without else { return memo.solve(b, &problem, &h, &v, Some(t.versions())).cost };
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
        memo.solve(b, &problem, &h, &v, None).cost
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tileset::rotate;
    use crate::tiling::rd::engine::{Allowed, Engine};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Every combined piece's unit edges carry one colour per side, those of its tile as laid.
    fn assert_pieces_fit(engine: &Engine, s: &State) {
        let cols = s.edges.cols;
        for p in s.pieces.iter().flatten() {
            let k = p.k;
            let sides: [Vec<u8>; 4] = [
                (0..k).map(|i| s.edges.h[p.y * cols + p.x + i]).collect(),
                (0..k).map(|i| s.edges.v[(p.y + i) * (cols + 1) + p.x + k]).collect(),
                (0..k).map(|i| s.edges.h[(p.y + k) * cols + p.x + i]).collect(),
                (0..k).map(|i| s.edges.v[(p.y + i) * (cols + 1) + p.x]).collect(),
            ];
            for side in &sides {
                assert!(side.iter().all(|&c| c == side[0]), "piece at ({}, {}) has a mixed side", p.x, p.y);
            }
            let laid = rotate(engine.set.combined[p.tile].sides, p.rotation);
            assert_eq!(laid, [sides[0][0], sides[1][0], sides[2][0], sides[3][0]], "piece at ({}, {})", p.x, p.y);
        }
    }

    /// Block phases with the sides of the pieces beyond freed never raise the objective, always
    /// leave every piece fitting its edges and name every block whose pieces changed (those
    /// beyond retiled included), on random maps from tilings made at a high price (many
    /// combined pieces whose sides the lower price wants changed).
    #[test]
    fn block_phases_never_raise_the_objective_and_keep_pieces_whole() {
        let set = super::super::rcs_set();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..6 {
            // Blocks of 4 (sizes 1, 2, 4), and blocks of 2 where a 2x2 piece fills its block.
            let sizes: &[usize] = if case < 4 { &[1, 2, 4] } else { &[1, 2] };
            let map = super::super::smooth_map(&mut rng, 14 + case, 10 + 2 * case, (0.5, 0.4));
            let pad = Padded::new(&map, sizes.iter().copied().max().unwrap(), None);
            let engine = Engine::new(set.clone(), &pad, Allowed::all(&set), sizes);
            let mut s = engine.best_uniform().unwrap();
            engine.descend(&mut s, 2.0, &crate::tiling::Stop::default());
            let t = engine.tables();
            let across = pad.cols / pad.block;
            let blocks = across * (pad.rows / pad.block);
            for lambda in [0.2, 0.05, 0.01] {
                for _ in 0..3 {
                    for phase in 0..4 {
                        let chosen: Vec<usize> = (0..blocks)
                            .filter(|&b| (b % across) % 2 == phase % 2 && (b / across) % 2 == phase / 2)
                            .collect();
                        let before = engine.objective(&s, lambda);
                        let pieces = s.pieces.clone();
                        let changed = s.block_phase(&t, lambda, &chosen);
                        for b in (0..blocks).filter(|&b| s.pieces[b] != pieces[b]) {
                            assert!(changed.contains(&b), "case {case}, lambda {lambda}: block {b} changed unsaid");
                        }
                        let after = engine.objective(&s, lambda);
                        assert!(after <= before + 1e-3, "case {case}, lambda {lambda}: {before} -> {after}");
                        assert_pieces_fit(&engine, &s);
                    }
                }
            }
        }
    }
}
