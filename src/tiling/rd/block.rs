//! The block step of the rate-distortion tiler: given everything outside one aligned B x B block
//! (B = 4 or 2, the largest tile size), the exact minimum of cell error + lambda x pieces over
//!
//! - the block's quadtree: one B x B piece, or four 2 x 2 quadrants (B = 4), each one 2 x 2 piece
//!   or four elementary cells;
//! - the pieces (a tile and rotation per side tuple, from [`super::pieces::PieceTable`]);
//! - every unit edge inside the block and on its border. A border edge also decides the tuple of
//!   the elementary cell beyond it; that cell's change of error enters as a unary cost (the
//!   caller fixes edges whose far side is a combined tile and frees those beyond the map).
//!
//! Given the colours of the cross between the quadrants, the quadrants are independent; inside a
//! quadrant of cells the four internal edges form a cycle (each cell sees two of them), and the
//! four half-lines of the cross form a cycle of quadrants. Both cycles are minimised exactly by
//! min-plus products, so the step costs O(n^8) for n colours (about 60 000 operations at n = 3).

/// Most edge colours a block problem holds per unary entry.
pub const MAX_COLORS: usize = 6;

/// Sides, clockwise from the top (the order of edge tuples everywhere in wangfab).
const N: usize = 0;
const E: usize = 1;
const S: usize = 2;
const W: usize = 3;

/// One block's subproblem (see the module docs). Local cells are row-major; local edges are
/// `h[y * b + x]` (north edge of cell (x, y), y in 0..=b) and `v[y * (b + 1) + x]` (west edge of
/// cell (x, y), x in 0..=b).
pub struct BlockProblem<'a> {
    /// Edge colours.
    pub n: usize,
    /// Block side: 4 (quadrants of 2 x 2) or 2 (the block is one quadrant).
    pub b: usize,
    /// The price of one piece.
    pub lambda: f32,
    /// Error of local cell `c` under tuple `t` at `c * n^4 + t` (phantoms: 0).
    pub cell: &'a [f32],
    /// Whether local cell `c` counts as a piece when it is elementary, at lambda (real cells;
    /// phantoms do not).
    pub counted: &'a [bool],
    /// Cost of colour `x` on border unit edge `pos` of side `side` at
    /// `(side * b + pos) * MAX_COLORS + x`.
    pub unary: &'a [f32],
    /// Best error per side tuple of each 2 x 2 quadrant (raster order of quadrants; with b = 2 the
    /// block itself), `None` where no 2 x 2 piece may go.
    pub quad: [Option<&'a [f32]>; 4],
    /// Best error per side tuple of a b x b piece when b = 4.
    pub whole: Option<&'a [f32]>,
}

/// The optimum of a [`BlockProblem`].
#[derive(Clone, Debug, PartialEq)]
pub struct BlockSolution {
    pub cost: f32,
    /// Pieces larger than a cell: (local x, local y, side, side tuple index).
    pub pieces: Vec<(usize, usize, usize, usize)>,
    /// The block's edges in the local layout; edges inside a piece keep their input values.
    pub h: Vec<u8>,
    pub v: Vec<u8>,
}

/// What a block step computes of each quadrant from the quadrant alone, whatever the pieces'
/// tables and the price: its least error as four elementary cells for every combination of its
/// cross pairs (`n^(2 x cross sides)` entries), from its cells' costs and the unary costs of its
/// border edges ([`quadrant_border`]). Quadrants in raster order (one when the block is one
/// quadrant). A step whose quadrant repeats an earlier step's costs may take its table instead of
/// computing it (see [`solve_with`]), which is most of its work.
pub type CellTables = [Option<Vec<f32>>; 4];

/// The block's border unit edges that quadrant `i` (raster order) of a block of side `b` touches,
/// as (side, position along it): its cell table depends on their unary costs and on its own
/// cells' costs alone.
pub fn quadrant_border(b: usize, i: usize) -> Vec<(usize, usize)> {
    let (ox, oy) = ((i % (b / 2)) * 2, (i / (b / 2)) * 2);
    let mut edges = Vec::new();
    for (side, on, along) in [(N, oy == 0, ox), (E, ox + 2 == b, oy), (S, oy + 2 == b, ox), (W, ox == 0, oy)] {
        if on {
            edges.extend([(side, along), (side, along + 1)]);
        }
    }
    edges
}

/// The colours of the two unit edges of each side of a quadrant (clockwise from north; a border
/// side's are 0, folded into its cells), kept as `usize` since they only ever index tables.
type Pairs = [[usize; 2]; 4];

/// A 2 x 2 quadrant at local cell offset (ox, oy).
#[derive(Clone, Copy)]
struct Quadrant {
    ox: usize,
    oy: usize,
}

/// A quadrant's cost for every colouring of its sides on the cross (see [`Solver::quadrant`]).
struct QuadTable {
    /// Sides on the cross, clockwise from north.
    cross: Vec<usize>,
    /// Cost per combination of cross pairs (first cross side most significant), and whether the
    /// 2 x 2 piece (rather than four cells) attains it.
    cost: Vec<(f32, bool)>,
    /// The cells' tables, to recover the internal edges of the optimum (built when first
    /// needed when the cells' costs came from [`CellTables`]).
    cycle: Option<CellCycle>,
    /// The 2 x 2 piece per uniform colouring of the cross sides (see [`Solver::piece_table`]).
    piece: Vec<Option<(f32, usize)>>,
}

/// A quadrant's four cells for the internal cycle (see [`Solver::cell_cycle`]), split into two
/// pairs that each share one internal edge: top (TL, TR share iT) and bottom (BL, BR share iB).
/// Each pair's least cost over its shared edge, for every (iL, iR), is computed once per outer
/// colouring of the pair and kept, since many cross combinations give a pair the same outer
/// edges (the border ones are folded to 0).
struct CellCycle {
    /// TL, TR, BL, BR, each indexed by (outer edge 0, outer edge 1, internal edge a, internal
    /// edge b) with (a, b) = (iL, iT), (iT, iR), (iL, iB), (iB, iR).
    tables: [Vec<f32>; 4],
    /// The top pair's minima per outer key oTL * n^2 + oTR (min over iT).
    top: PairMins,
    /// The bottom pair's minima per outer key oBL * n^2 + oBR (min over iB).
    bottom: PairMins,
}

/// A pair of cells' least cost over their shared edge (see [`pair_min`]) per outer key, each
/// computed when first needed (a quadrant needs few of the n^4 keys): the minima of key `key`
/// are at `slot[key] * n^2 + il * n + ir` of `min`. The shared edge attaining one is found
/// again when a solution needs it ([`pair_arg`]).
struct PairMins {
    slot: Vec<u16>,
    min: Vec<f32>,
}

impl PairMins {
    /// A key not computed yet.
    const NONE: u16 = u16::MAX;

