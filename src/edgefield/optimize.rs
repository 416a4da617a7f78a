//! Global single-scale optimiser: block-coordinate descent with exact strip moves.
//!
//! The objective, the sum over cells of |target - density(class of its 4 edges)|, is a Markov
//! random field whose variables are the unit edges. Given every other edge, the vertical edges of
//! one row form a chain (each cell sees its west and east edge), and each cell's south edge hangs
//! off that chain as a leaf (it also touches only the cell below, whose other edges are fixed):
//! dynamic programming minimises the whole strip exactly in O(cols n^3). Strips two rows apart
//! share no cost term, so the even rows run in parallel, then the odd ones; columns likewise. Each
//! move is exact, so the error never increases; sweeps repeat until they stop paying.
//!
//! A strip's table reads each active cell's costs once per move; a cell that is inactive, like the
//! neighbour its leaf touches, costs nothing wherever its fixed edges allow, and its chain step
//! needs neither a table nor a cost lookup (most cells, once the larger tiles are placed).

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
/// `n` states each. Cell i of chain `lane` is `t.steps[i * lanes + lane]`: its cost given
/// variable i = a and variable i + 1 = b (see [`Step`]). Writes variable i of chain `lane` to
/// `out[i * lanes + lane]`. Ties go to the lowest state, so results are deterministic.
fn solve_chains(len: usize, lanes: usize, n: usize, t: &StripTables, back: &mut Vec<u8>, out: &mut [u8]) {
    back.clear();
    back.resize(len * lanes * n, 0);
    let mut dp = vec![[0f32; 8]; lanes];
    for i in 0..len {
        for (lane, d) in dp.iter_mut().enumerate() {
            let cell = (i * lanes + lane) * n;
            let bp = &mut back[cell..][..n];
            let mut next = [f32::INFINITY; 8];
            match t.steps[i * lanes + lane] {
                Step::Table(at) => {
                    let costs = &t.cost[at..][..n * n];
                    for a in 0..n {
                        for b in 0..n {
                            let v = d[a] + costs[a * n + b];
                            if v < next[b] {
                                next[b] = v;
                                bp[b] = a as u8;
                            }
                        }
                    }
                }
                // What the table loop gives for costs of 0 on the allowed pairs and infinity
                // elsewhere: the least allowed d[a] (the lowest a on ties) for each allowed b.
                Step::Idle { from, to, .. } => {
                    let (mut least, mut arg) = (f32::INFINITY, 0);
                    for a in (0..n).filter(|&a| from & (1 << a) != 0) {
                        if d[a] < least {
                            (least, arg) = (d[a], a as u8);
                        }
                    }
                    for b in (0..n).filter(|&b| to & (1 << b) != 0 && least < f32::INFINITY) {
                        (next[b], bp[b]) = (least, arg);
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

/// One cell of a strip's chain.
#[derive(Clone, Copy)]
enum Step {
    /// Its tables start at this offset in [`StripTables::cost`] and [`StripTables::leaf`].
    Table(usize),
    /// An inactive cell whose leaf neighbour is inactive too (or absent): the chain variables a,
    /// b cost nothing when bit a of `from` and bit b of `to` are set (its fixed edges allow them),
    /// infinity otherwise, and the leaf is `leaf` (the lowest colour its fixed edge allows).
    Idle { from: u8, to: u8, leaf: u8 },
}

/// Per-cell tables of a strip move: `cost[a * n + b]`, the cell's error for chain variables a, b
/// with its leaf edge at its best, plus the cost the leaf adds to the neighbour beyond it; and
/// that best leaf colour in `leaf[a * n + b]`; idle cells without tables (see [`Step`]).
struct StripTables {
    cost: Vec<f32>,
    leaf: Vec<u8>,
    steps: Vec<Step>,
}

impl StripTables {
    fn new(cells: usize, n: usize) -> Self {
        StripTables {
            cost: Vec::with_capacity(cells * n * n),
            leaf: Vec::with_capacity(cells * n * n),
            steps: Vec::with_capacity(cells),
        }
    }

    /// The best leaf colour of cell `i` (its index in [`Self::steps`]) for chain variables a, b.
    fn leaf_of(&self, n: usize, i: usize, a: usize, b: usize) -> u8 {
        match self.steps[i] {
            Step::Table(at) => self.leaf[at + a * n + b],
            Step::Idle { from, to, leaf } => {
                if from & (1 << a) != 0 && to & (1 << b) != 0 {
                    leaf
                } else {
                    0
                }
            }
        }
    }

    /// Appends one cell: `own[(a * n + b) * n + s]` is the cell's error, `beyond[s]` the
    /// neighbour's.
    fn push(&mut self, n: usize, beyond: &[f32; 8], own: &[f32]) {
        self.steps.push(Step::Table(self.cost.len()));
        for ab in own.chunks_exact(n).take(n * n) {
            let (mut best, mut arg) = (f32::INFINITY, 0);
            for (s, (&e, &b)) in ab.iter().zip(beyond).enumerate() {
                let e = e + b;
                if e < best {
                    (best, arg) = (e, s as u8);
                }
            }
            self.cost.push(best);
            self.leaf.push(arg);
        }
    }

    /// What [`Self::push`] would append for an inactive cell whose leaf neighbour is inactive too
    /// (or absent), as a [`Step::Idle`], without a table: each colouring of its edges `dirs` (as
    /// in [`CellAt::costs3`], the fourth at `value`) that its fixed edges allow costs nothing with
    /// the leaf at its lowest allowed colour, every other is infinite. (The grid keeps the
    /// constraints, so the neighbour allows just the leaf colours the shared edge does.)
    fn push_idle<C: CellCost>(&mut self, cell: &CellAt<C>, dirs: [usize; 4], value: u8) {
        let open = cell.colours(dirs[3]).contains(&(value as usize));
        let mask = |d: usize| if open { cell.colours(d).fold(0u8, |m, x| m | 1 << x) } else { 0 };
        let leaf = cell.colours(dirs[2]).start as u8;
        self.steps.push(Step::Idle { from: mask(dirs[0]), to: mask(dirs[1]), leaf });
    }
}

/// The error of a cell for each of its edge tuples (tuple index as in
/// the tile set's boundary classes); the tilers' objective is its sum over active cells.
pub trait CellCost: Sync {
    fn cost(&self, c: usize, r: usize, tuple: usize) -> f32;

    /// [`Self::cost`] of every tuple of cell (c, r) into `out` (colours^4 long), for the strip
    /// moves, which read many of a cell's tuples.
    fn costs(&self, c: usize, r: usize, out: &mut [f32]) {
        for (tuple, o) in out.iter_mut().enumerate() {
            *o = self.cost(c, r, tuple);
        }
    }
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

    /// The colours edge `d` (0 north, 1 east, 2 south, 3 west) may take: all, or its fixed one.
    fn colours(&self, d: usize) -> std::ops::Range<usize> {
        match self.fixed[d] {
            FREE => 0..self.n,
            f => f as usize..f as usize + 1,
        }
    }

    /// [`Self::get`] for every colouring of three edges, the fourth at `value`: edges `dirs`
    /// (0 north, 1 east, 2 south, 3 west; the fourth last) at x, y, z go to
    /// `out[(x * n + y) * n + z]`. The cell's costs are read once, through `scratch` (colours^4).
    fn costs3(&self, dirs: [usize; 4], value: u8, scratch: &mut [f32], out: &mut [f32]) {
        let n = self.n;
        let out = &mut out[..n * n * n];
        out.fill(f32::INFINITY);
        if !self.colours(dirs[3]).contains(&(value as usize)) {
            return;
        }
        // A direction's weight in the tuple index (north * n^3 + east * n^2 + south * n + west).
        let weight = [n * n * n, n * n, n, 1];
        let base = value as usize * weight[dirs[3]];
        let [wx, wy, wz] = [0, 1, 2].map(|i| weight[dirs[i]]);
        if self.active {
            self.cost.costs(self.c, self.r, scratch);
        }
        for x in self.colours(dirs[0]) {
            for y in self.colours(dirs[1]) {
                for z in self.colours(dirs[2]) {
                    out[(x * n + y) * n + z] = if self.active { scratch[base + x * wx + y * wy + z * wz] } else { 0.0 };
                }
            }
        }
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
    let (mut scratch, mut own) = (vec![0f32; n.pow(4)], vec![0f32; n.pow(3)]);
    // West a, east b, south s; the north edge is the row above's.
    let dirs = [3, 1, 2, 0];
    for c in 0..cols {
        let (cell, no) = (k.at(c, r), g.h[r * cols + c]);
        let below_cell = (r + 1 < rows).then(|| k.at(c, r + 1));
        if !cell.active && below_cell.as_ref().is_none_or(|b| !b.active) {
            t.push_idle(&cell, dirs, no);
            continue;
        }
        let mut below = [0f32; 8];
        if let Some(b) = below_cell {
            let vb = (r + 1) * (cols + 1) + c;
            let (e, so, w) = (g.v[vb + 1], g.h[(r + 2) * cols + c], g.v[vb]);
            (0..n).for_each(|s| below[s] = b.get(s as u8, e, so, w));
        }
        cell.costs3(dirs, no, &mut scratch, &mut own);
        t.push(n, &below, &own);
    }
    let mut v = vec![0u8; cols + 1];
    solve_chains(cols, 1, n, &t, back, &mut v);
    let south = (0..cols).map(|c| t.leaf_of(n, c, v[c] as usize, v[c + 1] as usize)).collect();
    (v, south)
}

/// Column strip move for the columns `c0 + 2 * lane` (lane < lanes): the horizontal edges of each
/// column (a chain) with the east edges of its cells (leaves, also seen by the cell to the right).
/// Returns the new horizontal edges `[(rows + 1) x lanes]` and east edges `[rows x lanes]`.
fn column_strips<C: CellCost>(k: &Costs<C>, g: &EdgeGrid, c0: usize, lanes: usize, back: &mut Vec<u8>) -> StripEdges {
    let (cols, rows, n) = (g.cols, g.rows, k.n);
    let mut t = StripTables::new(rows * lanes, n);
    let (mut scratch, mut own) = (vec![0f32; n.pow(4)], vec![0f32; n.pow(3)]);
    // North a, south b, east e; the west edge is the column to the left's.
    let dirs = [0, 2, 1, 3];
    for r in 0..rows {
        for lane in 0..lanes {
            let c = c0 + 2 * lane;
            let vr = r * (cols + 1) + c;
            let (cell, w) = (k.at(c, r), g.v[vr]);
            let right_cell = (c + 1 < cols).then(|| k.at(c + 1, r));
            if !cell.active && right_cell.as_ref().is_none_or(|x| !x.active) {
                t.push_idle(&cell, dirs, w);
                continue;
            }
            let mut right = [0f32; 8];
            if let Some(x) = right_cell {
                let (no, e, so) = (g.h[r * cols + c + 1], g.v[vr + 2], g.h[(r + 1) * cols + c + 1]);
                (0..n).for_each(|s| right[s] = x.get(no, e, so, s as u8));
            }
            cell.costs3(dirs, w, &mut scratch, &mut own);
            t.push(n, &right, &own);
        }
    }
    let mut h = vec![0u8; (rows + 1) * lanes];
    solve_chains(rows, lanes, n, &t, back, &mut h);
    let mut east = vec![0u8; rows * lanes];
    for r in 0..rows {
        for lane in 0..lanes {
            let (a, b) = (h[r * lanes + lane] as usize, h[(r + 1) * lanes + lane] as usize);
            east[r * lanes + lane] = t.leaf_of(n, r * lanes + lane, a, b);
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

#[cfg(test)]
mod tests {
    use super::*;

    const N: usize = 3;

    /// Costs from a table, `table[(r * cols + c) * 81 + tuple]`.
    struct Table {
        cols: usize,
        table: Vec<f32>,
    }

    impl CellCost for Table {
        fn cost(&self, c: usize, r: usize, tuple: usize) -> f32 {
            self.table[(r * self.cols + c) * N.pow(4) + tuple]
        }
    }

    /// A cell's error written out from the definitions, not through the optimiser's lookups:
    /// infinite where an edge differs from a fixed one, nothing for an inactive cell.
    fn error(t: &Table, k: &Constraints, g: &EdgeGrid, c: usize, r: usize) -> f32 {
        let (edges, fixed) = (g.tuple(c, r), k.fixed.tuple(c, r));
        if edges.iter().zip(fixed).any(|(&e, f)| f != FREE && f != e) {
            return f32::INFINITY;
        }
        if !k.active[r * g.cols + c] {
            return 0.0;
        }
        t.cost(c, r, edges.iter().fold(0, |a, &e| a * N + e as usize))
    }

    /// The least error of the cells `cells` over every colouring of the edges `slots` (true: an
    /// index into `h`, false: into `v`), the other edges as in `g`.
    fn brute_force(t: &Table, k: &Constraints, g: &EdgeGrid, slots: &[(bool, usize)], cells: &[(usize, usize)]) -> f32 {
        let mut g = g.clone();
        (0..N.pow(slots.len() as u32))
            .map(|code| {
                for (d, &(horizontal, i)) in slots.iter().enumerate() {
                    let colour = ((code / N.pow(d as u32)) % N) as u8;
                    if horizontal { g.h[i] = colour } else { g.v[i] = colour }
                }
                cells.iter().map(|&(c, r)| error(t, k, &g, c, r)).sum::<f32>()
            })
            .fold(f32::INFINITY, f32::min)
    }

    proptest::proptest! {
        /// Each strip move, inactive cells and fixed edges included, finds the least error of
        /// the cells it touches over its edges, the others held (brute force over every
        /// colouring of a strip's edges, 3 colours, up to 3 x 3 cells, small integer costs so that
        /// ties are common).
        #[test]
        fn every_strip_move_is_exact(
            cols in 1usize..4,
            rows in 1usize..4,
            seed in proptest::collection::vec(0u8..255, 9 * 81 + 9 + 2 * 24),
        ) {
            let cells = cols * rows;
            let table = Table { cols, table: seed[..cells * 81].iter().map(|&x| (x % 5) as f32).collect() };
            let active: Vec<bool> = seed[9 * 81..][..cells].iter().map(|&x| x % 3 != 0).collect();
            // A start grid, and about half of its edges fixed to its colours.
            let mut start = EdgeGrid::new(cols, rows);
            let mut fixed = EdgeGrid::new(cols, rows);
            let bits = &seed[9 * 81 + 9..];
            for (i, (s, f)) in start.h.iter_mut().chain(start.v.iter_mut()).zip(fixed.h.iter_mut().chain(fixed.v.iter_mut())).enumerate() {
                *s = bits[i] % N as u8;
                *f = if bits[i] / 128 == 0 { *s } else { FREE };
            }
            let k = Constraints { active, fixed };
            let costs = Costs { cost: &table, n: N, constraints: Some(&k), active_rows: vec![true; rows], active_cols: vec![true; cols] };
            let mut back = Vec::new();
            for r in 0..rows {
                let (v, south) = row_strip(&costs, &start, r, &mut back);
                let mut g = start.clone();
                g.v[r * (cols + 1)..][..cols + 1].copy_from_slice(&v);
                g.h[(r + 1) * cols..][..cols].copy_from_slice(&south);
                let touched: Vec<(usize, usize)> = (r..(r + 2).min(rows)).flat_map(|r| (0..cols).map(move |c| (c, r))).collect();
                let slots: Vec<(bool, usize)> =
                    (0..=cols).map(|c| (false, r * (cols + 1) + c)).chain((0..cols).map(|c| (true, (r + 1) * cols + c))).collect();
                let found: f32 = touched.iter().map(|&(c, r)| error(&table, &k, &g, c, r)).sum();
                proptest::prop_assert_eq!(found, brute_force(&table, &k, &start, &slots, &touched), "row {}", r);
            }
            for c0 in 0..2.min(cols) {
                let lanes = (cols - c0).div_ceil(2);
                let (h, east) = column_strips(&costs, &start, c0, lanes, &mut back);
                for lane in 0..lanes {
                    let c = c0 + 2 * lane;
                    let mut g = start.clone();
                    (0..=rows).for_each(|r| g.h[r * cols + c] = h[r * lanes + lane]);
                    (0..rows).for_each(|r| g.v[r * (cols + 1) + c + 1] = east[r * lanes + lane]);
                    let touched: Vec<(usize, usize)> = (c..(c + 2).min(cols)).flat_map(|c| (0..rows).map(move |r| (c, r))).collect();
                    let slots: Vec<(bool, usize)> =
                        (0..=rows).map(|r| (true, r * cols + c)).chain((0..rows).map(|r| (false, r * (cols + 1) + c + 1))).collect();
                    let found: f32 = touched.iter().map(|&(c, r)| error(&table, &k, &g, c, r)).sum();
                    proptest::prop_assert_eq!(found, brute_force(&table, &k, &start, &slots, &touched), "column {}", c);
                }
            }
        }
    }
}
