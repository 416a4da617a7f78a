//! Global single-scale optimiser: block-coordinate descent with exact strip moves.
//!
//! The objective, the sum over cells of |target - density(class of its 4 edges)|, is a Markov
//! random field whose variables are the unit edges. Given every other edge, the vertical edges of
//! one row form a chain (each cell sees its west and east edge), and each cell's south edge hangs
//! off that chain as a leaf (it also touches only the cell below, whose other edges are fixed):
//! dynamic programming minimises the whole strip exactly in O(cols n^3). Strips two rows apart
//! share no cost term, so the even rows run in parallel, then the odd ones; columns likewise. Each
//! move is exact, so the error never increases; sweeps repeat until they stop paying.

use rayon::prelude::*;

use super::EdgeGrid;

#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// Sweeps (row and column strip moves) at most.
    pub max_sweeps: usize,
    /// Stop once a sweep lowers the total error by less than this fraction of it.
    pub min_gain: f64,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        OptimizeOptions { max_sweeps: 30, min_gain: 1e-3 }
    }
}

/// Columns whose chains one task solves together: each row of the block is read contiguously.
const COLUMN_BLOCK: usize = 32;

/// Exact minimisation of `lanes` independent chains of `len` cells over `len + 1` variables with
/// `n` states each. `table[(i * lanes + lane) * n * n + a * n + b]` is the cost of cell i of chain
/// `lane` given variable i = a and variable i + 1 = b. Writes variable i of chain `lane` to
/// `out[i * lanes + lane]`. Ties go to the lowest state, so results are deterministic.
fn solve_chains(len: usize, lanes: usize, n: usize, table: &[f32], back: &mut Vec<u8>, out: &mut [u8]) {
    back.clear();
    back.resize(len * lanes * n, 0);
    let mut dp = vec![[0f32; 8]; lanes];
    for i in 0..len {
        for (lane, d) in dp.iter_mut().enumerate() {
            let cell = (i * lanes + lane) * n;
            let costs = &table[cell * n..][..n * n];
            let bp = &mut back[cell..][..n];
            let mut next = [f32::INFINITY; 8];
            for a in 0..n {
                for b in 0..n {
                    let v = d[a] + costs[a * n + b];
                    if v < next[b] {
                        next[b] = v;
                        bp[b] = a as u8;
                    }
                }
            }
            *d = next;
        }
    }
    for (lane, d) in dp.iter().enumerate() {
        let mut s = (0..n).fold(0, |best, s| if d[s] < d[best] { s } else { best });
        out[len * lanes + lane] = s as u8;
        for i in (0..len).rev() {
            s = back[(i * lanes + lane) * n + s] as usize;
            out[i * lanes + lane] = s as u8;
        }
    }
}

/// Per-cell tables of a strip move: `cost[a * n + b]`, the cell's error for chain variables a, b
/// with its leaf edge at its best, plus the cost the leaf adds to the neighbour beyond it; and
/// that best leaf colour in `leaf[a * n + b]`.
struct StripTables {
    cost: Vec<f32>,
    leaf: Vec<u8>,
}

impl StripTables {
    fn new(cells: usize, n: usize) -> Self {
        StripTables { cost: Vec::with_capacity(cells * n * n), leaf: Vec::with_capacity(cells * n * n) }
    }

    /// Appends one cell: `own(a, b, s)` is the cell's error, `beyond[s]` the neighbour's.
    fn push(&mut self, n: usize, beyond: &[f32; 8], own: impl Fn(u8, u8, u8) -> f32) {
        for a in 0..n as u8 {
            for b in 0..n as u8 {
                let (mut best, mut arg) = (f32::INFINITY, 0);
                for s in 0..n as u8 {
                    let e = own(a, b, s) + beyond[s as usize];
                    if e < best {
                        (best, arg) = (e, s);
                    }
                }
                self.cost.push(best);
                self.leaf.push(arg);
            }
        }
    }
}

/// The error of a cell for each of its edge tuples (tuple index as in
/// the tile set's boundary classes); the tilers' objective is its sum over active cells.
pub trait CellCost: Sync {
    fn cost(&self, c: usize, r: usize, tuple: usize) -> f32;
}

/// Marks an edge of [`Constraints::fixed`] that the optimiser may choose.
pub const FREE: u8 = u8::MAX;