    fn new(n: usize) -> Self {
        // Room for the keys of a pair with three outer edges off the block's border (a
        // quadrant's at most), so that the minima are never moved.
        let all = n.pow(5);
        PairMins { slot: vec![Self::NONE; n.pow(4)], min: Vec::with_capacity(all) }
    }

    /// Where the minima of outer key `key` start, computed from the pair's tables `first` and
    /// `second` when new.
    fn get<const C: usize>(&mut self, key: usize, first: &[f32], second: &[f32]) -> usize {
        let nn = C * C;
        if self.slot[key] == Self::NONE {
            self.slot[key] = (self.min.len() / nn) as u16;
            let start = self.min.len();
            self.min.resize(start + nn, f32::INFINITY);
            pair_min::<C>(first, second, &mut self.min[start..]);
        }
        self.slot[key] as usize * nn
    }
}

struct Solver<'p, 'a, const C: usize> {
    p: &'p BlockProblem<'a>,
    nt: usize,
}

/// Solves a block exactly; `h` and `v` are the current local edges (kept inside pieces).
///
/// A 4 x 4 piece that costs no more than [`split_bound`] is the optimum without the quadrants'
/// tables (the common case in smooth regions at high prices).
pub fn solve(p: &BlockProblem, h: &[u8], v: &[u8]) -> BlockSolution {
    solve_with(p, h, v, [None; 4]).0
}

/// [`solve`], taking quadrant `i`'s cell table from `given[i]` where given: it must be that of a
/// problem with the same costs of the quadrant's cells and border edges (see [`CellTables`]; the
/// price and the pieces' tables may differ). Returns the solution and the tables it computed
/// (none when a 4 x 4 piece won without them).
pub fn solve_with(p: &BlockProblem, h: &[u8], v: &[u8], given: [Option<&[f32]>; 4]) -> (BlockSolution, CellTables) {
    assert!(p.b == 2 || p.b == 4, "blocks are 2 x 2 or 4 x 4");
    // The colour count as a constant, so that the loops over colours unroll and the index
    // arithmetic needs no division.
    match p.n {
        1 => solve_n::<1>(p, h, v, given),
        2 => solve_n::<2>(p, h, v, given),
        3 => solve_n::<3>(p, h, v, given),
        4 => solve_n::<4>(p, h, v, given),
        5 => solve_n::<5>(p, h, v, given),
        6 => solve_n::<6>(p, h, v, given),
        n => panic!("{n} colours: a block problem holds 1 to {MAX_COLORS}"),
    }
}

/// [`solve_with`] for `C` = `p.n` colours.
fn solve_n<const C: usize>(
    p: &BlockProblem,
    h: &[u8],
    v: &[u8],
    given: [Option<&[f32]>; 4],
) -> (BlockSolution, CellTables) {
    let whole = whole::<C>(p);
    if let Some((cost, tuple)) = whole.filter(|&(c, _)| p.b == 4 && c <= split_bound::<C>(p) - BOUND_MARGIN * c.abs()) {
        return (whole_solution::<C>(p, cost, tuple, h, v), Default::default());
    }
    solve_exhaustive::<C>(p, whole, h, v, given)
}

/// The relative margin by which a 4 x 4 piece must beat [`split_bound`] to skip the quadrants:
/// the bound and the split's exact cost add in different orders, so a near tie goes to the full
/// step, which decides it as it always has.
const BOUND_MARGIN: f32 = 1e-5;

/// [`solve_with`] by the quadrants' tables and the cross, always; `whole` is [`whole`] of `p`.
fn solve_exhaustive<const C: usize>(
    p: &BlockProblem,
    whole: Option<(f32, usize)>,
    h: &[u8],
    v: &[u8],
    given: [Option<&[f32]>; 4],
) -> (BlockSolution, CellTables) {
    let s = Solver::<C>::new(p);
    let mut out = BlockSolution { cost: 0.0, pieces: Vec::new(), h: h.to_vec(), v: v.to_vec() };
    let n2 = C * C;
    let mut computed = CellTables::default();
    if p.b == 2 {
        let q = Quadrant { ox: 0, oy: 0 };
        let mut table = s.quadrant(q, given[0], &mut computed[0]);
        out.cost = table.cost[0].0;
        s.set_quadrant(q, &mut table, 0, &mut out);
        return (out, computed);
    }
    let quads =
        [Quadrant { ox: 0, oy: 0 }, Quadrant { ox: 2, oy: 0 }, Quadrant { ox: 0, oy: 2 }, Quadrant { ox: 2, oy: 2 }];
    let [mut nw, mut ne, mut sw, mut se] = {
        let [c0, c1, c2, c3] = &mut computed;
        [(0, c0), (1, c1), (2, c2), (3, c3)].map(|(i, c)| s.quadrant(quads[i], given[i], c))
    };
    // Cross half-lines: t (NW | NE), r (NE / SE), m (SW | SE), l (NW / SW). Quadrant combos:
    // NW (E = t, S = l), NE (S = r, W = t), SE (N = r, W = m), SW (N = l, E = m).
    let mut a = vec![(f32::INFINITY, 0usize); n2 * n2]; // [l][r] -> min over t
    for l in 0..n2 {
        for r in 0..n2 {
            for t in 0..n2 {
                let c = nw.cost[t * n2 + l].0 + ne.cost[r * n2 + t].0;
                if c < a[l * n2 + r].0 {
                    a[l * n2 + r] = (c, t);
                }
            }
        }
    }
    let mut bt = vec![(f32::INFINITY, 0usize); n2 * n2]; // [l][m] -> min over r
    for l in 0..n2 {
        for m in 0..n2 {
            for r in 0..n2 {
                let c = a[l * n2 + r].0 + se.cost[r * n2 + m].0;
                if c < bt[l * n2 + m].0 {
                    bt[l * n2 + m] = (c, r);
                }
            }
        }
    }
    let (mut split, mut arg) = (f32::INFINITY, (0, 0));
    for l in 0..n2 {
        for m in 0..n2 {
            let c = bt[l * n2 + m].0 + sw.cost[l * n2 + m].0;
            if c < split {
                (split, arg) = (c, (l, m));
            }
        }
    }
    if let Some((cost, tuple)) = whole.filter(|&(c, _)| c <= split) {
        return (whole_solution::<C>(p, cost, tuple, h, v), computed);
    }
    out.cost = split;
    let (l, m) = arg;
    let r = bt[l * n2 + m].1;
    let t = a[l * n2 + r].1;
    s.set_quadrant(quads[0], &mut nw, t * n2 + l, &mut out);
    s.set_quadrant(quads[1], &mut ne, r * n2 + t, &mut out);
    s.set_quadrant(quads[2], &mut sw, l * n2 + m, &mut out);
    s.set_quadrant(quads[3], &mut se, r * n2 + m, &mut out);
    (out, computed)
}

