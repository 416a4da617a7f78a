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
//! neighbour its leaf touches, costs nothing wherever its fixed edges allow, and a run of such
//! cells is one chain step with neither a table nor a cost lookup (most cells, once the larger
//! tiles are placed: the runs cross them).
//!
//! A move that nothing it reads or writes has changed since it last ran would write what its
//! line holds, so it is skipped ([`StripMemo`]).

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

/// Exact minimisation of a chain of steps (cells or idle runs, `t.steps`) over one more variable
/// than steps, with `n` states each: step i costs what `t` gives for variable i = a and variable
/// i + 1 = b (see [`Step`]). Writes the variables to `out`. Ties go to the lowest state, so
/// results are deterministic.
fn solve_chain(n: usize, t: &StripTables, back: &mut Vec<u8>, out: &mut [u8]) {
    let len = t.steps.len();
    back.clear();
    back.resize(len * n, 0);
    let mut d = [0f32; 8];
    for (i, step) in t.steps.iter().enumerate() {
        let bp = &mut back[i * n..][..n];
        let mut next = [f32::INFINITY; 8];
        match *step {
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
            Step::Idle { from, to } => {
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
        d = next;
    }
    let mut s = (0..n).fold(0, |best, s| if d[s] < d[best] { s } else { best });
    out[len] = s as u8;
    for i in (0..len).rev() {
        s = back[i * n + s] as usize;
        out[i] = s as u8;
    }
}

/// One step of a strip's chain.
#[derive(Clone, Copy)]
enum Step {
    /// A cell whose tables start at this offset in [`StripTables::cost`] and [`StripTables::leaf`].
    Table(usize),
    /// A run of idle cells (see [`Span::Idle`]) as one step from its first chain variable to the
    /// one after its last cell: they cost nothing when bit a of `from` and bit b of `to` are set
    /// (the colours the two edges allow), infinity otherwise. Inside the run every edge costs
    /// nothing whatever its colour, and the run passes on the least allowed value unchanged, so
    /// the exact solution of its cells one by one is this step, with every edge inside the run
    /// at its lowest allowed colour (ties go to the lowest state).
    Idle { from: u8, to: u8 },
}

/// Per-step tables of a strip move: `cost[a * n + b]`, the cell's error for chain variables a, b
/// with its leaf edge at its best, plus the cost the leaf adds to the neighbour beyond it; and
/// that best leaf colour in `leaf[a * n + b]`; idle runs without tables (see [`Step`]).
struct StripTables {
    cost: Vec<f32>,
    leaf: Vec<u8>,
    steps: Vec<Step>,
}

impl StripTables {
    fn new(steps: usize, n: usize) -> Self {
        StripTables {
            cost: Vec::with_capacity(steps * n * n),
            leaf: Vec::with_capacity(steps * n * n),
            steps: Vec::with_capacity(steps),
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
}

/// A strip's cells in chain order, as the strip move steps over them.
#[derive(Clone, Copy)]
enum Span {
    /// A cell that is active, or whose leaf neighbour is: one table.
    Cell(usize),
    /// Cells `start..end`, each inactive with an inactive leaf neighbour (or none): they cost
    /// nothing wherever their fixed edges allow, one step in all. (The grid keeps the
    /// constraints, so the edges the move holds fit them.)
    Idle(usize, usize),
}

/// The spans of a strip of `len` cells whose cell at `p` is idle when `idle(p)`.
fn spans(len: usize, idle: impl Fn(usize) -> bool) -> Vec<Span> {
    let mut out = Vec::new();
    let mut p = 0;
    while p < len {
        if idle(p) {
            let start = p;
            while p < len && idle(p) {
                p += 1;
            }
            out.push(Span::Idle(start, p));
        } else {
            out.push(Span::Cell(p));
            p += 1;
        }
    }
    out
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
#[derive(Clone)]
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
        let fixed = self.constraints.map_or([FREE; 4], |k| k.fixed.tuple(c, r));
        CellAt { cost: self.cost, n: self.n, c, r, fixed, active: self.active(c, r) }
    }

    /// Whether cell (c, r) is active (costs its error).
    #[inline]
    fn active(&self, c: usize, r: usize) -> bool {
        self.constraints.is_none_or(|k| k.active[r * k.fixed.cols + c])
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

/// The line of cells of a strip move. Row r: its vertical edges form the chain (each cell sees
/// its west and east edge), and the south edge of each cell is a leaf hanging off it, also seen
/// by the cell below. Column c: its horizontal edges form the chain, the east edges are the
/// leaves, also seen by the cell to the right.
#[derive(Clone, Copy)]
enum Line {
    Row(usize),
    Column(usize),
}

impl Line {
    /// Cells along the line.
    fn len(self, g: &EdgeGrid) -> usize {
        match self {
            Line::Row(_) => g.cols,
            Line::Column(_) => g.rows,
        }
    }

    /// The cell at position `p` along the line.
    fn cell(self, p: usize) -> (usize, usize) {
        match self {
            Line::Row(r) => (p, r),
            Line::Column(c) => (c, p),
        }
    }

    /// The neighbour beyond the leaf edge of the cell at `p` (below, or to the right), if any.
    fn beyond(self, g: &EdgeGrid, p: usize) -> Option<(usize, usize)> {
        match self {
            Line::Row(r) => (r + 1 < g.rows).then_some((p, r + 1)),
            Line::Column(c) => (c + 1 < g.cols).then_some((c + 1, p)),
        }
    }

    /// A cell's edges as the move sees them (0 north, 1 east, 2 south, 3 west): the chain edge
    /// before it, the chain edge after it, its leaf, and the fourth, which the move holds.
    fn dirs(self) -> [usize; 4] {
        match self {
            Line::Row(_) => [3, 1, 2, 0],
            Line::Column(_) => [0, 2, 1, 3],
        }
    }
}

/// The strip move of `line`: its chain edges together with its leaf edges, minimised exactly
/// given every other edge. Returns (new chain edges, `len + 1`; new leaf edges, `len`).
fn strip<C: CellCost>(k: &Costs<C>, g: &EdgeGrid, line: Line, back: &mut Vec<u8>) -> StripEdges {
    let (len, n, dirs) = (line.len(g), k.n, line.dirs());
    let at = |p: usize| {
        let (c, r) = line.cell(p);
        k.at(c, r)
    };
    let idle = |p: usize| {
        let (c, r) = line.cell(p);
        !k.active(c, r) && line.beyond(g, p).is_none_or(|(c, r)| !k.active(c, r))
    };
    let spans = spans(len, idle);
    let mut t = StripTables::new(spans.len(), n);
    let (mut scratch, mut own) = (vec![0f32; n.pow(4)], vec![0f32; n.pow(3)]);
    let mask = |cell: &CellAt<C>, d: usize| cell.colours(d).fold(0u8, |m, x| m | 1 << x);
    for span in &spans {
        match *span {
            Span::Cell(p) => {
                let cell = at(p);
                let (c, r) = line.cell(p);
                let mut beyond = [0f32; 8];
                if let Some((bc, br)) = line.beyond(g, p) {
                    // The neighbour's edges, the one it shares with this cell's leaf at s.
                    let (neighbour, mut edges, shared) = (k.at(bc, br), g.tuple(bc, br), (dirs[2] + 2) % 4);
                    for (s, b) in beyond.iter_mut().enumerate().take(n) {
                        edges[shared] = s as u8;
                        let [no, e, so, w] = edges;
                        *b = neighbour.get(no, e, so, w);
                    }
                }
                cell.costs3(dirs, g.tuple(c, r)[dirs[3]], &mut scratch, &mut own);
                t.push(n, &beyond, &own);
            }
            Span::Idle(start, end) => {
                t.steps.push(Step::Idle { from: mask(&at(start), dirs[0]), to: mask(&at(end - 1), dirs[1]) })
            }
        }
    }
    let mut vars = vec![0u8; spans.len() + 1];
    solve_chain(n, &t, back, &mut vars);
    let (mut chain, mut leaves) = (vec![0u8; len + 1], vec![0u8; len]);
    chain[len] = vars[spans.len()];
    let mut table = 0;
    for (i, span) in spans.iter().enumerate() {
        match *span {
            Span::Cell(p) => {
                chain[p] = vars[i];
                leaves[p] = t.leaf[table + vars[i] as usize * n + vars[i + 1] as usize];
                table += n * n;
            }
            Span::Idle(start, end) => {
                chain[start] = vars[i];
                for p in start..end {
                    let cell = at(p);
                    if p > start {
                        chain[p] = cell.colours(dirs[0]).start as u8;
                    }
                    leaves[p] = cell.colours(dirs[2]).start as u8;
                }
            }
        }
    }
    (chain, leaves)
}

/// Writes a strip move's edges into `g`, marking in `memo` the moves each change concerns.
fn apply(g: &mut EdgeGrid, line: Line, (chain, leaves): StripEdges, memo: &mut StripMemo) {
    let cols = g.cols;
    let put = |slot: &mut u8, x: u8| std::mem::replace(slot, x) != x;
    match line {
        Line::Row(r) => {
            for (c, x) in chain.into_iter().enumerate() {
                if put(&mut g.v[r * (cols + 1) + c], x) {
                    memo.touch_v(c, r);
                }
            }
            for (c, x) in leaves.into_iter().enumerate() {
                if put(&mut g.h[(r + 1) * cols + c], x) {
                    memo.touch_h(c, r + 1);
                }
            }
        }
        Line::Column(c) => {
            for (r, x) in chain.into_iter().enumerate() {
                if put(&mut g.h[r * cols + c], x) {
                    memo.touch_h(c, r);
                }
            }
            for (r, x) in leaves.into_iter().enumerate() {
                if put(&mut g.v[r * (cols + 1) + c + 1], x) {
                    memo.touch_v(c + 1, r);
                }
            }
        }
    }
}

/// Which strip moves would change nothing: a move's result depends only on the edges, fixed
/// edges and active flags of its two lines of cells (see [`StripMemo::touch_h`]), so once it has
/// run and been written it stays *clean* until one of those changes, and a clean move is
/// skipped: in a fixed-lambda tiling of coins (100 x 100, lambda 0.02), 553 of 1585 moves, most
/// of them in a call's later sweeps. Exact for one cost function and grid size: between calls the
/// memo compares the grid and constraints with those it last saw, whatever changed them.
#[derive(Default)]
pub struct StripMemo {
    rows: Vec<bool>,
    columns: Vec<bool>,
    /// The edges and constraints at the end of the last call (`None`: no call yet).
    seen: Option<(EdgeGrid, Option<Constraints>)>,
}

impl StripMemo {
    fn clean(&self, line: Line) -> bool {
        match line {
            Line::Row(r) => self.rows[r],
            Line::Column(c) => self.columns[c],
        }
    }

    fn set_clean(&mut self, line: Line) {
        match line {
            Line::Row(r) => self.rows[r] = true,
            Line::Column(c) => self.columns[c] = true,
        }
    }

    fn dirty(lines: &mut [bool], from: usize, to: usize) {
        let end = (to + 1).min(lines.len());
        lines[from.min(end)..end].fill(false);
    }

    /// Horizontal edge (x, y) changed: the moves of rows y - 2 to y read or write it (row r's
    /// cells and the row of cells below them: horizontal edges r to r + 2), and those of columns
    /// x - 1 and x.
    fn touch_h(&mut self, x: usize, y: usize) {
        Self::dirty(&mut self.rows, y.saturating_sub(2), y);
        Self::dirty(&mut self.columns, x.saturating_sub(1), x);
    }

    /// Vertical edge (x, y) changed: rows y - 1 and y, columns x - 2 to x.
    fn touch_v(&mut self, x: usize, y: usize) {
        Self::dirty(&mut self.rows, y.saturating_sub(1), y);
        Self::dirty(&mut self.columns, x.saturating_sub(2), x);
    }

    /// Cell (x, y) changed activity: rows y - 1 and y, columns x - 1 and x.
    fn touch_cell(&mut self, x: usize, y: usize) {
        Self::dirty(&mut self.rows, y.saturating_sub(1), y);
        Self::dirty(&mut self.columns, x.saturating_sub(1), x);
    }

    /// Marks the moves that what changed since the last call concerns (every move on the first
    /// call or on another grid size).
    fn since(&mut self, g: &EdgeGrid, constraints: Option<&Constraints>) {
        let fits = |e: &EdgeGrid| e.cols == g.cols && e.rows == g.rows;
        let last = self.seen.take().filter(|(e, k)| fits(e) && k.is_some() == constraints.is_some());
        let Some((edges, k)) = last else {
            (self.rows, self.columns) = (vec![false; g.rows], vec![false; g.cols]);
            return;
        };
        let mut grids = vec![(&edges, g)];
        if let (Some(was), Some(now)) = (&k, constraints) {
            grids.push((&was.fixed, &now.fixed));
            let changed = was.active.iter().zip(&now.active).enumerate().filter(|(_, (a, b))| a != b);
            for (i, _) in changed {
                self.touch_cell(i % g.cols, i / g.cols);
            }
        }
        for (was, now) in grids {
            for (i, _) in was.h.iter().zip(&now.h).enumerate().filter(|(_, (a, b))| a != b) {
                self.touch_h(i % g.cols, i / g.cols);
            }
            for (i, _) in was.v.iter().zip(&now.v).enumerate().filter(|(_, (a, b))| a != b) {
                self.touch_v(i % (g.cols + 1), i / (g.cols + 1));
            }
        }
    }

    /// Keeps the edges and constraints a call ends with, for [`Self::since`].
    fn keep(&mut self, g: &EdgeGrid, constraints: Option<&Constraints>) {
        self.seen = Some((g.clone(), constraints.cloned()));
    }
}

/// One sweep: row strips on even rows, then odd rows (strips two apart share no cost term, so
/// each phase runs in parallel), then column strips likewise; a move that `memo` shows would
/// change nothing is skipped. Never increases the total error.
fn sweep<C: CellCost>(k: &Costs<C>, g: &mut EdgeGrid, memo: &mut StripMemo) {
    // The lines of one parity that a move can change: the line or the one after it (its leaves'
    // neighbours) has an active cell.
    let lines = |active: &[bool], line: fn(usize) -> Line, parity: usize| {
        (parity..active.len())
            .step_by(2)
            .filter(|&i| active[i] || active.get(i + 1).is_some_and(|&a| a))
            .map(line)
            .collect::<Vec<_>>()
    };
    let (rows, cols) = (&k.active_rows, &k.active_cols);
    for phase in [
        lines(rows, Line::Row, 0),
        lines(rows, Line::Row, 1),
        lines(cols, Line::Column, 0),
        lines(cols, Line::Column, 1),
    ] {
        let moves: Vec<(Line, StripEdges)> = phase
            .into_par_iter()
            .filter(|&line| !memo.clean(line))
            .map_init(Vec::new, |back, line| (line, strip(k, g, line, back)))
            .collect();
        // The lines of a phase share no edge: each move's changes concern the moves of the
        // other phases and its own, which it leaves clean (its result is what it wrote).
        for (line, edges) in moves {
            apply(g, line, edges, memo);
            memo.set_clean(line);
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
    optimize_edges_with(cost, colors, constraints, start, opts, &mut StripMemo::default())
}

/// [`optimize_edges`] with the strip moves' memo of earlier calls on the same cost function and
/// grid size (the same result, the moves that would change nothing skipped).
pub fn optimize_edges_with<C: CellCost>(
    cost: &C,
    colors: usize,
    constraints: Option<&Constraints>,
    start: EdgeGrid,
    opts: &OptimizeOptions,
    memo: &mut StripMemo,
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
    memo.since(&g, constraints);
    let mut err = k.total(&g);
    for _ in 0..opts.max_sweeps {
        sweep(&k, &mut g, memo);
        let next = k.total(&g);
        let gain = err - next;
        err = next;
        if gain <= opts.min_gain * next {
            break;
        }
    }
    memo.keep(&g, constraints);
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
                let mut g = start.clone();
                apply(&mut g, Line::Row(r), strip(&costs, &start, Line::Row(r), &mut back), &mut StripMemo::default());
                let touched: Vec<(usize, usize)> = (r..(r + 2).min(rows)).flat_map(|r| (0..cols).map(move |c| (c, r))).collect();
                let slots: Vec<(bool, usize)> =
                    (0..=cols).map(|c| (false, r * (cols + 1) + c)).chain((0..cols).map(|c| (true, (r + 1) * cols + c))).collect();
                let found: f32 = touched.iter().map(|&(c, r)| error(&table, &k, &g, c, r)).sum();
                proptest::prop_assert_eq!(found, brute_force(&table, &k, &start, &slots, &touched), "row {}", r);
            }
            for c in 0..cols {
                let mut g = start.clone();
                apply(&mut g, Line::Column(c), strip(&costs, &start, Line::Column(c), &mut back), &mut StripMemo::default());
                let touched: Vec<(usize, usize)> = (c..(c + 2).min(cols)).flat_map(|c| (0..rows).map(move |r| (c, r))).collect();
                let slots: Vec<(bool, usize)> =
                    (0..=rows).map(|r| (true, r * cols + c)).chain((0..rows).map(|r| (false, r * (cols + 1) + c + 1))).collect();
                let found: f32 = touched.iter().map(|&(c, r)| error(&table, &k, &g, c, r)).sum();
                proptest::prop_assert_eq!(found, brute_force(&table, &k, &start, &slots, &touched), "column {}", c);
            }
        }

        /// A memo kept across calls changes no result: five calls on one grid, the edges, fixed
        /// edges and active cells changed at random between them (as block steps change them),
        /// each call with the memo of the calls before gives what a fresh memo gives, after one
        /// sweep (where a move skipped wrongly shows) or two. Small integer costs, so that ties
        /// and no-op moves are common.
        #[test]
        fn the_strip_memo_changes_no_result(
            cols in 1usize..6,
            rows in 1usize..6,
            seed in proptest::collection::vec(0u8..255, 25 * 81 + 25),
            changes in proptest::collection::vec((0usize..1000, 0u8..3, 0u8..4), 5 * 4),
            sweeps in 1usize..3,
        ) {
            let cells = cols * rows;
            let table = Table { cols, table: seed[..cells * 81].iter().map(|&x| (x % 4) as f32).collect() };
            let mut active: Vec<bool> = seed[25 * 81..][..cells].iter().map(|&x| x % 4 != 0).collect();
            let mut g = EdgeGrid::new(cols, rows);
            let mut fixed = EdgeGrid::new(cols, rows);
            fixed.h.fill(FREE);
            fixed.v.fill(FREE);
            let opts = OptimizeOptions { max_sweeps: sweeps, min_gain: 0.0 };
            let mut memo = StripMemo::default();
            for round in changes.chunks(4) {
                // Changes: an edge recoloured (fixed to its colour, freed, or left as it was),
                // or a cell's activity flipped.
                for &(at, colour, what) in round {
                    let (h, v) = (g.h.len(), g.v.len());
                    let i = at % (h + v + cells);
                    if i >= h + v {
                        active[i - h - v] = !active[i - h - v];
                        continue;
                    }
                    let (edge, pin) = if i < h { (&mut g.h[i], &mut fixed.h[i]) } else { (&mut g.v[i - h], &mut fixed.v[i - h]) };
                    *edge = colour;
                    *pin = match what {
                        0 => colour,
                        1 => FREE,
                        _ if *pin == FREE => FREE,
                        _ => colour,
                    };
                }
                let k = Constraints { active: active.clone(), fixed: fixed.clone() };
                let fresh = optimize_edges(&table, N, Some(&k), g.clone(), &opts);
                g = optimize_edges_with(&table, N, Some(&k), g, &opts, &mut memo);
                proptest::prop_assert_eq!(&g.h, &fresh.h);
                proptest::prop_assert_eq!(&g.v, &fresh.v);
            }
        }
    }
}