/// Restrictions of a partial tiling: cells already covered by larger tiles are inactive (they
/// cost nothing) and the unit edges on those tiles' boundaries are fixed.
pub struct Constraints {
    /// Per cell, row-major.
    pub active: Vec<bool>,
    /// Fixed edge colours, [`FREE`] where the optimiser chooses.
    pub fixed: EdgeGrid,
}

/// The objective's lookups with its constraints: an edge tuple that contradicts a fixed edge
/// costs infinity, an inactive cell nothing.
struct Costs<'a, C: CellCost> {
    cost: &'a C,
    n: usize,
    constraints: Option<&'a Constraints>,
    /// Whether each row / column holds an active cell: strips over inactive cells only are
    /// skipped (everything there costs nothing).
    active_rows: Vec<bool>,
    active_cols: Vec<bool>,
}

/// One cell's lookups, its constraints read once for the many edge tuples a strip move tries.
struct CellAt<'k, C: CellCost> {
    cost: &'k C,
    n: usize,
    c: usize,
    r: usize,
    /// Fixed edges (north, east, south, west), [`FREE`] where the optimiser chooses.
    fixed: [u8; 4],
    active: bool,
}

impl<C: CellCost> CellAt<'_, C> {
    #[inline]
    fn get(&self, no: u8, e: u8, so: u8, w: u8) -> f32 {
        let clash = |f: u8, x: u8| f != FREE && f != x;
        let [fno, fe, fso, fw] = self.fixed;
        if clash(fno, no) || clash(fe, e) || clash(fso, so) || clash(fw, w) {
            return f32::INFINITY;
        }
        if !self.active {
            return 0.0;
        }
        let n = self.n;
        self.cost.cost(self.c, self.r, ((no as usize * n + e as usize) * n + so as usize) * n + w as usize)
    }
}