/// The b x b piece (b = 4): (cost, side tuple); `None` when no piece may go.
fn whole<const C: usize>(p: &BlockProblem) -> Option<(f32, usize)> {
    let table = p.whole?;
    let (n, b) = (C, p.b);
    let su: Vec<[f32; MAX_COLORS]> = (0..4)
        .map(|d| {
            let mut s = [0f32; MAX_COLORS];
            for (c, v) in s.iter_mut().enumerate().take(n) {
                *v = (0..b).map(|i| p.unary[(d * b + i) * MAX_COLORS + c]).sum();
            }
            s
        })
        .collect();
    let mut best: Option<(f32, usize)> = None;
    for (t, &e) in table.iter().enumerate() {
        let sides = Solver::<C>::slots(t);
        let c = e + p.lambda + (0..4).map(|d| su[d][sides[d] as usize]).sum::<f32>();
        if best.is_none_or(|(b, _)| c < b) {
            best = Some((c, t));
        }
    }
    best
}

/// The block as one b x b piece with side tuple `tuple`: its side colours on the border edges.
fn whole_solution<const C: usize>(p: &BlockProblem, cost: f32, tuple: usize, h: &[u8], v: &[u8]) -> BlockSolution {
    let b = p.b;
    let mut out = BlockSolution { cost, pieces: vec![(0, 0, b, tuple)], h: h.to_vec(), v: v.to_vec() };
    let sides = Solver::<C>::slots(tuple);
    for i in 0..b {
        out.h[i] = sides[N];
        out.h[b * b + i] = sides[S];
        out.v[i * (b + 1)] = sides[W];
        out.v[i * (b + 1) + b] = sides[E];
    }
    out
}

/// A lower bound on every split of a 4 x 4 block (four quadrants, each one 2 x 2 piece or four
/// cells): each quadrant at the lesser of its piece's least cost and its cells' least costs, with
/// every cell at its best tuple and every border edge at its best colour, as if no two of them
/// had to agree on a shared edge.
fn split_bound<const C: usize>(p: &BlockProblem) -> f32 {
    let (n, b) = (C, p.b);
    let nt = n.pow(4);
    let least = |xs: &[f32]| xs.iter().fold(f32::INFINITY, |m, &x| m.min(x));
    let edge = |side: usize, pos: usize| least(&p.unary[(side * b + pos) * MAX_COLORS..][..n]);
    let mut cells: Vec<f32> = (0..b * b).map(|c| least(&p.cell[c * nt..][..nt]) + price(p, c)).collect();
    // The border edges each touch one cell of the block, and the quadrant that holds it.
    let mut sides = [0f32; 4];
    for pos in 0..b {
        let at = [(N, pos, 0), (E, b - 1, pos), (S, pos, b - 1), (W, 0, pos)];
        for (side, x, y) in at {
            let e = edge(side, pos);
            cells[y * b + x] += e;
            sides[(y / 2) * 2 + x / 2] += e;
        }
    }
    (0..4)
        .map(|q| {
            let (ox, oy) = ((q % 2) * 2, (q / 2) * 2);
            let four: f32 =
                [(0, 0), (1, 0), (0, 1), (1, 1)].iter().map(|&(dx, dy)| cells[(oy + dy) * b + ox + dx]).sum();
            let piece = p.quad[q].map_or(f32::INFINITY, |t| least(t) + p.lambda + sides[q]);
            four.min(piece)
        })
        .sum()
}

/// What local cell `c` pays as an elementary piece: lambda, or nothing for a phantom.
fn price(p: &BlockProblem, c: usize) -> f32 {
    if p.counted[c] { p.lambda } else { 0.0 }
}

impl<'p, 'a, const C: usize> Solver<'p, 'a, C> {
    fn new(p: &'p BlockProblem<'a>) -> Self {
        Solver { p, nt: C.pow(4) }
    }

    /// Local cell `c`'s error with the border edges it touches at their best: at
    /// `sum over sides d of colour(d) x weights[d]`, each border side's colour 0 (the others'
    /// entries infinite).
    fn folded(&self, c: usize, weights: [usize; 4]) -> Vec<f32> {
        let (n, b, nt, p) = (C, self.p.b, self.nt, self.p);
        let mut out = vec![f32::INFINITY; nt];
        let border = Self::border_slots(b, c % b, c / b);
        // Per side: the unary cost of each colour where the side is on the border (its colour in
        // the index then 0), else nothing.
        let mut unary = [[0f32; MAX_COLORS]; 4];
        let mut w = weights;
        for (d, pos) in border.iter().enumerate().filter_map(|(d, s)| s.map(|pos| (d, pos))) {
            unary[d][..n].copy_from_slice(&p.unary[(d * b + pos) * MAX_COLORS..][..n]);
            w[d] = 0;
        }
        let cell = &p.cell[c * nt..][..nt];
        let mut t = 0;
        for s0 in 0..n {
            for s1 in 0..n {
                for s2 in 0..n {
                    for s3 in 0..n {
                        let cost = cell[t] + unary[N][s0] + unary[E][s1] + unary[S][s2] + unary[W][s3];
                        let k = s0 * w[N] + s1 * w[E] + s2 * w[S] + s3 * w[W];
                        if cost < out[k] {
                            out[k] = cost;
                        }
                        t += 1;
                    }
                }
            }
        }
        out
    }

    /// For each side of local cell (x, y): `Some(position on the block's side)` when it lies on
    /// the block's border.
    fn border_slots(b: usize, x: usize, y: usize) -> [Option<usize>; 4] {
        [(y == 0).then_some(x), (x == b - 1).then_some(y), (y == b - 1).then_some(x), (x == 0).then_some(y)]
    }

    fn slots(t: usize) -> [u8; 4] {
        let n = C;
        [(t / (n * n * n)) as u8, ((t / (n * n)) % n) as u8, ((t / n) % n) as u8, (t % n) as u8]
    }

    #[inline]
    fn index(t: [u8; 4]) -> usize {
        let n = C;
        ((t[0] as usize * n + t[1] as usize) * n + t[2] as usize) * n + t[3] as usize
    }

    /// Whether side `d` of quadrant `q` lies on the block's border.
    fn on_border(&self, q: Quadrant, d: usize) -> bool {
        match d {
            N => q.oy == 0,
            E => q.ox + 2 == self.p.b,
            S => q.oy + 2 == self.p.b,
            _ => q.ox == 0,
        }
    }

    /// Unary cost of colour `c` on the two unit edges of border side `d` of quadrant `q`.
    fn side_unary(&self, q: Quadrant, d: usize, c: usize) -> f32 {
        let base = if d == N || d == S { q.ox } else { q.oy };
        (0..2).map(|i| self.p.unary[(d * self.p.b + base + i) * MAX_COLORS + c]).sum()
    }

    /// The quadrant's cost for every combination of its cross pairs: the better of the 2 x 2
    /// piece (sides uniform) and four cells (the internal cycle minimised exactly, or `given`:
    /// their errors from [`CellTables`]), the cells' errors put in `computed` when not given.
    fn quadrant(&self, q: Quadrant, given: Option<&[f32]>, computed: &mut Option<Vec<f32>>) -> QuadTable {
        let n2 = C * C;
        let cross: Vec<usize> = (0..4).filter(|&d| !self.on_border(q, d)).collect();
        let combos = n2.pow(cross.len() as u32);
        let piece = self.piece_table(q, &cross);
        let (tl, tr, bl, br) = self.cell_ids(q);
        // What the four cells pay as pieces, whatever their edges.
        let paid: f32 = [tl, tr, bl, br].iter().map(|&c| price(self.p, c)).sum();
        // The cells' errors per combination: from their cycle, unless given.
        let cycle = given.is_none().then(|| {
            let mut cycle = self.cell_cycle(q);
            *computed = Some(self.cells_errors(&mut cycle, &cross, combos));
            cycle
        });
        let errors = given.or(computed.as_deref()).expect("the cells' errors are given or computed");
        let mut cost: Vec<(f32, bool)> = errors.iter().map(|&e| (e + paid, false)).collect();
        // The 2 x 2 piece where it costs no more, at the combinations whose cross pairs are
        // uniform (the piece's code's colour c is the pair (c, c)).
        for (code, best) in piece.iter().enumerate() {
            if let Some((c, _)) = *best {
                let combo =
                    (0..cross.len()).rev().fold(0, |combo, i| combo * n2 + (code / C.pow(i as u32)) % C * (C + 1));
                if c <= cost[combo].0 {
                    cost[combo] = (c, true);
                }
            }
        }
        QuadTable { cross, cost, cycle, piece }
    }

    /// When every cross side of the quadrant is one colour: those colours as a number (first
    /// cross side most significant), the index of [`Self::piece_table`].
    fn uniform_code(cross: &[usize], pairs: &Pairs) -> Option<usize> {
        let mut code = 0;
        for &d in cross {
            if pairs[d][0] != pairs[d][1] {
                return None;
            }
            code = code * C + pairs[d][0];
        }
        Some(code)
    }

    /// The unit-edge colours of each side of `q` (border sides 0: folded into the cells).
    fn pairs(&self, cross: &[usize], mut combo: usize) -> Pairs {
        let n = C;
        let mut pairs = [[0; 2]; 4];
        for &d in cross.iter().rev() {
            let pair = combo % (n * n);
            combo /= n * n;
            pairs[d] = [pair / n, pair % n];
        }
        pairs
    }

    /// Four cells: min over the internal edges iT (TL | TR), iR (TR / BR), iB (BL | BR),
    /// iL (TL / BL). Returns the cost and the minimising (iL, iT, iR, iB).
    ///
    /// The cycle splits at iL and iR into the top pair (min over iT) and the bottom pair (min
    /// over iB), each kept per outer colouring (see [`CellCycle`]).
    fn cells_cycle(&self, cycle: &mut CellCycle, pairs: &Pairs) -> (f32, [u8; 4]) {
        let (n, nn) = (C, C * C);
        let outer = Self::outer(pairs);
        let (top, bottom) = Self::pair_minima(cycle, &outer);
        let (t, b) = (&cycle.top, &cycle.bottom);
        let mut best = (f32::INFINITY, 0);
        for j in 0..nn {
            let c = t.min[top + j] + b.min[bottom + j];
            if c < best.0 {
                best = (c, j);
            }
        }
        let (il, ir) = (best.1 / n, best.1 % n);
        let table = |i: usize| &cycle.tables[i][outer[i] * nn..][..nn];
        let (it, ib) = (pair_arg::<C>(table(0), table(1), il, ir), pair_arg::<C>(table(2), table(3), il, ir));
        (best.0, [il as u8, it, ir as u8, ib])
    }

    /// The cost of [`Self::cells_cycle`] for each of the `combos` combinations of the cross
    /// pairs `cross` (the index of [`QuadTable::cost`]). A combination's unit edges split into
    /// those the top pair of cells sees (N0, N1, W0, E0) and those the bottom pair sees (S0, S1,
    /// W1, E1), and its index is a sum over its unit edges, so the combinations are every top
    /// colouring with every bottom one, each pair's minima looked up once per colouring.
    fn cells_errors(&self, cycle: &mut CellCycle, cross: &[usize], combos: usize) -> Vec<f32> {
        let (n, nn) = (C, C * C);
        // Each unit edge's weight in the index (0 on the border, where its colour is 0).
        let mut weight = [[0; 2]; 4];
        for (i, &d) in cross.iter().enumerate() {
            let w = nn.pow((cross.len() - 1 - i) as u32);
            weight[d] = [n * w, w];
        }
        let colours = |d: usize| if cross.contains(&d) { n } else { 1 };
        // Per colouring of a pair's unit edges: its part of the index and where its minima start.
        let mut ends = |top: bool| {
            let (side, first, second) = if top { (N, W, E) } else { (S, W, E) };
            let (half, (cells, minima)) =
                if top { (0, ([0, 1], &mut cycle.top)) } else { (1, ([2, 3], &mut cycle.bottom)) };
            let mut out = Vec::new();
            for a in 0..colours(side) {
                for b in 0..colours(side) {
                    for x in 0..colours(first) {
                        for y in 0..colours(second) {
                            let part = a * weight[side][0]
                                + b * weight[side][1]
                                + x * weight[first][half]
                                + y * weight[second][half];
                            // The cells' outer edges as in [`Self::outer`]: TL (N0, W0), TR (N1,
                            // E0); BL (S0, W1), BR (E1, S1).
                            let outer = if top { [a * n + x, b * n + y] } else { [a * n + x, y * n + b] };
                            let table = |i: usize| &cycle.tables[cells[i]][outer[i] * nn..][..nn];
                            out.push((part, minima.get::<C>(outer[0] * nn + outer[1], table(0), table(1))));
                        }
                    }
                }
            }
            out
        };
        let (tops, bottoms) = (ends(true), ends(false));
        let mut errors = vec![0.0; combos];
        for &(tp, at) in &tops {
            let t = &cycle.top.min[at..][..nn];
            for &(bp, ab) in &bottoms {
                let b = &cycle.bottom.min[ab..][..nn];
                errors[tp + bp] = t.iter().zip(b).fold(f32::INFINITY, |best, (t, b)| best.min(t + b));
            }
        }
        errors
    }