impl<C: CellCost> Costs<'_, C> {
    #[inline]
    fn at(&self, c: usize, r: usize) -> CellAt<'_, C> {
        let (fixed, active) = match self.constraints {
            Some(k) => (k.fixed.tuple(c, r), k.active[r * k.fixed.cols + c]),
            None => ([FREE; 4], true),
        };
        CellAt { cost: self.cost, n: self.n, c, r, fixed, active }
    }

    /// The objective: the sum of the active cells' errors.
    fn total(&self, g: &EdgeGrid) -> f64 {
        (0..g.rows)
            .into_par_iter()
            .map(|r| {
                (0..g.cols)
                    .map(|c| {
                        let [no, e, so, w] = g.tuple(c, r);
                        self.at(c, r).get(no, e, so, w) as f64
                    })
                    .sum::<f64>()
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }
}

/// New edges of a strip move: (chain edges, leaf edges).
type StripEdges = (Vec<u8>, Vec<u8>);

/// Row strip move for row `r`: the vertical edges of the row (a chain) together with the south
/// edges of its cells (each a leaf hanging off one chain cell, also seen by the cell below),
/// minimised exactly given every other edge. Returns (new vertical edges, new south edges).
fn row_strip<C: CellCost>(k: &Costs<C>, g: &EdgeGrid, r: usize, back: &mut Vec<u8>) -> StripEdges {
    let (cols, rows, n) = (g.cols, g.rows, k.n);
    let mut t = StripTables::new(cols, n);
    for c in 0..cols {
        let mut below = [0f32; 8];
        if r + 1 < rows {
            let vb = (r + 1) * (cols + 1) + c;
            let (e, so, w) = (g.v[vb + 1], g.h[(r + 2) * cols + c], g.v[vb]);
            let cell = k.at(c, r + 1);
            (0..n).for_each(|s| below[s] = cell.get(s as u8, e, so, w));
        }
        let no = g.h[r * cols + c];
        let cell = k.at(c, r);
        t.push(n, &below, |a, b, s| cell.get(no, b, s, a));
    }
    let mut v = vec![0u8; cols + 1];
    solve_chains(cols, 1, n, &t.cost, back, &mut v);
    let south = (0..cols).map(|c| t.leaf[c * n * n + v[c] as usize * n + v[c + 1] as usize]).collect();
    (v, south)
}

/// Column strip move for the columns `c0 + 2 * lane` (lane < lanes): the horizontal edges of each
/// column (a chain) with the east edges of its cells (leaves, also seen by the cell to the right).
/// Returns the new horizontal edges `[(rows + 1) x lanes]` and east edges `[rows x lanes]`.
fn column_strips<C: CellCost>(k: &Costs<C>, g: &EdgeGrid, c0: usize, lanes: usize, back: &mut Vec<u8>) -> StripEdges {
    let (cols, rows, n) = (g.cols, g.rows, k.n);
    let mut t = StripTables::new(rows * lanes, n);
    for r in 0..rows {
        for lane in 0..lanes {
            let c = c0 + 2 * lane;
            let vr = r * (cols + 1) + c;
            let mut right = [0f32; 8];
            if c + 1 < cols {
                let (no, e, so) = (g.h[r * cols + c + 1], g.v[vr + 2], g.h[(r + 1) * cols + c + 1]);
                let cell = k.at(c + 1, r);
                (0..n).for_each(|s| right[s] = cell.get(no, e, so, s as u8));
            }
            let w = g.v[vr];
            let cell = k.at(c, r);
            t.push(n, &right, |a, b, e| cell.get(a, e, b, w));
        }
    }
    let mut h = vec![0u8; (rows + 1) * lanes];
    solve_chains(rows, lanes, n, &t.cost, back, &mut h);
    let mut east = vec![0u8; rows * lanes];
    for r in 0..rows {
        for lane in 0..lanes {
            let (a, b) = (h[r * lanes + lane] as usize, h[(r + 1) * lanes + lane] as usize);
            east[r * lanes + lane] = t.leaf[(r * lanes + lane) * n * n + a * n + b];
        }
    }
    (h, east)
}

/// One sweep: row strips on even rows, then odd rows (strips two apart share no cost term, so
/// each phase runs in parallel), then column strips likewise. Never increases the total error.
fn sweep<C: CellCost>(k: &Costs<C>, g: &mut EdgeGrid) {
    let (cols, rows) = (g.cols, g.rows);
    for parity in 0..2 {
        let strips: Vec<(usize, StripEdges)> = (parity..rows)
            .step_by(2)
            .filter(|&r| k.active_rows[r] || (r + 1 < rows && k.active_rows[r + 1]))
            .collect::<Vec<_>>()
            .into_par_iter()
            .map_init(Vec::new, |back, r| (r, row_strip(k, g, r, back)))
            .collect();
        for (r, (v, south)) in strips {
            g.v[r * (cols + 1)..][..cols + 1].copy_from_slice(&v);
            g.h[(r + 1) * cols..][..cols].copy_from_slice(&south);
        }
    }
    for parity in 0..2 {
        let span = 2 * COLUMN_BLOCK;
        let blocks: Vec<(usize, usize, StripEdges)> = (0..cols.div_ceil(span))
            .filter_map(|b| {
                let c0 = b * span + parity;
                let lanes = cols.saturating_sub(c0).div_ceil(2).min(COLUMN_BLOCK);
                let active = (c0..(c0 + 2 * lanes).min(cols)).any(|c| k.active_cols[c]);
                (c0 < cols && active).then_some((c0, lanes))
            })
            .collect::<Vec<_>>()
            .into_par_iter()
            .map_init(Vec::new, |back, (c0, lanes)| (c0, lanes, column_strips(k, g, c0, lanes, back)))
            .collect();
        for (c0, lanes, (h, east)) in blocks {
            for lane in 0..lanes {
                let c = c0 + 2 * lane;
                for r in 0..=rows {
                    g.h[r * cols + c] = h[r * lanes + lane];
                }
                for r in 0..rows {
                    g.v[r * (cols + 1) + c + 1] = east[r * lanes + lane];
                }
            }
        }
    }
}

/// Minimises the total cell error of `cost` over the edge colours, starting from `start` (which
/// must respect `constraints`), sweeping until a sweep gains less than `min_gain` (relative).
pub fn optimize_edges<C: CellCost>(
    cost: &C,
    colors: usize,
    constraints: Option<&Constraints>,
    start: EdgeGrid,
    opts: &OptimizeOptions,
) -> EdgeGrid {
    let (cols, rows) = (start.cols, start.rows);
    let (mut active_rows, mut active_cols) = (vec![constraints.is_none(); rows], vec![constraints.is_none(); cols]);
    if let Some(c) = constraints {
        for (cell, _) in c.active.iter().enumerate().filter(|(_, a)| **a) {
            active_rows[cell / cols] = true;
            active_cols[cell % cols] = true;
        }
    }
    let k = Costs { cost, n: colors, constraints, active_rows, active_cols };
    let mut g = start;
    let mut err = k.total(&g);
    for _ in 0..opts.max_sweeps {
        sweep(&k, &mut g);
        let next = k.total(&g);
        let gain = err - next;
        err = next;
        if gain <= opts.min_gain * next {
            break;
        }
    }
    g
}