    /// Each cell's outer edges (TL, TR, BL, BR) under the side pairs `pairs`, as an index in
    /// 0..n^2 (see [`CellCycle`]).
    fn outer(pairs: &Pairs) -> [usize; 4] {
        let n = C;
        [
            pairs[N][0] * n + pairs[W][0],
            pairs[N][1] * n + pairs[E][0],
            pairs[S][0] * n + pairs[W][1],
            pairs[E][1] * n + pairs[S][1],
        ]
    }

    /// Where the top and the bottom pair's minima for the cells' outer edges `outer` start.
    #[inline]
    fn pair_minima(cycle: &mut CellCycle, outer: &[usize; 4]) -> (usize, usize) {
        let nn = C * C;
        let CellCycle { tables, top, bottom } = cycle;
        let table = |i: usize| &tables[i][outer[i] * nn..][..nn];
        let t = top.get::<C>(outer[0] * nn + outer[1], table(0), table(1));
        let b = bottom.get::<C>(outer[2] * nn + outer[3], table(2), table(3));
        (t, b)
    }

    /// The folded tables of a quadrant's cells reordered for [`Self::cells_cycle`] (see
    /// [`CellCycle`]).
    fn cell_cycle(&self, q: Quadrant) -> CellCycle {
        let n = C;
        let (tl, tr, bl, br) = self.cell_ids(q);
        // Per cell: the sides that are its table's o0, o1, a and b: TL (N, W, iL = S, iT = E),
        // TR (N, E, iT = W, iR = S), BL (S, W, iL = N, iB = E), BR (E, S, iB = W, iR = N).
        let layout = [(tl, [N, W, S, E]), (tr, [N, E, W, S]), (bl, [S, W, N, E]), (br, [E, S, W, N])];
        let tables = layout.map(|(c, sides)| {
            let mut weights = [0; 4];
            for (i, &d) in sides.iter().enumerate() {
                weights[d] = n.pow(3 - i as u32);
            }
            self.folded(c, weights)
        });
        CellCycle { tables, top: PairMins::new(n), bottom: PairMins::new(n) }
    }

    /// Local cell indices of the quadrant's TL, TR, BL, BR cells.
    fn cell_ids(&self, q: Quadrant) -> (usize, usize, usize, usize) {
        let b = self.p.b;
        let tl = q.oy * b + q.ox;
        (tl, tl + 1, tl + b, tl + b + 1)
    }

    /// The 2 x 2 piece on `q` for each colouring of its cross sides (see [`Self::uniform_code`]):
    /// its least cost over the colours of its border sides, and the side tuple attaining it (the
    /// lowest on ties); `None` where no piece may go or none has those sides.
    fn piece_table(&self, q: Quadrant, cross: &[usize]) -> Vec<Option<(f32, usize)>> {
        let n = C;
        let mut best = vec![None; n.pow(cross.len() as u32)];
        let Some(table) = self.p.quad[self.quad_index(q)] else { return best };
        let mut unary = [[0f32; MAX_COLORS]; 4];
        for d in (0..4).filter(|&d| self.on_border(q, d)) {
            for (c, u) in unary[d].iter_mut().enumerate().take(n) {
                *u = self.side_unary(q, d, c);
            }
        }
        // The weight of each side's colour in the code: the cross sides', first most significant.
        let mut weight = [0; 4];
        for (i, &d) in cross.iter().enumerate() {
            weight[d] = n.pow((cross.len() - 1 - i) as u32);
        }
        let (lambda, mut t) = (self.p.lambda, 0);
        for s0 in 0..n {
            for s1 in 0..n {
                for s2 in 0..n {
                    for s3 in 0..n {
                        let e = table[t];
                        if e.is_finite() {
                            let c = e + lambda + (unary[N][s0] + unary[E][s1] + unary[S][s2] + unary[W][s3]);
                            let code = s0 * weight[N] + s1 * weight[E] + s2 * weight[S] + s3 * weight[W];
                            let slot: &mut Option<(f32, usize)> = &mut best[code];
                            if slot.is_none_or(|(b, _)| c < b) {
                                *slot = Some((c, t));
                            }
                        }
                        t += 1;
                    }
                }
            }
        }
        best
    }

    fn quad_index(&self, q: Quadrant) -> usize {
        (q.oy / 2) * (self.p.b / 2) + q.ox / 2
    }

    /// Local edge slot of unit edge `i` (0 or 1) of side `d` of quadrant `q`: (horizontal, index).
    fn side_edge(&self, q: Quadrant, d: usize, i: usize) -> (bool, usize) {
        let b = self.p.b;
        match d {
            N => (true, q.oy * b + q.ox + i),
            S => (true, (q.oy + 2) * b + q.ox + i),
            E => (false, (q.oy + i) * (b + 1) + q.ox + 2),
            _ => (false, (q.oy + i) * (b + 1) + q.ox),
        }
    }

    fn put(out: &mut BlockSolution, (horizontal, i): (bool, usize), c: u8) {
        if horizontal { out.h[i] = c } else { out.v[i] = c }
    }

    /// Writes the optimum of quadrant `q` for cross combination `combo` into `out`.
    fn set_quadrant(&self, q: Quadrant, table: &mut QuadTable, combo: usize, out: &mut BlockSolution) {
        let b = self.p.b;
        let pairs = self.pairs(&table.cross, combo);
        for &d in &table.cross {
            for (i, &colour) in pairs[d].iter().enumerate() {
                Self::put(out, self.side_edge(q, d, i), colour as u8);
            }
        }
        if table.cost[combo].1 {
            let code = Self::uniform_code(&table.cross, &pairs).expect("a piece has uniform sides");
            let (_, tuple) = table.piece[code].expect("the piece attains the quadrant's cost");
            let sides = Self::slots(tuple);
            for d in (0..4).filter(|&d| self.on_border(q, d)) {
                for i in 0..2 {
                    Self::put(out, self.side_edge(q, d, i), sides[d]);
                }
            }
            out.pieces.push((q.ox, q.oy, 2, tuple));
            return;
        }
        let cycle = table.cycle.get_or_insert_with(|| self.cell_cycle(q));
        let (_, [il, it, ir, ib]) = self.cells_cycle(cycle, &pairs);
        out.v[q.oy * (b + 1) + q.ox + 1] = it;
        out.v[(q.oy + 1) * (b + 1) + q.ox + 1] = ib;
        out.h[(q.oy + 1) * b + q.ox] = il;
        out.h[(q.oy + 1) * b + q.ox + 1] = ir;
        // Each border edge touches one cell of the block: give it the colour that cell (with the
        // unary cost of the cell beyond) prefers, given the cell's other edges.
        for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let (x, y) = (q.ox + dx, q.oy + dy);
            self.set_border_of_cell(x, y, out);
        }
    }

    /// Chooses the border edges of local cell (x, y) given its other edges in `out`.
    fn set_border_of_cell(&self, x: usize, y: usize, out: &mut BlockSolution) {
        let (n, b) = (C, self.p.b);
        let border = Self::border_slots(b, x, y);
        let slots =
            [(true, y * b + x), (false, y * (b + 1) + x + 1), (true, (y + 1) * b + x), (false, y * (b + 1) + x)];
        let get = |o: &BlockSolution, (hz, i): (bool, usize)| if hz { o.h[i] } else { o.v[i] };
        let free: Vec<(usize, usize)> = border.iter().enumerate().filter_map(|(d, s)| s.map(|pos| (d, pos))).collect();
        if free.is_empty() {
            return;
        }
        let mut tuple = [0u8; 4];
        for d in 0..4 {
            tuple[d] = get(out, slots[d]);
        }
        let c = y * b + x;
        let mut best = (f32::INFINITY, tuple);
        for combo in 0..n.pow(free.len() as u32) {
            let mut t = tuple;
            let mut rest = combo;
            let mut cost = 0.0;
            for &(d, pos) in &free {
                t[d] = (rest % n) as u8;
                rest /= n;
                cost += self.p.unary[(d * b + pos) * MAX_COLORS + t[d] as usize];
            }
            cost += self.p.cell[c * self.nt + Self::index(t)];
            if cost < best.0 {
                best = (cost, t);
            }
        }
        for &(d, _) in &free {
            Self::put(out, slots[d], best.1[d]);
        }
    }
}

/// The least cost of a pair of cells that share one internal edge m, for each pair (a, c) of
/// their other internal edges: `min[a * n + c] = min_m first[a * n + m] + second[m * n + c]`;
/// `min` starts infinite.
fn pair_min<const C: usize>(first: &[f32], second: &[f32], min: &mut [f32]) {
    let n = C;
    for a in 0..n {
        let row = &mut min[a * n..][..n];
        for m in 0..n {
            let f = first[a * n + m];
            for (slot, &s) in row.iter_mut().zip(&second[m * n..][..n]) {
                let v = f + s;
                if v < *slot {
                    *slot = v;
                }
            }
        }
    }
}

/// The shared edge m attaining [`pair_min`]'s minimum for (a, c): the first on ties, 0 when
/// every m is infinite.
fn pair_arg<const C: usize>(first: &[f32], second: &[f32], a: usize, c: usize) -> u8 {
    let n = C;
    let mut best = (f32::INFINITY, 0);
    for m in 0..n {
        let v = first[a * n + m] + second[m * n + c];
        if v < best.0 {
            best = (v, m as u8);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn tuple(n: usize, t: [u8; 4]) -> usize {
        ((t[0] as usize * n + t[1] as usize) * n + t[2] as usize) * n + t[3] as usize
    }

    /// What local cell `c` costs as an elementary piece under tuple `t`: its error, plus lambda
    /// when it counts.
    fn own(p: &BlockProblem, c: usize, t: usize) -> f32 {
        p.cell[c * p.n.pow(4) + t] + if p.counted[c] { p.lambda } else { 0.0 }
    }

    /// The cost of a full configuration: unary costs of the border edges, each piece's table
    /// entry plus lambda (its sides must be uniform), every other cell's own cost.
    fn config_cost(p: &BlockProblem, h: &[u8], v: &[u8], pieces: &[(usize, usize, usize, usize)]) -> f32 {
        let (n, b) = (p.n, p.b);
        let mut cost = 0.0;
        for i in 0..b {
            cost += p.unary[(N * b + i) * MAX_COLORS + h[i] as usize];
            cost += p.unary[(S * b + i) * MAX_COLORS + h[b * b + i] as usize];
            cost += p.unary[(W * b + i) * MAX_COLORS + v[i * (b + 1)] as usize];
            cost += p.unary[(E * b + i) * MAX_COLORS + v[i * (b + 1) + b] as usize];
        }
        let mut covered = vec![false; b * b];
        for &(x, y, k, t) in pieces {
            let north: Vec<u8> = (0..k).map(|i| h[y * b + x + i]).collect();
            let south: Vec<u8> = (0..k).map(|i| h[(y + k) * b + x + i]).collect();
            let west: Vec<u8> = (0..k).map(|i| v[(y + i) * (b + 1) + x]).collect();
            let east: Vec<u8> = (0..k).map(|i| v[(y + i) * (b + 1) + x + k]).collect();
            let sides = [north, east, south, west];
            assert!(sides.iter().all(|s| s.iter().all(|&c| c == s[0])), "a piece's sides are uniform");
            assert_eq!(tuple(n, [sides[0][0], sides[1][0], sides[2][0], sides[3][0]]), t);
            let table = if k == b && b == 4 { p.whole.unwrap() } else { p.quad[(y / 2) * (b / 2) + x / 2].unwrap() };
            cost += table[t] + p.lambda;
            for yy in y..y + k {
                for xx in x..x + k {
                    covered[yy * b + xx] = true;
                }
            }
        }
        for y in 0..b {
            for x in (0..b).filter(|&x| !covered[y * b + x]) {
                let t = [h[y * b + x], v[y * (b + 1) + x + 1], h[(y + 1) * b + x], v[y * (b + 1) + x]];
                cost += own(p, y * b + x, tuple(n, t));
            }
        }
        cost
    }

    /// Every colouring of every edge, each with the best partition for it: the whole piece when
    /// its sides are uniform, else per quadrant the better of its piece and its cells.
    fn brute_force(p: &BlockProblem) -> f32 {
        let (n, b) = (p.n, p.b);
        let (hl, vl) = ((b + 1) * b, b * (b + 1));
        // Choices per edge: border edges with a finite unary cost only.
        let border_unary = |horizontal: bool, i: usize| -> Option<usize> {
            if horizontal {
                let (y, x) = (i / b, i % b);
                if y == 0 {
                    Some(N * b + x)
                } else if y == b {
                    Some(S * b + x)
                } else {
                    None
                }
            } else {
                let (y, x) = (i / (b + 1), i % (b + 1));
                if x == 0 {
                    Some(W * b + y)
                } else if x == b {
                    Some(E * b + y)
                } else {
                    None
                }
            }
        };
        let choices: Vec<Vec<u8>> = (0..hl + vl)
            .map(|e| {
                let (horizontal, i) = if e < hl { (true, e) } else { (false, e - hl) };
                (0..n as u8)
                    .filter(|&c| {
                        border_unary(horizontal, i).is_none_or(|u| p.unary[u * MAX_COLORS + c as usize].is_finite())
                    })
                    .collect()
            })
            .collect();
        let mut pick = vec![0usize; hl + vl];
        let mut best = f32::INFINITY;
        loop {
            let h: Vec<u8> = (0..hl).map(|e| choices[e][pick[e]]).collect();
            let v: Vec<u8> = (0..vl).map(|e| choices[hl + e][pick[hl + e]]).collect();
            let mut unary = 0.0;
            for (e, &colour) in h.iter().enumerate() {
                if let Some(u) = border_unary(true, e) {
                    unary += p.unary[u * MAX_COLORS + colour as usize];
                }
            }
            for (e, &colour) in v.iter().enumerate() {
                if let Some(u) = border_unary(false, e) {
                    unary += p.unary[u * MAX_COLORS + colour as usize];
                }
            }
            let cell = |x: usize, y: usize| {
                let t = [h[y * b + x], v[y * (b + 1) + x + 1], h[(y + 1) * b + x], v[y * (b + 1) + x]];
                own(p, y * b + x, tuple(n, t))
            };
            let uniform = |x: usize, y: usize, k: usize| -> Option<usize> {
                let north: Vec<u8> = (0..k).map(|i| h[y * b + x + i]).collect();
                let south: Vec<u8> = (0..k).map(|i| h[(y + k) * b + x + i]).collect();
                let west: Vec<u8> = (0..k).map(|i| v[(y + i) * (b + 1) + x]).collect();
                let east: Vec<u8> = (0..k).map(|i| v[(y + i) * (b + 1) + x + k]).collect();
                let s = [north, east, south, west];
                s.iter().all(|s| s.iter().all(|&c| c == s[0])).then(|| tuple(n, [s[0][0], s[1][0], s[2][0], s[3][0]]))
            };
            let quad = |x: usize, y: usize| {
                let cells = cell(x, y) + cell(x + 1, y) + cell(x, y + 1) + cell(x + 1, y + 1);
                let piece = match (p.quad[(y / 2) * (b / 2) + x / 2], uniform(x, y, 2)) {
                    (Some(table), Some(t)) => table[t] + p.lambda,
                    _ => f32::INFINITY,
                };
                cells.min(piece)
            };
            let split: f32 =
                (0..b / 2).flat_map(|qy| (0..b / 2).map(move |qx| (qx, qy))).map(|(qx, qy)| quad(2 * qx, 2 * qy)).sum();
            let whole = match (p.whole, b == 4, uniform(0, 0, b)) {
                (Some(table), true, Some(t)) => table[t] + p.lambda,
                _ => f32::INFINITY,
            };
            best = best.min(unary + split.min(whole));
            // Next colouring (odometer).
            let mut e = 0;
            while e < pick.len() {
                pick[e] += 1;
                if pick[e] < choices[e].len() {
                    break;
                }
                pick[e] = 0;
                e += 1;
            }
            if e == pick.len() {
                return best;
            }
        }
    }

    struct Owned {
        n: usize,
        b: usize,
        lambda: f32,
        cell: Vec<f32>,
        counted: Vec<bool>,
        unary: Vec<f32>,
        quad: Vec<Option<Vec<f32>>>,
        whole: Option<Vec<f32>>,
    }

    impl Owned {
        /// A random problem; `free_border` border edges keep every colour, the others one. About
        /// one cell in eight is a phantom: no error, no price.
        fn random(rng: &mut ChaCha8Rng, n: usize, b: usize, free_border: usize) -> Self {
            let nt = n.pow(4);
            let lambda = rng.random_range(0.0..0.6f32);
            let counted: Vec<bool> = (0..b * b).map(|_| rng.random_bool(0.875)).collect();
            let cell =
                (0..b * b * nt).map(|i| if counted[i / nt] { rng.random_range(0.0..1.0f32) } else { 0.0 }).collect();
            let mut unary = vec![0f32; 4 * b * MAX_COLORS];
            let mut free: Vec<usize> = (0..4 * b).collect();
            for i in (1..free.len()).rev() {
                free.swap(i, rng.random_range(0..=i));
            }
            free.truncate(free_border);
            for e in 0..4 * b {
                let fixed = rng.random_range(0..n);
                for c in 0..n {
                    unary[e * MAX_COLORS + c] = if free.contains(&e) {
                        rng.random_range(0.0..1.0)
                    } else if c == fixed {
                        0.0
                    } else {
                        f32::INFINITY
                    };
                }
            }
            let table = |rng: &mut ChaCha8Rng| -> Option<Vec<f32>> {
                rng.random_bool(0.85).then(|| {
                    (0..nt)
                        .map(|_| if rng.random_bool(0.7) { rng.random_range(0.0..2.5) } else { f32::INFINITY })
                        .collect()
                })
            };
            let quad = (0..(b / 2) * (b / 2)).map(|_| table(rng)).collect();
            let whole = if b == 4 { table(rng) } else { None };
            Owned { n, b, lambda, cell, counted, unary, quad, whole }
        }

        fn problem(&self) -> BlockProblem<'_> {
            let mut quad = [None; 4];
            for (slot, q) in quad.iter_mut().zip(&self.quad) {
                *slot = q.as_deref();
            }
            BlockProblem {
                n: self.n,
                b: self.b,
                lambda: self.lambda,
                cell: &self.cell,
                counted: &self.counted,
                unary: &self.unary,
                quad,
                whole: self.whole.as_deref(),
            }
        }
    }

    fn check(o: &Owned) {
        let p = o.problem();
        let (h, v) = (vec![0u8; (o.b + 1) * o.b], vec![0u8; o.b * (o.b + 1)]);
        let s = solve(&p, &h, &v);
        let brute = brute_force(&p);
        assert!((s.cost - brute).abs() <= 1e-4 * brute.max(1.0), "block step {} vs brute force {brute}", s.cost);
        let again = config_cost(&p, &s.h, &s.v, &s.pieces);
        assert!((again - s.cost).abs() <= 1e-4 * again.max(1.0), "reported {} vs recomputed {again}", s.cost);
    }

    #[test]
    fn two_by_two_blocks_match_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for case in 0..40 {
            let free = [8, 8, 5, 0][case % 4];
            check(&Owned::random(&mut rng, 3, 2, free));
        }
    }

    #[test]
    fn four_by_four_blocks_match_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..2 {
            check(&Owned::random(&mut rng, 2, 4, 0));
        }
    }

    /// The least cost of quadrant `q` of a 4 x 4 block with its cross sides coloured `pairs`, by
    /// enumerating its internal edges and the unit edges of its border sides (four cells, from
    /// the problem's own cell and unary costs), and its 2 x 2 piece.
    fn brute_quadrant(p: &BlockProblem, q: Quadrant, cross: &[usize], pairs: &Pairs) -> f32 {
        let (n, b) = (p.n, p.b);
        let border: Vec<usize> = (0..4).filter(|d| !cross.contains(d)).collect();
        // Unit edges of a border side d, at position i: its place along the block's side.
        let pos = |d: usize, i: usize| if d == N || d == S { q.ox + i } else { q.oy + i };
        let unary = |d: usize, i: usize, c: u8| p.unary[(d * b + pos(d, i)) * MAX_COLORS + c as usize];
        let mut best = f32::INFINITY;
        let free = 4 + 2 * border.len();
        for code in 0..n.pow(free as u32) {
            let digit = |e: usize| ((code / n.pow(e as u32)) % n) as u8;
            let (il, it, ir, ib) = (digit(0), digit(1), digit(2), digit(3));
            let mut sides = pairs.map(|pair| pair.map(|c| c as u8));
            let mut cost = 0.0;
            for (j, &d) in border.iter().enumerate() {
                sides[d] = [digit(4 + 2 * j), digit(5 + 2 * j)];
                cost += unary(d, 0, sides[d][0]) + unary(d, 1, sides[d][1]);
            }
            let cells = [
                (q.oy * b + q.ox, [sides[N][0], it, il, sides[W][0]]),
                (q.oy * b + q.ox + 1, [sides[N][1], sides[E][0], ir, it]),
                ((q.oy + 1) * b + q.ox, [il, ib, sides[S][0], sides[W][1]]),
                ((q.oy + 1) * b + q.ox + 1, [ir, sides[E][1], sides[S][1], ib]),
            ];
            cost += cells.iter().map(|&(c, t)| own(p, c, tuple(n, t))).sum::<f32>();
            best = best.min(cost);
        }
        let table = p.quad[(q.oy / 2) * 2 + q.ox / 2];
        if let Some(table) = table.filter(|_| cross.iter().all(|&d| pairs[d][0] == pairs[d][1])) {
            for code in 0..n.pow(border.len() as u32) {
                let mut t = [pairs[N][0], pairs[E][0], pairs[S][0], pairs[W][0]].map(|c| c as u8);
                let mut cost = p.lambda;
                for (j, &d) in border.iter().enumerate() {
                    t[d] = ((code / n.pow(j as u32)) % n) as u8;
                    cost += unary(d, 0, t[d]) + unary(d, 1, t[d]);
                }
                best = best.min(cost + table[tuple(n, t)]);
            }
        }
        best
    }

    #[test]
    fn quadrant_tables_match_brute_force_with_three_colours() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for case in 0..3 {
            let o = Owned::random(&mut rng, 3, 4, [16, 10, 4][case]);
            let p = o.problem();
            let solver = Solver::<3>::new(&p);
            for (ox, oy) in [(0, 0), (2, 0), (0, 2), (2, 2)] {
                let q = Quadrant { ox, oy };
                let table = solver.quadrant(q, None, &mut None);
                assert_eq!(table.cost.len(), 81);
                for (combo, &(cost, _)) in table.cost.iter().enumerate() {
                    let pairs = solver.pairs(&table.cross, combo);
                    let brute = brute_quadrant(&p, q, &table.cross, &pairs);
                    assert!(
                        (cost - brute).abs() <= 1e-4 * brute.max(1.0),
                        "case {case}, quadrant ({ox}, {oy}), cross {pairs:?}: {cost} vs brute force {brute}"
                    );
                }
            }
        }
    }

    /// The 4 x 4 piece's shortcut is exact: the bound is at most the best split (the full step
    /// with the piece left out), and the step returns what the full step returns, on random
    /// three-colour problems where the piece often wins (cheap piece and border edges) and where
    /// it seldom does.
    #[test]
    fn the_whole_piece_shortcut_is_exact() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut taken = 0;
        for case in 0..300 {
            let mut o = Owned::random(&mut rng, 3, 4, [16, 12, 0][case % 3]);
            if case % 2 == 0 {
                o.unary.iter_mut().for_each(|u| *u *= 0.05);
                if let Some(w) = o.whole.as_mut() {
                    w.iter_mut().for_each(|e| *e *= 0.05);
                }
            }
            let p = o.problem();
            let (h, v) = (vec![0u8; 20], vec![0u8; 20]);
            let split = solve_exhaustive::<3>(&p, None, &h, &v, [None; 4]).0.cost;
            let bound = split_bound::<3>(&p);
            assert!(bound <= split + 1e-5 * split.abs(), "case {case}: bound {bound} above the best split {split}");
            assert_eq!(
                solve(&p, &h, &v),
                solve_exhaustive::<3>(&p, whole::<3>(&p), &h, &v, [None; 4]).0,
                "case {case}"
            );
            taken += whole::<3>(&p).is_some_and(|(c, _)| c <= bound - BOUND_MARGIN * c.abs()) as usize;
        }
        assert!(taken >= 30, "the shortcut was taken in {taken} of 300 cases");
    }

    /// A step that takes a quadrant's cell table from an earlier step with the same costs of that
    /// quadrant's cells and border edges ([`solve_with`]) returns exactly what it returns
    /// computing it, whatever else differed: the price, the pieces' tables and the unary costs of
    /// the other quadrants' border edges.
    #[test]
    fn cell_tables_of_an_earlier_step_give_the_same_solution() {
        let mut rng = ChaCha8Rng::seed_from_u64(33);
        let mut reused = 0;
        for case in 0..60 {
            let b = if case % 4 == 0 { 2 } else { 4 };
            let first = Owned::random(&mut rng, 3, b, [4 * b, 6, 0][case % 3]);
            let (h, v) = (vec![0u8; (b + 1) * b], vec![0u8; b * (b + 1)]);
            let mut earlier = Owned::random(&mut rng, 3, b, 0);
            earlier.cell = first.cell.clone();
            earlier.counted = first.counted.clone();
            let kept: Vec<bool> = (0..(b / 2) * (b / 2)).map(|_| rng.random_bool(0.6)).collect();
            for (i, _) in kept.iter().enumerate().filter(|(_, k)| **k) {
                for (side, pos) in quadrant_border(b, i) {
                    let at = (side * b + pos) * MAX_COLORS;
                    earlier.unary[at..at + MAX_COLORS].copy_from_slice(&first.unary[at..at + MAX_COLORS]);
                }
            }
            let tables = solve_with(&earlier.problem(), &h, &v, [None; 4]).1;
            let given: [Option<&[f32]>; 4] =
                std::array::from_fn(|i| tables[i].as_deref().filter(|_| kept.get(i) == Some(&true)));
            if given.iter().all(Option::is_none) {
                continue;
            }
            let direct = solve_with(&first.problem(), &h, &v, [None; 4]).0;
            let (taken, computed) = solve_with(&first.problem(), &h, &v, given);
            assert_eq!(taken, direct, "case {case}");
            for i in (0..4).filter(|&i| given[i].is_some()) {
                assert!(computed[i].is_none(), "case {case}: quadrant {i}'s table given was computed again");
            }
            reused += 1;
        }
        assert!(reused >= 20, "tables reused in {reused} of 60 cases");
    }
}
